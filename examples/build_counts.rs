//! The deterministic side of `docs/performance.md`'s issue-9 figures: what
//! the clustered pass decides (the census), and one build case repeated
//! for an instruction count.
//!
//! ```text
//! cargo run --release --example build_counts -- MESH|wavy            # census
//! cargo build --release --example build_counts
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     --toggle-collect='*build_case*' \
//!     target/release/examples/build_counts MESH|wavy CASE             # Ir of 5 builds
//! ```
//!
//! `MESH` is an OBJ/glTF path (e.g. `../shared/data/alecjacobson__common-3d-test-models/data/ogre.obj`)
//! or `wavy` / `wavy_1m` (the wavy torus of 262,144 / 1,048,576
//! triangles, as in the benches); `CASE` is one of `fast`,
//! `exact`, `fast_clusters`, `exact_clusters`, `inside_full`,
//! `inside_clusters` — the silhouette bench's contenders with the same
//! lights and `Caps::None` — or `caps` (`exact_clusters` with both caps,
//! the default options: the parallel bench's `pass`).

use glam::Vec3;
use shadow_volume::volume::{Caps, ClusterState, Scan, VolumeBuffers};
use shadow_volume::{mesh::shapes, Caster, Light, Mesh, Precision, VolumeBuilder, VolumeOptions};

/// One build, kept out of line so that callgrind can count it alone.
#[inline(never)]
fn build_case(
    builder: &mut VolumeBuilder,
    caster: &Caster,
    light: Light,
    options: &VolumeOptions,
    out: &mut VolumeBuffers,
) -> usize {
    builder
        .build(caster, light, options, out)
        .map_or(0, |s| s.side_quads)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map_or("wavy", String::as_str);
    let wavy = |nu, nv| shapes::wavy_torus(Vec3::ZERO, 2.0, 0.6, nu, nv, 0.1, 8);
    let mesh: Mesh = match which {
        "wavy" => wavy(512, 256),
        "wavy_1m" => wavy(1024, 512),
        path => shadow_volume::io::load::load_file(std::path::Path::new(path))?.mesh,
    };
    let caster = Caster::new(&mesh);
    let (lo, hi) = mesh.bounds().ok_or("the mesh has no vertices")?;
    let centre = (lo + hi) * 0.5;
    let outside = Light::point(centre + (hi - lo) * Vec3::new(0.4, 0.7, 1.3))?;
    let inside = Light::point(centre)?;
    let Some(case) = args.get(2) else {
        census(&caster, outside);
        return Ok(());
    };
    let (precision, scan, light) = match case.as_str() {
        "fast" => (Precision::Fast, Scan::Full, outside),
        "exact" => (Precision::Exact, Scan::Full, outside),
        "fast_clusters" => (Precision::Fast, Scan::Clusters, outside),
        "exact_clusters" => (Precision::Exact, Scan::Clusters, outside),
        "inside_full" => (Precision::Exact, Scan::Full, inside),
        "inside_clusters" => (Precision::Exact, Scan::Clusters, inside),
        "caps" => (Precision::Exact, Scan::Clusters, outside),
        other => return Err(format!("unknown case {other}").into()),
    };
    let caps = if case == "caps" {
        Caps::Both
    } else {
        Caps::None
    };
    let options = VolumeOptions::DEFAULT
        .with_precision(precision)
        .with_scan(scan)
        .with_caps(caps);
    let (mut builder, mut out) = (VolumeBuilder::new(), VolumeBuffers::default());
    let quads: usize = (0..5)
        .map(|_| build_case(&mut builder, &caster, light, &options, &mut out))
        .sum();
    println!("{case}: {} side quads a build", quads / 5);
    Ok(())
}

/// Clusters decided by their one test, undecided ones whose faces all
/// came out alike, mixed ones, and the faces the per-face test saw.
fn census(caster: &Caster, light: Light) {
    let mut builder = VolumeBuilder::new();
    let mut out = VolumeBuffers::default();
    let stats = builder.build(
        caster,
        light,
        &VolumeOptions::DEFAULT.with_caps(Caps::None),
        &mut out,
    );
    let facing = builder.facing();
    let clusters = caster.clusters();
    let (mut decided, mut alike, mut mixed, mut per_face) = (0, 0, 0, 0);
    for c in 0..clusters.len() {
        let faces = clusters.faces(c);
        if clusters.classify(c, light) != ClusterState::Mixed {
            decided += 1;
            continue;
        }
        per_face += faces.len();
        let first = facing[faces.start];
        if facing[faces].iter().all(|&f| f == first) {
            alike += 1;
        } else {
            mixed += 1;
        }
    }
    let n = clusters.len().max(1) as f64;
    let pct = |k: usize| 100.0 * k as f64 / n;
    println!(
        "faces {} | clusters {} | decided {decided} ({:.1} %) | undecided, alike {alike} ({:.1} %) | mixed {mixed} ({:.1} %) | per-face {per_face} ({:.1} % of faces) | silhouette edges {}",
        facing.len(),
        clusters.len(),
        pct(decided),
        pct(alike),
        pct(mixed),
        100.0 * per_face as f64 / facing.len().max(1) as f64,
        stats.map_or(0, |s| s.silhouette_edges),
    );
}
