//! Topology report on procedural shapes with known answers, and its
//! invariance under relabelling (proptest).

// Property tests: they need the `proptest` feature, which the repository's
// self dev-dependency turns on (a published crate's `cargo test` skips this
// file; `cargo test --features proptest,test-hooks` runs it).
#![cfg(feature = "proptest")]

use glam::Vec3;
use proptest::prelude::*;
use shadow_volume::mesh::{weld_exact, weld_within};
use shadow_volume::{mesh::shapes, strategies, Adjacency, Mesh, MeshError, TopologyReport};

fn report(m: &Mesh) -> TopologyReport {
    TopologyReport::of(m)
}

fn tri_mesh(positions: &[Vec3], tris: &[[u32; 3]]) -> Mesh {
    Mesh::from_triangles(positions, tris).unwrap()
}

fn tetra(offset: Vec3) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let p = vec![offset, offset + Vec3::X, offset + Vec3::Y, offset + Vec3::Z];
    (p, vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
}

#[test]
fn cube_is_closed_with_euler_two() {
    let r = report(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    assert_eq!((r.vertices, r.edges, r.faces), (8, 18, 12));
    assert_eq!(r.euler_characteristic, 2);
    assert_eq!(r.components, 1);
    assert_eq!(r.boundary_loops, 0);
    assert!(r.closed);
}

#[test]
fn spheres_are_closed_genus_zero() {
    for m in [
        shapes::icosphere(Vec3::ZERO, 1.0, 3),
        shapes::uv_sphere(Vec3::ONE, 2.0, 17, 9),
    ] {
        let r = report(&m);
        assert!(r.closed, "{r:?}");
        assert_eq!(r.euler_characteristic, 2);
        assert_eq!(r.degenerate_faces, 0);
        assert_eq!(3 * r.faces, 2 * r.edges);
    }
}

#[test]
fn torus_has_euler_zero() {
    let r = report(&shapes::torus(Vec3::ZERO, 3.0, 1.0, 24, 12));
    assert!(r.closed);
    assert_eq!(r.euler_characteristic, 0);
    assert_eq!(r.vertices, 24 * 12);
}

#[test]
fn cube_without_one_face_has_one_boundary_loop() {
    let cube = shapes::cube(Vec3::ZERO, Vec3::ONE);
    let tris = &cube.triangles()[2..]; // drop both triangles of one side
    let r = report(&tri_mesh(cube.positions(), tris));
    assert_eq!(r.boundary_edges, 4);
    assert_eq!(r.boundary_loops, 1);
    assert_eq!(r.euler_characteristic, 1);
    assert!(!r.closed);
}

#[test]
fn two_tetrahedra_sharing_an_edge_make_a_nonmanifold_edge() {
    // Second tetrahedron rotated so that it shares edge (0, 1) only.
    let (mut p, mut t) = tetra(Vec3::ZERO);
    p.push(Vec3::new(0.0, -1.0, 0.0));
    p.push(Vec3::new(0.0, 0.0, -1.0));
    // faces of tetra (0, 1, 4, 5), outward
    t.extend_from_slice(&[[0, 1, 4], [0, 5, 1], [0, 4, 5], [1, 5, 4]]);
    let r = report(&tri_mesh(&p, &t));
    assert_eq!(r.nonmanifold_edges, 1);
    assert_eq!(r.boundary_edges, 0);
    assert_eq!(r.nonmanifold_vertices, 0);
    assert_eq!(r.components, 1);
    assert!(!r.closed);
}

#[test]
fn cubes_touching_at_a_vertex_make_a_nonmanifold_vertex() {
    let mut m = shapes::cube(Vec3::ZERO, Vec3::ONE);
    m.append(&shapes::cube(Vec3::ONE, Vec3::splat(2.0)))
        .unwrap();
    let r = report(&m);
    assert_eq!(r.nonmanifold_vertices, 1);
    assert_eq!(r.vertices, 15);
    assert_eq!(r.components, 2);
    assert_eq!(r.nonmanifold_edges, 0);
    assert_eq!(r.boundary_edges, 0);
    assert!(!r.closed);
}

#[test]
fn one_flipped_face_gives_three_orientation_conflicts() {
    let cube = shapes::cube(Vec3::ZERO, Vec3::ONE);
    let mut tris = cube.triangles().to_vec();
    tris[5].swap(1, 2);
    let r = report(&tri_mesh(cube.positions(), &tris));
    assert_eq!(r.orientation_conflicts, 3);
    assert_eq!(r.boundary_edges, 0);
    assert!(!r.closed);
}

#[test]
fn degenerate_faces_are_counted_and_excluded() {
    let mut p = shapes::cube(Vec3::ZERO, Vec3::ONE).positions().to_vec();
    let mut t = shapes::cube(Vec3::ZERO, Vec3::ONE).triangles().to_vec();
    p.push(Vec3::new(0.5, 0.0, 0.0)); // on edge 0-1: collinear sliver
    t.push([0, 1, 8]);
    t.push([2, 2, 3]); // repeated vertex
    p.push(Vec3::new(0.0, 0.0, 0.0)); // a duplicate of vertex 0 (welds)
    t.push([9, 0, 5]); // repeated *welded* vertex
    let r = report(&tri_mesh(&p, &t));
    assert_eq!(r.faces, 15);
    assert_eq!(r.degenerate_faces, 3);
    assert_eq!(r.vertices, 8, "degenerate-only vertices are not counted");
    assert!(r.closed);
    assert_eq!(r.euler_characteristic, 2);
}

#[test]
fn nearly_collinear_face_is_not_degenerate() {
    let p = [
        Vec3::ZERO,
        Vec3::new(1.0, 1.0, 1.0),
        Vec3::new(2.0, 2.0, 2.0 + 2.4e-7),
    ];
    let r = report(&tri_mesh(&p, &[[0, 1, 2]]));
    assert_eq!(r.degenerate_faces, 0);
    let q = [
        Vec3::ZERO,
        Vec3::new(1.0, 1.0, 1.0),
        Vec3::new(2.0, 2.0, 2.0),
    ];
    assert_eq!(report(&tri_mesh(&q, &[[0, 1, 2]])).degenerate_faces, 1);
}

#[test]
fn soup_welds_back_to_the_original_topology() {
    let torus = shapes::torus(Vec3::ZERO, 2.0, 0.5, 20, 10);
    let soup = shapes::explode(&torus);
    let soup_report = TopologyReport::from_adjacency(&Adjacency::with_weld(
        &soup,
        weld_exact(&[]), // an empty weld leaves every face without vertices
    ));
    assert_eq!(soup_report.degenerate_faces, soup.triangles().len());
    assert_eq!(report(&soup), report(&torus));
}

#[test]
fn tolerance_weld_closes_a_cracked_cube() {
    let cube = shapes::cube(Vec3::ZERO, Vec3::ONE);
    let mut soup = shapes::explode(&cube).into_parts();
    for p in soup.0.iter_mut().step_by(3) {
        *p += Vec3::splat(1e-5);
    }
    let soup = Mesh::new(soup.0, soup.1).unwrap();
    assert!(!report(&soup).closed);
    let w = weld_within(soup.positions(), 1e-4).unwrap();
    let r = TopologyReport::from_adjacency(&Adjacency::with_weld(&soup, w));
    assert!(r.closed, "{r:?}");
    assert_eq!(r.vertices, 8);
}

#[test]
fn empty_mesh_reports_zero() {
    let r = report(&Mesh::default());
    assert!(r.closed);
    assert!(r
        .entries()
        .iter()
        .all(|(name, v)| { *name == "closed" || v.to_string() == "0" }));
}

/// Shuffle faces, rotate each triangle's corners, renumber the vertices.
fn relabel(m: &Mesh, seed: u64) -> Mesh {
    let mut rng = seed | 1;
    let mut next = move || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng
    };
    let n = m.positions().len();
    let mut perm: Vec<u32> = (0..n as u32).collect();
    for i in (1..n).rev() {
        perm.swap(i, (next() % (i as u64 + 1)) as usize);
    }
    let mut positions = vec![Vec3::ZERO; n];
    for (old, &new) in perm.iter().enumerate() {
        positions[new as usize] = m.positions()[old];
    }
    let mut tris: Vec<[u32; 3]> = m
        .triangles()
        .iter()
        .map(|t| {
            let r = (next() % 3) as usize;
            let t = [t[r], t[(r + 1) % 3], t[(r + 2) % 3]];
            [
                perm[t[0] as usize],
                perm[t[1] as usize],
                perm[t[2] as usize],
            ]
        })
        .collect();
    for i in (1..tris.len()).rev() {
        tris.swap(i, (next() % (i as u64 + 1)) as usize);
    }
    Mesh::new(positions, tris).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn report_is_invariant_under_relabelling(m in strategies::any_shape(), seed in any::<u64>()) {
        prop_assert_eq!(report(&relabel(&m, seed)), report(&m));
    }

    #[test]
    fn exploding_and_welding_restores_the_report(m in strategies::any_shape()) {
        let soup = shapes::explode(&m);
        let welded = weld_exact(soup.positions()).mesh(&soup);
        prop_assert_eq!(report(&welded), report(&m));
        // Welding is idempotent.
        prop_assert_eq!(weld_exact(welded.positions()).positions.len(), welded.positions().len());
    }

    #[test]
    fn euler_and_edge_counts_are_consistent(m in strategies::any_shape()) {
        let r = report(&m);
        let good = (r.faces - r.degenerate_faces - r.duplicate_faces) as i64;
        prop_assert_eq!(r.euler_characteristic, r.vertices as i64 - r.edges as i64 + good);
        prop_assert!(r.boundary_edges + r.nonmanifold_edges <= r.edges);
        prop_assert!(r.boundary_loops <= r.boundary_edges);
        prop_assert!(r.components <= r.faces - r.degenerate_faces - r.duplicate_faces);
        prop_assert!(r.inverted_components + r.flat_components <= r.components);
    }

    #[test]
    fn out_of_range_indices_are_errors(
        nv in 0usize..20,
        idx in prop::collection::vec(any::<u32>(), 0..40),
    ) {
        let pos = vec![[0.0f32; 3]; nv];
        let res = Mesh::from_slices(&pos, &idx);
        if idx.len() % 3 != 0 {
            prop_assert_eq!(res, Err(MeshError::IndexCountNotMultipleOfThree { len: idx.len() }));
        } else if let Some(k) = idx.iter().position(|&i| i as usize >= nv) {
            let is_expected = matches!(
                res,
                Err(MeshError::IndexOutOfRange { triangle, corner, index, vertex_count })
                    if triangle == k / 3 && corner == k % 3 && index == idx[k] && vertex_count == nv
            );
            prop_assert!(is_expected);
        } else {
            let m = res.unwrap();
            // valid input: every stage runs
            let _ = report(&m);
        }
    }

    #[test]
    fn tolerance_weld_is_order_independent(m in strategies::lattice_mesh(2..40, 0..60, Vec3::ZERO), seed in any::<u64>(), d in 0.0f32..1.2) {
        let r1 = TopologyReport::from_adjacency(&Adjacency::with_weld(&m, weld_within(m.positions(), d).unwrap()));
        let m2 = relabel(&m, seed);
        let r2 = TopologyReport::from_adjacency(&Adjacency::with_weld(&m2, weld_within(m2.positions(), d).unwrap()));
        prop_assert_eq!(r1, r2);
    }

    /// The half-edge walk that decides vertex manifoldness on
    /// edge-manifold meshes gives the corner union-find's report and
    /// components, on closed shapes, open grids, clustered and lattice
    /// soups, each optionally with a point-reflected copy touching it at
    /// its first vertex (a non-manifold vertex between closed shapes).
    #[test]
    fn vertex_walk_matches_the_corner_union_find(
        mesh in prop_oneof![
            strategies::closed_mesh(),
            strategies::any_shape(),
            strategies::clustered_mesh(),
            strategies::lattice_mesh(4..30, 1..80, Vec3::ZERO),
        ],
        touch in any::<bool>(),
    ) {
        let mut mesh = mesh;
        if touch {
            // 2·p0 − p0 = p0 exactly: the copy meets the mesh at p0
            let p0 = mesh.positions().first().copied().unwrap_or(Vec3::ZERO);
            let flipped: Vec<Vec3> = mesh.positions().iter().map(|p| 2.0 * p0 - *p).collect();
            let copy = Mesh::from_triangles(&flipped, mesh.triangles()).unwrap();
            mesh.append(&copy).unwrap();
        }
        let adj = Adjacency::new(&mesh);
        let general = TopologyReport::by_union_find(&adj);
        prop_assert_eq!(TopologyReport::from_adjacency(&adj), general.0);
        prop_assert_eq!(TopologyReport::components(&adj), general.1);
    }
}

