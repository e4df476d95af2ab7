//! Silhouette edges with multiplicity: one rule for manifold, open and
//! non-manifold edges.
//!
//! Follows Aldridge and Woods, "Robust, geometry-independent shadow volumes"
//! (Graphite 2004) and Stich, Wächter and Keller, GPU Gems 3 ch. 11: each
//! face that contains the undirected edge `{u, v}` (`u < v`) traverses it
//! `u → v` (+1) or `v → u` (−1), and the edge's multiplicity is
//!
//! - [`Scheme::Closed`]: `m = Σ over lit faces of ±1`;
//! - [`Scheme::Robust`]: `m = Σ over all faces of s·(±1)`, `s = +1` lit and
//!   `−1` unlit (unlit faces enter with flipped winding). A face whose plane
//!   contains the light exactly has a shadow of zero volume; it enters with
//!   `s = 0`, so no degenerate cap triangle is ever emitted.
//!
//! The edge gets `|m|` side quads oriented by the sign of `m`. On a closed,
//! consistently oriented mesh the closed scheme gives `m ∈ {−1, 0, 1}` — the
//! textbook silhouette — and the robust scheme exactly twice that; open
//! edges and 3-way edges need no special case (Doom 3's "dangling" faces and
//! its warning about 3-way edges are both subsumed).

#[cfg(feature = "parallel")]
use crate::split::PARALLEL_FACES;
use crate::vocabulary::{ClusterState, Facing, Scheme};
use crate::volume::per_mesh::fans::EdgeFaces;

/// A silhouette edge: welded endpoints `[u, v]` (`u < v`), its edge id in
/// the [`Adjacency`](crate::Adjacency), and its non-zero multiplicity `m`.
///
/// `m > 0` means the lit side runs `u → v` (the side quad runs `v → u` at
/// the mesh); `m < 0` the opposite.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Caster, Light, Precision, Scheme, VolumeBuilder};
/// let caster = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
/// let mut b = VolumeBuilder::new();
/// b.classify(&caster, Light::directional(Vec3::Z)?, Precision::Exact, Scheme::Closed);
/// assert!(b.silhouette().iter().all(|e| e.vertices[0] < e.vertices[1] && e.multiplicity.abs() == 1));
/// # Ok::<(), shadow_volume::LightError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SilhouetteEdge {
    /// Edge id in the adjacency.
    pub edge: u32,
    /// Endpoints, `u < v`.
    pub vertices: [u32; 2],
    /// Signed multiplicity, never 0.
    pub multiplicity: i32,
}

/// A face's weight: its facing value (robust) or whether it is lit (closed).
#[inline(always)]
fn value<const ROBUST: bool>(facing: &[Facing], f: u32) -> i32 {
    let s = facing.get(f as usize).copied().unwrap_or(Facing::InPlane) as i32;
    if ROBUST {
        s
    } else {
        s.max(0)
    }
}

/// The signed contribution of one packed CSR entry.
#[inline(always)]
fn contribution<const ROBUST: bool>(facing: &[Facing], x: u32) -> i32 {
    let v = value::<ROBUST>(facing, x >> 1);
    let flip = -((x & 1) as i32); // 0 or -1
    (v ^ flip) - flip // v or -v
}

/// The silhouette edges among the pairs `range`, in order.
#[inline]
fn scan_pairs<const ROBUST: bool>(
    fans: &EdgeFaces,
    facing: &[Facing],
    range: std::ops::Range<usize>,
    out: &mut Vec<SilhouetteEdge>,
) {
    let (first, start) = (range.start, out.len());
    // Two passes: the first finds the silhouette pairs (recording each
    // one's index in `edge`), the second reads their edge ids and
    // endpoints. Read in the first loop, each of those loads would miss the
    // cache behind a branch (silhouette pairs are sparse); here they are
    // independent of each other and overlap.
    for (k, p) in fans.pairs[range].iter().enumerate() {
        let m = value::<ROBUST>(facing, p[0]) - value::<ROBUST>(facing, p[1]);
        if m != 0 {
            out.push(SilhouetteEdge {
                edge: (first + k) as u32,
                vertices: [0; 2],
                multiplicity: m,
            });
        }
    }
    for s in &mut out[start..] {
        let k = s.edge as usize;
        s.edge = fans.pair_edge[k];
        s.vertices = fans.pair_vertices[k];
    }
}

/// The silhouette edges among the other (CSR) edges, in order.
fn scan_others<const ROBUST: bool>(
    fans: &EdgeFaces,
    facing: &[Facing],
    out: &mut Vec<SilhouetteEdge>,
) {
    for (k, w) in fans.offsets.windows(2).enumerate() {
        let m: i32 = fans.entries[w[0] as usize..w[1] as usize]
            .iter()
            .map(|&x| contribution::<ROBUST>(facing, x))
            .sum();
        if m != 0 {
            out.push(SilhouetteEdge {
                edge: fans.other_edge[k],
                vertices: fans.other_vertices[k],
                multiplicity: m,
            });
        }
    }
}

