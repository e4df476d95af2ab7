//! The depth and stencil states of counting and of lighting (Everitt and
//! Kilgard 2002: two-sided wrapping increments, z-pass and z-fail), and
//! the depth conventions they test against. One place for them: the
//! crate's pipelines and an engine's own take them from here.

use wgpu::{
    CompareFunction, DepthBiasState, DepthStencilState, StencilFaceState, StencilOperation,
    StencilState, TextureFormat,
};

use crate::render::engine::depth_rules::{
    VOLUME_CAP_FRAGMENT_ENTRY, VOLUME_CAP_STANDARD_FRAGMENT_ENTRY,
};
use crate::vocabulary::Method;
#[cfg(doc)]
use crate::volume::batch::BatchDraw;

const fn face(depth_fail_op: StencilOperation, pass_op: StencilOperation) -> StencilFaceState {
    StencilFaceState {
        compare: CompareFunction::Always,
        fail_op: StencilOperation::Keep,
        depth_fail_op,
        pass_op,
    }
}

/// The two-sided wrapping stencil state that counts volume boundaries:
/// z-pass (front +1, back −1 where the depth test passes) or z-fail
/// (back +1, front −1 where it fails). `reversed` swaps the faces, for
/// triangles stored in the opposite winding of the volume they bound
/// ([`BatchDraw::reversed`]); the pipelines keep counter-clockwise front
/// faces. `None` for [`Method::None`], which draws nothing.
///
/// ```
/// use shadow_volume::{render::volume_stencil, Method};
/// let zfail = volume_stencil(Method::ZFail, false).unwrap();
/// assert_eq!(zfail.back.depth_fail_op, wgpu::StencilOperation::IncrementWrap);
/// assert_eq!(volume_stencil(Method::ZFail, true).unwrap().front, zfail.back);
/// assert!(volume_stencil(Method::None, false).is_none());
/// ```
#[must_use]
pub fn volume_stencil(method: Method, reversed: bool) -> Option<StencilState> {
    use StencilOperation::{DecrementWrap as Dec, IncrementWrap as Inc, Keep};
    let (front, back) = match method {
        Method::None => return None,
        Method::ZPass => (face(Keep, Inc), face(Keep, Dec)),
        Method::ZFail => (face(Dec, Keep), face(Inc, Keep)),
    };
    let (front, back) = if reversed {
        (back, front)
    } else {
        (front, back)
    };
    Some(StencilState {
        front,
        back,
        read_mask: 0xff,
        write_mask: 0xff,
    })
}

/// Which end of the depth range is near, for an infinite far plane: the
/// engine's projection, depth clear and depth test.
///
/// ```
/// use shadow_volume::render::DepthConvention;
/// assert_eq!(DepthConvention::default(), DepthConvention::ReverseZ);
/// assert_eq!(DepthConvention::Standard.clear_depth(), 1.0);
/// assert_eq!(DepthConvention::ReverseZ.compare(), wgpu::CompareFunction::Greater);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum DepthConvention {
    /// Near = 1, infinity = 0 (glam's `perspective_infinite_reverse_rh`),
    /// cleared to 0, tested with `Greater`. The default: floating-point
    /// depth is then about as precise, relatively, at every distance.
    #[default]
    ReverseZ,
    /// Near = 0, infinity = 1 (glam's `perspective_infinite_rh`), cleared
    /// to 1, tested with `Less`. Near 1 a depth's spacing is an absolute
    /// 2⁻²⁴, so distant surfaces share depths: the light caps are pushed at
    /// least four steps back ([`VOLUME_CAP_STANDARD_FRAGMENT_ENTRY`]), and
    /// a cap that far in front of a distant surface counts as behind it
    /// (docs/engine-frame.md, "Standard Z").
    Standard,
}

impl DepthConvention {
    /// The scene's depth test: `Greater` or `Less`.
    #[must_use]
    pub fn compare(self) -> CompareFunction {
        match self {
            Self::ReverseZ => CompareFunction::Greater,
            Self::Standard => CompareFunction::Less,
        }
    }

    /// The depth the engine clears to: infinity, 0 or 1.
    #[must_use]
    pub fn clear_depth(self) -> f32 {
        match self {
            Self::ReverseZ => 0.0,
            Self::Standard => 1.0,
        }
    }

    /// The fragment entry point light caps are drawn with.
    pub(in crate::render) fn cap_entry(self) -> &'static str {
        match self {
            Self::ReverseZ => VOLUME_CAP_FRAGMENT_ENTRY,
            Self::Standard => VOLUME_CAP_STANDARD_FRAGMENT_ENTRY,
        }
    }
}

/// The depth-stencil state of a volume draw: depth tested with the
/// convention's strict test (`Greater` under reverse-Z, `Less` under
/// standard Z), not written, and [`volume_stencil`]. `None` for
/// [`Method::None`].
///
/// ```
/// use shadow_volume::{render::{volume_depth_stencil, DepthConvention}, Method};
/// let format = wgpu::TextureFormat::Depth32FloatStencil8;
/// let s = volume_depth_stencil(format, Method::ZPass, false, DepthConvention::ReverseZ).unwrap();
/// assert_eq!(s.depth_write_enabled, Some(false));
/// assert_eq!(s.depth_compare, Some(wgpu::CompareFunction::Greater));
/// ```
#[must_use]
pub fn volume_depth_stencil(
    format: TextureFormat,
    method: Method,
    reversed: bool,
    depth: DepthConvention,
) -> Option<DepthStencilState> {
    Some(DepthStencilState {
        format,
        depth_write_enabled: Some(false),
        depth_compare: Some(depth.compare()),
        stencil: volume_stencil(method, reversed)?,
        bias: DepthBiasState::default(),
    })
}

/// The depth-stencil state of a lighting pass that adds a light where
/// the stencil is 0 (set the stencil reference to 0): the scene redrawn
/// at `Equal` depth, nothing written. Draw the scene with the same vertex
/// transform as its depth pre-pass.
///
/// ```
/// let s = shadow_volume::render::unshadowed_depth_stencil(wgpu::TextureFormat::Depth24PlusStencil8);
/// assert_eq!(s.stencil.front.compare, wgpu::CompareFunction::Equal);
/// assert_eq!(s.stencil.write_mask, 0);
/// ```
#[must_use]
pub fn unshadowed_depth_stencil(format: TextureFormat) -> DepthStencilState {
    let face = StencilFaceState {
        compare: CompareFunction::Equal,
        fail_op: StencilOperation::Keep,
        depth_fail_op: StencilOperation::Keep,
        pass_op: StencilOperation::Keep,
    };
    DepthStencilState {
        format,
        depth_write_enabled: Some(false),
        depth_compare: Some(CompareFunction::Equal),
        stencil: StencilState {
            front: face,
            back: face,
            read_mask: 0xff,
            write_mask: 0,
        },
        bias: DepthBiasState::default(),
    }
}
