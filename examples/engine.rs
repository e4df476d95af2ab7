//! An engine's frame with this crate's shadow volumes, through the public
//! API only: the "engine" creates its own wgpu device, its own
//! depth-stencil and colour targets and its own scene and lighting
//! shaders; the crate builds the volumes (CPU), batches them per light,
//! and records the stencil pass into the engine's command encoder.
//!
//! Three casters (a cube, a torus, an open tube) on a ground plane, two
//! lights (a point light and a sun). Per light: the stencil pass, then the
//! engine's lighting pass where the stencil is 0, which also writes the
//! light's "lit" mask so `tests/engine_example.rs` can check every pixel
//! against the CPU ground truth.
//!
//! ```text
//! cargo run --release --example engine [-- OUT.png]
//! ```
//!
//! `SHADOW_VOLUME_BACKEND=gl` runs it on GL.

use glam::{Mat4, Vec3};
use shadow_volume::render::{
    fragment_depth, unshadowed_depth_stencil, volume_vertex_layout, write_png, GpuVolumes,
    ShadowVolumePass, VolumePassConfig,
};
use shadow_volume::{mesh::shapes, Mesh};
use shadow_volume::{
    volume::{choose_for_caster, Camera, VolumeBatch},
    Method, ShadowVolume,
};
use shadow_volume::{Caster, Light, VolumeBuilder, VolumeOptions};

/// Image size.
pub const WIDTH: u32 = 480;
/// Image height.
pub const HEIGHT: u32 = 320;

/// The engine's own shaders: a depth pre-pass with ambient light and a
/// Lambert lighting pass. The clip position is computed exactly as the
/// crate's `VOLUME_WGSL` does (`view_proj * vec4 position`, `@invariant`),
/// so the light caps' depths equal the scene's. On wgpu's GL backend the
/// volume pass writes its depth from the fragment shader
/// (`VolumePassConfig::fragment_depth`), so the `*_depth` entry points
/// write the scene's the same way: `z / w` of the interpolated clip
/// position.
const ENGINE_WGSL: &str = r#"
struct Frame { view_proj: mat4x4<f32>, light: vec4<f32>, color: vec4<f32> }
@group(0) @binding(0) var<uniform> frame: Frame;
struct Out {
    @invariant @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) clip_zw: vec2<f32>,
}
@vertex fn vs_scene(@location(0) position: vec4<f32>) -> Out {
    var out: Out;
    out.clip = frame.view_proj * position;
    out.world = position.xyz;
    out.clip_zw = out.clip.zw;
    return out;
}
fn ambient() -> vec4<f32> { return vec4<f32>(0.08, 0.08, 0.09, 1.0); }
@fragment fn fs_ambient() -> @location(0) vec4<f32> { return ambient(); }
struct AmbientDepth { @location(0) color: vec4<f32>, @builtin(frag_depth) depth: f32 }
@fragment fn fs_ambient_depth(in: Out) -> AmbientDepth {
    return AmbientDepth(ambient(), in.clip_zw.x / in.clip_zw.y);
}
struct Lit { @location(0) color: vec4<f32>, @location(1) mask: vec4<f32> }
@fragment fn fs_light(in: Out) -> Lit { return lit(in); }
struct LitDepth { @location(0) color: vec4<f32>, @location(1) mask: vec4<f32>, @builtin(frag_depth) depth: f32 }
@fragment fn fs_light_depth(in: Out) -> LitDepth {
    let l = lit(in);
    return LitDepth(l.color, l.mask, in.clip_zw.x / in.clip_zw.y);
}
fn lit(in: Out) -> Lit {
    let c = cross(dpdx(in.world), dpdy(in.world));
    var n = vec3<f32>(0.0, 0.0, 1.0);
    if length(c) > 0.0 { n = normalize(c); }
    let to_light = frame.light.xyz - in.world * frame.light.w;
    let lambert = abs(dot(n, normalize(to_light)));
    var out: Lit;
    out.color = vec4<f32>(frame.color.rgb * lambert, 0.0);
    out.mask = vec4<f32>(1.0);
    return out;
}
"#;

