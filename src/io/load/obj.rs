//! Wavefront OBJ through [tobj](https://docs.rs/tobj) 4.
//!
//! The file is parsed by tobj (`load_obj_buf`, no material loading) and its
//! polygons are triangulated as **fans** with tobj's own rule: a face
//! `v0 v1 … vn-1` becomes `(v0, vk, vk+1)` for `k = 1 … n-2`, which is what
//! tobj's `triangulate` option produces for quads and n-gons. Fans keep the
//! face's winding. (They are wrong for concave polygons, exactly as tobj's
//! are: the goal is tobj's triangle count and connectivity.)
//!
//! Where this loader differs from plain `tobj::load_obj` with
//! `triangulate`:
//!
//! * **points and lines** are skipped and counted in
//!   [`LoadedScene::skipped_primitives`]: every `l` (polyline) and `p`
//!   (points) statement, and every `f` with fewer than three vertices. tobj
//!   would turn a two-vertex element into a degenerate triangle, read
//!   `l a b c` as a triangle, and ignore `p`;
//! * **`v x y z w`**: the position is `x y z` and `w` is ignored (the OBJ
//!   format defines `w` as a weight for rational curves and surfaces only);
//!   tobj would divide by `w` and reject `w = 0`;
//! * **materials** are not loaded: `mtllib` and `usemtl` lines are dropped
//!   before parsing (tobj rejects an empty `usemtl` name);
//! * **text**: a UTF-8 byte order mark is removed, lines that end with `\`
//!   are joined with the next one (the format's line continuation), names
//!   and comments that are not UTF-8 (Latin-1 object or material names) are
//!   converted lossily instead of failing the whole file, and a UTF-16 byte
//!   order mark, a NUL byte or non-UTF-8 bytes in any other statement are an
//!   error (the file is not OBJ text).
//!
//! Objects: every `o`/`g` statement that is followed by elements starts a new
//! [`LoadedObject`] (tobj's rule); elements before the first one form an
//! object named `unnamed_object`. The merged [`LoadedScene::mesh`] is parsed
//! without the `o`/`g` statements, so it keeps the file's vertex sharing
//! across objects.
//!
//! ```
//! use shadow_volume::io::load::{load_obj_from_bytes, LoadError};
//! let pentagon = b"v 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 2 0\nv -1 1 0\nf 1 2 3 4 5\n";
//! let scene = load_obj_from_bytes(pentagon)?;
//! assert_eq!(scene.mesh.triangles(), &[[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
//! # Ok::<(), LoadError>(())
//! ```

use std::borrow::Cow;
use std::collections::HashMap;
use std::path::Path;

use glam::Vec3;

use crate::io::text::text_lines;

use super::{append, guard, read_regular_file, LoadError, LoadLimits, LoadedObject, LoadedScene};
use crate::mesh::{Mesh, MeshError, NO_INDEX};

/// Loads an OBJ file. Material libraries are not read.
///
/// ```
/// use shadow_volume::io::load::{load_obj, LoadError};
/// let path = std::env::temp_dir().join(format!("sv-obj-doc-{}.obj", std::process::id()));
/// std::fs::write(&path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
/// assert_eq!(load_obj(&path)?.mesh.triangles().len(), 1);
/// # std::fs::remove_file(&path).ok();
/// # Ok::<(), LoadError>(())
/// ```
pub fn load_obj(path: &Path) -> Result<LoadedScene, LoadError> {
    load_obj_with(path, &LoadLimits::default())
}

/// [`load_obj`] with explicit [`LoadLimits`].
///
/// ```
/// use shadow_volume::io::load::{load_obj_with, LoadError, LoadLimits};
/// let err = load_obj_with("missing.obj".as_ref(), &LoadLimits::default()).unwrap_err();
/// assert!(matches!(err, LoadError::Io { .. }));
/// ```
pub fn load_obj_with(path: &Path, limits: &LoadLimits) -> Result<LoadedScene, LoadError> {
    load_obj_from_bytes_with(&read_regular_file(path, limits.max_file_bytes)?, limits)
}

