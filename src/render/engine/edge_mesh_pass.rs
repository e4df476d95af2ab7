//! Vertex-shader extrusion of the static edge mesh (McGuire and Hughes
//! 2004; Brennan 2002); the walkthrough and the example are on
//! [`EdgeMeshPass`].

use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::light::{Light, LightError};
use crate::placement::Placement;
use crate::render::engine::depth_rules::{provoking_last, to_draw_order};
use crate::render::engine::stencil::{
    vertex_uniform_layout, ShadowVolumePass, VolumeCamera, VolumePipelines,
};
use crate::render::error::RenderError;
use crate::render::gpu_common;
use crate::vocabulary::Method;
use crate::vocabulary::Scheme;
use crate::volume::edge_mesh::EdgeMesh;

/// The extrusion vertex shader: entry point [`EXTRUDE_VERTEX_ENTRY`],
/// group 0 binding 0 the camera (`mat4x4<f32>`, as [`crate::render::VOLUME_WGSL`]),
/// group 1 binding 0 the light in model space (`vec4<f32>`) and the model
/// matrix (`mat4x4<f32>`), vertex buffer 0 the edge
/// mesh ([`edge_mesh_vertex_layout`]); the clip position `@invariant`.
///
/// ```
/// let w = shadow_volume::render::EXTRUDE_WGSL;
/// assert!(w.contains("@invariant") && w.contains("plane.x * l.x + plane.y * l.y + plane.z * l.z + plane.w * l.w"));
/// ```
pub const EXTRUDE_WGSL: &str = concat!(
    include_str!("clip.wgsl"),
    include_str!("extrude.wgsl"),
    include_str!("cap_depth.wgsl")
);

/// The vertex entry point of [`EXTRUDE_WGSL`].
pub const EXTRUDE_VERTEX_ENTRY: &str = "vs_extrude";

/// Bytes of the light uniform of [`EXTRUDE_WGSL`]: the model-space light
/// (`vec4<f32>`), then the model matrix (`mat4x4<f32>`).
pub const LIGHT_UNIFORM_SIZE: u64 = 80;

const EDGE_MESH_ATTRIBUTES: [wgpu::VertexAttribute; 3] = [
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
    wgpu::VertexAttribute {
        format: wgpu::VertexFormat::Float32x4,
        offset: 16,
        shader_location: 2,
    },
];

/// The vertex layout of an edge mesh: `EdgeMeshVertex`, 32 bytes —
/// position `vec3<f32>` at 0 (location 0), role `u32` at 12 (location
/// 1), plane `vec4<f32>` at 16 (location 2).
///
/// ```
/// let l = shadow_volume::render::edge_mesh_vertex_layout();
/// assert_eq!(l.array_stride, 32);
/// assert_eq!(l.attributes[2].offset, 16);
/// ```
#[must_use]
pub fn edge_mesh_vertex_layout() -> wgpu::VertexBufferLayout<'static> {
    wgpu::VertexBufferLayout {
        array_stride: 32,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &EDGE_MESH_ATTRIBUTES,
    }
}

