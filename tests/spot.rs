//! Spot lights: a point light's volumes, lit only inside the cone — by the
//! renderer and by the truth — and casters the cone cannot reach culled.

use glam::Vec3;
use proptest::prelude::*;
use shadow_volume::{Light, LightError};

#[cfg(feature = "render")]
mod common;

#[test]
fn spot_lights_refuse_what_is_not_a_cone() {
    let at = Vec3::new(0.0, 0.0, 5.0);
    for (dir, angle) in [
        (Vec3::ZERO, 0.5),
        (Vec3::new(f32::NAN, 0.0, -1.0), 0.5),
        (Vec3::NEG_Z, 0.0),
        (Vec3::NEG_Z, -0.1),
        (Vec3::NEG_Z, 1.6),
        (Vec3::NEG_Z, f32::NAN),
    ] {
        assert!(
            matches!(Light::spot(at, dir, angle), Err(LightError::Spot(_))),
            "{dir} {angle}"
        );
    }
    let spot = Light::spot(at, Vec3::NEG_Z, 0.5).unwrap();
    assert!(spot.with_inner_angle(0.6).is_err());
    assert!(spot.with_inner_angle(-0.1).is_err());
    assert!(spot.with_range(0.0).is_err());
    assert!(spot.with_range(f32::NAN).is_err());
    assert!(spot.with_range(f32::INFINITY).is_ok());
    let point = Light::point(at).unwrap();
    assert!(
        point.with_range(3.0).is_err(),
        "only a spot has a range here"
    );
    assert_eq!(point.kind(), "point");
    // a spot's volumes are the point light's
    assert_eq!(spot.homogeneous(), point.homogeneous());
    assert_eq!(spot.cone().unwrap().direction(), Vec3::NEG_Z);
}

