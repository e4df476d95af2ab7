//! `scaling`: time per triangle against triangle count, 1k … 4M, log-log,
//! measured here in one run: tori of `4·n²` triangles exploded into
//! triangle soups (every contender welds), for
//!
//! - `adjacency (ours)`: `Adjacency::new` (exact weld + half-edges + fans),
//! - `meshopt`: `generate_adjacency_indices` (welds by hash),
//! - `parry3d`: `TriMesh::set_flags(MERGE_DUPLICATE_VERTICES |
//!   HALF_EDGE_TOPOLOGY)` on a mesh built beforehand (its BVH not timed),
//! - `Caster::new` (weld, adjacency, planes with bounds, clusters),
//! - `per-light pass`: `build_buffers` for one point light, exact, both
//!   caps, the builder's memory warm.
//!
//! Each is run until 0.4 s or 15 runs have passed (at least 3 runs); the
//! median is reported.

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use glam::Vec3;
use parry3d::shape::{TriMesh, TriMeshFlags};
use plotters::prelude::*;
use shadow_volume::mesh::shapes;
use shadow_volume::{Adjacency, Caster, Light, VolumeBuilder, VolumeOptions};

use super::plot;
use super::Error;

/// The contenders, in legend order.
pub const WHAT: [&str; 5] = [
    "adjacency (ours)",
    "meshopt adjacency",
    "parry3d topology",
    "Caster::new",
    "per-light pass",
];

/// One measurement.
#[derive(Debug, Clone)]
pub struct Row {
    pub triangles: usize,
    pub what: &'static str,
    pub seconds: f64,
    pub runs: usize,
}

fn median_time(mut f: impl FnMut()) -> (f64, usize) {
    let mut times = Vec::new();
    let start = Instant::now();
    while times.len() < 3 || (start.elapsed() < Duration::from_millis(400) && times.len() < 15) {
        let t = Instant::now();
        f();
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], times.len())
}

/// Measures every contender on every size up to `max` triangles.
pub fn measure(max: usize) -> Vec<Row> {
    let flags = TriMeshFlags::MERGE_DUPLICATE_VERTICES.union(TriMeshFlags::HALF_EDGE_TOPOLOGY);
    let mut rows = Vec::new();
    let mut n = 16u32;
    while 4 * (n as usize).pow(2) <= max {
        let torus = shapes::torus(Vec3::ZERO, 2.0, 0.5, 2 * n, n);
        let soup = shapes::explode(&torus);
        let nf = soup.triangles().len();
        let indices: Vec<u32> = soup.triangles().iter().flatten().copied().collect();
        let mut push = |what, (seconds, runs)| {
            eprintln!(
                "{nf:>8} triangles  {what:<20} {:>9.3} ms  {:>7.1} ns/triangle  ({runs} runs)",
                seconds * 1e3,
                seconds * 1e9 / nf as f64
            );
            rows.push(Row {
                triangles: nf,
                what,
                seconds,
                runs,
            });
        };
        push(
            WHAT[0],
            median_time(|| {
                black_box(Adjacency::new(black_box(&soup)));
            }),
        );
        let bytes: &[u8] = bytemuck::cast_slice(soup.positions());
        let adapter = meshopt::VertexDataAdapter::new(bytes, std::mem::size_of::<Vec3>(), 0)
            .expect("tightly packed positions");
        push(
            WHAT[1],
            median_time(|| {
                black_box(meshopt::generate_adjacency_indices(&indices, &adapter));
            }),
        );
        let pv: Vec<parry3d::math::Vector> = soup
            .positions()
            .iter()
            .map(|p| parry3d::math::Vector::new(p.x, p.y, p.z))
            .collect();
        let base = TriMesh::new(pv, soup.triangles().to_vec()).expect("a non-empty mesh");
        let mut total = 0.0;
        let mut runs = 0;
        while runs < 3 || (total < 0.4 && runs < 15) {
            let mut m = base.clone();
            let t = Instant::now();
            m.set_flags(flags).expect("parry3d accepts the torus");
            total += t.elapsed().as_secs_f64();
            runs += 1;
            black_box(m);
        }
        push(WHAT[2], (total / runs as f64, runs));
        drop(base);
        push(
            WHAT[3],
            median_time(|| {
                black_box(Caster::new(black_box(&soup)));
            }),
        );
        let caster = Caster::new(&soup);
        let mut builder = VolumeBuilder::new();
        let light = Light::point(Vec3::new(1.0, 2.0, 6.0)).expect("a light");
        push(
            WHAT[4],
            median_time(|| {
                let v = builder
                    .build_buffers(&caster, light, &VolumeOptions::DEFAULT)
                    .expect("the volume builds");
                black_box(v);
            }),
        );
        n *= 2;
    }
    rows
}

/// `triangles,what,seconds,ns_per_triangle,runs`.
pub fn write_csv(rows: &[Row], path: &Path) -> Result<(), Error> {
    let mut s = String::from("triangles,what,seconds,ns_per_triangle,runs\n");
    for r in rows {
        s += &format!(
            "{},{},{:.6e},{:.2},{}\n",
            r.triangles,
            r.what,
            r.seconds,
            r.seconds * 1e9 / r.triangles as f64,
            r.runs
        );
    }
    std::fs::write(path, s)?;
    Ok(())
}

/// Reads what [`write_csv`] wrote.
pub fn read_csv(path: &Path) -> Result<Vec<Row>, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut rows = Vec::new();
    for line in text.lines().skip(1).filter(|l| !l.is_empty()) {
        let f: Vec<&str> = line.split(',').collect();
        let [triangles, what, seconds, _, runs] = f[..] else {
            return Err(format!("{}: bad line {line:?}", path.display()).into());
        };
        let what = WHAT
            .iter()
            .find(|w| **w == what)
            .ok_or_else(|| format!("unknown contender {what:?}"))?;
        rows.push(Row {
            triangles: triangles.parse()?,
            what,
            seconds: seconds.parse()?,
            runs: runs.parse()?,
        });
    }
    Ok(rows)
}

/// Draws ns per triangle against triangles, one line per contender.
pub fn draw(rows: &[Row], out: &Path) -> Result<(), Error> {
    let ns = |r: &Row| r.seconds * 1e9 / r.triangles as f64;
    let xs = plot::log_range(rows.iter().map(|r| r.triangles as f64));
    let ys = plot::log_range(rows.iter().map(ns));
    let cpu = std::thread::available_parallelism().map_or(1, |n| n.get());
    plot::render(out, |root| {
        let caption = format!("time per triangle, triangle soups of tori (release, {cpu} threads available, single-threaded build)");
        let mut chart = plot::log_log(
            root,
            plot::Frame::FULL,
            &caption,
            xs,
            ys,
            "triangles",
            "ns per triangle (median)",
        )?;
        for (k, what) in WHAT.iter().enumerate() {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.what == *what)
                .map(|r| (r.triangles as f64, ns(r)))
                .collect();
            plot::line(&mut chart, &pts, k, plot::colour(k), what)?;
        }
        plot::legend(&mut chart, SeriesLabelPosition::UpperLeft)
    })
}
