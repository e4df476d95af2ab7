//! Shadow volumes: watertightness (combinatorial and geometric), stencil
//! counts against an independent segment test, exact facing against the
//! `robust` crate, and the per-caster method selection.

// Property tests: they need the `proptest` feature, which the repository's
// self dev-dependency turns on (a published crate's `cargo test` skips this
// file; `cargo test --features proptest,test-hooks` runs it).
#![cfg(feature = "proptest")]

mod common;

use glam::{Vec3, Vec4};
use proptest::prelude::*;
use shadow_volume::volume::{compute_facing, FacePlanes};
use shadow_volume::volume::{Caps, CountingSink, VolumeError};
use shadow_volume::watertight::{check_closed, check_winding, segment_hits, winding_number};
use shadow_volume::Facing;
use shadow_volume::{
    mesh::shapes, strategies, Adjacency, Caster, Light, Mesh, Precision, Scheme, ShadowVolume,
    VolumeBuilder, VolumeOptions,
};
use shadow_volume::{
    volume::{choose_method, Camera},
    Method,
};

fn build(mesh: &Mesh, light: Light, scheme: Scheme) -> ShadowVolume {
    let caster = Caster::new(mesh);
    VolumeBuilder::new()
        .build_buffers(&caster, light, &VolumeOptions::DEFAULT.with_scheme(scheme))
        .expect("volume")
}

/// Deterministic pseudo-random points in the box `[lo, hi]`.
fn sample_points(lo: Vec3, hi: Vec3, n: usize, seed: u64) -> Vec<Vec3> {
    let mut s = seed
        .wrapping_mul(2862933555777941757)
        .wrapping_add(3037000493);
    let mut next = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 40) as f32) / (1u64 << 24) as f32
    };
    (0..n)
        .map(|_| lo + (hi - lo) * Vec3::new(next(), next(), next()))
        .collect()
}

/// Winding number along a few rays (first conclusive one) — `None` when
/// all touch edges.
fn winding(v: &ShadowVolume, p: Vec3) -> Option<i32> {
    let dirs = [
        Vec3::new(0.31, 0.57, 0.76),
        Vec3::new(-0.63, 0.21, 0.74),
        Vec3::new(0.12, -0.93, -0.35),
    ];
    dirs.iter()
        .find_map(|&d| winding_number(&v.positions, &v.indices, p, d))
}

/// Number of lit (closed) or all non-coplanar (robust) faces the segment
/// from `p` to the light crosses: what the stencil count must be.
fn expected_count(mesh: &Mesh, p: Vec3, light: Light, robust: bool) -> Option<i32> {
    let l = light.homogeneous();
    let adj = Adjacency::new(mesh);
    let mut facing = Vec::new();
    compute_facing(
        &adj,
        &FacePlanes::new(&adj),
        light,
        Precision::Exact,
        &mut facing,
    );
    let mut count = 0;
    for (f, t) in adj.triangles().iter().enumerate() {
        if facing[f] == Facing::InPlane || (!robust && facing[f] == Facing::Behind) {
            continue;
        }
        let pos = adj.positions();
        let m = Mesh::from_triangles(
            &[pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]],
            &[[0, 1, 2]],
        )
        .unwrap();
        if segment_hits(&m, p, l)? {
            count += 1;
        }
    }
    Some(count)
}

fn check_volume(mesh: &Mesh, light: Light, scheme: Scheme, points: usize) {
    let v = build(mesh, light, scheme);
    let report = check_closed(&v.positions, &v.indices);
    assert!(
        report.is_watertight(),
        "{scheme:?} {light:?}: {:?}",
        &report.defects[..report.defects.len().min(5)]
    );
    let (lo, hi) = mesh.bounds().unwrap();
    let pad = (hi - lo) * 0.75 + Vec3::splat(0.1);
    let pts = sample_points(lo - pad, hi + pad, points, 7);
    let wr = check_winding(&v.positions, &v.indices, &pts, 3);
    assert!(wr.is_consistent(), "{:?}", wr.disagreements);
    let robust = v.stats.scheme == Scheme::Robust;
    let mut compared = 0;
    for p in pts {
        let (Some(w), Some(hit), Some(expected)) = (
            winding(&v, p),
            segment_hits(mesh, p, light.homogeneous()),
            expected_count(mesh, p, light, robust),
        ) else {
            continue;
        };
        assert_eq!(w, expected, "count at {p} ({scheme:?}, {light:?})");
        assert_eq!(w != 0, hit, "shadow at {p} ({scheme:?}, {light:?})");
        compared += 1;
    }
    assert!(
        compared * 10 >= points * 8,
        "too few conclusive points: {compared}/{points}"
    );
}

