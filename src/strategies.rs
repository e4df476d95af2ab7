//! Proptest strategies for meshes and lights (feature `proptest`): the
//! inputs this crate's own property tests run on, for yours.
//!
//! - [`lattice_mesh`]: random triangle soups over a small integer lattice,
//!   so vertices coincide and edges are shared, open and non-manifold —
//!   random floats would almost never weld;
//! - [`closed_mesh`]: closed, consistently oriented procedural shapes
//!   (tori, spheres, a cube) of random resolution;
//! - [`any_shape`]: both, and open grids;
//! - [`clustered_mesh`]: meshes of hundreds to thousands of faces, so a
//!   caster has many face clusters, uniform and mixed;
//! - [`pose`]: a new pose of a mesh's vertex array — smooth bends and
//!   twists, noise, and vertices snapped together (faces collapse);
//! - [`light`]: point lights near and far, directional lights, and point
//!   lights within `1e-6` of the lattice's planes, where `f32` facing
//!   goes wrong.
//!
//! ```
//! use proptest::prelude::*;
//! use shadow_volume::{strategies, watertight, Caster, VolumeBuilder, VolumeOptions};
//!
//! proptest!(ProptestConfig::with_cases(8), |(mesh in strategies::closed_mesh(), light in strategies::light())| {
//!     let caster = Caster::new(&mesh);
//!     if let Ok(v) = VolumeBuilder::new().build_buffers(&caster, light, &VolumeOptions::DEFAULT) {
//!         prop_assert!(watertight::check_closed(&v.positions, &v.indices).is_watertight());
//!     }
//! });
//! ```

use std::ops::Range;

use glam::Vec3;
use proptest::prelude::*;

use crate::light::Light;
use crate::mesh::{shapes, Mesh};

/// A soup of `triangles` random triangles over `vertices` random points of
/// the lattice `{0..4} × {0..4} × {0, ½, 1}` shifted by `offset`
/// (degenerate, repeated and flipped triangles included).
///
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let s = shadow_volume::strategies::lattice_mesh(3..8, 1..5, glam::Vec3::ZERO);
/// let mesh = s.new_tree(&mut TestRunner::deterministic()).unwrap().current();
/// assert!((1..5).contains(&mesh.triangles().len()));
/// ```
pub fn lattice_mesh(
    vertices: Range<usize>,
    triangles: Range<usize>,
    offset: Vec3,
) -> impl Strategy<Value = Mesh> {
    let vertices = vertices.start.max(1)..vertices.end.max(vertices.start.max(1) + 1);
    vertices.prop_flat_map(move |nv| {
        let pts = prop::collection::vec((0u8..4, 0u8..4, 0u8..3), nv);
        let tris = prop::collection::vec(
            (0..nv as u32, 0..nv as u32, 0..nv as u32),
            triangles.clone(),
        );
        (pts, tris).prop_map(move |(pts, tris)| {
            let p: Vec<Vec3> = pts
                .into_iter()
                .map(|(x, y, z)| Vec3::new(x as f32, y as f32, z as f32 * 0.5) + offset)
                .collect();
            let t: Vec<[u32; 3]> = tris.into_iter().map(|(a, b, c)| [a, b, c]).collect();
            // in range by construction, finite by construction
            Mesh::new(p, t).unwrap_or_default()
        })
    })
}

/// Closed, consistently oriented shapes: tori of random resolution and
/// tube radius, icospheres, UV spheres and a cube, around the origin
/// (within a radius of 2.5).
///
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let mesh = shadow_volume::strategies::closed_mesh()
///     .new_tree(&mut TestRunner::deterministic()).unwrap().current();
/// assert!(shadow_volume::TopologyReport::of(&mesh).closed);
/// ```
pub fn closed_mesh() -> impl Strategy<Value = Mesh> {
    prop_oneof![
        (3u32..9, 3u32..6, 0.2f32..0.9).prop_map(|(u, v, r)| shapes::torus(
            Vec3::new(0.1, -0.2, 0.3),
            1.5,
            r,
            u,
            v
        )),
        (0u32..2).prop_map(|s| shapes::icosphere(Vec3::new(0.3, 0.1, -0.2), 1.3, s)),
        (3u32..8, 2u32..5).prop_map(|(s, r)| shapes::uv_sphere(Vec3::ZERO, 1.0, s, r)),
        Just(shapes::cube(Vec3::splat(-1.0), Vec3::ONE)),
    ]
}

/// Any shape: closed procedural meshes at the origin, open grids, and
/// lattice soups of up to 40 vertices and 60 triangles.
///
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let mesh = shadow_volume::strategies::any_shape()
///     .new_tree(&mut TestRunner::deterministic()).unwrap().current();
/// assert!(mesh.positions().iter().all(|p| p.is_finite()));
/// ```
pub fn any_shape() -> impl Strategy<Value = Mesh> {
    prop_oneof![
        (3u32..12, 3u32..8).prop_map(|(u, v)| shapes::torus(Vec3::ZERO, 2.0, 0.5, u, v)),
        (0u32..3).prop_map(|s| shapes::icosphere(Vec3::ZERO, 1.0, s)),
        (3u32..10, 2u32..6).prop_map(|(s, r)| shapes::uv_sphere(Vec3::ZERO, 1.0, s, r)),
        (1u32..5, 1u32..5).prop_map(|(x, y)| shapes::grid(Vec3::ZERO, Vec3::X, Vec3::Y, x, y)),
        lattice_mesh(2..40, 0..60, Vec3::ZERO),
    ]
}

