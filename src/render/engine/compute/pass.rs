//! The compute pipelines and, per light, their output: facing, edges and
//! caps dispatched into [`ComputeVolumes`], drawn indirectly, read back for
//! tests and statistics.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

use super::sizes::{
    ComputeCapacity, ComputeCounts, COMPUTE_COUNTERS_SIZE, COMPUTE_PARAMS_SIZE,
    STATUS_LIGHT_AT_VERTEX, STATUS_OVERFLOW,
};
use super::upload::ComputeCaster;
use crate::light::Light;
use crate::placement::Placement;
use crate::render::engine::models::VolumeModels;
use crate::render::engine::stencil::{ShadowVolumePass, VolumeCamera};
use crate::render::error::RenderError;
use crate::render::gpu_common::{GPU_TIMEOUT, MAX_EXTRA_POLLS};
use crate::vocabulary::Method;
use crate::vocabulary::Scheme;
use crate::volume::per_light::sink::VolumeBuffers;

/// The compute shaders: entry points `cs_facing`, `cs_edges`, `cs_caps`
/// (64 threads a group) and `cs_finish` (one thread); group 0 as the
/// file's header says (binding 0 the [`COMPUTE_PARAMS_SIZE`]-byte
/// parameters, 1 the caster's words, 2 facing, 3 the output vertices, 4
/// the [`COMPUTE_COUNTERS_SIZE`]-byte counters whose first 64 bytes are
/// four `DrawIndirectArgs`).
///
/// ```
/// let w = shadow_volume::render::COMPUTE_WGSL;
/// assert!(w.contains("fn cs_facing") && w.contains("fn cs_edges") && w.contains("atomicAdd"));
/// ```
pub const COMPUTE_WGSL: &str = include_str!("compute.wgsl");

/// Threads per workgroup of the per-face and per-edge passes.
pub(in crate::render) const GROUP: u32 = 64;

/// The compute pipelines, built once per device.
///
/// The compute path of GPU-built volumes: the caster uploaded once
/// ([`ComputeCaster`]: planes, triangles, welded positions, the edges'
/// face pairs and the non-manifold lists), and per light three dispatches
/// of [`COMPUTE_WGSL`] — the facing of every face, the side quads of every
/// edge with their multiplicity, the caps — appending triangles with
/// atomic counters, then one thread that lays the counts out as
/// [`wgpu::util::DrawIndirectArgs`]; the stencil pass draws them with
/// `draw_indirect` ([`ComputeVolumes::draw`]). Raster work is proportional
/// to the silhouette, not to the mesh.
///
/// Beyond the classic technique of Everitt and Kilgard (2002) and the
/// edge-quad meshes of McGuire and Hughes ("Hardware-Determined Feature
/// Edges", NPAR 2004): the silhouette rule with multiplicity is Aldridge
/// and Woods (2004) and Stich, Wächter and Keller (GPU Gems 3 ch. 11), as
/// on the CPU (`silhouette`), with the same `f32` facing
/// formula (`Precision::Fast`), the same quad orientation and diagonal
/// (`volume::extrude`) and the same caps
/// (`caps`): read back ([`ComputeVolumes::read_volume`], a [`crate::volume::VolumeBuffers`])
/// the triangles are those of the CPU build with `Fast` facing, in another
/// order.
///
/// **Capacity.** The output regions hold what [`ComputeCapacity`] says;
/// [`ComputeCapacity::worst_case`] is a proven bound (every edge gets at
/// most one quad per face on it, so at most `6F` side triangles; at most
/// `F` triangles in each cap), so nothing can overflow it. A smaller
/// capacity saves memory; a light that needs more draws *nothing* (the
/// finishing thread zeroes every count) and says so in its
/// [`ComputeCounts`] ([`ComputeCounts::check`] makes it a
/// [`RenderError::ComputeOverflow`]) — never a partial volume.
///
/// ```no_run
/// # fn frame(adapter: &wgpu::Adapter, device: &wgpu::Device, queue: &wgpu::Queue,
/// #          depth: &wgpu::TextureView, caster: &shadow_volume::Caster,
/// #          light: shadow_volume::Light)
/// # -> Result<(), shadow_volume::render::RenderError> {
/// use shadow_volume::render::{ComputeCapacity, ComputeCaster, ComputeVolumePass, ComputeVolumes,
///     ShadowVolumePass, VolumePassConfig};
/// use shadow_volume::{Method, Scheme};
/// let config = VolumePassConfig::for_device(device, wgpu::TextureFormat::Depth24PlusStencil8, 1);
/// let stencil = ShadowVolumePass::new(device, &config)?; // once
/// let compute = ComputeVolumePass::new(device, adapter.get_downlevel_capabilities().flags)?; // once
/// let camera = stencil.camera(device);
/// let gpu_caster = ComputeCaster::new(device, queue, caster)?; // once per mesh
/// let capacity = ComputeCapacity::worst_case(caster.adjacency().face_count());
/// let volumes = ComputeVolumes::new(device, &compute, &gpu_caster, capacity)?; // once per light
/// // per frame and light:
/// let mut encoder = device.create_command_encoder(&Default::default());
/// compute.record(&mut encoder, queue, &gpu_caster, &volumes, light, Scheme::Auto, Method::ZFail)?;
/// {
///     let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
///         label: None,
///         color_attachments: &[],
///         depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
///             view: depth,
///             depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store }),
///             stencil_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(0), store: wgpu::StoreOp::Store }),
///         }),
///         timestamp_writes: None,
///         occlusion_query_set: None,
///         multiview_mask: None,
///     });
///     volumes.draw(&mut pass, &stencil, &camera, Method::ZFail);
/// }
/// queue.submit([encoder.finish()]);
/// # Ok(()) }
/// ```
#[derive(Debug)]
pub struct ComputeVolumePass {
    pub(super) layout: wgpu::BindGroupLayout,
    facing: wgpu::ComputePipeline,
    edges: wgpu::ComputePipeline,
    caps: wgpu::ComputePipeline,
    finish: wgpu::ComputePipeline,
    max_groups: u32,
}

