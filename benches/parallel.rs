//! Both cores against one, in the same run (feature `parallel`): every
//! contender runs once inside a rayon pool of one thread and once inside a
//! pool of every core (`nproc`), so the speed-up is a ratio of two
//! measurements taken minutes apart on the same machine and binary. The
//! one-thread pool runs the parallel code with its fork–join overhead:
//! the ratio is the parallel code's own scaling, and the single-threaded
//! build (without the feature) is not slower than the one-thread pool.
//!
//! Contenders, on wavy tori of about 1M and 4M triangles:
//!
//! - `refit`: `Caster::set_positions` with a bent pose (planes and
//!   cluster bounds, runs of clusters per core);
//! - `lights8`: `parallel::build_lights` with eight point lights, default
//!   options (both caps), one builder per worker, fresh owned volumes;
//! - `batch8`: the same eight lights into a `parallel::LightBatch` kept
//!   between frames (builders and buffers reused; only the short result
//!   vector is new each frame);
//! - `pass`: one light, default options (clustered facing and silhouette
//!   on all cores, and the caps — with both caps about a million output
//!   triangles, most of the time — written by chunks of faces straight
//!   into the kept `VolumeBuffers`; in a one-thread pool the caps take
//!   the single-threaded sink path, so this ratio is against one core's
//!   own writer);
//! - `pass_nocaps`: the same without caps (facing, silhouette and side
//!   quads: the part of the pass that runs on all cores);
//! - `caster_new`: `Caster::new` (the weld beside the face order, the
//!   triangle gather and degenerate test split, the half-edge and
//!   duplicate sorts in vertex ranges and the half-edge arrays in slices
//!   side by side, then the topology report beside the edge fans and the
//!   planes; the weld's hash table and the report are sequential).
//!
//! ```text
//! cargo bench --features parallel --bench parallel
//! ```
//!
//! The table printed at the end is what `docs/performance.md` shows
//! (target, issue 9: ≥ 1.7× on the 2-core development machine).

mod common;

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput};
use glam::Vec3;
use shadow_volume::volume::Caps;
use shadow_volume::volume::{build_lights, LightBatch};
use shadow_volume::{mesh::shapes, Caster, Light, Mesh, VolumeBuilder, VolumeOptions};

fn inputs() -> Vec<(String, Mesh)> {
    let wavy = |nu, nv| shapes::wavy_torus(Vec3::ZERO, 2.0, 0.6, nu, nv, 0.1, 8);
    vec![
        ("wavy_1m".to_string(), wavy(1024, 512)),
        ("wavy_4m".to_string(), wavy(2048, 1024)),
    ]
}

/// Eight point lights around and above the mesh, at ordinary distance.
fn lights_for(mesh: &Mesh) -> Vec<Light> {
    let (lo, hi) = mesh.bounds().unwrap_or((Vec3::ZERO, Vec3::ONE));
    let (c, e) = ((lo + hi) * 0.5, hi - lo);
    (0..8)
        .map(|i| {
            let a = i as f32 * std::f32::consts::TAU / 8.0;
            Light::point(c + e * Vec3::new(0.9 * a.cos(), 0.9 * a.sin(), 1.3)).unwrap()
        })
        .collect()
}

/// A bent pose of `mesh` (every vertex moved).
fn bent(mesh: &Mesh) -> Vec<Vec3> {
    mesh.positions()
        .iter()
        .map(|p| *p + Vec3::new(0.0, 0.0, 0.05 * p.x * p.x))
        .collect()
}

fn pools() -> [(String, rayon::ThreadPool); 2] {
    let all = std::thread::available_parallelism().map_or(2, |n| n.get());
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .expect("a rayon pool")
    };
    [("1t".to_string(), pool(1)), (format!("{all}t"), pool(all))]
}

