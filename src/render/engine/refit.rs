//! A caster's pose refitted on the GPU from the engine's own position
//! buffer — the output of its compute skinning, say — so an animated
//! caster on the edge-mesh or compute path costs no CPU work per frame but
//! a dispatch: positions copied and face planes computed in `f32`
//! (`refit.wgsl`, `cs_refit`; the CPU twin is
//! [`crate::volume::edge_mesh::refit_plane`] and
//! [`crate::volume::edge_mesh::emulate_refit`]), written where each path
//! reads them (a [`GpuEdgeMesh`]'s vertices, a [`ComputeCaster`]'s planes
//! and positions).
//!
//! [`GpuRefit`] is the pipeline (one per device); a [`RefitBinding`] ties
//! one caster's upload to one position buffer, offset and stride (made
//! once, checked once) and records the dispatch each frame.

use crate::render::engine::compute::pass::{compute_layout, GROUP};
use crate::render::engine::compute::ComputeCaster;
use crate::render::engine::edge_mesh_pass::GpuEdgeMesh;
use crate::render::error::RenderError;
use crate::volume::edge_mesh::{EdgeMesh, RefitSources};
use crate::volume::per_mesh::caster::Caster;

/// The WGSL of the GPU refit (entry `cs_refit`).
pub const REFIT_WGSL: &str = include_str!("refit.wgsl");

/// The refit pipeline: one per device, for every caster.
///
/// ```no_run
/// # fn f(device: &wgpu::Device, queue: &wgpu::Queue, encoder: &mut wgpu::CommandEncoder,
/// #      caster: &shadow_volume::Caster, mesh: &shadow_volume::volume::edge_mesh::EdgeMesh,
/// #      skinned: &wgpu::Buffer) -> Result<(), shadow_volume::render::RenderError> {
/// use shadow_volume::render::{GpuEdgeMesh, GpuRefit};
/// let gpu = GpuEdgeMesh::new(device, queue, mesh)?;
/// let refit = GpuRefit::new(device)?;
/// // the engine's skinned vertices: 32 bytes each, the position first
/// let binding = refit.bind_edge_mesh(device, queue, mesh, caster, &gpu, skinned, 0, 32)?;
/// // every frame, after the skinning pass and before the volumes:
/// binding.record(encoder);
/// # Ok(()) }
/// ```
#[derive(Debug)]
pub struct GpuRefit {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    max_groups: u32,
}

/// One caster's refit: its upload bound to a position buffer. See
/// [`GpuRefit`].
#[derive(Debug)]
pub struct RefitBinding {
    pipeline: wgpu::ComputePipeline,
    bind_group: wgpu::BindGroup,
    /// The buffers the bind group holds, kept alive with it.
    _buffers: [wgpu::Buffer; 2],
    groups: u32,
}

/// Where each position and plane goes, in words of the target buffer.
struct Targets {
    /// `(input vertex, destination word)`.
    positions: Vec<[u32; 2]>,
    /// `(face, destination word)`.
    planes: Vec<[u32; 2]>,
    /// Per face, its three input vertices.
    faces: Vec<[u32; 3]>,
    /// The largest input vertex read.
    max_input: Option<u32>,
}

/// The position buffer's layout, checked: offset and stride in words.
fn layout_words(offset: u64, stride: u64) -> Result<(u32, u32), RenderError> {
    if !offset.is_multiple_of(4) || !stride.is_multiple_of(4) || stride < 12 {
        return Err(RenderError::InvalidFrame(format!(
            "positions at offset {offset}, stride {stride}: both must be multiples of 4, the stride at least 12"
        )));
    }
    match (u32::try_from(offset / 4), u32::try_from(stride / 4)) {
        (Ok(o), Ok(s)) => Ok((o, s)),
        _ => Err(RenderError::InvalidFrame(format!(
            "offset {offset} or stride {stride} is beyond 16 GiB"
        ))),
    }
}

