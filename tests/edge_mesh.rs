//! The static edge-quad mesh (`volume::edge_mesh`): the CPU emulation of
//! its vertex shader equals the CPU builder's `Fast` volume of the same
//! scheme — sides and light cap exactly (normalised), the dark cap exactly
//! or, for the closed scheme's unlit-faces cap, up to a closed cycle — and
//! the extruded mesh is watertight, for random closed, open and
//! non-manifold meshes, lights (on face planes and vertices too) and poses.

// Property tests: they need the `proptest` feature, which the repository's
// self dev-dependency turns on (a published crate's `cargo test` skips this
// file; `cargo test --features proptest,test-hooks` runs it).
#![cfg(feature = "proptest")]

use glam::Vec3;
use proptest::prelude::*;
use shadow_volume::mesh::position_key;
use shadow_volume::volume::edge_mesh::{emulate, EdgeMesh, TriangleSet};
use shadow_volume::volume::{Part, Scan, VolumeBuffers};
use shadow_volume::watertight::check_closed;
use shadow_volume::{
    mesh::shapes, strategies, Caster, Light, Mesh, Precision, Scheme, VolumeBuilder, VolumeOptions,
};

const ALL: [Part; 3] = [Part::Sides, Part::LightCap, Part::DarkCap];
const FRONT: [Part; 2] = [Part::Sides, Part::LightCap];

/// The CPU `Fast` build of `scheme` (full scan), or `None` where it cannot
/// be built (a point light on a used vertex, an overflowing extrusion).
fn cpu(caster: &Caster, light: Light, scheme: Scheme, scan: Scan) -> Option<VolumeBuffers> {
    let options = VolumeOptions::DEFAULT
        .with_precision(Precision::Fast)
        .with_scheme(scheme)
        .with_scan(scan);
    VolumeBuilder::new()
        .build_buffers(caster, light, &options)
        .ok()
        .map(|v| v.buffers)
}

/// The dark-cap check of the closed scheme without a far cap: the CPU's
/// dark cap (lit faces projected, reversed) plus the GPU's reversed (unlit
/// faces projected, reversed) is the whole mesh projected, reversed — a
/// closed surface, every directed edge cancelled (vertices welded by
/// position first, as the checker pairs by index and by position).
fn dark_caps_cancel(cpu: &VolumeBuffers, gpu: &VolumeBuffers) -> bool {
    let mut ids = std::collections::HashMap::new();
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    let mut add = |p: [f32; 4]| {
        *ids.entry(position_key(p)).or_insert_with(|| {
            positions.push(p);
            positions.len() as u32 - 1
        })
    };
    let dark =
        |b: &VolumeBuffers| b.indices[b.dark_cap.start as usize..b.dark_cap.end as usize].to_vec();
    for t in dark(cpu).chunks_exact(3) {
        let t = [t[0], t[1], t[2]].map(|i| add(cpu.positions[i as usize]));
        indices.extend_from_slice(&t);
    }
    for t in dark(gpu).chunks_exact(3) {
        let t = [t[0], t[2], t[1]].map(|i| add(gpu.positions[i as usize]));
        indices.extend_from_slice(&t);
    }
    let r = check_closed(&positions, &indices);
    r.is_watertight()
}

/// Whether the shader output has a vertex no rasteriser can use: the point
/// light exactly on a vertex (`(0, 0, 0, 0)`) or an extrusion overflowing
/// `f32` — the CPU builder's `LightAtVertex` and `NonFiniteExtrusion`,
/// which it reports only for the vertices its volume uses.
fn unusable(positions: &[[f32; 4]]) -> bool {
    positions
        .iter()
        .any(|p| p.iter().all(|&c| c == 0.0) || !p.iter().all(|c| c.is_finite()))
}

