// Drawing shadow volumes into any frame (public as
// `shadow_volume::render::VOLUME_WGSL`).
//
// Bind group 0, binding 0: the camera, one `mat4x4<f32>` (64 bytes),
// wgpu clip convention with an infinite far plane (reverse-Z: glam's
// `perspective_infinite_reverse_rh`, near = depth 1, infinity = 0).
// Bind group 1, binding 0 (dynamic offset): the model matrix, one
// `mat4x4<f32>`, model space → the camera's frame.
// Vertex buffer 0: `vec4<f32>` model-space positions, 16 bytes each;
// `w = 0` is a point at infinity, `w = 1` a finite point.
//
// The clip position is `@invariant` and computed by `shadow_volume_clip`
// (`CLIP_WGSL`, prepended): a light cap drawn with this shader gets depths
// bit-identical to its caster drawn by any shader that calls it with the
// same matrices on the same `vec4` (w = 1), and the strict depth test
// then counts it as behind the surface.

struct Camera {
    view_proj: mat4x4<f32>,
}

struct Model {
    matrix: mat4x4<f32>,
}

@group(0) @binding(0) var<uniform> camera: Camera;
@group(1) @binding(0) var<uniform> model: Model;

struct VolumeVertex {
    @invariant @builtin(position) clip: vec4<f32>,
    // The clip position's z and w, for `fs_depth`.
    @location(0) @interpolate(perspective, center) clip_zw: vec2<f32>,
}

@vertex
fn vs_volume(@location(0) position: vec4<f32>) -> VolumeVertex {
    var out: VolumeVertex;
    out.clip = shadow_volume_clip(camera.view_proj, model.matrix, position);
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
