// Vertex-shader extrusion of a static edge mesh (public as
// `shadow_volume::render::EXTRUDE_WGSL`).
//
// Bind group 0, binding 0: the camera, one `mat4x4<f32>` (64 bytes), as in
// `VOLUME_WGSL` (wgpu clip convention, infinite reverse-Z).
// Bind group 1, binding 0: the light in the caster's model space, one
// `vec4<f32>` (`Light::homogeneous()`: (x, y, z, 1) a point light,
// (dx, dy, dz, 0) the direction towards a directional light), then the
// model matrix, one `mat4x4<f32>` (80 bytes in all).
// Vertex buffer 0: `EdgeMeshVertex`, 32 bytes a vertex:
//   @location(0) position: vec3<f32> (offset 0),
//   @location(1) role: u32 (offset 12),
//   @location(2) plane: vec4<f32> (offset 16).
//
// The facing is the CPU's `Precision::Fast` formula, in the same order:
// s = plane.x*l.x + plane.y*l.y + plane.z*l.z + plane.w*l.w; lit iff s > 0,
// behind iff s < 0. A vertex that stays is (position, 1); one that goes is
// (l.w*position - l.xyz, 0), the point at infinity away from the light.
// The clip position is `@invariant` and computed by `shadow_volume_clip`
// (`CLIP_WGSL`) as `vs_volume` computes it, so a light cap gets the
// scene's depths bit for bit.

struct Camera {
    view_proj: mat4x4<f32>,
}

struct Light {
    position: vec4<f32>,
    model: mat4x4<f32>,
}

@group(0) @binding(0) var<uniform> camera: Camera;
@group(1) @binding(0) var<uniform> light: Light;

const ROLE_FINITE_WHEN_LIT: u32 = 0u;
const ROLE_FINITE_WHEN_BEHIND: u32 = 1u;

struct ExtrudedVertex {
    @invariant @builtin(position) clip: vec4<f32>,
    // The clip position's z and w, for `fs_depth`.
    @location(0) @interpolate(perspective, center) clip_zw: vec2<f32>,
}

@vertex
fn vs_extrude(
    @location(0) position: vec3<f32>,
    @location(1) role: u32,
    @location(2) plane: vec4<f32>,
) -> ExtrudedVertex {
    let l = light.position;
    let s = plane.x * l.x + plane.y * l.y + plane.z * l.z + plane.w * l.w;
    var stays = false;
    if role == ROLE_FINITE_WHEN_LIT {
        stays = s > 0.0;
    } else if role == ROLE_FINITE_WHEN_BEHIND {
        stays = s < 0.0;
    }
    var p: vec4<f32>;
    if stays {
        p = vec4<f32>(position, 1.0);
    } else {
        p = vec4<f32>(
            l.w * position.x - l.x,
            l.w * position.y - l.y,
            l.w * position.z - l.z,
            0.0,
        );
    }
    var out: ExtrudedVertex;
    out.clip = shadow_volume_clip(camera.view_proj, light.model, p);
    out.clip_zw = out.clip.zw;
    return out;
}

// The fragment stage on GL (`VolumePassConfig::fragment_depth`): the
// depth `z / w` of the interpolated clip position, as the scene's depth
// pass must write it too there (GL's depth-range round trip keeps only an
// absolute 2^-25 under reverse-Z). No colour.
@fragment
fn fs_depth(@location(0) @interpolate(perspective, center) clip_zw: vec2<f32>) -> @builtin(frag_depth) f32 {
    return clip_zw.x / clip_zw.y;
}
