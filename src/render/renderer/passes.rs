//! The crate's renderer, one straight-line function per pass, recorded into
//! one command encoder (the style of the wgpu examples), and its readback
//! copies ([`copy_to_buffer`]); the wgpu boilerplate it shares with the
//! engine passes is in `gpu_common.rs`.

use std::ops::Range;

use crate::render::gpu_common::stored;
pub(in crate::render) use crate::render::gpu_common::{begin, depth_attachment};
use crate::render::renderer::pipelines::Pipelines;

/// The frame's render targets.
pub(in crate::render) struct Targets {
    pub width: u32,
    pub height: u32,
    pub color: wgpu::Texture,
    pub color_view: wgpu::TextureView,
    pub depth: wgpu::Texture,
    pub depth_view: wgpu::TextureView,
    /// R8 target of the stencil-through-colour readback, where used.
    pub bits: Option<(wgpu::Texture, wgpu::TextureView)>,
    /// R8 target of the shadow-map baseline, where a light asks for one.
    pub shadow: Option<(wgpu::Texture, wgpu::TextureView)>,
}

/// The scene's triangles on the GPU: `vec4` positions (w = 1), `u32` indices.
pub(in crate::render) struct GpuScene<'a> {
    pub vertices: &'a wgpu::Buffer,
    pub indices: &'a wgpu::Buffer,
    pub index_range: Range<u32>,
}

/// Where one uniform block sits: the bind group and its dynamic offset.
#[derive(Clone, Copy)]
pub(in crate::render) struct UniformSlot<'a> {
    pub bind_group: &'a wgpu::BindGroup,
    pub offset: u32,
}

/// Where a readback copy lands: `buffer` from `offset`, rows padded to
/// `padded_row` bytes ([`wgpu::COPY_BYTES_PER_ROW_ALIGNMENT`]).
#[derive(Clone, Copy)]
pub(in crate::render) struct CopyTo<'a> {
    pub buffer: &'a wgpu::Buffer,
    pub offset: u64,
    pub padded_row: u32,
}

fn draw_scene(pass: &mut wgpu::RenderPass<'_>, scene: &GpuScene<'_>) {
    if scene.index_range.is_empty() {
        return;
    }
    pass.set_vertex_buffer(0, scene.vertices.slice(..));
    pass.set_index_buffer(scene.indices.slice(..), wgpu::IndexFormat::Uint32);
    pass.draw_indexed(scene.index_range.clone(), 0, 0..1);
}

/// Pass 1: clear depth to 0 (infinity under reverse-Z) and colour to black,
/// draw the scene with depth writes and the ambient term.
pub(in crate::render) fn depth_ambient_pass(
    encoder: &mut wgpu::CommandEncoder,
    pipelines: &Pipelines,
    targets: &Targets,
    scene: &GpuScene<'_>,
    uniforms: UniformSlot<'_>,
) {
    let mut pass = begin(
        encoder,
        "depth + ambient",
        Some(color_attachment(
            &targets.color_view,
            wgpu::LoadOp::Clear(wgpu::Color::BLACK),
        )),
        Some(depth_attachment(
            &targets.depth_view,
            Some(wgpu::LoadOp::Clear(0.0)),
            Some(wgpu::LoadOp::Clear(0)),
        )),
    );
    pass.set_pipeline(&pipelines.scene);
    pass.set_bind_group(0, uniforms.bind_group, &[uniforms.offset]);
    draw_scene(&mut pass, scene);
}

// Pass 2a, counting the volumes, is `ShadowVolumePass::record_buffers`
// (`stencil.rs`), the public stencil pass engines use too.

/// Pass 2b (copy): the stencil aspect straight to `to`.
pub(in crate::render) fn copy_stencil(
    encoder: &mut wgpu::CommandEncoder,
    targets: &Targets,
    to: CopyTo<'_>,
) {
    copy_frame(
        encoder,
        &targets.depth,
        wgpu::TextureAspect::StencilOnly,
        targets,
        to,
    );
}

/// Pass 2b (colour pass): rebuild the stencil value in an R8 target, one
/// stencil-tested full-screen triangle per bit adding 2^bit / 255, then
/// copy that to `to`. For adapters that cannot copy a
/// depth/stencil texture to a buffer (GL).
pub(in crate::render) fn stencil_through_colour(
    encoder: &mut wgpu::CommandEncoder,
    pipelines: &Pipelines,
    targets: &Targets,
    to: CopyTo<'_>,
) {
    let Some((bits, bits_view)) = &targets.bits else {
        return;
    };
    {
        let mut pass = over_depth_stencil(
            encoder,
            "stencil to colour",
            bits_view,
            wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
            targets,
        );
        // `(reference & mask) == (stencil & mask)` with every bit set in the
        // reference: passes where the stencil has this pipeline's bit.
        pass.set_stencil_reference(0xff);
        for (bit, pipeline) in pipelines.stencil_bits.iter().enumerate() {
            let value = f64::from(1u32 << bit) / 255.0;
            pass.set_pipeline(pipeline);
            pass.set_blend_constant(wgpu::Color {
                r: value,
                g: value,
                b: value,
                a: value,
            });
            pass.draw(0..3, 0..1);
        }
    }
    copy_frame(encoder, bits, wgpu::TextureAspect::All, targets, to);
}