impl ComputeVolumePass {
    /// Builds the pipelines; `downlevel` is the adapter's
    /// (`Adapter::get_downlevel_capabilities().flags`).
    ///
    /// # Errors
    ///
    /// [`RenderError::Unsupported`] where the adapter has no compute
    /// shaders or indirect draws, or fewer than 4 storage buffers a stage
    /// (e.g. some GLES drivers).
    ///
    /// See [`ComputeVolumePass`] for an example.
    pub fn new(
        device: &wgpu::Device,
        downlevel: wgpu::DownlevelFlags,
    ) -> Result<Self, RenderError> {
        let needs =
            wgpu::DownlevelFlags::COMPUTE_SHADERS | wgpu::DownlevelFlags::INDIRECT_EXECUTION;
        let limits = device.limits();
        if !downlevel.contains(needs) {
            return Err(RenderError::Unsupported(format!(
                "the compute path needs compute shaders and indirect draws; this adapter lacks {:?}",
                needs - downlevel
            )));
        }
        let storage = |read_only| wgpu::BufferBindingType::Storage { read_only };
        let (layout, pipeline_layout) = compute_layout(
            device,
            "shadow volume compute",
            &[
                wgpu::BufferBindingType::Uniform,
                storage(true),
                storage(false),
                storage(false),
                storage(false),
            ],
        )?;
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shadow volume compute"),
            source: wgpu::ShaderSource::Wgsl(COMPUTE_WGSL.into()),
        });
        let pipeline = |name: &str| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(name),
                layout: Some(&pipeline_layout),
                module: &shader,
                entry_point: Some(name),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                cache: None,
            })
        };
        Ok(Self {
            facing: pipeline("cs_facing"),
            edges: pipeline("cs_edges"),
            caps: pipeline("cs_caps"),
            finish: pipeline("cs_finish"),
            layout,
            max_groups: limits.max_compute_workgroups_per_dimension.max(1),
        })
    }

    /// Records one light's dispatches into `encoder` (and writes its
    /// parameters for the next submission): clears `volumes`' counters,
    /// computes the facing, the sides and — where `method` draws them —
    /// the caps. `scheme` `Auto` is resolved by the caster's topology
    /// ([`Caster::resolve`](crate::Caster::resolve)); unlike the CPU build it does not turn robust
    /// for a point light on the surface — pass `Robust` for that.
    /// [`Method::None`] records nothing.
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] when `volumes` were made for another
    /// caster upload (nothing is recorded).
    ///
    /// See [`ComputeVolumePass`] for an example.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        queue: &wgpu::Queue,
        caster: &ComputeCaster,
        volumes: &ComputeVolumes,
        light: Light,
        scheme: Scheme,
        method: Method,
    ) -> Result<(), RenderError> {
        self.record_placed(
            encoder,
            queue,
            (caster, volumes),
            &Placement::IDENTITY,
            light,
            scheme,
            method,
        )
    }

    /// [`ComputeVolumePass::record`] for a caster drawn with a model
    /// matrix: `light` is given in the frame the matrix maps to and brought
    /// into model space in `f64` ([`Placement::light_in_model`]); the
    /// volume is built there and [`ComputeVolumes::draw`] draws it with the
    /// matrix (faces swapped where it mirrors).
    ///
    /// # Errors
    ///
    /// As [`ComputeVolumePass::record`], and [`RenderError::Light`] when
    /// the model-space light is unusable (nothing is recorded).
    #[allow(clippy::too_many_arguments)]
    pub fn record_placed(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        queue: &wgpu::Queue,
        (caster, volumes): (&ComputeCaster, &ComputeVolumes),
        placement: &Placement,
        light: Light,
        scheme: Scheme,
        method: Method,
    ) -> Result<(), RenderError> {
        let light = placement.light_in_model(light)?;
        if volumes.caster != caster.id {
            return Err(RenderError::WrongUpload(
                "these ComputeVolumes were made for another ComputeCaster".into(),
            ));
        }
        if method == Method::None {
            return Ok(());
        }
        let scheme = match scheme {
            Scheme::Auto => caster.resolved,
            s => s,
        };
        queue.write_buffer(
            &volumes.params,
            0,
            &params_bytes(caster, &volumes.capacity, light, scheme),
        );
        volumes.place(queue, placement);
        encoder.clear_buffer(&volumes.counters, 0, None);
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("shadow volume compute"),
            timestamp_writes: None,
        });
        pass.set_bind_group(0, &volumes.bind_group, &[]);
        let mut run = |pipeline: &wgpu::ComputePipeline, threads: u32| {
            if threads == 0 {
                return;
            }
            let groups = threads.div_ceil(GROUP);
            let x = groups.min(self.max_groups);
            pass.set_pipeline(pipeline);
            pass.dispatch_workgroups(x, groups.div_ceil(x), 1);
        };
        run(&self.facing, caster.faces);
        run(&self.edges, caster.pairs + caster.others);
        if method == Method::ZFail {
            run(&self.caps, caster.faces);
        }
        pass.set_pipeline(&self.finish);
        pass.dispatch_workgroups(1, 1, 1);
        Ok(())
    }
}

