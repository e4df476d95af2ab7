//! Boundary loops and hole filling: each loop is projected onto its
//! best-fit plane (Newell's normal, which also gives the loop's winding)
//! and triangulated with spade's constrained Delaunay triangulation
//! (feature `repair`); the triangles inside the loop, found by the parity
//! of constraint edges crossed from the outer face, close the hole. Loops
//! that are not simple in projection — two vertices on one point, a
//! vertex on another edge, crossing edges, a patch whose outline is not
//! the loop — are left open, as are loops
//! through a vertex with several boundary edges, and loops whose patch
//! would need a chord that is already an edge of the mesh (a coarse mesh
//! around a small hole): a third face on that edge would make it
//! non-manifold.

#[cfg(feature = "repair")]
use glam::{DVec3, Vec3};

use crate::mesh::Adjacency;

/// The holes of a mesh: its boundary loops as vertex cycles, oriented so
/// that a patch wound like the loop matches the faces around it.
///
/// See [`boundary_loops`] for an example.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct Loops {
    /// Each loop's welded vertices, in order.
    pub loops: Vec<Vec<u32>>,
    /// Loops through a vertex with more than one boundary edge leaving it
    /// (not traced, so not fillable), counted as an upper bound: each walk
    /// along the boundary that fails (it reaches such a vertex, or one an
    /// earlier failed walk passed), and each such vertex (two squares
    /// touching at a corner: 5).
    pub ambiguous: usize,
}

impl Loops {
    /// Number of traced loops.
    #[must_use]
    pub fn len(&self) -> usize {
        self.loops.len()
    }

    /// No traced loop.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.loops.is_empty()
    }
}

/// The boundary loops of `adj`: each boundary half-edge `a → b` gives the
/// loop edge `b → a`. Linear time.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Adjacency};
/// use shadow_volume::repair::boundary_loops;
/// let tube = shapes::open_cylinder(Vec3::ZERO, 1.0, 0.0, 2.0, 12, 1);
/// let l = boundary_loops(&Adjacency::new(&tube));
/// assert_eq!(l.len(), 2);
/// assert_eq!(l.loops[0].len(), 12);
/// ```
#[must_use]
pub fn boundary_loops(adj: &Adjacency) -> Loops {
    let nv = adj.vertex_count();
    // loop edge b → a, indexed by b; NO: none, MANY: several
    const NONE: u32 = u32::MAX;
    const MANY: u32 = u32::MAX - 1;
    let mut next = vec![NONE; nv];
    let mut starts = Vec::new();
    for e in 0..adj.edge_count() {
        let fan = adj.edge_fan(e);
        if fan.len() != 1 {
            continue;
        }
        let Some((a, b)) = adj.endpoints(fan[0]) else {
            continue;
        };
        let slot = &mut next[b as usize];
        *slot = if *slot == NONE { a } else { MANY };
        starts.push(b);
    }
    let mut out = Loops::default();
    let mut used = vec![false; nv];
    for &s in &starts {
        if used[s as usize] || next[s as usize] == MANY {
            continue;
        }
        let mut cycle = vec![s];
        used[s as usize] = true;
        let mut v = next[s as usize];
        let mut ok = true;
        while v != s {
            if v == NONE || v == MANY || used[v as usize] {
                ok = false;
                break;
            }
            used[v as usize] = true;
            cycle.push(v);
            v = next[v as usize];
        }
        if ok {
            out.loops.push(cycle);
        } else {
            out.ambiguous += 1;
        }
    }
    // loops through a vertex with several boundary edges: count one per
    // such vertex (not traced)
    out.ambiguous += next.iter().filter(|&&n| n == MANY).count();
    out
}

/// Loops longer than this are left open (counted as such): a hole that
/// large is no longer a hole worth closing for a shadow.
#[cfg(feature = "repair")]
pub const MAX_HOLE_EDGES: usize = 100_000;

/// The most loop edges one repair fills over all its holes together
/// (later holes beyond it are left open, counted as such): each hole is
/// one bulk-loaded constrained triangulation, `k log k` in its edges, so
/// the whole fill is bounded by about a second of work at this total.
#[cfg(feature = "repair")]
pub const MAX_HOLE_EDGES_TOTAL: usize = 1_000_000;

/// Fills every simple loop of `loops` (of at most [`MAX_HOLE_EDGES`]
/// edges each, [`MAX_HOLE_EDGES_TOTAL`] together) by appending triangles to
/// `triangles`; returns the range of `triangles` each filled hole added.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Adjacency, Mesh, TopologyReport};
/// use shadow_volume::repair::{boundary_loops, fill_holes};
/// let tube = shapes::open_cylinder(Vec3::ZERO, 1.0, 0.0, 2.0, 12, 1);
/// let loops = boundary_loops(&Adjacency::new(&tube));
/// let mut t = tube.triangles().to_vec();
/// let added = fill_holes(tube.positions(), &loops, &mut t);
/// assert_eq!(added.len(), 2);
/// assert_eq!(added.iter().map(|r| r.len()).sum::<usize>(), 20);
/// let closed = Mesh::from_triangles(tube.positions(), &t)?;
/// assert!(TopologyReport::of(&closed).closed_outward());
/// # Ok::<(), shadow_volume::MeshError>(())
/// ```
#[cfg(feature = "repair")]
pub fn fill_holes(
    positions: &[Vec3],
    loops: &Loops,
    triangles: &mut Vec<[u32; 3]>,
) -> Vec<std::ops::Range<usize>> {
    let mut added = Vec::new();
    if loops.loops.is_empty() {
        return added;
    }
    // every edge of the mesh, to keep a patch from adding a third face to
    // one (a patch's chords join loop vertices that may already be joined)
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let mut edges: std::collections::HashSet<(u32, u32)> = triangles
        .iter()
        .flat_map(|t| [key(t[0], t[1]), key(t[1], t[2]), key(t[2], t[0])])
        .collect();
    let mut total = 0usize;
    for cycle in &loops.loops {
        if cycle.len() > MAX_HOLE_EDGES || total + cycle.len() > MAX_HOLE_EDGES_TOTAL {
            continue; // left open: see MAX_HOLE_EDGES, MAX_HOLE_EDGES_TOTAL
        }
        total += cycle.len();
        let Some(patch) = triangulate(positions, cycle) else {
            continue;
        };
        let k = cycle.len();
        let on_loop: std::collections::HashSet<(u32, u32)> =
            (0..k).map(|i| key(cycle[i], cycle[(i + 1) % k])).collect();
        let chords = || {
            patch
                .iter()
                .flat_map(|t| [key(t[0], t[1]), key(t[1], t[2]), key(t[2], t[0])])
                .filter(|e| !on_loop.contains(e))
        };
        if chords().any(|e| edges.contains(&e)) {
            continue; // left open: a chord is already an edge
        }
        edges.extend(chords());
        let start = triangles.len();
        triangles.extend(patch);
        added.push(start..triangles.len());
    }
    added
}

