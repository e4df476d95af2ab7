#![no_main]
//! Bytes -> OBJ loader -> adjacency -> topology report. Must never panic.

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(init: common::init(), |data: &[u8]| {
    common::check(shadow_volume::io::load::load_obj_from_bytes_with(data, &common::LIMITS));
});