fn lights() -> Vec<Light> {
    vec![
        Light::point(Vec3::new(0.7, 1.3, 6.0)).unwrap(),
        Light::point(Vec3::new(-4.0, 0.2, 0.3)).unwrap(),
        Light::point(Vec3::new(0.05, 0.1, 1.2)).unwrap(), // very close
        Light::point(Vec3::new(3e5, -2e5, 1e6)).unwrap(), // far
        Light::directional(Vec3::new(0.2, 0.4, 1.0)).unwrap(),
        Light::directional(Vec3::new(-1.0, 0.0, 0.0)).unwrap(), // grazing the cube's sides
    ]
}

#[test]
fn closed_meshes_closed_and_robust_volumes_are_watertight_and_count_right() {
    let meshes = [
        shapes::cube(Vec3::splat(-1.0), Vec3::ONE),
        shapes::icosphere(Vec3::ZERO, 1.0, 1),
        shapes::torus(Vec3::ZERO, 1.0, 0.35, 12, 6),
    ];
    for m in &meshes {
        for &l in &lights() {
            check_volume(m, l, Scheme::Closed, 40);
            check_volume(m, l, Scheme::Robust, 25);
        }
    }
}

#[test]
fn open_and_nonmanifold_meshes_get_correct_robust_volumes() {
    let cube = shapes::cube(Vec3::splat(-1.0), Vec3::ONE);
    let mut flipped = cube.triangles().to_vec();
    flipped[7].swap(0, 1);
    let flipped = Mesh::from_triangles(cube.positions(), &flipped).unwrap();
    let meshes = [
        shapes::grid(
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(2.0, 0.0, 0.3),
            Vec3::new(0.0, 2.0, 0.0),
            3,
            2,
        ),
        shapes::open_cylinder(Vec3::ZERO, 0.8, -0.5, 0.7, 9, 2),
        common::mesh::open_box(),
        flipped,
        // a fin through an edge of the cube: a 3-way edge
        common::mesh::cube_with_fin(),
    ];
    for m in &meshes {
        assert!(!shadow_volume::TopologyReport::of(m).closed);
        for &l in &lights() {
            let v = build(m, l, Scheme::Auto);
            assert_eq!(v.stats.scheme, Scheme::Robust);
            check_volume(m, l, Scheme::Auto, 25);
        }
    }
}

#[test]
fn closed_scheme_on_an_open_mesh_misses_shadow_that_robust_finds() {
    // "Geometry without back sides casts no shadow": a box without its top,
    // lit from above, has no lit face. The closed volume is still closed
    // (it is a sum of prisms) but counts 0 under the box; robust counts 1.
    let cube = shapes::cube(Vec3::splat(-1.0), Vec3::ONE);
    let open_top = Mesh::from_triangles(cube.positions(), &cube.triangles()[..10]).unwrap();
    let light = Light::point(Vec3::new(0.2, 0.3, 5.0)).unwrap();
    let below = Vec3::new(0.1, -0.2, -3.0);
    assert_eq!(
        segment_hits(&open_top, below, light.homogeneous()),
        Some(true)
    );
    let closed = build(&open_top, light, Scheme::Closed);
    assert!(check_closed(&closed.positions, &closed.indices).is_watertight());
    assert_eq!(winding(&closed, below), Some(0));
    let robust = build(&open_top, light, Scheme::Auto);
    assert_eq!(robust.stats.scheme, Scheme::Robust);
    assert_eq!(winding(&robust, below), Some(1));
}

