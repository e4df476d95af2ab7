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
//! use shadow_volume::{select::Method, shapes, Caster, Light, VolumeBuilder, VolumeOptions};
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

use std::fmt;
use std::ops::Range;
use std::sync::{mpsc, Arc, Mutex};
use std::time::Duration;

use glam::{Mat4, Vec4};

mod image;
mod passes;
mod pipelines;
mod shadow_map;

pub use self::image::{
    stencil_heatmap, write_png, HEAT_MANY, HEAT_NEGATIVE, HEAT_ONE, HEAT_TWO, HEAT_ZERO,
};
/// How a volume is counted: [`Method::ZPass`], [`Method::ZFail`], or
/// [`Method::None`] (drawn not at all). The selection module's enum, so
/// [`crate::select::choose_method`] feeds the renderer directly.
///
/// ```
/// use shadow_volume::render::Method;
/// assert_eq!(Method::ZFail.name(), "zfail");
/// ```
pub use crate::select::Method;

pub use self::shadow_map::{light_view_proj, ShadowMapParams, MAX_FOV_DEGREES};

use self::passes::{GpuScene, GpuVolume, Targets, UniformSlot};
use self::pipelines::{
    Pipelines, Uniforms, BITS_FORMAT, COLOR_FORMAT, SHADOW_DEPTH_FORMAT, UNIFORM_SIZE,
};
use crate::volume::VolumeBuffers;

/// The surface colour of everything in the scene (grey, linear): the
/// ambient pass writes `ambient × ALBEDO`, each light adds
/// `max(n·L, 0) × color × ALBEDO`.
///
/// ```
/// assert!(shadow_volume::render::ALBEDO > 0.0 && shadow_volume::render::ALBEDO <= 1.0);
/// ```
pub const ALBEDO: f32 = 0.8;

/// The environment variable that forces a backend: `vulkan` or `gl`
/// (`auto` or empty: Vulkan first, then GL).
///
/// ```
/// assert_eq!(shadow_volume::render::BACKEND_ENV, "SHADOW_VOLUME_BACKEND");
/// ```
pub const BACKEND_ENV: &str = "SHADOW_VOLUME_BACKEND";

/// How long [`Renderer::render`] waits for the GPU before giving up.
const GPU_TIMEOUT: Duration = Duration::from_secs(120);

/// How often [`Renderer::render`] polls again when the GPU is idle but the
/// map callback has not run yet.
const MAX_EXTRA_POLLS: u32 = 1000;

/// What [`RenderError::NoAdapter`] suggests.
const NO_ADAPTER_HINT: &str = "install Mesa's CPU drivers: `apt-get install mesa-vulkan-drivers` \
     (lavapipe, Vulkan) — or libegl1 and libgl1-mesa-dri for GL (llvmpipe); \
     SHADOW_VOLUME_BACKEND=vulkan|gl forces one backend, and SHADOW_VOLUME_SKIP_GPU=1 \
     skips the GPU tests";

/// Why the renderer could not start or could not render a frame.
///
/// ```
/// use shadow_volume::render::RenderError;
/// let e = RenderError::InvalidFrame("the image is 0×0".into());
/// assert_eq!(e.to_string(), "invalid frame: the image is 0×0");
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// No backend produced a usable adapter.
    #[error("no GPU adapter found (tried {tried}); {hint}")]
    NoAdapter {
        /// What was tried, and why each failed.
        tried: String,
        /// What to install or set (names the Debian package
        /// `mesa-vulkan-drivers`).
        hint: String,
    },
    /// A renderer option or the `SHADOW_VOLUME_BACKEND` variable is not
    /// usable.
    #[error("renderer configuration: {0}")]
    Config(String),
    /// The device could not be created, reported an error, or was lost.
    #[error("GPU device error: {0}")]
    Device(String),
    /// Mapping or waiting for a readback buffer failed.
    #[error("readback failed: {0}")]
    Readback(String),
    /// The frame's data is inconsistent (sizes, indices, non-finite values).
    #[error("invalid frame: {0}")]
    InvalidFrame(String),
    /// A PNG could not be written.
    #[error("image output failed: {0}")]
    Image(String),
}

/// Which wgpu backend [`Renderer`] uses.
///
/// ```
/// use shadow_volume::render::BackendChoice;
/// assert_eq!(BackendChoice::parse("GL")?, BackendChoice::Gl);
/// assert_eq!(BackendChoice::parse("")?, BackendChoice::Auto);
/// assert!(BackendChoice::parse("metal").is_err());
/// # Ok::<(), shadow_volume::render::RenderError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum BackendChoice {
    /// Vulkan first, then GL.
    #[default]
    Auto,
    /// Vulkan only (lavapipe on CPU-only machines).
    Vulkan,
    /// OpenGL / GLES through EGL only (llvmpipe on CPU-only machines).
    Gl,
}

impl BackendChoice {
    /// Parses `vulkan`, `gl` (or `gles`, `opengl`), `auto` or the empty
    /// string, ignoring case and surrounding white space.
    ///
    /// # Errors
    ///
    /// [`RenderError::Config`] for anything else.
    ///
    /// ```
    /// use shadow_volume::render::BackendChoice;
    /// assert_eq!(BackendChoice::parse(" Vulkan ")?, BackendChoice::Vulkan);
    /// # Ok::<(), shadow_volume::render::RenderError>(())
    /// ```
    pub fn parse(value: &str) -> Result<Self, RenderError> {
        match value.trim().to_ascii_lowercase().as_str() {
            "" | "auto" => Ok(Self::Auto),
            "vulkan" | "vk" => Ok(Self::Vulkan),
            "gl" | "gles" | "opengl" => Ok(Self::Gl),
            other => Err(RenderError::Config(format!(
                "{BACKEND_ENV}={other:?} is not a backend; use vulkan, gl or auto"
            ))),
        }
    }

    /// Reads [`BACKEND_ENV`]; unset means [`BackendChoice::Auto`].
    ///
    /// # Errors
    ///
    /// [`RenderError::Config`] when it is set to something
    /// [`BackendChoice::parse`] rejects or to non-Unicode bytes.
    ///
    /// ```
    /// let choice = shadow_volume::render::BackendChoice::from_env();
    /// assert!(choice.is_ok() || std::env::var_os("SHADOW_VOLUME_BACKEND").is_some());
    /// ```
    pub fn from_env() -> Result<Self, RenderError> {
        match std::env::var(BACKEND_ENV) {
            Ok(value) => Self::parse(&value),
            Err(std::env::VarError::NotPresent) => Ok(Self::Auto),
            Err(std::env::VarError::NotUnicode(value)) => Err(RenderError::Config(format!(
                "{BACKEND_ENV}={value:?} is not Unicode; use vulkan, gl or auto"
            ))),
        }
    }

