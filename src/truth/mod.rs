//! The CPU ground truth: what the stencil buffer must hold at every pixel,
//! computed by ray casting, independent of any rasteriser and built
//! without wgpu.
//!
//! Follows Everitt and Kilgard, "Practical and Robust Stenciled Shadow
//! Volumes for Hardware-Accelerated Rendering" (NVIDIA, 2002) for what the
//! GPU counts (z-pass, z-fail, the infinite reverse-Z far plane, depth
//! clamping), and Woop, Benthin and Wald, "Watertight Ray/Triangle
//! Intersection" (JCGT 2013) for the ray casting ([`ray`], [`bvh`]).
//!
//! | module | what it does |
//! |---|---|
//! | [`ray`] | the watertight ray/triangle test |
//! | [`bvh`] | binned-SAH BVH, closest and any hit |
//! | `count` | one volume triangle's crossing of a view ray, as the stencil counts it |
//! | `pixel` | one sample: the visible surface, each light's count, the shadow truth |
//! | `band` | the boundary band from pixel centres and corners |
//! | `model` | the independent count, from the casters' faces and the light alone |
//!
//! Two truths per pixel and light, both on the CPU, both independent of the
//! rasteriser:
//!
//! - **the expected count** — the signed crossings of the light's volume
//!   triangles (as drawn) along the pixel's view ray, counted exactly as
//!   the stencil test counts them. The crossing and its sign come from the
//!   exact homogeneous test [`crate::predicates::homogeneous::segment_crossing`] on the ray
//!   `(eye, 1) → (dir, 0)` (behind an `f64` filter with a proven error
//!   bound), a dark-cap triangle (all `w = 0`) from the cone test at
//!   infinity; the crossing's ray parameter is computed in `f64` and
//!   compared with the visible surface's:
//!   - z-pass volumes count the crossings strictly in front of the surface
//!     (the strict `Greater` depth test passes): front faces +1, back faces
//!     −1;
//!   - z-fail volumes count the crossings at or behind it, infinity
//!     included (the depth test fails): back faces +1, front faces −1;
//!   - **the tie rule**: a light cap in the plane of the visible surface
//!     counts as behind it. Light caps are drawn with a depth bias away
//!     from the camera (`volume::method::cap_depth`), which the truth
//!     applies to the cap's exact depth (`cap_t`); a cap with the visible
//!     triangle's three positions is behind outright. Where the bias puts
//!     behind the surface a cap in front of it that is not in its plane,
//!     the pixel joins the band (docs/accuracy.md, "Ties");
//!   - a face exactly in the visible triangle's plane never shadows it
//!     (the shadow ray skips such faces);
//!   - with unclipped depth every crossing from the eye on counts (its
//!     depth clamps to the near plane's 1); without, crossings nearer than
//!     the near plane are clipped away, and so is the scene there;
//!   - **background pixels** (no surface): the depth buffer keeps its clear
//!     value 0, the depth of infinity. A volume fragment at finite distance
//!     has depth > 0 and passes `Greater`, so z-pass counts every finite
//!     crossing; only fragments at depth exactly 0 fail — dark-cap
//!     triangles, whose vertices are all at `w = 0` — so z-fail counts the
//!     dark-cap crossings at infinity and nothing else. (A side quad's
//!     fragments are at depth 0 only on its edge at infinity, a set of no
//!     area.) Looking into a point light's shadow both give 1 there.
//!
//!   The GPU's 8-bit wrapping stencil is compared modulo 256.
//! - **the shadow truth** — whether the visible point sees the light: the
//!   segment from the point (on the hit triangle, from its barycentric
//!   coordinates) to the light, or the ray towards a directional light,
//!   hits any shadow-casting triangle other than the hit triangle itself
//!   ([`Bvh::any_hit`] with `skip`, no offset along the normal), or the hit
//!   triangle belongs to a caster and faces away from the light (exact
//!   orientation, [`crate::predicates::orient_light`]): an attached shadow,
//!   which every volume scheme puts in shadow (the closed scheme because
//!   the point is inside the solid's volume, the robust scheme through the
//!   face's own flipped cap). The stencil says "shadowed" where it is not
//!   0. Background pixels have no surface and no shadow truth.
//!
//! The primary hit is the closest front face (the scene is drawn with back
//! faces culled) in a [`Bvh`] of all scene triangles, on the ray from the
//! eye through the pixel centre `(x + 0.5, y + 0.5)` (top row first),
//! unprojected with the inverse of the very view-projection matrix the GPU
//! uses. The scene the GPU draws is every object's *welded* triangles, so
//! light caps coincide with their casters bit for bit.
//!
//! **The boundary band.** Rasterisation and ray casting may legitimately
//! disagree where the answer changes within a pixel: at silhouettes, at
//! shadow edges, where two triangles meet. A pixel is in the band when
//!
//! 1. its four corners, cast the same way, disagree with its centre in the
//!    expected count, in the hit object, or in the shadow truth (a
//!    straight boundary that crosses a pixel always separates a corner
//!    from the centre);
//! 2. a ray at its centre or a corner touches a volume triangle's edge or
//!    vertex exactly (an undecidable crossing);
//! 3. at its centre or a corner a volume crossing is in a *depth tie* with
//!    the visible surface: their distance is within 1/64 pixel's worth of
//!    their depth slopes (`|∇t|` per pixel, summed). The rasteriser snaps
//!    vertices to a sub-pixel grid (1/256 on lavapipe), which tilts each
//!    depth plane by that much, so it decides their order. This happens
//!    where a side quad grazes a surface (light at a low angle) and the
//!    shadow edge wiggles at sub-pixel scale, which the corners miss;
//! 4. at its centre or a corner the ray passes within 1/16 pixel of a side
//!    quad's silhouette edge lying on the visible surface (the plane of
//!    the side triangle meets the ray within 10⁻³ of the surface's
//!    distance): there the side quad leaves the surface at equal depth,
//!    and which of the two triangles owns the pixel is the rasteriser's
//!    tie.
//! 5. at its centre the ray passes within 1/256 pixel of an edge of a
//!    volume triangle that is a sliver there (another of its edges within
//!    3/4 pixel): the rasteriser snaps vertices to a 1/256-pixel grid, so
//!    which side of the edge the centre falls on is its call, and a sliver
//!    that thin can pass between the centre and every corner, which rule 1
//!    misses (a shadow boundary running along a crease, a side quad seen
//!    edge-on).
//!
//! Outside the band the centre is far from every boundary compared with
//! any rounding in either pipeline. Mismatches are reported in total and
//! outside the band; the tests assert on the latter.
//!
//! **What z-pass assumes.** z-pass draws only the side quads and counts
//! the crossings in front of the visible surface, which equals the winding
//! number there only when the view ray crosses no caster surface (no light
//! cap) before it. The scene is drawn with back faces culled, so through
//! the culled inside of an *open* caster (a tube seen from above) the ray
//! does cross one, and z-pass is wrong there even with the eye in no
//! volume; the validation shows it as shadow mismatches with no count
//! mismatch (the GPU counts what the model says; the model is not the
//! shadow). z-fail has no such condition.
//!

