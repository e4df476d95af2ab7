//! Counting one view ray's crossings of one volume triangle, as the
//! stencil test counts them: the triangle prepared once per light
//! ([`VolTri`]: its plane, the linear forms in the ray direction whose signs
//! decide a crossing, their per-pixel gradients), the `f64` filter with the
//! exact fallback of [`crate::predicates::homogeneous`], and the screen
//! tiles a triangle may cover.

use glam::{DMat4, DVec3, DVec4, Vec3};

use crate::mesh::NO_INDEX;
use crate::predicates::homogeneous::{
    at_infinity, cofactors, collinear, segment_crossing, Crossing, FILTER,
};
use crate::predicates::{det3_sign, det4_sign};

/// Pixels per side of the square screen tiles volume triangles are binned
/// into.
pub(crate) const TILE: usize = 16;

/// One volume triangle as the CPU counts it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct VolTri {
    pub(crate) a: [f32; 4],
    pub(crate) b: [f32; 4],
    pub(crate) c: [f32; 4],
    pub(crate) zfail: bool,
    /// All three vertices at infinity: crossed at infinity (cone test).
    pub(crate) infinite: bool,
    /// The scene triangle with the same three positions, or [`NO_INDEX`].
    pub(crate) coincident: u32,
    /// The sign every coefficient of a crossing has (see `classify`).
    pub(crate) want: i32,
    /// `n · (eye, 1)` for the triangle's plane `n` (finite triangles): the
    /// crossing is at `t = −nx / (n · (d, 0))`.
    pub(crate) nx: f64,
    /// Linear forms in the ray direction whose signs decide the crossing
    /// (λ, α, β, γ for finite triangles; the three cone minors at
    /// infinity, the fourth unused), with their permanents for the filter.
    pub(crate) forms: [DVec3; 4],
    pub(crate) perms: [DVec3; 4],
    pub(crate) nforms: usize,
    /// Each form's change per pixel (its gradient's length in pixel
    /// coordinates: the ray direction is affine in them).
    pub(crate) grads: [f64; 4],
    /// For side triangles (finite and infinite vertices), which forms
    /// belong to their finite–finite edges: the silhouette edge, where the
    /// side quad leaves the caster's surface at equal depth.
    pub(crate) rim: [bool; 4],
    /// A light-cap triangle (z-fail, in the volume's light-cap range):
    /// drawn with the cap depth bias ([`crate::volume::cap_depth`]).
    pub(crate) cap: bool,
}

/// How close (in pixels) a pixel centre may come to a side quad's
/// silhouette edge before the depth test there is a tie the rasteriser
/// decides (its vertices snap to a 1/256-pixel grid on lavapipe, and the
/// depths of side and surface differ by less than `f32` resolves within
/// about 10⁻³ pixels of the edge): such pixels join the band.
pub(crate) const RIM_PIXELS: f64 = 1.0 / 16.0;
/// How close (in pixels) a pixel centre may come to any volume triangle's
/// edge before the side it falls on is the rasteriser's: it snaps every
/// vertex to a sub-pixel grid (1/256 pixel on lavapipe), which moves an
/// edge by up to about 1/360 pixel. Matters where a volume folds over
/// itself in the image — a side quad seen edge-on, a shadow boundary
/// running along a crease — and a sliver of it thinner than a pixel lies
/// between the centre and the corners, which the corner rule misses.
pub(crate) const SNAP_PIXELS: f64 = 1.0 / 256.0;
/// A depth tie: a crossing whose distance from the visible surface is
/// within this many pixels' worth of both depth slopes (`|∇t_crossing| +
/// |∇t_surface|` per pixel). The rasteriser snaps every vertex to a
/// 1/256-pixel grid (lavapipe), which tilts each triangle's depth plane by
/// up to about that much slope, so their order there is the rasteriser's
/// call and the pixel joins the band. Matters where a
/// side quad grazes a surface (near-tangent light) or meets it at its own
/// silhouette.
pub(crate) const TIE_PIXELS: f64 = 1.0 / 64.0;
/// And a relative depth difference below this is a tie at any slope
/// (`f32` clip coordinates and depth).
pub(crate) const TIE_RELATIVE: f64 = 1e-6;
/// A rim edge counts only where the side triangle's plane meets the view
/// ray within this relative distance of the visible surface (the edge lies
/// on the surface, not behind it).
pub(crate) const RIM_DEPTH: f64 = 1e-3;

