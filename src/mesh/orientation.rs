//! Which way each closed component faces: the sign of its signed volume,
//! decided with a proven error bound.
//!
//! A closed, consistently oriented component bounds a solid; its signed
//! volume `V = ⅙ Σ det(a − o, b − o, c − o)` (any origin `o`) is positive
//! when its counter-clockwise fronts face out, negative when the whole
//! component is turned inside out — a common export mistake — or when it
//! is the wall of a cavity inside another component. The closed scheme is
//! right only for outward solids, so [`crate::mesh::TopologyReport`] counts
//! the other two kinds and the volume stage's `Scheme::Auto` picks the
//! robust scheme for them.
//!
//! The sum is computed in `f64` about the component's first vertex, with
//! the forward error bound of the determinants and the recursive sum
//! (Higham, *Accuracy and Stability of Numerical Algorithms*, §3 and §4):
//! `|V̂ − V| ≤ (8 + n)·ε·Σ permanents`. A sign is claimed only when `|V̂|`
//! exceeds twice that bound; otherwise the component is [`Orientation::Flat`]
//! (a zero-volume pillow such as a double-sided sheet, or cancellation too
//! close to call) and treated like an inverted one: never a wrong verdict.
//! `f32` coordinates, their differences and triple products stay far inside
//! the `f64` range, so nothing overflows.

use glam::{DVec3, Vec3};

use crate::predicates::EPS;

/// How a component of a mesh faces.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::mesh::{orientation_of, Orientation};
/// use shadow_volume::mesh::shapes;
/// let cube = shapes::cube(Vec3::ZERO, Vec3::ONE);
/// assert_eq!(orientation_of(cube.positions(), cube.triangles()), Orientation::Outward);
/// let inverted: Vec<[u32; 3]> = cube.triangles().iter().map(|t| [t[0], t[2], t[1]]).collect();
/// assert_eq!(orientation_of(cube.positions(), &inverted), Orientation::Inward);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Orientation {
    /// Closed, positive signed volume: fronts face out.
    Outward,
    /// Closed, negative signed volume: turned inside out, or a cavity's
    /// wall.
    Inward,
    /// Closed, but the signed volume is zero or too close to zero to call.
    Flat,
    /// Not closed: no inside, no orientation to speak of.
    Open,
}

impl Orientation {
    /// The lower-case name used in reports and JSON.
    ///
    /// ```
    /// use shadow_volume::mesh::Orientation;
    /// assert_eq!(Orientation::Inward.name(), "inward");
    /// ```
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Outward => "outward",
            Self::Inward => "inward",
            Self::Flat => "flat",
            Self::Open => "open",
        }
    }
}

/// Accumulates one component's signed volume (six times it) with the
/// error bound of its evaluation.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::mesh::{Orientation, SignedVolume};
/// let mut v = SignedVolume::new(Vec3::ZERO);
/// // the unit tetrahedron, outward
/// let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
/// for [a, b, c] in [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
///     v.add(p[a], p[b], p[c]);
/// }
/// assert_eq!(v.orientation(), Orientation::Outward);
/// assert!((v.value() - 1.0).abs() < 1e-12); // 6 · (1/6)
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignedVolume {
    origin: DVec3,
    sum: f64,
    permanent: f64,
    terms: usize,
}

impl SignedVolume {
    /// An empty sum about `origin` (best a vertex of the component).
    ///
    /// ```
    /// use shadow_volume::mesh::{Orientation, SignedVolume};
    /// assert_eq!(SignedVolume::new(glam::Vec3::ZERO).orientation(), Orientation::Flat);
    /// ```
    #[must_use]
    pub fn new(origin: Vec3) -> Self {
        Self {
            origin: origin.as_dvec3(),
            sum: 0.0,
            permanent: 0.0,
            terms: 0,
        }
    }

    /// Adds the triangle `(a, b, c)`.
    ///
    /// See [`SignedVolume`] for an example.
    pub fn add(&mut self, a: Vec3, b: Vec3, c: Vec3) {
        let (a, b, c) = (
            a.as_dvec3() - self.origin,
            b.as_dvec3() - self.origin,
            c.as_dvec3() - self.origin,
        );
        let bc = b.cross(c);
        self.sum += a.dot(bc);
        self.permanent += a.x.abs() * ((b.y * c.z).abs() + (b.z * c.y).abs())
            + a.y.abs() * ((b.z * c.x).abs() + (b.x * c.z).abs())
            + a.z.abs() * ((b.x * c.y).abs() + (b.y * c.x).abs());
        self.terms += 1;
    }

    /// Six times the signed volume, as computed (see
    /// [`SignedVolume::error_bound`]).
    ///
    /// See [`SignedVolume`] for an example.
    #[must_use]
    pub fn value(&self) -> f64 {
        self.sum
    }

    /// A bound on `|value() − exact|`: each difference to the origin, each
    /// product and each sum rounds once.
    ///
    /// ```
    /// use shadow_volume::mesh::SignedVolume;
    /// assert_eq!(SignedVolume::new(glam::Vec3::ZERO).error_bound(), 0.0);
    /// ```
    #[must_use]
    pub fn error_bound(&self) -> f64 {
        (8.0 + self.terms as f64) * EPS * self.permanent * (1.0 + 1e-6)
    }

    /// [`Orientation::Outward`] or [`Orientation::Inward`] when the sign is
    /// certain, [`Orientation::Flat`] otherwise (the surface is assumed
    /// closed; [`Orientation::Open`] is for the caller to say).
    ///
    /// See [`SignedVolume`] for an example.
    #[must_use]
    pub fn orientation(&self) -> Orientation {
        if self.sum.abs() > 2.0 * self.error_bound() && self.terms > 0 {
            if self.sum > 0.0 {
                Orientation::Outward
            } else {
                Orientation::Inward
            }
        } else {
            Orientation::Flat
        }
    }
}

/// The orientation of the closed surface `triangles` over `positions`,
/// taken as one component (the caller knows it is closed). Out-of-range
/// indices are skipped.
///
/// See [`Orientation`] for an example.
#[must_use]
pub fn orientation_of(positions: &[Vec3], triangles: &[[u32; 3]]) -> Orientation {
    let at = |i: u32| positions.get(i as usize).copied();
    let Some(origin) = triangles.first().and_then(|t| at(t[0])) else {
        return Orientation::Flat;
    };
    let mut v = SignedVolume::new(origin);
    for t in triangles {
        if let (Some(a), Some(b), Some(c)) = (at(t[0]), at(t[1]), at(t[2])) {
            v.add(a, b, c);
        }
    }
    v.orientation()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    #[test]
    fn far_from_the_origin_and_huge_still_decide() {
        for (lo, size) in [(1e6, 0.5), (-3e38, 1e38), (1e-30, 1e-32)] {
            let cube = shapes::cube(Vec3::splat(lo), Vec3::splat(lo + size));
            assert_eq!(
                orientation_of(cube.positions(), cube.triangles()),
                Orientation::Outward,
                "{lo} {size}"
            );
        }
    }

    #[test]
    fn a_double_sided_sheet_is_flat() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
        assert_eq!(
            orientation_of(&p, &[[0, 1, 2], [0, 2, 1]]),
            Orientation::Flat
        );
    }
}
