//! Clamped volumes (`volume::clamp_plane`, `volume::clamp_volume`, CC
//! shadow volumes): the cut volume is closed, finite, on the kept side of
//! its plane, and has the whole infinite volume's winding number (the
//! count z-fail takes) at every point in front of the plane — for random closed,
//! open and non-manifold meshes under point and directional lights; the
//! plane lies beyond every receiver the shadow can reach; casters whose
//! shadow reaches no receiver are culled. The pixels are in
//! `tests/validate.rs` (every scene under each cull).

#![cfg(feature = "proptest")]

use glam::{DVec3, Vec3};
use proptest::prelude::*;
use shadow_volume::volume::{clamp_plane, clamp_volume, Clamp, ClampError, ClampPlane};
use shadow_volume::watertight::{check_closed, winding_number};
use shadow_volume::{mesh::shapes, strategies, Caster, Light, VolumeBuilder, VolumeOptions};

/// The ground under `(lo, hi)`: a slab twice as wide, a unit below.
fn ground_under(lo: Vec3, hi: Vec3) -> (Vec3, Vec3) {
    let (c, r) = ((lo + hi) * 0.5, (hi - lo).max_element().max(1.0));
    (
        Vec3::new(c.x - 2.0 * r, c.y - 2.0 * r, lo.z - 1.0 - 0.1 * r),
        Vec3::new(c.x + 2.0 * r, c.y + 2.0 * r, lo.z - 1.0),
    )
}

/// Every property of one clamp; returns whether a plane was found.
fn check(caster: &Caster, light: Light, seed: u64) -> Result<bool, TestCaseError> {
    let Some((lo, hi)) = caster.bounds() else {
        return Ok(false);
    };
    let Ok(built) = VolumeBuilder::new().build_buffers(caster, light, &VolumeOptions::DEFAULT)
    else {
        return Ok(false); // a light on a vertex
    };
    let ground = ground_under(lo, hi);
    let Clamp::Plane(plane) = clamp_plane(&light, (lo, hi), &[(lo, hi), ground], None) else {
        return Ok(false);
    };
    // the plane is beyond the caster and, where the light reaches it, the
    // ground below it
    let corners = |lo: Vec3, hi: Vec3| {
        (0..8).map(move |i| {
            DVec3::new(
                f64::from(if i & 1 != 0 { hi.x } else { lo.x }),
                f64::from(if i & 2 != 0 { hi.y } else { lo.y }),
                f64::from(if i & 4 != 0 { hi.z } else { lo.z }),
            )
        })
    };
    for k in corners(lo, hi) {
        prop_assert!(
            plane.normal.dot(k) < plane.offset,
            "caster corner {k} beyond {plane:?}"
        );
    }
    let clamped =
        clamp_volume(&built, &light, &plane).map_err(|e| TestCaseError::fail(e.to_string()))?;
    // closed, and every used vertex finite, on the kept side
    let report = check_closed(&clamped.positions, &clamped.indices);
    prop_assert!(
        report.is_watertight(),
        "not watertight: {:?}",
        &report.defects[..report.defects.len().min(4)]
    );
    let scale = plane.offset.abs().max(1.0);
    for &i in &clamped.indices {
        let q = clamped.positions[i as usize];
        prop_assert_eq!(q[3], 1.0);
        let x = DVec3::new(f64::from(q[0]), f64::from(q[1]), f64::from(q[2]));
        prop_assert!(
            plane.normal.dot(x) <= plane.offset + 1e-5 * scale,
            "{x} beyond {plane:?}"
        );
    }
    // the finite vertices are kept, in their places, and the parts in order
    for (i, p) in built
        .positions
        .iter()
        .enumerate()
        .filter(|(_, p)| p[3] != 0.0)
    {
        prop_assert_eq!(clamped.positions[i], *p);
    }
    prop_assert_eq!(clamped.sides.start, 0);
    prop_assert_eq!(clamped.sides.end, clamped.light_cap.start);
    prop_assert_eq!(clamped.light_cap.end, clamped.dark_cap.start);
    prop_assert_eq!(
        clamped.light_cap.end - clamped.reversed_light_cap.start,
        built.light_cap.end - built.reversed_light_cap.start
    );
    // the same winding number (the count z-fail takes) as the whole,
    // infinite volume at points in front of the plane
    let (glo, ghi) = ground;
    let (slo, shi) = (
        glo.min(lo).as_dvec3(),
        ghi.max(hi).as_dvec3() + DVec3::splat(1.0),
    );
    let mut state = seed | 1;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f32 / (1u64 << 53) as f32
    };
    let mut compared = 0;
    for _ in 0..48 {
        let p = (slo
            + (shi - slo) * DVec3::new(f64::from(next()), f64::from(next()), f64::from(next())))
        .as_vec3();
        if plane.normal.dot(p.as_dvec3()) >= plane.offset {
            continue;
        }
        let d = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5);
        let (Some(whole), Some(cut)) = (
            winding_number(&built.positions, &built.indices, p, d),
            winding_number(&clamped.positions, &clamped.indices, p, d),
        ) else {
            continue; // the path touched an edge: another point
        };
        prop_assert_eq!(whole, cut, "winding at {} differs", p);
        compared += 1;
    }
    prop_assert!(compared > 0);
    Ok(true)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn clamped_volumes_are_closed_and_count_as_the_whole_volume(
        m in strategies::any_shape(),
        l in strategies::light(),
        seed in any::<u64>(),
    ) {
        check(&Caster::new(&m), l, seed)?;
    }

    #[test]
    fn open_and_nonmanifold_soups_clamp_too(
        m in strategies::lattice_mesh(3..24, 1..40, Vec3::new(-1.5, -1.5, 0.0)),
        l in strategies::light(),
        seed in any::<u64>(),
    ) {
        check(&Caster::new(&m), l, seed)?;
    }
}

