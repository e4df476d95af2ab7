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

use glam::{DVec3, Mat4, Vec3, Vec4};

use crate::light::Light;
use crate::volume::builder::{Caps, VolumeBuilder, VolumeOptions, VolumeStats};
use crate::volume::caps::cap_winding;
use crate::volume::caster::Caster;
use crate::volume::silhouette::Scheme;
use crate::volume::sink::{CountingSink, VolumeBuffers, VolumeError, VolumeSink};

/// How to draw one caster's volume.
///
/// ```
/// use shadow_volume::Method;
/// assert_ne!(Method::ZPass, Method::ZFail);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// No volume: it cannot reach the view.
    None,
    /// Sides only, z-pass stencil counting.
    ZPass,
    /// Sides and caps, z-fail stencil counting.
    ZFail,
}

impl Method {
    /// `none`, `zpass` or `zfail`.
    ///
    /// ```
    /// assert_eq!(shadow_volume::Method::ZFail.name(), "zfail");
    /// ```
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::ZPass => "zpass",
            Self::ZFail => "zfail",
        }
    }

    /// The caps this method draws: both for z-fail, none for z-pass and
    /// for no volume.
    ///
    /// ```
    /// use shadow_volume::{Method, volume::Caps};
    /// assert_eq!(Method::ZFail.caps(), Caps::Both);
    /// assert_eq!(Method::ZPass.caps(), Caps::None);
    /// ```
    #[must_use]
    pub fn caps(self) -> Caps {
        match self {
            Self::ZFail => Caps::Both,
            Self::ZPass | Self::None => Caps::None,
        }
    }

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
    /// drawn with the cap depth bias ([`CAP_BIAS_RELATIVE`]): only a method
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

/// The light caps' depth bias, relative part: a light cap is drawn with
/// its depth `d` (reverse-Z, `clip z / w`) moved away from the camera to
/// `d · (1 − CAP_BIAS_RELATIVE) − min(CAP_BIAS_SLOPE · m, CAP_BIAS_MAX · d)`, where `m` is
/// the larger of its depth's changes per pixel across and down
/// ([`cap_depth`]). A cap in the plane of the visible surface — its own
/// face, a reversed copy, another object's coplanar face — then counts as
/// behind the surface whatever the rounding of two different triangles'
/// depths (a relative 2⁻²⁴ per operation, and the tilt of each vertex
/// snapped to a 1/256-pixel grid); a cap further than the bias in front of
/// the surface still counts in front. The renderer's light-cap draws apply
/// it in the fragment shader on every backend, and the ground truth
/// applies the same numbers (docs/accuracy.md, "Ties").
///
/// ```
/// assert_eq!(shadow_volume::volume::CAP_BIAS_RELATIVE, 2f32.powi(-18));
/// ```
pub const CAP_BIAS_RELATIVE: f32 = 3.814_697_3e-6;

/// The light caps' depth bias, slope part: a sixteenth of the cap's depth
/// change per pixel (see [`CAP_BIAS_RELATIVE`]).
///
/// ```
/// assert_eq!(shadow_volume::volume::CAP_BIAS_SLOPE, 0.0625);
/// ```
pub const CAP_BIAS_SLOPE: f32 = 0.0625;

/// The most the slope part of the cap bias moves a depth, as a fraction of
/// it (2⁻¹⁰): a cap seen edge-on, whose depth changes faster per pixel
/// than the depth itself, is moved a little, not to infinity.
///
/// ```
/// assert_eq!(shadow_volume::volume::CAP_BIAS_MAX, 2f32.powi(-10));
/// ```
pub const CAP_BIAS_MAX: f32 = 9.765_625e-4;

/// The depth a light cap is drawn at, from its unbiased depth `depth` and
/// the larger of its per-pixel changes `slope` ([`CAP_BIAS_RELATIVE`]):
/// what the renderer's cap fragment shader computes, in `f64`.
///
/// ```
/// use shadow_volume::volume::cap_depth;
/// assert!(cap_depth(0.5, 0.0) < 0.5);
/// assert!(cap_depth(1e-3, 1.0) > 0.99e-3); // edge-on: moved at most 2⁻¹⁰
/// ```
#[must_use]
pub fn cap_depth(depth: f64, slope: f64) -> f64 {
    let bias = (f64::from(CAP_BIAS_SLOPE) * slope.abs()).min(f64::from(CAP_BIAS_MAX) * depth);
    (depth * (1.0 - f64::from(CAP_BIAS_RELATIVE)) - bias).max(0.0)
}

