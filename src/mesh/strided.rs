//! Positions read in place from an engine's interleaved vertex buffer: a
//! byte slice, a stride and an offset, as meshoptimizer's vertex adapters
//! take them, so a [`Mesh`](crate::Mesh) or a caster's pose
//! ([`Caster::set_strided_positions`](crate::Caster::set_strided_positions))
//! is read without first gathering the positions into a `Vec<Vec3>`.

use glam::Vec3;

use super::indexed::{triangles_from_flat, Mesh, MeshError};

/// `len()` positions, each three little-endian `f32` at `offset` bytes into
/// its `stride`-byte record; the last record may end right after its
/// position. Any alignment.
///
/// ```
/// use shadow_volume::mesh::StridedPositions;
/// // position (12 bytes), then a normal (12) and a uv (8): 32-byte records
/// let mut bytes = vec![0u8; 64];
/// bytes[32..36].copy_from_slice(&2.5f32.to_le_bytes()); // x of vertex 1
/// let p = StridedPositions::new(&bytes, 32, 0)?;
/// assert_eq!(p.len(), 2);
/// assert_eq!(p.get(1), Some(glam::Vec3::new(2.5, 0.0, 0.0)));
/// assert!(StridedPositions::new(&bytes, 8, 0).is_err()); // a record shorter than a position
/// # Ok::<(), shadow_volume::MeshError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StridedPositions<'a> {
    bytes: &'a [u8],
    stride: usize,
    offset: usize,
    len: usize,
}

/// Bytes of one position.
const POSITION_BYTES: usize = 12;

impl<'a> StridedPositions<'a> {
    /// The positions of `bytes` laid out with `stride` and `offset`.
    ///
    /// # Errors
    ///
    /// [`MeshError::VertexLayout`] when a position does not fit in its
    /// record (`offset + 12 > stride`).
    ///
    /// See [`StridedPositions`] for an example.
    pub fn new(bytes: &'a [u8], stride: usize, offset: usize) -> Result<Self, MeshError> {
        if offset
            .checked_add(POSITION_BYTES)
            .is_none_or(|end| end > stride)
        {
            return Err(MeshError::VertexLayout { stride, offset });
        }
        let len = match bytes.len().checked_sub(offset + POSITION_BYTES) {
            Some(rest) => rest / stride + 1,
            None => 0,
        };
        Ok(Self {
            bytes,
            stride,
            offset,
            len,
        })
    }

    /// Tightly packed `[f32; 3]` positions (stride 12, offset 0).
    ///
    /// ```
    /// let p = shadow_volume::mesh::StridedPositions::packed(&[0u8; 36]);
    /// assert_eq!(p.len(), 3);
    /// ```
    #[must_use]
    pub fn packed(bytes: &'a [u8]) -> Self {
        Self {
            bytes,
            stride: POSITION_BYTES,
            offset: 0,
            len: bytes.len() / POSITION_BYTES,
        }
    }

    /// The number of positions.
    #[must_use]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Position `i`, or `None` past the end.
    #[must_use]
    pub fn get(&self, i: usize) -> Option<Vec3> {
        if i >= self.len {
            return None;
        }
        let at = i * self.stride + self.offset;
        let b = self.bytes.get(at..at + POSITION_BYTES)?;
        let f = |k: usize| f32::from_le_bytes([b[k], b[k + 1], b[k + 2], b[k + 3]]);
        Some(Vec3::new(f(0), f(4), f(8)))
    }

    /// Every position, in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = Vec3> + '_ {
        (0..self.len).map(|i| self.get(i).unwrap_or(Vec3::NAN))
    }
}

impl Mesh {
    /// Builds a mesh from positions read in place from an interleaved
    /// vertex buffer and a flat index buffer.
    ///
    /// ```
    /// use shadow_volume::{mesh::StridedPositions, Mesh};
    /// // three 20-byte vertices: a 4-byte colour, then the position
    /// let mut bytes = vec![0u8; 60];
    /// for (v, p) in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]].iter().enumerate() {
    ///     for (k, x) in p.iter().enumerate() {
    ///         bytes[20 * v + 4 + 4 * k..][..4].copy_from_slice(&x.to_le_bytes());
    ///     }
    /// }
    /// let mesh = Mesh::from_strided(StridedPositions::new(&bytes, 20, 4)?, &[0, 1, 2])?;
    /// assert_eq!(mesh.positions()[1], glam::Vec3::X);
    /// # Ok::<(), shadow_volume::MeshError>(())
    /// ```
    ///
    /// # Errors
    ///
    /// As [`Mesh::new`].
    pub fn from_strided(
        positions: StridedPositions<'_>,
        indices: &[u32],
    ) -> Result<Self, MeshError> {
        Self::new(positions.iter().collect(), triangles_from_flat(indices)?)
    }
}
