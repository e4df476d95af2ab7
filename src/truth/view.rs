//! The camera the truth is computed for.

use glam::{DMat4, Mat4, Vec3};

use super::error::TruthError;

/// The camera as the ray caster sees it: the very view-projection matrix
/// the GPU draws with (infinite reverse-Z), the eye, and the image size.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::truth::TruthView;
/// let v = TruthView::look_at(Vec3::new(0.0, -5.0, 2.0), Vec3::ZERO, Vec3::Z, 1.0, 0.1, 64, 48);
/// assert_eq!((v.width, v.height), (64, 48));
/// assert!(v.view_proj.is_finite());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthView {
    /// `projection × view`; clip `w > 0` in front of the eye.
    pub view_proj: Mat4,
    /// The eye, in world coordinates.
    pub eye: Vec3,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

impl TruthView {
    /// `perspective_infinite_reverse_rh(fov_y, width / height, near) *
    /// look_at_rh(eye, target, up)`: the projection the crate's renderer
    /// and scenes use.
    ///
    /// ```
    /// use glam::Vec3;
    /// let v = shadow_volume::truth::TruthView::look_at(Vec3::Z, Vec3::ZERO, Vec3::Y, 1.0, 0.1, 8, 8);
    /// assert_eq!(v.eye, Vec3::Z);
    /// ```
    #[must_use]
    pub fn look_at(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        fov_y: f32,
        near: f32,
        width: u32,
        height: u32,
    ) -> Self {
        let aspect = if height == 0 {
            1.0
        } else {
            width as f32 / height as f32
        };
        Self {
            view_proj: Mat4::perspective_infinite_reverse_rh(fov_y, aspect, near)
                * Mat4::look_at_rh(eye, target, up),
            eye,
            width,
            height,
        }
    }

    /// Checks that the view can be cast: a non-empty image and a finite,
    /// invertible view-projection matrix; returns the inverse.
    ///
    /// # Errors
    ///
    /// [`TruthError::EmptyImage`], [`TruthError::SingularView`].
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::truth::{TruthError, TruthView};
    /// let v = TruthView::look_at(Vec3::Z, Vec3::ZERO, Vec3::Y, 1.0, 0.1, 0, 8);
    /// assert_eq!(v.check().unwrap_err(), TruthError::EmptyImage { width: 0, height: 8 });
    /// ```
    pub fn check(&self) -> Result<DMat4, TruthError> {
        if self.width == 0 || self.height == 0 {
            return Err(TruthError::EmptyImage {
                width: self.width,
                height: self.height,
            });
        }
        let inv = self.view_proj.as_dmat4().inverse();
        if !self.view_proj.is_finite() || !inv.is_finite() {
            return Err(TruthError::SingularView);
        }
        Ok(inv)
    }
}
