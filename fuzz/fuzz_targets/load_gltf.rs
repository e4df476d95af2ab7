#![no_main]
//! Bytes (glTF JSON or GLB) -> glTF loader -> adjacency -> topology report.
//! Must never panic. External buffers are refused (no base directory).

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(init: common::init(), |data: &[u8]| {
    common::check(shadow_volume::io::load::load_gltf_from_slice_with(
        data,
        None,
        &common::LIMITS,
    ));
});
