//! The words every stage speaks: how a face stands to a light
//! ([`Facing`]) and a cluster of faces ([`ClusterState`]), and the named
//! options — [`Precision`], [`Scheme`], [`Caps`], [`Method`] — with the
//! one spelling the CLI, JSON and technique settings use (`Display` and
//! `FromStr` from each type's `name()`). Any module may import this one;
//! it imports none of the crate.

use std::fmt;
use std::str::FromStr;

/// How one face stands to one light: the sign of `det(b − a, c − a, l −
/// w·a)` for the face `(a, b, c)` and the homogeneous light `(l, w)`.
///
/// Stored as one byte (`repr(i8)`, the value being the sign), so a facing
/// array is the compact per-face bit the silhouette pass reads; [`Facing::value`]
/// gives the sign as a number. Every later decision (silhouette
/// multiplicities, caps) reads these values, never its own arithmetic.
///
/// ```
/// use shadow_volume::Facing;
/// assert_eq!(Facing::from_sign(3.5_f32), Facing::Lit);
/// assert_eq!(Facing::Behind.value(), -1);
/// assert!(!Facing::InPlane.is_lit());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[repr(i8)]
pub enum Facing {
    /// The face turns its back to the light (negative determinant).
    Behind = -1,
    /// The light is in the face's plane, or the face has zero area: neither
    /// lit nor behind.
    #[default]
    InPlane = 0,
    /// The light is on the face's front side (positive determinant).
    Lit = 1,
}

impl Facing {
    /// The facing whose sign is that of `x` (`0` and NaN: [`Facing::InPlane`]).
    ///
    /// ```
    /// use shadow_volume::Facing;
    /// assert_eq!(Facing::from_sign(-0.0_f64), Facing::InPlane);
    /// assert_eq!(Facing::from_sign(-2_i32), Facing::Behind);
    /// ```
    #[inline]
    #[must_use]
    pub fn from_sign<T: PartialOrd + Default>(x: T) -> Self {
        let zero = T::default();
        if x > zero {
            Self::Lit
        } else if x < zero {
            Self::Behind
        } else {
            Self::InPlane
        }
    }

    /// The sign: `1` lit, `-1` behind, `0` in plane.
    #[inline]
    #[must_use]
    pub const fn value(self) -> i8 {
        self as i8
    }

    /// Whether the face is lit.
    #[inline]
    #[must_use]
    pub const fn is_lit(self) -> bool {
        matches!(self, Self::Lit)
    }
}

/// What one test per light decides for a cluster of faces
/// ([`Clusters::classify`](crate::volume::Clusters::classify)): every face
/// lit, every face behind, or neither (its faces are tested one by one,
/// and a cluster stays `Mixed` when they differ or one is in the light's
/// plane). Every edge between two clusters of the same uniform state is
/// no silhouette edge under either scheme, which is what the clustered
/// scan skips on.
///
/// ```
/// use shadow_volume::{volume::ClusterState, Facing};
/// assert_eq!(ClusterState::Lit.uniform(), Some(Facing::Lit));
/// assert_eq!(ClusterState::Mixed.uniform(), None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[repr(i8)]
pub enum ClusterState {
    /// Every face turns its back to the light.
    Behind = -1,
    /// Undecided by the cluster's test, or faces that differ.
    #[default]
    Mixed = 0,
    /// Every face is lit.
    Lit = 1,
}

impl ClusterState {
    /// The facing every face of the cluster has, if one does.
    #[inline]
    #[must_use]
    pub const fn uniform(self) -> Option<Facing> {
        match self {
            Self::Behind => Some(Facing::Behind),
            Self::Lit => Some(Facing::Lit),
            Self::Mixed => None,
        }
    }
}

