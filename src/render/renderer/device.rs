//! The headless device: which backend and adapter ([`BackendChoice`],
//! [`RendererOptions`], [`AdapterReport`]), [`Renderer`] creation, and the
//! error scopes and uncaptured-error sink that every GPU call goes through.

use std::fmt;
use std::sync::{Arc, Mutex};

use crate::render::engine::depth_rules::fragment_depth;
use crate::render::engine::states::DepthConvention;
use crate::render::engine::stencil::{ShadowVolumePass, VolumePassConfig};
use crate::render::error::RenderError;
use crate::render::renderer::pipelines::{Pipelines, UNIFORM_SIZE};

/// The environment variable that forces a backend: `vulkan` or `gl`
/// (`auto` or empty: Vulkan first, then GL).
pub const BACKEND_ENV: &str = "SHADOW_VOLUME_BACKEND";

/// What [`RenderError::NoAdapter`] suggests.
const NO_ADAPTER_HINT: &str = "install Mesa's CPU drivers: `apt-get install mesa-vulkan-drivers` \
     (lavapipe, Vulkan) — or libegl1 and libgl1-mesa-dri for GL (llvmpipe); \
     SHADOW_VOLUME_BACKEND=vulkan|gl forces one backend, and SHADOW_VOLUME_SKIP_GPU=1 \
     skips the GPU tests";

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

/// How the stencil counts get from the GPU to
/// [`FrameOutput::stencil`](crate::render::FrameOutput::stencil).
///
/// ```
/// use shadow_volume::render::StencilReadback;
/// assert_eq!(StencilReadback::default(), StencilReadback::Auto);
/// assert_eq!(StencilReadback::ColorPass.name(), "colour-pass");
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
    ColorPass,
}

impl StencilReadback {
    /// `auto`, `copy` or `colour-pass`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Copy => "copy",
            Self::ColorPass => "colour-pass",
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
///     .with_stencil_readback(StencilReadback::ColorPass);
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
///
/// Per frame, one command encoder and one submission, one function per pass
/// (`passes.rs`):
///
/// 1. depth + ambient pre-pass of the scene (colour = ambient × [`ALBEDO`](crate::render::ALBEDO));
/// 2. per light: clear the stencil, count its volumes (two-sided stencil,
///    wrapping ops, no colour, no depth writes, no culling), read the
///    stencil back (a copy of the stencil aspect, or on adapters without
///    depth/stencil copies such as GL, one stencil-tested full-screen draw
///    per bit into an R8 target), then add the light's Lambert term where
///    the stencil is 0 (redrawing the scene at `Equal` depth, `One + One`);
///    Where the light asks for [`FrameLight::shadow_map`](crate::render::FrameLight::shadow_map), the
///    shadow-mapping baseline follows: a biased depth-only pass from the
///    light, then a camera pass at `Equal` depth testing each pixel against
///    the map into an R8 target, read back as [`FrameOutput::shadow_maps`](crate::render::FrameOutput::shadow_maps)
///    (see [`ShadowMapParams`](crate::render::ShadowMapParams));
/// 3. read the colour target back.
///
/// The readback follows the wgpu examples' headless pattern (`capture`,
/// `render_to_texture`): copy into a `MAP_READ` buffer with rows padded to
/// [`wgpu::COPY_BYTES_PER_ROW_ALIGNMENT`], `map_async`, `Device::poll`,
/// strip the padding.
///
/// ```no_run
/// use glam::{Mat4, Vec3};
/// use shadow_volume::render::{Frame, FrameLight, Renderer, VolumeDraw};
/// use shadow_volume::{Method, mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
///
/// let caster = Caster::new(&shapes::cube(Vec3::new(-0.5, -0.5, 1.0), Vec3::new(0.5, 0.5, 2.0)));
/// let light = Light::point(Vec3::new(0.0, 0.0, 6.0))?;
/// let volume = VolumeBuilder::new().build_buffers(&caster, light, &VolumeOptions::DEFAULT)?.buffers;
/// // The caster's welded geometry is part of the scene: its light cap then
/// // coincides with it bit for bit.
/// let scene: Vec<[f32; 3]> = caster.adjacency().positions().iter().map(|p| p.to_array()).collect();
/// let indices: Vec<u32> = caster.adjacency().triangles().iter().flatten().copied().collect();
/// let volumes = [VolumeDraw::from_buffers(&volume, Method::ZFail)?];
/// let lights = [FrameLight { light: light.homogeneous(), color: [0.8; 3], volumes: &volumes, shadow_map: None, spot: None, scissor: None }];
/// let frame = Frame {
///     width: 256,
///     height: 192,
///     view_proj: Mat4::perspective_infinite_reverse_rh(1.0, 4.0 / 3.0, 0.1)
///         * Mat4::look_at_rh(Vec3::new(4.0, -5.0, 4.0), Vec3::ZERO, Vec3::Z),
///     scene_positions: &scene,
///     scene_indices: &indices,
///     ambient: [0.1; 3],
///     lights: &lights,
/// };
/// let renderer = Renderer::new()?;
/// println!("{}", renderer.adapter());
/// let out = renderer.render(&frame)?;
/// assert_eq!(out.stencil.len(), 1);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct Renderer {
    pub(in crate::render) device: wgpu::Device,
    pub(in crate::render) queue: wgpu::Queue,
    report: AdapterReport,
    pub(in crate::render) depth_format: wgpu::TextureFormat,
    pub(in crate::render) readback: StencilReadback,
    pub(in crate::render) pipelines: Pipelines,
    /// The stencil pass, as an engine embeds it.
    pub(in crate::render) volume_pass: ShadowVolumePass,
    pub(in crate::render) uniform_stride: u64,
    pub(in crate::render) max_dimension: u32,
    pub(in crate::render) max_buffer_size: u64,
    /// The adapter's downlevel flags (compute shaders, indirect draws).
    pub(in crate::render) downlevel: wgpu::DownlevelFlags,
    /// The backend (which vertex order and depth source it draws with;
    /// `depth_rules.rs`).
    pub(in crate::render) backend: wgpu::Backend,
    sink: Arc<Mutex<ErrorSink>>,
}