/// The scene: `(name, mesh, casts a shadow)`.
pub fn scene() -> Vec<(&'static str, Mesh, bool)> {
    vec![
        (
            "ground",
            shapes::grid(
                Vec3::new(-6.0, -6.0, 0.0),
                Vec3::new(12.0, 0.0, 0.0),
                Vec3::new(0.0, 12.0, 0.0),
                12,
                12,
            ),
            false,
        ),
        (
            "cube",
            shapes::cube(Vec3::new(-2.4, -0.6, 0.0), Vec3::new(-1.2, 0.6, 1.2)),
            true,
        ),
        (
            "torus",
            shapes::torus(Vec3::new(0.6, 0.4, 1.1), 0.9, 0.3, 32, 16),
            true,
        ),
        (
            "tube",
            shapes::open_cylinder(Vec3::new(2.6, -1.0, 0.0), 0.6, 0.2, 1.8, 24, 3),
            true,
        ),
    ]
}

/// The lights: a point light and a sun.
pub fn lights() -> Vec<Light> {
    [
        Light::point(Vec3::new(1.5, -2.0, 6.0)),
        Light::directional(Vec3::new(-0.5, -0.4, 1.0)),
    ]
    .into_iter()
    .flatten()
    .collect()
}

/// The camera: eye, target, vertical field of view, near plane.
pub fn camera() -> (Vec3, Vec3, f32, f32) {
    (
        Vec3::new(0.5, -7.5, 4.5),
        Vec3::new(0.3, 0.0, 0.6),
        0.9,
        0.1,
    )
}

/// `projection × view` (infinite reverse-Z).
pub fn view_proj() -> Mat4 {
    let (eye, target, fov, near) = camera();
    Mat4::perspective_infinite_reverse_rh(fov, WIDTH as f32 / HEIGHT as f32, near)
        * Mat4::look_at_rh(eye, target, Vec3::Z)
}

/// What a frame produced.
pub struct Output {
    /// The adapter's name and backend.
    pub adapter: String,
    /// The lit image, RGBA8, top row first.
    pub color: Vec<[u8; 4]>,
    /// Per light: 255 where the light was added (stencil 0), top row first.
    pub lit: Vec<Vec<u8>>,
    /// Per light, per caster: the volume and how it was drawn.
    pub volumes: Vec<Vec<(ShadowVolume, Method)>>,
    /// The scene's welded positions and indices as drawn.
    pub scene_positions: Vec<[f32; 3]>,
    /// Indices into `scene_positions`.
    pub scene_indices: Vec<u32>,
    /// Per scene triangle, its object.
    pub triangle_object: Vec<u32>,
    /// `GpuVolumes::allocations` after the second frame (buffers reused).
    pub allocations: Vec<usize>,
}

/// The engine's device: Vulkan (or GL with `SHADOW_VOLUME_BACKEND=gl`).
fn device() -> Result<(wgpu::Device, wgpu::Queue, String, wgpu::Features), String> {
    let gl = std::env::var("SHADOW_VOLUME_BACKEND").is_ok_and(|b| b.eq_ignore_ascii_case("gl"));
    for backends in if gl {
        vec![wgpu::Backends::GL]
    } else {
        vec![wgpu::Backends::VULKAN, wgpu::Backends::GL]
    } {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let Ok(adapter) =
            pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
        else {
            continue;
        };
        let features = adapter.features() & wgpu::Features::DEPTH_CLIP_CONTROL;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("engine"),
            required_features: features,
            ..Default::default()
        }))
        .map_err(|e| e.to_string())?;
        return Ok((
            device,
            queue,
            format!("{} ({:?})", info.name, info.backend),
            features,
        ));
    }
    Err("no adapter: install mesa-vulkan-drivers".into())
}

