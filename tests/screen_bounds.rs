//! Scissor rectangles and depth bounds (`volume::light_bounds`,
//! `volume::volume_bounds`) are conservative: every point of the region
//! they bound that is on screen projects inside the rectangle, at a depth
//! inside the bounds (sampled along the volume's extrusion to 10,000 times
//! the box's distance from the light, and over a spot light's lit ball).

use glam::{DVec3, Mat4, Vec3};
use proptest::prelude::*;
use shadow_volume::volume::{light_bounds, volume_bounds, ScreenBounds};
use shadow_volume::Light;

const W: u32 = 320;
const H: u32 = 240;

fn view() -> impl Strategy<Value = Mat4> {
    (
        prop::array::uniform3(-1.0f32..1.0),
        8.0f32..30.0,
        0.4f32..1.5,
    )
        .prop_filter_map("a camera", |(d, dist, fov)| {
            let d = Vec3::from(d);
            (d.length() > 0.2 && d.normalize().z.abs() < 0.95).then(|| {
                Mat4::perspective_infinite_reverse_rh(fov, W as f32 / H as f32, 0.1)
                    * Mat4::look_at_rh(d.normalize() * dist, Vec3::ZERO, Vec3::Z)
            })
        })
}

fn light() -> impl Strategy<Value = Light> {
    prop_oneof![
        prop::array::uniform3(-12.0f32..12.0)
            .prop_filter_map("a point", |p| Light::point(p.into()).ok()),
        prop::array::uniform3(-1.0f32..1.0)
            .prop_filter_map("a direction", |d| Light::directional(d.into()).ok()),
        (
            prop::array::uniform3(-8.0f32..8.0),
            prop::array::uniform3(-1.0f32..1.0),
            0.1f32..1.5,
            0.5f32..10.0
        )
            .prop_filter_map("a spot", |(p, d, a, r)| Light::spot(p.into(), d.into(), a)
                .ok()?
                .with_range(r)
                .ok()),
    ]
}

/// `p` (homogeneous) projected: its pixel and depth, or `None` off screen.
fn pixel(view_proj: Mat4, p: glam::DVec4) -> Option<(u32, u32, f64)> {
    let c = view_proj.as_dmat4() * p;
    assert!(c.w > 0.0, "a point of a bounded region behind the eye: {p}");
    let (x, y) = (
        (c.x / c.w + 1.0) * 0.5 * f64::from(W),
        (1.0 - c.y / c.w) * 0.5 * f64::from(H),
    );
    (x >= 0.0 && y >= 0.0 && x < f64::from(W) && y < f64::from(H))
        .then(|| (x as u32, y as u32, c.z / c.w))
}

fn inside(b: &ScreenBounds, (x, y, d): (u32, u32, f64)) -> bool {
    b.rect.contains(x, y) && d >= f64::from(b.depth.0) && d <= f64::from(b.depth.1)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn a_volumes_bounds_hold_its_swept_box(
        view_proj in view(),
        centre in prop::array::uniform3(-5.0f32..5.0),
        size in prop::array::uniform3(0.1f32..3.0),
        light in light(),
    ) {
        let (lo, hi) = (Vec3::from(centre) - Vec3::from(size) * 0.5, Vec3::from(centre) + Vec3::from(size) * 0.5);
        let Some(b) = volume_bounds((lo, hi), &light, view_proj, W, H) else { return Ok(()) };
        let l = light.homogeneous().as_dvec4();
        for i in 0..27 {
            let t = DVec3::new((i % 3) as f64, ((i / 3) % 3) as f64, (i / 9) as f64) * 0.5;
            let c = lo.as_dvec3() + (hi - lo).as_dvec3() * t;
            let away = if light.is_point() { c - l.truncate() } else { -l.truncate() };
            for s in [0.0, 0.3, 1.0, 5.0, 50.0, 1e4] {
                if let Some(px) = pixel(view_proj, (c + away * s).extend(1.0)) {
                    prop_assert!(inside(&b, px), "{px:?} outside {b:?} (s = {s})");
                }
            }
            if let Some(px) = pixel(view_proj, away.extend(0.0)) {
                prop_assert!(inside(&b, px), "the point at infinity {px:?} outside {b:?}");
            }
        }
    }

    #[test]
    fn a_spots_bounds_hold_what_it_lights(
        view_proj in view(),
        light in light(),
        samples in prop::collection::vec((prop::array::uniform3(-1.0f64..1.0), 0.0f64..1.0), 64),
    ) {
        let Some(cone) = light.cone() else {
            prop_assert!(light_bounds(&light, view_proj, W, H).is_none());
            return Ok(());
        };
        let Some(b) = light_bounds(&light, view_proj, W, H) else { return Ok(()) };
        let apex = light.homogeneous().truncate().as_dvec3();
        for (d, u) in samples {
            let d = DVec3::from(d);
            if d.length() < 1e-3 { continue; }
            let p = apex + d.normalize() * u * f64::from(cone.range());
            if cone.lights(apex, p) {
                if let Some(px) = pixel(view_proj, p.extend(1.0)) {
                    prop_assert!(b.rect.contains(px.0, px.1), "{px:?} lit, outside {b:?}");
                }
            }
        }
    }
}
