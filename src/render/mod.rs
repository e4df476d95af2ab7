//! A headless wgpu stencil renderer that draws shadow volumes the way a
//! game would and reads the stencil counts back, to validate volumes on a
//! real rasteriser (Mesa's lavapipe on CI). No window, no surface.
//!
//! Follows Everitt and Kilgard, "Practical and Robust Stenciled Shadow
//! Volumes for Hardware-Accelerated Rendering" (NVIDIA, 2002):
//!
//! - **z-pass** — count volume faces *in front of* the visible surface:
//!   front faces +1, back faces −1 where the depth test passes. Needs no
//!   caps but fails where the near plane cuts a volume (eye in shadow);
//! - **z-fail** ("Carmack's reverse") — count the faces *behind* the
//!   surface: back faces +1, front faces −1 where the depth test fails.
//!   Needs the light and dark caps and is robust to the near plane;
//! - **infinite far plane** — volumes extrude to homogeneous `w = 0`, and
//!   the projection (`glam::Mat4::perspective_infinite_reverse_rh`) keeps
//!   them: points at infinity land exactly on depth 0 and are never cut by
//!   a far plane. Where the adapter has `DEPTH_CLIP_CONTROL` every pipeline
//!   also uses `unclipped_depth` (depth clamping, their `NV_depth_clamp`).
//!
//! Reverse-Z throughout: depth is cleared to 0 (infinity) and tested with a
//! strict `Greater`, so a volume face exactly on a surface (a light cap on
//! its own caster) counts as behind it. Every vertex shader marks its clip
//! position `@invariant` and the scene, the volumes and the lighting pass
//! share one vertex entry point, so equal vertices get equal depths.
//!
//! Per frame, one command encoder and one submission, one function per pass
//! (`passes.rs`):
//!
//! 1. depth + ambient pre-pass of the scene (colour = ambient × [`ALBEDO`]);
//! 2. per light: clear the stencil, count its volumes (two-sided stencil,
//!    wrapping ops, no colour, no depth writes, no culling), read the
//!    stencil back (a copy of the stencil aspect, or on adapters without
//!    depth/stencil copies such as GL, one stencil-tested full-screen draw
//!    per bit into an R8 target), then add the light's Lambert term where
//!    the stencil is 0 (redrawing the scene at `Equal` depth, `One + One`);
//!    Where the light asks for [`FrameLight::shadow_map`], the
//!    shadow-mapping baseline follows: a biased depth-only pass from the
//!    light, then a camera pass at `Equal` depth testing each pixel against
//!    the map into an R8 target, read back as [`FrameOutput::shadow_maps`]
//!    (see [`ShadowMapParams`]);
//! 3. read the colour target back.
//!
//! The readback follows the wgpu examples' headless pattern (`capture`,
//! `render_to_texture`): copy into a `MAP_READ` buffer with rows padded to
//! [`wgpu::COPY_BYTES_PER_ROW_ALIGNMENT`], `map_async`, `Device::poll`,
//! strip the padding.
//!
//! ```no_run
//! use glam::{Mat4, Vec3};
//! use shadow_volume::render::{Frame, FrameLight, Renderer, VolumeDraw};
//! use shadow_volume::{Method, mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
//!
//! let caster = Caster::new(&shapes::cube(Vec3::new(-0.5, -0.5, 1.0), Vec3::new(0.5, 0.5, 2.0)));
//! let light = Light::point(Vec3::new(0.0, 0.0, 6.0))?;
//! let volume = VolumeBuilder::new().build_buffers(&caster, light, &VolumeOptions::DEFAULT)?.buffers;
//! // The caster's welded geometry is part of the scene: its light cap then
//! // coincides with it bit for bit.
//! let scene: Vec<[f32; 3]> = caster.adjacency().positions().iter().map(|p| p.to_array()).collect();
//! let indices: Vec<u32> = caster.adjacency().triangles().iter().flatten().copied().collect();
//! let volumes = [VolumeDraw::from_buffers(&volume, Method::ZFail)?];
//! let lights = [FrameLight { light: light.homogeneous(), color: [0.8; 3], volumes: &volumes, shadow_map: None }];
//! let frame = Frame {
//!     width: 256,
//!     height: 192,
//!     view_proj: Mat4::perspective_infinite_reverse_rh(1.0, 4.0 / 3.0, 0.1)
//!         * Mat4::look_at_rh(Vec3::new(4.0, -5.0, 4.0), Vec3::ZERO, Vec3::Z),
//!     scene_positions: &scene,
//!     scene_indices: &indices,
//!     ambient: [0.1; 3],
//!     lights: &lights,
//! };
//! let renderer = Renderer::new()?;
//! println!("{}", renderer.adapter());
//! let out = renderer.render(&frame)?;
//! assert_eq!(out.stencil.len(), 1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The code, one file per concern:
//!
//! | file | what |
//! |---|---|
//! | `stencil` | the stencil pass as an engine embeds it: [`VOLUME_WGSL`], the states, [`ShadowVolumePass`], [`GpuVolumes`] — the crate's renderer draws its volumes through it too |
//! | `gpu_volume` | vertex-shader extrusion of a static edge mesh: [`EXTRUDE_WGSL`], [`EdgeMeshPass`], [`GpuEdgeMesh`], [`VolumeLight`] |
//! | `compute` | the compute path: [`COMPUTE_WGSL`], [`ComputeVolumePass`], [`ComputeCaster`], [`ComputeVolumes`], [`ComputeCapacity`] |
//! | `gpu_frame.rs` | [`Renderer::render_gpu`]: a frame whose volumes are built on the GPU ([`GpuVolumeDraw`], [`VolumePath`]) |
//! | `depth_rules.rs` | how depths agree at ties on every backend: GL's fragment depth and vertex order ([`fragment_depth`], [`to_draw_order`]) |
//! | `device.rs` | [`Renderer`] creation, [`BackendChoice`], [`RendererOptions`], [`AdapterReport`], error scopes |
//! | `error.rs` | [`RenderError`] |
//! | `frame.rs` | the frame API: [`Frame`], [`FrameLight`], [`VolumeDraw`], [`FrameOutput`] |
//! | `encode.rs` | [`Renderer::render`]: checks, uploads, one command encoder per frame |
//! | `passes.rs` | one function per pass |
//! | `pipelines.rs` | the render pipelines and their fixed state |
//! | `readback.rs` | where the images sit in the readback buffer, mapping it |
//! | `shadow_map.rs` | the shadow-mapping baseline ([`ShadowMapParams`]) |
//! | `light_maps/` | the light-map techniques: shadow maps with and without bias, PCF, projective shadow textures, indexed (id) shadow maps ([`LightMapPass`]) |
//! | `image.rs` | PNG output and the stencil heat map ([`write_png`], [`stencil_heatmap`]) |

