//! The watertightness verifier — one checker for tests, fuzz targets and
//! the CLI (spade's `sanity_check` principle).
//!
//! Numerical gaps are the classic failure of shadow volumes: a pixel seen
//! through a crack gets a wrong stencil count. Two independent checks:
//!
//! 1. **Combinatorial** ([`check_closed`]): every directed edge `a → b`
//!    has a reverse partner `b → a` (counted with multiplicity: the robust
//!    scheme legitimately emits coincident quads), checked once by vertex
//!    index and once by bit-identical coordinates — two distinct indices
//!    with the same coordinates would hide a crack from a coordinate-only
//!    check, and a coordinate crack from an index-only one. Degenerate
//!    triangles (a repeated vertex), invalid vertices, and T-junctions (a
//!    vertex inside an unmatched edge) are reported with their indices;
//!    zero-area triangles (three distinct points on one projective line)
//!    are listed apart, since they cover no pixel and break no pairing. Balanced edges
//!    also mean consistent orientation: a flipped triangle unbalances all
//!    three of its edges.
//! 2. **Geometric** ([`winding_number`], [`check_winding`]): the signed
//!    number of volume boundaries crossed along a ray from a finite point
//!    to beyond infinity must not depend on the ray. Crossings are decided
//!    with exact 4×4 orientation determinants on the homogeneous `f32`
//!    coordinates (`homogeneous`), so vertices at
//!    `w = 0` need no special far plane; a ray that touches an edge or a
//!    vertex is reported as inconclusive rather than guessed.

use glam::Vec3;

use crate::mesh::weld::position_key;
use crate::mesh::{Mesh, NO_INDEX};
use crate::predicates::homogeneous::{at_infinity, collinear, segment_crossing, Crossing};
use crate::predicates::is_zero_area;

/// One defect found by [`check_closed`].
///
/// ```
/// use shadow_volume::watertight::{check_closed, Defect};
/// let r = check_closed(&[[0.0, 0.0, 0.0, 1.0]], &[0, 0, 1]);
/// assert!(r.defects.contains(&Defect::IndexOutOfRange { triangle: 0, index: 1 }));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum Defect {
    /// A triangle refers to a vertex that does not exist.
    IndexOutOfRange {
        /// Triangle number.
        triangle: usize,
        /// The bad index.
        index: u32,
    },
    /// A vertex with a non-finite coordinate, `w < 0`, or all zero.
    InvalidVertex {
        /// Vertex index.
        vertex: u32,
    },
    /// A triangle with a repeated vertex index, or two finite vertices with
    /// the same coordinates.
    DegenerateTriangle {
        /// Triangle number.
        triangle: usize,
    },
    /// The directed edge `from → to` occurs `forward` times but `to → from`
    /// only `backward` times (by vertex index).
    UnmatchedEdge {
        /// Edge start (vertex index).
        from: u32,
        /// Edge end (vertex index).
        to: u32,
        /// Occurrences of `from → to`.
        forward: u32,
        /// Occurrences of `to → from`.
        backward: u32,
        /// A triangle containing `from → to`.
        triangle: usize,
    },
    /// As [`Defect::UnmatchedEdge`], but with vertices identified by their
    /// bit-identical coordinates; `from` and `to` are representative
    /// vertex indices.
    UnmatchedEdgeByPosition {
        /// Edge start (a vertex index with that position).
        from: u32,
        /// Edge end (a vertex index with that position).
        to: u32,
        /// Occurrences of `from → to`.
        forward: u32,
        /// Occurrences of `to → from`.
        backward: u32,
        /// A triangle containing the edge.
        triangle: usize,
    },
    /// Vertex `vertex` lies strictly inside the unmatched edge
    /// `from → to`.
    TJunction {
        /// Edge start.
        from: u32,
        /// Edge end.
        to: u32,
        /// The vertex on the edge.
        vertex: u32,
    },
}

/// What [`check_closed`] found.
///
/// ```
/// use shadow_volume::watertight::check_closed;
/// let r = check_closed(&[], &[]);
/// assert_eq!((r.triangles, r.defect_count), (0, 0));
/// ```
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct WatertightReport {
    /// Triangles checked.
    pub triangles: usize,
    /// Distinct directed edges (by index).
    pub directed_edges: usize,
    /// Distinct vertex indices whose coordinates equal another index's.
    pub shared_positions: usize,
    /// Triangles with three distinct vertex indices on one projective line
    /// (or two coinciding at infinity): zero area, so they cover no pixel
    /// and keep every edge paired. Not a defect: they arise where rounding
    /// `v − l` to `f32` flattens the projection of a sliver face, or merges
    /// two vertices closer than its resolution, at infinity. Listed (at most
    /// [`WatertightReport::MAX_DEFECTS`]) so callers can see them.
    pub zero_area_triangles: Vec<usize>,
    /// Every defect, at most [`WatertightReport::MAX_DEFECTS`] of them.
    pub defects: Vec<Defect>,
    /// Defects found in all (may exceed `defects.len()`).
    pub defect_count: usize,
}

