//! The light-map pass: upload, light pass, camera pass, readback — one
//! frame of one light.

use glam::Vec3;

use super::params::{LightMapFrame, LightMapKind, LightMapOutput, LightMapParams, MAX_PCF_RADIUS};
use super::pipelines::{LightMapPipelines, LightUniforms, OUTPUT_FORMAT};
use crate::render::error::RenderError;
use crate::render::renderer::device::{ErrorScopes, Renderer};
use crate::render::renderer::encode::eye_of;
use crate::render::renderer::passes;
use crate::render::renderer::shadow_map::light_view_proj;

/// A light-map technique's pipelines, made once and used for many frames
/// ([`LightMapPass::render`]).
#[derive(Debug)]
pub struct LightMapPass {
    params: LightMapParams,
    pipelines: LightMapPipelines,
}

/// The per-triangle vertex stream: position and tag `(object + 1) << 1 |
/// casts`, casters first; returns the vertices and how many belong to
/// casters.
fn tagged_vertices(frame: &LightMapFrame<'_>) -> Result<(Vec<[u32; 4]>, u32), RenderError> {
    let bad = |m: String| Err(RenderError::InvalidFrame(m));
    if !frame.indices.len().is_multiple_of(3) {
        return bad(format!(
            "{} indices are not whole triangles",
            frame.indices.len()
        ));
    }
    let triangles = frame.indices.len() / 3;
    if frame.triangle_objects.len() != triangles {
        return bad(format!(
            "{} triangle objects for {triangles} triangles",
            frame.triangle_objects.len()
        ));
    }
    let mut casters = Vec::new();
    let mut receivers = Vec::new();
    for (t, corners) in frame.indices.chunks_exact(3).enumerate() {
        let object = frame.triangle_objects[t];
        let Some(&casts) = frame.casts.get(object as usize) else {
            return bad(format!(
                "triangle {t} names object {object}, but {} objects are flagged",
                frame.casts.len()
            ));
        };
        let tag = (object.saturating_add(1) << 1) | u32::from(casts);
        let out = if casts { &mut casters } else { &mut receivers };
        for &i in corners {
            let Some(p) = frame.positions.get(i as usize) else {
                return bad(format!(
                    "triangle {t}: index {i} is past the {} vertices",
                    frame.positions.len()
                ));
            };
            if !p.iter().all(|c| c.is_finite()) {
                return bad(format!("vertex {i} {p:?} is not finite"));
            }
            out.push([p[0].to_bits(), p[1].to_bits(), p[2].to_bits(), tag]);
        }
    }
    let caster_vertices = u32::try_from(casters.len())
        .ok()
        .filter(|_| u32::try_from(casters.len() + receivers.len()).is_ok())
        .ok_or_else(|| RenderError::ExceedsLimit("too many triangles".into()))?;
    casters.append(&mut receivers);
    Ok((casters, caster_vertices))
}

/// The scene's bounds, `-1..1` when empty.
fn bounds(positions: &[[f32; 3]]) -> (Vec3, Vec3) {
    if positions.is_empty() {
        return (Vec3::splat(-1.0), Vec3::ONE);
    }
    positions.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), p| {
            let p = Vec3::from_array(*p);
            (lo.min(p), hi.max(p))
        },
    )
}

