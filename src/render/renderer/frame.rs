//! The frame API: what one image needs ([`Frame`], its lights and their
//! volumes), how it is checked ([`Frame::validate`]), and what comes back
//! ([`FrameOutput`]).

use std::ops::Range;

use glam::{Mat4, Vec4};

use crate::render::error::RenderError;
use crate::vocabulary::Method;
use crate::volume::per_light::sink::VolumeBuffers;

/// The surface colour of everything in the scene (grey, linear): the
/// ambient pass writes `ambient × ALBEDO`, each light adds
/// `max(n·L, 0) × color × ALBEDO`.
pub const ALBEDO: f32 = 0.8;

/// One shadow volume to count: homogeneous positions (`w = 0` at
/// infinity), a counter-clockwise (outward) triangle list, the method,
/// which of the triangles are its light cap (drawn with the cap depth
/// bias, [`VOLUME_CAP_FRAGMENT_ENTRY`](crate::render::VOLUME_CAP_FRAGMENT_ENTRY))
/// and which of those are faces entered reversed
/// ([`VolumeBuffers::reversed_light_cap`]; drawn in their face's vertex
/// order with the stencil faces swapped, so their depths match the
/// scene's on every rasteriser).
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{Method, render::VolumeDraw};
/// use shadow_volume::{mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
/// let caster = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
/// let v = VolumeBuilder::new()
///     .build_buffers(&caster, Light::point(Vec3::new(0.5, 0.5, 3.0))?, &VolumeOptions::DEFAULT)?
///     .buffers;
/// // z-pass needs the sides only
/// let draw = VolumeDraw {
///     positions: &v.positions,
///     indices: &v.indices[v.sides.start as usize..v.sides.end as usize],
///     method: Method::ZPass,
///     light_cap: 0..0,
///     reversed_light_cap: 0..0,
/// };
/// assert_eq!(draw, VolumeDraw::from_buffers(&v, Method::ZPass)?);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct VolumeDraw<'a> {
    /// Homogeneous positions; `w = 0` at infinity.
    pub positions: &'a [[f32; 4]],
    /// Triangle list into `positions`, counter-clockwise = outward.
    pub indices: &'a [u32],
    /// How to count it; [`Method::None`] draws nothing.
    pub method: Method,
    /// The index range (into `indices`) of the light cap; `0..0` when it
    /// has none (z-pass).
    pub light_cap: Range<u32>,
    /// The index range (into `indices`) of light-cap triangles that are
    /// faces behind the light entered reversed; `0..0` when none are.
    pub reversed_light_cap: Range<u32>,
}

impl<'a> VolumeDraw<'a> {
    /// The part of a built volume that `method` needs: all of it for
    /// z-fail, the sides for z-pass, nothing for [`Method::None`].
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] when the buffers' side range does not
    /// lie inside their indices.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{Method, render::VolumeDraw};
    /// use shadow_volume::{mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
    /// let caster = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    /// let v = VolumeBuilder::new()
    ///     .build_buffers(&caster, Light::point(Vec3::new(0.5, 0.5, 3.0))?, &VolumeOptions::DEFAULT)?
    ///     .buffers;
    /// assert_eq!(VolumeDraw::from_buffers(&v, Method::ZFail)?.indices.len(), v.indices.len());
    /// assert!(VolumeDraw::from_buffers(&v, Method::None)?.indices.is_empty());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_buffers(buffers: &'a VolumeBuffers, method: Method) -> Result<Self, RenderError> {
        let indices = method.drawn(buffers).ok_or_else(|| {
            let Range { start, end } = buffers.sides.clone();
            RenderError::InvalidFrame(format!(
                "the side range {start}..{end} is outside the {} indices",
                buffers.indices.len()
            ))
        })?;
        Ok(Self {
            positions: &buffers.positions,
            indices,
            method,
            light_cap: method.drawn_light_cap(buffers),
            reversed_light_cap: method.drawn_reversed(buffers),
        })
    }
}

/// One light and the volumes its shadows are counted with.
///
/// ```
/// use shadow_volume::render::FrameLight;
/// let sun = FrameLight {
///     light: glam::Vec4::new(0.3, 0.2, 1.0, 0.0),
///     color: [1.0, 0.9, 0.8],
///     volumes: &[],
///     shadow_map: None,
///     spot: None,
///     scissor: None,
/// };
/// assert_eq!(sun.light.w, 0.0); // directional
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameLight<'a> {
    /// Homogeneous: `(x, y, z, 1)` a point light, `(dx, dy, dz, 0)` the
    /// direction towards a directional light.
    pub light: Vec4,
    /// Linear RGB colour, added where the stencil is 0.
    pub color: [f32; 3],
    /// This light's shadow volumes.
    pub volumes: &'a [VolumeDraw<'a>],
    /// Also render the shadow-mapping baseline for this light (see
    /// [`ShadowMapParams`]) into [`FrameOutput::shadow_maps`]; `None`: not.
    pub shadow_map: Option<ShadowMapParams>,
    /// A spot light's cone ([`Light::cone`](crate::Light::cone)): the light
    /// is added only inside it; `None` for point and directional lights.
    pub spot: Option<crate::light::Cone>,
    /// The pixels this light's volumes are counted in (Doom 3's per-light
    /// scissor; [`light_bounds`](crate::volume::light_bounds) gives a spot
    /// light's): outside it the stencil stays 0, which is right where the
    /// light cannot reach. `None`: the whole image.
    pub scissor: Option<crate::volume::ScreenRect>,
}

