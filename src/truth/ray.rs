//! The watertight ray/triangle test the CPU ground truth casts with.
//!
//! Follows
//!
//! - Woop, Benthin and Wald, "Watertight Ray/Triangle Intersection"
//!   (JCGT 2(1), 2013): the ray is sheared so it runs along +z, the edge
//!   functions are evaluated in the sheared 2D frame, and an edge function
//!   that rounds to exactly zero in `f32` is recomputed in `f64` (where the
//!   products of `f32` values are exact). The two triangles sharing an edge
//!   see that edge function with exactly opposite signs, so no ray slips
//!   between them;
//! - a tie-breaking rule on top of it (the rasterisers' "top-left" idea,
//!   written as a symbolic perturbation of the ray by `(ε, ε²)` in the
//!   sheared frame): when an edge function is exactly zero the hit counts
//!   for only one side, so a ray through a shared edge or vertex of a
//!   consistently oriented mesh hits exactly one triangle.
//!
//! Triangles with a non-finite vertex or an index out of range are left
//! out; degenerate (zero-area) triangles are never hit.
//!
//! ```
//! use glam::Vec3;
//! use shadow_volume::truth::{intersect_triangle, Cull};
//! let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
//! let hit = intersect_triangle(Vec3::new(0.25, 0.25, 1.0), Vec3::NEG_Z, tri, 0.0, 2.0, Cull::Back);
//! assert!(hit.is_some_and(|h| (h.t - 1.0).abs() < 1e-6));
//! // seen from below, the counter-clockwise triangle is a back face
//! assert!(intersect_triangle(Vec3::new(0.25, 0.25, -1.0), Vec3::Z, tri, 0.0, 2.0, Cull::Back).is_none());
//! ```

use glam::Vec3;

/// Which triangles a ray ignores by their orientation.
///
/// ```
/// use shadow_volume::truth::Cull;
/// assert_eq!(Cull::default(), Cull::None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Cull {
    /// Both sides are hit.
    #[default]
    None,
    /// Triangles seen from behind (clockwise from the ray's origin: the
    /// normal `(b − a) × (c − a)` points along the ray) are ignored — what
    /// a rasteriser with counter-clockwise front faces and back-face
    /// culling draws.
    Back,
}

/// A ray's closest hit: distance along the ray (in units of the direction's
/// length), the triangle's index in the list given to [`Bvh::new`](super::Bvh::new), and
/// barycentric coordinates: the point is `(1 − u − v)·a + u·b + v·c`.
///
/// ```
/// use shadow_volume::truth::Hit;
/// let h = Hit { t: 1.0, triangle: 3, u: 0.25, v: 0.5 };
/// assert!(h.u + h.v <= 1.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit: `origin + t·dir`.
    pub t: f32,
    /// Index of the triangle in the slice given to [`Bvh::new`](super::Bvh::new).
    pub triangle: u32,
    /// Barycentric weight of the triangle's second vertex.
    pub u: f32,
    /// Barycentric weight of the triangle's third vertex.
    pub v: f32,
}

/// The hit of one ray with one triangle (see [`intersect_triangle`]).
///
/// ```
/// use shadow_volume::truth::TriangleHit;
/// let h = TriangleHit { t: 2.0, u: 0.1, v: 0.2 };
/// assert_eq!(h.t, 2.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleHit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Barycentric weight of the second vertex.
    pub u: f32,
    /// Barycentric weight of the third vertex.
    pub v: f32,
}

/// The ray's shear of Woop et al., computed once per ray.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ray {
    org: Vec3,
    dir: Vec3,
    inv: Vec3,
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f32,
    sy: f32,
    sz: f32,
}

impl Ray {
    pub(crate) fn new(org: Vec3, dir: Vec3) -> Option<Self> {
        if !org.is_finite() || !dir.is_finite() || dir == Vec3::ZERO {
            return None;
        }
        let a = dir.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Keep the winding: a mirrored frame would flip every edge sign.
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        Some(Self {
            org,
            dir,
            inv: Vec3::ONE / dir,
            kx,
            ky,
            kz,
            sx: dir[kx] / dir[kz],
            sy: dir[ky] / dir[kz],
            sz: 1.0 / dir[kz],
        })
    }