    fn attempts(self) -> &'static [wgpu::Backends] {
        match self {
            Self::Auto => &[wgpu::Backends::VULKAN, wgpu::Backends::GL],
            Self::Vulkan => &[wgpu::Backends::VULKAN],
            Self::Gl => &[wgpu::Backends::GL],
        }
    }
}

/// How the stencil counts get from the GPU to [`FrameOutput::stencil`].
///
/// ```
/// use shadow_volume::render::StencilReadback;
/// assert_eq!(StencilReadback::default(), StencilReadback::Auto);
/// assert_eq!(StencilReadback::ColourPass.name(), "colour-pass");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum StencilReadback {
    /// A copy where the adapter can copy depth/stencil textures to
    /// buffers, else the colour pass.
    #[default]
    Auto,
    /// Copy the stencil aspect to a buffer (not on GL).
    Copy,
    /// Rebuild the stencil in an R8 target, one stencil-tested full-screen
    /// draw per bit. Works everywhere.
    ColourPass,
}

impl StencilReadback {
    /// `auto`, `copy` or `colour-pass`.
    ///
    /// ```
    /// assert_eq!(shadow_volume::render::StencilReadback::Copy.name(), "copy");
    /// ```
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Copy => "copy",
            Self::ColourPass => "colour-pass",
        }
    }
}

/// Options of [`Renderer::with_options`]. `#[non_exhaustive]`: start from
/// [`RendererOptions::DEFAULT`] and use the `with_*` setters.
///
/// ```
/// use shadow_volume::render::{BackendChoice, RendererOptions, StencilReadback};
/// let o = RendererOptions::DEFAULT
///     .with_backend(BackendChoice::Vulkan)
///     .with_stencil_readback(StencilReadback::ColourPass);
/// assert_eq!(o.backend, BackendChoice::Vulkan);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub struct RendererOptions {
    /// Which backend (default: Vulkan, then GL).
    pub backend: BackendChoice,
    /// How the stencil is read back (default: copy where possible).
    pub stencil_readback: StencilReadback,
}

impl RendererOptions {
    /// Automatic backend and readback.
    pub const DEFAULT: Self = Self {
        backend: BackendChoice::Auto,
        stencil_readback: StencilReadback::Auto,
    };

    /// Sets the backend.
    ///
    /// ```
    /// # use shadow_volume::render::{BackendChoice, RendererOptions};
    /// assert_eq!(RendererOptions::DEFAULT.with_backend(BackendChoice::Gl).backend, BackendChoice::Gl);
    /// ```
    #[must_use]
    pub const fn with_backend(mut self, backend: BackendChoice) -> Self {
        self.backend = backend;
        self
    }

    /// Sets the stencil readback.
    ///
    /// ```
    /// # use shadow_volume::render::{RendererOptions, StencilReadback};
    /// let o = RendererOptions::DEFAULT.with_stencil_readback(StencilReadback::Copy);
    /// assert_eq!(o.stencil_readback, StencilReadback::Copy);
    /// ```
    #[must_use]
    pub const fn with_stencil_readback(mut self, stencil_readback: StencilReadback) -> Self {
        self.stencil_readback = stencil_readback;
        self
    }

    /// The defaults with the backend from [`BACKEND_ENV`].
    ///
    /// # Errors
    ///
    /// [`RenderError::Config`] when the variable holds no backend.
    ///
    /// ```
    /// let o = shadow_volume::render::RendererOptions::from_env();
    /// assert!(o.is_ok() || std::env::var_os("SHADOW_VOLUME_BACKEND").is_some());
    /// ```
    pub fn from_env() -> Result<Self, RenderError> {
        Ok(Self::DEFAULT.with_backend(BackendChoice::from_env()?))
    }
}

/// What the renderer runs on, as plain strings.
///
/// ```no_run
/// let renderer = shadow_volume::render::Renderer::new()?;
/// let report = renderer.adapter();
/// println!("{report}");
/// assert!(report.stencil_readback == "copy" || report.stencil_readback == "colour-pass");
/// # Ok::<(), shadow_volume::render::RenderError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AdapterReport {
    /// The adapter's name, e.g. `llvmpipe (LLVM 15.0.6, 256 bits)` (lavapipe).
    pub name: String,
    /// `Vulkan` or `Gl`.
    pub backend: String,
    /// The driver's name, e.g. `llvmpipe`.
    pub driver: String,
    /// The driver's version text.
    pub driver_info: String,
    /// `Cpu`, `DiscreteGpu`, `IntegratedGpu`, `VirtualGpu` or `Other`.
    pub device_type: String,
    /// `Depth32FloatStencil8`, or `Depth24PlusStencil8` where the former
    /// is missing.
    pub depth_format: String,
    /// Whether the pipelines clamp depth instead of clipping it
    /// (`DEPTH_CLIP_CONTROL`).
    pub unclipped_depth: bool,
    /// `copy` or `colour-pass` (see [`StencilReadback`]).
    pub stencil_readback: String,
}

impl fmt::Display for AdapterReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ({}, {} {}, {}): depth {}, unclipped depth {}, stencil readback {}",
            self.name,
            self.backend,
            self.driver,
            self.driver_info,
            self.device_type,
            self.depth_format,
            if self.unclipped_depth { "yes" } else { "no" },
            self.stencil_readback
        )
    }
}

/// One shadow volume to count: homogeneous positions (`w = 0` at
/// infinity), a counter-clockwise (outward) triangle list, and the method.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::render::{Method, VolumeDraw};
/// use shadow_volume::{shapes, Caster, Light, VolumeBuilder, VolumeOptions};
/// let caster = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
/// let v = VolumeBuilder::new()
///     .build_buffers(&caster, Light::point(Vec3::new(0.5, 0.5, 3.0))?, &VolumeOptions::DEFAULT)?
///     .buffers;
/// // z-pass needs the sides only
/// let draw = VolumeDraw {
///     positions: &v.positions,
///     indices: &v.indices[v.sides.start as usize..v.sides.end as usize],
///     method: Method::ZPass,
/// };
/// assert_eq!(draw, VolumeDraw::from_buffers(&v, Method::ZPass)?);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VolumeDraw<'a> {
    /// Homogeneous positions; `w = 0` at infinity.
    pub positions: &'a [[f32; 4]],
    /// Triangle list into `positions`, counter-clockwise = outward.
    pub indices: &'a [u32],
    /// How to count it; [`Method::None`] draws nothing.
    pub method: Method,
}

