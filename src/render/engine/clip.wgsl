// The clip position of every volume and of the scene (public as
// `shadow_volume::render::CLIP_WGSL`): a model-space position placed by
// its model matrix, then projected. Call it, with the same matrices and
// the same `vec4`, in the scene's depth pass and store the result in an
// `@invariant` position: light caps then get the scene's depths bit for
// bit, and the strict depth test counts them as behind the surface.
fn shadow_volume_clip(
    view_proj: mat4x4<f32>,
    model: mat4x4<f32>,
    position: vec4<f32>,
) -> vec4<f32> {
    return view_proj * (model * position);
}
