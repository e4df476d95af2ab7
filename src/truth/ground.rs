//! The scene, its drawn volumes and the view, prepared once for per-pixel
//! truths ([`GroundTruth::new`]), with the independent count's faces
//! ([`GroundTruth::with_model`]).

use std::collections::HashMap;

use glam::{DVec3, DVec4, Vec3};

use crate::light::Light;
use crate::mesh::weld::position_key;
use crate::mesh::NO_INDEX;
use crate::vocabulary::Method;

use super::bvh::Bvh;
use super::count::{tile_range, xyz, View, VolTri, TILE};
use super::error::TruthError;
use super::model::{ModelCaster, ModelFaces, ModelLight, ModelScene};
use super::view::TruthView;

/// One volume as the GPU draws it: homogeneous positions (`w = 0` at
/// infinity), the drawn triangle list, how it is counted, and which of
/// its triangles are the light cap (drawn with the cap depth bias,
/// [`crate::volume::cap_depth`]), as `render::VolumeDraw` says.
///
/// ```
/// use shadow_volume::{truth::DrawnVolume, Method};
/// let empty = DrawnVolume { positions: &[], indices: &[], method: Method::ZFail, light_cap: 0..0 };
/// assert!(empty.indices.is_empty());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DrawnVolume<'a> {
    /// Homogeneous positions.
    pub positions: &'a [[f32; 4]],
    /// Triangles into `positions`, counter-clockwise = outward, as drawn.
    pub indices: &'a [u32],
    /// z-pass or z-fail ([`Method::None`] counts nothing).
    pub method: Method,
    /// The index range (into `indices`) of the light cap, which z-fail
    /// draws with the cap depth bias; `0..0` when it has none. (A clamped
    /// volume, [`crate::volume::clamp_volume`], has finite sides and dark
    /// cap: only this range says which triangles are the cap.)
    pub light_cap: std::ops::Range<u32>,
}

/// Whether a pixel's visible surface sees a light.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shadow {
    /// The light reaches the visible point.
    Lit,
    /// A caster blocks it, or the point is on a caster facing away.
    Shadowed,
    /// The pixel shows no surface (background).
    NoSurface,
    /// The light does not shine there at all: outside a spot light's cone
    /// or beyond its range. Shadowed or not makes no difference; the
    /// validator compares only the stencil count there.
    Unlit,
}

/// One light's truth per pixel, top row first.
///
/// See [`GroundTruth::compute`] for an example.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LightTruth {
    /// The stencil count the GPU must produce (compare modulo 256).
    pub expected: Vec<i32>,
    /// The shadow truth.
    pub shadow: Vec<Shadow>,
    /// Whether the pixel is in the boundary band.
    pub band: Vec<bool>,
    /// The independent count at the pixel centre, from the casters' faces
    /// and the light alone ([`GroundTruth::with_model`]; `model.rs`), for
    /// surface pixels — 0 elsewhere; empty without a model.
    pub model: Vec<i32>,
}

/// One light: its volume triangles, binned per screen tile.
#[derive(Debug, Clone)]
pub(super) struct TruthLight {
    pub(super) light: Light,
    pub(super) tris: Vec<VolTri>,
    pub(super) bins: Vec<Vec<u32>>,
    pub(super) model: Option<ModelLight>,
}

/// The scene, its volumes and the view, prepared for per-pixel truths.
///
/// See [`GroundTruth::compute`] for an example.
#[derive(Debug, Clone)]
pub struct GroundTruth {
    pub(super) width: usize,
    pub(super) height: usize,
    pub(super) view: View,
    /// [`View::ray_steps`].
    pub(super) steps: (DVec3, DVec3),
    /// `row 2 − row 3` of the view-projection matrix: the near plane is
    /// where it is 0 (clip z = w), in front where it is negative.
    pub(super) near_row: DVec4,
    /// Rows 2 and 3 of the view-projection matrix: a point's depth is
    /// their ratio (clip `z / w`).
    pub(super) depth_rows: (DVec4, DVec4),
    pub(super) eye: Vec3,
    /// Per scene triangle: its object and its three positions.
    pub(super) tri_object: Vec<u32>,
    pub(super) tri_positions: Vec<[Vec3; 3]>,
    /// Per object: casts shadows.
    pub(super) casts: Vec<bool>,
    pub(super) primary: Bvh,
    pub(super) casters: Bvh,
    /// Scene triangle → its index in `casters`, or [`NO_INDEX`].
    pub(super) caster_index: Vec<u32>,
    /// Scene triangle → the first scene triangle with its [`tri_key`]: the
    /// triangles a cap drawn with that key is bit-identical in depth with
    /// (a two-sided face's two copies share one).
    pub(super) tri_class: Vec<u32>,
    /// The independent count's faces ([`GroundTruth::with_model`]).
    pub(super) model: Option<ModelFaces>,
    pub(super) lights: Vec<TruthLight>,
    pub(super) tiles_x: usize,
    pub(super) tiles_y: usize,
}

