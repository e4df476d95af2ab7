//! Consistent orientation per component: a breadth-first search over the
//! manifold edges, as in libigl's `bfs_orient` and CGAL's
//! `orient_polygon_soup` (without the vertex duplication CGAL uses to cut
//! a non-orientable soup open: such a component is counted and left
//! alone, for the robust scheme).

use crate::mesh::adjacency::NO_TWIN;
use crate::mesh::Adjacency;

/// What [`orient_consistently`] did.
///
/// See [`orient_consistently`] for an example.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub struct Oriented {
    /// Faces flipped.
    pub faces_flipped: usize,
    /// Components whose search met itself with the opposite orientation
    /// (left unchanged).
    pub non_orientable_components: usize,
}

/// Flips faces of `triangles` (the triangles `adj` was built on, in the
/// same order) so that every edge with exactly two faces is traversed in
/// opposite directions, per component connected through such edges. In
/// each component the orientation the majority of faces already has wins,
/// so the fewest faces flip. Linear in the mesh size.
///
/// ```
/// use shadow_volume::{Adjacency, Mesh};
/// use shadow_volume::repair::orient_consistently;
/// // a unit square split in two, the second triangle flipped
/// let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
/// let mesh = Mesh::from_slices(&p, &[0, 1, 2, 0, 3, 2])?;
/// let mut t = mesh.triangles().to_vec();
/// let r = orient_consistently(&Adjacency::new(&mesh), &mut t);
/// assert_eq!(r.faces_flipped, 1);
/// assert_eq!(t[1], [0, 2, 3]);
/// # Ok::<(), shadow_volume::MeshError>(())
/// ```
pub fn orient_consistently(adj: &Adjacency, triangles: &mut [[u32; 3]]) -> Oriented {
    let nf = adj.face_count().min(triangles.len());
    let mut out = Oriented::default();
    let mut seen = vec![false; nf];
    let mut flip = vec![false; nf];
    let mut queue = Vec::new();
    let mut members = Vec::new();
    for start in 0..nf {
        if seen[start] || adj.is_degenerate(start) {
            continue;
        }
        seen[start] = true;
        queue.push(start as u32);
        members.clear();
        let mut orientable = true;
        while let Some(f) = queue.pop() {
            members.push(f);
            for h in 3 * f..3 * f + 3 {
                let t = adj.twin(h);
                if t == NO_TWIN {
                    continue;
                }
                let g = Adjacency::face(t) as usize;
                let same = adj.endpoints(h) == adj.endpoints(t);
                let want = same ^ flip[f as usize];
                if !seen[g] {
                    seen[g] = true;
                    flip[g] = want;
                    queue.push(g as u32);
                } else if flip[g] != want {
                    orientable = false;
                }
            }
        }
        let flipped = members.iter().filter(|&&f| flip[f as usize]).count();
        if !orientable {
            out.non_orientable_components += 1;
            continue;
        }
        let invert = 2 * flipped > members.len();
        for &f in &members {
            if flip[f as usize] != invert {
                triangles[f as usize].swap(1, 2);
                out.faces_flipped += 1;
            }
        }
    }
    out
}
