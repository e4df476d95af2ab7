//! The caster: a mesh prepared once for any number of lights and poses —
//! weld, face clusters, adjacency, face planes, packed edge fans, topology
//! report — and refitted per pose for animation.
//!
//! Refitting follows the usual split of skinned-mesh pipelines (Doom 3's
//! `R_CreateShadowVolume` runs on skinned positions over precomputed
//! silhouette edges; NVIDIA's "Fast, practical and robust shadows", Everitt
//! and Kilgard 2002, keep the connectivity and re-project per frame): what
//! depends only on connectivity — the weld's remap, the half-edges, the
//! edge fans, the cluster ranges — is built once for the bind pose; what
//! depends on positions — face planes with their error bounds, the bounds
//! of the clusters' planes, the caster's bounds — is recomputed by
//! [`Caster::set_positions`].

use glam::Vec3;

use crate::mesh::strided::StridedPositions;
use crate::mesh::weld::{weld_exact, Weld};
use crate::mesh::{Adjacency, Mesh, TopologyReport, NO_INDEX};
use crate::split::join;
use crate::split::map_slice;
use crate::vocabulary::Scheme;
use crate::volume::per_mesh::cluster_order::cluster_order;
use crate::volume::per_mesh::clusters::Clusters;
use crate::volume::per_mesh::fans::EdgeFaces;
use crate::volume::per_mesh::planes::FacePlanes;

/// Why a pose cannot be applied (see [`Caster::set_positions`]).
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Caster, volume::PoseError};
/// let mut c = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
/// assert_eq!(
///     c.set_positions(&[Vec3::ZERO; 3]),
///     Err(PoseError::WrongLength { expected: 8, found: 3 })
/// );
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PoseError {
    /// The pose has a different number of vertices than the bind pose.
    #[error("the pose has {found} vertices, the caster's mesh {expected}")]
    WrongLength {
        /// Vertices the caster expects.
        expected: usize,
        /// Vertices given.
        found: usize,
    },
    /// A coordinate of this vertex is NaN or infinite.
    #[error("vertex {vertex} of the pose has a non-finite coordinate")]
    NonFinite {
        /// Index into the given positions.
        vertex: usize,
    },
}

/// A mesh prepared for volume building: adjacency, face planes, packed edge
/// fans, face clusters and topology report, all computed once, and
/// refitted per pose with [`Caster::set_positions`].
///
/// The caster stores its faces **in cluster order** (see
/// `volume/per_mesh/clusters.rs`): face `i` of [`Caster::adjacency`] (and of
/// [`crate::VolumeBuilder::facing`]) is input face
/// [`Caster::face_order`]`[i]`.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Caster};
/// let c = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 16, 8));
/// assert!(c.report().closed);
/// ```
#[derive(Debug, Clone, Default)]
pub struct Caster {
    pub(crate) adjacency: Adjacency,
    pub(crate) planes: FacePlanes,
    pub(crate) fans: EdgeFaces,
    pub(crate) clusters: Clusters,
    report: TopologyReport,
    face_order: Vec<u32>,
    bounds: Option<(Vec3, Vec3)>,
}

impl Caster {
    /// Welds exactly and prepares `mesh`.
    ///
    /// ```
    /// # use shadow_volume::{Caster, Mesh};
    /// assert_eq!(Caster::new(&Mesh::default()).adjacency().face_count(), 0);
    /// ```
    #[must_use]
    pub fn new(mesh: &Mesh) -> Self {
        let weld_and_apply = || {
            let weld = weld_exact(mesh.positions());
            let triangles = weld.apply(mesh.triangles());
            (weld, triangles)
        };
        // The face order of the input is that of the welded mesh (see
        // `cluster_order`), so it is computed beside the weld.
        let order = || cluster_order(mesh.positions(), mesh.triangles());
        let ((weld, triangles), (face_order, offsets)) = join(weld_and_apply, order);
        Self::from_ordered(weld, triangles, face_order, offsets)
    }

