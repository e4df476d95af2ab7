//! Render a scene, compare every pixel's stencil with the ground truth,
//! and keep what was found: counts per light, the images, the mismatch
//! maps.

use std::path::{Path, PathBuf};

use glam::Vec4;

use crate::render::{
    stencil_heatmap, write_png, AdapterReport, Frame, FrameLight, GpuFrameVolumes, RenderError,
    Renderer, ShadowMapParams, VolumeDraw, VolumePath,
};
use crate::truth::{LightTruth, Shadow};
use crate::volume::method::Method;
use crate::volume::silhouette::Scheme;

use super::prepare::Prepared;
use super::{Scene, ValidateError, ValidateOptions};

/// One caster's volume for one light.
///
/// ```
/// use shadow_volume::{render::Method, validate::CasterMethod, Scheme};
/// let c = CasterMethod { name: "torus".into(), method: Method::ZPass, scheme: Scheme::Closed, triangles: 96, triangles_saved: 1152 };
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
}

/// The comparison for one light.
///
/// ```
/// use shadow_volume::validate::LightValidation;
/// let l = LightValidation {
///     light: glam::Vec4::new(0.0, 0.0, 5.0, 1.0),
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
/// };
/// assert!(l.is_clean());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LightValidation {
    /// The light, homogeneous (`w = 1` point, `w = 0` direction towards
    /// it).
    pub light: Vec4,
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
    /// With [`ValidateOptions::shadow_map`]: surface pixels where the
    /// shadow-mapping baseline disagrees with the same shadow truth. Not
    /// part of [`LightValidation::is_clean`] (shadow maps are expected to
    /// miss: acne, peter-panning, aliasing).
    pub shadow_map_mismatches: Option<usize>,
    /// [`LightValidation::shadow_map_mismatches`] outside the band.
    pub shadow_map_mismatches_outside_band: Option<usize>,
    /// The first [`FIRST_MISMATCHES`] mismatched pixels outside the band,
    /// top row first: where to look.
    pub first_mismatches: Vec<PixelMismatch>,
}

/// How many mismatched pixels [`LightValidation::first_mismatches`]
/// keeps.
///
/// ```
/// assert_eq!(shadow_volume::validate::FIRST_MISMATCHES, 16);
/// ```
pub const FIRST_MISMATCHES: usize = 16;

/// What disagrees at a pixel.
///
/// ```
/// assert_eq!(shadow_volume::validate::MismatchKind::Both.name(), "both");
/// ```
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
    ///
    /// ```
    /// assert_eq!(shadow_volume::validate::MismatchKind::Count.name(), "count");
    /// ```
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

/// Everything [`validate`] found, with the images.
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
    /// ([`BAND_COLOR`]), count mismatches [`COUNT_MISMATCH_COLOR`],
    /// shadow mismatches [`SHADOW_MISMATCH_COLOR`], both
    /// [`BOTH_MISMATCH_COLOR`] (half as bright inside the band).
    pub mismatch_maps: Vec<Vec<[u8; 4]>>,
    /// The shadow-map baseline's parameters, with
    /// [`ValidateOptions::shadow_map`].
    pub shadow_map: Option<ShadowMapParams>,
    /// Per light, with [`ValidateOptions::shadow_map`]: the shadow map's
    /// mismatch map (as [`Validation::mismatch_maps`], mismatches in
    /// [`SHADOW_MISMATCH_COLOR`]); empty without.
    pub shadow_map_maps: Vec<Vec<[u8; 4]>>,
    /// Where the drawn volumes were built ([`ValidateOptions::path`](super::ValidateOptions::path)).
    pub path: VolumePath,
}

