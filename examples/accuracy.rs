//! Regenerates the tables of `docs/accuracy.md`:
//! `cargo run --release --example accuracy`.
//!
//! How often `Fast` (f32 planes) and `F64` facing disagree with the exact
//! sign, on a tilted wall of 80,000 triangles with a point light at a given
//! distance from its plane, near the origin and far from it; and how much
//! exact work the `Exact` filter needed.

use glam::Vec3;
use shadow_volume::volume::{compute_facing, FacePlanes};
use shadow_volume::{mesh::shapes, Adjacency, Light, Precision};

fn wall(origin: Vec3) -> (Adjacency, Vec3, Vec3, Vec3) {
    let u = Vec3::new(1.0, 0.37, 0.21);
    let v = Vec3::new(-0.29, 1.0, 0.43);
    let mesh = shapes::grid(origin, u * 10.0, v * 10.0, 200, 200);
    let centre = origin + u * 5.0 + v * 5.0;
    (Adjacency::new(&mesh), centre, u, u.cross(v).normalize())
}

fn main() {
    println!("| wall origin | light offset from plane | fast wrong | f64 wrong | exact fallbacks | of faces |");
    println!("|---|---|---|---|---|---|");
    for origin in [
        Vec3::new(3.1, -2.3, 1.7),
        Vec3::new(1e4, -2e4, 3e3),
        Vec3::new(1e6, 2e6, -1e6),
    ] {
        let (adj, centre, u, normal) = wall(origin);
        let planes = FacePlanes::new(&adj);
        for offset in [1e-2f32, 1e-4, 1e-6, 1e-7, 0.0] {
            let light = Light::point(centre + u * 7.0 + normal * offset).unwrap();
            let mut truth = Vec::new();
            let stats = compute_facing(&adj, &planes, light, Precision::Exact, &mut truth);
            let mut wrong = [0usize; 2];
            for (k, p) in [Precision::Fast, Precision::F64].into_iter().enumerate() {
                let mut f = Vec::new();
                compute_facing(&adj, &planes, light, p, &mut f);
                wrong[k] = f
                    .iter()
                    .zip(&truth)
                    .filter(|(a, b)| a.is_lit() != b.is_lit())
                    .count();
            }
            println!(
                "| ({}, {}, {}) | {offset:e} | {} | {} | {} | {} |",
                origin.x,
                origin.y,
                origin.z,
                wrong[0],
                wrong[1],
                stats.exact_fallbacks,
                adj.face_count()
            );
        }
    }
}
