//! The watertightness checker, defect by defect: every field of its report
//! and every kind of defect on the smallest input that has it, with the
//! indices it must name. Written from a mutation run (docs/mutation.md):
//! each test kills mutants of `src/watertight.rs` that the volume tests,
//! which only ever see closed volumes, let through.

use shadow_volume::watertight::{check_closed, Defect, WatertightReport};

/// A tetrahedron with outward faces.
const TET: [[f32; 4]; 4] = [
    [0.0, 0.0, 0.0, 1.0],
    [1.0, 0.0, 0.0, 1.0],
    [0.0, 1.0, 0.0, 1.0],
    [0.0, 0.0, 1.0, 1.0],
];
const TET_FACES: [u32; 12] = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];

#[test]
fn a_closed_surface_is_counted_exactly() {
    let r = check_closed(&TET, &TET_FACES);
    assert!(r.is_watertight(), "{r:?}");
    assert_eq!(r.triangles, 4);
    assert_eq!(r.directed_edges, 12);
    assert_eq!(r.shared_positions, 0);
    assert_eq!((r.defect_count, r.defects.len()), (0, 0));
    assert!(r.zero_area_triangles.is_empty());
}

#[test]
fn defects_are_all_counted_and_at_most_max_defects_stored() {
    // one defect: stored
    let r = check_closed(&TET, &TET_FACES[..9]);
    assert_eq!(r.triangles, 3);
    assert_eq!(r.defect_count, r.defects.len());
    assert!(r.defect_count > 0);
    // 1,500 loose triangles, each three unmatched edges (by index and by
    // position): far more than MAX_DEFECTS, all counted, MAX_DEFECTS kept
    let n = 1500u32;
    let positions: Vec<[f32; 4]> = (0..3 * n)
        .map(|i| [i as f32, (i % 3) as f32, (i % 7) as f32 * 0.5, 1.0])
        .collect();
    let indices: Vec<u32> = (0..3 * n).collect();
    let r = check_closed(&positions, &indices);
    assert_eq!(r.triangles, n as usize);
    assert_eq!(r.defects.len(), WatertightReport::MAX_DEFECTS);
    assert_eq!(r.defect_count, 2 * 3 * n as usize);
}

#[test]
fn a_partial_triangle_and_an_index_past_the_end_are_out_of_range() {
    let r = check_closed(&TET, &[0, 2, 1, 0, 1]);
    assert_eq!(r.triangles, 1);
    assert!(
        r.defects.contains(&Defect::IndexOutOfRange {
            triangle: 1,
            index: u32::MAX
        }),
        "{r:?}"
    );
    let r = check_closed(&TET, &[0, 2, 1, 0, 1, 4]);
    assert!(
        r.defects.contains(&Defect::IndexOutOfRange {
            triangle: 1,
            index: 4
        }),
        "{r:?}"
    );
}

#[test]
fn non_finite_negative_w_and_all_zero_vertices_are_invalid() {
    for (bad, what) in [
        ([f32::NAN, 0.0, 0.0, 1.0], "NaN"),
        ([f32::INFINITY, 0.0, 0.0, 1.0], "infinite"),
        ([0.0, 0.0, 1.0, -1.0], "w < 0"),
        ([0.0, 0.0, 0.0, 0.0], "all zero"),
    ] {
        let mut p = TET;
        p[3] = bad;
        let r = check_closed(&p, &TET_FACES);
        assert!(
            r.defects.contains(&Defect::InvalidVertex { vertex: 3 }),
            "{what}: {r:?}"
        );
        assert_eq!(
            r.defects
                .iter()
                .filter(|d| matches!(d, Defect::InvalidVertex { .. }))
                .count(),
            1,
            "{what}: only vertex 3"
        );
    }
    // a point at infinity (w = 0, not all zero) is valid
    let mut p = TET;
    p[3] = [0.0, 0.0, 1.0, 0.0];
    let r = check_closed(&p, &TET_FACES);
    assert!(
        !r.defects
            .iter()
            .any(|d| matches!(d, Defect::InvalidVertex { .. })),
        "{r:?}"
    );
}

