//! The camera the per-view choice reads: its frustum planes and the
//! near-plane rectangle, from an engine's matrices or a look-at.

use glam::{Mat4, Vec3, Vec4};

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
    pub(in crate::volume) near_corners: [Vec3; 4],
    pub(in crate::volume) planes: Vec<Vec4>,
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