/// Lights over the mesh (the case an engine's scene is full of) find a
/// plane, point and directional alike, closed and robust scheme alike.
#[test]
fn lights_above_a_caster_always_find_a_plane() {
    let torus = Caster::new(&shapes::torus(Vec3::new(0.0, 0.0, 2.0), 1.5, 0.5, 24, 12));
    let sheet = Caster::new(&shapes::grid(
        Vec3::new(-1.0, -1.0, 2.0),
        Vec3::X,
        Vec3::Y,
        4,
        4,
    ));
    for caster in [&torus, &sheet] {
        for (i, light) in [
            Light::point(Vec3::new(0.5, 0.3, 8.0)).unwrap(),
            Light::point(Vec3::new(6.0, -4.0, 5.0)).unwrap(),
            Light::directional(Vec3::new(0.2, 0.1, 1.0)).unwrap(),
            Light::directional(Vec3::new(-1.0, 0.5, 0.6)).unwrap(),
            Light::spot(Vec3::new(0.0, 0.0, 7.0), Vec3::NEG_Z, 0.6).unwrap(),
        ]
        .into_iter()
        .enumerate()
        {
            assert!(check(caster, light, 7 + i as u64).unwrap(), "{light:?}");
        }
    }
}

/// A directional light's sides meet at one point at infinity; clamped they
/// are quads, and the light cap gets its dark cap.
#[test]
fn a_directional_volume_gets_quads_and_a_dark_cap() {
    let caster = Caster::new(&shapes::cube(Vec3::new(0.0, 0.0, 2.0), Vec3::ONE));
    let sun = Light::directional(Vec3::new(0.3, 0.2, 1.0)).unwrap();
    let built = VolumeBuilder::new()
        .build_buffers(&caster, sun, &VolumeOptions::DEFAULT)
        .unwrap();
    assert!(built.dark_cap.is_empty());
    let b = caster.bounds().unwrap();
    let ground = (Vec3::new(-9.0, -9.0, -0.5), Vec3::new(9.0, 9.0, 0.0));
    let Clamp::Plane(plane) = clamp_plane(&sun, b, &[b, ground], None) else {
        panic!("no plane")
    };
    // the ground is flat: the plane is the one just below it
    assert_eq!(plane.normal, DVec3::NEG_Z);
    assert!(plane.offset > 0.5 && plane.offset < 0.6, "{plane:?}");
    let c = clamp_volume(&built, &sun, &plane).unwrap();
    assert_eq!(c.sides.len(), 2 * built.sides.len());
    assert_eq!(c.dark_cap.len(), c.light_cap.len());
    assert!(check_closed(&c.positions, &c.indices).is_watertight());
}

#[test]
fn a_shadow_that_reaches_no_receiver_is_culled() {
    let caster = (Vec3::new(-1.0, -1.0, 2.0), Vec3::new(1.0, 1.0, 3.0));
    let aside = (Vec3::new(6.0, 6.0, -1.0), Vec3::new(8.0, 8.0, 0.0));
    let above = (Vec3::new(-1.0, -1.0, 9.0), Vec3::new(1.0, 1.0, 9.5));
    for light in [
        Light::point(Vec3::new(0.0, 0.0, 8.0)).unwrap(),
        Light::directional(Vec3::Z).unwrap(),
    ] {
        assert_eq!(
            clamp_plane(&light, caster, &[aside], None),
            Clamp::NoReceiver
        );
        // nothing at all to receive it: culled too
        assert_eq!(clamp_plane(&light, caster, &[], None), Clamp::NoReceiver);
        // a receiver between the light and the caster is not in its shadow
        if !light.is_point() {
            assert_eq!(
                clamp_plane(&light, caster, &[above], None),
                Clamp::NoReceiver
            );
        }
        // one under it is
        let under = (Vec3::new(-0.5, -0.5, -1.0), Vec3::new(0.5, 0.5, 0.0));
        assert!(matches!(
            clamp_plane(&light, caster, &[aside, under], None),
            Clamp::Plane(_)
        ));
    }
}

