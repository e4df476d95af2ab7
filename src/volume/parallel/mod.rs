//! Both cores (feature `parallel`, rayon): the same stages split into
//! contiguous chunks whose results are concatenated in order, so every
//! output is bit-identical to the single-threaded one.
//!
//! The split follows rayon's fork–join (Blumofe and Leiserson's work
//! stealing, as in Cilk):
//!
//! - face planes and cluster bounds in runs of whole clusters (in
//!   [`Caster::new`] and [`Caster::set_positions`]; each cluster's planes
//!   and bound computed by the one function the single-threaded refit
//!   uses), and `Caster::new`'s three stages that read only the adjacency
//!   (planes, edge fans, topology report) side by side;
//! - the clustered per-light pass in chunks of clusters and of edge ranges
//!   on meshes of at least [`PARALLEL_FACES`] faces — and there, when the
//!   sink is [`VolumeBuffers`] and the pool has more than one thread, the
//!   caps in chunks of faces written straight to their final place, the
//!   vertices numbered by first use as on one core (`caps`: an atomic
//!   minimum picks each vertex's first chunk, a prefix over the chunks
//!   numbers them, Blelloch's prefix-sum compaction);
//! - many lights one builder per worker ([`build_lights`], or
//!   [`LightBatch`] to keep builders and buffers between frames; with at
//!   least as many lights as threads, each light's caps stay on its
//!   worker).
//!
//! Facing values, counts, silhouette edges, vertices and triangles are
//! written to the same places, or concatenated in the same order, as the
//! single-threaded pass: the output is bit-identical.

use std::ops::Range;

use rayon::prelude::*;

mod caps;
pub(crate) use caps::{emit_caps_into, CapScratch};

use crate::light::{Facing, Light};
use crate::mesh::Adjacency;
use crate::volume::builder::{ShadowVolume, VolumeBuilder, VolumeOptions, VolumeStats};
use crate::volume::caster::Caster;
use crate::volume::clusters::{self, Bound, Clusters};
use crate::volume::facing::{FacingKernel, FacingStats};
use crate::volume::planes::FaceChunks;
use crate::volume::silhouette::{scan_clustered_part, EdgeFaces, Scheme, SilhouetteEdge};
use crate::volume::sink::VolumeBuffers;
use crate::volume::sink::VolumeError;

/// Faces per parallel chunk of the plane computation.
const PLANE_CHUNK: usize = 1 << 14;

/// [`clusters::refit_clusters`] (planes, then bound, cluster by cluster)
/// on runs of clusters of about [`PLANE_CHUNK`] faces on all cores:
/// every plane and bound is computed as in the single-threaded refit.
pub(crate) fn refit_clusters(
    adj: &Adjacency,
    offsets: &[u32],
    c0: usize,
    bounds: &mut [Bound],
    chunk: FaceChunks<'_>,
) {
    if bounds.len() < 2 || chunk.planes.len() <= PLANE_CHUNK {
        clusters::refit_clusters(adj, offsets, c0, bounds, chunk);
        return;
    }
    let mid = bounds.len() / 2;
    let face_mid = (offsets[c0 + mid] - offsets[c0]) as usize;
    let (b0, b1) = bounds.split_at_mut(mid);
    let (f0, f1) = chunk.split_at(face_mid);
    rayon::join(
        || refit_clusters(adj, offsets, c0, b0, f0),
        || refit_clusters(adj, offsets, c0 + mid, b1, f1),
    );
}

/// Builds the volume of `caster` for every light, one
/// [`VolumeBuilder`] per worker; the result for each light is what
/// [`VolumeBuilder::build_buffers`] returns for it, in the order of
/// `lights`.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
/// use shadow_volume::volume::parallel::build_lights;
/// let caster = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 32, 16));
/// let lights: Vec<Light> = (0..4).map(|i| Light::point(Vec3::new(i as f32, 2.0, 6.0)).unwrap()).collect();
/// let volumes = build_lights(&caster, &lights, &VolumeOptions::DEFAULT);
/// let one = VolumeBuilder::new().build_buffers(&caster, lights[2], &VolumeOptions::DEFAULT)?;
/// assert_eq!(volumes[2].as_ref().unwrap(), &one);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[must_use]
pub fn build_lights(
    caster: &Caster,
    lights: &[Light],
    options: &VolumeOptions,
) -> Vec<Result<ShadowVolume, VolumeError>> {
    let one_core_caps = one_light_per_core(lights);
    lights
        .par_iter()
        .map_init(
            || {
                let mut b = VolumeBuilder::new();
                b.one_core_caps = one_core_caps;
                b
            },
            |b, &light| b.build_buffers(caster, light, options),
        )
        .collect()
}

