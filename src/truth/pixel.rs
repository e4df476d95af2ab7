//! One sample of the view: the ray through a point of the image, its
//! visible surface (the closest front face), each light's expected stencil
//! count along it, and whether the surface sees each light.

use glam::{DVec3, Vec3};

use crate::light::Light;
use crate::mesh::NO_INDEX;
use crate::predicates::homogeneous::Crossing;
use crate::predicates::{coplanar, orient_light};
use crate::volume::per_view::cap_bias::cap_depth;

use super::band::{F_DEGENERATE, F_SHADOW, F_SURFACE, F_UNLIT};
use super::count::{xyz, VolTri, RIM_DEPTH, TIE_PIXELS, TIE_RELATIVE, TILE};
use super::ray::Cull;
use super::surface::{segment_start, OnSurface};
use super::GroundTruth;

impl GroundTruth {
    /// Ray parameter of the near plane (clip z = w) along `d`.
    fn t_near(&self, d: Vec3) -> f64 {
        let r = self.near_row;
        let e = self.eye.as_dvec3();
        let at_eye = r.truncate().dot(e) + r.w;
        let slope = r.truncate().dot(d.as_dvec3());
        if slope == 0.0 {
            0.0
        } else {
            (-at_eye / slope).max(0.0)
        }
    }

    /// Where along the ray `d` a light cap crossed at `t` counts, drawn
    /// with the cap depth bias: the distance whose depth is the cap's
    /// depth there moved by [`cap_depth`], with the cap's depth change per
    /// pixel across and down as the fragment shader's derivatives see it
    /// (its plane met by the neighbouring pixels' rays). Infinity where the
    /// bias takes the depth to 0.
    fn cap_t(&self, tri: &VolTri, d: DVec3, t: f64) -> f64 {
        let (zr, wr) = self.depth_rows;
        let e = self.eye.as_dvec3();
        let depth_at = |dir: DVec3, t: f64| {
            let p = e + dir * t;
            (zr.truncate().dot(p) + zr.w) / (wr.truncate().dot(p) + wr.w)
        };
        let on_plane = |dir: DVec3| depth_at(dir, -tri.nx / tri.forms[0].dot(dir));
        let depth = depth_at(d, t);
        let (dx, dy) = self.steps;
        let slope = (on_plane(d + dx) - depth)
            .abs()
            .max((on_plane(d + dy) - depth).abs());
        let biased = cap_depth(depth, slope);
        if biased.is_nan() || biased <= 0.0 {
            return f64::INFINITY;
        }
        // depth(t) = (A + tB) / (C + tD) along the ray, solved for t
        let (a, b) = (zr.truncate().dot(e) + zr.w, zr.truncate().dot(d));
        let (c, dd) = (wr.truncate().dot(e) + wr.w, wr.truncate().dot(d));
        let at = (a - biased * c) / (biased * dd - b);
        if at.is_finite() {
            at
        } else {
            f64::INFINITY
        }
    }