impl<'a> VolumeDraw<'a> {
    /// The part of a built volume that `method` needs: all of it for
    /// z-fail, the sides for z-pass, nothing for [`Method::None`].
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] when the buffers' side range does not
    /// lie inside their indices.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::render::{Method, VolumeDraw};
    /// use shadow_volume::{shapes, Caster, Light, VolumeBuilder, VolumeOptions};
    /// let caster = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    /// let v = VolumeBuilder::new()
    ///     .build_buffers(&caster, Light::point(Vec3::new(0.5, 0.5, 3.0))?, &VolumeOptions::DEFAULT)?
    ///     .buffers;
    /// assert_eq!(VolumeDraw::from_buffers(&v, Method::ZFail)?.indices.len(), v.indices.len());
    /// assert!(VolumeDraw::from_buffers(&v, Method::None)?.indices.is_empty());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_buffers(buffers: &'a VolumeBuffers, method: Method) -> Result<Self, RenderError> {
        let indices = match method {
            Method::None => &[][..],
            Method::ZFail => &buffers.indices[..],
            Method::ZPass => {
                let Range { start, end } = buffers.sides.clone();
                buffers
                    .indices
                    .get(start as usize..end as usize)
                    .ok_or_else(|| {
                        RenderError::InvalidFrame(format!(
                            "the side range {start}..{end} is outside the {} indices",
                            buffers.indices.len()
                        ))
                    })?
            }
        };
        Ok(Self {
            positions: &buffers.positions,
            indices,
            method,
        })
    }
}

/// One light and the volumes its shadows are counted with.
///
/// ```
/// use shadow_volume::render::FrameLight;
/// let sun = FrameLight {
///     light: glam::Vec4::new(0.3, 0.2, 1.0, 0.0),
///     color: [1.0, 0.9, 0.8],
///     volumes: &[],
///     shadow_map: None,
/// };
/// assert_eq!(sun.light.w, 0.0); // directional
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameLight<'a> {
    /// Homogeneous: `(x, y, z, 1)` a point light, `(dx, dy, dz, 0)` the
    /// direction towards a directional light.
    pub light: Vec4,
    /// Linear RGB colour, added where the stencil is 0.
    pub color: [f32; 3],
    /// This light's shadow volumes.
    pub volumes: &'a [VolumeDraw<'a>],
    /// Also render the shadow-mapping baseline for this light (see
    /// [`ShadowMapParams`]) into [`FrameOutput::shadow_maps`]; `None`: not.
    pub shadow_map: Option<ShadowMapParams>,
}

/// Everything one image needs. Positions are world space; the scene is
/// drawn with back faces culled.
///
/// ```
/// use glam::{Mat4, Vec3};
/// use shadow_volume::render::Frame;
/// let frame = Frame {
///     width: 64,
///     height: 48,
///     view_proj: Mat4::perspective_infinite_reverse_rh(1.0, 64.0 / 48.0, 0.1)
///         * Mat4::look_at_rh(Vec3::new(0.0, -5.0, 3.0), Vec3::ZERO, Vec3::Z),
///     scene_positions: &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
///     scene_indices: &[0, 1, 2],
///     ambient: [0.2; 3],
///     lights: &[],
/// };
/// assert!(frame.validate().is_ok());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame<'a> {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// World to clip, wgpu convention, infinite reverse-Z (near = depth 1,
    /// infinity = depth 0), e.g. `glam::Mat4::perspective_infinite_reverse_rh
    /// * glam::Mat4::look_at_rh`.
    pub view_proj: Mat4,
    /// World-space vertices of everything visible (receivers and casters).
    pub scene_positions: &'a [[f32; 3]],
    /// Triangle list into `scene_positions`, counter-clockwise front.
    pub scene_indices: &'a [u32],
    /// Linear RGB ambient light.
    pub ambient: [f32; 3],
    /// The lights, each with its own volumes and stencil image.
    pub lights: &'a [FrameLight<'a>],
}

impl Frame<'_> {
    /// Checks what [`Renderer::render`] checks before touching the GPU
    /// (the adapter's size limits aside): non-empty image, finite and
    /// invertible `view_proj`, finite positions and colours, triangle lists
    /// with indices in range, lights with `w ≥ 0` and a direction.
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] naming the first problem.
    ///
    /// ```
    /// use shadow_volume::render::Frame;
    /// let frame = Frame {
    ///     width: 8,
    ///     height: 8,
    ///     view_proj: glam::Mat4::IDENTITY,
    ///     scene_positions: &[[0.0; 3]],
    ///     scene_indices: &[0, 0, 1], // 1 is out of range
    ///     ambient: [0.0; 3],
    ///     lights: &[],
    /// };
    /// assert!(frame.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<(), RenderError> {
        let bad = |what: String| Err(RenderError::InvalidFrame(what));
        if self.width == 0 || self.height == 0 {
            return bad(format!(
                "the image is {}×{}; both sides must be at least 1",
                self.width, self.height
            ));
        }
        if !self.view_proj.is_finite() {
            return bad("view_proj has a non-finite entry".into());
        }
        let det = self.view_proj.determinant();
        if det == 0.0 || !det.is_finite() || !self.view_proj.inverse().is_finite() {
            return bad("view_proj is singular".into());
        }
        if !self.ambient.iter().all(|c| c.is_finite()) {
            return bad(format!("ambient {:?} is not finite", self.ambient));
        }
        if let Some(i) = self
            .scene_positions
            .iter()
            .position(|p| !p.iter().all(|c| c.is_finite()))
        {
            return bad(format!(
                "scene position {i} {:?} is not finite",
                self.scene_positions[i]
            ));
        }
        check_triangles("the scene", self.scene_indices, self.scene_positions.len())?;
        for (l, light) in self.lights.iter().enumerate() {
            let v = light.light;
            if !v.is_finite() || v.w < 0.0 || (v.w == 0.0 && v.truncate() == glam::Vec3::ZERO) {
                return bad(format!(
                    "light {l} {v} must be finite with w = 1 (point) or w = 0 and a non-zero direction"
                ));
            }
            if !light.color.iter().all(|c| c.is_finite()) {
                return bad(format!("light {l} colour {:?} is not finite", light.color));
            }
            if let Some(map) = light.shadow_map {
                if map.size == 0 || !map.slope_scale.is_finite() || !map.clamp.is_finite() {
                    return bad(format!(
                        "light {l} shadow map {map:?} needs a size ≥ 1 and a finite bias"
                    ));
                }
            }
            for (j, volume) in light.volumes.iter().enumerate() {
                if let Some(i) = volume
                    .positions
                    .iter()
                    .position(|p| !p.iter().all(|c| c.is_finite()))
                {
                    return bad(format!(
                        "light {l} volume {j} position {i} {:?} is not finite",
                        volume.positions[i]
                    ));
                }
                if volume.method != Method::None {
                    check_triangles(
                        &format!("light {l} volume {j}"),
                        volume.indices,
                        volume.positions.len(),
                    )?;
                }
            }
        }
        Ok(())
    }
}

