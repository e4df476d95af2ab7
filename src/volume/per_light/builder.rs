//! The builder: a mesh prepared once ([`Caster`]), then per light facing →
//! silhouette → sides → caps, written into a sink ([`VolumeBuilder`]).
//!
//! Conventions (Everitt and Kilgard 2002; Doom 3's layout): the volume is
//! a closed, outward-facing surface with counter-clockwise front faces;
//! vertices at infinity have `w = 0`. Parts are emitted in the order sides,
//! light cap, dark cap, so one index buffer can be drawn in part — sides
//! only for z-pass.

use crate::light::Light;
use crate::predicates::coplanar_point_in_triangle;
use crate::vocabulary::Facing;
use crate::vocabulary::{Caps, ClusterState, Precision, Scheme};
use crate::volume::per_light::caps::{write_caps, CapFaces, CapScratch};
use crate::volume::per_light::cluster_facing::cluster_facing;
use crate::volume::per_light::extrude::{emit_sides, VertexPairs};
use crate::volume::per_light::facing::{compute_facing, FacingKernel};
use crate::volume::per_light::silhouette::{
    find_silhouette, find_silhouette_clustered, SilhouetteEdge,
};
use crate::volume::per_light::sink::{VolumeBuffers, VolumeError, VolumeSink};
use crate::volume::per_mesh::caster::Caster;

/// Options of a build. `#[non_exhaustive]`: start from
/// [`VolumeOptions::DEFAULT`] and use the `with_*` setters.
///
/// ```
/// use shadow_volume::{Precision, Scheme, VolumeOptions};
/// let o = VolumeOptions::DEFAULT.with_precision(Precision::Fast).with_scheme(Scheme::Robust);
/// assert_eq!(o.precision, Precision::Fast);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub struct VolumeOptions {
    /// How facing is evaluated (default: exact).
    pub precision: Precision,
    /// Which faces contribute (default: auto).
    pub scheme: Scheme,
    /// Which caps to build (default: both).
    pub caps: Caps,
    /// How faces are visited (default: by clusters).
    pub scan: Scan,
}

/// How the facing and silhouette passes visit the mesh. Both give the same
/// output, bit for bit; [`Scan::Clusters`] reads a fraction of the mesh
/// where one test decides a whole cluster (see `clusters`).
///
/// ```
/// use shadow_volume::{volume::Scan, VolumeOptions};
/// assert_eq!(VolumeOptions::DEFAULT.scan, Scan::Clusters);
/// assert_eq!(VolumeOptions::DEFAULT.with_scan(Scan::Full).scan, Scan::Full);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
#[non_exhaustive]
pub enum Scan {
    /// One test per cluster; faces and edges of uniform regions skipped
    /// (`F64` precision always scans every face).
    #[default]
    Clusters,
    /// Every face and every edge (the reference).
    Full,
}

impl VolumeOptions {
    /// Exact facing, automatic scheme, both caps.
    pub const DEFAULT: Self = Self {
        precision: Precision::Exact,
        scheme: Scheme::Auto,
        caps: Caps::Both,
        scan: Scan::Clusters,
    };

    /// Sets the precision.
    ///
    /// ```
    /// # use shadow_volume::{Precision, VolumeOptions};
    /// assert_eq!(VolumeOptions::DEFAULT.with_precision(Precision::F64).precision, Precision::F64);
    /// ```
    #[must_use]
    pub const fn with_precision(mut self, precision: Precision) -> Self {
        self.precision = precision;
        self
    }

    /// Sets the scheme.
    ///
    /// ```
    /// # use shadow_volume::{Scheme, VolumeOptions};
    /// assert_eq!(VolumeOptions::DEFAULT.with_scheme(Scheme::Closed).scheme, Scheme::Closed);
    /// ```
    #[must_use]
    pub const fn with_scheme(mut self, scheme: Scheme) -> Self {
        self.scheme = scheme;
        self
    }

    /// Sets how faces are visited.
    ///
    /// ```
    /// # use shadow_volume::{volume::Scan, VolumeOptions};
    /// assert_eq!(VolumeOptions::DEFAULT.with_scan(Scan::Full).scan, Scan::Full);
    /// ```
    #[must_use]
    pub const fn with_scan(mut self, scan: Scan) -> Self {
        self.scan = scan;
        self
    }

