//! Face clusters: decide whole groups of faces with one test per light.
//!
//! Follows the normal-cone idea of Shirman and Abi-Ezzi, "The cone of
//! normals technique for fast processing of curved patches" (Eurographics
//! 1993), Sander, Gu, Gortler, Hoppe and Snyder, "Silhouette clipping"
//! (SIGGRAPH 2000, its hierarchy of anchored cones) and meshoptimizer's
//! meshlet cone culling (`meshopt_computeMeshletBounds`): faces are grouped
//! once per mesh into spatially coherent clusters, each with a conservative
//! bound on its face planes, so one test per cluster and light decides
//! "every face lit" or "every face behind" — and the faces of undecided
//! clusters go through the per-face test.
//!
//! **Grouping.** Faces are sorted by the Morton code of their centroid on a
//! 512³ grid over the mesh's bounds, with the dominant axis and sign of
//! their normal (six bins, as a cube map splits directions) inserted below
//! a coarse octree level whose cells hold a few clusters' worth of faces (a
//! linear-time radix sort), and cut into runs of at most [`CLUSTER_FACES`]
//! faces that never cross a coarse cell or a bin. The caster stores its faces in this order, so a
//! cluster is a contiguous range of faces, and its two-face edges grouped
//! by the pair of clusters they join (see
//! [`crate::volume::EdgeFaces`]).
//!
//! **The bound.** Instead of a cone of unit normals the bound is an
//! interval box on the plane coefficients, anchored at the cluster's
//! centre `p` (Sander et al.'s anchored cones, in box form, which keeps
//! every step a proven floating-point bound): for each face `f` of the
//! cluster, its `f32` normal `n_f` lies in `[n_lo, n_hi]` and
//! `D_f = d_f + n_f·p` in `[D_lo, D_hi]`. For a light `(l, w)`, with
//! `v = l − w·p`,
//!
//! ```text
//! n_f·l + d_f·w = n_f·v + w·D_f  ≥  Σ_k min(n_lo,k·v_k, n_hi,k·v_k) + w·D_lo
//! ```
//!
//! The exact determinant differs from the `f32` plane's value by at most
//! the face's proven plane error `e_n·|l|₁ + e_d·|w|`
//! ([`crate::volume::FacePlanes`]). The cluster is declared lit
//! only when the lower bound, computed in `f64`, exceeds its own rounding
//! error (`8ε` of the sum of the magnitudes of its terms) **plus three times**
//! the largest first-stage error of its faces: then the exact determinant
//! of every face is positive, *and* the `f32` evaluation of `Fast` is too,
//! *and* the `Exact` filter decides the face in its first stage. So a
//! uniform cluster gets exactly the facing that the full scan computes
//! face by face, in every precision the clusters serve (`Fast`, `Exact`;
//! `F64` always scans every face). Clusters with a degenerate face (whose
//! facing is always `InPlane`) or an overflowing plane are never uniform,
//! nor are clusters for a light so far that an `f32` evaluation of one of
//! their planes could overflow.

use glam::{DVec3, Vec3, Vec3A};

use crate::light::Light;
use crate::mesh::Adjacency;
use crate::predicates::{fmax, fmin, EPS};
use crate::split::join;
use crate::vocabulary::ClusterState;
use crate::volume::per_mesh::cluster_order::CLUSTER_FACES;
use crate::volume::per_mesh::planes::{FaceChunks, FacePlanes, PlaneView, TINY32};

/// The bound of one cluster's face planes.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Bound {
    center: [f64; 3],
    n_lo: [f64; 3],
    n_hi: [f64; 3],
    d_lo: f64,
    d_hi: f64,
    /// `3·max E₁` and `3·max E₂` over the faces (first-stage errors)
    e_n: f64,
    e_d: f64,
    /// `3·max s·TINY` (the scaled underflow term of the first stage)
    tiny: f64,
    /// the largest `|n_k|` and `|d|` of the unscaled `f32` planes: the test
    /// declines lights for which an `f32` evaluation could overflow
    n_abs: f64,
    d_abs: f64,
    /// false: a degenerate or overflowing face, never uniform
    valid: bool,
    /// The box of the vertices of the cluster's non-degenerate faces
    /// (`None`: all degenerate), for [`Clusters::face_box`].
    faces_box: Option<(Vec3, Vec3)>,
}

