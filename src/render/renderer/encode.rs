//! Encoding one frame: [`Renderer::render`] checks the frame, uploads its
//! geometry and uniforms, records every pass (`passes.rs`) into one command
//! encoder, submits it and reads the images back (`readback.rs`).

use std::ops::Range;

use glam::{Mat4, Vec4};

use crate::render::engine::depth_rules::to_draw_order;
use crate::render::engine::stencil::{ShadowVolumePass, VolumeCamera};
use crate::render::error::RenderError;
use crate::render::renderer::device::{ErrorScopes, Renderer, StencilReadback};
use crate::render::renderer::frame::{Frame, FrameOutput, ALBEDO};
use crate::render::renderer::gpu_frame::GpuFrame;
use crate::render::renderer::passes::{self, CopyTo, GpuScene, Targets, UniformSlot};
use crate::render::renderer::pipelines::{
    Pipelines, Uniforms, BITS_FORMAT, COLOR_FORMAT, UNIFORM_SIZE,
};
use crate::render::renderer::readback::ReadbackLayout;
use crate::render::renderer::shadow_map::ShadowMapResources;
use crate::volume::batch::{BatchDraw, VolumeBatch};

impl Renderer {
    /// Renders one frame and reads back one stencil image per light and
    /// the lit image. Blocks until the GPU is done.
    ///
    /// The frame is checked here ([`Frame::validate`], then the adapter's
    /// limits) before anything reaches the GPU; callers need not validate it
    /// first.
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] (see [`Frame::validate`], and images
    /// or buffers beyond the adapter's limits), [`RenderError::Device`]
    /// for errors wgpu reports or a lost device, [`RenderError::Readback`]
    /// when mapping or waiting fails.
    ///
    /// ```no_run
    /// use shadow_volume::render::{Frame, Renderer};
    /// let renderer = Renderer::new()?;
    /// let out = renderer.render(&Frame {
    ///     width: 32,
    ///     height: 32,
    ///     view_proj: glam::Mat4::perspective_infinite_reverse_rh(1.0, 1.0, 0.1),
    ///     scene_positions: &[],
    ///     scene_indices: &[],
    ///     ambient: [0.0; 3],
    ///     lights: &[],
    /// })?;
    /// assert!(out.color.iter().all(|&c| c == [0, 0, 0, 255]));
    /// # Ok::<(), shadow_volume::render::RenderError>(())
    /// ```
    pub fn render(&self, frame: &Frame<'_>) -> Result<FrameOutput, RenderError> {
        frame.validate()?;
        self.check_lost()?;
        self.render_with(frame, None)
    }

    /// [`Renderer::render`] of a validated frame, with its GPU-built
    /// volumes where `gpu` has them.
    pub(in crate::render) fn render_with(
        &self,
        frame: &Frame<'_>,
        gpu: Option<&GpuFrame>,
    ) -> Result<FrameOutput, RenderError> {
        let plan = self.plan(frame)?;

        let scopes = ErrorScopes::push(&self.device);
        let buffers = self.upload(frame, &plan);
        let bind_group = self.uniform_bind_group(&buffers.uniforms);
        let targets = self.targets(
            frame.width,
            frame.height,
            !frame.lights.is_empty(),
            plan.with_maps.contains(&true),
        );
        let maps = self.shadow_map_resources(frame);
        // this frame's camera: concurrent frames must not share one
        let camera = self.volume_pass.camera(&self.device);
        camera.set_view_proj(&self.queue, frame.view_proj);
        let encoding = FrameEncoding {
            pipelines: &self.pipelines,
            volume_pass: &self.volume_pass,
            camera: &camera,
            stencil_readback: self.readback,
            targets: &targets,
            scene: GpuScene {
                vertices: &buffers.vertices,
                indices: &buffers.indices,
                index_range: plan.geometry.scene.clone(),
            },
            bind_group: &bind_group,
            uniform_stride: self.uniform_stride,
            readback: &buffers.readback,
            layout: &plan.layout,
            gpu,
            queue: &self.queue,
            scissors: frame
                .lights
                .iter()
                .map(|l| l.scissor.map(|r| clamp_rect(r, frame.width, frame.height)))
                .collect(),
        };

        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("shadow-volume frame"),
            });
        encoding.depth_ambient(&mut encoder);
        for (l, draws) in plan.geometry.volumes.iter().enumerate() {
            encoding.light(&mut encoder, l, draws, maps[l].as_ref());
        }
        encoding.read_color(&mut encoder);
        let submission = self.queue.submit([encoder.finish()]);

        if let Some(e) = scopes.pop() {
            return Err(RenderError::Device(e));
        }
        self.take_uncaptured()?;
        let bytes = self.map_and_read(&buffers.readback, submission)?;
        Ok(plan
            .layout
            .unpack(&bytes, frame.lights.len(), &plan.with_maps))
    }

    /// Checks a valid frame against the adapter's limits (image and
    /// shadow-map sizes, buffer sizes) and lays out its geometry and
    /// readback.
    fn plan(&self, frame: &Frame<'_>) -> Result<FramePlan, RenderError> {
        let (width, height) = (frame.width, frame.height);
        if width > self.max_dimension || height > self.max_dimension {
            return Err(RenderError::ExceedsLimit(format!(
                "the image is {width}×{height}; this adapter allows at most {0}×{0}",
                self.max_dimension
            )));
        }
        let mut geometry = Geometry::gather(frame)?;
        to_draw_order(self.backend, &mut geometry.indices);
        let with_maps: Vec<bool> = frame
            .lights
            .iter()
            .map(|l| l.shadow_map.is_some())
            .collect();
        for (l, light) in frame.lights.iter().enumerate() {
            if let Some(map) = light.shadow_map {
                if map.size > self.max_dimension {
                    return Err(RenderError::ExceedsLimit(format!(
                        "light {l}'s shadow map is {0}²; this adapter allows at most {1}²",
                        map.size, self.max_dimension
                    )));
                }
            }
        }
        let layout = ReadbackLayout::new(width, height, frame.lights.len(), &with_maps)?;
        let uniform_bytes = self.uniform_stride * (1 + frame.lights.len() as u64);
        for (what, size) in [
            ("vertex", geometry.vertices.len() as u64 * 16),
            ("index", geometry.indices.len() as u64 * 4),
            ("uniform", uniform_bytes),
            ("readback", layout.total),
        ] {
            if size > self.max_buffer_size {
                return Err(RenderError::ExceedsLimit(format!(
                    "the {what} buffer would take {size} bytes; this adapter allows {}",
                    self.max_buffer_size
                )));
            }
        }
        if uniform_bytes > u64::from(u32::MAX) {
            return Err(RenderError::ExceedsLimit(format!(
                "{} lights are too many for one frame",
                frame.lights.len()
            )));
        }
        Ok(FramePlan {
            geometry,
            layout,
            with_maps,
            uniform_bytes,
        })
    }

    /// The frame's buffers, with its geometry and uniforms written.
    fn upload(&self, frame: &Frame<'_>, plan: &FramePlan) -> FrameBuffers {
        let buffer = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(16),
                usage,
                mapped_at_creation: false,
            })
        };
        let geometry = &plan.geometry;
        let copy_dst = wgpu::BufferUsages::COPY_DST;
        let vertices = buffer(
            "vertices",
            geometry.vertices.len() as u64 * 16,
            wgpu::BufferUsages::VERTEX | copy_dst,
        );
        let indices = buffer(
            "indices",
            geometry.indices.len() as u64 * 4,
            wgpu::BufferUsages::INDEX | copy_dst,
        );
        let uniforms = buffer(
            "uniforms",
            plan.uniform_bytes,
            wgpu::BufferUsages::UNIFORM | copy_dst,
        );
        let readback = buffer(
            "readback",
            plan.layout.total,
            wgpu::BufferUsages::MAP_READ | copy_dst,
        );
        if !geometry.vertices.is_empty() {
            self.queue
                .write_buffer(&vertices, 0, bytemuck::cast_slice(&geometry.vertices));
        }
        if !geometry.indices.is_empty() {
            self.queue
                .write_buffer(&indices, 0, bytemuck::cast_slice(&geometry.indices));
        }
        self.queue
            .write_buffer(&uniforms, 0, &self.uniform_bytes(frame));
        FrameBuffers {
            vertices,
            indices,
            uniforms,
            readback,
        }
    }

    /// Group 0 over the frame's uniform buffer, one block at a time (the
    /// dynamic offset picks it).
    fn uniform_bind_group(&self, uniforms: &wgpu::Buffer) -> wgpu::BindGroup {
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("uniforms"),
            layout: &self.pipelines.bind_group_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: uniforms,
                    offset: 0,
                    size: wgpu::BufferSize::new(UNIFORM_SIZE),
                }),
            }],
        })
    }

    /// The uniform blocks: entry 0 the scene's, entry `l + 1` light `l`'s.
    fn uniform_bytes(&self, frame: &Frame<'_>) -> Vec<u8> {
        let base = Uniforms {
            view_proj: frame.view_proj.to_cols_array_2d(),
            eye: eye_of(frame.view_proj).to_array(),
            ambient: [frame.ambient[0], frame.ambient[1], frame.ambient[2], ALBEDO],
            light: [0.0; 4],
            color: [0.0; 4],
            spot: [0.0; 4],
            spot_falloff: [0.0; 4],
        };
        let stride = self.uniform_stride as usize;
        let mut bytes = vec![0u8; stride * (1 + frame.lights.len())];
        let blocks = std::iter::once(base).chain(frame.lights.iter().map(|l| {
            let (spot, spot_falloff) = match &l.spot {
                Some(c) => {
                    let d = c.direction();
                    (
                        [d.x, d.y, d.z, c.outer_angle().cos()],
                        [c.inner_angle().cos(), c.range().min(f32::MAX), 0.0, 0.0],
                    )
                }
                None => ([0.0; 4], [0.0; 4]),
            };
            Uniforms {
                light: l.light.to_array(),
                color: [l.color[0], l.color[1], l.color[2], 0.0],
                spot,
                spot_falloff,
                ..base
            }
        }));
        for (chunk, block) in bytes.chunks_exact_mut(stride).zip(blocks) {
            chunk[..UNIFORM_SIZE as usize].copy_from_slice(bytemuck::bytes_of(&block));
        }
        bytes
    }

    /// The frame's render targets: colour, depth-stencil, and the R8
    /// targets of the colour-pass readback and the shadow-map test where used.
    fn targets(&self, width: u32, height: u32, lights: bool, shadow_maps: bool) -> Targets {
        let texture = |label: &str, format, usage| {
            passes::texture_2d(&self.device, label, (width, height), format, usage)
        };
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let copy_src = wgpu::TextureUsages::COPY_SRC;
        let color = texture("colour", COLOR_FORMAT, attachment | copy_src);
        let depth_usage = if self.readback == StencilReadback::Copy {
            attachment | copy_src
        } else {
            attachment
        };
        let depth = texture("depth-stencil", self.depth_format, depth_usage);
        let bits = (self.readback == StencilReadback::ColorPass && lights).then(|| {
            let bits = texture("stencil bits", BITS_FORMAT, attachment | copy_src);
            let view = bits.create_view(&wgpu::TextureViewDescriptor::default());
            (bits, view)
        });
        let shadow = shadow_maps.then(|| {
            let shadow = texture("shadow map test", BITS_FORMAT, attachment | copy_src);
            let view = shadow.create_view(&wgpu::TextureViewDescriptor::default());
            (shadow, view)
        });
        Targets {
            shadow,
            width,
            height,
            color_view: color.create_view(&wgpu::TextureViewDescriptor::default()),
            color,
            depth_view: depth.create_view(&wgpu::TextureViewDescriptor::default()),
            depth,
            bits,
        }
    }
}

