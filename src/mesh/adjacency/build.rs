//! The construction of [`Adjacency`](super::Adjacency) from welded
//! triangles, in three steps: the degenerate test, the duplicate faces,
//! the half-edge arrays — the last two from the one bucket sort of
//! [`super::buckets`].

use std::ops::Range;

use glam::Vec3;

use super::buckets::{bucket_sort, map_parts, Buckets, Keyed};
use crate::mesh::NO_INDEX;
use crate::predicates::is_zero_area;
use crate::split::{map_slice, split_lengths};

/// Sentinel for "no such half-edge / edge": a boundary or non-manifold
/// half-edge's twin, or the edge of a degenerate face's half-edge.
/// ```
/// use shadow_volume::{mesh::NO_TWIN, Adjacency, Mesh};
/// let tri = Mesh::from_slices(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[0, 1, 2])?;
/// assert_eq!(Adjacency::new(&tri).twin(0), NO_TWIN); // a boundary edge
/// # Ok::<(), shadow_volume::MeshError>(())
/// ```
pub const NO_TWIN: u32 = NO_INDEX;

/// Sentinel edge id for half-edges of degenerate faces.
/// ```
/// use shadow_volume::{mesh::NO_EDGE, Adjacency, Mesh};
/// let sliver = Mesh::from_slices(&[[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]], &[0, 1, 2])?;
/// assert_eq!(Adjacency::new(&sliver).edge(0), NO_EDGE); // degenerate face
/// # Ok::<(), shadow_volume::MeshError>(())
/// ```
pub const NO_EDGE: u32 = NO_INDEX;

/// Faces with a vertex id out of range, a repeated vertex or exactly zero
/// area (the exact [`is_zero_area`]): excluded from the topology.
pub(super) fn degenerate_faces(pos: &[Vec3], triangles: &[[u32; 3]]) -> Vec<bool> {
    let nv = pos.len();
    let bad = |t: &[u32; 3]| {
        t.iter().any(|&i| i as usize >= nv)
            || t[0] == t[1]
            || t[1] == t[2]
            || t[2] == t[0]
            || is_zero_area(pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize])
    };
    map_slice(triangles, bad)
}

/// The non-excluded faces keyed by their smallest vertex: the item is
/// `(second << 32 | third, face)`, the face rotated so that the smallest
/// vertex comes first, winding kept.
struct FaceKeys<'a> {
    triangles: &'a [[u32; 3]],
    excluded: &'a [bool],
}

impl Keyed for FaceKeys<'_> {
    type Item = (u64, u32);
    #[inline]
    fn each<F: FnMut(u32, (u64, u32))>(&self, mut f: F) {
        for (i, (t, &x)) in self.triangles.iter().zip(self.excluded).enumerate() {
            if !x {
                let m = if t[0] <= t[1] && t[0] <= t[2] {
                    0
                } else if t[1] <= t[2] {
                    1
                } else {
                    2
                };
                let (b, c) = (t[(m + 1) % 3], t[(m + 2) % 3]);
                f(t[m], (((b as u64) << 32) | c as u64, i as u32));
            }
        }
    }
}

/// Marks every non-degenerate face that repeats an earlier face's welded
/// vertices in the same cyclic order as a duplicate (and excluded in
/// `excluded`); returns the duplicate flags. Counting sort by the smallest
/// vertex, then a sort of each bucket by the two vertices after it (in the
/// face's order) and the face: the first copy is kept.
pub(super) fn mark_duplicates(
    triangles: &[[u32; 3]],
    excluded: &mut [bool],
    nv: usize,
    parts: &[Range<u32>],
) -> Vec<bool> {
    let keys = FaceKeys {
        triangles,
        excluded,
    };
    let b = bucket_sort(&keys, nv, parts);
    let mut duplicate = vec![false; triangles.len()];
    // the later faces of equal keys within a bucket
    for v in 0..nv {
        for w in b.items[b.range(v)].windows(2) {
            if w[1].0 == w[0].0 {
                duplicate[w[1].1 as usize] = true;
                excluded[w[1].1 as usize] = true;
            }
        }
    }
    duplicate
}

/// The half-edges of the non-excluded faces keyed by their smaller
/// endpoint: the item is `larger endpoint << 32 | half-edge id`.
struct HalfEdgeKeys<'a> {
    triangles: &'a [[u32; 3]],
    excluded: &'a [bool],
}

impl Keyed for HalfEdgeKeys<'_> {
    type Item = u64;
    #[inline]
    fn each<F: FnMut(u32, u64)>(&self, mut f: F) {
        for (i, (t, &x)) in self.triangles.iter().zip(self.excluded).enumerate() {
            if !x {
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
                    f(lo, ((hi as u64) << 32) | (3 * i + k) as u64);
                }
            }
        }
    }
}

