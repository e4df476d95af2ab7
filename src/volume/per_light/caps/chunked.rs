//! One light's caps on all cores (feature `parallel`): written by chunks
//! of faces straight into [`VolumeBuffers`], the vertices numbered by first
//! use exactly as the single-threaded writer
//! ([`super::rule::emit_caps`]) numbers them — an atomic minimum
//! picks each vertex's first chunk and a prefix over the chunks' counts
//! numbers them (the stream compaction of Blelloch's "Prefix sums and
//! their applications", 1990) — so the output is bit-identical.

use std::sync::atomic::{AtomicU32, Ordering::Relaxed};

use rayon::prelude::*;

use super::rule::{cap_triples, cap_winding, CapFaces};
use crate::split::split_lengths;
use crate::volume::per_light::extrude::VertexPairs;
use crate::volume::per_light::sink::{VolumeBuffers, VolumeError};

/// Where the caps go in [`VolumeBuffers`] after the sides: the light cap
/// (its kept run, then its reversed run) from `light_start`, the dark cap
/// (face order, point lights only) from `dark_start`, ending at `end`.
/// The order is [`super::rule::emit_caps`]'s, which the
/// per-triangle sink calls record.
#[derive(Debug, Clone, Copy)]
struct CapLayout {
    light_start: usize,
    /// faces in the kept run (lit faces)
    lit: usize,
    /// faces in the reversed run (robust scheme's faces behind the light)
    behind: usize,
    dark_start: usize,
    end: usize,
    robust: bool,
    directional: bool,
}

impl CapLayout {
    /// The layout of `lit` kept and `behind` reversed cap faces after the
    /// `indices_len` indices already in the buffers.
    fn new(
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
    fn open(&self, out: &mut VolumeBuffers) {
        let more = self.end - out.indices.len();
        out.indices.par_extend(rayon::iter::repeat_n(0, more));
        if self.robust {
            out.mark_reversed_light_cap(self.light_start + 3 * self.lit);
        }
    }

    /// Sets the part ends the per-triangle sink calls would have left;
    /// returns `(light_cap_triangles, dark_cap_triangles,
    /// reversed_light_cap_triangles)` as `emit_caps` does.
    fn close(&self, out: &mut VolumeBuffers) -> (usize, usize, usize) {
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
pub(crate) struct ChunkScratch {
    claim: Vec<AtomicU32>,
    id: Vec<AtomicU32>,
    lists: Vec<Vec<u32>>,
    /// Test hook: faces per chunk instead of [`CAP_CHUNK`].
    pub(crate) chunk: Option<usize>,
}

impl Clone for ChunkScratch {
    fn clone(&self) -> Self {
        Self::default()
    }
}

/// The caps written straight into [`VolumeBuffers`] on all cores: bit for
/// bit the vertices, triangles and part ranges that
/// [`super::rule::emit_caps`] sends through the sink one by one.
/// The faces are cut into chunks of [`CAP_CHUNK`], one key per chunk and
/// run of the light cap (lit faces, then the robust scheme's reversed run:
/// the order in which one core meets them), and the vertices are numbered
/// by first use as on one core:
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
    scratch: &mut ChunkScratch,
) -> Result<(usize, usize, usize), VolumeError> {
    let CapFaces {
        triangles,
        facing,
        positions,
        robust,
        directional,
    } = faces;
    let size = scratch.chunk.unwrap_or(CAP_CHUNK).max(1);
    let chunks = triangles.len().div_ceil(size);
    let keys = if robust { 2 * chunks } else { chunks };
    let nv = positions.len();
    if scratch.claim.len() < nv {
        scratch.claim.resize_with(nv, || AtomicU32::new(FREE));
        scratch.id.resize_with(nv, || AtomicU32::new(FREE));
    }
    if scratch.lists.len() < keys {
        scratch.lists.resize_with(keys, Vec::new);
    }
    let ChunkScratch {
        claim, id, lists, ..
    } = scratch;
    let (claim, id, lists) = (&claim[..], &id[..], &mut lists[..keys]);
    for &v in pairs.touched() {
        let (f, _) = pairs.emitted_ids(v).unwrap_or((FREE, FREE));
        claim[v as usize].store(SIDES, Relaxed);
        id[v as usize].store(f, Relaxed);
    }

    // 1. claims and candidates; the number of cap faces of each key
    let cap_faces: Vec<usize> = lists
        .par_iter_mut()
        .enumerate()
        .map(|(key, list)| {
            list.clear();
            let run = key >= chunks;
            let tag = key as u32 + 1;
            let k = key % chunks;
            let range = k * size..((k + 1) * size).min(triangles.len());
            let mut n = 0;
            for (t, &s) in triangles[range.clone()].iter().zip(&facing[range]) {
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
    let runs = cap_faces.split_at(chunks);
    let layout = CapLayout::new(
        out.indices.len(),
        (runs.0.iter().sum(), runs.1.iter().sum()),
        robust,
        directional,
    );
    // each key's own vertices, counted once every claim is final
    let counts: Vec<(usize, usize)> = lists
        .par_iter()
        .zip(cap_faces)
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
    // the slot of ordinal `i`'s finite copy (the vertices of ordinals
    // `a..b` fill slots `finite(a)..finite(b)`)
    let finite = move |i: usize| {
        if point {
            base + 2 * i
        } else {
            base + i + if i > 0 { extra } else { 0 }
        }
    };
    let slots = finite(new) - base;
    out.positions.resize(base + slots, [0.0; 4]);
    let firsts: Vec<usize> = counts
        .iter()
        .scan(0, |acc, c| {
            let first = *acc;
            *acc += c.1;
            Some(first)
        })
        .collect();
    let lens = counts
        .iter()
        .zip(&firsts)
        .map(|(c, &first)| finite(first + c.1) - finite(first));
    let parts = split_lengths(&mut out.positions[base..], lens);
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
    let written_shared = (extra == 1).then_some(base as u32 + 1);
    let shared = written_shared.or(pairs.shared_infinity());
    if first_error.is_none() {
        layout.open(out);
        let shared = shared.unwrap_or(FREE);
        let cap = 3 * (layout.lit + layout.behind);
        let (light_region, dark_region) = out.indices[layout.light_start..].split_at_mut(cap);
        let mut kept = split_lengths(light_region, counts.iter().map(|c| 3 * c.0));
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
        let dark = split_lengths(dark_region, dark_lens);
        kept.into_par_iter()
            .zip(reversed)
            .zip(dark)
            .enumerate()
            .for_each(|(k, ((kept, reversed), dark))| {
                let range = k * size..((k + 1) * size).min(triangles.len());
                let (mut l0, mut l1, mut d) = (0, 0, 0);
                for (t, &s) in triangles[range.clone()].iter().zip(&facing[range]) {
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
    pairs.record_emitted(slots, written_shared);
    match first_error {
        Some(e) => Err(e),
        None => Ok(layout.close(out)),
    }
}
