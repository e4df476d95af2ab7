//! Preparation: a [`Scene`] turned into what the GPU frame and the ground
//! truth share — the welded scene triangles, each caster's volume per
//! light with its method, and the [`GroundTruth`] over exactly those
//! triangles.

use std::collections::HashMap;

use crate::light::Light;
use crate::mesh::Adjacency;
use crate::render::{GpuVolumeDraw, VolumeDraw, VolumePath};
use crate::truth::{DrawnVolume, GroundTruth, ModelCaster, TruthError};
use crate::vocabulary::Cull;
use crate::vocabulary::Method;
use crate::vocabulary::Scheme;
use crate::volume::edge_mesh::EdgeMesh;
use crate::volume::per_light::builder::VolumeBuilder;
use crate::volume::per_light::sink::VolumeBuffers;
use crate::volume::per_mesh::caster::Caster;
use crate::volume::per_view::camera::CameraError;
use crate::volume::per_view::clamp::{clamp_plane, clamp_volume, Clamp};
use crate::volume::per_view::fill::volume_fragments;
use crate::volume::per_view::method::choose_for_caster;
use crate::volume::per_view::screen_bounds::{light_bounds, ScreenRect};

use super::options::{ValidateError, ValidateOptions};
use super::results::{CasterMethod, VolumeFragments};
use super::scene::Scene;

/// One drawn volume.
pub(super) struct PreparedVolume {
    pub(super) buffers: VolumeBuffers,
    pub(super) method: Method,
    /// The caster's object index (into [`Prepared::casters`]).
    pub(super) object: usize,
    /// The scheme it was built with (resolved).
    pub(super) scheme: Scheme,
    /// What the GPU draws instead of the intact volume (a test hook's
    /// crack); `None`: the intact draw.
    gpu_indices: Option<Vec<u32>>,
}

impl PreparedVolume {
    /// The intact draw: what [`Method::drawn`] says this method draws.
    fn drawn(&self) -> &[u32] {
        self.method.drawn(&self.buffers).unwrap_or(&[])
    }

    /// What the GPU draws: the intact draw, or the cracked one (a side
    /// quad removed before the caps, which moves the reversed light cap's
    /// range back by as many indices).
    pub(super) fn gpu_draw(&self) -> VolumeDraw<'_> {
        let indices = self.gpu_indices.as_deref().unwrap_or_else(|| self.drawn());
        let removed = (self.drawn().len() - indices.len()) as u32;
        let back = |r: std::ops::Range<u32>| {
            r.start.saturating_sub(removed)..r.end.saturating_sub(removed)
        };
        VolumeDraw {
            positions: &self.buffers.positions,
            indices,
            method: self.method,
            light_cap: back(self.method.drawn_light_cap(&self.buffers)),
            reversed_light_cap: back(self.method.drawn_reversed(&self.buffers)),
        }
    }
}

/// One light: its volumes and their methods.
pub(super) struct PreparedLight {
    pub(super) light: Light,
    pub(super) casters: Vec<CasterMethod>,
    pub(super) volumes: Vec<PreparedVolume>,
    /// The independent count's view of the casters (`truth/model.rs`).
    pub(super) model: Vec<ModelCaster>,
    /// The fill of the volumes as [`Cull::None`] would draw them and as
    /// drawn.
    pub(super) fragments: VolumeFragments,
    /// The pixels the volumes are counted in ([`Cull::Scissor`] and up:
    /// what a spot light's range can reach); `None`: all of them.
    pub(super) scissor: Option<ScreenRect>,
}

impl PreparedLight {
    pub(super) fn method_name(&self) -> String {
        let mut names = self.casters.iter().map(|c| c.method.name());
        match names.next() {
            None => "none".into(),
            Some(first) if names.all(|n| n == first) => first.into(),
            Some(_) => "mixed".into(),
        }
    }
}

/// Everything the GPU frame and the CPU truth share.
pub(super) struct Prepared {
    pub(super) view_proj: glam::Mat4,
    pub(super) scene_positions: Vec<[f32; 3]>,
    pub(super) scene_indices: Vec<u32>,
    /// Per scene triangle: its object's index in the scene.
    pub(super) tri_object: Vec<u32>,
    pub(super) lights: Vec<PreparedLight>,
    pub(super) truth: GroundTruth,
    /// Per scene object, its caster (`None`: a receiver only).
    pub(super) casters: Vec<Option<Caster>>,
}

