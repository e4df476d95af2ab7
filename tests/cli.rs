//! The command-line contract: JSON keys users script against, exit codes,
//! and the volume → OBJ → verify round trip.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_shadow-volume"))
}

fn data(name: &str) -> String {
    format!("{}/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn json_of(args: &[&str]) -> serde_json::Value {
    let out = bin().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object on stdout")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("shadow-volume-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn inspect_json_has_every_report_key() {
    let v = json_of(&["inspect", &data("torus.obj"), "--json"]);
    for key in [
        "vertices",
        "faces",
        "degenerate_faces",
        "edges",
        "boundary_edges",
        "nonmanifold_edges",
        "orientation_conflicts",
        "boundary_loops",
        "nonmanifold_vertices",
        "components",
        "euler_characteristic",
        "closed",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["euler_characteristic"], 0);
    assert_eq!(v["closed"], true);
    let cyl = json_of(&["inspect", &data("open_cylinder.obj"), "--json"]);
    assert_eq!(cyl["boundary_loops"], 2);
}

#[test]
fn inspect_with_a_tolerance_weld() {
    let v = json_of(&["inspect", &data("cube.obj"), "--weld", "0.5", "--json"]);
    // every cube vertex is 2 apart: nothing merges at 0.5
    assert_eq!(v["vertices"], 8);
    let v = json_of(&["inspect", &data("cube.obj"), "--weld", "2.5", "--json"]);
    assert_eq!(
        v["vertices"], 0,
        "everything collapses: all faces degenerate"
    );
    assert_eq!(v["degenerate_faces"], 12);
}

#[test]
fn volume_json_contract_and_round_trip_through_obj() {
    let out = tmp("torus_volume.obj");
    let v = json_of(&[
        "volume",
        &data("torus.obj"),
        "--light",
        "1,2,6,1",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    for key in [
        "faces",
        "faces_lit",
        "silhouette_edges",
        "side_quads",
        "light_cap_triangles",
        "dark_cap_triangles",
        "triangles",
        "vertices",
        "scheme",
        "precision",
        "watertight",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["watertight"], true);
    assert_eq!(v["scheme"], "closed");
    assert_eq!(v["precision"], "exact");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.lines()
            .any(|l| l.starts_with("v ") && l.ends_with(" 0.0")),
        "w = 0 vertices"
    );
    let faces = text.lines().filter(|l| l.starts_with("f ")).count();
    assert_eq!(faces as u64, v["triangles"].as_u64().unwrap());
    let check = json_of(&["verify", out.to_str().unwrap(), "--json"]);
    assert_eq!(check["watertight"], true);

    // drop one face: verify must fail with exit code 1
    let broken: String = {
        let mut dropped = false;
        text.lines()
            .filter(|l| {
                if !dropped && l.starts_with("f ") {
                    dropped = true;
                    return false;
                }
                true
            })
            .map(|l| format!("{l}\n"))
            .collect()
    };
    let bad = tmp("broken.obj");
    std::fs::write(&bad, broken).unwrap();
    let o = bin()
        .args(["verify", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn volume_options_are_honoured() {
    let v = json_of(&[
        "volume",
        &data("open_cylinder.obj"),
        "--light",
        "0.3,0.2,1,0",
        "--precision",
        "fast",
        "--caps",
        "none",
        "--json",
    ]);
    assert_eq!(v["scheme"], "robust", "auto picks robust for an open mesh");
    assert_eq!(v["precision"], "fast");
    assert_eq!(v["light_cap_triangles"], 0);
    assert_eq!(v["dark_cap_triangles"], 0);
    let c = json_of(&[
        "volume",
        &data("cube.obj"),
        "--light",
        "4,4,4,2",
        "--scheme",
        "robust",
        "--json",
    ]);
    assert_eq!(c["scheme"], "robust");
    assert_eq!(
        c["light"],
        serde_json::json!([2.0, 2.0, 2.0, 1.0]),
        "w > 0 is normalised"
    );
    assert_eq!(c["watertight"], true);
}

#[test]
fn bad_inputs_give_one_line_errors_and_exit_codes() {
    let garbage = tmp("garbage.obj");
    std::fs::write(&garbage, "v 1 2\nf 1 2 3 4 5\nthis is not obj\n").unwrap();
    for (args, code) in [
        (
            vec!["inspect".to_string(), "/nonexistent/mesh.obj".into()],
            1,
        ),
        (
            vec![
                "inspect".into(),
                data("torus.obj"),
                "--weld".into(),
                "-1".into(),
            ],
            2,
        ),
        (
            vec!["volume".into(), data("torus.obj"), "--light".into()],
            2,
        ),
        (
            vec![
                "volume".into(),
                data("torus.obj"),
                "--light".into(),
                "1,2,nan,1".into(),
            ],
            2,
        ),
        (
            vec![
                "volume".into(),
                data("torus.obj"),
                "--light".into(),
                "1,2,3,-1".into(),
            ],
            2,
        ),
        (vec!["frobnicate".into()], 2),
        (vec!["inspect".into(), garbage.to_str().unwrap().into()], 1),
    ] {
        let o = bin().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{args:?}: one line, got {err}"
        );
        assert!(err.starts_with("shadow-volume: "), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn volume_without_arguments_runs_the_built_in_default() {
    let v = json_of(&["volume", "--json"]);
    assert_eq!(v["watertight"], true);
    assert_eq!(v["faces"], 48 * 24 * 2);
    let file = json_of(&["volume", &data("torus.obj"), "--light", "1,2,6,1", "--json"]);
    assert_eq!(
        v["triangles"], file["triangles"],
        "the default is data/torus.obj lit from (1, 2, 6)"
    );
}

#[test]
fn generated_data_matches_the_committed_files() {
    let dir = tmp("generated");
    let o = bin()
        .args(["generate", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success());
    for name in ["cube", "icosphere", "torus", "open_cylinder"] {
        let fresh = std::fs::read_to_string(dir.join(format!("{name}.obj"))).unwrap();
        let committed = std::fs::read_to_string(data(&format!("{name}.obj"))).unwrap();
        assert_eq!(
            fresh, committed,
            "data/{name}.obj is stale: run `cargo run -- generate data`"
        );
    }
}

#[test]
fn validate_json_contract_on_the_default_scene() {
    if std::env::var_os("SHADOW_VOLUME_SKIP_GPU").is_some_and(|v| v == "1") {
        eprintln!("note: SHADOW_VOLUME_SKIP_GPU=1, skipping the GPU validation");
        return;
    }
    let out = tmp("validate");
    let v = json_of(&[
        "validate",
        "--size",
        "256x192",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    for key in ["adapter", "width", "height", "lights"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(
        (v["width"].as_u64(), v["height"].as_u64()),
        (Some(256), Some(192))
    );
    let lights = v["lights"].as_array().unwrap();
    assert_eq!(lights.len(), 2);
    for l in lights {
        for key in [
            "light",
            "method",
            "pixels",
            "shadowed_pixels",
            "count_mismatches",
            "shadow_mismatches",
            "boundary_pixels",
        ] {
            assert!(l.get(key).is_some(), "missing lights[].{key}");
        }
        assert_eq!(l["pixels"], 256 * 192);
        assert_eq!(l["count_mismatches_outside_band"], 0);
        assert_eq!(l["shadow_mismatches_outside_band"], 0);
    }
    assert!(out.join("lit.png").is_file());
    let sm = json_of(&[
        "validate",
        "--size",
        "160x120",
        "--shadow-map",
        "256",
        "--soft",
        "4",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(sm["shadow_map"]["size"], 256);
    let per_light = sm["shadow_map"]["lights"]
        .as_array()
        .expect("shadow_map.lights");
    assert_eq!(per_light.len(), 2);
    assert!(per_light
        .iter()
        .all(|l| l["shadow_mismatches"].as_u64().is_some()));
    assert_eq!(sm["soft"]["samples"], 4);
    assert_eq!(sm["soft"]["max_error_outside_band"], 0.0);
    let bad = bin().args(["validate", "--size", "0x5"]).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn validate_fails_loudly_on_mismatches_and_says_what_it_checked() {
    if std::env::var_os("SHADOW_VOLUME_SKIP_GPU").is_some_and(|v| v == "1") {
        eprintln!("note: SHADOW_VOLUME_SKIP_GPU=1, skipping the GPU validation");
        return;
    }
    let out = tmp("validate-loud");
    let dir = out.to_str().unwrap();
    // a clean run: schema 2, passed everywhere, no defects; no driver
    // noise on stderr even without XDG_RUNTIME_DIR
    let clean = bin()
        .args(["validate", "--size", "160x120", "--out", dir, "--json"])
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .unwrap();
    assert!(clean.status.success());
    let stderr = String::from_utf8_lossy(&clean.stderr);
    assert!(!stderr.contains("XDG_RUNTIME_DIR"), "{stderr}");
    let v: serde_json::Value = serde_json::from_slice(&clean.stdout).unwrap();
    assert_eq!(v["schema"], 2);
    assert_eq!(v["passed"], true);
    for l in v["lights"].as_array().unwrap() {
        assert_eq!(l["passed"], true);
        assert_eq!(l["first_defects"].as_array().map(Vec::len), Some(0));
        assert!(l["casters"][0]["scheme"].is_string());
    }
    // forced z-pass with the eye in the torus's shadow: exit 1, one line
    let zpass = [
        "validate", "--size", "160x120", "--method", "zpass", "--out", dir,
    ];
    let bad = bin().args(zpass).arg("--json").output().unwrap();
    assert_eq!(bad.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&bad.stderr);
    let last = stderr.lines().last().unwrap_or_default();
    assert!(
        last.starts_with("shadow-volume: validation failed: light 0 has"),
        "{stderr}"
    );
    let v: serde_json::Value = serde_json::from_slice(&bad.stdout).unwrap();
    assert_eq!(v["passed"], false);
    let first = &v["lights"][0]["first_defects"][0];
    assert!(first["pixel"][0].as_u64().is_some_and(|x| x < 160));
    assert!(first["pixel"][1].as_u64().is_some_and(|y| y < 120));
    assert_eq!(first["kind"], "shadow");
    assert!(first["expected"].as_u64().is_some() && first["got"].as_u64().is_some());
    // ...unless asked to accept them
    let ok = bin()
        .args(zpass)
        .args(["--allow-mismatch", "--quiet"])
        .output()
        .unwrap();
    assert!(ok.status.success());
    assert!(
        ok.stderr.is_empty(),
        "--quiet: {}",
        String::from_utf8_lossy(&ok.stderr)
    );
    // the table says the verdict in words, per light and overall, and
    // the progress ends each stage at its total
    let table = String::from_utf8_lossy(&ok.stdout);
    let light0 = table
        .lines()
        .find(|l| l.trim_start().starts_with("(0.9"))
        .unwrap_or_default();
    assert!(light0.trim_end().ends_with("FAILED"), "{table}");
    assert!(table.contains("\nresult: FAILED ("), "{table}");
    assert!(table.contains("count_mis: pixels whose stencil"), "{table}");
    let clean = bin()
        .args(["validate", "--size", "160x120", "--out", dir])
        .output()
        .unwrap();
    let table = String::from_utf8_lossy(&clean.stdout);
    assert!(table.contains("\nresult: passed"), "{table}");
    let progress = String::from_utf8_lossy(&clean.stderr);
    for stage in ["volumes 2/2", "comparing 2/2"] {
        assert!(progress.contains(stage), "{stage}: {progress}");
    }
}

#[test]
fn every_command_answers_help_and_the_tool_its_version() {
    for (cmd, flag) in [
        ("inspect", "--weld"),
        ("volume", "--caps"),
        ("verify", "VOLUME.obj"),
        ("validate", "--shadow-map"),
        ("generate", "DIR"),
    ] {
        for help in ["--help", "-h"] {
            let out = bin().args([cmd, help]).output().unwrap();
            assert!(out.status.success(), "{cmd} {help}");
            let text = String::from_utf8_lossy(&out.stdout);
            assert!(
                text.starts_with(&format!("usage: shadow-volume {cmd}")),
                "{text}"
            );
            assert!(text.contains(flag), "{cmd}: {text}");
        }
    }
    let usage = bin().arg("help").output().unwrap();
    let text = String::from_utf8_lossy(&usage.stdout);
    for flag in [
        "--shadow-map",
        "--soft-radius",
        "--allow-mismatch",
        "--quiet",
        "--version",
    ] {
        assert!(text.contains(flag), "the usage lists {flag}: {text}");
    }
    let v = bin().arg("--version").output().unwrap();
    assert!(v.status.success());
    assert_eq!(
        String::from_utf8_lossy(&v.stdout).trim(),
        format!("shadow-volume {}", env!("CARGO_PKG_VERSION"))
    );
}

/// Writes an OBJ of `positions` and 0-based `triangles`.
fn write_obj(name: &str, positions: &[[f64; 3]], triangles: &[[usize; 3]]) -> String {
    let mut text = String::new();
    for p in positions {
        text += &format!("v {:e} {:e} {:e}\n", p[0], p[1], p[2]);
    }
    for t in triangles {
        text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    let path = tmp(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

const CUBE_V: [[f64; 3]; 8] = [
    [0., 0., 0.],
    [1., 0., 0.],
    [1., 1., 0.],
    [0., 1., 0.],
    [0., 0., 1.],
    [1., 0., 1.],
    [1., 1., 1.],
    [0., 1., 1.],
];
const CUBE_F: [[usize; 3]; 12] = [
    [0, 2, 1],
    [0, 3, 2],
    [4, 5, 6],
    [4, 6, 7],
    [0, 1, 5],
    [0, 5, 4],
    [1, 2, 6],
    [1, 6, 5],
    [2, 3, 7],
    [2, 7, 6],
    [3, 0, 4],
    [3, 4, 7],
];

#[test]
fn coordinates_near_the_f32_limit_verify_watertight() {
    for s in [8.5e37, 2e38, 3e38] {
        let big: Vec<[f64; 3]> = CUBE_V
            .iter()
            .map(|p| p.map(|c| (2.0 * c - 1.0) * s))
            .collect();
        let mesh = write_obj(&format!("big{s:e}.obj"), &big, &CUBE_F);
        let vol = tmp(&format!("big{s:e}.vol.obj"));
        let v = json_of(&[
            "volume",
            &mesh,
            "--light",
            "0.3,0.2,1,0",
            "--out",
            vol.to_str().unwrap(),
            "--json",
        ]);
        assert_eq!(v["watertight"], true, "{s}");
        let checked = json_of(&["verify", vol.to_str().unwrap(), "--json"]);
        assert_eq!(checked["watertight"], true, "{s}: {checked}");
        assert_eq!(checked["winding_consistent"], true, "{s}");
        assert!(checked["winding_points"].as_u64().unwrap() > 1);
    }
}

fn fails(args: &[&str], code: i32, needle: &str) {
    let o = bin().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(needle), "{args:?}: {err}");
}

#[test]
fn inputs_without_triangles_are_errors() {
    let readme = tmp("README.obj");
    std::fs::copy(format!("{}/README.md", env!("CARGO_MANIFEST_DIR")), &readme).unwrap();
    let gltf = tmp("scene.obj");
    std::fs::write(&gltf, r#"{"asset":{"version":"2.0"},"meshes":[]}"#).unwrap();
    for f in [&readme, &gltf] {
        let f = f.to_str().unwrap();
        fails(&["volume", f], 1, "no triangles");
        fails(&["verify", f], 1, "no triangles");
        fails(&["repair", f, "--out", "/dev/null"], 1, "no triangles");
    }
}

#[test]
fn volume_refuses_to_overwrite_its_input() {
    let mesh = write_obj("self.obj", &CUBE_V, &CUBE_F);
    let before = std::fs::read(&mesh).unwrap();
    fails(&["volume", &mesh, "--out", &mesh], 2, "is the input file");
    let dotted = format!("{}/./self.obj", tmp("").display());
    fails(&["volume", &mesh, "--out", &dotted], 2, "is the input file");
    assert_eq!(std::fs::read(&mesh).unwrap(), before, "untouched");
}

#[test]
fn an_inverted_mesh_gets_the_robust_scheme_and_repair_turns_it_out() {
    let flipped: Vec<[usize; 3]> = CUBE_F.iter().map(|t| [t[0], t[2], t[1]]).collect();
    let mesh = write_obj("inverted.obj", &CUBE_V, &flipped);
    let v = json_of(&["volume", &mesh, "--json"]);
    assert_eq!(v["scheme"], "robust");
    assert_eq!(v["scheme_reason"], "inverted component");
    assert_eq!(v["inverted_components"], 1);
    let i = json_of(&["inspect", &mesh, "--json"]);
    assert_eq!(i["inverted_components"], 1);
    assert_eq!(
        i["inverted"],
        serde_json::json!([{"first_face": 0, "faces": 12}])
    );
    assert_eq!(i["closed"], true);
    let r = json_of(&["volume", &mesh, "--repair", "--json"]);
    assert_eq!(r["scheme"], "closed");
    assert_eq!(r["repair"]["components_turned_outward"], 1);
    assert_eq!(r["watertight"], true);
}

#[test]
fn a_light_on_the_surface_gets_the_robust_scheme() {
    let mesh = write_obj("cube.obj", &CUBE_V, &CUBE_F);
    for light in ["1,1,1,1", "0.5,0.5,1,1", "0,0.3,0.6,1"] {
        let v = json_of(&["volume", &mesh, "--light", light, "--json"]);
        assert_eq!(v["light_on_surface"], true, "{light}");
        assert_eq!(v["scheme"], "robust", "{light}");
        assert_eq!(v["scheme_reason"], "light on the surface");
        assert!(v["triangles"].as_u64().unwrap() > 0, "not empty");
        assert_eq!(v["watertight"], true);
    }
    let v = json_of(&["volume", &mesh, "--light", "0.5,0.5,1.5,1", "--json"]);
    assert_eq!(
        (v["light_on_surface"].clone(), v["scheme"].clone()),
        (false.into(), "closed".into())
    );
}

#[test]
fn verify_reports_defects_as_objects() {
    // a tetrahedron with a face missing, at infinity-free w = 1
    let path = tmp("open-tet.obj");
    std::fs::write(
        &path,
        "v 0 0 0 1\nv 1 0 0 1\nv 0 1 0 1\nv 0 0 1 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\n",
    )
    .unwrap();
    let out = bin()
        .args(["verify", path.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["watertight"], false);
    let first = &v["first_defects"][0];
    assert!(
        first["kind"]
            .as_str()
            .is_some_and(|k| k.starts_with("unmatched_edge")),
        "{v}"
    );
    assert!(first["from"].as_u64().is_some() && first["to"].as_u64().is_some());
}

#[test]
fn repair_fills_a_hole_and_reports_every_change() {
    // the cube with its last face missing, one face flipped, a duplicate
    // and a degenerate face
    let mut faces = CUBE_F[..11].to_vec();
    faces[0] = [faces[0][0], faces[0][2], faces[0][1]];
    faces.push(CUBE_F[3]);
    faces.push([0, 0, 1]);
    let mesh = write_obj("broken.obj", &CUBE_V, &faces);
    let out = tmp("fixed.obj");
    let v = json_of(&["repair", &mesh, "--out", out.to_str().unwrap(), "--json"]);
    let r = &v["repair"];
    assert_eq!(r["faces_flipped"], 1, "{v}");
    assert_eq!(r["holes_filled"], 1);
    assert_eq!(r["triangles_added"], 1);
    assert_eq!(r["duplicate_faces_removed"], 1);
    assert_eq!(r["degenerate_faces_removed"], 1);
    assert_eq!(r["closed_outward"], true);
    let vol = json_of(&["volume", out.to_str().unwrap(), "--json"]);
    assert_eq!(
        (vol["scheme"].clone(), vol["watertight"].clone()),
        ("closed".into(), true.into())
    );
    fails(&["repair", &mesh], 2, "--out");
}

#[test]
fn volume_gpu_mesh_reports_and_writes_the_static_edge_mesh() {
    let out = tmp("torus_gpu_mesh.obj");
    let plain = json_of(&["volume", &data("torus.obj"), "--light", "1,2,6,1", "--json"]);
    let v = json_of(&[
        "volume",
        &data("torus.obj"),
        "--light",
        "1,2,6,1",
        "--gpu-mesh",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    // the shipped keys are unchanged
    for (key, value) in plain.as_object().unwrap() {
        assert_eq!(&v[key.as_str()], value, "{key}");
    }
    let faces = v["faces"].as_u64().unwrap();
    let edges = json_of(&["inspect", &data("torus.obj"), "--json"])["edges"]
        .as_u64()
        .unwrap();
    assert_eq!(v["gpu_scheme"], "closed");
    // a closed mesh: a quad for every edge, 3F vertices, 4F triangles
    assert_eq!(v["gpu_side_quads"].as_u64(), Some(edges));
    assert_eq!(v["gpu_vertices"].as_u64(), Some(3 * faces));
    assert_eq!(v["gpu_triangles"].as_u64(), Some(4 * faces));
    assert_eq!(v["gpu_far_cap_triangles"], 0);
    assert_eq!(
        v["gpu_bytes"].as_u64(),
        Some(3 * faces * 32 + 12 * faces * 4)
    );
    assert_eq!(v["gpu_watertight"], true);
    // the file is the static mesh: finite positions, every triangle
    let text = std::fs::read_to_string(&out).unwrap();
    let vs = text.lines().filter(|l| l.starts_with("v ")).count() as u64;
    let fs = text.lines().filter(|l| l.starts_with("f ")).count() as u64;
    assert_eq!((vs, fs), (3 * faces, 4 * faces));
    assert!(text
        .lines()
        .filter(|l| l.starts_with("v "))
        .all(|l| l.ends_with(" 1.0")));

    // an open mesh: robust by default, two quads per edge
    let open = json_of(&["volume", &data("open_cylinder.obj"), "--gpu-mesh", "--json"]);
    assert_eq!(open["gpu_scheme"], "robust");
    let e = json_of(&["inspect", &data("open_cylinder.obj"), "--json"])["edges"]
        .as_u64()
        .unwrap();
    assert_eq!(open["gpu_side_quads"].as_u64(), Some(2 * e));
    assert_eq!(open["gpu_watertight"], true);

    // text output names the keys
    let o = bin()
        .args(["volume", &data("cube.obj"), "--gpu-mesh"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for key in [
        "gpu_vertices",
        "gpu_triangles",
        "gpu_side_quads",
        "gpu_scheme",
    ] {
        assert!(text.contains(key), "{key}: {text}");
    }
}

/// A bare `shadow-volume` is a bad command line: the usage on stderr and
/// exit code 2 (`--help` and `help` print it on stdout and exit 0).
#[test]
fn no_command_is_a_usage_error() {
    let out = bin().output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no command given") && err.contains("shadow-volume validate"),
        "{err}"
    );
    for help in ["--help", "help"] {
        let out = bin().arg(help).output().unwrap();
        assert!(out.status.success(), "{help}");
        assert!(String::from_utf8_lossy(&out.stdout).contains("shadow-volume inspect"));
    }
}

/// The usage is written once (`COMMANDS` in the CLI's main.rs); the
/// README's command table must name every command and every flag it has.
#[test]
fn the_readme_table_names_every_flag_of_the_usage() {
    let readme = std::fs::read_to_string(format!("{}/README.md", env!("CARGO_MANIFEST_DIR")))
        .expect("README.md");
    let out = bin().arg("help").output().unwrap();
    let usage = String::from_utf8_lossy(&out.stdout).into_owned();
    let mut missing = Vec::new();
    let mut commands = 0;
    // each command's usage starts "  shadow-volume COMMAND" and runs to the next
    for block in usage.split("\n  shadow-volume ").skip(1) {
        let command = block.split_whitespace().next().unwrap_or("");
        if command.starts_with('-') || command == "COMMAND" {
            continue; // --version, COMMAND --help
        }
        commands += 1;
        let Some(row) = readme
            .lines()
            .find(|l| l.starts_with(&format!("| `{command}")))
        else {
            missing.push(format!("no README row for `{command}`"));
            continue;
        };
        let flags = block
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
            .filter(|w| w.starts_with("--") && w.len() > 2);
        for flag in flags {
            if !row.contains(flag) {
                missing.push(format!("`{command}`: {flag}"));
            }
        }
    }
    assert!(commands >= 6, "{usage}");
    assert!(missing.is_empty(), "the README's table lacks: {missing:?}");
}

/// A mesh far from the origin (the built-in torus moved 1e6 and 1e7, and
/// scaled 1e-3 at 1e3) validates clean: `validate` draws it relative to
/// an origin near the eye and says which (`render_origin`); in world
/// coordinates (`--world-space`) the origin is the world's.
#[test]
fn validate_draws_a_far_scene_camera_relative() {
    use shadow_volume::mesh::shapes;
    let torus = shapes::torus(glam::Vec3::ZERO, 2.0, 0.5, 32, 16);
    for (name, scale, offset) in [
        ("far-1e6.obj", 1.0, glam::DVec3::new(1e6, -2e6, 1e6)),
        ("far-1e7.obj", 1.0, glam::DVec3::new(1e7, 1e7, 0.0)),
        ("small-far.obj", 1e-3, glam::DVec3::new(1e3, 0.0, 0.0)),
    ] {
        let positions: Vec<[f64; 3]> = torus
            .positions()
            .iter()
            .map(|p| (p.as_dvec3() * scale + offset).to_array())
            .collect();
        let triangles: Vec<[usize; 3]> = torus
            .triangles()
            .iter()
            .map(|t| t.map(|i| i as usize))
            .collect();
        let mesh = write_obj(name, &positions, &triangles);
        let out = tmp(&format!("{name}-out"));
        let args = [
            "validate", &mesh, "--size", "200x150", "--json", "--quiet", "--out",
        ];
        let v = json_of(&[&args[..], &[out.to_str().unwrap()]].concat());
        assert_eq!(v["passed"], true, "{name}: {v}");
        // (at 1e7 the OBJ's f32 spacing is 1: the torus is a lattice blob of
        // itself, its shadow smaller)
        let shadowed = v["lights"][0]["shadowed_pixels"].as_u64().unwrap();
        assert!(
            shadowed > 200,
            "{name}: the shadow is visible ({shadowed} pixels)"
        );
        let origin: Vec<f64> = v["render_origin"]
            .as_array()
            .expect("render_origin")
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert!(
            (glam::DVec3::from_slice(&origin) - offset).length() < 0.5 * offset.length(),
            "{name}: the origin {origin:?} is near the scene at {offset}"
        );
        let world = json_of(
            &[
                &args[..],
                &[out.to_str().unwrap(), "--world-space", "--allow-mismatch"],
            ]
            .concat(),
        );
        assert_eq!(
            world["render_origin"],
            serde_json::json!([0.0, 0.0, 0.0]),
            "{name}"
        );
    }
}

/// `--spot` adds a spot light: JSON `kind` and `spot` per light (besides
/// `kind` for the others), a caster outside the cone culled, clean; a bad
/// cone is a usage error.
#[test]
fn validate_spot_lights_report_their_kind_and_cone() {
    let out = tmp("spot-out");
    let v = json_of(&[
        "validate",
        "--spot",
        "2.6,2.4,6:0,0,-1:10",
        "--light",
        "0.9,-1.2,7,1",
        "--size",
        "128x96",
        "--json",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(v["passed"], true, "{v}");
    let spot = &v["lights"][0];
    assert_eq!(spot["kind"], "spot");
    assert_eq!(
        spot["spot"]["direction"],
        serde_json::json!([0.0, 0.0, -1.0])
    );
    assert!((spot["spot"]["outer_angle_deg"].as_f64().unwrap() - 10.0).abs() < 1e-4);
    assert_eq!(spot["spot"]["range"], serde_json::Value::Null);
    let methods: Vec<&str> = spot["casters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["method"].as_str().unwrap())
        .collect();
    assert_eq!(
        methods,
        ["none", "zpass", "none"],
        "the torus and the tube culled"
    );
    assert_eq!(v["lights"][1]["kind"], "point");
    assert_eq!(v["lights"][1]["spot"], serde_json::Value::Null);
    for bad in [
        "1,2,3:0,0,-1",
        "1,2,3:0,0,0:10",
        "1,2,3:0,0,-1:95",
        "1,2,3:0,0,-1:10:-2",
    ] {
        fails(&["validate", "--spot", bad], 2, "--spot");
    }
}
