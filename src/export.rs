//! Writing meshes and shadow volumes as Wavefront OBJ text.
//!
//! Volumes have vertices at infinity, so they are written with the
//! four-component `v x y z w` form of the OBJ format (`w = 0` at infinity).
//! Coordinates are printed with Rust's shortest round-trip formatting, so
//! reading the file back gives bit-identical `f32` values — the property the
//! watertightness check on a re-read file relies on.

use std::fmt::Write;

use crate::Mesh;

/// OBJ text of a mesh: `v x y z` lines, then `f a b c` lines (1-based).
///
/// ```
/// use glam::Vec3;
/// let text = shadow_volume::export::mesh_to_obj(&shadow_volume::shapes::cube(Vec3::ZERO, Vec3::ONE));
/// assert_eq!(text.lines().filter(|l| l.starts_with("f ")).count(), 12);
/// ```
#[must_use]
pub fn mesh_to_obj(mesh: &Mesh) -> String {
    let mut s = String::with_capacity(mesh.positions().len() * 32 + mesh.triangles().len() * 24);
    for p in mesh.positions() {
        let _ = writeln!(s, "v {:?} {:?} {:?}", p.x, p.y, p.z);
    }
    write_faces(&mut s, mesh.triangles());
    s
}

/// OBJ text of homogeneous vertices (`v x y z w`) and triangles.
///
/// Triangles that refer to a vertex that does not exist are written as they
/// are; an OBJ reader will reject them.
///
/// ```
/// let text = shadow_volume::export::homogeneous_to_obj(
///     &[[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]],
///     &[[0, 1, 2]],
/// );
/// assert!(text.starts_with("v 0.0 0.0 0.0 1.0\n"));
/// assert!(text.ends_with("f 1 2 3\n"));
/// ```
#[must_use]
pub fn homogeneous_to_obj(positions: &[[f32; 4]], triangles: &[[u32; 3]]) -> String {
    let mut s = String::with_capacity(positions.len() * 40 + triangles.len() * 24);
    for p in positions {
        let _ = writeln!(s, "v {:?} {:?} {:?} {:?}", p[0], p[1], p[2], p[3]);
    }
    write_faces(&mut s, triangles);
    s
}

fn write_faces(s: &mut String, triangles: &[[u32; 3]]) {
    for t in triangles {
        let _ = writeln!(
            s,
            "f {} {} {}",
            t[0] as u64 + 1,
            t[1] as u64 + 1,
            t[2] as u64 + 1
        );
    }
}
