//! CPU ray casting: a bounding volume hierarchy over triangles and a
//! watertight ray/triangle test, the ground truth the GPU validation
//! ([`crate::validate`], feature `render`) compares the stencil with.
//!
//! Follows
//!
//! - Woop, Benthin and Wald, "Watertight Ray/Triangle Intersection"
//!   (JCGT 2(1), 2013): the ray is sheared so it runs along +z, the edge
//!   functions are evaluated in the sheared 2D frame, and an edge function
//!   that rounds to exactly zero in `f32` is recomputed in `f64` (where the
//!   products of `f32` values are exact). The two triangles sharing an edge
//!   see that edge function with exactly opposite signs, so no ray slips
//!   between them;
//! - a tie-breaking rule on top of it (the rasterisers' "top-left" idea,
//!   written as a symbolic perturbation of the ray by `(ε, ε²)` in the
//!   sheared frame): when an edge function is exactly zero the hit counts
//!   for only one side, so a ray through a shared edge or vertex of a
//!   consistently oriented mesh hits exactly one triangle;
//! - Wald, "On fast Construction of SAH-based Bounding Volume Hierarchies"
//!   (IEEE RT 2007): binned SAH construction (16 bins over the centroid
//!   bounds, median split where the SAH finds nothing), nodes in one flat
//!   array with `u32` links;
//! - Ize, "Robust BVH Ray Traversal" (JCGT 2(2), 2013): the far distance
//!   of every slab test is widened by `1 + 2γ₃`, so rounding never culls a
//!   box the ray touches.
//!
//! Triangles with a non-finite vertex or an index out of range are left
//! out; degenerate (zero-area) triangles are never hit.
//!
//! ```
//! use glam::Vec3;
//! use shadow_volume::{shapes, trace::Bvh};
//! let cube = shapes::cube(Vec3::ZERO, Vec3::ONE);
//! let bvh = Bvh::new(cube.positions(), cube.triangles());
//! let hit = bvh
//!     .closest_hit(Vec3::new(0.5, 0.5, 5.0), Vec3::NEG_Z, 0.0, f32::INFINITY)
//!     .expect("the ray hits the top face");
//! assert!((hit.t - 4.0).abs() < 1e-6);
//! assert!(bvh.any_hit(Vec3::new(0.5, 0.5, 5.0), Vec3::NEG_Z, 0.0, 4.5, None));
//! assert!(!bvh.any_hit(Vec3::new(0.5, 0.5, 5.0), Vec3::NEG_Z, 0.0, 3.9, None));
//! ```

use glam::Vec3;

/// Which triangles a ray ignores by their orientation.
///
/// ```
/// use shadow_volume::trace::Cull;
/// assert_eq!(Cull::default(), Cull::None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Cull {
    /// Both sides are hit.
    #[default]
    None,
    /// Triangles seen from behind (clockwise from the ray's origin: the
    /// normal `(b − a) × (c − a)` points along the ray) are ignored — what
    /// a rasteriser with counter-clockwise front faces and back-face
    /// culling draws.
    Back,
}

/// A ray's closest hit: distance along the ray (in units of the direction's
/// length), the triangle's index in the list given to [`Bvh::new`], and
/// barycentric coordinates: the point is `(1 − u − v)·a + u·b + v·c`.
///
/// ```
/// use shadow_volume::trace::Hit;
/// let h = Hit { t: 1.0, triangle: 3, u: 0.25, v: 0.5 };
/// assert!(h.u + h.v <= 1.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit: `origin + t·dir`.
    pub t: f32,
    /// Index of the triangle in the slice given to [`Bvh::new`].
    pub triangle: u32,
    /// Barycentric weight of the triangle's second vertex.
    pub u: f32,
    /// Barycentric weight of the triangle's third vertex.
    pub v: f32,
}

/// The hit of one ray with one triangle (see [`intersect_triangle`]).
///
/// ```
/// use shadow_volume::trace::TriangleHit;
/// let h = TriangleHit { t: 2.0, u: 0.1, v: 0.2 };
/// assert_eq!(h.t, 2.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleHit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Barycentric weight of the second vertex.
    pub u: f32,
    /// Barycentric weight of the third vertex.
    pub v: f32,
}

