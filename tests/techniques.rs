//! Every shadow technique against the same CPU truth
//! (`shadow_volume::validate::techniques`): each test would fail if its
//! technique were broken — shadow maps converge with resolution, bias
//! removes acne, projective textures are exact on receivers apart from
//! the occluders and miss self-shadowing by construction, id maps have no
//! acne, jittered soft shadows converge with N, volumes stay exact.
//!
//! Small images (CI: 2 cores, lavapipe; also run on GL with
//! `SHADOW_VOLUME_BACKEND=gl`). Without an adapter they fail unless
//! `SHADOW_VOLUME_SKIP_GPU=1`.
#![cfg(feature = "render")]

use glam::Vec3;
use shadow_volume::render::Renderer;
use shadow_volume::validate::{default_scene, scene_for_mesh, Scene};
use shadow_volume::validate::{Technique, TechniqueResult};
use shadow_volume::validate::{TechniqueOptions, TechniqueRunner};
use shadow_volume::{mesh::shapes, watertight, Caster, VolumeBuilder, VolumeOptions};

mod common;
use common::renderer;

const W: u32 = 160;
const H: u32 = 120;

fn sized(mut scene: Scene) -> Scene {
    scene.width = W;
    scene.height = H;
    scene
}

const OPTIONS: TechniqueOptions = TechniqueOptions {
    repeats: 1,
    soft_radius: None,
    reference_samples: 64,
};

fn measure(runner: &mut TechniqueRunner<'_>, text: &str) -> TechniqueResult {
    let t = Technique::parse(text).expect("a technique");
    let r = runner.run(t).unwrap_or_else(|e| panic!("{text}: {e}"));
    print!("{r}");
    assert_eq!(r.technique, t);
    assert!(r.pixels > 0 && r.mismatched_outside_band <= r.mismatched_pixels);
    assert!(r.ms_per_frame > 0.0 && r.ms_per_frame.is_finite());
    r
}

/// Every caster's volume for every light of `scene` is watertight (the one
/// checker), as the volume techniques build them.
fn volumes_are_watertight(scene: &Scene) {
    let mut builder = VolumeBuilder::new();
    for o in scene.objects.iter().filter(|o| o.casts_shadow) {
        let caster = Caster::new(&o.mesh);
        for &light in &scene.lights {
            let v = builder
                .build_buffers(&caster, light, &VolumeOptions::DEFAULT)
                .expect("the volume builds");
            let report = watertight::check_winding(&v.positions, &v.indices, &[scene.eye], 4);
            assert!(report.is_consistent(), "{}: {report:?}", o.name);
        }
    }
}

fn runner<'a>(r: &'a Renderer, scene: &Scene) -> TechniqueRunner<'a> {
    TechniqueRunner::new(r, scene, OPTIONS).expect("the scene prepares")
}

#[test]
fn volumes_are_exact_and_shadow_maps_converge_with_resolution() {
    let Some(r) = renderer() else { return };
    let scene = sized(default_scene());
    volumes_are_watertight(&scene);
    let mut run = runner(r, &scene);
    for setting in ["exact-closed", "exact-robust", "f64-robust"] {
        let v = measure(&mut run, &format!("volumes:{setting}"));
        assert_eq!(v.mismatched_outside_band, 0, "{setting}: {v:?}");
        assert!(v.ms_volumes > 0.0);
    }
    let coarse = measure(&mut run, "shadow-map:128");
    let fine = measure(&mut run, "shadow-map:2048");
    assert!(coarse.mismatched_outside_band > 0, "{coarse:?}");
    assert!(
        fine.mismatched_outside_band < coarse.mismatched_outside_band,
        "2048² is not better than 128²: {fine:?} vs {coarse:?}"
    );
}

#[test]
fn slope_scaled_bias_removes_acne() {
    let Some(r) = renderer() else { return };
    let mut run = runner(r, &sized(default_scene()));
    let acne = measure(&mut run, "shadow-map:1024-nobias");
    let biased = measure(&mut run, "shadow-map:1024");
    // without bias, lit surfaces shadow themselves in stripes
    assert!(
        acne.mismatched_outside_band > 5 * biased.mismatched_outside_band.max(20),
        "no acne without bias? {acne:?} vs {biased:?}"
    );
}

#[test]
fn projective_textures_are_exact_on_receivers_and_miss_self_shadowing() {
    let Some(r) = renderer() else { return };
    let scene = sized(default_scene());
    let mut run = runner(r, &scene);
    let p = measure(&mut run, "projective:2048");
    let receivers = p.receiver_mismatches_outside_band.expect("a light map");
    // the ground is apart from every occluder: right up to aliasing at the
    // shadow's edge (one map texel is far smaller than a pixel here)
    assert!(
        receivers * 1000 <= p.pixels,
        "{receivers} mismatches on the ground: {p:?}"
    );
    // the casters' own shadows (attached, and on one another) are missed
    assert!(
        p.mismatched_outside_band - receivers > 100,
        "self-shadowing was not missed? {p:?}"
    );
}

#[test]
fn id_maps_have_no_acne_on_a_single_object_scene() {
    let Some(r) = renderer() else { return };
    let scene = sized(scene_for_mesh(
        shapes::icosphere(Vec3::new(0.0, 0.0, 1.0), 0.8, 3),
        "sphere",
    ));
    volumes_are_watertight(&scene);
    let mut run = runner(r, &scene);
    let ids = measure(&mut run, "id-map:1024");
    let depth = measure(&mut run, "shadow-map:1024-nobias");
    let volumes = measure(&mut run, "volumes:exact-auto");
    assert_eq!(volumes.mismatched_outside_band, 0, "{volumes:?}");
    // a convex caster does not shadow itself: the id map is right up to
    // aliasing at the shadow's edge
    assert!(
        ids.mismatched_outside_band * 200 <= ids.pixels,
        "id map: {ids:?}"
    );
    assert!(
        depth.mismatched_outside_band > 10 * ids.mismatched_outside_band.max(5),
        "the unbiased depth map has no acne here? {depth:?} vs {ids:?}"
    );
}

