//! Facing + silhouette + side quads, per precision, against two reference
//! points measured in the same run:
//!
//! - `streaming_bound`: one plain pass over the arrays the pipeline reads
//!   in full — the per-face planes and the per-edge face pairs (plus the
//!   CSR lists of boundary and non-manifold edges) — summing them and
//!   writing one byte per face. No algorithm can read its input faster.
//! - `textbook`: the classic loop in which every edge recomputes both of
//!   its faces' facing from the vertices (`f32`) and emits a quad when they
//!   differ; no facing cache, manifold edges only.
//! - `fast` / `f64` / `exact`: [`VolumeBuilder::build`] with
//!   [`Caps::None`] into reused [`VolumeBuffers`]: facing, silhouette
//!   multiplicities and side quads written as GPU-ready buffers.
//!
//! Inputs: a procedural torus of about 1M triangles and closed real meshes
//! from `../shared/data` (skipped with a note when absent). Targets
//! (issue 3): `exact` within 2× of `streaming_bound`, `exact` within 1.3× of
//! `fast` on the real meshes. The table printed at the end is what
//! `docs/performance.md` shows.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, Throughput};
use glam::Vec3;
use shadow_volume::volume::{Caps, VolumeBuffers};
use shadow_volume::{shapes, Caster, Light, Mesh, Precision, VolumeBuilder, VolumeOptions};

const REAL: [(&str, &str); 3] = [
    ("bunny", "GeometryCollective__fieldgen/data/bunny.obj"),
    ("dragon", "rohan-sawhney__correspondence/data/dragon.obj"),
    ("bumpy_cube", "libigl__libigl-tutorial-data/bumpy-cube.obj"),
];

fn inputs() -> Vec<(String, Mesh)> {
    let mut v = vec![(
        "torus_1m".to_string(),
        shapes::torus(Vec3::ZERO, 2.0, 0.6, 1024, 512),
    )];
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data"));
    for (name, rel) in REAL {
        match shadow_volume::load::load_file(&dir.join(rel)) {
            Ok(s) => v.push((name.to_string(), s.mesh)),
            Err(e) => {
                eprintln!("note: skipping {name} ({e}); ../shared/data is needed for real meshes")
            }
        }
    }
    v
}

fn light_for(mesh: &Mesh) -> Light {
    let (lo, hi) = mesh.bounds().unwrap_or((Vec3::ZERO, Vec3::ONE));
    let c = (lo + hi) * 0.5;
    Light::point(c + (hi - lo) * Vec3::new(0.4, 0.7, 1.3)).unwrap()
}

/// Reads every array the pipeline reads, once, in order.
fn streaming_bound(caster: &Caster, out: &mut Vec<i8>) -> u64 {
    let planes = caster.planes().planes();
    out.clear();
    out.extend(
        planes
            .iter()
            .map(|p| (p[0] + p[1] + p[2] + p[3] > 0.0) as i8),
    );
    let fans = caster.edge_faces();
    let mut acc = 0u64;
    for p in fans.pairs() {
        acc = acc.wrapping_add(p[0] as u64 ^ p[1] as u64);
    }
    for &o in fans.offsets() {
        acc = acc.wrapping_add(o as u64);
    }
    for &e in fans.entries() {
        acc ^= e as u64;
    }
    acc
}

/// Every edge recomputes both faces' facing from the vertices.
fn textbook(caster: &Caster, light: Vec3, out: &mut Vec<[u32; 4]>) -> usize {
    out.clear();
    let adj = caster.adjacency();
    let pos = adj.positions();
    let tris = adj.triangles();
    let lit = |f: usize| {
        let t = tris[f];
        let (a, b, c) = (pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
        (b - a).cross(c - a).dot(light - a) > 0.0
    };
    for (e, &[u, v]) in adj.edges().iter().enumerate() {
        if let &[h0, h1] = adj.edge_fan(e) {
            let (f0, f1) = ((h0 / 3) as usize, (h1 / 3) as usize);
            if lit(f0) != lit(f1) {
                out.push([u, v, u, v]);
            }
        }
    }
    out.len()
}

fn bench(c: &mut Criterion) {
    let mut results = Vec::new();
    for (name, mesh) in inputs() {
        let caster = Caster::new(&mesh);
        let light = light_for(&mesh);
        let mut g = c.benchmark_group(format!("silhouette/{name}"));
        g.throughput(Throughput::Elements(mesh.triangles().len() as u64));
        let big = mesh.triangles().len() > 200_000;
        g.sample_size(if big { 10 } else { 30 });
        g.measurement_time(Duration::from_secs(if big { 4 } else { 2 }));
        g.warm_up_time(Duration::from_millis(500));
        let mut bytes = Vec::new();
        g.bench_function("streaming_bound", |b| {
            b.iter(|| black_box(streaming_bound(&caster, &mut bytes)))
        });
        let mut quads = Vec::new();
        let lp = light.homogeneous().truncate();
        g.bench_function("textbook", |b| {
            b.iter(|| black_box(textbook(&caster, lp, &mut quads)))
        });
        let mut builder = VolumeBuilder::new();
        let mut out = VolumeBuffers::default();
        for p in [Precision::Fast, Precision::F64, Precision::Exact] {
            let opts = VolumeOptions::DEFAULT
                .with_precision(p)
                .with_caps(Caps::None);
            g.bench_function(p.name(), |b| {
                b.iter(|| {
                    black_box(
                        builder
                            .build(&caster, light, &opts, &mut out)
                            .map(|s| s.side_quads),
                    )
                })
            });
        }
        g.finish();
        results.push(name);
    }
    print_table(&results);
}

/// Reads criterion's estimates back and prints the ratio table.
fn print_table(names: &[String]) {
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/target/criterion"));
    let median = |group: &str, f: &str| -> Option<f64> {
        let p = root
            .join(format!("silhouette_{group}"))
            .join(f)
            .join("new/estimates.json");
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p).ok()?).ok()?;
        v["median"]["point_estimate"].as_f64()
    };
    println!("\n| mesh | streaming bound | textbook | fast | f64 | exact | exact / bound | exact / fast |");
    println!("|---|---|---|---|---|---|---|---|");
    for n in names {
        let ms = |f| median(n, f).map_or("-".into(), |t| format!("{:.3} ms", t / 1e6));
        let ratio = |a, b| match (median(n, a), median(n, b)) {
            (Some(x), Some(y)) => format!("{:.2}", x / y),
            _ => "-".into(),
        };
        println!(
            "| {n} | {} | {} | {} | {} | {} | {} | {} |",
            ms("streaming_bound"),
            ms("textbook"),
            ms("fast"),
            ms("f64"),
            ms("exact"),
            ratio("exact", "streaming_bound"),
            ratio("exact", "fast")
        );
    }
}

criterion::criterion_group!(benches, bench);
criterion::criterion_main!(benches);