#[test]
fn degenerate_and_zero_area_triangles_are_told_apart() {
    // a repeated index, and two finite vertices at one point: defects
    let mut p = TET.to_vec();
    p.push(TET[1]); // vertex 4 = vertex 1's position
    let r = check_closed(&p, &[0, 0, 1, 0, 1, 4]);
    assert!(
        r.defects
            .contains(&Defect::DegenerateTriangle { triangle: 0 }),
        "{r:?}"
    );
    assert!(
        r.defects
            .contains(&Defect::DegenerateTriangle { triangle: 1 }),
        "{r:?}"
    );
    assert_eq!(r.shared_positions, 1);
    // three distinct collinear points: zero area, listed, no defect of its own
    let line = [
        [0.0, 0.0, 0.0, 1.0],
        [1.0, 1.0, 1.0, 1.0],
        [2.0, 2.0, 2.0, 1.0],
    ];
    let r = check_closed(&line, &[0, 1, 2, 0, 2, 1]);
    assert_eq!(r.zero_area_triangles, [0, 1]);
    assert!(r.is_watertight(), "{r:?}");
    // two vertices at one point at infinity: rounding, zero area, no defect
    let inf = [
        [0.0, 0.0, 0.0, 1.0],
        [1.0, 0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0, 0.0],
    ];
    let r = check_closed(&inf, &[0, 1, 2, 0, 2, 1]);
    assert_eq!(r.zero_area_triangles, [0, 1]);
    assert!(
        !r.defects
            .iter()
            .any(|d| matches!(d, Defect::DegenerateTriangle { .. })),
        "{r:?}"
    );
}

#[test]
fn unmatched_edges_name_their_counts_and_first_triangle() {
    // the tetrahedron with its first face twice: 0→2, 2→1, 1→0 twice each
    let mut faces = TET_FACES.to_vec();
    faces.extend_from_slice(&TET_FACES[..3]);
    let r = check_closed(&TET, &faces);
    assert!(
        r.defects.contains(&Defect::UnmatchedEdge {
            from: 0,
            to: 2,
            forward: 2,
            backward: 1,
            triangle: 0
        }),
        "{r:?}"
    );
    assert_eq!(
        r.defects
            .iter()
            .filter(|d| matches!(d, Defect::UnmatchedEdge { .. }))
            .count(),
        6,
        "each of the three edges, both ways"
    );
    assert!(r.defects.contains(&Defect::UnmatchedEdge {
        from: 2,
        to: 0,
        forward: 1,
        backward: 2,
        triangle: 2
    }));
    // the same position under two indices: closed by position, not by index
    let mut p = TET.to_vec();
    p.push(TET[3]); // vertex 4 = vertex 3's position
    let split = [0, 2, 1, 0, 1, 3, 0, 4, 2, 1, 2, 3];
    let r = check_closed(&p, &split);
    assert!(r
        .defects
        .iter()
        .any(|d| matches!(d, Defect::UnmatchedEdge { .. })));
    assert!(
        !r.defects
            .iter()
            .any(|d| matches!(d, Defect::UnmatchedEdgeByPosition { .. })),
        "{r:?}"
    );
    // an edge missing by position too
    let r = check_closed(&TET, &TET_FACES[3..]);
    assert!(
        r.defects.contains(&Defect::UnmatchedEdgeByPosition {
            from: 1,
            to: 2,
            forward: 1,
            backward: 0,
            triangle: 2
        }),
        "{r:?}"
    );
}

