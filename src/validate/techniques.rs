//! Every shadow technique on one scene against the same per-pixel CPU
//! truth, timed on the same adapter: [`TechniqueRunner`] runs any
//! [`Technique`] (the catalogue is [`super::technique`]).
//!
//! - **Hard techniques** (volumes, shadow maps, projective textures, id
//!   maps) are compared per light with the shadow truth of [`crate::truth`]
//!   (Everitt and Kilgard 2002 for what the stencil counts): a pixel is
//!   mismatched where the technique's "shadowed" disagrees with the CPU's;
//!   reported in total and outside the boundary band.
//! - **Soft techniques** (jittered lights, Heckbert and Herf 1997; PCF,
//!   Reeves, Salesin and Cook 1987) are compared with the CPU fraction of
//!   an area light's samples each visible point sees: the first point
//!   light becomes a sphere of [`TechniqueOptions::soft_radius`], sampled
//!   by a Fibonacci lattice of [`TechniqueOptions::reference_samples`]
//!   points on the CPU. The jittered technique draws `N` stratified random
//!   samples of the same sphere (not the reference's), so its error is the
//!   sampling error plus the volumes' (which is zero outside the band).
//!
//! Time per frame is the median of [`TechniqueOptions::repeats`] frames
//! after one untimed warm-up, wall clock, upload and readback included:
//! for volumes the whole stencil frame (depth + ambient, the count and the
//! lighting pass per light) plus building every light's volumes on the CPU
//! (the casters' adjacency is built once, outside the timing, as an engine
//! keeps it); for light maps one light pass and one camera pass per light.

use std::time::Instant;

use glam::Vec3;

use crate::light::Light;
use crate::render::{
    Frame, FrameLight, FrameOutput, LightMapFrame, LightMapKind, LightMapOutput, LightMapParams,
    LightMapPass, Renderer, VolumeDraw,
};
use crate::truth::{DrawnVolume, GroundTruth, LightTruth, Shadow};
use crate::volume::per_light::builder::VolumeBuilder;
use crate::volume::per_mesh::caster::Caster;

use super::compare::{run, AMBIENT, LIGHT_COLORS};
use super::options::render_error;
use super::prepare::Prepared;
use super::soft::soft_batch_for;
use super::technique::{Technique, TechniqueResult, SOFT_MISMATCH};
use super::{Scene, ValidateError, ValidateOptions};

/// How [`TechniqueRunner`] measures.
///
/// ```
/// use shadow_volume::validate::TechniqueOptions;
/// let o = TechniqueOptions { repeats: 1, ..TechniqueOptions::DEFAULT };
/// assert_eq!(o.reference_samples, 256);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TechniqueOptions {
    /// Timed frames per technique (the median is reported), at least 1.
    pub repeats: usize,
    /// Radius of the soft techniques' spherical light; `None`: 5% of the
    /// distance from the first point light to the centre of the scene's
    /// bounds.
    pub soft_radius: Option<f32>,
    /// CPU samples of the area light for the soft reference (1..=4096).
    pub reference_samples: usize,
}

impl TechniqueOptions {
    /// 3 timed frames, the automatic radius, 256 reference samples.
    pub const DEFAULT: Self = Self {
        repeats: 3,
        soft_radius: None,
        reference_samples: 256,
    };
}

impl Default for TechniqueOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The scene as every technique draws it.
struct Geometry {
    positions: Vec<[f32; 3]>,
    indices: Vec<u32>,
    tri_object: Vec<u32>,
    casts: Vec<bool>,
}

/// The hard techniques' reference: the shadow truth per light.
struct HardTruth {
    truths: Vec<LightTruth>,
}

/// The soft techniques' reference.
struct SoftReference {
    centre: Vec3,
    radius: f32,
    samples: usize,
    /// Per pixel: reference samples that reach the visible point.
    lit: Vec<u32>,
    surface: Vec<bool>,
    band: Vec<bool>,
}

/// Runs techniques on one scene, keeping the CPU references between them.
///
/// ```no_run
/// use shadow_volume::render::Renderer;
/// use shadow_volume::validate::{default_scene, Technique, TechniqueOptions, TechniqueRunner};
/// let renderer = Renderer::new()?;
/// let mut scene = default_scene();
/// scene.width = 320;
/// scene.height = 240;
/// let mut runner = TechniqueRunner::new(&renderer, &scene, TechniqueOptions::DEFAULT)?;
/// for t in [Technique::parse("shadow-map:512")?, Technique::parse("shadow-map:4096")?] {
///     let r = runner.run(t)?;
///     println!("{t}: {} mismatched, {:.2} ms", r.mismatched_outside_band, r.ms_per_frame);
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct TechniqueRunner<'a> {
    renderer: &'a Renderer,
    scene: Scene,
    options: TechniqueOptions,
    geometry: Geometry,
    hard: Option<HardTruth>,
    soft: Option<SoftReference>,
}

