//! Soft shadows by accumulating jittered point lights over a sphere,
//! checked per pixel against the CPU fraction of samples each point sees
//! (the accumulation of Heckbert and Herf, "Simulating Soft Shadows with
//! Graphics Hardware", CMU 1997, applied to stencil volumes).

use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::light::Light;
use crate::render::{write_png, Renderer};
use crate::truth::Shadow;

use super::compare::Progress;
use super::compare::{run, AMBIENT, LIGHT_COLORS};
use super::options::{ValidateError, ValidateOptions};
use super::results::Validation;
use super::scene::Scene;

/// Memory [`validate_soft`] may use for per-sample state at once: 128 MiB.
///
/// Samples are rendered and compared in batches whose per-sample state
/// (truth, stencil and mismatch images, about [`BYTES_PER_SAMPLE_PIXEL`]
/// bytes per pixel) fits this budget; between batches only per-pixel
/// running counts (lit on the GPU, lit on the CPU, in a band) and the
/// accumulated colour are kept, so memory does not grow with the number of
/// samples. An image too large for even one sample in the budget (more than
/// about 1.6 million pixels) is refused before anything is built.
pub const SOFT_MEMORY_BUDGET: usize = 128 << 20;

/// Per-sample, per-pixel state of one batch, as measured (about 1.6 MB per
/// sample at 160×120).
pub const BYTES_PER_SAMPLE_PIXEL: usize = 85;

/// What one sample's volumes cost per face of the scene's casters, at
/// peak (their CPU buffers, the truth's view of them, the renderer's
/// copies): about 340 bytes measured on the built-in scene (3,840 caster
/// faces: 256 samples at 1×1 pixel take 428 MB, 64 take 178 MB), rounded
/// up. Batches are sized by this as well as by the pixels, so that many
/// samples on a tiny image no longer go into one batch (`--soft 4096
/// --size 1x1` aborted at 1.9 GB).
pub const BYTES_PER_SAMPLE_FACE: usize = 512;

/// How many samples [`validate_soft`] renders and compares at once for
/// `scene`: as many as [`SOFT_MEMORY_BUDGET`] holds at
/// [`BYTES_PER_SAMPLE_PIXEL`] per pixel plus [`BYTES_PER_SAMPLE_FACE`] per
/// caster face, and at least one (a single sample is what the hard-shadow
/// validation costs anyway).
pub(crate) fn soft_batch_for(scene: &super::Scene) -> Result<usize, ValidateError> {
    soft_batch(scene.width, scene.height)?;
    let pixels = (scene.width as usize).saturating_mul(scene.height as usize);
    let faces: usize = scene
        .objects
        .iter()
        .filter(|o| o.casts_shadow)
        .map(|o| o.mesh.triangles().len())
        .sum();
    let per_sample = pixels
        .saturating_mul(BYTES_PER_SAMPLE_PIXEL)
        .saturating_add(faces.saturating_mul(BYTES_PER_SAMPLE_FACE));
    Ok((SOFT_MEMORY_BUDGET / per_sample.max(1)).max(1))
}

/// How many samples [`validate_soft`] renders and compares at once at
/// `width × height`, or the error for an image too large for one sample in
/// [`SOFT_MEMORY_BUDGET`] (check this before any other work).
///
/// ```
/// use shadow_volume::validate::soft_batch;
/// assert!(soft_batch(160, 120)? >= 80);
/// assert!(soft_batch(4000, 4000).is_err());
/// # Ok::<(), shadow_volume::validate::ValidateError>(())
/// ```
pub fn soft_batch(width: u32, height: u32) -> Result<usize, ValidateError> {
    let n = (width as usize).saturating_mul(height as usize);
    match SOFT_MEMORY_BUDGET / n.saturating_mul(BYTES_PER_SAMPLE_PIXEL).max(1) {
        0 => Err(ValidateError::InvalidScene(format!(
            "soft shadows: {width}x{height} is too large; at most {} pixels fit the memory \
             budget of {SOFT_MEMORY_BUDGET} bytes for one sample",
            SOFT_MEMORY_BUDGET / BYTES_PER_SAMPLE_PIXEL
        ))),
        batch => Ok(batch),
    }
}

