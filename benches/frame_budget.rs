//! What an engine pays per frame on the CPU: 56 casters (2 Stanford
//! bunnies and 16 cows from `../shared/data`, 20 tori, 10 spheres, 8
//! cubes), built once in model space and placed by model matrices that
//! change every frame (rigid motion: no refit), 4 of the tori animated
//! (a new pose, `Caster::set_positions`), 4 lights (two point lights, a sun,
//! a spot light), the camera circling the scene. Per frame:
//!
//! - `cpu_1_core`: the poses refitted, then per light a `VolumeBatch` of
//!   every caster's placed volume (`choose_for_placed`, `build_placed`, the
//!   spot culling what its cone misses) — what the CPU path costs;
//! - `cpu_2_threads`: the same on two threads, each building every
//!   light's volumes of every other caster (a builder and one batch per
//!   light each: two batches per light to upload);
//! - `gpu_paths_cpu_part`: what the edge-mesh and compute paths leave on
//!   the CPU: the poses refitted and, per caster and light, the method and
//!   the light brought into model space (the uniform an engine writes);
//! - `gpu_refit_cpu_part`: the same with the poses refitted on the GPU
//!   (`render::GpuRefit`): no refit on the CPU at all.
//!
//! Run: `cargo bench --bench frame_budget` (figures in
//! docs/performance.md, "Frame budget"). Without `../shared/data` the
//! bunnies and cows are replaced by tori of about their size (a note says
//! so).

use std::path::PathBuf;
use std::time::Duration;

use criterion::Criterion;
use glam::{DMat4, DQuat, DVec3, Vec3};
use shadow_volume::volume::{choose_for_placed, Camera, VolumeBatch};
use shadow_volume::{
    mesh::shapes, Caster, Light, Mesh, Method, Placement, Scheme, VolumeBuilder, VolumeOptions,
};

struct Object {
    caster: Caster,
    /// The bind pose, for the animated ones.
    pose: Option<Vec<Vec3>>,
    /// Where it stands and how fast it turns.
    at: DVec3,
    spin: f64,
}

fn load(rel: &str, fallback: Mesh) -> Mesh {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data"));
    match shadow_volume::io::load::load_file(&dir.join(rel)) {
        Ok(s) => s.mesh,
        Err(e) => {
            eprintln!("note: {rel} not loaded ({e}); a torus stands in");
            fallback
        }
    }
}

/// `mesh` scaled to about `size` across, centred on the origin, standing
/// on z = 0.
fn normalised(mesh: &Mesh, size: f32) -> Mesh {
    let (lo, hi) = mesh.bounds().expect("a mesh with positions");
    let s = size / (hi - lo).max_element();
    let c = (lo + hi) * 0.5;
    let p = mesh
        .positions()
        .iter()
        .map(|&p| (p - Vec3::new(c.x, c.y, lo.z)) * s)
        .collect();
    Mesh::new(p, mesh.triangles().to_vec()).expect("the mesh, scaled")
}

fn scene() -> Vec<Object> {
    let bunny = normalised(
        &load(
            "GeometryCollective__fieldgen/data/bunny.obj",
            shapes::torus(Vec3::ZERO, 1.0, 0.4, 256, 136),
        ),
        2.0,
    );
    let cow = normalised(
        &load(
            "alecjacobson__common-3d-test-models/data/cow.obj",
            shapes::torus(Vec3::ZERO, 1.0, 0.4, 76, 38),
        ),
        1.2,
    );
    let torus = shapes::torus(Vec3::new(0.0, 0.0, 0.5), 0.5, 0.2, 24, 12);
    let sphere = shapes::icosphere(Vec3::new(0.0, 0.0, 0.4), 0.4, 2);
    let cube = shapes::cube(Vec3::splat(-0.3).with_z(0.0), Vec3::splat(0.3).with_z(0.6));
    let mut kinds: Vec<(&Mesh, bool)> = Vec::new();
    kinds.extend([(&bunny, false); 2]);
    kinds.extend([(&cow, false); 16]);
    kinds.extend((0..20).map(|k| (&torus, k < 4)));
    kinds.extend([(&sphere, false); 10]);
    kinds.extend([(&cube, false); 8]);
    kinds
        .into_iter()
        .enumerate()
        .map(|(k, (mesh, animated))| {
            let (row, col) = ((k / 8) as f64, (k % 8) as f64);
            Object {
                caster: Caster::new(mesh),
                pose: animated.then(|| mesh.positions().to_vec()),
                at: DVec3::new(3.0 * col - 10.5, 3.0 * row - 9.0, 0.0),
                spin: 0.3 + 0.1 * (k % 5) as f64,
            }
        })
        .collect()
}

fn lights() -> Vec<Light> {
    vec![
        Light::point(Vec3::new(2.0, -3.0, 9.0)).unwrap(),
        Light::directional(Vec3::new(-0.4, -0.5, 1.0)).unwrap(),
        Light::spot(Vec3::new(-6.0, 4.0, 8.0), Vec3::new(0.3, -0.2, -1.0), 0.5).unwrap(),
        Light::point(Vec3::new(-9.0, 10.0, 4.0)).unwrap(),
    ]
}

/// Frame `t`: the animated poses (a wave through the torus) and every
/// object's placement, and the camera circling at 18 units.
fn frame(objects: &mut [Object], t: f64) -> (Vec<Placement>, Camera) {
    pose(objects, t);
    placed(objects, t)
}