impl GpuRefit {
    /// The pipeline.
    ///
    /// # Errors
    ///
    /// [`RenderError::Unsupported`] on a device without compute shaders
    /// and three storage buffers a stage.
    pub fn new(device: &wgpu::Device) -> Result<Self, RenderError> {
        let storage = |read_only| wgpu::BufferBindingType::Storage { read_only };
        let (layout, pipeline_layout) = compute_layout(
            device,
            "the GPU refit",
            &[
                wgpu::BufferBindingType::Uniform,
                storage(true),
                storage(true),
                storage(false),
            ],
        )?;
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("refit"),
            source: wgpu::ShaderSource::Wgsl(REFIT_WGSL.into()),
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
            max_groups: device.limits().max_compute_workgroups_per_dimension.max(1),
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
    /// vertices the mesh reads or not a storage buffer, `gpu` is not
    /// `mesh`'s upload or its buffer cannot be written by a shader, or
    /// `caster` is not the mesh's; [`RenderError::ExceedsLimit`] when the
    /// mesh needs more workgroups than the device dispatches at once.
    #[allow(clippy::too_many_arguments)]
    pub fn bind_edge_mesh(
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
        if gpu.vertex_count() != mesh.vertices.len() {
            return Err(RenderError::InvalidFrame(format!(
                "the GPU edge mesh has {} vertices, the mesh {}",
                gpu.vertex_count(),
                mesh.vertices.len()
            )));
        }
        if !gpu.writable() {
            return Err(RenderError::InvalidFrame(
                "this edge mesh's vertex buffer cannot be written by a shader (the device has no storage buffers)".into(),
            ));
        }
        let sources = RefitSources::new(mesh, caster)
            .map_err(|e| RenderError::InvalidFrame(e.to_string()))?;
        // 8 words a vertex: the position at 0, the plane at 4
        let targets = Targets {
            positions: (0u32..)
                .zip(&sources.vertices)
                .map(|(k, v)| [v[0], 8 * k])
                .collect(),
            planes: (0u32..)
                .zip(&sources.vertices)
                .filter(|(_, v)| (v[1] as usize) < sources.faces.len())
                .map(|(k, v)| [v[1], 8 * k + 4])
                .collect(),
            faces: sources.faces,
            max_input: sources.max_input,
        };
        self.bind(
            device,
            queue,
            targets,
            gpu.vertex_buffer(),
            source,
            offset,
            stride,
        )
    }

    /// Binds `gpu` (the compute-path upload of `caster`) to the positions
    /// in `source`, laid out as for [`GpuRefit::bind_edge_mesh`]: each
    /// frame's dispatch rewrites the upload's planes and positions, which
    /// [`crate::render::ComputeVolumePass`] then reads.
    ///
    /// # Errors
    ///
    /// As [`GpuRefit::bind_edge_mesh`]; `gpu` must be `caster`'s upload.
    #[allow(clippy::too_many_arguments)]
    pub fn bind_compute(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        caster: &Caster,
        gpu: &ComputeCaster,
        source: &wgpu::Buffer,
        offset: u64,
        stride: u64,
    ) -> Result<RefitBinding, RenderError> {
        let adj = caster.adjacency();
        if adj.face_count() != gpu.face_count()
            || adj.positions().len() != gpu.welded_vertex_count()
        {
            return Err(RenderError::InvalidFrame(format!(
                "the caster has {} faces and {} vertices; the upload {} and {}",
                adj.face_count(),
                adj.positions().len(),
                gpu.face_count(),
                gpu.welded_vertex_count()
            )));
        }
        let first = first_inputs(caster);
        let (planes_at, positions_at) = gpu.pose_words();
        let faces: Vec<[u32; 3]> = adj
            .triangles()
            .iter()
            .map(|t| t.map(|w| first[w as usize]))
            .collect();
        let targets = Targets {
            positions: (0u32..)
                .zip(&first)
                .map(|(w, &i)| [i, positions_at + 3 * w])
                .collect(),
            // a face degenerate in the topology keeps its zero plane
            planes: (0u32..faces.len() as u32)
                .filter(|&f| !adj.is_degenerate(f as usize))
                .map(|f| [f, planes_at + 4 * f])
                .collect(),
            max_input: first.iter().copied().max(),
            faces,
        };
        self.bind(
            device,
            queue,
            targets,
            gpu.words_buffer(),
            source,
            offset,
            stride,
        )
    }

    /// The one binding: `targets` into `target` from `source`.
    #[allow(clippy::too_many_arguments)]
    fn bind(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        targets: Targets,
        target: &wgpu::Buffer,
        source: &wgpu::Buffer,
        offset: u64,
        stride: u64,
    ) -> Result<RefitBinding, RenderError> {
        let bad = |m: String| Err(RenderError::InvalidFrame(m));
        let (offset_words, stride_words) = layout_words(offset, stride)?;
        if !source.usage().contains(wgpu::BufferUsages::STORAGE) {
            return bad("the position buffer needs STORAGE usage".into());
        }
        if let Some(max) = targets.max_input {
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
        let too_many = || RenderError::ExceedsLimit("the refit needs more than u32 words".into());
        let count = |n: usize| u32::try_from(n).map_err(|_| too_many());
        let (positions, planes) = (
            count(targets.positions.len())?,
            count(targets.planes.len())?,
        );
        let groups = positions.max(planes).div_ceil(GROUP);
        if groups > self.max_groups {
            return Err(RenderError::ExceedsLimit(format!(
                "the refit of {} positions needs {groups} workgroups; this device dispatches {}",
                positions.max(planes),
                self.max_groups
            )));
        }
        let mut map: Vec<u32> = targets.positions.iter().flatten().copied().collect();
        let plane_base = count(map.len())?;
        map.extend(targets.planes.iter().flatten());
        let face_base = count(map.len())?;
        map.extend(targets.faces.iter().flatten());
        count(map.len())?;
        let params: [u32; 8] = [
            offset_words,
            stride_words,
            positions,
            planes,
            plane_base,
            face_base,
            0,
            0,
        ];
        let upload = |label: &str, bytes: &[u8], usage: wgpu::BufferUsages| {
            let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: (bytes.len() as u64).max(32),
                usage: usage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            if !bytes.is_empty() {
                queue.write_buffer(&buffer, 0, bytes);
            }
            buffer
        };
        let params = upload(
            "refit params",
            bytemuck::cast_slice(&params),
            wgpu::BufferUsages::UNIFORM,
        );
        let map = upload(
            "refit map",
            bytemuck::cast_slice(&map),
            wgpu::BufferUsages::STORAGE,
        );
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("refit"),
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
                    resource: target.as_entire_binding(),
                },
            ],
        });
        Ok(RefitBinding {
            pipeline: self.pipeline.clone(),
            bind_group,
            _buffers: [params, map],
            groups,
        })
    }
}

/// The first input vertex of each of `caster`'s welded vertices (what
/// [`Caster::set_positions`] keeps).
fn first_inputs(caster: &Caster) -> Vec<u32> {
    let adj = caster.adjacency();
    let mut first = vec![0u32; adj.vertex_count()];
    for (i, &w) in adj.weld().remap.iter().enumerate().rev() {
        if let Some(slot) = first.get_mut(w as usize) {
            *slot = i as u32;
        }
    }
    first
}

impl RefitBinding {
    /// Records the refit: after whatever writes the positions, before the
    /// volumes are built or drawn (wgpu orders the passes of one encoder).
    pub fn record(&self, encoder: &mut wgpu::CommandEncoder) {
        if self.groups == 0 {
            return;
        }
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("refit"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.dispatch_workgroups(self.groups, 1, 1);
    }
}