/// Adjacency built the slow, obvious way: every half-edge of a kept face
/// as `(smaller endpoint, larger endpoint, id)`, sorted and grouped.
fn naive_adjacency(positions: &[Vec3], tris: &[[u32; 3]]) -> NaiveAdjacency {
    let nv = positions.len();
    let mut excluded: Vec<bool> = tris
        .iter()
        .map(|t| {
            t.iter().any(|&i| i as usize >= nv)
                || t[0] == t[1]
                || t[1] == t[2]
                || t[2] == t[0]
                || shadow_volume::predicates::is_zero_area(
                    positions[t[0] as usize],
                    positions[t[1] as usize],
                    positions[t[2] as usize],
                )
        })
        .collect();
    // the first of faces with the same vertices in the same cyclic order
    let mut duplicate = vec![false; tris.len()];
    let mut seen = std::collections::HashSet::new();
    for (f, t) in tris.iter().enumerate() {
        if excluded[f] {
            continue;
        }
        let m = (0..3).min_by_key(|&i| t[i]).unwrap();
        if !seen.insert([t[m], t[(m + 1) % 3], t[(m + 2) % 3]]) {
            duplicate[f] = true;
            excluded[f] = true;
        }
    }
    let mut halves: Vec<(u32, u32, u32)> = Vec::new();
    for (f, t) in tris.iter().enumerate() {
        if !excluded[f] {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                halves.push((a.min(b), a.max(b), (3 * f + k) as u32));
            }
        }
    }
    halves.sort_unstable();
    let nh = 3 * tris.len();
    let mut out = NaiveAdjacency {
        excluded,
        duplicate,
        edges: Vec::new(),
        fan_offsets: vec![0],
        fan: Vec::new(),
        twin: vec![u32::MAX; nh],
        edge_of: vec![u32::MAX; nh],
    };
    for group in halves.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
        let id = out.edges.len() as u32;
        out.edges.push([group[0].0, group[0].1]);
        for h in group {
            out.fan.push(h.2);
            out.edge_of[h.2 as usize] = id;
        }
        if group.len() == 2 {
            out.twin[group[0].2 as usize] = group[1].2;
            out.twin[group[1].2 as usize] = group[0].2;
        }
        out.fan_offsets.push(out.fan.len() as u32);
    }
    out
}

