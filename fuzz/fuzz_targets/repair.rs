#![no_main]
//! Bytes -> a soup on a coarse grid (open, holed, non-manifold, with
//! degenerate and repeated faces; some vertices nudged by 1e-6 so welds
//! and hole outlines meet near-coincident points) and a weld distance ->
//! `repair`. A crash is any of: an error other than `NothingLeft` (for an
//! input that had faces); a report whose topology is not the returned
//! mesh's; a repaired mesh whose robust volume is not watertight; a mesh
//! repaired closed and outward that a second repair no longer leaves so.
//! Inputs are capped at 2,048 triangles, so libFuzzer's `-timeout` bounds
//! the time of one repair.

use glam::{Vec3, Vec4};
use libfuzzer_sys::fuzz_target;
use shadow_volume::repair::{repair, RepairError, RepairOptions};
use shadow_volume::watertight::check_closed;
use shadow_volume::{Caster, Light, Mesh, Scheme, TopologyReport, VolumeBuilder, VolumeOptions};

fuzz_target!(|data: &[u8]| {
    if data.len() < 4 {
        return;
    }
    let n = data[0] as usize % 64 + 3;
    let weld = [0.0, 0.25, 0.6, 1e-6][data[1] as usize % 4];
    let mut it = data[2..].iter().copied();
    let mut positions = Vec::with_capacity(n);
    for _ in 0..n {
        let mut p = [0f32; 3];
        for c in &mut p {
            let b = it.next().unwrap_or(0);
            // the grid, and for one value in eight a neighbour 1e-6 off it
            *c = (b % 8) as f32 * 0.5 - 2.0 + if b >= 224 { 1e-6 } else { 0.0 };
        }
        positions.push(Vec3::from_array(p));
    }
    let rest: Vec<u32> = it.map(|b| b as u32 % n as u32).collect();
    let tris: Vec<[u32; 3]> = rest.chunks_exact(3).take(2048).map(|c| [c[0], c[1], c[2]]).collect();
    let faces = tris.len();
    let Ok(mesh) = Mesh::new(positions, tris) else { return };
    let options = RepairOptions::DEFAULT.with_weld_distance(weld);
    let (fixed, report) = match repair(&mesh, &options) {
        Ok(r) => r,
        Err(RepairError::NothingLeft { faces: f, .. }) => {
            assert_eq!(f, faces, "NothingLeft counts the input's faces");
            return;
        }
        Err(e) => panic!("repair failed on a valid mesh: {e}"),
    };
    assert_eq!(TopologyReport::of(&fixed), report.topology, "the report is the result's");
    if fixed.triangles().is_empty() {
        assert_eq!(faces, 0, "faces in, none out, and no NothingLeft");
        return;
    }
    let caster = Caster::new(&fixed);
    let light = Light::from_homogeneous(Vec4::new(0.37, 0.71, 5.3, 1.0)).unwrap();
    let robust = VolumeOptions::DEFAULT.with_scheme(Scheme::Robust);
    if let Ok(v) = VolumeBuilder::new().build_buffers(&caster, light, &robust) {
        let r = check_closed(&v.positions, &v.indices);
        assert!(r.is_watertight(), "{:?}", r.defects);
    }
    if report.topology.closed_outward() {
        let (_, again) = repair(&fixed, &RepairOptions::DEFAULT).expect("a repaired mesh repairs");
        assert!(again.topology.closed_outward(), "closed and outward stays so: {again:?}");
    }
});
