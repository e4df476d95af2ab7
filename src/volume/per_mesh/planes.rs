//! Face planes with proven error bounds: what the facing test reads,
//! computed once per mesh and again per pose (the per-pose stage of
//! [`crate::Caster::set_positions`]; the per-light test is
//! [`crate::volume::per_light::facing`]).
//!
//! Each plane is computed in `f64` from the `f32` vertices and rounded to
//! `f32`, with a forward error bound in the style of Shewchuk's adaptive
//! predicates ("Adaptive precision floating-point arithmetic and fast
//! robust geometric predicates", 1997): the bound of the `f64` plane
//! against the exact one, and of the `f32` evaluation `n·l + d·w` against
//! the exact determinant (the first stage of `Exact`'s filter), so every
//! later stage can decide a sign or knowingly defer to exact arithmetic.
//! The refit computes four faces at a time in lane loops the compiler packs
//! into SIMD registers; each lane is bit for bit the one-face computation.

use glam::Vec3;

use crate::mesh::Adjacency;
use crate::predicates::{fmax, is_zero_area, EPS};

/// Per-face data for the facing test, precomputed once per mesh (and again
/// per pose, see [`FacePlanes::refit`]): `f32` planes `(n, d)` with
/// `n = (b − a) × (c − a)` and `d = −n·a`, and for each plane a proven
/// bound on its error against the exact values.
///
/// A face that is degenerate — in the adjacency (the bind pose's topology)
/// or, after a refit, in the current pose (exactly zero area, e.g. two of
/// its vertices moved onto each other) — gets a zero plane and faces every
/// light with [`crate::vocabulary::Facing::InPlane`] in every precision.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Adjacency, volume::FacePlanes};
/// let adj = Adjacency::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
/// let planes = FacePlanes::new(&adj);
/// assert_eq!(planes.len(), 12);
/// ```
#[derive(Debug, Clone, Default)]
pub struct FacePlanes {
    pub(crate) planes: Vec<[f32; 4]>,
    /// `[E₁, E₂]`: `|fl₃₂(n·l + d·w) − det| ≤ E₁·|l|₁ + E₂·|w|` for any light,
    /// rounding of the `f32` evaluation included (the first filter stage).
    pub(crate) bounds32: Vec<[f32; 2]>,
    /// `[e_n, e_d]`: `|n − n_exact|_∞ ≤ e_n`, `|d − d_exact| ≤ e_d` (the
    /// `f64` second stage).
    pub(crate) bounds: Vec<[f32; 2]>,
    /// Degenerate in the topology or in the current pose.
    pub(crate) degenerate: Vec<bool>,
    /// Per block of [`FACING_BLOCK`] faces, the largest `[E₁, E₂]` of its
    /// faces: the block's first stage decides a face whose `|s| >` the
    /// block's bound without reading the face's own bounds.
    pub(crate) block_bounds32: Vec<[f32; 2]>,
}

/// Faces per block of the `Exact` filter's block bound (see
/// [`FacingKernel`]): a block whose every face clears the block's bound
/// costs `Fast`'s arithmetic and memory traffic (its faces' own bounds are
/// not read).
pub(crate) const FACING_BLOCK: usize = 64;

/// An absolute term of the facing test's first stage for products that
/// underflow into subnormals (the planes' error bounds and the cluster
/// bounds add it).
pub(crate) const TINY32: f32 = 16.0 * f32::from_bits(1);

