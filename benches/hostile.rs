//! Issue 11's worst cases for time, at several sizes, so that linear
//! growth is visible in criterion's report (each size is 4× the last; a
//! quadratic path would take 16× as long):
//!
//! - `weld_dense_cell/N`: `weld_within(…, 10.0)` on N distinct points all
//!   within 5 of each other (main: one grid cell, all pairs compared);
//! - `weld_huge/N`: N consecutive `f32` values near 1e30 welded at 1e-30
//!   (main: the cell index saturated);
//! - `loops_same_triangle/N`: the robust volume of one triangle repeated N
//!   times and its silhouette loops (main: a rescan of used edges per
//!   step);
//! - `check_closed_grid/N`: the verifier's closedness check on the volume
//!   of an N-triangle grid.
//!
//! `cargo bench --bench hostile`; the CLI figures are in
//! `docs/hostile-input.md`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, SamplingMode, Throughput};
use glam::Vec3;
use shadow_volume::mesh::weld_within;
use shadow_volume::volume::silhouette_loops;
use shadow_volume::watertight::check_closed;
use shadow_volume::Mesh;
use shadow_volume::{Caster, Light, Scheme, VolumeBuilder, VolumeOptions};

fn dense(n: usize) -> Vec<Vec3> {
    let mut s = 1u32;
    let mut next = || {
        s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (s >> 8) as f32 / (1u32 << 24) as f32 * 2.8
    };
    (0..n).map(|_| Vec3::new(next(), next(), next())).collect()
}

fn huge(n: usize) -> Vec<Vec3> {
    let mut x = 1e30f32;
    (0..n)
        .map(|_| {
            x = f32::from_bits(x.to_bits() + 1);
            Vec3::new(x, 1e30, 1e30)
        })
        .collect()
}

fn grid(side: u32) -> Mesh {
    let positions = (0..side * side)
        .map(|k| {
            let (i, j) = ((k / side) as f32, (k % side) as f32);
            Vec3::new(i, j, (i * 0.1).sin() * (j * 0.1).cos())
        })
        .collect();
    let mut triangles = Vec::new();
    for i in 0..side - 1 {
        for j in 0..side - 1 {
            let a = i * side + j;
            triangles.push([a, a + side, a + side + 1]);
            triangles.push([a, a + side + 1, a + 1]);
        }
    }
    Mesh::new(positions, triangles).expect("grid")
}

fn robust(mesh: &Mesh) -> (Vec<[f32; 4]>, Vec<u32>, usize) {
    let caster = Caster::new(mesh);
    let mut b = VolumeBuilder::new();
    let light = Light::point(Vec3::new(1.0, 2.0, 60.0)).expect("light");
    let opts = VolumeOptions::DEFAULT.with_scheme(Scheme::Robust);
    let v = b.build_buffers(&caster, light, &opts).expect("volume");
    let loops = silhouette_loops(b.silhouette()).len();
    (v.positions.clone(), v.indices.clone(), loops)
}

fn main() {
    let mut c = Criterion::default()
        .configure_from_args()
        .sample_size(10)
        .measurement_time(Duration::from_secs(3));
    for n in [12_500usize, 50_000, 200_000] {
        let mut g = c.benchmark_group("weld_dense_cell");
        g.sampling_mode(SamplingMode::Flat)
            .throughput(Throughput::Elements(n as u64));
        let pts = dense(n);
        g.bench_function(n.to_string(), |b| {
            b.iter(|| weld_within(black_box(&pts), 10.0))
        });
        g.finish();
        let mut g = c.benchmark_group("weld_huge");
        g.sampling_mode(SamplingMode::Flat)
            .throughput(Throughput::Elements(n as u64));
        let pts = huge(n);
        g.bench_function(n.to_string(), |b| {
            b.iter(|| weld_within(black_box(&pts), 1e-30))
        });
        g.finish();
        let mut g = c.benchmark_group("loops_same_triangle");
        g.sampling_mode(SamplingMode::Flat)
            .throughput(Throughput::Elements(n as u64));
        let mesh = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 2]; n]).expect("mesh");
        g.bench_function(n.to_string(), |b| b.iter(|| robust(black_box(&mesh)).2));
        g.finish();
    }
    for side in [128u32, 256, 512] {
        let mesh = grid(side);
        let (positions, indices, _) = robust(&mesh);
        let t = mesh.triangles().len();
        let mut g = c.benchmark_group("check_closed_grid");
        g.sampling_mode(SamplingMode::Flat)
            .throughput(Throughput::Elements(t as u64));
        g.bench_function(t.to_string(), |b| {
            b.iter(|| check_closed(black_box(&positions), black_box(&indices)).defect_count)
        });
        g.finish();
    }
    c.final_summary();
}
