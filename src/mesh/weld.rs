//! Vertex welding: exact (bit-identical positions) and within a tolerance.
//!
//! Loaders split vertices at UV and normal seams, so two triangles that share
//! an edge in space often share no index. Adjacency, silhouettes and the
//! watertightness of every shadow volume depend on seeing through that, which
//! is why Doom 3 and OGRE both weld by exact position before building edges.
//! Both functions here return a remap table so callers keep their own vertex
//! buffers and only borrow the welded ids.

use glam::Vec3;

use crate::mesh::{Mesh, NO_INDEX};

/// The result of welding: one entry per input vertex naming its welded id,
/// and one position per welded vertex.
///
/// Welded ids are numbered in order of first appearance in the input.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::mesh::weld_exact;
/// let w = weld_exact(&[Vec3::ZERO, Vec3::X, Vec3::new(-0.0, 0.0, 0.0)]);
/// assert_eq!(w.remap, vec![0, 1, 0]);
/// assert_eq!(w.positions.len(), 2);
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Weld {
    /// `remap[input_vertex]` is the welded id of that vertex.
    pub remap: Vec<u32>,
    /// Position of each welded vertex.
    pub positions: Vec<Vec3>,
}

impl Weld {
    /// The weld that merges nothing: every vertex keeps its own id (to see
    /// a mesh's topology by index, as an OBJ file's `v` records define it).
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::mesh::Weld;
    /// let w = Weld::identity(&[Vec3::ZERO, Vec3::ZERO]);
    /// assert_eq!(w.remap, vec![0, 1]);
    /// ```
    #[must_use]
    pub fn identity(positions: &[Vec3]) -> Self {
        Self {
            remap: (0..positions.len() as u32).collect(),
            positions: positions.to_vec(),
        }
    }

    /// Rewrites triangles to welded ids. Indices outside the remap table
    /// (impossible for a validated [`Mesh`]) map to [`NO_INDEX`].
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::mesh::weld_exact;
    /// let w = weld_exact(&[Vec3::ZERO, Vec3::X, Vec3::ZERO]);
    /// assert_eq!(w.apply(&[[0, 1, 2]]), vec![[0, 1, 0]]);
    /// ```
    #[must_use]
    pub fn apply(&self, triangles: &[[u32; 3]]) -> Vec<[u32; 3]> {
        let map = |i: u32| self.remap.get(i as usize).copied().unwrap_or(NO_INDEX);
        triangles
            .iter()
            .map(|t| [map(t[0]), map(t[1]), map(t[2])])
            .collect()
    }

    /// The welded mesh: welded positions with triangles rewritten.
    ///
    /// ```
    /// use shadow_volume::{mesh::weld_exact, Mesh};
    /// let soup = Mesh::from_slices(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]], &[0, 1, 2])?;
    /// let welded = weld_exact(soup.positions()).mesh(&soup);
    /// assert_eq!(welded.positions().len(), 2);
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    #[must_use]
    pub fn mesh(&self, mesh: &Mesh) -> Mesh {
        let triangles = self.apply(mesh.triangles());
        // Welded positions come from a validated mesh and every remapped
        // index is in range, so this cannot fail; fall back to the input if
        // the weld was built for another mesh.
        Mesh::new(self.positions.clone(), triangles).unwrap_or_else(|_| mesh.clone())
    }
}

/// Why a tolerance weld cannot run.
///
/// ```
/// use shadow_volume::mesh::{weld_within, WeldError};
/// assert_eq!(weld_within(&[], -1.0), Err(WeldError::InvalidDistance(-1.0)));
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WeldError {
    /// The distance is negative, NaN or infinite.
    #[error("weld distance {0} must be finite and non-negative")]
    InvalidDistance(f32),
}

/// The key two positions are welded, paired and matched by, everywhere in
/// the crate: the bit pattern of each coordinate with `-0.0` folded onto
/// `+0.0` (the only two distinct bit patterns of one `f32` value). Used by
/// the exact weld, the watertightness verifier's coordinate pairing and the
/// ground truth's coincident-triangle lookup, so the three can never
/// disagree about "the same point".
///
/// ```
/// use shadow_volume::mesh::position_key;
/// assert_eq!(position_key([-0.0, 1.0]), position_key([0.0, 1.0]));
/// assert_ne!(position_key([1.0, 0.0, 0.0, 1.0]), position_key([1.0, 0.0, 0.0, 0.0]));
/// ```
#[inline]
#[must_use]
pub fn position_key<const N: usize>(p: [f32; N]) -> [u32; N] {
    p.map(|v| {
        let b = v.to_bits();
        if b == 0x8000_0000 {
            0
        } else {
            b
        }
    })
}

