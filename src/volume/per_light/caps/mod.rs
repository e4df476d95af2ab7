//! Light and dark caps: the front and far ends of the volume, needed by
//! z-fail ("Carmack's reverse") and by any view whose near plane cuts the
//! volume.
//!
//! Follows Everitt and Kilgard (2002) for the closed scheme and Stich,
//! Wächter and Keller (GPU Gems 3 ch. 11) for the robust one:
//!
//! - closed scheme: the light cap is the lit faces as they are; the dark cap
//!   is the same faces projected to infinity with reversed winding;
//! - robust scheme: every face contributes — lit faces as they are, faces
//!   behind the light flipped — and its projection with the reverse of that
//!   winding closes it at infinity. Faces whose plane contains the light
//!   have shadows of zero volume and contribute nothing.
//!
//! A directional light projects every vertex to one point, so its dark cap
//! is empty and is not emitted.
//!
//! `rule.rs` holds the rule and the one-core writer, `chunked.rs` (feature
//! `parallel`) the writer that fills [`VolumeBuffers`] from chunks of faces
//! side by side, bit for bit the same.

#[cfg(feature = "parallel")]
mod chunked;
mod rule;

pub use self::rule::cap_winding;
use self::rule::emit_caps;
pub(crate) use self::rule::CapFaces;
#[cfg(feature = "parallel")]
use crate::split::PARALLEL_FACES;
use crate::volume::per_light::extrude::VertexPairs;
#[cfg(doc)]
use crate::volume::per_light::sink::VolumeBuffers;
use crate::volume::per_light::sink::{VolumeError, VolumeSink};

/// What the cap writer keeps between lights: with `parallel`, the chunked
/// writer's scratch and when to use it; without, nothing.
#[derive(Debug, Clone, Default)]
pub(crate) struct CapScratch {
    #[cfg(feature = "parallel")]
    chunked: chunked::ChunkScratch,
    /// Write on one core even on a large mesh: set by the many-lights
    /// paths when there are lights enough for every core.
    #[cfg(feature = "parallel")]
    pub(crate) one_core: bool,
    /// Test hook: the chunked writer on every mesh, whatever its size.
    #[cfg(feature = "parallel")]
    always_split: bool,
}

impl CapScratch {
    /// Test hook: the chunked writer on every mesh (still only into
    /// [`VolumeBuffers`] with more than one thread), in chunks of
    /// `faces_per_chunk` faces.
    #[cfg(all(feature = "parallel", any(test, feature = "test-hooks")))]
    pub(crate) fn split_in_chunks_of(&mut self, faces_per_chunk: usize) {
        self.always_split = true;
        self.chunked.chunk = Some(faces_per_chunk);
    }
}

/// Emits the light cap (and, for point lights, the dark cap) into `sink`
/// as [`emit_caps`] orders them; returns `(light_cap_triangles,
/// dark_cap_triangles, reversed_light_cap_triangles)`. With `parallel`, on
/// a mesh of at least [`PARALLEL_FACES`](crate::volume::PARALLEL_FACES)
/// faces, into [`VolumeBuffers`] and with more than one thread, the
/// chunked writer does it side by side, bit for bit the same.
pub(crate) fn write_caps<S: VolumeSink>(
    faces: CapFaces<'_>,
    pairs: &mut VertexPairs,
    sink: &mut S,
    scratch: &mut CapScratch,
) -> Result<(usize, usize, usize), VolumeError> {
    #[cfg(feature = "parallel")]
    if !scratch.one_core
        && (faces.triangles.len() >= PARALLEL_FACES || scratch.always_split)
        && rayon::current_num_threads() > 1
    {
        if let Some(out) = sink.buffers_mut() {
            return chunked::emit_caps_into(faces, pairs, out, &mut scratch.chunked);
        }
    }
    #[cfg(not(feature = "parallel"))]
    let _ = scratch;
    emit_caps(faces, pairs, sink)
}