/// Whether a point light is inside the closed mesh (winding of the mesh
/// around it): the closed scheme assumes it is not.
fn light_inside(mesh: &Mesh, light: Light) -> bool {
    if !light.is_point() {
        return false;
    }
    let p: Vec<[f32; 4]> = mesh
        .positions()
        .iter()
        .map(|v| v.extend(1.0).to_array())
        .collect();
    let idx: Vec<u32> = mesh.triangles().iter().flatten().copied().collect();
    let l = light.homogeneous().truncate();
    [
        Vec3::new(0.3, 0.5, 0.8),
        Vec3::new(-0.7, 0.2, 0.1),
        Vec3::new(0.1, -0.6, 0.4),
    ]
    .iter()
    .find_map(|&d| winding_number(&p, &idx, l, d))
    .is_none_or(|w| w != 0)
}

#[test]
fn a_removed_side_quad_is_a_defect() {
    let v = build(
        &shapes::torus(Vec3::ZERO, 2.0, 0.5, 16, 8),
        Light::point(Vec3::new(1.0, 0.0, 5.0)).unwrap(),
        Scheme::Closed,
    );
    // the side quad of the silhouette edge nearest the light's side (+x):
    // its hole lies where the sample rays pass
    let sides = v.indices[..v.sides.end as usize].chunks_exact(6);
    let x = |q: &[u32]| {
        q.iter()
            .map(|&i| v.positions[i as usize][0])
            .fold(f32::MIN, f32::max)
    };
    let k = (0..sides.len())
        .max_by(|&a, &b| {
            let q = |k: usize| &v.indices[6 * k..6 * k + 6];
            x(q(a)).total_cmp(&x(q(b)))
        })
        .unwrap();
    let mut idx = v.indices.clone();
    idx.drain(6 * k..6 * k + 6);
    let r = check_closed(&v.positions, &idx);
    assert!(!r.is_watertight());
    assert!(r.defect_count >= 4, "{r:?}");
    let p = sample_points(Vec3::splat(-3.0), Vec3::splat(3.0), 30, 3);
    assert!(!check_winding(&v.positions, &idx, &p, 4).is_consistent());
}

#[test]
fn closed_scheme_multiplicities_are_unit_and_robust_doubles_them() {
    let caster = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.6, 24, 12));
    let mut b = VolumeBuilder::new();
    for l in lights() {
        b.classify(&caster, l, Precision::Exact, Scheme::Closed);
        let closed = b.silhouette().to_vec();
        assert!(closed.iter().all(|e| e.multiplicity.abs() == 1));
        b.classify(&caster, l, Precision::Exact, Scheme::Robust);
        let robust = b.silhouette().to_vec();
        // Faces with the light exactly in their plane contribute to neither.
        let no_coplanar = b.facing().iter().all(|&s| s != Facing::InPlane);
        if no_coplanar {
            assert_eq!(closed.len(), robust.len());
            for (c, r) in closed.iter().zip(&robust) {
                assert_eq!((c.edge, 2 * c.multiplicity), (r.edge, r.multiplicity));
            }
        }
        let loops = shadow_volume::volume::silhouette_loops(&closed);
        assert!(loops.iter().all(|l| l.closed));
        assert_eq!(
            loops.iter().map(|l| l.vertices.len()).sum::<usize>(),
            closed.len()
        );
    }
}

#[test]
fn directional_lights_have_no_dark_cap_and_triangle_sides() {
    let v = build(
        &shapes::icosphere(Vec3::ZERO, 1.0, 2),
        Light::directional(Vec3::new(0.3, 0.2, 1.0)).unwrap(),
        Scheme::Closed,
    );
    assert_eq!(v.stats.dark_cap_triangles, 0);
    assert!(v.dark_cap.is_empty());
    assert_eq!(v.stats.side_triangles, v.stats.side_quads);
    assert_eq!(v.positions.iter().filter(|p| p[3] == 0.0).count(), 1);
    assert!(check_closed(&v.positions, &v.indices).is_watertight());
}