impl VolTri {
    /// `None` for a triangle of zero area (projectively collinear
    /// vertices): it covers no pixel.
    pub(crate) fn new(
        a: [f32; 4],
        b: [f32; 4],
        c: [f32; 4],
        eye: [f32; 4],
        steps: (DVec3, DVec3),
        zfail: bool,
        cap: bool,
    ) -> Option<Self> {
        if collinear(a, b, c) {
            return None;
        }
        let infinite = a[3] == 0.0 && b[3] == 0.0 && c[3] == 0.0;
        let mut t = Self {
            a,
            b,
            c,
            zfail,
            infinite,
            coincident: NO_INDEX,
            want: 0,
            nx: 0.0,
            forms: [DVec3::ZERO; 4],
            perms: [DVec3::ZERO; 4],
            nforms: 0,
            grads: [0.0; 4],
            rim: [false; 4],
            cap: zfail && cap,
        };
        if infinite {
            let (p, q, r) = (xyz(a), xyz(b), xyz(c));
            t.want = det3_sign(p, q, r);
            let cross = |u: Vec3, v: Vec3| {
                let (u, v) = (u.as_dvec3(), v.as_dvec3());
                (
                    u.cross(v),
                    DVec3::new(
                        (u.y * v.z).abs() + (u.z * v.y).abs(),
                        (u.z * v.x).abs() + (u.x * v.z).abs(),
                        (u.x * v.y).abs() + (u.y * v.x).abs(),
                    ),
                )
            };
            // det(d, b, c) = d · (b × c), det(a, d, c) = d · (c × a),
            // det(a, b, d) = d · (a × b)
            for (k, (f, m)) in [cross(q, r), cross(r, p), cross(p, q)]
                .into_iter()
                .enumerate()
            {
                t.forms[k] = f;
                t.perms[k] = m;
            }
            t.nforms = 3;
        } else {
            // λ = cof(a, b, c)·y, μ = −cof(a, b, c)·x, α = cof(x, b, c)·y,
            // β = −cof(x, a, c)·y, γ = cof(x, a, b)·y, where
            // det[Y, p, q, r] = cof(p, q, r)·Y.
            let (n, np) = cofactors(a, b, c);
            let (fa, pa) = cofactors(eye, b, c);
            let (fb, pb) = cofactors(eye, a, c);
            let (fc, pc) = cofactors(eye, a, b);
            t.want = -det4_sign(&[eye, a, b, c]);
            t.nx = n.dot(DVec4::from_array(eye.map(f64::from)));
            t.forms = [n.truncate(), fa.truncate(), -fb.truncate(), fc.truncate()];
            t.perms = [np.truncate(), pa.truncate(), pb.truncate(), pc.truncate()];
            t.nforms = 4;
            // form 1 vanishes on edge b–c, form 2 on a–c, form 3 on a–b
            let finite = [a[3] != 0.0, b[3] != 0.0, c[3] != 0.0];
            if finite.contains(&false) {
                for (k, (p, q)) in [(1, 2), (0, 2), (0, 1)].into_iter().enumerate() {
                    t.rim[k + 1] = finite[p] && finite[q];
                }
            }
        }
        let (dx, dy) = steps;
        for k in 0..t.nforms {
            t.grads[k] = t.forms[k].dot(dx).hypot(t.forms[k].dot(dy));
        }
        Some(t)
    }

    /// Whether the triangle may cover part of tile `(tx, ty)` grown by a
    /// pixel on every side: false when one of its forms (affine in the
    /// pixel coordinates, as the ray direction is) has the wrong sign at
    /// all four corners of the grown tile.
    pub(crate) fn may_cover(&self, view: &View, tx: usize, ty: usize) -> bool {
        if self.want == 0 {
            return true;
        }
        let (x0, y0) = ((tx * TILE) as f64 - 1.0, (ty * TILE) as f64 - 1.0);
        let (x1, y1) = (x0 + TILE as f64 + 2.0, y0 + TILE as f64 + 2.0);
        let corners = [
            view.ray64(x0, y0),
            view.ray64(x1, y0),
            view.ray64(x0, y1),
            view.ray64(x1, y1),
        ];
        let want = f64::from(self.want);
        !(0..self.nforms).any(|k| corners.iter().all(|&d| self.forms[k].dot(d) * want < 0.0))
    }

