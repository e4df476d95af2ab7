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
//! | facing | [`facing`] | lights; one lit/behind/in-plane value per face |
//! | silhouette | [`silhouette`] | edge multiplicities, loops |
//! | extrude | `extrude` | `w = 0` vertex pairs, side quads |
//! | caps | `caps` | light and dark caps |
//! | volume | [`volume`] | the builder, sinks, GPU-ready buffers |
//! | select | [`select`] | per-caster none / z-pass / z-fail |
//! | verify | [`verify`] | the one watertightness checker |
//! | render | `render` (feature `render`) | headless wgpu stencil renderer |
//! | trace | [`trace`] | BVH and watertight ray casting (CPU ground truth) |
//! | validate | `validate` (feature `render`) | GPU stencil vs CPU truth, per pixel |
//! | output | [`export`] | OBJ text, `v x y z w` for vertices at infinity |
//! | fixtures | [`shapes`] | procedural meshes with known topology |
//!
//! With `default-features = false` the crate is the geometry core only:
//! `glam`, `bytemuck` and `thiserror`, no loader and no CLI dependencies.
//!
//! Build a volume and prove it closed:
//!
//! ```
//! use glam::Vec3;
//! use shadow_volume::{shapes, verify, Caster, Light, VolumeBuilder, VolumeOptions};
//! let caster = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 32, 16));
//! let light = Light::point(Vec3::new(1.0, 2.0, 6.0))?;
//! let volume = VolumeBuilder::new().build_buffers(&caster, light, &VolumeOptions::DEFAULT)?;
//! assert!(verify::check_closed(&volume.positions, &volume.indices).is_watertight());
//! // sides first, then the caps: draw `volume.sides` alone for z-pass
//! assert_eq!(volume.sides.start, 0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Inspect a mesh's topology:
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
mod caps;
pub mod export;
mod extrude;
pub mod facing;
#[cfg(any(feature = "obj", feature = "gltf"))]
pub mod load;
pub mod mesh;
pub mod predicates;
#[cfg(feature = "render")]
pub mod render;
pub mod select;
pub mod shapes;
pub mod silhouette;
pub mod topology;
pub mod trace;
#[cfg(feature = "render")]
pub mod validate;
pub mod verify;
pub mod volume;
pub mod weld;

pub use adjacency::Adjacency;
pub use facing::{Light, Precision};
pub use mesh::{Mesh, MeshError};
pub use silhouette::Scheme;
pub use topology::TopologyReport;
pub use volume::{Caster, ShadowVolume, VolumeBuilder, VolumeOptions};
