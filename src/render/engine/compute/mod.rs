//! The compute path of GPU-built volumes (Everitt and Kilgard 2002;
//! McGuire and Hughes 2004; Aldridge and Woods 2004): `upload.rs` the
//! caster once per mesh, `sizes.rs` the buffers' layouts and capacity,
//! `pass.rs` the pipelines and each light's output. The walkthrough and
//! the example are on [`ComputeVolumePass`].

pub(in crate::render) mod pass;
mod sizes;
mod upload;

pub use self::pass::{ComputeVolumePass, ComputeVolumes, COMPUTE_WGSL};
pub use self::sizes::{ComputeCapacity, ComputeCounts, COMPUTE_COUNTERS_SIZE, COMPUTE_PARAMS_SIZE};
pub use self::upload::ComputeCaster;
