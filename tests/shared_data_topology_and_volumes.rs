//! Topology and shadow volumes on the public meshes in `../shared/data`,
//! checked against the independently computed facts in its `SOURCES.md`
//! and against the `robust` crate's exact orient3d.
//!
//! These need the shared data set next to the repository, so they are
//! `#[ignore]`d in a plain `cargo test`; `.ci/run` runs them with
//! `cargo test --release -- --ignored`. Run that way without the data,
//! they fail loudly instead of skipping.

use std::collections::BTreeMap;
mod common;

use std::path::{Path, PathBuf};

use glam::{Vec3, Vec4};
use shadow_volume::mesh::Weld;
use shadow_volume::volume::{compute_facing, FacePlanes};
use shadow_volume::watertight::{check_closed, check_winding};
use shadow_volume::{
    io::load, Adjacency, Caster, Mesh, Precision, Scheme, TopologyReport, VolumeBuilder,
    VolumeOptions,
};

fn data_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    assert!(
        dir.join("SOURCES.md").is_file(),
        "../shared/data/SOURCES.md not found: these tests need the shared mesh set next to the repository"
    );
    dir
}

/// One row of SOURCES.md with its stats: file path and `key=value` facts.
struct Facts {
    path: PathBuf,
    stats: String,
    closed: Option<bool>,
    numbers: BTreeMap<String, i64>,
    is_gltf: bool,
}

fn parse_sources(dir: &Path) -> Vec<Facts> {
    let text = std::fs::read_to_string(dir.join("SOURCES.md")).unwrap();
    let mut folder = String::new();
    let mut out = Vec::new();
    for line in text.lines() {
        if let Some(h) = line.strip_prefix("## ") {
            folder = h.trim().to_string();
            continue;
        }
        let Some(start) = line.find("[stats: ") else {
            continue;
        };
        let Some(p0) = line.find("| `") else { continue };
        let rest = &line[p0 + 3..];
        let Some(p1) = rest.find('`') else { continue };
        let rel = &rest[..p1];
        let stats = &line[start + 8..];
        let stats = &stats[..stats.find(']').unwrap_or(stats.len())];
        let is_gltf = rel.ends_with(".gltf") || rel.ends_with(".glb");
        let closed =
            if stats.contains("CLOSED 2-manifold") || stats.contains("closed after pos-weld") {
                Some(true)
            } else if stats.contains("OPEN")
                || stats.contains("NON-MANIFOLD")
                || stats.contains("edge-closed")
                || stats.contains("boundary e=")
            {
                Some(false)
            } else {
                None
            };
        let mut numbers = BTreeMap::new();
        for part in stats.split([';', ' ']) {
            if let Some((k, v)) = part.split_once('=') {
                if let Ok(n) = v.trim().parse::<i64>() {
                    numbers.insert(k.trim().to_string(), n);
                }
            }
        }
        // "boundary e=" and "flipped e=" split into "e" keys: re-read them
        for (label, key) in [
            ("boundary e=", "boundary"),
            ("flipped e=", "flipped"),
            ("zero-area faces=", "zero_area"),
        ] {
            if let Some(i) = stats.find(label) {
                let n: String = stats[i + label.len()..]
                    .chars()
                    .take_while(|c| c.is_ascii_digit())
                    .collect();
                if let Ok(n) = n.parse() {
                    numbers.insert(key.to_string(), n);
                }
            }
        }
        out.push(Facts {
            path: dir.join(&folder).join(rel),
            stats: stats.to_string(),
            closed,
            numbers,
            is_gltf,
        });
    }
    out
}

fn load_mesh(path: &Path) -> Option<Mesh> {
    load::load_file(path).ok().map(|s| s.mesh)
}

