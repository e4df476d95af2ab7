//! A frame whose volumes are built on the GPU: [`Renderer::render_gpu`]
//! draws, for each light, the CPU volumes of the [`Frame`] and the
//! [`GpuVolumeDraw`]s given beside it (edge meshes extruded by
//! [`crate::render::EXTRUDE_WGSL`], or casters run through the compute path),
//! through the same stencil pass. Each caster and edge mesh is uploaded
//! once for the whole frame and serves every light.

use std::collections::HashMap;

use crate::light::Light;
use crate::render::engine::compute::{
    ComputeCapacity, ComputeCaster, ComputeVolumePass, ComputeVolumes,
};
use crate::render::engine::edge_mesh_pass::{EdgeMeshPass, GpuEdgeMesh, VolumeLight};
use crate::render::engine::stencil::{ShadowVolumePass, VolumeCamera};
use crate::render::error::RenderError;
use crate::render::renderer::device::Renderer;
use crate::render::renderer::frame::{Frame, FrameOutput};
use crate::vocabulary::Method;
use crate::vocabulary::Scheme;
use crate::volume::edge_mesh::EdgeMesh;
use crate::volume::per_mesh::caster::Caster;

/// Where a volume is built: on the CPU ([`VolumeBuilder`](crate::VolumeBuilder),
/// uploaded per light), by the vertex shader from a static edge mesh, or
/// by the compute path.
///
/// ```
/// use shadow_volume::render::VolumePath;
/// assert_eq!(VolumePath::parse("compute"), Some(VolumePath::Compute));
/// assert_eq!(VolumePath::Gpu.name(), "gpu");
/// assert_eq!(VolumePath::default(), VolumePath::Cpu);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum VolumePath {
    /// The CPU builder.
    #[default]
    Cpu,
    /// Vertex-shader extrusion of the static edge mesh.
    Gpu,
    /// The compute path.
    Compute,
}

impl VolumePath {
    /// Every path, in CLI order.
    pub const ALL: [Self; 3] = [Self::Cpu, Self::Gpu, Self::Compute];

    /// The name used by the CLI and JSON: `cpu`, `gpu`, `compute`.
    ///
    /// See [`VolumePath`] for an example.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Cpu => "cpu",
            Self::Gpu => "gpu",
            Self::Compute => "compute",
        }
    }

    /// Parses a name of [`VolumePath::name`] (ASCII case ignored).
    ///
    /// See [`VolumePath`] for an example.
    #[must_use]
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(name.trim()))
    }
}

/// One volume of a light built on the GPU.
///
/// See [`Renderer::render_gpu`] for an example.
#[derive(Debug, Clone, Copy)]
pub enum GpuVolumeDraw<'a> {
    /// A static edge mesh, extruded by the vertex shader.
    EdgeMesh {
        /// The mesh (uploaded once per frame however many lights use it).
        mesh: &'a EdgeMesh,
        /// How it is counted.
        method: Method,
    },
    /// A caster run through the compute path (with the worst-case
    /// [`ComputeCapacity`], so it cannot overflow).
    Compute {
        /// The caster (uploaded once per frame).
        caster: &'a Caster,
        /// The scheme (`Auto`: by the caster's topology).
        scheme: Scheme,
        /// How it is counted.
        method: Method,
    },
}

/// Per light of a frame, its GPU-built volumes (`lights[l]` for
/// `frame.lights[l]`; missing entries: none).
///
/// See [`Renderer::render_gpu`] for an example.
#[derive(Debug, Clone, Copy, Default)]
pub struct GpuFrameVolumes<'a> {
    /// One list per light.
    pub lights: &'a [Vec<GpuVolumeDraw<'a>>],
}

/// One light's GPU volume, uploaded.
enum Prepared {
    EdgeMesh {
        mesh: usize,
        light: VolumeLight,
        method: Method,
    },
    Compute {
        caster: usize,
        volumes: Box<ComputeVolumes>,
        light: Light,
        scheme: Scheme,
        method: Method,
    },
}

/// Everything a frame's GPU volumes need on the device.
pub(in crate::render) struct GpuFrame {
    extrude: Option<EdgeMeshPass>,
    compute: Option<ComputeVolumePass>,
    meshes: Vec<GpuEdgeMesh>,
    casters: Vec<ComputeCaster>,
    lights: Vec<Vec<Prepared>>,
}