/// Clusters of a caster's faces: contiguous face ranges and the bound of
/// each one's face planes (see the module docs).
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Caster};
/// let caster = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 64, 32));
/// let clusters = caster.clusters();
/// assert!(clusters.len() >= 4096 / 128);
/// assert_eq!(clusters.faces(clusters.len() - 1).end, 4096);
/// ```
#[derive(Debug, Clone, Default)]
pub struct Clusters {
    offsets: Vec<u32>,
    bounds: Vec<Bound>,
}

impl Clusters {
    /// Clusters with the face ranges `offsets[c]..offsets[c + 1]` (faces
    /// already in cluster order), bounds not yet computed (never uniform
    /// until [`Clusters::refit`]).
    pub(crate) fn with_offsets(offsets: Vec<u32>) -> Self {
        Self {
            bounds: vec![Bound::default(); offsets.len().saturating_sub(1)],
            offsets,
        }
    }

    /// Number of clusters.
    #[must_use]
    pub fn len(&self) -> usize {
        self.bounds.len()
    }

    /// Whether there are no clusters.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.bounds.is_empty()
    }

    /// The faces of cluster `c` (empty when out of range).
    #[must_use]
    pub fn faces(&self, c: usize) -> std::ops::Range<usize> {
        match (self.offsets.get(c), self.offsets.get(c + 1)) {
            (Some(&s), Some(&e)) => s as usize..e as usize,
            _ => 0..0,
        }
    }

    /// Whether the clusters' ranges are exactly the faces `0..face_count`.
    fn covers(&self, face_count: usize) -> bool {
        self.offsets.first().is_some_and(|&s| s == 0)
            && self
                .offsets
                .last()
                .is_some_and(|&e| e as usize == face_count)
    }

    /// The box of the vertices of every non-degenerate face, from the
    /// clusters' bounds (computed with them), or `None` when the clusters
    /// do not cover the `face_count` faces (the caller computes it itself).
    /// `Some(None)`: every face is degenerate.
    pub(crate) fn face_box(&self, face_count: usize) -> Option<Option<(Vec3, Vec3)>> {
        if !self.covers(face_count) {
            return None;
        }
        Some(
            self.bounds
                .iter()
                .filter_map(|b| b.faces_box)
                .reduce(|(lo, hi), (l, h)| (lo.min(l), hi.max(h))),
        )
    }

    /// Recomputes every bound from `planes` and the positions of `adj`.
    fn refit(&mut self, adj: &Adjacency, planes: &FacePlanes) {
        let offsets = &self.offsets;
        for (c, b) in self.bounds.iter_mut().enumerate() {
            let range = offsets[c] as usize..offsets[c + 1] as usize;
            *b = bound_of(adj, planes.view(range.clone()), range);
        }
    }

    /// The planes of every face, then each cluster's bound, one cluster at
    /// a time, so the cluster's triangles, positions and fresh planes are
    /// still in cache when its bound reads them (one pass over the mesh
    /// instead of two); with the `parallel` feature, runs of clusters on
    /// all cores, each computed exactly as here. Falls back to two passes
    /// when the clusters do not cover the faces.
    pub(crate) fn refit_with_planes(&mut self, adj: &Adjacency, planes: &mut FacePlanes) {
        let nf = adj.face_count();
        if !self.covers(nf) {
            planes.refit(adj);
            self.refit(adj, planes);
            return;
        }
        planes.resize(nf);
        refit_runs(adj, &self.offsets, 0, &mut self.bounds, planes.chunks_mut());
        planes.update_blocks();
    }

    /// What one test decides for cluster `c` and `light`: every face
    /// lit, every face behind, or [`ClusterState::Mixed`] for "undecided"
    /// (the faces go through the per-face test); `Mixed` when `c` is out
    /// of range.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, volume::ClusterState, Caster, Light};
    /// let caster = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    /// let sun = Light::directional(Vec3::new(0.0, 0.0, 1.0))?;
    /// let decided = (0..caster.clusters().len())
    ///     .filter(|&c| caster.clusters().classify(c, sun) != ClusterState::Mixed)
    ///     .count();
    /// assert!(decided > 0);
    /// # Ok::<(), shadow_volume::LightError>(())
    /// ```
    #[must_use]
    pub fn classify(&self, c: usize, light: Light) -> ClusterState {
        self.decide(&ClusterTest::new(light), c)
    }

    /// [`Clusters::classify`] with the light's terms computed once.
    #[inline]
    pub(crate) fn decide(&self, test: &ClusterTest, c: usize) -> ClusterState {
        self.bounds
            .get(c)
            .map_or(ClusterState::Mixed, |b| test.classify(b))
    }

    /// The face ranges' starts and the end: cluster `c` holds faces
    /// `offsets[c]..offsets[c + 1]`.
    pub(crate) fn offsets(&self) -> &[u32] {
        &self.offsets
    }

    /// Faces the clusters cover.
    pub(crate) fn face_total(&self) -> usize {
        self.offsets.last().copied().unwrap_or(0) as usize
    }
}

