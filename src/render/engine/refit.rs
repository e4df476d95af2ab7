//! An edge mesh refitted on the GPU from the engine's own position buffer
//! — the output of its compute skinning, say — so an animated caster on
//! the edge-mesh path costs no CPU work per frame but a dispatch: per
//! vertex its position and its face's plane (`refit.wgsl`, `cs_refit`;
//! the CPU twin is [`crate::volume::edge_mesh::emulate_refit`]).
//!
//! [`EdgeMeshRefit`] is the pipeline (one per device); [`RefitBinding`]
//! ties one caster's [`GpuEdgeMesh`] to one position buffer, offset and
//! stride (made once, checked once), and records the dispatch each frame.

use crate::render::engine::edge_mesh_pass::GpuEdgeMesh;
use crate::render::error::RenderError;
use crate::volume::edge_mesh::{EdgeMesh, RefitSources};
use crate::volume::per_mesh::caster::Caster;

/// The WGSL of the GPU refit (entry `cs_refit`).
pub const REFIT_WGSL: &str = include_str!("refit.wgsl");

/// Threads per workgroup of `cs_refit`.
const GROUP: u32 = 64;

/// The refit pipeline: one per device, for every caster.
///
/// ```no_run
/// # fn f(device: &wgpu::Device, queue: &wgpu::Queue, encoder: &mut wgpu::CommandEncoder,
/// #      caster: &shadow_volume::Caster, mesh: &shadow_volume::volume::edge_mesh::EdgeMesh,
/// #      skinned: &wgpu::Buffer) -> Result<(), shadow_volume::render::RenderError> {
/// use shadow_volume::render::{EdgeMeshRefit, GpuEdgeMesh};
/// let gpu = GpuEdgeMesh::new(device, queue, mesh)?;
/// let refit = EdgeMeshRefit::new(device)?;
/// // the engine's skinned vertices: 32 bytes each, the position first
/// let binding = refit.bind(device, queue, mesh, caster, &gpu, skinned, 0, 32)?;
/// // every frame, after the skinning pass and before the volumes:
/// binding.record(encoder);
/// # Ok(()) }
/// ```
#[derive(Debug)]
pub struct EdgeMeshRefit {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    max_groups: u32,
}

/// One caster's refit: its edge mesh's vertex buffer bound to a position
/// buffer. See [`EdgeMeshRefit`].
#[derive(Debug)]
pub struct RefitBinding {
    pipeline: wgpu::ComputePipeline,
    bind_group: wgpu::BindGroup,
    /// The buffers the bind group holds, kept alive with it.
    _buffers: [wgpu::Buffer; 3],
    groups: u32,
}