/// The ray's shear of Woop et al., computed once per ray.
#[derive(Debug, Clone, Copy)]
struct Ray {
    org: Vec3,
    dir: Vec3,
    inv: Vec3,
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f32,
    sy: f32,
    sz: f32,
}

impl Ray {
    fn new(org: Vec3, dir: Vec3) -> Option<Self> {
        if !org.is_finite() || !dir.is_finite() || dir == Vec3::ZERO {
            return None;
        }
        let a = dir.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Keep the winding: a mirrored frame would flip every edge sign.
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        Some(Self {
            org,
            dir,
            inv: Vec3::ONE / dir,
            kx,
            ky,
            kz,
            sx: dir[kx] / dir[kz],
            sy: dir[ky] / dir[kz],
            sz: 1.0 / dir[kz],
        })
    }

    /// Woop et al.'s test with `f64` fallback for zero edge functions and
    /// the `(ε, ε²)` tie-break; hits with `t_min < t < t_max` only.
    fn triangle(&self, tri: &[Vec3; 3], t_min: f32, t_max: f32, cull: Cull) -> Option<TriangleHit> {
        let (kx, ky, kz) = (self.kx, self.ky, self.kz);
        let a = tri[0] - self.org;
        let b = tri[1] - self.org;
        let c = tri[2] - self.org;
        let ax = a[kx] - self.sx * a[kz];
        let ay = a[ky] - self.sy * a[kz];
        let bx = b[kx] - self.sx * b[kz];
        let by = b[ky] - self.sy * b[kz];
        let cx = c[kx] - self.sx * c[kz];
        let cy = c[ky] - self.sy * c[kz];
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        if u == 0.0 || v == 0.0 || w == 0.0 {
            let d = |p: f32, q: f32, r: f32, s: f32| {
                (f64::from(p) * f64::from(q) - f64::from(r) * f64::from(s)) as f32
            };
            // The f64 difference of exact products has the true sign; the
            // rounding to f32 keeps it (a non-zero f64 may round to a
            // subnormal or zero only below f32's range, where the sign is
            // carried by the tie-break below).
            let (u64_, v64, w64) = (
                f64::from(cx) * f64::from(by) - f64::from(cy) * f64::from(bx),
                f64::from(ax) * f64::from(cy) - f64::from(ay) * f64::from(cx),
                f64::from(bx) * f64::from(ay) - f64::from(by) * f64::from(ax),
            );
            u = d(cx, by, cy, bx);
            v = d(ax, cy, ay, cx);
            w = d(bx, ay, by, ax);
            // Keep the exact sign where rounding to f32 lost it.
            u = keep_sign(u, u64_);
            v = keep_sign(v, v64);
            w = keep_sign(w, w64);
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        // det > 0: counter-clockwise in the sheared frame, seen from the
        // origin (front facing for a ray from the eye).
        if cull == Cull::Back && det < 0.0 {
            return None;
        }
        // Tie-break for edge functions that are exactly zero: the ray is
        // treated as shifted by (ε, ε²) in the sheared frame, where the
        // edge function from p to q grows by (q − p).y·ε − (q − p).x·ε².
        let positive = det > 0.0;
        let owned = |ex: f32, ey: f32| {
            let s = if ey != 0.0 { ey > 0.0 } else { ex < 0.0 };
            (ex != 0.0 || ey != 0.0) && s == positive
        };
        if u == 0.0 && !owned(cx - bx, cy - by) {
            return None;
        }
        if v == 0.0 && !owned(ax - cx, ay - cy) {
            return None;
        }
        if w == 0.0 && !owned(bx - ax, by - ay) {
            return None;
        }
        let az = self.sz * a[kz];
        let bz = self.sz * b[kz];
        let cz = self.sz * c[kz];
        let t_scaled = u * az + v * bz + w * cz;
        let inv_det = 1.0 / det;
        let t = t_scaled * inv_det;
        if !(t > t_min && t < t_max) {
            return None;
        }
        Some(TriangleHit {
            t,
            u: v * inv_det,
            v: w * inv_det,
        })
    }

    /// Entry distance of the slab test (Ize's widened far distance), or
    /// `None` when the box is missed within `(t_min, t_max)`.
    fn enter(&self, node: &Node, t_min: f32, t_max: f32) -> Option<f32> {
        // 1 + 2γ₃ with γ₃ = 3u / (1 − 3u), u = 2⁻²⁴.
        const WIDEN: f32 =
            1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);
        let mut near = t_min;
        let mut far = t_max;
        for k in 0..3 {
            if self.dir[k] == 0.0 {
                // parallel to the slab: inside it or not at all
                if self.org[k] < node.lo[k] || self.org[k] > node.hi[k] {
                    return None;
                }
                continue;
            }
            let t0 = (node.lo[k] - self.org[k]) * self.inv[k];
            let t1 = (node.hi[k] - self.org[k]) * self.inv[k];
            let hi = t0.max(t1);
            let (lo, hi) = (t0.min(t1), hi + hi.abs() * (WIDEN - 1.0));
            near = near.max(lo);
            far = far.min(hi);
        }
        (near <= far).then_some(near)
    }
}

