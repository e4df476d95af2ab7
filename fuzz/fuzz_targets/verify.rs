#![no_main]
//! Arbitrary text -> `read_homogeneous_obj` (what `shadow-volume verify`
//! reads) -> the closedness check and the winding check, as the CLI runs
//! them. Must never panic, and a small input must stay fast.

use glam::Vec3;
use libfuzzer_sys::fuzz_target;
use shadow_volume::io::export::read_homogeneous_obj;
use shadow_volume::watertight::{check_closed, check_winding};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok((positions, indices)) = read_homogeneous_obj(text) else { return };
    let report = check_closed(&positions, &indices);
    assert_eq!(report.triangles, indices.len() / 3);
    let points = [Vec3::new(0.1, 0.2, 0.3), Vec3::new(-1.7, 2.3, 0.9)];
    let winding = check_winding(&positions, &indices, &points, 3);
    assert_eq!(winding.windings.len(), points.len());
});