fn bench(c: &mut Criterion) {
    let since = std::time::SystemTime::now();
    let pools = pools();
    let mut names = Vec::new();
    for (name, mesh) in inputs() {
        let caster = Caster::new(&mesh);
        let lights = lights_for(&mesh);
        let pose = bent(&mesh);
        let mut g = c.benchmark_group(format!("parallel/{name}"));
        g.throughput(Throughput::Elements(mesh.triangles().len() as u64));
        g.sample_size(10);
        g.measurement_time(Duration::from_secs(3));
        g.warm_up_time(Duration::from_millis(500));
        for (threads, pool) in &pools {
            // each iteration runs inside the pool (a hand-over of a few
            // microseconds against milliseconds of work)
            let mut posed = caster.clone();
            g.bench_function(format!("refit_{threads}"), |b| {
                b.iter(|| pool.install(|| black_box(posed.set_positions(&pose))))
            });
            g.bench_function(format!("lights8_{threads}"), |b| {
                b.iter(|| {
                    pool.install(|| {
                        black_box(build_lights(&caster, &lights, &VolumeOptions::DEFAULT).len())
                    })
                })
            });
            let mut batch = LightBatch::default();
            g.bench_function(format!("batch8_{threads}"), |b| {
                b.iter(|| {
                    pool.install(|| {
                        black_box(batch.build(&caster, &lights, &VolumeOptions::DEFAULT).len())
                    })
                })
            });
            let mut builder = VolumeBuilder::new();
            let mut out = shadow_volume::volume::VolumeBuffers::default();
            g.bench_function(format!("pass_{threads}"), |b| {
                b.iter(|| {
                    pool.install(|| {
                        black_box(
                            builder
                                .build(&caster, lights[0], &VolumeOptions::DEFAULT, &mut out)
                                .map(|s| s.triangles),
                        )
                    })
                })
            });
            let nocaps = VolumeOptions::DEFAULT.with_caps(Caps::None);
            g.bench_function(format!("pass_nocaps_{threads}"), |b| {
                b.iter(|| {
                    pool.install(|| {
                        black_box(
                            builder
                                .build(&caster, lights[0], &nocaps, &mut out)
                                .map(|s| s.triangles),
                        )
                    })
                })
            });
            g.bench_function(format!("caster_new_{threads}"), |b| {
                b.iter_with_large_drop(|| pool.install(|| Caster::new(black_box(&mesh))))
            });
        }
        g.finish();
        names.push((name, mesh.triangles().len()));
    }
    let all = pools[1].0.clone();
    print_table(&names, &all, since);
}

/// Reads criterion's estimates of this run (written since `since`) back
/// and prints the speed-up table.
fn print_table(names: &[(String, usize)], all: &str, since: std::time::SystemTime) {
    let median = |group: &str, f: &str| common::median_ns(&format!("parallel_{group}"), f, since);
    println!("\n| mesh | triangles | contender | 1 thread ms | {all} ms | speed-up |");
    println!("|---|---:|---|---:|---:|---:|");
    for (n, tris) in names {
        for f in [
            "refit",
            "lights8",
            "batch8",
            "pass",
            "pass_nocaps",
            "caster_new",
        ] {
            let (one, many) = (
                median(n, &format!("{f}_1t")),
                median(n, &format!("{f}_{all}")),
            );
            let ms = |t: Option<f64>| t.map_or("-".into(), |t| format!("{:.1}", t / 1e6));
            let up = match (one, many) {
                (Some(a), Some(b)) => format!("{:.2}", a / b),
                _ => "-".into(),
            };
            println!("| {n} | {tris} | {f} | {} | {} | {up} |", ms(one), ms(many));
        }
    }
    // the refit target: Caster::new / refit, each on the same pool
    println!("\n| mesh | triangles | new / refit, 1 thread | new / refit, {all} |");
    println!("|---|---:|---:|---:|");
    for (n, tris) in names {
        let ratio = |t: &str| match (
            median(n, &format!("caster_new_{t}")),
            median(n, &format!("refit_{t}")),
        ) {
            (Some(a), Some(b)) => format!("{:.2}", a / b),
            _ => "-".into(),
        };
        println!("| {n} | {tris} | {} | {} |", ratio("1t"), ratio(all));
    }
}

criterion::criterion_group!(benches, bench);
criterion::criterion_main!(benches);
