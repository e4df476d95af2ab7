//! How depths are made to agree where the stencil count depends on a tie:
//! a light cap drawn over its own face or another coplanar face, a face
//! and its reverse copy (a two-sided surface), a volume side in the plane
//! of a face. Light caps are drawn with a depth bias away from the camera
//! on every backend ([`VOLUME_CAP_FRAGMENT_ENTRY`],
//! [`cap_depth`](crate::volume::cap_depth)), larger than the
//! rounding of two coplanar triangles' depths, so they count behind the
//! surface they lie on; every other pass must compute the same depth for
//! the same point and resolve well what is not a tie.
//!
//! Vulkan (lavapipe) needs nothing beyond `@invariant` and one vertex
//! expression. wgpu's GL backend differs in two ways, both measured on
//! llvmpipe (docs/accuracy.md, "The GL backend"):
//!
//! - **The depth range.** naga's GLSL output ends every vertex shader with
//!   `gl_Position.z = 2z − w` (GL's clip range is −1..1) and GL maps it
//!   back with `(ndc + 1) / 2`. Under reverse-Z, where far depths are small
//!   (`near / distance`), that round trip keeps an *absolute* 2⁻²⁵ instead
//!   of a relative 2⁻²⁴: at near 1e-5 and 30 units away a depth of 3e-7 has
//!   about 10 levels. So on GL each depth-tested pass writes its depth from
//!   the fragment shader, `z / w` of the perspective-interpolated clip
//!   position ([`fragment_depth`]), which keeps the relative precision.
//! - **The provoking vertex.** llvmpipe sets up a triangle's depth plane
//!   from its provoking vertex and, for the other winding, swaps the other
//!   two: a triangle `(a, b, c)` and its reverse get the same depths only
//!   when both keep the provoking vertex in place. Vulkan's is the first
//!   (`(a, c, b)` matches), GL's default — which wgpu leaves — the last.
//!   The builders reverse a triangle by keeping its first vertex
//!   (`cap_triples`, the edge mesh, the compute path), so on GL every
//!   triangle the renderer draws, scene and volumes alike, is rotated
//!   first-to-last ([`to_draw_order`]): `(b, c, a)` and `(c, b, a)` then
//!   share their last vertex.

/// The fragment entry point of [`VOLUME_WGSL`](crate::render::VOLUME_WGSL) and [`EXTRUDE_WGSL`](crate::render::EXTRUDE_WGSL)
/// that writes the depth `z / w` of the interpolated clip position, used
/// where [`VolumePassConfig::fragment_depth`](crate::render::VolumePassConfig::fragment_depth) is set (wgpu's GL backend).
///
/// ```
/// assert!(shadow_volume::render::VOLUME_WGSL.contains(shadow_volume::render::VOLUME_DEPTH_FRAGMENT_ENTRY));
/// assert!(shadow_volume::render::EXTRUDE_WGSL.contains(shadow_volume::render::VOLUME_DEPTH_FRAGMENT_ENTRY));
/// ```
pub const VOLUME_DEPTH_FRAGMENT_ENTRY: &str = "fs_depth";

/// The fragment entry point of [`VOLUME_WGSL`](crate::render::VOLUME_WGSL) and
/// [`EXTRUDE_WGSL`](crate::render::EXTRUDE_WGSL) that light caps are drawn with on
/// every backend: the depth `z / w` of the interpolated clip position moved
/// away from the camera by the cap depth bias
/// ([`cap_depth`](crate::volume::cap_depth)), so that a cap in the
/// plane of the visible surface counts as behind it.
///
/// ```
/// use shadow_volume::render::{EXTRUDE_WGSL, VOLUME_CAP_FRAGMENT_ENTRY, VOLUME_WGSL};
/// assert!(VOLUME_WGSL.contains(VOLUME_CAP_FRAGMENT_ENTRY) && EXTRUDE_WGSL.contains(VOLUME_CAP_FRAGMENT_ENTRY));
/// ```
pub const VOLUME_CAP_FRAGMENT_ENTRY: &str = "fs_cap";

/// [`VOLUME_CAP_FRAGMENT_ENTRY`] under standard Z
/// ([`DepthConvention::Standard`](crate::render::DepthConvention::Standard)):
/// the same bias on `1 − depth`, and at least four `f32` steps of the
/// depth, whose spacing near 1 is an absolute 2⁻²⁴.
///
/// ```
/// use shadow_volume::render::{VOLUME_CAP_STANDARD_FRAGMENT_ENTRY, VOLUME_WGSL};
/// assert!(VOLUME_WGSL.contains(VOLUME_CAP_STANDARD_FRAGMENT_ENTRY));
/// ```
pub const VOLUME_CAP_STANDARD_FRAGMENT_ENTRY: &str = "fs_cap_standard";

/// How the volume shaders interpolate the clip position's z and w for the
/// depths they write, and what MSAA makes of it ([`per_sample`]).
const CENTER: &str = "@interpolate(perspective, center)";

