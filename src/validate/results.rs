//! What a validation found: per light the counts inside and outside the
//! band, the first mismatches, the images; the one verdict
//! ([`LightValidation::is_clean`], [`Validation::is_clean`]).

use std::path::{Path, PathBuf};

use glam::Vec4;

use crate::render::{stencil_heatmap, write_png, AdapterReport, ShadowMapParams, VolumePath};
use crate::vocabulary::Cull;
use crate::vocabulary::Method;
use crate::vocabulary::Scheme;

use super::key::color_key;
use super::options::ValidateError;

/// One caster's volume for one light.
///
/// ```
/// use shadow_volume::{Method, validate::CasterMethod, Scheme};
/// use shadow_volume::{validate::VolumeFragments, Cull};
/// let c = CasterMethod {
///     name: "torus".into(), method: Method::ZPass, scheme: Scheme::Closed, triangles: 96, triangles_saved: 1152,
///     volume_fragments: VolumeFragments { cull: Cull::None, none: 5000, drawn: 5000 },
/// };
/// assert_eq!(c.method.name(), "zpass");
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CasterMethod {
    /// The object's name.
    pub name: String,
    /// How its volume was counted.
    pub method: Method,
    /// The scheme its volume was built with (`Auto` resolved; an open
    /// caster asked for the closed scheme gets the robust one, the only
    /// one right for it).
    pub scheme: Scheme,
    /// Triangles drawn.
    pub triangles: usize,
    /// Triangles a full z-fail volume has beyond those drawn.
    pub triangles_saved: usize,
    /// The fill of its volume, whole and as drawn.
    pub volume_fragments: VolumeFragments,
}

/// The fill a light's volumes cost: fragments their triangles rasterise
/// (both windings, no depth test; [`crate::volume::volume_fragments`]),
/// as [`Cull::None`] draws them and as drawn under `cull`.
///
/// ```
/// use shadow_volume::{validate::VolumeFragments, Cull};
/// let f = VolumeFragments { cull: Cull::Clamp, none: 1000, drawn: 400 };
/// assert_eq!(f.ratio(), 0.4);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct VolumeFragments {
    /// How the drawn volumes were culled.
    pub cull: Cull,
    /// Fragments of the whole volumes.
    pub none: u64,
    /// Fragments of the volumes as drawn.
    pub drawn: u64,
}

impl VolumeFragments {
    /// `drawn / none` (1 when nothing would be drawn).
    #[must_use]
    pub fn ratio(&self) -> f64 {
        if self.none == 0 {
            1.0
        } else {
            self.drawn as f64 / self.none as f64
        }
    }
}

/// The comparison for one light.
///
/// ```
/// use shadow_volume::validate::LightValidation;
/// let l = LightValidation {
///     light: glam::Vec4::new(0.0, 0.0, 5.0, 1.0),
///     spot: None,
///     method: "zfail".into(),
///     casters: vec![],
///     pixels: 100,
///     shadowed_pixels: 10,
///     count_mismatches: 2,
///     shadow_mismatches: 1,
///     boundary_pixels: 5,
///     count_mismatches_outside_band: 0,
///     shadow_mismatches_outside_band: 0,
///     model_count_mismatches: 0,
///     model_count_mismatches_outside_band: 0,
///     shadow_map_mismatches: None,
///     shadow_map_mismatches_outside_band: None,
///     first_mismatches: vec![],
///     volume_fragments: shadow_volume::validate::VolumeFragments { cull: shadow_volume::Cull::Clamp, none: 0, drawn: 0 },
/// };
/// assert!(l.is_clean());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LightValidation {
    /// The light, homogeneous (`w = 1` point, `w = 0` direction towards
    /// it).
    pub light: Vec4,
    /// A spot light's cone; `None` for point and directional lights.
    pub spot: Option<crate::light::Cone>,
    /// `zfail`, `zpass` or `none` when every caster used it, else `mixed`.
    pub method: String,
    /// Per shadow caster: its method and triangle counts.
    pub casters: Vec<CasterMethod>,
    /// Pixels compared (`width × height`).
    pub pixels: usize,
    /// Pixels whose visible surface is in shadow by the CPU truth.
    pub shadowed_pixels: usize,
    /// Pixels whose stencil differs from the expected count (mod 256).
    pub count_mismatches: usize,
    /// Surface pixels whose stencil ≠ 0 disagrees with the shadow truth.
    pub shadow_mismatches: usize,
    /// Pixels in the boundary band (see the module docs).
    pub boundary_pixels: usize,
    /// [`LightValidation::count_mismatches`] outside the band.
    pub count_mismatches_outside_band: usize,
    /// [`LightValidation::shadow_mismatches`] outside the band.
    pub shadow_mismatches_outside_band: usize,
    /// Surface pixels where the expected count of the volumes as drawn
    /// differs from the independent count, from the casters' faces and
    /// the light alone (`truth/model.rs`): a wrong volume, whatever the
    /// rasteriser does with it.
    pub model_count_mismatches: usize,
    /// [`LightValidation::model_count_mismatches`] outside the band.
    pub model_count_mismatches_outside_band: usize,
    /// With [`ValidateOptions::shadow_map`](crate::validate::ValidateOptions::shadow_map): surface pixels where the
    /// shadow-mapping baseline disagrees with the same shadow truth. Not
    /// part of [`LightValidation::is_clean`] (shadow maps are expected to
    /// miss: acne, peter-panning, aliasing).
    pub shadow_map_mismatches: Option<usize>,
    /// [`LightValidation::shadow_map_mismatches`] outside the band.
    pub shadow_map_mismatches_outside_band: Option<usize>,
    /// The first [`FIRST_MISMATCHES`] mismatched pixels outside the band,
    /// top row first: where to look.
    pub first_mismatches: Vec<PixelMismatch>,
    /// The fill the volumes cost, whole and as drawn
    /// ([`ValidateOptions::cull`](crate::validate::ValidateOptions::cull)).
    pub volume_fragments: VolumeFragments,
}