impl FacePlanes {
    /// Computes planes and error bounds for every face of `adj`
    /// (degenerate faces get a zero plane and are never lit).
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh, volume::FacePlanes};
    /// assert!(FacePlanes::new(&Adjacency::new(&Mesh::default())).is_empty());
    /// ```
    #[must_use]
    pub fn new(adj: &Adjacency) -> Self {
        let mut planes = Self::default();
        planes.refit(adj);
        planes
    }

    /// Recomputes every plane from the current positions of `adj`, reusing
    /// the memory. Faces degenerate in `adj` stay degenerate; faces of zero
    /// area in these positions (exact test) become degenerate too.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Adjacency, volume::FacePlanes};
    /// let adj = Adjacency::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    /// let mut planes = FacePlanes::default();
    /// planes.refit(&adj);
    /// assert_eq!(planes.planes(), FacePlanes::new(&adj).planes());
    /// ```
    pub fn refit(&mut self, adj: &Adjacency) {
        self.resize(adj.face_count());
        self.chunks_mut().fill(adj, 0);
        self.update_blocks();
    }

    /// Recomputes the block bounds from the faces' bounds; every refit
    /// ends with it.
    pub(crate) fn update_blocks(&mut self) {
        // NaN never occurs (bounds are finite or +inf, never negative), so
        // the maximum is exact in any order: eight lanes, four faces' pairs
        // at a time (packed by the compiler), then folded
        let max = |a: f32, b: f32| if b > a { b } else { a };
        self.block_bounds32.clear();
        self.block_bounds32
            .extend(self.bounds32.chunks(FACING_BLOCK).map(|chunk| {
                let mut m = [0.0f32; 8];
                let mut quads = chunk.as_flattened().chunks_exact(8);
                for q in quads.by_ref() {
                    for j in 0..8 {
                        m[j] = max(m[j], q[j]);
                    }
                }
                // the remainder starts on a face: even lanes E₁, odd E₂
                for (j, &v) in quads.remainder().iter().enumerate() {
                    m[j] = max(m[j], v);
                }
                [
                    max(max(m[0], m[2]), max(m[4], m[6])),
                    max(max(m[1], m[3]), max(m[5], m[7])),
                ]
            }));
    }

    /// Resizes every per-face array to `n` faces.
    pub(crate) fn resize(&mut self, n: usize) {
        self.planes.resize(n, [0.0; 4]);
        self.bounds32.resize(n, [0.0; 2]);
        self.bounds.resize(n, [0.0; 2]);
        self.degenerate.resize(n, false);
        // stale until `update_blocks`: no block decides anything
        self.block_bounds32.clear();
    }

    /// Whether face `f` is degenerate (in the topology or in the current
    /// pose); out-of-range faces read as degenerate.
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh, volume::FacePlanes};
    /// assert!(FacePlanes::default().is_degenerate(0));
    /// ```
    #[must_use]
    pub fn is_degenerate(&self, f: usize) -> bool {
        self.degenerate.get(f).copied().unwrap_or(true)
    }

    /// Number of faces.
    ///
    /// ```
    /// # use shadow_volume::volume::FacePlanes;
    /// assert_eq!(FacePlanes::default().len(), 0);
    /// ```
    #[must_use]
    pub fn len(&self) -> usize {
        self.planes.len()
    }

    /// Whether there are no faces.
    ///
    /// ```
    /// # use shadow_volume::volume::FacePlanes;
    /// assert!(FacePlanes::default().is_empty());
    /// ```
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.planes.is_empty()
    }

    /// The `f32` planes `[n.x, n.y, n.z, d]`.
    ///
    /// ```
    /// # use shadow_volume::volume::FacePlanes;
    /// assert!(FacePlanes::default().planes().is_empty());
    /// ```
    #[must_use]
    pub fn planes(&self) -> &[[f32; 4]] {
        &self.planes
    }

    /// The per-face arrays of faces `range` (clamped to the faces there are).
    pub(crate) fn view(&self, range: std::ops::Range<usize>) -> PlaneView<'_> {
        let n = self.planes.len();
        let r = range.start.min(n)..range.end.min(n).max(range.start.min(n));
        PlaneView {
            planes: &self.planes[r.clone()],
            bounds32: &self.bounds32[r.clone()],
            degenerate: &self.degenerate[r],
        }
    }

    /// Mutable chunks of every per-face array (for filling in parallel).
    pub(crate) fn chunks_mut(&mut self) -> FaceChunks<'_> {
        FaceChunks {
            planes: &mut self.planes,
            bounds32: &mut self.bounds32,
            bounds: &mut self.bounds,
            degenerate: &mut self.degenerate,
        }
    }
}