/// One light's terms of the cluster test, computed once per light.
pub(crate) struct ClusterTest {
    l: [f64; 3],
    w: f64,
    /// `|l|₁`, rounded up past the rounding of `Exact`'s `f32` copy
    l1: f64,
}

impl ClusterTest {
    pub(crate) fn new(light: Light) -> Self {
        let l = light.homogeneous();
        let l1 = (l.x.abs() as f64 + l.y.abs() as f64 + l.z.abs() as f64) * (1.0 + 1.0 / 524_288.0);
        Self {
            l: [l.x as f64, l.y as f64, l.z as f64],
            w: l.w as f64,
            l1,
        }
    }

    #[inline]
    fn classify(&self, b: &Bound) -> ClusterState {
        // no f32 product or partial sum of any face can overflow (an
        // overflow could make `Fast`'s value NaN where the sign is clear)
        if !b.valid || b.n_abs * self.l1 + b.d_abs * self.w > 1e37 {
            return ClusterState::Mixed;
        }
        let (mut lo, mut hi, mut mag) = (0.0f64, 0.0f64, 0.0f64);
        for k in 0..3 {
            // w is 0 or 1: the product is exact, the difference rounded
            let v = self.l[k] - self.w * b.center[k];
            let (x, y) = (b.n_lo[k] * v, b.n_hi[k] * v);
            lo += x.min(y);
            hi += x.max(y);
            mag += x.abs().max(y.abs());
        }
        lo += self.w * b.d_lo;
        hi += self.w * b.d_hi;
        mag += self.w * b.d_lo.abs().max(b.d_hi.abs());
        // rounding of the test itself (each term twice rounded, three
        // additions: < 6ε·mag), the faces' plane errors and the margin that
        // makes every face's first stage decide (see the module docs)
        let err = (8.0 * EPS * mag + b.e_n * self.l1 + b.e_d * self.w + b.tiny) * (1.0 + 1e-9);
        if lo > err {
            ClusterState::Lit
        } else if -hi > err {
            ClusterState::Behind
        } else {
            ClusterState::Mixed
        }
    }
}

/// Faces per chunk of the plane and bound refit.
const PLANE_CHUNK: usize = 1 << 14;

/// [`refit_clusters`] of clusters `c0..c0 + bounds.len()`; with
/// `parallel`, in runs of clusters of about [`PLANE_CHUNK`] faces side by
/// side: every plane and bound is computed as in the single-threaded
/// refit.
fn refit_runs(
    adj: &Adjacency,
    offsets: &[u32],
    c0: usize,
    bounds: &mut [Bound],
    chunk: FaceChunks<'_>,
) {
    if cfg!(feature = "parallel") && bounds.len() >= 2 && chunk.planes.len() > PLANE_CHUNK {
        let mid = bounds.len() / 2;
        let face_mid = (offsets[c0 + mid] - offsets[c0]) as usize;
        let (b0, b1) = bounds.split_at_mut(mid);
        let (f0, f1) = chunk.split_at(face_mid);
        join(
            || refit_runs(adj, offsets, c0, b0, f0),
            || refit_runs(adj, offsets, c0 + mid, b1, f1),
        );
        return;
    }
    refit_clusters(adj, offsets, c0, bounds, chunk);
}

/// The planes of the faces of clusters `c0..c0 + bounds.len()` into
/// `chunk` (holding exactly those faces), then each cluster's bound: the
/// one refit step, shared by the single-threaded and the parallel refit.
fn refit_clusters(
    adj: &Adjacency,
    offsets: &[u32],
    c0: usize,
    bounds: &mut [Bound],
    mut chunk: FaceChunks<'_>,
) {
    let first = offsets[c0] as usize;
    for (k, b) in bounds.iter_mut().enumerate() {
        let range = offsets[c0 + k] as usize..offsets[c0 + k + 1] as usize;
        let local = range.start - first..range.end - first;
        let mut faces = chunk.sub(local);
        faces.fill(adj, range.start);
        *b = bound_of(adj, faces.view(), range);
    }
}