impl GroundTruth {
    /// Prepares the truth for a scene drawn as `scene_indices` over
    /// `scene_positions` (counter-clockwise front faces, back faces
    /// culled), `triangle_object[t]` naming each triangle's object and
    /// `casts_shadow[o]` whether object `o` casts, and per light its
    /// volumes as drawn. A volume triangle with the same three positions
    /// as a scene triangle, bit for bit, is that triangle's light cap.
    ///
    /// # Errors
    ///
    /// [`TruthError`] for an empty image, a singular view, mismatched
    /// lengths or an index out of range.
    ///
    /// See [`GroundTruth::compute`] for an example.
    pub fn new(
        view: TruthView,
        scene_positions: &[[f32; 3]],
        scene_indices: &[u32],
        triangle_object: &[u32],
        casts_shadow: &[bool],
        lights: &[(Light, Vec<DrawnVolume<'_>>)],
    ) -> Result<Self, TruthError> {
        let inv = view.check()?;
        let (width, height) = (view.width as usize, view.height as usize);
        let triangles: Vec<[u32; 3]> = scene_indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        if !scene_indices.len().is_multiple_of(3) || triangle_object.len() != triangles.len() {
            return Err(TruthError::LengthMismatch {
                what: "triangle objects",
                expected: scene_indices.len().div_ceil(3),
                got: triangle_object.len(),
            });
        }
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i as usize >= scene_positions.len()) {
                return Err(TruthError::IndexOutOfRange {
                    what: "scene",
                    triangle: t,
                    index,
                    vertices: scene_positions.len(),
                });
            }
        }
        if let Some(&o) = triangle_object
            .iter()
            .find(|&&o| o as usize >= casts_shadow.len())
        {
            return Err(TruthError::LengthMismatch {
                what: "casts_shadow",
                expected: o as usize + 1,
                got: casts_shadow.len(),
            });
        }
        let positions: Vec<Vec3> = scene_positions.iter().map(|&p| Vec3::from(p)).collect();
        let tri_positions: Vec<[Vec3; 3]> = triangles
            .iter()
            .map(|t| t.map(|i| positions[i as usize]))
            .collect();
        let primary = Bvh::new(&positions, &triangles);
        // A face repeated on the same three vertices (either winding) is
        // one surface, as the volume stage counts it (`Adjacency`'s
        // duplicates): one caster triangle, which a point on any copy skips.
        let mut caster_index = vec![NO_INDEX; triangles.len()];
        let mut caster_tris = Vec::new();
        let mut first_copy: HashMap<[u32; 3], u32> = HashMap::new();
        for (i, t) in triangles.iter().enumerate() {
            if casts_shadow[triangle_object[i] as usize] {
                let mut key = *t;
                key.sort_unstable();
                let next = caster_tris.len() as u32;
                let index = *first_copy.entry(key).or_insert(next);
                if index == next {
                    caster_tris.push(*t);
                }
                caster_index[i] = index;
            }
        }
        drop(first_copy);
        let casters = Bvh::new(&positions, &caster_tris);
        let mut by_key: HashMap<[[u32; 3]; 3], u32> = HashMap::with_capacity(triangles.len());
        let tri_class: Vec<u32> = tri_positions
            .iter()
            .enumerate()
            .map(|(i, p)| *by_key.entry(tri_key(p[0], p[1], p[2])).or_insert(i as u32))
            .collect();
        let view_rays = View { width, height, inv };
        let eye4 = view.eye.extend(1.0).to_array();
        let steps = view_rays.ray_steps();
        let (tiles_x, tiles_y) = (width.div_ceil(TILE), height.div_ceil(TILE));
        let vp64 = view.view_proj.as_dmat4();
        let mut prepared = Vec::with_capacity(lights.len());
        for &(light, ref volumes) in lights {
            let mut l = TruthLight {
                light,
                tris: Vec::new(),
                bins: vec![Vec::new(); tiles_x * tiles_y],
                model: None,
            };
            for volume in volumes.iter().filter(|v| v.method != Method::None) {
                let caps = volume.light_cap.start as usize / 3..volume.light_cap.end as usize / 3;
                for (t, tri) in volume.indices.chunks_exact(3).enumerate() {
                    let mut p = [[0.0; 4]; 3];
                    for (k, &i) in tri.iter().enumerate() {
                        p[k] = *volume.positions.get(i as usize).ok_or(
                            TruthError::IndexOutOfRange {
                                what: "volume",
                                triangle: t,
                                index: i,
                                vertices: volume.positions.len(),
                            },
                        )?;
                    }
                    let [a, b, c] = p;
                    let zfail = volume.method == Method::ZFail;
                    let cap = zfail && caps.contains(&t);
                    let Some(mut vt) = VolTri::new(a, b, c, eye4, steps, zfail, cap) else {
                        continue;
                    };
                    if cap && a[3] == 1.0 && b[3] == 1.0 && c[3] == 1.0 {
                        let key = tri_key(xyz(a), xyz(b), xyz(c));
                        vt.coincident = by_key.get(&key).copied().unwrap_or(NO_INDEX);
                    }
                    let k = l.tris.len() as u32;
                    if let Some((x0, y0, x1, y1)) = tile_range(vp64, [a, b, c], width, height) {
                        for ty in y0..=y1 {
                            for tx in x0..=x1 {
                                if vt.may_cover(&view_rays, tx, ty) {
                                    l.bins[ty * tiles_x + tx].push(k);
                                }
                            }
                        }
                    }
                    l.tris.push(vt);
                }
            }
            prepared.push(l);
        }
        let m = view.view_proj.as_dmat4();
        Ok(Self {
            width,
            height,
            view: view_rays,
            steps,
            near_row: m.row(2) - m.row(3),
            depth_rows: (m.row(2), m.row(3)),
            eye: view.eye,
            tri_object: triangle_object.to_vec(),
            tri_positions,
            casts: casts_shadow.to_vec(),
            primary,
            casters,
            caster_index,
            tri_class,
            model: None,
            lights: prepared,
            tiles_x,
            tiles_y,
        })
    }

