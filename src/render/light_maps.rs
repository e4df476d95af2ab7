//! The light-map techniques: the alternatives to shadow volumes that the
//! lecture notes set beside them, each a render from the light into a
//! texture and a camera pass that looks every visible point up in it.
//!
//! Follows:
//!
//! - Williams, "Casting Curved Shadows on Curved Surfaces" (SIGGRAPH
//!   1978): **shadow maps** — the scene's depth from the light; a point is
//!   lit where it is not farther than the stored depth
//!   ([`LightMapKind::Depth`]), with or without **slope-scaled depth
//!   bias** (wgpu's `DepthBiasState`, the polygon offset of the
//!   hardware). A caster's face turned away from the light is dark (the
//!   `N·L ≤ 0` of any shading: without it the bias leaks light past the
//!   terminator of a faceted caster);
//! - Reeves, Salesin and Cook, "Rendering Antialiased Shadows with Depth
//!   Maps" (SIGGRAPH 1987): **percentage-closer filtering** — the fraction
//!   of `(2r + 1)²` depth comparisons around the point that pass, each a
//!   bilinear 2×2 comparison (a linear comparison sampler);
//! - the **projective shadow texture** of the lecture notes (Nguyen's
//!   "shadow texture"; Segal et al., "Fast Shadows and Lighting Effects
//!   Using Texture Mapping", SIGGRAPH 1992, for the projection): the
//!   occluders (the casters) drawn from the light into a coverage texture
//!   that is projected onto the receivers (the non-casters). No depth
//!   test: occluders are never shadowed, by themselves or by each other;
//!   exact only where receivers and occluders are apart
//!   ([`LightMapKind::Projective`]);
//! - Hourcade and Nicolas, "Algorithms for Antialiased Cast Shadows"
//!   (Computers & Graphics 1985), the **priority / index buffer**: object
//!   ids instead of depths in the light's map; a point is shadowed where
//!   the map holds another object ([`LightMapKind::Ids`]). No depth
//!   comparison, so no acne and no bias; an object cannot shadow itself
//!   (only its faces turned away from the light are dark).
//!
//! The light's projection is [`light_view_proj`] (the shadow-map
//! baseline's), over the bounds of the scene. Each call of
//! [`LightMapPass::render`] is one frame of one light: upload, light pass,
//! camera pass (its own depth buffer, reverse-Z `Greater`, back faces
//! culled, depth clamped where the adapter can, like the stencil
//! renderer's), readback of one `Rg8Unorm` image. The pipelines live in
//! `light_map_pipelines.rs`, the shaders in `light_maps.wgsl`.
//!
//! ```no_run
//! use glam::{Mat4, Vec3, Vec4};
//! use shadow_volume::render::{LightMapFrame, LightMapKind, LightMapParams, LightMapPass, Renderer};
//! let renderer = Renderer::new()?;
//! let pass = LightMapPass::new(&renderer, LightMapParams { kind: LightMapKind::Ids, size: 1024 })?;
//! let frame = LightMapFrame {
//!     width: 64,
//!     height: 48,
//!     view_proj: Mat4::perspective_infinite_reverse_rh(1.0, 4.0 / 3.0, 0.1)
//!         * Mat4::look_at_rh(Vec3::new(0.0, -5.0, 3.0), Vec3::ZERO, Vec3::Z),
//!     positions: &[[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]],
//!     indices: &[0, 1, 2],
//!     triangle_objects: &[0],
//!     casts: &[false],
//!     light: Vec4::new(0.0, 0.0, 5.0, 1.0),
//! };
//! let out = pass.render(&renderer, &frame)?;
//! assert_eq!(out.lit.len(), 64 * 48);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use glam::{Mat4, Vec3, Vec4};

use super::device::{ErrorScopes, Renderer};
use super::encode::eye_of;
use super::error::RenderError;
use super::light_map_pipelines::{LightMapPipelines, LightUniforms, OUTPUT_FORMAT};
use super::passes;
use super::shadow_map::light_view_proj;

/// What the light's map holds and how the camera pass reads it.
///
/// ```
/// use shadow_volume::render::LightMapKind;
/// assert_eq!(LightMapKind::Ids.name(), "id-map");
/// assert_eq!(LightMapKind::Depth { bias: None, pcf_radius: 0 }.name(), "shadow-map");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightMapKind {
    /// A shadow map: depth from the light, `bias` the depth pass's bias
    /// (`None`: none), `pcf_radius` the percentage-closer filter's radius
    /// in texels (0: one nearest tap, a hard shadow; `r ≥ 1`: `(2r + 1)²`
    /// bilinear taps).
    Depth {
        /// `(constant, slope_scale)` of the depth pass, `None` for none.
        bias: Option<(i32, f32)>,
        /// PCF radius in texels; 0 for the hard one-tap test.
        pcf_radius: u32,
    },
    /// An indexed shadow map: the nearest caster's id per texel.
    Ids,
    /// A projective shadow texture: the casters' coverage, projected onto
    /// the receivers only.
    Projective,
}

impl LightMapKind {
    /// `shadow-map`, `pcf`, `id-map` or `projective`.
    ///
    /// ```
    /// use shadow_volume::render::LightMapKind;
    /// assert_eq!(LightMapKind::Depth { bias: None, pcf_radius: 2 }.name(), "pcf");
    /// ```
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Depth { pcf_radius: 0, .. } => "shadow-map",
            Self::Depth { .. } => "pcf",
            Self::Ids => "id-map",
            Self::Projective => "projective",
        }
    }
}

/// The largest PCF radius [`LightMapPass::new`] accepts (a 33×33 kernel).
pub const MAX_PCF_RADIUS: u32 = 16;

/// One technique's map: its kind and square size in texels.
///
/// ```
/// use shadow_volume::render::{LightMapKind, LightMapParams};
/// let p = LightMapParams { kind: LightMapKind::Projective, size: 512 };
/// assert_eq!(p.size, 512);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightMapParams {
    /// What the map holds.
    pub kind: LightMapKind,
    /// Width and height of the map in texels.
    pub size: u32,
}

/// One frame of one light for a [`LightMapPass`]: the scene (world space,
/// counter-clockwise front faces), which object each triangle belongs to
/// and which objects cast shadows, and the light.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightMapFrame<'a> {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// World to clip, infinite reverse-Z (as [`super::Frame::view_proj`]).
    pub view_proj: Mat4,
    /// World-space vertices.
    pub positions: &'a [[f32; 3]],
    /// Triangle list into `positions`.
    pub indices: &'a [u32],
    /// Per triangle: its object.
    pub triangle_objects: &'a [u32],
    /// Per object: whether it casts shadows (is drawn into the map).
    pub casts: &'a [bool],
    /// Homogeneous light: `w = 1` point, `w = 0` direction towards it.
    pub light: Vec4,
}

/// What [`LightMapPass::render`] read back, per pixel, top row first.
///
/// ```
/// use shadow_volume::render::LightMapOutput;
/// let out = LightMapOutput { width: 1, height: 1, lit: vec![255], caster: vec![false] };
/// assert_eq!(out.lit[0], 255);
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LightMapOutput {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// The lit fraction × 255 (hard techniques: 0 shadowed, 255 lit);
    /// 255 where no surface is visible.
    pub lit: Vec<u8>,
    /// Whether the visible surface belongs to a shadow caster.
    pub caster: Vec<bool>,
}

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
        .ok_or_else(|| RenderError::InvalidFrame("too many triangles".into()))?;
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
            return Err(RenderError::InvalidFrame(format!(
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
