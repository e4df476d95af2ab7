//! The CPU ground truth: what the stencil buffer must hold at every pixel,
//! computed by ray casting, independent of any rasteriser and built
//! without wgpu.
//!
//! Follows Everitt and Kilgard, "Practical and Robust Stenciled Shadow
//! Volumes for Hardware-Accelerated Rendering" (NVIDIA, 2002) for what the
//! GPU counts (z-pass, z-fail, the infinite reverse-Z far plane, depth
//! clamping), and Woop, Benthin and Wald, "Watertight Ray/Triangle
//! Intersection" (JCGT 2013) for the ray casting (`ray`, `bvh`).
//!
//! | module | what it does |
//! |---|---|
//! | `ray` | the watertight ray/triangle test |
//! | `bvh` | binned-SAH BVH, closest and any hit |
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
//!     from the camera (`volume::cap_depth`), which the truth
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

mod band;
pub(crate) mod bvh;
pub(crate) mod count;
mod error;
mod ground;
mod model;
mod pixel;
pub(crate) mod ray;
mod surface;
#[cfg(test)]
mod tests;
mod view;

pub use self::bvh::Bvh;
pub use self::error::TruthError;
pub use self::ground::{DrawnVolume, GroundTruth, LightTruth, Shadow};
pub use self::model::ModelCaster;
pub use self::ray::{intersect_triangle, Cull, Hit, TriangleHit};
pub use self::view::TruthView;
