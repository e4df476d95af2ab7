//! glTF 2.0 and GLB through the [gltf](https://docs.rs/gltf) crate's JSON
//! schema (`gltf::json`).
//!
//! gltf-json deserializes the JSON (inside [`std::panic::catch_unwind`]);
//! everything after that is done here on the raw schema with checked
//! lookups, so no index, offset or count in the file is trusted. Only what
//! the geometry needs is checked: a dangling reference in a part this loader
//! never reads (a material, an animation, the indices of a primitive that is
//! skipped) is not an error. What is followed, by section of the glTF 2.0
//! specification:
//!
//! * **Scenes, Nodes and Hierarchy, Transformations**: the default `scene`
//!   is loaded, or every scene if there is none (without scenes: every root
//!   node; without nodes: every mesh once). A node's `matrix`, or its
//!   `translation · rotation · scale`, is composed parent-first and applied
//!   to its mesh; a mesh used by several nodes appears once per node. The
//!   hierarchy must be disjoint strict trees: a cycle, a node reached twice,
//!   or a depth over [`LoadLimits::max_node_depth`] is a
//!   [`LoadError::Node`]. Per *Skins*, the transform of a skinned mesh's node
//!   is ignored; skinning and morph targets are not evaluated (the bind-pose
//!   positions are used).
//! * **Buffers and Buffer Views**: buffer 0 of a GLB without `uri` is the BIN
//!   chunk (which may be longer than `byteLength` by padding); `data:` URIs
//!   (RFC 2397, base64 or percent-encoded) and relative file URIs (resolved
//!   against the glTF file's directory; absolute paths and other schemes are
//!   refused) must hold exactly `byteLength` bytes. Buffers are read only
//!   when a primitive needs them.
//! * **Accessors**, *Sparse Accessors*: `byteOffset + byteStride·(count-1) +
//!   element size` must fit the buffer view, and the view must fit the
//!   buffer, before anything is decoded; an accessor without `bufferView` is
//!   zeros (bounded by [`LoadLimits`]); sparse substitutions are applied with
//!   every index checked.
//! * **Meshes** (overview, topology types): POSITION must be `VEC3` `FLOAT`;
//!   indices `SCALAR` unsigned byte/short/int, or none (non-indexed). Modes
//!   TRIANGLES (4), TRIANGLE_STRIP (5), `pᵢ = {vᵢ, vᵢ₊₁₊ᵢ﹪₂, vᵢ₊₂₋ᵢ﹪₂}`, and
//!   TRIANGLE_FAN (6), `pᵢ = {vᵢ₊₁, vᵢ₊₂, v₀}`, become triangle lists that
//!   are all counter-clockwise; POINTS and LINES/LINE_LOOP/LINE_STRIP (and
//!   primitives without POSITION, which the spec says to skip) are skipped
//!   and counted. When the node's global transform has a negative
//!   determinant the file's winding is clockwise, so triangles are reversed
//!   to keep the output counter-clockwise.
//! * **GLB File Format**: 12-byte header (magic, version 2, length), a JSON
//!   chunk first, an optional BIN chunk second; any other chunk is ignored
//!   (unknown types as the spec requires, duplicates as harmless).
//! * **Extensions**: a required extension that changes geometry and is not
//!   implemented (`KHR_draco_mesh_compression`, `EXT_meshopt_compression`,
//!   `KHR_meshopt_compression`, `KHR_mesh_quantization`, or anything not
//!   known to affect only materials, textures or lights) is
//!   [`LoadError::UnsupportedExtension`]. Draco or meshopt that is only
//!   *used* falls back to the plain accessors; an accessor left without data
//!   there is reported as that extension too.
//!
//! ```
//! use shadow_volume::load::{load_gltf_from_slice, LoadError};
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

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use ::gltf::json;
use glam::{DMat4, DQuat, DVec3, Vec3};
use json::accessor::{ComponentType, Type};
use json::mesh::{Mode, Semantic};
use json::validation::Checked;

use super::{append, guard, read_file, LoadError, LoadLimits, LoadedObject, LoadedScene};
use crate::{Mesh, MeshError};

/// Required extensions that change how geometry is stored and that this
/// loader does not implement.
const GEOMETRY_EXTENSIONS: &[&str] = &[
    "KHR_draco_mesh_compression",
    "EXT_meshopt_compression",
    "KHR_meshopt_compression",
    "KHR_mesh_quantization",
];

/// Compression extensions whose data may be missing from the plain
/// accessors when the extension is merely used.
const COMPRESSION_EXTENSIONS: &[&str] = &[
    "KHR_draco_mesh_compression",
    "EXT_meshopt_compression",
    "KHR_meshopt_compression",
];

/// Whether a required extension can be ignored because it only affects
/// appearance (materials, textures, lights) or metadata, never positions,
/// indices or node transforms.
fn extension_is_ignorable(name: &str) -> bool {
    name.starts_with("KHR_materials_")
        || matches!(
            name,
            "KHR_texture_transform"
                | "KHR_texture_basisu"
                | "EXT_texture_webp"
                | "EXT_texture_avif"
                | "MSFT_texture_dds"
                | "KHR_lights_punctual"
                | "EXT_lights_image_based"
                | "KHR_xmp"
                | "KHR_xmp_json_ld"
        )
}