/// A frame that passed every check: its geometry, where its images go in
/// the readback buffer, which lights have shadow maps, and the size of its
/// uniform buffer (at most `u32::MAX`).
struct FramePlan {
    geometry: Geometry,
    layout: ReadbackLayout,
    with_maps: Vec<bool>,
    uniform_bytes: u64,
}

/// `r` within a `width × height` image (wgpu refuses a scissor beyond
/// the target).
fn clamp_rect(r: crate::volume::ScreenRect, width: u32, height: u32) -> crate::volume::ScreenRect {
    let (x, y) = (r.x.min(width), r.y.min(height));
    crate::volume::ScreenRect {
        x,
        y,
        width: r.width.min(width - x),
        height: r.height.min(height - y),
    }
}

/// The frame's buffers on the GPU.
struct FrameBuffers {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    uniforms: wgpu::Buffer,
    readback: wgpu::Buffer,
}

/// What every pass of one frame shares; one method per step of the frame.
struct FrameEncoding<'a> {
    pipelines: &'a Pipelines,
    volume_pass: &'a ShadowVolumePass,
    camera: &'a VolumeCamera,
    stencil_readback: StencilReadback,
    targets: &'a Targets,
    scene: GpuScene<'a>,
    bind_group: &'a wgpu::BindGroup,
    uniform_stride: u64,
    readback: &'a wgpu::Buffer,
    layout: &'a ReadbackLayout,
    /// The frame's GPU-built volumes, where it has them.
    gpu: Option<&'a GpuFrame>,
    queue: &'a wgpu::Queue,
    /// Per light, the pixels its volumes are counted in, clamped to the
    /// image (`None`: all of it).
    scissors: Vec<Option<crate::volume::ScreenRect>>,
}

