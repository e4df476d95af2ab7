//! How a validation builds and draws the volumes, and why it can fail.

use crate::render::{RenderError, VolumePath};
use crate::vocabulary::Caps;
use crate::vocabulary::Cull;
use crate::vocabulary::Method;
use crate::vocabulary::Precision;
use crate::vocabulary::Scheme;
use crate::volume::per_light::builder::VolumeOptions;
use crate::volume::per_light::sink::VolumeError;
use crate::volume::per_mesh::caster::Caster;
use crate::volume::per_view::camera::CameraError;

/// How [`validate`](crate::validate) builds and draws the volumes.
///
/// ```
/// use shadow_volume::{Method, validate::ValidateOptions, Precision};
/// let o = ValidateOptions::DEFAULT.with_method(Some(Method::ZPass));
/// assert_eq!(o.method, Some(Method::ZPass));
/// assert_eq!(o.volume.precision, Precision::Exact);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ValidateOptions {
    /// Forces one method for every caster; `None` chooses per caster and
    /// light with [`crate::volume::choose_for_caster`].
    pub method: Option<Method>,
    /// How the volumes are built: precision, scheme and scan as for
    /// [`VolumeBuilder`](crate::VolumeBuilder). The scheme is taken per
    /// caster as [`scheme_for`] says (an open caster asked for the closed
    /// scheme gets the robust one, see
    /// [`CasterMethod::scheme`](crate::validate::CasterMethod::scheme)); the
    /// caps are always both (each method draws what it needs).
    pub volume: VolumeOptions,
    /// Test hook (feature `test-hooks`): the GPU gets each light's first
    /// drawn volume with its largest (on screen) side quad removed, a
    /// crack; the CPU keeps counting the intact volume.
    #[cfg(any(test, feature = "test-hooks"))]
    #[doc(hidden)]
    pub sabotage: bool,
    /// Also render the shadow-mapping baseline with square maps of this
    /// size (default bias, see [`ShadowMapParams`](crate::render::ShadowMapParams)) and count its
    /// mismatches against the same shadow truth; `None`: not.
    pub shadow_map: Option<u32>,
    /// Where the drawn volumes are built: the CPU builder (default), the
    /// vertex shader from each caster's static edge mesh, or the compute
    /// path. The truth always counts the CPU build (with
    /// `volume.precision`; use `Fast` to compare the same
    /// facing as the GPU's). The `sabotage` hook cracks CPU volumes only.
    pub path: VolumePath,
    /// Draw and check the scene relative to [`Scene::render_origin`]
    /// (default): camera-relative for a scene far from the world's origin,
    /// the scene as it is near it. `false` keeps world coordinates, where
    /// the GPU's `f32` view transform loses the detail of a scene far away.
    ///
    /// [`Scene::render_origin`]: crate::validate::Scene::render_origin
    pub camera_relative: bool,
    /// How much of each volume is drawn (the GPU paths build whole volumes,
    /// scissored at most): [`Cull::Clamp`] (default) cuts each at a plane
    /// beyond the last object its shadow can fall on and culls a caster
    /// whose shadow falls on none; the fill both cost is reported per
    /// light ([`LightValidation::volume_fragments`](crate::validate::LightValidation::volume_fragments)).
    pub cull: Cull,
}

impl ValidateOptions {
    /// Per-caster method choice, exact facing, automatic scheme.
    ///
    /// ```
    /// use shadow_volume::validate::ValidateOptions;
    /// assert_eq!(ValidateOptions::DEFAULT.method, None);
    /// assert_eq!(ValidateOptions::default(), ValidateOptions::DEFAULT);
    /// ```
    pub const DEFAULT: Self = Self {
        method: None,
        volume: VolumeOptions::DEFAULT,
        #[cfg(any(test, feature = "test-hooks"))]
        sabotage: false,
        shadow_map: None,
        path: VolumePath::Cpu,
        camera_relative: true,
        cull: Cull::Clamp,
    };

    /// Sets (or with `None` clears) the forced method.
    ///
    /// ```
    /// use shadow_volume::{Method, validate::ValidateOptions};
    /// assert_eq!(ValidateOptions::DEFAULT.with_method(Some(Method::ZFail)).method, Some(Method::ZFail));
    /// ```
    #[must_use]
    pub const fn with_method(mut self, method: Option<Method>) -> Self {
        self.method = method;
        self
    }

    /// Sets the precision.
    ///
    /// ```
    /// use shadow_volume::{validate::ValidateOptions, Precision};
    /// assert_eq!(ValidateOptions::DEFAULT.with_precision(Precision::F64).volume.precision, Precision::F64);
    /// ```
    #[must_use]
    pub const fn with_precision(mut self, precision: Precision) -> Self {
        self.volume = self.volume.with_precision(precision);
        self
    }

