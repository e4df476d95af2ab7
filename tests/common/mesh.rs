//! Geometry checks on loaded meshes, and the small open and non-manifold
//! meshes the volume tests (CPU and GPU) build from the unit cube.

use glam::Vec3;
use shadow_volume::{mesh::shapes, Mesh};

/// Unit normal direction (unnormalised) of triangle `t` of `mesh`.
pub fn normal(mesh: &Mesh, t: usize) -> Vec3 {
    let [a, b, c] = mesh.triangles()[t].map(|i| mesh.positions()[i as usize]);
    (b - a).cross(c - a)
}

/// The cube over [-1, 1]³ with its first two triangles (one face) removed:
/// an open box, 4 boundary edges.
pub fn open_box() -> Mesh {
    let cube = shapes::cube(Vec3::splat(-1.0), Vec3::ONE);
    Mesh::from_triangles(cube.positions(), &cube.triangles()[2..]).unwrap()
}

/// The cube over [-1, 1]³ with a fin through its edge x = y = 1: a 3-way
/// (non-manifold) edge.
pub fn cube_with_fin() -> Mesh {
    let mut fins = shapes::cube(Vec3::splat(-1.0), Vec3::ONE);
    let fin = Mesh::from_slices(
        &[[1.0, 1.0, -1.0], [1.0, 1.0, 1.0], [2.0, 2.0, 0.0]],
        &[0, 1, 2],
    )
    .unwrap();
    fins.append(&fin).unwrap();
    fins
}
