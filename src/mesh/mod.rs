//! Per-mesh stages, no light involved: validate, weld, build adjacency,
//! report topology.
//!
//! | module | what it does |
//! |---|---|
//! | `indexed` | [`Mesh`]: validated positions + counter-clockwise index triples |
//! | `weld` | exact and tolerance welding with remap tables; the one position key |
//! | `adjacency` | half-edges and edge fans (Baumgart's winged edge, Mäntylä's half-edge; OGRE's and Doom 3's edge lists) |
//! | `topology` | closedness, manifoldness, Euler characteristic, components |
//! | `orientation` | which way each closed component faces (signed volume, with an error bound) |
//! | [`shapes`] | procedural meshes with known topology (fixtures, the default scenes) |
//!
//! Depends only on [`crate::predicates`].

pub(crate) mod adjacency;
pub(crate) mod indexed;
pub(crate) mod orientation;
pub mod shapes;
pub(crate) mod strided;
pub(crate) mod topology;
pub(crate) mod weld;

pub use self::adjacency::{NO_EDGE, NO_TWIN};
pub use self::indexed::NO_INDEX;
pub use self::orientation::{orientation_of, Orientation, SignedVolume};
pub use self::strided::StridedPositions;
pub use self::topology::{ComponentReport, TopologyValue};
pub use self::weld::{position_key, weld_exact, weld_within, Weld, WeldError};
// at the crate root: Adjacency, Mesh, MeshError, TopologyReport
pub(crate) use self::adjacency::Adjacency;
pub(crate) use self::indexed::{Mesh, MeshError};
pub(crate) use self::topology::TopologyReport;
