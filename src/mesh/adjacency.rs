//! Half-edge adjacency on welded vertices, with edge fans for non-manifold
//! edges.
//!
//! Layout follows the usual triangle half-edge scheme (as in parry's
//! `TopoMesh` and OpenMesh): half-edge `h = 3·f + i` runs from corner `i` of
//! face `f` to corner `(i + 1) % 3`, so `next`, `prev` and `face` are
//! arithmetic and need no storage. Every undirected edge `{u, v}` (`u < v`)
//! owns a *fan*: the list of half-edges of non-degenerate faces that run
//! along it, in either direction. A manifold edge has a fan of two and its
//! half-edges are each other's `twin`; a boundary edge has a fan of one; a
//! non-manifold edge has three or more. `twin` is [`NO_TWIN`] for anything
//! but an edge with exactly two faces, so code that walks twins never crosses
//! a non-manifold edge by accident, while the silhouette stage reads fans and
//! handles every edge with one rule.
//!
//! Construction is a counting sort of half-edges by their smaller endpoint
//! followed by a small sort of each bucket by the larger endpoint: linear
//! time, no hashing, and edge ids come out in `(u, v)` order, so the result
//! is deterministic. With `parallel`, a large mesh is sorted in vertex
//! ranges side by side and its arrays written in slices side by side
//! (the `buckets` submodule), with the same result, bit for bit.
//!
//! Degenerate faces (a repeated welded vertex, or exactly zero area by the
//! exact test in [`crate::predicates::is_zero_area`]) are excluded: their
//! half-edges have no edge and no twin.
//!
//! So are *duplicate* faces: a face on the same three welded vertices as an
//! earlier face, in the same winding (up to rotation), is the same surface,
//! so it counts once — the first copy stays, the later ones are excluded
//! like degenerate faces ([`Adjacency::is_degenerate`] is true for them,
//! and [`Adjacency::is_duplicate`] tells them apart). A face drawn twice
//! casts one shadow, and a closed mesh with a repeated face is still
//! closed. A copy in the opposite winding is kept: with it the face is
//! two-sided, a different surface (its edges become non-manifold, and the
//! robust scheme serves it); keeping it makes the result independent of
//! the face order.
//! Found by a counting sort of the faces by their smallest vertex and a
//! small sort of each bucket: linear time, like the edges.

use crate::mesh::weld::{weld_exact, Weld};
use crate::mesh::Mesh;

mod buckets;
mod build;
use build::{degenerate_faces, half_edges, mark_duplicates};
pub use build::{NO_EDGE, NO_TWIN};

/// Half-edge adjacency of a mesh after exact welding.
///
/// ```
/// use shadow_volume::{Adjacency, Mesh};
/// // two triangles sharing the diagonal of a unit square
/// let mesh = Mesh::from_slices(
///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
///     &[0, 1, 2, 0, 2, 3],
/// )?;
/// let adj = Adjacency::new(&mesh);
/// assert_eq!(adj.edge_count(), 5);
/// let diagonal = adj.find_edge(0, 2).unwrap();
/// assert_eq!(adj.edge_fan(diagonal).len(), 2);
/// # Ok::<(), shadow_volume::MeshError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct Adjacency {
    weld: Weld,
    triangles: Vec<[u32; 3]>,
    degenerate: Vec<bool>,
    degenerate_count: usize,
    duplicate: Vec<bool>,
    duplicate_count: usize,
    twin: Vec<u32>,
    edge_of: Vec<u32>,
    edges: Vec<[u32; 2]>,
    fan_offsets: Vec<u32>,
    fan: Vec<u32>,
}

impl Adjacency {
    /// Welds the mesh exactly and builds its adjacency.
    ///
    /// ```
    /// use shadow_volume::{Adjacency, Mesh};
    /// let adj = Adjacency::new(&Mesh::default());
    /// assert_eq!(adj.face_count(), 0);
    /// ```
    #[must_use]
    pub fn new(mesh: &Mesh) -> Self {
        Self::with_weld(mesh, weld_exact(mesh.positions()))
    }