impl<'a> FrameEncoding<'a> {
    /// Uniform block `entry`: 0 the scene's, `l + 1` light `l`'s.
    fn slot(&self, entry: usize) -> UniformSlot<'a> {
        UniformSlot {
            bind_group: self.bind_group,
            // Fits: the uniform buffer's size ≤ u32::MAX was checked.
            offset: (self.uniform_stride * entry as u64) as u32,
        }
    }

    /// Step 1: depth and the ambient term.
    fn depth_ambient(&self, encoder: &mut wgpu::CommandEncoder) {
        passes::depth_ambient_pass(
            encoder,
            self.pipelines,
            self.targets,
            &self.scene,
            self.slot(0),
        );
    }

    /// Step 2, light `l`: count its volumes (`draws`, index ranges into the
    /// frame's buffers), read the stencil back, add the light where the
    /// stencil is 0, and render its shadow-map baseline where it has `map`.
    fn light(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        l: usize,
        draws: &[BatchDraw],
        map: Option<&ShadowMapResources>,
    ) {
        let uniforms = self.slot(l + 1);
        self.count_volumes(encoder, l, draws);
        self.read_stencil(encoder, l);
        passes::lighting_pass(encoder, self.pipelines, self.targets, &self.scene, uniforms);
        if let Some(map) = map {
            self.shadow_map(encoder, l, map, uniforms);
        }
    }

    /// The stencil pass over light `l`'s volumes: its compute dispatches
    /// first, then one pass for the CPU-built and the GPU-built volumes.
    fn count_volumes(&self, encoder: &mut wgpu::CommandEncoder, l: usize, draws: &[BatchDraw]) {
        if let Some(gpu) = self.gpu {
            gpu.record_compute(encoder, self.queue, l);
        }
        let mut pass = self.volume_pass.begin(encoder, &self.targets.depth_view);
        if let Some(Some(r)) = self.scissors.get(l) {
            if r.is_empty() {
                return; // nothing of the light on screen: nothing counted
            }
            pass.set_scissor_rect(r.x, r.y, r.width, r.height);
        }
        self.volume_pass.draw(
            &mut pass,
            self.camera,
            self.scene.vertices,
            self.scene.indices,
            draws,
        );
        if let Some(gpu) = self.gpu {
            gpu.draw(&mut pass, self.volume_pass, self.camera, l);
        }
    }

    /// Light `l`'s stencil into its place in the readback buffer, by copy or
    /// through the colour pass.
    fn read_stencil(&self, encoder: &mut wgpu::CommandEncoder, l: usize) {
        let offset = self.layout.stencil_offset(l);
        match self.stencil_readback {
            StencilReadback::ColorPass => passes::stencil_through_colour(
                encoder,
                self.pipelines,
                self.targets,
                CopyTo {
                    buffer: self.readback,
                    offset,
                    padded_row: self.layout.stencil_row,
                },
            ),
            _ => passes::copy_stencil(
                encoder,
                self.targets,
                CopyTo {
                    buffer: self.readback,
                    offset,
                    padded_row: self.layout.stencil_row,
                },
            ),
        }
    }

    /// Light `l`'s shadow-map baseline: the depth pass from the light, then
    /// the camera's test pass into its place in the readback buffer.
    fn shadow_map(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        l: usize,
        map: &ShadowMapResources,
        uniforms: UniformSlot<'_>,
    ) {
        passes::shadow_depth_pass(
            encoder,
            &map.pipeline,
            &map.depth_view,
            &self.scene,
            UniformSlot {
                bind_group: &map.uniforms,
                offset: 0,
            },
        );
        passes::shadow_test_pass(
            encoder,
            self.pipelines,
            self.targets,
            &self.scene,
            uniforms,
            &map.test,
            CopyTo {
                buffer: self.readback,
                offset: self.layout.shadow_map_offset(l),
                padded_row: self.layout.stencil_row,
            },
        );
    }

    /// Step 3: the lit image into the start of the readback buffer.
    fn read_color(&self, encoder: &mut wgpu::CommandEncoder) {
        passes::copy_color(
            encoder,
            self.targets,
            CopyTo {
                buffer: self.readback,
                offset: 0,
                padded_row: self.layout.color_row,
            },
        );
    }
}

