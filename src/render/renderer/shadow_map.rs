//! The shadow-mapping baseline: what users pick instead of shadow volumes.
//!
//! Per light that asks for it ([`crate::render::FrameLight::shadow_map`]): a
//! depth-only render of the scene from the light into a square
//! `Depth32Float` map (standard Z: cleared to 1, `Less`), with wgpu's
//! slope-scaled depth bias ([`ShadowMapParams`]); then the scene again from
//! the camera at `Equal` depth (same `@invariant` vertex shader as every
//! other pass), each fragment projected into the light's clip space and
//! compared with the map through a comparison sampler (`LessEqual`, one
//! tap, no PCF, nearest), writing 1 = shadowed, 0 = lit into an R8 target
//! read back as [`crate::render::FrameOutput::shadow_maps`].
//!
//! Light projection (see [`light_view_proj`]): a directional light gets an
//! orthographic box around the scene's bounds, looking along −direction; a
//! point light a perspective frustum from the light looking at the bounds'
//! centre, with the smallest square field of view (capped at
//! [`MAX_FOV_DEGREES`]) that covers the bounds' corners. Surface points
//! outside the map (outside the frustum, or behind the light) count as lit.
//!
//! The GPU side: `Renderer::shadow_map_resources` makes each light's
//! depth map, biased depth pipeline and bind groups; the two passes
//! themselves are `shadow_depth_pass` and `shadow_test_pass` in `passes.rs`.

use glam::{Mat4, Vec3, Vec4};

use crate::render::renderer::device::Renderer;
use crate::render::renderer::frame::{Frame, ShadowMapParams};
use crate::render::renderer::passes;
use crate::render::renderer::pipelines::{Uniforms, SHADOW_DEPTH_FORMAT, UNIFORM_SIZE};

/// The widest point-light frustum, for lights inside the scene's bounds.
pub const MAX_FOV_DEGREES: f32 = 170.0;

/// World to the light's clip space (wgpu convention, standard Z: depth 0
/// near, 1 far) for the shadow map of `light` (homogeneous, as
/// [`crate::render::FrameLight::light`]) over the box `min..max`.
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

/// One light's shadow-map baseline on the GPU.
pub(in crate::render) struct ShadowMapResources {
    pub depth_view: wgpu::TextureView,
    pub pipeline: wgpu::RenderPipeline,
    /// Group 0 with the light's view_proj (depth pass).
    pub uniforms: wgpu::BindGroup,
    /// Group 1 of the test pass.
    pub test: wgpu::BindGroup,
}

/// The scene's bounding box, `-1..1` for an empty scene.
fn scene_bounds(frame: &Frame<'_>) -> (Vec3, Vec3) {
    if frame.scene_positions.is_empty() {
        return (Vec3::splat(-1.0), Vec3::ONE);
    }
    let (mut min, mut max) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for p in frame.scene_positions {
        let p = Vec3::from_array(*p);
        min = min.min(p);
        max = max.max(p);
    }
    (min, max)
}

impl Renderer {
    /// Per light that asks for a shadow map: its depth map, biased depth
    /// pipeline, light-space uniforms and the test pass's bind group.
    pub(in crate::render) fn shadow_map_resources(
        &self,
        frame: &Frame<'_>,
    ) -> Vec<Option<ShadowMapResources>> {
        let (min, max) = scene_bounds(frame);
        frame
            .lights
            .iter()
            .map(|light| {
                let params = light.shadow_map?;
                Some(self.shadow_map_for(light.light, params, min, max))
            })
            .collect()
    }

    /// One light's resources, its map covering the box `min..max`.
    fn shadow_map_for(
        &self,
        light: Vec4,
        params: ShadowMapParams,
        min: Vec3,
        max: Vec3,
    ) -> ShadowMapResources {
        let device = &self.device;
        let view_proj = light_view_proj(light, min, max);
        let block = Uniforms {
            view_proj: view_proj.to_cols_array_2d(),
            eye: [0.0; 4],
            ambient: [0.0; 4],
            light: light.to_array(),
            color: [0.0; 4],
            spot: [0.0; 4],
            spot_falloff: [0.0; 4],
        };
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shadow map uniforms"),
            size: UNIFORM_SIZE,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        self.queue
            .write_buffer(&buffer, 0, bytemuck::bytes_of(&block));
        let depth = passes::texture_2d(
            device,
            "shadow map",
            (params.size, params.size),
            SHADOW_DEPTH_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let depth_view = depth.create_view(&wgpu::TextureViewDescriptor::default());
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow map comparison"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Nearest,
            min_filter: wgpu::FilterMode::Nearest,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let binding = wgpu::BindingResource::Buffer(wgpu::BufferBinding {
            buffer: &buffer,
            offset: 0,
            size: wgpu::BufferSize::new(UNIFORM_SIZE),
        });
        let uniforms = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow map light uniforms"),
            layout: &self.pipelines.bind_group_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: binding.clone(),
            }],
        });
        let test = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow map test"),
            layout: &self.pipelines.shadow_bind_group_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: binding,
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&depth_view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&sampler),
                },
            ],
        });
        let pipeline = self.pipelines.shadow_depth(
            device,
            wgpu::DepthBiasState {
                constant: params.constant,
                slope_scale: params.slope_scale,
                clamp: params.clamp,
            },
        );
        ShadowMapResources {
            depth_view,
            pipeline,
            uniforms,
            test,
        }
    }
}
