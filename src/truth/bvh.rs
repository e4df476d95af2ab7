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
//! use shadow_volume::{shapes, truth::Bvh};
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

use super::ray::{Cull, Hit, Ray};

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;
    use crate::truth::ray::*;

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