fn params_bytes(
    caster: &ComputeCaster,
    capacity: &ComputeCapacity,
    light: Light,
    scheme: Scheme,
) -> Vec<u8> {
    let l = light.homogeneous();
    let flags = u32::from(scheme == Scheme::Robust)
        | (u32::from(l.w == 0.0) << 1)
        | (u32::from(caster.rotated) << 2);
    let s = caster.sections;
    let caps = capacity.regions().map(|t| t.saturating_mul(3));
    let mut base = [0u32; 4];
    for k in 1..4 {
        base[k] = base[k - 1].saturating_add(caps[k - 1]);
    }
    let mut words: Vec<u32> = l.to_array().iter().map(|x| x.to_bits()).collect();
    words.extend_from_slice(&[caster.faces, caster.pairs, caster.others, flags]);
    words.extend_from_slice(&[s.plane, s.pos, s.tri, s.pair, s.other, s.entry, 0, 0]);
    words.extend_from_slice(&caps);
    words.extend_from_slice(&base);
    bytemuck::cast_slice(&words).to_vec()
}

/// One light's compute output: the parameters, the counters (four
/// `DrawIndirectArgs` first) and the output vertex buffer of
/// [`ComputeCapacity`] triangles, bound to one [`ComputeCaster`]. Reused
/// from frame to frame; one per light whose volume is in flight at once.
///
/// See [`ComputeVolumePass`] for an example.
#[derive(Debug)]
pub struct ComputeVolumes {
    pub(super) params: wgpu::Buffer,
    pub(super) counters: wgpu::Buffer,
    vertices: wgpu::Buffer,
    pub(super) bind_group: wgpu::BindGroup,
    pub(super) capacity: ComputeCapacity,
    /// The [`ComputeCaster`] it is bound to.
    pub(super) caster: u64,
    /// Slot 0: the model matrix of the last recorded light.
    models: VolumeModels,
    /// That matrix mirrors.
    mirrored: AtomicBool,
}

