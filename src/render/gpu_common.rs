//! The wgpu boilerplate the engine passes and the crate's renderer share,
//! written once: render-pass begin and depth attachments, the public
//! passes' uniform blocks, and how long a readback waits for the GPU.

use std::time::Duration;

/// How long a readback waits for the GPU before giving up.
pub(in crate::render) const GPU_TIMEOUT: Duration = Duration::from_secs(120);

/// How often a readback polls again when the GPU is idle but the map
/// callback has not run yet.
pub(in crate::render) const MAX_EXTRA_POLLS: u32 = 1000;

/// Operations that start from `load` and store the result.
pub(in crate::render) fn stored<T>(load: wgpu::LoadOp<T>) -> wgpu::Operations<T> {
    wgpu::Operations {
        load,
        store: wgpu::StoreOp::Store,
    }
}

/// A depth(-stencil) attachment of `view`: each aspect with a load op is
/// used and stored, one without (`None`) is not touched.
pub(in crate::render) fn depth_attachment(
    view: &wgpu::TextureView,
    depth: Option<wgpu::LoadOp<f32>>,
    stencil: Option<wgpu::LoadOp<u32>>,
) -> wgpu::RenderPassDepthStencilAttachment<'_> {
    wgpu::RenderPassDepthStencilAttachment {
        view,
        depth_ops: depth.map(stored),
        stencil_ops: stencil.map(stored),
    }
}

/// Begins a render pass with at most one colour target and at most one
/// depth(-stencil) attachment; no timestamps, queries or multiview.
pub(in crate::render) fn begin<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    color: Option<wgpu::RenderPassColorAttachment<'_>>,
    depth_stencil: Option<wgpu::RenderPassDepthStencilAttachment<'_>>,
) -> wgpu::RenderPass<'e> {
    let colors = [color];
    let color_attachments: &[_] = if colors[0].is_some() { &colors } else { &[] };
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments,
        depth_stencil_attachment: depth_stencil,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// A uniform buffer of `size` bytes (written with `queue.write_buffer`)
/// and the bind group of `layout` with it whole at binding 0: the one
/// uniform block of the public passes' cameras and lights.
pub(in crate::render) fn uniform_block(
    device: &wgpu::Device,
    label: &str,
    size: u64,
    layout: &wgpu::BindGroupLayout,
) -> (wgpu::Buffer, wgpu::BindGroup) {
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: buffer.as_entire_binding(),
        }],
    });
    (buffer, bind_group)
}
