//! An engine's frame with this crate's shadow volumes, through the public
//! API only: the "engine" creates its own wgpu device, its own
//! depth-stencil and colour targets and its own scene and lighting
//! shaders; the crate builds the volumes (CPU), batches them per light,
//! and records the stencil pass into the engine's command encoder.
//!
//! Four casters (a cube, a torus, a mirrored small cube above it, an open
//! tube) on a ground plane, two
//! lights (a point light and a sun). Every object is built once in its
//! model space and drawn with its model matrix (rotated, translated, the
//! tube mirrored), the way an engine draws: `clip = view_proj * (model *
//! p)`, the crate's `CLIP_WGSL` in the engine's own shader. The whole
//! scene can be moved far from the origin (`render_at`): it is then drawn
//! camera-relative, every matrix and light taken relative to a
//! `RenderOrigin` at the eye in `f64`. Per light: the stencil pass, then
//! the engine's lighting pass where the stencil is 0, which also writes the
//! light's "lit" mask so `tests/engine_example.rs` can check every pixel
//! against the CPU ground truth.
//!
//! ```text
//! cargo run --release --example engine [-- OUT.png [OFFSET]]
//! ```
//!
//! `SHADOW_VOLUME_BACKEND=gl` runs it on GL.

use glam::{DMat4, DQuat, DVec3, Mat4, Vec3};
use shadow_volume::render::{
    fragment_depth, unshadowed_depth_stencil, volume_vertex_layout, write_png, ComputeCapacity,
    ComputeCaster, ComputeVolumePass, ComputeVolumes, DepthConvention, EdgeMeshPass, GpuEdgeMesh,
    GpuVolumes, ShadowVolumePass, VolumeLight, VolumePassConfig, CLIP_WGSL,
};
use shadow_volume::volume::edge_mesh::EdgeMesh;
use shadow_volume::{mesh::shapes, Mesh, Placement, RenderOrigin};
use shadow_volume::{
    volume::{choose_for_placed, volume_bounds, Camera, ScreenRect, VolumeBatch},
    Method, ShadowVolume,
};
use shadow_volume::{Caster, Light, VolumeBuilder, VolumeOptions};

/// Image size.
pub const WIDTH: u32 = 480;
/// Image height.
pub const HEIGHT: u32 = 320;

/// The engine's own shaders: a depth pre-pass with ambient light and a
/// Lambert lighting pass, each object at its model matrix (group 1). The
/// clip position is computed by the crate's `shadow_volume_clip`
/// (`CLIP_WGSL`, prepended), `@invariant`, as the volumes' is, so the
/// light caps' depths equal the scene's. On wgpu's GL backend the
/// volume pass writes its depth from the fragment shader
/// (`VolumePassConfig::fragment_depth`), so the `*_depth` entry points
/// write the scene's the same way: `z / w` of the interpolated clip
/// position.
const ENGINE_WGSL: &str = r#"
struct Frame { view_proj: mat4x4<f32>, light: vec4<f32>, color: vec4<f32> }
@group(0) @binding(0) var<uniform> frame: Frame;
struct Object { model: mat4x4<f32> }
@group(1) @binding(0) var<uniform> object: Object;
struct Out {
    @invariant @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(perspective, center) clip_zw: vec2<f32>,
}
@vertex fn vs_scene(@location(0) position: vec4<f32>) -> Out {
    var out: Out;
    out.clip = shadow_volume_clip(frame.view_proj, object.model, position);
    out.world = (object.model * position).xyz;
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

/// The scene, near the origin: `(name, mesh in model space, casts a
/// shadow, model matrix)`.
pub fn scene() -> Vec<(&'static str, Mesh, bool, DMat4)> {
    let turn = |axis: DVec3, angle: f64, at: DVec3| {
        DMat4::from_rotation_translation(DQuat::from_axis_angle(axis.normalize(), angle), at)
    };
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
            DMat4::IDENTITY,
        ),
        (
            "cube",
            shapes::cube(Vec3::new(-0.6, -0.6, 0.0), Vec3::new(0.6, 0.6, 1.2)),
            true,
            turn(DVec3::Z, 0.5, DVec3::new(-1.8, 0.0, 0.0)),
        ),
        (
            "torus",
            shapes::torus(Vec3::ZERO, 0.9, 0.3, 32, 16),
            true,
            turn(DVec3::new(1.0, 0.3, 0.0), 0.45, DVec3::new(0.6, 0.4, 1.1)),
        ),
        (
            // a mirrored, scaled instance of the cube floating between the
            // point light and the torus: the two shadows overlap, so a
            // mirrored volume counted with the wrong sign would cancel
            // the torus's there
            "mirrored cube",
            shapes::cube(Vec3::new(-0.6, -0.6, 0.0), Vec3::new(0.6, 0.6, 1.2)),
            true,
            DMat4::from_translation(DVec3::new(1.14, -1.04, 3.9))
                * DMat4::from_scale(DVec3::new(-0.5, 0.5, 0.5))
                * DMat4::from_rotation_z(0.7),
        ),
        (
            // mirrored: an engine's flipped instance of an asset
            "tube",
            shapes::open_cylinder(Vec3::ZERO, 0.6, 0.2, 1.8, 24, 3),
            true,
            DMat4::from_translation(DVec3::new(2.6, -1.0, 0.0))
                * DMat4::from_scale(DVec3::new(-1.0, 1.0, 1.0))
                * DMat4::from_rotation_z(0.3),
        ),
    ]
}