/// Loads a `.gltf` or `.glb` file; external buffers are read relative to
/// its directory.
///
/// ```
/// use shadow_volume::load::{load_gltf, LoadError};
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
/// use shadow_volume::load::{load_gltf_with, LoadError, LoadLimits};
/// let err = load_gltf_with("missing.glb".as_ref(), &LoadLimits::default()).unwrap_err();
/// assert!(matches!(err, LoadError::Io { .. }));
/// ```
pub fn load_gltf_with(path: &Path, limits: &LoadLimits) -> Result<LoadedScene, LoadError> {
    let bytes = read_file(path)?;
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
/// use shadow_volume::load::{load_gltf_from_slice, LoadError};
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
/// use shadow_volume::load::{load_gltf_from_slice_with, LoadError, LoadLimits};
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
    let compression_used = root
        .extensions_used
        .iter()
        .find(|e| COMPRESSION_EXTENSIONS.contains(&e.as_str()))
        .cloned();
    let mut decoder = Decoder {
        root: &root,
        buffers: Buffers {
            root: &root,
            bin,
            base_dir,
            loaded: (0..root.buffers.len()).map(|_| None).collect(),
        },
        limits,
        compression_used,
        cache: vec![None; root.meshes.len()],
    };
    let mut out = Instancer {
        max_instances: limits.max_instances,
        ..Instancer::default()
    };
    let mut walker = Walker::new(&root, limits);
    match &root.scene {
        Some(index) => {
            let scene = root
                .scenes
                .get(index.value())
                .ok_or_else(|| LoadError::Gltf(format!("default scene {index} does not exist")))?;
            walk(&mut walker, &mut decoder, &mut out, &scene_roots(scene))?;
        }
        None if !root.scenes.is_empty() => {
            for scene in &root.scenes {
                walk(&mut walker, &mut decoder, &mut out, &scene_roots(scene))?;
            }
        }
        None if !root.nodes.is_empty() => {
            let mut is_child = vec![false; root.nodes.len()];
            for child in root.nodes.iter().flat_map(|n| n.children.iter().flatten()) {
                if let Some(flag) = is_child.get_mut(child.value()) {
                    *flag = true;
                }
            }
            let roots: Vec<usize> = (0..root.nodes.len()).filter(|&n| !is_child[n]).collect();
            walk(&mut walker, &mut decoder, &mut out, &roots)?;
        }
        None => {
            for m in 0..root.meshes.len() {
                let name = root.meshes[m]
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("mesh {m}"));
                out.instance(&mut decoder, m, name, None, &DMat4::IDENTITY)?;
            }
        }
    }
    out.finish()
}

fn scene_roots(scene: &json::Scene) -> Vec<usize> {
    scene.nodes.iter().map(|n| n.value()).collect()
}

/// Splits a GLB container into its JSON chunk and optional BIN chunk.
fn split_glb(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), LoadError> {
    let err = |m: String| LoadError::Gltf(format!("GLB: {m}"));
    let word = |b: &[u8], at: usize| {
        b.get(at..at + 4)
            .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
    };
    let (Some(version), Some(length)) = (word(bytes, 4), word(bytes, 8)) else {
        return Err(err("file is shorter than the 12-byte header".to_owned()));
    };
    if version != 2 {
        return Err(err(format!("container version {version} is not supported")));
    }
    let length = length as usize;
    if length > bytes.len() {
        return Err(err(format!(
            "header says {length} bytes but the file has {}",
            bytes.len()
        )));
    }
    let Some(mut body) = bytes.get(12..length) else {
        return Err(err(format!("length {length} is shorter than the header")));
    };
    const JSON: u32 = 0x4E4F_534A;
    const BIN: u32 = 0x004E_4942;
    let mut json = None;
    let mut bin = None;
    let mut chunk_no = 0usize;
    while !body.is_empty() {
        let (Some(chunk_len), Some(chunk_type)) = (word(body, 0), word(body, 4)) else {
            return Err(err(format!("chunk {chunk_no} header is truncated")));
        };
        let Some(data) = 8usize
            .checked_add(chunk_len as usize)
            .and_then(|end| body.get(8..end))
        else {
            return Err(err(format!(
                "chunk {chunk_no} claims {chunk_len} bytes but only {} remain",
                body.len().saturating_sub(8)
            )));
        };
        body = &body[8 + data.len()..];
        match (chunk_no, chunk_type) {
            (0, JSON) => json = Some(data),
            (0, _) => return Err(err("the first chunk is not JSON".to_owned())),
            (1, BIN) => bin = Some(data),
            // Unknown chunk types must be ignored; so are misplaced or
            // duplicate JSON/BIN chunks (the first ones are unambiguous).
            _ => {}
        }
        chunk_no += 1;
    }
    match json {
        Some(json) => Ok((json, bin)),
        None => Err(err("no JSON chunk".to_owned())),
    }
}