    /// Sets the caps.
    ///
    /// ```
    /// # use shadow_volume::{volume::Caps, VolumeOptions};
    /// assert_eq!(VolumeOptions::DEFAULT.with_caps(Caps::None).caps, Caps::None);
    /// ```
    #[must_use]
    pub const fn with_caps(mut self, caps: Caps) -> Self {
        self.caps = caps;
        self
    }
}

impl Default for VolumeOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Counts describing one built volume.
///
/// See [`VolumeBuilder::build_buffers`] for an example.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct VolumeStats {
    /// Faces of the caster, degenerate ones included.
    pub faces: usize,
    /// Faces lit by the light.
    pub faces_lit: usize,
    /// Edges with non-zero multiplicity.
    pub silhouette_edges: usize,
    /// Side quads emitted (`Σ |m|`); a directional light's quads are
    /// single triangles.
    pub side_quads: usize,
    /// Side triangles emitted.
    pub side_triangles: usize,
    /// Light-cap triangles emitted.
    pub light_cap_triangles: usize,
    /// Of those, faces behind the light entered reversed (robust scheme;
    /// the last ones of the light cap).
    pub reversed_light_cap_triangles: usize,
    /// Dark-cap triangles emitted.
    pub dark_cap_triangles: usize,
    /// All triangles emitted.
    pub triangles: usize,
    /// Vertices emitted.
    pub vertices: usize,
    /// The scheme used (`Auto` resolved).
    pub scheme: Scheme,
    /// The precision used.
    pub precision: Precision,
    /// Faces the exact filter could not decide (0 unless `Exact`).
    pub exact_fallbacks: usize,
    /// The point light lies exactly on the caster's surface (on a vertex,
    /// an edge or inside a face): the closed scheme would build an empty
    /// volume, so `Auto` resolved to `Robust` (see
    /// [`VolumeBuilder::light_on_surface`]).
    pub light_on_surface: bool,
}

/// Builds shadow volumes, keeping its scratch memory (facing values,
/// silhouette list, vertex map) between lights and casters.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, watertight, Caster, Light, VolumeBuilder, VolumeOptions};
/// let caster = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 24, 12));
/// let mut builder = VolumeBuilder::new();
/// for light in [Light::point(Vec3::new(1.0, 2.0, 5.0))?, Light::directional(Vec3::new(0.3, 0.1, 1.0))?] {
///     let volume = builder.build_buffers(&caster, light, &VolumeOptions::DEFAULT)?;
///     assert!(watertight::check_closed(&volume.positions, &volume.indices).is_watertight());
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct VolumeBuilder {
    facing: Vec<Facing>,
    cluster_state: Vec<ClusterState>,
    silhouette: Vec<SilhouetteEdge>,
    pairs: VertexPairs,
    scheme: Scheme,
    light_on_surface: bool,
    caps: CapScratch,
}

impl VolumeBuilder {
    /// A builder with empty scratch memory.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Test hook (features `parallel` and `test-hooks`): write the caps
    /// of every mesh with the parallel cap writer, in chunks of
    /// `faces_per_chunk` faces, whatever the mesh's size (it still needs a
    /// pool of more than one thread and a `VolumeBuffers` sink), so that
    /// property tests reach chunk borders on small meshes.
    #[cfg(all(feature = "parallel", any(test, feature = "test-hooks")))]
    #[doc(hidden)]
    pub fn split_caps_in_chunks_of(&mut self, faces_per_chunk: usize) {
        self.caps.split_in_chunks_of(faces_per_chunk);
    }

    /// Write the caps on one core even on a large mesh (the many-lights
    /// paths, when there are lights enough for every core).
    #[cfg(feature = "parallel")]
    pub(crate) fn set_one_core_caps(&mut self, one_core: bool) {
        self.caps.one_core = one_core;
    }

    /// The facing of each face in the last build.
    #[must_use]
    pub fn facing(&self) -> &[Facing] {
        &self.facing
    }

    /// Silhouette edges of the last build.
    #[must_use]
    pub fn silhouette(&self) -> &[SilhouetteEdge] {
        &self.silhouette
    }