/// The per-face arrays of a [`FacePlanes`] over a range of faces.
pub(crate) struct FaceChunks<'a> {
    pub(crate) planes: &'a mut [[f32; 4]],
    pub(crate) bounds32: &'a mut [[f32; 2]],
    pub(crate) bounds: &'a mut [[f32; 2]],
    pub(crate) degenerate: &'a mut [bool],
}

/// Read-only per-face arrays of a [`FacePlanes`] over a range of faces
/// (index 0 is the range's first face).
#[derive(Clone, Copy)]
pub(crate) struct PlaneView<'a> {
    pub(crate) planes: &'a [[f32; 4]],
    pub(crate) bounds32: &'a [[f32; 2]],
    pub(crate) degenerate: &'a [bool],
}

impl PlaneView<'_> {
    /// Whether face `k` of the view is degenerate (out of range: yes).
    pub(crate) fn is_degenerate(&self, k: usize) -> bool {
        self.degenerate.get(k).copied().unwrap_or(true)
    }
}

impl FaceChunks<'_> {
    /// The faces `range` of this chunk (relative to it).
    pub(crate) fn sub(&mut self, range: std::ops::Range<usize>) -> FaceChunks<'_> {
        FaceChunks {
            planes: &mut self.planes[range.clone()],
            bounds32: &mut self.bounds32[range.clone()],
            bounds: &mut self.bounds[range.clone()],
            degenerate: &mut self.degenerate[range],
        }
    }

    /// The chunk read-only.
    pub(crate) fn view(&self) -> PlaneView<'_> {
        PlaneView {
            planes: self.planes,
            bounds32: self.bounds32,
            degenerate: self.degenerate,
        }
    }

    /// Splits at face `mid` (relative to this chunk).
    pub(crate) fn split_at(self, mid: usize) -> (Self, Self) {
        let (p0, p1) = self.planes.split_at_mut(mid);
        let (b0, b1) = self.bounds32.split_at_mut(mid);
        let (c0, c1) = self.bounds.split_at_mut(mid);
        let (d0, d1) = self.degenerate.split_at_mut(mid);
        (
            FaceChunks {
                planes: p0,
                bounds32: b0,
                bounds: c0,
                degenerate: d0,
            },
            FaceChunks {
                planes: p1,
                bounds32: b1,
                bounds: c1,
                degenerate: d1,
            },
        )
    }

    /// Fills the planes of faces `first..first + len` of `adj`,
    /// [`PLANE_LANES`] faces per call of [`planes_with_bounds`].
    pub(crate) fn fill(&mut self, adj: &Adjacency, first: usize) {
        let pos = adj.positions();
        let tris = &adj.triangles()[first..first + self.planes.len()];
        // A face of a hand-built adjacency may name a vertex that does not
        // exist; such a face is degenerate (its lane is discarded), so
        // vertex 0 stands in for the missing ones. Only meshes with
        // degenerate faces can hold one.
        let in_range = |t: &[u32; 3]| t.iter().all(|&v| (v as usize) < pos.len());
        let stand_in: Vec<[u32; 3]>;
        let tris = if adj.degenerate_count() == 0 || tris.iter().all(in_range) {
            tris
        } else if pos.is_empty() {
            // no vertex at all: every face is degenerate
            for k in 0..tris.len() {
                self.store(adj, first, k, ([0.0; 4], [0.0; 2], false));
            }
            return;
        } else {
            stand_in = tris
                .iter()
                .map(|t| if in_range(t) { *t } else { [0; 3] })
                .collect();
            &stand_in
        };
        let mut quads = tris.chunks_exact(PLANE_LANES);
        let mut k = 0;
        for quad in quads.by_ref() {
            let corner = |j: usize| -> [Vec3; PLANE_LANES] {
                std::array::from_fn(|i| pos[quad[i][j] as usize])
            };
            let lanes = planes_with_bounds(&corner(0), &corner(1), &corner(2));
            for (i, lane) in lanes.into_iter().enumerate() {
                self.store(adj, first, k + i, lane);
            }
            k += PLANE_LANES;
        }
        for (i, t) in quads.remainder().iter().enumerate() {
            let [a, b, c] = t.map(|v| pos[v as usize]);
            let [lane] = planes_with_bounds(&[a], &[b], &[c]);
            self.store(adj, first, k + i, lane);
        }
    }

    /// Stores face `first + k`'s computed plane, or a zero plane where the
    /// face is degenerate in the topology or has zero area in this pose.
    #[inline(always)]
    fn store(&mut self, adj: &Adjacency, first: usize, k: usize, lane: Lane) {
        let f = first + k;
        let (plane, bound, nonzero) = lane;
        // the exact test only where the rounded normal cannot exclude zero
        // area (a new pose may collapse a face)
        let keep = !adj.is_degenerate(f)
            && (nonzero || {
                let pos = adj.positions();
                let [a, b, c] = adj.triangles()[f].map(|v| pos[v as usize]);
                !is_zero_area(a, b, c)
            });
        if keep {
            self.planes[k] = plane;
            self.bounds[k] = bound;
            self.bounds32[k] = f32_stage_bound(plane, bound);
            self.degenerate[k] = false;
        } else {
            self.planes[k] = [0.0; 4];
            self.bounds[k] = [0.0; 2];
            self.bounds32[k] = [0.0; 2];
            self.degenerate[k] = true;
        }
    }
}

