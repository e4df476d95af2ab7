//! Both cores (feature `parallel`, rayon): the same stages split into
//! contiguous chunks whose results are concatenated in order, so every
//! output is bit-identical to the single-threaded one.
//!
//! The split follows rayon's fork–join (Blumofe and Leiserson's work
//! stealing, as in Cilk): face planes and cluster bounds in runs of whole
//! clusters (in [`Caster::new`] and [`Caster::set_positions`]; each
//! cluster's planes and bound computed by the one function the
//! single-threaded refit uses), `Caster::new`'s three stages that read only
//! the adjacency (planes, edge fans, topology report) side by side, the
//! clustered per-light pass in chunks of clusters and of edge ranges on
//! meshes of at least [`PARALLEL_FACES`] faces — and there, when the sink
//! is [`VolumeBuffers`] and the pool has more than one thread, the caps
//! in chunks of faces written straight to
//! their final place, the vertices numbered by first use as on one core
//! (an atomic minimum picks each vertex's first chunk, a prefix over the
//! chunks numbers them; the idea of Blelloch's prefix-sum compaction) —
//! and many lights one builder per worker ([`build_lights`], or
//! [`LightBatch`] to keep builders and buffers between frames; with at
//! least as many lights as threads each light's caps stay on its worker). Facing
//! values, counts, silhouette edges, vertices and triangles are written to
//! the same places, or concatenated in the same order, as the
//! single-threaded pass: the output is bit-identical.

use std::ops::Range;
use std::sync::atomic::{AtomicU32, Ordering::Relaxed};

use rayon::prelude::*;

use crate::light::{Facing, Light};
use crate::mesh::Adjacency;
use crate::volume::builder::{ShadowVolume, VolumeBuilder, VolumeOptions, VolumeStats};
use crate::volume::caps::{cap_triples, cap_winding, CapFaces};
use crate::volume::caster::Caster;
use crate::volume::clusters::{self, Bound, Clusters};
use crate::volume::extrude::VertexPairs;
use crate::volume::facing::{count_lit, FacingKernel, FacingStats};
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

/// Where the caps go in [`VolumeBuffers`] after the sides: the light cap
/// (its kept run, then its reversed run) from `light_start`, the dark cap
/// (face order, point lights only) from `dark_start`, ending at `end`.
/// The order is [`crate::volume::caps::emit_caps`]'s, which the
/// per-triangle sink calls record.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CapLayout {
    pub light_start: usize,
    /// faces in the kept run (lit faces)
    pub lit: usize,
    /// faces in the reversed run (robust scheme's faces behind the light)
    pub behind: usize,
    pub dark_start: usize,
    pub end: usize,
    pub robust: bool,
    pub directional: bool,
}

impl CapLayout {
    /// The layout of `lit` kept and `behind` reversed cap faces after the
    /// `indices_len` indices already in the buffers.
    pub(crate) fn new(
        indices_len: usize,
        (lit, behind): (usize, usize),
        robust: bool,
        directional: bool,
    ) -> Self {
        let cap = lit + behind;
        let dark_start = indices_len + 3 * cap;
        Self {
            light_start: indices_len,
            lit,
            behind,
            dark_start,
            end: if directional {
                dark_start
            } else {
                dark_start + 3 * cap
            },
            robust,
            directional,
        }
    }

    /// Sizes the index buffer for both caps and marks the reversed run, as
    /// [`crate::volume::VolumeSink::begin_reversed_light_cap`] would have.
    pub(crate) fn open(&self, out: &mut VolumeBuffers) {
        let more = self.end - out.indices.len();
        out.indices.par_extend(rayon::iter::repeat_n(0, more));
        if self.robust {
            out.mark_reversed_light_cap(self.light_start + 3 * self.lit);
        }
    }

    /// Sets the part ends the per-triangle sink calls would have left;
    /// returns `(light_cap_triangles, dark_cap_triangles,
    /// reversed_light_cap_triangles)` as `emit_caps` does.
    pub(crate) fn close(&self, out: &mut VolumeBuffers) -> (usize, usize, usize) {
        let cap = self.lit + self.behind;
        if cap > 0 {
            out.light_cap.end = self.dark_start as u32;
            if !self.directional {
                out.dark_cap.end = self.end as u32;
            }
        }
        let dark = if self.directional { 0 } else { cap };
        (cap, dark, self.behind)
    }
}

/// Faces per chunk of the parallel cap writer.
const CAP_CHUNK: usize = 1 << 14;

/// A vertex no chunk has claimed, or not yet numbered.
const FREE: u32 = u32::MAX;

/// The claim of a vertex the sides emitted (below every chunk's key).
const SIDES: u32 = 0;

