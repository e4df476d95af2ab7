//! The visible point as the tie rules see it ([`OnSurface`]) and the
//! rounding rule ([`segment_start`]): written once, used by the shadow ray
//! (`pixel.rs`) and the independent count (`model.rs`). docs/accuracy.md,
//! "Ties".

use glam::Vec3;

use crate::predicates::orient_light;

/// The visible surface at a point, as the tie rule needs it: the visible
/// triangle's position-set class and positions (its plane), and the view
/// ray (direction, distance) that meets it there.
pub(super) struct OnSurface {
    pub(super) class: u32,
    pub(super) plane: [Vec3; 3],
    pub(super) view: (Vec3, f32),
}

/// Where the segment from the visible point `p` (seen from `eye`, on the
/// plane of triangle `plane`) along `d` towards the light `l` starts being
/// able to meet an occluder — the rounding rule of docs/accuracy.md
/// ("Ties"), for the shadow ray and the independent count alike:
///
/// - where it leaves the far side of the plane, when the rounded `p` lies
///   strictly on the other side of it than the light: the exact point lies
///   in the plane, so the exact segment never visits that side, and a face
///   the rounded one meets there (the neighbour beyond an edge the light
///   grazes, met from inside the solid) is no occluder;
/// - and no nearer than the point's rounding, [`SURFACE_TIE`] of the larger
///   coordinate of `p` or `eye` (`p` is the eye plus a distance along the
///   view ray, in `f32`): a thin sheet whose sides are an ulp apart does
///   not shadow itself, nor does a floor 10⁻⁵ above a block's base at 500
///   units.
pub(super) fn segment_start(plane: [Vec3; 3], p: Vec3, d: Vec3, l: glam::Vec4, eye: Vec3) -> f32 {
    let near = SURFACE_TIE * p.abs().max_element().max(eye.abs().max_element()) / d.length();
    let [a, b, c] = plane;
    let light_side = orient_light(a, b, c, l);
    let p_side = orient_light(a, b, c, p.extend(1.0));
    let mut on_plane = 0.0;
    if light_side != 0 && p_side != 0 && p_side != light_side {
        let n = (b - a).as_dvec3().cross((c - a).as_dvec3());
        let t = n.dot(a.as_dvec3() - p.as_dvec3()) / n.dot(d.as_dvec3());
        if t.is_finite() {
            on_plane = t.max(0.0) as f32;
        }
    }
    on_plane.max(near)
}

/// The point's rounding, as a fraction of its larger coordinate or the
/// eye's: 2⁻²² (a few `f32` ulps). See [`segment_start`].
const SURFACE_TIE: f32 = 1.0 / (1u32 << 22) as f32;
