//! Issue 11, hostile and careless files: only regular files are read, with
//! a size limit; glTF buffers never leave the file's folder; counts in a
//! file never allocate beyond the limits (peak memory measured under an
//! address-space limit); errors name the file, the line or the JSON path,
//! and the real cause.

mod common;

use std::path::PathBuf;
use std::process::{Command, Output};

use common::cli::stderr;
use common::gltf::{f32_bytes, glb, quad_under, GLB_JSON, QUAD};
use shadow_volume::io::load::{
    load_file, load_file_with, load_gltf_from_slice, load_obj_from_bytes, LoadError, LoadLimits,
};

fn scratch(name: &str) -> PathBuf {
    common::cli::scratch(&format!("hostile-{name}"))
}

/// The CLI within 60 s (a blocked read would hang the test) and, if
/// given, an address-space limit in KiB.
fn cli(args: &[&str], limit_kib: Option<u64>) -> Output {
    common::cli::run(args, limit_kib, 60)
}

#[cfg(unix)]
#[test]
fn fifos_devices_and_links_to_them_are_refused_without_reading() {
    let dir = scratch("special");
    let fifo = dir.join("pipe.obj");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let links: Vec<PathBuf> = ["/dev/zero", "/dev/urandom"]
        .iter()
        .enumerate()
        .map(|(i, target)| {
            let l = dir.join(format!("link{i}.obj"));
            std::os::unix::fs::symlink(target, &l).unwrap();
            l
        })
        .collect();
    let fifo_link = dir.join("fifo-link.gltf");
    std::os::unix::fs::symlink(&fifo, &fifo_link).unwrap();
    let mut paths = vec![fifo.clone(), fifo_link, dir.join(".")];
    paths.extend(links);
    for p in &paths {
        let err = load_file(p).unwrap_err();
        assert!(
            matches!(
                err,
                LoadError::NotAFile { .. } | LoadError::UnknownFormat(_)
            ),
            "{err}"
        );
    }
    for p in paths.iter().chain([&PathBuf::from("/dev/zero")]) {
        for command in ["inspect", "volume", "verify"] {
            let out = cli(&[command, p.to_str().unwrap()], None);
            assert_eq!(
                out.status.code(),
                Some(1),
                "{command} {p:?}: {}",
                stderr(&out)
            );
            let e = stderr(&out);
            assert!(
                e.lines().count() == 1 && !e.contains("internal error"),
                "{e}"
            );
        }
    }
    let out = cli(&["verify", fifo.to_str().unwrap()], None);
    assert!(
        stderr(&out).contains("not a regular file (FIFO)"),
        "{}",
        stderr(&out)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn file_size_is_limited() {
    let dir = scratch("size");
    let p = dir.join("tri.obj");
    std::fs::write(&p, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let small = LoadLimits {
        max_file_bytes: 10,
        ..LoadLimits::default()
    };
    assert!(matches!(
        load_file_with(&p, &small),
        Err(LoadError::FileTooLarge { limit: 10, .. })
    ));
    assert_eq!(load_file(&p).unwrap().mesh.triangles().len(), 1);
    std::fs::remove_dir_all(&dir).ok();
}

/// The external-buffer quad with its buffer URI replaced by `uri`.
fn quad_with_uri(uri: &str) -> String {
    let json = quad_under(r#"[{"mesh": 0}]"#, r#""scenes": [{"nodes": [0]}]"#);
    let start = json.find("data:").unwrap();
    let end = start + json[start..].find('"').unwrap();
    format!("{}{uri}{}", &json[..start], &json[end..])
}

#[test]
fn gltf_buffers_never_leave_the_folder() {
    let root = scratch("escape");
    let dir = root.join("models");
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    // A secret of the same size as the buffer, next to the folder.
    let secret = root.join("secret.bin");
    std::fs::write(&secret, f32_bytes(&QUAD)).unwrap();
    std::fs::write(dir.join("quad.bin"), f32_bytes(&QUAD)).unwrap();
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(&secret, dir.join("link.bin")).unwrap();
        std::os::unix::fs::symlink(&root, dir.join("up")).unwrap();
    }
    let mut escapes = vec![
        "../secret.bin".to_owned(),
        "sub/../../secret.bin".to_owned(),
        "%2e%2e/secret.bin".to_owned(),
        "%2E%2E%2Fsecret.bin".to_owned(),
        "..%2f..%2f..%2f..%2fetc%2fpasswd".to_owned(),
        "../../../../etc/passwd".to_owned(),
        "%2Fetc%2Fpasswd".to_owned(),
        secret.display().to_string(),
    ];
    if cfg!(unix) {
        escapes.extend(["link.bin".to_owned(), "up/secret.bin".to_owned()]);
    }
    for uri in &escapes {
        let path = dir.join("x.gltf");
        std::fs::write(&path, quad_with_uri(uri)).unwrap();
        let err = load_file(&path).unwrap_err();
        assert!(
            matches!(err, LoadError::OutsideFolder { buffer: 0, .. }),
            "{uri}: {err}"
        );
        let text = err.to_string();
        // Nothing about the file outside: not its resolved path, not its size.
        assert!(
            !text.contains(&root.display().to_string())
                || uri.contains(&root.display().to_string()),
            "{text}"
        );
        assert!(
            !text.contains("48 bytes") && !text.contains("passwd\" has"),
            "{text}"
        );
        let out = cli(
            &[
                "volume",
                path.to_str().unwrap(),
                "--out",
                root.join("v.obj").to_str().unwrap(),
            ],
            None,
        );
        assert_eq!(out.status.code(), Some(1), "{uri}");
        assert!(!root.join("v.obj").exists());
    }
    // Inside the folder, `..` that stays inside is fine.
    for uri in ["quad.bin", "sub/../quad.bin", "./quad.bin", "%71uad.bin"] {
        let path = dir.join("ok.gltf");
        std::fs::write(&path, quad_with_uri(uri)).unwrap();
        assert_eq!(load_file(&path).unwrap().mesh.triangles().len(), 2, "{uri}");
    }
    std::fs::remove_dir_all(&root).ok();
}

/// 16 primitives, each pointing at one index accessor of 3·2²⁶ elements
/// without a buffer view (main: 11.5 GB peak and an abort).
fn sixteen_zero_primitives() -> String {
    let prims: Vec<&str> = vec![r#"{"attributes": {"POSITION": 0}, "indices": 1}"#; 16];
    format!(
        r#"{{"asset": {{"version": "2.0"}},
        "accessors": [{{"componentType": 5126, "count": 3, "type": "VEC3"}},
                      {{"componentType": 5125, "count": {}, "type": "SCALAR"}}],
        "meshes": [{{"primitives": [{}]}}],
        "nodes": [{{"mesh": 0}}], "scenes": [{{"nodes": [0]}}]}}"#,
        3u64 << 26,
        prims.join(",")
    )
}

#[test]
fn counts_in_a_file_never_allocate_beyond_the_limits() {
    let json = sixteen_zero_primitives();
    let err = load_gltf_from_slice(json.as_bytes(), None).unwrap_err();
    assert!(matches!(err, LoadError::TooLarge { .. }), "{err}");
    // Under a 1 GiB address-space limit the CLI still answers with the
    // error (main aborted with exit 134 on the failed allocation).
    let dir = scratch("memory");
    let path = dir.join("zeros.gltf");
    std::fs::write(&path, &json).unwrap();
    for command in ["inspect", "volume"] {
        let out = cli(&[command, path.to_str().unwrap()], Some(1 << 20));
        assert_eq!(out.status.code(), Some(1), "{command}: {}", stderr(&out));
        assert!(
            stderr(&out).contains("count would exceed the limit"),
            "{}",
            stderr(&out)
        );
    }
    // Zero-filled positions too: bounded over the whole file.
    let many = r#"{"asset": {"version": "2.0"},
        "accessors": [{"componentType": 5126, "count": 900000, "type": "VEC3"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}, {"attributes": {"POSITION": 0}}]}],
        "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]}"#;
    let err = load_gltf_from_slice(many.as_bytes(), None).unwrap_err();
    assert!(
        matches!(err, LoadError::TooLarge { what, .. } if what.contains("zero-filled")),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn obj_errors_give_the_line_and_the_cause() {
    // CR-only line endings (classic Mac OS) load.
    let s = load_obj_from_bytes(b"v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r").unwrap();
    assert_eq!(s.mesh.triangles().len(), 1);
    let err = load_obj_from_bytes(b"v 0 0 0\nv 1 0 0\nv 1 2 3 4 5\nf 1 2 3\n").unwrap_err();
    assert_eq!(
        err.to_string(),
        "OBJ: line 3: a vertex has 5 numbers; expected 3 (x y z), 4 (x y z w), 6 (x y z r g b) or 7 (x y z r g b a)"
    );
    let err = load_obj_from_bytes(b"v 0 0 0\r\nv 1 zero 0\r\n").unwrap_err();
    assert_eq!(
        err.to_string(),
        "OBJ: line 2: vertex coordinate \"zero\" is not a number"
    );
    // The CLI names the file.
    let dir = scratch("obj-msg");
    let p = dir.join("five.obj");
    std::fs::write(&p, "v 1 2 3 4 5\n").unwrap();
    let out = cli(&["inspect", p.to_str().unwrap()], None);
    let e = stderr(&out);
    assert!(
        e.contains("five.obj: OBJ: line 1: a vertex has 5 numbers"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn volume_files_with_bom_or_cr_verify() {
    let dir = scratch("verify-text");
    let out = cli(
        &["volume", "--out", dir.join("t.obj").to_str().unwrap()],
        None,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(dir.join("t.obj")).unwrap();
    for (name, variant) in [
        ("bom.obj", format!("\u{feff}{text}")),
        ("cr.obj", text.replace('\n', "\r")),
        ("crlf.obj", text.replace('\n', "\r\n")),
    ] {
        std::fs::write(dir.join(name), variant).unwrap();
        let out = cli(&["verify", dir.join(name).to_str().unwrap()], None);
        assert!(out.status.success(), "{name}: {}", stderr(&out));
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn light_and_camera_overflow_are_named() {
    let err =
        shadow_volume::Light::from_homogeneous(glam::Vec4::new(1e30, 0.0, 0.0, 1e-30)).unwrap_err();
    assert!(err.to_string().contains("overflows"), "{err}");
    let out = cli(&["volume", "--light", "1e30,0,0,1e-30"], None);
    assert!(
        stderr(&out).contains("xyz / w overflows"),
        "{}",
        stderr(&out)
    );
    let cam = shadow_volume::volume::Camera::look_at(
        glam::Vec3::splat(-3e38),
        glam::Vec3::splat(3e38),
        glam::Vec3::Y,
        1.0,
        1.0,
        0.1,
    );
    let err = cam.unwrap_err().to_string();
    assert!(
        err.contains("overflows") && !err.contains("must differ"),
        "{err}"
    );
}

#[test]
fn short_glb_bin_chunk_is_named() {
    // The BIN chunk's length field says 40 of its 48 bytes.
    let mut bytes = glb(GLB_JSON, Some(&f32_bytes(&QUAD)));
    let at = bytes.len() - 48 - 8;
    bytes[at..at + 4].copy_from_slice(&40u32.to_le_bytes());
    let err = load_gltf_from_slice(&bytes, None).unwrap_err().to_string();
    assert!(
        err.contains("follows the BIN chunk") && err.contains("40 bytes"),
        "{err}"
    );
}

#[test]
fn soft_shadows_beyond_the_limit_are_refused_up_front() {
    // Samples are batched to a fixed memory budget, so only an image too
    // large for one sample is refused, before anything is built.
    let out = cli(&["validate", "--soft", "4096", "--size", "4000x4000"], None);
    let e = stderr(&out);
    assert_ne!(out.status.code(), Some(0), "{e}");
    if e.contains("adapter") || e.contains("renderer") {
        return; // no GPU and no software rasteriser here
    }
    assert!(
        e.contains("too large") && e.contains("memory budget"),
        "{e}"
    );
}

#[test]
fn a_missing_forward_reference_names_its_line() {
    use shadow_volume::io::export::{read_homogeneous_obj, ObjReadError};
    let text = "v 0 0 0\r  f 1 2 3\rv 1 0 0\rv 0 1 0\r\tf 1 2 9\r";
    assert_eq!(
        read_homogeneous_obj(text),
        Err(ObjReadError::BadFace { line: 5 })
    );
}