/// The eye as a homogeneous point (perspective: `(x, y, z, 1)`) or, for an
/// orthographic camera, the direction towards the viewer (`w = 0`): the
/// point whose clip coordinates are `(0, 0, c, 0)`.
pub(in crate::render) fn eye_of(view_proj: Mat4) -> Vec4 {
    let e = view_proj.inverse() * Vec4::Z;
    let scale = e.truncate().length().max(f32::MIN_POSITIVE);
    if e.w.abs() > 1e-6 * scale {
        return e / e.w;
    }
    // Towards the viewer, reverse-Z depth grows.
    let d = e.truncate();
    let d = if (view_proj * d.extend(0.0)).z < 0.0 {
        -d
    } else {
        d
    };
    d.extend(0.0)
}

/// The frame's geometry in one vertex and one index buffer: the scene
/// (w = 1) first, then every volume, its indices rebased.
struct Geometry {
    vertices: Vec<[f32; 4]>,
    indices: Vec<u32>,
    scene: Range<u32>,
    /// Per light, its volumes' draws into `indices`.
    volumes: Vec<Vec<BatchDraw>>,
}

impl Geometry {
    /// The scene (w = 1) and then every light's volumes, batched in draw
    /// order ([`VolumeBatch`]), in one vertex and one index buffer.
    fn gather(frame: &Frame<'_>) -> Result<Self, RenderError> {
        let too_big = || {
            RenderError::ExceedsLimit("the frame has more than 2³² − 1 vertices or indices".into())
        };
        let mut vertices: Vec<[f32; 4]> = frame
            .scene_positions
            .iter()
            .map(|p| [p[0], p[1], p[2], 1.0])
            .collect();
        let mut indices = frame.scene_indices.to_vec();
        let scene = 0..u32::try_from(indices.len()).map_err(|_| too_big())?;
        let mut volumes = Vec::with_capacity(frame.lights.len());
        let mut batch = VolumeBatch::default();
        for (l, light) in frame.lights.iter().enumerate() {
            batch.clear();
            for (j, volume) in light.volumes.iter().enumerate() {
                batch
                    .push(
                        volume.positions,
                        volume.indices,
                        volume.method,
                        volume.light_cap.clone(),
                        volume.reversed_light_cap.clone(),
                    )
                    .map_err(|e| RenderError::InvalidFrame(format!("light {l} volume {j}: {e}")))?;
            }
            let base = u32::try_from(vertices.len()).map_err(|_| too_big())?;
            let start = u32::try_from(indices.len()).map_err(|_| too_big())?;
            u32::try_from(vertices.len() + batch.positions.len()).map_err(|_| too_big())?;
            u32::try_from(indices.len() + batch.indices.len()).map_err(|_| too_big())?;
            vertices.extend_from_slice(&batch.positions);
            indices.extend(batch.indices.iter().map(|&i| i + base));
            volumes.push(
                batch
                    .draws()
                    .map(|d| BatchDraw {
                        indices: d.indices.start + start..d.indices.end + start,
                        ..d
                    })
                    .collect(),
            );
        }
        Ok(Self {
            vertices,
            indices,
            scene,
            volumes,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eye_of_a_perspective_camera() {
        let eye = glam::Vec3::new(1.0, -2.0, 3.0);
        let vp = Mat4::perspective_infinite_reverse_rh(1.0, 1.5, 0.1)
            * Mat4::look_at_rh(eye, glam::Vec3::ZERO, glam::Vec3::Z);
        let e = eye_of(vp);
        assert!((e.truncate() - eye).length() < 1e-3, "{e}");
        assert_eq!(e.w, 1.0);
    }

    #[test]
    fn eye_of_an_orthographic_camera_points_at_the_viewer() {
        let eye = glam::Vec3::new(0.0, 0.0, 5.0);
        // Reverse-Z orthographic: near and far swapped.
        let vp = Mat4::orthographic_rh(-1.0, 1.0, -1.0, 1.0, 100.0, 0.1)
            * Mat4::look_at_rh(eye, glam::Vec3::ZERO, glam::Vec3::Y);
        let e = eye_of(vp);
        assert_eq!(e.w, 0.0);
        assert!(e.truncate().normalize().dot(glam::Vec3::Z) > 0.999, "{e}");
    }
}
