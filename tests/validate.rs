//! The GPU stencil against the CPU truth, per pixel (`shadow_volume::validate`):
//! the default scene with per-caster method choice, forced z-pass with the
//! eye inside a volume, a deliberately cracked volume, single meshes, and
//! (ignored by default) real meshes from `../shared/data`.
//!
//! Without an adapter every GPU test fails with the renderer's message
//! (which names `mesa-vulkan-drivers`) unless `SHADOW_VOLUME_SKIP_GPU=1`.
//! `SHADOW_VOLUME_PNG_DIR=dir` writes each test's images into `dir/<test>`.
#![cfg(feature = "render")]

#[cfg(feature = "obj")]
use std::path::Path;
use std::path::PathBuf;
use std::time::Instant;

use glam::Vec3;
use shadow_volume::render::Renderer;
use shadow_volume::validate::{
    default_scene, scene_for_mesh, validate, Scene, ValidateOptions, Validation,
};
use shadow_volume::Method;
use shadow_volume::{
    mesh::shapes, watertight, Caster, Light, Mesh, Scheme, VolumeBuilder, VolumeOptions,
};

const W: u32 = 320;
const H: u32 = 240;
/// The band's bound at 320 × 240 (4.7 % and 5.1 % for the default scene's
/// two lights with clamped volumes, 4.8 % and 4.9 % whole: a clamped
/// directional volume's sides are quads ending at the plane, whose edges
/// the band keeps clear; the default scene's band is about 1.5 % at
/// 1024 × 768).
const SMALL_BAND: f64 = 0.055;

mod common;
use common::renderer;

fn sized(mut scene: Scene, w: u32, h: u32) -> Scene {
    scene.width = w;
    scene.height = h;
    scene
}

/// Validates, prints a summary, writes the images where asked to.
fn run(r: &Renderer, name: &str, scene: &Scene, options: &ValidateOptions) -> Validation {
    let start = Instant::now();
    let v = validate(r, scene, options).expect("the scene validates");
    println!(
        "{name}: {}×{} in {:.2} s",
        v.width,
        v.height,
        start.elapsed().as_secs_f64()
    );
    // the library's table, as the CLI prints it
    print!("{v}");
    if let Some(dir) = std::env::var_os("SHADOW_VOLUME_PNG_DIR") {
        let dir = PathBuf::from(dir).join(name);
        v.write_images(&dir).expect("images written");
    }
    assert_eq!(v.lights.len(), scene.lights.len());
    assert_eq!(v.stencils.len(), scene.lights.len());
    assert_eq!(v.color.len(), (v.width * v.height) as usize);
    v
}

fn assert_clean(v: &Validation, max_band: f64) {
    assert_clean_but_model(v, max_band, 0);
}

/// [`assert_clean`] with up to `model` pixels per light where the
/// independent count differs from the volumes' (see `truth/model.rs`: it
/// starts from the rounded visible point).
fn assert_clean_but_model(v: &Validation, max_band: f64, model: usize) {
    for (i, l) in v.lights.iter().enumerate() {
        assert!(
            l.model_count_mismatches_outside_band <= model,
            "light {i}: the volumes' count is not the independent count at {} pixels outside the band: {l:#?}",
            l.model_count_mismatches_outside_band
        );
        assert_eq!(
            l.count_mismatches_outside_band, 0,
            "light {i}: stencil ≠ expected count outside the band: {l:#?}"
        );
        assert_eq!(
            l.shadow_mismatches_outside_band, 0,
            "light {i}: stencil disagrees with the shadow truth outside the band: {l:#?}"
        );
        let band = l.boundary_pixels as f64 / l.pixels as f64;
        assert!(
            band < max_band,
            "light {i}: band {:.2}% of the pixels",
            band * 100.0
        );
    }
    assert!(v.is_clean());
}

/// The caster volumes (for `light`) whose winding number at the eye is not
/// 0: those that hold the eye.
fn volumes_holding_the_eye(scene: &Scene, light: Light) -> Vec<String> {
    let mut builder = VolumeBuilder::new();
    scene
        .objects
        .iter()
        .filter(|o| o.casts_shadow)
        .filter(|o| {
            let caster = Caster::new(&o.mesh);
            let v = builder
                .build_buffers(&caster, light, &VolumeOptions::DEFAULT)
                .expect("the volume builds");
            let report = watertight::check_winding(&v.positions, &v.indices, &[scene.eye], 4);
            assert!(report.is_consistent(), "{}: {report:?}", o.name);
            report.windings[0].is_some_and(|w| w != 0)
        })
        .map(|o| o.name.clone())
        .collect()
}

