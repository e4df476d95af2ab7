//! The topology report: counts that tell whether a mesh is a closed,
//! consistently oriented 2-manifold — the precondition of the cheap
//! (closed) shadow-volume scheme — and if not, what is wrong.
//!
//! Definitions follow libigl's `is_edge_manifold` / `is_vertex_manifold`
//! and CGAL's `is_closed`, made exact below.
//!
//! Vertex manifoldness is decided, on meshes whose every edge has two
//! faces in opposite directions, by walking the corners around each vertex
//! through the twins (the one-ring circulator of OpenMesh and CGAL's
//! `Halfedge_around_target_circulator`): one cycle per vertex means its
//! fan is a disc. Other meshes take a union-find over the face corners,
//! which the walk is tested against.

use crate::mesh::orientation::{Orientation, SignedVolume};
use crate::mesh::weld::UnionFind;
use crate::mesh::{Adjacency, Mesh};

/// Topology of a mesh after exact welding.
///
/// Degenerate faces (a repeated welded vertex, or exactly zero area) and
/// duplicate faces (the same three welded vertices as an earlier face, in
/// either winding: one surface, counted once) are excluded from every count
/// except `faces`, `degenerate_faces` and `duplicate_faces`.
///
/// - `vertices`: welded vertices referenced by a non-degenerate face.
/// - `faces`: all triangles after triangulation, degenerate ones included.
/// - `degenerate_faces`: faces with a repeated welded vertex or zero area.
/// - `edges`: distinct undirected edges of non-degenerate faces.
/// - `boundary_edges`: edges with exactly one incident face.
/// - `nonmanifold_edges`: edges with three or more incident faces.
/// - `orientation_conflicts`: edges with exactly two incident faces that
///   traverse the edge in the same direction.
/// - `boundary_loops`: connected components of the graph formed by the
///   boundary edges (and their endpoints).
/// - `nonmanifold_vertices`: vertices whose incident faces do not form one
///   set connected through edges at that vertex.
/// - `components`: sets of faces connected through shared edges (any shared
///   edge, manifold or not).
/// - `euler_characteristic`: `vertices − edges + (faces − degenerate_faces
///   − duplicate_faces)`.
/// - `duplicate_faces`: faces on the same welded vertices as an earlier one.
/// - `closed`: `boundary_edges`, `nonmanifold_edges`,
///   `orientation_conflicts` and `nonmanifold_vertices` are all zero.
/// - `inverted_components`: closed components with a negative signed volume
///   (turned inside out, or the wall of a cavity);
///   [`TopologyReport::components`] says which.
/// - `flat_components`: closed components whose signed volume is zero or
///   too close to zero to call (see `orientation`).
///
/// ```
/// use shadow_volume::{Mesh, TopologyReport};
/// // a tetrahedron
/// let tet = Mesh::from_slices(
///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
///     &[0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3],
/// )?;
/// let r = TopologyReport::of(&tet);
/// assert!(r.closed);
/// assert_eq!(r.euler_characteristic, 2);
/// # Ok::<(), shadow_volume::MeshError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub struct TopologyReport {
    /// Welded vertices referenced by a non-degenerate face.
    pub vertices: usize,
    /// All triangles, degenerate ones included.
    pub faces: usize,
    /// Faces with a repeated welded vertex or exactly zero area.
    pub degenerate_faces: usize,
    /// Distinct undirected edges of non-degenerate faces.
    pub edges: usize,
    /// Edges with exactly one incident face.
    pub boundary_edges: usize,
    /// Edges with three or more incident faces.
    pub nonmanifold_edges: usize,
    /// Two-face edges traversed in the same direction by both faces.
    pub orientation_conflicts: usize,
    /// Connected components of the boundary-edge graph.
    pub boundary_loops: usize,
    /// Vertices whose face fan falls apart into several edge-connected sets.
    pub nonmanifold_vertices: usize,
    /// Edge-connected sets of faces.
    pub components: usize,
    /// `vertices − edges + non-degenerate faces`.
    pub euler_characteristic: i64,
    /// Faces on the same three welded vertices as an earlier face (either
    /// winding), excluded as one surface counts once.
    pub duplicate_faces: usize,
    /// Closed components with a negative signed volume.
    pub inverted_components: usize,
    /// Closed components whose signed volume has no certain sign.
    pub flat_components: usize,
    /// No boundary, non-manifold or conflicting edge and no non-manifold
    /// vertex.
    pub closed: bool,
}

impl TopologyReport {
    /// Welds `mesh` exactly and reports its topology.
    ///
    /// ```
    /// use shadow_volume::{Mesh, TopologyReport};
    /// let r = TopologyReport::of(&Mesh::default());
    /// assert_eq!(r.faces, 0);
    /// assert!(r.closed); // the empty mesh has no defects
    /// ```
    #[must_use]
    pub fn of(mesh: &Mesh) -> Self {
        Self::from_adjacency(&Adjacency::new(mesh))
    }