use std::collections::HashMap;

use glam::{DMat4, DVec3, DVec4, Mat4, Vec3};

use crate::light::Light;
use crate::mesh::weld::position_key;
use crate::mesh::NO_INDEX;
use crate::volume::method::Method;

mod band;
pub mod bvh;
pub(crate) mod count;
mod model;
mod pixel;
pub mod ray;
#[cfg(test)]
mod tests;

pub use self::bvh::Bvh;
pub use self::model::ModelCaster;
pub use self::ray::{intersect_triangle, Cull, Hit, TriangleHit};

use self::count::{tile_range, xyz, View, VolTri, TILE};
use self::model::{ModelFaces, ModelLight};

/// The camera as the ray caster sees it: the very view-projection matrix
/// the GPU draws with (infinite reverse-Z), the eye, and the image size.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::truth::TruthView;
/// let v = TruthView::look_at(Vec3::new(0.0, -5.0, 2.0), Vec3::ZERO, Vec3::Z, 1.0, 0.1, 64, 48);
/// assert_eq!((v.width, v.height), (64, 48));
/// assert!(v.view_proj.is_finite());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthView {
    /// `projection × view`; clip `w > 0` in front of the eye.
    pub view_proj: Mat4,
    /// The eye, in world coordinates.
    pub eye: Vec3,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

impl TruthView {
    /// `perspective_infinite_reverse_rh(fov_y, width / height, near) *
    /// look_at_rh(eye, target, up)`: the projection the crate's renderer
    /// and scenes use.
    ///
    /// ```
    /// use glam::Vec3;
    /// let v = shadow_volume::truth::TruthView::look_at(Vec3::Z, Vec3::ZERO, Vec3::Y, 1.0, 0.1, 8, 8);
    /// assert_eq!(v.eye, Vec3::Z);
    /// ```
    #[must_use]
    pub fn look_at(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        fov_y: f32,
        near: f32,
        width: u32,
        height: u32,
    ) -> Self {
        let aspect = if height == 0 {
            1.0
        } else {
            width as f32 / height as f32
        };
        Self {
            view_proj: Mat4::perspective_infinite_reverse_rh(fov_y, aspect, near)
                * Mat4::look_at_rh(eye, target, up),
            eye,
            width,
            height,
        }
    }

    /// Checks that the view can be cast: a non-empty image and a finite,
    /// invertible view-projection matrix; returns the inverse.
    ///
    /// # Errors
    ///
    /// [`TruthError::EmptyImage`], [`TruthError::SingularView`].
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::truth::{TruthError, TruthView};
    /// let v = TruthView::look_at(Vec3::Z, Vec3::ZERO, Vec3::Y, 1.0, 0.1, 0, 8);
    /// assert_eq!(v.check().unwrap_err(), TruthError::EmptyImage { width: 0, height: 8 });
    /// ```
    pub fn check(&self) -> Result<DMat4, TruthError> {
        if self.width == 0 || self.height == 0 {
            return Err(TruthError::EmptyImage {
                width: self.width,
                height: self.height,
            });
        }
        let inv = self.view_proj.as_dmat4().inverse();
        if !self.view_proj.is_finite() || !inv.is_finite() {
            return Err(TruthError::SingularView);
        }
        Ok(inv)
    }
}