/// Pass 2c: redraw the scene at `Equal` depth where the stencil is 0,
/// adding the light's Lambert term.
pub(in crate::render) fn lighting_pass(
    encoder: &mut wgpu::CommandEncoder,
    pipelines: &Pipelines,
    targets: &Targets,
    scene: &GpuScene<'_>,
    uniforms: UniformSlot<'_>,
) {
    let mut pass = over_depth_stencil(
        encoder,
        "lighting",
        &targets.color_view,
        wgpu::LoadOp::Load,
        targets,
    );
    pass.set_pipeline(&pipelines.light);
    pass.set_bind_group(0, uniforms.bind_group, &[uniforms.offset]);
    pass.set_stencil_reference(0);
    draw_scene(&mut pass, scene);
}

/// Pass 3: the lit image to `to`.
pub(in crate::render) fn copy_color(
    encoder: &mut wgpu::CommandEncoder,
    targets: &Targets,
    to: CopyTo<'_>,
) {
    copy_frame(
        encoder,
        &targets.color,
        wgpu::TextureAspect::All,
        targets,
        to,
    );
}

/// Copies one aspect of a full-frame texture to `to`: the readback every
/// pass above ends with.
fn copy_frame(
    encoder: &mut wgpu::CommandEncoder,
    texture: &wgpu::Texture,
    aspect: wgpu::TextureAspect,
    targets: &Targets,
    to: CopyTo<'_>,
) {
    copy_to_buffer(
        encoder,
        texture,
        aspect,
        (targets.width, targets.height),
        to,
    );
}

/// Copies one aspect of a `width × height` texture to `to`: the one
/// texture-to-buffer copy of the frame's passes and the light-map
/// techniques.
pub(in crate::render) fn copy_to_buffer(
    encoder: &mut wgpu::CommandEncoder,
    texture: &wgpu::Texture,
    aspect: wgpu::TextureAspect,
    (width, height): (u32, u32),
    to: CopyTo<'_>,
) {
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: to.buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: to.offset,
                bytes_per_row: Some(to.padded_row),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
}

/// Shadow-map baseline, pass A: the scene's depth from the light into
/// `map` (cleared to 1, standard Z), with the biased depth pipeline.
pub(in crate::render) fn shadow_depth_pass(
    encoder: &mut wgpu::CommandEncoder,
    pipeline: &wgpu::RenderPipeline,
    map: &wgpu::TextureView,
    scene: &GpuScene<'_>,
    uniforms: UniformSlot<'_>,
) {
    let mut pass = begin(
        encoder,
        "shadow map depth",
        None,
        Some(depth_attachment(map, Some(wgpu::LoadOp::Clear(1.0)), None)),
    );
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, uniforms.bind_group, &[uniforms.offset]);
    draw_scene(&mut pass, scene);
}

/// Shadow-map baseline, pass B: the scene from the camera at `Equal`
/// depth, each visible fragment tested against the map (group 1), 1 =
/// shadowed / 0 = lit into the R8 target, then copied to `to`.
pub(in crate::render) fn shadow_test_pass(
    encoder: &mut wgpu::CommandEncoder,
    pipelines: &Pipelines,
    targets: &Targets,
    scene: &GpuScene<'_>,
    uniforms: UniformSlot<'_>,
    shadow_group: &wgpu::BindGroup,
    to: CopyTo<'_>,
) {
    let Some((target, view)) = &targets.shadow else {
        return;
    };
    {
        let mut pass = over_depth_stencil(
            encoder,
            "shadow map test",
            view,
            wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
            targets,
        );
        pass.set_pipeline(&pipelines.shadow_test);
        pass.set_bind_group(0, uniforms.bind_group, &[uniforms.offset]);
        pass.set_bind_group(1, shadow_group, &[]);
        draw_scene(&mut pass, scene);
    }
    copy_frame(encoder, target, wgpu::TextureAspect::All, targets, to);
}

/// A pass over the frame's depth and stencil (both loaded and kept) into
/// one colour target: the lighting pass and the passes that read the
/// stencil or the shadow map per visible pixel.
fn over_depth_stencil<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
    targets: &Targets,
) -> wgpu::RenderPass<'e> {
    begin(
        encoder,
        label,
        Some(color_attachment(view, load)),
        Some(depth_attachment(
            &targets.depth_view,
            Some(wgpu::LoadOp::Load),
            Some(wgpu::LoadOp::Load),
        )),
    )
}

// The render-pass boilerplate every pass of the crate shares (the frame's
// passes here, the light-map passes, the public stencil pass): what each
// attachment starts from is the caller's; everything is stored.

/// A colour attachment of `view` (single sample), starting from `load`.
pub(in crate::render) fn color_attachment(
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
) -> wgpu::RenderPassColorAttachment<'_> {
    wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: stored(load),
    }
}

/// A 2D texture of one mip level and one sample, `width × height`, in
/// `format` with `usage`: every render target and map of the crate.
pub(in crate::render) fn texture_2d(
    device: &wgpu::Device,
    label: &str,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}
