//! Volumes clamped to their receivers: the infinite volume cut by a plane
//! beyond every receiver its shadow can fall on, closed there.
//!
//! Follows Lloyd, Wendt, Govindaraju and Manocha, "CC Shadow Volumes"
//! (EGSR 2004): a shadow volume only has to cover the receivers, so the
//! fill beyond the last receiver is wasted, and a caster whose shadow
//! falls on no receiver needs no volume at all. Their clamping works per
//! light-space region; this is its simplest exact form, one plane per
//! caster and light, which keeps the volume watertight and every count in
//! front of the plane unchanged:
//!
//! - **The plane** ([`clamp_plane`]) is perpendicular to the axis `a` from
//!   the light to the caster's box (a directional light's travel
//!   direction), beyond the farthest point along `a` of every receiver box
//!   inside the caster's shadow frustum (the pyramid from the light through
//!   the caster's box, or the prism along a directional light): a small
//!   linear programme per receiver, solved exactly by visiting the
//!   vertices of the box cut by the frustum. A caster whose frustum meets
//!   no receiver is culled ([`Clamp::NoReceiver`]).
//! - **The cut** ([`clamp_volume`]) moves every vertex at infinity to where
//!   its ray from the light meets the plane. A central projection maps the
//!   segment of each side quad's far edge to a segment, so the clamped
//!   side quads are exactly the infinite ones cut at the plane and the
//!   moved dark cap is exactly the volume's cross-section there: the
//!   clamped volume is the infinite one ∩ the half-space, closed, with the
//!   same count at every point in front of the plane. A directional
//!   light's sides meet at one point at infinity, so they become quads and
//!   the light cap gets the dark cap it never needed.
//!
//! z-pass counts along the segments from the eye, which must not cross the
//! moved dark cap: the eye and every receiver whole must be in front of
//! the plane (`eye` in [`clamp_plane`]). Where the light is inside or beside the
//! caster's box (some corner not ahead of it along `a`) there is no such
//! plane and the volume stays infinite ([`Clamp::Infinite`]).

use glam::{DMat3, DVec3, Vec3};

use crate::light::Light;
use crate::volume::per_light::sink::{Part, VolumeBuffers, VolumeSink};

/// The half-space a clamped volume keeps: the points `x` with
/// `normal · x ≤ offset` (in `f64`: the plane is compared with receivers
/// far from the origin too).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClampPlane {
    /// The unit normal, pointing away from the light.
    pub normal: DVec3,
    /// The plane's offset along `normal`.
    pub offset: f64,
}

/// What [`clamp_plane`] decided for a caster and a light.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Clamp {
    /// Cut the volume at this plane ([`clamp_volume`]).
    Plane(ClampPlane),
    /// No plane bounds it (the light is inside or beside the caster's box,
    /// a box is not finite): draw the infinite volume.
    Infinite,
    /// The caster's shadow frustum meets no receiver: the volume changes
    /// no count on a receiver and need not be drawn.
    NoReceiver,
}

/// Why [`clamp_volume`] could not cut a volume at a plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ClampError {
    /// The ray of vertex `vertex` (of the volume's buffers) away from the
    /// light does not reach the plane ahead of the light: the plane was
    /// not made for this volume's caster and light.
    MissesPlane {
        /// The vertex, an index into the buffers' positions.
        vertex: u32,
    },
    /// The buffers' ranges or indices do not fit their positions.
    InvalidBuffers,
}

impl std::fmt::Display for ClampError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::MissesPlane { vertex } => write!(
                f,
                "vertex {vertex} of the volume extrudes away from the clamp plane: the plane was made for another caster or light"
            ),
            Self::InvalidBuffers => write!(f, "the volume's ranges or indices do not fit its positions"),
        }
    }
}

impl std::error::Error for ClampError {}

/// A half-space `n · x ≤ c`.
type Half = (DVec3, f64);

/// The corners of the box `(lo, hi)`.
fn corners(lo: DVec3, hi: DVec3) -> [DVec3; 8] {
    std::array::from_fn(|i| {
        DVec3::new(
            if i & 1 != 0 { hi.x } else { lo.x },
            if i & 2 != 0 { hi.y } else { lo.y },
            if i & 4 != 0 { hi.z } else { lo.z },
        )
    })
}

