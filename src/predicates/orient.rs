//! Exact geometric predicates on `f32` inputs.
//!
//! Follows Shewchuk, "Adaptive Precision Floating-Point Arithmetic and Fast
//! Robust Geometric Predicates" (1997): a floating-point filter with a proven
//! error bound decides the sign when it can, and exact expansion arithmetic
//! (Knuth's two-sum, Dekker's two-product, Shewchuk's grow-expansion with
//! zero elimination) decides the rest.
//!
//! The exact stage works on the polynomial expanded in the original `f32`
//! coordinates. A product of two `f32` values is exact in `f64`, a product
//! of three is exact as a two-term expansion, and `f32`'s exponent range is
//! small enough that nothing here overflows or underflows in `f64`, so the
//! result is the true sign for every finite `f32` input.

use glam::{Vec3, Vec4};

/// Unit round-off of `f64`.
pub(crate) const EPS: f64 = f64::EPSILON * 0.5;

#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let x = a + b;
    let bv = x - a;
    let av = x - bv;
    (x, (a - av) + (b - bv))
}

#[inline]
fn split(a: f64) -> (f64, f64) {
    // 2^27 + 1
    let c = 134_217_729.0 * a;
    let hi = c - (c - a);
    (hi, a - hi)
}

/// `a * b` as an exact two-term expansion `(product, error)`.
#[inline]
fn two_product(a: f64, b: f64) -> (f64, f64) {
    let x = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    let err = x - ah * bh - al * bh - ah * bl;
    (x, al * bl - err)
}

/// Sign (-1, 0, 1) of the exact sum of `terms` (at most 128 of them).
///
/// Builds a non-overlapping expansion with Shewchuk's grow-expansion (zero
/// elimination); its largest component carries the sign.
pub(crate) fn exact_sum_sign(terms: &[f64]) -> i32 {
    let mut e = [0.0f64; 128];
    let mut len = 0usize;
    for &b in terms {
        let mut q = b;
        let mut out = 0usize;
        for i in 0..len {
            let (s, h) = two_sum(q, e[i]);
            q = s;
            if h != 0.0 {
                e[out] = h;
                out += 1;
            }
        }
        if q != 0.0 && out < e.len() {
            e[out] = q;
            out += 1;
        }
        len = out;
    }
    if len == 0 {
        0
    } else if e[len - 1] > 0.0 {
        1
    } else {
        -1
    }
}

/// Pushes the exact value of `x * y * z` (f32 inputs) as two terms.
#[inline]
fn push_triple(terms: &mut [f64; 64], n: &mut usize, x: f32, y: f32, z: f32, sign: f64) {
    let xy = x as f64 * y as f64; // exact: 48 significant bits
    let (p, e) = two_product(xy, z as f64);
    terms[*n] = sign * p;
    terms[*n + 1] = sign * e;
    *n += 2;
}

/// The six exact terms of `(a × b + b × c + c × a)[k]`, which equals
/// `((b − a) × (c − a))[k]`, the face normal's `k`-th component.
#[inline]
fn normal_terms(a: Vec3, b: Vec3, c: Vec3, k: usize) -> [(f32, f32, f32, f32); 3] {
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    // (p × q)[k] = p[i] q[j] − p[j] q[i]
    [
        (a[i], b[j], a[j], b[i]),
        (b[i], c[j], b[j], c[i]),
        (c[i], a[j], c[j], a[i]),
    ]
}

/// Sign of the 3×3 determinant with rows `r0, r1, r2`, exact for `f32`
/// entries.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::predicates::det3_sign;
/// assert_eq!(det3_sign(Vec3::X, Vec3::Y, Vec3::Z), 1);
/// assert_eq!(det3_sign(Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)), 0);
/// ```
#[must_use]
pub fn det3_sign(r0: Vec3, r1: Vec3, r2: Vec3) -> i32 {
    let (a, b, c) = (r0.as_dvec3(), r1.as_dvec3(), r2.as_dvec3());
    let t = [
        a.x * b.y * c.z,
        -(a.x * b.z * c.y),
        a.y * b.z * c.x,
        -(a.y * b.x * c.z),
        a.z * b.x * c.y,
        -(a.z * b.y * c.x),
    ];
    let sum: f64 = t.iter().sum();
    let abs: f64 = t.iter().map(|x| x.abs()).sum();
    // one rounding per triple product (the pair product is exact) plus five
    // additions
    if sum.abs() > 8.0 * EPS * abs {
        return if sum > 0.0 { 1 } else { -1 };
    }
    let mut terms = [0.0f64; 64];
    let mut n = 0;
    let p = [r0, r1, r2];
    for (i, j, k, s) in [
        (0, 1, 2, 1.0),
        (0, 2, 1, -1.0),
        (1, 2, 0, 1.0),
        (1, 0, 2, -1.0),
        (2, 0, 1, 1.0),
        (2, 1, 0, -1.0),
    ] {
        push_triple(&mut terms, &mut n, p[0][i], p[1][j], p[2][k], s);
    }
    exact_sum_sign(&terms[..n])
}