/// Soft shadows by accumulation: what [`validate_soft`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct SoftValidation {
    /// Jittered light samples.
    pub samples: usize,
    /// Radius of the spherical light.
    pub radius: f32,
    /// Surface pixels.
    pub pixels: usize,
    /// Surface pixels whose CPU visibility is strictly between 0 and 1.
    pub penumbra_pixels: usize,
    /// Mean over surface pixels of |GPU lit fraction − CPU lit fraction|.
    pub mean_error: f64,
    /// Largest per-pixel error.
    pub max_error: f64,
    /// The same two, over pixels outside every sample's boundary band.
    pub mean_error_outside_band: f64,
    /// Largest per-pixel error outside every sample's boundary band.
    pub max_error_outside_band: f64,
    /// The accumulated (penumbra) image.
    pub color: Vec<[u8; 4]>,
    /// Per-pixel error as grey levels (white = 1).
    pub error_map: Vec<[u8; 4]>,
    /// The hard-shadow validation of every sample: one entry of `lights`
    /// per sample, `color` the accumulated image; the per-sample stencil
    /// and mismatch images are not kept (memory is independent of the
    /// sample count).
    pub hard: Validation,
}

/// Soft shadows from a spherical light: the scene's first point light
/// replaced by `samples` point lights spread over a sphere of `radius`
/// around it (a Fibonacci lattice, deterministic), each with `1/samples`
/// of the light's colour, rendered additively in one frame — the
/// accumulation the GPU does. The reference is the CPU fraction of those
/// samples each visible point sees (the shadow truth per sample); the
/// per-pixel error is |GPU fraction − CPU fraction|, where the GPU fraction
/// is the share of samples whose stencil is 0. About 1024 samples is the
/// usual reference for a converged penumbra; the error here measures the
/// volumes, not the sampling, since both sides use the same samples.
///
/// ```no_run
/// use shadow_volume::render::Renderer;
/// use shadow_volume::validate::{default_scene, validate_soft, ValidateOptions};
/// let r = Renderer::new()?;
/// let soft = validate_soft(&r, &default_scene(), &ValidateOptions::DEFAULT, 16, 0.4)?;
/// assert!(soft.max_error_outside_band < 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn validate_soft(
    renderer: &Renderer,
    scene: &Scene,
    options: &ValidateOptions,
    samples: usize,
    radius: f32,
) -> Result<SoftValidation, ValidateError> {
    validate_soft_with_progress(renderer, scene, options, samples, radius, &|_| {})
}