fn check_triangles(what: &str, indices: &[u32], vertices: usize) -> Result<(), RenderError> {
    if !indices.len().is_multiple_of(3) {
        return Err(RenderError::InvalidFrame(format!(
            "{what} has {} indices, not a multiple of 3",
            indices.len()
        )));
    }
    if let Some(i) = indices.iter().position(|&v| v as usize >= vertices) {
        return Err(RenderError::InvalidFrame(format!(
            "{what}: index {i} is {} but there are only {vertices} vertices",
            indices[i]
        )));
    }
    Ok(())
}

/// What [`Renderer::render`] read back.
///
/// ```
/// use shadow_volume::render::FrameOutput;
/// let out = FrameOutput {
///     width: 2,
///     height: 1,
///     stencil: vec![vec![0, 1]],
///     color: vec![[0, 0, 0, 255]; 2],
///     shadow_maps: vec![None],
/// };
/// assert_eq!(out.stencil_at(0, 1, 0), Some(1));
/// assert_eq!(out.stencil_at(1, 0, 0), None);
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameOutput {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// One `width × height` stencil image per light, row-major, top row
    /// first: the wrapped count of volumes each pixel's surface is in
    /// (values ≥ 128 are negative counts as `i8`).
    pub stencil: Vec<Vec<u8>>,
    /// The lit image (RGBA8, linear), row-major, top row first.
    pub color: Vec<[u8; 4]>,
    /// Per light, where it asked for [`FrameLight::shadow_map`]: the
    /// shadow-mapping baseline per pixel, 1 = shadowed, 0 = lit or no
    /// surface, row-major, top row first.
    pub shadow_maps: Vec<Option<Vec<u8>>>,
}

impl FrameOutput {
    fn index(&self, x: u32, y: u32) -> Option<usize> {
        (x < self.width && y < self.height).then(|| y as usize * self.width as usize + x as usize)
    }

    /// Light `light`'s stencil value at pixel `(x, y)` (from the top left).
    ///
    /// ```
    /// # use shadow_volume::render::FrameOutput;
    /// let out = FrameOutput { width: 1, height: 1, stencil: vec![vec![255]], color: vec![[0; 4]], shadow_maps: vec![] };
    /// assert_eq!(out.stencil_at(0, 0, 0).map(|s| s as i8), Some(-1));
    /// ```
    #[must_use]
    pub fn stencil_at(&self, light: usize, x: u32, y: u32) -> Option<u8> {
        let i = self.index(x, y)?;
        self.stencil.get(light)?.get(i).copied()
    }

    /// The lit image's pixel `(x, y)` (from the top left).
    ///
    /// ```
    /// # use shadow_volume::render::FrameOutput;
    /// let out = FrameOutput { width: 1, height: 1, stencil: vec![], color: vec![[9, 8, 7, 255]], shadow_maps: vec![] };
    /// assert_eq!(out.color_at(0, 0), Some([9, 8, 7, 255]));
    /// ```
    #[must_use]
    pub fn color_at(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        self.color.get(self.index(x, y)?).copied()
    }
}

/// The wgpu objects of one headless device, its pipelines, and what it
/// reports about itself. Cheap to share: [`Renderer::render`] takes
/// `&self` and may be called from several threads.
///
/// ```no_run
/// use shadow_volume::render::Renderer;
/// match Renderer::new() {
///     Ok(renderer) => println!("rendering on {}", renderer.adapter()),
///     Err(e) => eprintln!("{e}"), // names mesa-vulkan-drivers where nothing was found
/// }
/// ```
#[derive(Debug)]
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    report: AdapterReport,
    depth_format: wgpu::TextureFormat,
    readback: StencilReadback,
    pipelines: Pipelines,
    uniform_stride: u64,
    max_dimension: u32,
    max_buffer_size: u64,
    sink: Arc<Mutex<ErrorSink>>,
}

/// Errors wgpu reports outside an error scope, and device loss.
#[derive(Debug, Default)]
struct ErrorSink {
    uncaptured: Vec<String>,
    lost: Option<String>,
}

fn lock(sink: &Mutex<ErrorSink>) -> std::sync::MutexGuard<'_, ErrorSink> {
    sink.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Validation, out-of-memory and internal error scopes, popped innermost
/// first (fields drop in declaration order, so an early return pops them in
/// the right order too).
struct ErrorScopes {
    internal: wgpu::ErrorScopeGuard,
    out_of_memory: wgpu::ErrorScopeGuard,
    validation: wgpu::ErrorScopeGuard,
}

impl ErrorScopes {
    fn push(device: &wgpu::Device) -> Self {
        let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out_of_memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let internal = device.push_error_scope(wgpu::ErrorFilter::Internal);
        Self {
            internal,
            out_of_memory,
            validation,
        }
    }

    /// The first error caught, as text.
    fn pop(self) -> Option<String> {
        let Self {
            internal,
            out_of_memory,
            validation,
        } = self;
        let internal = internal.pop();
        let out_of_memory = out_of_memory.pop();
        let validation = validation.pop();
        let errors = [
            pollster::block_on(validation),
            pollster::block_on(out_of_memory),
            pollster::block_on(internal),
        ];
        errors.into_iter().flatten().map(|e| e.to_string()).next()
    }
}

impl Renderer {
    /// A headless renderer on the first adapter that works: Vulkan, then
    /// GL; [`BACKEND_ENV`] (`SHADOW_VOLUME_BACKEND=vulkan|gl`) forces one.
    ///
    /// # Errors
    ///
    /// [`RenderError::NoAdapter`] (naming `mesa-vulkan-drivers`) when no
    /// backend has an adapter, [`RenderError::Device`] when one has but no
    /// device could be made, [`RenderError::Config`] for a bad variable.
    ///
    /// ```no_run
    /// let renderer = shadow_volume::render::Renderer::new()?;
    /// println!("{}", renderer.adapter());
    /// # Ok::<(), shadow_volume::render::RenderError>(())
    /// ```
    pub fn new() -> Result<Self, RenderError> {
        Self::with_options(RendererOptions::from_env()?)
    }

