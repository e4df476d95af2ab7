//! Mesh loaders for untrusted OBJ and glTF 2.0 / GLB files.
//!
//! Every loader returns a [`LoadedScene`]: one merged [`Mesh`](crate::Mesh) plus the
//! same geometry split per OBJ object/group or per glTF mesh instance. The
//! format-specific rules are documented in `obj` (tobj's parser, fan
//! triangulation) and `gltf` (glTF 2.0 primitives, topology modes,
//! accessors, node transforms).
//!
//! # Untrusted input
//!
//! No function here panics on any input, and nothing allocates by a count
//! read from a file before that count has been checked against the bytes
//! actually present or against [`LoadLimits`]:
//!
//! * the third-party parsers (tobj, gltf's JSON schema) run inside
//!   [`std::panic::catch_unwind`]; a caught panic becomes
//!   [`LoadError::ParserPanicked`] (the process panic hook still runs, so a
//!   message may appear on stderr; with `panic = "abort"` such a panic
//!   aborts instead, as nothing can be caught);
//! * every accessor's `count × stride` is checked against its buffer view and
//!   the buffer's real length before anything is decoded;
//! * node hierarchies are walked iteratively with a depth limit and cycle
//!   detection, and instancing is bounded by [`LoadLimits`];
//! * positions and indices go through [`Mesh::new`](crate::Mesh::new), so a NaN or an
//!   out-of-range index comes back as an error naming the primitive or object.
//!
//! ```
//! use shadow_volume::io::load::{load_obj_from_bytes, LoadError};
//! let scene = load_obj_from_bytes(b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")?;
//! assert_eq!(scene.mesh.triangles().len(), 2);
//! # Ok::<(), LoadError>(())
//! ```

use std::path::Path;

mod error;
mod file;
#[cfg(feature = "gltf")]
mod gltf;
#[cfg(feature = "obj")]
mod obj;
mod scene;

pub(crate) use self::error::guard;
pub use self::error::LoadError;
pub use self::file::read_regular_file;
#[cfg(feature = "gltf")]
pub use self::gltf::{load_gltf, load_gltf_from_slice, load_gltf_from_slice_with, load_gltf_with};
#[cfg(feature = "obj")]
pub use self::obj::{load_obj, load_obj_from_bytes, load_obj_from_bytes_with, load_obj_with};
pub(crate) use self::scene::append;
pub use self::scene::{LoadLimits, LoadedObject, LoadedScene};

/// Loads an OBJ, glTF or GLB file, chosen by its extension (`.obj`,
/// `.gltf`, `.glb`, case-insensitive).
///
/// A glTF file's external buffers are read relative to its directory.
///
/// ```
/// use shadow_volume::io::load::{load_file, LoadError};
/// let dir = std::env::temp_dir().join(format!("sv-load-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let path = dir.join("TRI.OBJ");
/// std::fs::write(&path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
/// assert_eq!(load_file(&path)?.mesh.triangles().len(), 1);
/// assert!(matches!(load_file(&dir.join("x.stl")), Err(LoadError::UnknownFormat(_))));
/// # std::fs::remove_dir_all(&dir).ok();
/// # Ok::<(), LoadError>(())
/// ```
pub fn load_file(path: &Path) -> Result<LoadedScene, LoadError> {
    load_file_with(path, &LoadLimits::default())
}

/// [`load_file`] with explicit [`LoadLimits`].
///
/// ```
/// use shadow_volume::io::load::{load_file_with, LoadError, LoadLimits};
/// let err = load_file_with("no/such/file.glb".as_ref(), &LoadLimits::default()).unwrap_err();
/// assert!(matches!(err, LoadError::Io { .. }));
/// ```
pub fn load_file_with(path: &Path, limits: &LoadLimits) -> Result<LoadedScene, LoadError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        #[cfg(feature = "obj")]
        Some("obj") => obj::load_obj_with(path, limits),
        #[cfg(feature = "gltf")]
        Some("gltf" | "glb") => gltf::load_gltf_with(path, limits),
        _ => Err(LoadError::UnknownFormat(path.to_path_buf())),
    }
}
