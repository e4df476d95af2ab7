//! Mesh loaders for untrusted OBJ and glTF 2.0 / GLB files.
//!
//! Every loader returns a [`LoadedScene`]: one merged [`Mesh`] plus the
//! same geometry split per OBJ object/group or per glTF mesh instance. The
//! format-specific rules are documented in [`obj`] (tobj's parser, fan
//! triangulation) and [`gltf`] (glTF 2.0 primitives, topology modes,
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
//! * positions and indices go through [`Mesh::new`], so a NaN or an
//!   out-of-range index comes back as an error naming the primitive or object.
//!
//! ```
//! use shadow_volume::io::load::{load_obj_from_bytes, LoadError};
//! let scene = load_obj_from_bytes(b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")?;
//! assert_eq!(scene.mesh.triangles().len(), 2);
//! # Ok::<(), LoadError>(())
//! ```

use std::path::{Path, PathBuf};

use crate::mesh::{Mesh, MeshError};

#[cfg(feature = "gltf")]
pub mod gltf;
#[cfg(feature = "obj")]
pub mod obj;

#[cfg(feature = "gltf")]
pub use self::gltf::{load_gltf, load_gltf_from_slice, load_gltf_from_slice_with, load_gltf_with};
#[cfg(feature = "obj")]
pub use self::obj::{load_obj, load_obj_from_bytes, load_obj_from_bytes_with, load_obj_with};

