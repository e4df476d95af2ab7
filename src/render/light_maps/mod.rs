//! The light-map techniques: the alternatives to shadow volumes that the
//! lecture notes set beside them, each a render from the light into a
//! texture and a camera pass that looks every visible point up in it.
//!
//! | kind | follows | a point is shadowed where |
//! |---|---|---|
//! | [`LightMapKind::Depth`] (shadow map, optional slope-scaled bias) | Williams, "Casting Curved Shadows on Curved Surfaces" (SIGGRAPH 1978) | it is farther from the light than the stored depth |
//! | percentage-closer filtering of it | Reeves, Salesin and Cook, "Rendering Antialiased Shadows with Depth Maps" (SIGGRAPH 1987) | the fraction of `(2r + 1)²` bilinear comparisons that fail |
//! | [`LightMapKind::Projective`] | the lecture notes' projective shadow texture; Segal et al. (SIGGRAPH 1992) for the projection | the casters' coverage, projected onto the non-casters (occluders are never shadowed) |
//! | [`LightMapKind::Ids`] (priority buffer) | Hourcade and Nicolas, "Algorithms for Antialiased Cast Shadows" (1985) | the map holds another object (no depth test: no acne, no bias, no self-shadowing) |
//!
//! A caster's face turned away from the light is dark in every kind (the
//! `N·L ≤ 0` of any shading: without it a bias leaks light past the
//! terminator of a faceted caster).
//!
//! The light's projection is [`light_view_proj`] (the shadow-map
//! baseline's), over the bounds of the scene. Each call of
//! [`LightMapPass::render`] is one frame of one light: upload, light pass,
//! camera pass (its own depth buffer, reverse-Z `Greater`, back faces
//! culled, depth clamped where the adapter can, like the stencil
//! renderer's), readback of one `Rg8Unorm` image. The description types are in
//! `params.rs`, the pass in `pass.rs`, its pipelines in `pipelines.rs`,
//! the shaders in `light_maps.wgsl`.
//!
//! ```no_run
//! use glam::{Mat4, Vec3, Vec4};
//! use shadow_volume::render::{LightMapFrame, LightMapKind, LightMapParams, LightMapPass, Renderer};
//! let renderer = Renderer::new()?;
//! let pass = LightMapPass::new(&renderer, LightMapParams { kind: LightMapKind::Ids, size: 1024 })?;
//! let frame = LightMapFrame {
//!     width: 64,
//!     height: 48,
//!     view_proj: Mat4::perspective_infinite_reverse_rh(1.0, 4.0 / 3.0, 0.1)
//!         * Mat4::look_at_rh(Vec3::new(0.0, -5.0, 3.0), Vec3::ZERO, Vec3::Z),
//!     positions: &[[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]],
//!     indices: &[0, 1, 2],
//!     triangle_objects: &[0],
//!     casts: &[false],
//!     light: Vec4::new(0.0, 0.0, 5.0, 1.0),
//! };
//! let out = pass.render(&renderer, &frame)?;
//! assert_eq!(out.lit.len(), 64 * 48);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod params;
mod pass;
mod pipelines;

pub use self::params::{
    LightMapFrame, LightMapKind, LightMapOutput, LightMapParams, MAX_PCF_RADIUS,
};
pub use self::pass::LightMapPass;
