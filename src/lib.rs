//! # shadow-volume
//!
//! Stencil shadow volumes from triangle meshes, built so they are provably
//! watertight.
//!
//! The pipeline, one module per stage:
//!
//! | stage | module | what it does |
//! |---|---|---|
//! | input | [`mesh`] | validated positions + index triples |
//! | input | `load` (features `obj`, `gltf`) | OBJ and glTF/GLB files, untrusted |
//! | weld | [`weld`] | exact and tolerance welding with remap tables |
//! | adjacency | [`adjacency`] | half-edges, edge fans for non-manifold edges |
//! | report | [`topology`] | closedness, manifoldness, Euler characteristic |
//! | predicates | [`predicates`] | exact orientation tests on `f32` inputs |
//! | output | [`export`] | OBJ text, `v x y z w` for vertices at infinity |
//! | fixtures | [`shapes`] | procedural meshes with known topology |
//!
//! With `default-features = false` the crate is the geometry core only:
//! `glam`, `bytemuck` and `thiserror`, no loader and no CLI dependencies.
//!
//! ```
//! use shadow_volume::{Mesh, TopologyReport};
//! let quad = Mesh::from_slices(
//!     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
//!     &[0, 1, 2, 0, 2, 3],
//! )?;
//! let report = TopologyReport::of(&quad);
//! assert_eq!(report.boundary_edges, 4);
//! assert!(!report.closed);
//! # Ok::<(), shadow_volume::MeshError>(())
//! ```
#![forbid(unsafe_code)]
#![deny(rustdoc::broken_intra_doc_links)]
#![warn(missing_docs)]

pub mod adjacency;
pub mod export;
#[cfg(any(feature = "obj", feature = "gltf"))]
pub mod load;
pub mod mesh;
pub mod predicates;
pub mod shapes;
pub mod topology;
pub mod weld;

pub use adjacency::Adjacency;
pub use mesh::{Mesh, MeshError};
pub use topology::TopologyReport;
