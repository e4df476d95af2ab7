//! Volumes built on the GPU (issue 12): the compute path's buffers read
//! back equal the CPU `Fast` build as a triangle set on closed, open and
//! non-manifold meshes with point and directional lights; overflow and a
//! missing compute stage are reported, never silent; and the three paths
//! (`cpu`, `gpu` = vertex-shader extrusion of the edge mesh, `compute`)
//! validate with zero count mismatches outside the band and give the same
//! stencil buffers pixel for pixel (all three with `Fast` facing, and the
//! same diagonal in every side quad: `volume::extrude`).
//!
//! Without an adapter every test fails with the renderer's message unless
//! `SHADOW_VOLUME_SKIP_GPU=1`. Where the adapter has no compute shaders
//! (some GL drivers) the compute tests print why and check that the error
//! is [`RenderError::Unsupported`].
#![cfg(feature = "render")]

use glam::Vec3;
use shadow_volume::validate::{default_scene, scene_for_mesh, validate, Scene, ValidateOptions};
use shadow_volume::volume::edge_mesh::TriangleSet;
use shadow_volume::volume::{Part, VolumeBuffers};
use shadow_volume::{
    mesh::shapes, watertight, Caster, Light, Mesh, Precision, Scheme, VolumeBuilder, VolumeOptions,
};
use shadow_volume::{
    render::{
        ComputeCapacity, ComputeCaster, ComputeVolumePass, ComputeVolumes, RenderError, Renderer,
        VolumePath,
    },
    Method,
};

mod common;
use common::renderer;

const ALL_PARTS: [Part; 3] = [Part::Sides, Part::LightCap, Part::DarkCap];

/// The compute pass, or `None` (after checking the error is the typed
/// "unsupported" one) where the adapter has no compute shaders.
fn compute_pass(r: &Renderer) -> Option<ComputeVolumePass> {
    match ComputeVolumePass::new(r.device(), r.downlevel_flags()) {
        Ok(p) => Some(p),
        Err(e @ RenderError::Unsupported(_)) => {
            eprintln!("note: {}: the compute path is skipped: {e}", r.adapter());
            None
        }
        Err(e) => panic!("{e}"),
    }
}

fn meshes() -> Vec<(&'static str, Mesh)> {
    let cube = shapes::cube(Vec3::splat(-1.0), Vec3::ONE);
    vec![
        ("cube", cube),
        ("torus", shapes::torus(Vec3::ZERO, 1.2, 0.4, 20, 10)),
        ("icosphere", shapes::icosphere(Vec3::ZERO, 1.0, 2)),
        (
            "open tube",
            shapes::open_cylinder(Vec3::ZERO, 0.8, -0.5, 0.7, 9, 2),
        ),
        (
            "sheet",
            shapes::grid(
                Vec3::new(-1.0, -1.0, 0.0),
                Vec3::new(2.0, 0.0, 0.3),
                Vec3::new(0.0, 2.0, 0.0),
                3,
                2,
            ),
        ),
        ("open box", common::mesh::open_box()),
        ("fin (3-way edge)", common::mesh::cube_with_fin()),
    ]
}

fn lights() -> Vec<Light> {
    vec![
        Light::point(Vec3::new(0.3, 0.7, 4.0)).unwrap(),
        Light::point(Vec3::new(-3.1, 0.2, 0.4)).unwrap(),
        Light::directional(Vec3::new(0.4, -0.3, 1.0)).unwrap(),
        Light::directional(Vec3::new(0.0, 0.0, 1.0)).unwrap(),
    ]
}

fn cpu_fast(caster: &Caster, light: Light, scheme: Scheme) -> VolumeBuffers {
    VolumeBuilder::new()
        .build_buffers(
            caster,
            light,
            &VolumeOptions::DEFAULT
                .with_precision(Precision::Fast)
                .with_scheme(scheme),
        )
        .expect("the CPU volume builds")
        .buffers
}

/// One light through the compute path, read back.
fn compute(
    r: &Renderer,
    pass: &ComputeVolumePass,
    gpu: &ComputeCaster,
    volumes: &ComputeVolumes,
    light: Light,
    scheme: Scheme,
    method: Method,
) -> Result<VolumeBuffers, RenderError> {
    let mut encoder = r.device().create_command_encoder(&Default::default());
    pass.record(&mut encoder, r.queue(), gpu, volumes, light, scheme, method)?;
    r.queue().submit([encoder.finish()]);
    volumes.read_volume(r.device(), r.queue())
}

