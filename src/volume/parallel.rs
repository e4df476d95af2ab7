//! Both cores (feature `parallel`, rayon): the same stages split into
//! contiguous chunks whose results are concatenated in order, so every
//! output is bit-identical to the single-threaded one.
//!
//! The split follows rayon's fork–join (Blumofe and Leiserson's work
//! stealing, as in Cilk): face planes in chunks of faces, the per-light
//! pass in chunks of clusters, and many lights one builder per worker.

use rayon::prelude::*;

use crate::light::Light;
use crate::mesh::Adjacency;
use crate::volume::builder::{ShadowVolume, VolumeBuilder, VolumeOptions};
use crate::volume::caster::Caster;
use crate::volume::facing::{FaceChunks, FacePlanes};
use crate::volume::sink::VolumeError;

/// Faces per parallel chunk of the plane computation.
const PLANE_CHUNK: usize = 1 << 14;

/// [`FacePlanes::refit`] with chunks of faces on all cores.
pub(crate) fn refit_planes(adj: &Adjacency, planes: &mut FacePlanes) {
    let n = adj.face_count();
    planes.resize(n);
    fill(planes.chunks_mut(), adj, 0);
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
