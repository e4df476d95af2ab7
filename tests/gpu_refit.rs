//! Casters refitted on the GPU from an engine's own interleaved position
//! buffer (`render::GpuRefit`). The edge mesh: the read-back vertices are
//! the CPU twin's (`volume::edge_mesh::emulate_refit`) — bit for bit on
//! llvmpipe (Vulkan and GL), planes to the few ulps a hardware GPU's
//! fused multiply-add may move them — the
//! positions are the CPU refit's, the extruded mesh is closed for every
//! light, and it extrudes to the CPU refit's volume wherever the two
//! planes' facings agree; for closed, open and non-manifold casters, in
//! ordinary, degenerate and far-away poses. The compute path: it builds
//! the CPU's `Fast` volume of the pose wherever the facings agree. Bad
//! bindings are errors.

#![cfg(feature = "render")]

use glam::Vec3;
use shadow_volume::mesh::{shapes, StridedPositions};
use shadow_volume::render::{GpuEdgeMesh, GpuRefit, RenderError, Renderer};
use shadow_volume::volume::edge_mesh::{
    emulate, emulate_refit, EdgeMesh, EdgeMeshVertex, RefitSources,
};
use shadow_volume::volume::Part;
use shadow_volume::watertight::check_closed;
use shadow_volume::{Caster, Light, Mesh, Scheme};

mod common;
use common::renderer;

/// Bytes a vertex of the engine's buffer, and where its position starts
/// (a normal before it, a uv after).
const STRIDE: usize = 32;
const OFFSET: usize = 8;