/// The largest `a · x` over the box `(lo, hi)` cut by the half-spaces
/// `cuts`, or `None` when they do not meet: the best vertex of the
/// polytope, among the points where three of its planes meet (a box's
/// coincident faces give singular triples, skipped; a flat box still has
/// its vertices where two of its side planes meet the flat one).
fn max_over(lo: DVec3, hi: DVec3, cuts: &[Half], a: DVec3) -> Option<f64> {
    // the two common cases first: a box wholly outside one cut, and one
    // wholly inside every cut (its best corner is the answer)
    let box_corners = corners(lo, hi);
    let slack = 1e-9 * lo.abs().max(hi.abs()).max_element().max(1.0);
    let mut inside = true;
    for &(n, c) in cuts {
        let tolerance = slack * n.length().max(1.0);
        let outside = box_corners
            .iter()
            .filter(|k| n.dot(**k) > c + tolerance)
            .count();
        if outside == 8 {
            return None;
        }
        inside &= outside == 0;
    }
    if inside {
        return box_corners.iter().map(|k| a.dot(*k)).reduce(f64::max);
    }
    let mut planes: Vec<Half> = Vec::with_capacity(6 + cuts.len());
    for (axis, (l, h)) in [
        (DVec3::X, (lo.x, hi.x)),
        (DVec3::Y, (lo.y, hi.y)),
        (DVec3::Z, (lo.z, hi.z)),
    ] {
        planes.push((axis, h));
        planes.push((-axis, -l));
    }
    planes.extend_from_slice(cuts);
    let scale = lo.abs().max(hi.abs()).max_element().max(1.0);
    let tolerance = 1e-9 * scale;
    let inside = |x: DVec3| {
        planes
            .iter()
            .all(|&(n, c)| n.dot(x) <= c + tolerance * n.length().max(1.0))
    };
    let mut best: Option<f64> = None;
    let n = planes.len();
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                let m = DMat3::from_cols(planes[i].0, planes[j].0, planes[k].0).transpose();
                let det = m.determinant();
                if det.abs()
                    < 1e-12 * planes[i].0.length() * planes[j].0.length() * planes[k].0.length()
                {
                    continue;
                }
                let x = m.inverse() * DVec3::new(planes[i].1, planes[j].1, planes[k].1);
                if x.is_finite() && inside(x) {
                    let v = a.dot(x);
                    best = Some(best.map_or(v, |b: f64| b.max(v)));
                }
            }
        }
    }
    best
}