impl EdgeMeshRefit {
    /// The pipeline.
    ///
    /// # Errors
    ///
    /// [`RenderError::Unsupported`] on a device without compute shaders
    /// and five storage buffers a stage.
    pub fn new(device: &wgpu::Device) -> Result<Self, RenderError> {
        let limits = device.limits();
        if limits.max_storage_buffers_per_shader_stage < 4
            || limits.max_compute_invocations_per_workgroup < GROUP
            || limits.max_compute_workgroup_size_x < GROUP
        {
            return Err(RenderError::Unsupported(format!(
                "the GPU refit needs 4 storage buffers and {GROUP} threads a workgroup; \
                 this device allows {} and {}",
                limits.max_storage_buffers_per_shader_stage,
                limits.max_compute_invocations_per_workgroup
            )));
        }
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("edge mesh refit"),
            source: wgpu::ShaderSource::Wgsl(REFIT_WGSL.into()),
        });
        let entry = |binding: u32, ty: wgpu::BufferBindingType| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let storage = |read_only| wgpu::BufferBindingType::Storage { read_only };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("edge mesh refit"),
            entries: &[
                entry(0, wgpu::BufferBindingType::Uniform),
                entry(1, storage(true)),
                entry(2, storage(true)),
                entry(3, storage(true)),
                entry(4, storage(false)),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("edge mesh refit"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("cs_refit"),
            layout: Some(&pipeline_layout),
            module: &shader,
            entry_point: Some("cs_refit"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            cache: None,
        });
        Ok(Self {
            pipeline,
            layout,
            max_groups: limits.max_compute_workgroups_per_dimension.max(1),
        })
    }

    /// Binds `gpu` (the upload of `mesh`, built from `caster`) to the
    /// positions in `source`: input vertex `i` of the caster's mesh at byte
    /// `offset + i·stride`, three little-endian `f32`. `source` needs
    /// [`wgpu::BufferUsages::STORAGE`].
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] when `offset` or `stride` is not a
    /// multiple of 4, `stride` < 12, `source` is too short for the
    /// vertices the mesh reads, `gpu` is not `mesh`'s upload or its buffer
    /// cannot be written by a shader, or `caster` is not the mesh's;
    /// [`RenderError::ExceedsLimit`] when the mesh needs more workgroups
    /// than the device dispatches at once.
    #[allow(clippy::too_many_arguments)]
    pub fn bind(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mesh: &EdgeMesh,
        caster: &Caster,
        gpu: &GpuEdgeMesh,
        source: &wgpu::Buffer,
        offset: u64,
        stride: u64,
    ) -> Result<RefitBinding, RenderError> {
        let bad = |m: String| Err(RenderError::InvalidFrame(m));
        if !offset.is_multiple_of(4) || !stride.is_multiple_of(4) || stride < 12 {
            return bad(format!(
                "positions at offset {offset}, stride {stride}: both must be multiples of 4, the stride at least 12"
            ));
        }
        if gpu.vertex_count() != mesh.vertices.len() {
            return bad(format!(
                "the GPU edge mesh has {} vertices, the mesh {}",
                gpu.vertex_count(),
                mesh.vertices.len()
            ));
        }
        if !gpu.writable() {
            return bad("this edge mesh's vertex buffer cannot be written by a shader (the device has no storage buffers)".into());
        }
        if !source.usage().contains(wgpu::BufferUsages::STORAGE) {
            return bad("the position buffer needs STORAGE usage".into());
        }
        let sources = RefitSources::new(mesh, caster)
            .map_err(|e| RenderError::InvalidFrame(e.to_string()))?;
        if let Some(max) = sources.max_input {
            let end = u64::from(max)
                .checked_mul(stride)
                .and_then(|b| b.checked_add(offset + 12));
            if end.is_none_or(|e| e > source.size()) {
                return bad(format!(
                    "the position buffer holds {} bytes; input vertex {max} at offset {offset}, stride {stride} ends past it",
                    source.size()
                ));
            }
        }
        let count = mesh.vertices.len() as u32;
        let groups = count.div_ceil(GROUP);
        if groups > self.max_groups {
            return Err(RenderError::ExceedsLimit(format!(
                "the refit of {count} vertices needs {groups} workgroups; this device dispatches {}",
                self.max_groups
            )));
        }
        let words = |b: u64| u32::try_from(b / 4).ok();
        let (Some(offset_words), Some(stride_words)) = (words(offset), words(stride)) else {
            return bad(format!(
                "offset {offset} or stride {stride} is beyond 16 GiB"
            ));
        };
        let params: [u32; 4] = [offset_words, stride_words, count, 0];
        let upload = |label: &str, bytes: &[u8], usage: wgpu::BufferUsages| {
            let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: (bytes.len() as u64).max(16),
                usage: usage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            if !bytes.is_empty() {
                queue.write_buffer(&buffer, 0, bytes);
            }
            buffer
        };
        let params = upload(
            "edge mesh refit params",
            bytemuck::cast_slice(&params),
            wgpu::BufferUsages::UNIFORM,
        );
        let map = upload(
            "edge mesh refit sources",
            bytemuck::cast_slice(&sources.vertices),
            wgpu::BufferUsages::STORAGE,
        );
        let faces = upload(
            "edge mesh refit faces",
            bytemuck::cast_slice(&sources.faces),
            wgpu::BufferUsages::STORAGE,
        );
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("edge mesh refit"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: params.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: source.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: map.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: faces.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: gpu.vertex_buffer().as_entire_binding(),
                },
            ],
        });
        Ok(RefitBinding {
            pipeline: self.pipeline.clone(),
            bind_group,
            _buffers: [params, map, faces],
            groups,
        })
    }
}

impl RefitBinding {
    /// Records the refit: after whatever writes the positions, before the
    /// volumes are drawn (wgpu orders the passes of one encoder).
    pub fn record(&self, encoder: &mut wgpu::CommandEncoder) {
        if self.groups == 0 {
            return;
        }
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("edge mesh refit"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.dispatch_workgroups(self.groups, 1, 1);
    }
}