impl LightMapPass {
    /// The pipelines of one technique on `renderer`'s device.
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] for a map size of 0 or above the
    /// adapter's texture limit, a PCF radius above [`MAX_PCF_RADIUS`], or
    /// a non-finite bias.
    pub fn new(renderer: &Renderer, params: LightMapParams) -> Result<Self, RenderError> {
        if params.size == 0 || params.size > renderer.max_dimension {
            return Err(RenderError::InvalidFrame(format!(
                "a {0}×{0} light map: the size must be 1..={1}",
                params.size, renderer.max_dimension
            )));
        }
        if let LightMapKind::Depth { bias, pcf_radius } = params.kind {
            if pcf_radius > MAX_PCF_RADIUS || bias.is_some_and(|(_, s)| !s.is_finite()) {
                return Err(RenderError::InvalidFrame(format!(
                    "PCF radius {pcf_radius} (at most {MAX_PCF_RADIUS}) and bias {bias:?} (finite)"
                )));
            }
        }
        renderer.check_lost()?;
        let scopes = ErrorScopes::push(&renderer.device);
        let pipelines =
            LightMapPipelines::new(&renderer.device, params, renderer.adapter().unclipped_depth);
        if let Some(e) = scopes.pop() {
            return Err(RenderError::Device(e));
        }
        Ok(Self { params, pipelines })
    }

    /// The technique's parameters.
    #[must_use]
    pub fn params(&self) -> LightMapParams {
        self.params
    }

    /// Renders one frame: the light pass into the map, the camera pass
    /// into the result image, and reads it back.
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] for an empty or oversized image, a
    /// non-finite matrix, light or vertex, an index or object out of
    /// range; [`RenderError::Device`] or [`RenderError::Readback`] when
    /// the GPU fails.
    pub fn render(
        &self,
        renderer: &Renderer,
        frame: &LightMapFrame<'_>,
    ) -> Result<LightMapOutput, RenderError> {
        let (w, h) = (frame.width, frame.height);
        if w == 0 || h == 0 || w > renderer.max_dimension || h > renderer.max_dimension {
            return Err(RenderError::InvalidFrame(format!(
                "the image is {w}×{h}; each side must be 1..={}",
                renderer.max_dimension
            )));
        }
        let l = frame.light;
        if !frame.view_proj.is_finite()
            || frame.view_proj.determinant() == 0.0
            || !l.is_finite()
            || l.w < 0.0
            || (l.w == 0.0 && l.truncate() == Vec3::ZERO)
        {
            return Err(RenderError::InvalidFrame(
                "the view must be finite and invertible, the light finite with w = 1 or w = 0 and a direction".into(),
            ));
        }
        let (vertices, caster_vertices) = tagged_vertices(frame)?;
        renderer.check_lost()?;
        let device = &renderer.device;
        let (lo, hi) = bounds(frame.positions);
        let uniforms = LightUniforms {
            camera: frame.view_proj.to_cols_array_2d(),
            light_vp: light_view_proj(l, lo, hi).to_cols_array_2d(),
            light: l.to_array(),
            eye: eye_of(frame.view_proj).to_array(),
            params: [self.params.size as f32, self.pcf_radius() as f32, 0.0, 0.0],
        };
        let row = (u64::from(w) * 2).div_ceil(u64::from(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT))
            * u64::from(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let readback_size = row * u64::from(h);
        if readback_size > renderer.max_buffer_size {
            return Err(RenderError::ExceedsLimit(format!(
                "a {w}×{h} readback exceeds the adapter's buffer limit"
            )));
        }
        let scopes = ErrorScopes::push(device);
        let resources =
            self.pipelines
                .resources(device, &renderer.queue, &uniforms, &vertices, w, h);
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("light map readback"),
            size: readback_size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("light map frame"),
        });
        let total = vertices.len() as u32;
        self.pipelines
            .light_pass(&mut encoder, &resources, caster_vertices, total);
        self.pipelines.camera_pass(&mut encoder, &resources, total);
        passes::copy_to_buffer(
            &mut encoder,
            &resources.output,
            wgpu::TextureAspect::All,
            (w, h),
            passes::CopyTo {
                buffer: &readback,
                offset: 0,
                padded_row: row as u32,
            },
        );
        let submission = renderer.queue.submit([encoder.finish()]);
        if let Some(e) = scopes.pop() {
            return Err(RenderError::Device(e));
        }
        renderer.take_uncaptured()?;
        let bytes = renderer.map_and_read(&readback, submission)?;
        debug_assert_eq!(OUTPUT_FORMAT, wgpu::TextureFormat::Rg8Unorm);
        let n = w as usize * h as usize;
        let (mut lit, mut caster) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for y in 0..h as usize {
            let start = y * row as usize;
            for px in bytes[start..start + 2 * w as usize].chunks_exact(2) {
                lit.push(px[0]);
                caster.push(px[1] > 127);
            }
        }
        Ok(LightMapOutput {
            width: w,
            height: h,
            lit,
            caster,
        })
    }

    fn pcf_radius(&self) -> u32 {
        match self.params.kind {
            LightMapKind::Depth { pcf_radius, .. } => pcf_radius,
            _ => 0,
        }
    }
}
