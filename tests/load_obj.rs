//! OBJ loader tests on inputs built in the test itself (no files from
//! outside the crate): fan triangulation, objects and groups, index forms,
//! skipped points and lines, malformed input as typed errors.

#![cfg(feature = "obj")]

mod common;

use common::mesh::normal;
use glam::Vec3;
use shadow_volume::io::load::{load_obj_from_bytes, LoadError, LoadedScene};
use shadow_volume::MeshError;

fn obj(text: &str) -> LoadedScene {
    load_obj_from_bytes(text.as_bytes()).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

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
