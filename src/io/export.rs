//! Writing meshes and shadow volumes as Wavefront OBJ text.
//!
//! Volumes have vertices at infinity, so they are written with the
//! four-component `v x y z w` form of the OBJ format (`w = 0` at infinity).
//! Coordinates are printed with Rust's shortest round-trip formatting, so
//! reading the file back gives bit-identical `f32` values — the property the
//! watertightness check on a re-read file relies on.

use std::fmt::Write;

use crate::mesh::Mesh;

/// OBJ text of a mesh: `v x y z` lines, then `f a b c` lines (1-based).
///
/// ```
/// use glam::Vec3;
/// let text = shadow_volume::io::export::mesh_to_obj(&shadow_volume::mesh::shapes::cube(Vec3::ZERO, Vec3::ONE));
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
/// let text = shadow_volume::io::export::homogeneous_to_obj(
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

/// Why OBJ text could not be read back as a homogeneous triangle mesh.
///
/// ```
/// use shadow_volume::io::export::{read_homogeneous_obj, ObjReadError};
/// assert_eq!(read_homogeneous_obj("v 1 2\n"), Err(ObjReadError::BadVertex { line: 1 }));
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ObjReadError {
    /// A `v` line without 3 or 4 numbers, or with a non-number.
    #[error("line {line}: bad vertex")]
    BadVertex {
        /// 1-based line number.
        line: usize,
    },
    /// An `f` line that is not a triangle of valid 1-based (or negative,
    /// relative) indices.
    #[error("line {line}: bad face")]
    BadFace {
        /// 1-based line number.
        line: usize,
    },
}

/// Reads `v x y z [w]` and triangular `f a b c` lines (other lines are
/// ignored; `f` entries may carry `/vt/vn` suffixes, which are dropped) into
/// homogeneous positions and a flat index list — the inverse of
/// [`homogeneous_to_obj`], used to re-verify a volume from its file alone.
/// `w` defaults to 1.
///
/// ```
/// use shadow_volume::io::export::{homogeneous_to_obj, read_homogeneous_obj};
/// let p = [[0.1, 0.2, 0.3, 1.0], [1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]];
/// let text = homogeneous_to_obj(&p, &[[0, 1, 2]]);
/// assert_eq!(read_homogeneous_obj(&text)?, (p.to_vec(), vec![0, 1, 2]));
/// # Ok::<(), shadow_volume::io::export::ObjReadError>(())
/// ```
pub fn read_homogeneous_obj(text: &str) -> Result<(Vec<[f32; 4]>, Vec<u32>), ObjReadError> {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    // A UTF-8 byte order mark is not part of the first line; lines end in
    // `\n`, `\r\n` or a lone `\r`.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let lines = crate::io::text::text_lines(text.as_bytes())
        .map(|l| std::str::from_utf8(l).unwrap_or_default());
    for (n, line) in lines.enumerate() {
        let line_no = n + 1;
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let vals: Result<Vec<f32>, _> = it.map(str::parse::<f32>).collect();
                let vals = vals.map_err(|_| ObjReadError::BadVertex { line: line_no })?;
                let p = match vals.as_slice() {
                    [x, y, z] => [*x, *y, *z, 1.0],
                    [x, y, z, w] => [*x, *y, *z, *w],
                    _ => return Err(ObjReadError::BadVertex { line: line_no }),
                };
                positions.push(p);
            }
            Some("f") => {
                let refs: Vec<&str> = it.collect();
                if refs.len() != 3 {
                    return Err(ObjReadError::BadFace { line: line_no });
                }
                for r in refs {
                    let first = r.split('/').next().unwrap_or("");
                    let i: i64 = first
                        .parse()
                        .map_err(|_| ObjReadError::BadFace { line: line_no })?;
                    let idx = if i > 0 {
                        i - 1
                    } else {
                        positions.len() as i64 + i
                    };
                    // forward references are legal OBJ: checked at the end
                    if idx < 0 || idx >= u32::MAX as i64 || (i < 0 && idx >= positions.len() as i64)
                    {
                        return Err(ObjReadError::BadFace { line: line_no });
                    }
                    indices.push(idx as u32);
                }
            }
            _ => {}
        }
    }
    if let Some(k) = indices.iter().position(|&i| i as usize >= positions.len()) {
        // A forward reference that never came: find the line of face k / 3
        // again rather than keeping a line number per index.
        let line = crate::io::text::text_lines(text.as_bytes())
            .enumerate()
            .filter(|(_, l)| {
                l.trim_ascii_start().split(u8::is_ascii_whitespace).next() == Some(b"f")
            })
            .nth(k / 3)
            .map_or(0, |(n, _)| n + 1);
        return Err(ObjReadError::BadFace { line });
    }
    Ok((positions, indices))
}
