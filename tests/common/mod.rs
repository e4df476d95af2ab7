//! Shared by the GPU test files: the one renderer per test binary and the
//! explicit opt-out for machines without an adapter.
//!
//! Also shared by the loader tests: [`gltf`] builds glTF/GLB documents and
//! [`mesh`] checks loaded geometry. The renderer needs the `render` feature.

#![allow(dead_code)]

pub mod gltf;
pub mod mesh;

#[cfg(feature = "render")]
use std::sync::OnceLock;

#[cfg(feature = "render")]
use shadow_volume::render::{RenderError, Renderer};

/// `SHADOW_VOLUME_SKIP_GPU=1`: the user opts out of the GPU tests.
pub fn skip_gpu() -> bool {
    std::env::var_os("SHADOW_VOLUME_SKIP_GPU").is_some_and(|v| v == "1")
}

/// The shared renderer, or `None` (after a note) where there is none and
/// `SHADOW_VOLUME_SKIP_GPU=1`; otherwise a missing adapter fails the test
/// with the error, which names the package to install.
#[cfg(feature = "render")]
pub fn renderer() -> Option<&'static Renderer> {
    static RENDERER: OnceLock<Result<Renderer, RenderError>> = OnceLock::new();
    match RENDERER.get_or_init(|| {
        let r = Renderer::new();
        if let Ok(r) = &r {
            eprintln!("adapter: {}", r.adapter());
        }
        r
    }) {
        Ok(r) => Some(r),
        Err(e) if skip_gpu() => {
            eprintln!("note: SHADOW_VOLUME_SKIP_GPU=1 and no renderer, skipping: {e}");
            None
        }
        Err(e) => panic!("{e}"),
    }
}