/// `f` once untimed, then `repeats` times: the last result and the median
/// time in milliseconds.
fn timed<T>(
    repeats: usize,
    mut f: impl FnMut() -> Result<T, ValidateError>,
) -> Result<(T, f64), ValidateError> {
    let mut out = f()?;
    let mut times = Vec::with_capacity(repeats.max(1));
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        out = f()?;
        times.push(start.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    Ok((out, times[times.len() / 2]))
}

/// [`TechniqueResult::image`] of a hard technique for one light.
fn hard_image(t: &LightTruth, shadowed: impl Fn(usize) -> bool) -> Vec<[u8; 4]> {
    use super::technique::{FALSE_SHADOW_COLOR, MISSED_SHADOW_COLOR};
    (0..t.shadow.len())
        .map(|i| {
            let truth = match t.shadow[i] {
                Shadow::NoSurface => return [0, 0, 0, 255],
                s => s != Shadow::Lit,
            };
            let c = match (shadowed(i), truth) {
                (true, true) => [60, 60, 60, 255],
                (false, false) => [170, 170, 170, 255],
                (true, false) => FALSE_SHADOW_COLOR,
                (false, true) => MISSED_SHADOW_COLOR,
            };
            if t.band[i] && c[3] == 255 && shadowed(i) != truth {
                [c[0] / 2, c[1] / 2, c[2] / 2, 255]
            } else {
                c
            }
        })
        .collect()
}

/// The depth bias of a PCF map of `radius`: the hard map's `(2, 2.0)`
/// with the slope scale grown with the filter's reach (`2 (r + 1)`), since
/// taps `r + 1` texels away (bilinear) compare with depths that far along
/// the surface's slope — with the hard map's bias PCF shows acne.
pub fn pcf_bias(radius: u32) -> (i32, f32) {
    (2, 2.0 * (radius as f32 + 1.0))
}

/// A small deterministic hash to `[0, 1)` (splitmix64).
fn unit(k: u64, salt: u64) -> f32 {
    let mut z = k
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(salt.wrapping_mul(0xBF58_476D_1CE4_E5B9));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 40) as f32 / (1u64 << 24) as f32
}

/// `n` points over the sphere: the Fibonacci lattice (`jitter = false`),
/// or stratified in height with a random offset and a random azimuth per
/// stratum (`jitter = true`, seeded by `n`).
fn sphere_lights(
    centre: Vec3,
    radius: f32,
    n: usize,
    jitter: bool,
) -> Result<Vec<Light>, ValidateError> {
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    (0..n)
        .map(|k| {
            let (offset, phi) = if jitter {
                let seed = (n as u64) << 32 | k as u64;
                (unit(seed, 1), std::f32::consts::TAU * unit(seed, 2))
            } else {
                (0.5, golden * k as f32)
            };
            let z = 1.0 - 2.0 * (k as f32 + offset) / n as f32;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let p = centre + radius * Vec3::new(r * phi.cos(), r * phi.sin(), z);
            Light::point(p).map_err(|e| ValidateError::InvalidScene(e.to_string()))
        })
        .collect()
}

impl<'a> TechniqueRunner<'a> {
    /// Prepares the scene's geometry (the CPU references are computed on
    /// first use and kept).
    ///
    /// # Errors
    ///
    /// As [`super::validate`] for a scene that cannot be prepared, and
    /// [`ValidateError::InvalidScene`] for options out of range.
    pub fn new(
        renderer: &'a Renderer,
        scene: &Scene,
        options: TechniqueOptions,
    ) -> Result<Self, ValidateError> {
        if !(1..=super::technique::MAX_JITTER_SAMPLES).contains(&options.reference_samples)
            || options.repeats > 1000
            || options
                .soft_radius
                .is_some_and(|r| !(r.is_finite() && r >= 0.0))
        {
            return Err(ValidateError::InvalidScene(format!(
                "technique options {options:?}: 1..=4096 reference samples, at most 1000 repeats, a finite radius >= 0"
            )));
        }
        // every technique draws and is checked relative to the scene's
        // origin, as `validate` is
        let scene = scene
            .relative_to(&scene.render_origin())
            .map_err(ValidateError::InvalidScene)?;
        let mut bare = scene.clone();
        bare.lights.clear();
        let prepared = Prepared::new(&bare, &ValidateOptions::DEFAULT, &|_, _| {})?;
        let geometry = Geometry {
            positions: prepared.scene_positions,
            indices: prepared.scene_indices,
            tri_object: prepared.tri_object,
            casts: scene.objects.iter().map(|o| o.casts_shadow).collect(),
        };
        Ok(Self {
            renderer,
            scene,
            options,
            geometry,
            hard: None,
            soft: None,
        })
    }