/// Mismatch-map colour of the boundary band: dim grey.
///
/// ```
/// assert_eq!(shadow_volume::validate::BAND_COLOR, [70, 70, 70, 255]);
/// ```
pub const BAND_COLOR: [u8; 4] = [70, 70, 70, 255];
/// Mismatch-map colour of a count mismatch: red.
///
/// ```
/// assert_eq!(shadow_volume::validate::COUNT_MISMATCH_COLOR[0], 255);
/// ```
pub const COUNT_MISMATCH_COLOR: [u8; 4] = [255, 30, 30, 255];
/// Mismatch-map colour of a shadow mismatch: cyan.
///
/// ```
/// assert_eq!(shadow_volume::validate::SHADOW_MISMATCH_COLOR, [0, 230, 230, 255]);
/// ```
pub const SHADOW_MISMATCH_COLOR: [u8; 4] = [0, 230, 230, 255];
/// Mismatch-map colour of a pixel with both mismatches: magenta.
///
/// ```
/// assert_eq!(shadow_volume::validate::BOTH_MISMATCH_COLOR, [255, 0, 255, 255]);
/// ```
pub const BOTH_MISMATCH_COLOR: [u8; 4] = [255, 0, 255, 255];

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
    /// [`color_key`](super::color_key)), and per light `i`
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
        let (kw, kh, key) = super::color_key();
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

/// Light colours of the lit image (the first light is the key light).
pub(super) const LIGHT_COLORS: [[f32; 3]; 2] = [[0.62, 0.58, 0.5], [0.3, 0.32, 0.38]];
pub(super) const AMBIENT: [f32; 3] = [0.12, 0.12, 0.13];

/// Renders `scene` (every light in one [`Renderer::render`] call) and
/// compares each light's stencil with the CPU's expected count and shadow
/// truth per pixel (see the module docs).
///
/// # Errors
///
/// [`ValidateError::InvalidScene`] for an empty image or a scene the
/// renderer rejects before drawing, [`ValidateError::Camera`] for an
/// unusable view, [`ValidateError::Volume`] when a volume cannot be built
/// (a point light on a vertex), [`ValidateError::Render`] when the GPU
/// fails.
///
/// ```no_run
/// use glam::Vec3;
/// use shadow_volume::render::Renderer;
/// use shadow_volume::{mesh::shapes, validate::{scene_for_mesh, validate, ValidateOptions}};
/// let mut scene = scene_for_mesh(shapes::torus(Vec3::ZERO, 2.0, 0.6, 48, 24), "torus");
/// scene.width = 320;
/// scene.height = 240;
/// let v = validate(&Renderer::new()?, &scene, &ValidateOptions::DEFAULT)?;
/// assert_eq!(v.lights[0].count_mismatches_outside_band, 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn validate(
    renderer: &Renderer,
    scene: &Scene,
    options: &ValidateOptions,
) -> Result<Validation, ValidateError> {
    validate_with_progress(renderer, scene, options, &|_| {})
}

/// A stage of a validation, for [`Progress`] reports.
///
/// ```
/// assert_eq!(shadow_volume::validate::Stage::Truth.name(), "CPU truth");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Stage {
    /// Building the volumes, per light.
    Volumes,
    /// The GPU frame (one step).
    Render,
    /// The CPU ground truth, per row of samples.
    Truth,
    /// Comparing the stencils with the truth, per light.
    Compare,
}

impl Stage {
    /// A short name for a progress line.
    ///
    /// ```
    /// assert_eq!(shadow_volume::validate::Stage::Volumes.name(), "volumes");
    /// ```
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Volumes => "volumes",
            Self::Render => "GPU frame",
            Self::Truth => "CPU truth",
            Self::Compare => "comparing",
        }
    }
}

/// How far a validation has come: `done` of `total` steps of `stage`.
///
/// See [`validate_with_progress`] for an example.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Progress {
    /// The stage.
    pub stage: Stage,
    /// Steps done.
    pub done: usize,
    /// Steps in the stage.
    pub total: usize,
}

/// [`validate`], reporting [`Progress`] as it goes (possibly from worker
/// threads, hence `Sync`).
///
/// # Errors
///
/// As [`validate`].
///
/// ```no_run
/// use shadow_volume::render::Renderer;
/// use shadow_volume::validate::{default_scene, validate_with_progress, ValidateOptions};
/// let v = validate_with_progress(&Renderer::new()?, &default_scene(), &ValidateOptions::DEFAULT, &|p| {
///     eprint!("\r{} {}/{}", p.stage.name(), p.done, p.total);
/// })?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn validate_with_progress(
    renderer: &Renderer,
    scene: &Scene,
    options: &ValidateOptions,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Validation, ValidateError> {
    run(renderer, scene, options, None, AMBIENT, progress).map(|(v, _)| v)
}