impl ComputeVolumes {
    /// Output buffers of `capacity` for `caster`.
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] when the output would exceed the
    /// device's buffer or storage-binding size, or `u32` vertices.
    ///
    /// See [`ComputeVolumePass`] for an example.
    pub fn new(
        device: &wgpu::Device,
        pass: &ComputeVolumePass,
        caster: &ComputeCaster,
        capacity: ComputeCapacity,
    ) -> Result<Self, RenderError> {
        let bytes = capacity.bytes().max(16);
        let limits = device.limits();
        let max = limits
            .max_buffer_size
            .min(limits.max_storage_buffer_binding_size);
        if bytes > max || bytes / 16 > u64::from(u32::MAX) {
            return Err(RenderError::ExceedsLimit(format!(
                "the compute output of {capacity:?} would take {bytes} bytes; this device allows {max}"
            )));
        }
        let usage = wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        let buffer = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let params = buffer(
            "compute parameters",
            COMPUTE_PARAMS_SIZE,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        let counters = buffer(
            "compute counters",
            COMPUTE_COUNTERS_SIZE,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::INDIRECT | usage,
        );
        let vertices = buffer(
            "compute volume vertices",
            bytes,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::VERTEX | usage,
        );
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow volume compute"),
            layout: &pass.layout,
            entries: &[
                (0, &params),
                (1, &caster.words),
                (2, &caster.facing),
                (3, &vertices),
                (4, &counters),
            ]
            .map(|(binding, b)| wgpu::BindGroupEntry {
                binding,
                resource: b.as_entire_binding(),
            }),
        });
        Ok(Self {
            params,
            counters,
            vertices,
            bind_group,
            capacity,
            caster: caster.id,
            models: VolumeModels::new(device),
            mirrored: AtomicBool::new(false),
        })
    }

    /// Writes `placement`'s matrix into slot 0 for the next submission.
    fn place(&self, queue: &wgpu::Queue, placement: &Placement) {
        self.models.write_slot(queue, 0, placement.draw_matrix());
        self.mirrored.store(placement.mirrored(), Ordering::Relaxed);
    }

    /// What the output holds.
    ///
    /// See [`ComputeVolumePass`] for an example.
    #[must_use]
    pub fn capacity(&self) -> &ComputeCapacity {
        &self.capacity
    }

    /// The output vertices (`vec4<f32>`, [`volume_vertex_layout`](crate::render::volume_vertex_layout)),
    /// for an engine's own pipelines.
    ///
    /// See [`ComputeVolumePass`] for an example.
    #[must_use]
    pub fn vertex_buffer(&self) -> &wgpu::Buffer {
        &self.vertices
    }

    /// The counters: `DrawIndirectArgs` of the sides at offset 0, the light
    /// cap at 16, the reversed light cap (opposite front face) at 32, the
    /// dark cap at 48, for `draw_indirect` on [`Self::vertex_buffer`].
    ///
    /// See [`ComputeVolumePass`] for an example.
    #[must_use]
    pub fn indirect_buffer(&self) -> &wgpu::Buffer {
        &self.counters
    }

    /// Draws the last recorded light's volume into a render pass begun with
    /// `volume_pass`'s depth-stencil attachment: the sides for z-pass;
    /// sides, light cap (with the cap depth bias), reversed light cap (the
    /// faces swapped, as `BatchDraw::reversed`) and dark cap for z-fail; nothing for
    /// [`Method::None`]. Record the dispatch
    /// ([`ComputeVolumePass::record`]) earlier in the same encoder.
    ///
    /// See [`ComputeVolumePass`] for an example.
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        volume_pass: &ShadowVolumePass,
        camera: &VolumeCamera,
        method: Method,
    ) {
        // (offset, reversed, light cap)
        let regions: &[(u64, bool, bool)] = match method {
            Method::None => return,
            Method::ZPass => &[(0, false, false)],
            Method::ZFail => &[
                (0, false, false),
                (16, false, true),
                (32, true, true),
                (48, false, false),
            ],
        };
        pass.set_bind_group(0, camera.bind_group(), &[]);
        let (models, offset) = self.models.bind(0);
        pass.set_bind_group(1, models, &[offset]);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        let mirrored = self.mirrored.load(Ordering::Relaxed);
        for &(offset, reversed, cap) in regions {
            if let Some(p) = volume_pass.pipeline(method, reversed != mirrored, cap) {
                pass.set_pipeline(p);
                pass.draw_indirect(&self.counters, offset);
            }
        }
    }

    /// Reads the counters of the last submitted dispatch (blocks).
    ///
    /// # Errors
    ///
    /// [`RenderError::Readback`] when mapping or waiting fails.
    ///
    /// ```no_run
    /// # fn f(device: &wgpu::Device, queue: &wgpu::Queue, v: &shadow_volume::render::ComputeVolumes)
    /// # -> Result<(), shadow_volume::render::RenderError> {
    /// let counts = v.read_counts(device, queue)?;
    /// counts.check(v.capacity())?; // overflow is an error, not a wrong volume
    /// # Ok(()) }
    /// ```
    pub fn read_counts(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<ComputeCounts, RenderError> {
        let bytes = read_buffer(device, queue, &self.counters, 0, COMPUTE_COUNTERS_SIZE)?;
        let w: &[u32] = bytemuck::cast_slice(&bytes);
        let status = w[20];
        Ok(ComputeCounts {
            side_triangles: w[16] / 3,
            light_cap_triangles: w[17] / 3,
            reversed_light_cap_triangles: w[18] / 3,
            dark_cap_triangles: w[19] / 3,
            overflow: status & STATUS_OVERFLOW != 0,
            light_at_vertex: status & STATUS_LIGHT_AT_VERTEX != 0,
        })
    }

    /// Reads the last submitted light's volume back as the CPU builder
    /// would have written it: vertices welded by their bits, sides, light
    /// cap (the reversed run entered `(a, c, b)`, as
    /// [`VolumeBuffers::reversed_light_cap`] says), dark cap. For tests and
    /// tools (blocks; copies the whole output).
    ///
    /// # Errors
    ///
    /// [`RenderError::Readback`]; [`ComputeCounts::check`]'s errors.
    ///
    /// ```no_run
    /// # fn f(device: &wgpu::Device, queue: &wgpu::Queue, v: &shadow_volume::render::ComputeVolumes)
    /// # -> Result<(), Box<dyn std::error::Error>> {
    /// let volume = v.read_volume(device, queue)?;
    /// assert!(shadow_volume::watertight::check_closed(&volume.positions, &volume.indices).is_watertight());
    /// # Ok(()) }
    /// ```
    pub fn read_volume(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<VolumeBuffers, RenderError> {
        let counts = self.read_counts(device, queue)?;
        counts.check(&self.capacity)?;
        let bytes = read_buffer(device, queue, &self.vertices, 0, self.vertices.size())?;
        let all: &[[f32; 4]] = bytemuck::cast_slice(&bytes);
        let caps = [
            self.capacity.side_triangles,
            self.capacity.light_cap_triangles,
            self.capacity.reversed_light_cap_triangles,
            self.capacity.dark_cap_triangles,
        ];
        let used = [
            counts.side_triangles,
            counts.light_cap_triangles,
            counts.reversed_light_cap_triangles,
            counts.dark_cap_triangles,
        ];
        let mut out = VolumeBuffers::default();
        let mut ids: HashMap<[u32; 4], u32> = HashMap::new();
        let mut base = 0usize;
        let mut starts = [0u32; 5];
        for k in 0..4 {
            starts[k] = out.indices.len() as u32;
            let region = &all[base..base + 3 * used[k] as usize];
            for t in region.chunks_exact(3) {
                let tri = if k == 2 {
                    [t[0], t[2], t[1]]
                } else {
                    [t[0], t[1], t[2]]
                };
                for p in tri {
                    let key = p.map(f32::to_bits);
                    let next = out.positions.len() as u32;
                    let id = *ids.entry(key).or_insert(next);
                    if id == next {
                        out.positions.push(p);
                    }
                    out.indices.push(id);
                }
            }
            base += 3 * caps[k] as usize;
        }
        starts[4] = out.indices.len() as u32;
        out.sides = starts[0]..starts[1];
        out.light_cap = starts[1]..starts[3];
        out.reversed_light_cap = starts[2]..starts[3];
        out.dark_cap = starts[3]..starts[4];
        Ok(out)
    }
}

/// Copies `size` bytes of `buffer` from `offset` into a mapped buffer and
/// returns them (blocks).
pub(super) fn read_buffer(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    buffer: &wgpu::Buffer,
    offset: u64,
    size: u64,
) -> Result<Vec<u8>, RenderError> {
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("compute readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("compute readback"),
    });
    encoder.copy_buffer_to_buffer(buffer, offset, &staging, 0, size);
    let submission = queue.submit([encoder.finish()]);
    let (sender, receiver) = mpsc::channel();
    staging.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = sender.send(r);
    });
    let mut submission = Some(submission);
    for _ in 0..MAX_EXTRA_POLLS {
        device
            .poll(wgpu::PollType::Wait {
                submission_index: submission.take(),
                timeout: Some(GPU_TIMEOUT),
            })
            .map_err(|e| RenderError::Readback(format!("waiting for the GPU: {e}")))?;
        match receiver.try_recv() {
            Ok(r) => {
                r.map_err(|e| RenderError::Readback(format!("mapping: {e}")))?;
                let bytes = staging
                    .get_mapped_range(..)
                    .map_err(|e| RenderError::Readback(format!("reading: {e}")))?
                    .to_vec();
                staging.unmap();
                return Ok(bytes);
            }
            Err(mpsc::TryRecvError::Empty) => std::thread::yield_now(),
            Err(mpsc::TryRecvError::Disconnected) => break,
        }
    }
    Err(RenderError::Readback(
        "the compute readback was never mapped".into(),
    ))
}