fn truth_error(e: TruthError) -> ValidateError {
    match e {
        TruthError::SingularView => ValidateError::Camera(CameraError::Singular),
        e => ValidateError::InvalidScene(e.to_string()),
    }
}

impl Prepared {
    /// `progress(lights_done, lights)` as each light's volumes are built.
    pub(super) fn new(
        scene: &Scene,
        options: &ValidateOptions,
        progress: &dyn Fn(usize, usize),
    ) -> Result<Self, ValidateError> {
        // the camera first: its errors name their cause (eye on the
        // target, up along the view, an overflow), the view's only that
        // the matrix is singular
        let camera = scene.camera()?;
        let view = scene.truth_view();
        view.check().map_err(truth_error)?;

        // The scene: every object's welded triangles.
        let mut scene_positions: Vec<[f32; 3]> = Vec::new();
        let mut scene_indices: Vec<u32> = Vec::new();
        let mut tri_object = Vec::new();
        // faces that bound a shadow, for the independent count
        let mut counted = Vec::new();
        let mut casters: Vec<Option<Caster>> = Vec::with_capacity(scene.objects.len());
        for (o, object) in scene.objects.iter().enumerate() {
            let caster = object.casts_shadow.then(|| Caster::new(&object.mesh));
            let receiver;
            let adjacency = match &caster {
                Some(c) => c.adjacency(),
                None => {
                    receiver = Adjacency::new(&object.mesh);
                    &receiver
                }
            };
            let base = u32::try_from(scene_positions.len())
                .ok()
                .filter(|b| b.checked_add(adjacency.positions().len() as u32).is_some())
                .ok_or_else(|| ValidateError::InvalidScene("too many vertices".into()))?;
            scene_positions.extend(adjacency.positions().iter().map(|p| p.to_array()));
            for (f, t) in adjacency.triangles().iter().enumerate() {
                scene_indices.extend(t.iter().map(|&i| i + base));
                tri_object.push(o as u32);
                counted.push(caster.is_some() && !adjacency.is_degenerate(f));
            }
            casters.push(caster);
        }
        let casts: Vec<bool> = scene.objects.iter().map(|o| o.casts_shadow).collect();
        // every object receives shadows: the boxes a clamped volume keeps
        let boxes: Vec<(glam::Vec3, glam::Vec3)> = scene
            .objects
            .iter()
            .filter_map(|o| o.mesh.bounds())
            .collect();
        let size = (scene.width, scene.height);
        // the GPU paths build whole volumes: scissored at most
        let cull = match options.path {
            VolumePath::Cpu => options.cull,
            _ => options.cull.min(Cull::Scissor),
        };

        let mut builder = VolumeBuilder::new();
        let mut lights = Vec::with_capacity(scene.lights.len());
        for (l, &light) in scene.lights.iter().enumerate() {
            progress(l, scene.lights.len());
            let scissor = (cull >= Cull::Scissor)
                .then(|| light_bounds(&light, view.view_proj, size.0, size.1))
                .flatten()
                .map(|b| b.rect);
            let mut prepared = PreparedLight {
                light,
                scissor,
                casters: Vec::new(),
                volumes: Vec::new(),
                model: Vec::new(),
                fragments: VolumeFragments {
                    cull,
                    none: 0,
                    drawn: 0,
                },
            };
            for (o, caster) in casters.iter().enumerate() {
                let Some(caster) = caster else { continue };
                let name = scene.objects[o].name.clone();
                let built = builder
                    .build_buffers(caster, light, &options.volume_for(caster))
                    .map_err(|source| ValidateError::Volume {
                        object: name.clone(),
                        light: l,
                        source,
                    })?;
                let scheme = built.stats.scheme;
                let mut buffers = built.buffers;
                let mut method = options
                    .method
                    .unwrap_or_else(|| choose_for_caster(caster, scheme, light, &camera, None));
                let fill = |b: &VolumeBuffers, m: Method, scissor| {
                    let drawn = m.drawn(b).unwrap_or(&[]);
                    volume_fragments(&b.positions, drawn, view.view_proj, size.0, size.1, scissor)
                };
                let whole = fill(&buffers, method, None);
                prepared.fragments.none += whole;
                if cull == Cull::Clamp && method != Method::None {
                    let clamp = |method: Method| {
                        // z-pass counts from the eye: keep it, and every
                        // receiver whole, in front too
                        let eye = (method == Method::ZPass).then(|| camera.eye());
                        match caster.bounds().map(|b| clamp_plane(&light, b, &boxes, eye)) {
                            Some(Clamp::Plane(plane)) => clamp_volume(&buffers, &light, &plane)
                                .map(|b| (Some(b), method))
                                .map_err(|e| {
                                    ValidateError::InvalidScene(format!(
                                        "clamping the volume of {name:?} for light {l}: {e}"
                                    ))
                                }),
                            // its shadow falls on no receiver: culled
                            Some(Clamp::NoReceiver) => Ok((None, Method::None)),
                            Some(Clamp::Infinite) | None => Ok((None, method)),
                        }
                    };
                    let (mut cut, mut chosen) = clamp(method)?;
                    // a z-pass volume clamps only beyond everything; z-fail,
                    // right everywhere, clamps to its shadow: draw the one
                    // that costs less fill (a method chosen by the caller
                    // stays)
                    if method == Method::ZPass && options.method.is_none() {
                        let (zfail, m) = clamp(Method::ZFail)?;
                        let cost = |b: &Option<VolumeBuffers>, m| {
                            fill(b.as_ref().unwrap_or(&buffers), m, scissor)
                        };
                        if cost(&zfail, m) < cost(&cut, chosen) {
                            (cut, chosen) = (zfail, m);
                        }
                    }
                    if let Some(b) = cut {
                        buffers = b;
                    }
                    method = chosen;
                }
                let drawn_fill = fill(&buffers, method, scissor);
                prepared.fragments.drawn += drawn_fill;
                let drawn = VolumeDraw::from_buffers(&buffers, method)
                    .map_err(|e| ValidateError::InvalidScene(e.to_string()))?
                    .indices
                    .len()
                    / 3;
                prepared.model.push(ModelCaster {
                    object: o as u32,
                    robust: scheme == Scheme::Robust,
                    method,
                });
                prepared.casters.push(CasterMethod {
                    name,
                    method,
                    scheme,
                    triangles: drawn,
                    triangles_saved: buffers.indices.len() / 3 - drawn,
                    volume_fragments: VolumeFragments {
                        cull,
                        none: whole,
                        drawn: drawn_fill,
                    },
                });
                if method != Method::None && drawn > 0 {
                    prepared.volumes.push(PreparedVolume {
                        buffers,
                        method,
                        object: o,
                        scheme,
                        gpu_indices: None,
                    });
                }
            }
            lights.push(prepared);
        }
        progress(scene.lights.len(), scene.lights.len());
        let truth_lights: Vec<(Light, Vec<DrawnVolume<'_>>)> = lights
            .iter()
            .map(|l| {
                let volumes = l
                    .volumes
                    .iter()
                    .map(|v| DrawnVolume {
                        positions: &v.buffers.positions,
                        indices: v.drawn(),
                        method: v.method,
                        light_cap: v.method.drawn_light_cap(&v.buffers),
                    })
                    .collect();
                (l.light, volumes)
            })
            .collect();
        let truth = GroundTruth::new(
            view,
            &scene_positions,
            &scene_indices,
            &tri_object,
            &casts,
            &truth_lights,
        )
        .and_then(|t| {
            let model: Vec<Vec<ModelCaster>> = lights.iter().map(|l| l.model.clone()).collect();
            t.with_model(&counted, &model)
        })
        .map_err(truth_error)?;
        drop(truth_lights);
        #[cfg(any(test, feature = "test-hooks"))]
        if options.sabotage {
            for light in &mut lights {
                crack(light, &truth);
            }
        }
        Ok(Self {
            view_proj: view.view_proj,
            scene_positions,
            scene_indices,
            tri_object,
            lights,
            truth,
            casters,
        })
    }
}

/// The static edge meshes of the `gpu` path: one per caster and scheme
/// drawn.
pub(super) type EdgeMeshes = HashMap<(usize, Scheme), EdgeMesh>;

impl Prepared {
    /// The edge meshes [`Prepared::gpu_draws`] needs for `path` (none but
    /// for [`VolumePath::Gpu`]).
    pub(super) fn edge_meshes(
        &self,
        path: VolumePath,
        names: &dyn Fn(usize) -> String,
    ) -> Result<EdgeMeshes, ValidateError> {
        let mut out = EdgeMeshes::new();
        if path != VolumePath::Gpu {
            return Ok(out);
        }
        for v in self.lights.iter().flat_map(|l| &l.volumes) {
            let key = (v.object, v.scheme);
            if out.contains_key(&key) {
                continue;
            }
            let Some(Some(caster)) = self.casters.get(v.object) else {
                continue;
            };
            let mesh = EdgeMesh::new(caster, v.scheme).map_err(|e| {
                ValidateError::InvalidScene(format!("the edge mesh of {:?}: {e}", names(v.object)))
            })?;
            out.insert(key, mesh);
        }
        Ok(out)
    }