/// Sign of the 4×4 determinant with rows `r` (homogeneous points), exact
/// for `f32` entries: an `f64` filter, then 24 four-fold products as exact
/// four-term expansions.
///
/// ```
/// use shadow_volume::predicates::det4_sign;
/// let id = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]];
/// assert_eq!(det4_sign(&id), 1);
/// ```
#[must_use]
pub fn det4_sign(r: &[[f32; 4]; 4]) -> i32 {
    let m = |i: usize, j: usize| r[i][j] as f64;
    // 2×2 minors of rows 0, 1 and of rows 2, 3 (products exact in f64)
    let pairs = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
    let mut s = [0.0; 6];
    let mut sa = [0.0; 6];
    let mut c = [0.0; 6];
    let mut ca = [0.0; 6];
    for (k, &(i, j)) in pairs.iter().enumerate() {
        let (p, q) = (m(0, i) * m(1, j), m(0, j) * m(1, i));
        s[k] = p - q;
        sa[k] = p.abs() + q.abs();
        let (p, q) = (m(2, i) * m(3, j), m(2, j) * m(3, i));
        c[k] = p - q;
        ca[k] = p.abs() + q.abs();
    }
    let det = s[0] * c[5] - s[1] * c[4] + s[2] * c[3] + s[3] * c[2] - s[4] * c[1] + s[5] * c[0];
    let perm = sa[0] * ca[5]
        + sa[1] * ca[4]
        + sa[2] * ca[3]
        + sa[3] * ca[2]
        + sa[4] * ca[1]
        + sa[5] * ca[0];
    if det.abs() > 16.0 * EPS * perm {
        return if det > 0.0 { 1 } else { -1 };
    }
    if perm == 0.0 {
        return 0;
    }
    // Leibniz expansion: 24 signed products of four f32 entries.
    let mut terms = [0.0f64; 96];
    let mut n = 0;
    let mut perm_idx = [0usize, 1, 2, 3];
    let mut sign = 1.0;
    permute(&mut perm_idx, 0, &mut sign, &mut |p, sg| {
        let xy = r[0][p[0]] as f64 * r[1][p[1]] as f64;
        let (h, l) = two_product(xy, r[2][p[2]] as f64);
        let w = r[3][p[3]] as f64;
        let (a, b) = two_product(h, w);
        let (c2, d) = two_product(l, w);
        terms[n] = sg * a;
        terms[n + 1] = sg * b;
        terms[n + 2] = sg * c2;
        terms[n + 3] = sg * d;
        n += 4;
    });
    exact_sum_sign(&terms[..n])
}

/// Heap's-style recursive enumeration of permutations with their parity.
fn permute(p: &mut [usize; 4], k: usize, sign: &mut f64, f: &mut impl FnMut(&[usize; 4], f64)) {
    if k == 4 {
        f(p, *sign);
        return;
    }
    for i in k..4 {
        p.swap(k, i);
        if i != k {
            *sign = -*sign;
        }
        permute(p, k + 1, sign, f);
        p.swap(k, i);
        if i != k {
            *sign = -*sign;
        }
    }
}

/// True when the triangle `(a, b, c)` has exactly zero area: the three
/// points are collinear (or coincide) in exact arithmetic on the `f32`
/// inputs.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::predicates::is_zero_area;
/// assert!(is_zero_area(Vec3::ZERO, Vec3::X, Vec3::new(2.0, 0.0, 0.0)));
/// assert!(!is_zero_area(Vec3::ZERO, Vec3::X, Vec3::new(2.0, 1e-30, 0.0)));
/// ```
#[must_use]
pub fn is_zero_area(a: Vec3, b: Vec3, c: Vec3) -> bool {
    for k in 0..3 {
        let pairs = normal_terms(a, b, c, k);
        let mut t = [0.0f64; 6];
        let mut sum = 0.0;
        let mut abs = 0.0;
        for (n, &(p, q, r, s)) in pairs.iter().enumerate() {
            // products of two f32 are exact in f64
            t[2 * n] = p as f64 * q as f64;
            t[2 * n + 1] = -(r as f64 * s as f64);
            sum += t[2 * n] + t[2 * n + 1];
            abs += t[2 * n].abs() + t[2 * n + 1].abs();
        }
        // Six exact terms summed with rounding: |error| <= 5 eps * abs.
        if sum.abs() > 8.0 * EPS * abs {
            return false;
        }
        if exact_sum_sign(&t) != 0 {
            return false;
        }
    }
    true
}