/// `wgsl` with every clip z and w a fragment stage reads interpolated at
/// each sample instead of the pixel centre: what the volume pipelines are
/// built from when the sample count is above 1. A depth written from the
/// fragment shader (the light caps everywhere, every volume on GL) is one
/// value for all of a fragment's samples unless the shader runs per sample;
/// the scene's depth is per sample, so a cap on its own face would stand
/// up to half a pixel's slope in front of it at some samples (368 wrong
/// pixels in `tests/engine_example.rs` at 4×). On GL the scene's depth pass
/// must then interpolate its clip z and w per sample too
/// (`@interpolate(perspective, sample)`). Needs sample-rate shading
/// (`DownlevelFlags::MULTISAMPLED_SHADING`: every Vulkan, Metal and DX12
/// device; GL ES 3.2).
pub(in crate::render) fn per_sample(wgsl: &str) -> String {
    wgsl.replace(CENTER, "@interpolate(perspective, sample)")
}

/// Whether depth-tested passes on `backend` write their depth from the
/// fragment shader (the GL depth-range round trip; see the module docs).
///
/// ```
/// use shadow_volume::render::fragment_depth;
/// assert!(fragment_depth(wgpu::Backend::Gl));
/// assert!(!fragment_depth(wgpu::Backend::Vulkan));
/// ```
#[must_use]
pub fn fragment_depth(backend: wgpu::Backend) -> bool {
    backend == wgpu::Backend::Gl
}

/// Whether `backend`'s provoking vertex is the last of a triangle, so that
/// triangles are drawn rotated ([`to_draw_order`]).
pub(in crate::render) fn provoking_last(backend: wgpu::Backend) -> bool {
    backend == wgpu::Backend::Gl
}

/// Puts a triangle list into the vertex order `backend` draws it in: as
/// it is, or on GL each triangle rotated `(a, b, c)` → `(b, c, a)`, so
/// that a triangle and its reverse `(a, c, b)` share the provoking vertex
/// (see the module docs). Winding is kept; a trailing partial triangle is
/// left alone. Every buffer the renderer draws goes through this: the
/// scene, the CPU volumes, the edge mesh; the compute shader writes its
/// triangles in the same order (its flag bit 2).
///
/// ```
/// use shadow_volume::render::to_draw_order;
/// let mut t = [0, 1, 2, 0, 2, 1];
/// to_draw_order(wgpu::Backend::Gl, &mut t);
/// assert_eq!(t, [1, 2, 0, 2, 1, 0]); // both end on vertex 0
/// to_draw_order(wgpu::Backend::Vulkan, &mut t);
/// assert_eq!(t, [1, 2, 0, 2, 1, 0]);
/// ```
pub fn to_draw_order(backend: wgpu::Backend, indices: &mut [u32]) {
    if provoking_last(backend) {
        for t in indices.chunks_exact_mut(3) {
            t.rotate_left(1);
        }
    }
}

#[cfg(test)]
mod tests {
    /// Every fragment input of the volume shaders is a clip z and w that
    /// [`super::per_sample`] turns per sample: none is left at the default.
    #[test]
    fn every_volume_depth_input_can_be_made_per_sample() {
        let cap = include_str!("cap_depth.wgsl");
        for wgsl in [
            [include_str!("volume.wgsl"), cap].concat(),
            [include_str!("extrude.wgsl"), cap].concat(),
        ] {
            let wgsl = wgsl.as_str();
            let inputs = wgsl.matches("clip_zw: vec2<f32>").count();
            assert!(inputs >= 3);
            assert_eq!(wgsl.matches(super::CENTER).count(), inputs);
            assert!(!super::per_sample(wgsl).contains(super::CENTER));
        }
    }

    use crate::volume::per_view::cap_bias::{CAP_BIAS_MAX, CAP_BIAS_RELATIVE, CAP_BIAS_SLOPE};

    /// The cap shader's numbers are the truth's: read back from the WGSL.
    #[test]
    fn the_cap_shader_uses_the_truths_bias() {
        let wgsl = include_str!("cap_depth.wgsl");
        for (name, value) in [
            ("CAP_BIAS_RELATIVE", CAP_BIAS_RELATIVE),
            ("CAP_BIAS_SLOPE", CAP_BIAS_SLOPE),
            ("CAP_BIAS_MAX", CAP_BIAS_MAX),
        ] {
            let line = wgsl
                .lines()
                .find(|l| l.starts_with(&format!("const {name}: f32 = ")))
                .unwrap_or_else(|| panic!("{name} is not in cap_depth.wgsl"));
            let v: f32 = line
                .split('=')
                .nth(1)
                .unwrap()
                .trim()
                .trim_end_matches(';')
                .parse()
                .unwrap();
            assert_eq!(v, value, "{name}");
        }
    }
}
