//! Lights.
//!
//! A light is a homogeneous point: `w = 1` a point light, `w = 0` a
//! directional one (a point at infinity) — the representation Everitt and
//! Kilgard's infinite extrusion (NVIDIA 2002) and Blinn's "A Trip Down the
//! Graphics Pipeline: The Homogeneous Perspective Transform" (1993) work
//! in, so one formula serves both kinds. What a light makes of one face,
//! [`Facing`](crate::Facing), is the sign of its orientation against the
//! light (`volume/per_light/facing.rs` computes it). A spot light is a
//! point light with a [`Cone`]: its volumes are the point light's; the cone
//! says where it lights (the truth, the renderer) and which casters it can
//! reach at all (culling).

use glam::{DVec3, Vec3, Vec4};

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
    /// A spot light's cone; `None` for point and directional lights.
    cone: Option<Cone>,
}

/// Where a spot light lights: the points within `range` of it whose
/// direction from it is within the outer angle of its axis. The inner
/// angle is where its falloff begins (renderers shade between the two;
/// for shadows only the outer cone counts).
///
/// ```
/// use glam::{DVec3, Vec3};
/// use shadow_volume::Light;
/// let spot = Light::spot(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z, 30f32.to_radians())?;
/// let cone = spot.cone().unwrap();
/// assert!(cone.lights(DVec3::new(0.0, 0.0, 5.0), DVec3::new(1.0, 0.0, 0.0)));
/// assert!(!cone.lights(DVec3::new(0.0, 0.0, 5.0), DVec3::new(4.0, 0.0, 0.0)));
/// # Ok::<(), shadow_volume::LightError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cone {
    direction: Vec3,
    outer: f32,
    inner: f32,
    range: f32,
}

/// The widest outer angle a spot light may have: a half-space (the cone is
/// then still convex, which culling relies on).
pub const MAX_SPOT_ANGLE: f32 = std::f32::consts::FRAC_PI_2;

impl Cone {
    /// The unit axis the spot points along.
    #[must_use]
    pub fn direction(&self) -> Vec3 {
        self.direction
    }

    /// The outer half-angle, radians.
    #[must_use]
    pub fn outer_angle(&self) -> f32 {
        self.outer
    }

    /// The inner half-angle (where the falloff begins), radians.
    #[must_use]
    pub fn inner_angle(&self) -> f32 {
        self.inner
    }

    /// How far it lights (`f32::INFINITY`: no limit).
    #[must_use]
    pub fn range(&self) -> f32 {
        self.range
    }

    /// Whether the spot at `apex` lights `p`: `|p − apex| ≤ range` and the
    /// angle between `p − apex` and the axis at most the outer angle (the
    /// boundary lights), in `f64`. The apex itself lights nothing.
    ///
    /// See [`Cone`] for an example.
    #[must_use]
    pub fn lights(&self, apex: DVec3, p: DVec3) -> bool {
        let v = p - apex;
        let len = v.length();
        len > 0.0
            && len <= f64::from(self.range)
            && v.dot(self.direction.as_dvec3()) >= len * f64::from(self.outer).cos()
    }

