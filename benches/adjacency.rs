//! Exact weld + adjacency against peers, on triangle soups.
//!
//! Every contender gets a *triangle soup* (each triangle has its own three
//! vertices, as STL files and seam-split loaders produce), so position
//! welding does real work, and is timed from the same prepared input:
//!
//! - `ours`: [`Adjacency::new`], i.e. `weld_exact` (bit-exact positions) +
//!   remapped triangles + exact zero-area test per face + the full half-edge
//!   structure (twins, edge ids, sorted edge list, edge fans).
//! - `parry3d`: `TriMesh::set_flags(MERGE_DUPLICATE_VERTICES |
//!   HALF_EDGE_TOPOLOGY)` on a `TriMesh` built beforehand, so its BVH build
//!   is *not* timed (the flags change no triangle count, so parry does not
//!   rebuild it): duplicate merging by hash map + half-edge topology.
//! - `meshopt`: `generate_adjacency_indices`, the 6-index-per-triangle
//!   adjacency buffer; it welds by position internally (hash table) and
//!   finds each edge's opposite vertex.
//! - `ours_weld`: `weld_exact` alone, for context.
//!
//! Outputs are returned from the timed closure (`iter_batched`), so their
//! deallocation is not timed for anyone. Inputs: a procedural torus of about
//! 1M triangles plus closed real meshes from `../shared/data` (skipped with a
//! note when that folder is absent). After the run the bench prints a
//! markdown table of medians and ratios read back from criterion's output,
//! which is what `docs/performance.md` shows.

mod common;

use std::hint::black_box;
use std::path::PathBuf;
use std::time::{Duration, SystemTime};

use criterion::{BatchSize, Criterion, SamplingMode, Throughput};
use glam::Vec3;
use parry3d::shape::{TriMesh, TriMeshFlags};
use shadow_volume::mesh::weld_exact;
use shadow_volume::{mesh::shapes, Adjacency, Mesh};

/// Torus resolution: `2 · NU · NV` = 1,048,576 triangles.
const NU: u32 = 1024;
const NV: u32 = 512;

/// Closed real meshes (see `../shared/data/SOURCES.md`): `(name, path)`.
/// (`beast.obj` is not used: after tobj's triangulation of its 5- and
/// 6-gons two edges carry four faces, and parry3d's topology rejects it.)
const REAL: [(&str, &str); 3] = [
    ("bunny", "GeometryCollective__fieldgen/data/bunny.obj"),
    ("dragon", "rohan-sawhney__correspondence/data/dragon.obj"),
    ("bumpy_cube", "libigl__libigl-tutorial-data/bumpy-cube.obj"),
];

const CONTENDERS: [&str; 4] = ["ours", "parry3d", "meshopt", "ours_weld"];

fn data_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data"))
}

#[cfg(feature = "obj")]
fn load_obj(path: &std::path::Path) -> Option<Mesh> {
    // tobj has feature-gated fields (`merging`, `reordering`); the update
    // keeps this compiling if a feature ever turns them on.
    #[allow(clippy::needless_update)]
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let (models, _materials) = match tobj::load_obj(path, &opts) {
        Ok(r) => r,
        Err(e) => {
            println!("note: cannot load {}: {e}; skipped", path.display());
            return None;
        }
    };
    let mut mesh = Mesh::default();
    for m in models {
        let part = Mesh::from_vec3_slices(
            &m.mesh
                .positions
                .chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2]))
                .collect::<Vec<_>>(),
            &m.mesh.indices,
        )
        .ok()?;
        mesh.append(&part).ok()?;
    }
    Some(mesh)
}

#[cfg(not(feature = "obj"))]
fn load_obj(path: &std::path::Path) -> Option<Mesh> {
    println!("note: feature `obj` is off, {} skipped", path.display());
    None
}

/// The benchmark inputs, all exploded into triangle soups.
fn inputs() -> Vec<(String, Mesh)> {
    let mut out = Vec::new();
    let dir = data_dir();
    if dir.is_dir() {
        for (name, rel) in REAL {
            if let Some(m) = load_obj(&dir.join(rel)) {
                out.push((name.to_string(), shapes::explode(&m)));
            }
        }
    } else {
        println!(
            "note: {} not found; real meshes skipped, torus only",
            dir.display()
        );
    }
    let torus = shapes::torus(Vec3::ZERO, 2.0, 0.5, NU, NV);
    out.push(("torus_1M".to_string(), shapes::explode(&torus)));
    out
}

fn to_parry(mesh: &Mesh) -> (Vec<parry3d::math::Vector>, Vec<[u32; 3]>) {
    let v = mesh
        .positions()
        .iter()
        .map(|p| parry3d::math::Vector::new(p.x, p.y, p.z))
        .collect();
    (v, mesh.triangles().to_vec())
}

const PARRY_FLAGS: TriMeshFlags =
    TriMeshFlags::MERGE_DUPLICATE_VERTICES.union(TriMeshFlags::HALF_EDGE_TOPOLOGY);