    /// The closest front face along the ray through pixel coordinates
    /// `(sx, sy)` (from the top left, in pixels) and its distance; the
    /// primary BVH's view of the scene.
    #[cfg(any(test, feature = "test-hooks"))]
    pub(crate) fn primary_hit(&self, sx: f64, sy: f64) -> (glam::Vec3, f64) {
        let d = self.view.ray(sx, sy);
        let hit = self.primary.closest_hit_culled(
            self.eye,
            d,
            0.0,
            f32::INFINITY,
            super::ray::Cull::Back,
        );
        (d, hit.map_or(f64::INFINITY, |h| f64::from(h.t)))
    }

    /// The scene as the independent count reads it.
    pub(super) fn model_scene(&self) -> ModelScene<'_> {
        ModelScene {
            eye: self.eye,
            tri_object: &self.tri_object,
            tri_positions: &self.tri_positions,
        }
    }

    /// The image size this truth was prepared for, `(width, height)`.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::truth::{GroundTruth, TruthView};
    /// let view = TruthView::look_at(Vec3::Z, Vec3::ZERO, Vec3::Y, 1.0, 0.1, 16, 8);
    /// let truth = GroundTruth::new(view, &[], &[], &[], &[], &[])?;
    /// assert_eq!(truth.size(), (16, 8));
    /// # Ok::<(), shadow_volume::truth::TruthError>(())
    /// ```
    #[must_use]
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// How many of `rays` (direction, distance to the visible surface)
    /// cross the volume triangle `(a, b, c)` where its method counts: behind
    /// the surface for z-fail, in front of it for z-pass.
    #[cfg(any(test, feature = "test-hooks"))]
    pub(crate) fn crossings_counted(
        &self,
        a: [f32; 4],
        b: [f32; 4],
        c: [f32; 4],
        zfail: bool,
        rays: &[(Vec3, f64)],
    ) -> usize {
        use crate::predicates::homogeneous::Crossing;
        let eye4 = self.eye.extend(1.0).to_array();
        let Some(tri) = VolTri::new(a, b, c, eye4, self.steps, zfail, false) else {
            return 0;
        };
        rays.iter()
            .filter(|&&(d, hit)| match tri.classify(d, eye4) {
                (Crossing::Cross(_), lambda) => {
                    let t = if tri.infinite || lambda == 0.0 {
                        f64::INFINITY
                    } else {
                        -tri.nx / lambda
                    };
                    (t > hit) == zfail
                }
                _ => false,
            })
            .count()
    }
}