fn engine_buffer(r: &Renderer, pose: &[Vec3]) -> (wgpu::Buffer, Vec<u8>) {
    let mut bytes = vec![0u8; pose.len() * STRIDE];
    for (i, p) in pose.iter().enumerate() {
        let at = i * STRIDE;
        bytes[at..at + 4].copy_from_slice(&7.5f32.to_le_bytes()); // not a position
        for k in 0..3 {
            let o = at + OFFSET + 4 * k;
            bytes[o..o + 4].copy_from_slice(&p[k].to_le_bytes());
        }
    }
    let buffer = r.device().create_buffer(&wgpu::BufferDescriptor {
        label: Some("skinned"),
        size: bytes.len().max(16) as u64,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    r.queue().write_buffer(&buffer, 0, &bytes);
    (buffer, bytes)
}

fn read_vertices(r: &Renderer, gpu: &GpuEdgeMesh) -> Vec<EdgeMeshVertex> {
    let size = (gpu.vertex_count() * 32) as u64;
    let staging = r.device().create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = r.device().create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(gpu.vertex_buffer(), 0, &staging, 0, size);
    r.queue().submit([encoder.finish()]);
    staging.map_async(wgpu::MapMode::Read, .., |_| {});
    r.device()
        .poll(wgpu::PollType::wait_indefinitely())
        .unwrap();
    let v = bytemuck::cast_slice(&staging.get_mapped_range(..).unwrap()).to_vec();
    v
}

/// Units in the last place between two `f32`s of the same sign (0 for
/// equal ones, ±0 included).
fn ulps(a: f32, b: f32) -> u32 {
    if a == b {
        return 0;
    }
    if a.is_sign_negative() != b.is_sign_negative() {
        return u32::MAX;
    }
    a.to_bits().abs_diff(b.to_bits())
}

/// `edge` (of `caster`) uploaded, refitted on the GPU to `pose` from an
/// engine buffer, read back; and that buffer's bytes.
fn refitted(
    r: &Renderer,
    refit: &GpuRefit,
    edge: &EdgeMesh,
    caster: &Caster,
    pose: &[Vec3],
) -> (Vec<EdgeMeshVertex>, Vec<u8>) {
    let gpu = GpuEdgeMesh::new(r.device(), r.queue(), edge).unwrap();
    let (source, bytes) = engine_buffer(r, pose);
    let binding = refit
        .bind_edge_mesh(
            r.device(),
            r.queue(),
            edge,
            caster,
            &gpu,
            &source,
            OFFSET as u64,
            STRIDE as u64,
        )
        .unwrap();
    let mut encoder = r.device().create_command_encoder(&Default::default());
    binding.record(&mut encoder);
    r.queue().submit([encoder.finish()]);
    (read_vertices(r, &gpu), bytes)
}

fn lights() -> Vec<Light> {
    vec![
        Light::point(Vec3::new(1.3, 2.1, 7.0)).unwrap(),
        Light::point(Vec3::new(-6.0, 0.7, 0.4)).unwrap(),
        Light::directional(Vec3::new(0.3, -0.2, 1.0)).unwrap(),
        Light::directional(Vec3::new(-1.0, 0.4, -0.5)).unwrap(),
    ]
}

/// Refits `mesh`'s edge mesh to `pose` on the GPU and checks it.
fn check(r: &Renderer, refit: &GpuRefit, mesh: &Mesh, pose: &[Vec3], what: &str) {
    let caster = Caster::new(mesh);
    for scheme in [Scheme::Closed, Scheme::Robust] {
        let edge = EdgeMesh::new(&caster, scheme).unwrap();
        let (read, bytes) = refitted(r, refit, &edge, &caster, pose);
        // the CPU twin of the same arithmetic
        let sources = RefitSources::new(&edge, &caster).unwrap();
        let strided = StridedPositions::new(&bytes, STRIDE, OFFSET).unwrap();
        let twin = emulate_refit(&edge, &sources, strided).unwrap();
        assert_eq!(read.len(), twin.len());
        let mut worst = 0;
        for (k, (g, c)) in read.iter().zip(&twin).enumerate() {
            assert_eq!(g.position, c.position, "{what} {scheme:?}: vertex {k}");
            assert_eq!(g.role, c.role, "{what} {scheme:?}: vertex {k}");
            for (a, b) in g.plane.iter().zip(&c.plane) {
                worst = worst.max(ulps(*a, *b));
            }
        }
        // Mesa's llvmpipe (lavapipe, GL) does not fuse: bit for bit there;
        // a hardware GPU may fuse a product into a sum
        let fuses = !r.adapter().name.contains("llvmpipe");
        assert!(
            worst == 0 || (fuses && worst <= 4),
            "{what} {scheme:?}: planes {worst} ulps from the twin's"
        );
        // the CPU refit of the same pose: the same positions
        let mut posed = caster.clone();
        posed.set_positions(pose).unwrap();
        let mut cpu = edge.clone();
        cpu.refit(&posed);
        let mut on_gpu = edge.clone();
        on_gpu.vertices = read;
        for (g, c) in on_gpu.vertices.iter().zip(&cpu.vertices) {
            assert_eq!(g.position, c.position, "{what} {scheme:?}");
        }
        for light in lights() {
            let out = emulate(&on_gpu, light).buffers();
            let report = check_closed(&out.positions, &out.indices);
            assert!(
                report.is_watertight(),
                "{what} {scheme:?} {light:?}: {:?}",
                &report.defects[..report.defects.len().min(3)]
            );
            // where every face faces the light the same way under both
            // planes (no near-tie), the two refits extrude to one volume
            let agree = on_gpu.vertices.iter().zip(&cpu.vertices).all(|(g, c)| {
                let l = light.homogeneous();
                let s = |p: [f32; 4]| p[0] * l.x + p[1] * l.y + p[2] * l.z + p[3] * l.w;
                (s(g.plane) > 0.0) == (s(c.plane) > 0.0) && (s(g.plane) < 0.0) == (s(c.plane) < 0.0)
            });
            if agree {
                let all = [Part::Sides, Part::LightCap, Part::DarkCap];
                assert_eq!(
                    emulate(&on_gpu, light).triangle_set(&all),
                    emulate(&cpu, light).triangle_set(&all),
                    "{what} {scheme:?} {light:?}"
                );
            }
        }
    }
}

fn wobble(mesh: &Mesh, amount: f32, offset: Vec3) -> Vec<Vec3> {
    mesh.positions()
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let t = i as f32;
            *p + offset + amount * Vec3::new((t * 0.37).sin(), (t * 0.71).cos(), (t * 1.3).sin())
        })
        .collect()
}