    /// Builds adjacency using a weld computed by the caller (for example a
    /// [`crate::mesh::weld::weld_within`] tolerance weld).
    ///
    /// The weld must have been computed from `mesh.positions()`; indices it
    /// does not cover make their faces degenerate.
    ///
    /// ```
    /// use shadow_volume::{mesh::weld_within, Adjacency, Mesh};
    /// let mesh = Mesh::from_slices(&[[0.0; 3], [1.0, 0.0, 0.0], [1e-6, 0.0, 0.0]], &[0, 1, 2])?;
    /// let adj = Adjacency::with_weld(&mesh, weld_within(mesh.positions(), 1e-3).unwrap());
    /// assert_eq!(adj.degenerate_count(), 1);
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    #[must_use]
    pub fn with_weld(mesh: &Mesh, weld: Weld) -> Self {
        let triangles = weld.apply(mesh.triangles());
        Self::from_welded(weld, triangles)
    }

    /// Builds adjacency on triangles already written in welded ids (e.g.
    /// [`Weld::apply`] of a mesh's triangles, in any face order). Ids the
    /// weld does not cover make their faces degenerate.
    ///
    /// ```
    /// use shadow_volume::{mesh::weld_exact, Adjacency, Mesh};
    /// let m = Mesh::from_slices(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[0, 1, 2])?;
    /// let weld = weld_exact(m.positions());
    /// let tris = weld.apply(m.triangles());
    /// assert_eq!(Adjacency::from_welded(weld, tris).edge_count(), 3);
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    #[must_use]
    pub fn from_welded(weld: Weld, triangles: Vec<[u32; 3]>) -> Self {
        let parts = buckets::part_count(triangles.len());
        Self::from_welded_in_parts(weld, triangles, parts)
    }

    /// [`Adjacency::from_welded`] with the sorts cut into `parts` vertex
    /// ranges (see the `buckets` module; with `parallel` a large mesh uses
    /// one per worker; `parts` is clamped to `1..=64`). The result does
    /// not depend on `parts`: this is exposed, hidden, so that tests can
    /// check that on small meshes.
    #[doc(hidden)]
    #[must_use]
    pub fn from_welded_in_parts(weld: Weld, triangles: Vec<[u32; 3]>, parts: usize) -> Self {
        let nv = weld.positions.len();
        let mut degenerate = degenerate_faces(&weld.positions, &triangles);
        let degenerate_count = degenerate.iter().filter(|&&d| d).count();
        let parts = buckets::vertex_parts(nv, parts.clamp(1, 64));
        let duplicate = mark_duplicates(&triangles, &mut degenerate, nv, &parts);
        let duplicate_count = duplicate.iter().filter(|&&d| d).count();
        let h = half_edges(&triangles, &degenerate, nv, &parts);
        Self {
            weld,
            triangles,
            degenerate,
            degenerate_count,
            duplicate,
            duplicate_count,
            twin: h.twin,
            edge_of: h.edge_of,
            edges: h.edges,
            fan_offsets: h.fan_offsets,
            fan: h.fan,
        }
    }

    /// The weld the adjacency was built on (remap table and welded positions).
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// let adj = Adjacency::new(&Mesh::default());
    /// assert!(adj.weld().remap.is_empty());
    /// ```
    #[must_use]
    pub fn weld(&self) -> &Weld {
        &self.weld
    }

    /// Replaces the welded positions, keeping the topology (refit for a
    /// new pose; the caller has checked the length and finiteness).
    pub(crate) fn set_positions(&mut self, positions: &[glam::Vec3]) {
        self.weld.positions.copy_from_slice(positions);
    }

    /// Replaces the welded positions from one position per *input* vertex
    /// (through the weld's remap; of input vertices welded into one, the
    /// first wins).
    pub(crate) fn set_input_positions(&mut self, positions: &[glam::Vec3]) {
        self.set_input_positions_with(|i| positions.get(i).copied());
    }

    /// [`Adjacency::set_input_positions`] with input vertex `i` at
    /// `position(i)` (`None`: left as it was); the first input vertex of a
    /// welded one wins.
    pub(crate) fn set_input_positions_with(
        &mut self,
        position: impl Fn(usize) -> Option<glam::Vec3>,
    ) {
        let welded = &mut self.weld.positions;
        for (i, &w) in self.weld.remap.iter().enumerate().rev() {
            if let (Some(slot), Some(p)) = (welded.get_mut(w as usize), position(i)) {
                *slot = p;
            }
        }
    }