/// Deserializes the glTF JSON. If the full schema fails, the parts this
/// loader never reads (materials, textures, images, samplers, cameras,
/// skins, animations, root/node/primitive extensions, morph targets) are
/// removed and the rest is tried again, so that a malformed material
/// extension does not stop the geometry from loading. The error reported is
/// the first one, which carries a line and column.
fn parse_json(bytes: &[u8]) -> Result<json::Root, LoadError> {
    let first = guard("gltf", || {
        json::deserialize::from_slice::<json::Root>(bytes)
    })?;
    let error = match first {
        Ok(root) => return Ok(root),
        Err(e) => LoadError::Gltf(format!("invalid JSON: {e}")),
    };
    let retry = guard("gltf", || {
        let mut value: json::Value = json::deserialize::from_slice(bytes).ok()?;
        let object = value.as_object_mut()?;
        for key in [
            "materials",
            "textures",
            "images",
            "samplers",
            "cameras",
            "skins",
            "animations",
            "extensions",
        ] {
            object.remove(key);
        }
        if let Some(nodes) = object.get_mut("nodes").and_then(|n| n.as_array_mut()) {
            for node in nodes.iter_mut().filter_map(|n| n.as_object_mut()) {
                node.remove("extensions");
            }
        }
        if let Some(meshes) = object.get_mut("meshes").and_then(|m| m.as_array_mut()) {
            for mesh in meshes.iter_mut().filter_map(|m| m.as_object_mut()) {
                mesh.remove("extensions");
                let primitives = mesh.get_mut("primitives").and_then(|p| p.as_array_mut());
                for primitive in primitives.into_iter().flatten() {
                    if let Some(primitive) = primitive.as_object_mut() {
                        primitive.remove("extensions");
                        primitive.remove("targets");
                        primitive.remove("material");
                    }
                }
            }
        }
        json::deserialize::from_value::<json::Root>(value).ok()
    })?;
    retry.ok_or(error)
}

fn check_asset_and_extensions(root: &json::Root) -> Result<(), LoadError> {
    let version = &root.asset.version;
    if version.split('.').next() != Some("2") {
        return Err(LoadError::Gltf(format!(
            "asset.version {version:?} is not 2.x"
        )));
    }
    // Geometry extensions first, so a file that requires both quantization
    // and Draco names whichever comes first of those, not a harmless one.
    let required = &root.extensions_required;
    if let Some(name) = required
        .iter()
        .find(|e| GEOMETRY_EXTENSIONS.contains(&e.as_str()))
        .or_else(|| required.iter().find(|e| !extension_is_ignorable(e)))
    {
        return Err(LoadError::UnsupportedExtension(name.clone()));
    }
    Ok(())
}

/// Lazily loaded buffer contents, each exactly `byteLength` long.
struct Buffers<'a> {
    root: &'a json::Root,
    bin: Option<&'a [u8]>,
    base_dir: Option<&'a Path>,
    loaded: Vec<Option<Cow<'a, [u8]>>>,
}

impl<'a> Buffers<'a> {
    /// The bytes of buffer `index`, loading them on first use.
    fn get(&mut self, index: usize) -> Result<&[u8], LoadError> {
        let missing = !matches!(self.loaded.get(index), Some(Some(_)));
        if missing {
            let data = self.load(index)?;
            if let Some(slot) = self.loaded.get_mut(index) {
                *slot = Some(data);
            }
        }
        match self.loaded.get(index) {
            Some(Some(data)) => Ok(data),
            _ => Err(LoadError::Gltf(format!("buffer {index} does not exist"))),
        }
    }

    fn load(&self, index: usize) -> Result<Cow<'a, [u8]>, LoadError> {
        let err = |m: String| LoadError::Gltf(format!("buffer {index}: {m}"));
        let buffer = self
            .root
            .buffers
            .get(index)
            .ok_or_else(|| LoadError::Gltf(format!("buffer {index} does not exist")))?;
        let declared = usize::try_from(buffer.byte_length.0)
            .map_err(|_| err(format!("byteLength {} is too large", buffer.byte_length.0)))?;
        let data: Cow<'a, [u8]> = match &buffer.uri {
            None => match self.bin {
                Some(bin) if index == 0 => match bin.get(..declared) {
                    // The BIN chunk may carry up to 3 bytes of padding (more
                    // is tolerated); never fewer bytes than declared.
                    Some(data) => Cow::Borrowed(data),
                    None => {
                        return Err(err(format!(
                            "byteLength is {declared} but the GLB BIN chunk has {} bytes",
                            bin.len()
                        )))
                    }
                },
                _ if index == 0 => {
                    return Err(err("no uri, and the file has no GLB BIN chunk".to_owned()))
                }
                _ => {
                    return Err(err(
                        "no uri (only buffer 0 of a GLB may use the BIN chunk)".to_owned()
                    ))
                }
            },
            Some(uri)
                if uri
                    .get(..5)
                    .is_some_and(|s| s.eq_ignore_ascii_case("data:")) =>
            {
                Cow::Owned(decode_data_uri(uri.get(5..).unwrap_or_default()).map_err(err)?)
            }
            Some(uri) => {
                let Some(base) = self.base_dir else {
                    return Err(err(format!(
                        "refers to external file {uri:?}, but no base directory was given"
                    )));
                };
                Cow::Owned(read_external(base, uri, declared).map_err(|e| match e {
                    External::Load(e) => e,
                    External::Bad(m) => err(m),
                })?)
            }
        };
        if data.len() != declared {
            return Err(err(format!(
                "byteLength is {declared} but the data has {} bytes",
                data.len()
            )));
        }
        Ok(data)
    }
}

