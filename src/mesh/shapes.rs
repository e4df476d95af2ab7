//! Procedural meshes with known topology: the fixtures of the tests, the
//! benchmarks' large inputs and the CLI's built-in default scene.
//!
//! Every closed shape here is a consistently oriented 2-manifold with
//! counter-clockwise, outward-facing triangles and shared (welded) vertices.

use std::f32::consts::TAU;

use glam::Vec3;

use crate::mesh::Mesh;

fn build(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Mesh {
    // The shapes are built in range; an invalid one would be a bug here,
    // and the empty mesh is the harmless answer.
    Mesh::new(positions, triangles).unwrap_or_default()
}

/// An axis-aligned cube from `min` to `max`: 8 vertices, 12 triangles,
/// closed, Euler characteristic 2.
///
/// ```
/// use glam::Vec3;
/// let cube = shadow_volume::mesh::shapes::cube(Vec3::ZERO, Vec3::ONE);
/// assert_eq!((cube.positions().len(), cube.triangles().len()), (8, 12));
/// ```
#[must_use]
pub fn cube(min: Vec3, max: Vec3) -> Mesh {
    let p = |i: u32| {
        Vec3::new(
            if i & 1 != 0 { max.x } else { min.x },
            if i & 2 != 0 { max.y } else { min.y },
            if i & 4 != 0 { max.z } else { min.z },
        )
    };
    let positions = (0..8).map(p).collect();
    // quads as (a, b, c, d) counter-clockwise seen from outside
    let quads = [
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
    ];
    let mut triangles = Vec::with_capacity(12);
    for [a, b, c, d] in quads {
        triangles.push([a, b, c]);
        triangles.push([a, c, d]);
    }
    build(positions, triangles)
}

/// A UV sphere of `radius` around `center` with `segments` around the axis
/// (at least 3) and `rings` from pole to pole (at least 2). Closed, χ = 2.
///
/// ```
/// use glam::Vec3;
/// let s = shadow_volume::mesh::shapes::uv_sphere(Vec3::ZERO, 1.0, 8, 4);
/// assert_eq!(s.positions().len(), 2 + 8 * 3);
/// ```
#[must_use]
pub fn uv_sphere(center: Vec3, radius: f32, segments: u32, rings: u32) -> Mesh {
    let (seg, rings) = (segments.max(3), rings.max(2));
    let mut positions = vec![center + Vec3::Z * radius];
    for r in 1..rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..seg {
            let phi = TAU * s as f32 / seg as f32;
            let dir = Vec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            positions.push(center + dir * radius);
        }
    }
    let south = positions.len() as u32;
    positions.push(center - Vec3::Z * radius);
    let ring = |r: u32, s: u32| 1 + (r - 1) * seg + s % seg;
    let mut triangles = Vec::new();
    for s in 0..seg {
        triangles.push([0, ring(1, s), ring(1, s + 1)]);
    }
    for r in 1..rings - 1 {
        for s in 0..seg {
            let (a, b) = (ring(r, s), ring(r, s + 1));
            let (c, d) = (ring(r + 1, s), ring(r + 1, s + 1));
            triangles.push([a, c, d]);
            triangles.push([a, d, b]);
        }
    }
    for s in 0..seg {
        triangles.push([south, ring(rings - 1, s + 1), ring(rings - 1, s)]);
    }
    build(positions, triangles)
}

/// An icosphere: an icosahedron subdivided `subdivisions` times (each step
/// ×4 faces) and projected onto the sphere. Closed, χ = 2,
/// `20 · 4^subdivisions` faces. `subdivisions` is capped at 10.
///
/// ```
/// use glam::Vec3;
/// let s = shadow_volume::mesh::shapes::icosphere(Vec3::ZERO, 1.0, 1);
/// assert_eq!((s.positions().len(), s.triangles().len()), (42, 80));
/// ```
#[must_use]
pub fn icosphere(center: Vec3, radius: f32, subdivisions: u32) -> Mesh {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut pos: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions.min(10) {
        let mut mid = std::collections::HashMap::new();
        let mut next = Vec::with_capacity(tris.len() * 4);
        let mut midpoint = |a: u32, b: u32, pos: &mut Vec<Vec3>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                pos.push(((pos[a as usize] + pos[b as usize]) * 0.5).normalize());
                pos.len() as u32 - 1
            })
        };
        for &[a, b, c] in &tris {
            let ab = midpoint(a, b, &mut pos);
            let bc = midpoint(b, c, &mut pos);
            let ca = midpoint(c, a, &mut pos);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    let positions = pos.into_iter().map(|p| center + p * radius).collect();
    build(positions, tris)
}

/// A torus around the z axis: `major` radius of the tube's centre line,
/// `minor` radius of the tube, `nu` segments around the axis, `nv` around
/// the tube (each at least 3). Closed, genus 1, χ = 0.
///
/// ```
/// use glam::Vec3;
/// let t = shadow_volume::mesh::shapes::torus(Vec3::ZERO, 2.0, 0.5, 16, 8);
/// assert_eq!(t.triangles().len(), 2 * 16 * 8);
/// ```
#[must_use]
pub fn torus(center: Vec3, major: f32, minor: f32, nu: u32, nv: u32) -> Mesh {
    torus_with(center, major, nu, nv, |_, _| minor)
}