/// The bind group layout (group 0, compute stage, one buffer per entry of
/// `entries`, in binding order) and pipeline layout of a compute pass of
/// [`GROUP`] threads a workgroup, after checking the device can run it:
/// the one place the compute path and the GPU refit
/// ([`crate::render::GpuRefit`]) state what they need.
///
/// # Errors
///
/// [`RenderError::Unsupported`] when the device has fewer storage buffers
/// a stage than `entries` holds, or fewer than [`GROUP`] threads a
/// workgroup.
pub(in crate::render) fn compute_layout(
    device: &wgpu::Device,
    label: &str,
    entries: &[wgpu::BufferBindingType],
) -> Result<(wgpu::BindGroupLayout, wgpu::PipelineLayout), RenderError> {
    let limits = device.limits();
    let storage = entries
        .iter()
        .filter(|e| matches!(e, wgpu::BufferBindingType::Storage { .. }))
        .count() as u32;
    if limits.max_storage_buffers_per_shader_stage < storage
        || limits.max_compute_invocations_per_workgroup < GROUP
        || limits.max_compute_workgroup_size_x < GROUP
    {
        return Err(RenderError::Unsupported(format!(
            "{label} needs {storage} storage buffers and {GROUP} threads a workgroup; \
             this device allows {} and {}",
            limits.max_storage_buffers_per_shader_stage,
            limits.max_compute_invocations_per_workgroup
        )));
    }
    let layout_entries: Vec<wgpu::BindGroupLayoutEntry> = (0u32..)
        .zip(entries)
        .map(|(binding, &ty)| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        })
        .collect();
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &layout_entries,
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    Ok((layout, pipeline_layout))
}
