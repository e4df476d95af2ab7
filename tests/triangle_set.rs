//! `TriangleSet`, the normal form in which the edge mesh's emulated output
//! and the CPU builder's buffers are compared: each rule of the canonical
//! form on a small set built by hand, whose canonical form is known. The
//! property tests compare two sets built the same way, so a rule broken
//! on both sides would pass there; here it cannot.

use shadow_volume::volume::edge_mesh::TriangleSet;

const A: [f32; 4] = [0.0, 0.0, 0.0, 1.0];
const B: [f32; 4] = [1.0, 0.0, 0.0, 1.0];
const C: [f32; 4] = [1.0, 1.0, 0.0, 1.0];
const D: [f32; 4] = [0.0, 1.0, 0.0, 1.0];
/// A point at infinity (`w = 0`), as the dark cap's vertices are.
const E: [f32; 4] = [0.0, 0.0, -1.0, 0.0];

fn set(polygons: &[&[[f32; 4]]]) -> TriangleSet {
    let mut s = TriangleSet::new();
    for p in polygons {
        s.add_polygon(p);
    }
    s
}

/// The polygons of `s` as (vertices, multiplicity), in the set's order.
fn listed(s: &TriangleSet) -> Vec<(Vec<[f32; 4]>, i64)> {
    s.polygons().collect()
}

#[test]
fn a_polygon_is_stored_as_its_smallest_rotation_either_way() {
    // the key is the smaller (by position key, x first) of the smallest
    // rotations of the polygon and of its reverse; the count's sign says
    // which: + the polygon as given, − its reverse
    // every rotation is one polygon
    for p in [[A, B, C], [B, C, A], [C, A, B]] {
        assert_eq!(listed(&set(&[&p])), vec![(vec![A, B, C], 1)]);
    }
    // the reverse is stored as the forward polygon with a negative count
    for p in [[A, C, B], [C, B, A], [B, A, C]] {
        assert_eq!(listed(&set(&[&p])), vec![(vec![A, B, C], -1)]);
    }
    assert_ne!(set(&[&[A, B, C]]), set(&[&[A, C, B]]));
    // a quad keeps its four corners: the diagonal does not matter; A D C B
    // is smaller than A B C D (D's x is 0), so the quad is stored reversed
    assert_eq!(listed(&set(&[&[C, D, A, B]])), vec![(vec![A, D, C, B], -1)]);
    assert_eq!(listed(&set(&[&[B, A, D, C]])), vec![(vec![A, D, C, B], 1)]);
    assert_ne!(set(&[&[A, B, C, D]]), set(&[&[A, B, C]]));
}

#[test]
fn consecutive_coincident_vertices_merge_and_slivers_drop() {
    let abc = set(&[&[A, B, C]]);
    // repeated in the middle, at the start and across the wrap
    for p in [
        &[A, A, B, C][..],
        &[A, B, B, B, C],
        &[A, B, C, C],
        &[A, B, C, A],
        &[A, A, B, C, A, A],
    ] {
        let s = set(&[p]);
        assert_eq!(s, abc, "{p:?}");
        assert_eq!(s.len(), 1);
    }
    // −0 is +0
    let minus = [-0.0, -0.0, -0.0, 1.0];
    assert_eq!(set(&[&[minus, B, C]]), abc);
    // fewer than three distinct consecutive vertices: zero area, dropped
    for p in [
        &[][..],
        &[A],
        &[A, A, A],
        &[A, B],
        &[A, B, B],
        &[A, B, A],
        &[A, A, B, B, A],
    ] {
        let s = set(&[p]);
        assert!(s.is_empty(), "{p:?}");
        assert_eq!(s.len(), 0);
    }
    // a polygon that is its own reverse (there and back) has no area
    assert!(set(&[&[A, B, A, B]]).is_empty());
    assert!(set(&[&[A, B, C, B]]).is_empty());
    // but a vertex repeated apart from itself is kept: the polygon is not
    // its own reverse
    assert_eq!(set(&[&[A, B, C, A, D]]).len(), 1);
}

