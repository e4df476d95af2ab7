//! Shared by the fuzz targets.

use shadow_volume::io::load::{LoadError, LoadLimits, LoadedScene};
use shadow_volume::watertight::check_closed;
use shadow_volume::{Adjacency, Caster, Light, TopologyReport, VolumeBuilder, VolumeOptions};

/// Small limits, so that instancing or zero-filled accessors cannot make an
/// input look like an out-of-memory crash.
pub const LIMITS: LoadLimits = LoadLimits {
    max_vertices: 1 << 20,
    max_triangles: 1 << 20,
    max_node_depth: 256,
    max_instances: 1 << 16,
    max_file_bytes: 1 << 24,
    max_zero_filled: 1 << 16,
};

/// libFuzzer's panic hook aborts on every panic, even one the loader
/// catches around a third-party parser (and reports as
/// `LoadError::ParserPanicked`). Unless `SV_FUZZ_STRICT` is set, put the
/// default hook back: a panic that escapes the loader still reaches
/// libfuzzer-sys's `catch_unwind` and aborts, so it is still a crash.
pub fn init() {
    if std::env::var_os("SV_FUZZ_STRICT").is_none() {
        let _ = std::panic::take_hook();
    }
}

/// Runs the rest of the pipeline on whatever loaded.
pub fn check(result: Result<LoadedScene, LoadError>) {
    if let Ok(scene) = result {
        let adjacency = Adjacency::new(&scene.mesh);
        let report = TopologyReport::from_adjacency(&adjacency);
        assert_eq!(report.faces, scene.mesh.triangles().len());
        for object in &scene.objects {
            let _ = TopologyReport::of(&object.mesh);
        }
        // Whatever loaded gets a shadow volume, and it must be watertight.
        if scene.mesh.triangles().len() <= 20_000 {
            if let Some((lo, hi)) = scene.mesh.bounds() {
                let caster = Caster::new(&scene.mesh);
                let light = Light::point(hi + (hi - lo) + glam::Vec3::ONE);
                if let Ok(light) = light {
                    if let Ok(v) = VolumeBuilder::new().build_buffers(&caster, light, &VolumeOptions::DEFAULT) {
                        assert!(check_closed(&v.positions, &v.indices).is_watertight());
                    }
                }
            }
        }
    }
}
