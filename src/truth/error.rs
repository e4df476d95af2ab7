//! Why a ground truth cannot be set up.

/// Why a ground truth cannot be set up.
///
/// ```
/// use shadow_volume::truth::TruthError;
/// let e = TruthError::EmptyImage { width: 0, height: 5 };
/// assert_eq!(e.to_string(), "the image is 0×5; both sides must be at least 1");
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum TruthError {
    /// A side of the image is 0.
    #[error("the image is {width}×{height}; both sides must be at least 1")]
    EmptyImage {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
    },
    /// The view-projection matrix or its inverse is not finite.
    #[error("the view-projection matrix is singular or not finite")]
    SingularView,
    /// Per-triangle or per-object data does not match the triangles.
    #[error("{what}: expected {expected} entries, got {got}")]
    LengthMismatch {
        /// Which input.
        what: &'static str,
        /// The length it should have.
        expected: usize,
        /// The length it has.
        got: usize,
    },
    /// A scene triangle or a volume triangle refers to a missing vertex.
    #[error("{what} triangle {triangle} refers to vertex {index}, beyond the {vertices} given")]
    IndexOutOfRange {
        /// `scene` or `volume`.
        what: &'static str,
        /// The triangle number.
        triangle: usize,
        /// The bad index.
        index: u32,
        /// The number of vertices.
        vertices: usize,
    },
}
