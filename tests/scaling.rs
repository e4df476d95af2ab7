//! No quadratic paths: each case of issue 11's "Time" list at a size where
//! a quadratic algorithm takes minutes, with a bound a linear one meets many
//! times over (the dev profile, a loaded 2-core machine). Release figures
//! are in `docs/robustness.md`.

use std::time::{Duration, Instant};

use glam::Vec3;
use shadow_volume::mesh::weld_within;
use shadow_volume::volume::silhouette_loops;
use shadow_volume::Mesh;
use shadow_volume::{Caster, Light, Scheme, VolumeBuilder, VolumeOptions};

/// Far above what a near-linear path needs here, far below what the
/// quadratic ones measured on main (59 s, 89 s, 45 s in release).
const BOUND: Duration = Duration::from_secs(30);

fn timed<T>(what: &str, f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let out = f();
    let took = t.elapsed();
    eprintln!("{what}: {took:?}");
    assert!(took < BOUND, "{what} took {took:?} (quadratic?)");
    out
}

/// Builds the robust volume and traces its silhouette loops.
fn loops_of(mesh: &Mesh) -> usize {
    let caster = Caster::new(mesh);
    let mut builder = VolumeBuilder::new();
    let light = Light::point(Vec3::new(1.0, 2.0, 6.0)).unwrap();
    let opts = VolumeOptions::DEFAULT.with_scheme(Scheme::Robust);
    builder.build_buffers(&caster, light, &opts).unwrap();
    silhouette_loops(builder.silhouette()).len()
}

#[test]
fn same_triangle_many_times_traces_in_linear_time() {
    // Each edge has multiplicity 2·n: n·2 directed edges at each vertex
    // (main: 59 s for n = 300,000 in release).
    let n = 300_000;
    let mesh = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 2]; n]).unwrap();
    let loops = timed("same triangle ×300k", || loops_of(&mesh));
    assert!(loops >= 1);
}

#[test]
fn huge_polygon_traces_in_linear_time() {
    // One 300,000-vertex fan-triangulated polygon (main: 7.3 s in release).
    let n = 300_000u32;
    let positions = (0..n)
        .map(|i| {
            let a = std::f32::consts::TAU * i as f32 / n as f32;
            Vec3::new(a.cos(), a.sin(), 0.0)
        })
        .collect();
    let triangles = (1..n - 1).map(|k| [0, k, k + 1]).collect();
    let mesh = Mesh::new(positions, triangles).unwrap();
    let loops = timed("300k-vertex polygon", || loops_of(&mesh));
    assert!(loops >= 1);
}

#[test]
fn weld_of_one_dense_cell_is_linear() {
    // 200,001 distinct points within 5 of each other, welded at 10: one
    // grid cell on main (89 s for the 100k-triangle fan in release).
    let mut s = 1u32;
    let mut next = || {
        s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (s >> 8) as f32 / (1u32 << 24) as f32 * 2.8
    };
    let pts: Vec<Vec3> = (0..200_001)
        .map(|_| Vec3::new(next(), next(), next()))
        .collect();
    let w = timed("weld 200k points in one cell", || {
        weld_within(&pts, 10.0).unwrap()
    });
    assert_eq!(w.positions.len(), 1);
}

#[test]
fn weld_of_huge_coordinates_is_linear() {
    // Coordinates near 1e30, distance 1e-30: the cell index saturated on
    // main (45 s for 60,000 vertices in release). Consecutive f32 values,
    // so no two are within the distance.
    let mut x = 1e30f32;
    let pts: Vec<Vec3> = (0..200_000)
        .map(|_| {
            x = f32::from_bits(x.to_bits() + 1);
            Vec3::new(x, 1e30, 1e30)
        })
        .collect();
    let w = timed("weld 200k points near 1e30", || {
        weld_within(&pts, 1e-30).unwrap()
    });
    assert_eq!(w.positions.len(), pts.len());
}

#[test]
fn weld_of_two_dense_clusters_just_apart_is_fast() {
    // Two clusters of 50,000 points in neighbouring cells, 1.2·d apart:
    // every cross pair is out of range, which the bounding boxes prove
    // without comparing pairs.
    let d = 1.0f32;
    let mut pts = Vec::new();
    for i in 0..50_000 {
        let t = i as f32 / 50_000.0 * 0.1;
        pts.push(Vec3::new(t, t, t));
        pts.push(Vec3::new(1.3 + t, t, t));
    }
    let w = timed("weld two clusters", || weld_within(&pts, d).unwrap());
    assert_eq!(w.positions.len(), 2);
}

/// A cone whose rim — the one hole — is a square of `n` points: four
/// collinear runs of `n / 4`, slightly bent by `bend` (0: exactly straight
/// in f32 where the coordinates allow), the apex below it.
#[cfg(feature = "repair")]
fn cone_with_square_rim(n: u32, offset: Vec3, bend: f32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let side = n / 4;
    let mut positions = Vec::with_capacity(n as usize + 1);
    for s in 0..4 {
        for i in 0..side {
            let t = i as f32 / side as f32;
            let wobble = bend * (i as f32 * 0.37).sin();
            let (x, y) = match s {
                0 => (t, wobble),
                1 => (1.0 + wobble, t),
                2 => (1.0 - t, 1.0 + wobble),
                _ => (wobble, 1.0 - t),
            };
            positions.push(offset + Vec3::new(x, y, 0.0));
        }
    }
    let rim = positions.len() as u32;
    positions.push(offset + Vec3::new(0.5, 0.5, -1.0));
    // the rim runs counter-clockwise seen from above; the cone's faces
    // face outward (down and out), so the hole's patch faces up
    let triangles = (0..rim).map(|i| [rim, (i + 1) % rim, i]).collect();
    (positions, triangles)
}

/// `repair` on one hole of ~100,000 edges of long collinear runs took
/// 39–78 s (12.5k edges 0.9 s, 25k 3.5 s, 50k 13.8 s: quadratic), two such
/// holes 94 s: the loop's points went into the triangulation one by one in
/// loop order. Now one bulk load per hole; two holes at the per-hole cap.
#[cfg(feature = "repair")]
#[test]
fn filling_holes_at_the_cap_is_n_log_n() {
    use shadow_volume::repair::{repair, RepairOptions, MAX_HOLE_EDGES};
    let n = MAX_HOLE_EDGES as u32;
    let (mut positions, mut triangles) = cone_with_square_rim(n, Vec3::ZERO, 0.0);
    // the second hole: near-coincident points, bent by 1e-6
    let (p2, t2) = cone_with_square_rim(n, Vec3::new(3.0, 0.0, 0.0), 1e-6);
    let base = positions.len() as u32;
    positions.extend(p2);
    triangles.extend(t2.iter().map(|t| t.map(|v| v + base)));
    let mesh = Mesh::new(positions, triangles).unwrap();
    let (fixed, report) = timed("two 100k-edge holes", || {
        repair(&mesh, &RepairOptions::DEFAULT).unwrap()
    });
    assert_eq!(report.holes_filled, 2, "{report:?}");
    assert!(report.topology.closed_outward(), "{report:?}");
    assert_eq!(fixed.triangles().len(), 2 * (2 * n as usize - 2));
}
