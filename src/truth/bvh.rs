//! A bounding volume hierarchy over triangles, cast with the watertight
//! test of [`super::ray`].
//!
//! Follows
//!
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
//! use shadow_volume::{mesh::shapes, truth::Bvh};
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

use super::ray::{Cull, Hit, Ray, TriangleHit};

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
/// use shadow_volume::{mesh::shapes, truth::Bvh};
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
    /// use shadow_volume::truth::Bvh;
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
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// How many nodes the hierarchy has (0 when empty).
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, truth::Bvh};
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
    /// use shadow_volume::{mesh::shapes, truth::Bvh};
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
    /// use shadow_volume::{mesh::shapes, truth::{Bvh, Cull}};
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
    /// use shadow_volume::truth::Bvh;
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
        self.any_hit_where(origin, dir, t_min, t_max, |i, _| Some(i) != skip)
    }

    /// [`Bvh::any_hit`] counting only the triangles `keep(id, positions)`
    /// accepts.
    pub(crate) fn any_hit_where(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_min: f32,
        t_max: f32,
        keep: impl Fn(u32, &[Vec3; 3]) -> bool,
    ) -> bool {
        let Some(ray) = Ray::new(origin, dir) else {
            return false;
        };
        let mut found = false;
        let mut t_far = t_max;
        self.traverse(&ray, t_min, &mut t_far, |i, tri, t_far| {
            if keep(i, tri) && ray.triangle(tri, t_min, *t_far, Cull::None).is_some() {
                found = true;
                return true;
            }
            false
        });
        found
    }

    /// Calls `visit(triangle, hit)` for every triangle the ray hits with
    /// `t` in `(t_min, t_max)`, both sides, in no particular order. The watertight
    /// test's tie-break gives a ray through a shared edge to one of two
    /// consistently wound neighbours, never both or neither.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, truth::Bvh};
    /// let cube = shapes::cube(Vec3::ZERO, Vec3::ONE);
    /// let bvh = Bvh::new(cube.positions(), cube.triangles());
    /// let mut hits = 0;
    /// bvh.for_each_hit(Vec3::new(0.3, 0.6, 5.0), Vec3::NEG_Z, 0.0, f32::INFINITY, |_, _| hits += 1);
    /// assert_eq!(hits, 2); // the top and the bottom face
    /// ```
    pub fn for_each_hit(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_min: f32,
        t_max: f32,
        mut visit: impl FnMut(u32, TriangleHit),
    ) {
        let Some(ray) = Ray::new(origin, dir) else {
            return;
        };
        let mut t_far = t_max;
        self.traverse(&ray, t_min, &mut t_far, |i, tri, t_far| {
            if let Some(hit) = ray.triangle(tri, t_min, *t_far, Cull::None) {
                visit(i, hit);
            }
            false
        });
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
        if self.nodes.is_empty()
            || ray
                .enter(self.nodes[0].lo, self.nodes[0].hi, t_min, *t_far)
                .is_none()
        {
            return;
        }
        let mut stack = [0u32; STACK];
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            let node = &self.nodes[stack[sp] as usize];
            if ray.enter(node.lo, node.hi, t_min, *t_far).is_none() {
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
            let el = ray.enter(
                self.nodes[l as usize].lo,
                self.nodes[l as usize].hi,
                t_min,
                *t_far,
            );
            let er = ray.enter(
                self.nodes[r as usize].lo,
                self.nodes[r as usize].hi,
                t_min,
                *t_far,
            );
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