#[test]
fn point_light_vertices_come_in_pairs_shared_by_all_parts() {
    let v = build(
        &shapes::torus(Vec3::ZERO, 2.0, 0.5, 20, 10),
        Light::point(Vec3::new(0.0, 1.0, 4.0)).unwrap(),
        Scheme::Closed,
    );
    let finite = v.positions.iter().filter(|p| p[3] == 1.0).count();
    let infinite = v.positions.iter().filter(|p| p[3] == 0.0).count();
    assert_eq!(finite, infinite);
    assert_eq!(finite + infinite, v.positions.len());
    let r = check_closed(&v.positions, &v.indices);
    assert_eq!(r.shared_positions, 0, "every position appears once");
    // part ranges tile the index buffer in order
    assert_eq!(v.sides.start, 0);
    assert_eq!(v.sides.end, v.light_cap.start);
    assert_eq!(v.light_cap.end, v.dark_cap.start);
    assert_eq!(v.dark_cap.end as usize, v.indices.len());
    assert_eq!(v.stats.light_cap_triangles, v.stats.faces_lit);
    assert_eq!(v.stats.dark_cap_triangles, v.stats.faces_lit);
    assert_eq!(v.stats.triangles * 3, v.indices.len());
}

#[test]
fn builder_reuse_gives_the_same_volume_as_a_fresh_builder() {
    let caster = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 20, 10));
    let ls = lights();
    let mut reused = VolumeBuilder::new();
    for (i, &l) in ls.iter().enumerate() {
        let a = reused
            .build_buffers(&caster, l, &VolumeOptions::DEFAULT)
            .unwrap();
        let b = VolumeBuilder::new()
            .build_buffers(&caster, l, &VolumeOptions::DEFAULT)
            .unwrap();
        assert_eq!(a, b, "light {i}");
    }
}

#[test]
fn caps_none_gives_sides_only() {
    let caster = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    let mut count = CountingSink::default();
    let stats = VolumeBuilder::new()
        .build(
            &caster,
            Light::point(Vec3::splat(3.0)).unwrap(),
            &VolumeOptions::DEFAULT.with_caps(Caps::None),
            &mut count,
        )
        .unwrap();
    assert_eq!(count.triangles, [12, 0, 0]);
    assert_eq!(stats.side_quads, 6);
}

#[test]
fn light_on_a_used_vertex_is_an_error_not_a_crack() {
    let caster = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    // light exactly at a corner: the faces there are coplanar with it
    let r = VolumeBuilder::new().build_buffers(
        &caster,
        Light::point(Vec3::ONE).unwrap(),
        &VolumeOptions::DEFAULT,
    );
    match r {
        Err(VolumeError::LightAtVertex { vertex }) => {
            assert_eq!(caster.adjacency().positions()[vertex as usize], Vec3::ONE)
        }
        Ok(v) => assert!(check_closed(&v.positions, &v.indices).is_watertight()),
        Err(e) => panic!("{e}"),
    }
}

/// An 80k-triangle wall tilted out of every axis plane, and a light 1e-6
/// off its plane: the case where f32 facing falls apart.
fn tilted_wall(n: u32) -> (Mesh, Light) {
    let u = Vec3::new(1.0, 0.37, 0.21);
    let v = Vec3::new(-0.29, 1.0, 0.43);
    let origin = Vec3::new(3.1, -2.3, 1.7);
    let wall = shapes::grid(origin, u * 10.0, v * 10.0, n, n);
    let centre = origin + u * 5.0 + v * 5.0;
    let normal = u.cross(v).normalize();
    (
        wall,
        Light::point(centre + normal * 1e-6 + u * 7.0).unwrap(),
    )
}