enum External {
    Load(LoadError),
    Bad(String),
}

/// Reads a relative-URI buffer file, refusing absolute paths, URI schemes,
/// non-files, and files whose size is not `declared`.
fn read_external(base: &Path, uri: &str, declared: usize) -> Result<Vec<u8>, External> {
    if let Some((scheme, _)) = uri.split_once(':') {
        let looks_like_scheme = scheme
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c));
        if looks_like_scheme && !scheme.is_empty() {
            return Err(External::Bad(format!(
                "URI {uri:?}: only data: URIs and relative paths are supported"
            )));
        }
    }
    let decoded = String::from_utf8(percent_decode(uri))
        .map_err(|_| External::Bad(format!("URI {uri:?} is not UTF-8 after percent-decoding")))?;
    let relative = Path::new(&decoded);
    if relative.has_root() || relative.is_absolute() {
        return Err(External::Bad(format!(
            "URI {uri:?} is an absolute path; only relative paths are allowed"
        )));
    }
    let path: PathBuf = base.join(relative);
    let io = |source| {
        External::Load(LoadError::Io {
            path: path.clone(),
            source,
        })
    };
    let meta = std::fs::metadata(&path).map_err(io)?;
    if !meta.is_file() {
        return Err(External::Bad(format!(
            "{} is not a regular file",
            path.display()
        )));
    }
    if meta.len() != declared as u64 {
        return Err(External::Bad(format!(
            "byteLength is {declared} but {} has {} bytes",
            path.display(),
            meta.len()
        )));
    }
    std::fs::read(&path).map_err(io)
}

/// Decodes the part of a `data:` URI after the scheme (RFC 2397).
fn decode_data_uri(rest: &str) -> Result<Vec<u8>, String> {
    use base64::engine::{DecodePaddingMode, GeneralPurpose, GeneralPurposeConfig};
    use base64::Engine as _;
    const BASE64: GeneralPurpose = GeneralPurpose::new(
        &base64::alphabet::STANDARD,
        GeneralPurposeConfig::new()
            .with_decode_padding_mode(DecodePaddingMode::Indifferent)
            .with_decode_allow_trailing_bits(true),
    );
    let (header, data) = rest
        .split_once(',')
        .ok_or_else(|| "data: URI without a ',' separator".to_owned())?;
    if header.to_ascii_lowercase().ends_with(";base64") {
        BASE64
            .decode(data.trim_end())
            .map_err(|e| format!("invalid base64 in data: URI: {e}"))
    } else {
        Ok(percent_decode(data))
    }
}

fn percent_decode(s: &str) -> Vec<u8> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        match (bytes[i], bytes.get(i + 1), bytes.get(i + 2)) {
            (b'%', Some(&h), Some(&l)) if hex(h).is_some() && hex(l).is_some() => {
                let (h, l) = (hex(h).unwrap_or(0), hex(l).unwrap_or(0));
                out.push((h * 16 + l) as u8);
                i += 3;
            }
            (b, _, _) => {
                out.push(b);
                i += 1;
            }
        }
    }
    out
}

/// A decode failure: either data of this primitive (attributed to it by the
/// caller) or a file-level problem passed through.
enum Fault {
    Data(String),
    Load(LoadError),
}

impl From<LoadError> for Fault {
    fn from(e: LoadError) -> Self {
        Fault::Load(e)
    }
}

fn data<T>(m: impl Into<String>) -> Result<T, Fault> {
    Err(Fault::Data(m.into()))
}

fn to_usize(v: u64, what: &str) -> Result<usize, Fault> {
    usize::try_from(v).or_else(|_| data(format!("{what} {v} is too large")))
}

/// An accessor's elements, tightly packed.
struct Dense {
    bytes: Vec<u8>,
    component: ComponentType,
    ty: Type,
}

/// Decodes primitives, caching each (they are shared by every instance).
struct Decoder<'a> {
    root: &'a json::Root,
    buffers: Buffers<'a>,
    limits: &'a LoadLimits,
    compression_used: Option<String>,
    /// Per mesh, per primitive: `None` once skipped (points, lines).
    cache: Vec<Option<Vec<Option<Mesh>>>>,
}

