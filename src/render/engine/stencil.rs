//! The stencil pass of shadow volumes in an engine's own frame (Everitt
//! and Kilgard 2002); the walkthrough and the example are on
//! [`ShadowVolumePass`].

use glam::Mat4;
use wgpu::{FrontFace, TextureFormat};

use crate::render::engine::depth_rules::{per_sample, VOLUME_DEPTH_FRAGMENT_ENTRY};
use crate::render::engine::models::{model_layout, VolumeModels};
#[cfg(doc)]
use crate::render::engine::states::unshadowed_depth_stencil;
use crate::render::engine::states::{volume_depth_stencil, DepthConvention};
pub use crate::render::engine::volume_upload::GpuVolumes;
use crate::render::error::RenderError;
use crate::render::gpu_common;
use crate::vocabulary::Method;
use crate::volume::batch::BatchDraw;
#[cfg(doc)]
use crate::volume::batch::VolumeBatch;

/// The clip position every volume is drawn with, as a WGSL function
/// `shadow_volume_clip(view_proj, model, position) -> vec4<f32>`
/// (`view_proj * (model * position)`). Include it in the scene's depth
/// pass and compute the `@invariant` position with it, from the same
/// matrices ([`Placement::draw_matrix`](crate::Placement::draw_matrix)
/// and the camera's) and the same model-space `vec4`: light caps then get
/// the scene's depths bit for bit on every backend.
///
/// ```
/// assert!(shadow_volume::render::CLIP_WGSL.contains("view_proj * (model * position)"));
/// ```
pub const CLIP_WGSL: &str = include_str!("clip.wgsl");

/// The WGSL that draws volumes: entry point [`VOLUME_VERTEX_ENTRY`],
/// bind group 0 binding 0 the camera (one `mat4x4<f32>`, 64 bytes), bind
/// group 1 binding 0 the model matrix (one `mat4x4<f32>` at a dynamic
/// offset, [`VolumeModels`]), vertex buffer 0 `vec4<f32>` model-space
/// positions (`w = 0` at infinity), the clip position `@invariant` and
/// computed by [`CLIP_WGSL`]. No fragment stage is needed (stencil only),
/// except for light caps, drawn with the cap depth bias
/// ([`VOLUME_CAP_FRAGMENT_ENTRY`](crate::render::VOLUME_CAP_FRAGMENT_ENTRY)), and on GL, where
/// [`VOLUME_DEPTH_FRAGMENT_ENTRY`] writes the depth.
///
/// ```
/// assert!(shadow_volume::render::VOLUME_WGSL.contains("@invariant"));
/// ```
pub const VOLUME_WGSL: &str = concat!(
    include_str!("clip.wgsl"),
    include_str!("volume.wgsl"),
    include_str!("cap_depth.wgsl")
);

/// The vertex entry point of [`VOLUME_WGSL`].
pub const VOLUME_VERTEX_ENTRY: &str = "vs_volume";

/// Bytes of the camera uniform of [`VOLUME_WGSL`]: one column-major
/// `mat4x4<f32>` (`glam::Mat4::to_cols_array`).
pub const CAMERA_UNIFORM_SIZE: u64 = 64;

const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 1] = [wgpu::VertexAttribute {
    format: wgpu::VertexFormat::Float32x4,
    offset: 0,
    shader_location: 0,
}];

/// The vertex layout of volumes (and of a scene drawn with the same
/// shader): one `vec4<f32>` position at location 0, 16 bytes a vertex.
///
/// ```
/// assert_eq!(shadow_volume::render::volume_vertex_layout().array_stride, 16);
/// ```
#[must_use]
pub fn volume_vertex_layout() -> wgpu::VertexBufferLayout<'static> {
    wgpu::VertexBufferLayout {
        array_stride: 16,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &VERTEX_ATTRIBUTES,
    }
}

