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
//! # Construction
//!
//! Every vertex carries a welded position, a role and its face's `f32`
//! plane, bit-identical to [`FacePlanes::planes`](crate::volume::FacePlanes::planes) of the caster. The shader
//! evaluates `s = n·l + d·w_L` in `f32` exactly as
//! [`Precision::Fast`](crate::Precision::Fast) does, so one face has
//! one facing value in every vertex that carries its plane, and keeps the
//! vertex at `(p, 1)` or sends it to `(w_L·p − l, 0)` by its role
//! ([`ROLE_FINITE_WHEN_LIT`], [`ROLE_FINITE_WHEN_BEHIND`],
//! [`ROLE_ALWAYS_EXTRUDED`]). Faces excluded from the topology
//! ([`Adjacency::is_degenerate`](crate::Adjacency::is_degenerate): degenerate or duplicate) are left out;
//! faces that a pose collapses keep their copies, with the zero plane the
//! caster gives them (never lit, never behind: they contribute nothing).
//!
//! - **Closed scheme**: each face once, `(a, b, c)` with
//!   [`ROLE_FINITE_WHEN_LIT`], in [`EdgeMesh::caps`]: lit faces stay (the
//!   light cap), unlit ones go to infinity whole (the dark cap is the unlit
//!   faces projected, not a second copy). Each edge's fan is split into the
//!   faces running `u → v` and those running `v → u` (`u < v`); the i-th
//!   of one is paired with the i-th of the other, and each pair `(f, g)`
//!   gets one quad `(v_f, u_f, u_g, v_g)` of the two faces' own vertex
//!   copies: after extrusion it is the CPU side quad `(v, u, u∞, v∞)` when
//!   only `f` is lit, its reverse when only `g` is, and of zero area
//!   otherwise — `m = [f lit] − [g lit]`, the rule of
//!   `silhouette`. A face left over (a boundary edge, an
//!   unbalanced non-manifold fan) running `a → b` gets the quad
//!   `(b_f, a_f, a∞, b∞)` with two [`ROLE_ALWAYS_EXTRUDED`] vertices: the
//!   side quad when `f` is lit, nothing otherwise (stored from `a∞` when
//!   `a > b`, so that its triangles start at the vertex the CPU's start at:
//!   see the rule of `volume::extrude`). Where there are
//!   leftovers the unlit faces projected do not close at infinity (the
//!   mesh's projection has a boundary), so `caps` then also holds every
//!   face reversed, `(a, c, b)`, on always-extruded vertices (the *far
//!   cap*): unlit faces cancel their own projection and lit ones leave
//!   `(a∞, c∞, b∞)`, the CPU's dark cap exactly.
//! - **Robust scheme**: each face twice, `(a, b, c)` with
//!   [`ROLE_FINITE_WHEN_LIT`] in `caps` and `(a, b, c)` with
//!   [`ROLE_FINITE_WHEN_BEHIND`] in [`EdgeMesh::reversed_caps`], drawn with
//!   the opposite front face (as [`crate::volume::BatchDraw`]'s reversed
//!   runs: the rasteriser sees the face's own vertex order, so its depths
//!   equal the scene's). A lit face leaves `(a, b, c)` and
//!   `(a∞, c∞, b∞)`, a face behind the light `(a, c, b)` and
//!   `(a∞, b∞, c∞)`, a face in the light's plane two opposite copies at
//!   infinity that cancel — the CPU's caps. Each pair gets the closed
//!   quad on the lit copies and the reversed quad `(v_g, u_g, u_f, v_f)` on
//!   the behind copies (`m = s_f − s_g`, `s = [lit] − [behind]`); each
//!   leftover face `(b_f, a_f, a∞, b∞)` and `(b∞, a∞, a_f, b_f)` likewise.
//!
//! The extruded mesh is closed for every light and pose: horizontal edges
//! of quads cancel the face copies' edges, and the vertical edges between
//! two copies of one welded vertex form a cycle of copies around it whose
//! image, in the two points `p` and `p∞`, cancels (Brabec and Seidel's
//! argument). Triangles of zero area (two equal vertices) are what the
//! rasteriser drops; [`emulate`] and [`TriangleSet`] prove the rest in the
//! tests.
//!
//! # Layout (WGSL side)
//!
//! One vertex buffer of [`EdgeMeshVertex`] (32 bytes, stride 32, step mode
//! vertex) and one `u32` index buffer (triangle list), ranges in indices:
//!
//! ```wgsl
//! struct EdgeMeshVertex {
//!     @location(0) position: vec3<f32>, // offset 0
//!     @location(1) role: u32,           // offset 12
//!     @location(2) plane: vec4<f32>,    // offset 16
//! }
//! ```
//!
//! [`EdgeMesh::sides`] (every quad is 6 indices `[p0, p1, p2, p0, p2, p3]`)
//! is all a z-pass draw needs; z-fail draws `sides`, `caps` as stored, and
//! `reversed_caps` with the opposite front face.
//!
//! # Sizes
//!
//! For a closed mesh with `F` faces and `E = 3F/2` edges (every edge
//! two-face, no leftovers): closed scheme `3F` vertices (the quads reuse
//! the faces' copies) and `F + 2E = 4F` triangles (`12F` indices), exactly
//! the Euler estimate; robust scheme `6F` vertices and `2F + 4E = 8F`
//! triangles. Leftover faces add one always-extruded vertex per welded
//! vertex they touch and one quad per leftover incidence (two robust); the
//! closed scheme's far cap adds `F` triangles and an always-extruded
//! vertex per welded vertex. In bytes, closed scheme: `3F · 32 = 96F`
//! (vertices) `+ 12F · 4 = 48F` (`u32` indices) `= 144F`, against
//! `12V + 12F ≈ 18F` for the indexed mesh (`V ≈ F/2`, `u32` indices): 8×;
//! with 16-bit indices on both sides (edge meshes under 65,536 vertices,
//! `F < 21,846`) `120F` against `12F`: 10×. McGuire and Hughes report about
//! 9× the original mesh for their edge mesh at 16-bit indices; this one
//! carries one plane per vertex and lets the quads share the faces'
//! vertices, so its `4F` triangles are the Euler estimate exactly and its
//! size is within that factor's range. The robust scheme doubles it.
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

pub use self::emulate::{emulate, extrude_vertex, Emulation, TriangleSet};
pub use self::quads::{
    EdgeMesh, EdgeMeshError, EdgeMeshVertex, ROLE_ALWAYS_EXTRUDED, ROLE_FINITE_WHEN_BEHIND,
    ROLE_FINITE_WHEN_LIT,
};
