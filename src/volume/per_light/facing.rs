//! The facing test: one [`Facing`] per face per light.
//!
//! Every later decision (silhouette multiplicities, caps) reads these bits,
//! so two faces that share an edge can never disagree about it and no crack
//! can open — the classic failure of volumes whose silhouette edges each
//! re-derive facing from their own arithmetic (REFERENCES.md: "computing it
//! from a different base vertex can give a different sign").
//!
//! A face `(a, b, c)` is **lit** by the homogeneous light `(l, w)` iff
//! `det(b − a, c − a, l − w·a) > 0` strictly — Shewchuk's orient3d up to
//! sign. A light exactly in the face's plane leaves it unlit; degenerate
//! faces are never lit.
//!
//! Three precisions:
//! - [`Precision::Fast`]: `f32` plane equations precomputed once per mesh,
//!   `n·l + d·w` in `f32`. Goes wrong when the light is within about
//!   `2⁻²⁴ · |n|·(|l| + |a|)` of a face's plane: on a tilted wall of 80k
//!   triangles with the light 1e-6 off its plane it misclassifies hundreds
//!   of faces (see `tests/volume.rs` and docs/accuracy.md).
//! - [`Precision::F64`]: the determinant from the vertices in `f64`. Wrong
//!   only when the light is within about `2⁻⁵⁰` relative of the plane, or
//!   for coordinates spanning more than ~29 binary orders of magnitude.
//! - [`Precision::Exact`]: the same `f32` planes, with a per-face proven
//!   error bound; faces the filter cannot decide are re-evaluated exactly
//!   ([`crate::predicates::orient_light_exact`]). Always the true sign of
//!   the determinant of the `f32` inputs (Shewchuk 1997's adaptive scheme).
//!   The filter first tries one bound per block of 64 faces (the largest
//!   of their bounds): a block whose every value clears it costs what
//!   `Fast` costs — the same arithmetic, the planes read and nothing else —
//!   and only blocks with a face near the light's plane read the faces'
//!   own bounds (same decisions, bit for bit; instructions per build on
//!   a 262k-triangle grid: Exact / Fast 1.33 → 1.05).

use crate::light::Light;
use crate::mesh::Adjacency;
use crate::predicates::{orient_light_exact, EPS};
use crate::vocabulary::{Facing, Precision};
use crate::volume::per_mesh::planes::FacePlanes;
use crate::volume::per_mesh::planes::{FACING_BLOCK, TINY32};

/// Counts of how a facing pass decided.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{volume::{compute_facing, FacePlanes}, mesh::shapes, Adjacency, Light, Precision};
/// let adj = Adjacency::new(&shapes::icosphere(Vec3::ZERO, 1.0, 1));
/// let mut f = Vec::new();
/// let stats = compute_facing(&adj, &FacePlanes::new(&adj), Light::point(Vec3::splat(5.0))?, Precision::Exact, &mut f);
/// assert!(stats.lit > 0 && stats.exact_fallbacks == 0);
/// # Ok::<(), shadow_volume::LightError>(())
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FacingStats {
    /// Faces lit.
    pub lit: usize,
    /// Faces the `Exact` filter could not decide (evaluated exactly).
    pub exact_fallbacks: usize,
}

