//! OBJ and glTF loader tests on inputs built in the test itself (no files
//! from outside the crate).

#![cfg(all(feature = "obj", feature = "gltf"))]

use glam::Vec3;
use proptest::prelude::*;
use shadow_volume::load::{
    load_file, load_gltf_from_slice, load_gltf_from_slice_with, load_obj_from_bytes, LoadError,
    LoadLimits, LoadedScene,
};
use shadow_volume::{Adjacency, Mesh, MeshError, TopologyReport};

// ---------------------------------------------------------------- helpers

fn obj(text: &str) -> LoadedScene {
    load_obj_from_bytes(text.as_bytes()).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn gltf(json: &str) -> LoadedScene {
    load_gltf_from_slice(json.as_bytes(), None).unwrap_or_else(|e| panic!("{e}\n{json}"))
}

fn gltf_err(json: &str) -> LoadError {
    match load_gltf_from_slice(json.as_bytes(), None) {
        Ok(scene) => panic!(
            "expected an error, got {} triangles",
            scene.mesh.triangles().len()
        ),
        Err(e) => e,
    }
}

/// Unit normal direction (unnormalised) of triangle `t` of `mesh`.
fn normal(mesh: &Mesh, t: usize) -> Vec3 {
    let [a, b, c] = mesh.triangles()[t].map(|i| mesh.positions()[i as usize]);
    (b - a).cross(c - a)
}

fn base64(bytes: &[u8]) -> String {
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

fn f32_bytes(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// A glTF document with one base64 buffer; `body` supplies the rest
/// (bufferViews, accessors, meshes, nodes, scenes, ...).
fn doc(buffer: &[u8], body: &str) -> String {
    format!(
        r#"{{"asset": {{"version": "2.0"}},
            "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{}"}}],
            {body}}}"#,
        buffer.len(),
        base64(buffer)
    )
}

/// Unit quad in the z = 0 plane, counter-clockwise seen from +z.
const QUAD: [f32; 12] = [0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.];

/// One mesh (one primitive using accessor 0 as POSITION, and accessor 1 as
/// indices if `indexed`), one node, one scene.
fn one_primitive(buffer: &[u8], views: &str, accessors: &str, primitive: &str) -> String {
    doc(
        buffer,
        &format!(
            r#""bufferViews": [{views}], "accessors": [{accessors}],
               "meshes": [{{"primitives": [{primitive}]}}],
               "nodes": [{{"mesh": 0}}], "scene": 0, "scenes": [{{"nodes": [0]}}]"#
        ),
    )
}

const POS_ACCESSOR: &str =
    r#"{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"}"#;

// ---------------------------------------------------------------- OBJ

#[test]
fn obj_quad_becomes_two_triangles() {
    let s = obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
    assert_eq!(s.mesh.triangles(), &[[0, 1, 2], [0, 2, 3]]);
    assert_eq!((s.primitives, s.skipped_primitives), (1, 0));
    assert!(normal(&s.mesh, 0).z > 0.0 && normal(&s.mesh, 1).z > 0.0);
}