/// The runs of one sorted bucket that share the larger endpoint: one
/// undirected edge each, in `(u, v)` order.
fn edge_runs(bucket: &[u64]) -> impl Iterator<Item = Range<usize>> + '_ {
    let mut k = 0;
    std::iter::from_fn(move || {
        let hi = bucket.get(k)? >> 32;
        let start = k;
        k += 1;
        while bucket.get(k).is_some_and(|&x| x >> 32 == hi) {
            k += 1;
        }
        Some(start..k)
    })
}

/// One part's share of the half-edge arrays, from the sorted buckets:
/// the edges of the vertices `lo_part` pushed with their fan ends and
/// their fan entries written to `fan` (that part's slice of the fans),
/// and the twin and edge id of every half-edge in `h_part` written to
/// `twin` and `edge_of` (those slices of the arrays). Every part walks all
/// buckets to number the edges, and writes only its own slices: no two
/// parts write one cache line (but at the slices' ends).
#[allow(clippy::too_many_arguments)]
fn emit_part(
    b: &Buckets<u64>,
    lo_part: &Range<u32>,
    h_part: &Range<usize>,
    edges: &mut Vec<[u32; 2]>,
    ends: &mut Vec<u32>,
    fan: &mut [u32],
    twin: &mut [u32],
    edge_of: &mut [u32],
) {
    twin.fill(NO_TWIN);
    edge_of.fill(NO_EDGE);
    let base = b.range_of(lo_part).start;
    let mut id = 0u32;
    for lo in 0..b.offsets.len().saturating_sub(1) {
        let range = b.range(lo);
        let bucket = &b.items[range.clone()];
        let mine = lo_part.contains(&(lo as u32));
        if mine {
            for (slot, &key) in fan[range.start - base..range.end - base]
                .iter_mut()
                .zip(bucket)
            {
                *slot = key as u32;
            }
        }
        for run in edge_runs(bucket) {
            if mine {
                edges.push([lo as u32, (bucket[run.start] >> 32) as u32]);
                ends.push((range.start + run.end) as u32);
            }
            let pair = run.len() == 2;
            for (q, &key) in bucket[run.clone()].iter().enumerate() {
                let h = (key as u32 as usize).wrapping_sub(h_part.start);
                if let (Some(t), Some(e)) = (twin.get_mut(h), edge_of.get_mut(h)) {
                    *t = if pair {
                        bucket[run.start + 1 - q] as u32
                    } else {
                        NO_TWIN
                    };
                    *e = id;
                }
            }
            id += 1;
        }
    }
}

/// The half-edge arrays of [`Adjacency`].
pub(super) struct HalfEdges {
    pub(super) twin: Vec<u32>,
    pub(super) edge_of: Vec<u32>,
    pub(super) edges: Vec<[u32; 2]>,
    pub(super) fan_offsets: Vec<u32>,
    pub(super) fan: Vec<u32>,
}

/// Edges, fans, twins and edge ids from the half-edges sorted by smaller
/// endpoint, then larger endpoint, then id: each run of one bucket with
/// one larger endpoint is an edge (numbered in bucket order) whose fan is
/// the run, and a run of two is a twin pair.
pub(super) fn half_edges(
    triangles: &[[u32; 3]],
    excluded: &[bool],
    nv: usize,
    parts: &[Range<u32>],
) -> HalfEdges {
    let b = bucket_sort(
        &HalfEdgeKeys {
            triangles,
            excluded,
        },
        nv,
        parts,
    );
    let nh = 3 * triangles.len();
    // the parts' slices: fans by vertex range, twins and edge ids by
    // half-edge range
    let k = parts.len();
    let fan_lens = parts.iter().map(|r| b.range_of(r).len());
    let h_parts: Vec<Range<usize>> = (0..k).map(|p| nh * p / k..nh * (p + 1) / k).collect();
    let h_lens: Vec<usize> = h_parts.iter().map(Range::len).collect();
    let mut fan = vec![0u32; b.items.len()];
    let (mut twin, mut edge_of) = (vec![0u32; nh], vec![0u32; nh]);
    let jobs = (0..k)
        .zip(parts.iter().zip(&h_parts))
        .zip(split_lengths(&mut fan, fan_lens))
        .zip(
            split_lengths(&mut twin, h_lens.iter().copied())
                .into_iter()
                .zip(split_lengths(&mut edge_of, h_lens)),
        );
    let lists = map_parts(jobs, |(((p, (lo_part, h_part)), fan), (twin, edge_of))| {
        let guess = b.range_of(lo_part).len() / 2 + 1;
        let (mut edges, mut ends) = (Vec::with_capacity(guess), Vec::with_capacity(guess + 1));
        // the first part's fan ends start the offsets
        if p == 0 {
            ends.push(0);
        }
        emit_part(
            &b, lo_part, h_part, &mut edges, &mut ends, fan, twin, edge_of,
        );
        (edges, ends)
    });
    let mut lists = lists.into_iter();
    let (mut edges, mut fan_offsets) = lists.next().unwrap_or_default();
    for (e, f) in lists {
        edges.extend_from_slice(&e);
        fan_offsets.extend_from_slice(&f);
    }
    HalfEdges {
        twin,
        edge_of,
        edges,
        fan_offsets,
        fan,
    }
}