/// How the facing determinant is evaluated. See the module docs for when
/// each one goes wrong.
///
/// # Limits: beyond these, use `Exact`
///
/// For a face `(a, b, c)` and a light `l`, the determinant is `|n|·h`,
/// `n = (b − a) × (c − a)` and `h` the light's distance from the face's
/// plane (for a directional light `l` a direction: `|n|·|l|·sin` of its
/// angle to the plane). Measured and asserted face by face over the
/// extremes sweep (`tests/extremes_sweep.rs`: coordinate scale 1e-4 …
/// 1e7, offsets to 1e7, lights 1e-6 … 1e12 away, on faces, edges and
/// vertices, slivers one `f32` ulp wide, 1e-4 next to 500-unit
/// triangles; docs/accuracy.md has the tables and the chart):
///
/// - `Fast` is right on every face with
///   `|n|·h > 8 · 2⁻²⁴ · |b − a|·|c − a| · (|l| + |a|)` — for a well-shaped
///   face, a light farther than about `5e-7 · (|l| + |a|)` from the face's
///   own plane. Slivers need `|b − a|·|c − a| / |n|` (one over the sine of
///   their angle at `a`) times more. On the tilted wall of 80,000 faces,
///   whose `f32`-rounded faces tilt their planes by ~1e-5 rad about the
///   wall's, that means: wrong faces (up to 745) while the light is within
///   about 1e-4 of the wall near the origin, within 0.3 at 1e4 from it, and
///   still 10 units off at 1e6 (where rounding makes every face a sliver).
///   Beyond that — a light on or near a face's plane, a wall lit edge-on,
///   coordinates large against the faces — use `Exact`.
/// - `F64` is right on every face with
///   `|n|·h > 16 · 2⁻⁵³ · |b − a|·|c − a| · |l − a|` (about `2e-15`
///   relative); the sweep found no face it got wrong, lights one `f32` ulp
///   off a plane included. Use `Exact` where a wrong face matters at all:
///   it costs little more (see docs/performance.md).
/// - `Exact`: the true sign everywhere; zero wrong faces and zero volumes
///   that are not watertight across the whole sweep.
///
/// ```
/// use shadow_volume::{Precision, VolumeOptions};
/// assert_eq!(VolumeOptions::DEFAULT.precision, Precision::Exact);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
#[non_exhaustive]
pub enum Precision {
    /// `f32` plane equations.
    Fast,
    /// `f64` determinant from the vertices.
    F64,
    /// Filtered `f32` planes with an exact fallback: always right.
    #[default]
    Exact,
}

impl Precision {
    /// The lower-case name used by the CLI and JSON (`fast`, `f64`, `exact`).
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Fast => "fast",
            Self::F64 => "f64",
            Self::Exact => "exact",
        }
    }
}

/// Which faces contribute to the volume.
///
/// ```
/// use shadow_volume::{Scheme, VolumeOptions};
/// assert_eq!(VolumeOptions::DEFAULT.scheme, Scheme::Auto);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
#[non_exhaustive]
pub enum Scheme {
    /// `Closed` where the topology report says closed and every component
    /// faces out (`TopologyReport::closed_outward`) and the point light is
    /// not on the surface, `Robust` otherwise.
    #[default]
    Auto,
    /// Lit faces only: correct for closed, consistently oriented meshes
    /// with the light outside them; the stencil count is the number of lit
    /// faces between a point and the light. (A point light *inside* a
    /// closed caster lights no outward face, so this scheme casts nothing
    /// there, where the robust one shadows everything outside.)
    Closed,
    /// Every face (unlit ones flipped): correct for any triangle soup —
    /// open, non-manifold, non-orientable, self-intersecting — at about
    /// twice the geometry; the count is the number of surfaces crossed.
    Robust,
}

impl Scheme {
    /// The lower-case name used by the CLI and JSON.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Closed => "closed",
            Self::Robust => "robust",
        }
    }
}

/// Which caps to build.
///
/// ```
/// use shadow_volume::{volume::Caps, VolumeOptions};
/// assert_eq!(VolumeOptions::DEFAULT.caps, Caps::Both);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
#[non_exhaustive]
pub enum Caps {
    /// Light and dark cap (z-fail; the dark cap is empty for directional
    /// lights).
    #[default]
    Both,
    /// Sides only (z-pass, valid when the near plane cannot cut the
    /// volume; see `method`).
    None,
}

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
}

