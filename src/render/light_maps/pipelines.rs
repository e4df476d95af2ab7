//! The pipelines, per-frame resources and the two passes of the light-map
//! techniques ([`super`]): the light pass (depth, ids or
//! coverage from the light) and the camera pass (each visible point looked
//! up in the map).

use super::params::{LightMapKind, LightMapParams};
use crate::render::renderer::passes;

/// The camera pass's target: r = lit fraction, g = 1 on casters.
pub(in crate::render) const OUTPUT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rg8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
const ID_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
const MASK_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Unorm;

/// `LightMapUniforms` in `light_maps.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(in crate::render) struct LightUniforms {
    pub camera: [[f32; 4]; 4],
    pub light_vp: [[f32; 4]; 4],
    pub light: [f32; 4],
    pub eye: [f32; 4],
    pub params: [f32; 4],
}

const ATTRIBUTES: [wgpu::VertexAttribute; 2] = [
    wgpu::VertexAttribute {
        format: wgpu::VertexFormat::Float32x3,
        offset: 0,
        shader_location: 0,
    },
    wgpu::VertexAttribute {
        format: wgpu::VertexFormat::Uint32,
        offset: 12,
        shader_location: 1,
    },
];

const LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: 16,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &ATTRIBUTES,
};

/// One technique's two pipelines and its map sampler.
#[derive(Debug)]
pub(in crate::render) struct LightMapPipelines {
    kind: LightMapKind,
    size: u32,
    light: wgpu::RenderPipeline,
    camera: wgpu::RenderPipeline,
    sampler: wgpu::Sampler,
}

/// One frame's buffers, textures and bind groups.
pub(in crate::render) struct FrameResources {
    vertices: wgpu::Buffer,
    light_group: wgpu::BindGroup,
    camera_groups: [wgpu::BindGroup; 2],
    /// The map's depth (shadow and id maps).
    map_depth: Option<wgpu::TextureView>,
    /// The map's colour (ids or coverage).
    map_color: Option<wgpu::TextureView>,
    camera_depth: wgpu::TextureView,
    output_view: wgpu::TextureView,
    pub output: wgpu::Texture,
}

