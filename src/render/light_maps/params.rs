//! What a light-map frame asks for and what it gives back.

use glam::{Mat4, Vec4};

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

/// The largest PCF radius [`LightMapPass::new`](crate::render::LightMapPass::new) accepts (a 33×33 kernel).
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

/// One frame of one light for a [`LightMapPass`](crate::render::LightMapPass): the scene (world space,
/// counter-clockwise front faces), which object each triangle belongs to
/// and which objects cast shadows, and the light.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightMapFrame<'a> {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// World to clip, infinite reverse-Z (as [`Frame::view_proj`](crate::render::Frame::view_proj)).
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

/// What [`LightMapPass::render`](crate::render::LightMapPass::render) read back, per pixel, top row first.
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