#[test]
fn the_eye_stays_in_front_of_the_plane() {
    let caster = (Vec3::new(-1.0, -1.0, 2.0), Vec3::new(1.0, 1.0, 3.0));
    let ground = (Vec3::new(-9.0, -9.0, -0.5), Vec3::new(9.0, 9.0, 0.0));
    let sun = Light::directional(Vec3::Z).unwrap();
    let eye = Vec3::new(20.0, 0.0, -30.0); // under the ground, far aside
    let Clamp::Plane(p) = clamp_plane(&sun, caster, &[ground], Some(eye)) else {
        panic!()
    };
    assert!(p.normal.dot(eye.as_dvec3()) < p.offset, "{p:?}");
}

#[test]
fn lights_inside_or_beside_the_caster_and_unbounded_boxes_stay_infinite() {
    let caster = (Vec3::new(-1.0, -1.0, 2.0), Vec3::new(1.0, 1.0, 3.0));
    let ground = (Vec3::new(-9.0, -9.0, -0.5), Vec3::new(9.0, 9.0, 0.0));
    let inside = Light::point(Vec3::new(0.0, 0.0, 2.5)).unwrap();
    assert_eq!(
        clamp_plane(&inside, caster, &[ground], None),
        Clamp::Infinite
    );
    let nan = (Vec3::new(f32::NAN, 0.0, 0.0), Vec3::ONE);
    let sun = Light::directional(Vec3::Z).unwrap();
    assert_eq!(clamp_plane(&sun, caster, &[nan], None), Clamp::Infinite);
    assert_eq!(clamp_plane(&sun, nan, &[ground], None), Clamp::Infinite);
    let inf = (Vec3::splat(f32::NEG_INFINITY), Vec3::ONE);
    assert_eq!(clamp_plane(&sun, caster, &[inf], None), Clamp::Infinite);
}

#[test]
fn a_plane_made_for_another_light_is_an_error_and_bad_buffers_too() {
    let caster = Caster::new(&shapes::cube(Vec3::new(0.0, 0.0, 2.0), Vec3::ONE));
    let light = Light::point(Vec3::new(0.3, 0.2, 6.0)).unwrap();
    let built = VolumeBuilder::new()
        .build_buffers(&caster, light, &VolumeOptions::DEFAULT)
        .unwrap();
    // a plane facing the light: the rays away from it never reach it
    let behind = ClampPlane {
        normal: DVec3::Z,
        offset: 10.0,
    };
    assert!(matches!(
        clamp_volume(&built, &light, &behind),
        Err(ClampError::MissesPlane { .. })
    ));
    let mut bad = built.buffers.clone();
    bad.indices.push(9_999);
    bad.dark_cap.end += 1;
    let plane = ClampPlane {
        normal: DVec3::NEG_Z,
        offset: 1.0,
    };
    assert_eq!(
        clamp_volume(&bad, &light, &plane),
        Err(ClampError::InvalidBuffers)
    );
    let mut bad = built.buffers.clone();
    bad.dark_cap.end = bad.indices.len() as u32 + 3;
    assert_eq!(
        clamp_volume(&bad, &light, &plane),
        Err(ClampError::InvalidBuffers)
    );
}

/// The random cases above find planes often enough to mean something:
/// over a fixed set of the strategies' meshes and lights, most do.
#[test]
fn most_random_cases_find_a_plane() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::{Config, TestRng, TestRunner};
    let mut runner = TestRunner::new_with_rng(
        Config::default(),
        TestRng::deterministic_rng(proptest::test_runner::RngAlgorithm::ChaCha),
    );
    let (mut tried, mut found) = (0, 0);
    for i in 0..64 {
        let m = strategies::any_shape()
            .new_tree(&mut runner)
            .unwrap()
            .current();
        let l = strategies::light().new_tree(&mut runner).unwrap().current();
        tried += 1;
        found += usize::from(check(&Caster::new(&m), l, i).unwrap());
    }
    assert!(4 * found >= 3 * tried, "{found} of {tried} found a plane");
}

/// Over a ground, the plane is the ground's own, just beneath it: the
/// shortest volume that still covers every shadow the ground receives.
#[test]
fn over_a_ground_the_plane_lies_just_beneath_it() {
    let torus = Caster::new(&shapes::torus(Vec3::new(0.0, 0.0, 2.0), 1.5, 0.5, 24, 12));
    let b = torus.bounds().unwrap();
    let ground = ground_under(b.0, b.1);
    for light in [
        Light::point(Vec3::new(0.5, 0.3, 8.0)).unwrap(),
        Light::spot(Vec3::new(0.0, 0.0, 7.0), Vec3::NEG_Z, 0.6).unwrap(),
        Light::directional(Vec3::new(0.2, 0.1, 1.0)).unwrap(),
    ] {
        let Clamp::Plane(p) = clamp_plane(&light, b, &[b, ground], None) else {
            panic!("{light:?}")
        };
        assert_eq!(p.normal, DVec3::NEG_Z, "{light:?}");
        let bottom = -f64::from(ground.0.z);
        let depth = bottom - (-f64::from(b.1.z));
        assert!(
            p.offset > bottom && p.offset < bottom + 0.05 * depth,
            "{light:?}: {p:?}"
        );
    }
}
