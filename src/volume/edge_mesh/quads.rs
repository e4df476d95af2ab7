//! The static edge-quad mesh: a quad per edge, a cap triangle per face, each
//! vertex tagged with its role and its face's plane. Built once per caster.

use std::ops::Range;

use bytemuck::{Pod, Zeroable};

use crate::mesh::{Adjacency, NO_INDEX};
use crate::vocabulary::Scheme;
use crate::volume::per_mesh::caster::Caster;
#[cfg(doc)]
use crate::volume::per_mesh::planes::FacePlanes;

/// The vertex stays at `(p, 1)` when its face is lit (`s > 0`), else goes
/// to `(w_L·p − l, 0)`.
///
/// ```
/// use shadow_volume::volume::edge_mesh::{ROLE_ALWAYS_EXTRUDED, ROLE_FINITE_WHEN_BEHIND, ROLE_FINITE_WHEN_LIT};
/// assert_eq!([ROLE_FINITE_WHEN_LIT, ROLE_FINITE_WHEN_BEHIND, ROLE_ALWAYS_EXTRUDED], [0, 1, 2]);
/// ```
pub const ROLE_FINITE_WHEN_LIT: u32 = 0;
/// The vertex stays at `(p, 1)` when its face is strictly behind the light
/// (`s < 0`), else is extruded (robust scheme's second copies).
pub const ROLE_FINITE_WHEN_BEHIND: u32 = 1;
/// The vertex is always at `(w_L·p − l, 0)` (the fixed side of a one-face
/// quad, the far cap; its plane is unused and zero).
pub const ROLE_ALWAYS_EXTRUDED: u32 = 2;

/// One vertex of the static mesh: 32 bytes, `#[repr(C)]`, [`Pod`].
///
/// WGSL: `@location(0) position: vec3<f32>` (offset 0), `@location(1)
/// role: u32` (offset 12), `@location(2) plane: vec4<f32>` (offset 16).
///
/// ```
/// use shadow_volume::volume::edge_mesh::EdgeMeshVertex;
/// assert_eq!(std::mem::size_of::<EdgeMeshVertex>(), 32);
/// let v = [EdgeMeshVertex::zeroed(); 2];
/// assert_eq!(bytemuck::cast_slice::<_, u8>(&v).len(), 64);
/// # use bytemuck::Zeroable;
/// ```
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct EdgeMeshVertex {
    /// The welded vertex position (current pose of the caster).
    pub position: [f32; 3],
    /// One of the `ROLE_*` constants.
    pub role: u32,
    /// The face's `f32` plane `[n.x, n.y, n.z, d]`, bit-identical to the
    /// caster's (zero for [`ROLE_ALWAYS_EXTRUDED`]).
    pub plane: [f32; 4],
}

/// Why an edge mesh cannot be built or refitted.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Caster, Scheme};
/// use shadow_volume::volume::edge_mesh::{EdgeMesh, EdgeMeshError};
/// let mut mesh = EdgeMesh::new(&Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE)), Scheme::Closed)?;
/// let other = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 8, 4));
/// assert!(matches!(mesh.try_refit(&other), Err(EdgeMeshError::CasterMismatch { .. })));
/// # Ok::<(), EdgeMeshError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum EdgeMeshError {
    /// The mesh would need more vertices or indices than `u32` addresses.
    #[error(
        "the edge mesh needs {vertices} vertices and {indices} indices, more than u32 addresses"
    )]
    TooLarge {
        /// Vertices the mesh needs.
        vertices: usize,
        /// Indices the mesh needs.
        indices: usize,
    },
    /// A refit with a caster of another topology than the one the mesh was
    /// built from.
    #[error("the edge mesh was built for {expected_vertices} vertices and {expected_faces} faces, the caster has {found_vertices} and {found_faces}")]
    CasterMismatch {
        /// Welded vertices of the caster the mesh was built from.
        expected_vertices: usize,
        /// Faces of that caster.
        expected_faces: usize,
        /// Welded vertices of the caster given.
        found_vertices: usize,
        /// Faces of the caster given.
        found_faces: usize,
    },
}