/// Scratch of [`emit_caps_into`], kept by the builder between lights
/// (8 bytes a welded vertex, and the chunks' candidate lists): per vertex
/// the first chunk whose cap faces use it and its finite output id.
/// Every entry is back to [`FREE`] after each build. A clone starts empty
/// (it is scratch).
#[derive(Debug, Default)]
pub(crate) struct CapScratch {
    claim: Vec<AtomicU32>,
    id: Vec<AtomicU32>,
    lists: Vec<Vec<u32>>,
}

impl Clone for CapScratch {
    fn clone(&self) -> Self {
        Self::default()
    }
}

/// Splits `rest` into consecutive parts of the given lengths.
fn split_parts<T>(mut rest: &mut [T], lens: impl Iterator<Item = usize>) -> Vec<&mut [T]> {
    lens.map(|n| {
        let (a, b) = std::mem::take(&mut rest).split_at_mut(n);
        rest = b;
        a
    })
    .collect()
}

/// The caps written straight into [`VolumeBuffers`] on all cores: bit for
/// bit the vertices, triangles and part ranges that
/// [`crate::volume::caps::emit_caps`] sends through the sink one by one.
/// The faces are cut into chunks of [`CAP_CHUNK`], one key per chunk and run of the light cap
/// (lit faces, then the robust scheme's reversed run: the order in which
/// one core meets them), and the vertices are numbered by first use as on
/// one core:
///
/// 1. each chunk claims the vertices of its cap faces with an atomic
///    minimum of its key (the vertices of the sides hold a claim below
///    every key), listing those it lowered, in first-use order: once the
///    pass is over, a vertex is the chunk's to number if its claim is
///    still that chunk's key (an earlier chunk may have taken it since);
/// 2. a prefix over the chunks' counts numbers the vertices, and each
///    chunk writes its own (finite and infinite copies) at their final
///    place — the first extrusion error in first-use order is the one the
///    single-threaded writer returns;
/// 3. each chunk writes its faces' light-cap and dark-cap triples at
///    their final place ([`CapLayout`]).
pub(crate) fn emit_caps_into(
    faces: CapFaces<'_>,
    pairs: &mut VertexPairs,
    out: &mut VolumeBuffers,
    scratch: &mut CapScratch,
) -> Result<(usize, usize, usize), VolumeError> {
    let CapFaces {
        triangles,
        facing,
        positions,
        robust,
        directional,
    } = faces;
    let chunks = triangles.len().div_ceil(CAP_CHUNK);
    let keys = if robust { 2 * chunks } else { chunks };
    let nv = positions.len();
    if scratch.claim.len() < nv {
        scratch.claim.resize_with(nv, || AtomicU32::new(FREE));
        scratch.id.resize_with(nv, || AtomicU32::new(FREE));
    }
    if scratch.lists.len() < keys {
        scratch.lists.resize_with(keys, Vec::new);
    }
    let CapScratch { claim, id, lists } = scratch;
    let (claim, id, lists) = (&claim[..], &id[..], &mut lists[..keys]);
    for &v in pairs.touched() {
        let (f, _) = pairs.emitted_ids(v).unwrap_or((FREE, FREE));
        claim[v as usize].store(SIDES, Relaxed);
        id[v as usize].store(f, Relaxed);
    }

    // 1. claims and candidates; the cap faces of each key
    let faces: Vec<usize> = lists
        .par_iter_mut()
        .enumerate()
        .map(|(key, list)| {
            list.clear();
            let run = key >= chunks;
            let tag = key as u32 + 1;
            let k = key % chunks;
            let faces = k * CAP_CHUNK..((k + 1) * CAP_CHUNK).min(triangles.len());
            let mut n = 0;
            for (t, &s) in triangles[faces.clone()].iter().zip(&facing[faces]) {
                if cap_winding(s, robust) != Some(run) {
                    continue;
                }
                n += 1;
                for &v in t {
                    let c = &claim[v as usize];
                    if c.load(Relaxed) > tag && c.fetch_min(tag, Relaxed) > tag {
                        list.push(v);
                    }
                }
            }
            n
        })
        .collect();
    let runs = faces.split_at(chunks);
    let layout = CapLayout::new(
        out.indices.len(),
        (runs.0.iter().sum(), runs.1.iter().sum()),
        robust,
        directional,
    );
    // each key's own vertices, counted once every claim is final
    let counts: Vec<(usize, usize)> = lists
        .par_iter()
        .zip(faces)
        .enumerate()
        .map(|(key, (list, n))| {
            let tag = key as u32 + 1;
            let own = list
                .iter()
                .filter(|&&v| claim[v as usize].load(Relaxed) == tag)
                .count();
            (n, own)
        })
        .collect();

    // 2. numbering and vertices; a directional light's shared vertex at
    // infinity follows the first vertex emitted if the sides have none
    let new: usize = counts.iter().map(|c| c.1).sum();
    let point = !directional;
    let extra = usize::from(directional && pairs.shared_infinity().is_none() && new > 0);
    let base = out.positions.len();
    let slots = if point { 2 * new } else { new + extra };
    out.positions.resize(base + slots, [0.0; 4]);
    let firsts: Vec<usize> = counts
        .iter()
        .scan(0, |acc, c| {
            let first = *acc;
            *acc += c.1;
            Some(first)
        })
        .collect();
    // the slot of ordinal `i`'s finite copy
    let finite = move |i: usize| {
        if point {
            base + 2 * i
        } else {
            base + i + if i > 0 { extra } else { 0 }
        }
    };
    let lens = counts.iter().zip(&firsts).map(|(c, &first)| {
        let n = c.1;
        if point {
            2 * n
        } else if first == 0 && n > 0 {
            n + extra
        } else {
            n
        }
    });
    let parts = split_parts(&mut out.positions[base..], lens);
    let light = pairs.light();
    let l = light.truncate();
    let first_error = parts
        .into_par_iter()
        .zip(lists.par_iter())
        .zip(firsts.par_iter())
        .enumerate()
        .map(|(key, ((part, list), &first))| {
            let tag = key as u32 + 1;
            let start = finite(first);
            let mut i = first;
            for &v in list {
                if claim[v as usize].load(Relaxed) != tag {
                    continue;
                }
                let g = finite(i);
                let p = positions[v as usize];
                let at = g - start;
                part[at] = [p.x, p.y, p.z, 1.0];
                if point {
                    match VertexPairs::extrude(light, v, p) {
                        Ok(q) => part[at + 1] = q,
                        Err(e) => return Some(e),
                    }
                } else if i == 0 && extra == 1 {
                    part[1] = [-l.x, -l.y, -l.z, 0.0];
                }
                id[v as usize].store(g as u32, Relaxed);
                i += 1;
            }
            None
        })
        .collect::<Vec<_>>()
        .into_iter()
        .flatten()
        .next();

    // 3. the triangles
    let shared = if extra == 1 {
        Some(base as u32 + 1)
    } else {
        pairs.shared_infinity()
    };
    if first_error.is_none() {
        layout.open(out);
        let shared = shared.unwrap_or(FREE);
        let cap = 3 * (layout.lit + layout.behind);
        let (light_region, dark_region) = out.indices[layout.light_start..].split_at_mut(cap);
        let mut kept = split_parts(light_region, counts.iter().map(|c| 3 * c.0));
        let reversed = if robust {
            kept.split_off(chunks)
        } else {
            (0..chunks).map(|_| &mut [][..]).collect()
        };
        let dark_lens = (0..chunks).map(|k| {
            let n = counts[k].0 + if robust { counts[chunks + k].0 } else { 0 };
            if point {
                3 * n
            } else {
                0
            }
        });
        let dark = split_parts(dark_region, dark_lens);
        kept.into_par_iter()
            .zip(reversed)
            .zip(dark)
            .enumerate()
            .for_each(|(k, ((kept, reversed), dark))| {
                let faces = k * CAP_CHUNK..((k + 1) * CAP_CHUNK).min(triangles.len());
                let (mut l0, mut l1, mut d) = (0, 0, 0);
                for (t, &s) in triangles[faces.clone()].iter().zip(&facing[faces]) {
                    let Some(flip) = cap_winding(s, robust) else {
                        continue;
                    };
                    let a = id[t[0] as usize].load(Relaxed);
                    let b = id[t[1] as usize].load(Relaxed);
                    let c = id[t[2] as usize].load(Relaxed);
                    let inf = |f: u32| if point { f + 1 } else { shared };
                    let (near, far) = cap_triples([a, b, c], [inf(a), inf(b), inf(c)], flip);
                    if flip {
                        reversed[l1..l1 + 3].copy_from_slice(&near);
                        l1 += 3;
                    } else {
                        kept[l0..l0 + 3].copy_from_slice(&near);
                        l0 += 3;
                    }
                    if point {
                        dark[d..d + 3].copy_from_slice(&far);
                        d += 3;
                    }
                }
            });
    }

    // every scratch entry back to free, error or not
    let reset = |v: u32| {
        claim[v as usize].store(FREE, Relaxed);
        id[v as usize].store(FREE, Relaxed);
    };
    pairs.touched().iter().for_each(|&v| reset(v));
    lists
        .par_iter()
        .for_each(|list| list.iter().for_each(|&v| reset(v)));
    pairs.record_emitted(slots, (extra == 1).then_some(base as u32 + 1));
    match first_error {
        Some(e) => Err(e),
        None => Ok(layout.close(out)),
    }
}