    /// Reports the topology of already built adjacency.
    ///
    /// ```
    /// use shadow_volume::{Adjacency, Mesh, TopologyReport};
    /// let m = Mesh::from_slices(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[0, 1, 2])?;
    /// let r = TopologyReport::from_adjacency(&Adjacency::new(&m));
    /// assert_eq!((r.boundary_edges, r.boundary_loops, r.closed), (3, 1, false));
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    #[must_use]
    pub fn from_adjacency(adj: &Adjacency) -> Self {
        analyse(adj).0
    }

    /// Test hook (feature `test-hooks`): the report and the components by
    /// the general corner union-find only, never the half-edge walk of
    /// edge-manifold meshes — the reference the walk is tested against.
    #[cfg(any(test, feature = "test-hooks"))]
    #[doc(hidden)]
    #[must_use]
    pub fn by_union_find(adj: &Adjacency) -> (Self, Vec<ComponentReport>) {
        analyse_with(adj, false)
    }

    /// Closed, and every component faces out: the precondition of the
    /// closed shadow-volume scheme.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Mesh, TopologyReport};
    /// let cube = shapes::cube(Vec3::ZERO, Vec3::ONE);
    /// assert!(TopologyReport::of(&cube).closed_outward());
    /// let flipped: Vec<[u32; 3]> = cube.triangles().iter().map(|t| [t[0], t[2], t[1]]).collect();
    /// let inside_out = Mesh::from_triangles(cube.positions(), &flipped)?;
    /// let r = TopologyReport::of(&inside_out);
    /// assert!(r.closed && !r.closed_outward());
    /// assert_eq!(r.inverted_components, 1);
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    #[must_use]
    pub fn closed_outward(&self) -> bool {
        self.closed && self.inverted_components == 0 && self.flat_components == 0
    }

    /// Each edge-connected component with its orientation, ordered by
    /// first face; the indices a user needs to find an inverted one.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::mesh::Orientation;
    /// use shadow_volume::{mesh::shapes, Adjacency, Mesh, TopologyReport};
    /// let mut two = shapes::cube(Vec3::ZERO, Vec3::ONE);
    /// let far = shapes::cube(Vec3::splat(3.0), Vec3::splat(4.0));
    /// let flipped: Vec<[u32; 3]> = far.triangles().iter().map(|t| [t[0], t[2], t[1]]).collect();
    /// two.append(&Mesh::from_triangles(far.positions(), &flipped)?)?;
    /// let c = TopologyReport::components(&Adjacency::new(&two));
    /// assert_eq!(c.len(), 2);
    /// assert_eq!((c[0].orientation, c[1].orientation), (Orientation::Outward, Orientation::Inward));
    /// assert_eq!((c[1].first_face, c[1].faces), (12, 12));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[must_use]
    pub fn components(adj: &Adjacency) -> Vec<ComponentReport> {
        analyse(adj).1
    }

    /// The report as `(name, value)` pairs in a fixed order; the names are
    /// the field names (and the CLI's JSON keys).
    ///
    /// ```
    /// use shadow_volume::{Mesh, TopologyReport};
    /// let r = TopologyReport::of(&Mesh::default());
    /// assert_eq!(r.entries()[0].0, "vertices");
    /// assert_eq!(r.entries().len(), 15);
    /// ```
    #[must_use]
    pub fn entries(&self) -> [(&'static str, TopologyValue); 15] {
        use TopologyValue::{Bool, Count, Signed};
        [
            ("vertices", Count(self.vertices)),
            ("faces", Count(self.faces)),
            ("degenerate_faces", Count(self.degenerate_faces)),
            ("edges", Count(self.edges)),
            ("boundary_edges", Count(self.boundary_edges)),
            ("nonmanifold_edges", Count(self.nonmanifold_edges)),
            ("orientation_conflicts", Count(self.orientation_conflicts)),
            ("boundary_loops", Count(self.boundary_loops)),
            ("nonmanifold_vertices", Count(self.nonmanifold_vertices)),
            ("components", Count(self.components)),
            ("euler_characteristic", Signed(self.euler_characteristic)),
            ("closed", Bool(self.closed)),
            ("duplicate_faces", Count(self.duplicate_faces)),
            ("inverted_components", Count(self.inverted_components)),
            ("flat_components", Count(self.flat_components)),
        ]
    }
}

/// One edge-connected component of a mesh (see
/// [`TopologyReport::components`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct ComponentReport {
    /// The smallest face index in the component.
    pub first_face: usize,
    /// Its faces (degenerate and duplicate ones excluded).
    pub faces: usize,
    /// No boundary, non-manifold or conflicting edge (a vertex where it
    /// touches itself or another component does not open it).
    pub closed: bool,
    /// Its signed volume's sign where closed, else [`Orientation::Open`].
    pub orientation: Orientation,
}

