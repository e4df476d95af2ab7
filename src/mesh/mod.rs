//! Per-mesh stages, no light involved: validate, weld, build adjacency,
//! report topology.
//!
//! | module | what it does |
//! |---|---|
//! | [`indexed`] | [`Mesh`]: validated positions + counter-clockwise index triples |
//! | [`weld`] | exact and tolerance welding with remap tables; the one position key |
//! | [`adjacency`] | half-edges and edge fans (Baumgart's winged edge, Mäntylä's half-edge; OGRE's and Doom 3's edge lists) |
//! | [`topology`] | closedness, manifoldness, Euler characteristic, components |
//! | [`orientation`] | which way each closed component faces (signed volume, with an error bound) |
//! | [`shapes`] | procedural meshes with known topology (fixtures, the default scenes) |
//!
//! Depends only on [`crate::predicates`].

pub mod adjacency;
pub mod indexed;
pub mod orientation;
pub mod shapes;
pub mod topology;
pub mod weld;

pub use self::adjacency::Adjacency;
pub use self::indexed::{Mesh, MeshError};
pub use self::topology::TopologyReport;

/// "No such index": the one sentinel the crate uses wherever a `u32` index
/// slot may be empty (a boundary half-edge's twin, an unassigned vertex id,
/// a pixel that hits nothing). It is never a valid index: a [`Mesh`] has at
/// most `u32::MAX` vertices, numbered below it.
///
/// ```
/// use shadow_volume::mesh::{adjacency, NO_INDEX};
/// assert_eq!(adjacency::NO_TWIN, NO_INDEX);
/// ```
pub const NO_INDEX: u32 = u32::MAX;
