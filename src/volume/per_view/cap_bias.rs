//! The light caps' depth bias: the one rule the renderer's cap fragment
//! shader, the ground truth and the validator apply (docs/accuracy.md,
//! "Ties").

/// The light caps' depth bias, relative part: a light cap is drawn with
/// its depth `d` (reverse-Z, `clip z / w`) moved away from the camera to
/// `d · (1 − CAP_BIAS_RELATIVE) − min(CAP_BIAS_SLOPE · m, CAP_BIAS_MAX · d)`, where `m` is
/// the larger of its depth's changes per pixel across and down
/// ([`cap_depth`]). A cap in the plane of the visible surface — its own
/// face, a reversed copy, another object's coplanar face — then counts as
/// behind the surface whatever the rounding of two different triangles'
/// depths (a relative 2⁻²⁴ per operation, and the tilt of each vertex
/// snapped to a 1/256-pixel grid); a cap further than the bias in front of
/// the surface still counts in front. The renderer's light-cap draws apply
/// it in the fragment shader on every backend, and the ground truth
/// applies the same numbers (docs/accuracy.md, "Ties").
pub const CAP_BIAS_RELATIVE: f32 = 3.814_697_3e-6;

/// The light caps' depth bias, slope part: a sixteenth of the cap's depth
/// change per pixel (see [`CAP_BIAS_RELATIVE`]).
pub const CAP_BIAS_SLOPE: f32 = 0.0625;

/// The most the slope part of the cap bias moves a depth, as a fraction of
/// it (2⁻¹⁰): a cap seen edge-on, whose depth changes faster per pixel
/// than the depth itself, is moved a little, not to infinity.
pub const CAP_BIAS_MAX: f32 = 9.765_625e-4;

/// The depth a light cap is drawn at, from its unbiased depth `depth` and
/// the larger of its per-pixel changes `slope` ([`CAP_BIAS_RELATIVE`]):
/// what the renderer's cap fragment shader computes, in `f64`.
///
/// ```
/// use shadow_volume::volume::cap_depth;
/// assert!(cap_depth(0.5, 0.0) < 0.5);
/// assert!(cap_depth(1e-3, 1.0) > 0.99e-3); // edge-on: moved at most 2⁻¹⁰
/// ```
#[must_use]
pub fn cap_depth(depth: f64, slope: f64) -> f64 {
    let bias = (f64::from(CAP_BIAS_SLOPE) * slope.abs()).min(f64::from(CAP_BIAS_MAX) * depth);
    (depth * (1.0 - f64::from(CAP_BIAS_RELATIVE)) - bias).max(0.0)
}