#[test]
#[ignore = "needs ../shared/data: run with cargo test --release -- --ignored"]
fn topology_agrees_with_the_independent_facts() {
    let dir = data_dir();
    let facts = parse_sources(&dir);
    assert!(facts.len() > 50, "parsed only {} stats rows", facts.len());
    let mut compared = 0;
    let mut mismatches = Vec::new();
    for f in &facts {
        // Where the facts are defined differently from ours, compare only
        // what is defined the same way:
        // - OBJ rows count *polygon* edges and keep degenerate faces, while
        //   we count triangles (fan-triangulated) and exclude degenerate
        //   ones: skip rows with degenerate faces or polygons of 5+ sides,
        //   whose fan diagonals can coincide with other edges (beast.obj).
        // - their components join at vertices (nm-verts), ours only
        //   through edges, as the issue defines them.
        // - glTF strips (mode 5/6): their script's strip decoding leaves
        //   2656 boundary edges on mode5.gltf, where ours (alternating
        //   winding, per the spec) is closed. Skinned meshes: we apply node
        //   transforms, their welded counts do not.
        let degenerate = ["zero-area", "INVALID", "dup-index"]
            .iter()
            .any(|k| f.stats.contains(k));
        let big_polygons = f
            .stats
            .split("arity ")
            .nth(1)
            .map(|a| a.split(')').next().unwrap_or(""))
            .is_some_and(|a| {
                a.split(',').any(|e| {
                    e.trim()
                        .split(':')
                        .next()
                        .and_then(|n| n.parse::<u32>().ok())
                        .is_some_and(|n| n >= 5)
                })
            });
        let strips_or_skins = f.stats.contains("modes 5")
            || f.stats.contains("modes 6")
            || f.stats.contains("skins=")
            || f.stats.contains(",5:")
            || f.stats.contains(",6:");
        if degenerate || big_polygons || strips_or_skins {
            continue;
        }
        let Some(mesh) = load_mesh(&f.path) else {
            continue;
        };
        if mesh.triangles().is_empty() {
            continue;
        }
        // SOURCES.md counts OBJ edges by `v` index and glTF edges after
        // welding bit-identical positions.
        let r = if f.is_gltf {
            TopologyReport::of(&mesh)
        } else {
            TopologyReport::from_adjacency(&Adjacency::with_weld(
                &mesh,
                Weld::identity(mesh.positions()),
            ))
        };
        compared += 1;
        // Known errors in SOURCES.md, each re-counted independently:
        // no_indices_3storybuilding.glb: welding bit-identical positions and
        // counting edges with 3+ faces in a separate Python script gives 24
        // vertices, 78 edges, 26 non-manifold edges — as we do, not 12.
        // quad.obj (3 of 5 faces repeat another) and regr_3429812.obj (2 of
        // 4): a face repeated in the same winding is one surface here,
        // counted once (`duplicate_faces`); SOURCES.md counts every copy,
        // so its edges come out non-manifold or "flipped".
        const KNOWN: &[(&str, &str)] = &[
            ("no_indices_3storybuilding.glb", "nonmanifold_edges"),
            ("Twinklebear__tobj/obj/quad.obj", "nonmanifold_edges"),
            ("Twinklebear__tobj/obj/quad.obj", "orientation_conflicts"),
            ("OBJ/regr_3429812.obj", "orientation_conflicts"),
        ];
        let mut check = |what: &str, ours: i64, theirs: Option<&i64>| {
            let known = KNOWN
                .iter()
                .any(|(file, key)| f.path.ends_with(file) && *key == what);
            if let (Some(&t), false) = (theirs, known) {
                if t != ours {
                    mismatches.push(format!(
                        "{}: {what} ours {ours} theirs {t}",
                        f.path.display()
                    ));
                }
            }
        };
        check(
            "boundary_edges",
            r.boundary_edges as i64,
            f.numbers.get("boundary"),
        );
        check(
            "nonmanifold_edges",
            r.nonmanifold_edges as i64,
            f.numbers.get("nm-edges"),
        );
        if !f.is_gltf {
            // glTF rows only list edge facts after welding
            if !f.numbers.contains_key("nm-verts") {
                check("components", r.components as i64, f.numbers.get("comps"));
            }
            check(
                "nonmanifold_vertices",
                r.nonmanifold_vertices as i64,
                f.numbers.get("nm-verts"),
            );
            check(
                "orientation_conflicts",
                r.orientation_conflicts as i64,
                f.numbers.get("flipped"),
            );
        }
        if let Some(c) = f.closed {
            if c != r.closed {
                mismatches.push(format!(
                    "{}: closed ours {} theirs {c}",
                    f.path.display(),
                    r.closed
                ));
            }
        }
    }
    eprintln!(
        "compared {compared} meshes; {} mismatches",
        mismatches.len()
    );
    for m in &mismatches {
        eprintln!("  {m}");
    }
    assert!(compared > 40, "only {compared} meshes loaded");
    assert!(
        mismatches.is_empty(),
        "{} mismatches (listed above)",
        mismatches.len()
    );
}

/// Every mesh file under the data set that loads, with its report.
fn loadable_meshes(dir: &Path, max_triangles: usize) -> Vec<(PathBuf, Mesh)> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if matches!(
                p.extension()
                    .and_then(|e| e.to_str())
                    .map(str::to_ascii_lowercase)
                    .as_deref(),
                Some("obj" | "gltf" | "glb")
            ) {
                files.push(p);
            }
        }
    }
    files.sort();
    files
        .into_iter()
        .filter_map(|p| {
            let m = load_mesh(&p)?;
            (!m.triangles().is_empty() && m.triangles().len() <= max_triangles).then_some((p, m))
        })
        .collect()
}

fn orient_robust(a: Vec3, b: Vec3, c: Vec3, l: Vec4) -> bool {
    let p = |v: Vec3| robust::Coord3D {
        x: v.x as f64,
        y: v.y as f64,
        z: v.z as f64,
    };
    robust::orient3d(p(b), p(c), p(l.truncate()), p(a)) > 0.0
}