/// What the volume pipelines are built for: the engine's depth-stencil
/// format, sample count and depth convention, and whether to clamp depth
/// instead of clipping at the near plane (needs
/// `Features::DEPTH_CLIP_CONTROL`).
///
/// ```
/// use shadow_volume::render::{DepthConvention, VolumePassConfig};
/// let format = wgpu::TextureFormat::Depth24PlusStencil8;
/// let c = VolumePassConfig { depth_stencil_format: format, sample_count: 4, unclipped_depth: false,
///     fragment_depth: false, depth: DepthConvention::Standard };
/// assert_eq!(c.sample_count, 4);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VolumePassConfig {
    /// A format with a stencil aspect (e.g. `Depth24PlusStencil8`,
    /// `Depth32FloatStencil8`).
    pub depth_stencil_format: TextureFormat,
    /// The depth-stencil target's sample count (1 without MSAA). Above 1
    /// the volumes write their depths per sample (sample-rate shading,
    /// `DownlevelFlags::MULTISAMPLED_SHADING`), and on GL the scene's
    /// depth pass must interpolate its clip z and w per sample too
    /// (`@interpolate(perspective, sample)`; docs/engine-frame.md, "MSAA").
    pub sample_count: u32,
    /// Clamp depth instead of clipping (`unclipped_depth`).
    pub unclipped_depth: bool,
    /// Write each volume fragment's depth from the fragment shader
    /// ([`VOLUME_DEPTH_FRAGMENT_ENTRY`]), as wgpu's GL backend needs
    /// ([`fragment_depth`](crate::render::fragment_depth)); the scene's depth pass
    /// must then write `z / w` of its interpolated clip position too.
    pub fragment_depth: bool,
    /// Which end of the depth range is near ([`DepthConvention`]).
    pub depth: DepthConvention,
}

impl VolumePassConfig {
    /// The volume shader `wgsl` as these pipelines are built from it: as
    /// it is, or under MSAA with its fragment depths per sample
    /// (`depth_rules::per_sample`).
    pub(in crate::render) fn wgsl(&self, wgsl: &str) -> std::borrow::Cow<'static, str> {
        if self.sample_count > 1 {
            per_sample(wgsl).into()
        } else {
            wgsl.to_owned().into()
        }
    }

    /// For `device`: depth clamping where its features allow it, the
    /// fragment depth on GL, reverse-Z (set [`VolumePassConfig::depth`] for
    /// standard Z).
    ///
    /// ```no_run
    /// # fn f(device: &wgpu::Device) {
    /// let c = shadow_volume::render::VolumePassConfig::for_device(device, wgpu::TextureFormat::Depth24PlusStencil8, 1);
    /// # }
    /// ```
    #[must_use]
    pub fn for_device(
        device: &wgpu::Device,
        depth_stencil_format: TextureFormat,
        sample_count: u32,
    ) -> Self {
        Self {
            depth_stencil_format,
            sample_count,
            unclipped_depth: device
                .features()
                .contains(wgpu::Features::DEPTH_CLIP_CONTROL),
            fragment_depth: crate::render::fragment_depth(device.adapter_info().backend),
            depth: DepthConvention::ReverseZ,
        }
    }
}

/// The stencil pass of shadow volumes for one device and depth-stencil
/// format: six pipelines (z-pass, z-fail, each also with the faces
/// swapped for reversed triangles, and z-fail light caps with the cap
/// depth bias both ways) and the camera uniform.
///
/// Shadow volumes in an engine's own frame: the WGSL, the stencil and
/// depth states, pipelines built for the engine's device, depth-stencil
/// format and sample count, GPU buffers reused from frame to frame, and
/// one call that records the stencil pass into the engine's command
/// encoder against the engine's depth-stencil view.
///
/// Follows Everitt and Kilgard, "Practical and Robust Stenciled Shadow
/// Volumes for Hardware-Accelerated Rendering" (NVIDIA, 2002): two-sided
/// stencil with wrapping increments, z-pass (count where the depth test
/// passes: front +1, back −1) and z-fail (count where it fails: back +1,
/// front −1), an infinite far plane (volumes extrude to `w = 0`), depth
/// clamping where the adapter has it (`DEPTH_CLIP_CONTROL`, their
/// `NV_depth_clamp`). Reverse-Z throughout: the engine clears depth to 0
/// and draws its scene with `Greater`.
///
/// The frame of an engine that uses it, per light:
///
/// 1. its depth pre-pass (depth written, `Greater`; positions transformed
///    as [`VOLUME_WGSL`] says, so light caps match the scene bit for bit);
/// 2. [`ShadowVolumePass::record`]: clears the stencil to 0 and counts the
///    light's volumes ([`GpuVolumes`], uploaded from a
///    [`VolumeBatch`]);
/// 3. its lighting for that light with [`unshadowed_depth_stencil`]
///    (depth `Equal`, stencil `Equal` 0): lit where the stencil is 0.
///
/// The crate's own `Renderer` (feature `render`) draws its volumes through
/// this module: there is one way to draw them.
///
/// ```no_run
/// # fn frame(device: &wgpu::Device, queue: &wgpu::Queue, depth: &wgpu::TextureView,
/// #          encoder: &mut wgpu::CommandEncoder, batch: &shadow_volume::volume::VolumeBatch)
/// # -> Result<(), shadow_volume::render::RenderError> {
/// use shadow_volume::render::{GpuVolumes, ShadowVolumePass, VolumePassConfig};
/// let config = VolumePassConfig::for_device(device, wgpu::TextureFormat::Depth24PlusStencil8, 1);
/// let pass = ShadowVolumePass::new(device, &config)?; // once
/// let camera = pass.camera(device); // once per view
/// let mut volumes = GpuVolumes::new(device); // once per light; buffers grow, then are reused
/// // per frame and light:
/// camera.set_view_proj(queue, glam::Mat4::IDENTITY);
/// volumes.upload(device, queue, batch)?;
/// pass.record(encoder, depth, &camera, &volumes);
/// # Ok(()) }
/// ```
#[derive(Debug)]
pub struct ShadowVolumePass {
    camera_layout: wgpu::BindGroupLayout,
    /// The identity in every slot: the model of draws from the caller's
    /// own buffers ([`ShadowVolumePass::draw`]).
    identity: VolumeModels,
    /// `[z-pass, z-fail, z-pass reversed, z-fail reversed, z-fail cap,
    /// z-fail cap reversed]`.
    pipelines: VolumePipelines,
    config: VolumePassConfig,
}

