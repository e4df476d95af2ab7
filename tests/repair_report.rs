//! Every count `repair` reports, on the smallest mesh that has it: what a
//! mutation run found unchecked (docs/mutation.md) — the report's
//! `changed` and `entries`, each way a face degenerates, duplicates, the
//! sheet whose outline is no hole, turning closed components outward and
//! leaving open or non-manifold ones alone.

#![cfg(feature = "repair")]

use glam::Vec3;
use shadow_volume::mesh::shapes;
use shadow_volume::repair::{
    boundary_loops, fill_holes, repair, Loops, RepairError, RepairOptions, RepairReport,
    MAX_HOLE_EDGES, MAX_HOLE_EDGES_TOTAL,
};
use shadow_volume::{Adjacency, Mesh, TopologyReport};

fn cube() -> Mesh {
    shapes::cube(Vec3::ZERO, Vec3::ONE)
}

fn with_triangles(mesh: &Mesh, triangles: Vec<[u32; 3]>) -> Mesh {
    Mesh::new(mesh.positions().to_vec(), triangles).unwrap()
}

fn fixed(mesh: &Mesh) -> (Mesh, RepairReport) {
    repair(mesh, &RepairOptions::DEFAULT).expect("repairs")
}

#[test]
fn the_report_names_its_counts_and_says_when_anything_changed() {
    let names: Vec<&str> = RepairReport::default()
        .entries()
        .iter()
        .map(|e| e.0)
        .collect();
    assert_eq!(
        names,
        [
            "vertices_merged",
            "degenerate_faces_removed",
            "duplicate_faces_removed",
            "faces_flipped",
            "holes_filled",
            "triangles_added",
            "components_turned_outward",
            "non_orientable_components",
            "holes_left_open",
        ]
    );
    assert!(!RepairReport::default().changed());
    assert!(RepairReport::default().entries().iter().all(|e| e.1 == 0));
    // each of the first seven counts is a change; the last two are not
    for k in 0..9 {
        let mut r = RepairReport::default();
        let field = match k {
            0 => &mut r.vertices_merged,
            1 => &mut r.degenerate_faces_removed,
            2 => &mut r.duplicate_faces_removed,
            3 => &mut r.faces_flipped,
            4 => &mut r.holes_filled,
            5 => &mut r.triangles_added,
            6 => &mut r.components_turned_outward,
            7 => &mut r.non_orientable_components,
            _ => &mut r.holes_left_open,
        };
        *field = 3;
        assert_eq!(r.entries()[k].1, 3, "entry {k}");
        assert_eq!(r.changed(), k < 7, "entry {k}");
    }
    let (_, r) = fixed(&cube());
    assert!(!r.changed(), "{r:?}");
}

#[test]
fn every_way_a_face_degenerates_is_removed_and_counted() {
    let c = cube();
    let mut t = c.triangles().to_vec();
    let n = t.len();
    let [a, b, _] = t[0];
    // a repeated index in each place, and three distinct collinear points
    t.extend([[a, a, b], [b, a, a], [a, b, a]]);
    let mut positions = c.positions().to_vec();
    positions.push((positions[a as usize] + positions[b as usize]) * 0.5);
    let mid = (positions.len() - 1) as u32;
    t.push([a, mid, b]);
    let mesh = Mesh::new(positions, t).unwrap();
    let (out, r) = fixed(&mesh);
    assert_eq!(r.degenerate_faces_removed, 4, "{r:?}");
    assert_eq!(out.triangles().len(), n);
    assert!(r.topology.closed_outward());
}

#[test]
fn a_mesh_of_nothing_but_degenerate_faces_is_an_error_and_an_empty_one_is_not() {
    let c = cube();
    let [a, b, _] = c.triangles()[0];
    let flat = with_triangles(&c, vec![[a, a, b], [b, b, a]]);
    assert!(matches!(
        repair(&flat, &RepairOptions::DEFAULT),
        Err(RepairError::NothingLeft { faces: 2, .. })
    ));
    let (out, r) = fixed(&Mesh::default());
    assert!(out.triangles().is_empty());
    assert!(!r.changed());
}

#[test]
fn duplicate_faces_in_any_rotation_or_winding_are_removed_and_counted() {
    let c = cube();
    let mut t = c.triangles().to_vec();
    let [x, y, z] = t[3];
    t.extend([[y, z, x], [x, z, y]]);
    let (out, r) = fixed(&with_triangles(&c, t));
    assert_eq!(r.duplicate_faces_removed, 2, "{r:?}");
    assert_eq!(out.triangles().len(), 12);
    assert!(r.topology.closed_outward());
}