/// Why a camera is not usable.
///
/// ```
/// use shadow_volume::volume::{Camera, CameraError};
/// let e = Camera::look_at(glam::Vec3::ZERO, glam::Vec3::X, glam::Vec3::Z, 0.0, 1.0, 0.1);
/// assert!(matches!(e, Err(CameraError::InvalidPerspective(_))));
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CameraError {
    /// The view-projection matrix is not invertible (or not finite).
    #[error("the view-projection matrix is singular or not finite")]
    Singular,
    /// Bad perspective parameters.
    #[error("invalid perspective: {0}")]
    InvalidPerspective(&'static str),
}

/// A camera as the selection sees it: the frustum planes of its
/// view-projection matrix (wgpu convention: clip `z ∈ [0, w]`) and the
/// world-space corners of its near-plane rectangle.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::volume::Camera;
/// let cam = Camera::look_at(Vec3::new(0.0, -10.0, 2.0), Vec3::ZERO, Vec3::Z, 1.0, 4.0 / 3.0, 0.1)?;
/// assert!((cam.near_corners()[0] - cam.eye()).length() < 0.2);
/// # Ok::<(), shadow_volume::volume::CameraError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    view_proj: Mat4,
    eye: Vec3,
    near_corners: [Vec3; 4],
    planes: Vec<Vec4>,
}

impl Camera {
    /// A right-handed camera at `eye` looking at `target` with glam's
    /// infinite reverse-Z projection (`perspective_infinite_reverse_rh`):
    /// vertices at `w = 0` land exactly on depth 0 and no far plane exists.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::volume::Camera;
    /// assert!(Camera::look_at(Vec3::ZERO, Vec3::ZERO, Vec3::Z, 1.0, 1.0, 0.1).is_err());
    /// ```
    pub fn look_at(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        fov_y: f32,
        aspect: f32,
        z_near: f32,
    ) -> Result<Self, CameraError> {
        if !(fov_y > 0.0 && fov_y < std::f32::consts::PI) {
            return Err(CameraError::InvalidPerspective("fov_y must be in (0, π)"));
        }
        if !(aspect > 0.0 && aspect.is_finite()) {
            return Err(CameraError::InvalidPerspective("aspect must be positive"));
        }
        if !(z_near > 0.0 && z_near.is_finite()) {
            return Err(CameraError::InvalidPerspective("z_near must be positive"));
        }
        if !eye.is_finite() || !target.is_finite() {
            return Err(CameraError::InvalidPerspective(
                "eye and target must be finite",
            ));
        }
        let forward = target - eye;
        if !forward.is_finite() || !forward.length_squared().is_finite() {
            return Err(CameraError::InvalidPerspective(
                "target − eye overflows f32: eye and target are too far apart",
            ));
        }
        if forward.length_squared() == 0.0 {
            return Err(CameraError::InvalidPerspective(
                "eye and target must differ",
            ));
        }
        if forward.cross(up).length_squared() == 0.0 || !up.is_finite() {
            return Err(CameraError::InvalidPerspective(
                "up must not be parallel to the view",
            ));
        }
        let view = Mat4::look_at_rh(eye, target, up);
        let proj = Mat4::perspective_infinite_reverse_rh(fov_y, aspect, z_near);
        Self::from_view_proj(proj * view, true)
    }

    /// A camera from any view-projection matrix with clip `z ∈ [0, w]`;
    /// `reverse_z` says whether the near plane is at depth 1 (reverse-Z)
    /// or 0.
    ///
    /// ```
    /// use glam::Mat4;
    /// use shadow_volume::volume::Camera;
    /// assert!(Camera::from_view_proj(Mat4::ZERO, false).is_err());
    /// ```
    pub fn from_view_proj(view_proj: Mat4, reverse_z: bool) -> Result<Self, CameraError> {
        let inv = view_proj.inverse();
        if !inv.is_finite() || !view_proj.is_finite() || view_proj.determinant() == 0.0 {
            return Err(CameraError::Singular);
        }
        let zn = if reverse_z { 1.0 } else { 0.0 };
        let mut near_corners = [Vec3::ZERO; 4];
        for (k, (x, y)) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .into_iter()
            .enumerate()
        {
            let p = inv * Vec4::new(x, y, zn, 1.0);
            if p.w == 0.0 || !p.is_finite() {
                return Err(CameraError::Singular);
            }
            near_corners[k] = p.truncate() / p.w;
        }
        // The eye: the point that projects to clip w = 0 and x = y = 0.
        let e = inv * Vec4::new(0.0, 0.0, zn, 0.0);
        let eye = if e.w != 0.0 {
            e.truncate() / e.w
        } else {
            (near_corners.iter().sum::<Vec3>()) / 4.0
        };
        let r = [
            view_proj.row(0),
            view_proj.row(1),
            view_proj.row(2),
            view_proj.row(3),
        ];
        let planes = [
            r[3] + r[0],
            r[3] - r[0],
            r[3] + r[1],
            r[3] - r[1],
            r[2],
            r[3] - r[2],
        ]
        .into_iter()
        .filter(|p| p.truncate().length_squared() > 0.0 && p.is_finite())
        .collect();
        Ok(Self {
            view_proj,
            eye: if eye.is_finite() {
                eye
            } else {
                near_corners[0]
            },
            near_corners,
            planes,
        })
    }