    /// Sets the scheme.
    ///
    /// ```
    /// use shadow_volume::{validate::ValidateOptions, Scheme};
    /// assert_eq!(ValidateOptions::DEFAULT.with_scheme(Scheme::Robust).volume.scheme, Scheme::Robust);
    /// ```
    #[must_use]
    pub const fn with_scheme(mut self, scheme: Scheme) -> Self {
        self.volume = self.volume.with_scheme(scheme);
        self
    }

    /// The options each caster's volume is built with: [`Self::volume`]
    /// with both caps and the scheme [`scheme_for`] gives `caster`.
    #[must_use]
    pub(crate) fn volume_for(&self, caster: &Caster) -> VolumeOptions {
        self.volume
            .with_caps(Caps::Both)
            .with_scheme(scheme_for(caster, self.volume.scheme))
    }

    /// Sets (or with `None` clears) the shadow-map baseline's size.
    ///
    /// ```
    /// use shadow_volume::validate::ValidateOptions;
    /// assert_eq!(ValidateOptions::DEFAULT.with_shadow_map(Some(512)).shadow_map, Some(512));
    /// assert_eq!(ValidateOptions::DEFAULT.shadow_map, None);
    /// ```
    #[must_use]
    pub const fn with_shadow_map(mut self, size: Option<u32>) -> Self {
        self.shadow_map = size;
        self
    }

    /// Sets where the drawn volumes are built.
    ///
    /// ```
    /// use shadow_volume::{render::VolumePath, validate::ValidateOptions};
    /// assert_eq!(ValidateOptions::DEFAULT.with_path(VolumePath::Compute).path, VolumePath::Compute);
    /// assert_eq!(ValidateOptions::DEFAULT.path, VolumePath::Cpu);
    /// ```
    #[must_use]
    pub const fn with_path(mut self, path: VolumePath) -> Self {
        self.path = path;
        self
    }

    /// Sets how much of each volume is drawn.
    ///
    /// ```
    /// use shadow_volume::{validate::ValidateOptions, Cull};
    /// assert_eq!(ValidateOptions::DEFAULT.with_cull(Cull::None).cull, Cull::None);
    /// assert_eq!(ValidateOptions::DEFAULT.cull, Cull::Clamp);
    /// ```
    #[must_use]
    pub const fn with_cull(mut self, cull: Cull) -> Self {
        self.cull = cull;
        self
    }

    /// Sets the crack-one-volume test hook (feature `test-hooks`).
    #[cfg(any(test, feature = "test-hooks"))]
    #[doc(hidden)]
    #[must_use]
    pub const fn with_sabotage(mut self, sabotage: bool) -> Self {
        self.sabotage = sabotage;
        self
    }
}

/// The scheme the validator builds `caster`'s volume with when `requested`,
/// the one place this rule is written: the closed scheme is right only for
/// closed casters, so an open one asked for it gets the robust one; `Auto`
/// goes to the builder, which also looks at the light (on the surface:
/// robust).
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, validate::scheme_for, Caster, Scheme};
/// let sheet = Caster::new(&shapes::grid(Vec3::ZERO, Vec3::X, Vec3::Y, 2, 2));
/// assert_eq!(scheme_for(&sheet, Scheme::Closed), Scheme::Robust);
/// assert_eq!(scheme_for(&sheet, Scheme::Auto), Scheme::Auto);
/// let cube = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
/// assert_eq!(scheme_for(&cube, Scheme::Closed), Scheme::Closed);
/// ```
#[must_use]
pub fn scheme_for(caster: &Caster, requested: Scheme) -> Scheme {
    match requested {
        Scheme::Closed if !caster.report().closed => Scheme::Robust,
        s => s,
    }
}

/// A renderer error as the validator reports it: a frame the renderer
/// rejects before drawing (its data, or beyond the device's limits) is an
/// invalid scene; everything else a render failure.
pub(crate) fn render_error(e: RenderError) -> ValidateError {
    match e {
        RenderError::InvalidFrame(m) | RenderError::ExceedsLimit(m) => {
            ValidateError::InvalidScene(m)
        }
        e => ValidateError::Render(e),
    }
}

impl Default for ValidateOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why a validation could not run.
///
/// ```
/// use shadow_volume::validate::ValidateError;
/// let e = ValidateError::InvalidScene("no pixels".into());
/// assert_eq!(e.to_string(), "invalid scene: no pixels");
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ValidateError {
    /// The scene cannot be rendered as given (size, camera, indices).
    #[error("invalid scene: {0}")]
    InvalidScene(String),
    /// The camera is unusable.
    #[error("camera: {0}")]
    Camera(#[from] CameraError),
    /// A volume could not be built.
    #[error("the volume of {object:?} for light {light}: {source}")]
    Volume {
        /// The caster's name.
        object: String,
        /// The light's index.
        light: usize,
        /// What went wrong.
        source: VolumeError,
    },
    /// The renderer failed.
    #[error("rendering: {0}")]
    Render(#[from] RenderError),
    /// Writing the images failed.
    #[error("writing images: {0}")]
    Io(String),
}