impl GpuFrame {
    fn new(
        renderer: &Renderer,
        frame: &Frame<'_>,
        gpu: &GpuFrameVolumes<'_>,
    ) -> Result<Self, RenderError> {
        let (device, queue) = (&renderer.device, &renderer.queue);
        let mut out = Self {
            extrude: None,
            compute: None,
            meshes: Vec::new(),
            casters: Vec::new(),
            lights: Vec::new(),
        };
        let mut mesh_ids: HashMap<*const EdgeMesh, usize> = HashMap::new();
        let mut caster_ids: HashMap<*const Caster, usize> = HashMap::new();
        for (l, light) in frame.lights.iter().enumerate() {
            let v = light.light;
            let light = if v.w == 0.0 {
                Light::directional(v.truncate())
            } else {
                Light::point(v.truncate() / v.w)
            }
            .map_err(|e| RenderError::InvalidFrame(format!("light {l}: {e}")))?;
            let mut prepared = Vec::new();
            for draw in gpu.lights.get(l).map_or(&[][..], |d| &d[..]) {
                match *draw {
                    GpuVolumeDraw::EdgeMesh {
                        method: Method::None,
                        ..
                    }
                    | GpuVolumeDraw::Compute {
                        method: Method::None,
                        ..
                    } => {}
                    GpuVolumeDraw::EdgeMesh { mesh, method } => {
                        if out.extrude.is_none() {
                            out.extrude = Some(EdgeMeshPass::new(device, &renderer.volume_pass));
                        }
                        let id = match mesh_ids.get(&(mesh as *const EdgeMesh)) {
                            Some(&id) => id,
                            None => {
                                out.meshes.push(GpuEdgeMesh::new(device, queue, mesh)?);
                                mesh_ids.insert(mesh, out.meshes.len() - 1);
                                out.meshes.len() - 1
                            }
                        };
                        let extrude = out
                            .extrude
                            .as_ref()
                            .ok_or_else(|| RenderError::Device("no extrusion pipelines".into()))?;
                        let gpu_light = extrude.light(device);
                        gpu_light.set(queue, light);
                        prepared.push(Prepared::EdgeMesh {
                            mesh: id,
                            light: gpu_light,
                            method,
                        });
                    }
                    GpuVolumeDraw::Compute {
                        caster,
                        scheme,
                        method,
                    } => {
                        if out.compute.is_none() {
                            out.compute = Some(ComputeVolumePass::new(device, renderer.downlevel)?);
                        }
                        let id = match caster_ids.get(&(caster as *const Caster)) {
                            Some(&id) => id,
                            None => {
                                out.casters.push(ComputeCaster::new(device, queue, caster)?);
                                caster_ids.insert(caster, out.casters.len() - 1);
                                out.casters.len() - 1
                            }
                        };
                        let pass = out
                            .compute
                            .as_ref()
                            .ok_or_else(|| RenderError::Device("no compute pipelines".into()))?;
                        let capacity = ComputeCapacity::worst_case(caster.adjacency().face_count());
                        let volumes =
                            ComputeVolumes::new(device, pass, &out.casters[id], capacity)?;
                        prepared.push(Prepared::Compute {
                            caster: id,
                            volumes: Box::new(volumes),
                            light,
                            scheme,
                            method,
                        });
                    }
                }
            }
            out.lights.push(prepared);
        }
        Ok(out)
    }

    /// Light `l`'s compute dispatches, before its stencil pass.
    pub(in crate::render) fn record_compute(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        queue: &wgpu::Queue,
        l: usize,
    ) {
        let Some(pass) = &self.compute else { return };
        for p in self.lights.get(l).into_iter().flatten() {
            if let Prepared::Compute {
                caster,
                volumes,
                light,
                scheme,
                method,
            } = p
            {
                // bound to their own caster upload (GpuFrame::new): cannot fail
                let _ = pass.record(
                    encoder,
                    queue,
                    &self.casters[*caster],
                    volumes,
                    *light,
                    *scheme,
                    *method,
                );
            }
        }
    }

    /// Light `l`'s GPU volumes into its stencil pass.
    pub(in crate::render) fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        volume_pass: &ShadowVolumePass,
        camera: &VolumeCamera,
        l: usize,
    ) {
        for p in self.lights.get(l).into_iter().flatten() {
            match p {
                Prepared::EdgeMesh {
                    mesh,
                    light,
                    method,
                } => {
                    if let Some(extrude) = &self.extrude {
                        extrude.draw(pass, camera, light, &self.meshes[*mesh], *method);
                    }
                }
                Prepared::Compute {
                    volumes, method, ..
                } => volumes.draw(pass, volume_pass, camera, *method),
            }
        }
    }

    /// Every compute volume drew whole (read back after the frame).
    fn check(&self, renderer: &Renderer) -> Result<(), RenderError> {
        for p in self.lights.iter().flatten() {
            if let Prepared::Compute { volumes, .. } = p {
                volumes
                    .read_counts(&renderer.device, &renderer.queue)?
                    .check(volumes.capacity())?;
            }
        }
        Ok(())
    }
}