#[test]
fn the_default_scene_validates_with_per_caster_methods() {
    let Some(r) = renderer() else { return };
    // Full size (1024 × 768): the band is a fixed width in pixels, so its
    // share shrinks with the resolution; the 2 % bound is for this size.
    let scene = default_scene();
    let v = run(r, "default", &scene, &ValidateOptions::DEFAULT);
    assert_clean(&v, 0.02);
    for (i, l) in v.lights.iter().enumerate() {
        assert!(l.shadowed_pixels > 0, "light {i} shadows nothing");
        assert_eq!(l.casters.len(), 3);
    }
    // The eye is inside the point light's volume of the torus.
    assert_eq!(
        volumes_holding_the_eye(&scene, scene.lights[0]),
        ["torus"],
        "the default scene's eye should stand in the torus's shadow"
    );
}

/// Every scheme on the default scene, on whichever backend runs the
/// tests (CI runs them on Vulkan and, with `SHADOW_VOLUME_BACKEND=gl`,
/// on GL): the robust scheme's light caps of faces behind the light are
/// drawn in their face's vertex order with the stencil faces swapped, so
/// their depths equal the surface's on every rasteriser (entered as
/// `(a, c, b)` they did not on llvmpipe/GL, nor in a dithered pattern on
/// lavapipe where the eye stands in the torus's shadow).
#[test]
fn the_default_scene_validates_with_every_scheme() {
    let Some(r) = renderer() else { return };
    let scene = sized(default_scene(), 640, 480);
    for scheme in [Scheme::Auto, Scheme::Closed, Scheme::Robust] {
        let v = run(
            r,
            &format!("scheme-{}", scheme.name()),
            &scene,
            &ValidateOptions::DEFAULT.with_scheme(scheme),
        );
        assert_clean(&v, 0.03);
        for l in &v.lights {
            for c in &l.casters {
                // the closed scheme only where it is right
                let closed = c.name != "open cylinder";
                let expected = match scheme {
                    Scheme::Robust => Scheme::Robust,
                    _ if closed => Scheme::Closed,
                    _ => Scheme::Robust,
                };
                assert_eq!(c.scheme, expected, "{} under {scheme:?}", c.name);
            }
        }
    }
}

#[test]
fn forced_zpass_fails_with_the_eye_in_a_volume_and_selection_fixes_it() {
    let Some(r) = renderer() else { return };
    let scene = sized(default_scene(), W, H);
    let zpass = run(
        r,
        "forced-zpass",
        &scene,
        &ValidateOptions::DEFAULT.with_method(Some(Method::ZPass)),
    );
    let l = &zpass.lights[0];
    // The GPU counts z-pass exactly as modelled...
    assert_eq!(l.count_mismatches_outside_band, 0, "{l:#?}");
    // ...and z-pass is wrong: off by the eye's winding number.
    assert!(
        l.shadow_mismatches_outside_band > 100,
        "forced z-pass with the eye in the torus's shadow should be wrong: {l:#?}"
    );
    let auto = run(r, "auto", &scene, &ValidateOptions::DEFAULT);
    assert_clean(&auto, SMALL_BAND);
    let holding = volumes_holding_the_eye(&scene, scene.lights[0]);
    assert!(!holding.is_empty());
    for c in &auto.lights[0].casters {
        if holding.contains(&c.name) {
            assert_eq!(c.method, Method::ZFail, "{} holds the eye", c.name);
        }
    }
    // Selection used z-pass somewhere, or it would prove nothing about it.
    let methods: Vec<Method> = auto
        .lights
        .iter()
        .flat_map(|l| l.casters.iter().map(|c| c.method))
        .collect();
    assert!(methods.contains(&Method::ZPass), "{methods:?}");
}

#[test]
fn forced_zfail_validates_too() {
    let Some(r) = renderer() else { return };
    let scene = sized(default_scene(), W, H);
    let v = run(
        r,
        "forced-zfail",
        &scene,
        &ValidateOptions::DEFAULT.with_method(Some(Method::ZFail)),
    );
    assert_clean(&v, SMALL_BAND);
}

