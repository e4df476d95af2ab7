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
//! - `*_clusters`: the same build with [`Scan::Clusters`] (the default):
//!   one test per face cluster, per-face work only in undecided clusters,
//!   edge ranges of uniform regions skipped — the same output bit for bit;
//! - `exact_inside_full` / `exact_inside_clusters`: a point light at the
//!   centre of the mesh's bounds, where few clusters are uniform;
//! - `caster_new` and `refit` (`Caster::set_positions` with a bent pose),
//!   with the refit's reference point `planes_f32`: the `f32` plane of
//!   every face and nothing else (what `Fast` alone would need).
//!
//! Inputs: wavy tori of about 1M and 4M triangles and real meshes from
//! `../shared/data` (skipped with a note when absent). Targets (issue 9):
//! clusters at most 0.3× the streaming bound on the grids and 0.6× on the
//! 70k–130k real meshes; inside the bounds, the full scan plus at most 10%;
//! `exact` within 1.1× of `fast`; refit ≥ 10× faster than `Caster::new`.
//! The table printed at the end is what `docs/performance.md` shows.

mod common;

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, Throughput};
use glam::Vec3;
use shadow_volume::volume::{Caps, Scan, VolumeBuffers};
use shadow_volume::{mesh::shapes, Caster, Light, Mesh, Precision, VolumeBuilder, VolumeOptions};

const REAL: [(&str, &str); 3] = [
    (
        "beast",
        "alecjacobson__common-3d-test-models/data/beast.obj",
    ),
    ("ogre", "alecjacobson__common-3d-test-models/data/ogre.obj"),
    ("bunny", "GeometryCollective__fieldgen/data/bunny.obj"),
];

fn inputs() -> Vec<(String, Mesh)> {
    let wavy = |nu, nv| shapes::wavy_torus(Vec3::ZERO, 2.0, 0.6, nu, nv, 0.1, 8);
    let mut v = vec![
        ("wavy_1m".to_string(), wavy(1024, 512)),
        ("wavy_4m".to_string(), wavy(2048, 1024)),
    ];
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data"));
    for (name, rel) in REAL {
        match shadow_volume::io::load::load_file(&dir.join(rel)) {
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

/// The refit's reference point: `f32` planes of every face of the caster,
/// what `Fast` alone would need (no `f64` plane, no error bounds, no
/// cluster bounds), into a reused array.
fn planes_f32(caster: &Caster, out: &mut Vec<[f32; 4]>) -> usize {
    let adj = caster.adjacency();
    let pos = adj.positions();
    out.clear();
    out.extend(adj.triangles().iter().map(|t| {
        let (a, b, c) = (pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
        let n = (b - a).cross(c - a);
        [n.x, n.y, n.z, -n.dot(a)]
    }));
    out.len()
}

/// A bent pose of `mesh` (every vertex moved).
fn bent(mesh: &Mesh) -> Vec<Vec3> {
    mesh.positions()
        .iter()
        .map(|p| *p + Vec3::new(0.0, 0.0, 0.05 * p.x * p.x))
        .collect()
}

fn bench(c: &mut Criterion) {
    let since = std::time::SystemTime::now();
    let mut results = Vec::new();
    for (name, mesh) in inputs() {
        let caster = Caster::new(&mesh);
        let light = light_for(&mesh);
        let (lo, hi) = caster.bounds().unwrap_or((Vec3::ZERO, Vec3::ONE));
        let inside = Light::point((lo + hi) * 0.5).unwrap();
        let mut g = c.benchmark_group(format!("silhouette/{name}"));
        g.throughput(Throughput::Elements(mesh.triangles().len() as u64));
        let big = mesh.triangles().len() > 200_000;
        g.sample_size(10);
        g.measurement_time(Duration::from_secs(if big { 3 } else { 1 }));
        g.warm_up_time(Duration::from_millis(300));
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
        let cases = [
            ("fast", Precision::Fast, Scan::Full, light),
            ("exact", Precision::Exact, Scan::Full, light),
            ("fast_clusters", Precision::Fast, Scan::Clusters, light),
            ("exact_clusters", Precision::Exact, Scan::Clusters, light),
            ("exact_inside_full", Precision::Exact, Scan::Full, inside),
            (
                "exact_inside_clusters",
                Precision::Exact,
                Scan::Clusters,
                inside,
            ),
        ];
        for (id, p, scan, l) in cases {
            let opts = VolumeOptions::DEFAULT
                .with_precision(p)
                .with_scan(scan)
                .with_caps(Caps::None);
            g.bench_function(id, |b| {
                b.iter(|| {
                    black_box(
                        builder
                            .build(&caster, l, &opts, &mut out)
                            .map(|s| s.side_quads),
                    )
                })
            });
        }
        let pose = bent(&mesh);
        let mut posed = caster.clone();
        g.bench_function("refit", |b| {
            b.iter(|| black_box(posed.set_positions(&pose)))
        });
        let mut f32_planes = Vec::new();
        g.bench_function("planes_f32", |b| {
            b.iter(|| black_box(planes_f32(&posed, &mut f32_planes)))
        });
        g.bench_function("caster_new", |b| {
            b.iter_with_large_drop(|| Caster::new(black_box(&mesh)))
        });
        g.finish();
        results.push((name, mesh.triangles().len()));
    }
    print_table(&results, since);
}

/// Reads criterion's estimates of this run (written since `since`) back
/// and prints the ratio table.
fn print_table(names: &[(String, usize)], since: std::time::SystemTime) {
    let median = |group: &str, f: &str| common::median_ns(&format!("silhouette_{group}"), f, since);
    println!("\n| mesh | triangles | bound ns/tri | fast | exact | fast clusters | exact clusters | exact clusters / bound | exact / fast (full) | exact / fast (clusters) | inside: clusters / full | refit ns/tri | f32 planes ns/tri | new ns/tri | new / refit |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (n, tris) in names {
        let per = |f| median(n, f).map_or("-".into(), |t| format!("{:.2}", t / *tris as f64));
        let ratio = |a, b| match (median(n, a), median(n, b)) {
            (Some(x), Some(y)) => format!("{:.2}", x / y),
            _ => "-".into(),
        };
        println!(
            "| {n} | {tris} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            per("streaming_bound"),
            per("fast"),
            per("exact"),
            per("fast_clusters"),
            per("exact_clusters"),
            ratio("exact_clusters", "streaming_bound"),
            ratio("exact", "fast"),
            ratio("exact_clusters", "fast_clusters"),
            ratio("exact_inside_clusters", "exact_inside_full"),
            per("refit"),
            per("planes_f32"),
            per("caster_new"),
            ratio("caster_new", "refit"),
        );
    }
}

criterion::criterion_group!(benches, bench);
criterion::criterion_main!(benches);