    /// Welded vertex positions.
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// assert!(Adjacency::new(&Mesh::default()).positions().is_empty());
    /// ```
    #[must_use]
    pub fn positions(&self) -> &[glam::Vec3] {
        &self.weld.positions
    }

    /// Triangles in welded ids, degenerate ones included, in input order.
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// assert!(Adjacency::new(&Mesh::default()).triangles().is_empty());
    /// ```
    #[must_use]
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Number of welded vertices (referenced or not).
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// assert_eq!(Adjacency::new(&Mesh::default()).vertex_count(), 0);
    /// ```
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.weld.positions.len()
    }

    /// Number of faces, degenerate ones included.
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// assert_eq!(Adjacency::new(&Mesh::default()).face_count(), 0);
    /// ```
    #[must_use]
    pub fn face_count(&self) -> usize {
        self.triangles.len()
    }

    /// Whether face `f` is excluded from the edges: degenerate (repeated
    /// welded vertex or zero area) or a duplicate of an earlier face (see
    /// [`Adjacency::is_duplicate`]). Out-of-range faces read as degenerate.
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// assert!(Adjacency::new(&Mesh::default()).is_degenerate(0));
    /// ```
    #[must_use]
    pub fn is_degenerate(&self, f: usize) -> bool {
        self.degenerate.get(f).copied().unwrap_or(true)
    }

    /// Per-face exclusion flags (degenerate or duplicate, as
    /// [`Adjacency::is_degenerate`]).
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// assert!(Adjacency::new(&Mesh::default()).degenerate_flags().is_empty());
    /// ```
    #[must_use]
    pub fn degenerate_flags(&self) -> &[bool] {
        &self.degenerate
    }

    /// Number of degenerate faces (duplicates not included).
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// assert_eq!(Adjacency::new(&Mesh::default()).degenerate_count(), 0);
    /// ```
    #[must_use]
    pub fn degenerate_count(&self) -> usize {
        self.degenerate_count
    }

    /// Whether face `f` repeats an earlier non-degenerate face on the same
    /// three welded vertices in the same winding (up to rotation):
    /// excluded, as one surface counts once.
    ///
    /// ```
    /// use shadow_volume::{Adjacency, Mesh};
    /// let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    /// let twice = Mesh::from_slices(&p, &[0, 1, 2, 1, 2, 0, 1, 0, 2])?;
    /// let adj = Adjacency::new(&twice);
    /// assert!(!adj.is_duplicate(0) && adj.is_duplicate(1));
    /// assert!(!adj.is_duplicate(2), "the reverse copy makes it two-sided");
    /// assert!(adj.is_degenerate(1), "excluded from the edges");
    /// assert_eq!((adj.duplicate_count(), adj.degenerate_count()), (1, 0));
    /// assert_eq!(adj.edge_fan(0).len(), 2, "the front and the back, not three");
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    #[must_use]
    pub fn is_duplicate(&self, f: usize) -> bool {
        self.duplicate.get(f).copied().unwrap_or(false)
    }

    /// Number of duplicate faces (see [`Adjacency::is_duplicate`]).
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// assert_eq!(Adjacency::new(&Mesh::default()).duplicate_count(), 0);
    /// ```
    #[must_use]
    pub fn duplicate_count(&self) -> usize {
        self.duplicate_count
    }

    /// Number of undirected edges of non-degenerate faces.
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// assert_eq!(Adjacency::new(&Mesh::default()).edge_count(), 0);
    /// ```
    #[must_use]
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// Edge endpoints `[u, v]` with `u < v`, indexed by edge id, sorted.
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// let m = Mesh::from_slices(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[2, 1, 0])?;
    /// assert_eq!(Adjacency::new(&m).edges(), &[[0, 1], [0, 2], [1, 2]]);
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    #[must_use]
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }

    /// Half-edges running along edge `e` (either direction), in increasing
    /// half-edge order. Empty for an out-of-range edge.
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// let m = Mesh::from_slices(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[0, 1, 2])?;
    /// let adj = Adjacency::new(&m);
    /// assert_eq!(adj.edge_fan(0), &[0]);
    /// assert!(adj.edge_fan(99).is_empty());
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    #[must_use]
    pub fn edge_fan(&self, e: usize) -> &[u32] {
        match (self.fan_offsets.get(e), self.fan_offsets.get(e + 1)) {
            (Some(&s), Some(&t)) => &self.fan[s as usize..t as usize],
            _ => &[],
        }
    }

    /// CSR offsets into [`Adjacency::fan`]: edge `e`'s fan is
    /// `fan()[fan_offsets()[e]..fan_offsets()[e + 1]]`.
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// assert_eq!(Adjacency::new(&Mesh::default()).fan_offsets(), &[0]);
    /// ```
    #[must_use]
    pub fn fan_offsets(&self) -> &[u32] {
        if self.fan_offsets.is_empty() {
            &[0]
        } else {
            &self.fan_offsets
        }
    }

    /// All fans concatenated (see [`Adjacency::fan_offsets`]).
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// assert!(Adjacency::new(&Mesh::default()).fan().is_empty());
    /// ```
    #[must_use]
    pub fn fan(&self) -> &[u32] {
        &self.fan
    }

    /// The edge with endpoints `a` and `b` (either order), if any.
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// let m = Mesh::from_slices(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[0, 1, 2])?;
    /// let adj = Adjacency::new(&m);
    /// assert_eq!(adj.find_edge(2, 1), Some(2));
    /// assert_eq!(adj.find_edge(0, 0), None);
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    #[must_use]
    pub fn find_edge(&self, a: u32, b: u32) -> Option<usize> {
        let key = [a.min(b), a.max(b)];
        self.edges.binary_search(&key).ok()
    }

    /// The twin of half-edge `h`: the other half-edge of a two-face edge,
    /// or [`NO_TWIN`] on a boundary, non-manifold or degenerate edge.
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh, mesh::NO_TWIN};
    /// let m = Mesh::from_slices(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[0, 1, 2])?;
    /// assert_eq!(Adjacency::new(&m).twin(0), NO_TWIN);
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    #[must_use]
    pub fn twin(&self, h: u32) -> u32 {
        self.twin.get(h as usize).copied().unwrap_or(NO_TWIN)
    }

    /// Per-half-edge twins (see [`Adjacency::twin`]).
    pub(crate) fn twins(&self) -> &[u32] {
        &self.twin
    }

    /// The undirected edge of half-edge `h`, or [`NO_EDGE`].
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// let m = Mesh::from_slices(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[0, 1, 2])?;
    /// assert_eq!(Adjacency::new(&m).edge(1), 2); // 1 -> 2
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    #[must_use]
    pub fn edge(&self, h: u32) -> u32 {
        self.edge_of.get(h as usize).copied().unwrap_or(NO_EDGE)
    }

    /// Per-half-edge edge ids (see [`Adjacency::edge`]).
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// assert!(Adjacency::new(&Mesh::default()).half_edge_edges().is_empty());
    /// ```
    #[must_use]
    pub fn half_edge_edges(&self) -> &[u32] {
        &self.edge_of
    }

    /// The next half-edge around the same face.
    ///
    /// ```
    /// # use shadow_volume::Adjacency;
    /// assert_eq!(Adjacency::next(5), 3);
    /// ```
    #[must_use]
    pub fn next(h: u32) -> u32 {
        if h % 3 == 2 {
            h - 2
        } else {
            h + 1
        }
    }

    /// The previous half-edge around the same face.
    ///
    /// ```
    /// # use shadow_volume::Adjacency;
    /// assert_eq!(Adjacency::prev(3), 5);
    /// ```
    #[must_use]
    pub fn prev(h: u32) -> u32 {
        if h.is_multiple_of(3) {
            h + 2
        } else {
            h - 1
        }
    }

    /// The face of half-edge `h`.
    ///
    /// ```
    /// # use shadow_volume::Adjacency;
    /// assert_eq!(Adjacency::face(7), 2);
    /// ```
    #[must_use]
    pub fn face(h: u32) -> u32 {
        h / 3
    }

    /// Origin and target welded vertex of half-edge `h`
    /// (`None` if out of range).
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh};
    /// let m = Mesh::from_slices(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[0, 1, 2])?;
    /// assert_eq!(Adjacency::new(&m).endpoints(2), Some((2, 0)));
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    #[must_use]
    pub fn endpoints(&self, h: u32) -> Option<(u32, u32)> {
        let t = self.triangles.get(h as usize / 3)?;
        let i = h as usize % 3;
        Some((t[i], t[(i + 1) % 3]))
    }
}