    /// Per light, the volumes `path` builds on the GPU (none for
    /// [`VolumePath::Cpu`]), with each volume's method and scheme.
    pub(super) fn gpu_draws<'a>(
        &'a self,
        path: VolumePath,
        meshes: &'a EdgeMeshes,
    ) -> Vec<Vec<GpuVolumeDraw<'a>>> {
        self.lights
            .iter()
            .map(|l| {
                l.volumes
                    .iter()
                    .filter_map(|v| {
                        let caster = self.casters.get(v.object)?.as_ref()?;
                        match path {
                            VolumePath::Gpu => Some(GpuVolumeDraw::EdgeMesh {
                                mesh: meshes.get(&(v.object, v.scheme))?,
                                method: v.method,
                            }),
                            VolumePath::Compute => Some(GpuVolumeDraw::Compute {
                                caster,
                                scheme: v.scheme,
                                method: v.method,
                            }),
                            _ => None,
                        }
                    })
                    .collect()
            })
            .collect()
    }
}

/// Test hook: removes from the first drawn volume's GPU indices the side
/// quad whose removal changes the most stencil counts (point lights: two
/// triangles per quad, directional lights: one), estimated on a coarse
/// grid of pixel centres — the crossings behind the visible surface for
/// z-fail, in front of it for z-pass. The truth keeps the intact volume.
#[cfg(any(test, feature = "test-hooks"))]
fn crack(light: &mut PreparedLight, truth: &GroundTruth) {
    let per_quad = if light.light.is_point() { 6 } else { 3 };
    let Some(volume) = light.volumes.first_mut() else {
        return;
    };
    let drawn = volume.drawn().to_vec();
    let sides = (volume.buffers.sides.end as usize).min(drawn.len());
    let (width, height) = truth.size();
    let rays: Vec<(glam::Vec3, f64)> = (0..48)
        .flat_map(|j| (0..64).map(move |i| (i, j)))
        .map(|(i, j)| {
            truth.primary_hit(
                (i as f64 + 0.5) * width as f64 / 64.0,
                (j as f64 + 0.5) * height as f64 / 48.0,
            )
        })
        .collect();
    let zfail = volume.method == Method::ZFail;
    let positions = &volume.buffers.positions;
    let crossings = |q: usize| -> usize {
        drawn[q * per_quad..(q + 1) * per_quad]
            .chunks_exact(3)
            .map(|t| {
                let tri = [t[0], t[1], t[2]].map(|k| positions.get(k as usize).copied());
                match tri {
                    [Some(a), Some(b), Some(c)] => truth.crossings_counted(a, b, c, zfail, &rays),
                    _ => 0,
                }
            })
            .sum()
    };
    let Some(best) = (0..sides / per_quad).max_by_key(|&q| crossings(q)) else {
        return;
    };
    let mut cracked = drawn;
    cracked.drain(best * per_quad..(best + 1) * per_quad);
    volume.gpu_indices = Some(cracked);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::truth::Shadow;
    use crate::validate::default_scene;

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