/// The plane to clamp `light`'s volume of a caster with bounds `caster`
/// (`(min, max)`) to the receivers `receivers` (their boxes; include the
/// caster's own if it shadows itself). For a z-pass volume pass the `eye`:
/// z-pass counts along the segment from the eye to each visible point, so
/// the eye and every receiver whole, in the shadow or not, must be in
/// front of the plane; z-fail (`None`) needs only the receivers' parts in
/// the shadow.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{Light, volume::{clamp_plane, Clamp}};
/// let caster = (Vec3::new(-1.0, -1.0, 2.0), Vec3::new(1.0, 1.0, 3.0));
/// let ground = (Vec3::new(-10.0, -10.0, -0.1), Vec3::new(10.0, 10.0, 0.0));
/// let sun = Light::directional(Vec3::Z)?;
/// // the plane lies just below the ground: nothing below it can be in shadow
/// let Clamp::Plane(p) = clamp_plane(&sun, caster, &[caster, ground], None) else { panic!() };
/// assert_eq!(p.normal, glam::DVec3::NEG_Z);
/// assert!(p.offset > 0.1 && p.offset < 0.2); // 2 % of the shadow's depth below
/// // a receiver out of the shadow's way does not count
/// let aside = (Vec3::new(5.0, 5.0, -3.0), Vec3::new(6.0, 6.0, -2.0));
/// assert_eq!(clamp_plane(&sun, caster, &[aside], None), Clamp::NoReceiver);
/// # Ok::<(), shadow_volume::LightError>(())
/// ```
#[must_use]
pub fn clamp_plane(
    light: &Light,
    caster: (Vec3, Vec3),
    receivers: &[(Vec3, Vec3)],
    eye: Option<Vec3>,
) -> Clamp {
    let (lo, hi) = (caster.0.as_dvec3(), caster.1.as_dvec3());
    if !(lo.is_finite() && hi.is_finite()) || lo.cmpgt(hi).any() {
        return Clamp::Infinite;
    }
    let box_corners = corners(lo, hi);
    let l = light.homogeneous().as_dvec4();
    // the axis, the origin distances are measured from, and the frustum
    let (a, origin) = if light.is_point() {
        let at = l.truncate() / l.w;
        let Some(a) = ((lo + hi) * 0.5 - at).try_normalize() else {
            return Clamp::Infinite;
        };
        (a, at)
    } else {
        let Some(a) = (-l.truncate()).try_normalize() else {
            return Clamp::Infinite;
        };
        (a, DVec3::ZERO)
    };
    let u = a.any_orthonormal_vector();
    let w = a.cross(u);
    let along: Vec<f64> = box_corners.iter().map(|k| a.dot(*k - origin)).collect();
    let near = along.iter().copied().fold(f64::MAX, f64::min);
    let mut cuts: Vec<Half> = Vec::with_capacity(5);
    if light.is_point() {
        // every corner ahead of the light, or there is no pyramid
        let extent = (hi - lo)
            .max_element()
            .max(origin.abs().max_element())
            .max(1.0);
        if near <= 1e-9 * extent {
            return Clamp::Infinite;
        }
        for side in [u, w] {
            let slopes = box_corners
                .iter()
                .map(|k| side.dot(*k - origin) / a.dot(*k - origin));
            let (s0, s1) = slopes.fold((f64::MAX, f64::MIN), |(p, q), s| (p.min(s), q.max(s)));
            // s0 ≤ side·d / a·d ≤ s1 for d = x − origin, a·d > 0
            let n1 = side - s1 * a;
            cuts.push((n1, n1.dot(origin)));
            let n0 = s0 * a - side;
            cuts.push((n0, n0.dot(origin)));
        }
    } else {
        for side in [u, w] {
            let s = box_corners.iter().map(|k| side.dot(*k));
            let (s0, s1) = s.fold((f64::MAX, f64::MIN), |(p, q), s| (p.min(s), q.max(s)));
            cuts.push((side, s1));
            cuts.push((-side, -s0));
        }
    }
    // the shadow starts at the caster's near side
    cuts.push((-a, -(near + a.dot(origin))));
    let mut finite = Vec::with_capacity(receivers.len());
    for r in receivers {
        let (rlo, rhi) = (r.0.as_dvec3(), r.1.as_dvec3());
        if !(rlo.is_finite() && rhi.is_finite()) {
            return Clamp::Infinite;
        }
        if !rlo.cmpgt(rhi).any() {
            finite.push((rlo, rhi));
        }
    }
    // The plane's normal: the axis, or a box axis (a ground's), whichever
    // gives the shortest rays from the caster's corners to the plane. Rays
    // must cross it at a useful angle (cos ≥ MIN_COSINE).
    const MIN_COSINE: f64 = 0.05;
    let dirs: Vec<DVec3> = if light.is_point() {
        box_corners
            .iter()
            .map(|k| (*k - origin).normalize())
            .collect()
    } else {
        vec![a]
    };
    let mut best: Option<(f64, ClampPlane)> = None;
    let mut reached = false;
    for n in [
        a,
        DVec3::X,
        DVec3::NEG_X,
        DVec3::Y,
        DVec3::NEG_Y,
        DVec3::Z,
        DVec3::NEG_Z,
    ] {
        if dirs.iter().any(|d| n.dot(*d) < MIN_COSINE) {
            continue;
        }
        let Some(reach) = finite
            .iter()
            .filter_map(|&(rlo, rhi)| max_over(rlo, rhi, &cuts, n))
            .map(|m| m - n.dot(origin))
            .reduce(f64::max)
        else {
            continue;
        };
        reached = true;
        // z-pass counts along the segment from the eye to each visible
        // point, which must not cross the moved dark cap: every receiver,
        // in the shadow or not, and the eye in front of the plane
        let reach = match eye {
            None => reach,
            Some(e) => finite
                .iter()
                .flat_map(|&(rlo, rhi)| corners(rlo, rhi))
                .chain([e.as_dvec3()])
                .map(|x| n.dot(x - origin))
                .fold(reach, f64::max),
        };
        let along: Vec<f64> = box_corners.iter().map(|k| n.dot(*k - origin)).collect();
        let n_near = along.iter().copied().fold(f64::MAX, f64::min);
        let n_far = along.iter().copied().fold(f64::MIN, f64::max);
        // beyond the caster too (its own caps must stay whole), and a
        // margin beyond the last receiver so that no surface is near the
        // plane (where the counts would come to a depth tie)
        let reach = reach.max(n_far);
        let margin =
            MARGIN * (reach - n_near).max(0.0) + 1e-6 * reach.abs().max(n_far - n_near).max(1e-30);
        let distance = reach + margin;
        if !distance.is_finite() {
            continue;
        }
        // the rays from the caster's corners to the plane, summed
        let cost: f64 = box_corners
            .iter()
            .zip(&along)
            .map(|(k, &at)| {
                let d = if light.is_point() {
                    (*k - origin).normalize()
                } else {
                    a
                };
                (distance - at) / n.dot(d)
            })
            .sum();
        if best.is_none_or(|(c, _)| cost < c) {
            best = Some((
                cost,
                ClampPlane {
                    normal: n,
                    offset: distance + n.dot(origin),
                },
            ));
        }
    }
    match best {
        Some((_, plane)) => Clamp::Plane(plane),
        None if !reached
            && finite
                .iter()
                .all(|&(rlo, rhi)| max_over(rlo, rhi, &cuts, a).is_none()) =>
        {
            Clamp::NoReceiver
        }
        None => Clamp::Infinite,
    }
}

