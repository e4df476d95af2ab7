//! A caster uploaded for the compute path: once per mesh, refitted per
//! pose.

use crate::render::engine::depth_rules::provoking_last;
use crate::render::error::RenderError;
use crate::vocabulary::Scheme;
use crate::volume::per_mesh::caster::Caster;

/// Word offsets of the sections of the caster buffer.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Sections {
    pub(super) plane: u32,
    pub(super) pos: u32,
    pub(super) tri: u32,
    pub(super) pair: u32,
    pub(super) other: u32,
    pub(super) entry: u32,
}

/// A caster uploaded once for the compute path: one storage buffer of
/// `u32` words (planes, positions, triangles, two-face edges, other edges
/// and their entries; see [`COMPUTE_WGSL`](crate::render::COMPUTE_WGSL)) and a facing buffer. Serves
/// every light; [`ComputeCaster::refit`] uploads a new pose.
///
/// See the module docs for an example.
#[derive(Debug)]
pub struct ComputeCaster {
    pub(in crate::render) words: wgpu::Buffer,
    pub(in crate::render) facing: wgpu::Buffer,
    pub(super) sections: Sections,
    pub(in crate::render) faces: u32,
    pub(in crate::render) pairs: u32,
    pub(in crate::render) others: u32,
    vertices: usize,
    pub(in crate::render) resolved: Scheme,
    /// The backend draws triangles rotated (`render::to_draw_order`): the
    /// shader writes them so.
    pub(in crate::render) rotated: bool,
    /// Tells this upload apart from every other (see [`ComputeVolumes`]).
    pub(in crate::render) id: u64,
}

/// The next [`ComputeCaster`] id.
static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

fn push_f32(out: &mut Vec<u32>, v: &[f32]) {
    out.extend(v.iter().map(|x| x.to_bits()));
}

/// Planes and positions of `caster`'s current pose, as words.
fn pose_words(caster: &Caster, out: &mut Vec<u32>) {
    for p in caster.planes().planes() {
        push_f32(out, p);
    }
    for p in caster.adjacency().positions() {
        push_f32(out, &p.to_array());
    }
}

impl ComputeCaster {
    /// Uploads `caster` (its current pose).
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] when the words exceed the device's
    /// storage-binding or buffer size, or `u32` offsets.
    ///
    /// See the module docs for an example.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        caster: &Caster,
    ) -> Result<Self, RenderError> {
        let adj = caster.adjacency();
        let fans = caster.edge_faces();
        let too_big = || RenderError::ExceedsLimit("the caster is too large for u32 words".into());
        let mut words = Vec::new();
        pose_words(caster, &mut words);
        let mut sections = Sections {
            pos: u32::try_from(4 * adj.face_count()).map_err(|_| too_big())?,
            ..Sections::default()
        };
        sections.tri = u32::try_from(words.len()).map_err(|_| too_big())?;
        words.extend(adj.triangles().iter().flatten());
        sections.pair = u32::try_from(words.len()).map_err(|_| too_big())?;
        for (p, &[u, v]) in fans.pairs().iter().zip(fans.pair_vertices()) {
            words.extend_from_slice(&[p[0], p[1], u, v]);
        }
        sections.other = u32::try_from(words.len()).map_err(|_| too_big())?;
        for (w, &[u, v]) in fans.offsets().windows(2).zip(fans.other_vertices()) {
            words.extend_from_slice(&[w[0], w[1], u, v]);
        }
        sections.entry = u32::try_from(words.len()).map_err(|_| too_big())?;
        words.extend_from_slice(fans.entries());
        words.push(0); // never empty
        u32::try_from(words.len()).map_err(|_| too_big())?;
        let bytes = words.len() as u64 * 4;
        check_size(device, "caster", bytes)?;
        let faces = adj.face_count() as u32;
        let words_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("compute caster"),
            size: bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(&words_buffer, 0, bytemuck::cast_slice(&words));
        let facing_bytes = (u64::from(faces) * 4).max(16);
        check_size(device, "facing", facing_bytes)?;
        let facing = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("compute facing"),
            size: facing_bytes,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        Ok(Self {
            words: words_buffer,
            facing,
            sections,
            faces,
            pairs: fans.pairs().len() as u32,
            others: fans.other_edges().len() as u32,
            vertices: adj.positions().len(),
            resolved: caster.resolve(Scheme::Auto),
            rotated: provoking_last(device.adapter_info().backend),
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        })
    }

    /// Uploads `caster`'s current pose (planes and positions; the topology
    /// is the one uploaded).
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] when `caster` has another face or
    /// vertex count than the uploaded one.
    ///
    /// ```no_run
    /// # fn f(device: &wgpu::Device, queue: &wgpu::Queue, caster: &mut shadow_volume::Caster,
    /// #      gpu: &shadow_volume::render::ComputeCaster, pose: &[glam::Vec3]) -> Result<(), Box<dyn std::error::Error>> {
    /// caster.set_positions(pose)?;
    /// gpu.refit(queue, caster)?;
    /// # Ok(()) }
    /// ```
    pub fn refit(&self, queue: &wgpu::Queue, caster: &Caster) -> Result<(), RenderError> {
        let adj = caster.adjacency();
        if adj.face_count() != self.faces as usize || adj.positions().len() != self.vertices {
            return Err(RenderError::WrongUpload(format!(
                "refit with {} faces and {} vertices; the upload has {} and {}",
                adj.face_count(),
                adj.positions().len(),
                self.faces,
                self.vertices
            )));
        }
        let mut words = Vec::with_capacity(self.sections.tri as usize);
        pose_words(caster, &mut words);
        if !words.is_empty() {
            queue.write_buffer(&self.words, 0, bytemuck::cast_slice(&words));
        }
        Ok(())
    }

    /// Number of faces.
    ///
    /// ```no_run
    /// # fn f(gpu: &shadow_volume::render::ComputeCaster) { let _ = gpu.face_count(); }
    /// ```
    #[must_use]
    pub fn face_count(&self) -> usize {
        self.faces as usize
    }

    /// Number of welded vertices uploaded.
    pub(crate) fn welded_vertex_count(&self) -> usize {
        self.vertices
    }

    /// Where the pose lies in the words: the first plane's word (4 a
    /// face) and the first position's (3 a welded vertex).
    pub(crate) fn pose_words(&self) -> (u32, u32) {
        (self.sections.plane, self.sections.pos)
    }

    /// The words buffer (planes, positions, topology), which
    /// [`crate::render::GpuRefit`] rewrites the pose of.
    pub(crate) fn words_buffer(&self) -> &wgpu::Buffer {
        &self.words
    }
}

fn check_size(device: &wgpu::Device, what: &str, bytes: u64) -> Result<(), RenderError> {
    let limits = device.limits();
    let max = limits
        .max_buffer_size
        .min(limits.max_storage_buffer_binding_size);
    if bytes > max {
        return Err(RenderError::ExceedsLimit(format!(
            "the compute {what} buffer would take {bytes} bytes; this device allows {max}"
        )));
    }
    Ok(())
}