/// Computes one facing value per face of `adj` into `facing` (resized to
/// the face count): `1` lit (light strictly in front), `-1` strictly behind,
/// `0` exactly in the face's plane or degenerate. A face is *lit* iff its
/// value is `1`. `planes` must come from the same adjacency; otherwise
/// every face reads `0`.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Adjacency, Facing, Light, Precision};
/// use shadow_volume::volume::{compute_facing, FacePlanes};
/// let adj = Adjacency::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
/// let planes = FacePlanes::new(&adj);
/// let mut facing = Vec::new();
/// let light = Light::point(Vec3::new(0.5, 0.5, 10.0))?;
/// let stats = compute_facing(&adj, &planes, light, Precision::Exact, &mut facing);
/// assert_eq!(stats.lit, 2); // the top face's two triangles
/// assert_eq!(facing.iter().filter(|&&s| s == Facing::Behind).count(), 10); // the rest face away
/// # Ok::<(), shadow_volume::LightError>(())
/// ```
pub fn compute_facing(
    adj: &Adjacency,
    planes: &FacePlanes,
    light: Light,
    precision: Precision,
    facing: &mut Vec<Facing>,
) -> FacingStats {
    let nf = adj.face_count();
    facing.clear();
    let mut stats = FacingStats::default();
    if planes.len() != nf {
        facing.resize(nf, Facing::InPlane);
        return stats;
    }
    let kernel = FacingKernel::new(adj, planes, light, precision);
    stats.exact_fallbacks = kernel.append(0..nf, facing);
    stats.lit = count_lit(facing);
    stats
}

/// Number of lit faces.
pub(crate) fn count_lit(facing: &[Facing]) -> usize {
    facing.iter().filter(|s| s.is_lit()).count()
}

/// The per-face facing test for one light, over any range of faces: the
/// one implementation behind the full scan and the clusters' undecided
/// ranges. `planes` must have one entry per face of `adj`.
pub(crate) struct FacingKernel<'a> {
    adj: &'a Adjacency,
    planes: &'a FacePlanes,
    precision: Precision,
    l: glam::Vec4,
    /// `|l|₁` in `f64`
    l1: f64,
    /// stage 1 constants, in `f32`: `|l|₁` rounded up
    l1_32: f32,
}

impl<'a> FacingKernel<'a> {
    pub(crate) fn new(
        adj: &'a Adjacency,
        planes: &'a FacePlanes,
        light: Light,
        precision: Precision,
    ) -> Self {
        let l = light.homogeneous();
        Self {
            adj,
            planes,
            precision,
            l,
            l1: l.x.abs() as f64 + l.y.abs() as f64 + l.z.abs() as f64,
            l1_32: (l.x.abs() + l.y.abs() + l.z.abs()) * (1.0 + 1.0 / 1_048_576.0),
        }
    }

    /// Appends the facing of faces `range` to `out`; returns the number of
    /// exact fallbacks.
    pub(crate) fn append(&self, range: std::ops::Range<usize>, out: &mut Vec<Facing>) -> usize {
        let l = self.l;
        if self.precision == Precision::Fast {
            // one pass, no pre-fill
            out.extend(
                self.planes.planes[range]
                    .iter()
                    .map(|p| sign_f32(p[0] * l.x + p[1] * l.y + p[2] * l.z + p[3] * l.w)),
            );
            return 0;
        }
        let start = out.len();
        out.resize(start + range.len(), Facing::InPlane);
        self.write(range, &mut out[start..])
    }

    /// Writes the facing of faces `range` into `out` (of the same length);
    /// returns the number of exact fallbacks.
    pub(crate) fn write(&self, range: std::ops::Range<usize>, out: &mut [Facing]) -> usize {
        let l = self.l;
        match self.precision {
            Precision::Fast => {
                for (o, p) in out.iter_mut().zip(&self.planes.planes[range]) {
                    *o = sign_f32(p[0] * l.x + p[1] * l.y + p[2] * l.z + p[3] * l.w);
                }
                0
            }
            Precision::F64 => {
                self.f64_range(range, out);
                0
            }
            Precision::Exact => self.exact_range(range, out),
        }
    }

    fn f64_range(&self, range: std::ops::Range<usize>, out: &mut [Facing]) {
        let pos = self.adj.positions();
        let ld = self.l.as_dvec4();
        let first = range.start;
        for (k, t) in self.adj.triangles()[range].iter().enumerate() {
            if self.planes.degenerate[first + k] {
                continue;
            }
            let a = pos[t[0] as usize].as_dvec3();
            let e1 = pos[t[1] as usize].as_dvec3() - a;
            let e2 = pos[t[2] as usize].as_dvec3() - a;
            let v = ld.truncate() - ld.w * a;
            out[k] = Facing::from_sign(e1.cross(e2).dot(v));
        }
    }

