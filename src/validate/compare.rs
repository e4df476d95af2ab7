//! Render a scene, compare every pixel's stencil with the ground truth,
//! and keep what was found: counts per light, the images, the mismatch
//! maps.

use crate::render::{
    Frame, FrameLight, GpuFrameVolumes, Renderer, ShadowMapParams, VolumeDraw, VolumePath,
};
use crate::truth::{LightTruth, Shadow};

use super::key::{BAND_COLOR, BOTH_MISMATCH_COLOR, COUNT_MISMATCH_COLOR, SHADOW_MISMATCH_COLOR};
use super::options::{render_error, ValidateError, ValidateOptions};
use super::prepare::Prepared;
use super::results::{LightValidation, MismatchKind, PixelMismatch, Validation, FIRST_MISMATCHES};
use super::scene::Scene;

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
    // the lights are reported as given; everything else is drawn and
    // checked relative to the scene's origin
    let world = scene;
    let origin = match options.camera_relative {
        true => world.render_origin(),
        false => crate::placement::RenderOrigin::WORLD,
    };
    // a scene near the world's origin is used as it is (no copy)
    let moved;
    let scene = if origin == crate::placement::RenderOrigin::WORLD {
        world
    } else {
        moved = world
            .relative_to(&origin)
            .map_err(ValidateError::InvalidScene)?;
        &moved
    };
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
            spot: l.light.cone().copied(),
            scissor: l.scissor,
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
    let out = out.map_err(render_error)?;
    report(Stage::Render, 1, 1);
    let mut truth = prepared
        .truth
        .compute_with_progress(renderer.adapter().unclipped_depth, &|done, total| {
            report(Stage::Truth, done, total)
        });
    let (width, height) = prepared.truth.size();
    // outside a light's scissor nothing is counted: the expected count
    // there is 0 (and the light reaches none of those pixels, so the
    // shadow truth says unlit, and no count is compared with the model)
    for (light, t) in prepared.lights.iter().zip(&mut truth) {
        if let Some(r) = light.scissor {
            for i in 0..width * height {
                if !r.contains((i % width) as u32, (i / width) as u32) {
                    t.expected[i] = 0;
                    if let Some(m) = t.model.get_mut(i) {
                        *m = 0;
                    }
                }
            }
        }
    }
    let n = width * height;
    let mut results = Vec::with_capacity(prepared.lights.len());
    let mut maps = Vec::with_capacity(prepared.lights.len());
    let mut shadow_map_maps = Vec::new();
    for (l, (light, t)) in prepared.lights.iter().zip(&truth).enumerate() {
        report(Stage::Compare, l, prepared.lights.len());
        let stencil = out.stencil.get(l).map_or(&[][..], |s| &s[..]);
        let mut r = LightValidation {
            light: world
                .lights
                .get(l)
                .map_or(light.light, |w| *w)
                .homogeneous(),
            spot: light.light.cone().copied(),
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
            volume_fragments: light.fragments,
        };
        let mut map = Vec::with_capacity(n);
        for i in 0..n {
            let gpu = stencil.get(i).copied();
            let count_bad = gpu != Some(t.expected[i].rem_euclid(256) as u8);
            let shadow_bad = match t.shadow[i] {
                Shadow::NoSurface | Shadow::Unlit => false,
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
                            s => Some(s != Shadow::Lit),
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
                    Shadow::NoSurface | Shadow::Unlit => false,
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
    report(Stage::Compare, prepared.lights.len(), prepared.lights.len());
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
        render_origin: origin.origin(),
    };
    Ok((validation, truth))
}