#[test]
fn compute_buffers_equal_the_cpu_fast_build() {
    let Some(r) = renderer() else { return };
    let Some(pass) = compute_pass(r) else { return };
    let mut checked = 0;
    for (name, mesh) in meshes() {
        let caster = Caster::new(&mesh);
        let gpu = ComputeCaster::new(r.device(), r.queue(), &caster).unwrap();
        let capacity = ComputeCapacity::worst_case(caster.adjacency().face_count());
        let volumes = ComputeVolumes::new(r.device(), &pass, &gpu, capacity).unwrap();
        let schemes: &[Scheme] = if caster.report().closed {
            &[Scheme::Closed, Scheme::Robust]
        } else {
            &[Scheme::Robust]
        };
        for &scheme in schemes {
            for light in lights() {
                let what = format!("{name}, {scheme:?}, {light:?}");
                let cpu = cpu_fast(&caster, light, scheme);
                let got = compute(r, &pass, &gpu, &volumes, light, scheme, Method::ZFail)
                    .unwrap_or_else(|e| panic!("{what}: {e}"));
                let want = TriangleSet::from_buffers(&cpu, &ALL_PARTS, light);
                let have = TriangleSet::from_buffers(&got, &ALL_PARTS, light);
                assert_eq!(
                    want.difference(&have),
                    TriangleSet::new(),
                    "{what}: CPU − compute"
                );
                assert_eq!(have.difference(&want), TriangleSet::new(), "{what}");
                // the same triangles, part by part and count by count
                assert_eq!(got.indices.len(), cpu.indices.len(), "{what}");
                assert_eq!(got.sides.len(), cpu.sides.len(), "{what}");
                assert_eq!(got.dark_cap.len(), cpu.dark_cap.len(), "{what}");
                assert_eq!(
                    got.reversed_light_cap.len(),
                    cpu.reversed_light_cap.len(),
                    "{what}"
                );
                let report = watertight::check_closed(&got.positions, &got.indices);
                assert!(report.is_watertight(), "{what}: {report:?}");
                // z-pass: the sides only, the same ones
                let sides = compute(r, &pass, &gpu, &volumes, light, scheme, Method::ZPass)
                    .unwrap_or_else(|e| panic!("{what}: {e}"));
                assert_eq!(sides.sides.len(), sides.indices.len(), "{what}");
                assert_eq!(
                    TriangleSet::from_buffers(&sides, &[Part::Sides], light),
                    TriangleSet::from_buffers(&cpu, &[Part::Sides], light),
                    "{what}"
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 4 * (3 * 2 + 4));
}

#[test]
fn compute_overflow_is_reported_and_draws_nothing() {
    let Some(r) = renderer() else { return };
    let Some(pass) = compute_pass(r) else { return };
    let caster = Caster::new(&shapes::torus(Vec3::ZERO, 1.2, 0.4, 20, 10));
    let gpu = ComputeCaster::new(r.device(), r.queue(), &caster).unwrap();
    let small = ComputeCapacity {
        side_triangles: 8,
        ..ComputeCapacity::worst_case(caster.adjacency().face_count())
    };
    let volumes = ComputeVolumes::new(r.device(), &pass, &gpu, small).unwrap();
    let light = Light::point(Vec3::new(0.3, 0.7, 4.0)).unwrap();
    let e = compute(r, &pass, &gpu, &volumes, light, Scheme::Auto, Method::ZFail).unwrap_err();
    match e {
        RenderError::ComputeOverflow {
            part,
            requested,
            capacity,
        } => {
            assert_eq!((part, capacity), ("sides", 8));
            let cpu = cpu_fast(&caster, light, Scheme::Closed);
            assert_eq!(requested as usize, cpu.sides.len() / 3, "all asked for");
        }
        e => panic!("{e}"),
    }
    let counts = volumes.read_counts(r.device(), r.queue()).unwrap();
    assert!(counts.overflow);
    // the indirect draws were zeroed: nothing drawn rather than a part
    let args = read_indirect(r, &volumes);
    assert!(args.iter().all(|a| a[0] == 0), "{args:?}");
    // output buffers bound to another caster's upload are refused
    let other = ComputeCaster::new(r.device(), r.queue(), &caster).unwrap();
    let e = compute(
        r,
        &pass,
        &other,
        &volumes,
        light,
        Scheme::Auto,
        Method::ZFail,
    )
    .unwrap_err();
    assert!(matches!(e, RenderError::WrongUpload(_)), "{e}");
}

/// The four `DrawIndirectArgs` of `volumes`.
fn read_indirect(r: &Renderer, volumes: &ComputeVolumes) -> Vec<[u32; 4]> {
    let staging = r.device().create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: 64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = r.device().create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(volumes.indirect_buffer(), 0, &staging, 0, 64);
    r.queue().submit([encoder.finish()]);
    staging.map_async(wgpu::MapMode::Read, .., |_| {});
    r.device()
        .poll(wgpu::PollType::wait_indefinitely())
        .unwrap();
    let words: Vec<u32> = bytemuck::cast_slice(&staging.get_mapped_range(..).unwrap()).to_vec();
    words
        .chunks_exact(4)
        .map(|c| [c[0], c[1], c[2], c[3]])
        .collect()
}

#[test]
fn an_adapter_without_compute_shaders_is_reported() {
    let Some(r) = renderer() else { return };
    let e = ComputeVolumePass::new(r.device(), wgpu::DownlevelFlags::empty()).unwrap_err();
    assert!(matches!(e, RenderError::Unsupported(_)), "{e}");
    assert!(e.to_string().contains("compute shaders"), "{e}");
    assert_eq!(
        r.supports_compute(),
        r.downlevel_flags().contains(
            wgpu::DownlevelFlags::COMPUTE_SHADERS | wgpu::DownlevelFlags::INDIRECT_EXECUTION
        )
    );
    if !r.supports_compute() {
        // the validator reports it as an error, not as a clean run
        let options = ValidateOptions::DEFAULT.with_path(VolumePath::Compute);
        let e = validate(r, &small(default_scene()), &options).unwrap_err();
        assert!(e.to_string().contains("unsupported"), "{e}");
    }
}

fn small(mut scene: Scene) -> Scene {
    scene.width = 240;
    scene.height = 180;
    scene
}

/// Validates `scene` with each path (Fast facing for all three): no count
/// mismatch outside the band, and the same stencil buffers.
fn three_paths_agree(r: &Renderer, name: &str, scene: &Scene) {
    let mut stencils: Vec<(VolumePath, Vec<Vec<u8>>)> = Vec::new();
    for path in VolumePath::ALL {
        if path == VolumePath::Compute && !r.supports_compute() {
            eprintln!("note: {name}: no compute path on {}", r.adapter());
            continue;
        }
        // whole volumes (scissored at most) on every path: the GPU paths
        // build no clamped ones, and a clamped volume's finite dark cap
        // leaves the background's count (crossings at infinity) unlike a
        // whole one's
        let options = ValidateOptions::DEFAULT
            .with_precision(Precision::Fast)
            .with_path(path)
            .with_cull(shadow_volume::Cull::Scissor);
        let v = validate(r, scene, &options).unwrap_or_else(|e| panic!("{name} {path:?}: {e}"));
        print!("{name}, {}:\n{v}", path.name());
        assert_eq!(v.path, path);
        for (l, light) in v.lights.iter().enumerate() {
            assert_eq!(
                light.count_mismatches_outside_band,
                0,
                "{name}, path {}, light {l}",
                path.name()
            );
            assert!(
                light.boundary_pixels * 5 <= light.pixels,
                "{name}, path {}, light {l}: the band covers {} of {} pixels",
                path.name(),
                light.boundary_pixels,
                light.pixels
            );
        }
        stencils.push((path, v.stencils));
    }
    let (first, reference) = &stencils[0];
    for (path, s) in &stencils[1..] {
        for (l, (a, b)) in reference.iter().zip(s).enumerate() {
            let differ = a.iter().zip(b).filter(|(x, y)| x != y).count();
            println!(
                "{name}, light {l}: {} and {} stencils differ in {differ} pixels",
                first.name(),
                path.name()
            );
            // Same facing, same triangles, each with its vertices in the
            // same order (`volume::extrude`'s rule, the edge mesh's
            // layout): the same pixels, on every rasteriser.
            let allowed = 0;
            assert!(
                differ <= allowed,
                "{name}, light {l}: {} and {} stencils differ in {differ} pixels (allowed {allowed})",
                first.name(),
                path.name()
            );
        }
    }
}

#[test]
fn the_default_scene_validates_on_every_path_with_equal_stencils() {
    let Some(r) = renderer() else { return };
    three_paths_agree(r, "default scene", &small(default_scene()));
}

#[test]
fn built_in_meshes_validate_on_every_path_with_equal_stencils() {
    let Some(r) = renderer() else { return };
    // every other mesh, and the non-manifold ones always: the fin's 3-way
    // edge and a two-sided torus (every edge shared by four faces)
    let torus = shapes::torus(Vec3::ZERO, 1.2, 0.4, 20, 10);
    let back: Vec<[u32; 3]> = torus
        .triangles()
        .iter()
        .map(|t| [t[0], t[2], t[1]])
        .collect();
    let mut two_sided = torus.clone();
    two_sided
        .append(&Mesh::from_triangles(torus.positions(), &back).unwrap())
        .unwrap();
    let picked = meshes()
        .into_iter()
        .enumerate()
        .filter(|(k, (name, _))| k % 2 == 1 || name.contains("3-way"))
        .map(|(_, m)| m);
    for (name, mesh) in picked.chain([("two-sided torus (4-way edges)", two_sided)]) {
        three_paths_agree(r, name, &small(scene_for_mesh(mesh, name)));
    }
}

#[cfg(feature = "obj")]
#[test]
#[ignore = "needs ../shared/data: run with cargo test --release -- --ignored"]
fn shared_meshes_validate_on_every_path_with_equal_stencils() {
    let Some(r) = renderer() else { return };
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    for (name, path) in [
        ("bunny", "GeometryCollective__fieldgen/data/bunny.obj"),
        (
            "cat head",
            "nmwsharp__geometry-central/test/assets/cat_head.obj",
        ),
        ("face", "libigl__libigl-tutorial-data/face.obj"),
    ] {
        let loaded = shadow_volume::io::load::load_file(&data.join(path))
            .unwrap_or_else(|e| panic!("{path}: {e}"));
        let (positions, triangles) = loaded.mesh.into_parts();
        let z_up = positions
            .iter()
            .map(|p| Vec3::new(p.x, -p.z, p.y))
            .collect();
        let mesh = Mesh::new(z_up, triangles).unwrap();
        let (lo, hi) = mesh.bounds().expect("a non-empty mesh");
        let (c, radius) = ((lo + hi) * 0.5, (hi - lo).length() * 0.5);
        let mut scene = small(scene_for_mesh(mesh, name));
        scene
            .lights
            .push(Light::point(c + Vec3::new(-2.5, -0.8, 1.2) * radius).unwrap());
        scene
            .lights
            .push(Light::directional(Vec3::new(0.5, 0.3, 1.0)).unwrap());
        three_paths_agree(r, name, &scene);
    }
}

/// `validate --path`: the JSON names the path, the help lists it, a bad
/// path is a usage error.
#[cfg(feature = "cli")]
#[test]
fn the_cli_selects_the_path_and_reports_it() {
    let Some(r) = renderer() else { return };
    let bin = || std::process::Command::new(env!("CARGO_BIN_EXE_shadow-volume"));
    let dir = std::env::temp_dir().join(format!("shadow-volume-paths-{}", std::process::id()));
    for path in ["cpu", "gpu", "compute"] {
        if path == "compute" && !r.supports_compute() {
            continue;
        }
        let out = bin()
            .args([
                "validate",
                "--size",
                "160x120",
                "--precision",
                "fast",
                "--path",
                path,
            ])
            .args(["--quiet", "--json", "--out"])
            .arg(dir.join(path))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{path}: {err}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["path"], path);
        assert_eq!(v["passed"], true, "{path}");
        assert_eq!(v["lights"].as_array().map(Vec::len), Some(2));
    }
    let default = bin().args(["validate", "--help"]).output().unwrap();
    assert!(String::from_utf8_lossy(&default.stdout).contains("--path cpu|gpu|compute"));
    let bad = bin().args(["validate", "--path", "fpga"]).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--path takes cpu, gpu or compute"));
}
