//! The render pipelines, created once per [`crate::render::Renderer`].

use std::num::NonZeroU64;

use wgpu::{
    BlendComponent, BlendFactor, BlendOperation, BlendState, ColorTargetState, ColorWrites,
    CompareFunction, DepthBiasState, DepthStencilState, Face, FrontFace, StencilFaceState,
    StencilOperation, StencilState, TextureFormat,
};

/// Colour target of the lit image.
pub(in crate::render) const COLOR_FORMAT: TextureFormat = TextureFormat::Rgba8Unorm;
/// Colour target of the stencil-through-colour readback.
pub(in crate::render) const BITS_FORMAT: TextureFormat = TextureFormat::R8Unorm;
/// The light's depth map of the shadow-mapping baseline.
pub(in crate::render) const SHADOW_DEPTH_FORMAT: TextureFormat = TextureFormat::Depth32Float;
/// Size of [`Uniforms`] in bytes.
pub(in crate::render) const UNIFORM_SIZE: u64 = std::mem::size_of::<Uniforms>() as u64;

/// One uniform block (`Uniforms` in `shaders.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(in crate::render) struct Uniforms {
    pub view_proj: [[f32; 4]; 4],
    pub eye: [f32; 4],
    /// rgb ambient, a albedo.
    pub ambient: [f32; 4],
    pub light: [f32; 4],
    pub color: [f32; 4],
    /// A spot light's unit axis and the cosine of its outer angle; all
    /// zero for other lights.
    pub spot: [f32; 4],
    /// The cosine of its inner angle and its range (`f32::MAX`: none).
    pub spot_falloff: [f32; 4],
}

const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 1] = [wgpu::VertexAttribute {
    format: wgpu::VertexFormat::Float32x4,
    offset: 0,
    shader_location: 0,
}];

/// Every mesh (scene and volumes) is a `vec4` position stream.
const VERTEX_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: 16,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &VERTEX_ATTRIBUTES,
};

/// Passes where `(stencil & read_mask) == (reference & read_mask)`; writes nothing.
const fn stencil_equal(read_mask: u32) -> StencilState {
    let face = StencilFaceState {
        compare: CompareFunction::Equal,
        fail_op: StencilOperation::Keep,
        depth_fail_op: StencilOperation::Keep,
        pass_op: StencilOperation::Keep,
    };
    StencilState {
        front: face,
        back: face,
        read_mask,
        write_mask: 0,
    }
}

/// The pipelines and the one bind group layout they share.
#[derive(Debug)]
pub(in crate::render) struct Pipelines {
    pub bind_group_layout: wgpu::BindGroupLayout,
    /// Pass 1: depth (written, `Greater`) and ambient colour.
    pub scene: wgpu::RenderPipeline,
    /// Pass 2c: depth `Equal`, stencil `Equal` 0, additive.
    pub light: wgpu::RenderPipeline,
    /// Pass 2b on adapters without stencil copies: one per stencil bit.
    pub stencil_bits: Vec<wgpu::RenderPipeline>,
    /// Shadow-map baseline: group 1 (the light's uniforms, its depth map,
    /// a comparison sampler).
    pub shadow_bind_group_layout: wgpu::BindGroupLayout,
    /// Shadow-map baseline: camera view at `Equal` depth, 1 = shadowed
    /// into an R8 target.
    pub shadow_test: wgpu::RenderPipeline,
    shader: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
}