#[inline]
fn exact_key(p: Vec3) -> [u32; 3] {
    position_key(p.to_array())
}

#[inline]
fn hash_key(k: [u32; 3]) -> u64 {
    let mut h = (k[0] as u64) | ((k[1] as u64) << 32);
    h = h.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    h ^= (k[2] as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    h ^= h >> 29;
    h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h ^ (h >> 32)
}

/// Welds bit-identical positions (`-0.0` equals `+0.0`) into one vertex.
///
/// Runs in linear (amortised) time with an open-addressing hash table;
/// welded ids are numbered in order of first appearance.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::mesh::weld_exact;
/// let w = weld_exact(&[Vec3::X, Vec3::Y, Vec3::X]);
/// assert_eq!(w.remap, vec![0, 1, 0]);
/// ```
#[must_use]
pub fn weld_exact(positions: &[Vec3]) -> Weld {
    let n = positions.len();
    let full = (2 * n).max(16).next_power_of_two();
    let mut table = ExactTable::new(full.min((n / 3).max(TABLE_FLOOR).next_power_of_two()));
    let mut remap = Vec::with_capacity(n);
    // A table smaller than `full` is resized once, after the first eighth
    // of the input, to twice the unique count that eighth predicts.
    let split = if table.slots.len() < full { n / 8 } else { 0 };
    let (head, tail) = positions.split_at(split);
    remap.extend(head.iter().map(|&p| table.id(exact_key(p))));
    if let Some(ratio) = n.checked_div(split) {
        let predicted = table.keys.len() * ratio;
        let slots = (2 * predicted).next_power_of_two().min(full);
        if slots > table.slots.len() {
            table.rehash(slots);
        }
    }
    remap.extend(tail.iter().map(|&p| table.id(exact_key(p))));
    // Each key is its first occurrence's bit pattern with -0.0 folded onto
    // +0.0, so a welded vertex made of -0.0 and +0.0 reads +0.0 (canonical
    // zeros); adding zero gives, for every other value, exactly what adding
    // zero to the first occurrence gives.
    let out = table
        .keys
        .iter()
        .map(|k| {
            Vec3::new(
                f32::from_bits(k[0]),
                f32::from_bits(k[1]),
                f32::from_bits(k[2]),
            ) + Vec3::ZERO
        })
        .collect();
    Weld {
        remap,
        positions: out,
    }
}

/// Smallest initial [`weld_exact`] table for large inputs: 2^18 slots
/// (1 MiB), which stays in a typical L2 cache.
///
/// Small inputs get twice their size in slots, which keeps probes short.
/// Large ones start at a third of their size (at least this floor) and are
/// resized from a prediction: soups and seam-split meshes have several
/// copies of each position, so a table sized for every vertex being unique
/// would be several times larger than needed, and the first touch of each
/// slot is a cache miss (and, in a fresh allocation, a page fault).
const TABLE_FLOOR: usize = 1 << 18;

/// Open-addressing (linear probing) table of welded ids, keyed by
/// [`position_key`]; ids are numbered in order of first appearance.
struct ExactTable {
    /// Power-of-two many slots; [`NO_INDEX`] is empty.
    slots: Vec<u32>,
    /// `keys[id]` is the key of welded id `id`.
    keys: Vec<[u32; 3]>,
}

impl ExactTable {
    fn new(slots: usize) -> Self {
        Self {
            slots: vec![NO_INDEX; slots],
            keys: Vec::with_capacity(slots / 2),
        }
    }

    /// The id of `key`, inserting it if new; doubles the table when half
    /// full.
    #[inline]
    fn id(&mut self, key: [u32; 3]) -> u32 {
        let mask = self.slots.len() - 1;
        let mut slot = hash_key(key) as usize & mask;
        loop {
            let e = self.slots[slot];
            if e == NO_INDEX {
                let id = self.keys.len() as u32;
                self.slots[slot] = id;
                self.keys.push(key);
                if 2 * self.keys.len() > self.slots.len() {
                    self.rehash(2 * self.slots.len());
                }
                return id;
            }
            if self.keys[e as usize] == key {
                return e;
            }
            slot = (slot + 1) & mask;
        }
    }

    /// Rebuilds the table with `slots` slots (a power of two).
    fn rehash(&mut self, slots: usize) {
        let mask = slots - 1;
        let mut table = vec![NO_INDEX; slots];
        for (id, &key) in self.keys.iter().enumerate() {
            let mut slot = hash_key(key) as usize & mask;
            while table[slot] != NO_INDEX {
                slot = (slot + 1) & mask;
            }
            table[slot] = id as u32;
        }
        self.slots = table;
    }
}

/// Welds positions within `distance` of each other (Euclidean, computed in
/// `f64`).
///
/// The rule is order-independent: two vertices end up in the same welded
/// vertex exactly when a chain of vertices connects them in which each step
/// is at most `distance` long (the connected components of the
/// "within distance" graph). Each welded vertex takes the smallest member
/// position in lexicographic (x, y, z) order, so permuting the input permutes
/// the ids but never changes which positions merge or where they go. Chains
/// mean a long run of closely spaced vertices collapses into one; choose the
/// distance below the mesh's smallest feature. `distance == 0` is exact
/// welding.
///
/// Near-linear time on any input: points are sorted into a grid of cells
/// slightly narrower than `distance / √3`, so all points of one cell are
/// within `distance` of each other and join without a single comparison
/// (100,000 points in one cell cost nothing extra); only pairs of
/// neighbouring cells (the 124 within two cells) that are not yet joined
/// are compared, pruned by bounding boxes and stopped at the first pair
/// within `distance`. Cell coordinates are `f64` values, never saturated
/// integers, so huge coordinates with a tiny distance (`1e30`, `1e-30`)
/// still get one cell per distinct position.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::mesh::weld_within;
/// let w = weld_within(&[Vec3::ZERO, Vec3::new(1e-4, 0.0, 0.0), Vec3::X], 1e-3)?;
/// assert_eq!(w.remap, vec![0, 0, 1]);
/// # Ok::<(), shadow_volume::mesh::WeldError>(())
/// ```
pub fn weld_within(positions: &[Vec3], distance: f32) -> Result<Weld, WeldError> {
    if !(distance.is_finite() && distance >= 0.0) {
        return Err(WeldError::InvalidDistance(distance));
    }
    // Exact weld first: duplicates are the common case, and it makes the
    // grid smaller.
    let exact = weld_exact(positions);
    if distance == 0.0 || exact.positions.is_empty() {
        return Ok(exact);
    }
    let pts = &exact.positions;
    let mut uf = UnionFind::new(pts.len());
    union_within(pts, distance as f64, &mut uf);
    // Representative position: lexicographically smallest member.
    let n = pts.len();
    let mut best: Vec<u32> = (0..n as u32).collect();
    for i in 0..n as u32 {
        let r = uf.find(i) as usize;
        if lex_less(pts[i as usize], pts[best[r] as usize]) {
            best[r] = i;
        }
    }
    let mut new_id = vec![NO_INDEX; n];
    let mut out = Vec::new();
    let mut remap = Vec::with_capacity(positions.len());
    for &e in &exact.remap {
        let r = uf.find(e) as usize;
        if new_id[r] == NO_INDEX {
            new_id[r] = out.len() as u32;
            out.push(pts[best[r] as usize]);
        }
        remap.push(new_id[r]);
    }
    Ok(Weld {
        remap,
        positions: out,
    })
}

/// Cell width as a fraction of the weld distance: a little less than
/// `1/√3`, so two points in one cell are always within the distance (the
/// diagonal is `√3` widths), with a margin far above `f64` rounding.
const CELL_FRACTION: f64 = 1.0 / 1.732_06;

/// A cell coordinate as a sortable integer: the `f64` floor of
/// `coordinate / width` in IEEE total order. Never saturates: two distinct
/// `f32` coordinates whose quotients exceed 2^53 differ by far more than one
/// cell, so they get distinct keys.
fn cell_key(q: f64) -> u64 {
    let b = q.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | (1 << 63)
    }
}