    /// The scheme of the last [`VolumeBuilder::classify`] (or build), `Auto`
    /// resolved for its caster and light.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster, Light, Precision, Scheme, VolumeBuilder};
    /// let caster = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    /// let mut b = VolumeBuilder::new();
    /// b.classify(&caster, Light::point(Vec3::splat(3.0))?, Precision::Exact, Scheme::Auto);
    /// assert_eq!(b.scheme(), Scheme::Closed);
    /// # Ok::<(), shadow_volume::LightError>(())
    /// ```
    #[must_use]
    pub fn scheme(&self) -> Scheme {
        self.scheme
    }

    /// Whether the point light of the last [`VolumeBuilder::classify`] lies
    /// exactly on the caster's surface: in the closed triangle of a face
    /// whose plane contains it (on a vertex, an edge, or inside). Half the
    /// directions from such a light enter the solid at once, so no face of
    /// a closed mesh is lit and the closed scheme's volume would be empty;
    /// `Scheme::Auto` then resolves to `Robust`, which counts every face
    /// crossed and is right. Decided exactly, on the faces the facing pass
    /// found in the light's plane.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster, Light, Precision, Scheme, VolumeBuilder};
    /// let caster = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    /// let mut b = VolumeBuilder::new();
    /// // on the top face, and on a corner
    /// for at in [Vec3::new(0.5, 0.5, 1.0), Vec3::ONE] {
    ///     b.classify(&caster, Light::point(at)?, Precision::Exact, Scheme::Auto);
    ///     assert!(b.light_on_surface());
    ///     assert_eq!(b.scheme(), Scheme::Robust);
    ///     assert!(!b.silhouette().is_empty());
    /// }
    /// b.classify(&caster, Light::point(Vec3::new(0.5, 0.5, 1.5))?, Precision::Exact, Scheme::Auto);
    /// assert!(!b.light_on_surface());
    /// # Ok::<(), shadow_volume::LightError>(())
    /// ```
    #[must_use]
    pub fn light_on_surface(&self) -> bool {
        self.light_on_surface
    }

    /// Computes facing and silhouette only (no output): the first two
    /// stages of [`VolumeBuilder::build`]. Returns `(faces_lit,
    /// exact_fallbacks)`; [`VolumeBuilder::scheme`] tells the scheme used.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster, Light, Precision, Scheme, VolumeBuilder};
    /// let caster = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    /// let mut b = VolumeBuilder::new();
    /// b.classify(&caster, Light::directional(Vec3::Z)?, Precision::Exact, Scheme::Closed);
    /// assert_eq!(b.silhouette().len(), 4);
    /// # Ok::<(), shadow_volume::LightError>(())
    /// ```
    pub fn classify(
        &mut self,
        caster: &Caster,
        light: Light,
        precision: Precision,
        scheme: Scheme,
    ) -> (usize, usize) {
        self.classify_with(caster, light, precision, scheme, Scan::Clusters)
    }

