//! Every mesh in `../shared/data` through load → repair → volume →
//! verify → validate (ignored by default: `cargo test --test
//! shared_data_repair -- --ignored --nocapture`).
//!
//! Each `.obj`/`.gltf`/`.glb` either loads or fails with a one-line error;
//! one that loads without a triangle to cast is rejected the way the CLI
//! rejects it. Each loaded mesh is repaired (exact weld); the repaired
//! mesh's volume for a point light must verify (closedness and winding),
//! and its scene must validate on the GPU (a small image) without a
//! mismatch outside the band. The tally printed at the end is the one in
//! `docs/robustness.md`.

#![cfg(all(feature = "obj", feature = "gltf", feature = "render"))]

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use glam::Vec3;
use shadow_volume::io::load::load_file;
use shadow_volume::repair::{repair, RepairOptions};
use shadow_volume::validate::{scene_for_mesh, validate, ValidateOptions};
use shadow_volume::watertight::{check_closed, check_winding};
use shadow_volume::{Caster, Light, TopologyReport, VolumeBuilder, VolumeOptions};

mod common;
use common::renderer;

/// Meshes above this many triangles are verified but not rendered (the
/// CPU truth at this size dominates CI time); none of the collection's
/// meshes is that large today.
const RENDER_LIMIT: usize = 400_000;

/// Meshes whose scene has mismatches outside the band on main already,
/// before any repair (closed meshes the repair leaves as they are, drawn
/// with the closed scheme and z-pass): validator or method-choice
/// findings of their own, listed in docs/robustness.md, not repair
/// failures. Their volumes still verify. Each has a budget — the most
/// count + shadow mismatches outside the band it may have at 128×96 — and
/// fails once it is clean, so the list can only shrink. Empty today:
/// `rounding.glb`, `issue-295-trianguation-failure.obj` and
/// `scallopFacets.glb`, once listed, validate clean.
const KNOWN_MISMATCHES: &[(&str, &str, usize)] = &[];

