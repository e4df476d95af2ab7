//! Meshes and their primitives: modes TRIANGLES, TRIANGLE_STRIP
//! (`pᵢ = {vᵢ, vᵢ₊₁₊ᵢ﹪₂, vᵢ₊₂₋ᵢ﹪₂}`) and TRIANGLE_FAN (`pᵢ = {vᵢ₊₁, vᵢ₊₂, v₀}`)
//! become counter-clockwise triangle lists; points, lines and primitives
//! without POSITION are skipped. Each mesh is decoded once and cached for
//! all its instances.

use ::gltf::json;
use json::mesh::{Mode, Semantic};
use json::validation::Checked;

use super::accessor::{data, AccessorReader, Fault};
use crate::io::load::{LoadError, LoadLimits};
use crate::mesh::{Mesh, MeshError};

/// Decodes primitives, caching each (they are shared by every instance).
pub(super) struct Decoder<'a> {
    root: &'a json::Root,
    accessors: AccessorReader<'a>,
    /// The limits, also read by the instancer.
    pub(super) limits: &'a LoadLimits,
    /// Per mesh, per primitive: `None` once skipped (points, lines).
    cache: Vec<Option<Vec<Option<Mesh>>>>,
    /// Vertices and triangles of every primitive decoded so far (each mesh
    /// once): checked against the limits, with the next primitive's counts,
    /// before that primitive's triangles are allocated.
    vertices: usize,
    triangles: usize,
}

impl<'a> Decoder<'a> {
    pub(super) fn new(
        root: &'a json::Root,
        accessors: AccessorReader<'a>,
        limits: &'a LoadLimits,
    ) -> Self {
        Self {
            root,
            accessors,
            limits,
            cache: vec![None; root.meshes.len()],
            vertices: 0,
            triangles: 0,
        }
    }
}

impl Decoder<'_> {
    /// The decoded primitives of mesh `m`.
    pub(super) fn mesh(&mut self, m: usize) -> Result<&[Option<Mesh>], LoadError> {
        let cached = matches!(self.cache.get(m), Some(Some(_)));
        if !cached {
            let root = self.root;
            let mesh = root
                .meshes
                .get(m)
                .ok_or_else(|| LoadError::Gltf(format!("mesh {m} does not exist")))?;
            let mut prims = Vec::with_capacity(mesh.primitives.len());
            for (p, prim) in mesh.primitives.iter().enumerate() {
                let decoded = self.primitive(prim).map_err(|f| match f {
                    Fault::Data(reason) => LoadError::Primitive {
                        mesh: m,
                        primitive: p,
                        reason,
                    },
                    Fault::Load(LoadError::InvalidMesh(source)) => LoadError::InvalidPrimitive {
                        mesh: m,
                        primitive: p,
                        source,
                    },
                    Fault::Load(e) => e,
                })?;
                prims.push(decoded);
            }
            if let Some(slot) = self.cache.get_mut(m) {
                *slot = Some(prims);
            }
        }
        match self.cache.get(m) {
            Some(Some(prims)) => Ok(prims),
            _ => Err(LoadError::Gltf(format!("mesh {m} does not exist"))),
        }
    }

    /// One primitive as a mesh in its own space, or `None` if skipped.
    /// Validation failures come back as `Fault::Load(InvalidMesh)`.
    fn primitive(&mut self, prim: &json::mesh::Primitive) -> Result<Option<Mesh>, Fault> {
        let mode = match prim.mode {
            Checked::Valid(Mode::Triangles) => Mode::Triangles,
            Checked::Valid(Mode::TriangleStrip) => Mode::TriangleStrip,
            Checked::Valid(Mode::TriangleFan) => Mode::TriangleFan,
            Checked::Valid(Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip) => {
                return Ok(None)
            }
            Checked::Invalid => return data("unknown primitive mode"),
        };
        let Some(position) = prim.attributes.get(&Checked::Valid(Semantic::Positions)) else {
            return Ok(None); // the spec: skip a primitive without positions
        };
        let max_vertices = self.limits.max_vertices;
        let positions = self.accessors.positions(position, max_vertices)?;
        let indices: Vec<u32> = match &prim.indices {
            Some(index) => {
                let max_indices = self.limits.max_triangles.saturating_mul(3);
                self.accessors.indices(index, max_indices)?
            }
            None => {
                let n = u32::try_from(positions.len()).map_err(|_| {
                    Fault::Load(LoadError::InvalidMesh(MeshError::TooManyVertices {
                        count: positions.len(),
                    }))
                })?;
                (0..n).collect()
            }
        };
        let triangle_count = match mode {
            Mode::Triangles => indices.len() / 3,
            _ => indices.len().saturating_sub(2),
        };
        // Everything read so far is sized by bytes present in the file (or
        // by the file-wide zero-fill budget); the triangles are sized by
        // counts, checked first against the limits for the whole file.
        self.limits.check(
            self.vertices.saturating_add(positions.len()),
            self.triangles.saturating_add(triangle_count),
        )?;
        let mut triangles = Vec::with_capacity(triangle_count);
        match mode {
            Mode::Triangles => {
                if !indices.len().is_multiple_of(3) {
                    return Err(Fault::Load(LoadError::InvalidMesh(
                        MeshError::IndexCountNotMultipleOfThree { len: indices.len() },
                    )));
                }
                triangles.extend(indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
            }
            Mode::TriangleStrip => {
                // p_i = {v_i, v_{i+(1+i%2)}, v_{i+(2-i%2)}}
                triangles.extend(indices.windows(3).enumerate().map(|(i, w)| {
                    if i % 2 == 0 {
                        [w[0], w[1], w[2]]
                    } else {
                        [w[0], w[2], w[1]]
                    }
                }));
            }
            _ => {
                // p_i = {v_{i+1}, v_{i+2}, v_0}
                if let [first, rest @ ..] = indices.as_slice() {
                    triangles.extend(rest.windows(2).map(|w| [w[0], w[1], *first]));
                }
            }
        }
        self.vertices = self.vertices.saturating_add(positions.len());
        self.triangles = self.triangles.saturating_add(triangles.len());
        Mesh::new(positions, triangles)
            .map(Some)
            .map_err(|e| Fault::Load(LoadError::InvalidMesh(e)))
    }
}
