//! `examples/engine.rs` — an engine's own device, targets and shaders,
//! with this crate's volumes recorded into its command encoder, every
//! object drawn with its model matrix (rotated, translated, mirrored) —
//! checked against the CPU ground truth: wherever the truth is clear of the
//! boundary band, the example's lighting pass added a light exactly where
//! the surface sees that light: near the origin and with the whole scene
//! 1e4 … 1e7 away (drawn camera-relative), on the CPU, edge-mesh and
//! compute paths alone and mixed in one stencil pass, in reverse-Z and
//! standard Z, with methods chosen or forced, with and without 4× MSAA.
//! Also: the volume buffers were reused on the second frame.

mod common;
#[path = "../examples/engine.rs"]
mod engine;

use glam::DVec3;
use shadow_volume::truth::{DrawnVolume, GroundTruth, Shadow, TruthView};
use shadow_volume::Placement;

/// A volume built in model space, in the frame its placement maps to, as
/// the truth reads it: positions placed in `f64`, triangles turned over
/// where the matrix mirrors (the GPU swaps their faces instead).
fn placed(p: &Placement, positions: &[[f32; 4]], indices: &[u32]) -> (Vec<[f32; 4]>, Vec<u32>) {
    let positions = positions.iter().map(|&q| p.place_homogeneous(q)).collect();
    let mut indices = indices.to_vec();
    if p.mirrored() {
        for t in indices.chunks_exact_mut(3) {
            t.swap(1, 2);
        }
    }
    (positions, indices)
}

#[test]
fn the_engine_example_draws_the_shadows_the_cpu_truth_predicts() {
    if common::skip_gpu() && shadow_volume::render::Renderer::new().is_err() {
        eprintln!("note: SHADOW_VOLUME_SKIP_GPU=1 and no adapter, skipping");
        return;
    }
    use engine::Path::{Compute, Cpu, EdgeMesh};
    use shadow_volume::render::DepthConvention::{ReverseZ, Standard};
    let far = |k: f64| DVec3::new(k, -2.0 * k, 0.5 * k);
    let with = |paths: &[engine::Path], depth, samples| engine::Settings {
        paths: paths.to_vec(),
        depth,
        samples,
        method: None,
        scissor: false,
    };
    let forced = |method| engine::Settings {
        method: Some(method),
        ..with(&[Cpu, EdgeMesh, Compute], ReverseZ, 1)
    };
    for offset in [0.0, 1e4, 1e7] {
        check(far(offset), &with(&[Cpu], ReverseZ, 1));
    }
    // every path placed, and all of them in one stencil pass
    check(far(0.0), &with(&[Cpu, EdgeMesh, Compute], ReverseZ, 1));
    check(far(1e7), &with(&[Compute, Cpu, EdgeMesh], ReverseZ, 1));
    check(far(0.0), &with(&[EdgeMesh], ReverseZ, 1));
    check(far(0.0), &with(&[Compute], ReverseZ, 1));
    // standard Z (near 0, infinity 1, `Less`) on every path
    check(far(0.0), &with(&[Cpu, EdgeMesh, Compute], Standard, 1));
    check(far(1e7), &with(&[EdgeMesh, Compute, Cpu], Standard, 1));
    // every closed caster forced to z-fail, and to z-pass (valid here: the
    // eye is in no shadow and the near plane cuts no volume)
    check(far(0.0), &forced(shadow_volume::Method::ZFail));
    check(far(1e7), &forced(shadow_volume::Method::ZPass));
    // the GPU-built volumes scissored to the pixels each can cover
    check(
        far(1e7),
        &engine::Settings {
            scissor: true,
            ..with(&[EdgeMesh, Compute], ReverseZ, 1)
        },
    );
    // 4x MSAA, the lit masks resolved, both conventions
    check(far(0.0), &with(&[Cpu, EdgeMesh, Compute], ReverseZ, 4));
    check(far(1e7), &with(&[Compute, EdgeMesh, Cpu], Standard, 4));
}

fn check(offset: DVec3, settings: &engine::Settings) {
    let out = engine::render_with(offset, settings).expect("the example renders");
    let frame = engine::view(offset, settings.depth);
    println!(
        "adapter: {}, scene moved by {offset}, {settings:?}",
        out.adapter
    );
    let casts: Vec<bool> = engine::scene().iter().map(|(_, _, c, _)| *c).collect();
    let view = TruthView {
        view_proj: frame.truth_view_proj,
        eye: frame.eye,
        width: engine::WIDTH,
        height: engine::HEIGHT,
    };
    let owned: Vec<Vec<_>> = out
        .volumes
        .iter()
        .map(|per_caster| {
            per_caster
                .iter()
                .map(|(v, o, m)| {
                    let drawn = m.drawn(&v.buffers).expect("consistent ranges");
                    let cap = m.drawn_light_cap(&v.buffers);
                    (placed(&frame.placements[*o], &v.positions, drawn), *m, cap)
                })
                .collect()
        })
        .collect();
    let truth_lights: Vec<_> = frame
        .lights
        .iter()
        .zip(&owned)
        .map(|(&l, per_caster)| {
            let volumes = per_caster
                .iter()
                .map(|((positions, indices), m, cap)| DrawnVolume {
                    positions,
                    indices,
                    method: *m,
                    light_cap: cap.clone(),
                })
                .collect();
            (l, volumes)
        })
        .collect();
    let truth = GroundTruth::new(
        view,
        &out.scene_positions,
        &out.scene_indices,
        &out.triangle_object,
        &casts,
        &truth_lights,
    )
    .expect("a valid view");
    // the example asks for depth clamping where the device has it; the
    // truth must model the same: compare both and take the one the
    // device used (they differ only for crossings before the near plane)
    let unclipped = shadow_volume::render::Renderer::new()
        .map(|r| r.adapter().unclipped_depth)
        .unwrap_or(false);
    let truths = truth.compute(unclipped);
    for (l, t) in truths.iter().enumerate() {
        let (mut checked, mut wrong, mut shadowed) = (0, 0, 0);
        for i in 0..t.shadow.len() {
            if t.band[i] || t.shadow[i] == Shadow::NoSurface {
                continue;
            }
            checked += 1;
            let lit = out.lit[l][i] > 127;
            shadowed += usize::from(t.shadow[i] == Shadow::Shadowed);
            wrong += usize::from(lit != (t.shadow[i] == Shadow::Lit));
        }
        let band = t.band.iter().filter(|&&b| b).count();
        println!(
            "light {l}: {checked} pixels checked, {shadowed} shadowed, {wrong} wrong, {band} in the band"
        );
        assert_eq!(wrong, 0, "light {l}, offset {offset}, {settings:?}");
        // a band that hid whole faces would hide defects: bounded
        assert!(band * 100 < t.band.len() * 3, "light {l}: band {band}");
        assert!(shadowed > 1000, "light {l} casts shadows");
        assert!(checked > engine::WIDTH as usize * engine::HEIGHT as usize / 2);
    }
    // the second frame fitted in the first frame's buffers: 3 at creation,
    // the vertex and the index buffer grown once each at most
    for (l, &a) in out.allocations.iter().enumerate() {
        assert!(a <= 5, "light {l}: {a} buffer allocations for two frames");
    }
    // the robust open tube and z-fail: some light drew reversed caps
    assert!(out
        .volumes
        .iter()
        .flatten()
        .any(|(v, _, m)| *m == shadow_volume::Method::ZFail && !v.reversed_light_cap.is_empty()));
    // placed: rotated, and one caster mirrored
    assert!(frame.placements.iter().any(Placement::mirrored));
}