    /// The view-projection matrix.
    ///
    /// ```
    /// # use glam::{Mat4, Vec3};
    /// # use shadow_volume::volume::Camera;
    /// let cam = Camera::from_view_proj(Mat4::IDENTITY, false)?;
    /// assert_eq!(cam.view_proj(), Mat4::IDENTITY);
    /// # Ok::<(), shadow_volume::volume::CameraError>(())
    /// ```
    #[must_use]
    pub fn view_proj(&self) -> Mat4 {
        self.view_proj
    }

    /// The eye position.
    ///
    /// ```
    /// # use glam::Vec3;
    /// # use shadow_volume::volume::Camera;
    /// let cam = Camera::look_at(Vec3::new(1.0, 2.0, 3.0), Vec3::ZERO, Vec3::Z, 1.0, 1.0, 0.1)?;
    /// assert!((cam.eye() - Vec3::new(1.0, 2.0, 3.0)).length() < 1e-4);
    /// # Ok::<(), shadow_volume::volume::CameraError>(())
    /// ```
    #[must_use]
    pub fn eye(&self) -> Vec3 {
        self.eye
    }

    /// World-space corners of the near-plane rectangle.
    ///
    /// ```
    /// # use glam::Vec3;
    /// # use shadow_volume::volume::Camera;
    /// let cam = Camera::look_at(Vec3::ZERO, Vec3::X, Vec3::Z, 1.0, 1.0, 0.5)?;
    /// assert!(cam.near_corners().iter().all(|c| (c.x - 0.5).abs() < 1e-5));
    /// # Ok::<(), shadow_volume::volume::CameraError>(())
    /// ```
    #[must_use]
    pub fn near_corners(&self) -> [Vec3; 4] {
        self.near_corners
    }
}

/// Chooses none / z-pass / z-fail for a caster with bounds `(min, max)`.
/// `range` is a point light's reach (ignored for directional lights).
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
    match caster.bounds() {
        None => Method::None,
        Some(b) => match choose_method(b, light, camera, range) {
            Method::ZPass if caster.resolve(scheme) == Scheme::Robust => Method::ZFail,
            m => m,
        },
    }
}

/// The outcome of [`build_for_view`].
///
/// See [`build_for_view`] for an example.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ViewVolume {
    /// The method used.
    pub method: Method,
    /// What was emitted (`None` for [`Method::None`]).
    pub stats: Option<VolumeStats>,
    /// Triangles a full z-fail volume would have had beyond those emitted.
    pub triangles_saved: usize,
}

/// Chooses the method for `camera` (or takes `forced`) and builds only what
/// it needs into `sink`: nothing, sides, or sides and caps. The triangles
/// saved are counted against a full z-fail volume (for `none`, by a
/// counting pass, so that report costs a facing pass).
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
/// use shadow_volume::{Method, volume::{build_for_view, Camera}};
/// use shadow_volume::volume::VolumeBuffers;
/// let caster = Caster::new(&shapes::cube(Vec3::splat(-1.0), Vec3::ONE));
/// let cam = Camera::look_at(Vec3::new(0.0, -10.0, 1.0), Vec3::ZERO, Vec3::Z, 1.0, 1.0, 0.1)?;
/// let light = Light::point(Vec3::new(0.5, 0.5, 10.0))?;
/// let mut out = VolumeBuffers::default();
/// let v = build_for_view(&mut VolumeBuilder::new(), &caster, light, &cam, None, None, &VolumeOptions::DEFAULT, &mut out)?;
/// assert_eq!(v.method, Method::ZPass);
/// assert_eq!(v.triangles_saved, 4); // light cap 2 + dark cap 2
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[allow(clippy::too_many_arguments)]
pub fn build_for_view<S: VolumeSink>(
    builder: &mut VolumeBuilder,
    caster: &Caster,
    light: Light,
    camera: &Camera,
    range: Option<f32>,
    forced: Option<Method>,
    options: &VolumeOptions,
    sink: &mut S,
) -> Result<ViewVolume, VolumeError> {
    let method =
        forced.unwrap_or_else(|| choose_for_caster(caster, options.scheme, light, camera, range));
    let caps = options.with_caps(method.caps());
    match method {
        Method::None => {
            let mut count = CountingSink::default();
            let full = builder.build(caster, light, &options.with_caps(Caps::Both), &mut count)?;
            Ok(ViewVolume {
                method,
                stats: None,
                triangles_saved: full.triangles,
            })
        }
        Method::ZPass | Method::ZFail => {
            let stats = builder.build(caster, light, &caps, sink)?;
            let triangles_saved = if caps.caps == Caps::Both {
                0
            } else {
                let robust = stats.scheme == Scheme::Robust;
                let cap_faces = builder
                    .facing()
                    .iter()
                    .filter(|&&s| cap_winding(s, robust).is_some())
                    .count();
                cap_faces * if light.is_point() { 2 } else { 1 }
            };
            Ok(ViewVolume {
                method,
                stats: Some(stats),
                triangles_saved,
            })
        }
    }
}
