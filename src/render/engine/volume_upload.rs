//! The CPU-built volumes of one light on the GPU: a vertex and an index
//! buffer uploaded from a [`VolumeBatch`] and reused from frame to frame,
//! and the batch's draws, for [`ShadowVolumePass::record`](crate::render::ShadowVolumePass::record).

use crate::volume::batch::{BatchDraw, VolumeBatch};

use crate::render::engine::models::VolumeModels;
use crate::render::error::RenderError;

/// One light's volumes on the GPU: a vertex and an index buffer that grow
/// (to the next power of two) when a batch does not fit and are reused
/// otherwise, the batch's model matrices ([`VolumeModels`]) and its draws.
///
/// See the `stencil` module docs for an example.
#[derive(Debug)]
pub struct GpuVolumes {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    models: VolumeModels,
    draws: Vec<BatchDraw>,
    allocations: usize,
}

/// Smallest buffer, in bytes.
const MIN_BUFFER: u64 = 4096;

fn buffer(device: &wgpu::Device, what: &str, size: u64, usage: wgpu::BufferUsages) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(what),
        size,
        usage: usage | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

impl GpuVolumes {
    /// Empty buffers of a small initial size.
    ///
    /// See the `stencil` module docs for an example.
    #[must_use]
    pub fn new(device: &wgpu::Device) -> Self {
        Self {
            vertices: buffer(
                device,
                "shadow volume vertices",
                MIN_BUFFER,
                wgpu::BufferUsages::VERTEX,
            ),
            indices: buffer(
                device,
                "shadow volume indices",
                MIN_BUFFER,
                wgpu::BufferUsages::INDEX,
            ),
            models: VolumeModels::new(device),
            draws: Vec::new(),
            allocations: 2,
        }
    }

    /// Uploads `batch`, replacing what was there; the buffers grow only
    /// when it does not fit.
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] when a buffer would exceed the
    /// device's `max_buffer_size`.
    ///
    /// See the `stencil` module docs for an example.
    pub fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        batch: &VolumeBatch,
    ) -> Result<(), RenderError> {
        let max = device.limits().max_buffer_size;
        let vertex_bytes = batch.positions.len() as u64 * 16;
        let index_bytes =
            (batch.indices.len() as u64 * 4).next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT);
        for (what, bytes) in [("vertex", vertex_bytes), ("index", index_bytes)] {
            if bytes > max {
                return Err(RenderError::ExceedsLimit(format!(
                    "the volume {what} buffer would take {bytes} bytes; this device allows {max}"
                )));
            }
        }
        let grow = |current: &wgpu::Buffer, bytes: u64| {
            (bytes > current.size()).then(|| {
                bytes
                    .next_power_of_two()
                    .clamp(MIN_BUFFER, max.max(MIN_BUFFER))
            })
        };
        if let Some(size) = grow(&self.vertices, vertex_bytes) {
            self.vertices = buffer(
                device,
                "shadow volume vertices",
                size,
                wgpu::BufferUsages::VERTEX,
            );
            self.allocations += 1;
        }
        if let Some(size) = grow(&self.indices, index_bytes) {
            self.indices = buffer(
                device,
                "shadow volume indices",
                size,
                wgpu::BufferUsages::INDEX,
            );
            self.allocations += 1;
        }
        if vertex_bytes > 0 {
            queue.write_buffer(&self.vertices, 0, bytemuck::cast_slice(&batch.positions));
        }
        if !batch.indices.is_empty() {
            let mut bytes: Vec<u8> = bytemuck::cast_slice(&batch.indices).to_vec();
            bytes.resize(index_bytes as usize, 0);
            queue.write_buffer(&self.indices, 0, &bytes);
        }
        self.models.upload(device, queue, &batch.models)?;
        self.draws.clear();
        self.draws.extend(batch.draws());
        Ok(())
    }

    /// The model matrices of the last upload.
    pub(in crate::render) fn models(&self) -> &VolumeModels {
        &self.models
    }

    /// The vertex buffer (`vec4<f32>` positions).
    pub(in crate::render) fn vertex_buffer(&self) -> &wgpu::Buffer {
        &self.vertices
    }

    /// The index buffer (`u32`).
    pub(in crate::render) fn index_buffer(&self) -> &wgpu::Buffer {
        &self.indices
    }

    /// The draws of the last upload.
    ///
    /// See the `stencil` module docs for an example.
    #[must_use]
    pub fn draws(&self) -> &[BatchDraw] {
        &self.draws
    }

    /// Buffers created so far (3 at [`GpuVolumes::new`]: vertices,
    /// indices, model matrices); stays put while batches fit.
    ///
    /// See the `stencil` module docs for an example.
    #[must_use]
    pub fn allocations(&self) -> usize {
        self.allocations + self.models.allocations()
    }
}