/// Every property for one caster, light and scheme.
fn check(caster: &Caster, light: Light, scheme: Scheme) -> Result<(), TestCaseError> {
    let mesh = EdgeMesh::new(caster, scheme).map_err(|e| TestCaseError::fail(e.to_string()))?;
    prop_assert_eq!(mesh.scheme, caster.resolve(scheme));
    let faces = caster.adjacency().face_count();
    if caster.report().closed && mesh.scheme == Scheme::Closed {
        prop_assert!(mesh.triangle_count() <= 4 * faces);
        prop_assert_eq!(mesh.side_quads, caster.adjacency().edge_count());
        prop_assert_eq!(mesh.far_cap_triangles(), 0);
    }
    let Some(reference) = cpu(caster, light, mesh.scheme, Scan::Full) else {
        return Ok(());
    };
    // the default (clustered) scan gives the same buffers
    let clustered = cpu(caster, light, mesh.scheme, Scan::Clusters);
    prop_assert_eq!(clustered.as_ref(), Some(&reference));
    let emulation = emulate(&mesh, light);
    if unusable(&emulation.positions) {
        let l = light.homogeneous().truncate();
        prop_assert!(
            light.is_point()
                && caster
                    .adjacency()
                    .positions()
                    .iter()
                    .any(|p| *p == l || !(*p - l).is_finite())
        );
        return Ok(());
    }
    let gpu = emulation.buffers();
    let report = check_closed(&gpu.positions, &gpu.indices);
    prop_assert!(
        report.is_watertight(),
        "emulated volume not watertight: {:?}",
        &report.defects[..report.defects.len().min(4)]
    );
    let front = emulation.triangle_set(&FRONT);
    let expected = TriangleSet::from_buffers(&reference, &FRONT, light);
    prop_assert!(
        front == expected,
        "sides + light cap differ: GPU − CPU = {:?}",
        front
            .difference(&expected)
            .polygons()
            .take(4)
            .collect::<Vec<_>>()
    );
    // the buffers are laid out as the CPU builder lays them out: each cap
    // part, and the reversed run at the light cap's end, holds the same
    // triangles
    prop_assert_eq!(
        range_set(&gpu, &gpu.light_cap),
        range_set(&reference, &reference.light_cap),
        "light caps differ"
    );
    prop_assert_eq!(
        range_set(&gpu, &gpu.reversed_light_cap),
        range_set(&reference, &reference.reversed_light_cap),
        "reversed light-cap runs differ"
    );
    prop_assert_eq!(gpu.reversed_light_cap.end, gpu.light_cap.end);
    if mesh.scheme == Scheme::Robust || mesh.far_cap_triangles() > 0 {
        prop_assert_eq!(
            emulation.triangle_set(&ALL),
            TriangleSet::from_buffers(&reference, &ALL, light)
        );
        prop_assert_eq!(
            range_set(&gpu, &gpu.dark_cap),
            range_set(&reference, &reference.dark_cap),
            "dark caps differ"
        );
    } else {
        prop_assert!(
            dark_caps_cancel(&reference, &gpu),
            "dark caps do not cancel"
        );
    }
    Ok(())
}

/// The triangles of the index range `r` of `b`, as a canonical set.
fn range_set(b: &VolumeBuffers, r: &std::ops::Range<u32>) -> TriangleSet {
    let mut set = TriangleSet::new();
    set.add_triangles(
        &b.positions,
        &b.indices[r.start as usize..r.end as usize],
        false,
    );
    set
}

/// [`check`] under both schemes.
fn check_both(caster: &Caster, light: Light) -> Result<(), TestCaseError> {
    check(caster, light, Scheme::Closed)?;
    check(caster, light, Scheme::Robust)
}