/// The extrusion pipelines for the device and depth-stencil format of a
/// [`ShadowVolumePass`]: z-pass and z-fail, each also with the faces
/// swapped, sharing its camera layout.
///
/// Vertex-shader extrusion: one static edge mesh per caster
/// ([`crate::volume::edge_mesh::EdgeMesh`], uploaded once as a
/// [`GpuEdgeMesh`]) serves every light; per light only an 80-byte light
/// uniform ([`VolumeLight`]: the light in the caster's model space and its
/// model matrix) changes, and [`EXTRUDE_WGSL`] sends each
/// vertex whose face does not keep it to infinity.
///
/// Follows McGuire and Hughes, "Hardware-Determined Feature Edges" (NPAR
/// 2004) and Brennan, "Shadow Volume Extrusion using a Vertex Shader"
/// (ShaderX, 2002): every edge is a zero-area quad between its two faces'
/// copies of its endpoints, each copy carrying its face's plane; the
/// shader evaluates the CPU's `Precision::Fast` facing formula on that
/// plane, in the same order, so a face's three copies always agree and the
/// quads close the volume exactly where the CPU build would put its side
/// quads (see the edge mesh's docs for the roles and the proof). Drawn
/// through the same stencil states as [`crate::render::ShadowVolumePass`]: the
/// sides alone for z-pass, sides and caps for z-fail, the robust scheme's
/// second face copies with the faces swapped (as `BatchDraw::reversed`).
///
/// What an engine binds: group 0 binding 0 the camera (the
/// [`crate::render::VolumeCamera`] of its [`crate::render::ShadowVolumePass`], one
/// `mat4x4<f32>`), group 1 binding 0 the light ([`LIGHT_UNIFORM_SIZE`]
/// bytes: `Light::homogeneous` in model space, the model matrix), vertex
/// buffer 0 [`edge_mesh_vertex_layout`]
/// (32-byte `EdgeMeshVertex`), `u32` indices.
///
/// ```no_run
/// # fn frame(device: &wgpu::Device, queue: &wgpu::Queue, depth: &wgpu::TextureView,
/// #          caster: &shadow_volume::Caster, light: shadow_volume::Light)
/// # -> Result<(), Box<dyn std::error::Error>> {
/// use shadow_volume::render::{EdgeMeshPass, GpuEdgeMesh, ShadowVolumePass, VolumePassConfig};
/// use shadow_volume::{Method, volume::edge_mesh::EdgeMesh};
/// use shadow_volume::Scheme;
/// let config = VolumePassConfig::for_device(device, wgpu::TextureFormat::Depth24PlusStencil8, 1);
/// let stencil = ShadowVolumePass::new(device, &config)?; // once
/// let extrude = EdgeMeshPass::new(device, &stencil); // once
/// let camera = stencil.camera(device);
/// let mesh = GpuEdgeMesh::new(device, queue, &EdgeMesh::new(caster, Scheme::Auto)?)?; // once per mesh
/// let gpu_light = extrude.light(device); // once per light
/// // per frame and light:
/// gpu_light.set(queue, light);
/// let mut encoder = device.create_command_encoder(&Default::default());
/// {
///     let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
///         label: None,
///         color_attachments: &[],
///         depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
///             view: depth,
///             depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store }),
///             stencil_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(0), store: wgpu::StoreOp::Store }),
///         }),
///         timestamp_writes: None,
///         occlusion_query_set: None,
///         multiview_mask: None,
///     });
///     extrude.draw(&mut pass, &camera, &gpu_light, &mesh, Method::ZFail);
/// }
/// queue.submit([encoder.finish()]);
/// # Ok(()) }
/// ```
#[derive(Debug)]
pub struct EdgeMeshPass {
    light_layout: wgpu::BindGroupLayout,
    /// `[z-pass, z-fail, z-pass reversed, z-fail reversed, z-fail cap,
    /// z-fail cap reversed]`.
    pipelines: VolumePipelines,
}

impl EdgeMeshPass {
    /// Builds the pipelines for `volume_pass`'s configuration.
    ///
    /// See [`EdgeMeshPass`] for an example.
    #[must_use]
    pub fn new(device: &wgpu::Device, volume_pass: &ShadowVolumePass) -> Self {
        let config = *volume_pass.config();
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shadow volume extrusion"),
            source: wgpu::ShaderSource::Wgsl(config.wgsl(EXTRUDE_WGSL)),
        });
        let light_layout = vertex_uniform_layout(device, "shadow volume light", LIGHT_UNIFORM_SIZE);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow volume extrusion"),
            bind_group_layouts: &[Some(volume_pass.camera_layout()), Some(&light_layout)],
            immediate_size: 0,
        });
        Self {
            pipelines: VolumePipelines::new(
                device,
                &config,
                &layout,
                (&shader, EXTRUDE_VERTEX_ENTRY),
                edge_mesh_vertex_layout(),
                "shadow volume extrusion",
            ),
            light_layout,
        }
    }

    /// A light uniform for these pipelines (one per light in flight).
    ///
    /// See [`EdgeMeshPass`] for an example.
    #[must_use]
    pub fn light(&self, device: &wgpu::Device) -> VolumeLight {
        let (buffer, bind_group) = gpu_common::uniform_block(
            device,
            "shadow volume light",
            LIGHT_UNIFORM_SIZE,
            &self.light_layout,
        );
        VolumeLight {
            buffer,
            bind_group,
            mirrored: AtomicBool::new(false),
        }
    }

    /// Draws `mesh` extruded from `light` into a render pass begun with the
    /// volume pass's depth-stencil attachment: the sides for z-pass; sides,
    /// caps (with the cap depth bias, which leaves a dark cap at infinity
    /// where it is) and the reversed caps with the faces swapped, for
    /// z-fail; nothing for [`Method::None`]. Drawn with the model matrix
    /// of `light` ([`VolumeLight::set_placed`]), faces swapped where it
    /// mirrors.
    ///
    /// See [`EdgeMeshPass`] for an example.
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        camera: &VolumeCamera,
        light: &VolumeLight,
        mesh: &GpuEdgeMesh,
        method: Method,
    ) {
        // (range, reversed, light cap): sides, caps, then the reversed caps
        let draws: [(Range<u32>, bool, bool); 3] = match method {
            Method::None => return,
            Method::ZPass => [
                (mesh.sides.clone(), false, false),
                (0..0, false, true),
                (0..0, true, true),
            ],
            Method::ZFail => [
                (mesh.sides.clone(), false, false),
                (mesh.caps.clone(), false, true),
                (mesh.reversed_caps.clone(), true, true),
            ],
        };
        if draws.iter().all(|(r, ..)| r.is_empty()) {
            return;
        }
        pass.set_bind_group(0, camera.bind_group(), &[]);
        pass.set_bind_group(1, &light.bind_group, &[]);
        pass.set_vertex_buffer(0, mesh.vertices.slice(..));
        pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
        let mirrored = light.mirrored.load(Ordering::Relaxed);
        for (range, reversed, cap) in draws {
            if let (false, Some(pipeline)) = (
                range.is_empty(),
                self.pipelines.get(method, reversed != mirrored, cap),
            ) {
                pass.set_pipeline(pipeline);
                pass.draw_indexed(range, 0, 0..1);
            }
        }
    }
}