#[test]
fn a_sheets_outline_is_no_hole_but_a_missing_face_is() {
    // an open square sheet: filling its outline would make a pillow of
    // zero volume, so it is left open
    let sheet = shapes::grid(Vec3::ZERO, Vec3::X, Vec3::Y, 1, 1);
    let (out, r) = fixed(&sheet);
    assert_eq!(
        (r.holes_filled, r.triangles_added, r.holes_left_open),
        (0, 0, 1),
        "{r:?}"
    );
    assert_eq!(out.triangles().len(), sheet.triangles().len());
    // a cube without its two-triangle top face: one hole, two triangles
    let c = cube();
    let mut t = c.triangles().to_vec();
    let top: Vec<usize> = (0..t.len())
        .filter(|&f| t[f].iter().all(|&v| c.positions()[v as usize].z == 1.0))
        .collect();
    assert_eq!(top.len(), 2);
    for &f in top.iter().rev() {
        t.remove(f);
    }
    let holed = with_triangles(&c, t.clone());
    let (out, r) = fixed(&holed);
    assert_eq!(
        (r.holes_filled, r.triangles_added, r.holes_left_open),
        (1, 2, 0),
        "{r:?}"
    );
    assert_eq!(out.triangles().len(), 12);
    assert!(r.topology.closed_outward());
    // both in one mesh: the sheet's outline stays open, the hole is
    // filled, and the sheet keeps its faces
    let mut both = holed.clone();
    let moved: Vec<Vec3> = sheet
        .positions()
        .iter()
        .map(|p| *p + Vec3::new(5.0, 0.0, 0.0))
        .collect();
    both.append(&Mesh::new(moved, sheet.triangles().to_vec()).unwrap())
        .unwrap();
    let (out, r) = fixed(&both);
    assert_eq!(
        (r.holes_filled, r.triangles_added, r.holes_left_open),
        (1, 2, 1),
        "{r:?}"
    );
    assert_eq!(out.triangles().len(), 12 + sheet.triangles().len());
    assert_eq!(boundary_loops(&Adjacency::new(&out)).len(), 1);
}

#[test]
fn closed_components_turn_outward_open_and_nonmanifold_ones_stay() {
    let c = cube();
    let inverted: Vec<[u32; 3]> = c.triangles().iter().map(|t| [t[0], t[2], t[1]]).collect();
    let inside_out = with_triangles(&c, inverted.clone());
    let (out, r) = fixed(&inside_out);
    assert_eq!(r.components_turned_outward, 1, "{r:?}");
    assert!(TopologyReport::of(&out).closed_outward());
    // with a second, outward cube beside it: one of two turned
    let mut two = inside_out.clone();
    two.append(&shapes::cube(Vec3::splat(3.0), Vec3::splat(4.0)))
        .unwrap();
    let (_, r) = fixed(&two);
    assert_eq!(r.components_turned_outward, 1, "{r:?}");
    // an inside-out cube with a fin on one edge is not closed (the edge
    // has three faces): it is not turned
    let mut positions = c.positions().to_vec();
    positions.push(Vec3::new(0.5, -1.0, -1.0));
    let fin_tip = (positions.len() - 1) as u32;
    let [a, b, _] = inverted[0];
    let mut t = inverted;
    t.push([a, b, fin_tip]);
    let (_, r) = fixed(&Mesh::new(positions, t).unwrap());
    assert_eq!(r.components_turned_outward, 0, "{r:?}");
    // an open sheet seen from below is not turned either
    let sheet = shapes::grid(Vec3::ZERO, Vec3::Y, Vec3::X, 2, 2);
    let (out, r) = fixed(&sheet);
    assert_eq!(r.components_turned_outward, 0, "{r:?}");
    assert_eq!(faces(&out), faces(&sheet));
}

/// Each face as its three positions' bits, rotated to start at the
/// smallest, sorted: the faces with their winding, whatever the numbering.
fn faces(mesh: &Mesh) -> Vec<[[u32; 3]; 3]> {
    let mut out: Vec<[[u32; 3]; 3]> = mesh
        .triangles()
        .iter()
        .map(|t| {
            let mut f = t.map(|v| mesh.positions()[v as usize].to_array().map(f32::to_bits));
            let k = (0..3).min_by_key(|&k| f[k]).unwrap();
            f.rotate_left(k);
            f
        })
        .collect();
    out.sort_unstable();
    out
}