/// Everything one image needs. Positions are world space; the scene is
/// drawn with back faces culled.
///
/// ```
/// use glam::{Mat4, Vec3};
/// use shadow_volume::render::Frame;
/// let frame = Frame {
///     width: 64,
///     height: 48,
///     view_proj: Mat4::perspective_infinite_reverse_rh(1.0, 64.0 / 48.0, 0.1)
///         * Mat4::look_at_rh(Vec3::new(0.0, -5.0, 3.0), Vec3::ZERO, Vec3::Z),
///     scene_positions: &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
///     scene_indices: &[0, 1, 2],
///     ambient: [0.2; 3],
///     lights: &[],
/// };
/// assert!(frame.validate().is_ok());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame<'a> {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// World to clip, wgpu convention, infinite reverse-Z (near = depth 1,
    /// infinity = depth 0), e.g. `glam::Mat4::perspective_infinite_reverse_rh
    /// * glam::Mat4::look_at_rh`.
    pub view_proj: Mat4,
    /// World-space vertices of everything visible (receivers and casters).
    pub scene_positions: &'a [[f32; 3]],
    /// Triangle list into `scene_positions`, counter-clockwise front.
    pub scene_indices: &'a [u32],
    /// Linear RGB ambient light.
    pub ambient: [f32; 3],
    /// The lights, each with its own volumes and stencil image.
    pub lights: &'a [FrameLight<'a>],
}

