//! Repair as a property: punch holes in random closed meshes — the star of
//! one vertex, or of two far apart — and the repaired mesh is closed and
//! outward, every hole filled, and it casts the original's shadow away
//! from the holes.

#![cfg(all(feature = "repair", feature = "proptest"))]

use glam::{Vec3, Vec4};
use proptest::prelude::*;
use shadow_volume::repair::{repair, RepairOptions};
use shadow_volume::watertight::{check_closed, segment_hits};
use shadow_volume::{
    strategies, Caster, Light, Mesh, TopologyReport, VolumeBuilder, VolumeOptions,
};

/// The faces around vertex `v` (its star) and the vertices they use.
fn star(mesh: &Mesh, v: u32) -> (Vec<usize>, Vec<u32>) {
    let faces: Vec<usize> = (0..mesh.triangles().len())
        .filter(|&f| mesh.triangles()[f].contains(&v))
        .collect();
    let mut verts: Vec<u32> = faces.iter().flat_map(|&f| mesh.triangles()[f]).collect();
    verts.sort_unstable();
    verts.dedup();
    (faces, verts)
}

/// `mesh` without the stars of `centres`: one simple hole per star.
fn punch(mesh: &Mesh, centres: &[u32]) -> Mesh {
    let gone: Vec<usize> = centres.iter().flat_map(|&v| star(mesh, v).0).collect();
    let kept: Vec<[u32; 3]> = (0..mesh.triangles().len())
        .filter(|f| !gone.contains(f))
        .map(|f| mesh.triangles()[f])
        .collect();
    Mesh::from_triangles(mesh.positions(), &kept).expect("a valid mesh")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn punched_holes_repair_to_a_closed_outward_mesh_with_the_same_shadow(
        mesh in strategies::closed_mesh(),
        first in any::<prop::sample::Index>(),
        dir in (-1.0f32..1.0, -1.0f32..1.0, 0.2f32..1.0),
        probes in prop::collection::vec((-1.0f32..1.0, -1.0f32..1.0), 48),
    ) {
        let report = TopologyReport::of(&mesh);
        prop_assume!(report.closed_outward());
        let n = mesh.positions().len();
        let a = first.index(n) as u32;
        // the vertex farthest from the first, if its star touches none of
        // the first's vertices: two separate simple holes
        let pa = mesh.positions()[a as usize];
        let b = (0..n as u32)
            .max_by(|&i, &j| {
                let (di, dj) = (mesh.positions()[i as usize].distance(pa), mesh.positions()[j as usize].distance(pa));
                di.total_cmp(&dj)
            })
            .expect("vertices");
        let (_, va) = star(&mesh, a);
        let (_, vb) = star(&mesh, b);
        let centres: Vec<u32> = if vb.iter().any(|v| va.contains(v)) { vec![a] } else { vec![a, b] };
        let holey = punch(&mesh, &centres);
        // a coarse mesh whose stars are not disks (a 3-segment torus) has no
        // simple hole to punch
        let before = TopologyReport::of(&holey);
        prop_assume!(before.nonmanifold_edges == 0 && before.nonmanifold_vertices == 0);
        prop_assert_eq!(before.boundary_loops, centres.len(), "{:?}", before);

        let (fixed, r) = repair(&holey, &RepairOptions::DEFAULT).expect("repairs");
        prop_assert_eq!(r.holes_filled + r.holes_left_open, centres.len(), "{:?}", r);
        // never a non-manifold edge: a hole whose patch would need a chord
        // that is already an edge (a coarse mesh) is left open instead
        prop_assert_eq!(r.topology.nonmanifold_edges, 0, "{:?}", r.topology);
        if r.holes_left_open > 0 {
            let small = mesh.triangles().len() <= 48;
            prop_assert!(small, "a hole left open in a mesh of {} faces: {:?}", mesh.triangles().len(), r);
            return Ok(());
        }
        prop_assert!(r.topology.closed_outward(), "{:?}", r.topology);

        // its volume verifies, and its shadow is the original's wherever
        // the segment to the light stays clear of the holes
        let (lo, hi) = mesh.bounds().expect("triangles");
        let (c, radius) = ((lo + hi) * 0.5, (hi - lo).length() * 0.5);
        let d = Vec3::new(dir.0, dir.1, dir.2).normalize();
        let light = Light::point(c + d * 3.0 * radius).expect("a light");
        let v = VolumeBuilder::new()
            .build_buffers(&Caster::new(&fixed), light, &VolumeOptions::DEFAULT)
            .expect("a volume");
        prop_assert!(check_closed(&v.positions, &v.indices).is_watertight());
        let holes: Vec<(Vec3, f32)> = centres
            .iter()
            .map(|&h| {
                let p = mesh.positions()[h as usize];
                let (_, around) = star(&mesh, h);
                let reach = around.iter().map(|&q| mesh.positions()[q as usize].distance(p)).fold(0.0, f32::max);
                (p, 1.05 * reach)
            })
            .collect();
        let l: Vec4 = light.homogeneous();
        let (u, w) = (d.any_orthonormal_vector(), d.cross(d.any_orthonormal_vector()));
        let mut compared = 0;
        for (x, y) in probes {
            let p = c - d * 2.0 * radius + (u * x + w * y) * 1.2 * radius;
            let seg = l.truncate() - p;
            let clear = holes.iter().all(|&(h, reach)| {
                let t = ((h - p).dot(seg) / seg.length_squared()).clamp(0.0, 1.0);
                (p + seg * t).distance(h) > reach
            });
            if !clear {
                continue;
            }
            if let (Some(was), Some(now)) = (segment_hits(&mesh, p, l), segment_hits(&fixed, p, l)) {
                prop_assert_eq!(was, now, "probe {} against light {:?}", p, light);
                compared += 1;
            }
        }
        // (holes as large as half the mesh may leave no segment clear)
        let large = holes.iter().any(|h| h.1 > 0.5 * radius);
        prop_assert!(compared > 0 || large, "no probe compared");
    }
}