fn cone_case() -> impl Strategy<Value = (Light, Vec3, Vec3)> {
    (
        prop::array::uniform3(-5.0f32..5.0),
        prop::array::uniform3(-1.0f32..1.0),
        0.05f32..1.57,
        prop::option::of(0.5f32..12.0),
        prop::array::uniform3(-6.0f32..6.0),
        prop::array::uniform3(0.01f32..3.0),
    )
        .prop_filter_map("a cone", |(at, dir, angle, range, lo, size)| {
            let mut light = Light::spot(Vec3::from(at), Vec3::from(dir), angle).ok()?;
            if let Some(r) = range {
                light = light.with_range(r).ok()?;
            }
            let lo = Vec3::from(lo);
            Some((light, lo, lo + Vec3::from(size)))
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// A box the cone is said not to reach holds no point it lights: the
    /// cull is conservative (sampled on a 9³ grid of the box).
    #[test]
    fn a_culled_box_holds_no_lit_point((light, lo, hi) in cone_case()) {
        let cone = light.cone().unwrap();
        let apex = light.homogeneous().truncate();
        if !cone.may_reach(apex, lo, hi) {
            for i in 0..9 {
                for j in 0..9 {
                    for k in 0..9 {
                        let t = Vec3::new(i as f32, j as f32, k as f32) / 8.0;
                        let p = lo + (hi - lo) * t;
                        prop_assert!(!cone.lights(apex.as_dvec3(), p.as_dvec3()), "{p} is lit");
                    }
                }
            }
        }
    }
}

#[cfg(feature = "render")]
mod gpu {
    use super::*;
    use shadow_volume::render::{Frame, FrameLight, ALBEDO};
    use shadow_volume::validate::{default_scene, validate, ValidateOptions};
    use shadow_volume::{mesh::shapes, Method};

    use super::common;

    /// The renderer adds a spot light only inside its cone: on a lit
    /// ground seen from above, a pixel under the axis gets the light, one
    /// well outside the cone only the ambient colour.
    #[test]
    fn the_renderer_lights_only_inside_the_cone() {
        let Some(r) = common::renderer() else { return };
        let ground = shapes::grid(
            Vec3::splat(-4.0).with_z(0.0),
            Vec3::X * 8.0,
            Vec3::Y * 8.0,
            4,
            4,
        );
        let positions: Vec<[f32; 3]> = ground.positions().iter().map(|p| p.to_array()).collect();
        let indices: Vec<u32> = ground.triangles().iter().flatten().copied().collect();
        let (w, h) = (64, 64);
        let view_proj = glam::Mat4::perspective_infinite_reverse_rh(1.2, 1.0, 0.1)
            * glam::Mat4::look_at_rh(Vec3::new(0.0, 0.0, 6.0), Vec3::ZERO, Vec3::Y);
        let spot = Light::spot(Vec3::new(0.0, 0.0, 4.0), Vec3::NEG_Z, 0.3).unwrap();
        let render = |light: &Light| {
            let lights = [FrameLight {
                light: light.homogeneous(),
                color: [1.0; 3],
                volumes: &[],
                shadow_map: None,
                spot: light.cone().copied(),
                scissor: None,
            }];
            r.render(&Frame {
                width: w,
                height: h,
                view_proj,
                scene_positions: &positions,
                scene_indices: &indices,
                ambient: [0.1; 3],
                lights: &lights,
            })
            .expect("renders")
            .color
        };
        let lit = render(&spot);
        let point = render(&Light::point(Vec3::new(0.0, 0.0, 4.0)).unwrap());
        let centre = (h / 2 * w + w / 2) as usize;
        let corner = (2 * w + 2) as usize;
        let ambient = (0.1 * ALBEDO * 255.0).round() as i32;
        assert!(
            i32::from(lit[centre][0]) > ambient + 50,
            "under the axis: {:?}",
            lit[centre]
        );
        assert_eq!(
            lit[centre], point[centre],
            "inside the cone a spot is its point light"
        );
        assert!(
            (i32::from(lit[corner][0]) - ambient).abs() <= 1,
            "outside: {:?}",
            lit[corner]
        );
        assert!(
            i32::from(point[corner][0]) > ambient + 10,
            "the point light reaches the corner"
        );
    }

    /// The default scene validates clean under spot lights on every
    /// volume path; a narrow spot on the sphere culls the torus and the
    /// tube; a short range culls everything and leaves nothing shadowed.
    #[test]
    fn spot_lights_validate_clean_and_cull_what_they_cannot_reach() {
        let Some(r) = common::renderer() else { return };
        let mut scene = default_scene();
        (scene.width, scene.height) = (192, 144);
        let wide = Light::spot(Vec3::new(0.9, -1.2, 7.0), Vec3::new(0.0, 0.3, -1.0), 0.45).unwrap();
        let narrow = Light::spot(Vec3::new(2.6, 2.4, 6.0), Vec3::NEG_Z, 0.17).unwrap();
        let short = narrow.with_range(3.0).unwrap();
        scene.lights = vec![wide, narrow, short];
        for path in [
            shadow_volume::render::VolumePath::Cpu,
            shadow_volume::render::VolumePath::Gpu,
            shadow_volume::render::VolumePath::Compute,
        ] {
            let options = ValidateOptions {
                path,
                ..ValidateOptions::DEFAULT
            }
            .with_precision(shadow_volume::Precision::Fast);
            let v = validate(r, &scene, &options).expect("validates");
            assert!(v.is_clean(), "{path:?}:\n{v}");
            for l in &v.lights {
                assert!(
                    l.boundary_pixels * 100 < l.pixels * 20,
                    "{path:?}: band {}",
                    l.boundary_pixels
                );
            }
            let methods = |l: usize| -> Vec<Method> {
                v.lights[l].casters.iter().map(|c| c.method).collect()
            };
            assert!(
                methods(0).iter().all(|&m| m != Method::None),
                "the wide spot reaches all"
            );
            assert_eq!(
                methods(1),
                [Method::None, Method::ZPass, Method::None],
                "{path:?}"
            );
            assert!(methods(2).iter().all(|&m| m == Method::None));
            assert!(v.lights[1].shadowed_pixels > 100, "the sphere's shadow");
            assert_eq!(
                v.lights[2].shadowed_pixels, 0,
                "beyond the range nothing is lit or shadowed"
            );
            assert!(v.lights[0].shadowed_pixels < v.lights[0].pixels / 2);
        }
    }
}