    /// Evaluates one sample at pixel coordinates `(sx, sy)`: the hit object
    /// and per light `(count, flags, model)`. At a pixel `centre` (the point
    /// the rasteriser samples) the snapping rule of the band applies, and
    /// the independent count is computed where the light has a model (0
    /// otherwise); `scratch` holds its per-object crossings.
    pub(super) fn sample(
        &self,
        sx: f64,
        sy: f64,
        unclipped: bool,
        centre: bool,
        scratch: &mut Vec<i32>,
        out: &mut [(i32, u8, i32)],
    ) -> u32 {
        let d = self.view.ray(sx, sy);
        let eye4 = self.eye.extend(1.0).to_array();
        let t_near = self.t_near(d);
        let t_min = if unclipped { 0.0 } else { t_near as f32 };
        let hit = self
            .primary
            .closest_hit_culled(self.eye, d, t_min, f32::INFINITY, Cull::Back);
        let (dx, dy) = self.steps;
        let mut hit_grad = 0.0;
        let (object, hit_tri, hit_t, point) = match hit {
            Some(h) => {
                let [a, b, c] = self.tri_positions[h.triangle as usize];
                let (a64, b64, c64) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
                let n = (b64 - a64).cross(c64 - a64);
                let denom = n.dot(d.as_dvec3());
                let t = if denom != 0.0 {
                    n.dot(a64 - self.eye.as_dvec3()) / denom
                } else {
                    f64::from(h.t)
                };
                // t = n·(a − e) / n·d, so |∇t| = t |(n·dx, n·dy)| / |n·d|
                hit_grad = (t * n.dot(dx).hypot(n.dot(dy)) / denom).abs();
                let (u, v) = (f64::from(h.u), f64::from(h.v));
                let p = a64 + (b64 - a64) * u + (c64 - a64) * v;
                (
                    self.tri_object[h.triangle as usize],
                    h.triangle,
                    t,
                    Some(p.as_vec3()),
                )
            }
            None => (NO_INDEX, NO_INDEX, f64::INFINITY, None),
        };
        let tx = ((sx / TILE as f64) as usize).min(self.tiles_x - 1);
        let ty = ((sy / TILE as f64) as usize).min(self.tiles_y - 1);
        let tile = ty * self.tiles_x + tx;
        let key = |t: f64| if unclipped { t.max(t_near) } else { t };
        let hit_key = key(hit_t);
        for (light, slot) in self.lights.iter().zip(out.iter_mut()) {
            let mut count = 0i32;
            let mut flags = 0u8;
            for &k in &light.bins[tile] {
                let tri = &light.tris[k as usize];
                if tri.rim.contains(&true) && hit_t.is_finite() && tri.near_rim(d.as_dvec3()) {
                    // a tie only where the rim lies on the visible surface
                    let lambda = tri.forms[0].dot(d.as_dvec3());
                    let t = -tri.nx / lambda;
                    if (t - hit_t).abs() <= RIM_DEPTH * hit_t {
                        flags |= F_DEGENERATE;
                    }
                }
                if centre && tri.near_edge(d.as_dvec3()) {
                    // the rasteriser's snapped vertices decide this side
                    flags |= F_DEGENERATE;
                }
                let (crossing, lambda) = tri.classify(d, eye4);
                let s = match crossing {
                    Crossing::Miss => continue,
                    Crossing::Degenerate => {
                        flags |= F_DEGENERATE;
                        continue;
                    }
                    Crossing::Cross(s) => s,
                };
                let beyond =
                    if hit_tri != NO_INDEX && tri.coincident == self.tri_class[hit_tri as usize] {
                        true
                    } else {
                        let t = if tri.infinite || lambda == 0.0 {
                            f64::INFINITY
                        } else {
                            -tri.nx / lambda
                        };
                        if !unclipped && t < t_near {
                            // clipped away by the near plane
                            continue;
                        }
                        let unbiased = t;
                        let t = if tri.cap {
                            self.cap_t(tri, d.as_dvec3(), t)
                        } else {
                            t
                        };
                        if tri.cap
                            && hit_t.is_finite()
                            && key(unbiased) < hit_key
                            && key(t) >= hit_key
                            && !coplanar(
                                self.tri_positions[hit_tri as usize],
                                &[xyz(tri.a), xyz(tri.b), xyz(tri.c)],
                            )
                        {
                            // the bias put behind the surface a cap in front
                            // of it that is not in its plane: a gap thinner
                            // than the bias, which the shadow ray sees
                            flags |= F_DEGENERATE;
                        }
                        if t.is_finite() && hit_t.is_finite() {
                            // a depth tie: the order of crossing and surface
                            // would flip within TIE_PIXELS of the centre
                            let grad = (t * tri.grads[0] / lambda).abs();
                            let slack = TIE_PIXELS * (grad + hit_grad) + TIE_RELATIVE * hit_t;
                            if (t - hit_t).abs() <= slack {
                                flags |= F_DEGENERATE;
                            }
                        }
                        key(t) >= hit_key
                    };
                if tri.zfail {
                    if beyond {
                        count += s;
                    }
                } else if !beyond {
                    count -= s;
                }
            }
            if let Some(p) = point {
                flags |= F_SURFACE;
                let [a, b, c] = self.tri_positions[hit_tri as usize];
                if light.light.is_point() && orient_light(a, b, c, light.light.homogeneous()) == 0 {
                    // the light lies in the visible face's plane: it grazes
                    // the surface, which receives no light either way, and
                    // the shadow is a tie the boundary band holds
                    flags |= F_DEGENERATE;
                }
                let apex = light.light.homogeneous().truncate().as_dvec3();
                let unlit = light
                    .light
                    .cone()
                    .is_some_and(|cone| !cone.lights(apex, p.as_dvec3()));
                if unlit {
                    flags |= F_UNLIT;
                } else {
                    match self.shadowed(p, hit_tri, object, light.light) {
                        Some(true) => flags |= F_SHADOW,
                        Some(false) => {}
                        None => flags |= F_DEGENERATE,
                    }
                }
            }
            let mut model = 0;
            if let (true, Some(m), Some(faces), Some(p)) =
                (centre, &light.model, &self.model, point)
            {
                scratch.clear();
                scratch.resize(self.casts.len(), 0);
                let on = OnSurface {
                    class: faces.class_of(hit_tri),
                    plane: self.tri_positions[hit_tri as usize],
                    view: (d, hit_t as f32),
                };
                faces.count(&self.model_scene(), m, p, Some(&on), light.light, scratch);
                model = m.total(scratch);
            }
            *slot = (count, flags, model);
        }
        object
    }

    /// The shadow truth at `p` on scene triangle `tri` of `object`: `None`
    /// when the only occluder lies within a relative [`LIGHT_TIE`] of a
    /// point light — a light on (or at rounding distance from) a caster's
    /// surface, where the segment grazes that surface at its end, a tie
    /// the boundary band holds.
    fn shadowed(&self, p: Vec3, tri: u32, object: u32, light: Light) -> Option<bool> {
        let l = light.homogeneous();
        let [a, b, c] = self.tri_positions[tri as usize];
        if self.casts.get(object as usize).copied().unwrap_or(false) && orient_light(a, b, c, l) < 0
        {
            return Some(true); // attached shadow
        }
        let skip = self
            .caster_index
            .get(tri as usize)
            .copied()
            .filter(|&i| i != NO_INDEX);
        // the faces in the visible face's plane hold the point or miss the
        // segment: none of them shadows it (the cap bias's rule)
        let keep = |i: u32, t: &[Vec3; 3]| Some(i) != skip && !coplanar([a, b, c], t);
        let d = if light.is_point() {
            l.truncate() - p
        } else {
            l.truncate()
        };
        let start = segment_start([a, b, c], p, d, l, self.eye);
        if light.is_point() {
            let end = 1.0 - LIGHT_TIE;
            if start >= end {
                None
            } else if self.casters.any_hit_where(p, d, start, end, keep) {
                Some(true)
            } else if self.casters.any_hit_where(p, d, end, 1.0, keep) {
                None
            } else {
                Some(false)
            }
        } else {
            Some(self.casters.any_hit_where(p, d, start, f32::INFINITY, keep))
        }
    }
}

/// Occluders this close to a point light (as a fraction of the segment)
/// are ties, not shadows: 2⁻²⁰, a few `f32` ulps of the light's distance.
const LIGHT_TIE: f32 = 1.0 / (1u32 << 20) as f32;
