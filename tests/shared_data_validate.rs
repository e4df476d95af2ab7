//! Every mesh in `../shared/data` that loads, validated per pixel *as it
//! is* — no repair — on the renderer against the CPU truth (ignored by
//! default: `cargo test --test shared_data_validate -- --ignored
//! --nocapture`). A user's own open, non-manifold or broken mesh must
//! validate as well as a clean one: that is what the robust scheme is for.
//!
//! Asserted per mesh, at 256×192 (the CLI's default size is 1024×768; the
//! figures at that size are in docs/accuracy.md, "Shared meshes"): no
//! count or shadow mismatch outside the boundary band, at most
//! [`MAX_MODEL`] pixels where the independent count differs from the
//! volumes',
//! and at most [`MAX_WRONG`] of the pixels wrong in all, band included — so
//! the band cannot hide a face shaded wrong. Each scene has its point light
//! and a spot light from the same place, 20° wide, aimed at the mesh. The meshes that are known to
//! miss are listed in [`KNOWN`] with a budget, and an entry fails once it
//! is within the bounds, so the list can only shrink.

#![cfg(all(feature = "obj", feature = "gltf", feature = "render"))]

use std::path::Path;

use shadow_volume::io::load::load_file;
use shadow_volume::validate::{
    scene_for_mesh, validate, ValidateError, ValidateOptions, Validation,
};
use shadow_volume::TopologyReport;

mod common;
use common::renderer;

/// The most of a scene's pixels (over its lights) that may be wrong, band
/// included.
const MAX_WRONG: f64 = 0.0005;

/// Meshes that miss the bounds, with why and their budget: the most
/// pixels wrong (fraction, band included) and outside the band (count +
/// shadow, over the lights) they may have at 256×192.
/// The budgets are about 1.5× what was measured (2026-12-18, lavapipe).
const KNOWN: &[(&str, &str, f64, usize)] = &[(
    "assimp__assimp/test/models/OBJ/WusonOBJ.obj",
    CAP_TIE,
    0.0008,
    0,
)];

/// Why WusonOBJ misses: its two mirrored halves leave a slit 1.5e-5 wide
/// at the symmetry plane (2.5e-6 of the eye's distance), and the far
/// half's face is a light cap closer to the visible face than the cap
/// depth bias (`volume::CAP_BIAS_SLOPE`), so the count puts it
/// behind; the shadow ray and the independent count say shadowed. 27
/// pixels on one line, all in the band.
const CAP_TIE: &str = "a cap within the depth bias of the surface, not in its plane";

/// Pixels per mesh where the independent count may differ from the
/// volumes' outside the band (`truth/model.rs`: the rounded visible point
/// can move a crossing across an edge).
const MAX_MODEL: usize = 2;

/// Pixels wrong in all (the larger of count and shadow mismatches, band
/// included) and mismatches outside the band (count and shadow), summed
/// over the lights; and the pixels compared.
fn tally(v: &Validation) -> (usize, usize, usize) {
    let wrong = v
        .lights
        .iter()
        .map(|l| l.count_mismatches.max(l.shadow_mismatches))
        .sum();
    let outside = v.mismatches_outside_band();
    let pixels = v.lights.iter().map(|l| l.pixels).sum();
    (wrong, outside, pixels)
}

#[test]
#[ignore = "needs ../shared/data: cargo test --test shared_data_validate -- --ignored"]
fn every_loadable_shared_mesh_validates_as_it_is() {
    let Some(r) = renderer() else { return };
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    assert!(
        dir.join("SOURCES.md").is_file(),
        "{} is missing",
        dir.display()
    );
    let (mut validated, mut failures, mut known, mut unviewable) = (0, Vec::new(), 0, 0);
    for path in common::mesh_files(&dir) {
        let name = path
            .strip_prefix(&dir)
            .unwrap_or(&path)
            .display()
            .to_string();
        let Ok(scene) = load_file(&path) else {
            continue;
        };
        let t = TopologyReport::of(&scene.mesh);
        if t.faces == t.degenerate_faces + t.duplicate_faces {
            continue; // nothing to cast: the CLI rejects it too
        }
        let extent = scene
            .mesh
            .bounds()
            .map_or(0.0, |(lo, hi)| (hi - lo).abs().max_element());
        let centre = scene.mesh.bounds().map(|(lo, hi)| (lo + hi) * 0.5);
        let mut s = scene_for_mesh(scene.mesh, &name);
        (s.width, s.height) = (256, 192);
        // and a spot light from the point light's place at the mesh's
        // centre, 20° wide: its cone's edge crosses the mesh and the ground
        if let (Some(c), Some(point)) = (centre, s.lights.first().copied()) {
            let at = point.homogeneous().truncate();
            if let Ok(spot) = shadow_volume::Light::spot(at, c - at, 20f32.to_radians()) {
                s.lights.push(spot);
            }
        }
        let v = match validate(r, &s, &ValidateOptions::DEFAULT) {
            Ok(v) => v,
            // a mesh spanning most of the f32 range has no f32 camera:
            // refused with a clear error, which is right
            Err(ValidateError::Camera(e)) if extent > 1e30 => {
                println!("{name}: no f32 view of a mesh {extent:e} across: {e}");
                unviewable += 1;
                continue;
            }
            Err(e) => {
                failures.push(format!("{name}: {e}"));
                continue;
            }
        };
        validated += 1;
        let (wrong, outside, pixels) = tally(&v);
        let model: usize = v
            .lights
            .iter()
            .map(|l| l.model_count_mismatches_outside_band)
            .sum();
        if model > MAX_MODEL {
            failures.push(format!(
                "{name}: the independent count differs at {model} pixels:\n{v}"
            ));
        }
        let fraction = wrong as f64 / pixels.max(1) as f64;
        let within = outside == 0 && fraction <= MAX_WRONG;
        println!(
            "{name}: {:.4} % wrong, {outside} outside the band{}",
            100.0 * fraction,
            if within { "" } else { "  <-" }
        );
        match KNOWN.iter().find(|k| k.0 == name) {
            Some(&(_, why, budget, budget_outside)) => {
                known += 1;
                if within {
                    failures.push(format!("{name} is within the bounds now: drop it from KNOWN ({why})"));
                } else if fraction > budget || outside > budget_outside {
                    failures.push(format!(
                        "{name}: {:.4} % wrong and {outside} outside the band, over its budget of {:.4} % and {budget_outside} ({why})",
                        100.0 * fraction,
                        100.0 * budget
                    ));
                }
            }
            None if !within => failures.push(format!(
                "{name}: {:.4} % of the pixels wrong (at most {:.2} %), {outside} mismatches outside the band:\n{v}",
                100.0 * fraction,
                100.0 * MAX_WRONG
            )),
            None => {}
        }
    }
    println!(
        "{validated} meshes validated, {known} of them known to miss; {unviewable} too large for an f32 view"
    );
    assert!(
        unviewable <= 1,
        "{unviewable} meshes refused for their size"
    );
    assert!(validated > 200, "only {validated} meshes validated");
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