impl ShadowVolumePass {
    /// Builds the pipelines for `config`.
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] when the format has no stencil
    /// aspect or the sample count is 0.
    ///
    /// See [`ShadowVolumePass`] for an example.
    pub fn new(device: &wgpu::Device, config: &VolumePassConfig) -> Result<Self, RenderError> {
        if !config.depth_stencil_format.has_stencil_aspect() {
            return Err(RenderError::Config(format!(
                "{:?} has no stencil aspect; shadow volumes count in the stencil buffer",
                config.depth_stencil_format
            )));
        }
        if config.sample_count == 0 {
            return Err(RenderError::Config("the sample count is 0".into()));
        }
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shadow volumes"),
            source: wgpu::ShaderSource::Wgsl(config.wgsl(VOLUME_WGSL)),
        });
        let layout = vertex_uniform_layout(device, "shadow volume camera", CAMERA_UNIFORM_SIZE);
        let models = model_layout(device);
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow volume layout"),
            bind_group_layouts: &[Some(&layout), Some(&models)],
            immediate_size: 0,
        });
        let pipelines = VolumePipelines::new(
            device,
            config,
            &pipeline_layout,
            (&shader, VOLUME_VERTEX_ENTRY),
            volume_vertex_layout(),
            "shadow volumes",
        );
        Ok(Self {
            camera_layout: layout,
            identity: VolumeModels::new(device),
            pipelines,
            config: *config,
        })
    }

    /// The pipeline of `method` (faces swapped where `reversed`); `None`
    /// for [`Method::None`].
    pub(in crate::render) fn pipeline(
        &self,
        method: Method,
        reversed: bool,
        light_cap: bool,
    ) -> Option<&wgpu::RenderPipeline> {
        self.pipelines.get(method, reversed, light_cap)
    }

    /// The camera's bind group layout (group 0 of every volume pipeline).
    pub(in crate::render) fn camera_layout(&self) -> &wgpu::BindGroupLayout {
        &self.camera_layout
    }

    /// What the pipelines were built for.
    ///
    /// See [`ShadowVolumePass`] for an example.
    #[must_use]
    pub fn config(&self) -> &VolumePassConfig {
        &self.config
    }

    /// A camera uniform for this pass (one per view, or per frame in
    /// flight: a frame reads the matrix written before its submission).
    ///
    /// See [`ShadowVolumePass`] for an example.
    #[must_use]
    pub fn camera(&self, device: &wgpu::Device) -> VolumeCamera {
        let (buffer, bind_group) = gpu_common::uniform_block(
            device,
            "shadow volume camera",
            CAMERA_UNIFORM_SIZE,
            &self.camera_layout,
        );
        VolumeCamera { buffer, bind_group }
    }

    /// Records a render pass over `depth_stencil` (depth loaded and kept,
    /// the stencil cleared to 0 and kept) that counts `volumes`.
    ///
    /// See [`ShadowVolumePass`] for an example.
    pub fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        depth_stencil: &wgpu::TextureView,
        camera: &VolumeCamera,
        volumes: &GpuVolumes,
    ) {
        let mut pass = self.begin(encoder, depth_stencil);
        self.draw_volumes(&mut pass, camera, volumes);
    }

    /// Draws `volumes` into a render pass the caller has begun (with this
    /// config's depth-stencil attachment and no colour target), each draw
    /// with its model matrix ([`crate::volume::VolumeBatch::models`]):
    /// CPU-built volumes beside edge-mesh and compute ones in one stencil
    /// pass.
    ///
    /// See [`ShadowVolumePass`] for an example.
    pub fn draw_volumes(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        camera: &VolumeCamera,
        volumes: &GpuVolumes,
    ) {
        self.draw_with(
            pass,
            camera,
            Some(volumes.models()),
            (
                volumes.vertex_buffer(),
                volumes.index_buffer(),
                volumes.index_format(),
            ),
            volumes.draws(),
        );
    }

    /// [`ShadowVolumePass::record`] from buffers the caller owns: `vec4`
    /// `vertices`, `u32` `indices`, and the draws into them.
    ///
    /// See [`ShadowVolumePass`] for an example.
    pub fn record_buffers(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        depth_stencil: &wgpu::TextureView,
        camera: &VolumeCamera,
        vertices: &wgpu::Buffer,
        indices: &wgpu::Buffer,
        draws: &[BatchDraw],
    ) {
        let mut pass = self.begin(encoder, depth_stencil);
        self.draw(&mut pass, camera, vertices, indices, draws);
    }

    /// Begins the render pass of [`ShadowVolumePass::record`] over
    /// `depth_stencil` (depth loaded and kept, the stencil cleared to 0 and
    /// kept), for draws of the caller's own ([`ShadowVolumePass::draw`],
    /// [`crate::render::EdgeMeshPass::draw`], [`crate::render::ComputeVolumes::draw`]).
    ///
    /// See [`ShadowVolumePass`] for an example.
    pub fn begin<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        depth_stencil: &wgpu::TextureView,
    ) -> wgpu::RenderPass<'e> {
        gpu_common::begin(
            encoder,
            "shadow volumes",
            None,
            Some(gpu_common::depth_attachment(
                depth_stencil,
                Some(wgpu::LoadOp::Load),
                Some(wgpu::LoadOp::Clear(0)),
            )),
        )
    }

    /// Draws volumes built in the camera's frame (every model the
    /// identity, whatever the draws' `model` says) into a render pass the
    /// caller has begun (with this config's depth-stencil attachment and no
    /// colour target): binds the camera at group 0, `vertices`
    /// (`vec4<f32>`) and `indices` (`u32`), and issues one draw per range
    /// with its stencil state. For placed casters use
    /// [`ShadowVolumePass::draw_volumes`].
    ///
    /// See [`ShadowVolumePass`] for an example.
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        camera: &VolumeCamera,
        vertices: &wgpu::Buffer,
        indices: &wgpu::Buffer,
        draws: &[BatchDraw],
    ) {
        self.draw_with(
            pass,
            camera,
            None,
            (vertices, indices, wgpu::IndexFormat::Uint32),
            draws,
        );
    }

    /// The one draw loop: camera at group 0, each draw's model slot at
    /// group 1 (`None`: the identity for every draw), its pipeline, its
    /// range.
    fn draw_with(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        camera: &VolumeCamera,
        models: Option<&VolumeModels>,
        (vertices, indices, format): (&wgpu::Buffer, &wgpu::Buffer, wgpu::IndexFormat),
        draws: &[BatchDraw],
    ) {
        if draws.iter().all(|d| d.indices.is_empty()) {
            return;
        }
        pass.set_bind_group(0, &camera.bind_group, &[]);
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.set_index_buffer(indices.slice(..), format);
        let mut bound = None;
        for d in draws {
            let Some(pipeline) = self.pipelines.get(d.method, d.reversed, d.light_cap) else {
                continue;
            };
            if d.indices.is_empty() {
                continue;
            }
            let slot = models.map_or(0, |_| d.model);
            if bound != Some(slot) {
                let (group, offset) = models.unwrap_or(&self.identity).bind(slot);
                pass.set_bind_group(1, group, &[offset]);
                bound = Some(slot);
            }
            pass.set_pipeline(pipeline);
            pass.draw_indexed(d.indices.clone(), 0, 0..1);
        }
    }
}

