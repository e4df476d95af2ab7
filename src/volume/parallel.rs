//! Both cores (feature `parallel`, rayon): the same stages split into
//! contiguous chunks whose results are concatenated in order, so every
//! output is bit-identical to the single-threaded one.
//!
//! The split follows rayon's fork–join (Blumofe and Leiserson's work
//! stealing, as in Cilk): face planes and cluster bounds in chunks of
//! faces (in [`Caster::new`] and [`Caster::set_positions`]), the clustered
//! per-light pass in chunks of clusters and of edge ranges on meshes of at
//! least [`PARALLEL_FACES`] faces, and many lights one builder per worker
//! ([`build_lights`]). Facing values, counts and silhouette edges are
//! written to the same places, or concatenated in the same order, as the
//! single-threaded pass: the output is bit-identical.

use std::ops::Range;

use rayon::prelude::*;

use crate::light::{Facing, Light};
use crate::mesh::Adjacency;
use crate::volume::builder::{ShadowVolume, VolumeBuilder, VolumeOptions};
use crate::volume::caster::Caster;
use crate::volume::clusters::Clusters;
use crate::volume::facing::{count_lit, FaceChunks, FacePlanes, FacingKernel, FacingStats};
use crate::volume::silhouette::{scan_clustered_part, EdgeFaces, Scheme, SilhouetteEdge};
use crate::volume::sink::VolumeError;

/// Faces per parallel chunk of the plane computation.
const PLANE_CHUNK: usize = 1 << 14;

/// [`FacePlanes::refit`] with chunks of faces on all cores.
pub(crate) fn refit_planes(adj: &Adjacency, planes: &mut FacePlanes) {
    let n = adj.face_count();
    planes.resize(n);
    fill(planes.chunks_mut(), adj, 0);
    planes.update_blocks();
}

fn fill(chunk: FaceChunks<'_>, adj: &Adjacency, first: usize) {
    let len = chunk.planes.len();
    if len <= PLANE_CHUNK {
        chunk.fill(adj, first);
        return;
    }
    let mid = len / 2;
    let (a, b) = chunk.split_at(mid);
    rayon::join(|| fill(a, adj, first), || fill(b, adj, first + mid));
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
    lights
        .par_iter()
        .map_init(VolumeBuilder::new, |b, &light| {
            b.build_buffers(caster, light, options)
        })
        .collect()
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
    state.clear();
    state.resize(clusters.len(), Facing::InPlane);
    state
        .par_iter_mut()
        .enumerate()
        .with_min_len(CLUSTER_CHUNK)
        .for_each(|(c, s)| *s = clusters.classify(c, light));
    let offsets = clusters.offsets();
    facing.clear();
    facing.resize(
        offsets.last().copied().unwrap_or(0) as usize,
        Facing::InPlane,
    );
    facing_chunk(clusters, kernel, state, 0..clusters.len(), facing)
}

fn facing_chunk(
    clusters: &Clusters,
    kernel: &FacingKernel<'_>,
    state: &[Facing],
    range: Range<usize>,
    out: &mut [Facing],
) -> FacingStats {
    let offsets = clusters.offsets();
    if range.len() > CLUSTER_CHUNK {
        let mid = range.start + range.len() / 2;
        let split = (offsets[mid] - offsets[range.start]) as usize;
        let (a, b) = out.split_at_mut(split);
        let (x, y) = rayon::join(
            || facing_chunk(clusters, kernel, state, range.start..mid, a),
            || facing_chunk(clusters, kernel, state, mid..range.end, b),
        );
        return FacingStats {
            lit: x.lit + y.lit,
            exact_fallbacks: x.exact_fallbacks + y.exact_fallbacks,
        };
    }
    let base = offsets[range.start] as usize;
    let mut stats = FacingStats::default();
    for c in range {
        let faces = offsets[c] as usize..offsets[c + 1] as usize;
        let slice = &mut out[faces.start - base..faces.end - base];
        let s = state[c];
        if s == Facing::InPlane {
            stats.exact_fallbacks += kernel.write(faces, slice);
            stats.lit += count_lit(slice);
        } else {
            if s == Facing::Lit {
                stats.lit += slice.len();
            }
            slice.fill(s);
        }
    }
    stats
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
