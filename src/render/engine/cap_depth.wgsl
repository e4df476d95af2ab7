
// The fragment stage of light-cap draws, on every backend (appended to
// `VOLUME_WGSL` and `EXTRUDE_WGSL`; needs the clip position's z and w at
// location 0). A light cap is pushed away from the camera by a relative
// 2^-18 of its depth plus a sixteenth of its depth's change per pixel, so
// that a cap in the plane of the visible surface — its own face, a
// reversed copy, another object's coplanar face — counts as behind it
// whatever the rounding: the tie rule of docs/accuracy.md ("Ties"), which
// the ground truth applies with the same numbers (`volume::method::
// CAP_BIAS_RELATIVE`, `CAP_BIAS_SLOPE`, `CAP_BIAS_MAX`). The slope part is
// at most 2^-10 of the depth: a cap seen edge-on must not leave for
// infinity. Never below 0.
const CAP_BIAS_RELATIVE: f32 = 3.814697265625e-6;
const CAP_BIAS_SLOPE: f32 = 0.0625;
const CAP_BIAS_MAX: f32 = 0.0009765625;

@fragment
fn fs_cap(@location(0) @interpolate(perspective, center) clip_zw: vec2<f32>) -> @builtin(frag_depth) f32 {
    let depth = clip_zw.x / clip_zw.y;
    let slope = max(abs(dpdx(depth)), abs(dpdy(depth)));
    let bias = min(CAP_BIAS_SLOPE * slope, CAP_BIAS_MAX * depth);
    return max(depth * (1.0 - CAP_BIAS_RELATIVE) - bias, 0.0);
}

// Light caps under standard Z (`DepthConvention::Standard`: near = 0,
// infinity = 1): the same bias applied to `1 − depth`, the distance from
// the far end (what reverse-Z stores), and at least CAP_STANDARD_ULPS
// steps of the depth itself — near 1 a float's spacing is an absolute
// 2^-24, coarser than the relative bias there. Never beyond 1.
const CAP_STANDARD_ULPS: u32 = 4u;

@fragment
fn fs_cap_standard(@location(0) @interpolate(perspective, center) clip_zw: vec2<f32>) -> @builtin(frag_depth) f32 {
    let depth = clip_zw.x / clip_zw.y;
    let far = 1.0 - depth;
    let slope = max(abs(dpdx(depth)), abs(dpdy(depth)));
    let bias = min(CAP_BIAS_SLOPE * slope, CAP_BIAS_MAX * far);
    let moved = 1.0 - max(far * (1.0 - CAP_BIAS_RELATIVE) - bias, 0.0);
    let steps = bitcast<f32>(bitcast<u32>(max(depth, 0.0)) + CAP_STANDARD_ULPS);
    return min(max(moved, steps), 1.0);
}