/// The light of [`EdgeMeshPass`] for one caster: a uniform
/// ([`LIGHT_UNIFORM_SIZE`] bytes: the light in the caster's model space,
/// the model matrix) and its bind group (group 1). One per caster and
/// light in flight when casters are placed; one per light when every
/// caster is built in the camera's frame.
///
/// See [`EdgeMeshPass`] for an example.
#[derive(Debug)]
pub struct VolumeLight {
    buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    /// The last placement mirrors.
    mirrored: AtomicBool,
}

impl VolumeLight {
    /// Writes `light` (`Light::homogeneous`) and the identity model matrix
    /// for the next submission: for casters built in the camera's frame.
    ///
    /// See [`EdgeMeshPass`] for an example.
    pub fn set(&self, queue: &wgpu::Queue, light: Light) {
        self.write(queue, light, &Placement::IDENTITY);
    }

    /// Writes `light` (given in the frame the matrix maps to) brought into
    /// the caster's model space in `f64` ([`Placement::light_in_model`]),
    /// and the model matrix, for the next submission.
    ///
    /// # Errors
    ///
    /// What [`Placement::light_in_model`] says; nothing is written then.
    pub fn set_placed(
        &self,
        queue: &wgpu::Queue,
        light: Light,
        placement: &Placement,
    ) -> Result<(), LightError> {
        let light = placement.light_in_model(light)?;
        self.write(queue, light, placement);
        Ok(())
    }

    fn write(&self, queue: &wgpu::Queue, light: Light, placement: &Placement) {
        let mut words = light.homogeneous().to_array().to_vec();
        words.extend(placement.draw_matrix().to_cols_array());
        debug_assert_eq!(words.len() * 4, LIGHT_UNIFORM_SIZE as usize);
        queue.write_buffer(&self.buffer, 0, bytemuck::cast_slice(&words));
        self.mirrored.store(placement.mirrored(), Ordering::Relaxed);
    }
}

/// An edge mesh on the GPU: its static vertex and index buffers and the
/// index ranges of sides, caps and reversed caps. One per caster, for
/// every light; [`GpuEdgeMesh::refit`] uploads a new pose.
///
/// See [`EdgeMeshPass`] for an example.
#[derive(Debug)]
pub struct GpuEdgeMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    vertex_count: usize,
    sides: Range<u32>,
    caps: Range<u32>,
    reversed_caps: Range<u32>,
    scheme: Scheme,
    writable: bool,
}

