//! Why a file could not be loaded, and the guard that turns a parser's
//! panic into one of those reasons.

use std::path::PathBuf;

use crate::mesh::MeshError;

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
    /// A glTF primitive decoded but is not a valid [`Mesh`](crate::Mesh) (non-finite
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
    /// deeper than [`LoadLimits::max_node_depth`](crate::io::load::LoadLimits::max_node_depth), a dangling reference or a
    /// non-finite transform.
    #[error("glTF node {node}: {reason}")]
    Node {
        /// Index of the node in the glTF `nodes` array.
        node: usize,
        /// What was wrong.
        reason: String,
    },
    /// An OBJ object/group is not a valid [`Mesh`](crate::Mesh) (for example a NaN
    /// position).
    #[error("OBJ object {object} ({name:?}): {source}")]
    InvalidObject {
        /// Index of the object in [`LoadedScene::objects`](crate::io::load::LoadedScene::objects) order.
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
    /// The output would exceed a [`LoadLimits`](crate::io::load::LoadLimits) bound.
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
    /// The file is larger than [`LoadLimits::max_file_bytes`](crate::io::load::LoadLimits::max_file_bytes) (checked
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