#[test]
fn welded_vertices_are_counted() {
    // the cube with vertex 0 duplicated and one face using the copy
    let c = cube();
    let mut positions = c.positions().to_vec();
    positions.push(positions[0]);
    let copy = (positions.len() - 1) as u32;
    let mut t = c.triangles().to_vec();
    let f = t.iter().position(|t| t.contains(&0)).unwrap();
    for v in &mut t[f] {
        if *v == 0 {
            *v = copy;
        }
    }
    let (out, r) = fixed(&Mesh::new(positions, t).unwrap());
    assert_eq!(r.vertices_merged, 1, "{r:?}");
    assert!(r.changed());
    assert_eq!(out.positions().len(), 8);
    assert!(r.topology.closed_outward());
}

#[test]
fn a_triangular_hole_is_filled_with_one_triangle() {
    let c = cube();
    let mut t = c.triangles().to_vec();
    t.pop();
    let (out, r) = fixed(&with_triangles(&c, t));
    assert_eq!(
        (r.holes_filled, r.triangles_added, r.holes_left_open),
        (1, 1, 0),
        "{r:?}"
    );
    assert_eq!(out.triangles().len(), 12);
    assert!(r.topology.closed_outward());
}

/// Two open squares touching at one corner: that corner has two boundary
/// edges leaving it, so neither outline can be traced — none is a loop,
/// and the ambiguous count is its documented upper bound: the four walks
/// that fail (two per square) and the corner itself; `repair` leaves all
/// of them open.
#[test]
fn loops_through_a_bowtie_vertex_are_ambiguous_and_left_open() {
    let a = shapes::grid(Vec3::ZERO, Vec3::X, Vec3::Y, 1, 1);
    let mut both = a.clone();
    let b: Vec<Vec3> = a
        .positions()
        .iter()
        .map(|p| *p + Vec3::new(1.0, 1.0, 0.0))
        .collect();
    both.append(&Mesh::new(b, a.triangles().to_vec()).unwrap())
        .unwrap();
    let (welded, _) = fixed(&both);
    let loops = boundary_loops(&Adjacency::new(&welded));
    assert_eq!((loops.len(), loops.ambiguous), (0, 5), "{loops:?}");
    assert!(loops.is_empty());
    let (_, r) = fixed(&both);
    assert_eq!((r.holes_filled, r.holes_left_open), (0, 5), "{r:?}");
    // one square alone: one loop, traced, none ambiguous
    let one = boundary_loops(&Adjacency::new(&a));
    assert_eq!((one.len(), one.ambiguous), (1, 0));
    assert!(!one.is_empty());
}

#[test]
fn flipped_faces_are_turned_back_and_counted() {
    let c = cube();
    let mut t = c.triangles().to_vec();
    for f in [0, 5, 9] {
        t[f].swap(1, 2);
    }
    let (out, r) = fixed(&with_triangles(&c, t));
    assert_eq!(r.faces_flipped, 3, "{r:?}");
    assert_eq!(
        faces(&out),
        faces(&c),
        "the cube's own faces, wound as they were"
    );
    assert!(r.topology.closed_outward());
}

/// A closed tent — a 3 × 3 grid on top, a fan of triangles down to an apex
/// — with an L of three top cells removed, and a U of seven: the holes are
/// not convex (the U's notch is two cells deep), and the patch must cover
/// exactly the hole (its area, and every patch triangle's centroid inside
/// it), closing the tent outward.
#[test]
fn a_hole_that_is_not_convex_is_filled_inside_its_outline() {
    let l_shape = |x: f32, y: f32| (x < 2.0 && y < 1.0) || (x < 1.0 && y < 2.0);
    let u_shape = |x: f32, y: f32| !(x > 1.0 && x < 2.0 && y > 1.0);
    fill_inside(&l_shape, 3.0);
    fill_inside(&u_shape, 7.0);
}

