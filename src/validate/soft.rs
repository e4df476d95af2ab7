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
use super::compare::{run, LIGHT_COLORS};
use super::{Scene, ValidateError, ValidateOptions, Validation};

/// Most `samples × width × height` that [`validate_soft`] accepts: 2^25,
/// for example 1024 samples at 160×120 or 109 at 640×480. The per-sample
/// state (volume, truth, stencil) is kept for all samples at once, about
/// 85 bytes per sample and pixel, so larger requests are refused before
/// anything is allocated.
pub const MAX_SAMPLE_PIXELS: u64 = 1 << 25;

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
    /// The hard-shadow validation of every sample.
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

/// [`validate_soft`], reporting [`Progress`] (the light samples are the
/// lights of one frame: [`Stage::Volumes`](super::Stage::Volumes) counts samples).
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
    // Checked before anything is built: every sample's volume, truth and
    // stencil plane are held at once (about 85 bytes per sample and pixel).
    let sample_pixels =
        (samples as u64).saturating_mul(u64::from(scene.width) * u64::from(scene.height));
    if sample_pixels > MAX_SAMPLE_PIXELS {
        return Err(ValidateError::InvalidScene(format!(
            "soft shadows: {samples} samples at {}x{} are {sample_pixels} sample-pixels, more than \
             the limit of {MAX_SAMPLE_PIXELS} (about 2.8 GB); use fewer samples or a smaller --size",
            scene.width, scene.height
        )));
    }
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    let mut soft = scene.clone();
    soft.lights = (0..samples)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f32 + 0.5) / samples as f32;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * k as f32;
            let p = centre + radius * Vec3::new(r * phi.cos(), r * phi.sin(), z);
            Light::point(p).map_err(|e| ValidateError::InvalidScene(e.to_string()))
        })
        .collect::<Result<_, _>>()?;
    let share = 1.0 / samples as f32;
    let colours = vec![LIGHT_COLORS[0].map(|c| c * 1.6 * share); samples];
    let (hard, truths) = run(renderer, &soft, options, Some(&colours), progress)?;
    let n = (soft.width * soft.height) as usize;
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
        hard: hard.clone(),
    };
    let (mut sum, mut sum_out, mut count_out) = (0.0, 0.0, 0usize);
    for i in 0..n {
        if truths
            .first()
            .is_none_or(|t| t.shadow.get(i) == Some(&Shadow::NoSurface))
        {
            continue;
        }
        let (mut gpu_lit, mut cpu_lit, mut band) = (0usize, 0usize, false);
        for (l, t) in truths.iter().enumerate() {
            let s = hard
                .stencils
                .get(l)
                .and_then(|s| s.get(i))
                .copied()
                .unwrap_or(1);
            gpu_lit += usize::from(s == 0);
            cpu_lit += usize::from(t.shadow.get(i) == Some(&Shadow::Lit));
            band |= t.band.get(i).copied().unwrap_or(true);
        }
        let e = (gpu_lit as f64 - cpu_lit as f64).abs() / samples as f64;
        result.pixels += 1;
        result.penumbra_pixels += usize::from(cpu_lit > 0 && cpu_lit < samples);
        sum += e;
        result.max_error = result.max_error.max(e);
        if !band {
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