#[test]
fn a_polygon_cancels_its_reverse_and_counts_add_up() {
    let mut s = set(&[&[A, B, C], &[A, B, C]]);
    assert_eq!(s.len(), 2);
    assert_eq!(listed(&s), vec![(vec![A, B, C], 2)]);
    s.add_polygon(&[C, B, A]);
    assert_eq!(listed(&s), vec![(vec![A, B, C], 1)]);
    assert!(!s.is_empty());
    s.add_polygon(&[B, A, C]);
    assert!(s.is_empty());
    assert_eq!(s, TriangleSet::new());
    // two reverses count −2, and two forwards bring them back to nothing
    let mut r = set(&[&[A, C, B], &[C, B, A]]);
    assert_eq!(r.len(), 2);
    assert_eq!(listed(&r), vec![(vec![A, B, C], -2)]);
    r.add_polygon(&[A, B, C]);
    r.add_polygon(&[B, C, A]);
    assert!(r.is_empty());
    // distinct polygons are kept apart, at infinity too
    let two = set(&[&[A, B, E], &[B, C, E]]);
    assert_eq!(two.len(), 2);
    assert_eq!(two.polygons().count(), 2);
}

#[test]
fn triangles_read_reversed_on_request_and_skip_what_is_out_of_range() {
    let p = [A, B, C, D];
    let mut s = TriangleSet::new();
    s.add_triangles(&p, &[0, 1, 2, 0, 2, 3], false);
    assert_eq!(s, set(&[&[A, B, C], &[A, C, D]]));
    let mut r = TriangleSet::new();
    r.add_triangles(&p, &[0, 1, 2, 0, 2, 3], true);
    assert_eq!(r, set(&[&[A, C, B], &[A, D, C]]));
    // an index past the positions and a trailing partial triangle
    let mut skipped = TriangleSet::new();
    skipped.add_triangles(&p, &[0, 1, 9, 0, 1, 2, 3], false);
    assert_eq!(skipped, set(&[&[A, B, C]]));
}

#[test]
fn the_difference_is_what_one_set_has_over_the_other() {
    let abc = set(&[&[A, B, C]]);
    let acd = set(&[&[A, C, D]]);
    let both = set(&[&[A, B, C], &[A, C, D]]);
    assert_eq!(both.difference(&abc), acd);
    assert_eq!(both.difference(&acd), abc);
    assert!(both.difference(&both).is_empty());
    assert_eq!(both.difference(&TriangleSet::new()), both);
    // what only the other has comes out reversed (A C D is stored as its
    // smaller reverse A D C, so minus it counts +1 there)
    assert_eq!(listed(&acd), vec![(vec![A, D, C], -1)]);
    let minus = abc.difference(&both);
    assert_eq!(listed(&minus), vec![(vec![A, D, C], 1)]);
    assert_eq!(minus, set(&[&[A, D, C]]));
    assert_eq!(minus.len(), 1);
    // multiplicities subtract
    let twice = set(&[&[A, B, C], &[A, B, C]]);
    assert_eq!(twice.difference(&abc), abc);
    assert_eq!(listed(&abc.difference(&twice)), vec![(vec![A, B, C], -1)]);
}

/// The CPU builder's side quads come as two triangles a quad; read back
/// they are one polygon whichever edge the two share — not only the
/// diagonal the builder happens to use.
#[test]
fn two_triangles_of_a_quad_read_as_the_quad_whatever_their_diagonal() {
    use shadow_volume::volume::{Part, VolumeBuffers};
    use shadow_volume::Light;
    let positions = vec![A, B, C, D];
    let quad = set(&[&[A, B, C, D]]);
    let light = Light::point(glam::Vec3::new(0.0, 0.0, 5.0)).unwrap();
    // the same quad split along each diagonal, each triangle in each rotation
    for sides in [
        [0, 1, 2, 0, 2, 3],
        [2, 0, 1, 3, 0, 2],
        [1, 2, 0, 2, 3, 0],
        [0, 1, 3, 1, 2, 3],
        [3, 0, 1, 2, 3, 1],
        [1, 3, 0, 3, 1, 2],
    ] {
        let b = VolumeBuffers {
            positions: positions.clone(),
            indices: sides.to_vec(),
            sides: 0..6,
            light_cap: 6..6,
            reversed_light_cap: 6..6,
            dark_cap: 6..6,
        };
        let read = TriangleSet::from_buffers(&b, &[Part::Sides], light);
        assert_eq!(read, quad, "{sides:?}");
        assert_eq!(read.len(), 1);
    }
}