/// [`validate_soft`], reporting [`Progress`]: the light samples are
/// rendered in batches (see [`SOFT_MEMORY_BUDGET`]), each a frame whose
/// lights are samples, so every stage runs once per batch and
/// [`Stage::Volumes`](super::Stage::Volumes) counts the batch's samples.
///
/// # Errors
///
/// As [`validate_soft`].
///
/// ```no_run
/// use shadow_volume::render::Renderer;
/// use shadow_volume::validate::{default_scene, validate_soft_with_progress, ValidateOptions};
/// let r = Renderer::new()?;
/// let soft = validate_soft_with_progress(&r, &default_scene(), &ValidateOptions::DEFAULT, 8, 0.3, &|p| {
///     eprintln!("{} {}/{}", p.stage.name(), p.done, p.total);
/// })?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn validate_soft_with_progress(
    renderer: &Renderer,
    scene: &Scene,
    options: &ValidateOptions,
    samples: usize,
    radius: f32,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<SoftValidation, ValidateError> {
    let centre = scene
        .lights
        .iter()
        .find(|l| l.is_point())
        .map(|l| l.homogeneous().truncate())
        .ok_or_else(|| ValidateError::InvalidScene("soft shadows need a point light".into()))?;
    if samples == 0 || samples > 4096 || !(radius.is_finite() && radius >= 0.0) {
        return Err(ValidateError::InvalidScene(format!(
            "soft shadows need 1..=4096 samples and a finite radius >= 0, not {samples} and {radius}"
        )));
    }
    let n = (scene.width as usize).saturating_mul(scene.height as usize);
    let batch = soft_batch_for(scene)?;
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    let sample_lights = (0..samples)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f32 + 0.5) / samples as f32;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * k as f32;
            let p = centre + radius * Vec3::new(r * phi.cos(), r * phi.sin(), z);
            Light::point(p).map_err(|e| {
                ValidateError::InvalidScene(format!(
                    "soft-shadow sample {k} of radius {radius:e} around {centre}: {e}"
                ))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let share = 1.0 / samples as f32;
    let colour = LIGHT_COLORS[0].map(|c| c * 1.6 * share);
    // Per-pixel running counts over all batches.
    let mut gpu_lit = vec![0u32; n];
    let mut cpu_lit = vec![0u32; n];
    let mut band = vec![false; n];
    let mut surface = vec![false; n];
    let mut colour_sum = vec![[0f32; 4]; n];
    let mut hard: Option<Validation> = None;
    for (b, lights) in sample_lights.chunks(batch).enumerate() {
        let mut sub = scene.clone();
        sub.lights = lights.to_vec();
        // The ambient term once, in the first batch; light adds linearly.
        let ambient = if b == 0 { AMBIENT } else { [0.0; 3] };
        let (mut v, truths) = run(
            renderer,
            &sub,
            options,
            Some(&vec![colour; lights.len()]),
            ambient,
            progress,
        )?;
        for i in 0..n.min(v.color.len()) {
            if b == 0 {
                surface[i] = truths
                    .first()
                    .is_some_and(|t| t.shadow.get(i) != Some(&Shadow::NoSurface));
            }
            for (l, t) in truths.iter().enumerate() {
                let s = v
                    .stencils
                    .get(l)
                    .and_then(|s| s.get(i))
                    .copied()
                    .unwrap_or(1);
                gpu_lit[i] += u32::from(s == 0);
                cpu_lit[i] += u32::from(t.shadow.get(i) == Some(&Shadow::Lit));
                band[i] |= t.band.get(i).copied().unwrap_or(true);
            }
            for (sum, &c) in colour_sum[i].iter_mut().zip(&v.color[i]) {
                *sum += f32::from(c);
            }
        }
        // Keep the per-light results, not the per-sample images.
        v.stencils = Vec::new();
        v.mismatch_maps = Vec::new();
        v.shadow_map_maps = Vec::new();
        match &mut hard {
            None => hard = Some(v),
            Some(h) => h.lights.append(&mut v.lights),
        }
    }
    let Some(mut hard) = hard else {
        return Err(ValidateError::InvalidScene(
            "soft shadows need samples".into(),
        ));
    };
    hard.color = colour_sum
        .iter()
        .map(|c| [c[0], c[1], c[2]].map(|v| v.min(255.0) as u8))
        .map(|[r, g, b]| [r, g, b, 255])
        .collect();
    let mut result = SoftValidation {
        samples,
        radius,
        pixels: 0,
        penumbra_pixels: 0,
        mean_error: 0.0,
        max_error: 0.0,
        mean_error_outside_band: 0.0,
        max_error_outside_band: 0.0,
        color: hard.color.clone(),
        error_map: vec![[0, 0, 0, 255]; n],
        hard,
    };
    let (mut sum, mut sum_out, mut count_out) = (0.0, 0.0, 0usize);
    for i in (0..n).filter(|&i| surface[i]) {
        let e = (f64::from(gpu_lit[i]) - f64::from(cpu_lit[i])).abs() / samples as f64;
        result.pixels += 1;
        result.penumbra_pixels += usize::from(cpu_lit[i] > 0 && (cpu_lit[i] as usize) < samples);
        sum += e;
        result.max_error = result.max_error.max(e);
        if !band[i] {
            sum_out += e;
            count_out += 1;
            result.max_error_outside_band = result.max_error_outside_band.max(e);
        }
        let g = (e * 255.0).round() as u8;
        result.error_map[i] = [g, g, g, 255];
    }
    result.mean_error = sum / result.pixels.max(1) as f64;
    result.mean_error_outside_band = sum_out / count_out.max(1) as f64;
    Ok(result)
}

impl SoftValidation {
    /// Writes `soft.png` (the penumbra image) and `soft_error.png` into
    /// `dir`.
    ///
    /// ```no_run
    /// # use shadow_volume::render::Renderer;
    /// # use shadow_volume::validate::{default_scene, validate_soft, ValidateOptions};
    /// # let r = Renderer::new()?;
    /// let soft = validate_soft(&r, &default_scene(), &ValidateOptions::DEFAULT, 8, 0.3)?;
    /// soft.write_images(std::path::Path::new("out"))?;
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn write_images(&self, dir: &Path) -> Result<Vec<PathBuf>, ValidateError> {
        std::fs::create_dir_all(dir).map_err(|e| ValidateError::Io(e.to_string()))?;
        let (w, h) = (self.hard.width, self.hard.height);
        let mut written = Vec::new();
        for (name, img) in [
            ("soft.png", &self.color),
            ("soft_error.png", &self.error_map),
        ] {
            let p = dir.join(name);
            write_png(&p, w, h, img)?;
            written.push(p);
        }
        Ok(written)
    }
}