fn fill_inside(shape: &dyn Fn(f32, f32) -> bool, cells: f32) {
    let top = shapes::grid(Vec3::new(0.0, 0.0, 1.0), Vec3::X * 3.0, Vec3::Y * 3.0, 3, 3);
    let mut positions = top.positions().to_vec();
    positions.push(Vec3::new(1.5, 1.5, -1.0));
    let apex = (positions.len() - 1) as u32;
    let mut t = top.triangles().to_vec();
    // the fan: every boundary edge a → b of the top gets (b, a, apex)
    let edges: std::collections::HashSet<(u32, u32)> = t
        .iter()
        .flat_map(|f| [(f[0], f[1]), (f[1], f[2]), (f[2], f[0])])
        .collect();
    for &(a, b) in &edges {
        if !edges.contains(&(b, a)) {
            t.push([b, a, apex]);
        }
    }
    let tent = Mesh::new(positions.clone(), t.clone()).unwrap();
    assert!(
        TopologyReport::of(&tent).closed_outward(),
        "the tent is closed"
    );
    let in_l = |p: Vec3| p.z == 1.0 && shape(p.x, p.y);
    let centroid = |f: &[u32; 3]| f.iter().map(|&v| positions[v as usize]).sum::<Vec3>() / 3.0;
    let kept: Vec<[u32; 3]> = t.iter().filter(|f| !in_l(centroid(f))).copied().collect();
    assert_eq!(kept.len(), t.len() - 2 * cells as usize);
    let (out, r) = fixed(&Mesh::new(positions, kept).unwrap());
    assert_eq!((r.holes_filled, r.holes_left_open), (1, 0), "{r:?}");
    assert!(r.topology.closed_outward(), "{:?}", r.topology);
    let p = out.positions();
    let patch: Vec<&[u32; 3]> = out
        .triangles()
        .iter()
        .filter(|f| f.iter().all(|&v| p[v as usize].z == 1.0))
        .filter(|f| in_l(f.iter().map(|&v| p[v as usize]).sum::<Vec3>() / 3.0))
        .collect();
    assert_eq!(
        patch.len(),
        r.triangles_added,
        "every patch triangle inside the L"
    );
    let area: f32 = patch
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|v| p[v as usize]);
            (b - a).cross(c - a).z * 0.5
        })
        .sum();
    assert!(
        (area - cells).abs() < 1e-5,
        "the patch covers the hole, facing up: {area}"
    );
}

#[test]
fn a_weld_distance_merges_near_vertices() {
    // the cube with vertex 0's copy moved by 1e-4 and used by one face
    let c = cube();
    let mut positions = c.positions().to_vec();
    positions.push(positions[0] + Vec3::new(1e-4, 0.0, 0.0));
    let copy = (positions.len() - 1) as u32;
    let mut t = c.triangles().to_vec();
    let f = t.iter().position(|t| t.contains(&0)).unwrap();
    for v in &mut t[f] {
        if *v == 0 {
            *v = copy;
        }
    }
    let mesh = Mesh::new(positions, t).unwrap();
    let (_, exact) = fixed(&mesh);
    assert_eq!(exact.vertices_merged, 0, "apart: not merged exactly");
    assert!(!exact.topology.closed);
    let options = RepairOptions::DEFAULT.with_weld_distance(1e-3);
    let (out, r) = repair(&mesh, &options).unwrap();
    assert_eq!(r.vertices_merged, 1, "{r:?}");
    assert_eq!(out.positions().len(), 8);
    assert!(r.topology.closed_outward());
}

/// A Möbius strip has no consistent orientation: counted, left as it is.
#[test]
fn a_moebius_strip_is_counted_non_orientable() {
    let n = 24;
    let mut positions = Vec::new();
    for i in 0..n {
        let a = std::f32::consts::TAU * i as f32 / n as f32;
        let centre = Vec3::new(a.cos(), a.sin(), 0.0) * 3.0;
        // the strip's width turns half a turn on the way round
        let across = Vec3::new(a.cos(), a.sin(), 0.0) * (a / 2.0).cos() + Vec3::Z * (a / 2.0).sin();
        positions.push(centre + across * 0.5);
        positions.push(centre - across * 0.5);
    }
    let mut t = Vec::new();
    for i in 0..n as u32 {
        let (a, b) = (2 * i, 2 * i + 1);
        // at the seam the strip comes back turned over
        let (c, d) = if i + 1 == n as u32 {
            (1, 0)
        } else {
            (2 * i + 2, 2 * i + 3)
        };
        t.push([a, b, c]);
        t.push([b, d, c]);
    }
    let strip = Mesh::new(positions, t).unwrap();
    let (_, r) = fixed(&strip);
    assert_eq!(r.non_orientable_components, 1, "{r:?}");
    assert_eq!(r.components_turned_outward, 0);
}

