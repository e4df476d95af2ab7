//! Shadow volumes on a GPU, in three houses:
//!
//! - **the passes an engine embeds** (`engine/`, feature `engine`, wgpu only): the
//!   stencil pass over the engine's own depth-stencil view
//!   ([`ShadowVolumePass`], CPU-built volumes in [`GpuVolumes`]), the
//!   vertex-shader extrusion of a static edge mesh ([`EdgeMeshPass`]) and
//!   volumes built by compute shaders ([`ComputeVolumePass`]) — each type's
//!   docs walk through an engine frame;
//! - **the crate's own headless renderer** (`renderer/`, feature `render`):
//!   `Renderer` draws a frame the way a game would and reads the stencil
//!   counts back, for the validator, the shadow-map baseline and PNG
//!   output. Its volumes go through the same passes;
//! - **the light-map baselines** (`light_maps/`), run on the renderer.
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
//! | folder | house | what |
//! |---|---|---|
//! | `engine/` | engine | `stencil.rs` + `volume_upload.rs` (the stencil pass, CPU-built volumes uploaded), `edge_mesh_pass.rs` (vertex-shader extrusion), `compute/` (upload per mesh, sizes, pass per light), `depth_rules.rs` + `cap_depth.wgsl` (depths that agree at ties on every backend) |
//! | `renderer/` | renderer | `device.rs` (`Renderer`, backend choice), `frame.rs` (the frame API), `encode.rs` (one encoder per frame), `gpu_frame.rs` (GPU-built volumes in a frame), `passes.rs` + `pipelines.rs` + `shaders.wgsl`, `readback.rs`, `image.rs` (PNG, heat maps), `shadow_map.rs` (the shadow-map baseline, drawn in the frame beside the volumes) |
//! | `light_maps/` | baselines | the light-map baselines, run on the renderer |
//! | `gpu_common.rs`, `error.rs` | both | shared wgpu boilerplate; `RenderError` |
//!
//! The renderer reads the engine passes, the light maps read the
//! renderer, never the other way (`tests/layout.rs`).

mod engine;
mod error;
mod gpu_common;
#[cfg(feature = "render")]
mod light_maps;
#[cfg(feature = "render")]
mod renderer;

pub use self::engine::compute::{
    ComputeCapacity, ComputeCaster, ComputeCounts, ComputeVolumePass, ComputeVolumes,
    COMPUTE_COUNTERS_SIZE, COMPUTE_PARAMS_SIZE, COMPUTE_WGSL,
};
pub use self::engine::depth_rules::{
    fragment_depth, to_draw_order, VOLUME_CAP_FRAGMENT_ENTRY, VOLUME_CAP_STANDARD_FRAGMENT_ENTRY,
    VOLUME_DEPTH_FRAGMENT_ENTRY,
};
pub use self::engine::edge_mesh_pass::{
    edge_mesh_vertex_layout, EdgeMeshPass, GpuEdgeMesh, VolumeLight, EXTRUDE_VERTEX_ENTRY,
    EXTRUDE_WGSL, LIGHT_UNIFORM_SIZE,
};
pub use self::error::RenderError;
#[cfg(feature = "render")]
pub use self::renderer::device::{
    AdapterReport, BackendChoice, Renderer, RendererOptions, StencilReadback, BACKEND_ENV,
};
#[cfg(feature = "render")]
pub use self::renderer::frame::{
    Frame, FrameLight, FrameOutput, ShadowMapParams, VolumeDraw, ALBEDO,
};
#[cfg(feature = "render")]
pub use self::renderer::gpu_frame::{GpuFrameVolumes, GpuVolumeDraw, VolumePath};
#[cfg(feature = "render")]
pub use self::renderer::image::{
    stencil_heatmap, write_png, HEAT_MANY, HEAT_NEGATIVE, HEAT_ONE, HEAT_TWO, HEAT_ZERO,
};

pub use self::engine::models::VolumeModels;
pub use self::engine::refit::{GpuRefit, RefitBinding, REFIT_WGSL};
pub use self::engine::states::{
    unshadowed_depth_stencil, volume_depth_stencil, volume_stencil, DepthConvention,
};
pub use self::engine::stencil::{
    volume_vertex_layout, GpuVolumes, ShadowVolumePass, VolumeCamera, VolumePassConfig,
    CAMERA_UNIFORM_SIZE, CLIP_WGSL, VOLUME_VERTEX_ENTRY, VOLUME_WGSL,
};
#[cfg(feature = "render")]
pub use self::light_maps::{
    LightMapFrame, LightMapKind, LightMapOutput, LightMapParams, LightMapPass, MAX_PCF_RADIUS,
};
#[cfg(feature = "render")]
pub use self::renderer::shadow_map::{light_view_proj, MAX_FOV_DEGREES};
