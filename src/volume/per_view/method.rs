//! Model only what the view requires: per caster, no volume, z-pass (sides
//! only) or z-fail (sides and caps).
//!
//! Follows McGuire et al., "Fast, Practical and Robust Shadows" (2003) /
//! GPU Gems ch. 9, and Doom 3's conservative test:
//!
//! - **none** — the volume (the caster's bounding box swept away from the
//!   light to infinity) lies entirely outside one plane of the view
//!   frustum, or a point light's range does not reach the box;
//! - **z-pass** — the *occlusion pyramid*, the convex hull of the light and
//!   the near-plane rectangle (for a directional light: the rectangle swept
//!   towards the light), does not touch the caster's box. Then no point of
//!   the near plane is in shadow, so no volume can be cut by it and
//!   counting boundaries in front of the surface is exact;
//! - **z-fail** — everything else, and always for casters that are not
//!   closed (the robust scheme). For them z-pass is wrong even with the eye
//!   outside every volume: a view ray can pass through a culled back face
//!   of the open surface before it reaches what it sees, and that face's
//!   light cap — which z-pass does not draw — is a volume boundary it
//!   crosses (found by `validate` on a tube seen from above). Blender's
//!   Workbench forces non-manifold objects to z-fail for the same reason.
//!
//! Both tests are conservative: they prove separation with a separating-
//! axis test (box faces, pyramid faces, and the cross products of their
//! edges: complete for two convex polytopes) on intervals widened by a
//! relative margin, and fall back to the safer choice when they cannot.
//! They never pick z-pass where the near plane touches the volume.

use glam::{DVec3, Vec3};

use crate::light::Light;
use crate::placement::Placement;
use crate::vocabulary::{Caps, Method, Scheme};
use crate::volume::per_light::sink::VolumeBuffers;
use crate::volume::per_mesh::caster::Caster;
use crate::volume::per_view::camera::Camera;

/// What a method draws of a built volume.
impl Method {
    /// The part of a built volume this method draws — the one place that
    /// rule is written: every index for z-fail, the side range for z-pass,
    /// nothing for [`Method::None`]. `None` when the buffers' side range
    /// does not lie inside their indices (buffers edited by hand).
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
    /// use shadow_volume::Method;
    /// let caster = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    /// let v = VolumeBuilder::new()
    ///     .build_buffers(&caster, Light::point(Vec3::new(0.5, 0.5, 3.0))?, &VolumeOptions::DEFAULT)?;
    /// assert_eq!(Method::ZFail.drawn(&v.buffers).map(<[u32]>::len), Some(v.indices.len()));
    /// assert_eq!(Method::ZPass.drawn(&v.buffers).map(<[u32]>::len), Some(v.stats.side_triangles * 3));
    /// assert_eq!(Method::None.drawn(&v.buffers), Some(&[][..]));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[must_use]
    pub fn drawn(self, buffers: &VolumeBuffers) -> Option<&[u32]> {
        match self {
            Self::None => Some(&[]),
            Self::ZFail => Some(&buffers.indices),
            Self::ZPass => buffers
                .indices
                .get(buffers.sides.start as usize..buffers.sides.end as usize),
        }
    }

    /// The range, in the indices [`Method::drawn`] returns, of light-cap
    /// faces entered reversed ([`VolumeBuffers::reversed_light_cap`]):
    /// only a method that draws the caps draws them; `0..0` otherwise.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
    /// use shadow_volume::Method;
    /// let tube = Caster::new(&shapes::open_cylinder(Vec3::ZERO, 1.0, 0.0, 2.0, 12, 1));
    /// let v = VolumeBuilder::new()
    ///     .build_buffers(&tube, Light::point(Vec3::new(3.0, 0.5, 4.0))?, &VolumeOptions::DEFAULT)?;
    /// assert_eq!(Method::ZFail.drawn_reversed(&v.buffers), v.reversed_light_cap);
    /// assert_eq!(Method::ZPass.drawn_reversed(&v.buffers), 0..0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[must_use]
    pub fn drawn_reversed(self, buffers: &VolumeBuffers) -> std::ops::Range<u32> {
        if self.caps() == Caps::Both {
            buffers.reversed_light_cap.clone()
        } else {
            0..0
        }
    }

    /// The range, in the indices [`Method::drawn`] returns, of the light
    /// cap ([`VolumeBuffers::light_cap`], its reversed end included),
    /// drawn with the cap depth bias ([`CAP_BIAS_RELATIVE`](crate::volume::CAP_BIAS_RELATIVE)): only a method
    /// that draws the caps draws it; `0..0` otherwise.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
    /// use shadow_volume::Method;
    /// let cube = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    /// let v = VolumeBuilder::new()
    ///     .build_buffers(&cube, Light::point(Vec3::new(0.5, 0.5, 3.0))?, &VolumeOptions::DEFAULT)?;
    /// assert_eq!(Method::ZFail.drawn_light_cap(&v.buffers), v.light_cap);
    /// assert_eq!(Method::ZPass.drawn_light_cap(&v.buffers), 0..0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[must_use]
    pub fn drawn_light_cap(self, buffers: &VolumeBuffers) -> std::ops::Range<u32> {
        if self.caps() == Caps::Both {
            buffers.light_cap.clone()
        } else {
            0..0
        }
    }
}