fn keep_sign(rounded: f32, exact: f64) -> f32 {
    if rounded == 0.0 && exact != 0.0 {
        if exact > 0.0 {
            f32::from_bits(1)
        } else {
            -f32::from_bits(1)
        }
    } else {
        rounded
    }
}

/// The watertight ray/triangle test on its own (what [`Bvh`] runs per
/// triangle): the hit of `origin + t·dir` with triangle `(a, b, c)` for
/// `t_min < t < t_max`, or `None`.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::trace::{intersect_triangle, Cull};
/// let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
/// let down = intersect_triangle(Vec3::new(0.25, 0.25, 1.0), Vec3::NEG_Z, tri, 0.0, 10.0, Cull::Back);
/// assert_eq!(down.map(|h| h.t), Some(1.0));
/// // seen from below the triangle is a back face
/// let up = intersect_triangle(Vec3::new(0.25, 0.25, -1.0), Vec3::Z, tri, 0.0, 10.0, Cull::Back);
/// assert!(up.is_none());
/// ```
#[must_use]
pub fn intersect_triangle(
    origin: Vec3,
    dir: Vec3,
    triangle: [Vec3; 3],
    t_min: f32,
    t_max: f32,
    cull: Cull,
) -> Option<TriangleHit> {
    if !triangle.iter().all(|p| p.is_finite()) {
        return None;
    }
    Ray::new(origin, dir)?.triangle(&triangle, t_min, t_max, cull)
}

/// One node: bounds, and either two children (`count == 0`, children at
/// `first` and `first + 1`) or `count` triangles from `first`.
#[derive(Debug, Clone, Copy)]
struct Node {
    lo: Vec3,
    hi: Vec3,
    first: u32,
    count: u32,
}

/// A bounding volume hierarchy over triangles (binned SAH, flat node
/// array, `u32` indices).
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{shapes, trace::Bvh};
/// let torus = shapes::torus(Vec3::ZERO, 2.0, 0.5, 32, 16);
/// let bvh = Bvh::new(torus.positions(), torus.triangles());
/// assert_eq!(bvh.triangle_count(), 1024);
/// // straight down through the hole
/// assert!(bvh.closest_hit(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z, 0.0, f32::INFINITY).is_none());
/// ```
#[derive(Debug, Clone, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Triangles in leaf order.
    triangles: Vec<[Vec3; 3]>,
    /// Original index of each triangle in leaf order.
    ids: Vec<u32>,
}

const BINS: usize = 16;
const LEAF: usize = 4;
/// Deeper than this, nodes split at the median (so depth stays below 64 +
/// log₂ n and the traversal stack below fits).
const SAH_DEPTH: usize = 48;
const STACK: usize = 128;

#[derive(Debug, Clone, Copy)]
struct Aabb {
    lo: Vec3,
    hi: Vec3,
}

