//! The proof: render a scene's shadow volumes on a real rasteriser and
//! compare every pixel's stencil with the CPU ground truth
//! ([`crate::truth`], whose docs say what is counted and where the
//! boundary band lies).
//!
//! Follows Everitt and Kilgard, "Practical and Robust Stenciled Shadow
//! Volumes for Hardware-Accelerated Rendering" (NVIDIA, 2002) for what the
//! GPU counts, McGuire et al., "Fast, Practical and Robust Shadows" (2003)
//! for the per-caster method choice (`method`).
//!
//! | module | what it does |
//! |---|---|
//! | `scene` | the scene model and the built-in scenes |
//! | `prepare` | welded scene triangles, volumes and methods, the ground truth over them |
//! | `compare` | one frame rendered, every pixel compared, images |
//! | `soft` | soft shadows by accumulation, against the CPU visible fraction |
//! | `technique` | the catalogue of shadow techniques (`NAME[:SETTING]`), [`technique::TechniqueResult`] |
//! | `techniques` | every technique against the same CPU truth, timed ([`techniques::TechniqueRunner`]) |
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

pub(crate) mod compare;
mod key;
mod options;
mod prepare;
mod report;
mod results;
pub(crate) mod scene;
pub(crate) mod soft;
pub(crate) mod technique;
pub(crate) mod techniques;

pub use self::compare::{validate, validate_with_progress, Progress, Stage};
pub use self::key::{
    color_key, BAND_COLOR, BOTH_MISMATCH_COLOR, COUNT_MISMATCH_COLOR, SHADOW_MISMATCH_COLOR,
};
pub use self::options::{scheme_for, ValidateError, ValidateOptions};
pub use self::results::{
    CasterMethod, LightValidation, MismatchKind, PixelMismatch, Validation, VolumeFragments,
    FIRST_MISMATCHES,
};
pub use self::scene::{default_scene, scene_for_mesh, Scene, SceneObject};
pub use self::soft::{
    soft_batch, validate_soft, validate_soft_with_progress, SoftValidation, BYTES_PER_SAMPLE_FACE,
    BYTES_PER_SAMPLE_PIXEL, SOFT_MEMORY_BUDGET,
};
pub use self::technique::{
    Technique, TechniqueParseError, TechniqueResult, FALSE_SHADOW_COLOR, MAX_JITTER_SAMPLES,
    MAX_MAP_SIZE, MISSED_SHADOW_COLOR, SOFT_MISMATCH, TECHNIQUE_NAMES,
};
pub use self::techniques::{pcf_bias, TechniqueOptions, TechniqueRunner};