/// The triangles that close `cycle`, wound like it, or `None` when it is
/// not simple in projection onto its best-fit plane.
#[cfg(feature = "repair")]
fn triangulate(positions: &[Vec3], cycle: &[u32]) -> Option<Vec<[u32; 3]>> {
    use spade::handles::FixedVertexHandle;
    use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

    let k = cycle.len();
    if k < 3 {
        return None;
    }
    let p: Vec<DVec3> = cycle
        .iter()
        .map(|&v| positions[v as usize].as_dvec3())
        .collect();
    if k == 3 {
        return (!crate::predicates::is_zero_area(
            positions[cycle[0] as usize],
            positions[cycle[1] as usize],
            positions[cycle[2] as usize],
        ))
        .then(|| vec![[cycle[0], cycle[1], cycle[2]]]);
    }
    let centre = p.iter().sum::<DVec3>() / k as f64;
    // Newell's normal: the loop winds counter-clockwise about it
    let mut n = DVec3::ZERO;
    for i in 0..k {
        let (a, b) = (p[i] - centre, p[(i + 1) % k] - centre);
        n += a.cross(b);
    }
    let n = n.try_normalize()?;
    let u = n.any_orthonormal_vector();
    let w = n.cross(u);
    // One bulk load of the loop's points and edges (spade sorts the points
    // along a space-filling curve and inserts the constraints in one
    // pass): n log n in the loop's length, where inserting the points one
    // by one in loop order walked the triangulation each time (100,000
    // edges of long collinear runs: 39–78 s, quadratic).
    let points: Vec<Point2<f64>> = p
        .iter()
        .map(|q| {
            let d = *q - centre;
            Point2::new(d.dot(u), d.dot(w))
        })
        .collect();
    let edges: Vec<[usize; 2]> = (0..k).map(|i| [i, (i + 1) % k]).collect();
    let mut crossing = false;
    let cdt =
        ConstrainedDelaunayTriangulation::<Point2<f64>>::try_bulk_load_cdt(points, edges, |_| {
            crossing = true
        })
        .ok()?;
    // two loop vertices on one point (merged by the load), a crossing, or
    // a vertex on another edge (which splits that constraint): not simple
    if crossing || cdt.num_vertices() != k || cdt.num_constraints() != k {
        return None;
    }
    // the vertex order is kept: handle i is loop vertex i
    let owner = |h: FixedVertexHandle| cycle[h.index()];
    // parity flood fill from the outer face across the edges
    let faces = cdt.num_all_faces();
    let mut inside: Vec<Option<bool>> = vec![None; faces];
    let outer = cdt.outer_face().fix().index();
    inside[outer] = Some(false);
    let mut stack = vec![outer];
    let mut across: Vec<Vec<(usize, bool)>> = vec![Vec::new(); faces];
    for e in cdt.directed_edges() {
        let constraint = cdt.is_constraint_edge(e.as_undirected().fix());
        across[e.face().fix().index()].push((e.rev().face().fix().index(), constraint));
    }
    while let Some(f) = stack.pop() {
        let here = inside[f].unwrap_or(false);
        for &(g, c) in &across[f] {
            if inside[g].is_none() {
                inside[g] = Some(here ^ c);
                stack.push(g);
            }
        }
    }
    let mut patch = Vec::new();
    for face in cdt.inner_faces() {
        if inside[face.fix().index()] == Some(true) {
            let [a, b, c] = face.vertices().map(|v| owner(v.fix()));
            let t = [a, b, c];
            if crate::predicates::is_zero_area(
                positions[a as usize],
                positions[b as usize],
                positions[c as usize],
            ) {
                return None;
            }
            patch.push(t);
        }
    }
    if patch.len() != k - 2 {
        return None;
    }
    // The patch must close exactly this loop: its boundary — the directed
    // edges left once each chord's two directions cancel — is the loop's
    // edges. A loop that runs back along its own edge (a vertex on it, a
    // T-junction) passes every test above and triangulates to a patch
    // with another boundary, which would leave the hole open around it.
    let mut open = std::collections::HashSet::with_capacity(k);
    for t in &patch {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            if !open.remove(&(b, a)) && !open.insert((a, b)) {
                return None;
            }
        }
    }
    let closes = open.len() == k && (0..k).all(|i| open.contains(&(cycle[i], cycle[(i + 1) % k])));
    closes.then_some(patch)
}