/// Why a file could not be loaded.
///
/// Every variant prints as one line that says what was wrong and where.
///
/// ```
/// use shadow_volume::io::load::LoadError;
/// let err = LoadError::UnsupportedExtension("KHR_draco_mesh_compression".into());
/// assert_eq!(
///     err.to_string(),
///     "glTF: required extension KHR_draco_mesh_compression is not supported"
/// );
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoadError {
    /// A file (the model itself or an external glTF buffer) could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file that could not be read.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// The OBJ text is malformed (tobj's error, or a check of ours).
    #[error("OBJ: {0}")]
    Obj(String),
    /// The glTF/GLB structure is malformed or inconsistent.
    #[error("glTF: {0}")]
    Gltf(String),
    /// The glTF file requires an extension this loader does not implement
    /// (Draco or meshopt compression, mesh quantization, ...).
    #[error("glTF: required extension {0} is not supported")]
    UnsupportedExtension(String),
    /// A glTF accessor has no data of its own because it is stored with a
    /// compression extension that the file lists in `extensionsUsed` (not
    /// `extensionsRequired`) and this loader does not implement.
    #[error("glTF accessor {accessor}: no bufferView; its data is stored with {extension} (listed in extensionsUsed), which is not supported")]
    CompressedAccessor {
        /// Index of the accessor in the glTF `accessors` array.
        accessor: usize,
        /// The extension, e.g. `KHR_draco_mesh_compression`.
        extension: String,
    },
    /// A glTF primitive's data could not be decoded (bad accessor, bad mode,
    /// wrong component type, data out of bounds, ...).
    #[error("glTF mesh {mesh} primitive {primitive}: {reason}")]
    Primitive {
        /// Index of the mesh in the glTF `meshes` array.
        mesh: usize,
        /// Index of the primitive within that mesh.
        primitive: usize,
        /// What was wrong.
        reason: String,
    },
    /// A glTF primitive decoded but is not a valid [`Mesh`] (non-finite
    /// position, index out of range, index count not a multiple of three).
    #[error("glTF mesh {mesh} primitive {primitive}: {source}")]
    InvalidPrimitive {
        /// Index of the mesh in the glTF `meshes` array.
        mesh: usize,
        /// Index of the primitive within that mesh.
        primitive: usize,
        /// The validation failure.
        source: MeshError,
    },
    /// A glTF node is unusable: a cycle, a node with two parents, a hierarchy
    /// deeper than [`LoadLimits::max_node_depth`], a dangling reference or a
    /// non-finite transform.
    #[error("glTF node {node}: {reason}")]
    Node {
        /// Index of the node in the glTF `nodes` array.
        node: usize,
        /// What was wrong.
        reason: String,
    },
    /// An OBJ object/group is not a valid [`Mesh`] (for example a NaN
    /// position).
    #[error("OBJ object {object} ({name:?}): {source}")]
    InvalidObject {
        /// Index of the object in [`LoadedScene::objects`] order.
        object: usize,
        /// Its name.
        name: String,
        /// The validation failure.
        source: MeshError,
    },
    /// The merged mesh is invalid (in practice: more vertices than `u32`
    /// indices can address).
    #[error("merged mesh: {0}")]
    InvalidMesh(MeshError),
    /// The output would exceed a [`LoadLimits`] bound.
    #[error("{what} count would exceed the limit of {limit}")]
    TooLarge {
        /// `"vertex"`, `"triangle"`, `"element"` (of a zero-filled glTF
        /// accessor) or `"instance"`.
        what: &'static str,
        /// The limit that was hit.
        limit: usize,
    },
    /// A third-party parser panicked; the input is treated as malformed.
    /// The text names the parser (`tobj` or `gltf`) and gives its message.
    #[error("parser panicked on this input (treated as malformed): {0}")]
    ParserPanicked(String),
    /// The path is not a regular file (a directory, a FIFO, a device such as
    /// `/dev/zero`, or a symlink to one): reading it could block forever or
    /// never end, so it is refused before it is opened for reading.
    #[error("cannot read {}: not a regular file ({kind})", path.display())]
    NotAFile {
        /// The path as given.
        path: PathBuf,
        /// What it is instead: `"directory"`, `"FIFO"`, `"device"`, ….
        kind: &'static str,
    },
    /// The file is larger than [`LoadLimits::max_file_bytes`] (checked
    /// before reading, and again while reading, for a file that grows).
    #[error("cannot read {}: larger than the limit of {limit} bytes", path.display())]
    FileTooLarge {
        /// The file.
        path: PathBuf,
        /// The limit in bytes.
        limit: u64,
    },
    /// A glTF buffer URI points outside the folder of the file that names
    /// it (`..`, an absolute path, or a symlink leading out). The message
    /// repeats the URI as written and names nothing outside the folder.
    #[error("glTF buffer {buffer}: URI {uri:?} leads outside the file's folder; refused")]
    OutsideFolder {
        /// Index of the buffer in the glTF `buffers` array.
        buffer: usize,
        /// The URI as written in the file.
        uri: String,
    },
    /// The file extension is not `.obj`, `.gltf` or `.glb`.
    #[error("unknown mesh format for {}: expected .obj, .gltf or .glb", .0.display())]
    UnknownFormat(PathBuf),
}

/// One OBJ object/group, or one glTF mesh instance (a node with a mesh), in
/// world space.
///
/// ```
/// use shadow_volume::io::load::{load_obj_from_bytes, LoadError};
/// let scene = load_obj_from_bytes(b"o tri\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")?;
/// assert_eq!(scene.objects[0].name, "tri");
/// assert_eq!(scene.objects[0].mesh.triangles().len(), 1);
/// # Ok::<(), LoadError>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoadedObject {
    /// The OBJ object/group name, or the glTF node name (falling back to the
    /// mesh name, then to `"node N"`).
    pub name: String,
    /// The object's triangles, with their own compact vertex array.
    pub mesh: Mesh,
}