/// Exact sign of the `k`-th component of `(b − a) × (c − a)`: the signed
/// area of the triangle projected along axis `k`, times two.
fn projected_area_sign(a: Vec3, b: Vec3, c: Vec3, k: usize) -> i32 {
    let mut t = [0.0f64; 6];
    for (n, &(p, q, r, s)) in normal_terms(a, b, c, k).iter().enumerate() {
        // products of two f32 are exact in f64
        t[2 * n] = p as f64 * q as f64;
        t[2 * n + 1] = -(r as f64 * s as f64);
    }
    exact_sum_sign(&t)
}

/// Whether `p`, which the caller knows lies in the plane of the triangle
/// `(a, b, c)` (e.g. [`orient_light`] returned 0), lies in the closed
/// triangle: inside, on an edge or on a vertex. Exact: the triangle is
/// projected along an axis its normal is not perpendicular to, and the
/// three projected orientations are exact sums of products of two `f32`.
/// A zero-area triangle contains nothing.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::predicates::coplanar_point_in_triangle;
/// let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
/// assert!(coplanar_point_in_triangle(a, b, c, Vec3::new(0.25, 0.25, 0.0)));
/// assert!(coplanar_point_in_triangle(a, b, c, Vec3::X), "a vertex");
/// assert!(coplanar_point_in_triangle(a, b, c, Vec3::new(0.5, 0.5, 0.0)), "an edge");
/// assert!(!coplanar_point_in_triangle(a, b, c, Vec3::new(0.6, 0.5, 0.0)));
/// ```
#[must_use]
pub fn coplanar_point_in_triangle(a: Vec3, b: Vec3, c: Vec3, p: Vec3) -> bool {
    let Some((k, s)) = (0..3)
        .map(|k| (k, projected_area_sign(a, b, c, k)))
        .find(|&(_, s)| s != 0)
    else {
        return false;
    };
    [(a, b), (b, c), (c, a)]
        .iter()
        .all(|&(u, v)| projected_area_sign(u, v, p, k) * s >= 0)
}

/// Sign (-1, 0, 1) of `det(b − a, c − a, l − w·a)` for a homogeneous light
/// `(l, w)` with `w` equal to 0 or 1, evaluated exactly.
///
/// Positive means the light is on the front (counter-clockwise) side of the
/// face's plane. Lights with other `w` must be normalised first; any other
/// `w` gives 0.
///
/// ```
/// use glam::{Vec3, Vec4};
/// use shadow_volume::predicates::orient_light_exact;
/// let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
/// assert_eq!(orient_light_exact(a, b, c, Vec4::new(0.0, 0.0, 5.0, 1.0)), 1);
/// assert_eq!(orient_light_exact(a, b, c, Vec4::new(0.0, 0.0, -1.0, 0.0)), -1);
/// assert_eq!(orient_light_exact(a, b, c, Vec4::new(3.0, 7.0, 0.0, 1.0)), 0);
/// ```
#[must_use]
pub fn orient_light_exact(a: Vec3, b: Vec3, c: Vec3, light: Vec4) -> i32 {
    if light.w != 0.0 && light.w != 1.0 {
        return 0;
    }
    // det(b−a, c−a, l − w a) = l · (a×b + b×c + c×a) − w · det(a, b, c)
    let l = light.truncate();
    let mut terms = [0.0f64; 64];
    let mut n = 0usize;
    for k in 0..3 {
        for &(p, q, r, s) in &normal_terms(a, b, c, k) {
            push_triple(&mut terms, &mut n, l[k], p, q, 1.0);
            push_triple(&mut terms, &mut n, l[k], r, s, -1.0);
        }
    }
    if light.w == 1.0 {
        // det(a, b, c) = a · (b × c)
        for k in 0..3 {
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            push_triple(&mut terms, &mut n, a[k], b[i], c[j], -1.0);
            push_triple(&mut terms, &mut n, a[k], b[j], c[i], 1.0);
        }
    }
    exact_sum_sign(&terms[..n])
}

/// Whether triangle `t` lies in the plane of triangle `plane`, decided
/// exactly ([`orient_light`] of each vertex); a degenerate `plane` spans
/// none (false). The tie rule's "a face in the plane of the visible
/// surface" (docs/accuracy.md, "Ties").
pub(crate) fn coplanar(plane: [Vec3; 3], t: &[Vec3; 3]) -> bool {
    let [a, b, c] = plane;
    (b - a).cross(c - a) != Vec3::ZERO
        && t.iter().all(|v| orient_light(a, b, c, v.extend(1.0)) == 0)
}