/// Joins in `uf` every pair of `pts` within `d` (see [`weld_within`]).
fn union_within(pts: &[Vec3], d: f64, uf: &mut UnionFind) {
    let width = d * CELL_FRACTION;
    let floor = |v: f32| (v as f64 / width).floor();
    let cell = |p: Vec3| [floor(p.x), floor(p.y), floor(p.z)];
    let key = |c: [f64; 3]| c.map(cell_key);
    let mut order: Vec<([u64; 3], u32)> = pts
        .iter()
        .enumerate()
        .map(|(i, &p)| (key(cell(p)), i as u32))
        .collect();
    order.sort_unstable();
    // Distinct cells: their key, one member's cell coordinates, and their
    // range in `order`. All members of a cell join its first member.
    let mut cells: Vec<([u64; 3], [f64; 3], usize, usize)> = Vec::new();
    for (k, &(ck, i)) in order.iter().enumerate() {
        match cells.last_mut() {
            Some(last) if last.0 == ck => {
                last.3 = k + 1;
                uf.union(order[last.2].1, i);
            }
            _ => cells.push((ck, cell(pts[i as usize]), k, k + 1)),
        }
    }
    let d2 = d * d;
    let mut scratch = (Vec::new(), Vec::new());
    for (c, &(_, at, lo, hi)) in cells.iter().enumerate() {
        // Neighbour coordinates per axis, deduplicated (at huge
        // magnitudes `x ± 1` rounds back to `x`).
        let near = |x: f64| {
            let mut v: Vec<f64> = (-2..=2).map(|o| x + f64::from(o)).collect();
            v.dedup();
            v
        };
        for &nx in &near(at[0]) {
            for &ny in &near(at[1]) {
                let from = key([nx, ny, at[2] - 2.0]);
                let to = key([nx, ny, at[2] + 2.0]);
                let first = cells.partition_point(|e| e.0 < from).max(c + 1);
                for &(nk, _, nlo, nhi) in &cells[first.min(cells.len())..] {
                    if nk > to {
                        break;
                    }
                    let (a, b) = (order[lo].1, order[nlo].1);
                    if uf.find(a) == uf.find(b) {
                        continue;
                    }
                    scratch.0.clear();
                    scratch.0.extend(order[lo..hi].iter().map(|e| e.1));
                    scratch.1.clear();
                    scratch.1.extend(order[nlo..nhi].iter().map(|e| e.1));
                    if any_within(pts, &mut scratch.0, &mut scratch.1, d2) {
                        uf.union(a, b);
                    }
                }
            }
        }
    }
}