/// Everything a loader read from one file.
///
/// ```
/// use shadow_volume::io::load::{load_obj_from_bytes, LoadError};
/// let scene = load_obj_from_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nl 1 2\n")?;
/// assert_eq!(scene.mesh.triangles().len(), 1);
/// assert_eq!((scene.primitives, scene.skipped_primitives), (2, 1));
/// # Ok::<(), LoadError>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
#[non_exhaustive]
pub struct LoadedScene {
    /// All triangles of the file merged into one mesh.
    ///
    /// For OBJ this keeps the file's vertex sharing across objects (only
    /// vertices used by some element are kept); for glTF it is the
    /// concatenation of [`objects`](Self::objects).
    pub mesh: Mesh,
    /// The same geometry per OBJ object/group (in file order) or per glTF
    /// mesh instance (in scene traversal order, one entry per node that
    /// carries a mesh).
    pub objects: Vec<LoadedObject>,
    /// Primitives that produced no triangles because they are points or
    /// lines: OBJ `l` and `p` statements and `f` elements with fewer than
    /// three vertices; glTF primitives of mode POINTS/LINES/LINE_LOOP/
    /// LINE_STRIP or without POSITION.
    pub skipped_primitives: usize,
    /// Primitives read, skipped ones included: OBJ `f`/`l`/`p` statements,
    /// or glTF primitive instances (a primitive of a mesh used by two nodes
    /// counts twice).
    pub primitives: usize,
}

/// Bounds on what a loader may produce, so that a small hostile file
/// (deep instancing, huge zero-filled accessors) cannot exhaust memory.
///
/// ```
/// use shadow_volume::io::load::{LoadError, LoadLimits};
/// let tiny = LoadLimits { max_triangles: 1, ..LoadLimits::default() };
/// let quad = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
/// let err = shadow_volume::io::load::load_obj_from_bytes_with(quad, &tiny).unwrap_err();
/// assert!(matches!(err, LoadError::TooLarge { what: "triangle", .. }));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LoadLimits {
    /// Most vertices in the merged mesh (default 2^26).
    pub max_vertices: usize,
    /// Most triangles in the merged mesh (default 2^26).
    pub max_triangles: usize,
    /// Deepest glTF node hierarchy accepted (default 1024).
    pub max_node_depth: usize,
    /// Most glTF instances (default 2^20): node visits (a node counts once
    /// per scene that reaches it) plus primitive instances. This bounds the
    /// work of walking many scenes over large node trees, or many nodes
    /// over meshes with many (even empty) primitives.
    pub max_instances: usize,
    /// Largest file read, in bytes (default 2^32): the model itself and
    /// each external glTF buffer.
    pub max_file_bytes: u64,
    /// Most elements, over all accessors of a glTF file together, of
    /// accessors without a buffer view (default 2^20). Their data is zeros
    /// (plus sparse substitutions) that the file does not contain, so
    /// without this bound a few hundred bytes could ask for gigabytes.
    pub max_zero_filled: usize,
}

impl Default for LoadLimits {
    /// 2^26 vertices, 2^26 triangles (about 800 MB each), depth 1024,
    /// 2^20 instances, files up to 4 GiB, 2^20 zero-filled elements.
    ///
    /// ```
    /// # use shadow_volume::io::load::LoadLimits;
    /// assert_eq!(LoadLimits::default().max_node_depth, 1024);
    /// ```
    fn default() -> Self {
        Self {
            max_vertices: 1 << 26,
            max_triangles: 1 << 26,
            max_node_depth: 1024,
            max_instances: 1 << 20,
            max_file_bytes: 1 << 32,
            max_zero_filled: 1 << 20,
        }
    }
}

impl LoadLimits {
    /// Checks that a mesh of `vertices` and `triangles` fits the limits.
    pub(crate) fn check(&self, vertices: usize, triangles: usize) -> Result<(), LoadError> {
        if vertices > self.max_vertices {
            return Err(LoadError::TooLarge {
                what: "vertex",
                limit: self.max_vertices,
            });
        }
        if triangles > self.max_triangles {
            return Err(LoadError::TooLarge {
                what: "triangle",
                limit: self.max_triangles,
            });
        }
        Ok(())
    }
}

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