/// One volume as the GPU draws it: homogeneous positions (`w = 0` at
/// infinity), the drawn triangle list, and how it is counted.
///
/// ```
/// use shadow_volume::{truth::DrawnVolume, volume::Method};
/// let empty = DrawnVolume { positions: &[], indices: &[], method: Method::ZFail };
/// assert!(empty.indices.is_empty());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawnVolume<'a> {
    /// Homogeneous positions.
    pub positions: &'a [[f32; 4]],
    /// Triangles into `positions`, counter-clockwise = outward, as drawn.
    pub indices: &'a [u32],
    /// z-pass or z-fail ([`Method::None`] counts nothing).
    pub method: Method,
}

/// Why a ground truth cannot be set up.
///
/// ```
/// use shadow_volume::truth::TruthError;
/// let e = TruthError::EmptyImage { width: 0, height: 5 };
/// assert_eq!(e.to_string(), "the image is 0×5; both sides must be at least 1");
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum TruthError {
    /// A side of the image is 0.
    #[error("the image is {width}×{height}; both sides must be at least 1")]
    EmptyImage {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
    },
    /// The view-projection matrix or its inverse is not finite.
    #[error("the view-projection matrix is singular or not finite")]
    SingularView,
    /// Per-triangle or per-object data does not match the triangles.
    #[error("{what}: expected {expected} entries, got {got}")]
    LengthMismatch {
        /// Which input.
        what: &'static str,
        /// The length it should have.
        expected: usize,
        /// The length it has.
        got: usize,
    },
    /// A scene triangle or a volume triangle refers to a missing vertex.
    #[error("{what} triangle {triangle} refers to vertex {index}, beyond the {vertices} given")]
    IndexOutOfRange {
        /// `scene` or `volume`.
        what: &'static str,
        /// The triangle number.
        triangle: usize,
        /// The bad index.
        index: u32,
        /// The number of vertices.
        vertices: usize,
    },
}

/// Whether a pixel's visible surface sees a light.
///
/// ```
/// assert_ne!(shadow_volume::truth::Shadow::Lit, shadow_volume::truth::Shadow::Shadowed);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shadow {
    /// The light reaches the visible point.
    Lit,
    /// A caster blocks it, or the point is on a caster facing away.
    Shadowed,
    /// The pixel shows no surface (background).
    NoSurface,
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
struct TruthLight {
    light: Light,
    tris: Vec<VolTri>,
    bins: Vec<Vec<u32>>,
    model: Option<ModelLight>,
}

/// The scene, its volumes and the view, prepared for per-pixel truths.
///
/// See [`GroundTruth::compute`] for an example.
#[derive(Debug, Clone)]
pub struct GroundTruth {
    width: usize,
    height: usize,
    view: View,
    /// [`View::ray_steps`].
    steps: (DVec3, DVec3),
    /// `row 2 − row 3` of the view-projection matrix: the near plane is
    /// where it is 0 (clip z = w), in front where it is negative.
    near_row: DVec4,
    /// Rows 2 and 3 of the view-projection matrix: a point's depth is
    /// their ratio (clip `z / w`).
    depth_rows: (DVec4, DVec4),
    eye: Vec3,
    /// Per scene triangle: its object and its three positions.
    tri_object: Vec<u32>,
    tri_positions: Vec<[Vec3; 3]>,
    /// Per object: casts shadows.
    casts: Vec<bool>,
    primary: Bvh,
    casters: Bvh,
    /// Scene triangle → its index in `casters`, or [`NO_INDEX`].
    caster_index: Vec<u32>,
    /// Scene triangle → the first scene triangle with its [`tri_key`]: the
    /// triangles a cap drawn with that key is bit-identical in depth with
    /// (a two-sided face's two copies share one).
    tri_class: Vec<u32>,
    /// The independent count's faces ([`GroundTruth::with_model`]).
    model: Option<ModelFaces>,
    lights: Vec<TruthLight>,
    tiles_x: usize,
    tiles_y: usize,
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
                    let Some(mut vt) = VolTri::new(a, b, c, eye4, steps, zfail) else {
                        continue;
                    };
                    if a[3] == 1.0 && b[3] == 1.0 && c[3] == 1.0 {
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
        let hit = self
            .primary
            .closest_hit_culled(self.eye, d, 0.0, f32::INFINITY, Cull::Back);
        (d, hit.map_or(f64::INFINITY, |h| f64::from(h.t)))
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
        let Some(tri) = VolTri::new(a, b, c, eye4, self.steps, zfail) else {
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
