//! Validated triangle meshes: positions plus `u32` index triples.
//!
//! Every other stage of the crate takes a [`Mesh`], so the checks that make
//! the later stages panic-free happen once, here: indices in range, finite
//! coordinates, an index count divisible by three, and no more vertices than
//! a `u32` can address.

use glam::Vec3;

/// "No such index": the one sentinel the crate uses wherever a `u32` index
/// slot may be empty (a boundary half-edge's twin, an unassigned vertex id,
/// a pixel that hits nothing). It is never a valid index: a [`Mesh`] has at
/// most `u32::MAX` vertices, numbered below it.
///
/// ```
/// use shadow_volume::mesh::{NO_INDEX, NO_TWIN};
/// assert_eq!(NO_TWIN, NO_INDEX);
/// ```
pub const NO_INDEX: u32 = u32::MAX;

/// Why a set of positions and indices is not a valid [`Mesh`].
///
/// Every variant carries the index of the offending element so the caller can
/// find it in their own buffers.
///
/// ```
/// use shadow_volume::{Mesh, MeshError};
/// let err = Mesh::from_slices(&[[0.0, f32::INFINITY, 0.0]], &[]).unwrap_err();
/// assert!(matches!(err, MeshError::NonFiniteCoordinate { vertex: 0, axis: 1, .. }));
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// A flat index buffer whose length is not a multiple of three.
    #[error("index count {len} is not a multiple of 3")]
    IndexCountNotMultipleOfThree {
        /// Length of the flat index buffer.
        len: usize,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error("triangle {triangle} corner {corner} refers to vertex {index}, but there are only {vertex_count} vertices")]
    IndexOutOfRange {
        /// Triangle number (flat index position / 3).
        triangle: usize,
        /// Corner within the triangle, 0..3.
        corner: usize,
        /// The out-of-range index.
        index: u32,
        /// Number of vertices in the mesh.
        vertex_count: usize,
    },
    /// A position with a NaN or infinite coordinate.
    #[error("vertex {vertex} has a non-finite coordinate {value} on axis {axis}")]
    NonFiniteCoordinate {
        /// Vertex number.
        vertex: usize,
        /// 0 = x, 1 = y, 2 = z.
        axis: usize,
        /// The offending value.
        value: f32,
    },
    /// More vertices than `u32` indices can address.
    #[error("{count} vertices cannot be addressed by u32 indices")]
    TooManyVertices {
        /// Number of vertices given.
        count: usize,
    },
    /// A strided vertex layout whose position (12 bytes at `offset`) does
    /// not fit in its `stride`-byte record.
    #[error("a 12-byte position at offset {offset} does not fit in a {stride}-byte vertex")]
    VertexLayout {
        /// Bytes per vertex record.
        stride: usize,
        /// Where the position starts in a record.
        offset: usize,
    },
}

