//! Loader checks over the public test meshes in `../shared/data/`.
//!
//! Run with `cargo test --release --test shared_data_loading -- --ignored
//! --nocapture`. Every `.obj`/`.gltf`/`.glb` under the directory is loaded
//! (no panic allowed, and no `catch_unwind` here: the loaders themselves
//! must not panic), and triangle counts are compared with the "load check"
//! column of `../shared/data/SOURCES.md`, computed there with tobj 4.0.5
//! (`triangulate` + `single_index`) and `gltf::import` 1.4.1.
//!
//! A file SOURCES.md lists as "OK (N tris)" must load with exactly N
//! triangles, except for the files in [`EXCEPTIONS`], each with its reason.
//! Files SOURCES.md lists as failing are reported, not judged.

#![cfg(all(feature = "obj", feature = "gltf"))]

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::time::Instant;

use shadow_volume::io::load::{load_file, load_gltf_from_slice, load_obj_from_bytes, LoadError};
use shadow_volume::{Adjacency, TopologyReport};

fn data_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    assert!(
        dir.join("SOURCES.md").is_file(),
        "{} (with SOURCES.md) is missing: these tests need the shared mesh collection",
        dir.display()
    );
    dir
}

/// What SOURCES.md says the reference loaders did with a file.
#[derive(Debug, Clone, PartialEq)]
enum Reference {
    Ok(usize),
    Err(String),
}

