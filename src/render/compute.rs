//! The compute path of GPU-built volumes: the caster uploaded once
//! ([`ComputeCaster`]: planes, triangles, welded positions, the edges'
//! face pairs and the non-manifold lists), and per light three dispatches
//! of [`COMPUTE_WGSL`] — the facing of every face, the side quads of every
//! edge with their multiplicity, the caps — appending triangles with
//! atomic counters, then one thread that lays the counts out as
//! [`wgpu::util::DrawIndirectArgs`]; the stencil pass draws them with
//! `draw_indirect` ([`ComputeVolumes::draw`]). Raster work is proportional
//! to the silhouette, not to the mesh.
//!
//! Beyond the classic technique of Everitt and Kilgard (2002) and the
//! edge-quad meshes of McGuire and Hughes ("Hardware-Determined Feature
//! Edges", NPAR 2004): the silhouette rule with multiplicity is Aldridge
//! and Woods (2004) and Stich, Wächter and Keller (GPU Gems 3 ch. 11), as
//! on the CPU ([`crate::volume::silhouette`]), with the same `f32` facing
//! formula (`Precision::Fast`), the same quad orientation and diagonal
//! (`volume::extrude`) and the same caps
//! ([`crate::volume::caps`]): read back ([`ComputeVolumes::read_volume`], a [`crate::volume::sink::VolumeBuffers`])
//! the triangles are those of the CPU build with `Fast` facing, in another
//! order.
//!
//! **Capacity.** The output regions hold what [`ComputeCapacity`] says;
//! [`ComputeCapacity::worst_case`] is a proven bound (every edge gets at
//! most one quad per face on it, so at most `6F` side triangles; at most
//! `F` triangles in each cap), so nothing can overflow it. A smaller
//! capacity saves memory; a light that needs more draws *nothing* (the
//! finishing thread zeroes every count) and says so in its
//! [`ComputeCounts`] ([`ComputeCounts::check`] makes it a
//! [`RenderError::ComputeOverflow`]) — never a partial volume.
//!
//! ```no_run
//! # fn frame(adapter: &wgpu::Adapter, device: &wgpu::Device, queue: &wgpu::Queue,
//! #          depth: &wgpu::TextureView, caster: &shadow_volume::Caster,
//! #          light: shadow_volume::Light)
//! # -> Result<(), shadow_volume::render::RenderError> {
//! use shadow_volume::render::{ComputeCapacity, ComputeCaster, ComputeVolumePass, ComputeVolumes,
//!     ShadowVolumePass, VolumePassConfig};
//! use shadow_volume::{volume::Method, Scheme};
//! let config = VolumePassConfig::for_device(device, wgpu::TextureFormat::Depth24PlusStencil8, 1);
//! let stencil = ShadowVolumePass::new(device, &config)?; // once
//! let compute = ComputeVolumePass::new(device, adapter.get_downlevel_capabilities().flags)?; // once
//! let camera = stencil.camera(device);
//! let gpu_caster = ComputeCaster::new(device, queue, caster)?; // once per mesh
//! let capacity = ComputeCapacity::worst_case(caster.adjacency().face_count());
//! let volumes = ComputeVolumes::new(device, &compute, &gpu_caster, capacity)?; // once per light
//! // per frame and light:
//! let mut encoder = device.create_command_encoder(&Default::default());
//! compute.record(&mut encoder, queue, &gpu_caster, &volumes, light, Scheme::Auto, Method::ZFail)?;
//! {
//!     let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
//!         label: None,
//!         color_attachments: &[],
//!         depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
//!             view: depth,
//!             depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store }),
//!             stencil_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(0), store: wgpu::StoreOp::Store }),
//!         }),
//!         timestamp_writes: None,
//!         occlusion_query_set: None,
//!         multiview_mask: None,
//!     });
//!     volumes.draw(&mut pass, &stencil, &camera, Method::ZFail);
//! }
//! queue.submit([encoder.finish()]);
//! # Ok(()) }
//! ```

use super::depth_rules::provoking_last;
use super::error::RenderError;
use crate::light::Light;
use crate::volume::caster::Caster;
use crate::volume::method::Method;
use crate::volume::silhouette::Scheme;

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

/// Bytes of the compute parameters (group 0 binding 0).
///
/// ```
/// assert_eq!(shadow_volume::render::COMPUTE_PARAMS_SIZE, 96);
/// ```
pub const COMPUTE_PARAMS_SIZE: u64 = 96;

