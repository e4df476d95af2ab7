//! The shadow volume of a mesh, by lifetime. Start at [`Caster`](crate::Caster) (once per
//! mesh) and [`VolumeBuilder`](crate::VolumeBuilder) (per light).
//!
//! | lifetime | file | what | follows |
//! |---|---|---|---|
//! | per mesh | `caster.rs` | [`Caster`](crate::Caster): welded, in cluster order, refitted per pose | Everitt and Kilgard 2002; Doom 3's skinned shadows |
//! | | `planes.rs` | face planes with proven error bounds ([`FacePlanes`]) | Shewchuk 1997 |
//! | | `clusters.rs`, `clusters/order.rs` | face clusters decided by one test per light ([`Clusters`]); their order | Shirman and Abi-Ezzi 1993; Sander et al. 2000; meshoptimizer's cone culling |
//! | | `fans.rs` | the faces beside each edge, packed for the scan ([`EdgeFaces`]) | — |
//! | per light | `facing.rs` | one [`Facing`](crate::Facing) per face, three `Precision`s | Shewchuk 1997 (filter → exact) |
//! | | `silhouette.rs` | edge multiplicities, closed / robust [`Scheme`], loops | Aldridge and Woods 2004; Stich, Wächter and Keller, GPU Gems 3 ch. 11 |
//! | | `extrude.rs` | `w = 0` vertex pairs, side quads | Everitt and Kilgard 2002; Doom 3's shadow vertex pairs |
//! | | `caps/` | light and dark caps: the rule, one core, chunks | Everitt and Kilgard 2002; Stich et al. 2007; Blelloch 1990 |
//! | | `builder.rs` | [`VolumeBuilder`](crate::VolumeBuilder): the stages in order, into a sink | — |
//! | | `sink.rs` | where the triangles go: [`VolumeSink`], [`VolumeBuffers`] | lyon's `GeometryBuilder` |
//! | many lights | `lights.rs` | `build_lights`, `LightBatch` (feature `parallel`) | — |
//! | per view | `method.rs` | per caster none / z-pass / z-fail ([`Method`]), the cap depth bias | McGuire et al. 2003; Doom 3 |
//! | per frame | `batch.rs` | many casters' volumes in one buffer pair, in draw order ([`VolumeBatch`]) | — |
//! | per mesh, any light | [`edge_mesh`] | the static edge-quad mesh a vertex shader extrudes; its CPU emulation | McGuire and Hughes 2004; Brabec and Seidel 2003 |
//!
//! Large meshes split their work over both cores with `parallel` through
//! one threshold and one fork (`src/split.rs`); every output is bit for bit
//! the one-core one. Depends on `mesh`, `light` and `predicates`, never on
//! the verifier, the ground truth or the renderer that check it.

pub(crate) mod batch;
pub(crate) mod builder;
pub(crate) mod caps;
pub(crate) mod caster;
pub(crate) mod clusters;
pub mod edge_mesh;
mod extrude;
pub(crate) mod facing;
mod fans;
#[cfg(feature = "parallel")]
mod lights;
pub(crate) mod method;
mod planes;
pub(crate) mod silhouette;
pub(crate) mod sink;

pub use self::batch::{BatchDraw, BatchEntry, BatchError, VolumeBatch};
pub use self::builder::{Caps, Scan, VolumeStats};
pub use self::caps::cap_winding;
pub use self::caster::PoseError;
pub use self::clusters::{Clusters, CLUSTER_FACES};
pub use self::facing::{compute_facing, FacePlanes, FacingStats};
pub use self::fans::EdgeFaces;
#[cfg(feature = "parallel")]
pub use self::lights::{build_lights, LightBatch};
pub use self::method::{
    build_for_view, cap_depth, choose_for_caster, choose_method, Camera, CameraError, ViewVolume,
    CAP_BIAS_MAX, CAP_BIAS_RELATIVE, CAP_BIAS_SLOPE,
};
pub use self::silhouette::{find_silhouette, silhouette_loops, SilhouetteEdge, SilhouetteLoop};
// at the crate root: Caster, Method, Precision, Scheme, ShadowVolume,
// VolumeBuilder, VolumeOptions
pub(crate) use self::facing::Precision;
pub(crate) use self::method::Method;
pub(crate) use self::silhouette::Scheme;
pub use self::sink::{CountingSink, InvertWinding, Part, VolumeBuffers, VolumeError, VolumeSink};
pub use crate::split::PARALLEL_FACES;