    /// Whether the ray along `d` passes within [`RIM_PIXELS`] of one of the
    /// triangle's rim edges (within the edge's extent).
    pub(crate) fn near_rim(&self, d: DVec3) -> bool {
        if self.want == 0 {
            return false;
        }
        let want = f64::from(self.want);
        for k in 1..4 {
            if !self.rim[k] || self.forms[k].dot(d).abs() > RIM_PIXELS * self.grads[k] {
                continue;
            }
            let inside = (1..4)
                .filter(|&j| j != k)
                .all(|j| self.forms[j].dot(d) * want >= -RIM_PIXELS * self.grads[j]);
            if inside {
                return true;
            }
        }
        false
    }

    /// Whether the ray along `d` passes within [`SNAP_PIXELS`] of one of
    /// the triangle's edges, within the edge's extent, where another edge
    /// is within 3/4 pixel too: a sliver of the triangle that can pass
    /// between the centre and the corners (the band's snapping rule). A wide
    /// triangle's edge near the centre needs no rule of its own: a corner
    /// across it sees the change.
    pub(crate) fn near_edge(&self, d: DVec3) -> bool {
        if self.want == 0 {
            return false;
        }
        let want = f64::from(self.want);
        // finite and side triangles: λ is form 0, the edges 1..4; at
        // infinity the three cone minors are the edges
        let edges = if self.infinite {
            0..self.nforms
        } else {
            1..self.nforms
        };
        for k in edges.clone() {
            if self.forms[k].dot(d).abs() > SNAP_PIXELS * self.grads[k] {
                continue;
            }
            let others = || edges.clone().filter(|&j| j != k);
            let inside =
                others().all(|j| self.forms[j].dot(d) * want >= -SNAP_PIXELS * self.grads[j]);
            // a corner is at most √2/2 pixel away: a sliver narrower than
            // that can pass between the centre and every corner
            let thin = others().any(|j| self.forms[j].dot(d).abs() <= 0.75 * self.grads[j]);
            if inside && thin {
                return true;
            }
        }
        false
    }

    /// How the ray from the eye along `d` meets the triangle, with `λ`
    /// (for the crossing's distance) where known.
    pub(crate) fn classify(&self, d: Vec3, eye: [f32; 4]) -> (Crossing, f64) {
        let dd = d.as_dvec3();
        let da = dd.abs();
        let mut uncertain = self.want == 0;
        let mut lambda = 0.0;
        if !uncertain {
            for k in 0..self.nforms {
                let v = self.forms[k].dot(dd);
                if k == 0 {
                    lambda = v;
                }
                let bound = FILTER * self.perms[k].dot(da);
                if v > bound || v < -bound {
                    let s = if v > 0.0 { 1 } else { -1 };
                    if s != self.want {
                        return (Crossing::Miss, lambda);
                    }
                } else {
                    uncertain = true;
                }
            }
        }
        if !uncertain {
            return (Crossing::Cross(self.want), lambda);
        }
        let crossing = if self.infinite {
            at_infinity(d, self.a, self.b, self.c)
        } else {
            segment_crossing(eye, [d.x, d.y, d.z, 0.0], self.a, self.b, self.c)
        };
        if !self.infinite && lambda == 0.0 {
            lambda = self.forms[0].dot(dd);
        }
        (crossing, lambda)
    }
}

pub(crate) fn xyz(p: [f32; 4]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2])
}

/// The camera as the ray caster sees it.
#[derive(Debug, Clone)]
pub(crate) struct View {
    pub(crate) width: usize,
    pub(crate) height: usize,
    pub(crate) inv: DMat4,
}

impl View {
    /// The ray direction through pixel coordinates `(sx, sy)` (from the
    /// top left, in pixels): from the eye to the unprojected point on the
    /// near plane.
    pub(crate) fn ray(&self, sx: f64, sy: f64) -> Vec3 {
        self.ray64(sx, sy).as_vec3()
    }

    pub(crate) fn ray64(&self, sx: f64, sy: f64) -> DVec3 {
        let ndc_x = 2.0 * sx / self.width as f64 - 1.0;
        let ndc_y = 1.0 - 2.0 * sy / self.height as f64;
        // Two points of the pixel's ray, both unprojected with the matrix
        // the GPU uses (depth 1 = the near plane, depth 1/2 = twice as far
        // under reverse-Z): their difference is the ray's direction as the
        // rasteriser sees it, about as long as the eye's distance to the
        // near plane. (The near point minus the `f32` eye, as before, put
        // the eye's rounding — about 2⁻²⁴·|eye| — against the near
        // distance: rays 20 % off with the near plane at 1e-5 and the eye
        // 30 units from the origin.)
        let at = |depth: f64| {
            let p = self.inv * DVec4::new(ndc_x, ndc_y, depth, 1.0);
            p.truncate() / p.w
        };
        at(0.5) - at(1.0)
    }

