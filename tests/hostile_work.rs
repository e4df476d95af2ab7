//! Hostile and careless input, round two: the work a small file can cause
//! (shared accessors, instancing), lights of extreme magnitude, a weld
//! that deletes the mesh, and the other cases of docs/hostile-input.md's
//! second part. CLI runs are bounded in time and, where memory is the
//! point, by an address-space limit.

mod common;

use std::path::PathBuf;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::gltf::glb;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sv-work-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the CLI within `seconds` and, if given, an address-space limit in
/// KiB (`ulimit -v`).
fn cli(args: &[&str], limit_kib: Option<u64>, seconds: u64) -> Output {
    let exe = env!("CARGO_BIN_EXE_shadow-volume");
    let mut cmd = match limit_kib {
        Some(kib) => {
            let mut c = Command::new("sh");
            c.arg("-c")
                .arg(format!("ulimit -v {kib} && exec \"$0\" \"$@\""))
                .arg(exe);
            c
        }
        None => Command::new(exe),
    };
    let mut child = cmd
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(seconds) {
            child.kill().ok();
            panic!("shadow-volume {args:?} did not finish in {seconds} s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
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