#[test]
fn jittered_soft_shadows_converge_with_samples() {
    let Some(r) = renderer() else { return };
    let mut scene = sized(default_scene());
    scene.width = 128;
    scene.height = 96;
    volumes_are_watertight(&scene);
    let mut run = runner(r, &scene);
    let errors: Vec<f64> = [1, 4, 32]
        .iter()
        .map(|n| {
            let j = measure(&mut run, &format!("jitter:{n}"));
            assert_eq!(j.reference_samples, Some(64));
            j.lit_fraction_error.expect("a soft technique")
        })
        .collect();
    assert!(
        errors[0] > errors[1] && errors[1] > errors[2],
        "the lit-fraction error does not fall with N: {errors:?}"
    );
    assert!(errors[2] < 0.02, "32 samples: {errors:?}");
    let pcf = measure(&mut run, "pcf:1024-2");
    let e = pcf.lit_fraction_error.expect("a soft technique");
    assert!(
        e > 0.0 && e < errors[0],
        "pcf {e} vs one hard sample {errors:?}"
    );
}

#[test]
fn technique_names_round_trip_and_bad_ones_are_refused() {
    for t in Technique::chart() {
        assert_eq!(Technique::parse(&t.to_string()), Ok(t));
    }
    for bad in [
        "shadow-map:0",
        "shadow-map:abc",
        "volumes:exact",
        "jitter:5000",
        "pcf:2048-99",
        "nothing",
    ] {
        assert!(Technique::parse(bad).is_err(), "{bad}");
    }
    assert!(Technique::list().contains("projective"));
}

/// `validate --technique`: `list` names them, a bad name is a usage error
/// (exit 2), and the JSON gains a `techniques` array (existing keys kept).
#[cfg(feature = "cli")]
#[test]
fn validate_technique_on_the_command_line() {
    use std::process::Command;
    let bin = || Command::new(env!("CARGO_BIN_EXE_shadow-volume"));
    let list = bin()
        .args(["validate", "--technique", "list"])
        .output()
        .unwrap();
    assert!(list.status.success());
    let text = String::from_utf8_lossy(&list.stdout);
    for name in [
        "volumes",
        "shadow-map",
        "projective",
        "id-map",
        "jitter",
        "pcf",
        "all",
    ] {
        assert!(text.contains(name), "{name} missing from {text}");
    }
    let bad = bin()
        .args(["validate", "--technique", "ray-tracing"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    if renderer().is_none() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("shadow-volume-techniques-{}", std::process::id()));
    let out = bin()
        .args(["validate", "--size", "96x72", "--quiet", "--json", "--out"])
        .arg(&dir)
        .args([
            "--technique",
            "id-map:256",
            "--technique",
            "shadow-map:256-nobias",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(v["passed"], true);
    assert!(v["lights"].is_array());
    let t = v["techniques"].as_array().expect("a techniques array");
    assert_eq!(t.len(), 2);
    assert_eq!(t[0]["technique"], "id-map");
    assert_eq!(t[1]["setting"], "256-nobias");
    for r in t {
        for key in [
            "ms_per_frame",
            "pixels",
            "mismatched_pixels",
            "mismatched_outside_band",
        ] {
            assert!(r[key].is_number(), "{key} in {r}");
        }
    }
    // acne: the unbiased map is far worse than the id map
    assert!(t[1]["mismatched_outside_band"].as_u64() > t[0]["mismatched_outside_band"].as_u64());
}

/// The Stanford bunny from `../shared/data`: biased shadow maps converge
/// with resolution, projective textures and id maps converge on the ground
/// but keep missing the bunny's shadows on itself, volumes stay exact.
#[cfg(feature = "obj")]
#[test]
#[ignore = "needs ../shared/data: run with cargo test --release -- --ignored"]
fn the_bunny_ranks_the_techniques() {
    let Some(r) = renderer() else { return };
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/GeometryCollective__fieldgen/data/bunny.obj");
    let loaded = shadow_volume::io::load::load_file(&path).expect("the bunny loads");
    let (positions, triangles) = loaded.mesh.into_parts();
    let turned = positions
        .iter()
        .map(|p| Vec3::new(p.x, -p.z, p.y))
        .collect();
    let mesh = shadow_volume::Mesh::new(turned, triangles).expect("a valid mesh");
    let scene = sized(scene_for_mesh(mesh, "bunny"));
    volumes_are_watertight(&scene);
    let mut run = runner(r, &scene);
    assert_eq!(
        measure(&mut run, "volumes:exact-closed").mismatched_outside_band,
        0
    );
    let coarse = measure(&mut run, "shadow-map:256");
    let fine = measure(&mut run, "shadow-map:4096");
    assert!(fine.mismatched_outside_band * 2 < coarse.mismatched_outside_band);
    for name in ["projective", "id-map"] {
        let t = measure(&mut run, &format!("{name}:4096"));
        let receivers = t.receiver_mismatches_outside_band.expect("a light map");
        assert!(receivers * 500 <= t.pixels, "{t:?}");
        // the bunny shadows itself (ears, legs): neither sees it
        assert!(t.mismatched_outside_band > receivers + 20, "{t:?}");
    }
}
