//! A mesh deformed per frame on the CPU (two-bone linear blend skinning of
//! a wavy torus), its shadow volume rebuilt per frame: one refit
//! (`Caster::set_positions`) and one per-light pass per frame, with the
//! frame times printed and every volume checked against a full scan.
//!
//! ```text
//! cargo run --release --example skinning [-- SEGMENTS]
//! ```

use std::time::Instant;

use glam::{Mat4, Quat, Vec3};
use shadow_volume::volume::{Scan, VolumeBuffers};
use shadow_volume::{mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let segments: u32 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(512);
    let mesh = shapes::wavy_torus(Vec3::ZERO, 2.0, 0.6, segments, segments / 2, 0.1, 8);
    let bind = mesh.positions().to_vec();
    // Two bones: the world frame and one that turns about the y axis; a
    // vertex's weight for the second bone grows with x.
    let weights: Vec<f32> = bind
        .iter()
        .map(|p| (0.5 + 0.25 * p.x).clamp(0.0, 1.0))
        .collect();
    let t = Instant::now();
    let mut caster = Caster::new(&mesh);
    println!(
        "{} triangles; Caster::new {:.1} ms",
        mesh.triangles().len(),
        t.elapsed().as_secs_f64() * 1e3
    );
    let light = Light::point(Vec3::new(1.5, 3.0, 7.0))?;
    let options = VolumeOptions::DEFAULT;
    let (mut builder, mut check) = (VolumeBuilder::new(), VolumeBuilder::new());
    let (mut out, mut reference) = (VolumeBuffers::default(), VolumeBuffers::default());
    let mut pose = bind.clone();
    println!("frame | skin ms | refit ms | volume ms | triangles | same as full scan");
    for frame in 0..10 {
        let t0 = Instant::now();
        let bone = Mat4::from_quat(Quat::from_rotation_y(0.05 * frame as f32));
        for ((p, b), w) in pose.iter_mut().zip(&bind).zip(&weights) {
            *p = b.lerp(bone.transform_point3(*b), *w);
        }
        let t1 = Instant::now();
        caster.set_positions(&pose)?;
        let t2 = Instant::now();
        let stats = builder.build(&caster, light, &options, &mut out)?;
        let t3 = Instant::now();
        check.build(
            &caster,
            light,
            &options.with_scan(Scan::Full),
            &mut reference,
        )?;
        let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
        println!(
            "{frame:5} | {:7.2} | {:8.2} | {:9.2} | {:9} | {}",
            ms(t0, t1),
            ms(t1, t2),
            ms(t2, t3),
            stats.triangles,
            out == reference
        );
        assert!(
            out == reference,
            "the clustered build differs from the full scan"
        );
    }
    Ok(())
}