/// The lights near the origin, homogeneous: a point light and a sun.
pub fn lights() -> [glam::DVec4; 2] {
    [
        glam::DVec4::new(1.5, -2.0, 6.0, 1.0),
        glam::DVec4::new(-0.5, -0.4, 1.0, 0.0),
    ]
}

/// The camera near the origin: eye, target, vertical field of view, near
/// plane.
pub fn camera() -> (DVec3, DVec3, f32, f32) {
    (
        DVec3::new(0.5, -7.5, 4.5),
        DVec3::new(0.3, 0.0, 0.6),
        0.9,
        0.1,
    )
}

/// The frame as the GPU sees it, the scene moved by `offset`: every
/// matrix and light relative to a [`RenderOrigin`] at the eye.
pub struct View {
    /// The origin subtracted in `f64`.
    pub origin: RenderOrigin,
    /// `projection × view` relative to the origin, in the frame's depth
    /// convention.
    pub view_proj: Mat4,
    /// The same with infinite reverse-Z: what the ground truth casts rays
    /// with (the truth is geometric; the convention is the GPU's encoding).
    pub truth_view_proj: Mat4,
    /// The eye relative to the origin.
    pub eye: Vec3,
    /// Per object, its placement relative to the origin.
    pub placements: Vec<Placement>,
    /// The lights relative to the origin.
    pub lights: Vec<Light>,
    /// The camera relative to the origin, for the method choice.
    pub camera: Camera,
}

/// The view of the scene moved by `offset`, projected with `depth`'s
/// infinite projection.
///
/// # Panics
///
/// When `offset` is not finite.
pub fn view(offset: DVec3, depth: DepthConvention) -> View {
    let (eye, target, fov, near) = camera();
    let (eye, target) = (eye + offset, target + offset);
    let origin = RenderOrigin::new(eye).expect("a finite eye");
    let (fovd, aspect) = (f64::from(fov), f64::from(WIDTH) / f64::from(HEIGHT));
    let reverse = DMat4::perspective_infinite_reverse_rh(fovd, aspect, f64::from(near));
    let projection = match depth {
        DepthConvention::Standard => DMat4::perspective_infinite_rh(fovd, aspect, f64::from(near)),
        _ => reverse,
    };
    let look = DMat4::look_at_rh(eye, target, DVec3::Z);
    let view_proj = origin.view_proj(projection, look);
    let truth_view_proj = origin.view_proj(reverse, look);
    let placements = scene()
        .iter()
        .map(|(_, _, _, model)| {
            origin
                .place(DMat4::from_translation(offset) * *model)
                .expect("an invertible model matrix")
        })
        .collect();
    let lights = lights()
        .iter()
        .map(|&l| {
            let world = if l.w == 0.0 {
                l
            } else {
                (l.truncate() + offset).extend(1.0)
            };
            origin.light(world).expect("a usable light")
        })
        .collect();
    let rel = |p: DVec3| origin.point(p).as_vec3();
    let camera = Camera::look_at(
        rel(eye),
        rel(target),
        Vec3::Z,
        fov,
        WIDTH as f32 / HEIGHT as f32,
        near,
    )
    .expect("a valid camera");
    View {
        origin,
        view_proj,
        truth_view_proj,
        eye: rel(eye),
        placements,
        lights,
        camera,
    }
}