/// Bytes of the counters (group 0 binding 4): four `DrawIndirectArgs`
/// (sides, light cap, reversed light cap, dark cap; 16 bytes each), the
/// vertices each region asked for, a status word.
///
/// ```
/// assert_eq!(shadow_volume::render::COMPUTE_COUNTERS_SIZE, 96);
/// ```
pub const COMPUTE_COUNTERS_SIZE: u64 = 96;

/// Status bit: a region asked for more than its capacity.
pub(super) const STATUS_OVERFLOW: u32 = 1;
/// Status bit: a point light coincides with a vertex it extrudes.
pub(super) const STATUS_LIGHT_AT_VERTEX: u32 = 2;
/// Threads per workgroup of the per-face and per-edge passes.
const GROUP: u32 = 64;

/// How many triangles each output region of [`ComputeVolumes`] holds.
///
/// ```
/// use shadow_volume::render::ComputeCapacity;
/// let c = ComputeCapacity::worst_case(100);
/// assert_eq!((c.side_triangles, c.light_cap_triangles), (600, 100));
/// assert_eq!(c.bytes(), (600 + 300) * 3 * 16);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ComputeCapacity {
    /// Side triangles (two a quad; one for a directional light).
    pub side_triangles: u32,
    /// Light-cap triangles kept in their order.
    pub light_cap_triangles: u32,
    /// Light-cap triangles of faces behind the light (robust scheme),
    /// drawn with the opposite front face.
    pub reversed_light_cap_triangles: u32,
    /// Dark-cap triangles (point lights).
    pub dark_cap_triangles: u32,
}

impl ComputeCapacity {
    /// The bound nothing exceeds for a caster of `faces` faces: `6F` side
    /// triangles (an edge's multiplicity is at most the number of faces on
    /// it, and those number `3F` over all edges), `F` in each cap.
    /// Saturates at `u32::MAX` (then [`ComputeVolumes::new`] refuses it).
    ///
    /// See [`ComputeCapacity`] for an example.
    #[must_use]
    pub fn worst_case(faces: usize) -> Self {
        let f = u32::try_from(faces).unwrap_or(u32::MAX);
        Self {
            side_triangles: f.saturating_mul(6),
            light_cap_triangles: f,
            reversed_light_cap_triangles: f,
            dark_cap_triangles: f,
        }
    }

    /// Triangles per region: sides, light cap, reversed light cap, dark cap.
    #[must_use]
    fn regions(&self) -> [u32; 4] {
        [
            self.side_triangles,
            self.light_cap_triangles,
            self.reversed_light_cap_triangles,
            self.dark_cap_triangles,
        ]
    }

    /// Bytes of the output vertex buffer (16 a vertex, 3 a triangle).
    ///
    /// See [`ComputeCapacity`] for an example.
    #[must_use]
    pub fn bytes(&self) -> u64 {
        self.regions().iter().map(|&t| u64::from(t) * 48).sum()
    }
}

/// What one light's dispatch produced, read back
/// ([`ComputeVolumes::read_counts`]): the triangles each region asked for
/// (more than its capacity on overflow) and the status.
///
/// ```
/// use shadow_volume::render::{ComputeCapacity, ComputeCounts, RenderError};
/// let c = ComputeCounts { side_triangles: 700, light_cap_triangles: 0, reversed_light_cap_triangles: 0,
///     dark_cap_triangles: 0, overflow: true, light_at_vertex: false };
/// let e = c.check(&ComputeCapacity::worst_case(100)).unwrap_err();
/// assert!(matches!(e, RenderError::ComputeOverflow { requested: 700, capacity: 600, .. }));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ComputeCounts {
    /// Side triangles asked for.
    pub side_triangles: u32,
    /// Light-cap triangles asked for.
    pub light_cap_triangles: u32,
    /// Reversed light-cap triangles asked for.
    pub reversed_light_cap_triangles: u32,
    /// Dark-cap triangles asked for.
    pub dark_cap_triangles: u32,
    /// Some region did not fit: nothing was drawn.
    pub overflow: bool,
    /// A point light lies on a vertex it extrudes (the CPU build fails
    /// with `VolumeError::LightAtVertex`): nothing was drawn.
    pub light_at_vertex: bool,
}