pub(crate) mod compute;
mod depth_rules;
mod device;
mod encode;
mod error;
mod frame;
mod gpu_frame;
pub(crate) mod gpu_volume;
mod image;
mod light_maps;
mod passes;
mod pipelines;
mod readback;
mod shadow_map;
pub(crate) mod stencil;
mod volume_upload;

pub use self::compute::{
    ComputeCapacity, ComputeCaster, ComputeCounts, ComputeVolumePass, ComputeVolumes,
    COMPUTE_COUNTERS_SIZE, COMPUTE_PARAMS_SIZE, COMPUTE_WGSL,
};
pub use self::depth_rules::{
    fragment_depth, to_draw_order, VOLUME_CAP_FRAGMENT_ENTRY, VOLUME_DEPTH_FRAGMENT_ENTRY,
};
pub use self::device::{
    AdapterReport, BackendChoice, Renderer, RendererOptions, StencilReadback, BACKEND_ENV,
};
pub use self::error::RenderError;
pub use self::frame::{Frame, FrameLight, FrameOutput, ShadowMapParams, VolumeDraw, ALBEDO};
pub use self::gpu_frame::{GpuFrameVolumes, GpuVolumeDraw, VolumePath};
pub use self::gpu_volume::{
    edge_mesh_vertex_layout, EdgeMeshPass, GpuEdgeMesh, VolumeLight, EXTRUDE_VERTEX_ENTRY,
    EXTRUDE_WGSL, LIGHT_UNIFORM_SIZE,
};
pub use self::image::{
    stencil_heatmap, write_png, HEAT_MANY, HEAT_NEGATIVE, HEAT_ONE, HEAT_TWO, HEAT_ZERO,
};

pub use self::light_maps::{
    LightMapFrame, LightMapKind, LightMapOutput, LightMapParams, LightMapPass, MAX_PCF_RADIUS,
};
pub use self::shadow_map::{light_view_proj, MAX_FOV_DEGREES};
pub use self::stencil::{
    unshadowed_depth_stencil, volume_depth_stencil, volume_stencil, volume_vertex_layout,
    GpuVolumes, ShadowVolumePass, VolumeCamera, VolumePassConfig, CAMERA_UNIFORM_SIZE,
    VOLUME_VERTEX_ENTRY, VOLUME_WGSL,
};