impl LightMapPipelines {
    pub(in crate::render) fn new(
        device: &wgpu::Device,
        params: LightMapParams,
        unclipped: bool,
    ) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("light-map shaders"),
            source: wgpu::ShaderSource::Wgsl(include_str!("light_maps.wgsl").into()),
        });
        let vertex = |entry: &'static str| wgpu::VertexState {
            module: &shader,
            entry_point: Some(entry),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            buffers: &[Some(LAYOUT)],
        };
        let primitive = |cull_mode, unclipped_depth| wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            strip_index_format: None,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode,
            unclipped_depth,
            polygon_mode: wgpu::PolygonMode::Fill,
            conservative: false,
        };
        let depth = |compare, bias| wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(compare),
            stencil: wgpu::StencilState::default(),
            bias,
        };
        let target = |format| {
            [Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })]
        };
        let (id_target, mask_target, out_target) = (
            target(ID_FORMAT),
            target(MASK_FORMAT),
            target(OUTPUT_FORMAT),
        );
        let fragment = |entry: &'static str, targets| wgpu::FragmentState {
            module: &shader,
            entry_point: Some(entry),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            targets,
        };
        let (light_depth, light_fragment, camera_entry) = match params.kind {
            LightMapKind::Depth { bias, .. } => {
                let bias = bias.map_or_else(wgpu::DepthBiasState::default, |(c, s)| {
                    wgpu::DepthBiasState {
                        constant: c,
                        slope_scale: s,
                        clamp: 0.0,
                    }
                });
                (
                    Some(depth(wgpu::CompareFunction::Less, bias)),
                    None,
                    "fs_depth",
                )
            }
            LightMapKind::Ids => (
                Some(depth(
                    wgpu::CompareFunction::Less,
                    wgpu::DepthBiasState::default(),
                )),
                Some(fragment("fs_light_ids", &id_target[..])),
                "fs_ids",
            ),
            LightMapKind::Projective => (
                None,
                Some(fragment("fs_light_mask", &mask_target[..])),
                "fs_projective",
            ),
        };
        let light = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("light map: light pass"),
            layout: None,
            vertex: vertex("vs_light"),
            primitive: primitive(None, false),
            depth_stencil: light_depth,
            multisample: wgpu::MultisampleState::default(),
            fragment: light_fragment,
            multiview_mask: None,
            cache: None,
        });
        let camera = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("light map: camera pass"),
            layout: None,
            vertex: vertex("vs_camera"),
            primitive: primitive(Some(wgpu::Face::Back), unclipped),
            depth_stencil: Some(depth(
                wgpu::CompareFunction::Greater,
                wgpu::DepthBiasState::default(),
            )),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(fragment(camera_entry, &out_target[..])),
            multiview_mask: None,
            cache: None,
        });
        let filter = match params.kind {
            LightMapKind::Depth { pcf_radius, .. } if pcf_radius > 0 => wgpu::FilterMode::Linear,
            _ => wgpu::FilterMode::Nearest,
        };
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("light map comparison"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: filter,
            min_filter: filter,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        Self {
            kind: params.kind,
            size: params.size,
            light,
            camera,
            sampler,
        }
    }

    /// Uploads the uniforms and vertices; makes the map, the camera's depth
    /// and output targets and the bind groups.
    pub(in crate::render) fn resources(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        uniforms: &LightUniforms,
        vertices: &[[u32; 4]],
        width: u32,
        height: u32,
    ) -> FrameResources {
        let usage = wgpu::BufferUsages::COPY_DST;
        let buffer = |label, size: usize, extra| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: (size as u64).max(16),
                usage: usage | extra,
                mapped_at_creation: false,
            })
        };
        let uniform = buffer(
            "light map uniforms",
            std::mem::size_of::<LightUniforms>(),
            wgpu::BufferUsages::UNIFORM,
        );
        queue.write_buffer(&uniform, 0, bytemuck::bytes_of(uniforms));
        let vertex_buffer = buffer(
            "light map vertices",
            vertices.len() * 16,
            wgpu::BufferUsages::VERTEX,
        );
        if !vertices.is_empty() {
            queue.write_buffer(&vertex_buffer, 0, bytemuck::cast_slice(vertices));
        }
        let attach = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let sampled = attach | wgpu::TextureUsages::TEXTURE_BINDING;
        let map = (self.size, self.size);
        let view = |t: wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor::default());
        let map_depth =
            matches!(self.kind, LightMapKind::Depth { .. } | LightMapKind::Ids).then(|| {
                view(passes::texture_2d(
                    device,
                    "light map depth",
                    map,
                    DEPTH_FORMAT,
                    sampled,
                ))
            });
        let map_color = match self.kind {
            LightMapKind::Ids => Some(ID_FORMAT),
            LightMapKind::Projective => Some(MASK_FORMAT),
            LightMapKind::Depth { .. } => None,
        }
        .map(|f| view(passes::texture_2d(device, "light map", map, f, sampled)));
        let frame = (width, height);
        let camera_depth = view(passes::texture_2d(
            device,
            "light map camera depth",
            frame,
            DEPTH_FORMAT,
            attach,
        ));
        let output = passes::texture_2d(
            device,
            "light map result",
            frame,
            OUTPUT_FORMAT,
            attach | wgpu::TextureUsages::COPY_SRC,
        );
        let output_view = output.create_view(&wgpu::TextureViewDescriptor::default());
        let uniform_entry = wgpu::BindGroupEntry {
            binding: 0,
            resource: uniform.as_entire_binding(),
        };
        let group = |pipeline: &wgpu::RenderPipeline, index, entries: &[wgpu::BindGroupEntry]| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("light map group"),
                layout: &pipeline.get_bind_group_layout(index),
                entries,
            })
        };
        let light_group = group(&self.light, 0, std::slice::from_ref(&uniform_entry));
        let map_entries: Vec<wgpu::BindGroupEntry<'_>> = match self.kind {
            LightMapKind::Depth { .. } => map_depth
                .iter()
                .map(|v| wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(v),
                })
                .chain([wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                }])
                .collect(),
            LightMapKind::Ids | LightMapKind::Projective => map_color
                .iter()
                .map(|v| wgpu::BindGroupEntry {
                    binding: if self.kind == LightMapKind::Ids { 2 } else { 3 },
                    resource: wgpu::BindingResource::TextureView(v),
                })
                .collect(),
        };
        let camera_groups = [
            group(&self.camera, 0, std::slice::from_ref(&uniform_entry)),
            group(&self.camera, 1, &map_entries),
        ];
        FrameResources {
            vertices: vertex_buffer,
            light_group,
            camera_groups,
            map_depth,
            map_color,
            camera_depth,
            output_view,
            output,
        }
    }

    /// The light pass: every triangle into a shadow map, the casters'
    /// (`0..casters` of the vertices) into an id map or coverage texture.
    pub(in crate::render) fn light_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        r: &FrameResources,
        casters: u32,
        total: u32,
    ) {
        let mut pass = passes::begin(
            encoder,
            "light map: light pass",
            r.map_color.as_ref().map(|view| {
                passes::color_attachment(view, wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT))
            }),
            r.map_depth
                .as_ref()
                .map(|view| passes::depth_attachment(view, Some(wgpu::LoadOp::Clear(1.0)), None)),
        );
        let count = match self.kind {
            LightMapKind::Depth { .. } => total,
            LightMapKind::Ids | LightMapKind::Projective => casters,
        };
        if count > 0 {
            pass.set_pipeline(&self.light);
            pass.set_bind_group(0, &r.light_group, &[]);
            pass.set_vertex_buffer(0, r.vertices.slice(..));
            pass.draw(0..count, 0..1);
        }
    }

    /// The camera pass: the scene with its own depth test into the result.
    pub(in crate::render) fn camera_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        r: &FrameResources,
        total: u32,
    ) {
        let mut pass = passes::begin(
            encoder,
            "light map: camera pass",
            Some(passes::color_attachment(
                &r.output_view,
                wgpu::LoadOp::Clear(wgpu::Color::RED),
            )),
            Some(passes::depth_attachment(
                &r.camera_depth,
                Some(wgpu::LoadOp::Clear(0.0)),
                None,
            )),
        );
        if total > 0 {
            pass.set_pipeline(&self.camera);
            pass.set_bind_group(0, &r.camera_groups[0], &[]);
            pass.set_bind_group(1, &r.camera_groups[1], &[]);
            pass.set_vertex_buffer(0, r.vertices.slice(..));
            pass.draw(0..total, 0..1);
        }
    }
}
