//! Tests of the ray/triangle test and the BVH: agreement with brute force,
//! no ray slipping through shared edges, culling, bad input.

use glam::Vec3;

use super::bvh::*;
use super::ray::*;
use crate::mesh::shapes;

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

/// The independent count (`model.rs`) equals the count of the volumes the
/// builder draws at every surface pixel outside the band — closed and
/// robust, z-fail and z-pass (for the closed cube: z-pass through the
/// culled inside of the open tube counts what it crosses, not the shadow,
/// as the module docs say), point and directional — and a wrong volume
/// (half its side quads left out, as a builder bug would) shows in it though
/// the expected count follows the volume.
#[test]
fn the_independent_count_agrees_with_the_builder_and_catches_a_wrong_volume() {
    use super::{DrawnVolume, GroundTruth, ModelCaster, Shadow, TruthView};
    use crate::light::Light;
    use crate::vocabulary::Method;
    use crate::vocabulary::Scheme;
    use crate::volume::per_light::builder::{VolumeBuilder, VolumeOptions};
    use crate::volume::per_mesh::caster::Caster;

    let cube = shapes::cube(Vec3::new(-1.0, -1.0, 0.5), Vec3::new(1.0, 1.0, 2.5));
    let tube = shapes::open_cylinder(Vec3::new(2.6, 0.4, 0.0), 0.7, 0.3, 2.0, 16, 2);
    let floor = shapes::grid(
        Vec3::new(-7.0, -7.0, 0.0),
        Vec3::X * 14.0,
        Vec3::Y * 14.0,
        4,
        4,
    );
    let (mut positions, mut indices, mut tri_object) = (Vec::new(), Vec::new(), Vec::new());
    for (o, m) in [&cube, &tube, &floor].iter().enumerate() {
        let adj = crate::mesh::Adjacency::new(m);
        let base = positions.len() as u32;
        positions.extend(adj.positions().iter().map(|p| p.to_array()));
        for t in adj.triangles() {
            indices.extend(t.iter().map(|&i| i + base));
            tri_object.push(o as u32);
        }
    }
    let casters = [Caster::new(&cube), Caster::new(&tube)];
    let counted: Vec<bool> = tri_object.iter().map(|&o| o < 2).collect();
    let view = TruthView::look_at(
        Vec3::new(5.0, -8.0, 7.0),
        Vec3::ZERO,
        Vec3::Z,
        0.9,
        0.1,
        96,
        72,
    );
    let cases = [
        (
            Light::point(Vec3::new(0.5, -0.4, 6.0)).unwrap(),
            [Method::ZFail; 2],
        ),
        (
            Light::point(Vec3::new(-2.0, 1.0, 5.0)).unwrap(),
            [Method::ZPass, Method::ZFail],
        ),
        (
            Light::directional(Vec3::new(-0.45, -0.6, 1.0)).unwrap(),
            [Method::ZFail; 2],
        ),
    ];
    for (light, methods) in cases {
        let mut builder = VolumeBuilder::new();
        let built: Vec<_> = casters
            .iter()
            .map(|c| {
                builder
                    .build_buffers(c, light, &VolumeOptions::DEFAULT)
                    .unwrap()
            })
            .collect();
        let robust: Vec<bool> = built
            .iter()
            .map(|b| b.stats.scheme == Scheme::Robust)
            .collect();
        assert_eq!(robust, [false, true], "the cube is closed, the tube open");
        let model: Vec<ModelCaster> = (0..2)
            .map(|o| ModelCaster {
                object: o as u32,
                robust: robust[o],
                method: methods[o],
            })
            .collect();
        let mut volumes: Vec<Vec<u32>> = built
            .iter()
            .zip(methods)
            .map(|(b, m)| m.drawn(&b.buffers).unwrap().to_vec())
            .collect();
        for wrong in [false, true] {
            if wrong {
                // the second half of the cube's side quads left out of the volume
                let per_quad = if light.is_point() { 6 } else { 3 };
                let quads = built[0].buffers.sides.len() / per_quad;
                volumes[0].drain(quads / 2 * per_quad..quads * per_quad);
            }
            let drawn: Vec<DrawnVolume<'_>> = built
                .iter()
                .zip(&volumes)
                .zip(methods)
                .map(|((b, v), method)| {
                    // side quads removed move the cap back
                    let full = method.drawn(&b.buffers).unwrap().len() as u32;
                    let removed = full - v.len() as u32;
                    let cap = method.drawn_light_cap(&b.buffers);
                    DrawnVolume {
                        positions: &b.buffers.positions,
                        indices: v,
                        method,
                        light_cap: cap.start.saturating_sub(removed)
                            ..cap.end.saturating_sub(removed),
                    }
                })
                .collect();
            let objects = [true, true, false];
            let truth = GroundTruth::new(
                view,
                &positions,
                &indices,
                &tri_object,
                &objects,
                &[(light, drawn)],
            )
            .unwrap()
            .with_model(&counted, std::slice::from_ref(&model))
            .unwrap();
            let t = &truth.compute(true)[0];
            let surface = t.shadow.iter().filter(|&&s| s != Shadow::NoSurface).count();
            let differ = (0..t.expected.len())
                .filter(|&i| {
                    !t.band[i] && t.shadow[i] != Shadow::NoSurface && t.model[i] != t.expected[i]
                })
                .count();
            if wrong {
                assert!(
                    differ > 20,
                    "{light:?} {methods:?}: missing side quads show at only {differ} pixels"
                );
            } else {
                assert!(surface > 3000, "{surface}");
                assert_eq!(
                    differ, 0,
                    "{light:?} {methods:?}: the builder's volumes and the independent count differ"
                );
            }
        }
    }
}