impl WatertightReport {
    /// At most this many defects are stored.
    pub const MAX_DEFECTS: usize = 1000;

    /// No defect at all.
    ///
    /// ```
    /// use shadow_volume::watertight::check_closed;
    /// assert!(check_closed(&[], &[]).is_watertight());
    /// ```
    #[must_use]
    pub fn is_watertight(&self) -> bool {
        self.defect_count == 0
    }

    fn push(&mut self, d: Defect) {
        self.defect_count += 1;
        if self.defects.len() < Self::MAX_DEFECTS {
            self.defects.push(d);
        }
    }
}

/// Checks that the triangles `indices` (a flat list, three per triangle;
/// a trailing partial triangle is reported as out of range) over homogeneous
/// `positions` form a closed, consistently oriented surface.
///
/// ```
/// use shadow_volume::watertight::{check_closed, Defect};
/// // a tetrahedron, one face missing
/// let p = [[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0], [0.0, 0.0, 1.0, 1.0]];
/// let r = check_closed(&p, &[0, 2, 1, 0, 1, 3, 0, 3, 2]);
/// assert!(!r.is_watertight());
/// assert!(r.defects.iter().any(|d| matches!(d, Defect::UnmatchedEdge { from: 2, to: 1, .. })));
/// let r = check_closed(&p, &[0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3]);
/// assert!(r.is_watertight());
/// ```
#[must_use]
pub fn check_closed(positions: &[[f32; 4]], indices: &[u32]) -> WatertightReport {
    let mut report = WatertightReport {
        triangles: indices.len() / 3,
        ..Default::default()
    };
    if !indices.len().is_multiple_of(3) {
        report.push(Defect::IndexOutOfRange {
            triangle: indices.len() / 3,
            index: NO_INDEX,
        });
    }
    let nv = positions.len();
    let mut valid = vec![true; nv];
    for (v, p) in positions.iter().enumerate() {
        if !p.iter().all(|c| c.is_finite()) || p[3] < 0.0 || p.iter().all(|&c| c == 0.0) {
            valid[v] = false;
            report.push(Defect::InvalidVertex { vertex: v as u32 });
        }
    }
    // Vertex ids by position: the smallest index with the same bits (a
    // sort, not a hash map: linear memory, no hashing of 16-byte keys).
    let mut by_pos: Vec<([u32; 4], u32)> = positions
        .iter()
        .enumerate()
        .map(|(v, p)| (position_key(*p), v as u32))
        .collect();
    by_pos.sort_unstable();
    let mut pos_id = vec![0u32; nv];
    for run in by_pos.chunk_by(|a, b| a.0 == b.0) {
        let first = run[0].1;
        report.shared_positions += run.len() - 1;
        for &(_, v) in run {
            pos_id[v as usize] = first;
        }
    }
    drop(by_pos);
    // Directed edges `(from << 32 | to, triangle)`, by index and by
    // position, matched below by sorting.
    let mut by_index: Vec<(u64, u32)> = Vec::with_capacity(indices.len());
    let mut by_position: Vec<(u64, u32)> = Vec::with_capacity(indices.len());
    let edge = |x: u32, y: u32| (u64::from(x) << 32) | u64::from(y);
    for (t, tri) in indices.chunks_exact(3).enumerate() {
        if let Some(&bad) = tri.iter().find(|&&i| i as usize >= nv) {
            report.push(Defect::IndexOutOfRange {
                triangle: t,
                index: bad,
            });
            continue;
        }
        let [a, b, c] = [tri[0], tri[1], tri[2]];
        let [pa, pb, pc] = [pos_id[a as usize], pos_id[b as usize], pos_id[c as usize]];
        let all_valid = valid[a as usize] && valid[b as usize] && valid[c as usize];
        // Coincident positions at infinity are rounding (v − l in f32 for
        // vertices closer than its resolution), not construction errors.
        let finite_pair = |x: u32, px: u32, py: u32| px == py && positions[x as usize][3] != 0.0;
        if a == b
            || b == c
            || c == a
            || finite_pair(a, pa, pb)
            || finite_pair(b, pb, pc)
            || finite_pair(c, pc, pa)
        {
            report.push(Defect::DegenerateTriangle { triangle: t });
        } else if all_valid
            && (pa == pb
                || pb == pc
                || pc == pa
                || collinear(
                    positions[a as usize],
                    positions[b as usize],
                    positions[c as usize],
                ))
            && report.zero_area_triangles.len() < WatertightReport::MAX_DEFECTS
        {
            report.zero_area_triangles.push(t);
        }
        for (x, y) in [(a, b), (b, c), (c, a)] {
            by_index.push((edge(x, y), t as u32));
            by_position.push((edge(pos_id[x as usize], pos_id[y as usize]), t as u32));
        }
    }
    let mut unmatched = Vec::new();
    by_index.sort_unstable();
    report.directed_edges =
        for_each_unmatched(&by_index, |from, to, forward, backward, triangle| {
            report.push(Defect::UnmatchedEdge {
                from,
                to,
                forward,
                backward,
                triangle,
            });
            unmatched.push((from, to));
        });
    drop(by_index);
    by_position.sort_unstable();
    for_each_unmatched(&by_position, |from, to, forward, backward, triangle| {
        report.push(Defect::UnmatchedEdgeByPosition {
            from,
            to,
            forward,
            backward,
            triangle,
        });
    });
    drop(by_position);
    find_t_junctions(positions, &unmatched, &mut report);
    report
}