impl ComputeCounts {
    fn regions(&self) -> [u32; 4] {
        [
            self.side_triangles,
            self.light_cap_triangles,
            self.reversed_light_cap_triangles,
            self.dark_cap_triangles,
        ]
    }

    /// `Ok` when the volume was drawn whole.
    ///
    /// # Errors
    ///
    /// [`RenderError::ComputeOverflow`] naming the first region over
    /// `capacity`; [`RenderError::InvalidFrame`] when the light lies on a
    /// vertex.
    ///
    /// See [`ComputeCounts`] for an example.
    pub fn check(&self, capacity: &ComputeCapacity) -> Result<(), RenderError> {
        const NAMES: [&str; 4] = ["sides", "light cap", "reversed light cap", "dark cap"];
        let over = self
            .regions()
            .into_iter()
            .zip(capacity.regions())
            .zip(NAMES);
        for ((requested, capacity), part) in over {
            if requested > capacity {
                return Err(RenderError::ComputeOverflow {
                    part,
                    requested,
                    capacity,
                });
            }
        }
        if self.overflow {
            return Err(RenderError::ComputeOverflow {
                part: "some region",
                requested: 0,
                capacity: 0,
            });
        }
        if self.light_at_vertex {
            return Err(RenderError::InvalidFrame(
                "the point light lies on a vertex of the caster; its volume is undefined".into(),
            ));
        }
        Ok(())
    }
}

/// Word offsets of the sections of the caster buffer.
#[derive(Debug, Clone, Copy, Default)]
struct Sections {
    plane: u32,
    pos: u32,
    tri: u32,
    pair: u32,
    other: u32,
    entry: u32,
}

/// A caster uploaded once for the compute path: one storage buffer of
/// `u32` words (planes, positions, triangles, two-face edges, other edges
/// and their entries; see [`COMPUTE_WGSL`]) and a facing buffer. Serves
/// every light; [`ComputeCaster::refit`] uploads a new pose.
///
/// See the [module docs](self) for an example.
#[derive(Debug)]
pub struct ComputeCaster {
    pub(super) words: wgpu::Buffer,
    pub(super) facing: wgpu::Buffer,
    sections: Sections,
    pub(super) faces: u32,
    pairs: u32,
    others: u32,
    vertices: usize,
    resolved: Scheme,
    /// The backend draws triangles rotated (`render::to_draw_order`): the
    /// shader writes them so.
    rotated: bool,
    /// Tells this upload apart from every other (see [`ComputeVolumes`]).
    pub(super) id: u64,
}

/// The next [`ComputeCaster`] id.
static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

fn push_f32(out: &mut Vec<u32>, v: &[f32]) {
    out.extend(v.iter().map(|x| x.to_bits()));
}

/// Planes and positions of `caster`'s current pose, as words.
fn pose_words(caster: &Caster, out: &mut Vec<u32>) {
    for p in caster.planes().planes() {
        push_f32(out, p);
    }
    for p in caster.adjacency().positions() {
        push_f32(out, &p.to_array());
    }
}

