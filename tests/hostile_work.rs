//! Hostile and careless input, round two: the work a small file can cause
//! (shared accessors, instancing), lights of extreme magnitude, a weld
//! that deletes the mesh, and the other cases of docs/hostile-input.md's
//! second part. CLI runs are bounded in time and, where memory is the
//! point, by an address-space limit.

mod common;

use std::path::PathBuf;
use std::process::Command;

use common::cli::{run as cli, stderr};
use common::gltf::glb;

fn scratch(name: &str) -> PathBuf {
    common::cli::scratch(&format!("work-{name}"))
}

/// A GLB whose one accessor pair holds a 181 × 181-quad grid (65,522
/// triangles) and that draws it `copies` times: as that many primitives
/// of one mesh (`shared`), or as one primitive under that many nodes.
fn amplified(copies: usize, shared: bool) -> Vec<u8> {
    let n = 181u32;
    let mut bin = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            for c in [
                i as f32 / n as f32,
                j as f32 / n as f32,
                ((i * j) % 7) as f32 * 0.01,
            ] {
                bin.extend_from_slice(&c.to_le_bytes());
            }
        }
    }
    let positions = bin.len();
    for j in 0..n {
        for i in 0..n {
            let a = j * (n + 1) + i;
            for v in [a, a + 1, a + n + 2, a, a + n + 2, a + n + 1] {
                bin.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    let primitive = r#"{"attributes": {"POSITION": 0}, "indices": 1}"#;
    let (meshes, nodes) = if shared {
        (
            format!(
                r#"[{{"primitives": [{}]}}]"#,
                vec![primitive; copies].join(",")
            ),
            r#"[{"mesh": 0}]"#.to_string(),
        )
    } else {
        let nodes: Vec<String> = (0..copies)
            .map(|k| {
                format!(
                    r#"{{"mesh": 0, "translation": [{}, 0, 0]}}"#,
                    k as f32 * 1.5
                )
            })
            .collect();
        (
            format!(r#"[{{"primitives": [{primitive}]}}]"#),
            format!("[{}]", nodes.join(",")),
        )
    };
    let roots: Vec<String> = (0..if shared { 1 } else { copies })
        .map(|k| k.to_string())
        .collect();
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "buffers": [{{"byteLength": {len}}}],
        "bufferViews": [{{"buffer": 0, "byteLength": {positions}}},
                        {{"buffer": 0, "byteOffset": {positions}, "byteLength": {indices}}}],
        "accessors": [{{"bufferView": 0, "componentType": 5126, "count": {verts}, "type": "VEC3"}},
                      {{"bufferView": 1, "componentType": 5125, "count": {count}, "type": "SCALAR"}}],
        "meshes": {meshes}, "nodes": {nodes}, "scenes": [{{"nodes": [{roots}]}}]}}"#,
        len = bin.len(),
        indices = bin.len() - positions,
        verts = (n + 1) * (n + 1),
        count = 6 * n * n,
        roots = roots.join(","),
    );
    glb(&json, Some(&bin))
}

/// A 306 KB-class file that instances 65k triangles a thousand times
/// (65.5M triangles, under the loader's 2^26) loaded and then aborted in
/// adjacency construction (exit 134, `memory allocation of 1036960000
/// bytes failed`). Now every command turns the memory it may use into a
/// triangle limit and refuses the file in one line before building.
#[cfg(target_os = "linux")]
#[test]
fn instancing_one_mesh_a_thousand_times_is_refused_before_building() {
    let dir = scratch("amplified");
    for shared in [true, false] {
        let path = dir.join(if shared {
            "primitives.glb"
        } else {
            "nodes.glb"
        });
        std::fs::write(&path, amplified(1000, shared)).unwrap();
        let p = path.to_str().unwrap();
        for args in [
            vec!["inspect", p],
            vec!["volume", p],
            vec![
                "repair",
                p,
                "--out",
                dir.join("fixed.obj").to_str().unwrap(),
            ],
            vec!["validate", p, "--quiet"],
        ] {
            let out = cli(&args, Some(3 << 20), 120);
            let e = stderr(&out);
            assert_eq!(out.status.code(), Some(1), "{args:?}: {e}");
            assert!(
                e.contains("triangles (instances included)")
                    && e.contains(&format!("`{}` needs about", args[0]))
                    && e.contains("the address-space limit")
                    && e.lines().count() == 1,
                "{args:?}: {e}"
            );
        }
        assert!(!dir.join("fixed.obj").exists(), "repair wrote nothing");
    }
    // The same file instancing the grid 16 times (1.05M triangles) fits
    // and is inspected under the same limit.
    let path = dir.join("sixteen.glb");
    std::fs::write(&path, amplified(16, false)).unwrap();
    let out = cli(&["inspect", path.to_str().unwrap()], Some(3 << 20), 120);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    std::fs::remove_dir_all(&dir).ok();
}