/// Calls `f(from, to, forward, backward, first_triangle)`, in `(from, to)`
/// order, for every directed edge of the sorted `(from << 32 | to,
/// triangle)` list whose count differs from its reverse's; returns the
/// number of distinct directed edges. Linear after the sort (the reverse
/// is found by binary search).
fn for_each_unmatched(
    sorted: &[(u64, u32)],
    mut f: impl FnMut(u32, u32, u32, u32, usize),
) -> usize {
    let mut distinct = 0;
    for run in sorted.chunk_by(|a, b| a.0 == b.0) {
        distinct += 1;
        let key = run[0].0;
        let (from, to) = ((key >> 32) as u32, key as u32);
        let reverse = (u64::from(to) << 32) | u64::from(from);
        let lo = sorted.partition_point(|e| e.0 < reverse);
        let backward = sorted[lo..].iter().take_while(|e| e.0 == reverse).count();
        let forward = run.len();
        if forward != backward {
            // The run is sorted by triangle too: its first is the smallest.
            f(from, to, forward as u32, backward as u32, run[0].1 as usize);
        }
    }
    distinct
}

/// Looks for vertices of unmatched edges strictly inside other unmatched
/// edges (finite points only; quadratic, so bounded).
fn find_t_junctions(
    positions: &[[f32; 4]],
    unmatched: &[(u32, u32)],
    report: &mut WatertightReport,
) {
    const LIMIT: usize = 2048;
    if unmatched.is_empty() || unmatched.len() > LIMIT {
        return;
    }
    let mut candidates: Vec<u32> = unmatched.iter().flat_map(|&(a, b)| [a, b]).collect();
    candidates.sort_unstable();
    candidates.dedup();
    for &(a, b) in unmatched {
        let (pa, pb) = (positions[a as usize], positions[b as usize]);
        if pa[3] != 1.0 || pb[3] != 1.0 {
            continue;
        }
        for &v in &candidates {
            let pv = positions[v as usize];
            if v == a || v == b || pv[3] != 1.0 || pv == pa || pv == pb {
                continue;
            }
            if collinear(pa, pb, pv) {
                let (a3, b3, v3) = (
                    Vec3::from_slice(&pa[..3]).as_dvec3(),
                    Vec3::from_slice(&pb[..3]).as_dvec3(),
                    Vec3::from_slice(&pv[..3]).as_dvec3(),
                );
                let t = (v3 - a3).dot(b3 - a3) / (b3 - a3).length_squared();
                if t > 0.0 && t < 1.0 {
                    report.push(Defect::TJunction {
                        from: a,
                        to: b,
                        vertex: v,
                    });
                }
            }
        }
    }
}

/// The winding number of the closed surface `indices` over homogeneous
/// `positions` around the finite point `p`, counted along the path from
/// `p` in direction `d` through infinity to the antipode `(−p, −1)`, which
/// no volume (all `w ≥ 0`) contains. `None` when the path touches an edge
/// or vertex (choose another direction) or an index is out of range.
///
/// For a shadow volume this is the stencil count z-fail computes at `p`.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::watertight::winding_number;
/// let p = [[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0], [0.0, 0.0, 1.0, 1.0]];
/// let tet = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
/// let inside = Vec3::splat(0.2);
/// assert_eq!(winding_number(&p, &tet, inside, Vec3::new(0.3, 0.5, 0.7)), Some(1));
/// assert_eq!(winding_number(&p, &tet, Vec3::splat(2.0), Vec3::new(-0.3, -0.5, -0.7)), Some(0));
/// ```
#[must_use]
pub fn winding_number(positions: &[[f32; 4]], indices: &[u32], p: Vec3, d: Vec3) -> Option<i32> {
    let x = [p.x, p.y, p.z, 1.0];
    let y = [d.x, d.y, d.z, 0.0];
    let mut w = 0;
    for tri in indices.chunks_exact(3) {
        let a = *positions.get(tri[0] as usize)?;
        let b = *positions.get(tri[1] as usize)?;
        let c = *positions.get(tri[2] as usize)?;
        let crossing = if a[3] == 0.0 && b[3] == 0.0 && c[3] == 0.0 {
            at_infinity(d, a, b, c)
        } else {
            segment_crossing(x, y, a, b, c)
        };
        match crossing {
            Crossing::Miss => {}
            Crossing::Cross(s) => w += s,
            Crossing::Degenerate => return None,
        }
    }
    Some(w)
}