#[test]
#[ignore = "needs ../shared/data: run with cargo test --release -- --ignored"]
fn every_mesh_gets_a_watertight_volume_and_exact_facing_matches_orient3d() {
    let dir = data_dir();
    let meshes = loadable_meshes(&dir, 400_000);
    assert!(meshes.len() > 40, "only {} meshes loaded", meshes.len());
    let mut builder = VolumeBuilder::new();
    let (mut volumes, mut closed_meshes, mut fast_wrong, mut faces_checked) =
        (0, 0, 0usize, 0usize);
    for (path, mesh) in &meshes {
        let caster = Caster::new(mesh);
        let adj: &Adjacency = caster.adjacency();
        let planes = FacePlanes::new(adj);
        if caster.report().closed {
            closed_meshes += 1;
        }
        for light in common::lights::ordinary(mesh) {
            // exact facing == robust crate's orient3d, face by face
            if light.is_point() {
                let mut exact = Vec::new();
                let mut fast = Vec::new();
                compute_facing(adj, &planes, light, Precision::Exact, &mut exact);
                compute_facing(adj, &planes, light, Precision::Fast, &mut fast);
                let pos = adj.positions();
                for (f, t) in adj.triangles().iter().enumerate() {
                    if adj.is_degenerate(f) {
                        continue;
                    }
                    let truth = orient_robust(
                        pos[t[0] as usize],
                        pos[t[1] as usize],
                        pos[t[2] as usize],
                        light.homogeneous(),
                    );
                    assert_eq!(exact[f].is_lit(), truth, "{}: face {f}", path.display());
                    fast_wrong += usize::from(fast[f].is_lit() != truth);
                    faces_checked += 1;
                }
            }
            for scheme in [Scheme::Auto, Scheme::Robust] {
                let v = match builder.build_buffers(
                    &caster,
                    light,
                    &VolumeOptions::DEFAULT.with_scheme(scheme),
                ) {
                    Ok(v) => v,
                    Err(e) => panic!("{}: {e}", path.display()),
                };
                let r = check_closed(&v.positions, &v.indices);
                assert!(
                    r.is_watertight(),
                    "{} {scheme:?}: {:?}",
                    path.display(),
                    &r.defects[..r.defects.len().min(3)]
                );
                volumes += 1;
                if mesh.triangles().len() <= 20_000 && scheme == Scheme::Auto {
                    let (lo, hi) = mesh.bounds().unwrap();
                    let pts = [
                        lo + (hi - lo) * 0.37,
                        lo + (hi - lo) * Vec3::new(0.61, 0.29, 0.83),
                        hi + (hi - lo) * 0.3,
                    ];
                    let w = check_winding(&v.positions, &v.indices, &pts, 3);
                    assert!(
                        w.is_consistent(),
                        "{}: {:?}",
                        path.display(),
                        w.disagreements
                    );
                }
            }
        }
    }
    eprintln!(
        "{} meshes ({closed_meshes} closed), {volumes} volumes watertight; exact == orient3d on {faces_checked} faces; fast wrong on {fast_wrong}",
        meshes.len()
    );
}

#[test]
#[ignore = "needs ../shared/data: run with cargo test --release -- --ignored"]
fn every_mesh_clustered_scan_is_the_full_scan_in_the_bind_pose_and_a_bent_one() {
    use shadow_volume::volume::{Caps, Scan};
    let dir = data_dir();
    let meshes = loadable_meshes(&dir, 400_000);
    assert!(meshes.len() > 40, "only {} meshes loaded", meshes.len());
    let (mut a, mut b) = (VolumeBuilder::new(), VolumeBuilder::new());
    let (mut builds, mut decided) = (0usize, 0usize);
    for (path, mesh) in &meshes {
        let mut caster = Caster::new(mesh);
        let (lo, hi) = mesh.bounds().unwrap();
        let r = (hi - lo).length().max(1e-3);
        let bent: Vec<Vec3> = mesh
            .positions()
            .iter()
            .map(|p| {
                let t = (p.x - lo.x) / r; // in [0, 1]: no overflow
                *p + Vec3::new(0.0, 0.0, 0.3 * t * t * r)
            })
            .collect();
        let bent_ok = bent.iter().all(|p| p.is_finite());
        for pose in [None, Some(&bent).filter(|_| bent_ok)] {
            if let Some(p) = pose {
                caster.set_positions(p).unwrap();
            }
            for light in common::lights::ordinary(mesh) {
                for precision in [Precision::Fast, Precision::Exact] {
                    for scheme in [Scheme::Auto, Scheme::Robust] {
                        let o = VolumeOptions::DEFAULT
                            .with_precision(precision)
                            .with_scheme(scheme)
                            .with_caps(Caps::Both);
                        let x = a.build_buffers(&caster, light, &o.with_scan(Scan::Clusters));
                        let y = b.build_buffers(&caster, light, &o.with_scan(Scan::Full));
                        let at = format!(
                            "{}: {light:?} {o:?} bent {}",
                            path.display(),
                            pose.is_some()
                        );
                        assert_eq!(a.facing(), b.facing(), "{at}");
                        assert_eq!(a.silhouette(), b.silhouette(), "{at}");
                        assert_eq!(x, y, "{at}");
                        builds += 1;
                        decided += a
                            .cluster_states()
                            .iter()
                            .filter(|&&s| s != shadow_volume::volume::ClusterState::Mixed)
                            .count();
                    }
                }
            }
        }
    }
    eprintln!("{builds} builds identical; {decided} cluster decisions");
    assert!(decided > 0);
}