/// The report and the components, in one linear pass.
fn analyse(adj: &Adjacency) -> (TopologyReport, Vec<ComponentReport>) {
    analyse_with(adj, true)
}

/// [`analyse`], with the half-edge walk for the vertex fans of meshes
/// whose every edge is manifold (`walk`), or always the general corner
/// union-find (the reference the walk is tested against).
fn analyse_with(adj: &Adjacency, walk: bool) -> (TopologyReport, Vec<ComponentReport>) {
    let nv = adj.vertex_count();
    let nf = adj.face_count();
    let tris = adj.triangles();
    let excluded = adj.degenerate_flags();
    let mut referenced = vec![false; nv];
    for (t, &x) in tris.iter().zip(excluded) {
        if !x {
            for &v in t {
                referenced[v as usize] = true;
            }
        }
    }
    let vertices = referenced.iter().filter(|&&r| r).count();
    drop(referenced);

    // origin of half-edge h: corner h % 3 of face h / 3
    let origin = tris.as_flattened();
    let fan_offsets = adj.fan_offsets();
    let fans = adj.fan();
    let mut boundary_edges = 0;
    let mut nonmanifold_edges = 0;
    let mut orientation_conflicts = 0;
    let mut faces_uf = UnionFind::new(nf);
    let mut boundary_uf = UnionFind::new(nv);
    let mut on_boundary = vec![false; nv];
    // A face on a defect: its component is not closed.
    let mut open_face = vec![false; nf];
    for (e, &[u, v]) in adj.edges().iter().enumerate() {
        let fan = &fans[fan_offsets[e] as usize..fan_offsets[e + 1] as usize];
        let Some(&h0) = fan.first() else {
            continue;
        };
        let f0 = Adjacency::face(h0);
        match fan.len() {
            1 => {
                boundary_edges += 1;
                boundary_uf.union(u, v);
                on_boundary[u as usize] = true;
                on_boundary[v as usize] = true;
                open_face[f0 as usize] = true;
            }
            2 => {
                if origin[h0 as usize] == origin[fan[1] as usize] {
                    orientation_conflicts += 1;
                    open_face[f0 as usize] = true;
                }
            }
            _ => {
                nonmanifold_edges += 1;
                open_face[f0 as usize] = true;
            }
        }
        for &h in &fan[1..] {
            faces_uf.union(f0, Adjacency::face(h));
        }
    }
    let manifold_edges =
        boundary_edges == 0 && nonmanifold_edges == 0 && orientation_conflicts == 0;
    let walked = if walk && manifold_edges {
        fan_sets_by_walk(adj)
    } else {
        None
    };
    let nonmanifold_vertices = walked.unwrap_or_else(|| fan_sets_by_union(adj));

    let mut boundary_loops = 0;
    for (v, &b) in on_boundary.iter().enumerate() {
        if b && boundary_uf.find(v as u32) == v as u32 {
            boundary_loops += 1;
        }
    }
    let edges = adj.edge_count();
    let good_faces = nf - adj.degenerate_count() - adj.duplicate_count();
    let closed = boundary_edges == 0
        && nonmanifold_edges == 0
        && orientation_conflicts == 0
        && nonmanifold_vertices == 0;
    // Per component: its faces, an open mark, the signed volume.
    let mut slot = vec![u32::MAX; nf];
    let mut comps: Vec<(ComponentReport, SignedVolume)> = Vec::new();
    let pos = adj.positions();
    for (f, t) in tris.iter().enumerate() {
        if adj.is_degenerate(f) {
            continue;
        }
        let root = faces_uf.find(f as u32) as usize;
        if slot[root] == u32::MAX {
            slot[root] = comps.len() as u32;
            comps.push((
                ComponentReport {
                    first_face: f,
                    faces: 0,
                    closed: true,
                    orientation: Orientation::Open,
                },
                SignedVolume::new(pos[t[0] as usize]),
            ));
        }
        let (c, v) = &mut comps[slot[root] as usize];
        c.faces += 1;
        c.closed &= !open_face[f];
        v.add(pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
    }
    let components: Vec<ComponentReport> = comps
        .into_iter()
        .map(|(mut c, v)| {
            if c.closed {
                c.orientation = v.orientation();
            }
            c
        })
        .collect();
    let count = |o: Orientation| components.iter().filter(|c| c.orientation == o).count();
    let report = TopologyReport {
        vertices,
        faces: nf,
        degenerate_faces: adj.degenerate_count(),
        edges,
        boundary_edges,
        nonmanifold_edges,
        orientation_conflicts,
        boundary_loops,
        nonmanifold_vertices,
        components: components.len(),
        euler_characteristic: vertices as i64 - edges as i64 + good_faces as i64,
        duplicate_faces: adj.duplicate_count(),
        inverted_components: count(Orientation::Inward),
        flat_components: count(Orientation::Flat),
        closed,
    };
    (report, components)
}

/// A value in [`TopologyReport::entries`].
///
/// ```
/// use shadow_volume::mesh::TopologyValue;
/// assert_eq!(TopologyValue::Signed(-2).to_string(), "-2");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TopologyValue {
    /// A count.
    Count(usize),
    /// A signed number (the Euler characteristic).
    Signed(i64),
    /// A flag.
    Bool(bool),
}