impl Aabb {
    const EMPTY: Self = Self {
        lo: Vec3::splat(f32::INFINITY),
        hi: Vec3::splat(f32::NEG_INFINITY),
    };
    fn grow(&mut self, p: Vec3) {
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
    }
    fn merge(&mut self, o: &Self) {
        self.lo = self.lo.min(o.lo);
        self.hi = self.hi.max(o.hi);
    }
    fn area(&self) -> f32 {
        let d = self.hi - self.lo;
        if d.x < 0.0 {
            return 0.0;
        }
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

impl Bvh {
    /// Builds the hierarchy over `triangles` (indices into `positions`).
    /// Triangles with an index out of range or a non-finite vertex are
    /// left out; the others keep their index for [`Hit::triangle`].
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::trace::Bvh;
    /// let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::splat(f32::NAN)];
    /// let bvh = Bvh::new(&p, &[[0, 1, 2], [0, 1, 3], [0, 1, 9]]);
    /// assert_eq!(bvh.triangle_count(), 1);
    /// ```
    #[must_use]
    pub fn new(positions: &[Vec3], triangles: &[[u32; 3]]) -> Self {
        let mut tris = Vec::with_capacity(triangles.len());
        let mut ids = Vec::with_capacity(triangles.len());
        for (i, t) in triangles.iter().enumerate() {
            let (Some(&a), Some(&b), Some(&c)) = (
                positions.get(t[0] as usize),
                positions.get(t[1] as usize),
                positions.get(t[2] as usize),
            ) else {
                continue;
            };
            if a.is_finite() && b.is_finite() && c.is_finite() && u32::try_from(i).is_ok() {
                tris.push([a, b, c]);
                ids.push(i as u32);
            }
        }
        let mut bvh = Self {
            nodes: Vec::with_capacity(2 * tris.len() / LEAF + 1),
            triangles: tris,
            ids,
        };
        bvh.build();
        bvh
    }

    /// How many triangles the hierarchy holds.
    ///
    /// ```
    /// assert_eq!(shadow_volume::trace::Bvh::default().triangle_count(), 0);
    /// ```
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// How many nodes the hierarchy has (0 when empty).
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{shapes, trace::Bvh};
    /// let s = shapes::icosphere(Vec3::ZERO, 1.0, 2);
    /// assert!(Bvh::new(s.positions(), s.triangles()).node_count() > 1);
    /// ```
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    fn build(&mut self) {
        let n = self.triangles.len();
        if n == 0 {
            return;
        }
        let centroids: Vec<Vec3> = self
            .triangles
            .iter()
            .map(|t| (t[0] + t[1] + t[2]) / 3.0)
            .collect();
        let mut order: Vec<u32> = (0..n as u32).collect();
        self.nodes.push(Node {
            lo: Vec3::ZERO,
            hi: Vec3::ZERO,
            first: 0,
            count: n as u32,
        });
        // (node, start, end, depth)
        let mut work = vec![(0usize, 0usize, n, 0usize)];
        while let Some((node, start, end, depth)) = work.pop() {
            let mut bounds = Aabb::EMPTY;
            let mut cbounds = Aabb::EMPTY;
            for &i in &order[start..end] {
                for p in self.triangles[i as usize] {
                    bounds.grow(p);
                }
                cbounds.grow(centroids[i as usize]);
            }
            self.nodes[node].lo = bounds.lo;
            self.nodes[node].hi = bounds.hi;
            let count = end - start;
            self.nodes[node].first = start as u32;
            self.nodes[node].count = count as u32;
            if count <= LEAF {
                continue;
            }
            let mid = if depth < SAH_DEPTH {
                sah_split(
                    &mut order[start..end],
                    &centroids,
                    &self.triangles,
                    &cbounds,
                    &bounds,
                )
            } else {
                None
            }
            .unwrap_or_else(|| median_split(&mut order[start..end], &centroids, &cbounds));
            let left = self.nodes.len();
            for _ in 0..2 {
                self.nodes.push(Node {
                    lo: Vec3::ZERO,
                    hi: Vec3::ZERO,
                    first: 0,
                    count: 0,
                });
            }
            self.nodes[node].first = left as u32;
            self.nodes[node].count = 0;
            work.push((left, start, start + mid, depth + 1));
            work.push((left + 1, start + mid, end, depth + 1));
        }
        self.triangles = order.iter().map(|&i| self.triangles[i as usize]).collect();
        self.ids = order.iter().map(|&i| self.ids[i as usize]).collect();
    }

    /// The closest hit with `t_min < t < t_max`, both sides of every
    /// triangle counting. `None` for a miss or an unusable ray (zero or
    /// non-finite direction, non-finite origin).
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{shapes, trace::Bvh};
    /// let s = shapes::icosphere(Vec3::ZERO, 1.0, 3);
    /// let bvh = Bvh::new(s.positions(), s.triangles());
    /// let hit = bvh.closest_hit(Vec3::new(0.0, 0.0, -3.0), Vec3::Z, 0.0, f32::INFINITY).unwrap();
    /// assert!((hit.t - 2.0).abs() < 0.01);
    /// // from inside, the far side of the sphere
    /// let inner = bvh.closest_hit(Vec3::ZERO, Vec3::Z, 0.0, f32::INFINITY).unwrap();
    /// assert!((inner.t - 1.0).abs() < 0.01);
    /// ```
    #[must_use]
    pub fn closest_hit(&self, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> Option<Hit> {
        self.closest_hit_culled(origin, dir, t_min, t_max, Cull::None)
    }

    /// [`Bvh::closest_hit`] ignoring the triangles `cull` names.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{shapes, trace::{Bvh, Cull}};
    /// let s = shapes::icosphere(Vec3::ZERO, 1.0, 2);
    /// let bvh = Bvh::new(s.positions(), s.triangles());
    /// // from inside every face is a back face
    /// assert!(bvh.closest_hit_culled(Vec3::ZERO, Vec3::Z, 0.0, f32::INFINITY, Cull::Back).is_none());
    /// ```
    #[must_use]
    pub fn closest_hit_culled(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_min: f32,
        t_max: f32,
        cull: Cull,
    ) -> Option<Hit> {
        let ray = Ray::new(origin, dir)?;
        let mut best: Option<Hit> = None;
        let mut t_far = t_max;
        self.traverse(&ray, t_min, &mut t_far, |i, tri, t_far| {
            if let Some(h) = ray.triangle(tri, t_min, *t_far, cull) {
                *t_far = h.t;
                best = Some(Hit {
                    t: h.t,
                    triangle: i,
                    u: h.u,
                    v: h.v,
                });
            }
            false
        });
        best
    }

    /// Whether any triangle other than `skip` (an index as given to
    /// [`Bvh::new`]) is hit with `t_min < t < t_max`, both sides counting:
    /// a shadow ray.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::trace::Bvh;
    /// let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
    /// let bvh = Bvh::new(&p, &[[0, 1, 2]]);
    /// let (o, d) = (Vec3::new(0.2, 0.2, -1.0), Vec3::Z);
    /// assert!(bvh.any_hit(o, d, 0.0, 2.0, None));
    /// assert!(!bvh.any_hit(o, d, 0.0, 2.0, Some(0)));
    /// ```
    #[must_use]
    pub fn any_hit(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_min: f32,
        t_max: f32,
        skip: Option<u32>,
    ) -> bool {
        let Some(ray) = Ray::new(origin, dir) else {
            return false;
        };
        let mut found = false;
        let mut t_far = t_max;
        self.traverse(&ray, t_min, &mut t_far, |i, tri, t_far| {
            if Some(i) != skip && ray.triangle(tri, t_min, *t_far, Cull::None).is_some() {
                found = true;
                return true;
            }
            false
        });
        found
    }

    /// Visits the triangles of every leaf the ray enters, nearer child
    /// first; `visit(id, triangle, t_far)` may shrink `t_far` and returns
    /// `true` to stop.
    fn traverse(
        &self,
        ray: &Ray,
        t_min: f32,
        t_far: &mut f32,
        mut visit: impl FnMut(u32, &[Vec3; 3], &mut f32) -> bool,
    ) {
        if self.nodes.is_empty() || ray.enter(&self.nodes[0], t_min, *t_far).is_none() {
            return;
        }
        let mut stack = [0u32; STACK];
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            let node = &self.nodes[stack[sp] as usize];
            if ray.enter(node, t_min, *t_far).is_none() {
                continue;
            }
            if node.count > 0 {
                let range = node.first as usize..(node.first + node.count) as usize;
                for k in range {
                    if visit(self.ids[k], &self.triangles[k], t_far) {
                        return;
                    }
                }
                continue;
            }
            let (l, r) = (node.first, node.first + 1);
            let el = ray.enter(&self.nodes[l as usize], t_min, *t_far);
            let er = ray.enter(&self.nodes[r as usize], t_min, *t_far);
            let mut push = |n: u32| {
                if sp < STACK {
                    stack[sp] = n;
                    sp += 1;
                }
            };
            match (el, er) {
                (Some(a), Some(b)) => {
                    // far first, so the near child is popped next
                    if a <= b {
                        push(r);
                        push(l);
                    } else {
                        push(l);
                        push(r);
                    }
                }
                (Some(_), None) => push(l),
                (None, Some(_)) => push(r),
                (None, None) => {}
            }
        }
    }
}

/// Binned SAH split of `order` (a node's triangles): the left part's
/// length, or `None` when no split beats a leaf or the centroids coincide.
fn sah_split(
    order: &mut [u32],
    centroids: &[Vec3],
    triangles: &[[Vec3; 3]],
    cbounds: &Aabb,
    bounds: &Aabb,
) -> Option<usize> {
    let extent = cbounds.hi - cbounds.lo;
    let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, bin)
    for axis in 0..3 {
        if extent[axis].is_nan() || extent[axis] <= 0.0 {
            continue;
        }
        let scale = BINS as f32 / extent[axis];
        let bin_of = |c: Vec3| (((c[axis] - cbounds.lo[axis]) * scale) as usize).min(BINS - 1);
        let mut boxes = [Aabb::EMPTY; BINS];
        let mut counts = [0usize; BINS];
        for &i in order.iter() {
            let b = bin_of(centroids[i as usize]);
            counts[b] += 1;
            for p in triangles[i as usize] {
                boxes[b].grow(p);
            }
        }
        // sweep from the right, then from the left
        let mut right_area = [0.0f32; BINS];
        let mut right_count = [0usize; BINS];
        let mut acc = Aabb::EMPTY;
        let mut n = 0;
        for b in (1..BINS).rev() {
            acc.merge(&boxes[b]);
            n += counts[b];
            right_area[b] = acc.area();
            right_count[b] = n;
        }
        let mut acc = Aabb::EMPTY;
        let mut n = 0;
        for b in 0..BINS - 1 {
            acc.merge(&boxes[b]);
            n += counts[b];
            let (rn, ra) = (right_count[b + 1], right_area[b + 1]);
            if n == 0 || rn == 0 {
                continue;
            }
            let cost = acc.area() * n as f32 + ra * rn as f32;
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, b));
            }
        }
    }
    let (cost, axis, bin) = best?;
    if cost >= bounds.area() * order.len() as f32 && order.len() <= 2 * LEAF {
        return None;
    }
    let scale = BINS as f32 / extent[axis];
    let lo = cbounds.lo[axis];
    let left = |i: u32| {
        let b = (((centroids[i as usize][axis] - lo) * scale) as usize).min(BINS - 1);
        b <= bin
    };
    // in-place partition
    let mut mid = 0;
    for k in 0..order.len() {
        if left(order[k]) {
            order.swap(k, mid);
            mid += 1;
        }
    }
    (mid > 0 && mid < order.len()).then_some(mid)
}