#[test]
#[ignore = "needs ../shared/data: cargo test --test shared_data_repair -- --ignored"]
fn every_shared_mesh_loads_or_fails_and_repairs_to_a_verified_volume() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    assert!(
        dir.join("SOURCES.md").is_file(),
        "{} is missing",
        dir.display()
    );
    let all = common::mesh_files(&dir);
    assert!(all.len() > 300, "only {} mesh files", all.len());
    let r = renderer();
    let start = Instant::now();
    let mut rejected: BTreeMap<String, usize> = BTreeMap::new();
    let (mut loaded, mut closed_before, mut closed_after, mut outward_after) = (0, 0, 0, 0);
    let (mut holes, mut rendered, mut changed, mut known) = (0, 0, 0, 0);
    let mut failures = Vec::new();
    for path in &all {
        let name = path
            .strip_prefix(&dir)
            .unwrap_or(path)
            .display()
            .to_string();
        let scene = match load_file(path) {
            Ok(s) => s,
            Err(e) => {
                let msg = e.to_string();
                assert_eq!(msg.lines().count(), 1, "{name}: {msg}");
                *rejected.entry(reason(&msg)).or_default() += 1;
                continue;
            }
        };
        let before = TopologyReport::of(&scene.mesh);
        if before.faces == before.degenerate_faces + before.duplicate_faces {
            *rejected.entry("no triangles".into()).or_default() += 1;
            continue;
        }
        loaded += 1;
        closed_before += usize::from(before.closed_outward());
        let (fixed, report) = repair(&scene.mesh, &RepairOptions::DEFAULT).expect("exact weld");
        changed += usize::from(report.changed());
        holes += report.holes_filled;
        closed_after += usize::from(report.topology.closed);
        outward_after += usize::from(report.topology.closed_outward());
        // the repair never loses what was there
        if before.closed_outward() {
            assert!(report.topology.closed_outward(), "{name}: {report:?}");
        }
        if fixed.triangles().is_empty() {
            failures.push(format!("{name}: repaired to nothing: {report:?}"));
            continue;
        }
        let caster = Caster::new(&fixed);
        let (lo, hi) = fixed.bounds().expect("triangles");
        let c = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        // a point light above and beside it; where that overflows (a mesh
        // spanning most of the f32 range), a directional light
        let (light, huge) = match Light::point(c + Vec3::new(0.7, -1.5, 3.2) * radius) {
            Ok(l) => (l, false),
            Err(_) => (
                Light::directional(Vec3::new(0.2, -0.5, 1.0)).expect("a light"),
                true,
            ),
        };
        let volume =
            match VolumeBuilder::new().build_buffers(&caster, light, &VolumeOptions::DEFAULT) {
                Ok(v) => v,
                Err(e) => {
                    failures.push(format!("{name}: {e}"));
                    continue;
                }
            };
        let closed = check_closed(&volume.positions, &volume.indices);
        let probes: Vec<Vec3> = (0..4)
            .map(|k| c + Vec3::new(0.31 * k as f32 - 0.4, 0.17 - 0.1 * k as f32, 0.23) * radius)
            .collect();
        let winding = if volume.indices.len() < 3_000_000 {
            check_winding(&volume.positions, &volume.indices, &probes, 3)
        } else {
            Default::default()
        };
        if !closed.is_watertight() || !winding.is_consistent() {
            failures.push(format!(
                "{name}: volume not watertight: {} defects, winding {:?}",
                closed.defect_count, winding.disagreements
            ));
            continue;
        }
        let Some(r) = r else { continue };
        if fixed.triangles().len() > RENDER_LIMIT || huge {
            println!("not rendered: {name}");
            continue;
        }
        let mut s = scene_for_mesh(fixed, &name);
        s.width = 128;
        s.height = 96;
        let budget = KNOWN_MISMATCHES
            .iter()
            .find(|(k, _, _)| *k == name)
            .map(|&(_, _, b)| b);
        match (validate(r, &s, &ValidateOptions::DEFAULT), budget) {
            (Ok(v), None) if v.is_clean() => rendered += 1,
            (Ok(v), Some(b)) if v.is_clean() => failures.push(format!(
                "{name} validates clean but is in KNOWN_MISMATCHES with a budget of {b}: drop it:\n{v}"
            )),
            (Ok(v), Some(b)) if v.mismatches_outside_band() <= b => {
                println!("known: {name} ({} of {b}):\n{v}", v.mismatches_outside_band());
                known += 1;
            }
            (Ok(v), _) => failures.push(format!("{name}: mismatches outside the band:\n{v}")),
            (Err(e), _) => failures.push(format!("{name}: {e}")),
        }
    }
    let rejected_total: usize = rejected.values().sum();
    println!("| files | {} |", all.len());
    println!("| loaded (with a triangle) | {loaded} |");
    println!("| rejected with a one-line error | {rejected_total} |");
    for (why, n) in &rejected {
        println!("| &nbsp;&nbsp;{why} | {n} |");
    }
    println!("| closed and outward as loaded | {closed_before} |");
    println!("| changed by repair | {changed} |");
    println!("| holes filled | {holes} |");
    println!("| closed after repair | {closed_after} |");
    println!("| closed and outward after repair (closed scheme) | {outward_after} |");
    println!("| volumes verified | {} |", loaded - failures.len());
    println!("| scenes validated on the GPU (128×96) | {rendered} |");
    println!("| known mismatches, as on main (see KNOWN_MISMATCHES) | {known} |");
    println!("in {:.1} s", start.elapsed().as_secs_f64());
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
    assert_eq!(loaded + rejected_total, all.len());
    // The tallies, as measured on the collection (213 loaded since extras
    // of any JSON type are accepted, 2026-12-22; 389 holes
    // since patches that would put a third face on an existing edge are
    // left open, 467 before): a repair
    // that skips a hole, leaves a mesh open or turns one inside out falls
    // below them. More is better and passes; update the figures with it.
    assert_eq!(
        (loaded, closed_before),
        (213, 112),
        "the collection changed"
    );
    assert!(holes >= 389, "holes filled: {holes}, was 389");
    assert!(
        closed_after >= 125,
        "closed after repair: {closed_after}, was 125"
    );
    assert_eq!(
        outward_after, closed_after,
        "a repaired closed mesh is outward"
    );
    if r.is_some() {
        assert!(
            rendered + known >= 211,
            "validated on the GPU: {rendered}, was 211"
        );
    }
}

/// An error's kind, for the tally: its text without the file name and
/// numbers.
fn reason(msg: &str) -> String {
    let tail = msg.rsplit(": ").next().unwrap_or(msg);
    let words: String = tail
        .chars()
        .map(|c| if c.is_ascii_digit() { '#' } else { c })
        .collect();
    words.chars().take(70).collect()
}