impl ComputeCaster {
    /// Uploads `caster` (its current pose).
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] when the words exceed the device's
    /// storage-binding or buffer size, or `u32` offsets.
    ///
    /// See the [module docs](self) for an example.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        caster: &Caster,
    ) -> Result<Self, RenderError> {
        let adj = caster.adjacency();
        let fans = caster.edge_faces();
        let too_big = || RenderError::InvalidFrame("the caster is too large for u32 words".into());
        let mut words = Vec::new();
        pose_words(caster, &mut words);
        let mut sections = Sections {
            pos: u32::try_from(4 * adj.face_count()).map_err(|_| too_big())?,
            ..Sections::default()
        };
        sections.tri = u32::try_from(words.len()).map_err(|_| too_big())?;
        words.extend(adj.triangles().iter().flatten());
        sections.pair = u32::try_from(words.len()).map_err(|_| too_big())?;
        for (p, &[u, v]) in fans.pairs().iter().zip(fans.pair_vertices()) {
            words.extend_from_slice(&[p[0], p[1], u, v]);
        }
        sections.other = u32::try_from(words.len()).map_err(|_| too_big())?;
        for (w, &[u, v]) in fans.offsets().windows(2).zip(fans.other_vertices()) {
            words.extend_from_slice(&[w[0], w[1], u, v]);
        }
        sections.entry = u32::try_from(words.len()).map_err(|_| too_big())?;
        words.extend_from_slice(fans.entries());
        words.push(0); // never empty
        u32::try_from(words.len()).map_err(|_| too_big())?;
        let bytes = words.len() as u64 * 4;
        check_size(device, "caster", bytes)?;
        let faces = adj.face_count() as u32;
        let words_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("compute caster"),
            size: bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(&words_buffer, 0, bytemuck::cast_slice(&words));
        let facing_bytes = (u64::from(faces) * 4).max(16);
        check_size(device, "facing", facing_bytes)?;
        let facing = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("compute facing"),
            size: facing_bytes,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        Ok(Self {
            words: words_buffer,
            facing,
            sections,
            faces,
            pairs: fans.pairs().len() as u32,
            others: fans.other_edges().len() as u32,
            vertices: adj.positions().len(),
            resolved: caster.resolve(Scheme::Auto),
            rotated: provoking_last(device.adapter_info().backend),
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        })
    }

    /// Uploads `caster`'s current pose (planes and positions; the topology
    /// is the one uploaded).
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] when `caster` has another face or
    /// vertex count than the uploaded one.
    ///
    /// ```no_run
    /// # fn f(device: &wgpu::Device, queue: &wgpu::Queue, caster: &mut shadow_volume::Caster,
    /// #      gpu: &shadow_volume::render::ComputeCaster, pose: &[glam::Vec3]) -> Result<(), Box<dyn std::error::Error>> {
    /// caster.set_positions(pose)?;
    /// gpu.refit(queue, caster)?;
    /// # Ok(()) }
    /// ```
    pub fn refit(&self, queue: &wgpu::Queue, caster: &Caster) -> Result<(), RenderError> {
        let adj = caster.adjacency();
        if adj.face_count() != self.faces as usize || adj.positions().len() != self.vertices {
            return Err(RenderError::InvalidFrame(format!(
                "refit with {} faces and {} vertices; the upload has {} and {}",
                adj.face_count(),
                adj.positions().len(),
                self.faces,
                self.vertices
            )));
        }
        let mut words = Vec::with_capacity(self.sections.tri as usize);
        pose_words(caster, &mut words);
        if !words.is_empty() {
            queue.write_buffer(&self.words, 0, bytemuck::cast_slice(&words));
        }
        Ok(())
    }

    /// Number of faces.
    ///
    /// ```no_run
    /// # fn f(gpu: &shadow_volume::render::ComputeCaster) { let _ = gpu.face_count(); }
    /// ```
    #[must_use]
    pub fn face_count(&self) -> usize {
        self.faces as usize
    }
}

fn check_size(device: &wgpu::Device, what: &str, bytes: u64) -> Result<(), RenderError> {
    let limits = device.limits();
    let max = limits
        .max_buffer_size
        .min(limits.max_storage_buffer_binding_size);
    if bytes > max {
        return Err(RenderError::InvalidFrame(format!(
            "the compute {what} buffer would take {bytes} bytes; this device allows {max}"
        )));
    }
    Ok(())
}

/// The compute pipelines, built once per device.
///
/// See the [module docs](self) for an example.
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
    /// See the [module docs](self) for an example.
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
        if limits.max_storage_buffers_per_shader_stage < 4
            || limits.max_compute_invocations_per_workgroup < GROUP
            || limits.max_compute_workgroup_size_x < GROUP
        {
            return Err(RenderError::Unsupported(format!(
                "the compute path needs 4 storage buffers and {GROUP} threads a workgroup; \
                 this device allows {} and {}",
                limits.max_storage_buffers_per_shader_stage,
                limits.max_compute_invocations_per_workgroup
            )));
        }
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shadow volume compute"),
            source: wgpu::ShaderSource::Wgsl(COMPUTE_WGSL.into()),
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
            label: Some("shadow volume compute"),
            entries: &[
                entry(0, wgpu::BufferBindingType::Uniform),
                entry(1, storage(true)),
                entry(2, storage(false)),
                entry(3, storage(false)),
                entry(4, storage(false)),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow volume compute"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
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
    /// ([`Caster::resolve`]); unlike the CPU build it does not turn robust
    /// for a point light on the surface — pass `Robust` for that.
    /// [`Method::None`] records nothing.
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] when `volumes` were made for another
    /// caster upload (nothing is recorded).
    ///
    /// See the [module docs](self) for an example.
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
        if volumes.caster != caster.id {
            return Err(RenderError::InvalidFrame(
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

pub use super::compute_volumes::ComputeVolumes;