/// The bound of faces `range`, whose planes are `planes` (index 0 is
/// face `range.start`).
fn bound_of(adj: &Adjacency, planes: PlaneView<'_>, range: std::ops::Range<usize>) -> Bound {
    let pos = adj.positions();
    let tris = &adj.triangles()[range.clone()];
    let mut valid = !range.is_empty();
    // Vec3A: SIMD min/max (positions are finite: poses are checked)
    let (mut lo, mut hi) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY));
    for (k, t) in tris.iter().enumerate() {
        if planes.is_degenerate(k) {
            valid = false;
        }
        for &i in t {
            let p = Vec3A::from(pos.get(i as usize).copied().unwrap_or(Vec3::ZERO));
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    let (lo, hi) = (Vec3::from(lo), Vec3::from(hi));
    if !valid {
        return Bound {
            faces_box: faces_box(pos, tris, planes),
            ..Bound::default()
        };
    }
    let center = (lo * 0.5 + hi * 0.5).as_dvec3();
    let mut b = Bound {
        center: center.to_array(),
        n_lo: [f64::INFINITY; 3],
        n_hi: [f64::NEG_INFINITY; 3],
        d_lo: f64::INFINITY,
        d_hi: f64::NEG_INFINITY,
        e_n: 0.0,
        e_d: 0.0,
        tiny: 0.0,
        n_abs: 0.0,
        d_abs: 0.0,
        valid: true,
        faces_box: Some((lo, hi)),
    };
    let (pl, e32) = (planes.planes, planes.bounds32);
    // the scales first, in a loop of their own that the compiler packs
    // into SIMD registers (two square roots and divisions per instruction)
    let mut scales = [1.0f64; CLUSTER_FACES];
    for (pl, e32) in pl.chunks(CLUSTER_FACES).zip(e32.chunks(CLUSTER_FACES)) {
        for (s, p) in scales.iter_mut().zip(pl) {
            let (x, y, z) = (p[0] as f64, p[1] as f64, p[2] as f64);
            let len = (x * x + y * y + z * z).sqrt();
            *s = if len > 0.0 && len.is_finite() {
                1.0 / len
            } else {
                1.0
            };
        }
        for ((p, e), &s) in pl.iter().zip(e32).zip(&scales) {
            let n = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
            b.n_abs = fmax(b.n_abs, n.abs().max_element());
            b.d_abs = fmax(b.d_abs, (p[3] as f64).abs());
            // products of two f32 are exact; four terms summed: < 3ε·abs
            let terms = n * center;
            let d = p[3] as f64 + terms.x + terms.y + terms.z;
            let abs = (p[3] as f64).abs() + terms.abs().element_sum();
            // Each face's plane scaled by s > 0 (about 1 / |n|): the sign of
            // s·det is det's, and unit normals make a tight box however the
            // face areas vary. Scaled values are rounded once more (ε), and
            // the box and interval widened by twice that.
            let slack = s * 6.0 * EPS * abs * (1.0 + 4.0 * EPS);
            for k in 0..3 {
                let v = s * n[k];
                b.n_lo[k] = fmin(b.n_lo[k], v - 2.0 * EPS * v.abs());
                b.n_hi[k] = fmax(b.n_hi[k], v + 2.0 * EPS * v.abs());
            }
            let sd = s * d;
            b.d_lo = fmin(b.d_lo, sd - slack - 2.0 * EPS * sd.abs());
            b.d_hi = fmax(b.d_hi, sd + slack + 2.0 * EPS * sd.abs());
            b.e_n = fmax(b.e_n, 3.0 * s * e[0] as f64 * (1.0 + 4.0 * EPS));
            b.e_d = fmax(b.e_d, 3.0 * s * e[1] as f64 * (1.0 + 4.0 * EPS));
            b.tiny = fmax(b.tiny, 3.0 * s * TINY32 as f64 * (1.0 + 4.0 * EPS));
        }
    }
    b.valid = b.e_n.is_finite()
        && b.e_d.is_finite()
        && b.d_lo.is_finite()
        && b.d_hi.is_finite()
        && b.tiny.is_finite();
    b
}

/// The box of the vertices of the non-degenerate faces `tris` (with
/// their planes `planes`).
fn faces_box(pos: &[Vec3], tris: &[[u32; 3]], planes: PlaneView<'_>) -> Option<(Vec3, Vec3)> {
    let (mut lo, mut hi) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY));
    let mut any = false;
    for (k, t) in tris.iter().enumerate() {
        if planes.is_degenerate(k) {
            continue;
        }
        any = true;
        for &i in t {
            let p = Vec3A::from(pos.get(i as usize).copied().unwrap_or(Vec3::ZERO));
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    any.then(|| (Vec3::from(lo), Vec3::from(hi)))
}
