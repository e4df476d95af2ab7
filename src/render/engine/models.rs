//! Model matrices on the GPU: one uniform buffer read at a dynamic offset
//! per draw (bind group 1 of [`crate::render::VOLUME_WGSL`]), so casters
//! built once in model space are drawn where the engine places them.
//! Dynamic uniform offsets rather than instance-indexed storage: every
//! backend has them, GL included.

use glam::Mat4;

use crate::render::error::RenderError;

/// Bytes of one model matrix (`mat4x4<f32>`).
const MATRIX_BYTES: u64 = 64;

/// Model matrices a [`VolumeModels`] holds before it first grows.
const INITIAL_SLOTS: u64 = 16;

/// The bind group layout of group 1: one uniform `mat4x4<f32>` at a
/// dynamic offset, read by the vertex stage. Every [`VolumeModels`] and
/// every pipeline builds it from this one descriptor, so their layouts are
/// equal (WebGPU compares explicit layouts by content).
pub(in crate::render) fn model_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("shadow volume models"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: true,
                min_binding_size: std::num::NonZeroU64::new(MATRIX_BYTES),
            },
            count: None,
        }],
    })
}

/// Model matrices on the GPU for [`crate::render::ShadowVolumePass`]'s
/// group 1: slot `k` holds `models[k]` of the last upload, at a stride of
/// the device's uniform offset alignment. Grows to the next power of two
/// when an upload does not fit; reused otherwise.
///
/// See [`crate::render::GpuVolumes`], which keeps one for its batch.
#[derive(Debug)]
pub struct VolumeModels {
    layout: wgpu::BindGroupLayout,
    buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    stride: u64,
    slots: u64,
    allocations: usize,
}

impl VolumeModels {
    /// Room for 16 matrices, every slot the identity.
    #[must_use]
    pub fn new(device: &wgpu::Device) -> Self {
        let layout = model_layout(device);
        let stride = u64::from(device.limits().min_uniform_buffer_offset_alignment)
            .max(MATRIX_BYTES)
            .next_power_of_two();
        let (buffer, bind_group) = allocate(device, &layout, stride, INITIAL_SLOTS);
        Self {
            layout,
            buffer,
            bind_group,
            stride,
            slots: INITIAL_SLOTS,
            allocations: 1,
        }
    }

    /// Writes `models` into slots `0..models.len()` for the next
    /// submission, growing the buffer if they do not fit.
    ///
    /// # Errors
    ///
    /// [`RenderError::ExceedsLimit`] past the device's `max_buffer_size`.
    pub fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        models: &[Mat4],
    ) -> Result<(), RenderError> {
        let n = models.len() as u64;
        if n > self.slots {
            let slots = n.next_power_of_two();
            let bytes = slots.saturating_mul(self.stride);
            let max = device.limits().max_buffer_size;
            if bytes > max {
                return Err(RenderError::ExceedsLimit(format!(
                    "{n} model matrices would take {bytes} bytes; this device allows {max}"
                )));
            }
            (self.buffer, self.bind_group) = allocate(device, &self.layout, self.stride, slots);
            self.slots = slots;
            self.allocations += 1;
        }
        if n == 0 {
            return Ok(());
        }
        let mut bytes = vec![0u8; (n * self.stride) as usize];
        for (k, m) in models.iter().enumerate() {
            let at = k * self.stride as usize;
            bytes[at..at + MATRIX_BYTES as usize]
                .copy_from_slice(bytemuck::cast_slice(&m.to_cols_array()));
        }
        // the last slot need only hold its matrix
        bytes.truncate(((n - 1) * self.stride + MATRIX_BYTES) as usize);
        queue.write_buffer(&self.buffer, 0, &bytes);
        Ok(())
    }

    /// Writes one matrix into `slot` (within the current size) for the next
    /// submission.
    pub(in crate::render) fn write_slot(&self, queue: &wgpu::Queue, slot: u32, model: Mat4) {
        let slot = u64::from(slot).min(self.slots - 1);
        queue.write_buffer(
            &self.buffer,
            slot * self.stride,
            bytemuck::cast_slice(&model.to_cols_array()),
        );
    }

    /// The bind group (group 1) and the dynamic offset of `slot`.
    pub(in crate::render) fn bind(&self, slot: u32) -> (&wgpu::BindGroup, u32) {
        let slot = u64::from(slot).min(self.slots - 1);
        (&self.bind_group, (slot * self.stride) as u32)
    }

    /// Buffers created so far (1 at [`VolumeModels::new`]).
    #[must_use]
    pub fn allocations(&self) -> usize {
        self.allocations
    }
}

fn allocate(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    stride: u64,
    slots: u64,
) -> (wgpu::Buffer, wgpu::BindGroup) {
    // every slot starts as the identity, so a slot never written draws
    // volumes where they were built
    let mut contents = vec![0u8; (stride * (slots - 1) + MATRIX_BYTES) as usize];
    for slot in contents.chunks_mut(stride as usize) {
        slot[..MATRIX_BYTES as usize]
            .copy_from_slice(bytemuck::cast_slice(&Mat4::IDENTITY.to_cols_array()));
    }
    let buffer = wgpu::util::DeviceExt::create_buffer_init(
        device,
        &wgpu::util::BufferInitDescriptor {
            label: Some("shadow volume models"),
            contents: &contents,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        },
    );
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("shadow volume models"),
        layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: &buffer,
                offset: 0,
                size: std::num::NonZeroU64::new(MATRIX_BYTES),
            }),
        }],
    });
    (buffer, bind_group)
}