#[test]
fn obj_pentagon_is_a_fan() {
    let s = obj("v 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 2 0\nv -1 1 0\nf 1 2 3 4 5\n");
    assert_eq!(s.mesh.triangles(), &[[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
}

#[test]
fn obj_objects_are_merged_and_kept_apart() {
    // Two objects share vertex 2 and 3 of the file.
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 1 0\n\
                o first\nf 1 2 3\ng second\nf 3 4 1\nf 2 5 3\n";
    let s = obj(text);
    assert_eq!(s.mesh.triangles().len(), 3);
    // merged: the file's five vertices, shared across objects
    assert_eq!(s.mesh.positions().len(), 5);
    assert_eq!(s.objects.len(), 2);
    assert_eq!(s.objects[0].name, "first");
    assert_eq!(s.objects[0].mesh.triangles().len(), 1);
    assert_eq!(s.objects[1].name, "second");
    assert_eq!(s.objects[1].mesh.triangles().len(), 2);
    // each object has its own compact vertex array
    assert_eq!(s.objects[1].mesh.positions().len(), 5);
    assert_eq!(s.objects[0].mesh.positions().len(), 3);
    // merged and per-object meshes describe the same triangles
    let merged: Vec<[Vec3; 3]> = s
        .mesh
        .triangles()
        .iter()
        .map(|t| t.map(|i| s.mesh.positions()[i as usize]))
        .collect();
    let split: Vec<[Vec3; 3]> = s
        .objects
        .iter()
        .flat_map(|o| {
            o.mesh
                .triangles()
                .iter()
                .map(|t| t.map(|i| o.mesh.positions()[i as usize]))
        })
        .collect();
    assert_eq!(merged, split);
}

#[test]
fn obj_vertex_w_is_ignored() {
    // tobj would divide by w (and reject w = 0); positions are x, y, z.
    let s = obj("v 0 0 0 2\nv 4 0 0 0\nv 0 4 0 0.5\nf 1 2 3\n");
    assert_eq!(
        s.mesh.positions(),
        &[
            Vec3::ZERO,
            Vec3::new(4.0, 0.0, 0.0),
            Vec3::new(0.0, 4.0, 0.0)
        ]
    );
}

#[test]
fn obj_vertex_colors_are_not_w() {
    let s = obj("v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n");
    assert_eq!(s.mesh.positions()[1], Vec3::X);
}

#[test]
fn obj_negative_indices_are_relative() {
    let s = obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nf -3 -2 -1\nv 0 1 0\nf 1 -2 -1\n");
    let p = |t: usize| s.mesh.triangles()[t].map(|i| s.mesh.positions()[i as usize]);
    assert_eq!(p(0), [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0)]);
    assert_eq!(p(1), [Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0), Vec3::Y]);
}

#[test]
fn obj_slash_forms_and_texcoords() {
    let s = obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2//1 3/1\n");
    assert_eq!(s.mesh.triangles().len(), 1);
}

#[test]
fn obj_points_and_lines_are_skipped_and_counted() {
    let s = obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 9 9 9\nf 1 2 3\nl 1 4\nf 4\nf 2 4\n");
    assert_eq!(s.mesh.triangles().len(), 1);
    assert_eq!((s.primitives, s.skipped_primitives), (4, 3));
    // the vertex used only by lines is dropped
    assert_eq!(s.mesh.positions().len(), 3);
}

#[test]
fn obj_materials_are_ignored() {
    let s = obj("mtllib missing.mtl\nusemtl \nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n");
    assert_eq!(s.mesh.triangles().len(), 1);
    assert_eq!(s.objects.len(), 1);
}

#[test]
fn obj_line_continuation_bom_crlf_and_latin1() {
    let mut bytes = b"\xEF\xBB\xBFg caf\xE9\r\nv 0 0 0\r\nv 1 0 0\r\nv 1 1 0\r\nv 0 1 0\r\nf 1 2 \\\r\n 3 4\r\n"
        .to_vec();
    bytes.extend_from_slice(b"# no trailing newline");
    let s = load_obj_from_bytes(&bytes).unwrap();
    assert_eq!(s.mesh.triangles().len(), 2);
    assert_eq!(s.objects[0].name, "caf\u{FFFD}");
}

#[test]
fn obj_empty_input_is_an_empty_scene() {
    let s = obj("");
    assert!(s.mesh.triangles().is_empty() && s.objects.is_empty());
    let s = obj("# only a comment\n");
    assert_eq!(s.primitives, 0);
}

#[test]
fn obj_garbage_is_an_error() {
    for bad in [
        &b"v 1 2 banana\n"[..],
        b"v 0 0 0\nf 1 2 x\n",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n",
        b"f -4 -5 -6\n",
        b"v 0 0 0\nf 0 0 0\n",
        b"v 1 2\n",
        b"\x00\x01\x02garbage",
        b"\xFF\xFEv\x00 \x001\x00",
        b"v 1 2 3 4 5\n",
    ] {
        let result = load_obj_from_bytes(bad);
        assert!(result.is_err(), "{:?} loaded", String::from_utf8_lossy(bad));
    }
}

#[test]
fn obj_nan_position_names_the_object() {
    let err = load_obj_from_bytes(b"o bad\nv 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n").unwrap_err();
    match err {
        LoadError::InvalidObject {
            object: 0,
            name,
            source: MeshError::NonFiniteCoordinate { axis: 0, .. },
        } => assert_eq!(name, "bad"),
        other => panic!("{other:?}"),
    }
}

/// Found by `cargo fuzz run load_obj`: tobj 4.0.5 computes `vt * 2 + 1`
/// (src/lib.rs:1055) and `vn * 3 + 2` (src/lib.rs:1096) on relative
/// texcoord/normal indices that went below zero, which overflows (a panic
/// with overflow checks, a wrapped index without). The loader must turn
/// that into an error.
#[test]
fn regression_tobj_texcoord_and_normal_index_overflow() {
    for text in [
        &b"v 0 0 0\nvt 0 0\nf 1/-9223372036854775807 1/1 1/1\n"[..],
        b"v 0 0 0\nvn 0 0 1\nf 1//-9223372036854775807 1//1 1//1\n",
    ] {
        match load_obj_from_bytes(text) {
            Err(LoadError::ParserPanicked(message)) => assert!(message.starts_with("tobj: ")),
            Err(LoadError::Obj(_)) => {} // built without overflow checks
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn obj_huge_indices_are_errors_not_panics() {
    for text in [
        "v 0 0 0\nf 1 1 -9223372036854775808\n",
        "v 0 0 0\nf 9223372036854775807 1 1\n",
        "v 0 0 0\nf 99999999999999999999 1 1\n",
    ] {
        assert!(load_obj_from_bytes(text.as_bytes()).is_err(), "{text}");
    }
}

// ---------------------------------------------------------------- glTF

fn indexed_quad(component_type: u32) -> String {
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

#[test]
fn gltf_indexed_u8_u16_u32() {
    for ty in [5121, 5123, 5125] {
        let s = gltf(&indexed_quad(ty));
        assert_eq!(
            s.mesh.triangles(),
            &[[0, 1, 2], [0, 2, 3]],
            "component type {ty}"
        );
        assert_eq!(s.mesh.positions().len(), 4);
        assert_eq!((s.primitives, s.skipped_primitives), (1, 0));
    }
}

#[test]
fn gltf_signed_or_float_indices_are_rejected() {
    let json = indexed_quad(5125).replace(r#""componentType": 5125"#, r#""componentType": 5126"#);
    assert!(matches!(
        gltf_err(&json),
        LoadError::Primitive {
            mesh: 0,
            primitive: 0,
            ..
        }
    ));
}

#[test]
fn gltf_non_indexed() {
    let tris: [f32; 18] = [
        0., 0., 0., 1., 0., 0., 1., 1., 0., //
        0., 0., 0., 1., 1., 0., 0., 1., 0.,
    ];
    let json = one_primitive(
        &f32_bytes(&tris),
        r#"{"buffer": 0, "byteLength": 72}"#,
        r#"{"bufferView": 0, "componentType": 5126, "count": 6, "type": "VEC3"}"#,
        r#"{"attributes": {"POSITION": 0}}"#,
    );
    let s = gltf(&json);
    assert_eq!(s.mesh.triangles(), &[[0, 1, 2], [3, 4, 5]]);
}

#[test]
fn gltf_interleaved_stride() {
    // position (12 bytes) + 4 bytes of something else per vertex
    let mut buffer = Vec::new();
    for v in QUAD.chunks(3) {
        buffer.extend_from_slice(&f32_bytes(v));
        buffer.extend_from_slice(&[0xAA; 4]);
    }
    let json = one_primitive(
        &buffer,
        r#"{"buffer": 0, "byteLength": 64, "byteStride": 16}"#,
        POS_ACCESSOR,
        r#"{"attributes": {"POSITION": 0}, "mode": 6}"#,
    );
    let s = gltf(&json);
    assert_eq!(s.mesh.positions()[2], Vec3::new(1.0, 1.0, 0.0));
    assert_eq!(s.mesh.triangles().len(), 2);
}

#[test]
fn gltf_triangle_strip_alternates_winding() {
    // zig-zag strip over the unit square: (0,0) (1,0) (0,1) (1,1) (0,2) (1,2)
    let strip: [f32; 18] = [
        0., 0., 0., 1., 0., 0., 0., 1., 0., 1., 1., 0., 0., 2., 0., 1., 2., 0.,
    ];
    let json = one_primitive(
        &f32_bytes(&strip),
        r#"{"buffer": 0, "byteLength": 72}"#,
        r#"{"bufferView": 0, "componentType": 5126, "count": 6, "type": "VEC3"}"#,
        r#"{"attributes": {"POSITION": 0}, "mode": 5}"#,
    );
    let s = gltf(&json);
    assert_eq!(
        s.mesh.triangles(),
        &[[0, 1, 2], [1, 3, 2], [2, 3, 4], [3, 5, 4]]
    );
    for t in 0..4 {
        assert!(normal(&s.mesh, t).z > 0.0, "triangle {t} is clockwise");
    }
    // a consistently oriented strip has no edge used twice in one direction
    let report = TopologyReport::of(&s.mesh);
    assert_eq!(report.boundary_edges, 6);
}

#[test]
fn gltf_triangle_fan() {
    let json = one_primitive(
        &f32_bytes(&QUAD),
        r#"{"buffer": 0, "byteLength": 48}"#,
        POS_ACCESSOR,
        r#"{"attributes": {"POSITION": 0}, "mode": 6}"#,
    );
    let s = gltf(&json);
    assert_eq!(s.mesh.triangles(), &[[1, 2, 0], [2, 3, 0]]);
    assert!(normal(&s.mesh, 0).z > 0.0 && normal(&s.mesh, 1).z > 0.0);
}

#[test]
fn gltf_short_strip_and_fan_give_no_triangles() {
    for mode in [5, 6] {
        let json = one_primitive(
            &f32_bytes(&QUAD[..6]),
            r#"{"buffer": 0, "byteLength": 24}"#,
            r#"{"bufferView": 0, "componentType": 5126, "count": 2, "type": "VEC3"}"#,
            &format!(r#"{{"attributes": {{"POSITION": 0}}, "mode": {mode}}}"#),
        );
        assert!(gltf(&json).mesh.triangles().is_empty());
    }
}

/// The quad mesh under nodes given as JSON.
fn quad_under(nodes: &str, scenes: &str) -> String {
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

#[test]
fn gltf_translation_scale_and_matrix_are_applied() {
    let s = gltf(&quad_under(
        r#"[{"mesh": 0, "translation": [10, 0, 0], "scale": [2, 2, 2]}]"#,
        r#""scenes": [{"nodes": [0]}]"#,
    ));
    assert_eq!(s.mesh.positions()[2], Vec3::new(12.0, 2.0, 0.0));

    // column-major matrix: translate by (0, 0, 5)
    let s = gltf(&quad_under(
        r#"[{"mesh": 0, "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,5,1]}]"#,
        r#""scenes": [{"nodes": [0]}]"#,
    ));
    assert_eq!(s.mesh.positions()[1], Vec3::new(1.0, 0.0, 5.0));

    // rotation about z by 90°, under a translated parent
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let s = gltf(&quad_under(
        &format!(
            r#"[{{"children": [1], "translation": [0, 0, 1]}},
                {{"mesh": 0, "rotation": [0, 0, {h}, {h}]}}]"#
        ),
        r#""scenes": [{"nodes": [0]}]"#,
    ));
    let p = s.mesh.positions()[1]; // (1,0,0) -> (0,1,1)
    assert!((p - Vec3::new(0.0, 1.0, 1.0)).length() < 1e-6, "{p}");
    assert_eq!(s.objects[0].name, "quad");
}

#[test]
fn gltf_mirroring_transform_keeps_counter_clockwise() {
    let s = gltf(&quad_under(
        r#"[{"mesh": 0, "scale": [-1, 1, 1]}]"#,
        r#""scenes": [{"nodes": [0]}]"#,
    ));
    // mirrored in x, the front still faces +z
    for t in 0..2 {
        assert!(normal(&s.mesh, t).z > 0.0);
    }
}

#[test]
fn gltf_mesh_used_by_two_nodes_appears_twice() {
    let s = gltf(&quad_under(
        r#"[{"name": "a", "mesh": 0}, {"name": "b", "mesh": 0, "translation": [0, 0, 3]}]"#,
        r#""scene": 0, "scenes": [{"nodes": [0, 1]}]"#,
    ));
    assert_eq!(s.objects.len(), 2);
    assert_eq!(s.objects[0].name, "a");
    assert_eq!(s.objects[1].name, "b");
    assert_eq!(s.mesh.triangles().len(), 4);
    assert_eq!(s.mesh.positions().len(), 8);
    assert_eq!(s.objects[1].mesh.positions()[0], Vec3::new(0.0, 0.0, 3.0));
    assert_eq!(s.primitives, 2);
}

#[test]
fn gltf_default_scene_or_all_scenes() {
    let nodes = r#"[{"mesh": 0}, {"mesh": 0, "translation": [0, 0, 1]}, {"mesh": 0}]"#;
    let only_second = gltf(&quad_under(
        nodes,
        r#""scene": 1, "scenes": [{"nodes": [0]}, {"nodes": [1, 2]}]"#,
    ));
    assert_eq!(only_second.objects.len(), 2);
    assert_eq!(only_second.objects[0].mesh.positions()[0].z, 1.0);
    let all = gltf(&quad_under(
        nodes,
        r#""scenes": [{"nodes": [0]}, {"nodes": [1, 2]}]"#,
    ));
    assert_eq!(all.objects.len(), 3);
    // no scenes at all: the root nodes
    let roots = gltf(&quad_under(
        r#"[{"mesh": 0, "children": [1]}, {"mesh": 0}]"#,
        r#""scenes": []"#,
    ));
    assert_eq!(roots.objects.len(), 2);
    // a default scene that does not exist
    assert!(matches!(
        gltf_err(&quad_under(nodes, r#""scene": 7, "scenes": []"#)),
        LoadError::Gltf(_)
    ));
}

#[test]
fn gltf_points_and_lines_are_skipped_and_counted() {
    let json = doc(
        &f32_bytes(&QUAD),
        &format!(
            r#""bufferViews": [{{"buffer": 0, "byteLength": 48}}],
               "accessors": [{POS_ACCESSOR}],
               "meshes": [{{"primitives": [
                   {{"attributes": {{"POSITION": 0}}, "mode": 0}},
                   {{"attributes": {{"POSITION": 0}}, "mode": 1}},
                   {{"attributes": {{"POSITION": 0}}, "mode": 2}},
                   {{"attributes": {{"POSITION": 0}}, "mode": 3}},
                   {{"attributes": {{"POSITION": 0}}, "mode": 6}},
                   {{"attributes": {{}}}}]}}],
               "nodes": [{{"mesh": 0}}], "scenes": [{{"nodes": [0]}}]"#
        ),
    );
    let s = gltf(&json);
    assert_eq!(s.mesh.triangles().len(), 2);
    assert_eq!((s.primitives, s.skipped_primitives), (6, 5));
}

#[test]
fn gltf_required_draco_is_unsupported() {
    let json = quad_under(r#"[{"mesh": 0}]"#, r#""scenes": [{"nodes": [0]}]"#).replacen(
        "{",
        r#"{"extensionsUsed": ["KHR_draco_mesh_compression"],
            "extensionsRequired": ["KHR_draco_mesh_compression"], "#,
        1,
    );
    match gltf_err(&json) {
        LoadError::UnsupportedExtension(name) => assert_eq!(name, "KHR_draco_mesh_compression"),
        other => panic!("{other:?}"),
    }
    for ext in [
        "EXT_meshopt_compression",
        "KHR_mesh_quantization",
        "EXT_unknown_thing",
    ] {
        let json = format!(r#"{{"asset": {{"version": "2.0"}}, "extensionsRequired": ["{ext}"]}}"#);
        assert!(matches!(gltf_err(&json), LoadError::UnsupportedExtension(n) if n == ext));
    }
    // appearance-only extensions may be required
    let json = r#"{"asset": {"version": "2.0"}, "extensionsRequired": ["KHR_materials_unlit", "KHR_texture_transform"]}"#;
    assert!(gltf(json).mesh.triangles().is_empty());
}

#[test]
fn gltf_used_draco_without_fallback_is_unsupported() {
    // Draco only in extensionsUsed, and the POSITION accessor has no data
    let json = r#"{"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_draco_mesh_compression"],
        "accessors": [{"componentType": 5126, "count": 3, "type": "VEC3"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]}"#;
    assert!(
        matches!(gltf_err(json), LoadError::UnsupportedExtension(n) if n == "KHR_draco_mesh_compression")
    );
}

#[test]
fn gltf_accessor_count_larger_than_buffer() {
    let json = one_primitive(
        &f32_bytes(&QUAD),
        r#"{"buffer": 0, "byteLength": 48}"#,
        r#"{"bufferView": 0, "componentType": 5126, "count": 4000000000, "type": "VEC3"}"#,
        r#"{"attributes": {"POSITION": 0}}"#,
    );
    match gltf_err(&json) {
        LoadError::Primitive {
            mesh: 0,
            primitive: 0,
            reason,
        } => assert!(reason.contains("do not fit"), "{reason}"),
        other => panic!("{other:?}"),
    }
    // a view larger than its buffer
    let json = one_primitive(
        &f32_bytes(&QUAD),
        r#"{"buffer": 0, "byteLength": 480}"#,
        POS_ACCESSOR,
        r#"{"attributes": {"POSITION": 0}}"#,
    );
    assert!(matches!(gltf_err(&json), LoadError::Primitive { .. }));
    // a byteOffset past the end, and an absurd stride
    for view in [
        r#"{"buffer": 0, "byteLength": 48, "byteOffset": 18446744073709551615}"#,
        r#"{"buffer": 0, "byteLength": 48, "byteStride": 4000000000}"#,
    ] {
        let json = one_primitive(
            &f32_bytes(&QUAD),
            view,
            POS_ACCESSOR,
            r#"{"attributes": {"POSITION": 0}, "mode": 6}"#,
        );
        assert!(load_gltf_from_slice(json.as_bytes(), None).is_err());
    }
}

#[test]
fn gltf_buffer_byte_length_must_match() {
    let json = quad_under(r#"[{"mesh": 0}]"#, r#""scenes": [{"nodes": [0]}]"#)
        .replace(r#""byteLength": 48, "uri""#, r#""byteLength": 52, "uri""#);
    match gltf_err(&json) {
        LoadError::Gltf(m) => assert!(m.contains("byteLength"), "{m}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn gltf_out_of_range_index_names_mesh_and_primitive() {
    let mut buffer = f32_bytes(&QUAD);
    buffer.extend_from_slice(&[0, 1, 2, 0, 2, 9]);
    let json = doc(
        &buffer,
        &format!(
            r#""bufferViews": [{{"buffer": 0, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 6}}],
               "accessors": [{POS_ACCESSOR}, {{"bufferView": 1, "componentType": 5121, "count": 6, "type": "SCALAR"}}],
               "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}},
                          {{"primitives": [{{"attributes": {{"POSITION": 0}}, "mode": 6}},
                                           {{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
               "nodes": [{{"mesh": 1}}], "scenes": [{{"nodes": [0]}}]"#
        ),
    );
    match gltf_err(&json) {
        LoadError::InvalidPrimitive {
            mesh: 1,
            primitive: 1,
            source: MeshError::IndexOutOfRange { index: 9, .. },
        } => {}
        other => panic!("{other:?}"),
    }
    assert!(gltf_err(&json).to_string().contains("mesh 1 primitive 1"));
}

#[test]
fn gltf_nan_position_is_an_error() {
    let mut quad = QUAD;
    quad[4] = f32::NAN;
    let json = one_primitive(
        &f32_bytes(&quad),
        r#"{"buffer": 0, "byteLength": 48}"#,
        POS_ACCESSOR,
        r#"{"attributes": {"POSITION": 0}, "mode": 6}"#,
    );
    assert!(matches!(
        gltf_err(&json),
        LoadError::InvalidPrimitive {
            mesh: 0,
            primitive: 0,
            source: MeshError::NonFiniteCoordinate {
                vertex: 1,
                axis: 1,
                ..
            }
        }
    ));
    // a transform that overflows f32 is caught too
    let json = quad_under(
        r#"[{"mesh": 0, "scale": [1e38, 1e38, 1e38], "children": [1]}, {"mesh": 0, "scale": [1e38, 1, 1]}]"#,
        r#""scenes": [{"nodes": [0]}]"#,
    );
    assert!(matches!(
        gltf_err(&json),
        LoadError::Primitive {
            mesh: 0,
            primitive: 0,
            ..
        }
    ));
}

#[test]
fn gltf_cyclic_or_shared_nodes_are_errors() {
    let cyclic = quad_under(
        r#"[{"mesh": 0, "children": [1]}, {"children": [2]}, {"children": [0]}]"#,
        r#""scenes": [{"nodes": [0]}]"#,
    );
    match gltf_err(&cyclic) {
        LoadError::Node { node: 0, reason } => assert!(reason.contains("cycle"), "{reason}"),
        other => panic!("{other:?}"),
    }
    // a diamond: node 3 has two parents (exponential instancing otherwise)
    let shared = quad_under(
        r#"[{"children": [1, 2]}, {"children": [3]}, {"children": [3]}, {"mesh": 0}]"#,
        r#""scenes": [{"nodes": [0]}]"#,
    );
    assert!(matches!(gltf_err(&shared), LoadError::Node { node: 3, .. }));
    // dangling child and non-finite / zero rotation
    for nodes in [
        r#"[{"children": [5]}]"#,
        r#"[{"mesh": 0, "rotation": [0, 0, 0, 0]}]"#,
        r#"[{"mesh": 3}]"#,
    ] {
        assert!(matches!(
            gltf_err(&quad_under(nodes, r#""scenes": [{"nodes": [0]}]"#)),
            LoadError::Node { node: 0, .. }
        ));
    }
}

#[test]
fn gltf_deep_hierarchy_is_bounded() {
    let depth = 5000;
    let mut nodes: Vec<String> = (0..depth - 1)
        .map(|i| format!(r#"{{"children": [{}]}}"#, i + 1))
        .collect();
    nodes.push(r#"{"mesh": 0}"#.to_owned());
    let json = quad_under(
        &format!("[{}]", nodes.join(",")),
        r#""scenes": [{"nodes": [0]}]"#,
    );
    match gltf_err(&json) {
        LoadError::Node { reason, .. } => assert!(reason.contains("deeper"), "{reason}"),
        other => panic!("{other:?}"),
    }
    let shallow = LoadLimits {
        max_node_depth: 10_000,
        ..LoadLimits::default()
    };
    let s = load_gltf_from_slice_with(json.as_bytes(), None, &shallow).unwrap();
    assert_eq!(s.mesh.triangles().len(), 2);
}

#[test]
fn gltf_instancing_is_bounded_by_limits() {
    let scenes: Vec<&str> = vec![r#"{"nodes": [0]}"#; 100];
    let json = quad_under(
        r#"[{"mesh": 0}]"#,
        &format!(r#""scenes": [{}]"#, scenes.join(",")),
    );
    assert_eq!(gltf(&json).mesh.triangles().len(), 200);
    let limits = LoadLimits {
        max_triangles: 50,
        ..LoadLimits::default()
    };
    assert!(matches!(
        load_gltf_from_slice_with(json.as_bytes(), None, &limits),
        Err(LoadError::TooLarge {
            what: "triangle",
            ..
        })
    ));
    // walking many scenes is bounded too
    let few = LoadLimits {
        max_instances: 150,
        ..LoadLimits::default()
    };
    assert!(matches!(
        load_gltf_from_slice_with(json.as_bytes(), None, &few),
        Err(LoadError::TooLarge {
            what: "instance",
            ..
        })
    ));
    // a huge zero-filled accessor is refused before allocating
    let json = r#"{"asset": {"version": "2.0"},
        "accessors": [{"componentType": 5126, "count": 9000000000000, "type": "VEC3"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]}"#;
    assert!(matches!(gltf_err(json), LoadError::TooLarge { .. }));
}

#[test]
fn gltf_zero_filled_and_sparse_accessors() {
    // no bufferView: zeros; sparse moves vertices 1 and 2
    let mut buffer = Vec::new();
    buffer.extend_from_slice(&[1u8, 2, 0, 0]); // sparse indices (u8), padded
    buffer.extend_from_slice(&f32_bytes(&[1., 0., 0., 0., 1., 0.])); // values
    let json = doc(
        &buffer,
        r#""bufferViews": [{"buffer": 0, "byteLength": 4}, {"buffer": 0, "byteOffset": 4, "byteLength": 24}],
           "accessors": [{"componentType": 5126, "count": 3, "type": "VEC3",
               "sparse": {"count": 2, "indices": {"bufferView": 0, "componentType": 5121},
                          "values": {"bufferView": 1}}}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
           "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]"#,
    );
    let s = gltf(&json);
    assert_eq!(s.mesh.positions(), &[Vec3::ZERO, Vec3::X, Vec3::Y]);
    // a sparse index out of range
    let bad = json.replace(r#""count": 2, "indices""#, r#""count": 3, "indices""#);
    assert!(load_gltf_from_slice(bad.as_bytes(), None).is_err());
    let plain_zeros = r#"{"asset": {"version": "2.0"},
        "accessors": [{"componentType": 5126, "count": 3, "type": "VEC3"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]}"#;
    assert_eq!(gltf(plain_zeros).mesh.positions(), &[Vec3::ZERO; 3]);
}

fn glb(json: &str, bin: Option<&[u8]>) -> Vec<u8> {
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

const GLB_JSON: &str = r#"{"asset": {"version": "2.0"}, "buffers": [{"byteLength": 48}],
    "bufferViews": [{"buffer": 0, "byteLength": 48}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 6}]}],
    "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]}"#;

#[test]
fn glb_with_bin_chunk() {
    let bytes = glb(GLB_JSON, Some(&f32_bytes(&QUAD)));
    let s = load_gltf_from_slice(&bytes, None).unwrap();
    assert_eq!(s.mesh.triangles().len(), 2);
    // every truncation is an error, never a panic
    for cut in 0..bytes.len() {
        assert!(
            load_gltf_from_slice(&bytes[..cut], None).is_err(),
            "cut at {cut}"
        );
    }
    // missing BIN chunk, wrong version, header length past the end
    assert!(load_gltf_from_slice(&glb(GLB_JSON, None), None).is_err());
    let mut v1 = bytes.clone();
    v1[4] = 1;
    assert!(load_gltf_from_slice(&v1, None).is_err());
    let mut long = bytes.clone();
    long[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(load_gltf_from_slice(&long, None).is_err());
    let mut short = bytes.clone();
    short[8..12].copy_from_slice(&3u32.to_le_bytes());
    assert!(load_gltf_from_slice(&short, None).is_err());
    // BIN chunk shorter than the buffer's byteLength
    let small = glb(GLB_JSON, Some(&f32_bytes(&QUAD[..9])));
    assert!(load_gltf_from_slice(&small, None).is_err());
}

#[test]
fn gltf_external_buffer_needs_a_base_dir() {
    let json = quad_under(r#"[{"mesh": 0}]"#, r#""scenes": [{"nodes": [0]}]"#);
    let start = json.find("data:").unwrap();
    let end = start + json[start..].find('"').unwrap();
    let external = format!("{}quad.bin{}", &json[..start], &json[end..]);
    assert!(matches!(
        load_gltf_from_slice(external.as_bytes(), None),
        Err(LoadError::Gltf(_))
    ));
    let dir = std::env::temp_dir().join(format!("sv-loaders-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("quad.bin"), f32_bytes(&QUAD)).unwrap();
    std::fs::write(dir.join("quad.GLTF"), &external).unwrap();
    let s = load_file(&dir.join("quad.GLTF")).unwrap();
    assert_eq!(s.mesh.triangles().len(), 2);
    // absolute paths and other schemes are refused; a missing file is Io
    for uri in [
        "/etc/hostname",
        "file:///etc/hostname",
        "http://example.com/a.bin",
    ] {
        let j = external.replace("quad.bin", uri);
        assert!(
            load_gltf_from_slice(j.as_bytes(), Some(&dir)).is_err(),
            "{uri}"
        );
    }
    let j = external.replace("quad.bin", "nope.bin");
    assert!(matches!(
        load_gltf_from_slice(j.as_bytes(), Some(&dir)),
        Err(LoadError::Io { .. })
    ));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn gltf_bad_json_and_versions() {
    for bad in [
        &b""[..],
        b"{",
        b"[]",
        b"{}",
        br#"{"asset": {"version": "1.0"}}"#,
        br#"{"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 99}]}], "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]}"#,
        br#"{"asset": {"version": "2.0"}, "scenes": [{"nodes": [4]}]}"#,
    ] {
        assert!(load_gltf_from_slice(bad, None).is_err(), "{}", String::from_utf8_lossy(bad));
    }
}

#[test]
fn load_file_dispatches_by_extension() {
    assert!(matches!(
        load_file("model.stl".as_ref()),
        Err(LoadError::UnknownFormat(_))
    ));
    assert!(matches!(
        load_file("noext".as_ref()),
        Err(LoadError::UnknownFormat(_))
    ));
    assert!(matches!(
        load_file("missing.OBJ".as_ref()),
        Err(LoadError::Io { .. })
    ));
    assert!(matches!(
        load_file("missing.Glb".as_ref()),
        Err(LoadError::Io { .. })
    ));
}

#[test]
fn error_messages_are_one_line() {
    let errors = [
        load_obj_from_bytes(b"v 1 2 banana\n").unwrap_err(),
        gltf_err("{"),
        gltf_err(
            r#"{"asset": {"version": "2.0"}, "extensionsRequired": ["KHR_draco_mesh_compression"]}"#,
        ),
        load_file("x.ply".as_ref()).unwrap_err(),
    ];
    for e in errors {
        let text = e.to_string();
        assert!(!text.contains('\n') && !text.is_empty(), "{text:?}");
    }
}

// ---------------------------------------------------------------- no panics

const VALID_OBJ: &str = "# cube corner\nmtllib x.mtl\no a\nv 0 0 0\nv 1 0 0\nv 1 1 0 1\nv 0 1 0\nvt 0 0\nvn 0 0 1\n\
                         usemtl m\nf 1/1/1 2/1/1 3/1/1 4/1/1\ng b\nf -1 -2 -3\nl 1 2\nf 1 2 3 4 1 2\n";

fn valid_gltf() -> String {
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

/// Loads `bytes` with every loader; each must return (Ok or Err), and an Ok
/// scene must feed the rest of the pipeline without trouble.
fn load_everything(bytes: &[u8]) {
    let limits = LoadLimits {
        max_vertices: 1 << 16,
        max_triangles: 1 << 16,
        max_node_depth: 64,
        max_instances: 1 << 12,
    };
    let results = [
        shadow_volume::load::load_obj_from_bytes_with(bytes, &limits),
        load_gltf_from_slice_with(bytes, None, &limits),
    ];
    for scene in results.into_iter().flatten() {
        let adjacency = Adjacency::new(&scene.mesh);
        let _ = TopologyReport::from_adjacency(&adjacency);
    }
}

#[derive(Debug, Clone)]
enum Edit {
    Replace(usize, u8),
    Insert(usize, u8),
    Delete(usize),
    Digit(usize, u8),
}

fn apply(base: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut out = base.to_vec();
    for edit in edits {
        if out.is_empty() {
            break;
        }
        match *edit {
            Edit::Replace(at, b) => {
                let at = at % out.len();
                out[at] = b;
            }
            Edit::Insert(at, b) => {
                let at = at % (out.len() + 1);
                out.insert(at, b);
            }
            Edit::Delete(at) => {
                let at = at % out.len();
                out.remove(at);
            }
            Edit::Digit(at, d) => {
                // change one digit (keeps JSON and OBJ syntax mostly intact)
                let digits: Vec<usize> = (0..out.len())
                    .filter(|&i| out[i].is_ascii_digit())
                    .collect();
                if !digits.is_empty() {
                    let i = digits[at % digits.len()];
                    out[i] = b'0' + d % 10;
                }
            }
        }
    }
    out
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    proptest::collection::vec(
        prop_oneof![
            (any::<usize>(), any::<u8>()).prop_map(|(a, b)| Edit::Replace(a, b)),
            (any::<usize>(), any::<u8>()).prop_map(|(a, b)| Edit::Insert(a, b)),
            any::<usize>().prop_map(Edit::Delete),
            (any::<usize>(), any::<u8>()).prop_map(|(a, b)| Edit::Digit(a, b)),
            (any::<usize>(), any::<u8>()).prop_map(|(a, b)| Edit::Digit(a, b)),
        ],
        1..6,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        load_everything(&bytes);
        let mut glb_like = b"glTF\x02\x00\x00\x00".to_vec();
        glb_like.extend_from_slice(&bytes);
        load_everything(&glb_like);
    }

    #[test]
    fn mutated_obj_never_panics(edits in edits()) {
        load_everything(&apply(VALID_OBJ.as_bytes(), &edits));
    }

    #[test]
    fn mutated_gltf_never_panics(edits in edits()) {
        load_everything(&apply(valid_gltf().as_bytes(), &edits));
    }

    #[test]
    fn mutated_glb_never_panics(edits in edits()) {
        let bytes = glb(GLB_JSON, Some(&f32_bytes(&QUAD)));
        load_everything(&apply(&bytes, &edits));
    }
}

#[test]
fn the_valid_fuzz_bases_load() {
    let s = obj(VALID_OBJ);
    assert_eq!(s.objects.len(), 2);
    assert_eq!(s.mesh.triangles().len(), 2 + 1 + 4);
    assert_eq!(s.skipped_primitives, 1);
    let s = gltf(&valid_gltf());
    assert_eq!(s.mesh.triangles().len(), 4);
    assert_eq!(s.mesh.positions()[0], Vec3::new(1.0, 4.0, 9.0));
}