impl Decoder<'_> {
    /// The decoded primitives of mesh `m`.
    fn mesh(&mut self, m: usize) -> Result<&[Option<Mesh>], LoadError> {
        let cached = matches!(self.cache.get(m), Some(Some(_)));
        if !cached {
            let root = self.root;
            let mesh = root
                .meshes
                .get(m)
                .ok_or_else(|| LoadError::Gltf(format!("mesh {m} does not exist")))?;
            let mut prims = Vec::with_capacity(mesh.primitives.len());
            for (p, prim) in mesh.primitives.iter().enumerate() {
                let decoded = self.primitive(prim).map_err(|f| match f {
                    Fault::Data(reason) => LoadError::Primitive {
                        mesh: m,
                        primitive: p,
                        reason,
                    },
                    Fault::Load(LoadError::InvalidMesh(source)) => LoadError::InvalidPrimitive {
                        mesh: m,
                        primitive: p,
                        source,
                    },
                    Fault::Load(e) => e,
                })?;
                prims.push(decoded);
            }
            if let Some(slot) = self.cache.get_mut(m) {
                *slot = Some(prims);
            }
        }
        match self.cache.get(m) {
            Some(Some(prims)) => Ok(prims),
            _ => Err(LoadError::Gltf(format!("mesh {m} does not exist"))),
        }
    }

    /// One primitive as a mesh in its own space, or `None` if skipped.
    /// Validation failures come back as `Fault::Load(InvalidMesh)`.
    fn primitive(&mut self, prim: &json::mesh::Primitive) -> Result<Option<Mesh>, Fault> {
        let mode = match prim.mode {
            Checked::Valid(Mode::Triangles) => Mode::Triangles,
            Checked::Valid(Mode::TriangleStrip) => Mode::TriangleStrip,
            Checked::Valid(Mode::TriangleFan) => Mode::TriangleFan,
            Checked::Valid(Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip) => {
                return Ok(None)
            }
            Checked::Invalid => return data("unknown primitive mode"),
        };
        let Some(position) = prim.attributes.get(&Checked::Valid(Semantic::Positions)) else {
            return Ok(None); // the spec: skip a primitive without positions
        };
        let max_vertices = self.limits.max_vertices;
        let positions = self.accessor(position.value(), max_vertices, "POSITION")?;
        if (positions.ty, positions.component) != (Type::Vec3, ComponentType::F32) {
            return data(format!(
                "POSITION accessor {position} is {:?} {:?}; it must be VEC3 FLOAT (quantized \
                 positions need KHR_mesh_quantization, which is not supported)",
                positions.ty, positions.component
            ));
        }
        let positions: Vec<Vec3> = positions
            .bytes
            .chunks_exact(12)
            .map(|c| {
                let f = |i: usize| f32::from_le_bytes([c[i], c[i + 1], c[i + 2], c[i + 3]]);
                Vec3::new(f(0), f(4), f(8))
            })
            .collect();
        let indices: Vec<u32> = match &prim.indices {
            Some(index) => {
                let max_indices = self.limits.max_triangles.saturating_mul(3);
                let dense = self.accessor(index.value(), max_indices, "indices")?;
                if dense.ty != Type::Scalar {
                    return data(format!(
                        "indices accessor {index} is {:?}; it must be SCALAR",
                        dense.ty
                    ));
                }
                let b = &dense.bytes;
                match dense.component {
                    ComponentType::U8 => b.iter().map(|&v| u32::from(v)).collect(),
                    ComponentType::U16 => b
                        .chunks_exact(2)
                        .map(|c| u32::from(u16::from_le_bytes([c[0], c[1]])))
                        .collect(),
                    ComponentType::U32 => b
                        .chunks_exact(4)
                        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                        .collect(),
                    other => {
                        return data(format!(
                            "indices accessor {index} has component type {other:?}; \
                             it must be unsigned byte, short or int"
                        ))
                    }
                }
            }
            None => {
                let n = u32::try_from(positions.len()).map_err(|_| {
                    Fault::Load(LoadError::InvalidMesh(MeshError::TooManyVertices {
                        count: positions.len(),
                    }))
                })?;
                (0..n).collect()
            }
        };
        let triangle_count = match mode {
            Mode::Triangles => indices.len() / 3,
            _ => indices.len().saturating_sub(2),
        };
        self.limits.check(positions.len(), triangle_count)?;
        let mut triangles = Vec::with_capacity(triangle_count);
        match mode {
            Mode::Triangles => {
                if !indices.len().is_multiple_of(3) {
                    return Err(Fault::Load(LoadError::InvalidMesh(
                        MeshError::IndexCountNotMultipleOfThree { len: indices.len() },
                    )));
                }
                triangles.extend(indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
            }
            Mode::TriangleStrip => {
                // p_i = {v_i, v_{i+(1+i%2)}, v_{i+(2-i%2)}}
                triangles.extend(indices.windows(3).enumerate().map(|(i, w)| {
                    if i % 2 == 0 {
                        [w[0], w[1], w[2]]
                    } else {
                        [w[0], w[2], w[1]]
                    }
                }));
            }
            _ => {
                // p_i = {v_{i+1}, v_{i+2}, v_0}
                if let [first, rest @ ..] = indices.as_slice() {
                    triangles.extend(rest.windows(2).map(|w| [w[0], w[1], *first]));
                }
            }
        }
        Mesh::new(positions, triangles)
            .map(Some)
            .map_err(|e| Fault::Load(LoadError::InvalidMesh(e)))
    }

    /// Reads accessor `index` into tightly packed bytes after checking every
    /// range. `max_count` bounds zero-filled accessors, which have no bytes
    /// to check against.
    fn accessor(&mut self, index: usize, max_count: usize, role: &str) -> Result<Dense, Fault> {
        self.accessor_inner(index, max_count).map_err(|f| match f {
            Fault::Data(m) => Fault::Data(format!("{role} accessor {index}: {m}")),
            other => other,
        })
    }

    fn accessor_inner(&mut self, index: usize, max_count: usize) -> Result<Dense, Fault> {
        let root = self.root;
        let Some(acc) = root.accessors.get(index) else {
            return data("does not exist");
        };
        let Checked::Valid(json::accessor::GenericComponentType(component)) = acc.component_type
        else {
            return data("unknown componentType");
        };
        let Checked::Valid(ty) = acc.type_ else {
            return data("unknown type");
        };
        let elem = component.size() * ty.multiplicity();
        let count = to_usize(acc.count.0, "count")?;
        let offset = to_usize(acc.byte_offset.map_or(0, |o| o.0), "byteOffset")?;

        let mut bytes = match &acc.buffer_view {
            Some(view) => {
                let (slice, stride) = self.view(view.value())?;
                let stride = stride.unwrap_or(elem);
                if stride < elem {
                    return data(format!(
                        "byteStride {stride} is smaller than the element size {elem}"
                    ));
                }
                let needed = match count.checked_sub(1) {
                    None => Some(0),
                    Some(last) => last
                        .checked_mul(stride)
                        .and_then(|n| n.checked_add(elem))
                        .and_then(|n| n.checked_add(offset)),
                };
                match needed {
                    Some(needed) if needed <= slice.len() => {}
                    _ => {
                        return data(format!(
                            "{count} elements of {elem} bytes (stride {stride}) from byteOffset \
                             {offset} do not fit buffer view {view} of {} bytes",
                            slice.len()
                        ))
                    }
                }
                // count * elem <= needed <= slice.len(): sized by real bytes.
                let mut out = Vec::with_capacity(count * elem);
                for i in 0..count {
                    let at = offset + i * stride;
                    match slice.get(at..at + elem) {
                        Some(element) => out.extend_from_slice(element),
                        None => return data("element out of range"),
                    }
                }
                out
            }
            None => {
                if acc.sparse.is_none() {
                    if let Some(ext) = &self.compression_used {
                        return Err(Fault::Load(LoadError::UnsupportedExtension(ext.clone())));
                    }
                }
                if count > max_count {
                    return Err(Fault::Load(LoadError::TooLarge {
                        what: "element",
                        limit: max_count,
                    }));
                }
                match count.checked_mul(elem) {
                    Some(size) => vec![0; size],
                    None => return data(format!("count {count} is too large")),
                }
            }
        };

        if let Some(sparse) = &acc.sparse {
            let n = to_usize(sparse.count.0, "sparse.count")?;
            if n > count {
                return data(format!("sparse.count {n} exceeds count {count}"));
            }
            let Checked::Valid(json::accessor::IndexComponentType(index_type)) =
                sparse.indices.component_type
            else {
                return data("unknown sparse.indices componentType");
            };
            let isize_ = match index_type {
                ComponentType::U8 => 1,
                ComponentType::U16 => 2,
                ComponentType::U32 => 4,
                other => return data(format!("sparse index type {other:?} is not unsigned")),
            };
            let idx_off = to_usize(sparse.indices.byte_offset.0, "sparse.indices.byteOffset")?;
            let val_off = to_usize(sparse.values.byte_offset.0, "sparse.values.byteOffset")?;
            let sparse_indices = self
                .view_part(sparse.indices.buffer_view.value(), idx_off, n, isize_)?
                .to_vec();
            let values = self.view_part(sparse.values.buffer_view.value(), val_off, n, elem)?;
            for (k, raw) in sparse_indices.chunks_exact(isize_).enumerate() {
                let target = match *raw {
                    [a] => u32::from(a),
                    [a, b] => u32::from(u16::from_le_bytes([a, b])),
                    [a, b, c, d] => u32::from_le_bytes([a, b, c, d]),
                    _ => 0,
                } as usize;
                if target >= count {
                    return data(format!(
                        "sparse index {target} is out of range for {count} elements"
                    ));
                }
                let src = &values[k * elem..(k + 1) * elem];
                bytes[target * elem..(target + 1) * elem].copy_from_slice(src);
            }
        }
        Ok(Dense {
            bytes,
            component,
            ty,
        })
    }

    /// `n` tightly packed elements of `elem` bytes at `offset` in a view.
    fn view_part(
        &mut self,
        view: usize,
        offset: usize,
        n: usize,
        elem: usize,
    ) -> Result<&[u8], Fault> {
        let (slice, _) = self.view(view)?;
        let len = slice.len();
        match n
            .checked_mul(elem)
            .and_then(|size| Some(offset..offset.checked_add(size)?))
            .and_then(|range| slice.get(range))
        {
            Some(part) => Ok(part),
            None => data(format!(
                "{n} sparse elements of {elem} bytes at byteOffset {offset} do not fit \
                 buffer view {view} of {len} bytes"
            )),
        }
    }

    /// The bytes of buffer view `index` and its stride, range-checked
    /// against the buffer.
    fn view(&mut self, index: usize) -> Result<(&[u8], Option<usize>), Fault> {
        let root = self.root;
        let Some(view) = root.buffer_views.get(index) else {
            return data(format!("buffer view {index} does not exist"));
        };
        let offset = to_usize(view.byte_offset.map_or(0, |o| o.0), "bufferView byteOffset")?;
        let length = to_usize(view.byte_length.0, "bufferView byteLength")?;
        let stride = view.byte_stride.map(|s| s.0);
        let buffer_index = view.buffer.value();
        let buffer = self.buffers.get(buffer_index)?;
        let buffer_len = buffer.len();
        match offset
            .checked_add(length)
            .and_then(|end| buffer.get(offset..end))
        {
            Some(slice) => Ok((slice, stride)),
            None => data(format!(
                "buffer view {index} (bytes {offset}..+{length}) exceeds buffer \
                 {buffer_index} of {buffer_len} bytes"
            )),
        }
    }
}

