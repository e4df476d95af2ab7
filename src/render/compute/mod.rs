//! The compute path of GPU-built volumes: the caster uploaded once
//! ([`ComputeCaster`]: planes, triangles, welded positions, the edges'
//! face pairs and the non-manifold lists), and per light three dispatches
//! of [`COMPUTE_WGSL`] — the facing of every face, the side quads of every
//! edge with their multiplicity, the caps — appending triangles with
//! atomic counters, then one thread that lays the counts out as
//! [`wgpu::util::DrawIndirectArgs`]; the stencil pass draws them with
//! `draw_indirect` ([`ComputeVolumes::draw`]). Raster work is proportional
//! to the silhouette, not to the mesh.
//!
//! Beyond the classic technique of Everitt and Kilgard (2002) and the
//! edge-quad meshes of McGuire and Hughes ("Hardware-Determined Feature
//! Edges", NPAR 2004): the silhouette rule with multiplicity is Aldridge
//! and Woods (2004) and Stich, Wächter and Keller (GPU Gems 3 ch. 11), as
//! on the CPU ([`crate::volume::silhouette`]), with the same `f32` facing
//! formula (`Precision::Fast`), the same quad orientation and diagonal
//! (`volume::extrude`) and the same caps
//! ([`crate::volume::caps`]): read back ([`ComputeVolumes::read_volume`], a [`crate::volume::sink::VolumeBuffers`])
//! the triangles are those of the CPU build with `Fast` facing, in another
//! order.
//!
//! **Capacity.** The output regions hold what [`ComputeCapacity`] says;
//! [`ComputeCapacity::worst_case`] is a proven bound (every edge gets at
//! most one quad per face on it, so at most `6F` side triangles; at most
//! `F` triangles in each cap), so nothing can overflow it. A smaller
//! capacity saves memory; a light that needs more draws *nothing* (the
//! finishing thread zeroes every count) and says so in its
//! [`ComputeCounts`] ([`ComputeCounts::check`] makes it a
//! [`RenderError::ComputeOverflow`]) — never a partial volume.
//!
//! ```no_run
//! # fn frame(adapter: &wgpu::Adapter, device: &wgpu::Device, queue: &wgpu::Queue,
//! #          depth: &wgpu::TextureView, caster: &shadow_volume::Caster,
//! #          light: shadow_volume::Light)
//! # -> Result<(), shadow_volume::render::RenderError> {
//! use shadow_volume::render::{ComputeCapacity, ComputeCaster, ComputeVolumePass, ComputeVolumes,
//!     ShadowVolumePass, VolumePassConfig};
//! use shadow_volume::{volume::Method, Scheme};
//! let config = VolumePassConfig::for_device(device, wgpu::TextureFormat::Depth24PlusStencil8, 1);
//! let stencil = ShadowVolumePass::new(device, &config)?; // once
//! let compute = ComputeVolumePass::new(device, adapter.get_downlevel_capabilities().flags)?; // once
//! let camera = stencil.camera(device);
//! let gpu_caster = ComputeCaster::new(device, queue, caster)?; // once per mesh
//! let capacity = ComputeCapacity::worst_case(caster.adjacency().face_count());
//! let volumes = ComputeVolumes::new(device, &compute, &gpu_caster, capacity)?; // once per light
//! // per frame and light:
//! let mut encoder = device.create_command_encoder(&Default::default());
//! compute.record(&mut encoder, queue, &gpu_caster, &volumes, light, Scheme::Auto, Method::ZFail)?;
//! {
//!     let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
//!         label: None,
//!         color_attachments: &[],
//!         depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
//!             view: depth,
//!             depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store }),
//!             stencil_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(0), store: wgpu::StoreOp::Store }),
//!         }),
//!         timestamp_writes: None,
//!         occlusion_query_set: None,
//!         multiview_mask: None,
//!     });
//!     volumes.draw(&mut pass, &stencil, &camera, Method::ZFail);
//! }
//! queue.submit([encoder.finish()]);
//! # Ok(()) }
//! ```

mod pass;
mod sizes;
mod upload;

pub use self::pass::{ComputeVolumePass, ComputeVolumes, COMPUTE_WGSL};
pub use self::sizes::{ComputeCapacity, ComputeCounts, COMPUTE_COUNTERS_SIZE, COMPUTE_PARAMS_SIZE};
pub use self::upload::ComputeCaster;