/// How far beyond the last receiver the plane lies, as a fraction of the
/// shadow's depth from the caster's near side: enough that no receiver's
/// surface comes near a depth tie with the moved dark cap.
const MARGIN: f64 = 0.02;

/// `buffers` (a volume of `light`, as the builder lays it out) cut at
/// `plane`: every vertex at infinity moved to where its ray from the
/// light meets the plane, a directional light's side triangles made
/// quads and its dark cap added. The parts keep their order and ranges'
/// meaning (sides, light cap with its reversed run last, dark cap).
///
/// # Errors
///
/// [`ClampError::MissesPlane`] when a vertex's ray does not reach the plane
/// ahead of the light (a plane made for another caster or light),
/// [`ClampError::InvalidBuffers`] when the ranges or indices do not fit.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, watertight, Caster, Light, VolumeBuilder, VolumeOptions};
/// use shadow_volume::volume::{clamp_plane, clamp_volume, Clamp};
/// let caster = Caster::new(&shapes::cube(Vec3::new(0.0, 0.0, 2.0), Vec3::ONE));
/// let ground = (Vec3::new(-5.0, -5.0, -0.1), Vec3::new(5.0, 5.0, 0.0));
/// let light = Light::point(Vec3::new(0.3, 0.2, 6.0))?;
/// let v = VolumeBuilder::new().build_buffers(&caster, light, &VolumeOptions::DEFAULT)?;
/// let bounds = caster.bounds().unwrap();
/// let Clamp::Plane(plane) = clamp_plane(&light, bounds, &[bounds, ground], None) else { panic!() };
/// let clamped = clamp_volume(&v, &light, &plane)?;
/// assert!(clamped.positions.iter().all(|p| p[3] == 1.0)); // nothing at infinity
/// assert!(watertight::check_closed(&clamped.positions, &clamped.indices).is_watertight());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn clamp_volume(
    buffers: &VolumeBuffers,
    light: &Light,
    plane: &ClampPlane,
) -> Result<VolumeBuffers, ClampError> {
    let b = buffers;
    let n = b.positions.len();
    let range = |r: &std::ops::Range<u32>| -> Result<&[u32], ClampError> {
        b.indices
            .get(r.start as usize..r.end as usize)
            .ok_or(ClampError::InvalidBuffers)
    };
    let (sides, light_cap, dark_cap) =
        (range(&b.sides)?, range(&b.light_cap)?, range(&b.dark_cap)?);
    if b.indices.iter().any(|&i| i as usize >= n)
        || b.reversed_light_cap.start < b.light_cap.start
        || b.reversed_light_cap.end > b.light_cap.end
    {
        return Err(ClampError::InvalidBuffers);
    }
    let l = light.homogeneous().as_dvec4();
    let (a, c) = (plane.normal, plane.offset);
    // where the ray from the light through (or along) `d` meets the plane:
    // from the finite point `from` along the direction `d`
    let project = |from: DVec3, d: DVec3, vertex: u32| -> Result<[f32; 4], ClampError> {
        let along = a.dot(d);
        let t = (c - a.dot(from)) / along;
        let x = from + d * t;
        if !(along > 0.0 && t >= 0.0 && x.is_finite()) {
            return Err(ClampError::MissesPlane { vertex });
        }
        let x = x.as_vec3();
        Ok([x.x, x.y, x.z, 1.0])
    };
    let mut out = VolumeBuffers::default();
    out.begin(2 * n, b.indices.len());
    for (i, p) in b.positions.iter().enumerate() {
        let q = if p[3] != 0.0 || !light.is_point() {
            *p // a directional light's point at infinity is replaced below
        } else {
            let d = DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
            project(l.truncate() / l.w, d, i as u32)?
        };
        out.add_vertex(q);
    }
    if light.is_point() {
        for t in sides.chunks_exact(3) {
            out.add_triangle(Part::Sides, t[0], t[1], t[2]);
        }
        for (k, t) in light_cap.chunks_exact(3).enumerate() {
            if b.light_cap.start as usize + 3 * k == b.reversed_light_cap.start as usize {
                out.begin_reversed_light_cap();
            }
            out.add_triangle(Part::LightCap, t[0], t[1], t[2]);
        }
        for t in dark_cap.chunks_exact(3) {
            out.add_triangle(Part::DarkCap, t[0], t[1], t[2]);
        }
        out.end();
        return Ok(out);
    }
    // A directional light: each finite vertex gets its copy on the plane,
    // along the light's travel direction, on first use.
    let travel = -l.truncate();
    let mut copies = vec![u32::MAX; n];
    let mut copy = |out: &mut VolumeBuffers, v: u32| -> Result<u32, ClampError> {
        if copies[v as usize] == u32::MAX {
            let p = b.positions[v as usize];
            let from = DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
            copies[v as usize] = out.add_vertex(project(from, travel, v)?);
        }
        Ok(copies[v as usize])
    };
    let at_infinity = |v: u32| b.positions[v as usize][3] == 0.0;
    for t in sides.chunks_exact(3) {
        // the builder's forms: (p, q, ∞) for m > 0, (∞, p, q) for m < 0;
        // as quads they are the point light's (p, q, q′), (p, q′, p′) and
        // (q′, p′, p), (q′, p, q)
        match [t[0], t[1], t[2]].map(at_infinity) {
            [false, false, true] => {
                let (p, q) = (t[0], t[1]);
                let (pc, qc) = (copy(&mut out, p)?, copy(&mut out, q)?);
                out.add_triangle(Part::Sides, p, q, qc);
                out.add_triangle(Part::Sides, p, qc, pc);
            }
            [true, false, false] => {
                let (p, q) = (t[1], t[2]);
                let (pc, qc) = (copy(&mut out, p)?, copy(&mut out, q)?);
                out.add_triangle(Part::Sides, qc, pc, p);
                out.add_triangle(Part::Sides, qc, p, q);
            }
            [false, false, false] => out.add_triangle(Part::Sides, t[0], t[1], t[2]),
            _ => return Err(ClampError::InvalidBuffers),
        }
    }
    let mut projected = Vec::with_capacity(light_cap.len());
    for (k, t) in light_cap.chunks_exact(3).enumerate() {
        if b.light_cap.start as usize + 3 * k == b.reversed_light_cap.start as usize {
            out.begin_reversed_light_cap();
        }
        if t.iter().any(|&v| at_infinity(v)) {
            return Err(ClampError::InvalidBuffers);
        }
        out.add_triangle(Part::LightCap, t[0], t[1], t[2]);
        projected.push([t[0], t[1], t[2]]);
    }
    // the dark cap: the light cap moved to the plane, reversed
    for t in projected {
        let [x, y, z] = [
            copy(&mut out, t[0])?,
            copy(&mut out, t[1])?,
            copy(&mut out, t[2])?,
        ];
        out.add_triangle(Part::DarkCap, x, z, y);
    }
    out.end();
    Ok(out)
}