    /// Prepares already built adjacency (e.g. after a tolerance weld). Its
    /// faces are put in cluster order, which rebuilds the half-edges.
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Caster, Mesh};
    /// let c = Caster::from_adjacency(Adjacency::new(&Mesh::default()));
    /// assert!(c.report().closed);
    /// ```
    #[must_use]
    pub fn from_adjacency(adjacency: Adjacency) -> Self {
        let triangles = adjacency.triangles().to_vec();
        let (face_order, offsets) = cluster_order(adjacency.positions(), &triangles);
        Self::from_ordered(adjacency.weld().clone(), triangles, face_order, offsets)
    }

    /// The caster of welded `triangles` put in the cluster order
    /// `face_order` (clusters `offsets`).
    fn from_ordered(
        weld: Weld,
        triangles: Vec<[u32; 3]>,
        face_order: Vec<u32>,
        offsets: Vec<u32>,
    ) -> Self {
        let ordered = map_slice(&face_order, |&f| {
            triangles.get(f as usize).copied().unwrap_or([NO_INDEX; 3])
        });
        drop(triangles);
        let adjacency = Adjacency::from_welded(weld, ordered);
        let (planes, clusters, fans, report) = prepare(&adjacency, offsets);
        let mut caster = Self {
            adjacency,
            planes,
            fans,
            clusters,
            report,
            face_order,
            bounds: None,
        };
        caster.bounds = caster.compute_bounds();
        caster
    }

    /// Applies a new pose: `positions` has one entry per vertex of the mesh
    /// the caster was built from (the same vertex array, e.g. skinned).
    /// Keeps the topology of the bind pose — weld remap, half-edges, edge
    /// fans, clusters — and recomputes what depends on positions: face
    /// planes and their error bounds, the clusters' plane bounds and
    /// [`Caster::bounds`]. Costs a fraction of [`Caster::new`] and
    /// allocates nothing.
    ///
    /// Input vertices that the bind pose welded into one take the position
    /// of the first of them. What a pose may do:
    /// - A face whose area becomes exactly zero (its vertices collinear or
    ///   coincident) faces every light with
    ///   [`Facing::InPlane`](crate::Facing::InPlane) in every precision, and
    ///   contributes nothing, as a degenerate face of the bind pose does.
    /// - Vertices that were apart and now coincide stay distinct: the
    ///   topology is the bind pose's (no re-weld), so edges between them
    ///   remain edges. Volumes stay closed (each side quad and cap
    ///   triangle still pairs up with its neighbours by vertex id).
    /// - Faces degenerate in the bind pose stay out of the topology even if
    ///   the pose gives them area (they are never lit).
    ///
    /// On error nothing changes.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, watertight, Caster, Light, VolumeBuilder, VolumeOptions};
    /// let mesh = shapes::torus(Vec3::ZERO, 2.0, 0.5, 24, 12);
    /// let mut caster = Caster::new(&mesh);
    /// let bent: Vec<Vec3> = mesh.positions().iter().map(|p| *p + Vec3::Z * (0.2 * p.x * p.x)).collect();
    /// caster.set_positions(&bent)?;
    /// let v = VolumeBuilder::new().build_buffers(&caster, Light::point(Vec3::new(1.0, 2.0, 6.0))?, &VolumeOptions::DEFAULT)?;
    /// assert!(watertight::check_closed(&v.positions, &v.indices).is_watertight());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn set_positions(&mut self, positions: &[Vec3]) -> Result<(), PoseError> {
        let expected = self.adjacency.weld().remap.len();
        check_pose(positions, expected)?;
        self.adjacency.set_input_positions(positions);
        self.refit();
        Ok(())
    }

    /// [`Caster::set_positions`] read in place from an interleaved vertex
    /// buffer (an engine's own, e.g. after CPU skinning): no `Vec<Vec3>`
    /// gathered first.
    ///
    /// # Errors
    ///
    /// As [`Caster::set_positions`]; on error nothing changes.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::{shapes, StridedPositions}, Caster};
    /// let mesh = shapes::cube(Vec3::ZERO, Vec3::ONE);
    /// let mut caster = Caster::new(&mesh);
    /// // the engine's vertices: position, then a 4-byte colour
    /// let bytes: Vec<u8> = mesh.positions().iter()
    ///     .flat_map(|p| (*p * 3.0).to_array().into_iter().flat_map(f32::to_le_bytes).chain([0; 4]))
    ///     .collect();
    /// caster.set_strided_positions(StridedPositions::new(&bytes, 16, 0)?)?;
    /// assert_eq!(caster.bounds(), Some((Vec3::ZERO, Vec3::splat(3.0))));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn set_strided_positions(
        &mut self,
        positions: StridedPositions<'_>,
    ) -> Result<(), PoseError> {
        let expected = self.adjacency.weld().remap.len();
        if positions.len() != expected {
            return Err(PoseError::WrongLength {
                expected,
                found: positions.len(),
            });
        }
        if let Some(vertex) = positions.iter().position(|p| !p.is_finite()) {
            return Err(PoseError::NonFinite { vertex });
        }
        self.adjacency
            .set_input_positions_with(|i| positions.get(i));
        self.refit();
        Ok(())
    }

    /// [`Caster::set_positions`] with one position per *welded* vertex (in
    /// the ids of [`Caster::adjacency`]).
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster};
    /// let mut c = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    /// let moved: Vec<Vec3> = c.adjacency().positions().iter().map(|p| *p * 2.0).collect();
    /// c.set_welded_positions(&moved)?;
    /// assert_eq!(c.bounds(), Some((Vec3::ZERO, Vec3::splat(2.0))));
    /// # Ok::<(), shadow_volume::volume::PoseError>(())
    /// ```
    pub fn set_welded_positions(&mut self, positions: &[Vec3]) -> Result<(), PoseError> {
        check_pose(positions, self.adjacency.vertex_count())?;
        self.adjacency.set_positions(positions);
        self.refit();
        Ok(())
    }

    fn refit(&mut self) {
        self.clusters
            .refit_with_planes(&self.adjacency, &mut self.planes);
        self.bounds = self.compute_bounds();
    }

    /// The adjacency (welded positions and triangles, faces in cluster
    /// order).
    ///
    /// ```
    /// # use shadow_volume::{Caster, Mesh};
    /// assert_eq!(Caster::new(&Mesh::default()).adjacency().edge_count(), 0);
    /// ```
    #[must_use]
    pub fn adjacency(&self) -> &Adjacency {
        &self.adjacency
    }

    /// The input face of each caster face: face `i` of
    /// [`Caster::adjacency`] is face `face_order()[i]` of the mesh.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster};
    /// let mesh = shapes::cube(Vec3::ZERO, Vec3::ONE);
    /// let c = Caster::new(&mesh);
    /// let mut order = c.face_order().to_vec();
    /// order.sort();
    /// assert_eq!(order, (0..12).collect::<Vec<u32>>());
    /// ```
    #[must_use]
    pub fn face_order(&self) -> &[u32] {
        &self.face_order
    }

    /// The face clusters.
    ///
    /// ```
    /// # use shadow_volume::{Caster, Mesh};
    /// assert!(Caster::new(&Mesh::default()).clusters().is_empty());
    /// ```
    #[must_use]
    pub fn clusters(&self) -> &Clusters {
        &self.clusters
    }

    /// The topology report.
    ///
    /// ```
    /// # use shadow_volume::{Caster, Mesh};
    /// assert_eq!(Caster::new(&Mesh::default()).report().faces, 0);
    /// ```
    #[must_use]
    pub fn report(&self) -> &TopologyReport {
        &self.report
    }

    /// The precomputed face planes (of the current pose).
    ///
    /// ```
    /// # use shadow_volume::{Caster, Mesh};
    /// assert!(Caster::new(&Mesh::default()).planes().is_empty());
    /// ```
    #[must_use]
    pub fn planes(&self) -> &FacePlanes {
        &self.planes
    }

    /// The packed edge fans the silhouette pass reads.
    ///
    /// ```
    /// # use shadow_volume::{Caster, Mesh};
    /// assert_eq!(Caster::new(&Mesh::default()).edge_faces().edge_count(), 0);
    /// ```
    #[must_use]
    pub fn edge_faces(&self) -> &EdgeFaces {
        &self.fans
    }

    /// `scheme` with `Auto` resolved by the topology report: `Closed` for a
    /// closed mesh whose every component faces out
    /// ([`TopologyReport::closed_outward`], decided on the bind pose),
    /// else `Robust` — an open or non-manifold mesh, one turned inside
    /// out, a cavity wall, a zero-volume pillow. Per light,
    /// [`VolumeBuilder::build`](crate::VolumeBuilder::build) also
    /// turns `Auto` to `Robust` when a point light lies on the surface.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster, Mesh, Scheme};
    /// let open = Caster::new(&shapes::grid(Vec3::ZERO, Vec3::X, Vec3::Y, 2, 2));
    /// assert_eq!(open.resolve(Scheme::Auto), Scheme::Robust);
    /// let cube = shapes::cube(Vec3::ZERO, Vec3::ONE);
    /// assert_eq!(Caster::new(&cube).resolve(Scheme::Auto), Scheme::Closed);
    /// let flipped: Vec<[u32; 3]> = cube.triangles().iter().map(|t| [t[0], t[2], t[1]]).collect();
    /// let inside_out = Caster::new(&Mesh::from_triangles(cube.positions(), &flipped)?);
    /// assert_eq!(inside_out.resolve(Scheme::Auto), Scheme::Robust);
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    #[must_use]
    pub fn resolve(&self, scheme: Scheme) -> Scheme {
        match scheme {
            Scheme::Auto if self.report.closed_outward() => Scheme::Closed,
            Scheme::Auto => Scheme::Robust,
            s => s,
        }
    }

    /// Axis-aligned bounds of the welded vertices used by non-degenerate
    /// faces (of the current pose), or `None` when there are none.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster};
    /// let c = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    /// assert_eq!(c.bounds(), Some((Vec3::ZERO, Vec3::ONE)));
    /// ```
    #[must_use]
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        self.bounds
    }

    fn compute_bounds(&self) -> Option<(Vec3, Vec3)> {
        if let Some(b) = self.clusters.face_box(self.adjacency.face_count()) {
            return b;
        }
        let pos = self.adjacency.positions();
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        let mut any = false;
        for (f, t) in self.adjacency.triangles().iter().enumerate() {
            if self.planes.is_degenerate(f) {
                continue;
            }
            any = true;
            for &i in t {
                let p = pos[i as usize];
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        any.then_some((lo, hi))
    }
}

/// The three stages that read only the adjacency: face planes with the
/// clusters' bounds, the packed edge fans, the topology report — side by
/// side with `parallel` (each computed exactly as on one core).
fn prepare(
    adj: &Adjacency,
    offsets: Vec<u32>,
) -> (FacePlanes, Clusters, EdgeFaces, TopologyReport) {
    let refit = |offsets: Vec<u32>| {
        let mut planes = FacePlanes::default();
        let mut clusters = Clusters::with_offsets(offsets);
        clusters.refit_with_planes(adj, &mut planes);
        (planes, clusters)
    };
    // The report (the longest, and sequential) on this worker; the fans
    // and then the planes (split in chunks, which this worker joins when
    // the report is done) on the other.
    let (report, (fans, (planes, clusters))) = join(
        || TopologyReport::from_adjacency(adj),
        move || (EdgeFaces::with_clusters(adj, &offsets), refit(offsets)),
    );
    (planes, clusters, fans, report)
}

fn check_pose(positions: &[Vec3], expected: usize) -> Result<(), PoseError> {
    if positions.len() != expected {
        return Err(PoseError::WrongLength {
            expected,
            found: positions.len(),
        });
    }
    match positions.iter().position(|p| !p.is_finite()) {
        Some(vertex) => Err(PoseError::NonFinite { vertex }),
        None => Ok(()),
    }
}
