//! Homogeneous crossing tests: how a projective segment or ray meets a
//! triangle whose vertices may lie at infinity (`w = 0`).
//!
//! A shadow volume's far vertices are points at infinity, so its triangles
//! are projective: Cramer's rule on the five vectors of a segment and a
//! triangle in ℝ⁴ decides a crossing and its side by the signs of five
//! 4×4 minors, each exact ([`super::orient::det4_sign`]); a triangle with
//! all three vertices at infinity is crossed where the ray's direction is
//! inside its cone of directions (three 3×3 minors). Nothing here needs a
//! far plane. Used by the watertightness verifier ([`crate::watertight`])
//! and by the CPU ground truth ([`crate::truth`]), which puts the `f64`
//! filter below in front of the exact tests.

use glam::{DVec4, Vec3};

use super::orient::{det3_sign, det4_sign};

/// How a path segment meets one triangle.
///
/// See [`segment_crossing`] for an example.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Crossing {
    /// No intersection.
    Miss,
    /// Crosses the triangle's interior; `+1` when leaving through its
    /// front (counter-clockwise) side, `−1` when entering.
    Cross(i32),
    /// Touches an edge, a vertex or lies in the plane: the caller should
    /// pick another path.
    Degenerate,
}

/// How the projective segment from `x` to `y` (the points `λx + μy`,
/// `λ, μ ≥ 0`, homogeneous) meets the triangle `(a, b, c)` (the points
/// `αa + βb + γc`, all coefficients `≥ 0`). Exact on `f32` inputs.
///
/// With `x = (p, 1)` and `y = (d, 0)` this is the ray from `p` in direction
/// `d`; with `y = (l, 1)` the segment from `p` to `l`.
///
/// ```
/// use shadow_volume::predicates::{segment_crossing, Crossing};
/// let (a, b, c) = ([0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0]);
/// let up = segment_crossing([0.2, 0.2, -1.0, 1.0], [0.0, 0.0, 1.0, 0.0], a, b, c);
/// assert_eq!(up, Crossing::Cross(1)); // leaves through the front (+z) side
/// let miss = segment_crossing([0.2, 0.2, 1.0, 1.0], [0.0, 0.0, 1.0, 0.0], a, b, c);
/// assert_eq!(miss, Crossing::Miss);
/// ```
#[must_use]
pub fn segment_crossing(
    x: [f32; 4],
    y: [f32; 4],
    a: [f32; 4],
    b: [f32; 4],
    c: [f32; 4],
) -> Crossing {
    // The five vectors x, y, a, b, c in R⁴ satisfy one linear relation
    // λx + μy − αa − βb − γc = 0 whose coefficients are the signed 4×4
    // minors (Cramer). A crossing needs all five of one strict sign.
    let coeffs = [
        det4_sign(&[y, a, b, c]),  // λ
        -det4_sign(&[x, a, b, c]), // μ
        -det4_sign(&[x, y, b, c]), // α
        det4_sign(&[x, y, a, c]),  // β
        -det4_sign(&[x, y, a, b]), // γ
    ];
    classify(&coeffs)
}

fn classify(coeffs: &[i32]) -> Crossing {
    let pos = coeffs.iter().filter(|&&s| s > 0).count();
    let neg = coeffs.iter().filter(|&&s| s < 0).count();
    if pos > 0 && neg > 0 {
        Crossing::Miss
    } else if pos == coeffs.len() {
        Crossing::Cross(1)
    } else if neg == coeffs.len() {
        Crossing::Cross(-1)
    } else {
        // a zero coefficient: through an edge, a vertex, an endpoint or
        // within the plane
        Crossing::Degenerate
    }
}

/// The path crosses the plane at infinity at `(d, 0)`, going from `w > 0` to
/// `w < 0`: it crosses a triangle at infinity iff `d` is strictly inside the
/// triangle's cone of directions, leaving through its front when the
/// directions are counter-clockwise seen from outside (`det > 0`).
pub fn at_infinity(d: Vec3, a: [f32; 4], b: [f32; 4], c: [f32; 4]) -> Crossing {
    let (a, b, c) = (
        Vec3::from_slice(&a[..3]),
        Vec3::from_slice(&b[..3]),
        Vec3::from_slice(&c[..3]),
    );
    let o = det3_sign(a, b, c);
    if o == 0 {
        return Crossing::Degenerate;
    }
    // Cramer: d = αa + βb + γc; inside the cone iff α, β, γ > 0.
    let coeffs = [
        o * det3_sign(d, b, c),
        o * det3_sign(a, d, c),
        o * det3_sign(a, b, d),
    ];
    if coeffs.iter().any(|&s| s < 0) {
        Crossing::Miss
    } else if coeffs.iter().all(|&s| s > 0) {
        Crossing::Cross(o)
    } else {
        Crossing::Degenerate
    }
}

/// Three homogeneous points on one projective line: every 3×3 minor of the
/// 3×4 matrix is zero (exactly).
pub fn collinear(a: [f32; 4], b: [f32; 4], c: [f32; 4]) -> bool {
    let cols = [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]];
    cols.iter().all(|&[i, j, k]| {
        det3_sign(
            Vec3::new(a[i], a[j], a[k]),
            Vec3::new(b[i], b[j], b[k]),
            Vec3::new(c[i], c[j], c[k]),
        ) == 0
    })
}

/// 32 units in the last place of `f64`: covers the error of a 3×3 minor of
/// `f32` entries evaluated in `f64` and of its dot product with an `f32`
/// direction (about 9 ε × permanent).
pub(crate) const FILTER: f64 = 32.0 * f64::EPSILON * 0.5;

/// The cofactor vector of rows `p, q, r` (`det[Y, p, q, r] = cof · Y`) in
/// `f64`, and the permanents bounding each entry's rounding error.
pub(crate) fn cofactors(p: [f32; 4], q: [f32; 4], r: [f32; 4]) -> (DVec4, DVec4) {
    let mut cof = [0.0; 4];
    let mut perm = [0.0; 4];
    for i in 0..4 {
        let cols: Vec<usize> = (0..4).filter(|&c| c != i).collect();
        let (j, k, l) = (cols[0], cols[1], cols[2]);
        let m = |row: &[f32; 4], c: usize| f64::from(row[c]);
        let terms = [
            m(&p, j) * m(&q, k) * m(&r, l),
            -(m(&p, j) * m(&q, l) * m(&r, k)),
            -(m(&p, k) * m(&q, j) * m(&r, l)),
            m(&p, k) * m(&q, l) * m(&r, j),
            m(&p, l) * m(&q, j) * m(&r, k),
            -(m(&p, l) * m(&q, k) * m(&r, j)),
        ];
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        cof[i] = sign * terms.iter().sum::<f64>();
        perm[i] = terms.iter().map(|t| t.abs()).sum();
    }
    (DVec4::from_array(cof), DVec4::from_array(perm))
}