/// The camera of [`ShadowVolumePass`]: a 64-byte uniform buffer and its
/// bind group (group 0).
///
/// See [`ShadowVolumePass`] for an example.
#[derive(Debug)]
pub struct VolumeCamera {
    buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

impl VolumeCamera {
    /// The bind group (group 0).
    pub(in crate::render) fn bind_group(&self) -> &wgpu::BindGroup {
        &self.bind_group
    }

    /// Writes `projection × view` (infinite reverse-Z) for the next
    /// submission: the same matrix the scene's depth is drawn with.
    ///
    /// See [`ShadowVolumePass`] for an example.
    pub fn set_view_proj(&self, queue: &wgpu::Queue, view_proj: Mat4) {
        queue.write_buffer(
            &self.buffer,
            0,
            bytemuck::cast_slice(&view_proj.to_cols_array()),
        );
    }
}

/// A vertex-stage uniform buffer binding of `size` bytes at binding 0: the
/// layout of the camera group and of the edge mesh's light group.
pub(in crate::render) fn vertex_uniform_layout(
    device: &wgpu::Device,
    label: &str,
    size: u64,
) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: std::num::NonZeroU64::new(size),
            },
            count: None,
        }],
    })
}

/// The six pipelines every volume source draws with — z-pass and z-fail,
/// each as stored and with the faces swapped, and z-fail light caps with
/// the cap depth bias ([`VOLUME_CAP_FRAGMENT_ENTRY`](crate::render::VOLUME_CAP_FRAGMENT_ENTRY)) both ways — and their
/// fixed state (no culling, no colour, depth clamped where the config
/// says), for one vertex shader and vertex layout: the one place that
/// state and the pipelines' order are written.
#[derive(Debug)]
pub(in crate::render) struct VolumePipelines([wgpu::RenderPipeline; 6]);