/// Chooses none / z-pass / z-fail for a caster with bounds `(min, max)`.
/// `range` is a point light's reach (ignored for directional lights); a
/// spot light that cannot reach the box ([`Cone::may_reach`]) culls it
/// (none).
///
/// [`Cone::may_reach`]: crate::Cone::may_reach
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{Light, Method, volume::{choose_method, Camera}};
/// let cam = Camera::look_at(Vec3::new(0.0, -10.0, 1.0), Vec3::ZERO, Vec3::Z, 1.0, 1.0, 0.1)?;
/// let light = Light::point(Vec3::new(0.0, 0.0, 10.0)).unwrap();
/// let bounds = (Vec3::splat(-1.0), Vec3::splat(1.0));
/// assert_eq!(choose_method(bounds, light, &cam, None), Method::ZPass);
/// // the eye right below the caster, inside its shadow
/// let under = Camera::look_at(Vec3::new(0.0, 0.0, -3.0), Vec3::new(0.0, 5.0, -3.0), Vec3::Z, 1.0, 1.0, 0.1)?;
/// assert_eq!(choose_method(bounds, light, &under, None), Method::ZFail);
/// // a caster behind the camera whose shadow points away from the view
/// let behind = (Vec3::new(-1.0, -30.0, -1.0), Vec3::new(1.0, -28.0, 1.0));
/// let sun = Light::directional(Vec3::new(0.0, 1.0, 0.0)).unwrap();
/// assert_eq!(choose_method(behind, sun, &cam, None), Method::None);
/// # Ok::<(), shadow_volume::volume::CameraError>(())
/// ```
#[must_use]
pub fn choose_method(
    bounds: (Vec3, Vec3),
    light: Light,
    camera: &Camera,
    range: Option<f32>,
) -> Method {
    let (lo, hi) = (bounds.0.as_dvec3(), bounds.1.as_dvec3());
    if !(lo.is_finite() && hi.is_finite()) {
        return Method::ZFail;
    }
    let l = light.homogeneous();
    // a spot light that cannot reach the box casts nothing the spot shows
    if let Some(cone) = light.cone() {
        if !cone.may_reach(l.truncate(), bounds.0, bounds.1) {
            return Method::None;
        }
    }
    let lp = l.truncate().as_dvec3();
    let point = light.is_point();
    if let (true, Some(r)) = (point, range) {
        let nearest = lp.clamp(lo, hi);
        if r.is_finite() && r >= 0.0 && (nearest - lp).length() > r as f64 * (1.0 + 1e-6) {
            return Method::None;
        }
    }
    let corners = box_corners(lo, hi);
    let scale = corners
        .iter()
        .chain(
            camera
                .near_corners
                .iter()
                .map(|c| c.as_dvec3())
                .collect::<Vec<_>>()
                .iter(),
        )
        .fold(lp.abs().max_element(), |m, c| m.max(c.abs().max_element()))
        .max(1e-30);
    let margin = 1e-5 * scale;
    // none: the swept box is outside one frustum plane
    for plane in &camera.planes {
        let n = plane.truncate().as_dvec3();
        let d = plane.w as f64;
        let nm = n.length() * margin;
        let box_out = corners.iter().all(|c| n.dot(*c) + d < -nm);
        let sweep_out = if point {
            corners.iter().all(|c| n.dot(*c - lp) <= 0.0)
        } else {
            n.dot(-lp) <= 0.0
        };
        if box_out && sweep_out {
            return Method::None;
        }
    }
    // z-pass: the occlusion pyramid misses the box
    let rect: Vec<DVec3> = camera.near_corners.iter().map(|c| c.as_dvec3()).collect();
    let (pyramid, sweep) = if point {
        let mut v = rect.clone();
        v.push(lp);
        (v, None)
    } else {
        (rect.clone(), Some(lp))
    };
    let mut edges = vec![rect[1] - rect[0], rect[3] - rect[0]];
    match sweep {
        None => edges.extend(rect.iter().map(|&c| lp - c)),
        Some(dir) => edges.push(dir),
    }
    let mut axes = vec![DVec3::X, DVec3::Y, DVec3::Z];
    // pyramid faces: the rectangle's plane and each side
    axes.push((rect[1] - rect[0]).cross(rect[3] - rect[0]));
    for i in 0..4 {
        let e = rect[(i + 1) % 4] - rect[i];
        let side = match sweep {
            None => e.cross(lp - rect[i]),
            Some(dir) => e.cross(dir),
        };
        axes.push(side);
    }
    for e in &edges {
        for b in [DVec3::X, DVec3::Y, DVec3::Z] {
            axes.push(e.cross(b));
        }
    }
    let separated = axes.iter().any(|&a| {
        let len = a.length();
        if !(len > 0.0 && len.is_finite()) {
            return false;
        }
        let a = a / len;
        let (bmin, bmax) = interval(&corners, a);
        let (mut pmin, mut pmax) = interval(&pyramid, a);
        if let Some(dir) = sweep {
            let s = a.dot(dir);
            if s > 0.0 {
                pmax = f64::INFINITY;
            } else if s < 0.0 {
                pmin = f64::NEG_INFINITY;
            }
        }
        pmax + margin < bmin || bmax + margin < pmin
    });
    if separated {
        Method::ZPass
    } else {
        Method::ZFail
    }
}

