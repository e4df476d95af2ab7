//! Proptest strategies for meshes and lights (feature `proptest`): the
//! inputs this crate's own property tests run on, for yours.
//!
//! - [`lattice_mesh`]: random triangle soups over a small integer lattice,
//!   so vertices coincide and edges are shared, open and non-manifold —
//!   random floats would almost never weld;
//! - [`closed_mesh`]: closed, consistently oriented procedural shapes
//!   (tori, spheres, a cube) of random resolution;
//! - [`any_shape`]: both, and open grids;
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
