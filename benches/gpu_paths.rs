//! The three volume paths per light on the same meshes, on the adapter at
//! hand (printed first; lavapipe on CI machines), each iteration one
//! light's volume counted into a 512 × 512 depth-stencil target, submitted
//! and waited for:
//!
//! - `cpu`: [`VolumeBuilder`] (`Fast` facing; z-fail: sides and caps,
//!   z-pass: sides)
//!   into a [`VolumeBatch`], uploaded ([`GpuVolumes::upload`]) and drawn;
//! - `gpu`: the static edge mesh, uploaded once, extruded by the vertex
//!   shader ([`EdgeMeshPass`]): only the light uniform is written;
//! - `compute`: the caster uploaded once, facing + edges + caps
//!   dispatched, drawn with indirect draws ([`ComputeVolumes`]).
//!
//! Run: `cargo bench --bench gpu_paths -- --warm-up-time 1 --measurement-time 3`
//! (figures in docs/performance.md, "GPU-built volumes"). Real meshes come
//! from `../shared/data` (skipped with a note when absent).

use std::path::PathBuf;
use std::time::Duration;

use criterion::Criterion;
use glam::{Mat4, Vec3};
use shadow_volume::volume::edge_mesh::EdgeMesh;
use shadow_volume::volume::VolumeBatch;
use shadow_volume::{
    mesh::shapes, Caster, Light, Mesh, Precision, Scheme, VolumeBuilder, VolumeOptions,
};
use shadow_volume::{
    render::{
        ComputeCapacity, ComputeCaster, ComputeVolumePass, ComputeVolumes, EdgeMeshPass,
        GpuEdgeMesh, GpuVolumes, Renderer, ShadowVolumePass, VolumeCamera, VolumeLight,
    },
    Method,
};

const SIZE: u32 = 512;

fn inputs() -> Vec<(String, Mesh)> {
    let mut v = vec![(
        "wavy_torus_32k".to_string(),
        shapes::wavy_torus(Vec3::ZERO, 2.0, 0.6, 128, 128, 0.1, 8),
    )];
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data"));
    for (name, rel) in [("bunny", "GeometryCollective__fieldgen/data/bunny.obj")] {
        match shadow_volume::io::load::load_file(&dir.join(rel)) {
            Ok(s) => v.push((name.to_string(), s.mesh)),
            Err(e) => eprintln!("note: skipping {name} ({e})"),
        }
    }
    v
}

fn wait(r: &Renderer, submission: wgpu::SubmissionIndex) {
    r.device()
        .poll(wgpu::PollType::Wait {
            submission_index: Some(submission),
            timeout: Some(Duration::from_secs(60)),
        })
        .expect("the GPU finishes");
}

fn bench(c: &mut Criterion) {
    let r = match Renderer::new() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("note: no renderer, nothing to measure: {e}");
            return;
        }
    };
    println!("adapter: {}", r.adapter());
    let (device, queue) = (r.device(), r.queue());
    let stencil = r.volume_pass();
    let depth = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("bench depth"),
        size: wgpu::Extent3d {
            width: SIZE,
            height: SIZE,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: stencil.config().depth_stencil_format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    let depth = depth.create_view(&Default::default());
    let extrude = EdgeMeshPass::new(device, stencil);
    let compute = ComputeVolumePass::new(device, r.downlevel_flags()).ok();
    let camera = stencil.camera(device);
    let mut group = c.benchmark_group("gpu_paths");
    group.sample_size(10);
    for (name, mesh) in inputs() {
        let caster = Caster::new(&mesh);
        let (lo, hi) = caster.bounds().expect("a non-empty mesh");
        let (centre, radius) = ((lo + hi) * 0.5, (hi - lo).length() * 0.5);
        let light = Light::point(centre + Vec3::new(0.8, -0.5, 2.0) * radius).expect("a light");
        camera.set_view_proj(
            queue,
            Mat4::perspective_infinite_reverse_rh(0.9, 1.0, 0.01 * radius)
                * Mat4::look_at_rh(centre + Vec3::new(2.0, -3.0, 2.0) * radius, centre, Vec3::Z),
        );
        println!(
            "{name}: {} triangles, scheme {}",
            caster.adjacency().face_count(),
            caster.resolve(Scheme::Auto).name()
        );

        let edge_mesh = EdgeMesh::new(&caster, Scheme::Auto).expect("the edge mesh builds");
        let gpu_mesh = GpuEdgeMesh::new(device, queue, &edge_mesh).expect("uploads");
        let gpu_light = extrude.light(device);
        println!(
            "{name}: edge mesh {} vertices, {} triangles",
            edge_mesh.vertex_count(),
            edge_mesh.triangle_count()
        );
        let gpu_caster = ComputeCaster::new(device, queue, &caster).expect("uploads");
        let capacity = ComputeCapacity::worst_case(caster.adjacency().face_count());
        let out = compute
            .as_ref()
            .map(|c| ComputeVolumes::new(device, c, &gpu_caster, capacity).expect("fits"));
        for method in [Method::ZFail, Method::ZPass] {
            let m = method.name();
            paths(
                &r,
                &mut group,
                &name,
                method,
                &caster,
                light,
                &Gpu {
                    stencil,
                    depth: &depth,
                    camera: &camera,
                    extrude: &extrude,
                    gpu_mesh: &gpu_mesh,
                    gpu_light: &gpu_light,
                    compute: compute
                        .as_ref()
                        .zip(out.as_ref())
                        .map(|(c, o)| (c, &gpu_caster, o)),
                },
            );
            if let Some(out) = &out {
                let counts = out.read_counts(device, queue).expect("reads back");
                counts.check(&capacity).expect("no overflow");
                println!(
                    "{name} {m}: compute emitted {} side, {} + {} light-cap, {} dark-cap triangles",
                    counts.side_triangles,
                    counts.light_cap_triangles,
                    counts.reversed_light_cap_triangles,
                    counts.dark_cap_triangles
                );
            }
        }
    }
    group.finish();
}