/// Errors wgpu reports outside an error scope, and device loss.
#[derive(Debug, Default)]
struct ErrorSink {
    uncaptured: Vec<String>,
    lost: Option<String>,
}

impl ErrorSink {
    /// [`RenderError::Device`] once the device is lost.
    fn check_lost(&self) -> Result<(), RenderError> {
        match &self.lost {
            Some(lost) => Err(RenderError::Device(format!("the device was lost: {lost}"))),
            None => Ok(()),
        }
    }
}

fn lock(sink: &Mutex<ErrorSink>) -> std::sync::MutexGuard<'_, ErrorSink> {
    sink.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Validation, out-of-memory and internal error scopes, popped innermost
/// first (fields drop in declaration order, so an early return pops them in
/// the right order too).
pub(in crate::render) struct ErrorScopes {
    internal: wgpu::ErrorScopeGuard,
    out_of_memory: wgpu::ErrorScopeGuard,
    validation: wgpu::ErrorScopeGuard,
}

impl ErrorScopes {
    pub(in crate::render) fn push(device: &wgpu::Device) -> Self {
        let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out_of_memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let internal = device.push_error_scope(wgpu::ErrorFilter::Internal);
        Self {
            internal,
            out_of_memory,
            validation,
        }
    }

    /// The first error caught, as text — out of memory before any other:
    /// a buffer that could not be allocated makes every later use of it a
    /// validation error, which would blame the wrong thing.
    pub(in crate::render) fn pop(self) -> Option<String> {
        let Self {
            internal,
            out_of_memory,
            validation,
        } = self;
        let internal = internal.pop();
        let out_of_memory = out_of_memory.pop();
        let validation = validation.pop();
        let (validation, out_of_memory, internal) = (
            pollster::block_on(validation),
            pollster::block_on(out_of_memory),
            pollster::block_on(internal),
        );
        if let Some(e) = out_of_memory {
            return Some(format!("out of GPU memory: {e}"));
        }
        [validation, internal]
            .into_iter()
            .flatten()
            .map(|e| e.to_string())
            .next()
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
    /// let options = RendererOptions::DEFAULT.with_stencil_readback(StencilReadback::ColorPass);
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
            (StencilReadback::Auto | StencilReadback::ColorPass, _) => StencilReadback::ColorPass,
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
        let fragment_depth = fragment_depth(info.backend);
        let pipelines = Pipelines::new(
            &device,
            depth_format,
            unclipped_depth,
            readback == StencilReadback::ColorPass,
            fragment_depth,
        );
        let volume_pass = ShadowVolumePass::new(
            &device,
            &VolumePassConfig {
                depth_stencil_format: depth_format,
                sample_count: 1,
                unclipped_depth,
                fragment_depth,
                depth: DepthConvention::ReverseZ,
            },
        )?;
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
            volume_pass,
            uniform_stride,
            max_dimension: limits.max_texture_dimension_2d,
            max_buffer_size: limits.max_buffer_size,
            downlevel: adapter.get_downlevel_capabilities().flags,
            backend: info.backend,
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

    /// [`RenderError::Device`] once the device is lost.
    pub(in crate::render) fn check_lost(&self) -> Result<(), RenderError> {
        lock(&self.sink).check_lost()
    }

    /// The device's loss, or the errors wgpu reported outside an error
    /// scope since the last call (taking them).
    pub(in crate::render) fn take_uncaptured(&self) -> Result<(), RenderError> {
        let mut sink = lock(&self.sink);
        sink.check_lost()?;
        if sink.uncaptured.is_empty() {
            return Ok(());
        }
        let errors = std::mem::take(&mut sink.uncaptured);
        Err(RenderError::Device(errors.join("; ")))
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
}
