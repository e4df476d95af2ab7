//! Shadow volumes on a GPU, in two houses:
//!
//! - **the passes an engine embeds** (feature `engine`, wgpu only): the
//!   stencil pass over the engine's own depth-stencil view
//!   ([`ShadowVolumePass`], CPU-built volumes in [`GpuVolumes`]), the
//!   vertex-shader extrusion of a static edge mesh ([`EdgeMeshPass`]) and
//!   volumes built by compute shaders ([`ComputeVolumePass`]) — each type's
//!   docs walk through an engine frame;
//! - **the crate's own headless renderer** (feature `render`): `Renderer`
//!   draws a frame the way a game would and reads the stencil counts back,
//!   for the validator, the baselines (shadow maps, light maps) and PNG
//!   output. Its volumes go through the same passes.
//!
//! Follows Everitt and Kilgard, "Practical and Robust Stenciled Shadow
//! Volumes for Hardware-Accelerated Rendering" (NVIDIA, 2002): z-pass counts
//! volume faces in front of the visible surface (no caps; wrong where the
//! near plane cuts a volume), z-fail ("Carmack's reverse") those behind it
//! (caps; robust to the near plane); volumes extrude to `w = 0` under an
//! infinite reverse-Z projection, so they land on depth 0 and no far plane
//! cuts them; depth clamping where the adapter has `DEPTH_CLIP_CONTROL`.
//! Depth is cleared to 0 and tested with a strict `Greater`; every vertex
//! shader marks its clip position `@invariant`.
//!
//! | file | house | what |
//! |---|---|---|
//! | `stencil.rs`, `volume_upload.rs` | engine | the stencil pass, its WGSL and states; CPU-built volumes uploaded |
//! | `gpu_volume.rs` | engine | vertex-shader extrusion of the edge mesh |
//! | `compute/` | engine | the compute path: upload (per mesh), sizes, pass (per light) |
//! | `depth_rules.rs`, `cap_depth.wgsl` | engine | how depths agree at ties on every backend |
//! | `gpu_common.rs`, `error.rs` | both | shared wgpu boilerplate; `RenderError` |
//! | `device.rs`, `frame.rs`, `encode.rs`, `gpu_frame.rs` | renderer | `Renderer`, the frame API, one encoder per frame, GPU-built volumes in a frame |
//! | `passes.rs`, `pipelines.rs`, `shaders.wgsl`, `readback.rs` | renderer | one function per pass, their pipelines, readback |
//! | `shadow_map.rs`, `light_maps/` | renderer | the shadow-map and light-map baselines |
//! | `image.rs` | renderer | PNG output, stencil heat maps |

pub(crate) mod compute;
mod depth_rules;
#[cfg(feature = "render")]
mod device;
#[cfg(feature = "render")]
mod encode;
mod error;
#[cfg(feature = "render")]
mod frame;
mod gpu_common;
#[cfg(feature = "render")]
mod gpu_frame;
pub(crate) mod gpu_volume;
#[cfg(feature = "render")]
mod image;
#[cfg(feature = "render")]
mod light_maps;
#[cfg(feature = "render")]
mod passes;
#[cfg(feature = "render")]
mod pipelines;
#[cfg(feature = "render")]
mod readback;
#[cfg(feature = "render")]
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
#[cfg(feature = "render")]
pub use self::device::{
    AdapterReport, BackendChoice, Renderer, RendererOptions, StencilReadback, BACKEND_ENV,
};
pub use self::error::RenderError;
#[cfg(feature = "render")]
pub use self::frame::{Frame, FrameLight, FrameOutput, ShadowMapParams, VolumeDraw, ALBEDO};
#[cfg(feature = "render")]
pub use self::gpu_frame::{GpuFrameVolumes, GpuVolumeDraw, VolumePath};
pub use self::gpu_volume::{
    edge_mesh_vertex_layout, EdgeMeshPass, GpuEdgeMesh, VolumeLight, EXTRUDE_VERTEX_ENTRY,
    EXTRUDE_WGSL, LIGHT_UNIFORM_SIZE,
};
#[cfg(feature = "render")]
pub use self::image::{
    stencil_heatmap, write_png, HEAT_MANY, HEAT_NEGATIVE, HEAT_ONE, HEAT_TWO, HEAT_ZERO,
};

#[cfg(feature = "render")]
pub use self::light_maps::{
    LightMapFrame, LightMapKind, LightMapOutput, LightMapParams, LightMapPass, MAX_PCF_RADIUS,
};
#[cfg(feature = "render")]
pub use self::shadow_map::{light_view_proj, MAX_FOV_DEGREES};
pub use self::stencil::{
    unshadowed_depth_stencil, volume_depth_stencil, volume_stencil, volume_vertex_layout,
    GpuVolumes, ShadowVolumePass, VolumeCamera, VolumePassConfig, CAMERA_UNIFORM_SIZE,
    VOLUME_VERTEX_ENTRY, VOLUME_WGSL,
};