    /// A headless renderer with explicit options (the environment is not
    /// read).
    ///
    /// # Errors
    ///
    /// As [`Renderer::new`], and [`RenderError::Config`] when
    /// [`StencilReadback::Copy`] is asked of an adapter that cannot copy
    /// stencil to a buffer.
    ///
    /// ```no_run
    /// use shadow_volume::render::{Renderer, RendererOptions, StencilReadback};
    /// let options = RendererOptions::DEFAULT.with_stencil_readback(StencilReadback::ColourPass);
    /// let renderer = Renderer::with_options(options)?;
    /// assert_eq!(renderer.adapter().stencil_readback, "colour-pass");
    /// # Ok::<(), shadow_volume::render::RenderError>(())
    /// ```
    pub fn with_options(options: RendererOptions) -> Result<Self, RenderError> {
        if wgpu::Instance::enabled_backend_features().is_empty() {
            return Err(RenderError::NoAdapter {
                tried: "nothing: this build enables no wgpu backend for this platform".into(),
                hint: NO_ADAPTER_HINT.into(),
            });
        }
        let mut tried = Vec::new();
        let mut device_error = None;
        for &backends in options.backend.attempts() {
            let name = if backends == wgpu::Backends::VULKAN {
                "Vulkan"
            } else {
                "GL"
            };
            let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
                backends,
                flags: wgpu::InstanceFlags::default().with_env(),
                ..wgpu::InstanceDescriptor::new_without_display_handle()
            });
            let adapter =
                pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::HighPerformance,
                    force_fallback_adapter: false,
                    compatible_surface: None,
                    ..Default::default()
                }));
            match adapter {
                Ok(adapter) => match Self::from_adapter(&adapter, options) {
                    Ok(renderer) => return Ok(renderer),
                    Err(e @ RenderError::Config(_)) => return Err(e),
                    Err(e) => {
                        tried.push(format!("{name}: {}: {e}", adapter.get_info().name));
                        device_error = Some(e);
                    }
                },
                Err(e) => tried.push(format!("{name}: {e}")),
            }
        }
        Err(device_error.unwrap_or_else(|| RenderError::NoAdapter {
            tried: tried.join("; "),
            hint: NO_ADAPTER_HINT.into(),
        }))
    }

    fn from_adapter(
        adapter: &wgpu::Adapter,
        options: RendererOptions,
    ) -> Result<Self, RenderError> {
        let info = adapter.get_info();
        let wanted = wgpu::Features::DEPTH32FLOAT_STENCIL8 | wgpu::Features::DEPTH_CLIP_CONTROL;
        let features = adapter.features() & wanted;
        let depth_format = if features.contains(wgpu::Features::DEPTH32FLOAT_STENCIL8) {
            wgpu::TextureFormat::Depth32FloatStencil8
        } else {
            wgpu::TextureFormat::Depth24PlusStencil8
        };
        let unclipped_depth = features.contains(wgpu::Features::DEPTH_CLIP_CONTROL);
        let can_copy = adapter
            .get_downlevel_capabilities()
            .flags
            .contains(wgpu::DownlevelFlags::DEPTH_TEXTURE_AND_BUFFER_COPIES);
        let readback = match (options.stencil_readback, can_copy) {
            (StencilReadback::Auto | StencilReadback::Copy, true) => StencilReadback::Copy,
            (StencilReadback::Auto | StencilReadback::ColourPass, _) => StencilReadback::ColourPass,
            (StencilReadback::Copy, false) => {
                return Err(RenderError::Config(format!(
                    "{} ({:?}) cannot copy depth/stencil textures to buffers \
                     (DEPTH_TEXTURE_AND_BUFFER_COPIES); use the colour-pass readback",
                    info.name, info.backend
                )))
            }
        };
        let limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("shadow-volume renderer"),
            required_features: features,
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device(format!("cannot create a device: {e}")))?;

        let sink = Arc::new(Mutex::new(ErrorSink::default()));
        let uncaptured = Arc::clone(&sink);
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            lock(&uncaptured).uncaptured.push(e.to_string());
        }));
        let lost = Arc::clone(&sink);
        device.set_device_lost_callback(move |reason, message| {
            lock(&lost).lost = Some(format!("{reason:?}: {message}"));
        });

        let scopes = ErrorScopes::push(&device);
        let pipelines = Pipelines::new(
            &device,
            depth_format,
            unclipped_depth,
            readback == StencilReadback::ColourPass,
        );
        if let Some(e) = scopes.pop() {
            return Err(RenderError::Device(format!("creating the pipelines: {e}")));
        }

        let alignment = u64::from(limits.min_uniform_buffer_offset_alignment.max(1));
        let uniform_stride = UNIFORM_SIZE.div_ceil(alignment) * alignment;
        let report = AdapterReport {
            name: info.name.clone(),
            backend: format!("{:?}", info.backend),
            driver: info.driver.clone(),
            driver_info: info.driver_info.clone(),
            device_type: format!("{:?}", info.device_type),
            depth_format: format!("{depth_format:?}"),
            unclipped_depth,
            stencil_readback: readback.name().into(),
        };
        Ok(Self {
            device,
            queue,
            report,
            depth_format,
            readback,
            pipelines,
            uniform_stride,
            max_dimension: limits.max_texture_dimension_2d,
            max_buffer_size: limits.max_buffer_size,
            sink,
        })
    }

    /// What the renderer runs on.
    ///
    /// ```no_run
    /// let renderer = shadow_volume::render::Renderer::new()?;
    /// let report = renderer.adapter();
    /// println!("{} on {}: depth {}", report.name, report.backend, report.depth_format);
    /// # Ok::<(), shadow_volume::render::RenderError>(())
    /// ```
    #[must_use]
    pub fn adapter(&self) -> &AdapterReport {
        &self.report
    }

    /// Renders one frame and reads back one stencil image per light and
    /// the lit image. Blocks until the GPU is done.
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] (see [`Frame::validate`], and images
    /// or buffers beyond the adapter's limits), [`RenderError::Device`]
    /// for errors wgpu reports or a lost device, [`RenderError::Readback`]
    /// when mapping or waiting fails.
    ///
    /// ```no_run
    /// use shadow_volume::render::{Frame, Renderer};
    /// let renderer = Renderer::new()?;
    /// let out = renderer.render(&Frame {
    ///     width: 32,
    ///     height: 32,
    ///     view_proj: glam::Mat4::perspective_infinite_reverse_rh(1.0, 1.0, 0.1),
    ///     scene_positions: &[],
    ///     scene_indices: &[],
    ///     ambient: [0.0; 3],
    ///     lights: &[],
    /// })?;
    /// assert!(out.color.iter().all(|&c| c == [0, 0, 0, 255]));
    /// # Ok::<(), shadow_volume::render::RenderError>(())
    /// ```
    pub fn render(&self, frame: &Frame<'_>) -> Result<FrameOutput, RenderError> {
        frame.validate()?;
        if let Some(lost) = &lock(&self.sink).lost {
            return Err(RenderError::Device(format!("the device was lost: {lost}")));
        }
        let (width, height) = (frame.width, frame.height);
        if width > self.max_dimension || height > self.max_dimension {
            return Err(RenderError::InvalidFrame(format!(
                "the image is {width}×{height}; this adapter allows at most {0}×{0}",
                self.max_dimension
            )));
        }
        let geometry = Geometry::gather(frame)?;
        let with_maps: Vec<bool> = frame
            .lights
            .iter()
            .map(|l| l.shadow_map.is_some())
            .collect();
        for (l, light) in frame.lights.iter().enumerate() {
            if let Some(map) = light.shadow_map {
                if map.size > self.max_dimension {
                    return Err(RenderError::InvalidFrame(format!(
                        "light {l}'s shadow map is {0}²; this adapter allows at most {1}²",
                        map.size, self.max_dimension
                    )));
                }
            }
        }
        let layout = ReadbackLayout::new(width, height, frame.lights.len(), &with_maps)?;
        let uniform_bytes = self.uniform_stride * (1 + frame.lights.len() as u64);
        for (what, size) in [
            ("vertex", geometry.vertices.len() as u64 * 16),
            ("index", geometry.indices.len() as u64 * 4),
            ("uniform", uniform_bytes),
            ("readback", layout.total),
        ] {
            if size > self.max_buffer_size {
                return Err(RenderError::InvalidFrame(format!(
                    "the {what} buffer would take {size} bytes; this adapter allows {}",
                    self.max_buffer_size
                )));
            }
        }
        if uniform_bytes > u64::from(u32::MAX) {
            return Err(RenderError::InvalidFrame(format!(
                "{} lights are too many for one frame",
                frame.lights.len()
            )));
        }

        let scopes = ErrorScopes::push(&self.device);
        let device = &self.device;
        let buffer = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(16),
                usage,
                mapped_at_creation: false,
            })
        };
        let copy_dst = wgpu::BufferUsages::COPY_DST;
        let vertices = buffer(
            "vertices",
            geometry.vertices.len() as u64 * 16,
            wgpu::BufferUsages::VERTEX | copy_dst,
        );
        let indices = buffer(
            "indices",
            geometry.indices.len() as u64 * 4,
            wgpu::BufferUsages::INDEX | copy_dst,
        );
        let uniforms = buffer(
            "uniforms",
            uniform_bytes,
            wgpu::BufferUsages::UNIFORM | copy_dst,
        );
        let readback = buffer(
            "readback",
            layout.total,
            wgpu::BufferUsages::MAP_READ | copy_dst,
        );
        if !geometry.vertices.is_empty() {
            self.queue
                .write_buffer(&vertices, 0, bytemuck::cast_slice(&geometry.vertices));
        }
        if !geometry.indices.is_empty() {
            self.queue
                .write_buffer(&indices, 0, bytemuck::cast_slice(&geometry.indices));
        }
        self.queue
            .write_buffer(&uniforms, 0, &self.uniform_bytes(frame));
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("uniforms"),
            layout: &self.pipelines.bind_group_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &uniforms,
                    offset: 0,
                    size: wgpu::BufferSize::new(UNIFORM_SIZE),
                }),
            }],
        });
        let slot = |entry: usize| UniformSlot {
            bind_group: &bind_group,
            // Fits: uniform_bytes ≤ u32::MAX was checked above.
            offset: (self.uniform_stride * entry as u64) as u32,
        };
        let targets = self.targets(
            width,
            height,
            !frame.lights.is_empty(),
            with_maps.contains(&true),
        );
        let maps = self.shadow_map_resources(frame);
        let scene = GpuScene {
            vertices: &vertices,
            indices: &indices,
            index_range: geometry.scene.clone(),
        };

        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("shadow-volume frame"),
        });
        passes::depth_ambient_pass(&mut encoder, &self.pipelines, &targets, &scene, slot(0));
        for (l, draws) in geometry.volumes.iter().enumerate() {
            let volumes: Vec<GpuVolume<'_>> = draws
                .iter()
                .map(|(range, method)| GpuVolume {
                    vertices: &vertices,
                    indices: &indices,
                    index_range: range.clone(),
                    method: *method,
                })
                .collect();
            let uniforms = slot(l + 1);
            passes::stencil_pass(&mut encoder, &self.pipelines, &targets, &volumes, uniforms);
            let offset = layout.stencil_offset(l);
            match self.readback {
                StencilReadback::ColourPass => passes::stencil_through_colour(
                    &mut encoder,
                    &self.pipelines,
                    &targets,
                    &readback,
                    offset,
                    layout.stencil_row,
                ),
                _ => passes::copy_stencil(
                    &mut encoder,
                    &targets,
                    &readback,
                    offset,
                    layout.stencil_row,
                ),
            }
            passes::lighting_pass(&mut encoder, &self.pipelines, &targets, &scene, uniforms);
            if let Some(map) = &maps[l] {
                passes::shadow_depth_pass(
                    &mut encoder,
                    &map.pipeline,
                    &map.depth_view,
                    &scene,
                    UniformSlot {
                        bind_group: &map.uniforms,
                        offset: 0,
                    },
                );
                passes::shadow_test_pass(
                    &mut encoder,
                    &self.pipelines,
                    &targets,
                    &scene,
                    uniforms,
                    &map.test,
                    &readback,
                    layout.shadow_map_offset(l),
                    layout.stencil_row,
                );
            }
        }
        passes::copy_color(&mut encoder, &targets, &readback, 0, layout.color_row);
        let submission = self.queue.submit([encoder.finish()]);

        if let Some(e) = scopes.pop() {
            return Err(RenderError::Device(e));
        }
        self.take_uncaptured()?;
        let bytes = self.map_and_read(&readback, submission)?;
        Ok(layout.unpack(&bytes, frame.lights.len(), &with_maps))
    }

    /// Per light that asks for a shadow map: its depth map, biased depth
    /// pipeline, light-space uniforms and the test pass's bind group.
    fn shadow_map_resources(&self, frame: &Frame<'_>) -> Vec<Option<ShadowMapResources>> {
        let (mut min, mut max) = (glam::Vec3::splat(f32::MAX), glam::Vec3::splat(f32::MIN));
        for p in frame.scene_positions {
            let p = glam::Vec3::from_array(*p);
            min = min.min(p);
            max = max.max(p);
        }
        if frame.scene_positions.is_empty() {
            (min, max) = (glam::Vec3::splat(-1.0), glam::Vec3::ONE);
        }
        frame
            .lights
            .iter()
            .map(|light| {
                let params = light.shadow_map?;
                let device = &self.device;
                let view_proj = light_view_proj(light.light, min, max);
                let block = Uniforms {
                    view_proj: view_proj.to_cols_array_2d(),
                    eye: [0.0; 4],
                    ambient: [0.0; 4],
                    light: light.light.to_array(),
                    color: [0.0; 4],
                };
                let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("shadow map uniforms"),
                    size: UNIFORM_SIZE,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                self.queue
                    .write_buffer(&buffer, 0, bytemuck::bytes_of(&block));
                let depth = device.create_texture(&wgpu::TextureDescriptor {
                    label: Some("shadow map"),
                    size: wgpu::Extent3d {
                        width: params.size,
                        height: params.size,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: SHADOW_DEPTH_FORMAT,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                        | wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                });
                let depth_view = depth.create_view(&wgpu::TextureViewDescriptor::default());
                let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
                    label: Some("shadow map comparison"),
                    address_mode_u: wgpu::AddressMode::ClampToEdge,
                    address_mode_v: wgpu::AddressMode::ClampToEdge,
                    address_mode_w: wgpu::AddressMode::ClampToEdge,
                    mag_filter: wgpu::FilterMode::Nearest,
                    min_filter: wgpu::FilterMode::Nearest,
                    compare: Some(wgpu::CompareFunction::LessEqual),
                    ..Default::default()
                });
                let binding = wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(UNIFORM_SIZE),
                });
                let uniforms = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("shadow map light uniforms"),
                    layout: &self.pipelines.bind_group_layout,
                    entries: &[wgpu::BindGroupEntry {
                        binding: 0,
                        resource: binding.clone(),
                    }],
                });
                let test = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("shadow map test"),
                    layout: &self.pipelines.shadow_bind_group_layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: binding,
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: wgpu::BindingResource::TextureView(&depth_view),
                        },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: wgpu::BindingResource::Sampler(&sampler),
                        },
                    ],
                });
                let pipeline = self.pipelines.shadow_depth(
                    device,
                    wgpu::DepthBiasState {
                        constant: params.constant,
                        slope_scale: params.slope_scale,
                        clamp: params.clamp,
                    },
                );
                Some(ShadowMapResources {
                    depth_view,
                    pipeline,
                    uniforms,
                    test,
                })
            })
            .collect()
    }

    /// The uniform blocks: entry 0 the scene's, entry `l + 1` light `l`'s.
    fn uniform_bytes(&self, frame: &Frame<'_>) -> Vec<u8> {
        let base = Uniforms {
            view_proj: frame.view_proj.to_cols_array_2d(),
            eye: eye_of(frame.view_proj).to_array(),
            ambient: [frame.ambient[0], frame.ambient[1], frame.ambient[2], ALBEDO],
            light: [0.0; 4],
            color: [0.0; 4],
        };
        let stride = self.uniform_stride as usize;
        let mut bytes = vec![0u8; stride * (1 + frame.lights.len())];
        let blocks = std::iter::once(base).chain(frame.lights.iter().map(|l| Uniforms {
            light: l.light.to_array(),
            color: [l.color[0], l.color[1], l.color[2], 0.0],
            ..base
        }));
        for (chunk, block) in bytes.chunks_exact_mut(stride).zip(blocks) {
            chunk[..UNIFORM_SIZE as usize].copy_from_slice(bytemuck::bytes_of(&block));
        }
        bytes
    }

    fn targets(&self, width: u32, height: u32, lights: bool, shadow_maps: bool) -> Targets {
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label: &str, format, usage| {
            self.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let copy_src = wgpu::TextureUsages::COPY_SRC;
        let color = texture("colour", COLOR_FORMAT, attachment | copy_src);
        let depth_usage = if self.readback == StencilReadback::Copy {
            attachment | copy_src
        } else {
            attachment
        };
        let depth = texture("depth-stencil", self.depth_format, depth_usage);
        let bits = (self.readback == StencilReadback::ColourPass && lights).then(|| {
            let bits = texture("stencil bits", BITS_FORMAT, attachment | copy_src);
            let view = bits.create_view(&wgpu::TextureViewDescriptor::default());
            (bits, view)
        });
        let shadow = shadow_maps.then(|| {
            let shadow = texture("shadow map test", BITS_FORMAT, attachment | copy_src);
            let view = shadow.create_view(&wgpu::TextureViewDescriptor::default());
            (shadow, view)
        });
        Targets {
            shadow,
            width,
            height,
            color_view: color.create_view(&wgpu::TextureViewDescriptor::default()),
            color,
            depth_view: depth.create_view(&wgpu::TextureViewDescriptor::default()),
            depth,
            bits,
        }
    }

    fn take_uncaptured(&self) -> Result<(), RenderError> {
        let mut sink = lock(&self.sink);
        if let Some(lost) = &sink.lost {
            return Err(RenderError::Device(format!("the device was lost: {lost}")));
        }
        if sink.uncaptured.is_empty() {
            return Ok(());
        }
        let errors = std::mem::take(&mut sink.uncaptured);
        Err(RenderError::Device(errors.join("; ")))
    }

    fn map_and_read(
        &self,
        buffer: &wgpu::Buffer,
        submission: wgpu::SubmissionIndex,
    ) -> Result<Vec<u8>, RenderError> {
        let (sender, receiver) = mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, .., move |result| {
            // The receiver outlives the poll below; nothing to do if not.
            let _ = sender.send(result);
        });
        let mut submission = Some(submission);
        let mut polls = 0;
        let result = loop {
            self.device
                .poll(wgpu::PollType::Wait {
                    submission_index: submission.take(),
                    timeout: Some(GPU_TIMEOUT),
                })
                .map_err(|e| RenderError::Readback(format!("waiting for the GPU: {e}")))?;
            match receiver.try_recv() {
                Ok(result) => break result,
                Err(mpsc::TryRecvError::Empty) => {
                    // The callback runs on a later poll; a lost device never
                    // calls it.
                    if let Some(lost) = &lock(&self.sink).lost {
                        return Err(RenderError::Device(format!("the device was lost: {lost}")));
                    }
                    polls += 1;
                    if polls > MAX_EXTRA_POLLS {
                        return Err(RenderError::Readback(format!(
                            "the buffer was not mapped after {polls} waits for an idle GPU"
                        )));
                    }
                    std::thread::yield_now();
                }
                Err(mpsc::TryRecvError::Disconnected) => {
                    return Err(RenderError::Readback(
                        "the map callback was dropped without an answer".into(),
                    ))
                }
            }
        };
        result.map_err(|e| RenderError::Readback(format!("mapping the readback buffer: {e}")))?;
        let bytes = buffer
            .get_mapped_range(..)
            .map_err(|e| RenderError::Readback(format!("reading the mapped buffer: {e}")))?
            .to_vec();
        buffer.unmap();
        Ok(bytes)
    }
}

