//! Lights.
//!
//! A light is a homogeneous point: `w = 1` a point light, `w = 0` a
//! directional one (a point at infinity) — the representation Everitt and
//! Kilgard's infinite extrusion (NVIDIA 2002) and Blinn's "A Trip Down the
//! Graphics Pipeline: The Homogeneous Perspective Transform" (1993) work
//! in, so one formula serves both kinds. What a light makes of one face,
//! [`Facing`](crate::Facing), is the sign of its orientation against the
//! light (`volume/per_light/facing.rs` computes it).

use glam::{Vec3, Vec4};

/// A point or directional light in homogeneous coordinates.
///
/// Stored normalised: `w = 1` for a point light, `w = 0` for a directional
/// light whose `xyz` points *towards* the light. Every precision mode sees
/// the same normalised `f32` values.
///
/// ```
/// use glam::{Vec3, Vec4};
/// use shadow_volume::Light;
/// let p = Light::from_homogeneous(Vec4::new(2.0, 4.0, 6.0, 2.0))?;
/// assert_eq!(p.homogeneous(), Vec4::new(1.0, 2.0, 3.0, 1.0));
/// assert!(Light::directional(Vec3::ZERO).is_err());
/// # Ok::<(), shadow_volume::LightError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    v: Vec4,
}

/// Why a light is not usable.
///
/// ```
/// use shadow_volume::{LightError, Light};
/// assert_eq!(Light::directional(glam::Vec3::ZERO), Err(LightError::ZeroDirection));
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LightError {
    /// A coordinate is NaN or infinite (also after dividing by `w`).
    #[error("light {0} has a non-finite coordinate")]
    NonFinite(Vec4),
    /// `w < 0`: a point behind the projective plane at infinity.
    #[error("light {0} has w < 0; use w > 0 for a point light or w = 0 for a direction")]
    NegativeW(Vec4),
    /// A finite point light whose position `xyz / w` overflows `f32` (`w`
    /// tiny against the coordinates).
    #[error("light {0}: xyz / w overflows f32 (w is too small for these coordinates); scale x, y, z down or w up, or use w = 0 for a direction")]
    Overflow(Vec4),
    /// A directional light with a zero direction.
    #[error("directional light has a zero direction")]
    ZeroDirection,
}

impl Light {
    /// A point light at `position`.
    ///
    /// ```
    /// # use shadow_volume::Light;
    /// let l = Light::point(glam::Vec3::new(0.0, 5.0, 0.0))?;
    /// assert!(l.is_point());
    /// # Ok::<(), shadow_volume::LightError>(())
    /// ```
    pub fn point(position: Vec3) -> Result<Self, LightError> {
        Self::from_homogeneous(position.extend(1.0))
    }

    /// A directional light; `towards_light` points from the scene to the
    /// light (it is not normalised).
    ///
    /// ```
    /// # use shadow_volume::Light;
    /// let sun = Light::directional(glam::Vec3::new(1.0, 2.0, 1.0))?;
    /// assert!(!sun.is_point());
    /// # Ok::<(), shadow_volume::LightError>(())
    /// ```
    pub fn directional(towards_light: Vec3) -> Result<Self, LightError> {
        Self::from_homogeneous(towards_light.extend(0.0))
    }

    /// A light from homogeneous coordinates: `w > 0` is the point `xyz / w`,
    /// `w = 0` the direction `xyz`.
    ///
    /// ```
    /// # use shadow_volume::Light;
    /// use glam::Vec4;
    /// assert!(Light::from_homogeneous(Vec4::new(0.0, 0.0, 1.0, -1.0)).is_err());
    /// ```
    pub fn from_homogeneous(v: Vec4) -> Result<Self, LightError> {
        if !v.is_finite() {
            return Err(LightError::NonFinite(v));
        }
        if v.w < 0.0 {
            return Err(LightError::NegativeW(v));
        }
        if v.w == 0.0 {
            if v.truncate() == Vec3::ZERO {
                return Err(LightError::ZeroDirection);
            }
            // -0.0 is 0.0: a direction keeps w exactly 0.
            return Ok(Self {
                v: v.truncate().extend(0.0),
            });
        }
        let p = v.truncate() / v.w;
        if !p.is_finite() {
            return Err(LightError::Overflow(v));
        }
        Ok(Self { v: p.extend(1.0) })
    }

    /// The normalised homogeneous coordinates (`w` is 0 or 1).
    ///
    /// ```
    /// # use shadow_volume::Light;
    /// let l = Light::point(glam::Vec3::ONE)?;
    /// assert_eq!(l.homogeneous().w, 1.0);
    /// # Ok::<(), shadow_volume::LightError>(())
    /// ```
    #[must_use]
    pub fn homogeneous(&self) -> Vec4 {
        self.v
    }

    /// Whether this is a point light (`w = 1`).
    ///
    /// ```
    /// # use shadow_volume::Light;
    /// assert!(Light::point(glam::Vec3::ZERO)?.is_point());
    /// # Ok::<(), shadow_volume::LightError>(())
    /// ```
    #[must_use]
    pub fn is_point(&self) -> bool {
        self.v.w != 0.0
    }
}
