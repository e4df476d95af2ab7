//! glTF 2.0 and GLB loader tests on documents built in the test itself
//! (no files from outside the crate; the builders are in
//! `common/gltf.rs`): index types, strides, topology modes, node
//! transforms and hierarchy limits, sparse and zero-filled accessors,
//! buffers and the GLB container, `load_file` dispatch and one-line error
//! messages, and the no-panic properties, which feed random and mutated
//! bytes (of the glTF, GLB and OBJ bases) to both loaders.

#![cfg(all(feature = "obj", feature = "gltf"))]

mod common;

use common::gltf::{
    doc, f32_bytes, glb, indexed_quad, one_primitive, quad_under, valid_gltf, GLB_JSON,
    POS_ACCESSOR, QUAD,
};
use common::mesh::normal;
use glam::Vec3;
use proptest::prelude::*;
use shadow_volume::io::load::{
    load_file, load_gltf_from_slice, load_gltf_from_slice_with, load_obj_from_bytes, LoadError,
    LoadLimits, LoadedScene,
};
use shadow_volume::{Adjacency, MeshError, TopologyReport};

// ---------------------------------------------------------------- helpers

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

/// Asserts that `json` fails to load with [`LoadError::Primitive`] on mesh 0,
/// primitive 0 (the one primitive of the test documents).
fn assert_primitive_0_error(json: &str) {
    let e = gltf_err(json);
    assert!(
        matches!(
            e,
            LoadError::Primitive {
                mesh: 0,
                primitive: 0,
                ..
            }
        ),
        "{e:?}"
    );
}

// ---------------------------------------------------------------- glTF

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
    assert_primitive_0_error(&json);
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
    // Reported as used, not required, naming the accessor (issue 11).
    let err = gltf_err(json);
    assert!(
        matches!(&err, LoadError::CompressedAccessor { accessor: 0, extension } if extension == "KHR_draco_mesh_compression"),
        "{err:?}"
    );
    let text = err.to_string();
    assert!(
        text.contains("extensionsUsed") && !text.contains("required"),
        "{text}"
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
    assert_primitive_0_error(&json);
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

// ---------------------------------------------------------------- load_file, both formats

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

/// Loads `bytes` with every loader; each must return (Ok or Err), and an Ok
/// scene must feed the rest of the pipeline without trouble.
fn load_everything(bytes: &[u8]) {
    let limits = LoadLimits {
        max_vertices: 1 << 16,
        max_triangles: 1 << 16,
        max_node_depth: 64,
        max_instances: 1 << 12,
        max_file_bytes: 1 << 24,
        max_zero_filled: 1 << 16,
    };
    let results = [
        shadow_volume::io::load::load_obj_from_bytes_with(bytes, &limits),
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
    let s =
        load_obj_from_bytes(VALID_OBJ.as_bytes()).unwrap_or_else(|e| panic!("{e}\n{VALID_OBJ}"));
    assert_eq!(s.objects.len(), 2);
    assert_eq!(s.mesh.triangles().len(), 2 + 1 + 4);
    assert_eq!(s.skipped_primitives, 1);
    let s = gltf(&valid_gltf());
    assert_eq!(s.mesh.triangles().len(), 4);
    assert_eq!(s.mesh.positions()[0], Vec3::new(1.0, 4.0, 9.0));
}