/// Directions were never normalised: `1e-37,0,0,0` underflowed and
/// `1e38,0,0,0` overflowed in clip space (17–2,574 count mismatches outside
/// the band while `volume` said watertight). Directions are now scaled
/// exactly by a power of two, and point lights too far to extrude in `f32`
/// are refused with their own error.
#[test]
fn lights_of_extreme_magnitude_validate_clean_or_are_refused() {
    for light in ["1e-37,0,0,0", "1e38,0,0,0", "1e37,1e37,1e37,0"] {
        let dir = scratch("extreme-light");
        let out = cli(
            &[
                "validate",
                "--light",
                light,
                "--size",
                "160x120",
                "--quiet",
                "--out",
                dir.to_str().unwrap(),
            ],
            None,
            300,
        );
        assert_eq!(out.status.code(), Some(0), "{light}: {}", stderr(&out));
        std::fs::remove_dir_all(&dir).ok();
    }
    for args in [
        vec!["volume", "--light", "1e37,1e37,1e37,1"],
        vec!["validate", "--light", "1e37,1e37,1e37,1", "--quiet"],
        vec![
            "validate",
            "--soft",
            "4",
            "--soft-radius",
            "3e38",
            "--quiet",
        ],
    ] {
        let out = cli(&args, None, 120);
        let e = stderr(&out);
        assert_ne!(out.status.code(), Some(0), "{args:?}: {e}");
        assert!(e.contains("farther than 2^100"), "{args:?}: {e}");
    }
}

/// `extras` may hold any JSON value on any object (glTF 2.0, 3.4 and
/// 5.*): arrays, strings, numbers, booleans and null were refused as
/// "invalid type: sequence, expected unit".
#[test]
fn extras_of_every_json_type_load() {
    use common::gltf::base64;
    use shadow_volume::io::load::load_gltf_from_slice;
    let pos: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    for extras in [
        r#"[1, "two", {}]"#,
        r#""text""#,
        "3.5",
        "true",
        "null",
        r#"{"a": [1]}"#,
    ] {
        let json = format!(
            r#"{{"asset": {{"version": "2.0", "extras": {extras}}}, "extras": {extras},
            "buffers": [{{"byteLength": 36, "uri": "data:application/octet-stream;base64,{b}", "extras": {extras}}}],
            "bufferViews": [{{"buffer": 0, "byteLength": 36, "extras": {extras}}}],
            "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "extras": {extras}}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "extras": {extras}}}], "extras": {extras}}}],
            "nodes": [{{"mesh": 0, "extras": {extras}}}],
            "scenes": [{{"nodes": [0], "extras": {extras}}}], "scene": 0}}"#,
            b = base64(&pos)
        );
        let scene = load_gltf_from_slice(json.as_bytes(), None)
            .unwrap_or_else(|e| panic!("extras {extras}: {e}"));
        assert_eq!(scene.mesh.triangles().len(), 1, "extras {extras}");
    }
}