impl Frame<'_> {
    /// Checks what [`Renderer::render`](crate::render::Renderer::render) checks
    /// before touching the GPU (the adapter's size limits aside): non-empty
    /// image, finite and invertible `view_proj`, finite positions and
    /// colours, triangle lists with indices in range, lights with `w ≥ 0`
    /// and a direction.
    ///
    /// # Errors
    ///
    /// [`RenderError::InvalidFrame`] naming the first problem.
    ///
    /// ```
    /// use shadow_volume::render::Frame;
    /// let frame = Frame {
    ///     width: 8,
    ///     height: 8,
    ///     view_proj: glam::Mat4::IDENTITY,
    ///     scene_positions: &[[0.0; 3]],
    ///     scene_indices: &[0, 0, 1], // 1 is out of range
    ///     ambient: [0.0; 3],
    ///     lights: &[],
    /// };
    /// assert!(frame.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<(), RenderError> {
        let bad = |what: String| Err(RenderError::InvalidFrame(what));
        if self.width == 0 || self.height == 0 {
            return bad(format!(
                "the image is {}×{}; both sides must be at least 1",
                self.width, self.height
            ));
        }
        if !self.view_proj.is_finite() {
            return bad("view_proj has a non-finite entry".into());
        }
        let det = self.view_proj.determinant();
        if det == 0.0 || !det.is_finite() || !self.view_proj.inverse().is_finite() {
            return bad("view_proj is singular".into());
        }
        if !self.ambient.iter().all(|c| c.is_finite()) {
            return bad(format!("ambient {:?} is not finite", self.ambient));
        }
        if let Some(i) = self
            .scene_positions
            .iter()
            .position(|p| !p.iter().all(|c| c.is_finite()))
        {
            return bad(format!(
                "scene position {i} {:?} is not finite",
                self.scene_positions[i]
            ));
        }
        check_triangles("the scene", self.scene_indices, self.scene_positions.len())?;
        for (l, light) in self.lights.iter().enumerate() {
            let v = light.light;
            if !v.is_finite() || v.w < 0.0 || (v.w == 0.0 && v.truncate() == glam::Vec3::ZERO) {
                return bad(format!(
                    "light {l} {v} must be finite with w = 1 (point) or w = 0 and a non-zero direction"
                ));
            }
            if !light.color.iter().all(|c| c.is_finite()) {
                return bad(format!("light {l} colour {:?} is not finite", light.color));
            }
            if let Some(map) = light.shadow_map {
                if map.size == 0 || !map.slope_scale.is_finite() || !map.clamp.is_finite() {
                    return bad(format!(
                        "light {l} shadow map {map:?} needs a size ≥ 1 and a finite bias"
                    ));
                }
            }
            for (j, volume) in light.volumes.iter().enumerate() {
                if let Some(i) = volume
                    .positions
                    .iter()
                    .position(|p| !p.iter().all(|c| c.is_finite()))
                {
                    return bad(format!(
                        "light {l} volume {j} position {i} {:?} is not finite",
                        volume.positions[i]
                    ));
                }
                if volume.method != Method::None {
                    check_triangles(
                        &format!("light {l} volume {j}"),
                        volume.indices,
                        volume.positions.len(),
                    )?;
                    for (what, r) in [
                        ("light-cap", &volume.light_cap),
                        ("reversed light-cap", &volume.reversed_light_cap),
                    ] {
                        if r.start > r.end
                            || r.end as usize > volume.indices.len()
                            || r.start % 3 != 0
                            || r.end % 3 != 0
                        {
                            return bad(format!(
                                "light {l} volume {j}: the {what} range {r:?} is not whole triangles inside its {} indices",
                                volume.indices.len()
                            ));
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

fn check_triangles(what: &str, indices: &[u32], vertices: usize) -> Result<(), RenderError> {
    if !indices.len().is_multiple_of(3) {
        return Err(RenderError::InvalidFrame(format!(
            "{what} has {} indices, not a multiple of 3",
            indices.len()
        )));
    }
    if let Some(i) = indices.iter().position(|&v| v as usize >= vertices) {
        return Err(RenderError::InvalidFrame(format!(
            "{what}: index {i} is {} but there are only {vertices} vertices",
            indices[i]
        )));
    }
    Ok(())
}

/// What [`Renderer::render`](crate::render::Renderer::render) read back.
///
/// ```
/// use shadow_volume::render::FrameOutput;
/// let out = FrameOutput {
///     width: 2,
///     height: 1,
///     stencil: vec![vec![0, 1]],
///     color: vec![[0, 0, 0, 255]; 2],
///     shadow_maps: vec![None],
/// };
/// assert_eq!(out.stencil_at(0, 1, 0), Some(1));
/// assert_eq!(out.stencil_at(1, 0, 0), None);
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameOutput {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// One `width × height` stencil image per light, row-major, top row
    /// first: the wrapped count of volumes each pixel's surface is in
    /// (values ≥ 128 are negative counts as `i8`).
    pub stencil: Vec<Vec<u8>>,
    /// The lit image (RGBA8, linear), row-major, top row first.
    pub color: Vec<[u8; 4]>,
    /// Per light, where it asked for [`FrameLight::shadow_map`]: the
    /// shadow-mapping baseline per pixel, 1 = shadowed, 0 = lit or no
    /// surface, row-major, top row first.
    pub shadow_maps: Vec<Option<Vec<u8>>>,
}

impl FrameOutput {
    fn index(&self, x: u32, y: u32) -> Option<usize> {
        (x < self.width && y < self.height).then(|| y as usize * self.width as usize + x as usize)
    }

    /// Light `light`'s stencil value at pixel `(x, y)` (from the top left).
    ///
    /// ```
    /// # use shadow_volume::render::FrameOutput;
    /// let out = FrameOutput { width: 1, height: 1, stencil: vec![vec![255]], color: vec![[0; 4]], shadow_maps: vec![] };
    /// assert_eq!(out.stencil_at(0, 0, 0).map(|s| s as i8), Some(-1));
    /// ```
    #[must_use]
    pub fn stencil_at(&self, light: usize, x: u32, y: u32) -> Option<u8> {
        let i = self.index(x, y)?;
        self.stencil.get(light)?.get(i).copied()
    }

    /// The lit image's pixel `(x, y)` (from the top left).
    ///
    /// ```
    /// # use shadow_volume::render::FrameOutput;
    /// let out = FrameOutput { width: 1, height: 1, stencil: vec![], color: vec![[9, 8, 7, 255]], shadow_maps: vec![] };
    /// assert_eq!(out.color_at(0, 0), Some([9, 8, 7, 255]));
    /// ```
    #[must_use]
    pub fn color_at(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        self.color.get(self.index(x, y)?).copied()
    }
}

/// One light's shadow map: its square resolution and the depth bias of the
/// depth-only pass (`wgpu::DepthBiasState`).
///
/// [`ShadowMapParams::DEFAULT`] is 2048², `constant = 2`,
/// `slope_scale = 2.0`, `clamp = 0.0` (the values of the wgpu `shadow`
/// example).
///
/// ```
/// use shadow_volume::render::ShadowMapParams;
/// let p = ShadowMapParams::with_size(256);
/// assert_eq!((p.size, p.constant, p.slope_scale), (256, 2, 2.0));
/// assert_eq!(ShadowMapParams::DEFAULT.size, 2048);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadowMapParams {
    /// Width and height of the depth map in texels.
    pub size: u32,
    /// Constant depth bias, in the depth format's smallest units.
    pub constant: i32,
    /// Bias per unit of depth slope.
    pub slope_scale: f32,
    /// Largest bias (0: no clamp).
    pub clamp: f32,
}

impl ShadowMapParams {
    /// 2048², the wgpu example's bias.
    pub const DEFAULT: Self = Self {
        size: 2048,
        constant: 2,
        slope_scale: 2.0,
        clamp: 0.0,
    };

    /// The default bias at another resolution.
    #[must_use]
    pub const fn with_size(size: u32) -> Self {
        Self {
            size,
            ..Self::DEFAULT
        }
    }
}

impl Default for ShadowMapParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}