fn box_corners(lo: DVec3, hi: DVec3) -> [DVec3; 8] {
    std::array::from_fn(|i| {
        DVec3::new(
            if i & 1 != 0 { hi.x } else { lo.x },
            if i & 2 != 0 { hi.y } else { lo.y },
            if i & 4 != 0 { hi.z } else { lo.z },
        )
    })
}

fn interval(points: &[DVec3], a: DVec3) -> (f64, f64) {
    points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            let x = a.dot(*p);
            (lo.min(x), hi.max(x))
        })
}

/// [`choose_method`] for a prepared caster: its bounds, and z-fail instead
/// of z-pass when `scheme` resolves to the robust scheme (an open or
/// non-manifold caster; see the module docs).
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Caster, Light, Scheme};
/// use shadow_volume::{Method, volume::{choose_for_caster, Camera}};
/// let cam = Camera::look_at(Vec3::new(0.0, -10.0, 1.0), Vec3::ZERO, Vec3::Z, 1.0, 1.0, 0.1)?;
/// let light = Light::point(Vec3::new(0.0, 0.0, 10.0)).unwrap();
/// let closed = Caster::new(&shapes::cube(Vec3::splat(-1.0), Vec3::ONE));
/// let open = Caster::new(&shapes::open_cylinder(Vec3::ZERO, 1.0, -1.0, 1.0, 16, 1));
/// assert_eq!(choose_for_caster(&closed, Scheme::Auto, light, &cam, None), Method::ZPass);
/// assert_eq!(choose_for_caster(&open, Scheme::Auto, light, &cam, None), Method::ZFail);
/// # Ok::<(), shadow_volume::volume::CameraError>(())
/// ```
#[must_use]
pub fn choose_for_caster(
    caster: &Caster,
    scheme: Scheme,
    light: Light,
    camera: &Camera,
    range: Option<f32>,
) -> Method {
    choose_for_placed(caster, &Placement::IDENTITY, scheme, light, camera, range)
}

/// [`choose_for_caster`] for a caster drawn with a model matrix: its
/// model-space bounds placed (the box around the eight placed corners,
/// rounded outward), `light` and `camera` in the frame the matrix maps to.
///
/// ```
/// use glam::{DMat4, DVec3, Vec3};
/// use shadow_volume::{mesh::shapes, Caster, Light, Placement, Scheme};
/// use shadow_volume::{Method, volume::{choose_for_placed, Camera}};
/// let cam = Camera::look_at(Vec3::new(0.0, -10.0, 1.0), Vec3::ZERO, Vec3::Z, 1.0, 1.0, 0.1)?;
/// let light = Light::point(Vec3::new(0.0, 0.0, 10.0)).unwrap();
/// let cube = Caster::new(&shapes::cube(Vec3::splat(-1.0), Vec3::ONE));
/// // the same cube moved onto the segment from the eye to the light
/// let over_eye = Placement::new(DMat4::from_translation(DVec3::new(0.0, -5.0, 5.5))).unwrap();
/// assert_eq!(choose_for_placed(&cube, &Placement::IDENTITY, Scheme::Auto, light, &cam, None), Method::ZPass);
/// assert_eq!(choose_for_placed(&cube, &over_eye, Scheme::Auto, light, &cam, None), Method::ZFail);
/// # Ok::<(), shadow_volume::volume::CameraError>(())
/// ```
#[must_use]
pub fn choose_for_placed(
    caster: &Caster,
    placement: &Placement,
    scheme: Scheme,
    light: Light,
    camera: &Camera,
    range: Option<f32>,
) -> Method {
    let Some((lo, hi)) = caster.bounds() else {
        return Method::None;
    };
    // outward: a box that rounds inward could let z-pass through
    match choose_method(placement.place_box((lo, hi)), light, camera, range) {
        Method::ZPass if caster.resolve(scheme) == Scheme::Robust => Method::ZFail,
        m => m,
    }
}