/// Lights: point lights in `[−6, 6]³`, directional lights, far point
/// lights (`|l| ≈ 3·10⁵`), and point lights within `10⁻⁶` of the planes
/// `z = k/2` (`k = 0..4`) of [`lattice_mesh`]'s lattice.
///
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let light = shadow_volume::strategies::light()
///     .new_tree(&mut TestRunner::deterministic()).unwrap().current();
/// assert!(light.homogeneous().is_finite());
/// ```
pub fn light() -> impl Strategy<Value = Light> {
    prop_oneof![
        (-6.0f32..6.0, -6.0f32..6.0, -6.0f32..6.0)
            .prop_map(|(x, y, z)| Light::point(Vec3::new(x, y, z))),
        (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
            .prop_map(|(x, y, z)| Light::directional(Vec3::new(x, y, z))),
        (-1.0f32..1.0, -1.0f32..1.0).prop_map(|(x, y)| Light::point(Vec3::new(
            x * 1e5,
            y * 1e5,
            3e5
        ))),
        (-3.0f32..3.0, -3.0f32..3.0, 0i32..4, -1.0f32..1.0)
            .prop_map(|(x, y, k, e)| Light::point(Vec3::new(x, y, k as f32 * 0.5 + e * 1e-6))),
    ]
    .prop_filter_map("valid light", |l| l.ok())
}

/// Meshes with many face clusters: tori and wavy tori of up to 64 × 32
/// quads, icospheres of 320–5120 faces, open grids, and lattice soups of
/// up to 600 triangles (open, non-manifold, degenerate faces).
///
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let mesh = shadow_volume::strategies::clustered_mesh()
///     .new_tree(&mut TestRunner::deterministic()).unwrap().current();
/// assert!(mesh.triangles().len() >= 100);
/// ```
pub fn clustered_mesh() -> impl Strategy<Value = Mesh> {
    prop_oneof![
        (8u32..64, 6u32..32, 0.2f32..0.9).prop_map(|(u, v, r)| shapes::torus(
            Vec3::new(0.1, -0.2, 0.3),
            1.5,
            r,
            u,
            v
        )),
        (16u32..64, 8u32..32, 0.0f32..0.3, 1u32..8).prop_map(|(u, v, a, k)| {
            shapes::wavy_torus(Vec3::new(-0.3, 0.2, 0.1), 1.6, 0.6, u, v, a, k)
        }),
        (2u32..5).prop_map(|s| shapes::icosphere(Vec3::new(0.3, 0.1, -0.2), 1.3, s)),
        (8u32..30, 8u32..30).prop_map(|(x, y)| shapes::grid(
            Vec3::new(-1.0, -1.0, 0.2),
            Vec3::X * 0.1,
            Vec3::Y * 0.1,
            x,
            y
        )),
        lattice_mesh(20..80, 100..600, Vec3::new(-2.0, -2.0, -0.5)),
    ]
}

/// A new pose of `mesh`'s vertex array (one position per vertex): a bend
/// and a twist of random strength, per-vertex noise up to `noise`, and —
/// for a quarter of the poses — every vertex snapped to a grid of random
/// pitch, which moves vertices that were apart onto one point and makes
/// faces degenerate.
///
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let mesh = shadow_volume::mesh::shapes::cube(glam::Vec3::ZERO, glam::Vec3::ONE);
/// let pose = shadow_volume::strategies::pose(&mesh, 0.1)
///     .new_tree(&mut TestRunner::deterministic()).unwrap().current();
/// assert_eq!(pose.len(), 8);
/// ```
pub fn pose(mesh: &Mesh, noise: f32) -> impl Strategy<Value = Vec<Vec3>> {
    let base = mesh.positions().to_vec();
    let n = base.len();
    (
        -0.5f32..0.5,
        -0.8f32..0.8,
        prop::collection::vec((-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0), n),
        prop_oneof![3 => Just(0.0f32), 1 => 0.05f32..0.6],
    )
        .prop_map(move |(bend, twist, jitter, snap)| {
            base.iter()
                .zip(&jitter)
                .map(|(p, j)| {
                    let (s, c) = (twist * p.z).sin_cos();
                    let q = Vec3::new(c * p.x - s * p.y, s * p.x + c * p.y, p.z + bend * p.x * p.x);
                    let q = q + Vec3::new(j.0, j.1, j.2) * noise;
                    if snap > 0.0 {
                        (q / snap).round() * snap
                    } else {
                        q
                    }
                })
                .collect()
        })
}