#[test]
fn a_vertex_inside_an_open_edge_is_a_t_junction() {
    // two triangles over the edge 0 → 1 on one side, and on the other two
    // triangles meeting at its midpoint 3: a crack with a T-junction
    let p = [
        [0.0, 0.0, 0.0, 1.0],
        [2.0, 0.0, 0.0, 1.0],
        [1.0, 1.0, 0.0, 1.0],
        [1.0, 0.0, 0.0, 1.0],
        [1.0, -1.0, 0.0, 1.0],
    ];
    let r = check_closed(&p, &[0, 1, 2, 0, 4, 3, 3, 4, 1]);
    assert!(
        r.defects.contains(&Defect::TJunction {
            from: 0,
            to: 1,
            vertex: 3
        }),
        "{r:?}"
    );
    // its endpoints are no T-junction
    assert!(!r
        .defects
        .iter()
        .any(|d| matches!(d, Defect::TJunction { vertex: 0 | 1, .. })));
}

#[test]
fn every_way_a_triangle_degenerates_is_found_in_every_rotation() {
    let mut p = TET.to_vec();
    p.push(TET[1]); // vertex 4: vertex 1's finite position
    p.push([1.0, 0.0, 0.0, 0.0]); // 5 and 6: one point at infinity
    p.push([1.0, 0.0, 0.0, 0.0]);
    // repeated indices (a point at infinity, where only the index test
    // tells), then two finite vertices at one point, each in all three
    // places of the triangle
    let degenerate = [
        [5, 5, 2],
        [2, 5, 5],
        [5, 2, 5],
        [1, 4, 2],
        [2, 1, 4],
        [4, 2, 1],
    ];
    let flat: Vec<u32> = degenerate.iter().flatten().copied().collect();
    let r = check_closed(&p, &flat);
    for (t, tri) in degenerate.iter().enumerate() {
        assert!(
            r.defects
                .contains(&Defect::DegenerateTriangle { triangle: t }),
            "triangle {t} {tri:?}: {r:?}"
        );
    }
    // two vertices at one point at infinity, in all three places: zero
    // area (rounding), not degenerate
    let at_infinity = [[0, 5, 6], [6, 0, 5], [5, 6, 0]];
    let flat: Vec<u32> = at_infinity.iter().flatten().copied().collect();
    let r = check_closed(&p, &flat);
    assert_eq!(r.zero_area_triangles, [0, 1, 2], "{r:?}");
    assert!(!r
        .defects
        .iter()
        .any(|d| matches!(d, Defect::DegenerateTriangle { .. })));
    // a collinear triangle through an invalid vertex is that vertex's
    // defect, not a zero-area triangle
    let bad = [
        [0.0, 0.0, 0.0, 1.0],
        [1.0, 1.0, 1.0, 1.0],
        [-2.0, -2.0, -2.0, -1.0],
    ];
    for tri in [[0, 1, 2], [2, 0, 1], [1, 2, 0]] {
        let r = check_closed(&bad, &tri);
        assert!(r.zero_area_triangles.is_empty(), "{tri:?}: {r:?}");
        assert!(r.defects.contains(&Defect::InvalidVertex { vertex: 2 }));
    }
}

#[test]
fn zero_area_triangles_are_listed_up_to_max_defects() {
    // 1,500 closed pairs of collinear triangles
    let n = 1500u32;
    let positions: Vec<[f32; 4]> = (0..3 * n)
        .map(|i| {
            let (k, j) = ((i / 3) as f32, (i % 3) as f32);
            [k, j, j, 1.0]
        })
        .collect();
    let indices: Vec<u32> = (0..n)
        .flat_map(|k| [3 * k, 3 * k + 1, 3 * k + 2, 3 * k, 3 * k + 2, 3 * k + 1])
        .collect();
    let r = check_closed(&positions, &indices);
    assert!(
        r.is_watertight(),
        "{:?}",
        &r.defects[..r.defects.len().min(4)]
    );
    assert_eq!(r.zero_area_triangles.len(), WatertightReport::MAX_DEFECTS);
    assert_eq!(r.zero_area_triangles[..3], [0, 1, 2]);
}
