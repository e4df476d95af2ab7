//! Model matrices and camera-relative origins (`Placement`,
//! `RenderOrigin`): what they refuse, and that a placed caster's volume is
//! the volume of the caster moved there.

use glam::{DMat4, DQuat, DVec3, Vec3};
use shadow_volume::mesh::shapes;
use shadow_volume::watertight::check_closed;
use shadow_volume::{
    Caster, Light, LightError, Placement, PlacementError, RenderOrigin, VolumeBuilder,
    VolumeOptions,
};

#[test]
fn unusable_model_matrices_are_typed_errors() {
    let nan = DMat4::from_translation(DVec3::new(f64::NAN, 0.0, 0.0));
    assert_eq!(Placement::new(nan), Err(PlacementError::NonFinite));
    // finite in f64, infinite in f32: the GPU would get infinities
    let huge = DMat4::from_scale(DVec3::splat(1e300));
    assert_eq!(Placement::new(huge), Err(PlacementError::NonFinite));
    let mut projective = DMat4::IDENTITY;
    projective.x_axis.w = 0.5;
    assert_eq!(Placement::new(projective), Err(PlacementError::NotAffine));
    let flat = DMat4::from_scale(DVec3::new(1.0, 1.0, 0.0));
    assert!(matches!(Placement::new(flat), Err(PlacementError::Singular(d)) if d == 0.0));
    // invertible in name only: the inverse overflows
    let tiny = DMat4::from_scale(DVec3::splat(1e-200));
    assert!(matches!(
        Placement::new(tiny),
        Err(PlacementError::Singular(_))
    ));
    assert!(RenderOrigin::new(DVec3::new(f64::INFINITY, 0.0, 0.0)).is_err());
    assert!(
        RenderOrigin::new(DVec3::new(1e39, 0.0, 0.0)).is_err(),
        "beyond f32"
    );
    assert!(RenderOrigin::near_eye(DVec3::NAN, 1.0).is_err());
}

#[test]
fn mirroring_and_the_light_in_model_space() {
    let mirror = Placement::new(DMat4::from_scale(DVec3::new(-1.0, 1.0, 1.0))).unwrap();
    assert!(mirror.mirrored());
    let turn = Placement::new(DMat4::from_rotation_y(2.0)).unwrap();
    assert!(!turn.mirrored());
    // a point light and a direction, both brought back exactly
    let model = DMat4::from_scale_rotation_translation(
        DVec3::splat(2.0),
        DQuat::from_rotation_z(0.5),
        DVec3::new(10.0, -3.0, 1.0),
    );
    let p = Placement::new(model).unwrap();
    let light = Light::point(Vec3::new(12.0, -3.0, 5.0)).unwrap();
    let back = p.model().transform_point3(
        p.light_in_model(light)
            .unwrap()
            .homogeneous()
            .truncate()
            .as_dvec3(),
    );
    assert!(
        back.abs_diff_eq(DVec3::new(12.0, -3.0, 5.0), 1e-5),
        "{back}"
    );
    let sun = Light::directional(Vec3::new(0.0, 0.0, 1.0)).unwrap();
    let d = p.light_in_model(sun).unwrap().homogeneous();
    assert_eq!(d.w, 0.0);
    // a model scaled down 1e-29 puts an ordinary light beyond 2^100
    let small = Placement::new(DMat4::from_scale(DVec3::splat(1e-29))).unwrap();
    assert!(matches!(
        small.light_in_model(Light::point(Vec3::new(100.0, 0.0, 0.0)).unwrap()),
        Err(LightError::TooFar(_))
    ));
}

/// A placed caster decides every face's facing as the caster moved there
/// on the CPU does, and its volume is closed with as many triangles of
/// each part: the same volume, up to rounding, with no refit.
#[test]
fn a_placed_volume_is_the_moved_casters_volume() {
    use shadow_volume::{volume::compute_facing, Precision};
    let mesh = shapes::torus(Vec3::ZERO, 1.0, 0.3, 24, 12);
    let model = DMat4::from_rotation_translation(
        DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), 0.7),
        DVec3::new(3.0, -1.0, 2.0),
    );
    let p = Placement::new(model).unwrap();
    let moved = shadow_volume::Mesh::new(
        mesh.positions().iter().map(|&v| p.place_point(v)).collect(),
        mesh.triangles().to_vec(),
    )
    .unwrap();
    let (here, there) = (Caster::new(&mesh), Caster::new(&moved));
    // facing per input face (each caster keeps its faces in its own order)
    let by_input = |c: &Caster, light: Light| {
        let mut f = Vec::new();
        compute_facing(c.adjacency(), c.planes(), light, Precision::Exact, &mut f);
        let mut out = vec![None; f.len()];
        for (k, &face) in c.face_order().iter().enumerate() {
            out[face as usize] = Some(f[k]);
        }
        out
    };
    for light in [
        Light::point(Vec3::new(4.0, 2.0, 9.0)).unwrap(),
        Light::directional(Vec3::new(-0.3, 0.2, 1.0)).unwrap(),
    ] {
        let model_light = p.light_in_model(light).unwrap();
        assert_eq!(by_input(&here, model_light), by_input(&there, light));
        let placed = VolumeBuilder::new()
            .build_buffers(&here, model_light, &VolumeOptions::DEFAULT)
            .unwrap();
        let world = VolumeBuilder::new()
            .build_buffers(&there, light, &VolumeOptions::DEFAULT)
            .unwrap();
        assert!(check_closed(&placed.positions, &placed.indices).is_watertight());
        for (a, b) in [
            (&placed.sides, &world.sides),
            (&placed.light_cap, &world.light_cap),
            (&placed.dark_cap, &world.dark_cap),
        ] {
            assert_eq!(a.len(), b.len());
        }
    }
}

#[test]
fn an_origin_near_the_eye_moves_nothing_near_the_world_origin() {
    assert_eq!(
        RenderOrigin::near_eye(DVec3::new(3.0, -7.0, 2.0), 9.0).unwrap(),
        RenderOrigin::WORLD
    );
    // far away: a multiple of the grid, within half a grid step of the eye
    let eye = DVec3::new(1.234e7, -5.5e6, 3.0);
    let o = RenderOrigin::near_eye(eye, 10.0).unwrap().origin();
    let grid = 1024.0; // the power of two at or above 64 · 10
    assert_eq!(o % grid, DVec3::ZERO);
    assert!((o - eye).abs().max_element() <= grid / 2.0);
    // every f32 point near the eye is an exact difference
    let r = RenderOrigin::near_eye(eye, 10.0).unwrap();
    for p in [eye + 3.0, eye - DVec3::new(7.25, 0.5, 1.0)] {
        let f = p.as_vec3();
        let rel = r.positions(&[f])[0];
        assert_eq!(rel.as_dvec3(), f.as_dvec3() - o, "{p}");
    }
}