/// Loops handed to `fill_holes` as they are: the unit square `0..4` in
/// the plane z = 0 as a real hole, and what makes a loop not simple.
fn plane_points() -> Vec<Vec3> {
    [
        // 0..4: the unit square, counter-clockwise from above
        (0.0, 0.0),
        (1.0, 0.0),
        (1.0, 1.0),
        (0.0, 1.0),
        // 4..8: a bow-tie of unequal lobes (its Newell normal is not zero)
        (3.0, 0.0),
        (5.0, 2.0),
        (5.0, 0.0),
        (3.0, 1.0),
        // 8..12: two triangles touching at one point, 8 and 11 coincide
        (6.0, 0.0),
        (7.0, 0.0),
        (7.0, 1.0),
        (6.0, 0.0),
        (5.0, -1.0),
        (5.5, -2.0),
        // 14..18: a triangle whose loop comes back along its first edge
        // to a vertex in its middle (a T-junction on the hole's rim)
        (8.0, 0.0),
        (9.0, 0.0),
        (9.0, 1.0),
        (8.5, 0.0),
        // 18..24: a pinched outline: vertex 22 on the edge 18 → 19, its
        // own edges leaving it upward
        (10.0, 0.0),
        (14.0, 0.0),
        (14.0, 4.0),
        (13.0, 4.0),
        (12.0, 0.0),
        (11.0, 4.0),
    ]
    .iter()
    .map(|&(x, y)| Vec3::new(x, y, 0.0))
    .collect()
}

fn loops(cycles: Vec<Vec<u32>>) -> Loops {
    let mut l = Loops::default();
    l.loops = cycles;
    l
}

#[test]
fn loops_that_are_not_simple_in_projection_are_left_open() {
    let p = plane_points();
    let square = vec![0, 1, 2, 3];
    let bowtie = vec![4, 5, 6, 7];
    let touching = vec![8, 9, 10, 11, 12, 13];
    let back_along = vec![14, 15, 16, 17];
    let pinched = vec![18, 19, 20, 21, 22, 23];
    for bad in [&bowtie, &touching, &back_along, &pinched] {
        let mut t = Vec::new();
        let added = fill_holes(&p, &loops(vec![bad.clone(), square.clone()]), &mut t);
        // only the square is filled: two triangles, wound like the loop
        assert_eq!(added, vec![0..2], "{bad:?}");
        assert_eq!(t.len(), 2);
        assert!(t.iter().flatten().all(|v| square.contains(v)), "{t:?}");
        for tri in &t {
            let [a, b, c] = tri.map(|v| p[v as usize]);
            assert!((b - a).cross(c - a).z > 0.0, "{tri:?} faces down");
        }
        let mut alone = Vec::new();
        assert!(fill_holes(&p, &loops(vec![bad.clone()]), &mut alone).is_empty());
        assert!(alone.is_empty(), "{bad:?} filled: {alone:?}");
    }
}

/// The size limits, with loops that fail at once (every vertex on one
/// point: no normal) to reach them without triangulating a million edges:
/// they count towards the total all the same, as a loop tried is work
/// done.
#[test]
fn holes_beyond_the_size_limits_are_left_open() {
    let p = plane_points();
    let square = vec![0, 1, 2, 3];
    let fill = |cycles: Vec<Vec<u32>>| {
        let mut t = Vec::new();
        fill_holes(&p, &loops(cycles), &mut t).len()
    };
    // one loop at the per-hole limit is tried (and fails: no normal), one
    // edge more is not tried; neither costs the square its fill
    assert_eq!(fill(vec![vec![0; MAX_HOLE_EDGES], square.clone()]), 1);
    assert_eq!(fill(vec![vec![0; MAX_HOLE_EDGES + 1], square.clone()]), 1);
    // the total: the square fits exactly at the limit, one edge over it
    // does not, and a loop skipped for its own size does not count
    let before = MAX_HOLE_EDGES_TOTAL - square.len();
    let mut at_limit: Vec<Vec<u32>> = (0..before / MAX_HOLE_EDGES)
        .map(|_| vec![0; MAX_HOLE_EDGES])
        .collect();
    at_limit.push(vec![0; before % MAX_HOLE_EDGES]);
    assert_eq!(
        at_limit.iter().map(Vec::len).sum::<usize>() + 4,
        MAX_HOLE_EDGES_TOTAL
    );
    let mut fits = at_limit.clone();
    fits.push(vec![0; MAX_HOLE_EDGES + 1]);
    fits.push(square.clone());
    assert_eq!(fill(fits), 1);
    let mut over = at_limit;
    over.push(vec![0]);
    over.push(square.clone());
    assert_eq!(fill(over), 0);
}