fn texture(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: None,
        size: wgpu::Extent3d {
            width: WIDTH,
            height: HEIGHT,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// Renders the frame twice (the second time reusing every buffer) and
/// reads back the second.
pub fn render() -> Result<Output, Box<dyn std::error::Error>> {
    let (device, queue, adapter, features) = device()?;
    let depth_format = wgpu::TextureFormat::Depth24PlusStencil8;
    let color_format = wgpu::TextureFormat::Rgba8Unorm;
    let mask_format = wgpu::TextureFormat::R8Unorm;

    // --- the engine's scene: welded triangles, vec4 positions (w = 1)
    let objects = scene();
    let casters: Vec<Option<Caster>> = objects
        .iter()
        .map(|(_, m, casts)| casts.then(|| Caster::new(m)))
        .collect();
    let (mut scene_positions, mut scene_indices, mut triangle_object) = (vec![], vec![], vec![]);
    for (o, ((_, mesh, _), caster)) in objects.iter().zip(&casters).enumerate() {
        let receiver;
        let adjacency = match caster {
            Some(c) => c.adjacency(),
            None => {
                receiver = shadow_volume::Adjacency::new(mesh);
                &receiver
            }
        };
        let base = scene_positions.len() as u32;
        scene_positions.extend(adjacency.positions().iter().map(|p| p.to_array()));
        for t in adjacency.triangles() {
            scene_indices.extend(t.iter().map(|&i| i + base));
            triangle_object.push(o as u32);
        }
    }
    let vertices: Vec<[f32; 4]> = scene_positions
        .iter()
        .map(|p| [p[0], p[1], p[2], 1.0])
        .collect();
    use wgpu::util::DeviceExt;
    let scene_vb = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("scene vertices"),
        contents: bytemuck::cast_slice(&vertices),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let scene_ib = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("scene indices"),
        contents: bytemuck::cast_slice(&scene_indices),
        usage: wgpu::BufferUsages::INDEX,
    });

    // --- the engine's pipelines
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("engine"),
        source: wgpu::ShaderSource::Wgsl(ENGINE_WGSL.into()),
    });
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: None,
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: None,
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let unclipped_depth = features.contains(wgpu::Features::DEPTH_CLIP_CONTROL);
    let pipeline =
        |fs: &str, depth: wgpu::DepthStencilState, targets: &[Option<wgpu::ColorTargetState>]| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(fs),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some("vs_scene"),
                    compilation_options: Default::default(),
                    buffers: &[Some(volume_vertex_layout())],
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: Some(wgpu::Face::Back),
                    unclipped_depth,
                    ..Default::default()
                },
                depth_stencil: Some(depth),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
    // GL: the scene's depth from the fragment shader, as the volumes'.
    let gl_depth = fragment_depth(device.adapter_info().backend);
    let opaque = Some(wgpu::ColorTargetState::from(color_format));
    let depth_prepass = pipeline(
        if gl_depth {
            "fs_ambient_depth"
        } else {
            "fs_ambient"
        },
        wgpu::DepthStencilState {
            format: depth_format,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Greater),
            stencil: Default::default(),
            bias: Default::default(),
        },
        &[opaque],
    );
    let additive = Some(wgpu::ColorTargetState {
        format: color_format,
        blend: Some(wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent::REPLACE,
        }),
        write_mask: wgpu::ColorWrites::ALL,
    });
    let lighting = pipeline(
        if gl_depth {
            "fs_light_depth"
        } else {
            "fs_light"
        },
        unshadowed_depth_stencil(depth_format),
        &[additive, Some(wgpu::ColorTargetState::from(mask_format))],
    );

    // --- the crate's stencil pass, built for the engine's device
    let config = VolumePassConfig::for_device(&device, depth_format, 1);
    let volume_pass = ShadowVolumePass::new(&device, &config)?;
    let volume_camera = volume_pass.camera(&device);
    let lights = lights();
    let mut gpu_volumes: Vec<GpuVolumes> =
        lights.iter().map(|_| GpuVolumes::new(&device)).collect();
    let view_proj = view_proj();
    let (eye, target, fov, near) = camera();
    let cam = Camera::look_at(
        eye,
        target,
        Vec3::Z,
        fov,
        WIDTH as f32 / HEIGHT as f32,
        near,
    )?;

    // --- targets
    let attach = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
    let color = texture(&device, color_format, attach);
    let depth = texture(
        &device,
        depth_format,
        wgpu::TextureUsages::RENDER_ATTACHMENT,
    );
    let masks: Vec<wgpu::Texture> = lights
        .iter()
        .map(|_| texture(&device, mask_format, attach))
        .collect();
    let view = |t: &wgpu::Texture| t.create_view(&Default::default());
    let (color_view, depth_view) = (view(&color), view(&depth));

    let uniform = |light: [f32; 4], rgb: [f32; 3]| {
        let mut bytes = view_proj.to_cols_array().to_vec();
        bytes.extend(light);
        bytes.extend([rgb[0], rgb[1], rgb[2], 0.0]);
        let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: bytemuck::cast_slice(&bytes),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer.as_entire_binding(),
            }],
        })
    };
    let ambient_group = uniform([0.0; 4], [0.0; 3]);
    let colors = [[0.75, 0.7, 0.6], [0.35, 0.38, 0.45]];
    let light_groups: Vec<wgpu::BindGroup> = lights
        .iter()
        .zip(colors)
        .map(|(l, c)| uniform(l.homogeneous().to_array(), c))
        .collect();

    let mut builder = VolumeBuilder::new();
    let mut batch = VolumeBatch::default();
    let mut volumes = Vec::new();
    for _frame in 0..2 {
        volumes.clear();
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("depth + ambient"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &color_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(0.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(0),
                        store: wgpu::StoreOp::Store,
                    }),
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&depth_prepass);
            pass.set_bind_group(0, &ambient_group, &[]);
            pass.set_vertex_buffer(0, scene_vb.slice(..));
            pass.set_index_buffer(scene_ib.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..scene_indices.len() as u32, 0, 0..1);
        }
        volume_camera.set_view_proj(&queue, view_proj);
        for (l, &light) in lights.iter().enumerate() {
            // CPU: each caster's volume with its method, batched
            batch.clear();
            let mut per_caster = Vec::new();
            for caster in casters.iter().flatten() {
                let method =
                    choose_for_caster(caster, VolumeOptions::DEFAULT.scheme, light, &cam, None);
                let v = builder.build_buffers(caster, light, &VolumeOptions::DEFAULT)?;
                batch.push_buffers(&v.buffers, method)?;
                per_caster.push((v, method));
            }
            volumes.push(per_caster);
            gpu_volumes[l].upload(&device, &queue, &batch)?;
            // GPU: the stencil pass, then this light where the stencil is 0
            volume_pass.record(&mut encoder, &depth_view, &volume_camera, &gpu_volumes[l]);
            let mask_view = view(&masks[l]);
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("lighting"),
                color_attachments: &[
                    Some(wgpu::RenderPassColorAttachment {
                        view: &color_view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Load,
                            store: wgpu::StoreOp::Store,
                        },
                    }),
                    Some(wgpu::RenderPassColorAttachment {
                        view: &mask_view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                            store: wgpu::StoreOp::Store,
                        },
                    }),
                ],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    }),
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&lighting);
            pass.set_bind_group(0, &light_groups[l], &[]);
            pass.set_stencil_reference(0);
            pass.set_vertex_buffer(0, scene_vb.slice(..));
            pass.set_index_buffer(scene_ib.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..scene_indices.len() as u32, 0, 0..1);
        }
        queue.submit([encoder.finish()]);
    }

    // --- read back the lit image and the masks
    let read = |t: &wgpu::Texture, bytes_per_pixel: u32| -> Result<Vec<u8>, String> {
        let row = WIDTH * bytes_per_pixel;
        let padded = row.next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: u64::from(padded * HEIGHT),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        encoder.copy_texture_to_buffer(
            t.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(HEIGHT),
                },
            },
            t.size(),
        );
        queue.submit([encoder.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map_err(|e| e.to_string())?;
        rx.recv()
            .map_err(|e| e.to_string())?
            .map_err(|e| e.to_string())?;
        let data = buffer.get_mapped_range(..).map_err(|e| e.to_string())?;
        Ok(data
            .chunks(padded as usize)
            .flat_map(|r| r[..row as usize].to_vec())
            .collect())
    };
    let color_bytes = read(&color, 4)?;
    let color = color_bytes
        .chunks_exact(4)
        .map(|c| [c[0], c[1], c[2], 255])
        .collect();
    let lit = masks.iter().map(|m| read(m, 1)).collect::<Result<_, _>>()?;
    Ok(Output {
        adapter,
        color,
        lit,
        volumes,
        scene_positions,
        scene_indices,
        triangle_object,
        allocations: gpu_volumes.iter().map(GpuVolumes::allocations).collect(),
    })
}

#[allow(dead_code)] // `tests/engine_example.rs` includes this file as a module
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out_path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "out/engine.png".into());
    if let Some(dir) = std::path::Path::new(&out_path).parent() {
        std::fs::create_dir_all(dir)?;
    }
    let start = std::time::Instant::now();
    let out = render()?;
    write_png(std::path::Path::new(&out_path), WIDTH, HEIGHT, &out.color)?;
    println!("adapter: {}", out.adapter);
    for (l, per_caster) in out.volumes.iter().enumerate() {
        let lit = out.lit[l].iter().filter(|&&m| m > 127).count();
        let methods: Vec<&str> = per_caster.iter().map(|(_, m)| m.name()).collect();
        println!(
            "light {l}: casters drawn with {methods:?}, {lit} pixels lit, buffers allocated {}",
            out.allocations[l]
        );
    }
    println!(
        "wrote {out_path} ({WIDTH}x{HEIGHT}) in {:.2} s (two frames)",
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
