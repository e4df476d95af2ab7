// Shaders of the light-map techniques (`src/render/light_maps.rs`): shadow
// maps (Williams 1978) with percentage-closer filtering (Reeves, Salesin
// and Cook 1987), projective shadow textures, and indexed (object-id)
// shadow maps (Hourcade and Nicolas 1985).
//
// Vertices are (x, y, z) plus a tag: (object + 1) << 1 | casts.

struct LightMapUniforms {
    // wgpu clip convention, infinite reverse-Z (the frame's camera).
    camera: mat4x4<f32>,
    // World to the light's clip space, standard Z (`light_view_proj`).
    light_vp: mat4x4<f32>,
    // (x, y, z, 1) point light, or (dx, dy, dz, 0) direction towards it.
    light: vec4<f32>,
    // The eye, as in `shaders.wgsl` (orients the flat normals).
    eye: vec4<f32>,
    // x: map size in texels, y: PCF radius in texels (0: one tap).
    params: vec4<f32>,
}

@group(0) @binding(0) var<uniform> u: LightMapUniforms;

// Both passes' vertex output (the light pass reads only `tag`).
struct VertexOut {
    @invariant @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(flat) tag: u32,
}

// A vertex seen through `view_proj` (the light's or the camera's).
fn vertex_out(view_proj: mat4x4<f32>, position: vec3<f32>, tag: u32) -> VertexOut {
    var out: VertexOut;
    out.clip = view_proj * vec4<f32>(position, 1.0);
    out.world = position;
    out.tag = tag;
    return out;
}

@vertex
fn vs_light(@location(0) position: vec3<f32>, @location(1) tag: u32) -> VertexOut {
    return vertex_out(u.light_vp, position, tag);
}

// Indexed shadow map: the nearest caster's tag per texel (R32Uint).
@fragment
fn fs_light_ids(in: VertexOut) -> @location(0) u32 {
    return in.tag;
}

// Projective shadow texture: 1 where an occluder covers the texel (R8).
@fragment
fn fs_light_mask() -> @location(0) vec4<f32> {
    return vec4<f32>(1.0, 1.0, 1.0, 1.0);
}

@vertex
fn vs_camera(@location(0) position: vec3<f32>, @location(1) tag: u32) -> VertexOut {
    return vertex_out(u.camera, position, tag);
}

@group(1) @binding(0) var depth_map: texture_depth_2d;
@group(1) @binding(1) var depth_cmp: sampler_comparison;
@group(1) @binding(2) var id_map: texture_2d<u32>;
@group(1) @binding(3) var mask_map: texture_2d<f32>;

// Light-space position: uv (top row first), depth, and whether the point
// lies inside the map (in front of the light, inside the frustum).
struct LightPos {
    uv: vec2<f32>,
    depth: f32,
    inside: bool,
}

fn light_pos(world: vec3<f32>) -> LightPos {
    var p: LightPos;
    let c = u.light_vp * vec4<f32>(world, 1.0);
    p.inside = false;
    p.uv = vec2<f32>(0.0);
    p.depth = 0.0;
    if c.w > 0.0 {
        let ndc = c.xyz / c.w;
        p.uv = ndc.xy * vec2<f32>(0.5, -0.5) + vec2<f32>(0.5);
        p.depth = ndc.z;
        p.inside = all(p.uv >= vec2<f32>(0.0)) && all(p.uv <= vec2<f32>(1.0))
            && ndc.z >= 0.0 && ndc.z <= 1.0;
    }
    return p;
}

fn texel(uv: vec2<f32>) -> vec2<i32> {
    let size = i32(u.params.x);
    return clamp(vec2<i32>(floor(uv * u.params.x)), vec2<i32>(0), vec2<i32>(size - 1));
}

// Whether the visible face turns away from the light (flat normal from the
// screen-space derivatives, oriented towards the eye).
fn faces_away(world: vec3<f32>, c: vec3<f32>) -> bool {
    var n = c;
    let to_eye = u.eye.xyz - world * u.eye.w;
    if dot(n, to_eye) < 0.0 {
        n = -n;
    }
    let to_light = u.light.xyz - world * u.light.w;
    return dot(n, to_light) <= 0.0;
}

// A caster's visible face turned away from the light: its attached shadow,
// dark whatever the map holds (the N·L ≤ 0 of any shading). The derivatives
// are taken before the branch: call it in uniform control flow.
fn attached_shadow(in: VertexOut) -> bool {
    let c = cross(dpdx(in.world), dpdy(in.world));
    return (in.tag & 1u) == 1u && faces_away(in.world, c);
}

// Output: r = lit fraction, g = 1 where the visible surface is a caster.
fn result(lit: f32, tag: u32) -> vec4<f32> {
    return vec4<f32>(lit, f32(tag & 1u), 0.0, 1.0);
}

// Shadow map: (2r + 1)² comparison taps one texel apart (r = 0: one tap,
// the hard test; with a linear comparison sampler each tap is a bilinear
// 2×2 PCF). A caster's face turned away from the light is dark (the
// N·L ≤ 0 of any shading; the bias would leak light past the terminator).
@fragment
fn fs_depth(in: VertexOut) -> @location(0) vec4<f32> {
    let away = attached_shadow(in);
    let p = light_pos(in.world);
    var lit = 1.0;
    if away {
        lit = 0.0;
    } else if p.inside {
        let r = i32(u.params.y);
        let step = 1.0 / u.params.x;
        var sum = 0.0;
        var taps = 0.0;
        for (var dy = -r; dy <= r; dy++) {
            for (var dx = -r; dx <= r; dx++) {
                let uv = p.uv + vec2<f32>(f32(dx), f32(dy)) * step;
                sum += textureSampleCompareLevel(depth_map, depth_cmp, uv, p.depth);
                taps += 1.0;
            }
        }
        lit = sum / taps;
    }
    return result(lit, in.tag);
}

// Indexed shadow map: shadowed where the map holds another caster, or on a
// caster facing away from the light (its attached shadow).
@fragment
fn fs_ids(in: VertexOut) -> @location(0) vec4<f32> {
    let away = attached_shadow(in);
    let p = light_pos(in.world);
    var lit = 1.0;
    if away {
        lit = 0.0;
    } else if p.inside {
        let id = textureLoad(id_map, texel(p.uv), 0).r;
        if id != 0u && id != in.tag {
            lit = 0.0;
        }
    }
    return result(lit, in.tag);
}

// Projective shadow texture: receivers (non-casters) are shadowed where
// the occluders' texture covers them; occluders are never shadowed.
@fragment
fn fs_projective(in: VertexOut) -> @location(0) vec4<f32> {
    let p = light_pos(in.world);
    var lit = 1.0;
    if (in.tag & 1u) == 0u && p.inside {
        if textureLoad(mask_map, texel(p.uv), 0).r > 0.5 {
            lit = 0.0;
        }
    }
    return result(lit, in.tag);
}