/// Whether some point of `a` is within `sqrt(d2)` of some point of `b`:
/// bounding boxes prune, the larger set is split at its median along its
/// longest side, and the search stops at the first pair found.
fn any_within(pts: &[Vec3], a: &mut [u32], b: &mut [u32], d2: f64) -> bool {
    let bounds = |s: &[u32]| {
        s.iter().fold(
            (
                glam::DVec3::splat(f64::INFINITY),
                glam::DVec3::splat(f64::NEG_INFINITY),
            ),
            |(lo, hi), &i| {
                let p = pts[i as usize].as_dvec3();
                (lo.min(p), hi.max(p))
            },
        )
    };
    if a.len() * b.len() <= 64 {
        return a.iter().any(|&i| {
            let p = pts[i as usize].as_dvec3();
            b.iter()
                .any(|&j| p.distance_squared(pts[j as usize].as_dvec3()) <= d2)
        });
    }
    let ((alo, ahi), (blo, bhi)) = (bounds(a), bounds(b));
    let gap = (alo - bhi).max(blo - ahi).max(glam::DVec3::ZERO);
    if gap.length_squared() > d2 {
        return false;
    }
    let (big, small, lo, hi) = if a.len() >= b.len() {
        (a, b, alo, ahi)
    } else {
        (b, a, blo, bhi)
    };
    let axis = (hi - lo).max_position();
    let mid = big.len() / 2;
    big.select_nth_unstable_by(mid, |&i, &j| {
        pts[i as usize][axis].total_cmp(&pts[j as usize][axis])
    });
    let (left, right) = big.split_at_mut(mid);
    any_within(pts, left, small, d2) || any_within(pts, right, small, d2)
}