/// The static edge-quad mesh of a caster under one scheme (see the module
/// docs for the construction, the layout and the sizes).
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Caster, Scheme};
/// use shadow_volume::volume::edge_mesh::EdgeMesh;
/// let caster = Caster::new(&shapes::grid(Vec3::ZERO, Vec3::X, Vec3::Y, 2, 2));
/// let mesh = EdgeMesh::new(&caster, Scheme::Auto)?;
/// assert_eq!(mesh.scheme, Scheme::Robust); // open: Auto resolves to Robust
/// assert_eq!(mesh.sides.end, mesh.caps.start);
/// assert_eq!(mesh.caps.end, mesh.reversed_caps.start);
/// assert_eq!(mesh.reversed_caps.end as usize, mesh.indices.len());
/// # Ok::<(), shadow_volume::volume::edge_mesh::EdgeMeshError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeMesh {
    /// The vertices: the faces' copies (lit copies, then, robust, the
    /// behind copies), then the always-extruded vertices.
    pub vertices: Vec<EdgeMeshVertex>,
    /// Triangle list.
    pub indices: Vec<u32>,
    /// `Closed` or `Robust` (resolved with [`Caster::resolve`], never
    /// `Auto`).
    pub scheme: Scheme,
    /// Index range of the edge quads; a z-pass draw draws only this.
    pub sides: Range<u32>,
    /// Face copies drawn as stored (counter-clockwise front), then the
    /// closed scheme's far cap where there is one.
    pub caps: Range<u32>,
    /// Robust only: the second face copies, stored in the face's order
    /// `(a, b, c)`, drawn with the opposite front face; empty (at
    /// `caps.end`) for the closed scheme.
    pub reversed_caps: Range<u32>,
    /// Number of edge quads (each 6 consecutive indices of `sides`).
    pub side_quads: usize,
    /// Per vertex: `[welded vertex, face]` (`NO_INDEX` face for the
    /// always-extruded ones), for refits.
    sources: Vec<[u32; 2]>,
    /// Triangles of the closed scheme's far cap (at the end of `caps`).
    far_cap: usize,
    /// The caster's welded vertex and face counts.
    topology: [usize; 2],
}

/// Per edge: the pairs `[f, g]` (`f` runs `u → v`, `g` `v → u`, as
/// half-edges) and the leftover half-edges.
fn split_fan(adj: &Adjacency, e: usize, pairs: &mut Vec<[u32; 2]>, rest: &mut Vec<u32>) {
    pairs.clear();
    rest.clear();
    let fan = adj.edge_fan(e);
    let live = |h: &&u32| !adj.is_degenerate(**h as usize / 3);
    let forward = |h: u32| adj.endpoints(h).is_some_and(|(a, b)| a < b);
    let f = fan.iter().filter(live).filter(|&&h| forward(h));
    let g = fan.iter().filter(live).filter(|&&h| !forward(h));
    let (nf, ng) = (f.clone().count(), g.clone().count());
    pairs.extend(f.clone().zip(g.clone()).map(|(&a, &b)| [a, b]));
    rest.extend(f.skip(ng).chain(g.skip(nf)).copied());
}

/// The vertex maps of one build: where each face's copies and each welded
/// vertex's always-extruded copy are.
struct Build<'a> {
    adj: &'a Adjacency,
    robust: bool,
    /// First vertex of each face's lit copy (`NO_INDEX`: left out).
    base: Vec<u32>,
    /// Offset from a lit copy to the behind copy.
    behind: u32,
    /// Always-extruded vertex of each welded vertex (`NO_INDEX`: none).
    always: Vec<u32>,
}

impl Build<'_> {
    /// The copy of welded vertex `w` in the face of half-edge `h`.
    fn copy(&self, h: u32, w: u32, behind: bool) -> u32 {
        let f = h as usize / 3;
        let t = self.adj.triangles()[f];
        let k = t.iter().position(|&x| x == w).unwrap_or(0) as u32;
        self.base[f] + k + if behind { self.behind } else { 0 }
    }
}