/// Faces per call of [`planes_with_bounds`] in [`FaceChunks::fill`].
const PLANE_LANES: usize = 4;

/// One face's `f32` plane, its `[e_n, e_d]` bounds, and whether the
/// rounded normal proves the area non-zero.
type Lane = ([f32; 4], [f32; 2], bool);

/// The `f32` planes of `N` faces `(a[i], b[i], c[i])` with their error
/// bounds and whether each rounded normal proves the area non-zero.
///
/// Written lane by lane over arrays (each line one IEEE operation on all
/// `N` lanes, in the same order for every lane) so that the compiler packs
/// the lanes into SIMD registers; lane `i` is bit for bit the result for
/// face `i` alone (`N = 1`), since Rust neither reassociates nor contracts
/// floating-point operations (tested below).
#[allow(clippy::needless_range_loop)] // lane loops, for the vectoriser
fn planes_with_bounds<const N: usize>(a: &[Vec3; N], b: &[Vec3; N], c: &[Vec3; N]) -> [Lane; N] {
    let (mut ax, mut ay, mut az) = ([0.0f64; N], [0.0f64; N], [0.0f64; N]);
    let (mut ux, mut uy, mut uz) = ([0.0f64; N], [0.0f64; N], [0.0f64; N]);
    let (mut vx, mut vy, mut vz) = ([0.0f64; N], [0.0f64; N], [0.0f64; N]);
    for i in 0..N {
        (ax[i], ay[i], az[i]) = (a[i].x as f64, a[i].y as f64, a[i].z as f64);
        ux[i] = b[i].x as f64 - ax[i];
        uy[i] = b[i].y as f64 - ay[i];
        uz[i] = b[i].z as f64 - az[i];
        vx[i] = c[i].x as f64 - ax[i];
        vy[i] = c[i].y as f64 - ay[i];
        vz[i] = c[i].z as f64 - az[i];
    }
    let mut out = [([0.0f32; 4], [0.0f32; 2], false); N];
    let (mut e_n, mut e_d) = ([0.0f64; N], [0.0f64; N]);
    let (mut nf, mut nonzero) = ([[0.0f32; 4]; N], [false; N]);
    for i in 0..N {
        let n = [
            uy[i] * vz[i] - uz[i] * vy[i],
            uz[i] * vx[i] - ux[i] * vz[i],
            ux[i] * vy[i] - uy[i] * vx[i],
        ];
        // Two rounded differences, a rounded product, a rounded
        // difference: |n − n_exact| ≤ ((1 + ε)⁴ − 1)·perm < 5ε·perm, perm
        // the permanent.
        let err_n = [
            5.0 * EPS * ((uy[i] * vz[i]).abs() + (uz[i] * vy[i]).abs()),
            5.0 * EPS * ((uz[i] * vx[i]).abs() + (ux[i] * vz[i]).abs()),
            5.0 * EPS * ((ux[i] * vy[i]).abs() + (uy[i] * vx[i]).abs()),
        ];
        nonzero[i] = (n[0].abs() > err_n[0]) | (n[1].abs() > err_n[1]) | (n[2].abs() > err_n[2]);
        let f = [n[0] as f32, n[1] as f32, n[2] as f32];
        let mut e: f64 = 0.0;
        for k in 0..3 {
            e = fmax(e, err_n[k] + (f[k] as f64 - n[k]).abs());
        }
        e_n[i] = e;
        let na = [n[0] * ax[i], n[1] * ay[i], n[2] * az[i]];
        let d = -(na[0] + na[1] + na[2]);
        let df = d as f32;
        e_d[i] = err_n[0] * ax[i].abs()
            + err_n[1] * ay[i].abs()
            + err_n[2] * az[i].abs()
            + 4.0 * EPS * (na[0].abs() + na[1].abs() + na[2].abs())
            + (df as f64 - d).abs();
        nf[i] = [f[0], f[1], f[2], df];
    }
    for i in 0..N {
        out[i] = if nf[i].iter().all(|v| v.is_finite()) {
            (nf[i], [round_up(e_n[i]), round_up(e_d[i])], nonzero[i])
        } else {
            // Overflowing planes: the filter never decides, exact always runs.
            ([0.0; 4], [f32::INFINITY; 2], nonzero[i])
        };
    }
    out
}