/// Many lights per frame on all cores with no volume memory allocated once
/// the buffers have grown (only the short vector of per-light results is
/// new each frame): one [`VolumeBuilder`] and one [`VolumeBuffers`]
/// per light slot, kept between frames (an engine's per-frame path;
/// [`build_lights`] returns fresh owned volumes instead). Slot `i` holds
/// exactly what [`VolumeBuilder::build`] writes for `lights[i]`.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
/// use shadow_volume::volume::{parallel::LightBatch, VolumeBuffers};
/// let caster = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 32, 16));
/// let lights: Vec<Light> = (0..4).map(|i| Light::point(Vec3::new(i as f32, 2.0, 6.0)).unwrap()).collect();
/// let mut batch = LightBatch::default();
/// for _frame in 0..2 {
///     let stats = batch.build(&caster, &lights, &VolumeOptions::DEFAULT);
///     assert!(stats.iter().all(|s| s.is_ok()));
/// }
/// let mut one = VolumeBuffers::default();
/// VolumeBuilder::new().build(&caster, lights[2], &VolumeOptions::DEFAULT, &mut one)?;
/// assert_eq!(batch.buffers(2), Some(&one));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct LightBatch {
    slots: Vec<(VolumeBuilder, VolumeBuffers)>,
}

impl LightBatch {
    /// Builds the volume of `caster` for every light into slot `i` for
    /// `lights[i]` (slots added as needed, the rest kept), one slot per
    /// task on all cores; returns each light's stats or error (a failed
    /// light leaves its slot empty, the others are unaffected).
    pub fn build(
        &mut self,
        caster: &Caster,
        lights: &[Light],
        options: &VolumeOptions,
    ) -> Vec<Result<VolumeStats, VolumeError>> {
        if self.slots.len() < lights.len() {
            self.slots.resize_with(lights.len(), Default::default);
        }
        let one_core_caps = one_light_per_core(lights);
        for (builder, _) in &mut self.slots {
            builder.one_core_caps = one_core_caps;
        }
        self.slots[..lights.len()]
            .par_iter_mut()
            .zip(lights.par_iter())
            .map(|((builder, out), &light)| builder.build(caster, light, options, out))
            .collect()
    }

    /// The buffers of slot `i` (the last volume built there), if any.
    ///
    /// ```
    /// assert!(shadow_volume::volume::parallel::LightBatch::default().buffers(0).is_none());
    /// ```
    #[must_use]
    pub fn buffers(&self, i: usize) -> Option<&VolumeBuffers> {
        self.slots.get(i).map(|(_, out)| out)
    }
}

/// Whether `lights` are enough to keep every core of the pool busy one
/// light each: then each light's caps are written on its own core (more
/// passes over the faces would only add work).
fn one_light_per_core(lights: &[Light]) -> bool {
    lights.len() >= rayon::current_num_threads()
}

/// Meshes with fewer faces run the per-light pass on one core.
pub const PARALLEL_FACES: usize = 1 << 17;

/// Clusters per parallel chunk of the per-light pass.
const CLUSTER_CHUNK: usize = 512;

/// Pair ranges per parallel chunk of the silhouette scan.
const RANGE_CHUNK: usize = 2048;

/// The clustered facing pass on all cores: cluster states, then the faces
/// of chunks of clusters written in place; the counts summed.
pub(crate) fn clustered_facing(
    clusters: &Clusters,
    kernel: &FacingKernel<'_>,
    light: Light,
    state: &mut Vec<Facing>,
    facing: &mut Vec<Facing>,
) -> FacingStats {
    clusters.size_outputs(state, facing);
    facing_chunk(clusters, kernel, light, state, 0..clusters.len(), facing)
}

/// Clusters `range` (their states `state`, their faces `out`) in chunks
/// side by side, each chunk as [`Clusters::facing_range`] computes it.
fn facing_chunk(
    clusters: &Clusters,
    kernel: &FacingKernel<'_>,
    light: Light,
    state: &mut [Facing],
    range: Range<usize>,
    out: &mut [Facing],
) -> FacingStats {
    let offsets = clusters.offsets();
    if range.len() > CLUSTER_CHUNK {
        let mid = range.start + range.len() / 2;
        let split = (offsets[mid] - offsets[range.start]) as usize;
        let (a, b) = out.split_at_mut(split);
        let (sa, sb) = state.split_at_mut(mid - range.start);
        let (x, y) = rayon::join(
            || facing_chunk(clusters, kernel, light, sa, range.start..mid, a),
            || facing_chunk(clusters, kernel, light, sb, mid..range.end, b),
        );
        return FacingStats {
            lit: x.lit + y.lit,
            exact_fallbacks: x.exact_fallbacks + y.exact_fallbacks,
        };
    }
    clusters.facing_range(kernel, light, range, state, out)
}

/// The clustered silhouette scan on all cores: chunks of pair ranges
/// scanned apart and concatenated in order, then the tail.
pub(crate) fn clustered_silhouette(
    fans: &EdgeFaces,
    facing: &[Facing],
    state: &[Facing],
    scheme: Scheme,
    out: &mut Vec<SilhouetteEdge>,
) {
    let n = fans.ranges().len();
    let parts: Vec<Vec<SilhouetteEdge>> = (0..n.div_ceil(RANGE_CHUNK))
        .into_par_iter()
        .map(|k| {
            let mut v = Vec::new();
            let r = k * RANGE_CHUNK..((k + 1) * RANGE_CHUNK).min(n);
            scan_clustered_part(fans, facing, state, scheme, r, false, &mut v);
            v
        })
        .collect();
    out.clear();
    for p in parts {
        out.extend_from_slice(&p);
    }
    scan_clustered_part(fans, facing, state, scheme, n..n, true, out);
}