/// The eye as a homogeneous point (perspective: `(x, y, z, 1)`) or, for an
/// orthographic camera, the direction towards the viewer (`w = 0`): the
/// point whose clip coordinates are `(0, 0, c, 0)`.
fn eye_of(view_proj: Mat4) -> Vec4 {
    let e = view_proj.inverse() * Vec4::Z;
    let scale = e.truncate().length().max(f32::MIN_POSITIVE);
    if e.w.abs() > 1e-6 * scale {
        return e / e.w;
    }
    // Towards the viewer, reverse-Z depth grows.
    let d = e.truncate();
    let d = if (view_proj * d.extend(0.0)).z < 0.0 {
        -d
    } else {
        d
    };
    d.extend(0.0)
}

/// One light's shadow-map baseline on the GPU.
struct ShadowMapResources {
    depth_view: wgpu::TextureView,
    pipeline: wgpu::RenderPipeline,
    /// Group 0 with the light's view_proj (depth pass).
    uniforms: wgpu::BindGroup,
    /// Group 1 of the test pass.
    test: wgpu::BindGroup,
}

/// The frame's geometry in one vertex and one index buffer: the scene
/// (w = 1) first, then every volume, its indices rebased.
struct Geometry {
    vertices: Vec<[f32; 4]>,
    indices: Vec<u32>,
    scene: Range<u32>,
    /// Per light, per drawn volume: its index range and method.
    volumes: Vec<Vec<(Range<u32>, Method)>>,
}

