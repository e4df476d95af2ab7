//! The static edge-quad mesh: one vertex/index buffer per caster that a
//! vertex shader extrudes for any light, with no per-light CPU work.
//!
//! Follows McGuire and Hughes, "Hardware-determined feature edges" (NPAR
//! 2004: every edge replaced by a zero-area quad whose vertices carry the
//! planes of the faces beside it), Brabec and Seidel, "Shadow volumes on
//! programmable graphics hardware" (Eurographics 2003: the vertex shader
//! decides per vertex whether it stays or goes to infinity), Everitt and
//! Kilgard, "Practical and robust stenciled shadow volumes" (2002: infinite
//! extrusion to `w = 0`, `(w_L·p − l, 0)`), and, for the robust scheme,
//! Stich, Wächter and Keller, GPU Gems 3 ch. 11 (every face contributes,
//! the unlit side reversed).
//!
//! Every vertex carries a welded position, a role and its face's `f32`
//! plane, bit-identical to the caster's
//! [`FacePlanes::planes`](crate::volume::FacePlanes::planes); the shader
//! evaluates the facing exactly as [`Precision::Fast`](crate::Precision::Fast)
//! does and keeps the vertex at `(p, 1)` or sends it to `(w_L·p − l, 0)`
//! by its role. Each edge's fan is paired into quads of the two faces' own
//! vertex copies, leftovers (boundary edges, unbalanced fans) get quads
//! with always-extruded vertices, and the faces themselves are the caps —
//! once for the closed scheme, twice (one copy drawn reversed) for the
//! robust one. The extruded mesh is closed for every light and pose;
//! [`emulate`] and [`TriangleSet`] prove it in the tests. An animated
//! caster can be refitted on the GPU from the engine's own position
//! buffer (`render::GpuRefit`); [`RefitSources`] says what each
//! vertex reads and [`emulate_refit`] is that shader on the CPU.
//! docs/edge-mesh.md has the construction, the argument, the WGSL layout
//! and the sizes (closed scheme: `3F` vertices, `4F` triangles, 144 bytes
//! per face with `u32` indices — 8× the indexed mesh).
//!

//! Faces are in the caster's order (cluster order, [`Caster::face_order`](crate::Caster::face_order)
//! maps them to input faces): the `i`-th triangle of `caps` is caster face
//! `i` among the faces kept, so a renderer's per-face data lines up with
//! [`Caster::adjacency`](crate::Caster::adjacency).
//!
//! ```
//! use glam::Vec3;
//! use shadow_volume::{mesh::shapes, Caster, Scheme};
//! use shadow_volume::volume::edge_mesh::EdgeMesh;
//! let caster = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 24, 12));
//! let mesh = EdgeMesh::new(&caster, Scheme::Auto)?;
//! let f = caster.adjacency().face_count();
//! assert_eq!(mesh.scheme, Scheme::Closed);
//! assert_eq!(mesh.vertex_count(), 3 * f);
//! assert_eq!(mesh.triangle_count(), 4 * f);
//! assert_eq!(mesh.side_quads, caster.adjacency().edge_count()); // a quad per edge
//! # Ok::<(), shadow_volume::volume::edge_mesh::EdgeMeshError>(())
//! ```

mod emulate;
mod quads;
mod refit;

pub use self::emulate::{emulate, extrude_vertex, Emulation, TriangleSet};
pub use self::quads::{
    EdgeMesh, EdgeMeshError, EdgeMeshVertex, ROLE_ALWAYS_EXTRUDED, ROLE_FINITE_WHEN_BEHIND,
    ROLE_FINITE_WHEN_LIT,
};
pub use self::refit::{emulate_refit, refit_plane, RefitSources};