/// A triangle mesh: positions and counter-clockwise index triples.
///
/// Counter-clockwise (seen from outside) is the front side. The mesh is
/// validated on construction; it may be empty, and it may be open,
/// non-manifold or contain degenerate triangles — those are properties the
/// later stages measure, not input errors.
///
/// ```
/// use shadow_volume::Mesh;
/// let mesh = Mesh::from_slices(
///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
///     &[0, 1, 2],
/// )?;
/// assert_eq!(mesh.triangles().len(), 1);
/// # Ok::<(), shadow_volume::MeshError>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Validates and takes ownership of positions and triangles.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{Mesh, MeshError};
    /// let err = Mesh::new(vec![Vec3::ZERO], vec![[0, 0, 1]]).unwrap_err();
    /// assert!(matches!(err, MeshError::IndexOutOfRange { triangle: 0, corner: 2, .. }));
    /// ```
    pub fn new(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        validate_positions(&positions)?;
        validate_triangles(&triangles, positions.len())?;
        Ok(Self {
            positions,
            triangles,
        })
    }

    /// Builds a mesh from `[f32; 3]` positions and a flat index buffer.
    ///
    /// ```
    /// use shadow_volume::{Mesh, MeshError};
    /// let err = Mesh::from_slices(&[[0.0; 3]], &[0, 0]).unwrap_err();
    /// assert_eq!(err, MeshError::IndexCountNotMultipleOfThree { len: 2 });
    /// ```
    pub fn from_slices(positions: &[[f32; 3]], indices: &[u32]) -> Result<Self, MeshError> {
        let positions: Vec<Vec3> = positions.iter().map(|p| Vec3::from_array(*p)).collect();
        Self::new(positions, triangles_from_flat(indices)?)
    }

    /// Builds a mesh from `Vec3` positions and a flat index buffer.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::Mesh;
    /// let mesh = Mesh::from_vec3_slices(&[Vec3::ZERO, Vec3::X, Vec3::Y], &[0, 1, 2])?;
    /// assert_eq!(mesh.positions().len(), 3);
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    pub fn from_vec3_slices(positions: &[Vec3], indices: &[u32]) -> Result<Self, MeshError> {
        Self::new(positions.to_vec(), triangles_from_flat(indices)?)
    }

    /// Builds a mesh from `Vec3` positions and index triples.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::Mesh;
    /// let mesh = Mesh::from_triangles(&[Vec3::ZERO, Vec3::X, Vec3::Y], &[[0, 1, 2]])?;
    /// assert_eq!(mesh.triangles(), &[[0, 1, 2]]);
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    pub fn from_triangles(positions: &[Vec3], triangles: &[[u32; 3]]) -> Result<Self, MeshError> {
        Self::new(positions.to_vec(), triangles.to_vec())
    }

    /// The vertex positions.
    ///
    /// ```
    /// # use shadow_volume::Mesh;
    /// assert!(Mesh::default().positions().is_empty());
    /// ```
    #[must_use]
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// The triangles, counter-clockwise front.
    ///
    /// ```
    /// # use shadow_volume::Mesh;
    /// assert!(Mesh::default().triangles().is_empty());
    /// ```
    #[must_use]
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Consumes the mesh, returning its buffers.
    ///
    /// ```
    /// # use shadow_volume::Mesh;
    /// let (positions, triangles) = Mesh::default().into_parts();
    /// assert!(positions.is_empty() && triangles.is_empty());
    /// ```
    #[must_use]
    pub fn into_parts(self) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        (self.positions, self.triangles)
    }

    /// Appends another mesh, offsetting its indices.
    ///
    /// Fails with [`MeshError::TooManyVertices`] (leaving `self` unchanged)
    /// if the combined vertex count no longer fits `u32`.
    ///
    /// ```
    /// # use shadow_volume::Mesh;
    /// let tri = Mesh::from_slices(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[0, 1, 2])?;
    /// let mut both = tri.clone();
    /// both.append(&tri)?;
    /// assert_eq!(both.triangles()[1], [3, 4, 5]);
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    pub fn append(&mut self, other: &Mesh) -> Result<(), MeshError> {
        let total = self.positions.len() + other.positions.len();
        if total > u32::MAX as usize {
            return Err(MeshError::TooManyVertices { count: total });
        }
        let offset = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
        );
        Ok(())
    }

    /// Axis-aligned bounds `(min, max)` of the vertices referenced by a
    /// triangle, or `None` for a mesh without triangles.
    ///
    /// ```
    /// # use shadow_volume::Mesh;
    /// # use glam::Vec3;
    /// let tri = Mesh::from_slices(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[0, 1, 2])?;
    /// assert_eq!(tri.bounds(), Some((Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0))));
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    #[must_use]
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut it = self.triangles.iter().flatten();
        let first = self.positions[*it.next()? as usize];
        let (mut lo, mut hi) = (first, first);
        for &i in it {
            let p = self.positions[i as usize];
            lo = lo.min(p);
            hi = hi.max(p);
        }
        Some((lo, hi))
    }
}

pub(super) fn triangles_from_flat(indices: &[u32]) -> Result<Vec<[u32; 3]>, MeshError> {
    if !indices.len().is_multiple_of(3) {
        return Err(MeshError::IndexCountNotMultipleOfThree { len: indices.len() });
    }
    Ok(indices
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect())
}

fn validate_positions(positions: &[Vec3]) -> Result<(), MeshError> {
    if positions.len() > u32::MAX as usize {
        return Err(MeshError::TooManyVertices {
            count: positions.len(),
        });
    }
    for (vertex, p) in positions.iter().enumerate() {
        if !p.is_finite() {
            let axis = (0..3).find(|&a| !p[a].is_finite()).unwrap_or(0);
            return Err(MeshError::NonFiniteCoordinate {
                vertex,
                axis,
                value: p[axis],
            });
        }
    }
    Ok(())
}

fn validate_triangles(triangles: &[[u32; 3]], vertex_count: usize) -> Result<(), MeshError> {
    for (triangle, t) in triangles.iter().enumerate() {
        for (corner, &index) in t.iter().enumerate() {
            if index as usize >= vertex_count {
                return Err(MeshError::IndexOutOfRange {
                    triangle,
                    corner,
                    index,
                    vertex_count,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_non_finite_with_position() {
        let err = Mesh::from_slices(&[[0.0, 0.0, 0.0], [0.0, f32::NAN, 0.0]], &[]).unwrap_err();
        assert!(matches!(
            err,
            MeshError::NonFiniteCoordinate {
                vertex: 1,
                axis: 1,
                ..
            }
        ));
    }

    #[test]
    fn empty_mesh_is_valid() {
        let m = Mesh::from_slices(&[], &[]).unwrap();
        assert!(m.triangles().is_empty());
        assert_eq!(m.bounds(), None);
    }
}
