//! Lights placed around a mesh, shared by the shared-data tests.

use glam::Vec3;
use shadow_volume::{Light, Mesh};

/// Five ordinary lights: three point lights at 1.1, 2 and 40 bounding-box
/// diagonals from the centre of `mesh`'s bounds, two directional. Panics
/// (fails the test) on a mesh without triangles.
pub fn ordinary(mesh: &Mesh) -> Vec<Light> {
    let (lo, hi) = mesh.bounds().expect("a mesh with triangles");
    let c = (lo + hi) * 0.5;
    let r = (hi - lo).length().max(1e-3);
    [
        Light::point(c + Vec3::new(0.3, 0.5, 1.1) * r),
        Light::point(c + Vec3::new(-2.0, 0.1, 0.2) * r),
        Light::point(c + Vec3::new(0.1, -0.2, 40.0) * r),
        Light::directional(Vec3::new(0.2, 1.0, 0.4)),
        Light::directional(Vec3::new(-0.7, -0.1, 0.3)),
    ]
    .into_iter()
    .filter_map(Result::ok)
    .collect()
}