fn scan<const ROBUST: bool>(fans: &EdgeFaces, facing: &[Facing], out: &mut Vec<SilhouetteEdge>) {
    scan_pairs::<ROBUST>(fans, facing, 0..fans.pairs.len(), out);
    scan_others::<ROBUST>(fans, facing, out);
}

/// The clustered scan: pair ranges whose two clusters are uniform with
/// the same facing are skipped — every pair there has `m = 0` under
/// either scheme — and all others examined as in the full scan, so the
/// output is the full scan's, edge for edge, in the same order.
fn scan_clustered<const ROBUST: bool>(
    fans: &EdgeFaces,
    facing: &[Facing],
    state: &[ClusterState],
    ranges: std::ops::Range<usize>,
    out: &mut Vec<SilhouetteEdge>,
) {
    let st = |c: u32| {
        state
            .get(c as usize)
            .copied()
            .unwrap_or(ClusterState::Mixed)
    };
    let mut start = match ranges.start.checked_sub(1) {
        Some(r) => fans.ranges[r].end as usize,
        None => 0,
    };
    // consecutive examined ranges are scanned in one run
    let mut run = start..start;
    for r in &fans.ranges[ranges] {
        let end = r.end as usize;
        let (a, b) = (st(r.a), st(r.b));
        if a == ClusterState::Mixed || a != b {
            run.end = end;
        } else {
            scan_pairs::<ROBUST>(fans, facing, run, out);
            run = end..end;
        }
        start = end;
    }
    debug_assert!(run.end <= start);
    scan_pairs::<ROBUST>(fans, facing, run, out);
}

/// The pairs after the last range and the other edges.
fn scan_tail<const ROBUST: bool>(
    fans: &EdgeFaces,
    facing: &[Facing],
    out: &mut Vec<SilhouetteEdge>,
) {
    let start = fans.ranges.last().map_or(0, |r| r.end as usize);
    scan_pairs::<ROBUST>(fans, facing, start..fans.pairs.len(), out);
    scan_others::<ROBUST>(fans, facing, out);
}

/// The clustered scan over the pair ranges `ranges` of `fans` only
/// (appended to `out`), for splitting the scan into chunks; `tail` adds
/// the pairs after the last range and the other edges.
fn scan_clustered_part(
    fans: &EdgeFaces,
    facing: &[Facing],
    state: &[ClusterState],
    scheme: Scheme,
    ranges: std::ops::Range<usize>,
    tail: bool,
    out: &mut Vec<SilhouetteEdge>,
) {
    if scheme == Scheme::Robust {
        scan_clustered::<true>(fans, facing, state, ranges, out);
        if tail {
            scan_tail::<true>(fans, facing, out);
        }
    } else {
        scan_clustered::<false>(fans, facing, state, ranges, out);
        if tail {
            scan_tail::<false>(fans, facing, out);
        }
    }
}

/// [`find_silhouette`] reading the cluster states of
/// [`crate::volume::Clusters`]: the same
/// output, skipping the pairs of uniform regions; with `parallel` on a
/// mesh of at least [`PARALLEL_FACES`](crate::volume::PARALLEL_FACES)
/// faces, chunks of pair ranges side by side.
pub(crate) fn find_silhouette_clustered(
    fans: &EdgeFaces,
    facing: &[Facing],
    state: &[ClusterState],
    scheme: Scheme,
    out: &mut Vec<SilhouetteEdge>,
) {
    out.clear();
    let n = fans.ranges.len();
    #[cfg(feature = "parallel")]
    if facing.len() >= PARALLEL_FACES {
        use rayon::prelude::*;
        // chunks of pair ranges scanned apart, concatenated in order
        let parts: Vec<Vec<SilhouetteEdge>> = (0..n.div_ceil(RANGE_CHUNK))
            .into_par_iter()
            .map(|k| {
                let mut v = Vec::new();
                let r = k * RANGE_CHUNK..((k + 1) * RANGE_CHUNK).min(n);
                scan_clustered_part(fans, facing, state, scheme, r, false, &mut v);
                v
            })
            .collect();
        for p in parts {
            out.extend_from_slice(&p);
        }
        scan_clustered_part(fans, facing, state, scheme, n..n, true, out);
        return;
    }
    scan_clustered_part(fans, facing, state, scheme, 0..n, true, out);
}

/// Pair ranges per chunk of the clustered scan (feature `parallel`).
#[cfg(feature = "parallel")]
const RANGE_CHUNK: usize = 2048;

