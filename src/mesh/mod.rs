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
pub use self::indexed::{Mesh, MeshError, NO_INDEX};
pub use self::topology::TopologyReport;
