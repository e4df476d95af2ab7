//! `precision`: the faces `Fast` and `F64` misclassify (facing differs from
//! `Exact`) on the tilted wall of docs/accuracy.md — 200×200 cells, 80,000
//! triangles, tilted out of every axis plane — against the point light's
//! distance from the wall's plane, 7 units beside its centre, for the wall
//! near the origin and far from it. The distance is the `f32` light's own
//! (offsets below the coordinates' resolution collapse onto the nearest
//! representable point), measured in `f64` from the plane of the wall's
//! construction.

use std::path::Path;

use glam::Vec3;
use plotters::prelude::*;
use shadow_volume::mesh::shapes;
use shadow_volume::volume::{compute_facing, FacePlanes};
use shadow_volume::{Adjacency, Light, Precision};

use super::plot;
use super::Error;

/// The wall origins.
pub const ORIGINS: [[f32; 3]; 3] = [[3.1, -2.3, 1.7], [1e4, -2e4, 3e3], [1e6, 2e6, -1e6]];

/// One light position.
#[derive(Debug, Clone)]
pub struct Row {
    pub origin: [f32; 3],
    pub offset: f32,
    pub distance: f64,
    pub faces: usize,
    pub fast_wrong: usize,
    pub f64_wrong: usize,
    pub exact_fallbacks: usize,
}

/// Counts the misclassified faces at offsets 1e-8 … 10 (half decades) and 0.
pub fn measure() -> Vec<Row> {
    let u = Vec3::new(1.0, 0.37, 0.21);
    let v = Vec3::new(-0.29, 1.0, 0.43);
    let normal = u.cross(v).normalize();
    let n64 = u.as_dvec3().cross(v.as_dvec3()).normalize();
    let mut rows = Vec::new();
    for o in ORIGINS {
        let origin = Vec3::from(o);
        let mesh = shapes::grid(origin, u * 10.0, v * 10.0, 200, 200);
        let adj = Adjacency::new(&mesh);
        let planes = FacePlanes::new(&adj);
        let centre = origin + u * 5.0 + v * 5.0;
        let offsets = std::iter::once(0.0).chain((-16..=2).map(|k| 10f32.powf(k as f32 / 2.0)));
        for offset in offsets {
            let p = centre + u * 7.0 + normal * offset;
            let light = Light::point(p).expect("a light");
            let distance = (p.as_dvec3() - origin.as_dvec3()).dot(n64).abs();
            let mut truth = Vec::new();
            let stats = compute_facing(&adj, &planes, light, Precision::Exact, &mut truth);
            let mut wrong = [0usize; 2];
            for (k, precision) in [Precision::Fast, Precision::F64].into_iter().enumerate() {
                let mut f = Vec::new();
                compute_facing(&adj, &planes, light, precision, &mut f);
                wrong[k] = f.iter().zip(&truth).filter(|(a, b)| a != b).count();
            }
            eprintln!(
                "origin {o:?} offset {offset:e} (distance {distance:.3e}): fast {} f64 {} wrong, {} exact fallbacks",
                wrong[0], wrong[1], stats.exact_fallbacks
            );
            rows.push(Row {
                origin: o,
                offset,
                distance,
                faces: adj.face_count(),
                fast_wrong: wrong[0],
                f64_wrong: wrong[1],
                exact_fallbacks: stats.exact_fallbacks,
            });
        }
    }
    rows
}

/// `origin,offset,distance,faces,fast_wrong,f64_wrong,exact_fallbacks`.
pub fn write_csv(rows: &[Row], path: &Path) -> Result<(), Error> {
    let mut s = String::from("origin,offset,distance,faces,fast_wrong,f64_wrong,exact_fallbacks\n");
    for r in rows {
        s += &format!(
            "({} {} {}),{:e},{:.6e},{},{},{},{}\n",
            r.origin[0],
            r.origin[1],
            r.origin[2],
            r.offset,
            r.distance,
            r.faces,
            r.fast_wrong,
            r.f64_wrong,
            r.exact_fallbacks
        );
    }
    std::fs::write(path, s)?;
    Ok(())
}

/// Misclassified faces against distance, log-log (zero drawn at 0.5, a
/// light exactly on the plane at 1e-9), one colour per origin, solid
/// markers `Fast`, crosses `F64`.
pub fn draw(rows: &[Row], out: &Path) -> Result<(), Error> {
    let y = |n: usize| if n == 0 { 0.5 } else { n as f64 };
    let x = |d: f64| d.max(1e-9);
    let ys = 0.3..2e5;
    let xs = plot::log_range(rows.iter().map(|r| x(r.distance)));
    plot::render(out, |root| {
        let mut chart = plot::log_log(
            root,
            plot::Frame::FULL,
            "facing misclassified on the tilted wall (80,000 triangles), against the light's distance from its plane",
            xs,
            ys,
            "distance of the (f32) light from the wall's plane (0 drawn at 1e-9)",
            "faces wrong (0 drawn at 0.5)",
        )?;
        for (k, o) in ORIGINS.iter().enumerate() {
            let mut pts: Vec<&Row> = rows.iter().filter(|r| r.origin == *o).collect();
            pts.sort_by(|a, b| a.distance.total_cmp(&b.distance));
            let fast: Vec<(f64, f64)> = pts
                .iter()
                .map(|r| (x(r.distance), y(r.fast_wrong)))
                .collect();
            let f64s: Vec<(f64, f64)> = pts
                .iter()
                .map(|r| (x(r.distance), y(r.f64_wrong)))
                .collect();
            let c = plot::colour(k);
            let name = format!("({}, {}, {})", o[0], o[1], o[2]);
            plot::line(&mut chart, &fast, 0, c, &format!("Fast, wall at {name}"))?;
            plot::points(
                &mut chart,
                &f64s,
                3,
                c.stroke_width(2),
                Some(&format!("F64, wall at {name}")),
            )?;
        }
        plot::legend(&mut chart, SeriesLabelPosition::UpperRight)
    })
}