/// Accumulates instances into the output scene.
#[derive(Default)]
struct Instancer {
    objects: Vec<LoadedObject>,
    vertices: usize,
    triangles: usize,
    primitives: usize,
    skipped: usize,
    /// Node visits plus primitive instances so far, and their limit.
    instances: usize,
    max_instances: usize,
}

impl Instancer {
    fn count_instances(&mut self, n: usize) -> Result<(), LoadError> {
        self.instances = self.instances.saturating_add(n);
        if self.instances > self.max_instances {
            return Err(LoadError::TooLarge {
                what: "instance",
                limit: self.max_instances,
            });
        }
        Ok(())
    }

    /// Adds one instance of mesh `m` under `world` (node `node`, if any).
    fn instance(
        &mut self,
        decoder: &mut Decoder<'_>,
        m: usize,
        name: String,
        node: Option<usize>,
        world: &DMat4,
    ) -> Result<(), LoadError> {
        let limits = *decoder.limits;
        let prims = decoder.mesh(m)?;
        self.count_instances(prims.len())?;
        let identity = *world == DMat4::IDENTITY;
        let flip = world.determinant() < 0.0;
        let mut object = Mesh::default();
        for (p, prim) in prims.iter().enumerate() {
            self.primitives += 1;
            let Some(prim) = prim else {
                self.skipped += 1;
                continue;
            };
            self.vertices = self.vertices.saturating_add(prim.positions().len());
            self.triangles = self.triangles.saturating_add(prim.triangles().len());
            limits.check(self.vertices, self.triangles)?;
            let positions: Vec<Vec3> = if identity {
                prim.positions().to_vec()
            } else {
                prim.positions()
                    .iter()
                    .map(|v| world.transform_point3(v.as_dvec3()).as_vec3())
                    .collect()
            };
            let triangles: Vec<[u32; 3]> = if flip {
                prim.triangles()
                    .iter()
                    .map(|t| [t[0], t[2], t[1]])
                    .collect()
            } else {
                prim.triangles().to_vec()
            };
            let placed = Mesh::new(positions, triangles).map_err(|source| match node {
                Some(node) => LoadError::Primitive {
                    mesh: m,
                    primitive: p,
                    reason: format!("after the transform of node {node}: {source}"),
                },
                None => LoadError::InvalidPrimitive {
                    mesh: m,
                    primitive: p,
                    source,
                },
            })?;
            append(&mut object, &placed)?;
        }
        self.objects.push(LoadedObject { name, mesh: object });
        Ok(())
    }