/// Loads OBJ text from memory. `mtllib`/`usemtl` statements are ignored.
///
/// ```
/// use shadow_volume::io::load::{load_obj_from_bytes, LoadError};
/// // two objects, a quad and a triangle, with a relative (negative) index
/// let text = b"o quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n\
///              o tri\nv 0 0 1 1.0\nf -1 1 2\n";
/// let scene = load_obj_from_bytes(text)?;
/// assert_eq!(scene.mesh.triangles().len(), 3);
/// assert_eq!(scene.objects.len(), 2);
/// assert_eq!(scene.objects[1].name, "tri");
/// assert!(matches!(load_obj_from_bytes(b"v 1 2 banana\n"), Err(LoadError::Obj(_))));
/// # Ok::<(), LoadError>(())
/// ```
pub fn load_obj_from_bytes(bytes: &[u8]) -> Result<LoadedScene, LoadError> {
    load_obj_from_bytes_with(bytes, &LoadLimits::default())
}

/// [`load_obj_from_bytes`] with explicit [`LoadLimits`].
///
/// ```
/// use shadow_volume::io::load::{load_obj_from_bytes_with, LoadError, LoadLimits};
/// let limits = LoadLimits { max_vertices: 2, ..LoadLimits::default() };
/// let err = load_obj_from_bytes_with(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", &limits);
/// assert!(matches!(err, Err(LoadError::TooLarge { what: "vertex", .. })));
/// ```
pub fn load_obj_from_bytes_with(
    bytes: &[u8],
    limits: &LoadLimits,
) -> Result<LoadedScene, LoadError> {
    let prepared = prepare(bytes)?;

    let mut objects = Vec::new();
    // tobj always emits a last model, even without elements: drop empty ones.
    let models = parse(&prepared.with_objects)?;
    let models = models.iter().filter(|m| !m.mesh.indices.is_empty());
    for (index, model) in models.enumerate() {
        let name = if model.name.is_empty() {
            "unnamed_object".to_owned()
        } else {
            model.name.clone()
        };
        let (mesh, _) = triangulate(&model.mesh, limits)?;
        let mesh = mesh.map_err(|source| LoadError::InvalidObject {
            object: index,
            name: name.clone(),
            source,
        })?;
        objects.push(LoadedObject { name, mesh });
    }

    let mut scene = LoadedScene {
        objects,
        primitives: prepared.skipped_elements,
        skipped_primitives: prepared.skipped_elements,
        ..LoadedScene::default()
    };
    // Without `o`/`g` statements tobj returns at most one model.
    for model in parse(&prepared.merged)? {
        let (mesh, counts) = triangulate(&model.mesh, limits)?;
        let mesh = mesh.map_err(LoadError::InvalidMesh)?;
        limits.check(
            scene.mesh.positions().len() + mesh.positions().len(),
            scene.mesh.triangles().len() + mesh.triangles().len(),
        )?;
        append(&mut scene.mesh, &mesh)?;
        scene.primitives += counts.elements;
        scene.skipped_primitives += counts.skipped;
    }
    Ok(scene)
}

/// The text handed to tobj: once with `o`/`g` statements (per-object
/// models), once without (one merged model).
struct Prepared {
    with_objects: Vec<u8>,
    merged: Vec<u8>,
    /// `l` and `p` statements, removed from both texts.
    skipped_elements: usize,
}

