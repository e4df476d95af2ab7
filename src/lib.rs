//! # shadow-volume
//!
//! Stencil shadow volumes from triangle meshes, built so they are provably
//! watertight.
//!
//! The pipeline, one folder per stage, each depending only on those above
//! it, and inside a stage one file per algorithm:
//!
//! | stage | lifetime | module | what it does |
//! |---|---|---|---|
//! | vocabulary | — | the root, [`volume`] | the words every stage shares: [`Facing`], `ClusterState`, [`Precision`], [`Scheme`], `Caps`, [`Method`] (`vocabulary.rs`) |
//! | predicates | — | [`predicates`] | exact orientation tests on `f32` inputs; crossings with triangles at infinity |
//! | mesh | per mesh | [`mesh`] | validated [`Mesh`], welding, half-edge [`Adjacency`], [`TopologyReport`], procedural shapes |
//! | repair | per mesh | [`repair`] | opt-in: weld, drop degenerate and duplicate faces, orient, fill holes (feature `repair`), turn outward |
//! | light | per light | [`Light`] | point, directional and spot lights (a point light with a [`Cone`]) (`light.rs`) |
//! | placement | per object, per frame | [`Placement`], [`RenderOrigin`] | model matrices (casters built once in model space, the light brought there in `f64`) and camera-relative origins for large worlds (`placement.rs`) |
//! | volume | per mesh → per light → per view | [`volume`] | `per_mesh/`: [`Caster`]; `per_light/`: [`VolumeBuilder`], facing → silhouette → `w = 0` extrusion → caps → a sink; `per_view/`: [`Method`] none / z-pass / z-fail; many casters in draw order; the GPU edge mesh |
//! | proof | — | [`watertight`] | the one watertightness checker (tests, fuzz targets, CLI) |
//! | truth | per view | [`truth`] | the CPU ground truth per pixel: BVH, watertight rays, counts, boundary band |
//! | render | per frame | `render` (feature `engine`) | `engine/`: the passes an engine embeds (stencil, edge mesh, compute); `renderer/` (feature `render`): the crate's headless renderer; `light_maps/`: the baselines |
//! | validate | per frame | `validate` (feature `render`) | GPU stencil vs CPU truth per pixel; scenes, soft shadows, the baseline techniques |
//! | io | — | [`io`] | OBJ and glTF/GLB in (untrusted, features `obj`, `gltf`), OBJ out; every output written beside, then renamed |
//! | testing | — | `strategies` (feature `proptest`) | proptest strategies for meshes and lights |
//!
//! At the root: the types every use starts from and the named options
//! ([`Precision`], [`Scheme`], [`Method`]: `FromStr` and `Display` by
//! name); everything else has one path, in its stage's module
//! (`tests/public-api.txt` lists them all). Where new work goes: a new
//! kind of light in `light.rs` (and its truth in `truth/pixel.rs`);
//! clamping or culling volumes per view in `volume/per_view/`; a
//! baseline technique in `validate/technique.rs` and `techniques.rs`.
//!
//! No file imports one that imports it back, no module inside a folder
//! either (`volume/per_light/` reads `volume/per_mesh/`, never the
//! reverse), and these directions never
//! exist: `mesh` and `predicates` import nothing of `volume`, `render` or
//! `io`; `volume` nothing of `watertight`, `truth`, `render` or
//! `validate`; `render` nothing of `validate`; `truth` nothing of
//! `render` (`tests/layout.rs`).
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
mod light;
pub mod mesh;
mod placement;
pub mod predicates;
#[cfg(feature = "engine")]
pub mod render;
pub mod repair;
mod split;
#[cfg(feature = "proptest")]
pub mod strategies;
pub mod truth;
#[cfg(feature = "render")]
pub mod validate;
mod vocabulary;
pub mod volume;
pub mod watertight;

/// The glam this crate's API speaks (`Vec3`, `Vec4`, `Mat4`): use it to
/// match versions.
pub use glam;
/// The wgpu the passes and the renderer are built on (feature `engine`):
/// use it to match versions.
#[cfg(feature = "engine")]
pub use wgpu;

pub use light::{Cone, Light, LightError, MAX_POINT_COORDINATE, MAX_SPOT_ANGLE};
pub use mesh::adjacency::Adjacency;
pub use mesh::indexed::{Mesh, MeshError};
pub use mesh::topology::TopologyReport;
pub use placement::{Placement, PlacementError, RenderOrigin};
pub use vocabulary::{Cull, Facing, Method, ParseNameError, Precision, Scheme};
pub use volume::per_light::builder::{ShadowVolume, VolumeBuilder, VolumeOptions};
pub use volume::per_mesh::caster::Caster;