impl Geometry {
    fn gather(frame: &Frame<'_>) -> Result<Self, RenderError> {
        let too_big = || {
            RenderError::InvalidFrame("the frame has more than 2³² − 1 vertices or indices".into())
        };
        let mut vertices: Vec<[f32; 4]> = frame
            .scene_positions
            .iter()
            .map(|p| [p[0], p[1], p[2], 1.0])
            .collect();
        let mut indices = frame.scene_indices.to_vec();
        let scene = 0..u32::try_from(indices.len()).map_err(|_| too_big())?;
        let mut volumes = Vec::with_capacity(frame.lights.len());
        for light in frame.lights {
            let mut draws = Vec::new();
            for volume in light.volumes {
                if volume.method == Method::None || volume.indices.is_empty() {
                    continue;
                }
                let base = u32::try_from(vertices.len()).map_err(|_| too_big())?;
                // Every rebased index stays below this (validated in range).
                u32::try_from(vertices.len() + volume.positions.len()).map_err(|_| too_big())?;
                let start = u32::try_from(indices.len()).map_err(|_| too_big())?;
                vertices.extend_from_slice(volume.positions);
                indices.extend(volume.indices.iter().map(|&i| i + base));
                let end = u32::try_from(indices.len()).map_err(|_| too_big())?;
                draws.push((start..end, volume.method));
            }
            volumes.push(draws);
        }
        Ok(Self {
            vertices,
            indices,
            scene,
            volumes,
        })
    }
}