/// A triangle's key for the coincident-cap lookup: its first vertex's
/// [`position_key`], then the other two sorted. A cap is its caster
/// triangle drawn again from the same first vertex (as is, or flipped as
/// `(a, c, b)`), which a rasteriser interpolates to the same depths; the
/// same triangle started at another vertex (the flipped cap of a
/// two-sided face's back, say) is not bit-identical in depth, so it is a
/// depth tie for the band, not a certain "beyond".
fn tri_key(a: Vec3, b: Vec3, c: Vec3) -> [[u32; 3]; 3] {
    let [ka, kb, kc] = [a, b, c].map(|p| position_key(p.to_array()));
    [ka, kb.min(kc), kb.max(kc)]
}

impl GroundTruth {
    /// Adds the independent count ([`LightTruth::model`](super::LightTruth::model), this module):
    /// `counted[t]` says whether scene triangle `t` is a face of a caster
    /// that bounds a shadow (not degenerate, not a repeat of an earlier
    /// face in the same winding: `Adjacency::is_degenerate` is false), and
    /// `casters[l]` how each caster's volume is counted for light `l`.
    ///
    /// # Errors
    ///
    /// [`TruthError::LengthMismatch`] when `counted` is not one flag per
    /// scene triangle, `casters` not one list per light, or a caster names
    /// an object the scene does not have.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::truth::{GroundTruth, ModelCaster, TruthView};
    /// use shadow_volume::{mesh::shapes, Method, Light};
    /// let cube = shapes::cube(Vec3::new(-1.0, -1.0, 1.0), Vec3::new(1.0, 1.0, 3.0));
    /// let floor = shapes::grid(Vec3::new(-6.0, -6.0, 0.0), Vec3::X * 12.0, Vec3::Y * 12.0, 1, 1);
    /// let mut scene = cube.clone();
    /// scene.append(&floor)?;
    /// let objects: Vec<u32> = (0..scene.triangles().len()).map(|t| u32::from(t >= 12)).collect();
    /// let view = TruthView::look_at(Vec3::new(0.0, -0.01, 20.0), Vec3::ZERO, Vec3::Z, 1.0, 0.1, 64, 64);
    /// let light = Light::point(Vec3::new(0.0, 0.0, 4.0))?;
    /// let truth = GroundTruth::new(
    ///     view,
    ///     &scene.positions().iter().map(|p| p.to_array()).collect::<Vec<_>>(),
    ///     &scene.triangles().iter().flatten().copied().collect::<Vec<_>>(),
    ///     &objects,
    ///     &[true, false],
    ///     &[(light, vec![])],
    /// )?
    /// .with_model(&vec![true; scene.triangles().len()], &[vec![ModelCaster { object: 0, robust: false, method: Method::ZFail }]])?;
    /// let t = &truth.compute(true)[0];
    /// // the floor under the cube is behind one lit face (the cube's top)
    /// let centre = 32 * 64 + 32;
    /// assert_eq!(t.model[centre], 0, "the top face itself is not behind itself");
    /// assert!(t.model.iter().any(|&c| c == 1));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_model(
        mut self,
        counted: &[bool],
        casters: &[Vec<ModelCaster>],
    ) -> Result<Self, TruthError> {
        if casters.len() != self.lights.len() {
            return Err(TruthError::LengthMismatch {
                what: "model lights",
                expected: self.lights.len(),
                got: casters.len(),
            });
        }
        let faces = ModelFaces::new(&self.tri_positions, counted)?;
        let mut models = Vec::with_capacity(casters.len());
        for (light, c) in self.lights.iter().zip(casters) {
            models.push(faces.light(&self.model_scene(), light.light, c, self.casts.len())?);
        }
        for (light, m) in self.lights.iter_mut().zip(models) {
            light.model = Some(m);
        }
        self.model = Some(faces);
        Ok(self)
    }
}