    fn exact_range(&self, range: std::ops::Range<usize>, out: &mut [Facing]) -> usize {
        // Block by block: a block every face of which clears the block's
        // bound is decided by `Fast`'s arithmetic; the others face by face.
        // The block bound is at least each face's first-stage bound (the
        // same monotone f32 expression on larger non-negative terms), so
        // the result is the face-by-face filter's, bit for bit.
        let l = self.l;
        let (l1_32, lw_32) = (self.l1_32, l.w.abs());
        let blocks = &self.planes.block_bounds32;
        let mut fallbacks = 0;
        let mut f = range.start;
        while f < range.end {
            let end = ((f / FACING_BLOCK + 1) * FACING_BLOCK).min(range.end);
            let o = &mut out[f - range.start..end - range.start];
            let decided = match blocks.get(f / FACING_BLOCK) {
                Some(e) => {
                    let bound = e[0] * l1_32 + e[1] * lw_32 + TINY32;
                    let mut all = true;
                    for (o, p) in o.iter_mut().zip(&self.planes.planes[f..end]) {
                        let s = p[0] * l.x + p[1] * l.y + p[2] * l.z + p[3] * l.w;
                        // NaN and ±inf fail (overflowed sums go to stage 2)
                        all &= (s.abs() > bound) & (s.abs() <= f32::MAX);
                        *o = sign_f32(s);
                    }
                    all
                }
                None => false,
            };
            if !decided {
                fallbacks += self.exact_faces(f..end, o);
            }
            f = end;
        }
        fallbacks
    }

    /// The face-by-face filter of `Exact` over `range`.
    fn exact_faces(&self, range: std::ops::Range<usize>, out: &mut [Facing]) -> usize {
        let l = self.l;
        let planes = self.planes;
        let (lx, ly, lz, lw) = (l.x as f64, l.y as f64, l.z as f64, l.w as f64);
        let (l1, l1_32, lw_32) = (self.l1, self.l1_32, l.w.abs());
        let pos = self.adj.positions();
        let tris = self.adj.triangles();
        let first = range.start;
        let mut fallbacks = 0;
        for (k, ((p, e32), out)) in planes.planes[range.clone()]
            .iter()
            .zip(&planes.bounds32[range])
            .zip(out.iter_mut())
            .enumerate()
        {
            let f = first + k;
            // stage 1: f32 plane evaluation with its proven bound
            let s32 = p[0] * l.x + p[1] * l.y + p[2] * l.z + p[3] * l.w;
            let b32 = e32[0] * l1_32 + e32[1] * lw_32 + TINY32;
            if s32.abs() > b32 && s32.is_finite() {
                *out = if s32 > 0.0 {
                    Facing::Lit
                } else {
                    Facing::Behind
                };
                continue;
            }
            if planes.degenerate[f] {
                *out = Facing::InPlane;
                continue;
            }
            // stage 2: exact products in f64
            let e = planes.bounds[f];
            let t0 = p[0] as f64 * lx;
            let t1 = p[1] as f64 * ly;
            let t2 = p[2] as f64 * lz;
            let t3 = p[3] as f64 * lw;
            let s = t0 + t1 + t2 + t3;
            let bound = (e[0] as f64 * l1
                + e[1] as f64 * lw
                + 4.0 * EPS * (t0.abs() + t1.abs() + t2.abs() + t3.abs()))
                * (1.0 + 1e-9);
            *out = if s > bound {
                Facing::Lit
            } else if -s > bound {
                Facing::Behind
            } else {
                // stage 3: exact
                fallbacks += 1;
                let t = tris[f];
                Facing::from_sign(orient_light_exact(
                    pos[t[0] as usize],
                    pos[t[1] as usize],
                    pos[t[2] as usize],
                    l,
                ))
            };
        }
        fallbacks
    }
}

#[inline]
fn sign_f32(x: f32) -> Facing {
    Facing::from_sign(x)
}
