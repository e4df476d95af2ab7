//! The CPU ground truth: what the stencil buffer must hold at every pixel,
//! computed by ray casting, independent of any rasteriser and built
//! without wgpu.
//!
//! Follows Everitt and Kilgard, "Practical and Robust Stenciled Shadow
//! Volumes for Hardware-Accelerated Rendering" (NVIDIA, 2002) for what the
//! GPU counts (z-pass, z-fail, the infinite reverse-Z far plane, depth
//! clamping), and Woop, Benthin and Wald, "Watertight Ray/Triangle
//! Intersection" (JCGT 2013) for the ray casting (`ray`, `bvh`).
//!
//! | file | what it does |
//! |---|---|
//! | `view.rs`, `error.rs` | the camera ([`TruthView`]), [`TruthError`] |
//! | `ray.rs` | the watertight ray/triangle test |
//! | `bvh.rs` | binned-SAH [`Bvh`], closest and any hit |
//! | `ground.rs` | [`GroundTruth`]: the scene, its drawn volumes and the view, prepared once |
//! | `count.rs` | one volume triangle's crossing of a view ray, as the stencil counts it |
//! | `surface.rs` | the visible point and the rounding rule |
//! | `pixel.rs` | one sample: the visible surface, each light's count, the shadow truth |
//! | `band.rs` | the boundary band from pixel centres and corners |
//! | `model.rs` | the independent count, from the casters' faces and the light alone |
//!
//! Two truths per pixel and light — the **expected count** of the volumes
//! as drawn, counted as the stencil test counts, and the **shadow truth**
//! from a shadow ray — and the **boundary band** where rasteriser and ray
//! may legitimately disagree. The rules (ties, background pixels, what
//! z-pass assumes, the band's five conditions) are in `docs/truth.md`;
//! the measured results in `docs/accuracy.md`.

mod band;
pub(crate) mod bvh;
pub(crate) mod count;
mod error;
mod ground;
mod model;
mod pixel;
pub(crate) mod ray;
mod surface;
#[cfg(test)]
mod tests;
mod view;

pub use self::bvh::Bvh;
pub use self::error::TruthError;
pub use self::ground::{DrawnVolume, GroundTruth, LightTruth, Shadow};
pub use self::model::ModelCaster;
pub use self::ray::{intersect_triangle, Cull, Hit, TriangleHit};
pub use self::view::TruthView;
