//! The shadow-mapping baseline: what users pick instead of shadow volumes.
//!
//! Per light that asks for it ([`super::FrameLight::shadow_map`]): a
//! depth-only render of the scene from the light into a square
//! `Depth32Float` map (standard Z: cleared to 1, `Less`), with wgpu's
//! slope-scaled depth bias ([`ShadowMapParams`]); then the scene again from
//! the camera at `Equal` depth (same `@invariant` vertex shader as every
//! other pass), each fragment projected into the light's clip space and
//! compared with the map through a comparison sampler (`LessEqual`, one
//! tap, no PCF, nearest), writing 1 = shadowed, 0 = lit into an R8 target
//! read back as [`super::FrameOutput::shadow_maps`].
//!
//! Light projection (see [`light_view_proj`]): a directional light gets an
//! orthographic box around the scene's bounds, looking along −direction; a
//! point light a perspective frustum from the light looking at the bounds'
//! centre, with the smallest square field of view (capped at
//! [`MAX_FOV_DEGREES`]) that covers the bounds' corners. Surface points
//! outside the map (outside the frustum, or behind the light) count as lit.

use glam::{Mat4, Vec3, Vec4};

/// The widest point-light frustum, for lights inside the scene's bounds.
pub const MAX_FOV_DEGREES: f32 = 170.0;

/// One light's shadow map: its square resolution and the depth bias of the
/// depth-only pass (`wgpu::DepthBiasState`).
///
/// [`ShadowMapParams::DEFAULT`] is 2048², `constant = 2`,
/// `slope_scale = 2.0`, `clamp = 0.0` (the values of the wgpu `shadow`
/// example).
///
/// ```
/// use shadow_volume::render::ShadowMapParams;
/// let p = ShadowMapParams::with_size(256);
/// assert_eq!((p.size, p.constant, p.slope_scale), (256, 2, 2.0));
/// assert_eq!(ShadowMapParams::DEFAULT.size, 2048);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadowMapParams {
    /// Width and height of the depth map in texels.
    pub size: u32,
    /// Constant depth bias, in the depth format's smallest units.
    pub constant: i32,
    /// Bias per unit of depth slope.
    pub slope_scale: f32,
    /// Largest bias (0: no clamp).
    pub clamp: f32,
}

impl ShadowMapParams {
    /// 2048², the wgpu example's bias.
    pub const DEFAULT: Self = Self {
        size: 2048,
        constant: 2,
        slope_scale: 2.0,
        clamp: 0.0,
    };

    /// The default bias at another resolution.
    #[must_use]
    pub const fn with_size(size: u32) -> Self {
        Self {
            size,
            ..Self::DEFAULT
        }
    }
}

impl Default for ShadowMapParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// World to the light's clip space (wgpu convention, standard Z: depth 0
/// near, 1 far) for the shadow map of `light` (homogeneous, as
/// [`super::FrameLight::light`]) over the box `min..max`.
///
/// ```
/// use glam::{Vec3, Vec4};
/// use shadow_volume::render::light_view_proj;
/// let m = light_view_proj(Vec4::new(0.0, 0.0, 1.0, 0.0), Vec3::splat(-1.0), Vec3::ONE);
/// let c = m * Vec4::new(0.0, 0.0, 1.0, 1.0); // the top is nearest the sun
/// assert!(c.z / c.w < 0.1);
/// ```
#[must_use]
pub fn light_view_proj(light: Vec4, min: Vec3, max: Vec3) -> Mat4 {
    let centre = (min + max) * 0.5;
    let radius = ((max - min).length() * 0.5).max(1e-3);
    let corners: Vec<Vec3> = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            )
        })
        .collect();
    let up_for = |dir: Vec3| {
        if dir.normalize().z.abs() > 0.9 {
            Vec3::Y
        } else {
            Vec3::Z
        }
    };
    if light.w == 0.0 {
        let d = light.truncate().normalize();
        let eye = centre + d * (2.0 * radius);
        let view = Mat4::look_at_rh(eye, centre, up_for(d));
        let (mut ext, mut near, mut far) = (0.0f32, f32::MAX, 0.0f32);
        for c in &corners {
            let v = view.transform_point3(*c);
            ext = ext.max(v.x.abs()).max(v.y.abs());
            near = near.min(-v.z);
            far = far.max(-v.z);
        }
        let ext = ext * 1.01 + 1e-4;
        let margin = (far - near) * 0.01 + 1e-4;
        Mat4::orthographic_rh(-ext, ext, -ext, ext, near - margin, far + margin) * view
    } else {
        let p = light.truncate() / light.w;
        let mut axis = centre - p;
        if axis.length() < 1e-4 * radius {
            axis = Vec3::NEG_Z;
        }
        let view = Mat4::look_at_rh(p, p + axis, up_for(axis));
        let max_tan = (MAX_FOV_DEGREES.to_radians() * 0.5).tan();
        let (mut tan, mut near, mut far) = (0.0f32, f32::MAX, 0.0f32);
        for c in &corners {
            let v = view.transform_point3(*c);
            let depth = -v.z;
            far = far.max(depth);
            if depth <= 0.0 {
                tan = max_tan;
                continue;
            }
            near = near.min(depth);
            tan = tan.max(v.x.abs() / depth).max(v.y.abs() / depth);
        }
        let far = (far * 1.01).max(1e-3);
        let near = if near == f32::MAX {
            far * 0.5
        } else {
            (near * 0.99).max(far * 1e-4)
        };
        let fov = 2.0 * (tan * 1.01).min(max_tan).max(1e-3).atan();
        Mat4::perspective_rh(fov, 1.0, near, far) * view
    }
}