    /// Measures one technique (see the module docs).
    ///
    /// # Errors
    ///
    /// As [`super::validate`]; for soft techniques also
    /// [`ValidateError::InvalidScene`] when the scene has no point light.
    pub fn run(&mut self, technique: Technique) -> Result<TechniqueResult, ValidateError> {
        match technique {
            Technique::Volumes { precision, scheme } => {
                let options = ValidateOptions::DEFAULT
                    .with_precision(precision)
                    .with_scheme(scheme);
                self.volumes(technique, &options)
            }
            Technique::ShadowMap { size, bias } => self.hard_map(
                technique,
                LightMapParams {
                    kind: LightMapKind::Depth {
                        bias: bias.then_some((2, 2.0)),
                        pcf_radius: 0,
                    },
                    size,
                },
            ),
            Technique::Projective { size } => self.hard_map(
                technique,
                LightMapParams {
                    kind: LightMapKind::Projective,
                    size,
                },
            ),
            Technique::IdMap { size } => self.hard_map(
                technique,
                LightMapParams {
                    kind: LightMapKind::Ids,
                    size,
                },
            ),
            Technique::Jitter { samples } => self.jitter(technique, samples),
            Technique::Pcf { size, radius } => self.pcf(technique, size, radius),
        }
    }

    fn result(&self, technique: Technique, lights: usize) -> TechniqueResult {
        TechniqueResult {
            technique,
            adapter: self.renderer.adapter().clone(),
            width: self.scene.width,
            height: self.scene.height,
            lights,
            pixels: 0,
            mismatched_pixels: 0,
            mismatched_outside_band: 0,
            receiver_mismatches_outside_band: None,
            lit_fraction_error: None,
            max_lit_fraction_error: None,
            reference_samples: None,
            ms_per_frame: 0.0,
            ms_volumes: 0.0,
            image: Vec::new(),
        }
    }

    /// The median time to build every light's volumes for `scene`.
    fn time_volumes(&self, scene: &Scene, options: &ValidateOptions) -> Result<f64, ValidateError> {
        let casters: Vec<(String, Caster)> = scene
            .objects
            .iter()
            .filter(|o| o.casts_shadow)
            .map(|o| (o.name.clone(), Caster::new(&o.mesh)))
            .collect();
        let mut builder = VolumeBuilder::new();
        let (_, ms) = timed(self.options.repeats, || {
            for (l, &light) in scene.lights.iter().enumerate() {
                for (name, caster) in &casters {
                    builder
                        .build_buffers(caster, light, &options.volume_for(caster))
                        .map_err(|source| ValidateError::Volume {
                            object: name.clone(),
                            light: l,
                            source,
                        })?;
                }
            }
            Ok(())
        })?;
        Ok(ms)
    }

    /// The stencil frame of a prepared scene, timed.
    fn time_frame(&self, prepared: &Prepared) -> Result<(FrameOutput, f64), ValidateError> {
        let draws: Vec<Vec<VolumeDraw<'_>>> = prepared
            .lights
            .iter()
            .map(|l| l.volumes.iter().map(|v| v.gpu_draw()).collect())
            .collect();
        let share = 1.0 / prepared.lights.len().max(1) as f32;
        let lights: Vec<FrameLight<'_>> = prepared
            .lights
            .iter()
            .zip(&draws)
            .map(|(l, volumes)| FrameLight {
                light: l.light.homogeneous(),
                color: LIGHT_COLORS[0].map(|c| c * 1.6 * share),
                volumes,
                shadow_map: None,
                spot: l.light.cone().copied(),
                scissor: None,
            })
            .collect();
        let frame = Frame {
            width: self.scene.width,
            height: self.scene.height,
            view_proj: prepared.view_proj,
            scene_positions: &prepared.scene_positions,
            scene_indices: &prepared.scene_indices,
            ambient: AMBIENT,
            lights: &lights,
        };
        timed(self.options.repeats, || {
            self.renderer.render(&frame).map_err(render_error)
        })
    }