/// What a frame produced.
pub struct Output {
    /// The adapter's name and backend.
    pub adapter: String,
    /// The lit image, RGBA8, top row first.
    pub color: Vec<[u8; 4]>,
    /// Per light: 255 where the light was added (stencil 0), top row first.
    pub lit: Vec<Vec<u8>>,
    /// Per light, per caster: the volume (in the caster's model space), its
    /// object and how it was drawn.
    pub volumes: Vec<Vec<(ShadowVolume, usize, Method)>>,
    /// The scene's welded positions, placed in `f64` (relative to the
    /// origin), and its indices, wound as the engine draws them (a mirrored
    /// object's turned over).
    pub scene_positions: Vec<[f32; 3]>,
    /// Indices into `scene_positions`.
    pub scene_indices: Vec<u32>,
    /// Per scene triangle, its object.
    pub triangle_object: Vec<u32>,
    /// `GpuVolumes::allocations` after the second frame (buffers reused).
    pub allocations: Vec<usize>,
}

/// Where a caster's volume is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Path {
    /// On the CPU, batched (`VolumeBatch`, `GpuVolumes`).
    Cpu,
    /// By the vertex shader from the caster's static edge mesh.
    EdgeMesh,
    /// By compute shaders.
    Compute,
}

/// The engine's device: Vulkan (or GL with `SHADOW_VOLUME_BACKEND=gl`),
/// with its name, the features it was given and its downlevel flags.
type Device = (
    wgpu::Device,
    wgpu::Queue,
    String,
    wgpu::Features,
    wgpu::DownlevelFlags,
);

/// The engine's device: Vulkan (or GL with `SHADOW_VOLUME_BACKEND=gl`).
fn device() -> Result<Device, String> {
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
            adapter.get_downlevel_capabilities().flags,
        ));
    }
    Err("no adapter: install mesa-vulkan-drivers".into())
}

fn texture(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
    sample_count: u32,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: None,
        size: wgpu::Extent3d {
            width: WIDTH,
            height: HEIGHT,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// How a frame is drawn.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Settings {
    /// Caster `k` (in scene order, receivers skipped) builds its volume on
    /// `paths[k % paths.len()]`.
    pub paths: Vec<Path>,
    /// The depth convention.
    pub depth: DepthConvention,
    /// Samples per pixel (1, or 4 for MSAA: every target multisampled, the
    /// colour and the lit masks resolved).
    pub samples: u32,
    /// A method forced on every closed caster (the open tube keeps the
    /// choice, z-fail: z-pass is only valid for closed volumes); `None`:
    /// chosen per caster and light.
    pub method: Option<Method>,
    /// Scissor each edge-mesh and compute caster's volume to the pixels it
    /// can cover (`volume::volume_bounds`); culled where that is empty.
    pub scissor: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            paths: vec![Path::Cpu],
            depth: DepthConvention::ReverseZ,
            samples: 1,
            method: None,
            scissor: false,
        }
    }
}

/// Renders the frame with the scene moved by `offset`, every caster's
/// volume built on the CPU.
pub fn render_at(offset: DVec3) -> Result<Output, Box<dyn std::error::Error>> {
    render_with(offset, &Settings::default())
}