/// Reads a whole regular file of at most `max_bytes` bytes.
///
/// Anything else is refused before it is opened for reading — a FIFO
/// would block, `/dev/zero` or `/dev/urandom` would never end — whether
/// named directly or through a symlink ([`LoadError::NotAFile`]). The size
/// is checked from the metadata first and again while reading, so a file
/// that grows meanwhile stops at the limit ([`LoadError::FileTooLarge`]).
///
/// ```
/// use shadow_volume::io::load::{read_regular_file, LoadError};
/// # #[cfg(unix)] {
/// assert!(matches!(read_regular_file("/dev/zero".as_ref(), 1 << 20), Err(LoadError::NotAFile { .. })));
/// # }
/// let path = std::env::temp_dir().join(format!("sv-read-doc-{}", std::process::id()));
/// std::fs::write(&path, b"12345").unwrap();
/// assert!(matches!(read_regular_file(&path, 4), Err(LoadError::FileTooLarge { limit: 4, .. })));
/// assert_eq!(read_regular_file(&path, 5)?, b"12345");
/// # std::fs::remove_file(&path).ok();
/// # Ok::<(), LoadError>(())
/// ```
pub fn read_regular_file(path: &Path, max_bytes: u64) -> Result<Vec<u8>, LoadError> {
    use std::io::Read;
    let io = |source| LoadError::Io {
        path: path.to_path_buf(),
        source,
    };
    let not_a_file = |meta: &std::fs::Metadata| LoadError::NotAFile {
        path: path.to_path_buf(),
        kind: file_kind(meta),
    };
    let too_large = || LoadError::FileTooLarge {
        path: path.to_path_buf(),
        limit: max_bytes,
    };
    // Follows symlinks: a link to a FIFO is refused like the FIFO.
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(not_a_file(&meta));
    }
    if meta.len() > max_bytes {
        return Err(too_large());
    }
    let file = open_no_block(path).map_err(io)?;
    // The path may have been replaced between the two looks: check the
    // opened file itself.
    let meta = file.metadata().map_err(io)?;
    if !meta.is_file() {
        return Err(not_a_file(&meta));
    }
    let expected = meta.len().min(max_bytes);
    let mut out = Vec::with_capacity(usize::try_from(expected).unwrap_or(0));
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut out)
        .map_err(io)?;
    if out.len() as u64 > max_bytes {
        return Err(too_large());
    }
    Ok(out)
}

/// Opens for reading without blocking on a FIFO (`O_NONBLOCK` on Unix; a
/// regular file ignores the flag).
fn open_no_block(path: &Path) -> std::io::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(all(
        target_os = "linux",
        any(target_arch = "x86_64", target_arch = "aarch64")
    ))]
    {
        use std::os::unix::fs::OpenOptionsExt;
        const O_NONBLOCK: i32 = 0o4000;
        options.custom_flags(O_NONBLOCK);
    }
    options.open(path)
}

/// A word for what a non-regular file is.
fn file_kind(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "FIFO";
        }
        if t.is_char_device() || t.is_block_device() {
            return "device";
        }
        if t.is_socket() {
            return "socket";
        }
    }
    if meta.is_dir() {
        "directory"
    } else {
        "not a regular file"
    }
}

/// Runs a third-party parser, turning a panic into
/// [`LoadError::ParserPanicked`].
pub(crate) fn guard<T>(parser: &'static str, f: impl FnOnce() -> T) -> Result<T, LoadError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).map_err(|payload| {
        let message = if let Some(s) = payload.downcast_ref::<&str>() {
            (*s).to_owned()
        } else if let Some(s) = payload.downcast_ref::<String>() {
            s.clone()
        } else {
            "non-string panic payload".to_owned()
        };
        LoadError::ParserPanicked(format!("{parser}: {message}"))
    })
}

/// Appends `object` to `merged`, mapping an overflow to
/// [`LoadError::InvalidMesh`].
pub(crate) fn append(merged: &mut Mesh, object: &Mesh) -> Result<(), LoadError> {
    merged.append(object).map_err(LoadError::InvalidMesh)
}