    fn volumes(
        &mut self,
        technique: Technique,
        options: &ValidateOptions,
    ) -> Result<TechniqueResult, ValidateError> {
        let (validation, truths) =
            run(self.renderer, &self.scene, options, None, AMBIENT, &|_| {})?;
        let mut r = self.result(technique, validation.lights.len());
        if let (Some(t), Some(stencil)) = (truths.first(), validation.stencils.first()) {
            r.image = hard_image(t, |i| stencil.get(i).is_none_or(|&s| s != 0));
        }
        for (l, t) in validation.lights.iter().zip(&truths) {
            r.pixels += t.shadow.iter().filter(|&&s| s != Shadow::NoSurface).count();
            r.mismatched_pixels += l.shadow_mismatches;
            r.mismatched_outside_band += l.shadow_mismatches_outside_band;
        }
        let prepared = Prepared::new(&self.scene, options, &|_, _| {})?;
        let (_, ms_frame) = self.time_frame(&prepared)?;
        r.ms_volumes = self.time_volumes(&self.scene, options)?;
        r.ms_per_frame = ms_frame + r.ms_volumes;
        Ok(r)
    }

    /// The CPU truth of `lights` over the scene's geometry (no drawn
    /// volumes to compare): the one way the hard truth and the soft
    /// reference's sample lights are traced.
    fn truths(&self, lights: &[Light]) -> Result<Vec<LightTruth>, ValidateError> {
        let g = &self.geometry;
        let with: Vec<(Light, Vec<DrawnVolume<'_>>)> =
            lights.iter().map(|&l| (l, Vec::new())).collect();
        let truth = GroundTruth::new(
            self.scene.truth_view(),
            &g.positions,
            &g.indices,
            &g.tri_object,
            &g.casts,
            &with,
        )
        .map_err(|e| ValidateError::InvalidScene(e.to_string()))?;
        Ok(truth.compute(self.renderer.adapter().unclipped_depth))
    }

    /// The shadow truth of every light (computed once).
    fn hard_truth(&mut self) -> Result<&HardTruth, ValidateError> {
        if self.hard.is_none() {
            let truths = self.truths(&self.scene.lights)?;
            self.hard = Some(HardTruth { truths });
        }
        Ok(self.hard.as_ref().expect("just set"))
    }

    /// One light-map frame for `light`, timed.
    fn light_map(
        &self,
        pass: &LightMapPass,
        light: Light,
    ) -> Result<(LightMapOutput, f64), ValidateError> {
        let g = &self.geometry;
        let frame = LightMapFrame {
            width: self.scene.width,
            height: self.scene.height,
            view_proj: self.scene.view_proj(),
            positions: &g.positions,
            indices: &g.indices,
            triangle_objects: &g.tri_object,
            casts: &g.casts,
            light: light.homogeneous(),
        };
        timed(self.options.repeats, || {
            pass.render(self.renderer, &frame).map_err(render_error)
        })
    }

    fn hard_map(
        &mut self,
        technique: Technique,
        params: LightMapParams,
    ) -> Result<TechniqueResult, ValidateError> {
        let pass = LightMapPass::new(self.renderer, params).map_err(render_error)?;
        let mut outputs = Vec::with_capacity(self.scene.lights.len());
        let mut ms = 0.0;
        for &light in &self.scene.lights {
            let (out, t) = self.light_map(&pass, light)?;
            outputs.push(out);
            ms += t;
        }
        let mut r = self.result(technique, self.scene.lights.len());
        r.ms_per_frame = ms;
        let mut receivers = 0;
        let truth = self.hard_truth()?;
        for (l, (out, t)) in outputs.iter().zip(&truth.truths).enumerate() {
            if l == 0 {
                r.image = hard_image(t, |i| out.lit.get(i).is_none_or(|&v| v < 128));
            }
            for (i, &s) in t.shadow.iter().enumerate() {
                if s == Shadow::NoSurface {
                    continue;
                }
                r.pixels += 1;
                let shadowed = out.lit.get(i).is_none_or(|&v| v < 128);
                if shadowed != (s == Shadow::Shadowed) {
                    r.mismatched_pixels += 1;
                    if !t.band[i] {
                        r.mismatched_outside_band += 1;
                        receivers += usize::from(!out.caster.get(i).copied().unwrap_or(true));
                    }
                }
            }
        }
        r.receiver_mismatches_outside_band = Some(receivers);
        Ok(r)
    }

    /// The area light's CPU reference (computed once).
    fn soft_reference(&mut self) -> Result<&SoftReference, ValidateError> {
        if self.soft.is_none() {
            let centre = self
                .scene
                .lights
                .iter()
                .find(|l| l.is_point())
                .map(|l| l.homogeneous().truncate())
                .ok_or_else(|| {
                    ValidateError::InvalidScene("soft shadows need a point light".into())
                })?;
            let g = &self.geometry;
            let (lo, hi) = g.positions.iter().fold(
                (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
                |(lo, hi), p| (lo.min(Vec3::from(*p)), hi.max(Vec3::from(*p))),
            );
            let radius = self
                .options
                .soft_radius
                .unwrap_or_else(|| 0.05 * centre.distance((lo + hi) * 0.5));
            let samples = self.options.reference_samples;
            let lights = sphere_lights(centre, radius, samples, false)?;
            let n = self.scene.width as usize * self.scene.height as usize;
            let (mut lit, mut surface, mut band) = (vec![0u32; n], vec![false; n], vec![false; n]);
            for chunk in lights.chunks(32) {
                for t in self.truths(chunk)? {
                    for i in 0..n.min(t.shadow.len()) {
                        lit[i] += u32::from(t.shadow[i] == Shadow::Lit);
                        surface[i] = t.shadow[i] != Shadow::NoSurface;
                        band[i] |= t.band[i];
                    }
                }
            }
            self.soft = Some(SoftReference {
                centre,
                radius,
                samples,
                lit,
                surface,
                band,
            });
        }
        Ok(self.soft.as_ref().expect("just set"))
    }

    /// Fills the soft error fields of `r` from per-pixel lit fractions.
    fn soft_errors(&mut self, r: &mut TechniqueResult, fraction: impl Fn(usize) -> f64) {
        let Some(reference) = &self.soft else { return };
        let (mut sum, mut max) = (0.0f64, 0.0f64);
        r.image = vec![[0, 0, 0, 255]; reference.lit.len()];
        for i in (0..reference.lit.len()).filter(|&i| reference.surface[i]) {
            let want = f64::from(reference.lit[i]) / reference.samples as f64;
            let e = (fraction(i) - want).abs();
            let g = (e.min(1.0) * 255.0).round() as u8;
            r.image[i] = [g, g, g, 255];
            r.pixels += 1;
            sum += e;
            max = max.max(e);
            if e > SOFT_MISMATCH {
                r.mismatched_pixels += 1;
                r.mismatched_outside_band += usize::from(!reference.band[i]);
            }
        }
        r.lit_fraction_error = Some(sum / r.pixels.max(1) as f64);
        r.max_lit_fraction_error = Some(max);
        r.reference_samples = Some(reference.samples);
    }

    fn jitter(
        &mut self,
        technique: Technique,
        samples: usize,
    ) -> Result<TechniqueResult, ValidateError> {
        let (centre, radius) = {
            let s = self.soft_reference()?;
            (s.centre, s.radius)
        };
        let lights = sphere_lights(centre, radius, samples, true)?;
        let n = self.scene.width as usize * self.scene.height as usize;
        let mut gpu_lit = vec![0u32; n];
        let mut r = self.result(technique, 1);
        let batch = soft_batch_for(&self.scene)?;
        for chunk in lights.chunks(batch) {
            let mut sub = self.scene.clone();
            sub.lights = chunk.to_vec();
            let prepared = Prepared::new(&sub, &ValidateOptions::DEFAULT, &|_, _| {})?;
            let (out, ms) = self.time_frame(&prepared)?;
            let ms_volumes = self.time_volumes(&sub, &ValidateOptions::DEFAULT)?;
            r.ms_volumes += ms_volumes;
            r.ms_per_frame += ms + ms_volumes;
            for stencil in &out.stencil {
                for (c, &s) in gpu_lit.iter_mut().zip(stencil) {
                    *c += u32::from(s == 0);
                }
            }
        }
        self.soft_errors(&mut r, |i| f64::from(gpu_lit[i]) / samples as f64);
        Ok(r)
    }

    fn pcf(
        &mut self,
        technique: Technique,
        size: u32,
        radius: u32,
    ) -> Result<TechniqueResult, ValidateError> {
        let centre = self.soft_reference()?.centre;
        let light = Light::point(centre).map_err(|e| ValidateError::InvalidScene(e.to_string()))?;
        let pass = LightMapPass::new(
            self.renderer,
            LightMapParams {
                kind: LightMapKind::Depth {
                    bias: Some(pcf_bias(radius)),
                    pcf_radius: radius,
                },
                size,
            },
        )
        .map_err(render_error)?;
        let (out, ms) = self.light_map(&pass, light)?;
        let mut r = self.result(technique, 1);
        r.ms_per_frame = ms;
        self.soft_errors(&mut r, |i| {
            f64::from(out.lit.get(i).copied().unwrap_or(255)) / 255.0
        });
        Ok(r)
    }
}