    /// How the ray direction changes per pixel right and per pixel down
    /// (it is affine in the pixel coordinates).
    pub(crate) fn ray_steps(&self) -> (DVec3, DVec3) {
        let o = self.ray64(0.0, 0.0);
        (self.ray64(1.0, 0.0) - o, self.ray64(0.0, 1.0) - o)
    }
}

/// The inclusive tile range a volume triangle's projection may touch (a
/// pixel of margin), or `None` when it is entirely outside the view.
pub(crate) fn tile_range(
    vp: DMat4,
    tri: [[f32; 4]; 3],
    width: usize,
    height: usize,
) -> Option<(usize, usize, usize, usize)> {
    let mut poly: Vec<DVec4> = tri
        .iter()
        .map(|p| vp * DVec4::from_array(p.map(f64::from)))
        .collect();
    // W + X ≥ 0, W − X ≥ 0, W + Y ≥ 0, W − Y ≥ 0 (together: W ≥ |X|, |Y|)
    let planes = [
        DVec4::new(1.0, 0.0, 0.0, 1.0),
        DVec4::new(-1.0, 0.0, 0.0, 1.0),
        DVec4::new(0.0, 1.0, 0.0, 1.0),
        DVec4::new(0.0, -1.0, 0.0, 1.0),
    ];
    for plane in planes {
        let mut out = Vec::with_capacity(poly.len() + 1);
        for i in 0..poly.len() {
            let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
            let (dp, dq) = (plane.dot(p), plane.dot(q));
            if dp >= 0.0 {
                out.push(p);
            }
            if (dp >= 0.0) != (dq >= 0.0) {
                let s = dp / (dp - dq);
                out.push(p + (q - p) * s);
            }
        }
        poly = out;
        if poly.is_empty() {
            return None;
        }
    }
    let (tiles_x, tiles_y) = (width.div_ceil(TILE), height.div_ceil(TILE));
    let (w, h) = (width as f64, height as f64);
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in &poly {
        // Through (or within rounding of) the eye: anywhere on screen.
        if p.w.is_nan() || p.w <= 1e-300 * (p.x.abs() + p.y.abs()).max(1.0) {
            return Some((0, 0, tiles_x - 1, tiles_y - 1));
        }
        let s = DVec3::new(
            (p.x / p.w + 1.0) * 0.5 * w,
            (1.0 - p.y / p.w) * 0.5 * h,
            0.0,
        );
        lo = lo.min(s);
        hi = hi.max(s);
    }
    let margin = 1.5;
    let tile = |v: f64, n: usize| ((v / TILE as f64).floor().max(0.0) as usize).min(n - 1);
    Some((
        tile(lo.x - margin, tiles_x),
        tile(lo.y - margin, tiles_y),
        tile(hi.x + margin, tiles_x),
        tile(hi.y + margin, tiles_y),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::truth::TruthView;

    #[test]
    fn tile_range_clips_behind_the_eye() {
        // the default scene's camera
        let (eye, target) = (Vec3::new(0.65, -1.13, 0.5), Vec3::new(0.0, 4.0, 1.1));
        let view = TruthView::look_at(eye, target, Vec3::Z, 75f32.to_radians(), 0.05, 64, 48);
        let vp = view.view_proj.as_dmat4();
        let behind = eye - (target - eye);
        let t = [behind.extend(1.0).to_array(); 3];
        let tri = [
            t[0],
            [t[1][0] + 0.1, t[1][1], t[1][2], 1.0],
            [t[2][0], t[2][1], t[2][2] + 0.1, 1.0],
        ];
        assert_eq!(tile_range(vp, tri, 64, 48), None);
        // one vertex behind the eye: clipped, reaching out to a screen edge
        let f = (target - eye).normalize();
        let side = f.cross(Vec3::Z).normalize();
        let ahead = eye + f * 3.0;
        let tri = [
            (eye - f + side * 0.01).extend(1.0).to_array(),
            (ahead - side * 0.2).extend(1.0).to_array(),
            (ahead + Vec3::Z * 0.2).extend(1.0).to_array(),
        ];
        let (x0, y0, x1, y1) = tile_range(vp, tri, 64, 48).expect("partly in view");
        assert!(
            x0 <= 2 && x1 >= 1 && y0 <= 1 && y1 >= 1,
            "{x0} {y0} {x1} {y1}"
        );
        assert!(
            x0 == 0 || x1 == 3 || y0 == 0 || y1 == 2,
            "{x0} {y0} {x1} {y1}"
        );
    }
}
