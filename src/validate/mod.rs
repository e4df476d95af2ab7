//! The proof: render a scene's shadow volumes on a real rasteriser and
//! compare every pixel's stencil with the CPU ground truth
//! ([`crate::truth`], whose docs say what is counted and where the
//! boundary band lies).
//!
//! Follows Everitt and Kilgard, "Practical and Robust Stenciled Shadow
//! Volumes for Hardware-Accelerated Rendering" (NVIDIA, 2002) for what the
//! GPU counts, McGuire et al., "Fast, Practical and Robust Shadows" (2003)
//! for the per-caster method choice ([`crate::volume::method`]).
//!
//! | module | what it does |
//! |---|---|
//! | [`scene`] | the scene model and the built-in scenes |
//! | `prepare` | welded scene triangles, volumes and methods, the ground truth over them |
//! | [`compare`] | one frame rendered, every pixel compared, images |
//! | [`soft`] | soft shadows by accumulation, against the CPU visible fraction |
//! | [`technique`] | the catalogue of shadow techniques (`NAME[:SETTING]`), [`technique::TechniqueResult`] |
//! | [`techniques`] | every technique against the same CPU truth, timed ([`techniques::TechniqueRunner`]) |
//! | `report` | the result table (`Display`), shared by the CLI and tests |
//!
//! ```no_run
//! use shadow_volume::render::Renderer;
//! use shadow_volume::validate::{default_scene, validate, ValidateOptions};
//! let renderer = Renderer::new()?;
//! let v = validate(&renderer, &default_scene(), &ValidateOptions::DEFAULT)?;
//! for (i, l) in v.lights.iter().enumerate() {
//!     println!(
//!         "light {i} ({}): {} shadowed, {} count / {} shadow mismatches outside a band of {}",
//!         l.method, l.shadowed_pixels, l.count_mismatches_outside_band,
//!         l.shadow_mismatches_outside_band, l.boundary_pixels
//!     );
//! }
//! v.write_images("validate-out".as_ref())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::render::{RenderError, VolumePath};
use crate::volume::facing::Precision;
use crate::volume::method::{CameraError, Method};
use crate::volume::silhouette::Scheme;
use crate::volume::sink::VolumeError;

pub mod compare;
mod key;
mod prepare;
mod report;
pub mod scene;
pub mod soft;
pub mod technique;
pub mod techniques;

pub use self::compare::{
    validate, validate_with_progress, CasterMethod, LightValidation, MismatchKind, PixelMismatch,
    Progress, Stage, Validation, BAND_COLOR, BOTH_MISMATCH_COLOR, COUNT_MISMATCH_COLOR,
    FIRST_MISMATCHES, SHADOW_MISMATCH_COLOR,
};
pub use self::key::color_key;
pub use self::scene::{default_scene, scene_for_mesh, Scene, SceneObject};
pub use self::soft::{validate_soft, validate_soft_with_progress, SoftValidation};

/// How [`validate`] builds and draws the volumes.
///
/// ```
/// use shadow_volume::{render::Method, validate::ValidateOptions, Precision};
/// let o = ValidateOptions::DEFAULT.with_method(Some(Method::ZPass));
/// assert_eq!(o.method, Some(Method::ZPass));
/// assert_eq!(o.precision, Precision::Exact);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ValidateOptions {
    /// Forces one method for every caster; `None` chooses per caster and
    /// light with [`crate::volume::method::choose_for_caster`].
    pub method: Option<Method>,
    /// How facing is evaluated.
    pub precision: Precision,
    /// Which faces contribute: `Auto` per caster, `Robust` for all,
    /// `Closed` for the closed casters (open ones, for which the closed
    /// scheme is wrong, get `Robust`; see [`CasterMethod::scheme`]).
    pub scheme: Scheme,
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
    /// [`ValidateOptions::precision`]; use `Fast` to compare the same
    /// facing as the GPU's). The `sabotage` hook cracks CPU volumes only.
    pub path: VolumePath,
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
        precision: Precision::Exact,
        scheme: Scheme::Auto,
        #[cfg(any(test, feature = "test-hooks"))]
        sabotage: false,
        shadow_map: None,
        path: VolumePath::Cpu,
    };

    /// Sets (or with `None` clears) the forced method.
    ///
    /// ```
    /// use shadow_volume::{render::Method, validate::ValidateOptions};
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
    /// assert_eq!(ValidateOptions::DEFAULT.with_precision(Precision::F64).precision, Precision::F64);
    /// ```
    #[must_use]
    pub const fn with_precision(mut self, precision: Precision) -> Self {
        self.precision = precision;
        self
    }

    /// Sets the scheme.
    ///
    /// ```
    /// use shadow_volume::{validate::ValidateOptions, Scheme};
    /// assert_eq!(ValidateOptions::DEFAULT.with_scheme(Scheme::Robust).scheme, Scheme::Robust);
    /// ```
    #[must_use]
    pub const fn with_scheme(mut self, scheme: Scheme) -> Self {
        self.scheme = scheme;
        self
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

    /// Sets the crack-one-volume test hook (feature `test-hooks`).
    #[cfg(any(test, feature = "test-hooks"))]
    #[doc(hidden)]
    #[must_use]
    pub const fn with_sabotage(mut self, sabotage: bool) -> Self {
        self.sabotage = sabotage;
        self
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

#[cfg(test)]
mod tests {
    use super::prepare::Prepared;
    use super::*;
    use crate::truth::Shadow;

    fn small(mut scene: Scene, w: u32, h: u32) -> Scene {
        scene.width = w;
        scene.height = h;
        scene
    }

    /// CPU only: the expected count (of the volumes as drawn) says
    /// "shadowed" exactly where the shadow truth does, outside the band.
    fn agreement(
        scene: &Scene,
        options: &ValidateOptions,
        unclipped: bool,
    ) -> (usize, usize, usize) {
        let p = Prepared::new(scene, options, &|_, _| {}).unwrap();
        let truth = p.truth.compute(unclipped);
        let mut bad = 0;
        let mut band = 0;
        let mut shadowed = 0;
        for t in &truth {
            for i in 0..t.expected.len() {
                band += usize::from(t.band[i]);
                shadowed += usize::from(t.shadow[i] == Shadow::Shadowed);
                if t.shadow[i] != Shadow::NoSurface
                    && !t.band[i]
                    && (t.expected[i] != 0) != (t.shadow[i] == Shadow::Shadowed)
                {
                    bad += 1;
                }
            }
        }
        (bad, band, shadowed)
    }

    #[test]
    fn cpu_counts_match_the_shadow_truth_on_the_default_scene() {
        let scene = small(default_scene(), 160, 120);
        for unclipped in [true, false] {
            let (bad, band, shadowed) = agreement(&scene, &ValidateOptions::DEFAULT, unclipped);
            assert_eq!(
                bad, 0,
                "unclipped {unclipped}: band {band}, shadowed {shadowed}"
            );
            assert!(shadowed > 0);
            assert!(band < 2 * 160 * 120 / 10, "band {band}");
        }
    }

    #[test]
    fn cpu_counts_catch_zpass_from_inside_a_volume() {
        let scene = small(default_scene(), 160, 120);
        let zpass = ValidateOptions::DEFAULT.with_method(Some(Method::ZPass));
        let (bad, _, _) = agreement(&scene, &zpass, true);
        assert!(bad > 0, "z-pass from inside the torus's shadow should fail");
        let zfail = ValidateOptions::DEFAULT.with_method(Some(Method::ZFail));
        assert_eq!(agreement(&scene, &zfail, true).0, 0);
    }
}
