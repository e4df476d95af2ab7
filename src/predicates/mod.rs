//! Exact predicates on `f32` inputs: the signs every later stage decides
//! by, computed once here so that two stages can never disagree.
//!
//! - `orient`: orientation determinants (3×3, 4×4, a face against a
//!   homogeneous light, zero area), Shewchuk's adaptive filter → exact
//!   expansion arithmetic (Shewchuk 1997).
//! - `homogeneous`: how a projective segment or ray meets a triangle
//!   whose vertices may lie at infinity (`w = 0`) — the crossing tests the
//!   watertightness verifier and the CPU ground truth both count with —
//!   and the `f64` filter that decides most of them without the exact
//!   path.
//!
//! Depends on nothing else in the crate.

pub(crate) mod homogeneous;
pub(crate) mod orient;

pub use self::homogeneous::{at_infinity, collinear, segment_crossing, Crossing};
pub(crate) use self::orient::{coplanar, EPS};

/// `a.min(b)` as one instruction (`minsd`) for the error-bound
/// arithmetic of the filters: on finite inputs it is `f64::min`; a NaN
/// (which those inputs never give) leaves a bound that decides nothing.
#[inline(always)]
pub(crate) fn fmin(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// `a.max(b)` as one instruction (`maxsd`); see [`fmin`].
#[inline(always)]
pub(crate) fn fmax(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}
pub use self::orient::{
    coplanar_point_in_triangle, det3_sign, det4_sign, is_zero_area, orient_light,
    orient_light_exact,
};