/// Sign of `det(b − a, c − a, l − w·a)` with Shewchuk's orient3d filter
/// (error bound `(7 + 56ε)ε · permanent`) and the exact fallback.
///
/// ```
/// use glam::{Vec3, Vec4};
/// use shadow_volume::predicates::orient_light;
/// let l = Vec4::new(0.25, 0.25, 1e-30, 1.0);
/// assert_eq!(orient_light(Vec3::ZERO, Vec3::X, Vec3::Y, l), 1);
/// ```
#[must_use]
#[inline]
pub fn orient_light(a: Vec3, b: Vec3, c: Vec3, light: Vec4) -> i32 {
    let ad = a.as_dvec3();
    let e1 = b.as_dvec3() - ad;
    let e2 = c.as_dvec3() - ad;
    let v = light.truncate().as_dvec3() - light.w as f64 * ad;
    let m0 = e1.y * e2.z - e1.z * e2.y;
    let m1 = e1.z * e2.x - e1.x * e2.z;
    let m2 = e1.x * e2.y - e1.y * e2.x;
    let det = v.x * m0 + v.y * m1 + v.z * m2;
    let perm = v.x.abs() * ((e1.y * e2.z).abs() + (e1.z * e2.y).abs())
        + v.y.abs() * ((e1.z * e2.x).abs() + (e1.x * e2.z).abs())
        + v.z.abs() * ((e1.x * e2.y).abs() + (e1.y * e2.x).abs());
    let bound = (7.0 + 56.0 * EPS) * EPS * perm;
    if det > bound {
        1
    } else if -det > bound {
        -1
    } else {
        orient_light_exact(a, b, c, light)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_sum_sees_tiny_residue() {
        assert_eq!(exact_sum_sign(&[1e300, 1.0, -1e300]), 1);
        assert_eq!(exact_sum_sign(&[1.0, -1.0]), 0);
        assert_eq!(exact_sum_sign(&[]), 0);
        assert_eq!(exact_sum_sign(&[1e-300, -1e300, 1e300, -2e-300]), -1);
    }

    #[test]
    fn det4_exact_agrees_with_integer_arithmetic() {
        // small integers: f64 Laplace is exact, so compare the exact path
        // (forced by a near-singular matrix) with an i128 determinant
        let mut seed = 12345u64;
        for _ in 0..2000 {
            let mut r = [[0.0f32; 4]; 4];
            let mut ri = [[0i128; 4]; 4];
            for i in 0..4 {
                for j in 0..4 {
                    seed = seed
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    let v = ((seed >> 40) % 7) as i128 - 3;
                    ri[i][j] = v;
                    r[i][j] = v as f32;
                }
            }
            if seed.is_multiple_of(3) {
                r[3] = [
                    r[0][0] + r[1][0],
                    r[0][1] + r[1][1],
                    r[0][2] + r[1][2],
                    r[0][3] + r[1][3],
                ];
                ri[3] = [0, 1, 2, 3].map(|j| ri[0][j] + ri[1][j]);
            }
            let mut p = [0usize, 1, 2, 3];
            let mut det = 0i128;
            permute(&mut p, 0, &mut 1.0, &mut |p, s| {
                det += (s as i128) * ri[0][p[0]] * ri[1][p[1]] * ri[2][p[2]] * ri[3][p[3]];
            });
            assert_eq!(det4_sign(&r), det.signum() as i32, "{r:?}");
        }
    }

    #[test]
    fn det4_exact_on_huge_and_tiny_entries() {
        let big = 3.0e38f32;
        let tiny = 1.0e-44f32;
        let r = [
            [big, 0.0, 0.0, 0.0],
            [0.0, tiny, 0.0, 0.0],
            [0.0, 0.0, big, 0.0],
            [0.0, 0.0, 0.0, tiny],
        ];
        assert_eq!(det4_sign(&r), 1);
        let r = [
            [1.0, 1.0, 0.0, 0.0],
            [1.0, 1.0 + f32::EPSILON, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        assert_eq!(det4_sign(&r), 1);
    }

    #[test]
    fn two_product_is_exact() {
        let a = 1.0 + f64::EPSILON;
        let (p, e) = two_product(a, a);
        // (1+u)^2 = 1 + 2u + u^2
        assert_eq!(p, 1.0 + 2.0 * f64::EPSILON);
        assert_eq!(e, f64::EPSILON * f64::EPSILON);
    }

    #[test]
    fn light_nearly_in_plane_far_from_origin() {
        let a = Vec3::new(1e6, 1e6, 1.0);
        let b = Vec3::new(1e6 + 1.0, 1e6, 1.0);
        let c = Vec3::new(1e6, 1e6 + 1.0, 1.0);
        let above = Vec4::new(1e6 + 0.5, 1e6 + 0.5, 1.0 + 1e-7, 1.0);
        let on = Vec4::new(1e6 + 0.5, 1e6 + 0.5, 1.0, 1.0);
        assert_eq!(orient_light(a, b, c, above), 1);
        assert_eq!(orient_light(a, b, c, on), 0);
        assert_eq!(orient_light_exact(a, b, c, above), 1);
    }
}
