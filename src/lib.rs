//! # shadow-volume
//!
//! Stencil shadow volumes from triangle meshes, built so they are provably
//! watertight.
//!
//! The pipeline, one folder per stage, each depending only on those above
//! it:
//!
//! | stage | module | what it does |
//! |---|---|---|
//! | predicates | [`predicates`] | exact orientation tests on `f32` inputs; crossings with triangles at infinity |
//! | mesh | [`mesh`] | validated [`Mesh`], welding, half-edge adjacency, topology report, procedural shapes |
//! | repair | [`repair`] (hole filling: feature `repair`) | opt-in: weld, drop degenerate and duplicate faces, orient, fill holes, turn outward — every change counted |
//! | light | [`light`] | point and directional lights, a face's [`light::Facing`] |
//! | volume | [`volume`] | per light: facing → silhouette → `w = 0` extrusion → caps → a sink; per view: none / z-pass / z-fail |
//! | proof | [`watertight`] | the one watertightness checker (tests, fuzz targets, CLI) |
//! | truth | [`truth`] | the CPU ground truth per pixel: BVH, watertight rays, counts, boundary band |
//! | render | `render` (feature `render`) | headless wgpu stencil renderer |
//! | validate | `validate` (feature `render`) | GPU stencil vs CPU truth, per pixel; scenes, soft shadows, reports |
//! | io | [`io`]: `io::load` (features `obj`, `gltf`), `io::export` | OBJ and glTF/GLB in (untrusted), OBJ out (`v x y z w`) |
//! | testing | `strategies` (feature `proptest`) | proptest strategies for meshes and lights |
//!
//! Import directions that never exist: `mesh` and `predicates` import
//! nothing of `volume`, `render` or `io`; `volume` imports nothing of
//! `watertight`, `truth`, `render` or `validate`; `render` imports nothing
//! of `validate`; `truth` imports nothing of `render`.
//!
//! With `default-features = false` the crate is the geometry core only:
//! `glam`, `bytemuck` and `thiserror`, no loader and no CLI dependencies.
//!
//! Build a volume and prove it closed:
//!
//! ```
//! use glam::Vec3;
//! use shadow_volume::{mesh::shapes, watertight, Caster, Light, VolumeBuilder, VolumeOptions};
//! let caster = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 32, 16));
//! let light = Light::point(Vec3::new(1.0, 2.0, 6.0))?;
//! let volume = VolumeBuilder::new().build_buffers(&caster, light, &VolumeOptions::DEFAULT)?;
//! assert!(watertight::check_closed(&volume.positions, &volume.indices).is_watertight());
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
#![cfg_attr(docsrs, feature(doc_cfg))]
#![deny(rustdoc::broken_intra_doc_links)]
#![warn(missing_docs)]

pub mod io;
pub mod light;
pub mod mesh;
mod names;
pub mod predicates;
#[cfg(feature = "render")]
pub mod render;
pub mod repair;
mod split;
#[cfg(feature = "proptest")]
pub mod strategies;
pub mod truth;
#[cfg(feature = "render")]
pub mod validate;
pub mod volume;
pub mod watertight;

/// The glam this crate's API speaks (`Vec3`, `Vec4`, `Mat4`): use it to
/// match versions.
pub use glam;
/// The wgpu the renderer is built on (feature `render`): use it to match
/// versions.
#[cfg(feature = "render")]
pub use wgpu;

pub use light::{Facing, Light, LightError};
pub use mesh::{Adjacency, Mesh, MeshError, TopologyReport};
pub use names::ParseNameError;
pub use volume::{Caster, Precision, Scheme, ShadowVolume, VolumeBuilder, VolumeOptions};
