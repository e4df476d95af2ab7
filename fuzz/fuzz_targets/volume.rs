#![no_main]
//! Bytes -> a small mesh on a coarse grid (so vertices coincide and edges
//! are shared, as meshoptimizer's fuzzers do) and a light -> shadow volumes
//! in every scheme and precision -> the watertightness verifier (closedness
//! and the winding check). Any defect
//! is a crash.

use glam::{Vec3, Vec4};
use libfuzzer_sys::fuzz_target;
use shadow_volume::watertight::{check_closed, check_winding};
use shadow_volume::{Caster, Light, Mesh, Precision, Scheme, VolumeBuilder, VolumeOptions};

/// Off the half-unit grid the vertices lie on, so rays rarely graze edges.
const PROBES: [Vec3; 3] = [
    Vec3::new(0.13, 0.27, 0.31),
    Vec3::new(-1.21, 0.77, -0.43),
    Vec3::new(1.61, -1.37, 1.93),
];

fuzz_target!(|data: &[u8]| {
    if data.len() < 6 {
        return;
    }
    let n = (data[0] as usize % 24) + 3;
    let mut it = data[1..].iter().copied();
    let mut light = [0f32; 4];
    for l in &mut light {
        *l = it.next().unwrap_or(0) as f32 / 16.0 - 8.0;
    }
    light[3] = (light[3] > 0.0) as u8 as f32;
    let mut positions = Vec::with_capacity(n);
    for _ in 0..n {
        let mut p = [0f32; 3];
        for c in &mut p {
            *c = (it.next().unwrap_or(0) % 8) as f32 * 0.5 - 2.0;
        }
        positions.push(Vec3::from_array(p));
    }
    let rest: Vec<u32> = it.map(|b| b as u32 % n as u32).collect();
    let tris: Vec<[u32; 3]> = rest.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let Ok(mesh) = Mesh::new(positions, tris) else { return };
    let Ok(light) = Light::from_homogeneous(Vec4::from_array(light)) else { return };
    let caster = Caster::new(&mesh);
    let mut builder = VolumeBuilder::new();
    for scheme in [Scheme::Auto, Scheme::Closed, Scheme::Robust] {
        for precision in [Precision::Fast, Precision::F64, Precision::Exact] {
            let opts = VolumeOptions::DEFAULT.with_scheme(scheme).with_precision(precision);
            if let Ok(v) = builder.build_buffers(&caster, light, &opts) {
                let r = check_closed(&v.positions, &v.indices);
                assert!(r.is_watertight(), "{scheme:?} {precision:?}: {:?}", r.defects);
                // Geometric closedness too: the winding number at a few
                // points must not depend on the ray direction.
                let w = check_winding(&v.positions, &v.indices, &PROBES, 3);
                assert!(w.is_consistent(), "{scheme:?} {precision:?}: {:?}", w.disagreements);
            }
        }
    }
});