/// How much of each volume to draw: what a scene needs, modelled (Doom 3's
/// per-light scissor; Lloyd et al.'s CC shadow volumes, 2004).
///
/// ```
/// use shadow_volume::Cull;
/// assert_eq!("clamp".parse::<Cull>(), Ok(Cull::Clamp));
/// assert!(Cull::Clamp > Cull::Scissor && Cull::Scissor > Cull::None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub enum Cull {
    /// Every volume whole, on the whole screen (only the frustum cull of
    /// [`Method::None`]).
    None,
    /// Each volume scissored to the screen rectangle its light can reach
    /// and the volume can cover ([`crate::volume::light_bounds`],
    /// [`crate::volume::volume_bounds`]).
    Scissor,
    /// Scissored, and cut at a plane beyond the last receiver its shadow
    /// can fall on ([`crate::volume::clamp_plane`]); a caster whose shadow
    /// falls on no receiver is culled.
    #[default]
    Clamp,
}

impl Cull {
    /// `none`, `scissor` or `clamp`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Scissor => "scissor",
            Self::Clamp => "clamp",
        }
    }
}

/// A name that is not one of an option's: what was parsed, what was given
/// and the names it takes.
///
/// ```
/// use shadow_volume::{ParseNameError, Precision};
/// let e: ParseNameError = "fastest".parse::<Precision>().unwrap_err();
/// assert_eq!(e.to_string(), "the precision takes fast, f64 or exact, not 'fastest'");
/// assert_eq!(e.got(), "fastest");
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseNameError {
    what: &'static str,
    got: String,
    names: &'static [&'static str],
}

impl ParseNameError {
    /// The name given.
    #[must_use]
    pub fn got(&self) -> &str {
        &self.got
    }

    /// The names the option takes.
    #[must_use]
    pub fn names(&self) -> &'static [&'static str] {
        self.names
    }
}

impl fmt::Display for ParseNameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} takes ", self.what)?;
        if let Some((last, rest)) = self.names.split_last() {
            if !rest.is_empty() {
                write!(f, "{} or ", rest.join(", "))?;
            }
            f.write_str(last)?;
        }
        write!(f, ", not '{}'", self.got)
    }
}

impl std::error::Error for ParseNameError {}

/// `Display` and `FromStr` for an option from its variants and `name()`.
macro_rules! names {
    ($ty:ty, $what:literal, [$($variant:expr),+ $(,)?]) => {
        impl fmt::Display for $ty {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }

        impl FromStr for $ty {
            type Err = ParseNameError;
            fn from_str(s: &str) -> Result<Self, ParseNameError> {
                const ALL: &[$ty] = &[$($variant),+];
                const NAMES: &[&str] = &[$($variant.name()),+];
                ALL.iter().copied().find(|v| v.name() == s).ok_or_else(|| ParseNameError {
                    what: $what,
                    got: s.to_owned(),
                    names: NAMES,
                })
            }
        }
    };
}

names!(
    Precision,
    "the precision",
    [Precision::Fast, Precision::F64, Precision::Exact]
);
names!(
    Scheme,
    "the scheme",
    [Scheme::Auto, Scheme::Closed, Scheme::Robust]
);
names!(
    Method,
    "the method",
    [Method::None, Method::ZPass, Method::ZFail]
);
names!(Cull, "the cull", [Cull::None, Cull::Scissor, Cull::Clamp]);

#[cfg(test)]
mod tests {
    use super::*;

    /// Every variant's name parses back to it, and the error lists exactly
    /// the names that parse.
    fn round_trip<T: FromStr<Err = ParseNameError> + fmt::Display + PartialEq + fmt::Debug>(
        all: &[T],
    ) {
        for v in all {
            assert_eq!(v.to_string().parse::<T>().as_ref(), Ok(v));
        }
        let e = "?".parse::<T>().unwrap_err();
        let shown: Vec<String> = all.iter().map(ToString::to_string).collect();
        assert_eq!(e.names(), shown);
    }

    #[test]
    fn names_round_trip_and_errors_list_them() {
        round_trip(&[Precision::Fast, Precision::F64, Precision::Exact]);
        round_trip(&[Scheme::Auto, Scheme::Closed, Scheme::Robust]);
        round_trip(&[Method::None, Method::ZPass, Method::ZFail]);
        round_trip(&[Cull::None, Cull::Scissor, Cull::Clamp]);
        assert_eq!(
            "zfil".parse::<Method>().unwrap_err().to_string(),
            "the method takes none, zpass or zfail, not 'zfil'"
        );
    }
}
