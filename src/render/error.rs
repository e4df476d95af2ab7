//! [`RenderError`]: everything the renderer can fail with.

/// Why the renderer could not start or could not render a frame.
///
/// ```
/// use shadow_volume::render::RenderError;
/// let e = RenderError::InvalidFrame("the image is 0×0".into());
/// assert_eq!(e.to_string(), "invalid frame: the image is 0×0");
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// No backend produced a usable adapter.
    #[error("no GPU adapter found (tried {tried}); {hint}")]
    NoAdapter {
        /// What was tried, and why each failed.
        tried: String,
        /// What to install or set (names the Debian package
        /// `mesa-vulkan-drivers`).
        hint: String,
    },
    /// A renderer option or the `SHADOW_VOLUME_BACKEND` variable is not
    /// usable.
    #[error("renderer configuration: {0}")]
    Config(String),
    /// The device could not be created, reported an error, or was lost.
    #[error("GPU device error: {0}")]
    Device(String),
    /// Mapping or waiting for a readback buffer failed.
    #[error("readback failed: {0}")]
    Readback(String),
    /// The frame's data is inconsistent (sizes, indices, non-finite values).
    #[error("invalid frame: {0}")]
    InvalidFrame(String),
    /// An image, map, buffer or count is beyond what this device (or a
    /// `u32` index) allows: nothing was allocated.
    #[error("beyond this device's limits: {0}")]
    ExceedsLimit(String),
    /// GPU resources were used with, or refitted by, data of another
    /// upload (another caster, another vertex or face count).
    #[error("upload mismatch: {0}")]
    WrongUpload(String),
    /// A point light lies on a vertex of a caster: its volume is undefined
    /// (the CPU builder's `VolumeError::LightAtVertex`).
    #[error("the point light lies on a vertex of the caster; its volume is undefined")]
    LightOnVertex,
    /// The adapter lacks what a path needs (the compute path: compute
    /// shaders, indirect draws, storage buffers).
    #[error("unsupported on this adapter: {0}")]
    Unsupported(String),
    /// A compute-built volume did not fit its output buffer: nothing was
    /// drawn (see `render::ComputeCapacity`).
    #[error("the compute output's {part} asked for {requested} triangles; it holds {capacity}")]
    ComputeOverflow {
        /// Which region: `sides`, `light cap`, `reversed light cap`, `dark cap`.
        part: &'static str,
        /// Triangles asked for.
        requested: u32,
        /// Triangles it holds.
        capacity: u32,
    },
    /// A light brought into a caster's model space
    /// ([`Placement::light_in_model`](crate::Placement::light_in_model)) is
    /// not usable there.
    #[error("the light in the caster's model space: {0}")]
    Light(#[from] crate::light::LightError),
    /// A PNG could not be written.
    #[error("image output failed: {0}")]
    Image(String),
}