impl Renderer {
    /// [`Renderer::render`] with, per light, volumes built on the GPU
    /// besides the frame's own: edge meshes extruded by the vertex shader
    /// or casters run through the compute path, counted in the same
    /// stencil pass. Uploads each mesh and caster once for the frame.
    ///
    /// # Errors
    ///
    /// As [`Renderer::render`]; [`RenderError::Unsupported`] when a
    /// compute volume is asked of an adapter without compute shaders (GL
    /// drivers may lack them); [`RenderError::ComputeOverflow`] never with
    /// the worst-case capacity used here, but checked.
    ///
    /// ```no_run
    /// use glam::{Mat4, Vec3};
    /// use shadow_volume::{Method, render::{Frame, FrameLight, GpuFrameVolumes, GpuVolumeDraw, Renderer}};
    /// use shadow_volume::{mesh::shapes, Caster, Light, Scheme};
    /// let caster = Caster::new(&shapes::cube(Vec3::new(-0.5, -0.5, 1.0), Vec3::new(0.5, 0.5, 2.0)));
    /// let light = Light::point(Vec3::new(0.0, 0.0, 6.0))?;
    /// let scene: Vec<[f32; 3]> = caster.adjacency().positions().iter().map(|p| p.to_array()).collect();
    /// let indices: Vec<u32> = caster.adjacency().triangles().iter().flatten().copied().collect();
    /// let lights = [FrameLight { light: light.homogeneous(), color: [0.8; 3], volumes: &[], shadow_map: None, spot: None, scissor: None }];
    /// let frame = Frame {
    ///     width: 64,
    ///     height: 48,
    ///     view_proj: Mat4::perspective_infinite_reverse_rh(1.0, 4.0 / 3.0, 0.1)
    ///         * Mat4::look_at_rh(Vec3::new(4.0, -5.0, 4.0), Vec3::ZERO, Vec3::Z),
    ///     scene_positions: &scene,
    ///     scene_indices: &indices,
    ///     ambient: [0.1; 3],
    ///     lights: &lights,
    /// };
    /// let gpu = [vec![GpuVolumeDraw::Compute { caster: &caster, scheme: Scheme::Auto, method: Method::ZFail }]];
    /// let out = Renderer::new()?.render_gpu(&frame, &GpuFrameVolumes { lights: &gpu })?;
    /// assert_eq!(out.stencil.len(), 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn render_gpu(
        &self,
        frame: &Frame<'_>,
        gpu: &GpuFrameVolumes<'_>,
    ) -> Result<FrameOutput, RenderError> {
        frame.validate()?;
        self.check_lost()?;
        let prepared = GpuFrame::new(self, frame, gpu)?;
        let out = self.render_with(frame, Some(&prepared))?;
        prepared.check(self)?;
        Ok(out)
    }

    /// Whether this adapter runs the compute path ([`ComputeVolumePass`]).
    ///
    /// ```no_run
    /// let r = shadow_volume::render::Renderer::new()?;
    /// println!("compute path: {}", r.supports_compute());
    /// # Ok::<(), shadow_volume::render::RenderError>(())
    /// ```
    #[must_use]
    pub fn supports_compute(&self) -> bool {
        ComputeVolumePass::new(&self.device, self.downlevel).is_ok()
    }

    /// The device (to upload [`ComputeCaster`]s, [`GpuEdgeMesh`]es, or
    /// record one's own passes).
    ///
    /// ```no_run
    /// let r = shadow_volume::render::Renderer::new()?;
    /// let _ = r.device().limits();
    /// # Ok::<(), shadow_volume::render::RenderError>(())
    /// ```
    #[must_use]
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The queue.
    ///
    /// ```no_run
    /// let r = shadow_volume::render::Renderer::new()?;
    /// r.queue().submit([]);
    /// # Ok::<(), shadow_volume::render::RenderError>(())
    /// ```
    #[must_use]
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// The adapter's downlevel flags (what [`ComputeVolumePass::new`]
    /// needs).
    ///
    /// ```no_run
    /// let r = shadow_volume::render::Renderer::new()?;
    /// let _ = r.downlevel_flags().contains(wgpu::DownlevelFlags::COMPUTE_SHADERS);
    /// # Ok::<(), shadow_volume::render::RenderError>(())
    /// ```
    #[must_use]
    pub fn downlevel_flags(&self) -> wgpu::DownlevelFlags {
        self.downlevel
    }

    /// The stencil pass the renderer draws its volumes with (for
    /// [`EdgeMeshPass::new`] and [`ComputeVolumes::draw`]).
    ///
    /// ```no_run
    /// let r = shadow_volume::render::Renderer::new()?;
    /// let _ = r.volume_pass().config();
    /// # Ok::<(), shadow_volume::render::RenderError>(())
    /// ```
    #[must_use]
    pub fn volume_pass(&self) -> &ShadowVolumePass {
        &self.volume_pass
    }
}