fn robust_lit(a: Vec3, b: Vec3, c: Vec3, l: Vec4) -> i8 {
    // det(b − a, c − a, l − a) = orient3d(b, c, l, a)
    let p = |v: Vec3| robust::Coord3D {
        x: v.x as f64,
        y: v.y as f64,
        z: v.z as f64,
    };
    let o = robust::orient3d(p(b), p(c), p(l.truncate()), p(a));
    (o > 0.0) as i8 - (o < 0.0) as i8
}

#[test]
fn exact_facing_matches_an_independent_exact_predicate_on_the_tilted_wall() {
    let (wall, light) = tilted_wall(200); // 80,000 triangles
    let adj = Adjacency::new(&wall);
    let planes = FacePlanes::new(&adj);
    let pos = adj.positions();
    let truth: Vec<i8> = adj
        .triangles()
        .iter()
        .map(|t| {
            robust_lit(
                pos[t[0] as usize],
                pos[t[1] as usize],
                pos[t[2] as usize],
                light.homogeneous(),
            )
        })
        .collect();
    let mut wrong = [0usize; 3];
    for (k, p) in [Precision::Fast, Precision::F64, Precision::Exact]
        .into_iter()
        .enumerate()
    {
        let mut facing = Vec::new();
        compute_facing(&adj, &planes, light, p, &mut facing);
        wrong[k] = facing
            .iter()
            .zip(&truth)
            .filter(|(a, b)| a.is_lit() != (**b > 0))
            .count();
    }
    assert_eq!(wrong[2], 0, "exact must be exact");
    assert!(
        wrong[0] > 50,
        "f32 should misclassify many faces here, got {}",
        wrong[0]
    );
    eprintln!(
        "tilted wall, light 1e-6 off plane: fast wrong {}, f64 wrong {}, exact wrong {}",
        wrong[0], wrong[1], wrong[2]
    );
    // and every precision still gives a watertight volume: facing is
    // decided once per face
    let caster = Caster::new(&wall);
    for p in [Precision::Fast, Precision::F64, Precision::Exact] {
        let v = VolumeBuilder::new()
            .build_buffers(&caster, light, &VolumeOptions::DEFAULT.with_precision(p))
            .unwrap();
        assert!(
            check_closed(&v.positions, &v.indices).is_watertight(),
            "{p:?}"
        );
    }
}

#[test]
fn method_selection_examples() {
    let cam = Camera::look_at(
        Vec3::new(0.0, -10.0, 1.0),
        Vec3::ZERO,
        Vec3::Z,
        1.0,
        1.33,
        0.1,
    )
    .unwrap();
    let sun = Light::directional(Vec3::new(0.0, 0.0, 1.0)).unwrap();
    // caster directly above the eye: its shadow covers the camera
    let above_eye = (Vec3::new(-1.0, -11.0, 4.0), Vec3::new(1.0, -9.0, 5.0));
    assert_eq!(choose_method(above_eye, sun, &cam, None), Method::ZFail);
    // caster in front, shadow falling on the ground away from the eye
    let ahead = (Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 2.0));
    assert_eq!(choose_method(ahead, sun, &cam, None), Method::ZPass);
    // out of a point light's range
    let lamp = Light::point(Vec3::new(0.0, 0.0, 3.0)).unwrap();
    assert_eq!(choose_method(ahead, lamp, &cam, Some(0.5)), Method::None);
    assert_ne!(choose_method(ahead, lamp, &cam, Some(2.0)), Method::None);
}

