//! Geometry checks on loaded meshes.

use glam::Vec3;
use shadow_volume::Mesh;

/// Unit normal direction (unnormalised) of triangle `t` of `mesh`.
pub fn normal(mesh: &Mesh, t: usize) -> Vec3 {
    let [a, b, c] = mesh.triangles()[t].map(|i| mesh.positions()[i as usize]);
    (b - a).cross(c - a)
}