impl std::fmt::Display for TopologyValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Count(n) => write!(f, "{n}"),
            Self::Signed(n) => write!(f, "{n}"),
            Self::Bool(b) => write!(f, "{b}"),
        }
    }
}

/// Vertices whose corners fall into several sets joined through the
/// edges at the vertex, by the corner union-find: works on any mesh.
fn fan_sets_by_union(adj: &Adjacency) -> usize {
    let nv = adj.vertex_count();
    let nf = adj.face_count();
    // One set per face corner; corners of one vertex are joined through
    // the edges at that vertex.
    let mut corner_uf = UnionFind::new(3 * nf);
    for (e, &[u, _]) in adj.edges().iter().enumerate() {
        let fan = adj.edge_fan(e);
        let Some(&h0) = fan.first() else {
            continue;
        };
        let (c0u, c0v) = corners_of(adj, h0, u);
        for &h in &fan[1..] {
            let (cu, cv) = corners_of(adj, h, u);
            corner_uf.union(c0u, cu);
            corner_uf.union(c0v, cv);
        }
    }
    // Count the corner sets per vertex: a set's root is one of its
    // corners, so counting roots per vertex counts the sets.
    let mut sets_at = vec![0u32; nv];
    for (f, t) in adj.triangles().iter().enumerate() {
        if adj.is_degenerate(f) {
            continue;
        }
        for (i, &v) in t.iter().enumerate() {
            let c = (3 * f + i) as u32;
            if corner_uf.find(c) == c {
                sets_at[v as usize] += 1;
            }
        }
    }
    sets_at.iter().filter(|&&n| n > 1).count()
}

/// [`fan_sets_by_union`] for a mesh whose every edge has two faces in
/// opposite directions: the corners at a vertex then form cycles of the
/// rotation `h → twin(prev(h))` (half-edge `h` is the corner of its face
/// at its origin), and a vertex is non-manifold when it has more than one
/// cycle. One walk over the half-edges instead of two unions per edge.
/// `None` (use the union-find) if a half-edge lacks a twin.
fn fan_sets_by_walk(adj: &Adjacency) -> Option<usize> {
    let nv = adj.vertex_count();
    let origin = adj.triangles().as_flattened();
    let twin = adj.twins();
    let excluded = adj.degenerate_flags();
    let mut seen = vec![false; twin.len()];
    let mut sets_at = vec![0u8; nv];
    let mut nonmanifold = 0;
    for (h, &o) in origin.iter().enumerate() {
        if seen[h] || excluded[h / 3] {
            continue;
        }
        let sets = &mut sets_at[o as usize];
        if *sets == 1 {
            nonmanifold += 1;
        }
        *sets = sets.saturating_add(1);
        let start = h as u32;
        let mut g = start;
        // a permutation of the half-edges: back at `start` within 3F steps
        for _ in 0..twin.len() {
            *seen.get_mut(g as usize)? = true;
            g = *twin.get(Adjacency::prev(g) as usize)?;
            if g == start {
                break;
            }
        }
        if g != start {
            return None;
        }
    }
    Some(nonmanifold)
}

/// The corner ids of half-edge `h`'s face at the edge's smaller endpoint `u`
/// and at its other endpoint.
fn corners_of(adj: &Adjacency, h: u32, u: u32) -> (u32, u32) {
    let at_origin = h;
    let at_target = Adjacency::next(h);
    match adj.endpoints(h) {
        Some((o, _)) if o == u => (at_origin, at_target),
        _ => (at_target, at_origin),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;
    use glam::Vec3;

    #[test]
    fn walk_counts_a_vertex_where_closed_shapes_touch() {
        let mut m = shapes::cube(Vec3::ZERO, Vec3::ONE);
        m.append(&shapes::cube(Vec3::ONE, Vec3::splat(2.0)))
            .unwrap();
        let adj = Adjacency::new(&m);
        let (r, _) = analyse_with(&adj, true);
        assert_eq!(r.nonmanifold_vertices, 1);
        assert!(!r.closed);
        assert_eq!(analyse_with(&adj, true), analyse_with(&adj, false));
    }
}
