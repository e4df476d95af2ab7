//! The file itself: the GLB container (header and chunks), the JSON schema
//! (parsed inside [`guard`], so a parser panic becomes
//! [`LoadError::ParserPanicked`]), `asset.version` and the required
//! extensions.

use ::gltf::json;

use crate::io::load::{guard, LoadError};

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

/// The first used compression extension whose data may be missing from the
/// plain accessors, if any.
pub(super) fn compression_used(root: &json::Root) -> Option<String> {
    root.extensions_used
        .iter()
        .find(|e| COMPRESSION_EXTENSIONS.contains(&e.as_str()))
        .cloned()
}

/// Splits a GLB container into its JSON chunk and optional BIN chunk.
pub(super) fn split_glb(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), LoadError> {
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
    let mut bin: Option<&[u8]> = None;
    let mut chunk_no = 0usize;
    while !body.is_empty() {
        let at = length - body.len();
        // After the BIN chunk, bytes that do not form a chunk are most often
        // the BIN chunk's own data beyond a length field that is too short.
        let hint = match (chunk_no, bin) {
            (2.., Some(b)) => format!(
                " (it follows the BIN chunk, whose length field says {} bytes: if that is \
                 too short, the rest of its data is being read as this chunk's header)",
                b.len()
            ),
            _ => String::new(),
        };
        let (Some(chunk_len), Some(chunk_type)) = (word(body, 0), word(body, 4)) else {
            return Err(err(format!(
                "chunk {chunk_no} header at byte {at} is truncated ({} bytes){hint}",
                body.len()
            )));
        };
        let Some(data) = 8usize
            .checked_add(chunk_len as usize)
            .and_then(|end| body.get(8..end))
        else {
            return Err(err(format!(
                "chunk {chunk_no} at byte {at} claims {chunk_len} bytes but only {} remain{hint}",
                body.len().saturating_sub(8)
            )));
        };
        body = &body[8 + data.len()..];
        match (chunk_no, chunk_type) {
            (0, JSON) => json = Some(data),
            (0, _) => return Err(err("the first chunk is not JSON".to_owned())),
            (1, BIN) => bin = Some(data),
            (_, JSON) => {
                return Err(err(format!(
                    "chunk {chunk_no} at byte {at} is a second JSON chunk: a GLB holds \
                     exactly one, first"
                )))
            }
            // Unknown chunk types must be ignored; so are misplaced or
            // duplicate BIN chunks (the first one is unambiguous).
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
pub(super) fn parse_json(bytes: &[u8]) -> Result<json::Root, LoadError> {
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

pub(super) fn check_asset_and_extensions(root: &json::Root) -> Result<(), LoadError> {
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