/// The `nu × nv` torus grid around `center` whose tube radius at the
/// angles `u` (around the axis) and `v` (around the tube) is `tube(u, v)`.
fn torus_with(center: Vec3, major: f32, nu: u32, nv: u32, tube: impl Fn(f32, f32) -> f32) -> Mesh {
    let (nu, nv) = (nu.max(3), nv.max(3));
    let mut positions = Vec::with_capacity((nu * nv) as usize);
    for i in 0..nu {
        let u = TAU * i as f32 / nu as f32;
        for j in 0..nv {
            let v = TAU * j as f32 / nv as f32;
            let minor = tube(u, v);
            let r = major + minor * v.cos();
            positions.push(center + Vec3::new(r * u.cos(), r * u.sin(), minor * v.sin()));
        }
    }
    let id = |i: u32, j: u32| (i % nu) * nv + j % nv;
    let mut triangles = Vec::with_capacity((2 * nu * nv) as usize);
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    build(positions, triangles)
}

/// A torus whose tube radius ripples: `minor · (1 + amplitude · sin(waves·u)
/// · sin(waves·v))` at the angles `u` around the axis and `v` around the
/// tube — the same `nu × nv` grid of vertices as [`torus`], but with
/// silhouettes everywhere (a stand-in for a detailed scanned surface).
/// Closed, genus 1, χ = 0, for `amplitude < 1`.
///
/// ```
/// use glam::Vec3;
/// let t = shadow_volume::mesh::shapes::wavy_torus(Vec3::ZERO, 2.0, 0.6, 64, 32, 0.15, 8);
/// assert_eq!(t.triangles().len(), 2 * 64 * 32);
/// assert!(shadow_volume::TopologyReport::of(&t).closed);
/// ```
#[must_use]
pub fn wavy_torus(
    center: Vec3,
    major: f32,
    minor: f32,
    nu: u32,
    nv: u32,
    amplitude: f32,
    waves: u32,
) -> Mesh {
    let k = waves as f32;
    torus_with(center, major, nu, nv, |u, v| {
        minor * (1.0 + amplitude * (k * u).sin() * (k * v).sin())
    })
}

/// A rectangular grid in the plane spanned by `u` and `v` from `origin`,
/// with `nx × ny` quads (two triangles each), front face towards `u × v`.
/// Open: one boundary loop, χ = 1.
///
/// ```
/// use glam::Vec3;
/// let g = shadow_volume::mesh::shapes::grid(Vec3::ZERO, Vec3::X, Vec3::Y, 4, 3);
/// assert_eq!((g.positions().len(), g.triangles().len()), (20, 24));
/// ```
#[must_use]
pub fn grid(origin: Vec3, u: Vec3, v: Vec3, nx: u32, ny: u32) -> Mesh {
    let (nx, ny) = (nx.max(1), ny.max(1));
    let mut positions = Vec::with_capacity(((nx + 1) * (ny + 1)) as usize);
    for j in 0..=ny {
        for i in 0..=nx {
            positions.push(origin + u * (i as f32 / nx as f32) + v * (j as f32 / ny as f32));
        }
    }
    let id = |i: u32, j: u32| j * (nx + 1) + i;
    let mut triangles = Vec::with_capacity((2 * nx * ny) as usize);
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    build(positions, triangles)
}

/// An open cylinder (a tube without end caps) around the z axis from
/// `z0` to `z1`, outward-facing: two boundary loops, χ = 0.
///
/// ```
/// use glam::Vec3;
/// let c = shadow_volume::mesh::shapes::open_cylinder(Vec3::ZERO, 1.0, 0.0, 2.0, 12, 2);
/// assert_eq!(c.triangles().len(), 2 * 12 * 2);
/// ```
#[must_use]
pub fn open_cylinder(
    center: Vec3,
    radius: f32,
    z0: f32,
    z1: f32,
    segments: u32,
    rows: u32,
) -> Mesh {
    let (seg, rows) = (segments.max(3), rows.max(1));
    let mut positions = Vec::new();
    for r in 0..=rows {
        let z = z0 + (z1 - z0) * r as f32 / rows as f32;
        for s in 0..seg {
            let a = TAU * s as f32 / seg as f32;
            positions.push(center + Vec3::new(radius * a.cos(), radius * a.sin(), z));
        }
    }
    let id = |r: u32, s: u32| r * seg + s % seg;
    let mut triangles = Vec::new();
    for r in 0..rows {
        for s in 0..seg {
            let (a, b, c, d) = (id(r, s), id(r, s + 1), id(r + 1, s + 1), id(r + 1, s));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    build(positions, triangles)
}

/// The same triangles with every triangle given its own three vertices (a
/// "triangle soup"), as loaders produce at UV seams.
///
/// ```
/// use glam::Vec3;
/// let soup = shadow_volume::mesh::shapes::explode(&shadow_volume::mesh::shapes::cube(Vec3::ZERO, Vec3::ONE));
/// assert_eq!(soup.positions().len(), 36);
/// ```
#[must_use]
pub fn explode(mesh: &Mesh) -> Mesh {
    let positions = mesh
        .triangles()
        .iter()
        .flatten()
        .map(|&i| mesh.positions()[i as usize])
        .collect();
    let triangles = (0..mesh.triangles().len() as u32)
        .map(|f| [3 * f, 3 * f + 1, 3 * f + 2])
        .collect();
    build(positions, triangles)
}

/// The named shapes the CLI's `generate` command writes into `data/`:
/// `(file stem, mesh)`.
///
/// ```
/// let names: Vec<_> = shadow_volume::mesh::shapes::catalogue().into_iter().map(|(n, _)| n).collect();
/// assert!(names.contains(&"torus"));
/// ```
#[must_use]
pub fn catalogue() -> Vec<(&'static str, Mesh)> {
    vec![
        ("cube", cube(Vec3::splat(-1.0), Vec3::splat(1.0))),
        ("icosphere", icosphere(Vec3::ZERO, 1.0, 2)),
        ("torus", torus(Vec3::ZERO, 2.0, 0.6, 48, 24)),
        (
            "open_cylinder",
            open_cylinder(Vec3::ZERO, 1.0, 0.0, 2.0, 32, 4),
        ),
    ]
}
