//! Refitting from the engine's own positions: which input vertex each
//! edge-mesh vertex reads ([`RefitSources`], built once), and the
//! arithmetic the GPU refit (`render::GpuRefit`, WGSL `cs_refit`) does,
//! on the CPU ([`refit_plane`] per face, [`emulate_refit`] for an edge
//! mesh) — the twin its read-back is compared with.
//!
//! A welded vertex reads the first input vertex welded into it (what
//! [`Caster::set_positions`] keeps), so the engine's buffer is indexed as
//! the mesh the caster was built from. Each vertex's plane is its face's,
//! `n = (b − a) × (c − a)`, `d = −n·a`, in `f32` (the GPU has no `f64`):
//! coarser than the caster's planes (`f64`, rounded), which only moves
//! near-ties of the facing, and the same for every copy of a face, so the
//! extruded mesh stays closed whatever the pose.

use glam::Vec3;

use crate::mesh::{StridedPositions, NO_INDEX};
use crate::volume::edge_mesh::quads::{EdgeMesh, EdgeMeshError, EdgeMeshVertex};
use crate::volume::per_mesh::caster::{Caster, PoseError};

/// Per edge-mesh vertex, the input vertex its position comes from and its
/// face; per face, its three input vertices: what a GPU refit uploads once
/// per caster.
///
/// See [`emulate_refit`] for an example.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RefitSources {
    /// Per edge-mesh vertex: `[input vertex, face]`, the face
    /// [`NO_INDEX`] for an always-extruded vertex (no plane).
    pub vertices: Vec<[u32; 2]>,
    /// Per caster face: its input vertices `a, b, c`.
    pub faces: Vec<[u32; 3]>,
    /// The largest input vertex read (`None` for an empty mesh): the
    /// engine's buffer must hold at least this many plus one.
    pub max_input: Option<u32>,
}

impl RefitSources {
    /// The sources of `mesh`, built from `caster`.
    ///
    /// # Errors
    ///
    /// [`EdgeMeshError::CasterMismatch`] when `caster` is not the one (or
    /// of the topology) the mesh was built from.
    pub fn new(mesh: &EdgeMesh, caster: &Caster) -> Result<Self, EdgeMeshError> {
        mesh.check_topology(caster)?;
        let adj = caster.adjacency();
        let remap = &adj.weld().remap;
        // the first input vertex of each welded one
        let mut first = vec![NO_INDEX; adj.vertex_count()];
        for (i, &w) in remap.iter().enumerate().rev() {
            if let Some(slot) = first.get_mut(w as usize) {
                *slot = i as u32;
            }
        }
        let input = |w: u32| first.get(w as usize).copied().unwrap_or(NO_INDEX);
        let faces: Vec<[u32; 3]> = adj.triangles().iter().map(|t| t.map(input)).collect();
        let vertices: Vec<[u32; 2]> = mesh.sources().iter().map(|&[w, f]| [input(w), f]).collect();
        let max_input = vertices
            .iter()
            .map(|v| v[0])
            .chain(faces.iter().flatten().copied())
            .filter(|&v| v != NO_INDEX)
            .max();
        Ok(Self {
            vertices,
            faces,
            max_input,
        })
    }
}

/// What the GPU refit writes into `mesh`'s vertices for the pose
/// `positions` (one per input vertex of the caster's mesh, as the engine's
/// buffer holds them): each vertex's position, and its face's `f32` plane
/// in the shader's order of operations (Rust does not fuse them into
/// FMAs; a GPU may, by an ulp). Roles are kept.
///
/// # Errors
///
/// [`PoseError::WrongLength`] when `positions` holds fewer vertices than
/// the sources read, [`PoseError::NonFinite`] for a position that is not
/// finite.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::{shapes, StridedPositions}, watertight, Caster, Light, Scheme};
/// use shadow_volume::volume::edge_mesh::{emulate, emulate_refit, EdgeMesh, RefitSources};
/// let torus = shapes::torus(Vec3::ZERO, 2.0, 0.5, 16, 8);
/// let caster = Caster::new(&torus);
/// let mut mesh = EdgeMesh::new(&caster, Scheme::Closed)?;
/// let sources = RefitSources::new(&mesh, &caster)?;
/// // a new pose, as an engine's skinning would leave it
/// let pose: Vec<Vec3> = torus.positions().iter().map(|p| *p * 1.5 + Vec3::Z).collect();
/// let bytes: &[u8] = bytemuck::cast_slice(&pose);
/// mesh.vertices = emulate_refit(&mesh, &sources, StridedPositions::packed(bytes))?;
/// let out = emulate(&mesh, Light::point(Vec3::new(1.0, 2.0, 9.0))?).buffers();
/// assert!(watertight::check_closed(&out.positions, &out.indices).is_watertight());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn emulate_refit(
    mesh: &EdgeMesh,
    sources: &RefitSources,
    positions: StridedPositions<'_>,
) -> Result<Vec<EdgeMeshVertex>, PoseError> {
    let needed = sources.max_input.map_or(0, |m| m as usize + 1);
    if positions.len() < needed {
        return Err(PoseError::WrongLength {
            expected: needed,
            found: positions.len(),
        });
    }
    let at = |v: u32| -> Result<Vec3, PoseError> {
        let p = positions.get(v as usize).unwrap_or(Vec3::NAN);
        if p.is_finite() {
            Ok(p)
        } else {
            Err(PoseError::NonFinite { vertex: v as usize })
        }
    };
    let mut out = mesh.vertices.clone();
    for (v, &[input, face]) in out.iter_mut().zip(&sources.vertices) {
        v.position = at(input)?.to_array();
        let Some(&[ia, ib, ic]) = sources.faces.get(face as usize) else {
            continue; // always extruded: no plane
        };
        v.plane = refit_plane(at(ia)?, at(ib)?, at(ic)?);
    }
    Ok(out)
}

/// The plane a GPU refit gives the face `(a, b, c)`: `n = (b − a) × (c − a)`,
/// `d = −n·a`, in `f32`, in the shader's order of operations (`cs_refit`).
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::volume::edge_mesh::refit_plane;
/// assert_eq!(refit_plane(Vec3::ZERO, Vec3::X, Vec3::Y), [0.0, 0.0, 1.0, -0.0]);
/// ```
#[must_use]
pub fn refit_plane(a: Vec3, b: Vec3, c: Vec3) -> [f32; 4] {
    let (e, f) = (b - a, c - a);
    let nx = e.y * f.z - e.z * f.y;
    let ny = e.z * f.x - e.x * f.z;
    let nz = e.x * f.y - e.y * f.x;
    let d = -(nx * a.x + ny * a.y + nz * a.z);
    [nx, ny, nz, d]
}
