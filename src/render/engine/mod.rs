//! The passes an engine embeds in its own wgpu frame (feature `engine`):
//! the stencil pass over CPU-built volumes, the vertex-shader extrusion of
//! a static edge mesh (refitted on the GPU from the engine's positions),
//! volumes built by compute shaders, and the depth
//! rules that make their depths agree at ties on every backend.

pub(crate) mod compute;
pub(crate) mod depth_rules;
pub(crate) mod edge_mesh_pass;
pub(crate) mod models;
pub(crate) mod refit;
pub(crate) mod states;
pub(crate) mod stencil;
pub(crate) mod volume_upload;