/// What the GPU paths draw with.
struct Gpu<'a> {
    stencil: &'a ShadowVolumePass,
    depth: &'a wgpu::TextureView,
    camera: &'a VolumeCamera,
    extrude: &'a EdgeMeshPass,
    gpu_mesh: &'a GpuEdgeMesh,
    gpu_light: &'a VolumeLight,
    compute: Option<(&'a ComputeVolumePass, &'a ComputeCaster, &'a ComputeVolumes)>,
}

/// The three paths for one mesh, light and method.
#[allow(clippy::too_many_arguments)]
fn paths(
    r: &Renderer,
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    method: Method,
    caster: &Caster,
    light: Light,
    g: &Gpu<'_>,
) {
    let (device, queue) = (r.device(), r.queue());
    let (stencil, depth, camera) = (g.stencil, g.depth, g.camera);
    let options = VolumeOptions::DEFAULT.with_precision(Precision::Fast);
    let m = method.name();
    {
        let mut builder = VolumeBuilder::new();
        let mut batch = VolumeBatch::default();
        let mut volumes = GpuVolumes::new(device);
        group.bench_function(format!("{name}/{m}/cpu"), |b| {
            b.iter(|| {
                batch.clear();
                batch
                    .build(&mut builder, caster, light, method, &options)
                    .expect("the volume builds");
                volumes.upload(device, queue, &batch).expect("uploads");
                let mut encoder = device.create_command_encoder(&Default::default());
                stencil.record(&mut encoder, depth, camera, &volumes);
                wait(r, queue.submit([encoder.finish()]));
            })
        });
    }
    group.bench_function(format!("{name}/{m}/gpu"), |b| {
        b.iter(|| {
            g.gpu_light.set(queue, light);
            let mut encoder = device.create_command_encoder(&Default::default());
            {
                let mut pass = stencil.begin(&mut encoder, depth);
                g.extrude
                    .draw(&mut pass, camera, g.gpu_light, g.gpu_mesh, method);
            }
            wait(r, queue.submit([encoder.finish()]));
        })
    });
    let Some((compute, gpu_caster, out)) = g.compute else {
        eprintln!("note: no compute path on {}", r.adapter());
        return;
    };
    group.bench_function(format!("{name}/{m}/compute"), |b| {
        b.iter(|| {
            let mut encoder = device.create_command_encoder(&Default::default());
            compute
                .record(
                    &mut encoder,
                    queue,
                    gpu_caster,
                    out,
                    light,
                    Scheme::Auto,
                    method,
                )
                .expect("the volumes are this caster's");
            {
                let mut pass = stencil.begin(&mut encoder, depth);
                out.draw(&mut pass, stencil, camera, method);
            }
            wait(r, queue.submit([encoder.finish()]));
        })
    });
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