/// What [`check_winding`] found.
///
/// See [`check_winding`] for an example.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct WindingReport {
    /// Points with at least two conclusive rays.
    pub points_checked: usize,
    /// Rays that touched an edge or vertex and were not counted.
    pub inconclusive_rays: usize,
    /// Points whose rays disagreed: `(point index, winding numbers seen)`.
    pub disagreements: Vec<(usize, Vec<i32>)>,
    /// The agreed winding number per point (`None` if undecided).
    pub windings: Vec<Option<i32>>,
}

impl WindingReport {
    /// All checked points had rays that agreed.
    #[must_use]
    pub fn is_consistent(&self) -> bool {
        self.disagreements.is_empty()
    }
}

/// Fixed, well-spread ray directions (irrational-ish components, so rays
/// rarely run through mesh vertices).
#[must_use]
pub(crate) fn ray_direction(k: usize) -> Vec3 {
    let g = 0.618_034_f32;
    let t = (k as f32 + 0.5) * g;
    let z = 1.0 - 2.0 * ((k as f32 * 0.754_877_7 + 0.31) % 1.0);
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = std::f32::consts::TAU * (t % 1.0);
    Vec3::new(r * phi.cos() + 1e-3, r * phi.sin() + 2e-3, z + 3e-3)
}

/// Checks geometric closedness: for each point, the winding number along
/// `rays` different directions must agree.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::watertight::check_winding;
/// let p = [[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0], [0.0, 0.0, 1.0, 1.0]];
/// let open = [0, 2, 1, 0, 1, 3, 0, 3, 2]; // one face missing
/// let r = check_winding(&p, &open, &[Vec3::splat(0.2)], 8);
/// assert!(!r.is_consistent());
/// ```
#[must_use]
pub fn check_winding(
    positions: &[[f32; 4]],
    indices: &[u32],
    points: &[Vec3],
    rays: usize,
) -> WindingReport {
    let mut report = WindingReport::default();
    for (i, &p) in points.iter().enumerate() {
        let mut seen = Vec::new();
        for k in 0..rays.max(2) * 2 {
            if seen.len() == rays.max(2) {
                break;
            }
            match winding_number(positions, indices, p, ray_direction(k + 7 * i)) {
                Some(w) => seen.push(w),
                None => report.inconclusive_rays += 1,
            }
        }
        if seen.len() >= 2 {
            report.points_checked += 1;
        }
        let agreed = seen.windows(2).all(|w| w[0] == w[1]);
        if !agreed {
            report.disagreements.push((i, seen.clone()));
        }
        report
            .windings
            .push(if agreed { seen.first().copied() } else { None });
    }
    report
}

/// Whether the segment from `p` to the light `light` (homogeneous: `w = 1`
/// a point, `w = 0` a direction) crosses any of the triangles, the
/// independent ground truth a shadow volume must agree with. `None` when
/// the segment touches a triangle's edge, vertex or plane.
///
/// ```
/// use glam::{Vec3, Vec4};
/// use shadow_volume::{mesh::shapes, watertight::segment_hits};
/// let cube = shapes::cube(Vec3::ZERO, Vec3::ONE);
/// let light = Vec4::new(0.5, 0.5, 5.0, 1.0);
/// assert_eq!(segment_hits(&cube, Vec3::new(0.4, 0.45, -1.0), light), Some(true));
/// assert_eq!(segment_hits(&cube, Vec3::new(3.0, 0.5, -1.0), light), Some(false));
/// ```
#[must_use]
pub fn segment_hits(mesh: &Mesh, p: Vec3, light: glam::Vec4) -> Option<bool> {
    let x = [p.x, p.y, p.z, 1.0];
    let y = light.to_array();
    let pos = mesh.positions();
    let mut hit = false;
    for t in mesh.triangles() {
        let [a, b, c] = t.map(|i| pos[i as usize].extend(1.0).to_array());
        if is_zero_area(pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]) {
            continue;
        }
        match segment_crossing(x, y, a, b, c) {
            Crossing::Miss => {}
            Crossing::Cross(_) => hit = true,
            Crossing::Degenerate => return None,
        }
    }
    Some(hit)
}