/// Splits at the median centroid along the widest centroid axis.
fn median_split(order: &mut [u32], centroids: &[Vec3], cbounds: &Aabb) -> usize {
    let e = cbounds.hi - cbounds.lo;
    let axis = if e.x >= e.y && e.x >= e.z {
        0
    } else if e.y >= e.z {
        1
    } else {
        2
    };
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |&a, &b| {
        centroids[a as usize][axis].total_cmp(&centroids[b as usize][axis])
    });
    mid
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    /// xorshift64*: deterministic test randomness.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
        }
        fn unit(&mut self) -> f32 {
            (self.next() >> 40) as f32 / (1u64 << 24) as f32
        }
        fn range(&mut self, lo: f32, hi: f32) -> f32 {
            lo + (hi - lo) * self.unit()
        }
        fn vec(&mut self, lo: f32, hi: f32) -> Vec3 {
            Vec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
        }
    }

    fn brute_closest(
        p: &[Vec3],
        tris: &[[u32; 3]],
        o: Vec3,
        d: Vec3,
        cull: Cull,
    ) -> Option<(f32, u32)> {
        let mut best: Option<(f32, u32)> = None;
        for (i, t) in tris.iter().enumerate() {
            let tri = t.map(|v| p[v as usize]);
            let t_max = best.map_or(f32::INFINITY, |b| b.0);
            if let Some(h) = intersect_triangle(o, d, tri, 0.0, t_max, cull) {
                best = Some((h.t, i as u32));
            }
        }
        best
    }

    #[test]
    fn agrees_with_brute_force_on_random_soup() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut p = Vec::new();
        let mut tris = Vec::new();
        for i in 0..600u32 {
            let c = rng.vec(-10.0, 10.0);
            for _ in 0..3 {
                p.push(c + rng.vec(-1.5, 1.5));
            }
            tris.push([3 * i, 3 * i + 1, 3 * i + 2]);
        }
        let bvh = Bvh::new(&p, &tris);
        assert_eq!(bvh.triangle_count(), 600);
        let mut hits = 0;
        for _ in 0..4000 {
            let o = rng.vec(-14.0, 14.0);
            let d = rng.vec(-1.0, 1.0);
            for cull in [Cull::None, Cull::Back] {
                let want = brute_closest(&p, &tris, o, d, cull);
                let got = bvh.closest_hit_culled(o, d, 0.0, f32::INFINITY, cull);
                match (want, got) {
                    (None, None) => {}
                    (Some((t, i)), Some(h)) => {
                        hits += 1;
                        // the same distance; the same triangle unless two tie
                        assert_eq!(t, h.t, "ray {o} {d}");
                        if i != h.triangle {
                            let other = tris[h.triangle as usize].map(|v| p[v as usize]);
                            let again = intersect_triangle(o, d, other, 0.0, f32::INFINITY, cull);
                            assert_eq!(again.map(|x| x.t), Some(t));
                        }
                    }
                    _ => panic!("ray {o} {d}: brute force {want:?}, BVH {got:?}"),
                }
                let any_want = want.is_some_and(|(t, _)| t < 7.0);
                if cull == Cull::None {
                    assert_eq!(bvh.any_hit(o, d, 0.0, 7.0, None), any_want, "ray {o} {d}");
                }
            }
        }
        assert!(hits > 500, "only {hits} hits: the test rays miss too often");
    }

    #[test]
    fn skip_and_t_range() {
        let s = shapes::cube(Vec3::ZERO, Vec3::ONE);
        let bvh = Bvh::new(s.positions(), s.triangles());
        let o = Vec3::new(0.3, 0.4, 3.0);
        let h = bvh.closest_hit(o, Vec3::NEG_Z, 0.0, f32::INFINITY).unwrap();
        assert_eq!(h.t, 2.0);
        // the far side is the bottom face at t = 3
        assert!(bvh.any_hit(o, Vec3::NEG_Z, 0.0, 3.5, Some(h.triangle)));
        assert!(!bvh.any_hit(o, Vec3::NEG_Z, 0.0, 2.5, Some(h.triangle)));
        assert!(
            !bvh.any_hit(o, Vec3::NEG_Z, 2.0, 2.5, None),
            "t_min is exclusive"
        );
        let p = o + h.t * Vec3::NEG_Z;
        let tri = s.triangles()[h.triangle as usize].map(|v| s.positions()[v as usize]);
        let q = tri[0] * (1.0 - h.u - h.v) + tri[1] * h.u + tri[2] * h.v;
        assert!((p - q).length() < 1e-6, "{p} vs {q}");
    }

    #[test]
    fn bad_input_is_harmless() {
        let bvh = Bvh::new(&[], &[[0, 1, 2]]);
        assert_eq!(bvh.triangle_count(), 0);
        assert!(bvh.closest_hit(Vec3::ZERO, Vec3::X, 0.0, 1.0).is_none());
        let s = shapes::cube(Vec3::ZERO, Vec3::ONE);
        let bvh = Bvh::new(s.positions(), s.triangles());
        assert!(bvh
            .closest_hit(Vec3::splat(0.5), Vec3::ZERO, 0.0, 9.0)
            .is_none());
        assert!(bvh
            .closest_hit(Vec3::splat(f32::NAN), Vec3::X, 0.0, 9.0)
            .is_none());
        assert!(!bvh.any_hit(Vec3::splat(0.5), Vec3::splat(f32::INFINITY), 0.0, 9.0, None));
        // all centroids equal: many coincident triangles still build
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let tris = vec![[0u32, 1, 2]; 1000];
        let bvh = Bvh::new(&p, &tris);
        assert!(bvh
            .closest_hit(Vec3::new(0.2, 0.2, 1.0), Vec3::NEG_Z, 0.0, 9.0)
            .is_some());
    }

    /// Counts the triangles a ray hits (no BVH, no culling).
    fn hits(p: &[Vec3], tris: &[[u32; 3]], o: Vec3, d: Vec3) -> usize {
        tris.iter()
            .filter(|t| {
                intersect_triangle(
                    o,
                    d,
                    t.map(|v| p[v as usize]),
                    0.0,
                    f32::INFINITY,
                    Cull::None,
                )
                .is_some()
            })
            .count()
    }

    #[test]
    fn rays_through_shared_edges_and_vertices_hit_exactly_one_triangle() {
        // A 16 × 16 grid on [0, 1]², rays straight down on a 1/64 lattice:
        // every fourth ray runs exactly through grid edges, vertices and
        // the quads' diagonals.
        let g = shapes::grid(Vec3::ZERO, Vec3::X, Vec3::Y, 16, 16);
        let (p, t) = (g.positions(), g.triangles());
        let bvh = Bvh::new(p, t);
        for j in 1..64 {
            for i in 1..64 {
                let o = Vec3::new(i as f32 / 64.0, j as f32 / 64.0, 1.0);
                for d in [Vec3::NEG_Z, Vec3::Z * 2.0] {
                    let o = if d.z > 0.0 { o - Vec3::Z * 2.0 } else { o };
                    assert_eq!(hits(p, t, o, d), 1, "ray from {o} along {d}");
                    assert!(bvh.closest_hit(o, d, 0.0, f32::INFINITY).is_some());
                }
            }
        }
    }

    #[test]
    fn oblique_rays_never_slip_through_a_closed_mesh() {
        // A fine grid of oblique rays through a tilted, finely triangulated
        // sheet and into a closed sphere: every ray hits the sheet exactly
        // once and enters and leaves the sphere exactly once each.
        let sheet = shapes::grid(
            Vec3::new(-1.0, -1.0, 0.1),
            Vec3::new(2.0, 0.0, 0.3),
            Vec3::new(0.0, 2.0, -0.2),
            40,
            40,
        );
        let sphere = shapes::icosphere(Vec3::ZERO, 0.7, 3);
        let (sp, st) = (sheet.positions(), sheet.triangles());
        let (bp, bt) = (sphere.positions(), sphere.triangles());
        let d = Vec3::new(0.11, 0.07, -1.0);
        let n = 120;
        for j in 0..n {
            for i in 0..n {
                let x = -0.6 + 1.2 * i as f32 / n as f32;
                let y = -0.6 + 1.2 * j as f32 / n as f32;
                let o = Vec3::new(x, y, 3.0);
                assert_eq!(hits(sp, st, o, d), 1, "sheet, ray from {o}");
                // where the ray crosses z = 0, well inside the sphere
                let (x0, y0) = (x + 3.0 * 0.11, y + 3.0 * 0.07);
                if x0 * x0 + y0 * y0 < 0.3 {
                    assert_eq!(hits(bp, bt, o, d), 2, "sphere, ray from {o}");
                }
            }
        }
    }

    #[test]
    fn front_faces_are_counter_clockwise_from_the_origin() {
        let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
        for d in [
            Vec3::NEG_Z,
            Vec3::new(0.1, 0.2, -1.0),
            Vec3::new(0.0, 0.0, -1e-3),
        ] {
            let o = Vec3::new(0.2, 0.2, 0.0) - d * 3.0;
            assert!(intersect_triangle(o, d, tri, 0.0, 9.0, Cull::Back).is_some());
            let o2 = Vec3::new(0.2, 0.2, 0.0) + d * 3.0;
            assert!(intersect_triangle(o2, -d, tri, 0.0, 9.0, Cull::Back).is_none());
            assert!(intersect_triangle(o2, -d, tri, 0.0, 9.0, Cull::None).is_some());
        }
        // along each axis, either sign
        for k in 0..3 {
            let mut n = Vec3::ZERO;
            n[k] = 1.0;
            let (mut u, mut v) = (Vec3::ZERO, Vec3::ZERO);
            u[(k + 1) % 3] = 1.0;
            v[(k + 2) % 3] = 1.0;
            let tri = [Vec3::ZERO, u, v]; // normal u × v = n
            let c = (u + v) * 0.25;
            assert!(intersect_triangle(c + n, -n, tri, 0.0, 9.0, Cull::Back).is_some());
            assert!(intersect_triangle(c - n, n, tri, 0.0, 9.0, Cull::Back).is_none());
        }
    }
}