/// A bound computed in `f64` as an `f32` no smaller, inflated for the
/// rounding of the bound computation itself and of the conversion.
#[inline]
fn round_up(x: f64) -> f32 {
    let y = (x * (1.0 + 1e-6)) as f32 * (1.0 + 1.0 / 1048576.0);
    if y.is_finite() {
        y
    } else {
        f32::INFINITY
    }
}

/// Unit round-off of `f32`.
pub(crate) const EPS32: f64 = 1.0 / 16_777_216.0;

/// The `f32` filter's constants: the plane's own error plus the rounding
/// of a four-term `f32` dot product (`γ₄ ≤ 4.01 u`), inflated for the
/// rounding of the bound's own evaluation.
fn f32_stage_bound(plane: [f32; 4], bound: [f32; 2]) -> [f32; 2] {
    let n_max = fmax(
        fmax(plane[0].abs() as f64, plane[1].abs() as f64),
        plane[2].abs() as f64,
    );
    let e1 = (bound[0] as f64 + 4.01 * EPS32 * n_max) * (1.0 + 1e-5);
    let e2 = (bound[1] as f64 + 4.01 * EPS32 * plane[3].abs() as f64) * (1.0 + 1e-5);
    let up = |x: f64| {
        let y = x as f32 * (1.0 + 1.0 / 1_048_576.0);
        if y.is_finite() {
            y
        } else {
            f32::INFINITY
        }
    };
    [up(e1), up(e2)]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lane `i` of the packed computation is the one-face computation of
    /// face `i`, bit for bit, over coordinates of every magnitude (zero,
    /// subnormal, huge enough to overflow, repeated vertices): a lane mixed
    /// up, an operation reordered in one path or a missing lane would
    /// differ.
    #[test]
    fn packed_lanes_are_the_one_face_computation() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let special = [
            0.0f32, -0.0, 1e-45, 1.0, -1.0, 0.1, 3e38, -3e38, 1e19, 1e-19,
        ];
        let coord = |next: &mut dyn FnMut() -> u64| -> f32 {
            let r = next();
            match r % 4 {
                0 => special[(r >> 8) as usize % special.len()],
                1 => (((r >> 8) % 2001) as f32 - 1000.0) * 0.001,
                _ => {
                    // any finite f32: random sign, mantissa and exponent
                    let bits = (r >> 16) as u32;
                    let v = f32::from_bits(bits & 0xff7f_ffff);
                    if v.is_finite() {
                        v
                    } else {
                        1.0
                    }
                }
            }
        };
        let mut differing_lanes = 0;
        for round in 0..20_000 {
            let v =
                |next: &mut dyn FnMut() -> u64| Vec3::new(coord(next), coord(next), coord(next));
            let a: [Vec3; PLANE_LANES] = std::array::from_fn(|_| v(&mut next));
            let mut b: [Vec3; PLANE_LANES] = std::array::from_fn(|_| v(&mut next));
            let c: [Vec3; PLANE_LANES] = std::array::from_fn(|_| v(&mut next));
            if round % 7 == 0 {
                b[round % PLANE_LANES] = a[round % PLANE_LANES];
            }
            let packed = planes_with_bounds(&a, &b, &c);
            for i in 0..PLANE_LANES {
                let [one] = planes_with_bounds(&[a[i]], &[b[i]], &[c[i]]);
                let bits = |l: &Lane| (l.0.map(f32::to_bits), l.1.map(f32::to_bits), l.2);
                assert_eq!(
                    bits(&packed[i]),
                    bits(&one),
                    "lane {i}: {:?} {:?} {:?}",
                    a[i],
                    b[i],
                    c[i]
                );
                differing_lanes += usize::from(i > 0 && bits(&packed[i]) != bits(&packed[0]));
            }
        }
        // the inputs vary between lanes (the test would be empty otherwise)
        assert!(differing_lanes > 20_000, "{differing_lanes}");
    }

    /// Each block's bound is the largest `[E₁, E₂]` of its faces, for
    /// block and array lengths that are not multiples of the eight lanes
    /// (a lane lost, or `E₁` and `E₂` mixed up, would differ).
    #[test]
    fn block_bounds_are_the_largest_face_bounds() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for n in [0, 1, 3, 4, 63, 64, 65, 130, 1000] {
            let mut planes = FacePlanes::default();
            planes.resize(n);
            for e in &mut planes.bounds32 {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let pick = |k: u64| match k % 5 {
                    0 => 0.0,
                    1 => f32::INFINITY,
                    _ => (k % 100_000) as f32 * 1e-9,
                };
                *e = [pick(state), pick(state >> 20)];
            }
            planes.update_blocks();
            let naive: Vec<[f32; 2]> = planes
                .bounds32
                .chunks(FACING_BLOCK)
                .map(|c| {
                    let m = |k: usize| c.iter().map(|e| e[k]).fold(0.0f32, f32::max);
                    [m(0), m(1)]
                })
                .collect();
            assert_eq!(planes.block_bounds32, naive, "{n} faces");
        }
    }

    /// A unit right triangle: normal (0, 0, 1), d = 0, tiny bounds, area
    /// proven non-zero; and a repeated vertex: zero normal, not proven.
    #[test]
    fn plane_of_simple_triangles() {
        let [(plane, bound, nonzero)] = planes_with_bounds(&[Vec3::ZERO], &[Vec3::X], &[Vec3::Y]);
        assert_eq!(plane, [0.0, 0.0, 1.0, 0.0]);
        assert!(nonzero && bound[0] < 1e-15 && bound[1] < 1e-15);
        let [(plane, _, nonzero)] = planes_with_bounds(&[Vec3::ONE], &[Vec3::ONE], &[Vec3::Y]);
        assert_eq!(plane, [0.0; 4]);
        assert!(!nonzero);
    }
}