/// How many mismatched pixels [`LightValidation::first_mismatches`]
/// keeps.
pub const FIRST_MISMATCHES: usize = 16;

/// What disagrees at a pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MismatchKind {
    /// The stencil is not the expected count (mod 256), but says
    /// "shadowed" exactly where the truth does.
    Count,
    /// The count is right (the GPU counts what the model says), the
    /// shadow is not: the volumes model the wrong thing (z-pass through a
    /// near plane in shadow).
    Shadow,
    /// Both.
    Both,
}

impl MismatchKind {
    /// `count`, `shadow` or `both` (the JSON name).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Count => "count",
            Self::Shadow => "shadow",
            Self::Both => "both",
        }
    }
}

/// One mismatched pixel.
///
/// ```
/// use shadow_volume::validate::{MismatchKind, PixelMismatch};
/// let m = PixelMismatch { x: 3, y: 4, expected: 1, got: 0, shadowed: Some(true), kind: MismatchKind::Both };
/// assert_eq!((m.x, m.y), (3, 4));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PixelMismatch {
    /// Column, from the left.
    pub x: u32,
    /// Row, from the top.
    pub y: u32,
    /// The expected stencil (the CPU count mod 256).
    pub expected: u8,
    /// The stencil read back.
    pub got: u8,
    /// The shadow truth (`None`: no surface at this pixel).
    pub shadowed: Option<bool>,
    /// What disagrees.
    pub kind: MismatchKind,
}

impl LightValidation {
    /// No count or shadow mismatch outside the band. (The independent
    /// count's disagreements, [`LightValidation::model_count_mismatches`],
    /// are reported beside: it starts from the visible point rounded to
    /// `f32`, which can move a crossing across a face's edge at a pixel.)
    ///
    /// ```
    /// use shadow_volume::validate::LightValidation;
    /// let mut l = LightValidation {
    ///     light: glam::Vec4::new(0.3, 0.2, 1.0, 0.0),
    ///     spot: None,
    ///     method: "zpass".into(),
    ///     casters: vec![],
    ///     pixels: 4,
    ///     shadowed_pixels: 1,
    ///     count_mismatches: 0,
    ///     shadow_mismatches: 0,
    ///     boundary_pixels: 0,
    ///     count_mismatches_outside_band: 0,
    ///     shadow_mismatches_outside_band: 0,
    ///     model_count_mismatches: 0,
    ///     model_count_mismatches_outside_band: 0,
    ///     shadow_map_mismatches: Some(40),
    ///     shadow_map_mismatches_outside_band: Some(30),
    ///     first_mismatches: vec![],
    ///     volume_fragments: shadow_volume::validate::VolumeFragments { cull: shadow_volume::Cull::Clamp, none: 0, drawn: 0 },
    /// };
    /// assert!(l.is_clean());
    /// l.shadow_mismatches_outside_band = 1;
    /// assert!(!l.is_clean());
    /// assert_eq!(l.mismatches_outside_band(), 1);
    /// ```
    #[must_use]
    pub fn is_clean(&self) -> bool {
        self.mismatches_outside_band() == 0
    }

    /// Count and shadow mismatches outside the band, added: what
    /// [`LightValidation::is_clean`] wants to be 0.
    #[must_use]
    pub fn mismatches_outside_band(&self) -> usize {
        self.count_mismatches_outside_band + self.shadow_mismatches_outside_band
    }
}