/// [`validate`], also returning the per-light truths; `colors` overrides
/// the lights' colours.
pub(super) fn run(
    renderer: &Renderer,
    scene: &Scene,
    options: &ValidateOptions,
    colors: Option<&[[f32; 3]]>,
    ambient: [f32; 3],
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<(Validation, Vec<LightTruth>), ValidateError> {
    let report = |stage, done, total| progress(Progress { stage, done, total });
    let prepared = Prepared::new(scene, options, &|done, total| {
        report(Stage::Volumes, done, total)
    })?;
    // the CPU path draws the built volumes; the GPU paths build their own
    let cpu = options.path == VolumePath::Cpu;
    let frame_lights: Vec<Vec<VolumeDraw<'_>>> = prepared
        .lights
        .iter()
        .map(|l| match cpu {
            true => l.volumes.iter().map(|v| v.gpu_draw()).collect(),
            false => Vec::new(),
        })
        .collect();
    let meshes = prepared.edge_meshes(options.path, &|o| scene.objects[o].name.clone())?;
    let gpu_draws = prepared.gpu_draws(options.path, &meshes);
    let shadow_map_params = options.shadow_map.map(ShadowMapParams::with_size);
    let lights: Vec<FrameLight<'_>> = prepared
        .lights
        .iter()
        .zip(&frame_lights)
        .enumerate()
        .map(|(i, (l, volumes))| FrameLight {
            light: l.light.homogeneous(),
            color: colors
                .and_then(|c| c.get(i).copied())
                .unwrap_or(LIGHT_COLORS[i.min(LIGHT_COLORS.len() - 1)]),
            volumes,
            shadow_map: shadow_map_params,
        })
        .collect();
    let frame = Frame {
        width: scene.width,
        height: scene.height,
        view_proj: prepared.view_proj,
        scene_positions: &prepared.scene_positions,
        scene_indices: &prepared.scene_indices,
        ambient,
        lights: &lights,
    };
    // the renderer checks the frame before it touches the GPU
    report(Stage::Render, 0, 1);
    let out = match cpu {
        true => renderer.render(&frame),
        false => renderer.render_gpu(&frame, &GpuFrameVolumes { lights: &gpu_draws }),
    };
    let out = out.map_err(|e| match e {
        RenderError::InvalidFrame(m) => ValidateError::InvalidScene(m),
        e => ValidateError::Render(e),
    })?;
    report(Stage::Render, 1, 1);
    let truth = prepared
        .truth
        .compute_with_progress(renderer.adapter().unclipped_depth, &|done, total| {
            report(Stage::Truth, done, total)
        });
    let (width, height) = prepared.truth.size();
    let n = width * height;
    let mut results = Vec::with_capacity(prepared.lights.len());
    let mut maps = Vec::with_capacity(prepared.lights.len());
    let mut shadow_map_maps = Vec::new();
    for (l, (light, t)) in prepared.lights.iter().zip(&truth).enumerate() {
        report(Stage::Compare, l, prepared.lights.len());
        let stencil = out.stencil.get(l).map_or(&[][..], |s| &s[..]);
        let mut r = LightValidation {
            light: light.light.homogeneous(),
            method: light.method_name(),
            casters: light.casters.clone(),
            pixels: n,
            shadowed_pixels: 0,
            count_mismatches: 0,
            shadow_mismatches: 0,
            boundary_pixels: 0,
            count_mismatches_outside_band: 0,
            shadow_mismatches_outside_band: 0,
            model_count_mismatches: 0,
            model_count_mismatches_outside_band: 0,
            shadow_map_mismatches: None,
            shadow_map_mismatches_outside_band: None,
            first_mismatches: Vec::new(),
        };
        let mut map = Vec::with_capacity(n);
        for i in 0..n {
            let gpu = stencil.get(i).copied();
            let count_bad = gpu != Some(t.expected[i].rem_euclid(256) as u8);
            let shadow_bad = match t.shadow[i] {
                Shadow::NoSurface => false,
                s => gpu.is_none_or(|g| (g != 0) != (s == Shadow::Shadowed)),
            };
            let band = t.band[i];
            let model_bad = t.shadow[i] != Shadow::NoSurface
                && t.model.get(i).is_some_and(|&m| m != t.expected[i]);
            r.model_count_mismatches += usize::from(model_bad);
            r.model_count_mismatches_outside_band += usize::from(model_bad && !band);
            r.shadowed_pixels += usize::from(t.shadow[i] == Shadow::Shadowed);
            r.count_mismatches += usize::from(count_bad);
            r.shadow_mismatches += usize::from(shadow_bad);
            r.boundary_pixels += usize::from(band);
            r.count_mismatches_outside_band += usize::from(count_bad && !band);
            r.shadow_mismatches_outside_band += usize::from(shadow_bad && !band);
            let kind = match (count_bad, shadow_bad) {
                (true, true) => Some(MismatchKind::Both),
                (true, false) => Some(MismatchKind::Count),
                (false, true) => Some(MismatchKind::Shadow),
                (false, false) => None,
            };
            if let Some(kind) = kind.filter(|_| !band) {
                if r.first_mismatches.len() < FIRST_MISMATCHES {
                    r.first_mismatches.push(PixelMismatch {
                        x: (i % width) as u32,
                        y: (i / width) as u32,
                        expected: t.expected[i].rem_euclid(256) as u8,
                        got: gpu.unwrap_or(0),
                        shadowed: match t.shadow[i] {
                            Shadow::NoSurface => None,
                            s => Some(s == Shadow::Shadowed),
                        },
                        kind,
                    });
                }
            }
            let colour = kind.map(|k| match k {
                MismatchKind::Both => BOTH_MISMATCH_COLOR,
                MismatchKind::Count => COUNT_MISMATCH_COLOR,
                MismatchKind::Shadow => SHADOW_MISMATCH_COLOR,
            });
            let base = out.color.get(i).copied().unwrap_or([0, 0, 0, 255]);
            map.push(match (colour, band) {
                (Some(c), false) => c,
                (Some(c), true) => [c[0] / 2, c[1] / 2, c[2] / 2, 255],
                (None, true) => BAND_COLOR,
                (None, false) => [base[0] / 3, base[1] / 3, base[2] / 3, 255],
            });
        }
        if let Some(Some(sm)) = out.shadow_maps.get(l) {
            let (mut all, mut outside) = (0, 0);
            let mut sm_map = Vec::with_capacity(n);
            for i in 0..n {
                let bad = match t.shadow[i] {
                    Shadow::NoSurface => false,
                    s => sm
                        .get(i)
                        .is_none_or(|&g| (g != 0) != (s == Shadow::Shadowed)),
                };
                let band = t.band[i];
                all += usize::from(bad);
                outside += usize::from(bad && !band);
                let base = out.color.get(i).copied().unwrap_or([0, 0, 0, 255]);
                let c = SHADOW_MISMATCH_COLOR;
                sm_map.push(match (bad, band) {
                    (true, false) => c,
                    (true, true) => [c[0] / 2, c[1] / 2, c[2] / 2, 255],
                    (false, true) => BAND_COLOR,
                    (false, false) => [base[0] / 3, base[1] / 3, base[2] / 3, 255],
                });
            }
            r.shadow_map_mismatches = Some(all);
            r.shadow_map_mismatches_outside_band = Some(outside);
            shadow_map_maps.push(sm_map);
        }
        results.push(r);
        maps.push(map);
    }
    let validation = Validation {
        adapter: renderer.adapter().clone(),
        width: scene.width,
        height: scene.height,
        lights: results,
        color: out.color,
        stencils: out.stencil,
        mismatch_maps: maps,
        shadow_map: shadow_map_params,
        shadow_map_maps,
        path: options.path,
    };
    Ok((validation, truth))
}