    fn finish(self) -> Result<LoadedScene, LoadError> {
        let mut mesh = Mesh::default();
        for object in &self.objects {
            append(&mut mesh, &object.mesh)?;
        }
        Ok(LoadedScene {
            mesh,
            objects: self.objects,
            skipped_primitives: self.skipped,
            primitives: self.primitives,
        })
    }
}

/// A node's local transform, or why it is unusable.
fn local_transform(node: &json::Node) -> Result<DMat4, String> {
    let matrix = if let Some(m) = node.matrix {
        DMat4::from_cols_array(&m.map(f64::from))
    } else {
        let t = node.translation.unwrap_or([0.0; 3]).map(f64::from);
        let s = node.scale.unwrap_or([1.0; 3]).map(f64::from);
        let [x, y, z, w] = node
            .rotation
            .map_or([0.0, 0.0, 0.0, 1.0], |q| q.0)
            .map(f64::from);
        let q = DQuat::from_xyzw(x, y, z, w);
        let len = q.length();
        if !(len.is_finite() && len > 0.0) {
            return Err(format!(
                "rotation {:?} is not a unit quaternion",
                [x, y, z, w]
            ));
        }
        DMat4::from_scale_rotation_translation(DVec3::from(s), q / len, DVec3::from(t))
    };
    if matrix.is_finite() {
        Ok(matrix)
    } else {
        Err("transform has a non-finite value".to_owned())
    }
}

