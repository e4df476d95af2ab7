//! glTF and GLB documents built in the tests themselves: base64 buffers,
//! one-primitive documents, the unit quad under given nodes, GLB
//! containers, and the valid base that the no-panic tests mutate.

#![allow(dead_code)]

pub fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let n = chunk.len();
        let v = u32::from(chunk[0]) << 16
            | u32::from(*chunk.get(1).unwrap_or(&0)) << 8
            | u32::from(*chunk.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= n {
                out.push(ABC[(v >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

pub fn f32_bytes(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// A glTF document with one base64 buffer; `body` supplies the rest
/// (bufferViews, accessors, meshes, nodes, scenes, ...).
pub fn doc(buffer: &[u8], body: &str) -> String {
    format!(
        r#"{{"asset": {{"version": "2.0"}},
            "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{}"}}],
            {body}}}"#,
        buffer.len(),
        base64(buffer)
    )
}

/// Unit quad in the z = 0 plane, counter-clockwise seen from +z.
pub const QUAD: [f32; 12] = [0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.];

/// One mesh (one primitive using accessor 0 as POSITION, and accessor 1 as
/// indices if `indexed`), one node, one scene.
pub fn one_primitive(buffer: &[u8], views: &str, accessors: &str, primitive: &str) -> String {
    doc(
        buffer,
        &format!(
            r#""bufferViews": [{views}], "accessors": [{accessors}],
               "meshes": [{{"primitives": [{primitive}]}}],
               "nodes": [{{"mesh": 0}}], "scene": 0, "scenes": [{{"nodes": [0]}}]"#
        ),
    )
}

pub const POS_ACCESSOR: &str =
    r#"{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"}"#;

pub fn indexed_quad(component_type: u32) -> String {
    let indices: [u32; 6] = [0, 1, 2, 0, 2, 3];
    let (index_bytes, size): (Vec<u8>, usize) = match component_type {
        5121 => (indices.iter().map(|&i| i as u8).collect(), 1),
        5123 => (
            indices
                .iter()
                .flat_map(|&i| (i as u16).to_le_bytes())
                .collect(),
            2,
        ),
        _ => (indices.iter().flat_map(|&i| i.to_le_bytes()).collect(), 4),
    };
    let mut buffer = f32_bytes(&QUAD);
    buffer.extend_from_slice(&index_bytes);
    one_primitive(
        &buffer,
        &format!(
            r#"{{"buffer": 0, "byteLength": 48}},
               {{"buffer": 0, "byteOffset": 48, "byteLength": {}}}"#,
            6 * size
        ),
        &format!(
            r#"{POS_ACCESSOR},
               {{"bufferView": 1, "componentType": {component_type}, "count": 6, "type": "SCALAR"}}"#
        ),
        r#"{"attributes": {"POSITION": 0}, "indices": 1}"#,
    )
}

/// The quad mesh under nodes given as JSON.
pub fn quad_under(nodes: &str, scenes: &str) -> String {
    doc(
        &f32_bytes(&QUAD),
        &format!(
            r#""bufferViews": [{{"buffer": 0, "byteLength": 48}}],
               "accessors": [{POS_ACCESSOR}],
               "meshes": [{{"name": "quad", "primitives": [{{"attributes": {{"POSITION": 0}}, "mode": 6}}]}}],
               "nodes": {nodes}, {scenes}"#
        ),
    )
}

pub fn glb(json: &str, bin: Option<&[u8]>) -> Vec<u8> {
    let mut json = json.as_bytes().to_vec();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&0u32.to_le_bytes()); // length, patched below
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    if let Some(bin) = bin {
        let mut bin = bin.to_vec();
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
    }
    let len = out.len() as u32;
    out[8..12].copy_from_slice(&len.to_le_bytes());
    out
}

pub const GLB_JSON: &str = r#"{"asset": {"version": "2.0"}, "buffers": [{"byteLength": 48}],
    "bufferViews": [{"buffer": 0, "byteLength": 48}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 6}]}],
    "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]}"#;

pub fn valid_gltf() -> String {
    let mut buffer = f32_bytes(&QUAD);
    buffer.extend_from_slice(&[0, 1, 2, 0, 2, 3, 0, 0]);
    doc(
        &buffer,
        &format!(
            r#""bufferViews": [{{"buffer": 0, "byteLength": 48, "byteStride": 12}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 6}}],
               "accessors": [{POS_ACCESSOR}, {{"bufferView": 1, "byteOffset": 0, "componentType": 5121, "count": 6, "type": "SCALAR"}}],
               "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1, "mode": 4}}, {{"attributes": {{"POSITION": 0}}, "mode": 5}}]}}],
               "nodes": [{{"children": [1], "scale": [1, 2, 3]}}, {{"mesh": 0, "translation": [1, 2, 3]}}],
               "scene": 0, "scenes": [{{"nodes": [0]}}]"#
        ),
    )
}