/// Finds every edge with non-zero multiplicity under `scheme`
/// (`Auto` is treated as `Closed`; resolve it first), writing them to `out`
/// (cleared first): two-face edges first, in the order of
/// [`EdgeFaces::pairs`], then the others in edge order. `facing` holds one value per face from
/// [`crate::volume::compute_facing`].
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Adjacency, Light, Precision, Scheme};
/// use shadow_volume::volume::{compute_facing, FacePlanes};
/// use shadow_volume::volume::{find_silhouette, EdgeFaces};
/// let adj = Adjacency::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
/// let mut facing = Vec::new();
/// compute_facing(&adj, &FacePlanes::new(&adj), Light::point(Vec3::new(0.5, 0.5, 9.0))?, Precision::Exact, &mut facing);
/// let mut sil = Vec::new();
/// find_silhouette(&EdgeFaces::new(&adj), &facing, Scheme::Closed, &mut sil);
/// assert_eq!(sil.len(), 4); // the rim of the top face
/// # Ok::<(), shadow_volume::LightError>(())
/// ```
pub fn find_silhouette(
    fans: &EdgeFaces,
    facing: &[Facing],
    scheme: Scheme,
    out: &mut Vec<SilhouetteEdge>,
) {
    out.clear();
    if scheme == Scheme::Robust {
        scan::<true>(fans, facing, out);
    } else {
        scan::<false>(fans, facing, out);
    }
}

/// A chain of silhouette edges in side-quad direction: `vertices[i] →
/// vertices[i + 1]`, closing back to `vertices[0]` when `closed`.
///
/// See [`silhouette_loops`] for an example.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SilhouetteLoop {
    /// Welded vertex ids along the chain.
    pub vertices: Vec<u32>,
    /// Whether the chain returns to its start.
    pub closed: bool,
}

/// Chains silhouette edges (each used `|m|` times, in the direction of its
/// side quads at the mesh: `v → u` for `m > 0`) into loops. Where several
/// chains meet at a vertex the smallest outgoing edge is taken first, so the
/// result is deterministic. A volume that is closed has only closed loops.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Adjacency, Light, Precision, Scheme};
/// use shadow_volume::volume::{compute_facing, FacePlanes};
/// use shadow_volume::volume::{find_silhouette, silhouette_loops, EdgeFaces};
/// let adj = Adjacency::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
/// let mut facing = Vec::new();
/// compute_facing(&adj, &FacePlanes::new(&adj), Light::point(Vec3::new(0.5, 0.5, 9.0))?, Precision::Exact, &mut facing);
/// let mut sil = Vec::new();
/// find_silhouette(&EdgeFaces::new(&adj), &facing, Scheme::Closed, &mut sil);
/// let loops = silhouette_loops(&sil);
/// assert_eq!(loops.len(), 1);
/// assert!(loops[0].closed && loops[0].vertices.len() == 4);
/// # Ok::<(), shadow_volume::LightError>(())
/// ```
#[must_use]
pub fn silhouette_loops(edges: &[SilhouetteEdge]) -> Vec<SilhouetteLoop> {
    // Directed edges (from, to), one per unit of multiplicity, sorted.
    let mut directed: Vec<(u32, u32)> = Vec::new();
    for e in edges {
        let [u, v] = e.vertices;
        let d = if e.multiplicity > 0 { (v, u) } else { (u, v) };
        for _ in 0..e.multiplicity.unsigned_abs() {
            directed.push(d);
        }
    }
    directed.sort_unstable();
    let mut used = vec![false; directed.len()];
    // `cursor[g]`, for the first index `g` of each group of edges leaving
    // one vertex: no unused edge of the group lies before it.
    let mut cursor: Vec<usize> = (0..directed.len()).collect();
    let mut in_deg = std::collections::HashMap::<u32, i64>::new();
    for &(a, b) in &directed {
        *in_deg.entry(b).or_default() += 1;
        *in_deg.entry(a).or_default() -= 1;
    }
    // Start open chains at vertices with more outgoing than incoming edges.
    let mut starts: Vec<usize> = (0..directed.len())
        .filter(|&i| in_deg.get(&directed[i].0).copied().unwrap_or(0) < 0)
        .collect();
    starts.extend(0..directed.len());
    let mut loops = Vec::new();
    for start in starts {
        if used[start] {
            continue;
        }
        let first = directed[start].0;
        let mut chain = vec![first];
        let mut cur = start;
        loop {
            used[cur] = true;
            let to = directed[cur].1;
            if to == first {
                loops.push(SilhouetteLoop {
                    vertices: chain,
                    closed: true,
                });
                break;
            }
            chain.push(to);
            // The first unused edge out of `to`: each group's cursor only
            // moves forward, so every edge is skipped at most once and the
            // whole tracing is O(E log E), even with thousands of edges at
            // one vertex.
            let lo = directed.partition_point(|&(a, _)| a < to);
            let mut i = cursor.get(lo).copied().unwrap_or(lo).max(lo);
            while i < directed.len() && directed[i].0 == to && used[i] {
                i += 1;
            }
            if let Some(c) = cursor.get_mut(lo) {
                *c = i;
            }
            match (i < directed.len() && directed[i].0 == to).then_some(i) {
                Some(next) => cur = next,
                None => {
                    loops.push(SilhouetteLoop {
                        vertices: chain,
                        closed: false,
                    });
                    break;
                }
            }
        }
    }
    loops
}