fn quad(indices: &mut Vec<u32>, [p0, p1, p2, p3]: [u32; 4]) {
    indices.extend_from_slice(&[p0, p1, p2, p0, p2, p3]);
}

impl EdgeMesh {
    /// Builds the static mesh of `caster` under `scheme` (`Auto` resolved
    /// by [`Caster::resolve`]), positions and planes of its current pose.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster, Scheme};
    /// use shadow_volume::volume::edge_mesh::EdgeMesh;
    /// let caster = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    /// let robust = EdgeMesh::new(&caster, Scheme::Robust)?;
    /// assert_eq!((robust.vertex_count(), robust.triangle_count()), (72, 96)); // 6F, 8F
    /// assert_eq!(robust.side_quads(), 36); // two per edge
    /// # Ok::<(), shadow_volume::volume::edge_mesh::EdgeMeshError>(())
    /// ```
    pub fn new(caster: &Caster, scheme: Scheme) -> Result<Self, EdgeMeshError> {
        let adj = caster.adjacency();
        let scheme = match caster.resolve(scheme) {
            Scheme::Robust => Scheme::Robust,
            _ => Scheme::Closed,
        };
        let robust = scheme == Scheme::Robust;
        let copies = if robust { 2 } else { 1 };
        let nf = adj.face_count();
        let nv = adj.vertex_count();

        // counting pass: faces kept, pairs, leftovers, always-extruded vertices
        let mut base = vec![NO_INDEX; nf];
        let mut faces = 0usize;
        for (f, b) in base.iter_mut().enumerate() {
            if !adj.is_degenerate(f) {
                *b = u32::try_from(3 * faces).unwrap_or(NO_INDEX);
                faces += 1;
            }
        }
        let (mut pairs, mut rest) = (Vec::new(), Vec::new());
        let (mut npairs, mut nrest) = (0usize, 0usize);
        let mut needs_always = vec![false; nv];
        for e in 0..adj.edge_count() {
            split_fan(adj, e, &mut pairs, &mut rest);
            npairs += pairs.len();
            nrest += rest.len();
            for &h in &rest {
                if let Some((a, b)) = adj.endpoints(h) {
                    needs_always[a as usize] = true;
                    needs_always[b as usize] = true;
                }
            }
        }
        let far = !robust && nrest > 0;
        if far {
            for (f, t) in adj.triangles().iter().enumerate() {
                if !adj.is_degenerate(f) {
                    t.iter().for_each(|&w| needs_always[w as usize] = true);
                }
            }
        }
        let always_count = needs_always.iter().filter(|&&x| x).count();
        let copy_vertices = 3 * faces * copies;
        let vertices = copy_vertices + always_count;
        let side_quads = (npairs + nrest) * copies;
        let far_cap = if far { faces } else { 0 };
        let index_count = 6 * side_quads + 3 * (faces * copies + far_cap);
        if vertices >= NO_INDEX as usize || index_count > u32::MAX as usize {
            return Err(EdgeMeshError::TooLarge {
                vertices,
                indices: index_count,
            });
        }

        // vertices: lit copies, behind copies, always-extruded
        let planes = caster.planes().planes();
        let pos = adj.positions();
        let mut sources = Vec::with_capacity(vertices);
        for _ in 0..copies {
            for (f, t) in adj.triangles().iter().enumerate() {
                if !adj.is_degenerate(f) {
                    sources.extend(t.iter().map(|&w| [w, f as u32]));
                }
            }
        }
        let mut always = vec![NO_INDEX; nv];
        for (w, _) in needs_always.iter().enumerate().filter(|(_, &x)| x) {
            always[w] = sources.len() as u32;
            sources.push([w as u32, NO_INDEX]);
        }
        let vertices: Vec<EdgeMeshVertex> = sources
            .iter()
            .enumerate()
            .map(|(i, &[w, f])| EdgeMeshVertex {
                position: pos.get(w as usize).copied().unwrap_or_default().to_array(),
                role: if f == NO_INDEX {
                    ROLE_ALWAYS_EXTRUDED
                } else if i >= 3 * faces {
                    ROLE_FINITE_WHEN_BEHIND
                } else {
                    ROLE_FINITE_WHEN_LIT
                },
                plane: planes.get(f as usize).copied().unwrap_or([0.0; 4]),
            })
            .collect();

        let build = Build {
            adj,
            robust,
            base,
            behind: (3 * faces) as u32,
            always,
        };
        let mut indices = Vec::with_capacity(index_count);
        for e in 0..adj.edge_count() {
            split_fan(adj, e, &mut pairs, &mut rest);
            let [u, v] = adj.edges()[e];
            for &[f, g] in &pairs {
                let c = |h, w, b| build.copy(h, w, b);
                quad(
                    &mut indices,
                    [
                        c(f, v, false),
                        c(f, u, false),
                        c(g, u, false),
                        c(g, v, false),
                    ],
                );
                if build.robust {
                    quad(
                        &mut indices,
                        [c(g, v, true), c(g, u, true), c(f, u, true), c(f, v, true)],
                    );
                }
            }
            for &h in &rest {
                let (a, b) = adj.endpoints(h).unwrap_or((u, v));
                let (ax, bx) = (build.always[a as usize], build.always[b as usize]);
                // Rotated so that the triangles start where the CPU's do
                // (`volume::extrude`): a face running `u → v` (m > 0 when
                // lit) at its own copy, one running `v → u` (m < 0) at
                // infinity; the behind copy the other way round.
                let forward = a == u;
                let (bf, af) = (build.copy(h, b, false), build.copy(h, a, false));
                quad(
                    &mut indices,
                    if forward {
                        [bf, af, ax, bx]
                    } else {
                        [ax, bx, bf, af]
                    },
                );
                if build.robust {
                    let (at, bt) = (build.copy(h, a, true), build.copy(h, b, true));
                    quad(
                        &mut indices,
                        if forward {
                            [bx, ax, at, bt]
                        } else {
                            [at, bt, bx, ax]
                        },
                    );
                }
            }
        }
        let sides_end = indices.len() as u32;
        for f in 0..nf {
            if !adj.is_degenerate(f) {
                let b = build.base[f];
                indices.extend_from_slice(&[b, b + 1, b + 2]);
            }
        }
        if far {
            for (f, t) in adj.triangles().iter().enumerate() {
                if !adj.is_degenerate(f) {
                    let [a, b, c] = t.map(|w| build.always[w as usize]);
                    indices.extend_from_slice(&[a, c, b]);
                }
            }
        }
        let caps_end = indices.len() as u32;
        if robust {
            for f in 0..nf {
                if !adj.is_degenerate(f) {
                    let b = build.base[f] + build.behind;
                    indices.extend_from_slice(&[b, b + 1, b + 2]);
                }
            }
        }
        let end = indices.len() as u32;
        debug_assert_eq!(indices.len(), index_count);
        Ok(Self {
            vertices,
            indices,
            scheme,
            sides: 0..sides_end,
            caps: sides_end..caps_end,
            reversed_caps: caps_end..end,
            side_quads,
            sources,
            far_cap,
            topology: [nv, nf],
        })
    }

