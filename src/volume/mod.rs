//! Per light: the shadow volume of a prepared mesh, stage by stage.
//!
//! | module | stage | follows |
//! |---|---|---|
//! | [`facing`] | one [`Facing`](crate::light::Facing) per face, three precisions | Shewchuk 1997 (filter → exact) |
//! | [`silhouette`] | edge multiplicities under the closed / robust scheme, loops | Aldridge and Woods 2004; Stich, Wächter and Keller, GPU Gems 3 ch. 11 |
//! | `extrude` | `w = 0` vertex pairs, side quads | Everitt and Kilgard 2002; Doom 3's shadow vertex pairs |
//! | [`caps`] | light and dark caps, the cap rule | Everitt and Kilgard 2002; Stich et al. 2007 |
//! | [`caster`] | [`Caster`]: per mesh once, refitted per pose | Everitt and Kilgard 2002; Doom 3's skinned shadows |
//! | [`edge_mesh`] | the static edge-quad mesh a vertex shader extrudes for any light; its CPU emulation | McGuire and Hughes 2004; Brabec and Seidel 2003; Everitt and Kilgard 2002; Stich et al. 2007 |
//! | [`clusters`] | face clusters decided by one test per light | Shirman and Abi-Ezzi 1993; Sander et al. 2000; meshoptimizer's cone culling |
//! | [`builder`] | [`VolumeBuilder`] (per light) | — |
//! | [`sink`] | where the triangles go: [`VolumeSink`], [`VolumeBuffers`] | lyon's `GeometryBuilder` |
//! | [`batch`] | many casters' volumes in one buffer pair, in draw order | — |
//! | [`method`] | per caster none / z-pass / z-fail for a view | McGuire et al. 2003; Doom 3 |
//!
//! Depends on [`crate::mesh`], [`crate::light`] and [`crate::predicates`],
//! never on the verifier, the ground truth or the renderer that check it.

pub mod batch;
pub mod builder;
pub mod caps;
pub mod caster;
pub mod clusters;
pub mod edge_mesh;
mod extrude;
pub mod facing;
mod fans;
#[cfg(feature = "parallel")]
mod lights;
pub mod method;
mod planes;
pub mod silhouette;
pub mod sink;

pub use self::batch::{BatchDraw, BatchEntry, BatchError, VolumeBatch};
pub use self::builder::{Caps, Scan, ShadowVolume, VolumeBuilder, VolumeOptions, VolumeStats};
pub use self::caster::{Caster, PoseError};
pub use self::edge_mesh::{EdgeMesh, EdgeMeshError, EdgeMeshVertex};
pub use self::facing::Precision;
pub use self::fans::EdgeFaces;
#[cfg(feature = "parallel")]
pub use self::lights::{build_lights, LightBatch};
pub use self::method::{
    build_for_view, choose_for_caster, choose_method, Camera, CameraError, Method, ViewVolume,
};
pub use self::silhouette::Scheme;
pub use self::sink::{CountingSink, InvertWinding, Part, VolumeBuffers, VolumeError, VolumeSink};
pub use crate::split::PARALLEL_FACES;
