// Shaders of the headless stencil renderer (`src/render/mod.rs`).
//
// Every vertex shader marks its clip position `@invariant`, and the scene,
// the volumes and the lighting pass all run the *same* entry point
// `vs_main` on `vec4` positions (the scene uploaded with w = 1): a light
// cap that reuses the scene's vertices gets bit-identical depths, which
// the strict `Greater` depth test then counts as behind the surface.
//
// On GL every depth-tested pass uses the `*_depth` fragment entry points
// instead, which write `z / w` of the interpolated clip position as the
// fragment's depth (`src/render/depth_rules.rs`: GL's depth-range round
// trip keeps only an absolute 2^-25 under reverse-Z).

struct Uniforms {
    // wgpu clip convention, infinite reverse-Z: near = depth 1, infinity = 0.
    view_proj: mat4x4<f32>,
    // The eye: (x, y, z, 1), or (dx, dy, dz, 0) towards the viewer for an
    // orthographic camera. Only orients the flat normals.
    eye: vec4<f32>,
    // rgb: ambient colour; a: albedo.
    ambient: vec4<f32>,
    // (x, y, z, 1) point light, or (dx, dy, dz, 0) direction towards it.
    light: vec4<f32>,
    // rgb: the light's colour.
    color: vec4<f32>,
    // A spot light: xyz its unit axis, w the cosine of its outer angle;
    // all zero for other lights.
    spot: vec4<f32>,
    // x: the cosine of its inner angle, y: its range.
    spot_falloff: vec4<f32>,
}

@group(0) @binding(0) var<uniform> u: Uniforms;

struct VertexOutput {
    @invariant @builtin(position) clip: vec4<f32>,
    // World position (meaningful for the scene's w = 1 vertices only).
    @location(0) world: vec3<f32>,
    // The clip position's z and w, interpolated for the fragment depth.
    @location(1) clip_zw: vec2<f32>,
}

@vertex
fn vs_main(@location(0) position: vec4<f32>) -> VertexOutput {
    var out: VertexOutput;
    out.clip = u.view_proj * position;
    out.world = position.xyz;
    out.clip_zw = out.clip.zw;
    return out;
}

// A colour and the fragment's depth (the `*_depth` entry points).
struct ColourDepth {
    @location(0) colour: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

fn with_depth(colour: vec4<f32>, in: VertexOutput) -> ColourDepth {
    return ColourDepth(colour, in.clip_zw.x / in.clip_zw.y);
}

// Pass 1: depth + ambient.
fn ambient() -> vec4<f32> {
    return vec4<f32>(u.ambient.rgb * u.ambient.a, 1.0);
}

@fragment
fn fs_ambient() -> @location(0) vec4<f32> {
    return ambient();
}

@fragment
fn fs_ambient_depth(in: VertexOutput) -> ColourDepth {
    return with_depth(ambient(), in);
}

// Pass 2c: one light where the stencil is 0, added (One + One).
@fragment
fn fs_light(in: VertexOutput) -> @location(0) vec4<f32> {
    return lambert(in);
}

@fragment
fn fs_light_depth(in: VertexOutput) -> ColourDepth {
    return with_depth(lambert(in), in);
}

fn lambert(in: VertexOutput) -> vec4<f32> {
    // Flat normal from the screen-space derivatives (uniform control flow).
    let c = cross(dpdx(in.world), dpdy(in.world));
    let len = length(c);
    var n = vec3<f32>(0.0);
    if len > 0.0 {
        n = c / len;
    }
    // Orient it towards the viewer, whatever the screen's handedness.
    let to_eye = u.eye.xyz - in.world * u.eye.w;
    if dot(n, to_eye) < 0.0 {
        n = -n;
    }
    let to_light = u.light.xyz - in.world * u.light.w;
    let l_len = length(to_light);
    var lambert = 0.0;
    if l_len > 0.0 {
        lambert = max(dot(n, to_light / l_len), 0.0);
    }
    // a spot light lights only inside its cone and range, fading from the
    // inner to the outer angle
    if any(u.spot.xyz != vec3<f32>(0.0)) {
        let along = dot(-to_light, u.spot.xyz);
        var cone = 0.0;
        if l_len > 0.0 && l_len <= u.spot_falloff.y && along >= l_len * u.spot.w {
            let c = along / l_len;
            cone = select(1.0, smoothstep(u.spot.w, u.spot_falloff.x, c), u.spot_falloff.x > u.spot.w);
        }
        lambert = lambert * cone;
    }
    return vec4<f32>(u.color.rgb * (u.ambient.a * lambert), 0.0);
}

// Stencil read back through colour (for adapters that cannot copy a
// stencil aspect to a buffer, e.g. GL): one full-screen triangle per bit,
// stencil-tested with that bit's read mask, adding 2^bit / 255 through the
// blend constant into an R8Unorm target.
struct FullscreenOutput {
    @invariant @builtin(position) clip: vec4<f32>,
}

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> FullscreenOutput {
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    var out: FullscreenOutput;
    out.clip = vec4<f32>(x, y, 0.5, 1.0);
    return out;
}

@fragment
fn fs_one() -> @location(0) vec4<f32> {
    return vec4<f32>(1.0);
}

// Shadow-mapping baseline (`shadow_map.rs`). The depth-only pass from the
// light runs `vs_main` with the light's view_proj in `u` and no fragment
// shader; this pass redraws the scene from the camera at `Equal` depth and
// tests each fragment against the map: 1 = shadowed, 0 = lit (outside the
// map or behind the light: lit).
@group(1) @binding(0) var<uniform> sm: Uniforms;
@group(1) @binding(1) var sm_depth: texture_depth_2d;
@group(1) @binding(2) var sm_sampler: sampler_comparison;

@fragment
fn fs_shadow_map(in: VertexOutput) -> @location(0) vec4<f32> {
    return shadow_map_test(in);
}

@fragment
fn fs_shadow_map_depth(in: VertexOutput) -> ColourDepth {
    return with_depth(shadow_map_test(in), in);
}

fn shadow_map_test(in: VertexOutput) -> vec4<f32> {
    let p = sm.view_proj * vec4<f32>(in.world, 1.0);
    let w = max(p.w, 1e-30);
    let ndc = p.xyz / w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    let lit = textureSampleCompareLevel(sm_depth, sm_sampler, clamp(uv, vec2<f32>(0.0), vec2<f32>(1.0)), clamp(ndc.z, 0.0, 1.0));
    let inside = p.w > 0.0 && all(abs(ndc.xy) <= vec2<f32>(1.0)) && ndc.z >= 0.0 && ndc.z <= 1.0;
    var shadowed = 0.0;
    if inside {
        shadowed = 1.0 - lit;
    }
    return vec4<f32>(shadowed, 0.0, 0.0, 1.0);
}
