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
    /// `Uint16` while the last batch's vertices fit it, else `Uint32`.
    index_format: wgpu::IndexFormat,
    draws: Vec<BatchDraw>,
    allocations: usize,
}

/// The most vertices a batch may have for `u16` indices.
const U16_VERTICES: usize = 1 << 16;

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
            index_format: wgpu::IndexFormat::Uint32,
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
        let short = batch.positions.len() <= U16_VERTICES;
        let index_size = if short { 2 } else { 4 };
        let vertex_bytes = batch.positions.len() as u64 * 16;
        let index_bytes =
            (batch.indices.len() as u64 * index_size).next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT);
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
            let mut bytes: Vec<u8> = if short {
                // every index < 2^16: the batch's vertices fit
                let narrow: Vec<u16> = batch.indices.iter().map(|&i| i as u16).collect();
                bytemuck::cast_slice(&narrow).to_vec()
            } else {
                bytemuck::cast_slice(&batch.indices).to_vec()
            };
            bytes.resize(index_bytes as usize, 0);
            queue.write_buffer(&self.indices, 0, &bytes);
        }
        self.index_format = if short {
            wgpu::IndexFormat::Uint16
        } else {
            wgpu::IndexFormat::Uint32
        };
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

    /// The index buffer.
    pub(in crate::render) fn index_buffer(&self) -> &wgpu::Buffer {
        &self.indices
    }

    /// How the last upload's indices are stored: `u16` when the batch has
    /// at most 65,536 vertices (half the index bytes), `u32` otherwise.
    #[must_use]
    pub fn index_format(&self) -> wgpu::IndexFormat {
        self.index_format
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