impl GpuEdgeMesh {
    /// Uploads `mesh`.
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] when an index is out of range, the
    /// ranges do not lie in order inside the indices, or a buffer exceeds
    /// the device's `max_buffer_size`.
    ///
    /// See [`EdgeMeshPass`] for an example.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mesh: &EdgeMesh,
    ) -> Result<Self, RenderError> {
        let bad = |what: String| Err(RenderError::InvalidFrame(what));
        let n = mesh.indices.len();
        let ordered = mesh.sides.start <= mesh.sides.end
            && mesh.sides.end <= mesh.caps.start
            && mesh.caps.start <= mesh.caps.end
            && mesh.caps.end <= mesh.reversed_caps.start
            && mesh.reversed_caps.start <= mesh.reversed_caps.end
            && mesh.reversed_caps.end as usize <= n;
        if !ordered || !n.is_multiple_of(3) {
            return bad(format!(
                "the edge mesh's ranges {:?}, {:?}, {:?} are not in order inside its {n} indices",
                mesh.sides, mesh.caps, mesh.reversed_caps
            ));
        }
        if let Some(i) = mesh
            .indices
            .iter()
            .position(|&v| v as usize >= mesh.vertices.len())
        {
            return bad(format!(
                "edge mesh index {i} is {} but there are {} vertices",
                mesh.indices[i],
                mesh.vertices.len()
            ));
        }
        let max = device.limits().max_buffer_size;
        let vertex_bytes = (mesh.vertices.len() as u64 * 32).max(32);
        let index_bytes = (n as u64 * 4).max(16);
        if vertex_bytes.max(index_bytes) > max {
            return bad(format!(
                "the edge mesh needs {vertex_bytes} + {index_bytes} bytes; this device allows {max} a buffer"
            ));
        }
        let buffer = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: usage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        // a shader may rewrite the vertices (`GpuRefit`) and a test
        // read them back, where the device has storage buffers
        let writable = device.limits().max_storage_buffers_per_shader_stage >= 4;
        let extra = match writable {
            true => wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            false => wgpu::BufferUsages::empty(),
        };
        let vertices = buffer(
            "edge mesh vertices",
            vertex_bytes,
            wgpu::BufferUsages::VERTEX | extra,
        );
        let indices = buffer("edge mesh indices", index_bytes, wgpu::BufferUsages::INDEX);
        if !mesh.vertices.is_empty() {
            queue.write_buffer(&vertices, 0, bytemuck::cast_slice(&mesh.vertices));
        }
        if n > 0 {
            // a copy only where the backend draws triangles rotated
            let backend = device.adapter_info().backend;
            let mut drawn = std::borrow::Cow::Borrowed(&mesh.indices[..]);
            if provoking_last(backend) {
                to_draw_order(backend, drawn.to_mut());
            }
            queue.write_buffer(&indices, 0, bytemuck::cast_slice(&drawn));
        }
        Ok(Self {
            vertices,
            indices,
            vertex_count: mesh.vertices.len(),
            sides: mesh.sides.clone(),
            caps: mesh.caps.clone(),
            reversed_caps: mesh.reversed_caps.clone(),
            scheme: mesh.scheme,
            writable,
        })
    }

    /// The vertex buffer (32 bytes a vertex, [`EdgeMeshVertex`]'s layout),
    /// which [`crate::render::GpuRefit`] rewrites; `STORAGE` and
    /// `COPY_SRC` too where the device has storage buffers.
    ///
    /// [`EdgeMeshVertex`]: crate::volume::edge_mesh::EdgeMeshVertex
    #[must_use]
    pub fn vertex_buffer(&self) -> &wgpu::Buffer {
        &self.vertices
    }

    /// Number of vertices uploaded.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.vertex_count
    }

    /// Whether a shader can write the vertex buffer.
    pub(crate) fn writable(&self) -> bool {
        self.writable
    }

    /// Uploads the vertices of `mesh` refitted to a new pose
    /// (`EdgeMesh::refit`); the topology must be the uploaded one.
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] when the vertex count differs.
    ///
    /// ```no_run
    /// # fn f(queue: &wgpu::Queue, caster: &shadow_volume::Caster,
    /// #      mesh: &mut shadow_volume::volume::edge_mesh::EdgeMesh,
    /// #      gpu: &shadow_volume::render::GpuEdgeMesh) -> Result<(), shadow_volume::render::RenderError> {
    /// mesh.refit(caster);
    /// gpu.refit(queue, mesh)?;
    /// # Ok(()) }
    /// ```
    pub fn refit(&self, queue: &wgpu::Queue, mesh: &EdgeMesh) -> Result<(), RenderError> {
        if mesh.vertices.len() != self.vertex_count {
            return Err(RenderError::WrongUpload(format!(
                "refit with {} vertices; the upload has {}",
                mesh.vertices.len(),
                self.vertex_count
            )));
        }
        if !mesh.vertices.is_empty() {
            queue.write_buffer(&self.vertices, 0, bytemuck::cast_slice(&mesh.vertices));
        }
        Ok(())
    }

    /// The scheme the mesh was built for.
    ///
    /// See [`EdgeMeshPass`] for an example.
    #[must_use]
    pub fn scheme(&self) -> Scheme {
        self.scheme
    }
}
