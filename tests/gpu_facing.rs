//! The GPU's facing (the vertex shader's `f32` plane test, `Precision::Fast`)
//! against `Exact`: how often they disagree, and that the emulated GPU
//! volume is watertight where they do (one facing value per face, read by
//! every vertex that carries its plane).
//!
//! The shared-data half needs `../shared/data` next to the repository and
//! is `#[ignore]`d in a plain `cargo test` (run with `cargo test --release
//! --test gpu_facing -- --ignored --nocapture` for the table in
//! docs/accuracy.md).

mod common;

use std::path::Path;

use glam::Vec3;
use shadow_volume::volume::edge_mesh::{emulate, EdgeMesh, TriangleSet};
use shadow_volume::volume::{Part, Scan};
use shadow_volume::watertight::check_closed;
use shadow_volume::Facing;
use shadow_volume::{
    io::load, mesh::shapes, Caster, Light, Mesh, Precision, Scheme, VolumeBuilder, VolumeOptions,
};

/// The facing of every face of `caster` for `light` in `precision`.
fn facing(caster: &Caster, light: Light, precision: Precision) -> Vec<Facing> {
    let mut b = VolumeBuilder::new();
    b.classify_with(caster, light, precision, Scheme::Robust, Scan::Full);
    b.facing().to_vec()
}

/// Faces whose lit bit differs, and faces whose facing differs at all.
fn disagreements(caster: &Caster, light: Light) -> (usize, usize) {
    let (fast, exact) = (
        facing(caster, light, Precision::Fast),
        facing(caster, light, Precision::Exact),
    );
    let lit = fast
        .iter()
        .zip(&exact)
        .filter(|(a, b)| (**a == Facing::Lit) != (**b == Facing::Lit))
        .count();
    let any = fast.iter().zip(&exact).filter(|(a, b)| a != b).count();
    (lit, any)
}

/// The emulated GPU volume of `mesh` for `light` is watertight (skipping a
/// light exactly on a vertex, where no rasteriser has a direction).
fn gpu_watertight(mesh: &EdgeMesh, light: Light) -> bool {
    let e = emulate(mesh, light);
    if e.positions.iter().any(|p| p.iter().all(|&c| c == 0.0)) {
        return true;
    }
    let b = e.buffers();
    check_closed(&b.positions, &b.indices).is_watertight()
}

/// Lights within `offset` of the plane of a few faces, 3 edge lengths
/// away from the face along its plane.
fn lights_near_planes(caster: &Caster, offset: f32, count: usize) -> Vec<Light> {
    let adj = caster.adjacency();
    let pos = adj.positions();
    let planes = caster.planes().planes();
    let nf = adj.face_count();
    (0..count)
        .map(|k| k * nf / count.max(1))
        .filter(|&f| !caster.planes().is_degenerate(f))
        .filter_map(|f| {
            let [a, b, c] = adj.triangles()[f].map(|i| pos[i as usize]);
            let n = Vec3::from_slice(&planes[f][..3]).normalize_or_zero();
            Light::point((a + b + c) / 3.0 + (b - a) * 3.0 + n * offset).ok()
        })
        .collect()
}