/// Where the images sit in the one readback buffer: colour first, then one
/// stencil image per light, then one shadow-map image per light (only where
/// some light has one), rows padded to 256 bytes.
struct ReadbackLayout {
    width: u32,
    height: u32,
    lights: usize,
    color_row: u32,
    stencil_row: u32,
    total: u64,
}

impl ReadbackLayout {
    fn new(width: u32, height: u32, lights: usize, maps: &[bool]) -> Result<Self, RenderError> {
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let pad = |bytes: u64| {
            u32::try_from(bytes.div_ceil(u64::from(align)) * u64::from(align)).map_err(|_| {
                RenderError::InvalidFrame(format!("a {width}-pixel row is too long to copy"))
            })
        };
        let color_row = pad(u64::from(width) * 4)?;
        let stencil_row = pad(u64::from(width))?;
        let images = if maps.contains(&true) {
            2 * lights as u64
        } else {
            lights as u64
        };
        let total = u64::from(height)
            .checked_mul(u64::from(color_row) + images * u64::from(stencil_row))
            .ok_or_else(|| {
                RenderError::InvalidFrame(format!(
                    "{width}×{height} images for {lights} lights overflow a buffer size"
                ))
            })?;
        Ok(Self {
            width,
            height,
            lights,
            color_row,
            stencil_row,
            total,
        })
    }

    fn stencil_offset(&self, light: usize) -> u64 {
        u64::from(self.color_row) * u64::from(self.height)
            + light as u64 * u64::from(self.stencil_row) * u64::from(self.height)
    }

    fn shadow_map_offset(&self, light: usize) -> u64 {
        self.stencil_offset(self.lights + light)
    }

    fn unpack(&self, bytes: &[u8], lights: usize, maps: &[bool]) -> FrameOutput {
        let (w, h) = (self.width as usize, self.height as usize);
        let rows = |offset: u64, row: u32, bpp: usize| {
            let (offset, row) = (offset as usize, row as usize);
            (0..h)
                .flat_map(move |y| {
                    let start = offset + y * row;
                    bytes.get(start..start + w * bpp).unwrap_or(&[])
                })
                .copied()
        };
        let color_bytes: Vec<u8> = rows(0, self.color_row, 4).collect();
        let color = color_bytes
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect();
        let stencil = (0..lights)
            .map(|l| rows(self.stencil_offset(l), self.stencil_row, 1).collect())
            .collect();
        let shadow_maps = (0..lights)
            .map(|l| {
                maps.get(l).copied().unwrap_or(false).then(|| {
                    rows(self.shadow_map_offset(l), self.stencil_row, 1)
                        .map(|v| u8::from(v >= 128))
                        .collect()
                })
            })
            .collect();
        FrameOutput {
            width: self.width,
            height: self.height,
            stencil,
            color,
            shadow_maps,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_adapter_names_the_debian_package() {
        let e = RenderError::NoAdapter {
            tried: "Vulkan: none".into(),
            hint: NO_ADAPTER_HINT.into(),
        };
        assert!(e.to_string().contains("mesa-vulkan-drivers"), "{e}");
    }

    #[test]
    fn readback_layout_pads_rows() {
        let layout = ReadbackLayout::new(3, 2, 2, &[false, false]).unwrap();
        assert_eq!((layout.color_row, layout.stencil_row), (256, 256));
        assert_eq!(layout.total, 256 * 2 * 3);
        let mut bytes = vec![0u8; layout.total as usize];
        bytes[layout.stencil_offset(1) as usize + 256 + 2] = 7; // light 1, (2, 1)
        bytes[4] = 9; // colour (1, 0).r
        let out = layout.unpack(&bytes, 2, &[false, false]);
        assert_eq!(out.stencil_at(1, 2, 1), Some(7));
        assert_eq!(out.stencil[0], vec![0; 6]);
        assert_eq!(out.color_at(1, 0), Some([9, 0, 0, 0]));
    }

    #[test]
    fn eye_of_a_perspective_camera() {
        let eye = glam::Vec3::new(1.0, -2.0, 3.0);
        let vp = Mat4::perspective_infinite_reverse_rh(1.0, 1.5, 0.1)
            * Mat4::look_at_rh(eye, glam::Vec3::ZERO, glam::Vec3::Z);
        let e = eye_of(vp);
        assert!((e.truncate() - eye).length() < 1e-3, "{e}");
        assert_eq!(e.w, 1.0);
    }

    #[test]
    fn eye_of_an_orthographic_camera_points_at_the_viewer() {
        let eye = glam::Vec3::new(0.0, 0.0, 5.0);
        // Reverse-Z orthographic: near and far swapped.
        let vp = Mat4::orthographic_rh(-1.0, 1.0, -1.0, 1.0, 100.0, 0.1)
            * Mat4::look_at_rh(eye, glam::Vec3::ZERO, glam::Vec3::Y);
        let e = eye_of(vp);
        assert_eq!(e.w, 0.0);
        assert!(e.truncate().normalize().dot(glam::Vec3::Z) > 0.999, "{e}");
    }
}