#[test]
fn the_gpu_refit_is_its_cpu_twin_and_stays_closed() {
    let Some(r) = renderer() else { return };
    let refit = match GpuRefit::new(r.device()) {
        Ok(p) => p,
        Err(RenderError::Unsupported(m)) => {
            println!("skipped: {m}");
            return;
        }
        Err(e) => panic!("{e}"),
    };
    let torus = shapes::torus(Vec3::ZERO, 2.0, 0.5, 24, 12);
    let grid = shapes::grid(Vec3::new(-1.0, -1.0, 0.0), Vec3::X, Vec3::Y, 5, 4);
    let three_way = Mesh::from_slices(
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 1.0, 0.0],
            [0.5, -1.0, 0.0],
            [0.5, 0.0, 1.0],
        ],
        &[0, 1, 2, 1, 0, 3, 0, 1, 4],
    )
    .unwrap();
    let sphere = shapes::icosphere(Vec3::new(0.0, 0.0, 1.0), 1.0, 2);
    for (name, mesh) in [
        ("torus", &torus),
        ("grid", &grid),
        ("three-way edge", &three_way),
        ("sphere", &sphere),
    ] {
        check(
            r,
            &refit,
            mesh,
            mesh.positions(),
            &format!("{name}, bind pose"),
        );
        check(
            r,
            &refit,
            mesh,
            &wobble(mesh, 0.15, Vec3::ZERO),
            &format!("{name}, wobbled"),
        );
        check(
            r,
            &refit,
            mesh,
            &wobble(mesh, 0.05, Vec3::new(1e4, -3e4, 2e3)),
            &format!("{name}, far away"),
        );
        // degenerate: every vertex on one point, and half of them on it
        let point = vec![Vec3::new(0.3, 0.2, 0.1); mesh.positions().len()];
        check(r, &refit, mesh, &point, &format!("{name}, collapsed"));
        let half: Vec<Vec3> = mesh
            .positions()
            .iter()
            .enumerate()
            .map(|(i, p)| if i % 2 == 0 { Vec3::ZERO } else { *p })
            .collect();
        check(r, &refit, mesh, &half, &format!("{name}, half collapsed"));
    }
}

#[test]
fn bad_bindings_are_errors() {
    let Some(r) = renderer() else { return };
    let Ok(refit) = GpuRefit::new(r.device()) else {
        return;
    };
    let torus = shapes::torus(Vec3::ZERO, 2.0, 0.5, 12, 6);
    let caster = Caster::new(&torus);
    let edge = EdgeMesh::new(&caster, Scheme::Closed).unwrap();
    let gpu = GpuEdgeMesh::new(r.device(), r.queue(), &edge).unwrap();
    let (source, _) = engine_buffer(r, torus.positions());
    let bind = |source: &wgpu::Buffer, offset: u64, stride: u64, caster: &Caster| {
        refit.bind_edge_mesh(
            r.device(),
            r.queue(),
            &edge,
            caster,
            &gpu,
            source,
            offset,
            stride,
        )
    };
    assert!(bind(&source, OFFSET as u64, STRIDE as u64, &caster).is_ok());
    for (offset, stride) in [(2, 32), (8, 30), (0, 8)] {
        assert!(
            matches!(
                bind(&source, offset, stride, &caster),
                Err(RenderError::InvalidFrame(_))
            ),
            "offset {offset} stride {stride}"
        );
    }
    // the last position would end past the buffer
    assert!(matches!(
        bind(&source, 24, 32, &caster),
        Err(RenderError::InvalidFrame(_))
    ));
    let (short, _) = engine_buffer(r, &torus.positions()[..10]);
    assert!(matches!(
        bind(&short, 8, 32, &caster),
        Err(RenderError::InvalidFrame(_))
    ));
    // another caster's topology
    let other = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    assert!(matches!(
        bind(&source, 8, 32, &other),
        Err(RenderError::InvalidFrame(_))
    ));
    // a buffer a shader cannot read
    let plain = r.device().create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: source.size(),
        usage: wgpu::BufferUsages::VERTEX,
        mapped_at_creation: false,
    });
    assert!(matches!(
        bind(&plain, 8, 32, &caster),
        Err(RenderError::InvalidFrame(_))
    ));
}