#[test]
#[cfg(feature = "test-hooks")]
fn a_cracked_volume_is_caught_by_the_count() {
    let Some(r) = renderer() else { return };
    let scene = sized(default_scene(), W, H);
    let v = run(
        r,
        "cracked",
        &scene,
        &ValidateOptions::DEFAULT.with_sabotage(true),
    );
    let caught: usize = v
        .lights
        .iter()
        .map(|l| l.count_mismatches_outside_band)
        .sum();
    assert!(
        caught > 0,
        "a missing side quad went unnoticed: {:#?}",
        v.lights
    );
    for (i, l) in v.lights.iter().enumerate() {
        assert!(
            l.count_mismatches_outside_band > 0,
            "light {i}: the crack is not visible in the count: {l:#?}"
        );
    }
}

#[test]
fn a_single_closed_mesh_validates() {
    let Some(r) = renderer() else { return };
    let scene = sized(
        scene_for_mesh(
            shapes::icosphere(Vec3::new(0.0, 0.0, 1.0), 1.0, 3),
            "icosphere",
        ),
        W,
        H,
    );
    let v = run(r, "icosphere", &scene, &ValidateOptions::DEFAULT);
    assert_clean(&v, 0.02);
    assert!(v.lights[0].shadowed_pixels > 0);
}

/// A tube with open ends, the camera looking into it from above: its inner
/// wall is made of back faces, culled, so the camera sees the ground
/// *through* the far wall.
fn tube_scene() -> Scene {
    let tube = shapes::open_cylinder(Vec3::ZERO, 1.0, 0.2, 2.2, 32, 4);
    sized(scene_for_mesh(tube, "open cylinder"), W, H)
}

#[test]
fn a_single_open_mesh_validates_with_zfail() {
    let Some(r) = renderer() else { return };
    let scene = tube_scene();
    let v = run(
        r,
        "open-cylinder-zfail",
        &scene,
        &ValidateOptions::DEFAULT.with_method(Some(Method::ZFail)),
    );
    assert_clean(&v, 0.03);
    assert!(v.lights[0].shadowed_pixels > 0);
}

/// Found by this validation: z-pass counts only the side quads in front of
/// the visible surface, which is right only when the view ray crosses no
/// caster surface before it. Through the culled inner wall of a tube seen
/// from above it does (the wall's light cap is a boundary z-pass does not
/// draw), so the selection now gives open casters z-fail. Forced z-pass
/// must still show the error.
#[test]
fn a_single_open_mesh_validates_with_auto_methods() {
    let Some(r) = renderer() else { return };
    let scene = tube_scene();
    let v = run(r, "open-cylinder", &scene, &ValidateOptions::DEFAULT);
    assert_clean(&v, 0.03);
    assert!(v
        .lights
        .iter()
        .all(|l| l.casters.iter().all(|c| c.method != Method::ZPass)));
    let forced = run(
        r,
        "open-cylinder",
        &scene,
        &ValidateOptions::DEFAULT.with_method(Some(Method::ZPass)),
    );
    assert!(
        forced
            .lights
            .iter()
            .map(|l| l.shadow_mismatches_outside_band)
            .sum::<usize>()
            > 0,
        "z-pass through the culled wall must be wrong"
    );
}

#[test]
fn a_bent_open_sheet_validates() {
    let Some(r) = renderer() else { return };
    // A grid bent into a half pipe, both sides visible from the camera.
    let g = shapes::grid(Vec3::ZERO, Vec3::X, Vec3::Y, 24, 8);
    let bent: Vec<Vec3> = g
        .positions()
        .iter()
        .map(|p| {
            let a = (p.x - 0.5) * 2.6;
            Vec3::new(1.5 * a.sin(), 3.0 * p.y - 1.5, 1.0 + 1.5 * (1.0 - a.cos()))
        })
        .collect();
    let sheet = Mesh::new(bent, g.triangles().to_vec()).expect("a valid mesh");
    let scene = sized(scene_for_mesh(sheet, "half pipe"), W, H);
    let v = run(r, "half-pipe", &scene, &ValidateOptions::DEFAULT);
    assert_clean(&v, 0.03);
    assert!(v.lights[0].shadowed_pixels > 0);
}

#[cfg(feature = "obj")]
fn shared_data() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    assert!(
        dir.is_dir(),
        "{} is missing: the real-mesh tests need the shared data folder",
        dir.display()
    );
    dir
}