#[derive(Debug, PartialEq)]
struct NaiveAdjacency {
    excluded: Vec<bool>,
    duplicate: Vec<bool>,
    edges: Vec<[u32; 2]>,
    fan_offsets: Vec<u32>,
    fan: Vec<u32>,
    twin: Vec<u32>,
    edge_of: Vec<u32>,
}

fn arrays_of(adj: &Adjacency) -> NaiveAdjacency {
    let nh = 3 * adj.face_count() as u32;
    NaiveAdjacency {
        excluded: adj.degenerate_flags().to_vec(),
        duplicate: (0..adj.face_count()).map(|f| adj.is_duplicate(f)).collect(),
        edges: adj.edges().to_vec(),
        fan_offsets: adj.fan_offsets().to_vec(),
        fan: adj.fan().to_vec(),
        twin: (0..nh).map(|h| adj.twin(h)).collect(),
        edge_of: adj.half_edge_edges().to_vec(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// The counting-sort construction, in one part or cut into vertex
    /// ranges (as with `parallel` on large meshes), gives exactly the
    /// obvious sort-and-group construction: on lattice soups (degenerate,
    /// repeated and flipped faces, non-manifold edges), clustered meshes
    /// and closed shapes, with some vertex ids beyond the weld.
    #[test]
    fn adjacency_in_any_number_of_parts_is_the_obvious_one(
        mesh in prop_oneof![
            strategies::lattice_mesh(3..40, 1..120, Vec3::ZERO),
            strategies::clustered_mesh(),
            strategies::closed_mesh(),
        ],
        parts in 1usize..12,
        beyond in 0usize..3,
    ) {
        let weld = weld_exact(mesh.positions());
        let mut tris = weld.apply(mesh.triangles());
        let nv = weld.positions.len() as u32;
        for k in 0..beyond {
            tris.push([0, nv + k as u32, 1]);
        }
        let want = naive_adjacency(&weld.positions, &tris);
        let one = Adjacency::from_welded_in_parts(weld.clone(), tris.clone(), 1);
        prop_assert_eq!(&arrays_of(&one), &want);
        let many = Adjacency::from_welded_in_parts(weld, tris, parts);
        prop_assert_eq!(&arrays_of(&many), &want);
    }
}
