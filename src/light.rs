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
    /// A point light with a coordinate beyond [`MAX_POINT_COORDINATE`]
    /// (`2^100`, about `1.27e30`): its extrusion directions would reach
    /// the range where a rasteriser's clip-space arithmetic overflows, and
    /// from a scene of any ordinary extent it casts a direction's shadow.
    #[error("point light {0} is farther than 2^100 (about 1.27e30) from the origin; use a directional light (w = 0) towards it")]
    TooFar(Vec4),
}

/// The largest coordinate a point light may have: `2^100`. Farther, its
/// shadow on a scene of any ordinary extent is its direction's, and a
/// volume extruded from it reaches clip coordinates near `f32`'s range (a
/// light at `1e37` left a pixel wrong on lavapipe).
pub const MAX_POINT_COORDINATE: f32 = 1.267_650_6e30;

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
    /// light. It is stored scaled by a power of two so that its largest
    /// component lies in `[1, 2)` — exact, so every facing sign is the
    /// given direction's — and a direction of any finite magnitude
    /// (`1e-38` or `1e38`) extrudes without overflow or underflow.
    /// Components below `2⁻¹²⁶` of the largest flush to zero.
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
                v: unit_scale(v.truncate()).extend(0.0),
            });
        }
        let p = v.truncate() / v.w;
        if !p.is_finite() {
            return Err(LightError::Overflow(v));
        }
        if p.abs().max_element() > MAX_POINT_COORDINATE {
            return Err(LightError::TooFar(v));
        }
        Ok(Self { v: p.extend(1.0) })
    }

    /// The normalised homogeneous coordinates (`w` is 0 or 1; a direction's
    /// largest component in `[1, 2)`).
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

/// `d` times the power of two that brings its largest component into
/// `[1, 2)` (`d` finite and non-zero). Multiplying by a power of two is
/// exact unless a component leaves the normal range, so the signs of
/// `n · d` and of every orientation determinant against `d` are kept.
fn unit_scale(d: Vec3) -> Vec3 {
    let m = d.abs().max_element();
    // the exponent of m: m = 2^e · [1, 2), m > 0 (subnormals included)
    let e = m.log2().floor() as i32;
    // two steps, so that neither factor overflows (e in -149..=127)
    let (a, b) = (e / 2, e - e / 2);
    let s = d * 2f32.powi(-a) * 2f32.powi(-b);
    // log2 may round across a power of two: one correction step
    let top = s.abs().max_element();
    if top >= 2.0 {
        s * 0.5
    } else if top < 1.0 {
        s * 2.0
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_lights_beyond_two_to_the_hundred_are_refused() {
        assert_eq!(MAX_POINT_COORDINATE, 2f32.powi(100));
        assert!(Light::point(Vec3::new(0.0, -MAX_POINT_COORDINATE, 0.0)).is_ok());
        let far = Vec3::splat(1e37);
        assert_eq!(Light::point(far), Err(LightError::TooFar(far.extend(1.0))));
        // the same place as a direction is fine
        assert!(Light::directional(far).is_ok());
    }

    #[test]
    fn directions_of_any_magnitude_are_scaled_exactly_into_one_to_two() {
        for d in [
            Vec3::new(1e-37, 0.0, 0.0),
            Vec3::new(1e38, 0.0, 0.0),
            Vec3::new(1e37, 1e37, 1e37),
            Vec3::new(f32::MAX, -f32::MAX, 1.0),
            Vec3::new(f32::from_bits(1), 0.0, -f32::from_bits(3)),
            Vec3::new(3.0, -5.0, 0.25),
            Vec3::new(-1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.999_999_9, 0.0),
        ] {
            let l = Light::directional(d).unwrap().homogeneous();
            let top = l.truncate().abs().max_element();
            assert!((1.0..2.0).contains(&top), "{d}: {l}");
            // the same direction, scaled by one power of two (f64 holds
            // every ratio of two f32 exactly)
            let j = (0..3)
                .max_by(|&a, &b| d[a].abs().total_cmp(&d[b].abs()))
                .unwrap();
            let k = f64::from(l[j]) / f64::from(d[j]);
            assert_eq!(k.to_bits() & ((1u64 << 52) - 1), 0, "{d}: a power of two");
            for i in 0..3 {
                if f64::from(d[i]).abs() * k >= f64::from(f32::MIN_POSITIVE) || d[i] == 0.0 {
                    assert_eq!(f64::from(l[i]), f64::from(d[i]) * k, "{d}[{i}]");
                }
            }
        }
    }
}