    /// Applies the caster's current pose (after
    /// [`Caster::set_positions`]): positions and planes updated in place,
    /// same topology. The caster must be the one the mesh was built from
    /// (or a clone): another topology is ignored where it does not fit —
    /// use [`EdgeMesh::try_refit`] to be told.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster, Scheme};
    /// use shadow_volume::volume::edge_mesh::EdgeMesh;
    /// let cube = shapes::cube(Vec3::ZERO, Vec3::ONE);
    /// let mut caster = Caster::new(&cube);
    /// let mut mesh = EdgeMesh::new(&caster, Scheme::Closed)?;
    /// let moved: Vec<Vec3> = cube.positions().iter().map(|p| *p * 2.0).collect();
    /// caster.set_positions(&moved).unwrap();
    /// mesh.refit(&caster);
    /// assert_eq!(mesh, EdgeMesh::new(&caster, Scheme::Closed)?);
    /// # Ok::<(), shadow_volume::volume::edge_mesh::EdgeMeshError>(())
    /// ```
    pub fn refit(&mut self, caster: &Caster) {
        let pos = caster.adjacency().positions();
        let planes = caster.planes().planes();
        for (v, &[w, f]) in self.vertices.iter_mut().zip(&self.sources) {
            if let Some(p) = pos.get(w as usize) {
                v.position = p.to_array();
            }
            if let Some(p) = planes.get(f as usize) {
                v.plane = *p;
            }
        }
    }