    /// [`VolumeBuilder::classify`] visiting the mesh as `scan` says (the
    /// output is the same either way).
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, volume::Scan, Caster, Light, Precision, Scheme, VolumeBuilder};
    /// let caster = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 64, 32));
    /// let light = Light::point(Vec3::new(3.0, 4.0, 9.0))?;
    /// let (mut a, mut b) = (VolumeBuilder::new(), VolumeBuilder::new());
    /// a.classify_with(&caster, light, Precision::Exact, Scheme::Closed, Scan::Clusters);
    /// b.classify_with(&caster, light, Precision::Exact, Scheme::Closed, Scan::Full);
    /// assert_eq!((a.facing(), a.silhouette()), (b.facing(), b.silhouette()));
    /// # Ok::<(), shadow_volume::LightError>(())
    /// ```
    pub fn classify_with(
        &mut self,
        caster: &Caster,
        light: Light,
        precision: Precision,
        scheme: Scheme,
        scan: Scan,
    ) -> (usize, usize) {
        let adj = &caster.adjacency;
        let clustered = scan == Scan::Clusters
            && precision != Precision::F64
            && !caster.clusters.is_empty()
            && caster.planes.len() == adj.face_count();
        let stats = if clustered {
            let kernel = FacingKernel::new(adj, &caster.planes, light, precision);
            cluster_facing(
                &caster.clusters,
                &kernel,
                light,
                &mut self.cluster_state,
                &mut self.facing,
            )
        } else {
            self.cluster_state.clear();
            compute_facing(adj, &caster.planes, light, precision, &mut self.facing)
        };
        // a point light on the surface lights no face of a closed mesh:
        // `Auto` takes the robust scheme there (decided on the facing)
        self.light_on_surface =
            light.is_point() && touches(caster, &self.facing, &self.cluster_state, light);
        self.scheme = match caster.resolve(scheme) {
            Scheme::Closed if scheme == Scheme::Auto && self.light_on_surface => Scheme::Robust,
            s => s,
        };
        if !clustered {
            find_silhouette(
                &caster.fans,
                &self.facing,
                self.scheme,
                &mut self.silhouette,
            );
            return (stats.lit, stats.exact_fallbacks);
        }
        find_silhouette_clustered(
            &caster.fans,
            &self.facing,
            &self.cluster_state,
            self.scheme,
            &mut self.silhouette,
        );
        (stats.lit, stats.exact_fallbacks)
    }

    /// The state of each cluster in the last build: `Lit` or `Behind` where
    /// every face of the cluster has that facing — decided by one test on
    /// the cluster's bound, or, where that test could not decide, found
    /// after testing its faces one by one — and `Mixed` where its faces
    /// differ (empty after a full scan). Uniformly lit clusters are
    /// contiguous face ranges ([`crate::volume::Clusters::faces`])
    /// of the light cap an engine can draw straight from the caster's
    /// triangles; the silhouette scan skips the edges between two clusters
    /// of the same `Lit` or `Behind` state.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, volume::ClusterState, Caster, Light, VolumeBuilder, VolumeOptions};
    /// let caster = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 64, 32));
    /// let mut b = VolumeBuilder::new();
    /// b.build_buffers(&caster, Light::point(Vec3::new(0.0, 0.0, 20.0))?, &VolumeOptions::DEFAULT)?;
    /// assert!(b.cluster_states().contains(&ClusterState::Lit));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[must_use]
    pub fn cluster_states(&self) -> &[ClusterState] {
        &self.cluster_state
    }

    /// Builds the volume of `caster` for `light` into `sink`.
    ///
    /// On error (a point light exactly on a vertex the volume uses, a
    /// volume beyond `u32` indices) the sink has received part of the
    /// volume and then [`VolumeSink::abort`]: discard it.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{Caster, Light, VolumeBuilder, VolumeOptions};
    /// use shadow_volume::volume::VolumeBuffers;
    /// // one builder for every light: its scratch is kept between builds
    /// let caster = Caster::new(&shadow_volume::mesh::shapes::cube(Vec3::ZERO, Vec3::ONE));
    /// let mut builder = VolumeBuilder::new();
    /// let mut out = VolumeBuffers::default();
    /// for light in [Light::point(Vec3::new(0.5, 0.5, 3.0))?, Light::directional(Vec3::Z)?] {
    ///     out.clear();
    ///     let stats = builder.build(&caster, light, &VolumeOptions::DEFAULT, &mut out)?;
    ///     assert_eq!(out.indices.len(), 3 * stats.triangles);
    /// }
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn build<S: VolumeSink>(
        &mut self,
        caster: &Caster,
        light: Light,
        options: &VolumeOptions,
        sink: &mut S,
    ) -> Result<VolumeStats, VolumeError> {
        let (faces_lit, exact_fallbacks) = self.classify_with(
            caster,
            light,
            options.precision,
            options.scheme,
            options.scan,
        );
        let scheme = self.scheme;
        let robust = scheme == Scheme::Robust;
        let adj = &caster.adjacency;
        let positions = adj.positions();
        let l = light.homogeneous();
        let directional = !light.is_point();
        let caps = options.caps == Caps::Both;

        let max_vertices = 2 * positions.len() + 1;
        if max_vertices > u32::MAX as usize {
            sink.abort();
            return Err(VolumeError::TooLarge(max_vertices));
        }
        let quads: usize = self
            .silhouette
            .iter()
            .map(|e| e.multiplicity.unsigned_abs() as usize)
            .sum();
        // Caps reuse the side vertices; bound the rest by the lit faces.
        let cap_faces = match (caps, robust) {
            (false, _) => 0,
            (true, false) => faces_lit,
            (true, true) => adj.face_count(),
        };
        sink.begin(
            max_vertices.min(4 * quads + 3 * cap_faces + 1),
            2 * quads + 2 * cap_faces,
        );
        self.pairs.reset(positions.len(), l);
        let emitted = emit_sides(
            &self.silhouette,
            positions,
            &mut self.pairs,
            directional,
            sink,
        )
        .and_then(|side_quads| {
            let faces = CapFaces {
                triangles: adj.triangles(),
                facing: &self.facing,
                positions,
                robust,
                directional,
            };
            let caps = if caps {
                write_caps(faces, &mut self.pairs, sink, &mut self.caps)?
            } else {
                (0, 0, 0)
            };
            Ok((side_quads, caps))
        });
        let (side_quads, (light_cap, dark_cap, reversed_light_cap)) = match emitted {
            Ok(v) => v,
            Err(e) => {
                sink.abort();
                return Err(e);
            }
        };
        sink.end();
        let side_triangles = if directional {
            side_quads
        } else {
            2 * side_quads
        };
        Ok(VolumeStats {
            faces: adj.face_count(),
            faces_lit,
            silhouette_edges: self.silhouette.len(),
            side_quads,
            side_triangles,
            light_cap_triangles: light_cap,
            reversed_light_cap_triangles: reversed_light_cap,
            dark_cap_triangles: dark_cap,
            triangles: side_triangles + light_cap + dark_cap,
            vertices: self.pairs.emitted,
            scheme,
            precision: options.precision,
            exact_fallbacks,
            light_on_surface: self.light_on_surface,
        })
    }

    /// Builds into fresh [`VolumeBuffers`] and returns them with the stats.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
    /// let caster = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    /// let v = VolumeBuilder::new().build_buffers(&caster, Light::point(Vec3::splat(3.0))?, &VolumeOptions::DEFAULT)?;
    /// assert_eq!(v.stats.silhouette_edges, 6);
    /// assert_eq!(v.stats.triangles * 3, v.buffers.indices.len());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn build_buffers(
        &mut self,
        caster: &Caster,
        light: Light,
        options: &VolumeOptions,
    ) -> Result<ShadowVolume, VolumeError> {
        let mut buffers = VolumeBuffers::default();
        match self.build(caster, light, options, &mut buffers) {
            Ok(stats) => Ok(ShadowVolume { buffers, stats }),
            Err(e) => {
                buffers.abort();
                Err(e)
            }
        }
    }
}