/// Normalises the text (see the module docs) so that tobj sees only what we
/// want it to interpret.
fn prepare(bytes: &[u8]) -> Result<Prepared, LoadError> {
    if bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]) {
        return Err(LoadError::Obj(
            "the file is UTF-16 (byte order mark found); OBJ must be UTF-8 or ASCII text"
                .to_owned(),
        ));
    }
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    if let Some(offset) = bytes.iter().position(|&b| b == 0) {
        return Err(LoadError::Obj(format!(
            "NUL byte at offset {offset}: not a text file"
        )));
    }
    let mut out = Prepared {
        with_objects: Vec::with_capacity(bytes.len() + 1),
        merged: Vec::with_capacity(bytes.len() + 1),
        skipped_elements: 0,
    };
    let mut pending: Vec<u8> = Vec::new();
    let mut first_line = 1;
    for (number, raw) in text_lines(bytes).enumerate() {
        // Line continuation: a line ending in `\` is joined with the next
        // one.
        if let Some(head) = raw.strip_suffix(b"\\") {
            if pending.is_empty() {
                first_line = number + 1;
            }
            pending.extend_from_slice(head);
            pending.push(b' ');
            continue;
        }
        let joined: Cow<'_, [u8]> = if pending.is_empty() {
            first_line = number + 1;
            Cow::Borrowed(raw)
        } else {
            pending.extend_from_slice(raw);
            Cow::Owned(std::mem::take(&mut pending))
        };
        prepare_line(&decode_line(&joined, first_line)?, first_line, &mut out)?;
    }
    if !pending.is_empty() {
        prepare_line(&decode_line(&pending, first_line)?, first_line, &mut out)?;
    }
    Ok(out)
}

/// A line as text. Non-UTF-8 bytes are accepted (replaced by U+FFFD) only
/// in statements that carry names or comments; anywhere else they mean the
/// file is not OBJ text.
fn decode_line(line: &[u8], number: usize) -> Result<Cow<'_, str>, LoadError> {
    if let Ok(text) = std::str::from_utf8(line) {
        return Ok(Cow::Borrowed(text));
    }
    let keyword = line
        .split(|b| b.is_ascii_whitespace())
        .find(|w| !w.is_empty())
        .unwrap_or_default();
    let named =
        matches!(keyword, b"o" | b"g" | b"s" | b"usemtl" | b"mtllib") || keyword.starts_with(b"#");
    if named {
        Ok(String::from_utf8_lossy(line))
    } else {
        Err(LoadError::Obj(format!(
            "line {number} is not valid UTF-8 text"
        )))
    }
}

/// Adds one line to both texts; `v` lines are checked here, so that a bad
/// one is reported with its line number and what is wrong (tobj would say
/// "position parse error" or, for five numbers, "color parse error").
fn prepare_line(line: &str, number: usize, out: &mut Prepared) -> Result<(), LoadError> {
    let mut words = line.split_whitespace();
    let keep_in_merged = match words.next() {
        Some("mtllib" | "usemtl") => return Ok(()),
        Some("l" | "p") => {
            // Polylines and point sets: tobj would read `l a b c` as a
            // polygon and ignores `p`; both are skipped and counted here.
            out.skipped_elements += 1;
            return Ok(());
        }
        Some("o" | "g") => false,
        Some("v") => {
            let rest: Vec<&str> = words.collect();
            if let Some(bad) = rest.iter().find(|w| w.parse::<f32>().is_err()) {
                return Err(LoadError::Obj(format!(
                    "line {number}: vertex coordinate {bad:?} is not a number"
                )));
            }
            match rest.len() {
                3 => {}
                4 | 6 | 7 => {
                    // `v x y z w`, `v x y z r g b`, `v x y z r g b a`:
                    // keep the position (weights and colours are unused)
                    let line = format!("v {} {} {}", rest[0], rest[1], rest[2]);
                    push_line(&mut out.with_objects, &line);
                    push_line(&mut out.merged, &line);
                    return Ok(());
                }
                n => {
                    return Err(LoadError::Obj(format!(
                        "line {number}: a vertex has {n} numbers; expected 3 (x y z), \
                         4 (x y z w), 6 (x y z r g b) or 7 (x y z r g b a)"
                    )))
                }
            }
            true
        }
        _ => true,
    };
    push_line(&mut out.with_objects, line);
    if keep_in_merged {
        push_line(&mut out.merged, line);
    }
    Ok(())
}

fn push_line(out: &mut Vec<u8>, line: &str) {
    out.extend_from_slice(line.as_bytes());
    out.push(b'\n');
}