    /// [`EdgeMesh::refit`], refusing a caster whose welded vertex or face
    /// count differs from the one the mesh was built from (nothing
    /// changes then).
    ///
    /// See [`EdgeMeshError`] for an example.
    pub fn try_refit(&mut self, caster: &Caster) -> Result<(), EdgeMeshError> {
        self.check_topology(caster)?;
        self.refit(caster);
        Ok(())
    }

    /// Whether `caster` has the welded vertex and face counts this mesh was
    /// built from.
    pub(crate) fn check_topology(&self, caster: &Caster) -> Result<(), EdgeMeshError> {
        let adj = caster.adjacency();
        let found = [adj.vertex_count(), adj.face_count()];
        if found != self.topology {
            return Err(EdgeMeshError::CasterMismatch {
                expected_vertices: self.topology[0],
                expected_faces: self.topology[1],
                found_vertices: found[0],
                found_faces: found[1],
            });
        }
        Ok(())
    }

    /// Per vertex: `[welded vertex, face]` (`NO_INDEX` face for the
    /// always-extruded ones).
    pub(crate) fn sources(&self) -> &[[u32; 2]] {
        &self.sources
    }

    /// Number of vertices.
    ///
    /// See [`EdgeMesh::new`] for an example.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.vertices.len()
    }

    /// Number of triangles (zero-area ones included).
    ///
    /// See [`EdgeMesh::new`] for an example.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Number of edge quads.
    ///
    /// See [`EdgeMesh::new`] for an example.
    #[must_use]
    pub fn side_quads(&self) -> usize {
        self.side_quads
    }

    /// Triangles of the closed scheme's far cap (every face reversed on
    /// always-extruded vertices, at the end of [`EdgeMesh::caps`]): 0
    /// unless the mesh has boundary or unbalanced non-manifold edges.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster, Scheme};
    /// use shadow_volume::volume::edge_mesh::EdgeMesh;
    /// let grid = Caster::new(&shapes::grid(Vec3::ZERO, Vec3::X, Vec3::Y, 2, 2));
    /// assert_eq!(EdgeMesh::new(&grid, Scheme::Closed)?.far_cap_triangles(), 8);
    /// assert_eq!(EdgeMesh::new(&grid, Scheme::Robust)?.far_cap_triangles(), 0);
    /// # Ok::<(), shadow_volume::volume::edge_mesh::EdgeMeshError>(())
    /// ```
    #[must_use]
    pub fn far_cap_triangles(&self) -> usize {
        self.far_cap
    }

    /// Size in bytes of the vertex and index buffers.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster, Scheme};
    /// use shadow_volume::volume::edge_mesh::EdgeMesh;
    /// let m = EdgeMesh::new(&Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE)), Scheme::Closed)?;
    /// assert_eq!(m.byte_size(), 36 * 32 + 48 * 3 * 4);
    /// # Ok::<(), shadow_volume::volume::edge_mesh::EdgeMeshError>(())
    /// ```
    #[must_use]
    pub fn byte_size(&self) -> usize {
        self.vertices.len() * std::mem::size_of::<EdgeMeshVertex>() + self.indices.len() * 4
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertex_layout_matches_the_wgsl_struct() {
        assert_eq!(std::mem::size_of::<EdgeMeshVertex>(), 32);
        assert_eq!(std::mem::align_of::<EdgeMeshVertex>(), 4);
        assert_eq!(std::mem::offset_of!(EdgeMeshVertex, position), 0);
        assert_eq!(std::mem::offset_of!(EdgeMeshVertex, role), 12);
        assert_eq!(std::mem::offset_of!(EdgeMeshVertex, plane), 16);
    }
}
