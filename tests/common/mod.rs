//! Shared by the test files: the one renderer per test binary and the
//! explicit opt-out for machines without an adapter, the render tests'
//! scene, cameras and invalid frames (`frames`, feature `render`), the
//! glTF/GLB document builders ([`gltf`]), checks of loaded geometry
//! ([`mesh`]) and the shared-data tests' lights ([`lights`]).

#![allow(dead_code)]

#[cfg(feature = "cli")]
pub mod cli;
pub mod gltf;
pub mod lights;
pub mod mesh;

#[cfg(feature = "render")]
use std::sync::OnceLock;

#[cfg(feature = "render")]
use shadow_volume::render::{RenderError, Renderer};

/// Every `.obj`, `.gltf` and `.glb` file under `dir`, sorted (the shared
/// data tests' collection).
pub fn mesh_files(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    fn walk(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            let ext = p
                .extension()
                .and_then(|x| x.to_str())
                .map(str::to_ascii_lowercase);
            if p.is_dir() {
                walk(&p, out);
            } else if matches!(ext.as_deref(), Some("obj" | "gltf" | "glb")) {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, &mut out);
    out.sort();
    out
}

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

/// The render tests' fixtures (`render_gpu.rs`, `render_cpu.rs`): the
/// ground-and-cube scene, its cameras, and frames with one thing wrong.
#[cfg(feature = "render")]
pub mod frames {
    use glam::{Mat4, Vec3, Vec4};
    use shadow_volume::{mesh::shapes, Caster};
    use shadow_volume::{
        render::{Frame, FrameLight, VolumeDraw},
        Method,
    };

    /// Image width of the render tests.
    pub const W: u32 = 256;
    /// Image height of the render tests.
    pub const H: u32 = 192;
    /// Their ambient light.
    pub const AMBIENT: [f32; 3] = [0.1, 0.1, 0.1];

    /// Ground plane (z = 0, facing +z) and the cube caster above it.
    pub struct Scene {
        pub caster: Caster,
        pub positions: Vec<[f32; 3]>,
        pub indices: Vec<u32>,
    }

    pub fn scene() -> Scene {
        let caster = Caster::new(&shapes::cube(
            Vec3::new(-0.5, -0.5, 1.0),
            Vec3::new(0.5, 0.5, 2.0),
        ));
        let ground = shapes::grid(
            Vec3::new(-4.0, -4.0, 0.0),
            Vec3::new(8.0, 0.0, 0.0),
            Vec3::new(0.0, 8.0, 0.0),
            8,
            8,
        );
        let mut positions: Vec<[f32; 3]> =
            ground.positions().iter().map(|p| p.to_array()).collect();
        let mut indices: Vec<u32> = ground.triangles().iter().flatten().copied().collect();
        // The caster's own welded geometry, so its light cap coincides exactly.
        let base = positions.len() as u32;
        positions.extend(caster.adjacency().positions().iter().map(|p| p.to_array()));
        indices.extend(
            caster
                .adjacency()
                .triangles()
                .iter()
                .flatten()
                .map(|&i| i + base),
        );
        Scene {
            caster,
            positions,
            indices,
        }
    }

    pub fn camera(eye: Vec3, target: Vec3, fovy_degrees: f32) -> Mat4 {
        Mat4::perspective_infinite_reverse_rh(fovy_degrees.to_radians(), W as f32 / H as f32, 0.1)
            * Mat4::look_at_rh(eye, target, Vec3::Z)
    }

    /// A camera above, outside every shadow, seeing the cube and its shadow.
    pub fn outside_camera() -> Mat4 {
        camera(Vec3::new(4.0, -5.0, 4.0), Vec3::new(0.0, 0.0, 0.5), 60.0)
    }

    /// The eye under the cube, above the ground, inside the shadow volume,
    /// looking sideways along the ground.
    pub fn inside_camera() -> Mat4 {
        camera(Vec3::new(0.0, 0.0, 0.5), Vec3::new(4.0, 0.0, 0.0), 80.0)
    }

    /// The scene from [`outside_camera`], no lights: a frame that renders.
    pub fn good_frame(scene: &Scene) -> Frame<'_> {
        Frame {
            width: W,
            height: H,
            view_proj: outside_camera(),
            scene_positions: &scene.positions,
            scene_indices: &scene.indices,
            ambient: AMBIENT,
            lights: &[],
        }
    }

    /// Calls `check(what, beyond_adapter_limits, frame)` for each of a list
    /// of frames that `Renderer::render` rejects (`InvalidFrame`, or
    /// `ExceedsLimit` where `beyond_adapter_limits`), each
    /// [`good_frame`] with one thing wrong. `beyond_adapter_limits`: only the
    /// adapter's limits reject it (`Frame::validate` accepts it).
    pub fn for_each_invalid_frame(scene: &Scene, mut check: impl FnMut(&str, bool, Frame<'_>)) {
        let good = good_frame(scene);
        let out_of_range = [0, 1, scene.positions.len() as u32];
        let volume_positions = [[0.0, 0.0, 0.0, 1.0]; 3];
        let volumes = [VolumeDraw {
            positions: &volume_positions,
            indices: &[0, 1, 3],
            method: Method::ZFail,
            light_cap: 0..0,
            reversed_light_cap: 0..0,
        }];
        let bad_volume = [FrameLight {
            light: Vec4::new(0.0, 0.0, 6.0, 1.0),
            color: [1.0; 3],
            volumes: &volumes,
            shadow_map: None,
            spot: None,
            scissor: None,
        }];
        let zero_light = [FrameLight {
            light: Vec4::ZERO,
            color: [1.0; 3],
            volumes: &[],
            shadow_map: None,
            spot: None,
            scissor: None,
        }];
        for (what, beyond_adapter_limits, frame) in [
            ("zero width", false, Frame { width: 0, ..good }),
            (
                "too large",
                true,
                Frame {
                    width: 1 << 20,
                    ..good
                },
            ),
            (
                "singular view_proj",
                false,
                Frame {
                    view_proj: Mat4::ZERO,
                    ..good
                },
            ),
            (
                "NaN view_proj",
                false,
                Frame {
                    view_proj: Mat4::from_cols_array(&[f32::NAN; 16]),
                    ..good
                },
            ),
            (
                "index out of range",
                false,
                Frame {
                    scene_indices: &out_of_range,
                    ..good
                },
            ),
            (
                "not triangles",
                false,
                Frame {
                    scene_indices: &scene.indices[..4],
                    ..good
                },
            ),
            (
                "volume index out of range",
                false,
                Frame {
                    lights: &bad_volume,
                    ..good
                },
            ),
            (
                "zero light",
                false,
                Frame {
                    lights: &zero_light,
                    ..good
                },
            ),
        ] {
            check(what, beyond_adapter_limits, frame);
        }
    }
}