/// Walks the node trees under `roots` iteratively, instancing every mesh.
///
/// The walker's per-node state is reset afterwards (only for the nodes this
/// walk touched), so walking many scenes costs what they contain.
fn walk(
    walker: &mut Walker<'_>,
    decoder: &mut Decoder<'_>,
    out: &mut Instancer,
    roots: &[usize],
) -> Result<(), LoadError> {
    let result = walk_trees(walker, decoder, out, roots);
    for n in walker.touched.drain(..) {
        if let Some(state) = walker.state.get_mut(n) {
            *state = Visit::Unseen;
        }
    }
    result
}

fn walk_trees(
    walker: &mut Walker<'_>,
    decoder: &mut Decoder<'_>,
    out: &mut Instancer,
    roots: &[usize],
) -> Result<(), LoadError> {
    let root = walker.root;
    // (node, its world transform, next child to visit)
    let mut stack: Vec<(usize, DMat4, usize)> = Vec::new();
    for &r in roots {
        let world = walker.enter(r, None, &DMat4::IDENTITY, 0, out, decoder)?;
        stack.push((r, world, 0));
        while let Some(top) = stack.last_mut() {
            let (n, world, next) = *top;
            let child = root
                .nodes
                .get(n)
                .and_then(|node| node.children.as_deref())
                .and_then(|children| children.get(next));
            if let Some(child) = child {
                top.2 += 1;
                let depth = stack.len();
                let child_world =
                    walker.enter(child.value(), Some(n), &world, depth, out, decoder)?;
                stack.push((child.value(), child_world, 0));
            } else {
                if let Some(state) = walker.state.get_mut(n) {
                    *state = Visit::Done;
                }
                stack.pop();
            }
        }
    }
    Ok(())
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Visit {
    Unseen,
    OnPath,
    Done,
}

/// Per-node visit state for walking node trees.
struct Walker<'a> {
    root: &'a json::Root,
    state: Vec<Visit>,
    /// Nodes whose state is not `Unseen`.
    touched: Vec<usize>,
    max_depth: usize,
}

impl<'a> Walker<'a> {
    fn new(root: &'a json::Root, limits: &LoadLimits) -> Self {
        Self {
            root,
            state: vec![Visit::Unseen; root.nodes.len()],
            touched: Vec::new(),
            max_depth: limits.max_node_depth,
        }
    }
}

impl Walker<'_> {
    /// Visits node `n` (at `depth`, under `parent`): checks it, instances its
    /// mesh and returns its world transform.
    fn enter(
        &mut self,
        n: usize,
        parent: Option<usize>,
        parent_world: &DMat4,
        depth: usize,
        out: &mut Instancer,
        decoder: &mut Decoder<'_>,
    ) -> Result<DMat4, LoadError> {
        let node_err = |node: usize, reason: String| LoadError::Node { node, reason };
        let root = self.root;
        let (Some(node), Some(state)) = (root.nodes.get(n), self.state.get_mut(n)) else {
            return Err(match parent {
                Some(p) => node_err(p, format!("child {n} does not exist")),
                None => {
                    LoadError::Gltf(format!("a scene refers to node {n}, which does not exist"))
                }
            });
        };
        match *state {
            Visit::Unseen => {}
            Visit::OnPath => return Err(node_err(n, "is its own ancestor (cycle)".to_owned())),
            Visit::Done => {
                return Err(node_err(
                    n,
                    "is reached twice (a node may have only one parent)".to_owned(),
                ))
            }
        }
        out.count_instances(1)?;
        if depth >= self.max_depth {
            return Err(node_err(
                n,
                format!("hierarchy is deeper than the limit of {}", self.max_depth),
            ));
        }
        *state = Visit::OnPath;
        self.touched.push(n);
        let world = *parent_world * local_transform(node).map_err(|r| node_err(n, r))?;
        if let Some(mesh) = &node.mesh {
            let m = mesh.value();
            let Some(mesh) = root.meshes.get(m) else {
                return Err(node_err(n, format!("mesh {m} does not exist")));
            };
            let name = node
                .name
                .clone()
                .or_else(|| mesh.name.clone())
                .unwrap_or_else(|| format!("node {n}"));
            // Skins: the transform of a skinned mesh's node is ignored.
            let placement = if node.skin.is_some() {
                DMat4::IDENTITY
            } else {
                world
            };
            out.instance(decoder, m, name, Some(n), &placement)?;
        }
        Ok(world)
    }
}
