//! `examples/engine.rs` — an engine's own device, targets and shaders,
//! with this crate's volumes recorded into its command encoder — checked
//! against the CPU ground truth: wherever the truth is clear of the
//! boundary band, the example's lighting pass added a light exactly where
//! the surface sees that light. Also: the volume buffers were reused on
//! the second frame.

mod common;
#[path = "../examples/engine.rs"]
mod engine;

use shadow_volume::truth::{DrawnVolume, GroundTruth, Shadow, TruthView};

#[test]
fn the_engine_example_draws_the_shadows_the_cpu_truth_predicts() {
    if common::skip_gpu() && shadow_volume::render::Renderer::new().is_err() {
        eprintln!("note: SHADOW_VOLUME_SKIP_GPU=1 and no adapter, skipping");
        return;
    }
    let out = engine::render().expect("the example renders");
    println!("adapter: {}", out.adapter);
    let casts: Vec<bool> = engine::scene().iter().map(|(_, _, c)| *c).collect();
    let (eye, _, _, _) = engine::camera();
    let view = TruthView {
        view_proj: engine::view_proj(),
        eye,
        width: engine::WIDTH,
        height: engine::HEIGHT,
    };
    let lights = engine::lights();
    let truth_lights: Vec<_> = lights
        .iter()
        .zip(&out.volumes)
        .map(|(&l, per_caster)| {
            let volumes = per_caster
                .iter()
                .map(|(v, m)| DrawnVolume {
                    positions: &v.positions,
                    indices: m.drawn(&v.buffers).expect("consistent ranges"),
                    method: *m,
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
        println!("light {l}: {checked} pixels checked, {shadowed} shadowed, {wrong} wrong");
        assert_eq!(wrong, 0, "light {l}");
        assert!(shadowed > 1000, "light {l} casts shadows");
        assert!(checked > engine::WIDTH as usize * engine::HEIGHT as usize / 2);
    }
    // the second frame fitted in the first frame's buffers
    for (l, &a) in out.allocations.iter().enumerate() {
        assert!(a <= 4, "light {l}: {a} buffer allocations for two frames");
    }
    // the robust open tube and z-fail: some light drew reversed caps
    assert!(out
        .volumes
        .iter()
        .flatten()
        .any(|(v, m)| *m == shadow_volume::Method::ZFail && !v.reversed_light_cap.is_empty()));
}