fn lex_less(a: Vec3, b: Vec3) -> bool {
    a.x.total_cmp(&b.x)
        .then(a.y.total_cmp(&b.y))
        .then(a.z.total_cmp(&b.z))
        .is_lt()
}

/// Disjoint sets over `0..n` with path halving and union by index.
#[derive(Debug, Clone)]
pub(crate) struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            parent: (0..n as u32).collect(),
        }
    }

    pub(crate) fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let gp = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = gp;
            x = gp;
        }
        x
    }

    /// Joins the sets of `a` and `b`; the smaller root becomes the root.
    /// Returns whether they were separate.
    pub(crate) fn union(&mut self, a: u32, b: u32) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        self.parent[hi as usize] = lo;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_merges_transitively() {
        let p = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.9, 0.0, 0.0),
            Vec3::new(1.8, 0.0, 0.0),
            Vec3::new(5.0, 0.0, 0.0),
        ];
        let w = weld_within(&p, 1.0).unwrap();
        assert_eq!(w.remap, vec![0, 0, 0, 1]);
        assert_eq!(w.positions[0], Vec3::ZERO);
        let rev: Vec<Vec3> = p.iter().rev().copied().collect();
        let w2 = weld_within(&rev, 1.0).unwrap();
        assert_eq!(w2.remap, vec![0, 1, 1, 1]);
        assert_eq!(w2.positions[1], Vec3::ZERO);
    }

    #[test]
    fn invalid_distance_is_an_error() {
        assert!(weld_within(&[Vec3::ZERO], -1.0).is_err());
        assert!(weld_within(&[Vec3::ZERO], f32::NAN).is_err());
    }

    #[test]
    fn huge_coordinates_tiny_distance() {
        let p = [Vec3::splat(3e38), Vec3::splat(-3e38), Vec3::splat(3e38)];
        let w = weld_within(&p, 1e-30).unwrap();
        assert_eq!(w.remap, vec![0, 1, 0]);
    }

    /// The grid weld against the definition (components of the
    /// within-distance graph, all pairs compared) on clustered random
    /// points, at distances around the cell width.
    #[test]
    fn matches_brute_force() {
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 40) as f32 / (1u64 << 24) as f32
        };
        for round in 0..40 {
            let n = 20 + round * 5;
            let scale = [0.5, 1.0, 3.0, 10.0][round % 4];
            let pts: Vec<Vec3> = (0..n)
                .map(|_| Vec3::new(next(), next(), next()) * scale)
                .collect();
            for d in [0.05f32, 0.1, 0.3, 0.7] {
                let w = weld_within(&pts, d).unwrap();
                let mut uf = UnionFind::new(n);
                for i in 0..n {
                    for j in i + 1..n {
                        if pts[i].as_dvec3().distance_squared(pts[j].as_dvec3())
                            <= (d as f64) * (d as f64)
                        {
                            uf.union(i as u32, j as u32);
                        }
                    }
                }
                for i in 0..n {
                    for j in 0..n {
                        assert_eq!(
                            w.remap[i] == w.remap[j],
                            uf.find(i as u32) == uf.find(j as u32),
                            "round {round} d {d}: {i} {j}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn huge_coordinates_keep_distinct_cells() {
        // 1e30 apart by one f32 step each: nothing within 1e-30.
        let mut x = 1e30f32;
        let p: Vec<Vec3> = (0..1000)
            .map(|_| {
                x = f32::from_bits(x.to_bits() + 1);
                Vec3::new(x, 1e30, -1e30)
            })
            .collect();
        let w = weld_within(&p, 1e-30).unwrap();
        assert_eq!(w.positions.len(), 1000);
    }

    #[test]
    fn negative_zero_welds() {
        let w = weld_exact(&[Vec3::new(-0.0, 1.0, 0.0), Vec3::new(0.0, 1.0, -0.0)]);
        assert_eq!(w.remap, vec![0, 0]);
        assert_eq!(w.positions[0].x.to_bits(), 0);
    }
}