fn prop_check(mesh: &Mesh, light: Light, scheme: Scheme, seed: u64) -> Result<(), TestCaseError> {
    let caster = Caster::new(mesh);
    let v = match VolumeBuilder::new().build_buffers(
        &caster,
        light,
        &VolumeOptions::DEFAULT.with_scheme(scheme),
    ) {
        Ok(v) => v,
        Err(VolumeError::LightAtVertex { .. }) => return Ok(()),
        Err(e) => return Err(TestCaseError::fail(e.to_string())),
    };
    let r = check_closed(&v.positions, &v.indices);
    prop_assert!(
        r.is_watertight(),
        "{:?}",
        &r.defects[..r.defects.len().min(4)]
    );
    let pts = sample_points(Vec3::splat(-3.0), Vec3::splat(3.0), 6, seed);
    let wr = check_winding(&v.positions, &v.indices, &pts, 3);
    prop_assert!(wr.is_consistent(), "{:?}", wr.disagreements);
    let robust = v.stats.scheme == Scheme::Robust;
    let enclosed = !robust && light_inside(mesh, light);
    for (p, w) in pts.iter().zip(&wr.windings) {
        if let (Some(w), Some(hit), Some(count)) = (
            w,
            segment_hits(mesh, *p, light.homogeneous()),
            expected_count(mesh, *p, light, robust),
        ) {
            prop_assert_eq!(*w, count, "count at {}", p);
            if !enclosed {
                prop_assert_eq!(*w != 0, hit, "shadow at {}", p);
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn robust_volumes_of_any_soup_are_closed_and_right(m in strategies::lattice_mesh(3..16, 1..14, Vec3::new(-1.5, -1.5, 0.0)), l in strategies::light(), seed in any::<u64>()) {
        prop_check(&m, l, Scheme::Robust, seed)?;
    }

    #[test]
    fn closed_volumes_of_closed_meshes_are_closed_and_right(m in strategies::closed_mesh(), l in strategies::light(), seed in any::<u64>()) {
        prop_check(&m, l, Scheme::Closed, seed)?;
    }

    #[test]
    fn every_precision_gives_a_watertight_volume(m in strategies::closed_mesh(), l in strategies::light()) {
        let caster = Caster::new(&m);
        for p in [Precision::Fast, Precision::F64, Precision::Exact] {
            if let Ok(v) = VolumeBuilder::new().build_buffers(&caster, l, &VolumeOptions::DEFAULT.with_precision(p)) {
                prop_assert!(check_closed(&v.positions, &v.indices).is_watertight());
            }
        }
    }

    #[test]
    fn zpass_is_never_chosen_when_the_near_plane_is_in_shadow(
        eye in (-6.0f32..6.0, -6.0f32..6.0, -6.0f32..6.0),
        look in (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
        l in strategies::light(),
        lo in (-2.0f32..1.0, -2.0f32..1.0, -2.0f32..1.0),
        size in (0.1f32..2.0, 0.1f32..2.0, 0.1f32..2.0),
        near in 0.05f32..1.0,
    ) {
        let eye = Vec3::new(eye.0, eye.1, eye.2);
        let Ok(cam) = Camera::look_at(eye, eye + Vec3::new(look.0, look.1, look.2), Vec3::Z, 1.1, 1.5, near) else {
            return Ok(());
        };
        let lo = Vec3::new(lo.0, lo.1, lo.2);
        let hi = lo + Vec3::new(size.0, size.1, size.2);
        let method = choose_method((lo, hi), l, &cam, None);
        let boxm = shapes::cube(lo, hi);
        if method != Method::ZFail {
            // no sampled near-plane point may be in the box's shadow
            let c = cam.near_corners();
            for i in 0..=6 {
                for j in 0..=6 {
                    let (s, t) = (i as f32 / 6.0, j as f32 / 6.0);
                    let p = c[0] + (c[1] - c[0]) * s + (c[3] - c[0]) * t;
                    if let Some(hit) = segment_hits(&boxm, p, l.homogeneous()) {
                        prop_assert!(!hit, "{:?} chosen but near-plane point {} is shadowed", method, p);
                    }
                }
            }
        }
        if method == Method::None {
            // sampled volume points (box points pushed away from the light)
            // must be outside the frustum
            let vp = cam.view_proj();
            for p in sample_points(lo, hi, 20, 1) {
                let lh = l.homogeneous();
                let dir = if l.is_point() { p - lh.truncate() } else { -lh.truncate() };
                for t in [0.0f32, 0.5, 2.0, 10.0, 1e3] {
                    let q = vp * (p + dir * t).extend(1.0);
                    let inside = q.w > 0.0 && q.x.abs() < q.w * 0.999 && q.y.abs() < q.w * 0.999 && q.z > 0.0 && q.z < q.w * 0.999;
                    prop_assert!(!inside, "culled volume point {} is visible", p + dir * t);
                }
            }
        }
    }
}

/// The light cap comes as-is faces first, then (robust scheme) the faces
/// behind the light entered reversed, in `reversed_light_cap`; a batch
/// stores those back in face order and flags them.
#[test]
fn reversed_light_cap_is_the_robust_schemes_faces_behind_the_light() {
    use shadow_volume::Facing;
    use shadow_volume::{volume::VolumeBatch, Method};
    let tube = shapes::open_cylinder(Vec3::ZERO, 1.0, 0.0, 2.0, 16, 2);
    let caster = Caster::new(&tube);
    for light in [
        Light::point(Vec3::new(3.0, 0.5, 4.0)).unwrap(),
        Light::directional(Vec3::new(-0.4, 0.3, 1.0)).unwrap(),
    ] {
        let mut builder = VolumeBuilder::new();
        let v = builder
            .build_buffers(&caster, light, &VolumeOptions::DEFAULT)
            .unwrap();
        assert_eq!(v.stats.scheme, Scheme::Robust);
        let behind = builder
            .facing()
            .iter()
            .filter(|&&f| f == Facing::Behind)
            .count();
        assert!(behind > 0);
        assert_eq!(v.stats.reversed_light_cap_triangles, behind);
        let r = v.reversed_light_cap.clone();
        assert_eq!(
            r.end, v.light_cap.end,
            "the reversed run ends the light cap"
        );
        assert_eq!((r.end - r.start) as usize, 3 * behind);
        // each reversed triangle is a face behind the light, as (a, c, b)
        let adj = caster.adjacency();
        let faces: std::collections::HashSet<[[u32; 3]; 3]> = adj
            .triangles()
            .iter()
            .zip(builder.facing())
            .filter(|(_, &f)| f == Facing::Behind)
            .map(|(t, _)| t.map(|i| adj.positions()[i as usize].to_array().map(f32::to_bits)))
            .collect();
        for t in v.indices[r.start as usize..r.end as usize].chunks_exact(3) {
            let p = |i: u32| {
                let q = v.positions[i as usize];
                assert_eq!(q[3], 1.0);
                [q[0], q[1], q[2]].map(f32::to_bits)
            };
            assert!(faces.contains(&[p(t[0]), p(t[2]), p(t[1])]), "{t:?}");
        }
        // still one closed surface
        assert!(check_closed(&v.positions, &v.indices).is_watertight());
        let mut batch = VolumeBatch::default();
        batch.push_buffers(&v.buffers, Method::ZFail).unwrap();
        let reversed: Vec<_> = batch.draws().filter(|d| d.reversed).collect();
        assert_eq!(reversed.len(), 1);
        for t in batch.indices[reversed[0].indices.start as usize..reversed[0].indices.end as usize]
            .chunks_exact(3)
        {
            let p = |i: u32| {
                let q = batch.positions[i as usize];
                [q[0], q[1], q[2]].map(f32::to_bits)
            };
            assert!(faces.contains(&[p(t[0]), p(t[1]), p(t[2])]), "face order");
        }
        // z-pass draws the sides only: nothing reversed
        let mut sides = VolumeBatch::default();
        sides.push_buffers(&v.buffers, Method::ZPass).unwrap();
        assert!(sides.draws().all(|d| !d.reversed));
    }
}

/// Building straight into a batch gives exactly what pushing the built
/// buffers gives, for every method; bad input leaves the batch as it was.
#[test]
fn a_batch_built_in_place_equals_one_pushed_from_buffers() {
    use shadow_volume::{
        volume::{BatchError, VolumeBatch},
        Method,
    };
    let casters = [
        Caster::new(&shapes::torus(Vec3::ZERO, 1.5, 0.5, 24, 12)),
        Caster::new(&shapes::open_cylinder(
            Vec3::new(3.0, 0.0, 0.0),
            0.7,
            0.0,
            2.0,
            16,
            2,
        )),
    ];
    let light = Light::point(Vec3::new(0.5, -1.0, 5.0)).unwrap();
    for method in [Method::ZPass, Method::ZFail, Method::None] {
        let (mut built, mut pushed) = (VolumeBatch::default(), VolumeBatch::default());
        let mut builder = VolumeBuilder::new();
        for c in &casters {
            built
                .build(&mut builder, c, light, method, &VolumeOptions::DEFAULT)
                .unwrap();
            let v = builder
                .build_buffers(c, light, &VolumeOptions::DEFAULT.with_caps(method.caps()))
                .unwrap();
            pushed.push_buffers(&v.buffers, method).unwrap();
        }
        assert_eq!(built, pushed, "{method:?}");
        assert_eq!(
            built.entries.len(),
            if method == Method::None { 0 } else { 2 }
        );
    }
    let mut batch = VolumeBatch::default();
    let p = [[0.0, 0.0, 0.0, 1.0]; 3];
    batch
        .push(&p, &[0, 1, 2], Method::ZFail, 0..0, 0..0)
        .unwrap();
    let before = batch.clone();
    assert!(matches!(
        batch.push(&p, &[0, 1, 3], Method::ZFail, 0..0, 0..0),
        Err(BatchError::IndexOutOfRange {
            index: 3,
            vertices: 3
        })
    ));
    assert!(matches!(
        batch.push(&p, &[0, 1, 2], Method::ZFail, 0..0, 1..2),
        Err(BatchError::BadRanges { .. })
    ));
    assert_eq!(batch, before);
}

fn small_vec3() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    /// `Exact` is the sign of the determinant face by face (checked against
    /// the `robust` crate), whatever the mix of face sizes inside one block
    /// of the filter (64 faces share a block bound) and however close the
    /// light is to a face's plane — in the full scan and by clusters.
    #[test]
    fn exact_facing_is_the_exact_sign_in_mixed_blocks(
        soup in prop::collection::vec((small_vec3(), small_vec3(), small_vec3(), -4i32..4), 65..260),
        pick in 0usize..1000,
        (s, t) in (-1.5f32..1.5, -1.5f32..1.5),
        off in prop::sample::select(vec![0.0f32, 1e-7, -1e-7, 1e-4, 0.3]),
    ) {
        let mut positions = Vec::new();
        for (i, (a, b, c, e)) in soup.iter().enumerate() {
            let scale = 10f32.powi(*e);
            let o = Vec3::new(i as f32 * 0.37, (i % 7) as f32, (i % 3) as f32 * 2.0);
            positions.extend([o + *a * scale, o + *b * scale, o + *c * scale]);
        }
        let triangles: Vec<[u32; 3]> = (0..soup.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
        let mesh = Mesh::from_triangles(&positions, &triangles).unwrap();
        let f = pick % soup.len();
        let (a, b, c) = (positions[3 * f], positions[3 * f + 1], positions[3 * f + 2]);
        let n = (b - a).cross(c - a).normalize_or_zero();
        let Ok(light) = Light::point(a + (b - a) * s + (c - a) * t + n * off) else {
            return Ok(());
        };
        let caster = Caster::new(&mesh);
        let adj = caster.adjacency();
        let pos = adj.positions();
        let truth: Vec<Facing> = adj
            .triangles()
            .iter()
            .map(|t| Facing::from_sign(robust_lit(pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize], light.homogeneous())))
            .collect();
        let mut facing = Vec::new();
        compute_facing(adj, caster.planes(), light, Precision::Exact, &mut facing);
        for (k, (got, want)) in facing.iter().zip(&truth).enumerate() {
            // degenerate faces are InPlane by definition (their determinant is 0)
            prop_assert_eq!(got, want, "face {}", k);
        }
        let mut b = VolumeBuilder::new();
        for scan in [shadow_volume::volume::Scan::Full, shadow_volume::volume::Scan::Clusters] {
            b.classify_with(&caster, light, Precision::Exact, Scheme::Robust, scan);
            prop_assert_eq!(b.facing(), &truth[..]);
        }
    }
}