    /// Whether the spot at `apex` may light any point of the box
    /// `lo..=hi`: `false` only when the box's bounding sphere lies outside
    /// the cone or beyond the range (with a relative margin of 1e-6), so
    /// a caster it says `false` for casts no shadow the spot shows (every
    /// ray from the apex through the caster stays outside the cone).
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::Light;
    /// let spot = Light::spot(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z, 0.3)?.with_range(10.0)?;
    /// let cone = spot.cone().unwrap();
    /// let apex = Vec3::new(0.0, 0.0, 5.0);
    /// assert!(cone.may_reach(apex, Vec3::splat(-0.5), Vec3::splat(0.5)));
    /// assert!(!cone.may_reach(apex, Vec3::new(5.0, 0.0, 0.0), Vec3::new(6.0, 1.0, 1.0))); // beside
    /// assert!(!cone.may_reach(apex, Vec3::new(-1.0, -1.0, -9.0), Vec3::new(1.0, 1.0, -8.0))); // beyond range
    /// # Ok::<(), shadow_volume::LightError>(())
    /// ```
    #[must_use]
    pub fn may_reach(&self, apex: Vec3, lo: Vec3, hi: Vec3) -> bool {
        let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());
        if !(lo.is_finite() && hi.is_finite()) {
            return true;
        }
        let centre = (lo + hi) * 0.5;
        let apex = apex.as_dvec3();
        let half = (hi - lo).length() * 0.5;
        let scale = apex
            .abs()
            .max_element()
            .max(centre.abs().max_element())
            .max(half);
        let radius = half + 1e-6 * scale;
        let v = centre - apex;
        let dist = v.length();
        if dist <= radius {
            return true; // the apex is in the sphere
        }
        if dist - radius > f64::from(self.range) {
            return false;
        }
        // the sphere seen from the apex spans asin(radius / dist) around v
        let spread = (radius / dist).asin() + f64::from(self.outer);
        if spread >= std::f64::consts::PI {
            return true;
        }
        v.dot(self.direction.as_dvec3()) >= dist * spread.cos()
    }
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
    /// A spot light whose axis is zero or not finite, whose outer angle is
    /// not in `(0, π/2]` ([`MAX_SPOT_ANGLE`]), whose inner angle is not in
    /// `[0, outer]`, or whose range is not positive.
    #[error("spot light: {0}")]
    Spot(&'static str),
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
                cone: None,
            });
        }
        let p = v.truncate() / v.w;
        if !p.is_finite() {
            return Err(LightError::Overflow(v));
        }
        if p.abs().max_element() > MAX_POINT_COORDINATE {
            return Err(LightError::TooFar(v));
        }
        Ok(Self {
            v: p.extend(1.0),
            cone: None,
        })
    }

    /// A spot light at `position` pointing along `direction`, lighting
    /// within `outer_angle` (radians, a half-angle in `(0, π/2]`) of its
    /// axis; the inner angle equals the outer, the range is unlimited
    /// ([`Light::with_inner_angle`], [`Light::with_range`]). Its volumes
    /// are the point light's.
    ///
    /// # Errors
    ///
    /// As [`Light::point`], and [`LightError::Spot`].
    ///
    /// See [`Cone`] for an example.
    pub fn spot(position: Vec3, direction: Vec3, outer_angle: f32) -> Result<Self, LightError> {
        let mut light = Self::point(position)?;
        let len = direction.length();
        if !(len.is_finite() && len > 0.0) {
            return Err(LightError::Spot("the axis must be finite and non-zero"));
        }
        if !(outer_angle > 0.0 && outer_angle <= MAX_SPOT_ANGLE) {
            return Err(LightError::Spot("the outer angle must be in (0, π/2]"));
        }
        light.cone = Some(Cone {
            direction: direction / len,
            outer: outer_angle,
            inner: outer_angle,
            range: f32::INFINITY,
        });
        Ok(light)
    }

    /// This spot light with its falloff starting at `inner_angle`.
    ///
    /// # Errors
    ///
    /// [`LightError::Spot`] for a light that is not a spot or an angle not
    /// in `[0, outer]`.
    pub fn with_inner_angle(mut self, inner_angle: f32) -> Result<Self, LightError> {
        let cone = self
            .cone
            .as_mut()
            .ok_or(LightError::Spot("only a spot light has an inner angle"))?;
        if !(inner_angle >= 0.0 && inner_angle <= cone.outer) {
            return Err(LightError::Spot("the inner angle must be in [0, outer]"));
        }
        cone.inner = inner_angle;
        Ok(self)
    }

    /// This spot light lighting only within `range` of itself.
    ///
    /// # Errors
    ///
    /// [`LightError::Spot`] for a light that is not a spot or a range that
    /// is not positive (infinity is no limit).
    ///
    /// See [`Cone::may_reach`] for an example.
    pub fn with_range(mut self, range: f32) -> Result<Self, LightError> {
        let cone = self
            .cone
            .as_mut()
            .ok_or(LightError::Spot("only a spot light has a range here"))?;
        if range.is_nan() || range <= 0.0 {
            return Err(LightError::Spot("the range must be positive"));
        }
        cone.range = range;
        Ok(self)
    }

    /// A spot light's cone; `None` for point and directional lights.
    #[must_use]
    pub fn cone(&self) -> Option<&Cone> {
        self.cone.as_ref()
    }

    /// This light's position (or direction) with `other`'s cone: a spot
    /// light moved, e.g. relative to a render origin. A directional light
    /// takes none.
    #[must_use]
    pub fn with_cone_of(mut self, other: &Light) -> Self {
        if self.is_point() {
            self.cone = other.cone;
        }
        self
    }

    /// `"point"`, `"directional"` or `"spot"` (the CLI's JSON `kind`).
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::Light;
    /// assert_eq!(Light::directional(Vec3::Z)?.kind(), "directional");
    /// assert_eq!(Light::spot(Vec3::Z, Vec3::NEG_Z, 0.5)?.kind(), "spot");
    /// # Ok::<(), shadow_volume::LightError>(())
    /// ```
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match (self.is_point(), self.cone.is_some()) {
            (false, _) => "directional",
            (true, false) => "point",
            (true, true) => "spot",
        }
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