/// The compute path with its pose refitted on the GPU (`bind_compute`)
/// builds, for every light, the CPU's `Fast` volume of the same pose
/// wherever the two planes' facings agree, closed always.
#[test]
fn the_compute_path_refitted_on_the_gpu_builds_the_posed_volume() {
    use shadow_volume::render::{
        ComputeCapacity, ComputeCaster, ComputeVolumePass, ComputeVolumes,
    };
    use shadow_volume::volume::edge_mesh::{refit_plane, TriangleSet};
    use shadow_volume::{Method, Precision, VolumeBuilder, VolumeOptions};
    let Some(r) = renderer() else { return };
    let Ok(refit) = GpuRefit::new(r.device()) else {
        return;
    };
    let pass = match ComputeVolumePass::new(r.device(), r.downlevel_flags()) {
        Ok(p) => p,
        Err(RenderError::Unsupported(m)) => {
            println!("skipped: {m}");
            return;
        }
        Err(e) => panic!("{e}"),
    };
    let all = [Part::Sides, Part::LightCap, Part::DarkCap];
    let mut compared = 0;
    for (name, mesh) in [
        ("torus", shapes::torus(Vec3::ZERO, 2.0, 0.5, 24, 12)),
        (
            "grid",
            shapes::grid(Vec3::new(-1.0, -1.0, 0.0), Vec3::X, Vec3::Y, 5, 4),
        ),
        (
            "sphere",
            shapes::icosphere(Vec3::new(0.0, 0.0, 1.0), 1.0, 2),
        ),
    ] {
        let caster = Caster::new(&mesh);
        let gpu = ComputeCaster::new(r.device(), r.queue(), &caster).unwrap();
        let capacity = ComputeCapacity::worst_case(caster.adjacency().face_count());
        let volumes = ComputeVolumes::new(r.device(), &pass, &gpu, capacity).unwrap();
        for (what, pose) in [
            ("wobbled", wobble(&mesh, 0.15, Vec3::ZERO)),
            ("far away", wobble(&mesh, 0.05, Vec3::new(1e4, -3e4, 2e3))),
        ] {
            let (source, _) = engine_buffer(r, &pose);
            let binding = refit
                .bind_compute(
                    r.device(),
                    r.queue(),
                    &caster,
                    &gpu,
                    &source,
                    OFFSET as u64,
                    STRIDE as u64,
                )
                .unwrap();
            let mut posed = caster.clone();
            posed.set_positions(&pose).unwrap();
            let scheme = caster.resolve(Scheme::Auto);
            for light in lights() {
                let mut encoder = r.device().create_command_encoder(&Default::default());
                binding.record(&mut encoder);
                pass.record(
                    &mut encoder,
                    r.queue(),
                    &gpu,
                    &volumes,
                    light,
                    scheme,
                    Method::ZFail,
                )
                .unwrap();
                r.queue().submit([encoder.finish()]);
                let got = volumes.read_volume(r.device(), r.queue()).unwrap();
                let report = check_closed(&got.positions, &got.indices);
                assert!(
                    report.is_watertight(),
                    "{name} {what} {light:?}: {report:?}"
                );
                // the facings of the GPU's f32 planes and the caster's
                let l = light.homogeneous();
                let s = |p: [f32; 4]| p[0] * l.x + p[1] * l.y + p[2] * l.z + p[3] * l.w;
                let p = posed.adjacency().positions();
                let agree = posed
                    .adjacency()
                    .triangles()
                    .iter()
                    .zip(posed.planes().planes())
                    .all(|(t, &cpu)| {
                        let g = refit_plane(p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]);
                        (s(g) > 0.0) == (s(cpu) > 0.0) && (s(g) < 0.0) == (s(cpu) < 0.0)
                    });
                if agree {
                    let cpu = VolumeBuilder::new()
                        .build_buffers(
                            &posed,
                            light,
                            &VolumeOptions::DEFAULT
                                .with_precision(Precision::Fast)
                                .with_scheme(scheme),
                        )
                        .unwrap();
                    assert_eq!(
                        TriangleSet::from_buffers(&got, &all, light),
                        TriangleSet::from_buffers(&cpu, &all, light),
                        "{name} {what} {light:?}"
                    );
                    compared += 1;
                }
            }
        }
    }
    assert!(compared >= 18, "only {compared} of 24 compared");
}

