//! The cap rule ([`cap_winding`], [`cap_triples`]) and the one-core cap
//! writer whose order every other writer reproduces ([`emit_caps`]).

use glam::Vec3;

use crate::vocabulary::Facing;
use crate::volume::per_light::extrude::VertexPairs;
use crate::volume::per_light::sink::{Part, VolumeError, VolumeSink};

/// The cap rule, the one place it is written: the winding a face with
/// this facing contributes to the light cap — `Some(false)` as is,
/// `Some(true)` flipped, `None` not at all (its dark-cap copy has the
/// reverse winding). Lit faces always contribute; faces behind the light
/// only in the robust scheme; faces in the light's plane never.
///
/// ```
/// use shadow_volume::{Facing, volume::cap_winding};
/// assert_eq!(cap_winding(Facing::Lit, false), Some(false));
/// assert_eq!(cap_winding(Facing::Behind, true), Some(true));
/// assert_eq!(cap_winding(Facing::Behind, false), None);
/// assert_eq!(cap_winding(Facing::InPlane, true), None);
/// ```
#[inline]
#[must_use]
pub fn cap_winding(facing: Facing, robust: bool) -> Option<bool> {
    match facing {
        Facing::Lit => Some(false),
        Facing::Behind if robust => Some(true),
        _ => None,
    }
}

/// What a cap writer reads: the caster's faces, their facing for this
/// light, its welded positions, the scheme and the light's kind.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CapFaces<'a> {
    pub triangles: &'a [[u32; 3]],
    pub facing: &'a [Facing],
    pub positions: &'a [Vec3],
    /// robust scheme (faces behind the light in the cap, reversed)
    pub robust: bool,
    /// directional light (no dark cap)
    pub directional: bool,
}

/// Emits the light cap (and, for point lights, the dark cap) into `sink`;
/// returns `(light_cap_triangles, dark_cap_triangles,
/// reversed_light_cap_triangles)`.
///
/// The light cap comes in two runs: the faces that keep their vertex
/// order (lit faces), then — robust scheme only, announced by
/// [`VolumeSink::begin_reversed_light_cap`] — the faces behind the light
/// entered reversed, so a renderer can draw the second run in the face's
/// own vertex order with the opposite front face. The dark cap follows in
/// face order.
pub(crate) fn emit_caps<S: VolumeSink>(
    faces: CapFaces<'_>,
    pairs: &mut VertexPairs,
    sink: &mut S,
) -> Result<(usize, usize, usize), VolumeError> {
    let CapFaces {
        triangles,
        facing,
        positions,
        robust,
        directional,
    } = faces;
    let mut light = 0;
    let mut reversed = 0;
    for run in [false, true] {
        if run {
            if !robust {
                break;
            }
            sink.begin_reversed_light_cap();
        }
        for (t, &s) in triangles.iter().zip(facing) {
            if cap_winding(s, robust) != Some(run) {
                continue;
            }
            let (a, _) = pairs.pair(t[0], positions, sink)?;
            let (b, _) = pairs.pair(t[1], positions, sink)?;
            let (c, _) = pairs.pair(t[2], positions, sink)?;
            let ([a, b, c], _) = cap_triples([a, b, c], [0; 3], run);
            sink.add_triangle(Part::LightCap, a, b, c);
            reversed += usize::from(run);
            light += 1;
        }
    }
    if directional {
        return Ok((light, 0, reversed));
    }
    let mut dark = 0;
    for (t, &s) in triangles.iter().zip(facing) {
        if let Some(flip) = cap_winding(s, robust) {
            let (_, a) = pairs.pair(t[0], positions, sink)?;
            let (_, b) = pairs.pair(t[1], positions, sink)?;
            let (_, c) = pairs.pair(t[2], positions, sink)?;
            let (_, [a, b, c]) = cap_triples([0; 3], [a, b, c], flip);
            sink.add_triangle(Part::DarkCap, a, b, c);
            dark += 1;
        }
    }
    Ok((light, dark, reversed))
}

/// The light-cap and dark-cap triples of a cap face `(a, b, c)` with
/// finite ids `f` and infinite ids `i`, `flip` as [`cap_winding`] says:
/// the one place the caps' windings are written (the light cap keeps the
/// face's order or reverses it, the dark cap takes the opposite).
#[inline]
pub(crate) fn cap_triples(f: [u32; 3], i: [u32; 3], flip: bool) -> ([u32; 3], [u32; 3]) {
    if flip {
        ([f[0], f[2], f[1]], i)
    } else {
        (f, [i[0], i[2], i[1]])
    }
}