    /// Woop et al.'s test with `f64` fallback for zero edge functions and
    /// the `(ε, ε²)` tie-break; hits with `t_min < t < t_max` only.
    pub(crate) fn triangle(
        &self,
        tri: &[Vec3; 3],
        t_min: f32,
        t_max: f32,
        cull: Cull,
    ) -> Option<TriangleHit> {
        let (kx, ky, kz) = (self.kx, self.ky, self.kz);
        let a = tri[0] - self.org;
        let b = tri[1] - self.org;
        let c = tri[2] - self.org;
        let ax = a[kx] - self.sx * a[kz];
        let ay = a[ky] - self.sy * a[kz];
        let bx = b[kx] - self.sx * b[kz];
        let by = b[ky] - self.sy * b[kz];
        let cx = c[kx] - self.sx * c[kz];
        let cy = c[ky] - self.sy * c[kz];
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        if u == 0.0 || v == 0.0 || w == 0.0 {
            let d = |p: f32, q: f32, r: f32, s: f32| {
                (f64::from(p) * f64::from(q) - f64::from(r) * f64::from(s)) as f32
            };
            // The f64 difference of exact products has the true sign; the
            // rounding to f32 keeps it (a non-zero f64 may round to a
            // subnormal or zero only below f32's range, where the sign is
            // carried by the tie-break below).
            let (u64_, v64, w64) = (
                f64::from(cx) * f64::from(by) - f64::from(cy) * f64::from(bx),
                f64::from(ax) * f64::from(cy) - f64::from(ay) * f64::from(cx),
                f64::from(bx) * f64::from(ay) - f64::from(by) * f64::from(ax),
            );
            u = d(cx, by, cy, bx);
            v = d(ax, cy, ay, cx);
            w = d(bx, ay, by, ax);
            // Keep the exact sign where rounding to f32 lost it.
            u = keep_sign(u, u64_);
            v = keep_sign(v, v64);
            w = keep_sign(w, w64);
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        // det > 0: counter-clockwise in the sheared frame, seen from the
        // origin (front facing for a ray from the eye).
        if cull == Cull::Back && det < 0.0 {
            return None;
        }
        // Tie-break for edge functions that are exactly zero: the ray is
        // treated as shifted by (ε, ε²) in the sheared frame, where the
        // edge function from p to q grows by (q − p).y·ε − (q − p).x·ε².
        let positive = det > 0.0;
        let owned = |ex: f32, ey: f32| {
            let s = if ey != 0.0 { ey > 0.0 } else { ex < 0.0 };
            (ex != 0.0 || ey != 0.0) && s == positive
        };
        if u == 0.0 && !owned(cx - bx, cy - by) {
            return None;
        }
        if v == 0.0 && !owned(ax - cx, ay - cy) {
            return None;
        }
        if w == 0.0 && !owned(bx - ax, by - ay) {
            return None;
        }
        let az = self.sz * a[kz];
        let bz = self.sz * b[kz];
        let cz = self.sz * c[kz];
        let t_scaled = u * az + v * bz + w * cz;
        let inv_det = 1.0 / det;
        let t = t_scaled * inv_det;
        if !(t > t_min && t < t_max) {
            return None;
        }
        Some(TriangleHit {
            t,
            u: v * inv_det,
            v: w * inv_det,
        })
    }

    /// Entry distance of the slab test (Ize's widened far distance), or
    /// `None` when the box is missed within `(t_min, t_max)`.
    pub(crate) fn enter(&self, lo: Vec3, hi: Vec3, t_min: f32, t_max: f32) -> Option<f32> {
        // 1 + 2γ₃ with γ₃ = 3u / (1 − 3u), u = 2⁻²⁴.
        const WIDEN: f32 =
            1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);
        let mut near = t_min;
        let mut far = t_max;
        for k in 0..3 {
            if self.dir[k] == 0.0 {
                // parallel to the slab: inside it or not at all
                if self.org[k] < lo[k] || self.org[k] > hi[k] {
                    return None;
                }
                continue;
            }
            let t0 = (lo[k] - self.org[k]) * self.inv[k];
            let t1 = (hi[k] - self.org[k]) * self.inv[k];
            let hi = t0.max(t1);
            let (lo, hi) = (t0.min(t1), hi + hi.abs() * (WIDEN - 1.0));
            near = near.max(lo);
            far = far.min(hi);
        }
        (near <= far).then_some(near)
    }
}

fn keep_sign(rounded: f32, exact: f64) -> f32 {
    if rounded == 0.0 && exact != 0.0 {
        if exact > 0.0 {
            f32::from_bits(1)
        } else {
            -f32::from_bits(1)
        }
    } else {
        rounded
    }
}

/// The watertight ray/triangle test on its own (what [`Bvh`](super::Bvh) runs per
/// triangle): the hit of `origin + t·dir` with triangle `(a, b, c)` for
/// `t_min < t < t_max`, or `None`.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::truth::{intersect_triangle, Cull};
/// let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
/// let down = intersect_triangle(Vec3::new(0.25, 0.25, 1.0), Vec3::NEG_Z, tri, 0.0, 10.0, Cull::Back);
/// assert_eq!(down.map(|h| h.t), Some(1.0));
/// // seen from below the triangle is a back face
/// let up = intersect_triangle(Vec3::new(0.25, 0.25, -1.0), Vec3::Z, tri, 0.0, 10.0, Cull::Back);
/// assert!(up.is_none());
/// ```
#[must_use]
pub fn intersect_triangle(
    origin: Vec3,
    dir: Vec3,
    triangle: [Vec3; 3],
    t_min: f32,
    t_max: f32,
    cull: Cull,
) -> Option<TriangleHit> {
    if !triangle.iter().all(|p| p.is_finite()) {
        return None;
    }
    Ray::new(origin, dir)?.triangle(&triangle, t_min, t_max, cull)
}