/// The animated casters' poses at `t`, refitted on the CPU.
fn pose(objects: &mut [Object], t: f64) {
    for o in objects.iter_mut() {
        if let Some(pose) = &o.pose {
            let bent: Vec<Vec3> = pose
                .iter()
                .map(|p| *p + Vec3::Z * (0.1 * (3.0 * p.x + t as f32).sin()))
                .collect();
            o.caster.set_positions(&bent).expect("a finite pose");
        }
    }
}

/// Every object's placement at `t`, and the camera circling at 18 units.
fn placed(objects: &[Object], t: f64) -> (Vec<Placement>, Camera) {
    let placements = objects
        .iter()
        .map(|o| {
            Placement::new(DMat4::from_rotation_translation(
                DQuat::from_rotation_z(o.spin * t),
                o.at,
            ))
            .expect("a rigid motion")
        })
        .collect();
    let a = 0.2 * t;
    let eye = Vec3::new(18.0 * a.cos() as f32, 18.0 * a.sin() as f32, 7.0);
    let camera = Camera::look_at(eye, Vec3::ZERO, Vec3::Z, 1.0, 16.0 / 9.0, 0.1).expect("a camera");
    (placements, camera)
}

/// One light's batch: the placed volume of every `step`-th caster from
/// `first`, with its method.
fn batch_for(
    (objects, placements, camera): (&[Object], &[Placement], &Camera),
    (first, step): (usize, usize),
    light: Light,
    builder: &mut VolumeBuilder,
    batch: &mut VolumeBatch,
) -> usize {
    batch.clear();
    for (o, p) in objects.iter().zip(placements).skip(first).step_by(step) {
        let method = choose_for_placed(&o.caster, p, Scheme::Auto, light, camera, None);
        if method != Method::None {
            batch
                .build_placed(
                    builder,
                    &o.caster,
                    p,
                    light,
                    method,
                    &VolumeOptions::DEFAULT,
                )
                .expect("builds");
        }
    }
    batch.indices.len()
}

fn bench(c: &mut Criterion) {
    let mut objects = scene();
    let triangles: usize = objects
        .iter()
        .map(|o| o.caster.adjacency().face_count())
        .sum();
    let lights = lights();
    println!(
        "{} casters, {triangles} triangles, {} lights",
        objects.len(),
        lights.len()
    );
    let mut g = c.benchmark_group("frame_budget");
    g.sample_size(20);
    g.measurement_time(Duration::from_secs(8));
    let mut t = 0.0;
    let (mut builder, mut batch) = (VolumeBuilder::new(), VolumeBatch::default());
    g.bench_function("cpu_1_core", |b| {
        b.iter(|| {
            t += 1.0 / 60.0;
            let (placements, camera) = frame(&mut objects, t);
            let scene = (&objects[..], &placements[..], &camera);
            lights
                .iter()
                .map(|&l| batch_for(scene, (0, 1), l, &mut builder, &mut batch))
                .sum::<usize>()
        })
    });
    let mut workers: [(VolumeBuilder, Vec<VolumeBatch>); 2] = std::array::from_fn(|_| {
        (
            VolumeBuilder::new(),
            lights.iter().map(|_| VolumeBatch::default()).collect(),
        )
    });
    g.bench_function("cpu_2_threads", |b| {
        b.iter(|| {
            t += 1.0 / 60.0;
            let (placements, camera) = frame(&mut objects, t);
            let scene = (&objects[..], &placements[..], &camera);
            let lights = &lights;
            std::thread::scope(|s| {
                let handles: Vec<_> = workers
                    .iter_mut()
                    .enumerate()
                    .map(|(k, (builder, batches))| {
                        s.spawn(move || {
                            lights
                                .iter()
                                .zip(batches.iter_mut())
                                .map(|(&l, batch)| batch_for(scene, (k, 2), l, builder, batch))
                                .sum::<usize>()
                        })
                    })
                    .collect();
                handles
                    .into_iter()
                    .map(|h| h.join().unwrap())
                    .sum::<usize>()
            })
        })
    });
    g.bench_function("gpu_paths_cpu_part", |b| {
        b.iter(|| {
            t += 1.0 / 60.0;
            let (placements, camera) = frame(&mut objects, t);
            uniforms(&objects, &placements, &camera, &lights)
        })
    });
    g.bench_function("gpu_refit_cpu_part", |b| {
        // the animated poses refitted on the GPU (`GpuRefit`, one
        // dispatch a caster recorded): per caster and light only the method
        // (from the bind pose's box; an engine passes its animation's) and
        // the light in model space
        b.iter(|| {
            t += 1.0 / 60.0;
            let (placements, camera) = placed(&objects, t);
            uniforms(&objects, &placements, &camera, &lights)
        })
    });
    g.finish();
}

/// What the GPU paths leave on the CPU per frame once the poses are in:
/// per caster and light the method and the light in model space (the
/// uniform an engine writes); returns the volumes drawn.
fn uniforms(
    objects: &[Object],
    placements: &[Placement],
    camera: &Camera,
    lights: &[Light],
) -> usize {
    let mut drawn = 0;
    for &l in lights {
        for (o, p) in objects.iter().zip(placements) {
            let method = choose_for_placed(&o.caster, p, Scheme::Auto, l, camera, None);
            if method != Method::None {
                drawn += usize::from(p.light_in_model(l).is_ok());
            }
        }
    }
    drawn
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