impl Pipelines {
    pub fn new(
        device: &wgpu::Device,
        depth_format: TextureFormat,
        unclipped_depth: bool,
        colour_pass_readback: bool,
        fragment_depth: bool,
    ) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shadow-volume shaders"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shaders.wgsl").into()),
        });
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shadow-volume uniforms"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: NonZeroU64::new(UNIFORM_SIZE),
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow-volume layout"),
            bind_group_layouts: &[Some(&bind_group_layout)],
            immediate_size: 0,
        });

        let shadow_bind_group_layout =
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("shadow map"),
                entries: &[
                    wgpu::BindGroupLayoutEntry {
                        binding: 0,
                        visibility: wgpu::ShaderStages::FRAGMENT,
                        ty: wgpu::BindingType::Buffer {
                            ty: wgpu::BufferBindingType::Uniform,
                            has_dynamic_offset: false,
                            min_binding_size: NonZeroU64::new(UNIFORM_SIZE),
                        },
                        count: None,
                    },
                    wgpu::BindGroupLayoutEntry {
                        binding: 1,
                        visibility: wgpu::ShaderStages::FRAGMENT,
                        ty: wgpu::BindingType::Texture {
                            sample_type: wgpu::TextureSampleType::Depth,
                            view_dimension: wgpu::TextureViewDimension::D2,
                            multisampled: false,
                        },
                        count: None,
                    },
                    wgpu::BindGroupLayoutEntry {
                        binding: 2,
                        visibility: wgpu::ShaderStages::FRAGMENT,
                        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                        count: None,
                    },
                ],
            });
        let shadow_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow map test layout"),
            bind_group_layouts: &[Some(&bind_group_layout), Some(&shadow_bind_group_layout)],
            immediate_size: 0,
        });

        // Identical rasterisation state everywhere the scene or a volume is
        // drawn, so all passes see the same fragments at the same depths.
        let primitive = |cull_mode: Option<Face>| wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            strip_index_format: None,
            front_face: FrontFace::Ccw,
            cull_mode,
            unclipped_depth,
            polygon_mode: wgpu::PolygonMode::Fill,
            conservative: false,
        };
        let depth = |write: bool, compare: Option<CompareFunction>, stencil: StencilState| {
            Some(DepthStencilState {
                format: depth_format,
                depth_write_enabled: Some(write),
                depth_compare: compare,
                stencil,
                bias: DepthBiasState::default(),
            })
        };
        let vertex = wgpu::VertexState {
            module: &shader,
            entry_point: Some("vs_main"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            buffers: &[Some(VERTEX_LAYOUT)],
        };
        // On GL the depth-tested passes write their depth from the fragment
        // shader (`depth_rules.rs`): the `*_depth` twin of each entry point.
        let depth_entry = |entry_point: &'static str| match (fragment_depth, entry_point) {
            (false, e) => e,
            (true, "fs_ambient") => "fs_ambient_depth",
            (true, "fs_light") => "fs_light_depth",
            (true, "fs_shadow_map") => "fs_shadow_map_depth",
            (true, e) => e,
        };
        let fragment = |entry_point: &'static str, targets| wgpu::FragmentState {
            module: &shader,
            entry_point: Some(depth_entry(entry_point)),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            targets,
        };
        let pipeline = |label: &str,
                        layout: &wgpu::PipelineLayout,
                        vertex: wgpu::VertexState<'_>,
                        cull: Option<Face>,
                        depth_stencil: Option<DepthStencilState>,
                        fragment: Option<wgpu::FragmentState<'_>>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
                vertex,
                primitive: primitive(cull),
                depth_stencil,
                multisample: wgpu::MultisampleState::default(),
                fragment,
                multiview_mask: None,
                cache: None,
            })
        };

        let opaque = [Some(ColorTargetState {
            format: COLOR_FORMAT,
            blend: None,
            write_mask: ColorWrites::ALL,
        })];
        let add = BlendComponent {
            src_factor: BlendFactor::One,
            dst_factor: BlendFactor::One,
            operation: BlendOperation::Add,
        };
        let additive = [Some(ColorTargetState {
            format: COLOR_FORMAT,
            blend: Some(BlendState {
                color: add,
                alpha: add,
            }),
            write_mask: ColorWrites::ALL,
        })];

        let scene = pipeline(
            "scene depth + ambient",
            &layout,
            vertex.clone(),
            Some(Face::Back),
            depth(
                true,
                Some(CompareFunction::Greater),
                StencilState::default(),
            ),
            Some(fragment("fs_ambient", &opaque)),
        );
        let shadow_target = [Some(ColorTargetState {
            format: BITS_FORMAT,
            blend: None,
            write_mask: ColorWrites::ALL,
        })];
        let shadow_test = pipeline(
            "shadow map test",
            &shadow_layout,
            vertex.clone(),
            Some(Face::Back),
            depth(false, Some(CompareFunction::Equal), StencilState::default()),
            Some(fragment("fs_shadow_map", &shadow_target)),
        );
        let light = pipeline(
            "lighting",
            &layout,
            vertex,
            Some(Face::Back),
            depth(false, Some(CompareFunction::Equal), stencil_equal(0xff)),
            Some(fragment("fs_light", &additive)),
        );

        let mut stencil_bits = Vec::new();
        if colour_pass_readback {
            // Full-screen triangles: no vertex buffer, no uniforms.
            let empty = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("stencil bits layout"),
                bind_group_layouts: &[],
                immediate_size: 0,
            });
            let bit_value = BlendComponent {
                src_factor: BlendFactor::Constant,
                dst_factor: BlendFactor::One,
                operation: BlendOperation::Add,
            };
            let bits_target = [Some(ColorTargetState {
                format: BITS_FORMAT,
                blend: Some(BlendState {
                    color: bit_value,
                    alpha: bit_value,
                }),
                write_mask: ColorWrites::ALL,
            })];
            for bit in 0..8 {
                stencil_bits.push(pipeline(
                    "stencil bit to colour",
                    &empty,
                    wgpu::VertexState {
                        module: &shader,
                        entry_point: Some("vs_fullscreen"),
                        compilation_options: wgpu::PipelineCompilationOptions::default(),
                        buffers: &[],
                    },
                    None,
                    depth(false, None, stencil_equal(1 << bit)),
                    Some(fragment("fs_one", &bits_target)),
                ));
            }
        }

        Self {
            bind_group_layout,
            scene,
            light,
            stencil_bits,
            shadow_bind_group_layout,
            shadow_test,
            shader,
            layout,
        }
    }

    /// The depth-only pass from a light into a [`SHADOW_DEPTH_FORMAT`] map
    /// (standard Z, `Less`), no culling, with `bias`.
    pub fn shadow_depth(
        &self,
        device: &wgpu::Device,
        bias: DepthBiasState,
    ) -> wgpu::RenderPipeline {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("shadow map depth"),
            layout: Some(&self.layout),
            vertex: wgpu::VertexState {
                module: &self.shader,
                entry_point: Some("vs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[Some(VERTEX_LAYOUT)],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                strip_index_format: None,
                front_face: FrontFace::Ccw,
                cull_mode: None,
                unclipped_depth: false,
                polygon_mode: wgpu::PolygonMode::Fill,
                conservative: false,
            },
            depth_stencil: Some(DepthStencilState {
                format: SHADOW_DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(CompareFunction::Less),
                stencil: StencilState::default(),
                bias,
            }),
            multisample: wgpu::MultisampleState::default(),
            fragment: None,
            multiview_mask: None,
            cache: None,
        })
    }
}