impl VolumePipelines {
    pub(in crate::render) fn new(
        device: &wgpu::Device,
        config: &VolumePassConfig,
        layout: &wgpu::PipelineLayout,
        (shader, entry): (&wgpu::ShaderModule, &str),
        vertex_layout: wgpu::VertexBufferLayout<'_>,
        label: &str,
    ) -> Self {
        let pipeline = |method: Method, reversed: bool, cap: bool| {
            let fragment = if cap {
                Some(config.depth.cap_entry())
            } else {
                config.fragment_depth.then_some(VOLUME_DEPTH_FRAGMENT_ENTRY)
            };
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: shader,
                    entry_point: Some(entry),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    buffers: &[Some(vertex_layout.clone())],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    strip_index_format: None,
                    front_face: FrontFace::Ccw,
                    cull_mode: None,
                    unclipped_depth: config.unclipped_depth,
                    polygon_mode: wgpu::PolygonMode::Fill,
                    conservative: false,
                },
                depth_stencil: volume_depth_stencil(
                    config.depth_stencil_format,
                    method,
                    reversed,
                    config.depth,
                ),
                multisample: wgpu::MultisampleState {
                    count: config.sample_count,
                    ..wgpu::MultisampleState::default()
                },
                fragment: fragment.map(|entry| wgpu::FragmentState {
                    module: shader,
                    entry_point: Some(entry),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    targets: &[],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        Self([
            pipeline(Method::ZPass, false, false),
            pipeline(Method::ZFail, false, false),
            pipeline(Method::ZPass, true, false),
            pipeline(Method::ZFail, true, false),
            pipeline(Method::ZFail, false, true),
            pipeline(Method::ZFail, true, true),
        ])
    }

    /// The pipeline of `method` (faces swapped where `reversed`; light-cap
    /// triangles with the cap depth bias where `light_cap` and the method
    /// draws caps); `None` for [`Method::None`].
    pub(in crate::render) fn get(
        &self,
        method: Method,
        reversed: bool,
        light_cap: bool,
    ) -> Option<&wgpu::RenderPipeline> {
        let k = match (method, light_cap) {
            (Method::None, _) => return None,
            (Method::ZPass, _) => [0, 2],
            (Method::ZFail, false) => [1, 3],
            (Method::ZFail, true) => [4, 5],
        }[usize::from(reversed)];
        self.0.get(k)
    }
}
