//! The shadow volume of a mesh, one folder per lifetime. Start at
//! [`Caster`](crate::Caster) (once per mesh) and
//! [`VolumeBuilder`](crate::VolumeBuilder) (per light).
//!
//! | lifetime | where | what | follows |
//! |---|---|---|---|
//! | per mesh | `per_mesh/` | `caster.rs` ([`Caster`](crate::Caster): welded, in cluster order, refitted per pose), `planes.rs` ([`FacePlanes`] with proven error bounds), `clusters.rs` + `cluster_order.rs` ([`Clusters`]: one test per light decides a whole cluster), `fans.rs` ([`EdgeFaces`]) | Everitt and Kilgard 2002; Shewchuk 1997; Shirman and Abi-Ezzi 1993; Sander et al. 2000; meshoptimizer's cone culling |
//! | per light | `per_light/` | `facing.rs` (one [`Facing`](crate::Facing) per face, three [`Precision`](crate::Precision)s), `cluster_facing.rs`, `silhouette.rs` (closed / robust [`Scheme`](crate::Scheme)), `extrude.rs` (`w = 0`), `caps/`, `builder.rs` (the stages in order), `sink.rs` ([`VolumeSink`], [`VolumeBuffers`]) | Aldridge and Woods 2004; Stich, Wächter and Keller 2007; Doom 3; lyon's `GeometryBuilder` |
//! | per view | `per_view/` | [`Method`](crate::Method) per caster (none / z-pass / z-fail), [`Camera`], [`build_for_view`], the cap depth bias | McGuire et al. 2003; Doom 3 |
//! | many lights | `lights.rs` | `build_lights`, `LightBatch` (feature `parallel`) | — |
//! | per frame | `batch.rs` | many casters' volumes in one buffer pair, in draw order ([`VolumeBatch`]) | — |
//! | per mesh, any light | [`edge_mesh`] | the static edge-quad mesh a vertex shader extrudes; its CPU emulation | McGuire and Hughes 2004; Brabec and Seidel 2003 |
//!
//! Per light reads per mesh, per view reads both, never the other way
//! (`tests/layout.rs`). The words every stage shares — [`Facing`](crate::Facing),
//! [`ClusterState`], [`Precision`](crate::Precision), [`Scheme`](crate::Scheme),
//! [`Caps`], [`Method`](crate::Method) — live in one file of their own
//! (`src/vocabulary.rs`). Large meshes split their work over both cores
//! with `parallel` through one threshold and one fork (`src/split.rs`);
//! every output is bit for bit the one-core one. Depends on `mesh`,
//! `light` and `predicates`, never on the verifier, the ground truth or
//! the renderer that check it.

pub(crate) mod batch;
pub mod edge_mesh;
#[cfg(feature = "parallel")]
mod lights;
pub(crate) mod per_light;
pub(crate) mod per_mesh;
pub(crate) mod per_view;

pub use self::batch::{BatchDraw, BatchEntry, BatchError, VolumeBatch};
#[cfg(feature = "parallel")]
pub use self::lights::{build_lights, LightBatch};
pub use self::per_light::builder::{Scan, VolumeStats};
pub use self::per_light::caps::cap_winding;
pub use self::per_light::facing::{compute_facing, FacingStats};
pub use self::per_light::silhouette::{
    find_silhouette, silhouette_loops, SilhouetteEdge, SilhouetteLoop,
};
pub use self::per_light::sink::{
    CountingSink, InvertWinding, Part, VolumeBuffers, VolumeError, VolumeSink,
};
pub use self::per_mesh::caster::PoseError;
pub use self::per_mesh::cluster_order::CLUSTER_FACES;
pub use self::per_mesh::clusters::Clusters;
pub use self::per_mesh::fans::EdgeFaces;
pub use self::per_mesh::planes::FacePlanes;
pub use self::per_view::camera::{Camera, CameraError};
pub use self::per_view::cap_bias::{cap_depth, CAP_BIAS_MAX, CAP_BIAS_RELATIVE, CAP_BIAS_SLOPE};
pub use self::per_view::clamp::{clamp_plane, clamp_volume, Clamp, ClampError, ClampPlane};
pub use self::per_view::fill::volume_fragments;
pub use self::per_view::for_view::{build_for_view, ViewVolume};
pub use self::per_view::method::{choose_for_caster, choose_for_placed, choose_method};
pub use self::per_view::screen_bounds::{light_bounds, volume_bounds, ScreenBounds, ScreenRect};
// at the crate root: Caster, Method, Precision, Scheme, ShadowVolume,
// VolumeBuilder, VolumeOptions
pub use crate::split::PARALLEL_FACES;
pub use crate::vocabulary::{Caps, ClusterState};