/// Everything [`validate`](crate::validate) found, with the images.
///
/// ```no_run
/// use shadow_volume::render::Renderer;
/// use shadow_volume::validate::{default_scene, validate, ValidateOptions};
/// let v = validate(&Renderer::new()?, &default_scene(), &ValidateOptions::DEFAULT)?;
/// assert!(v.is_clean(), "{:#?}", v.lights);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Validation {
    /// What rendered it.
    pub adapter: AdapterReport,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Per light, in the scene's order.
    pub lights: Vec<LightValidation>,
    /// The lit image (RGBA8), top row first.
    pub color: Vec<[u8; 4]>,
    /// Per light, the stencil read back, top row first.
    pub stencils: Vec<Vec<u8>>,
    /// Per light: the lit image dimmed, the boundary band dim grey
    /// ([`BAND_COLOR`](crate::validate::BAND_COLOR)), count mismatches [`COUNT_MISMATCH_COLOR`](crate::validate::COUNT_MISMATCH_COLOR),
    /// shadow mismatches [`SHADOW_MISMATCH_COLOR`](crate::validate::SHADOW_MISMATCH_COLOR), both
    /// [`BOTH_MISMATCH_COLOR`](crate::validate::BOTH_MISMATCH_COLOR) (half as bright inside the band).
    pub mismatch_maps: Vec<Vec<[u8; 4]>>,
    /// The shadow-map baseline's parameters, with
    /// [`ValidateOptions::shadow_map`](crate::validate::ValidateOptions::shadow_map).
    pub shadow_map: Option<ShadowMapParams>,
    /// Per light, with [`ValidateOptions::shadow_map`](crate::validate::ValidateOptions::shadow_map): the shadow map's
    /// mismatch map (as [`Validation::mismatch_maps`], mismatches in
    /// [`SHADOW_MISMATCH_COLOR`](crate::validate::SHADOW_MISMATCH_COLOR)); empty without.
    pub shadow_map_maps: Vec<Vec<[u8; 4]>>,
    /// Where the drawn volumes were built ([`ValidateOptions::path`](super::ValidateOptions::path)).
    pub path: VolumePath,
    /// The world point subtracted before anything became `f32`
    /// ([`ValidateOptions::camera_relative`](super::ValidateOptions::camera_relative),
    /// [`Scene::render_origin`](super::Scene::render_origin)): the world's
    /// origin for a scene near it.
    pub render_origin: glam::DVec3,
}

impl Validation {
    /// No mismatch outside the band for any light.
    ///
    /// ```no_run
    /// use shadow_volume::render::Renderer;
    /// use shadow_volume::validate::{default_scene, validate, ValidateOptions};
    /// let v = validate(&Renderer::new()?, &default_scene(), &ValidateOptions::DEFAULT)?;
    /// if !v.is_clean() {
    ///     v.write_images("mismatches".as_ref())?;
    /// }
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[must_use]
    pub fn is_clean(&self) -> bool {
        self.lights.iter().all(LightValidation::is_clean)
    }

    /// [`LightValidation::mismatches_outside_band`] over the lights.
    #[must_use]
    pub fn mismatches_outside_band(&self) -> usize {
        self.lights
            .iter()
            .map(LightValidation::mismatches_outside_band)
            .sum()
    }

    /// Writes `lit.png`, `key.png` (what every colour means,
    /// [`color_key`]), and per light `i`
    /// `stencil_light{i}.png` (a
    /// [`stencil_heatmap`]) and `mismatch_light{i}.png` (and with a shadow
    /// map `shadowmap_light{i}.png`, its mismatch map) into `dir`
    /// (created if missing); returns the paths written.
    ///
    /// # Errors
    ///
    /// [`ValidateError::Io`] when the folder cannot be created or an image
    /// cannot be written.
    ///
    /// ```no_run
    /// use shadow_volume::render::Renderer;
    /// use shadow_volume::validate::{default_scene, validate, ValidateOptions};
    /// let v = validate(&Renderer::new()?, &default_scene(), &ValidateOptions::DEFAULT)?;
    /// let files = v.write_images("out".as_ref())?;
    /// assert_eq!(files.len(), 2 + 2 * v.lights.len());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn write_images(&self, dir: &Path) -> Result<Vec<PathBuf>, ValidateError> {
        std::fs::create_dir_all(dir)
            .map_err(|e| ValidateError::Io(format!("creating {}: {e}", dir.display())))?;
        let mut written = Vec::new();
        let (kw, kh, key) = color_key();
        let mut write_sized = |name: String, w: u32, h: u32, rgba: &[[u8; 4]]| {
            let path = dir.join(name);
            write_png(&path, w, h, rgba).map_err(|e| ValidateError::Io(e.to_string()))?;
            written.push(path);
            Ok::<(), ValidateError>(())
        };
        write_sized("key.png".into(), kw, kh, &key)?;
        let mut write =
            |name: String, rgba: &[[u8; 4]]| write_sized(name, self.width, self.height, rgba);
        write("lit.png".into(), &self.color)?;
        for (i, stencil) in self.stencils.iter().enumerate() {
            write(format!("stencil_light{i}.png"), &stencil_heatmap(stencil))?;
        }
        for (i, map) in self.mismatch_maps.iter().enumerate() {
            write(format!("mismatch_light{i}.png"), map)?;
        }
        for (i, map) in self.shadow_map_maps.iter().enumerate() {
            write(format!("shadowmap_light{i}.png"), map)?;
        }
        Ok(written)
    }
}