/// Lights on the mesh: at a vertex, at an edge's midpoint, at a face's
/// centroid (on or within rounding of its plane), and directional lights
/// along the axes and lattice diagonals (parallel to many face planes).
fn lights_on(mesh: &Mesh, pick: usize) -> Vec<Light> {
    let p = mesh.positions();
    let mut out = Vec::new();
    if let Some(t) = mesh.triangles().get(pick % mesh.triangles().len().max(1)) {
        let [a, b, c] = t.map(|i| p[i as usize]);
        for at in [a, (a + b) * 0.5, (a + b + c) / 3.0] {
            out.extend(Light::point(at));
        }
    }
    for d in [
        Vec3::X,
        Vec3::Y,
        Vec3::Z,
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(0.0, -1.0, 2.0),
    ] {
        out.extend(Light::directional(d));
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn closed_meshes_emulate_to_the_cpu_volume(m in strategies::closed_mesh(), l in strategies::light()) {
        check_both(&Caster::new(&m), l)?;
    }

    #[test]
    fn open_and_nonmanifold_soups_emulate_to_the_cpu_volume(
        m in strategies::lattice_mesh(3..24, 1..40, Vec3::new(-1.5, -1.5, 0.0)),
        l in strategies::light(),
        pick in any::<usize>(),
    ) {
        let caster = Caster::new(&m);
        check_both(&caster, l)?;
        for l in lights_on(&m, pick) {
            check_both(&caster, l)?;
        }
    }

    #[test]
    fn any_shape_emulates_to_the_cpu_volume(m in strategies::any_shape(), l in strategies::light(), pick in any::<usize>()) {
        let caster = Caster::new(&m);
        check_both(&caster, l)?;
        for l in lights_on(&m, pick) {
            check_both(&caster, l)?;
        }
    }

    #[test]
    fn refits_emulate_to_the_cpu_volume_of_the_pose(
        (m, pose) in strategies::any_shape().prop_flat_map(|m| {
            let pose = strategies::pose(&m, 0.2);
            (Just(m), pose)
        }),
        l in strategies::light(),
    ) {
        let mut caster = Caster::new(&m);
        let mut closed = EdgeMesh::new(&caster, Scheme::Closed).unwrap();
        let mut robust = EdgeMesh::new(&caster, Scheme::Robust).unwrap();
        caster.set_positions(&pose).unwrap();
        closed.refit(&caster);
        robust.try_refit(&caster).unwrap();
        prop_assert_eq!(&closed, &EdgeMesh::new(&caster, Scheme::Closed).unwrap());
        prop_assert_eq!(&robust, &EdgeMesh::new(&caster, Scheme::Robust).unwrap());
        check_both(&caster, l)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn large_clustered_meshes_emulate_to_the_cpu_volume(m in strategies::clustered_mesh(), l in strategies::light()) {
        check_both(&Caster::new(&m), l)?;
    }
}

#[test]
fn closed_mesh_sizes_are_the_euler_estimate() {
    for m in [
        shapes::torus(Vec3::ZERO, 2.0, 0.5, 24, 12),
        shapes::icosphere(Vec3::ZERO, 1.0, 2),
        shapes::cube(Vec3::ZERO, Vec3::ONE),
    ] {
        let caster = Caster::new(&m);
        let (f, e) = (
            caster.adjacency().face_count(),
            caster.adjacency().edge_count(),
        );
        assert_eq!(2 * e, 3 * f);
        let closed = EdgeMesh::new(&caster, Scheme::Closed).unwrap();
        assert_eq!(
            (closed.vertex_count(), closed.triangle_count()),
            (3 * f, 4 * f)
        );
        assert_eq!(closed.side_quads, e);
        assert_eq!(closed.caps.len(), 3 * f);
        assert!(closed.reversed_caps.is_empty());
        let robust = EdgeMesh::new(&caster, Scheme::Robust).unwrap();
        assert_eq!(
            (robust.vertex_count(), robust.triangle_count()),
            (6 * f, 8 * f)
        );
        assert_eq!(robust.side_quads, 2 * e);
        assert_eq!(robust.reversed_caps.len(), 3 * f);
    }
}

#[test]
fn open_grid_gets_one_face_quads_and_a_far_cap() {
    // 2 × 2 quads: 8 faces, 16 edges of which 8 on the boundary
    let caster = Caster::new(&shapes::grid(Vec3::ZERO, Vec3::X, Vec3::Y, 2, 2));
    let closed = EdgeMesh::new(&caster, Scheme::Closed).unwrap();
    assert_eq!(closed.side_quads, 16);
    assert_eq!(closed.far_cap_triangles(), 8);
    // 24 face copies + 9 always-extruded vertices
    assert_eq!(closed.vertex_count(), 24 + 9);
    let robust = EdgeMesh::new(&caster, Scheme::Robust).unwrap();
    assert_eq!(robust.side_quads, 32);
    assert_eq!(robust.vertex_count(), 48 + 8); // boundary vertices only
    for light in [
        Light::point(Vec3::new(0.5, 0.7, 2.0)).unwrap(),
        Light::point(Vec3::new(0.5, 0.7, -2.0)).unwrap(),
        Light::directional(Vec3::new(0.2, 0.1, 1.0)).unwrap(),
    ] {
        check_both(&caster, light).unwrap();
    }
}

#[test]
fn a_three_way_edge_is_covered() {
    // three triangles on the edge (0, 1): two one way, one the other
    let m = Mesh::from_slices(
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 1.0, 0.0],
            [0.5, -1.0, 0.0],
            [0.5, 0.0, 1.0],
        ],
        &[0, 1, 2, 1, 0, 3, 0, 1, 4],
    )
    .unwrap();
    let caster = Caster::new(&m);
    assert!(caster.report().nonmanifold_edges > 0);
    for light in [
        Light::point(Vec3::new(0.3, 0.2, 3.0)).unwrap(),
        Light::point(Vec3::new(0.3, -2.0, 0.5)).unwrap(),
        Light::directional(Vec3::new(0.0, 1.0, 1.0)).unwrap(),
    ] {
        check_both(&caster, light).unwrap();
    }
}

#[test]
fn light_on_a_face_plane_of_a_tilted_grid() {
    // the classic f32 trap: a light 1e-6 off a tilted plane
    let o = Vec3::new(0.1, -0.3, 0.2);
    let (du, dv) = (Vec3::new(0.1, 0.0, 0.037), Vec3::new(0.0, 0.1, 0.021));
    let grid = shapes::grid(o, du, dv, 30, 30);
    let caster = Caster::new(&grid);
    let n = du.cross(dv).normalize();
    for e in [-1e-6f32, 0.0, 1e-6] {
        let at = o + du * 7.3 + dv * 11.1 + n * e;
        check_both(&caster, Light::point(at).unwrap()).unwrap();
    }
}

#[test]
fn z_pass_draws_only_the_sides() {
    let caster = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 16, 8));
    let mesh = EdgeMesh::new(&caster, Scheme::Closed).unwrap();
    let light = Light::point(Vec3::new(1.0, 2.0, 6.0)).unwrap();
    let sides = emulate(&mesh, light).triangle_set(&[Part::Sides]);
    let cpu = cpu(&caster, light, Scheme::Closed, Scan::Full).unwrap();
    assert_eq!(
        sides,
        TriangleSet::from_buffers(&cpu, &[Part::Sides], light)
    );
    assert!(!sides.is_empty());
    assert_eq!(mesh.sides.len(), 6 * mesh.side_quads);
}