/// What we expect instead of the reference, where the two differ.
#[derive(Debug, Clone, Copy)]
enum Expect {
    /// Loads, with this many triangles.
    Tris(usize),
    /// Fails; the error message contains this text.
    Err(&'static str),
}

/// Files whose result differs from SOURCES.md on purpose. Paths are
/// relative to `../shared/data`.
const EXCEPTIONS: &[(&str, Expect, &str)] = &[
    // --- OBJ: lines and points are skipped, not turned into triangles.
    // tobj's `triangulate` emits one degenerate triangle per `l` segment;
    // we count such elements in `skipped_primitives` instead.
    (
        "Twinklebear__tobj/obj/lines.obj",
        Expect::Tris(0),
        "3 line elements: tobj's 3 degenerate triangles are skipped lines here",
    ),
    (
        "assimp__assimp/test/models/OBJ/testline.obj",
        Expect::Tris(0),
        "6 line elements only (l=6, F=0): skipped",
    ),
    (
        "assimp__assimp/test/models/OBJ/testmixed.obj",
        Expect::Tris(12),
        "6 quads = 12 triangles; tobj's other 12 are degenerate triangles from l/p elements",
    ),
    (
        "mikedh__trimesh/models/emptyIO/obj_wireframe.obj",
        Expect::Tris(0),
        "12 line elements only: skipped",
    ),
    (
        "tinyobjloader__tinyobjloader/models/line-prim.obj",
        Expect::Tris(0),
        "line elements only (l=2): skipped",
    ),
    (
        "tinyobjloader__tinyobjloader/models/invalid-face-definition.obj",
        Expect::Tris(0),
        "its two 'faces' have 1 and 2 vertices (arity 1:1, 2:1): a point and a line, skipped",
    ),
    (
        "mikedh__trimesh/models/notenoughindices.obj",
        Expect::Tris(1),
        "one real triangle plus a 2-vertex 'face' (a line): tobj makes it a second, degenerate triangle",
    ),
    // --- glTF: SOURCES.md's counts for non-TRIANGLES modes are index (or
    // vertex) count / 3, whatever the mode. We skip points and lines, and
    // convert strips and fans to n - 2 triangles (the "tris=" stat of the
    // description column).
    (
        "assimp__assimp/test/models/glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_00.gltf",
        Expect::Tris(0),
        "mode 0 (POINTS): skipped",
    ),
    (
        "assimp__assimp/test/models/glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_01.gltf",
        Expect::Tris(0),
        "mode 1 (LINES): skipped",
    ),
    (
        "assimp__assimp/test/models/glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_02.gltf",
        Expect::Tris(0),
        "mode 2 (LINE_LOOP): skipped",
    ),
    (
        "assimp__assimp/test/models/glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_03.gltf",
        Expect::Tris(0),
        "mode 3 (LINE_STRIP): skipped",
    ),
    (
        "assimp__assimp/test/models/glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_04.gltf",
        Expect::Tris(2),
        "mode 5 (TRIANGLE_STRIP) of 4 vertices: 2 triangles, not 4/3",
    ),
    (
        "assimp__assimp/test/models/glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_05.gltf",
        Expect::Tris(2),
        "mode 6 (TRIANGLE_FAN) of 4 vertices: 2 triangles",
    ),
    (
        "assimp__assimp/test/models/glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_07.gltf",
        Expect::Tris(0),
        "indexed POINTS: skipped",
    ),
    (
        "assimp__assimp/test/models/glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_08.gltf",
        Expect::Tris(0),
        "indexed LINES: skipped",
    ),
    (
        "assimp__assimp/test/models/glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_09.gltf",
        Expect::Tris(0),
        "indexed LINE_LOOP: skipped",
    ),
    (
        "assimp__assimp/test/models/glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_10.gltf",
        Expect::Tris(0),
        "indexed LINE_STRIP: skipped",
    ),
    (
        "assimp__assimp/test/models/glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_11.gltf",
        Expect::Tris(2),
        "indexed TRIANGLE_STRIP of 4 indices: 2 triangles",
    ),
    (
        "assimp__assimp/test/models/glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_12.gltf",
        Expect::Tris(2),
        "indexed TRIANGLE_FAN of 4 indices: 2 triangles",
    ),
    (
        "mikedh__trimesh/models/Mesh_PrimitiveMode_04.gltf",
        Expect::Tris(2),
        "TRIANGLE_STRIP of 4 vertices: 2 triangles",
    ),
    // --- glTF: a mesh used by several nodes appears once per node here;
    // SOURCES.md counts each mesh once. (Checked against an independent
    // count over the node trees of the default scene.)
    (
        "donmccurdy__glTF-Transform/packages/functions/test/in/ShapeCollection.glb",
        Expect::Tris(3542),
        "mesh 5 'Torus' (1152 tris) is used by 2 nodes: 2390 + 1152",
    ),
    (
        "mikedh__trimesh/models/CesiumMilkTruck.glb",
        Expect::Tris(3624),
        "mesh 1 'Wheels' (768 tris) is used by 2 nodes: 2856 + 768",
    ),
    (
        "mikedh__trimesh/models/TestScene.gltf",
        Expect::Tris(1096),
        "mesh 4 'd8 (1)' (12 tris) is used by 2 nodes: 1084 + 12",
    ),
    (
        "mikedh__trimesh/models/pins.glb",
        Expect::Tris(3408),
        "mesh 1 'dowel' (314 tris) is used by 6 nodes: 1838 + 5 * 314",
    ),
    // --- glTF: indices out of range are an error naming the primitive
    // (gltf::import does not look at index values).
    (
        "assimp__assimp/test/models/glTF2/IndexOutOfRange/AllIndicesOutOfRange.gltf",
        Expect::Err("glTF mesh 0 primitive 0: triangle 0 corner 0 refers to vertex 65535"),
        "every index is 65535 with 24 vertices",
    ),
    (
        "assimp__assimp/test/models/glTF2/IndexOutOfRange/IndexOutOfRange.gltf",
        Expect::Err("glTF mesh 0 primitive 0: triangle 0 corner 0 refers to vertex 255"),
        "index 255 with 24 vertices",
    ),
    (
        "mikedh__trimesh/models/mode5.gltf",
        Expect::Tris(2786),
        "412 TRIANGLE_STRIP primitives: sum of (n - 2) is 2786 (the description's tris=2786)",
    ),
];

/// Parses the tables of SOURCES.md into `path -> reference result`.
fn references(dir: &Path) -> HashMap<String, Reference> {
    let text = std::fs::read_to_string(dir.join("SOURCES.md")).expect("read SOURCES.md");
    let mut section = String::new();
    let mut out = HashMap::new();
    for line in text.lines() {
        if let Some(name) = line.strip_prefix("## ") {
            section = name.trim().to_owned();
            continue;
        }
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        // | `path` | size | description | load check |
        if cells.len() < 6 || !cells[1].starts_with('`') {
            continue;
        }
        let path = cells[1].trim_matches('`');
        let check = cells[4];
        let reference = if let Some(rest) = check
            .strip_prefix("tobj OK (")
            .or_else(|| check.strip_prefix("gltf OK ("))
        {
            let n = rest.split(' ').next().and_then(|n| n.parse().ok());
            match n {
                Some(n) => Reference::Ok(n),
                None => continue,
            }
        } else if check.contains("ERR") {
            Reference::Err(check.to_owned())
        } else {
            continue;
        };
        out.insert(format!("{section}/{path}"), reference);
    }
    out
}

fn mesh_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).expect("read_dir") {
            let path = entry.expect("dir entry").path();
            if path.is_dir() {
                stack.push(path);
            } else if matches!(
                path.extension()
                    .and_then(|e| e.to_str())
                    .map(str::to_ascii_lowercase)
                    .as_deref(),
                Some("obj" | "gltf" | "glb")
            ) {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

/// A short name for an error's kind, for the summary.
fn kind(e: &LoadError) -> &'static str {
    match e {
        LoadError::Io { .. } => "Io",
        LoadError::Obj(_) => "Obj",
        LoadError::Gltf(_) => "Gltf",
        LoadError::UnsupportedExtension(_) => "UnsupportedExtension",
        LoadError::Primitive { .. } => "Primitive",
        LoadError::InvalidPrimitive { .. } => "InvalidPrimitive",
        LoadError::Node { .. } => "Node",
        LoadError::InvalidObject { .. } => "InvalidObject",
        LoadError::InvalidMesh(_) => "InvalidMesh",
        LoadError::TooLarge { .. } => "TooLarge",
        LoadError::ParserPanicked(_) => "ParserPanicked",
        LoadError::UnknownFormat(_) => "UnknownFormat",
        _ => "other",
    }
}

#[test]
#[ignore = "needs ../shared/data: run with cargo test -- --ignored"]
fn every_shared_mesh_loads_without_panic_and_matches_sources_md() {
    let dir = data_dir();
    let references = references(&dir);
    let exceptions: HashMap<&str, (Expect, &str)> = EXCEPTIONS
        .iter()
        .map(|&(p, e, why)| (p, (e, why)))
        .collect();
    let files = mesh_files(&dir);
    assert!(files.len() > 100, "only {} mesh files found", files.len());

    let start = Instant::now();
    let mut kinds: BTreeMap<String, usize> = BTreeMap::new();
    let mut failures = Vec::new();
    let mut reports = Vec::new();
    let mut used_exceptions = 0;
    for path in &files {
        let rel = path
            .strip_prefix(&dir)
            .expect("under data dir")
            .to_string_lossy()
            .replace('\\', "/");
        let result = load_file(path);
        let ours = match &result {
            Ok(scene) => {
                // the rest of the pipeline must cope with whatever loaded
                let _ = TopologyReport::from_adjacency(&Adjacency::new(&scene.mesh));
                *kinds.entry("Ok".to_owned()).or_default() += 1;
                format!(
                    "OK ({} tris, {} objects, {} skipped)",
                    scene.mesh.triangles().len(),
                    scene.objects.len(),
                    scene.skipped_primitives
                )
            }
            Err(e) => {
                *kinds.entry(format!("Err {}", kind(e))).or_default() += 1;
                format!("ERR {}: {e}", kind(e))
            }
        };
        let tris = result.as_ref().ok().map(|s| s.mesh.triangles().len());
        match (exceptions.get(rel.as_str()), references.get(&rel)) {
            (Some(&(expect, why)), _) => {
                used_exceptions += 1;
                let ok = match (expect, &result) {
                    (Expect::Tris(n), Ok(s)) => s.mesh.triangles().len() == n,
                    (Expect::Err(text), Err(e)) => e.to_string().contains(text),
                    _ => false,
                };
                if !ok {
                    failures.push(format!("{rel}: expected {expect:?} ({why}), got {ours}"));
                }
            }
            (None, Some(Reference::Ok(n))) => {
                if tris != Some(*n) {
                    failures.push(format!("{rel}: SOURCES.md says OK ({n} tris), got {ours}"));
                }
            }
            (None, Some(Reference::Err(theirs))) => {
                reports.push(format!(
                    "{rel}\n    reference: {theirs}\n    ours:      {ours}"
                ));
            }
            (None, None) => {}
        }
    }

    // The fuzzer seeds and crash inputs have no extension: feed them to both
    // loaders. Only "no panic" is required; the results are reported.
    let mut seeds: BTreeMap<String, usize> = BTreeMap::new();
    let fuzzer = dir.join("tinyobjloader__tinyobjloader/fuzzer");
    let mut stack = vec![fuzzer];
    let mut seed_count = 0;
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for entry in entries {
            let path = entry.expect("dir entry").path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            if path.extension().is_some() {
                continue; // README.txt, not an input
            }
            let bytes = std::fs::read(&path).expect("read seed");
            seed_count += 1;
            let obj = match load_obj_from_bytes(&bytes) {
                Ok(s) => format!("obj OK ({} tris)", s.mesh.triangles().len()),
                Err(e) => format!("obj Err {}", kind(&e)),
            };
            let gltf = match load_gltf_from_slice(&bytes, None) {
                Ok(_) => "gltf OK",
                Err(_) => "gltf Err",
            };
            *seeds.entry(format!("{obj}, {gltf}")).or_default() += 1;
        }
    }
    assert!(seed_count > 50, "only {seed_count} fuzzer seeds found");
    let elapsed = start.elapsed();

    println!("{} files in {:.2?}", files.len(), elapsed);
    for (k, n) in &kinds {
        println!("  {k:<28} {n}");
    }
    println!("{seed_count} tinyobjloader fuzzer inputs:");
    for (k, n) in &seeds {
        println!("  {k:<40} {n}");
    }
    println!("files SOURCES.md lists as failing with the reference loaders:");
    for r in &reports {
        println!("  {r}");
    }
    assert_eq!(
        used_exceptions,
        EXCEPTIONS.len(),
        "an EXCEPTIONS entry names a file that is not in ../shared/data"
    );
    assert!(
        failures.is_empty(),
        "{} mismatches:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