/// Whether the point `light` lies in the closed triangle of a face whose
/// plane contains it (the faces `facing` marks in-plane).
fn touches(caster: &Caster, facing: &[Facing], states: &[ClusterState], light: Light) -> bool {
    let adj = &caster.adjacency;
    let (pos, l) = (adj.positions(), light.homogeneous().truncate());
    // faces in the light's plane are rare: look for them 64 at a time with
    // a branch-free test (vectorised), and only then face by face
    let touches_in = |faces: std::ops::Range<usize>| {
        let first = faces.start;
        facing[faces].chunks(64).enumerate().any(|(c, chunk)| {
            chunk
                .iter()
                .fold(false, |any, &s| any | (s == Facing::InPlane))
                && chunk.iter().enumerate().any(|(k, &s)| {
                    let f = first + 64 * c + k;
                    s == Facing::InPlane && !adj.is_degenerate(f) && {
                        let t = adj.triangles()[f];
                        let [a, b, c] = t.map(|i| pos[i as usize]);
                        coplanar_point_in_triangle(a, b, c, l)
                    }
                })
        })
    };
    // after a clustered scan, a cluster whose state is `Lit` or `Behind`
    // has no face in the light's plane
    let clusters = &caster.clusters;
    if !states.is_empty() && states.len() == clusters.len() {
        return (0..states.len())
            .filter(|&c| states[c] == ClusterState::Mixed)
            .any(|c| touches_in(clusters.faces(c)));
    }
    touches_in(0..facing.len())
}

/// A built volume: its buffers and stats.
///
/// See [`VolumeBuilder::build_buffers`] for an example.
#[derive(Debug, Clone, PartialEq)]
pub struct ShadowVolume {
    /// Positions, indices and part ranges.
    pub buffers: VolumeBuffers,
    /// Counts.
    pub stats: VolumeStats,
}

impl std::ops::Deref for ShadowVolume {
    type Target = VolumeBuffers;
    fn deref(&self) -> &VolumeBuffers {
        &self.buffers
    }
}