/// Loads an OBJ (y up, as these files are) and turns it z up: (x, y, z) →
/// (x, −z, y), exact in `f32`.
#[cfg(feature = "obj")]
fn load_z_up(path: &Path) -> Mesh {
    let loaded = shadow_volume::io::load::load_file(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let (positions, triangles) = loaded.mesh.into_parts();
    let turned = positions
        .iter()
        .map(|p| Vec3::new(p.x, -p.z, p.y))
        .collect();
    Mesh::new(turned, triangles).expect("a valid mesh")
}

/// A mesh's scene with two more lights: a low point light at the side and
/// a directional one.
#[cfg(feature = "obj")]
fn three_lights(mut scene: Scene) -> Scene {
    let mesh = &scene.objects[1].mesh;
    let (lo, hi) = mesh.bounds().expect("a non-empty mesh");
    let (c, r) = ((lo + hi) * 0.5, (hi - lo).length() * 0.5);
    scene
        .lights
        .push(Light::point(c + Vec3::new(-2.5, -0.8, 1.2) * r).expect("a light"));
    scene
        .lights
        .push(Light::directional(Vec3::new(0.5, 0.3, 1.0)).expect("a light"));
    scene
}

#[cfg(feature = "obj")]
#[test]
#[ignore = "needs ../shared/data: run with cargo test --release -- --ignored"]
fn the_bunny_validates() {
    let Some(r) = renderer() else { return };
    let mesh = load_z_up(&shared_data().join("GeometryCollective__fieldgen/data/bunny.obj"));
    assert!(Caster::new(&mesh).report().closed, "the bunny is closed");
    let scene = three_lights(scene_for_mesh(mesh, "bunny"));
    let v = run(r, "bunny", &scene, &ValidateOptions::DEFAULT);
    // the low side light's long shadow over the bunny's bumps: about 2 %
    assert_clean(&v, 0.03);
    assert!(v.lights.iter().all(|l| l.shadowed_pixels > 0));
}

#[cfg(feature = "obj")]
#[test]
#[ignore = "needs ../shared/data: run with cargo test --release -- --ignored"]
fn open_real_meshes_validate() {
    let Some(r) = renderer() else { return };
    let data = shared_data();
    for (name, path) in [
        (
            "cat head",
            "nmwsharp__geometry-central/test/assets/cat_head.obj",
        ),
        (
            "alligator",
            "alecjacobson__common-3d-test-models/data/alligator.obj",
        ),
        ("face", "libigl__libigl-tutorial-data/face.obj"),
    ] {
        let mesh = load_z_up(&data.join(path));
        assert!(!Caster::new(&mesh).report().closed, "{name} is open");
        let scene = three_lights(scene_for_mesh(mesh, name));
        let v = run(
            r,
            &name.replace(' ', "-"),
            &scene,
            &ValidateOptions::DEFAULT,
        );
        // face.obj: 1 pixel of 786,432 for two of its lights, a crossing
        // the rounded point moves across an edge
        assert_clean_but_model(&v, 0.03, 1);
        assert!(v.lights.iter().any(|l| l.shadowed_pixels > 0), "{name}");
    }
}

#[test]
fn soft_shadows_by_accumulation_match_the_cpu_visibility() {
    let Some(r) = renderer() else { return };
    let mut scene = default_scene();
    scene.width = 240;
    scene.height = 180;
    let soft = shadow_volume::validate::validate_soft(r, &scene, &ValidateOptions::DEFAULT, 8, 0.5)
        .expect("soft validation");
    assert_eq!(soft.samples, 8);
    assert_eq!(soft.hard.lights.len(), 8);
    assert!(
        soft.penumbra_pixels > 100,
        "a spherical light must make a penumbra: {}",
        soft.penumbra_pixels
    );
    assert_eq!(
        soft.max_error_outside_band, 0.0,
        "outside the band every sample agrees"
    );
    assert!(soft.mean_error < 0.01, "mean error {}", soft.mean_error);
    // a point light (radius 0) has no penumbra
    let hard = shadow_volume::validate::validate_soft(r, &scene, &ValidateOptions::DEFAULT, 2, 0.0)
        .unwrap();
    assert_eq!(hard.penumbra_pixels, 0);
}

/// The shadow-mapping baseline against the same shadow truth: at 256² it
/// misses outside the band (acne, peter-panning, aliasing), at 2048² less,
/// while the volumes in the same run stay exact outside the band.
#[test]
fn shadow_maps_miss_where_volumes_do_not() {
    let Some(r) = renderer() else { return };
    let scene = sized(default_scene(), W, H);
    let mut outside = Vec::new();
    for size in [256u32, 2048] {
        let options = ValidateOptions::DEFAULT.with_shadow_map(Some(size));
        let v = run(r, &format!("shadow_map_{size}"), &scene, &options);
        assert_clean(&v, SMALL_BAND);
        assert_eq!(v.shadow_map.map(|p| p.size), Some(size));
        assert_eq!(v.shadow_map_maps.len(), scene.lights.len());
        let per_light: Vec<usize> = v
            .lights
            .iter()
            .map(|l| {
                let all = l.shadow_map_mismatches.expect("shadow map counted");
                let out = l.shadow_map_mismatches_outside_band.expect("counted");
                assert!(out <= all);
                out
            })
            .collect();
        println!("shadow map {size}²: mismatches outside the band per light {per_light:?}");
        outside.push(per_light.iter().sum::<usize>());
    }
    assert!(
        outside[0] > 0,
        "a 256² shadow map matched exactly: {outside:?}"
    );
    assert!(
        outside[1] < outside[0],
        "2048² is not better than 256²: {outside:?}"
    );
}

/// Every cull mode validates clean on the default scene, an open mesh and
/// a spot light with a range; whole volumes draw the fill they cost,
/// clamped ones less (at most 0.8 of it on the default scene, 0.74 and
/// 0.81 measured for its two lights), and a spot light's scissor keeps
/// its volumes inside the rectangle its range reaches.
#[test]
fn every_cull_mode_validates_and_clamping_saves_fill() {
    use shadow_volume::Cull;
    let Some(r) = renderer() else { return };
    let default = sized(default_scene(), W, H);
    let mut open = sized(
        scene_for_mesh(
            shapes::open_cylinder(Vec3::ZERO, 0.8, 0.0, 1.6, 24, 4),
            "tube",
        ),
        W,
        H,
    );
    open.lights
        .push(Light::directional(Vec3::new(0.4, -0.3, 1.0)).unwrap());
    let mut spot = sized(default_scene(), W, H);
    spot.lights = vec![
        // over the sphere, in front of the eye: its range's box projects
        // to the top right of the image
        Light::spot(Vec3::new(2.2, 3.6, 3.2), Vec3::new(0.2, -0.6, -1.0), 0.5)
            .unwrap()
            .with_range(2.5)
            .unwrap(),
    ];
    for (name, scene) in [("default", &default), ("open", &open), ("spot", &spot)] {
        let mut bands = Vec::new();
        for cull in [Cull::None, Cull::Scissor, Cull::Clamp] {
            let v = run(
                r,
                &format!("cull-{name}-{}", cull.name()),
                scene,
                &ValidateOptions::DEFAULT.with_cull(cull),
            );
            assert_clean(&v, SMALL_BAND);
            bands.push(
                v.lights
                    .iter()
                    .map(|l| l.boundary_pixels)
                    .collect::<Vec<_>>(),
            );
            for l in &v.lights {
                let f = l.volume_fragments;
                assert_eq!(f.cull, cull);
                assert!(f.none > 0, "{name}: no fill at all");
                match cull {
                    Cull::None => assert_eq!(f.drawn, f.none),
                    Cull::Scissor if l.spot.is_some() => {
                        assert!(f.drawn < f.none, "{name}: the scissor saved nothing: {f:?}")
                    }
                    Cull::Scissor => assert_eq!(f.drawn, f.none, "{name}: no rectangle to cut"),
                    Cull::Clamp => {
                        assert!(f.drawn < f.none, "{name}: clamping saved nothing: {f:?}")
                    }
                }
            }
            if name == "default" && cull == Cull::Clamp {
                let (none, drawn) = v.lights.iter().fold((0, 0), |(n, d), l| {
                    (n + l.volume_fragments.none, d + l.volume_fragments.drawn)
                });
                assert!(drawn as f64 <= 0.8 * none as f64, "{drawn} of {none}");
            }
        }
        // a clamped volume's band stays within 5 % of the whole one's
        for (l, (&whole, &clamped)) in bands[0].iter().zip(&bands[2]).enumerate() {
            assert!(
                clamped as f64 <= 1.05 * whole as f64,
                "{name} light {l}: band {clamped} clamped against {whole} whole"
            );
        }
    }
}
