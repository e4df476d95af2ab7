//! Opt-in mesh repair, every change counted: weld, drop degenerate and
//! duplicate faces, orient each component consistently and then outward,
//! fill holes (feature `repair`, with spade's constrained Delaunay
//! triangulation).
//!
//! The stage follows the usual soup-to-solid pipeline of libigl and CGAL
//! (`orient_polygon_soup`, `orient_to_bound_a_volume`,
//! `triangulate_hole`):
//!
//! 1. **Weld** exactly or within a distance (`weld`).
//! 2. **Remove** faces with a repeated welded vertex or exactly zero area,
//!    and faces on the same three vertices as an earlier one (either
//!    winding): one surface counts once.
//! 3. **Orient consistently** (`orient`): a breadth-first search over the
//!    manifold edges flips each face whose neighbour traverses their shared
//!    edge the same way. A component where the search meets itself with
//!    the opposite orientation (a Möbius strip) is not orientable: it is
//!    counted and left as it was — the robust scheme serves it.
//! 4. **Fill holes** (`holes`, feature `repair`): each boundary loop is
//!    projected onto its best-fit plane (Newell's normal) and triangulated
//!    with spade's constrained Delaunay triangulation, keeping the
//!    triangles inside the loop. Loops that touch themselves or are not
//!    simple in projection are counted and left open.
//! 5. **Outward**: every closed component whose signed volume is certainly
//!    negative (`orientation`) is flipped whole.
//!
//! Every step is linear or `n log n` in the mesh size. The result's
//! [`TopologyReport`] says whether the cheaper closed scheme now serves
//! it.

pub(crate) mod holes;
pub(crate) mod orient;

pub use self::holes::{boundary_loops, Loops};
#[cfg(feature = "repair")]
pub use self::holes::{fill_holes, MAX_HOLE_EDGES, MAX_HOLE_EDGES_TOTAL};
pub use self::orient::{orient_consistently, Oriented};

use glam::Vec3;

use crate::mesh::orientation::{Orientation, SignedVolume};
use crate::mesh::weld::{weld_exact, weld_within, UnionFind, WeldError};
use crate::mesh::{Adjacency, Mesh, TopologyReport};
use crate::predicates::is_zero_area;

/// How [`repair`] welds and what it may change.
/// `#[non_exhaustive]`: start from [`RepairOptions::DEFAULT`].
///
/// ```
/// use shadow_volume::repair::RepairOptions;
/// let o = RepairOptions::DEFAULT.with_weld_distance(1e-4);
/// assert_eq!(o.weld_distance, 1e-4);
/// assert!(o.fill_holes);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct RepairOptions {
    /// Weld vertices closer than this (0: exact weld, bit-identical
    /// positions only).
    pub weld_distance: f32,
    /// Fill holes (needs the `repair` feature; without it, holes are
    /// counted as left open).
    pub fill_holes: bool,
}

impl RepairOptions {
    /// Exact weld, holes filled.
    pub const DEFAULT: Self = Self {
        weld_distance: 0.0,
        fill_holes: true,
    };

    /// Sets the weld distance.
    ///
    /// See [`RepairOptions`] for an example.
    #[must_use]
    pub const fn with_weld_distance(mut self, distance: f32) -> Self {
        self.weld_distance = distance;
        self
    }

    /// Sets whether holes are filled.
    ///
    /// ```
    /// use shadow_volume::repair::RepairOptions;
    /// assert!(!RepairOptions::DEFAULT.with_fill_holes(false).fill_holes);
    /// ```
    #[must_use]
    pub const fn with_fill_holes(mut self, fill: bool) -> Self {
        self.fill_holes = fill;
        self
    }
}