fn meshopt_adjacency(indices: &[u32], positions: &[Vec3]) -> Vec<u32> {
    let bytes: &[u8] = bytemuck::cast_slice(positions);
    let adapter = meshopt::VertexDataAdapter::new(bytes, std::mem::size_of::<Vec3>(), 0)
        .expect("tightly packed Vec3 positions");
    meshopt::generate_adjacency_indices(indices, &adapter)
}

/// Untimed check that every contender sees the same welded topology.
fn sanity(name: &str, soup: &Mesh, base: &TriMesh, indices: &[u32]) {
    let adj = Adjacency::new(soup);
    let mut pm = base.clone();
    let topo_ok = pm.set_flags(PARRY_FLAGS).is_ok();
    let parry_he = pm.topology().map_or(0, |t| t.half_edges.len());
    let parry_v = pm.vertices().len();
    // meshopt: an edge with a neighbour names a vertex outside the face
    let mo = meshopt_adjacency(indices, soup.positions());
    let mo_paired = mo
        .chunks_exact(6)
        .flat_map(|t| {
            let corners = [t[0], t[2], t[4]];
            [t[1], t[3], t[5]]
                .into_iter()
                .map(move |o| !corners.contains(&o))
        })
        .filter(|&paired| paired)
        .count();
    let twinned = (0..3 * adj.face_count() as u32)
        .filter(|&h| adj.twin(h) != shadow_volume::mesh::NO_TWIN)
        .count();
    println!(
        "{name}: {} tris, soup {} verts; ours: {} welded verts, {} edges, {} twinned \
         half-edges, {} degenerate; parry3d: {} verts, {} half-edges (topology ok: {}); \
         meshopt: {} edges with a neighbour",
        soup.triangles().len(),
        soup.positions().len(),
        adj.vertex_count(),
        adj.edge_count(),
        twinned,
        adj.degenerate_count(),
        parry_v,
        parry_he,
        topo_ok,
        mo_paired,
    );
    assert!(topo_ok, "{name}: parry3d rejected the topology");
    assert_eq!(parry_v, adj.vertex_count(), "{name}: weld mismatch");
}

fn bench(c: &mut Criterion, name: &str, soup: &Mesh) {
    let (pv, pi) = to_parry(soup);
    let base = TriMesh::new(pv, pi).expect("non-empty mesh");
    let indices: Vec<u32> = soup.triangles().iter().flatten().copied().collect();
    sanity(name, soup, &base, &indices);

    let nf = soup.triangles().len();
    let mut g = c.benchmark_group(format!("adjacency_{name}"));
    g.throughput(Throughput::Elements(nf as u64));
    if nf > 200_000 {
        g.sampling_mode(SamplingMode::Flat)
            .sample_size(10)
            .warm_up_time(Duration::from_secs(1))
            .measurement_time(Duration::from_secs(8));
    } else {
        g.sample_size(20)
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(3));
    }
    g.bench_function("ours", |b| {
        b.iter_batched(
            || (),
            |()| Adjacency::new(black_box(soup)),
            BatchSize::LargeInput,
        );
    });
    g.bench_function("parry3d", |b| {
        b.iter_batched(
            || base.clone(),
            |mut m| {
                let r = m.set_flags(black_box(PARRY_FLAGS));
                (m, r)
            },
            BatchSize::LargeInput,
        );
    });
    g.bench_function("meshopt", |b| {
        b.iter_batched(
            || (),
            |()| meshopt_adjacency(black_box(&indices), black_box(soup.positions())),
            BatchSize::LargeInput,
        );
    });
    g.bench_function("ours_weld", |b| {
        b.iter_batched(
            || (),
            |()| weld_exact(black_box(soup.positions())),
            BatchSize::LargeInput,
        );
    });
    g.finish();
}

fn ms(ns: Option<f64>) -> String {
    ns.map_or_else(|| "–".to_string(), |v| format!("{:.2}", v / 1e6))
}

fn ratio(peer: Option<f64>, ours: Option<f64>) -> String {
    match (peer, ours) {
        (Some(p), Some(o)) if o > 0.0 => format!("{:.2}×", p / o),
        _ => "–".to_string(),
    }
}

/// Prints the markdown table of `docs/performance.md` from this run.
fn print_table(meshes: &[(String, Mesh)], since: SystemTime) {
    println!();
    println!(
        "| mesh (soup) | triangles | ours ms | parry3d ms | meshopt ms | \
         parry3d / ours | meshopt / ours | ours weld only ms |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    for (name, soup) in meshes {
        let group = format!("adjacency_{name}");
        let [ours, parry, mo, weld] = CONTENDERS.map(|id| common::median_ns(&group, id, since));
        if ours.is_none() && parry.is_none() && mo.is_none() {
            continue;
        }
        println!(
            "| {name} | {} | {} | {} | {} | {} | {} | {} |",
            soup.triangles().len(),
            ms(ours),
            ms(parry),
            ms(mo),
            ratio(parry, ours),
            ratio(mo, ours),
            ms(weld),
        );
    }
}

fn main() {
    let start = SystemTime::now();
    let mut c = Criterion::default().configure_from_args();
    let meshes = inputs();
    for (name, soup) in &meshes {
        bench(&mut c, name, soup);
    }
    c.final_summary();
    print_table(&meshes, start);
}