/// In pixels: the edge mesh refitted on the GPU draws the stencil of the
/// CPU refit of the same pose, pixel for pixel, for every light where the
/// two planes' facings agree — the stencil `validate --path gpu` proves
/// against the CPU truth (`tests/gpu_paths.rs`).
#[test]
fn the_gpu_refit_draws_the_cpu_refits_stencil() {
    use shadow_volume::render::{Frame, FrameLight, GpuFrameVolumes, GpuVolumeDraw};
    use shadow_volume::validate::scene_for_mesh;
    use shadow_volume::Method;
    let Some(r) = renderer() else { return };
    let Ok(refit) = GpuRefit::new(r.device()) else {
        return;
    };
    let torus = shapes::torus(Vec3::new(0.0, 0.0, 1.5), 1.3, 0.45, 32, 16);
    let caster = Caster::new(&torus);
    let pose = wobble(&torus, 0.12, Vec3::ZERO);
    let mut posed = caster.clone();
    posed.set_positions(&pose).unwrap();
    let mut scene = scene_for_mesh(
        Mesh::new(pose.clone(), torus.triangles().to_vec()).unwrap(),
        "posed torus",
    );
    (scene.width, scene.height) = (200, 150);
    let (mut positions, mut indices) = (Vec::<[f32; 3]>::new(), Vec::<u32>::new());
    for o in &scene.objects {
        let base = positions.len() as u32;
        positions.extend(o.mesh.positions().iter().map(|p| p.to_array()));
        indices.extend(o.mesh.triangles().iter().flatten().map(|i| i + base));
    }
    for scheme in [Scheme::Closed, Scheme::Robust] {
        let edge = EdgeMesh::new(&caster, scheme).unwrap();
        let mut on_gpu = edge.clone();
        on_gpu.vertices = refitted(r, &refit, &edge, &caster, &pose).0;
        let mut on_cpu = edge.clone();
        on_cpu.refit(&posed);
        let all = [Part::Sides, Part::LightCap, Part::DarkCap];
        let mut shadowed = 0;
        for light in lights() {
            if emulate(&on_gpu, light).triangle_set(&all)
                != emulate(&on_cpu, light).triangle_set(&all)
            {
                continue; // a facing near a tie: the planes' rounding decides
            }
            let stencil = |mesh: &EdgeMesh| {
                let lights = [FrameLight {
                    light: light.homogeneous(),
                    color: [0.8; 3],
                    volumes: &[],
                    shadow_map: None,
                    spot: None,
                    scissor: None,
                }];
                let frame = Frame {
                    width: scene.width,
                    height: scene.height,
                    view_proj: scene.view_proj(),
                    scene_positions: &positions,
                    scene_indices: &indices,
                    ambient: [0.1; 3],
                    lights: &lights,
                };
                let draws = [vec![GpuVolumeDraw::EdgeMesh {
                    mesh,
                    method: Method::ZFail,
                }]];
                r.render_gpu(&frame, &GpuFrameVolumes { lights: &draws })
                    .unwrap()
                    .stencil
                    .remove(0)
            };
            let (a, b) = (stencil(&on_gpu), stencil(&on_cpu));
            let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
            assert_eq!(differ, 0, "{scheme:?} {light:?}: {differ} pixels differ");
            shadowed += a.iter().filter(|&&s| s != 0).count();
        }
        assert!(
            shadowed > 1000,
            "{scheme:?}: only {shadowed} pixels in shadow"
        );
    }
}