/// Runs tobj on prepared text.
fn parse(text: &[u8]) -> Result<Vec<tobj::Model>, LoadError> {
    // The update covers tobj's feature-gated fields (merging, reordering).
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        single_index: false,
        triangulate: false,
        ignore_points: false,
        ignore_lines: false,
        ..tobj::LoadOptions::default()
    };
    let mut reader = std::io::Cursor::new(text);
    let result = guard("tobj", || {
        tobj::load_obj_buf(&mut reader, &options, |_| Ok((Vec::new(), HashMap::new())))
    })?;
    match result {
        Ok((models, _materials)) => Ok(models),
        Err(e) => Err(LoadError::Obj(e.to_string())),
    }
}

/// Element counts of one tobj model.
#[derive(Debug, Clone, Copy, Default)]
struct Counts {
    elements: usize,
    skipped: usize,
}

/// Fan-triangulates one tobj model. The outer error is a structural problem
/// (or a limit); the inner one is the [`Mesh`] validation, which the caller
/// attributes to an object.
#[allow(clippy::type_complexity)]
fn triangulate(
    mesh: &tobj::Mesh,
    limits: &LoadLimits,
) -> Result<(Result<Mesh, MeshError>, Counts), LoadError> {
    let corrupt = |what: &str| LoadError::Obj(format!("tobj returned inconsistent data: {what}"));
    let indices = &mesh.indices;
    if !mesh.positions.len().is_multiple_of(3) {
        return Err(corrupt("position count is not a multiple of 3"));
    }
    let mut counts = Counts::default();
    // Count first, so the triangle buffer is sized by a checked number.
    let mut triangle_count = 0usize;
    if mesh.face_arities.is_empty() {
        if !indices.len().is_multiple_of(3) {
            return Err(corrupt("index count is not a multiple of 3"));
        }
        counts.elements = indices.len() / 3;
        triangle_count = counts.elements;
    } else {
        let mut total = 0usize;
        for &n in &mesh.face_arities {
            let n = n as usize;
            total = total.saturating_add(n);
            counts.elements += 1;
            if n < 3 {
                counts.skipped += 1;
            } else {
                triangle_count += n - 2;
            }
        }
        if total != indices.len() {
            return Err(corrupt("face arities do not add up to the index count"));
        }
    }
    limits.check(mesh.positions.len() / 3, triangle_count)?;

    let mut triangles = Vec::with_capacity(triangle_count);
    if mesh.face_arities.is_empty() {
        triangles.extend(indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
    } else {
        let mut rest = indices.as_slice();
        for &n in &mesh.face_arities {
            // The arities were checked to add up to the index count.
            let Some((face, tail)) = rest.split_at_checked(n as usize) else {
                return Err(corrupt("face arities do not add up to the index count"));
            };
            rest = tail;
            if let [first, others @ ..] = face {
                triangles.extend(others.windows(2).map(|w| [*first, w[0], w[1]]));
            }
        }
    }
    let mut positions: Vec<Vec3> = mesh
        .positions
        .chunks_exact(3)
        .map(|c| Vec3::new(c[0], c[1], c[2]))
        .collect();
    if counts.skipped > 0 {
        compact(&mut positions, &mut triangles);
    }
    Ok((Mesh::new(positions, triangles), counts))
}

/// Drops vertices no triangle uses (those of skipped points and lines),
/// keeping the order of the others.
fn compact(positions: &mut Vec<Vec3>, triangles: &mut [[u32; 3]]) {
    const UNUSED: u32 = NO_INDEX;
    let mut remap = vec![UNUSED; positions.len()];
    for &i in triangles.iter().flatten() {
        if let Some(slot) = remap.get_mut(i as usize) {
            *slot = 0;
        }
    }
    let mut next = 0u32;
    let mut kept = Vec::with_capacity(positions.len());
    for (slot, p) in remap.iter_mut().zip(positions.iter()) {
        if *slot != UNUSED {
            *slot = next;
            next += 1;
            kept.push(*p);
        }
    }
    for i in triangles.iter_mut().flatten() {
        // An out-of-range index stays out of range for Mesh::new to report.
        *i = remap.get(*i as usize).copied().unwrap_or(NO_INDEX);
    }
    *positions = kept;
}
