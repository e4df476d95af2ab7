//! glTF 2.0 and GLB through the [gltf](https://docs.rs/gltf) crate's JSON
//! schema (`gltf::json`).
//!
//! gltf-json deserializes the JSON (inside [`std::panic::catch_unwind`]);
//! everything after that is done here on the raw schema with checked
//! lookups, so no index, offset or count in the file is trusted. Scenes and
//! node transforms are applied (a mesh used by several nodes appears once
//! per node), triangle strips and fans become counter-clockwise lists,
//! points and lines are skipped and counted, and a required extension that
//! changes geometry is [`LoadError::UnsupportedExtension`]. What is
//! followed, section by section of the specification, is in docs/gltf.md.
//!
//! ```
//! use shadow_volume::io::load::{load_gltf_from_slice, LoadError};
//! let json = r#"{
//!   "asset": {"version": "2.0"},
//!   "buffers": [{"byteLength": 36,
//!     "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
//!   "bufferViews": [{"buffer": 0, "byteLength": 36}],
//!   "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
//!   "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
//!   "nodes": [{"mesh": 0, "translation": [0, 0, 5]}],
//!   "scenes": [{"nodes": [0]}]
//! }"#;
//! let scene = load_gltf_from_slice(json.as_bytes(), None)?;
//! assert_eq!(scene.mesh.triangles(), &[[0, 1, 2]]);
//! assert_eq!(scene.mesh.positions()[1], glam::Vec3::new(1.0, 0.0, 5.0));
//! # Ok::<(), LoadError>(())
//! ```
//!
//! The work is split by stage, one private submodule each: `container`
//! (GLB chunks, the JSON schema, `asset.version` and required extensions),
//! `buffers` (the BIN chunk, `data:` URIs and external files), `accessor`
//! (range-checked accessor reads, strides, sparse and zero-filled
//! accessors, index types), `primitive` (topology modes to
//! counter-clockwise triangle lists) and `nodes` (scenes, the node walk,
//! transforms and instancing).

mod accessor;
mod buffers;
mod container;
mod nodes;
mod primitive;

use std::path::Path;

use self::accessor::AccessorReader;
use self::buffers::Buffers;
use self::container::{check_asset_and_extensions, compression_used, parse_json, split_glb};
use self::primitive::Decoder;
use crate::io::load::{read_regular_file, LoadError, LoadLimits, LoadedScene};

/// Loads a `.gltf` or `.glb` file; external buffers are read relative to
/// its directory.
///
/// ```
/// use shadow_volume::io::load::{load_gltf, LoadError};
/// let dir = std::env::temp_dir().join(format!("sv-gltf-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// // positions of one triangle in an external buffer file
/// let bytes: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
///     .iter().flat_map(|f| f.to_le_bytes()).collect();
/// std::fs::write(dir.join("tri.bin"), &bytes).unwrap();
/// std::fs::write(dir.join("tri.gltf"), r#"{"asset": {"version": "2.0"},
///   "buffers": [{"byteLength": 36, "uri": "tri.bin"}],
///   "bufferViews": [{"buffer": 0, "byteLength": 36}],
///   "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
///   "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
///   "nodes": [{"mesh": 0}], "scene": 0, "scenes": [{"nodes": [0]}]}"#).unwrap();
/// assert_eq!(load_gltf(&dir.join("tri.gltf"))?.mesh.triangles().len(), 1);
/// # std::fs::remove_dir_all(&dir).ok();
/// # Ok::<(), LoadError>(())
/// ```
pub fn load_gltf(path: &Path) -> Result<LoadedScene, LoadError> {
    load_gltf_with(path, &LoadLimits::default())
}

/// [`load_gltf`] with explicit [`LoadLimits`].
///
/// ```
/// use shadow_volume::io::load::{load_gltf_with, LoadError, LoadLimits};
/// let err = load_gltf_with("missing.glb".as_ref(), &LoadLimits::default()).unwrap_err();
/// assert!(matches!(err, LoadError::Io { .. }));
/// ```
pub fn load_gltf_with(path: &Path, limits: &LoadLimits) -> Result<LoadedScene, LoadError> {
    let bytes = read_regular_file(path, limits.max_file_bytes)?;
    let base_dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    load_gltf_from_slice_with(&bytes, Some(base_dir), limits)
}

/// Loads glTF JSON or GLB bytes. With `base_dir` `None`, a buffer that
/// refers to an external file is an error (`data:` URIs and the GLB BIN
/// chunk still work).
///
/// ```
/// use shadow_volume::io::load::{load_gltf_from_slice, LoadError};
/// let draco = br#"{"asset": {"version": "2.0"},
///                  "extensionsUsed": ["KHR_draco_mesh_compression"],
///                  "extensionsRequired": ["KHR_draco_mesh_compression"]}"#;
/// match load_gltf_from_slice(draco, None) {
///     Err(LoadError::UnsupportedExtension(name)) => assert_eq!(name, "KHR_draco_mesh_compression"),
///     other => panic!("{other:?}"),
/// }
/// let external = br#"{"asset": {"version": "2.0"}, "buffers": [{"byteLength": 4, "uri": "a.bin"}],
///   "bufferViews": [{"buffer": 0, "byteLength": 4}],
///   "accessors": [{"bufferView": 0, "componentType": 5126, "count": 0, "type": "VEC3"}],
///   "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}]}"#;
/// assert!(matches!(load_gltf_from_slice(external, None), Err(LoadError::Gltf(_))));
/// ```
pub fn load_gltf_from_slice(
    bytes: &[u8],
    base_dir: Option<&Path>,
) -> Result<LoadedScene, LoadError> {
    load_gltf_from_slice_with(bytes, base_dir, &LoadLimits::default())
}

/// [`load_gltf_from_slice`] with explicit [`LoadLimits`].
///
/// ```
/// use shadow_volume::io::load::{load_gltf_from_slice_with, LoadError, LoadLimits};
/// // a node that is its own child
/// let cyclic = br#"{"asset": {"version": "2.0"}, "nodes": [{"children": [0]}],
///                   "scenes": [{"nodes": [0]}]}"#;
/// let err = load_gltf_from_slice_with(cyclic, None, &LoadLimits::default()).unwrap_err();
/// assert!(matches!(err, LoadError::Node { node: 0, .. }));
/// ```
pub fn load_gltf_from_slice_with(
    bytes: &[u8],
    base_dir: Option<&Path>,
    limits: &LoadLimits,
) -> Result<LoadedScene, LoadError> {
    let (json_bytes, bin) = if bytes.starts_with(b"glTF") {
        split_glb(bytes)?
    } else {
        (bytes, None)
    };
    let root = parse_json(json_bytes)?;
    check_asset_and_extensions(&root)?;
    let accessors = AccessorReader::new(
        &root,
        Buffers::new(&root, bin, base_dir, limits.max_file_bytes),
        compression_used(&root),
        limits.max_zero_filled,
    );
    let mut decoder = Decoder::new(&root, accessors, limits);
    nodes::instance_scenes(&root, &mut decoder, limits)
}