/// `repair MESH --weld 1000` on a small mesh wrote an empty file and said
/// `closed: true`; `volume` and `validate` with `--repair --weld 1000`
/// passed on 0 triangles. A repair that leaves nothing is an error.
#[test]
fn a_weld_that_deletes_the_mesh_is_an_error() {
    use shadow_volume::repair::{repair, RepairError, RepairOptions};
    let cube = shadow_volume::mesh::shapes::cube(glam::Vec3::ZERO, glam::Vec3::ONE);
    let err = repair(&cube, &RepairOptions::DEFAULT.with_weld_distance(1000.0)).unwrap_err();
    assert!(
        matches!(err, RepairError::NothingLeft { faces: 12, .. }),
        "{err}"
    );
    let dir = scratch("weld-all");
    let mesh = dir.join("cube.obj");
    std::fs::write(&mesh, shadow_volume::io::export::mesh_to_obj(&cube)).unwrap();
    let (m, fixed) = (mesh.to_str().unwrap(), dir.join("fixed.obj"));
    for args in [
        vec![
            "repair",
            m,
            "--out",
            fixed.to_str().unwrap(),
            "--weld",
            "1000",
        ],
        vec!["volume", m, "--repair", "--weld", "1000"],
        vec!["validate", m, "--repair", "--weld", "1000", "--quiet"],
    ] {
        let out = cli(&args, None, 120);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {e}");
        assert!(
            e.contains("cube.obj: the repair leaves no triangles"),
            "{e}"
        );
    }
    assert!(!fixed.exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// The smaller cases: a text file with no faces is no mesh for `inspect`
/// either; a seven-number vertex line (`x y z r g b a`) loads; a node's
/// projective matrix and a second JSON chunk are named as what they are.
#[test]
fn small_careless_inputs_get_their_own_answer() {
    use shadow_volume::io::load::{load_gltf_from_slice, load_obj_from_bytes};
    let dir = scratch("small");
    let text = dir.join("notes.obj");
    std::fs::write(&text, "these are my notes\n").unwrap();
    let out = cli(&["inspect", text.to_str().unwrap()], None, 60);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("no triangles to cast a shadow"));
    std::fs::remove_dir_all(&dir).ok();

    let s = load_obj_from_bytes(b"v 0 0 0 1 0 0 1\nv 1 0 0 0 1 0 1\nv 0 1 0 0 0 1 1\nf 1 2 3\n")
        .unwrap();
    assert_eq!(s.mesh.positions()[1], glam::Vec3::X);

    let projective = common::gltf::quad_under(
        r#"[{"mesh": 0, "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0.5, 0,0,0,1]}]"#,
        r#""scenes": [{"nodes": [0]}]"#,
    );
    let e = load_gltf_from_slice(projective.as_bytes(), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("matrix is projective"), "{e}");

    let json = common::gltf::valid_gltf();
    let mut two = glb(&json, None);
    // a second JSON chunk where the BIN chunk would be
    let mut chunk = json.clone().into_bytes();
    while !chunk.len().is_multiple_of(4) {
        chunk.push(b' ');
    }
    two.extend_from_slice(&(chunk.len() as u32).to_le_bytes());
    two.extend_from_slice(b"JSON");
    two.extend_from_slice(&chunk);
    let len = two.len() as u32;
    two[8..12].copy_from_slice(&len.to_le_bytes());
    let e = load_gltf_from_slice(&two, None).unwrap_err().to_string();
    assert!(
        e.contains("chunk 1") && e.contains("second JSON chunk"),
        "{e}"
    );
}

/// A top-down view was impossible (up fixed to +Z), and eye on the
/// target, an overflowing `target − eye` and up along the view all said
/// "the view-projection matrix is singular or not finite"; a mesh too
/// large to frame blamed a camera the user never gave.
#[test]
fn cameras_say_what_is_wrong_with_them() {
    let dir = scratch("camera");
    let out_dir = dir.join("out");
    let o = out_dir.to_str().unwrap();
    let run = |camera: &str| {
        cli(
            &[
                "validate", "--camera", camera, "--size", "80x60", "--quiet", "--out", o,
            ],
            None,
            120,
        )
    };
    for top_down in ["0,0,8:0,0,0:60", "0,0,8:0,0,0:60:1,0,0"] {
        let out = run(top_down);
        assert_eq!(out.status.code(), Some(0), "{top_down}: {}", stderr(&out));
    }
    for (camera, cause) in [
        ("1,2,3:1,2,3:60", "eye and target must differ"),
        (
            "0,0,8:0,0,0:60:0,0,1",
            "up must not be parallel to the view",
        ),
        ("-3e38,0,0:3e38,0,0:60", "target − eye overflows f32"),
    ] {
        let out = run(camera);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{camera}: {e}");
        assert!(e.contains("--camera") && e.contains(cause), "{camera}: {e}");
    }
    let huge = dir.join("huge.obj");
    std::fs::write(
        &huge,
        "v 0 0 0\nv 2e20 0 0\nv 0 2e20 0\nv 0 0 2e20\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    let out = cli(
        &["validate", huge.to_str().unwrap(), "--quiet", "--out", o],
        None,
        120,
    );
    let e = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{e}");
    assert!(
        e.contains("huge.obj: the automatic camera cannot frame this mesh")
            && e.contains("give --camera"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Outputs were written through symlinks (`--out link.obj` overwrote the
/// link's target; `validate` wrote `key.png` and the other fixed names
/// the same way) and in place. Each output is now a new file beside the
/// old one, renamed over it: the link is replaced, its target untouched.
#[cfg(unix)]
#[test]
fn outputs_replace_links_instead_of_writing_through_them() {
    let dir = scratch("links");
    let target = dir.join("precious.txt");
    std::fs::write(&target, "keep me").unwrap();
    let link = dir.join("volume.obj");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let out = cli(&["volume", "--out", link.to_str().unwrap()], None, 120);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me");
    let meta = std::fs::symlink_metadata(&link).unwrap();
    assert!(
        meta.file_type().is_file() && meta.len() > 1000,
        "a new file at the link's place"
    );
    // the images of validate too
    let images = dir.join("out");
    std::fs::create_dir_all(&images).unwrap();
    std::os::unix::fs::symlink(&target, images.join("key.png")).unwrap();
    let out = cli(
        &[
            "validate",
            "--size",
            "40x30",
            "--quiet",
            "--out",
            images.to_str().unwrap(),
        ],
        None,
        120,
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me");
    assert!(std::fs::symlink_metadata(images.join("key.png"))
        .unwrap()
        .file_type()
        .is_file());
    // no temporary file is left beside the outputs
    for entry in std::fs::read_dir(&dir)
        .unwrap()
        .chain(std::fs::read_dir(&images).unwrap())
    {
        let name = entry.unwrap().file_name();
        assert!(!name.to_string_lossy().ends_with(".tmp"), "{name:?}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// With `XDG_RUNTIME_DIR` unset the CLI used `/tmp/shadow-volume-runtime-
/// $USER`: a predictable name in a shared folder, accepted when it already
/// existed (a planted world-writable folder was used), created even by
/// `inspect`. Now only the GPU command makes one, fresh (mode 0700, one
/// `mkdir`), and removes it at exit.
#[cfg(unix)]
#[test]
fn the_runtime_folder_is_private_and_only_for_the_gpu() {
    let tmp = scratch("runtime");
    let planted = tmp.join("shadow-volume-runtime-user");
    let exe = env!("CARGO_BIN_EXE_shadow-volume");
    let cube = tmp.join("cube.obj");
    std::fs::write(
        &cube,
        shadow_volume::io::export::mesh_to_obj(&shadow_volume::mesh::shapes::cube(
            glam::Vec3::ZERO,
            glam::Vec3::ONE,
        )),
    )
    .unwrap();
    let run = |args: &[&str]| {
        Command::new(exe)
            .args(args)
            .env_remove("XDG_RUNTIME_DIR")
            .env("TMPDIR", &tmp)
            .env("USER", "user")
            .output()
            .unwrap()
    };
    let listing = || -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&tmp)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    // inspect makes no folder (the old code made TMP/shadow-volume-runtime-$USER)
    let out = run(&["inspect", cube.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(listing(), ["cube.obj"]);
    // a planted, world-writable folder of the old name is left alone
    std::fs::create_dir(&planted).unwrap();
    let images = tmp.join("images");
    let out = run(&[
        "validate",
        "--size",
        "40x30",
        "--quiet",
        "--out",
        images.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        !stderr(&out).contains("XDG_RUNTIME_DIR"),
        "{}",
        stderr(&out)
    );
    // its own folder is gone again, the planted one untouched and empty
    assert_eq!(
        listing(),
        ["cube.obj", "images", "shadow-volume-runtime-user"]
    );
    assert_eq!(std::fs::read_dir(&planted).unwrap().count(), 0);
    std::fs::remove_dir_all(&tmp).ok();
}

/// Soft-shadow batches were sized by pixels only, so on a tiny image all
/// samples went into one batch: `--soft 4096 --size 1x1` aborted after
/// 9 s at 1.9 GB, 512 samples took 761 MB. Batches now count the
/// volumes' memory too (release: 4096 samples in 198 MB).
#[cfg(target_os = "linux")]
#[test]
fn soft_shadows_on_a_tiny_image_stay_within_memory() {
    let dir = scratch("soft-tiny");
    let out = cli(
        &[
            "validate",
            "--soft",
            "4096",
            "--size",
            "1x1",
            "--quiet",
            "--json",
            "--out",
            dir.to_str().unwrap(),
        ],
        Some(3 << 20),
        300,
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["soft"]["samples"], 4096, "{v}");
    std::fs::remove_dir_all(&dir).ok();
}
