//! PNG output and a false-colour view of stencil counts.

use std::path::Path;

use crate::io::replace_file;
use crate::render::error::RenderError;

/// Heat-map colour of a stencil count of 0: black.
///
/// ```
/// use shadow_volume::render::{stencil_heatmap, HEAT_ZERO};
/// assert_eq!(stencil_heatmap(&[0]), vec![HEAT_ZERO]);
/// ```
pub const HEAT_ZERO: [u8; 4] = [0, 0, 0, 255];
/// Heat-map colour of a count of 1 (inside one volume): blue.
///
/// ```
/// use shadow_volume::render::{stencil_heatmap, HEAT_ONE};
/// assert_eq!(stencil_heatmap(&[1]), vec![HEAT_ONE]);
/// ```
pub const HEAT_ONE: [u8; 4] = [0, 90, 255, 255];
/// Heat-map colour of a count of 2: yellow.
///
/// ```
/// use shadow_volume::render::{stencil_heatmap, HEAT_TWO};
/// assert_eq!(stencil_heatmap(&[2]), vec![HEAT_TWO]);
/// ```
pub const HEAT_TWO: [u8; 4] = [255, 200, 0, 255];
/// Heat-map colour of counts 3 to 127: orange.
///
/// ```
/// use shadow_volume::render::{stencil_heatmap, HEAT_MANY};
/// assert_eq!(stencil_heatmap(&[3, 127]), vec![HEAT_MANY; 2]);
/// ```
pub const HEAT_MANY: [u8; 4] = [255, 140, 0, 255];
/// Heat-map colour of negative counts (128 to 255 read as `i8`), which a
/// correct volume never produces: green (magenta is "both mismatches"
/// in the mismatch maps; each colour means one thing in every map, see
/// `validate::color_key`).
///
/// ```
/// use shadow_volume::render::{stencil_heatmap, HEAT_NEGATIVE};
/// assert_eq!(stencil_heatmap(&[128, 255]), vec![HEAT_NEGATIVE; 2]);
/// ```
pub const HEAT_NEGATIVE: [u8; 4] = [40, 200, 60, 255];

/// False colours for a stencil image: 0 black ([`HEAT_ZERO`]), 1 blue,
/// 2 yellow, 3 and more orange, negative counts (values ≥ 128 as `i8`)
/// green ([`HEAT_NEGATIVE`]).
///
/// ```
/// use shadow_volume::render::{stencil_heatmap, HEAT_NEGATIVE, HEAT_ONE, HEAT_ZERO};
/// let colours = stencil_heatmap(&[0, 1, 255]);
/// assert_eq!(colours, vec![HEAT_ZERO, HEAT_ONE, HEAT_NEGATIVE]);
/// ```
#[must_use]
pub fn stencil_heatmap(stencil: &[u8]) -> Vec<[u8; 4]> {
    stencil
        .iter()
        .map(|&s| match s {
            0 => HEAT_ZERO,
            1 => HEAT_ONE,
            2 => HEAT_TWO,
            3..=127 => HEAT_MANY,
            _ => HEAT_NEGATIVE,
        })
        .collect()
}

/// Writes an 8-bit RGBA PNG of `width × height` pixels, row-major, top
/// row first (the layout of [`crate::render::FrameOutput::color`]).
///
/// # Errors
///
/// [`RenderError::Image`] when the pixel count is not `width × height`
/// (or is zero), or when the file cannot be created or encoded.
///
/// ```no_run
/// use shadow_volume::render::{stencil_heatmap, write_png};
/// let stencil = vec![0u8, 1, 2, 3];
/// write_png("stencil.png", 2, 2, &stencil_heatmap(&stencil))?;
/// # Ok::<(), shadow_volume::render::RenderError>(())
/// ```
pub fn write_png(
    path: impl AsRef<Path>,
    width: u32,
    height: u32,
    rgba: &[[u8; 4]],
) -> Result<(), RenderError> {
    let path = path.as_ref();
    let fail = |what: String| RenderError::Image(format!("{}: {what}", path.display()));
    let expected = u64::from(width) * u64::from(height);
    if expected == 0 {
        return Err(fail(format!(
            "a {width}×{height} image has no pixels; both sides must be at least 1"
        )));
    }
    if rgba.len() as u64 != expected {
        return Err(fail(format!(
            "{} pixels given for a {width}×{height} image ({expected} expected)",
            rgba.len()
        )));
    }
    let mut encoded = Vec::new();
    let mut encoder = png::Encoder::new(&mut encoded, width, height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder
        .write_header()
        .map_err(|e| fail(format!("PNG header: {e}")))?;
    writer
        .write_image_data(bytemuck::cast_slice(rgba))
        .map_err(|e| fail(format!("PNG data: {e}")))?;
    writer.finish().map_err(|e| fail(format!("PNG end: {e}")))?;
    // beside the file, then renamed over it: no half image, links replaced
    replace_file(path, |w| w.write_all(&encoded))
        .map_err(|e| fail(format!("cannot write the file: {e}")))
}