/// Renders the frame with the scene moved by `offset` twice (the second
/// time reusing every buffer) and reads back the second; every light's
/// volumes, whatever their path, are counted in one stencil pass.
pub fn render_with(
    offset: DVec3,
    settings: &Settings,
) -> Result<Output, Box<dyn std::error::Error>> {
    let (paths, depth, samples) = (&settings.paths, settings.depth, settings.samples);
    let (device, queue, adapter, features, downlevel) = device()?;
    let frame_view = view(offset, depth);
    let depth_format = wgpu::TextureFormat::Depth24PlusStencil8;
    let color_format = wgpu::TextureFormat::Rgba8Unorm;
    let mask_format = wgpu::TextureFormat::R8Unorm;

    // --- the engine's scene: welded model-space triangles, vec4 positions
    // (w = 1), one index range per object
    let objects = scene();
    let casters: Vec<Option<Caster>> = objects
        .iter()
        .map(|(_, m, casts, _)| casts.then(|| Caster::new(m)))
        .collect();
    let (mut model_positions, mut model_indices, mut triangle_object) = (vec![], vec![], vec![]);
    let (mut scene_positions, mut scene_indices) = (vec![], vec![]);
    let mut ranges = Vec::new();
    for (o, ((_, mesh, _, _), caster)) in objects.iter().zip(&casters).enumerate() {
        let receiver;
        let adjacency = match caster {
            Some(c) => c.adjacency(),
            None => {
                receiver = shadow_volume::Adjacency::new(mesh);
                &receiver
            }
        };
        let base = model_positions.len() as u32;
        let placed = &frame_view.placements[o];
        model_positions.extend(adjacency.positions().iter().map(|p| p.to_array()));
        scene_positions.extend(
            adjacency
                .positions()
                .iter()
                .map(|&p| placed.place_point(p).to_array()),
        );
        let start = model_indices.len() as u32;
        for t in adjacency.triangles() {
            model_indices.extend(t.iter().map(|&i| i + base));
            let [a, b, c] = t.map(|i| i + base);
            scene_indices.extend(if placed.mirrored() {
                [a, c, b]
            } else {
                [a, b, c]
            });
            triangle_object.push(o as u32);
        }
        ranges.push(start..model_indices.len() as u32);
    }
    let vertices: Vec<[f32; 4]> = model_positions
        .iter()
        .map(|p: &[f32; 3]| [p[0], p[1], p[2], 1.0])
        .collect();
    use wgpu::util::DeviceExt;
    let scene_vb = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("scene vertices"),
        contents: bytemuck::cast_slice(&vertices),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let scene_ib = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("scene indices"),
        contents: bytemuck::cast_slice(&model_indices),
        usage: wgpu::BufferUsages::INDEX,
    });

    // --- the engine's pipelines
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("engine"),
        // under MSAA the depth the GL path writes is taken per sample, as
        // the volumes' is
        source: wgpu::ShaderSource::Wgsl(
            format!("{CLIP_WGSL}{ENGINE_WGSL}")
                .replace(
                    "@interpolate(perspective, center)",
                    if samples > 1 {
                        "@interpolate(perspective, sample)"
                    } else {
                        "@interpolate(perspective, center)"
                    },
                )
                .into(),
        ),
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
    let object_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: None,
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX,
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
        bind_group_layouts: &[Some(&layout), Some(&object_layout)],
        immediate_size: 0,
    });
    // each object's model matrix, exactly the one its volumes are drawn with
    let object_groups: Vec<wgpu::BindGroup> = frame_view
        .placements
        .iter()
        .map(|p| {
            let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("model"),
                contents: bytemuck::cast_slice(&p.draw_matrix().to_cols_array()),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &object_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: buffer.as_entire_binding(),
                }],
            })
        })
        .collect();
    let unclipped_depth = features.contains(wgpu::Features::DEPTH_CLIP_CONTROL);
    // [counter-clockwise, clockwise] front faces: a mirrored object's
    // triangles turn over on screen, so an engine culls them the other way
    let pipeline =
        |fs: &str, depth: wgpu::DepthStencilState, targets: &[Option<wgpu::ColorTargetState>]| {
            [wgpu::FrontFace::Ccw, wgpu::FrontFace::Cw].map(|front_face| {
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
                        front_face,
                        cull_mode: Some(wgpu::Face::Back),
                        unclipped_depth,
                        ..Default::default()
                    },
                    depth_stencil: Some(depth.clone()),
                    multisample: wgpu::MultisampleState {
                        count: samples,
                        ..Default::default()
                    },
                    fragment: Some(wgpu::FragmentState {
                        module: &shader,
                        entry_point: Some(fs),
                        compilation_options: Default::default(),
                        targets,
                    }),
                    multiview_mask: None,
                    cache: None,
                })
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
            depth_compare: Some(depth.compare()),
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
    let config = VolumePassConfig {
        depth,
        ..VolumePassConfig::for_device(&device, depth_format, samples)
    };
    let volume_pass = ShadowVolumePass::new(&device, &config)?;
    let volume_camera = volume_pass.camera(&device);
    let lights = &frame_view.lights;
    let mut gpu_volumes: Vec<GpuVolumes> =
        lights.iter().map(|_| GpuVolumes::new(&device)).collect();
    let view_proj = frame_view.view_proj;
    // each caster's path, and what the GPU paths keep per caster (once)
    // and per caster and light (reused every frame)
    let mut path_of = vec![None; objects.len()];
    for (k, o) in (0..objects.len())
        .filter(|&o| casters[o].is_some())
        .enumerate()
    {
        path_of[o] = Some(paths[k % paths.len()]);
    }
    let extrude = EdgeMeshPass::new(&device, &volume_pass);
    let compute = if path_of.contains(&Some(Path::Compute)) {
        Some(ComputeVolumePass::new(&device, downlevel)?)
    } else {
        None
    };
    let mut edge_meshes = Vec::new();
    let mut compute_casters = Vec::new();
    for (o, caster) in casters.iter().enumerate() {
        let (mut edge, mut comp) = (None, None);
        if let Some(caster) = caster {
            match path_of[o] {
                Some(Path::EdgeMesh) => {
                    let mesh = EdgeMesh::new(caster, VolumeOptions::DEFAULT.scheme)?;
                    let gpu = GpuEdgeMesh::new(&device, &queue, &mesh)?;
                    let per_light: Vec<VolumeLight> =
                        lights.iter().map(|_| extrude.light(&device)).collect();
                    edge = Some((gpu, per_light));
                }
                Some(Path::Compute) => {
                    let pass = compute.as_ref().expect("the compute pipelines");
                    let gpu = ComputeCaster::new(&device, &queue, caster)?;
                    let capacity = ComputeCapacity::worst_case(caster.adjacency().face_count());
                    let per_light = lights
                        .iter()
                        .map(|_| ComputeVolumes::new(&device, pass, &gpu, capacity))
                        .collect::<Result<Vec<_>, _>>()?;
                    comp = Some((gpu, per_light));
                }
                _ => {}
            }
        }
        edge_meshes.push(edge);
        compute_casters.push(comp);
    }

    // --- targets: with MSAA, multisampled ones drawn into and resolved
    // into the single-sampled ones read back
    let attach = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
    let color = texture(&device, color_format, attach, 1);
    let depth_texture = texture(
        &device,
        depth_format,
        wgpu::TextureUsages::RENDER_ATTACHMENT,
        samples,
    );
    let masks: Vec<wgpu::Texture> = lights
        .iter()
        .map(|_| texture(&device, mask_format, attach, 1))
        .collect();
    let view = |t: &wgpu::Texture| t.create_view(&Default::default());
    let multisampled = |format| {
        (samples > 1).then(|| {
            let t = texture(
                &device,
                format,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
                samples,
            );
            view(&t)
        })
    };
    let color_ms = multisampled(color_format);
    let masks_ms: Vec<Option<wgpu::TextureView>> =
        lights.iter().map(|_| multisampled(mask_format)).collect();
    let (color_view, depth_view) = (view(&color), view(&depth_texture));
    // (the view drawn into, the view resolved into)
    let target = |ms: &Option<wgpu::TextureView>, single: wgpu::TextureView| match ms {
        Some(ms) => (ms.clone(), Some(single)),
        None => (single, None),
    };
    let (color_draw, color_resolve) = target(&color_ms, color_view.clone());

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

    // the scene, object by object, each with its model matrix and culling
    let draw_scene = |pass: &mut wgpu::RenderPass<'_>, pipelines: &[wgpu::RenderPipeline; 2]| {
        pass.set_vertex_buffer(0, scene_vb.slice(..));
        pass.set_index_buffer(scene_ib.slice(..), wgpu::IndexFormat::Uint32);
        for (o, range) in ranges.iter().enumerate() {
            let placed = &frame_view.placements[o];
            pass.set_pipeline(&pipelines[usize::from(placed.mirrored())]);
            pass.set_bind_group(1, &object_groups[o], &[]);
            pass.draw_indexed(range.clone(), 0, 0..1);
        }
    };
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
                    view: &color_draw,
                    depth_slice: None,
                    resolve_target: color_resolve.as_ref(),
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(depth.clear_depth()),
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
            pass.set_bind_group(0, &ambient_group, &[]);
            draw_scene(&mut pass, &depth_prepass);
        }
        volume_camera.set_view_proj(&queue, view_proj);
        for (l, &light) in lights.iter().enumerate() {
            // each caster's volume in its model space, against the light
            // brought there in f64, with its method: CPU casters batched
            // with their model matrices, edge-mesh casters given the
            // model-space light and the matrix, compute casters dispatched
            batch.clear();
            let mut per_caster = Vec::new();
            for (o, caster) in casters.iter().enumerate() {
                let Some(caster) = caster else { continue };
                let placed = &frame_view.placements[o];
                let scheme = VolumeOptions::DEFAULT.scheme;
                let chosen =
                    choose_for_placed(caster, placed, scheme, light, &frame_view.camera, None);
                let method = match settings.method {
                    Some(m) if caster.report().closed => m,
                    _ => chosen,
                };
                let model_light = placed.light_in_model(light)?;
                // the GPU paths decide facing with `Fast`: the CPU volume
                // kept for the truth does too
                let options = match path_of[o] {
                    Some(Path::Cpu) => VolumeOptions::DEFAULT,
                    _ => VolumeOptions::DEFAULT.with_precision(shadow_volume::Precision::Fast),
                };
                let v = builder.build_buffers(caster, model_light, &options)?;
                match path_of[o] {
                    Some(Path::EdgeMesh) => {
                        let (_, per_light) = edge_meshes[o].as_ref().expect("an edge mesh");
                        per_light[l].set_placed(&queue, light, placed)?;
                    }
                    Some(Path::Compute) => {
                        let (gpu, per_light) = compute_casters[o].as_ref().expect("a caster");
                        let pass = compute.as_ref().expect("the compute pipelines");
                        pass.record_placed(
                            &mut encoder,
                            &queue,
                            (gpu, &per_light[l]),
                            placed,
                            light,
                            scheme,
                            method,
                        )?;
                    }
                    _ => batch.push_buffers_placed(&v.buffers, method, placed)?,
                }
                per_caster.push((v, o, method));
            }
            gpu_volumes[l].upload(&device, &queue, &batch)?;
            // GPU: one stencil pass for every path, then this light where
            // the stencil is 0
            {
                let mut pass = volume_pass.begin(&mut encoder, &depth_view);
                volume_pass.draw_volumes(&mut pass, &volume_camera, &gpu_volumes[l]);
                for &(_, o, method) in &per_caster {
                    // the pixels this caster's volume can cover, or the
                    // whole image
                    let rect = settings
                        .scissor
                        .then(|| {
                            let caster = casters[o].as_ref()?;
                            let box_ = frame_view.placements[o].place_box(caster.bounds()?);
                            volume_bounds(box_, &light, view_proj, WIDTH, HEIGHT)
                        })
                        .flatten()
                        .map_or(
                            ScreenRect {
                                x: 0,
                                y: 0,
                                width: WIDTH,
                                height: HEIGHT,
                            },
                            |b| b.rect,
                        );
                    if rect.is_empty() {
                        continue; // off screen: nothing to count
                    }
                    pass.set_scissor_rect(rect.x, rect.y, rect.width, rect.height);
                    if let Some((mesh, per_light)) = &edge_meshes[o] {
                        extrude.draw(&mut pass, &volume_camera, &per_light[l], mesh, method);
                    }
                    if let Some((_, per_light)) = &compute_casters[o] {
                        per_light[l].draw(&mut pass, &volume_pass, &volume_camera, method);
                    }
                }
            }
            volumes.push(per_caster);
            let (mask_draw, mask_resolve) = target(&masks_ms[l], view(&masks[l]));
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("lighting"),
                color_attachments: &[
                    Some(wgpu::RenderPassColorAttachment {
                        view: &color_draw,
                        depth_slice: None,
                        resolve_target: color_resolve.as_ref(),
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Load,
                            store: wgpu::StoreOp::Store,
                        },
                    }),
                    Some(wgpu::RenderPassColorAttachment {
                        view: &mask_draw,
                        depth_slice: None,
                        resolve_target: mask_resolve.as_ref(),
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
            pass.set_bind_group(0, &light_groups[l], &[]);
            pass.set_stencil_reference(0);
            draw_scene(&mut pass, &lighting);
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
    let offset: f64 = std::env::args()
        .nth(2)
        .map_or(Ok(0.0), |s| s.parse())
        .map_err(|e| format!("OFFSET: {e}"))?;
    if let Some(dir) = std::path::Path::new(&out_path).parent() {
        std::fs::create_dir_all(dir)?;
    }
    let start = std::time::Instant::now();
    let offset = DVec3::new(offset, -2.0 * offset, offset);
    let out = render_at(offset)?;
    println!(
        "scene moved by {offset}, drawn relative to {}",
        view(offset, DepthConvention::ReverseZ).origin.origin()
    );
    write_png(std::path::Path::new(&out_path), WIDTH, HEIGHT, &out.color)?;
    println!("adapter: {}", out.adapter);
    for (l, per_caster) in out.volumes.iter().enumerate() {
        let lit = out.lit[l].iter().filter(|&&m| m > 127).count();
        let methods: Vec<&str> = per_caster.iter().map(|(_, _, m)| m.name()).collect();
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