#[test]
fn tilted_grid_lights_on_the_plane_disagree_and_stay_watertight() {
    // 100 × 100 quads (20,000 faces) tilted out of every axis plane
    let (u, v) = (Vec3::new(1.0, 0.37, 0.21), Vec3::new(-0.29, 1.0, 0.43));
    let origin = Vec3::new(3.1, -2.3, 1.7);
    let grid = shapes::grid(origin, u * 10.0, v * 10.0, 100, 100);
    let caster = Caster::new(&grid);
    let normal = u.cross(v).normalize();
    let centre = origin + u * 5.0 + v * 5.0;
    let closed = EdgeMesh::new(&caster, Scheme::Closed).unwrap();
    let robust = EdgeMesh::new(&caster, Scheme::Robust).unwrap();
    let mut total = 0;
    for e in [-1e-6f32, -3e-7, 0.0, 3e-7, 1e-6] {
        let light = Light::point(centre + normal * e + u * 7.0).unwrap();
        let (lit, any) = disagreements(&caster, light);
        total += any;
        eprintln!("offset {e:e}: fast/exact lit bit differs on {lit}, facing on {any} of 20000");
        for mesh in [&closed, &robust] {
            assert!(gpu_watertight(mesh, light), "offset {e}: {:?}", mesh.scheme);
            // and the GPU is the CPU's Fast volume, so Exact's boundary moves
            let options = VolumeOptions::DEFAULT
                .with_precision(Precision::Fast)
                .with_scheme(mesh.scheme);
            let cpu = VolumeBuilder::new()
                .build_buffers(&caster, light, &options)
                .unwrap();
            let parts = [Part::Sides, Part::LightCap, Part::DarkCap];
            assert_eq!(
                emulate(mesh, light).triangle_set(&parts),
                TriangleSet::from_buffers(&cpu, &parts, light)
            );
        }
    }
    assert!(
        total > 50,
        "the test must exercise disagreements (found {total})"
    );
}

/// The shared meshes of 10k–130k triangles: closed and open.
const SHARED: &[&str] = &[
    "rohan-sawhney__correspondence/data/kitten.obj",
    "rohan-sawhney__correspondence/data/dragon.obj",
    "rohan-sawhney__correspondence/data/bunny.obj",
    "libigl__libigl-tutorial-data/face.obj",
    "alecjacobson__common-3d-test-models/data/beast.obj",
    "alecjacobson__common-3d-test-models/data/ogre.obj",
];

fn shared(rel: &str) -> Mesh {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    assert!(
        dir.join("SOURCES.md").is_file(),
        "../shared/data/SOURCES.md not found: this test needs the shared mesh set next to the repository"
    );
    load::load_file(&dir.join(rel))
        .unwrap_or_else(|e| panic!("{rel}: {e}"))
        .mesh
}

#[test]
#[ignore = "needs ../shared/data: run with cargo test --release --test gpu_facing -- --ignored"]
fn shared_meshes_gpu_facing_against_exact() {
    println!("| mesh | faces | scheme | 5 ordinary lights: faces whose lit bit differs | lights within 1e-6 of a plane | of them with a disagreement | faces whose lit bit differs (sum) | faces whose facing differs (sum) | emulated GPU volumes checked: watertight |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for rel in SHARED {
        let m = shared(rel);
        let caster = Caster::new(&m);
        let mesh = EdgeMesh::new(&caster, Scheme::Auto).unwrap();
        let robust = EdgeMesh::new(&caster, Scheme::Robust).unwrap();
        let ordinary = common::lights::ordinary(&m);
        let near: Vec<Light> = [1e-6f32, 0.0]
            .iter()
            .flat_map(|&e| lights_near_planes(&caster, e, 8))
            .collect();
        let mut ordinary_lit = 0;
        let (mut near_lit, mut near_any) = (0, 0);
        let (mut checked, mut disagreeing) = (0, 0);
        for (k, &light) in ordinary.iter().chain(&near).enumerate() {
            let (lit, any) = disagreements(&caster, light);
            if k < ordinary.len() {
                ordinary_lit += lit;
            } else {
                near_lit += lit;
                near_any += any;
                disagreeing += usize::from(any > 0);
            }
            // every ordinary light, and every light where they disagree
            if k < ordinary.len() || any > 0 {
                assert!(gpu_watertight(&mesh, light), "{rel}: light {light:?}");
                checked += 1;
                if mesh.scheme != Scheme::Robust {
                    assert!(gpu_watertight(&robust, light), "{rel}: light {light:?}");
                    checked += 1;
                }
            }
        }
        println!(
            "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} of {} |",
            rel.rsplit('/').next().unwrap_or(rel),
            caster.adjacency().face_count(),
            mesh.scheme.name(),
            ordinary_lit,
            near.len(),
            disagreeing,
            near_lit,
            near_any,
            checked,
            checked
        );
    }
}