impl Default for RepairOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why [`repair`] could not run.
///
/// ```
/// use shadow_volume::repair::{repair, RepairError, RepairOptions};
/// let err = repair(&shadow_volume::Mesh::default(), &RepairOptions::DEFAULT.with_weld_distance(-1.0));
/// assert!(matches!(err, Err(RepairError::Weld(_))));
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RepairError {
    /// A weld distance that is negative or not finite.
    #[error(transparent)]
    Weld(#[from] WeldError),
    /// The repaired buffers are not a valid mesh (cannot happen for a
    /// valid input; kept so that no path panics).
    #[error(transparent)]
    Mesh(#[from] crate::mesh::MeshError),
    /// Every one of the input's `faces` collapsed (a weld of
    /// `weld_distance` joined their corners, or they have zero area):
    /// nothing would be left to cast a shadow.
    #[error("the repair leaves no triangles: all {faces} faces collapse (weld distance {weld_distance}); use a smaller --weld distance")]
    NothingLeft {
        /// The input's faces.
        faces: usize,
        /// The weld distance asked for.
        weld_distance: f32,
    },
}

/// What [`repair`] changed, per kind, and the topology it left.
///
/// See [`repair`] for an example.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub struct RepairReport {
    /// Input vertices merged into another by the weld.
    pub vertices_merged: usize,
    /// Faces removed for a repeated welded vertex or zero area.
    pub degenerate_faces_removed: usize,
    /// Faces removed as repeats of an earlier face.
    pub duplicate_faces_removed: usize,
    /// Faces flipped to agree with their component's orientation.
    pub faces_flipped: usize,
    /// Components that are not orientable (left as they were).
    pub non_orientable_components: usize,
    /// Holes filled.
    pub holes_filled: usize,
    /// Triangles added by hole filling.
    pub triangles_added: usize,
    /// Boundary loops left open: not simple (in projection or in 3D), or
    /// hole filling off; loops through a vertex with several boundary
    /// edges are counted as an upper bound (`Loops::ambiguous`).
    pub holes_left_open: usize,
    /// Closed components turned outward (every face flipped).
    pub components_turned_outward: usize,
    /// The topology of the result.
    pub topology: TopologyReport,
}

impl RepairReport {
    /// Whether anything changed.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, repair::{repair, RepairOptions}};
    /// let (_, r) = repair(&shapes::cube(Vec3::ZERO, Vec3::ONE), &RepairOptions::DEFAULT)?;
    /// assert!(!r.changed());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[must_use]
    pub fn changed(&self) -> bool {
        self.entries()[..7].iter().any(|&(_, n)| n > 0)
    }

    /// The change counts as `(name, count)` pairs (the CLI's JSON keys).
    ///
    /// ```
    /// use shadow_volume::repair::RepairReport;
    /// assert_eq!(RepairReport::default().entries()[0].0, "vertices_merged");
    /// ```
    #[must_use]
    pub fn entries(&self) -> [(&'static str, usize); 9] {
        [
            ("vertices_merged", self.vertices_merged),
            ("degenerate_faces_removed", self.degenerate_faces_removed),
            ("duplicate_faces_removed", self.duplicate_faces_removed),
            ("faces_flipped", self.faces_flipped),
            ("holes_filled", self.holes_filled),
            ("triangles_added", self.triangles_added),
            ("components_turned_outward", self.components_turned_outward),
            ("non_orientable_components", self.non_orientable_components),
            ("holes_left_open", self.holes_left_open),
        ]
    }
}

/// Repairs `mesh` as the module docs describe; returns the repaired mesh
/// (welded vertices, unreferenced ones dropped) and what changed.
///
/// # Errors
///
/// [`RepairError::Weld`] for a weld distance that is negative or not
/// finite.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Mesh, TopologyReport};
/// use shadow_volume::repair::{repair, RepairOptions};
/// // a cube with one face flipped and one triangle missing
/// let cube = shapes::cube(Vec3::ZERO, Vec3::ONE);
/// let mut t = cube.triangles().to_vec();
/// t[0] = [t[0][0], t[0][2], t[0][1]];
/// t.pop();
/// let broken = Mesh::from_triangles(cube.positions(), &t)?;
/// assert!(!TopologyReport::of(&broken).closed);
/// let (fixed, report) = repair(&broken, &RepairOptions::DEFAULT)?;
/// assert_eq!((report.faces_flipped, report.holes_filled, report.triangles_added), (1, 1, 1));
/// assert!(report.topology.closed_outward());
/// assert_eq!(TopologyReport::of(&fixed), report.topology);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn repair(mesh: &Mesh, options: &RepairOptions) -> Result<(Mesh, RepairReport), RepairError> {
    let mut report = RepairReport::default();
    let weld = if options.weld_distance == 0.0 {
        weld_exact(mesh.positions())
    } else {
        weld_within(mesh.positions(), options.weld_distance)?
    };
    let positions = weld.positions.clone();
    let mut triangles = weld.apply(mesh.triangles());
    let before = triangles.len();
    triangles.retain(|t| {
        t[0] != t[1]
            && t[1] != t[2]
            && t[2] != t[0]
            && !is_zero_area(
                positions[t[0] as usize],
                positions[t[1] as usize],
                positions[t[2] as usize],
            )
    });
    report.degenerate_faces_removed = before - triangles.len();
    if triangles.is_empty() && before > 0 {
        return Err(RepairError::NothingLeft {
            faces: before,
            weld_distance: options.weld_distance,
        });
    }
    report.duplicate_faces_removed = remove_duplicates(&mut triangles);

    let adj = adjacency(&positions, &triangles)?;
    let oriented = orient::orient_consistently(&adj, &mut triangles);
    report.faces_flipped = oriented.faces_flipped;
    report.non_orientable_components = oriented.non_orientable_components;

    let adj = adjacency(&positions, &triangles)?;
    let loops = holes::boundary_loops(&adj);
    let patches = if options.fill_holes {
        fill(&positions, &loops, &mut triangles)
    } else {
        Vec::new()
    };
    let adj = adjacency(&positions, &triangles)?;
    let (component, orientation) = orientations(&adj);
    // A patch that closes a component into zero volume (an open sheet's
    // own outline: a pillow of two coincident layers) is no repair.
    let flat =
        |r: &std::ops::Range<usize>| orientation[component[r.start] as usize] == Orientation::Flat;
    let kept: Vec<_> = patches.iter().filter(|r| !flat(r)).cloned().collect();
    if kept.len() != patches.len() {
        let mut keep = vec![true; triangles.len()];
        for r in patches.iter().filter(|r| flat(r)) {
            keep[r.clone()].iter_mut().for_each(|k| *k = false);
        }
        let mut f = 0;
        triangles.retain(|_| {
            f += 1;
            keep[f - 1]
        });
    }
    report.holes_filled = kept.len();
    report.triangles_added = kept.iter().map(|r| r.len()).sum();
    report.holes_left_open = loops.len() - kept.len() + loops.ambiguous;

    let adj = adjacency(&positions, &triangles)?;
    report.components_turned_outward = turn_outward(&adj, &mut triangles);
    let (positions, triangles) = compact(&positions, &triangles);
    let repaired = Mesh::new(positions, triangles)?;
    report.vertices_merged = mesh.positions().len() - weld.positions.len();
    report.topology = TopologyReport::of(&repaired);
    Ok((repaired, report))
}

type Patches = Vec<std::ops::Range<usize>>;

#[cfg(feature = "repair")]
fn fill(positions: &[Vec3], loops: &holes::Loops, triangles: &mut Vec<[u32; 3]>) -> Patches {
    holes::fill_holes(positions, loops, triangles)
}

/// Without spade no hole is filled.
#[cfg(not(feature = "repair"))]
fn fill(_: &[Vec3], _: &holes::Loops, _: &mut Vec<[u32; 3]>) -> Patches {
    Vec::new()
}

/// Adjacency of already welded triangles (the exact weld is then the
/// identity on the referenced positions).
fn adjacency(positions: &[Vec3], triangles: &[[u32; 3]]) -> Result<Adjacency, RepairError> {
    Ok(Adjacency::new(&Mesh::new(
        positions.to_vec(),
        triangles.to_vec(),
    )?))
}

/// Drops faces on the same vertex set as an earlier one; returns how many.
fn remove_duplicates(triangles: &mut Vec<[u32; 3]>) -> usize {
    let mut keyed: Vec<([u32; 3], u32)> = triangles
        .iter()
        .enumerate()
        .map(|(f, t)| {
            let mut k = *t;
            k.sort_unstable();
            (k, f as u32)
        })
        .collect();
    keyed.sort_unstable();
    let mut drop = vec![false; triangles.len()];
    for w in keyed.windows(2) {
        if w[0].0 == w[1].0 {
            drop[w[1].1 as usize] = true;
        }
    }
    let mut f = 0;
    let before = triangles.len();
    triangles.retain(|_| {
        f += 1;
        !drop[f - 1]
    });
    before - triangles.len()
}

/// Each face's component (connected through any shared edge) and each
/// component's orientation ([`Orientation::Open`] unless every edge of it
/// has two faces traversing it in opposite directions), indexed by the
/// component's root face.
fn orientations(adj: &Adjacency) -> (Vec<u32>, Vec<Orientation>) {
    let nf = adj.face_count();
    let mut uf = UnionFind::new(nf);
    let mut open = vec![false; nf];
    for e in 0..adj.edge_count() {
        let fan = adj.edge_fan(e);
        for &h in &fan[1..] {
            uf.union(Adjacency::face(fan[0]), Adjacency::face(h));
        }
        if fan.len() != 2 || adj.endpoints(fan[0]) == adj.endpoints(fan[1]) {
            open[Adjacency::face(fan[0]) as usize] = true;
        }
    }
    let pos = adj.positions();
    let mut volume: Vec<Option<(SignedVolume, bool)>> = vec![None; nf];
    let tris = adj.triangles();
    let mut component = Vec::with_capacity(nf);
    for (f, t) in tris.iter().enumerate() {
        let root = uf.find(f as u32);
        component.push(root);
        let (v, closed) =
            volume[root as usize].get_or_insert((SignedVolume::new(pos[t[0] as usize]), true));
        v.add(pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
        *closed &= !open[f];
    }
    let orientation = volume
        .iter()
        .map(|v| match v {
            Some((v, true)) => v.orientation(),
            _ => Orientation::Open,
        })
        .collect();
    (component, orientation)
}

/// Flips every closed component with a certainly negative signed volume;
/// returns how many.
fn turn_outward(adj: &Adjacency, triangles: &mut [[u32; 3]]) -> usize {
    let (component, orientation) = orientations(adj);
    for (f, t) in triangles.iter_mut().enumerate() {
        if orientation[component[f] as usize] == Orientation::Inward {
            t.swap(1, 2);
        }
    }
    orientation
        .iter()
        .filter(|&&o| o == Orientation::Inward)
        .count()
}

/// Drops unreferenced positions and renumbers.
fn compact(positions: &[Vec3], triangles: &[[u32; 3]]) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut id = vec![u32::MAX; positions.len()];
    let mut out = Vec::new();
    let tris = triangles
        .iter()
        .map(|t| {
            t.map(|v| {
                if id[v as usize] == u32::MAX {
                    id[v as usize] = out.len() as u32;
                    out.push(positions[v as usize]);
                }
                id[v as usize]
            })
        })
        .collect();
    (out, tris)
}
