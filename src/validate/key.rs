//! The colour key: one picture that says what every colour of the heat
//! maps and mismatch maps means (each colour means one thing in every
//! map), drawn with a 5 × 7 bitmap font so it needs no font files.

use crate::render::{HEAT_MANY, HEAT_NEGATIVE, HEAT_ONE, HEAT_TWO, HEAT_ZERO};

/// Mismatch-map colour of the boundary band: dim grey.
pub const BAND_COLOR: [u8; 4] = [70, 70, 70, 255];
/// Mismatch-map colour of a count mismatch: red.
pub const COUNT_MISMATCH_COLOR: [u8; 4] = [255, 30, 30, 255];
/// Mismatch-map colour of a shadow mismatch: cyan.
pub const SHADOW_MISMATCH_COLOR: [u8; 4] = [0, 230, 230, 255];
/// Mismatch-map colour of a pixel with both mismatches: magenta.
pub const BOTH_MISMATCH_COLOR: [u8; 4] = [255, 0, 255, 255];

/// The 5 × 7 glyphs: each row's five pixels as the low bits, leftmost
/// first (bit 4).
fn glyph(c: char) -> [u8; 7] {
    match c.to_ascii_uppercase() {
        'A' => [14, 17, 17, 31, 17, 17, 17],
        'B' => [30, 17, 17, 30, 17, 17, 30],
        'C' => [14, 17, 16, 16, 16, 17, 14],
        'D' => [30, 17, 17, 17, 17, 17, 30],
        'E' => [31, 16, 16, 30, 16, 16, 31],
        'F' => [31, 16, 16, 30, 16, 16, 16],
        'G' => [14, 17, 16, 23, 17, 17, 15],
        'H' => [17, 17, 17, 31, 17, 17, 17],
        'I' => [14, 4, 4, 4, 4, 4, 14],
        'J' => [7, 2, 2, 2, 2, 18, 12],
        'K' => [17, 18, 20, 24, 20, 18, 17],
        'L' => [16, 16, 16, 16, 16, 16, 31],
        'M' => [17, 27, 21, 21, 17, 17, 17],
        'N' => [17, 17, 25, 21, 19, 17, 17],
        'O' => [14, 17, 17, 17, 17, 17, 14],
        'P' => [30, 17, 17, 30, 16, 16, 16],
        'Q' => [14, 17, 17, 17, 21, 18, 13],
        'R' => [30, 17, 17, 30, 20, 18, 17],
        'S' => [15, 16, 16, 14, 1, 1, 30],
        'T' => [31, 4, 4, 4, 4, 4, 4],
        'U' => [17, 17, 17, 17, 17, 17, 14],
        'V' => [17, 17, 17, 17, 17, 10, 4],
        'W' => [17, 17, 17, 21, 21, 21, 10],
        'X' => [17, 17, 10, 4, 10, 17, 17],
        'Y' => [17, 17, 10, 4, 4, 4, 4],
        'Z' => [31, 1, 2, 4, 8, 16, 31],
        '0' => [14, 17, 19, 21, 25, 17, 14],
        '1' => [4, 12, 4, 4, 4, 4, 14],
        '2' => [14, 17, 1, 2, 4, 8, 31],
        '3' => [31, 2, 4, 2, 1, 17, 14],
        '4' => [2, 6, 10, 18, 31, 2, 2],
        '5' => [31, 16, 30, 1, 1, 17, 14],
        '6' => [6, 8, 16, 30, 17, 17, 14],
        '7' => [31, 1, 2, 4, 8, 8, 8],
        '8' => [14, 17, 17, 14, 17, 17, 14],
        '9' => [14, 17, 17, 15, 1, 2, 12],
        '+' => [0, 4, 4, 31, 4, 4, 0],
        '-' => [0, 0, 0, 31, 0, 0, 0],
        ':' => [0, 12, 12, 0, 12, 12, 0],
        '.' => [0, 0, 0, 0, 0, 12, 12],
        ',' => [0, 0, 0, 0, 12, 4, 8],
        '(' => [2, 4, 8, 8, 8, 4, 2],
        ')' => [8, 4, 2, 2, 2, 4, 8],
        '/' => [0, 1, 2, 4, 8, 16, 0],
        '=' => [0, 0, 31, 0, 31, 0, 0],
        '<' => [2, 4, 8, 16, 8, 4, 2],
        '_' => [0, 0, 0, 0, 0, 0, 31],
        '*' => [0, 21, 14, 31, 14, 21, 0],
        ';' => [0, 12, 12, 0, 12, 4, 8],
        '>' => [8, 4, 2, 1, 2, 4, 8],
        _ => [0; 7],
    }
}

/// An RGBA image with a text cursor.
struct Canvas {
    width: usize,
    height: usize,
    pixels: Vec<[u8; 4]>,
}

const SCALE: usize = 2;
const LINE: usize = 9 * SCALE + 6;
const SWATCH: usize = 7 * SCALE + 2;

impl Canvas {
    fn fill(&mut self, x: usize, y: usize, w: usize, h: usize, c: [u8; 4]) {
        for yy in y..(y + h).min(self.height) {
            for xx in x..(x + w).min(self.width) {
                self.pixels[yy * self.width + xx] = c;
            }
        }
    }

    fn text(&mut self, x: usize, y: usize, s: &str, c: [u8; 4]) {
        for (k, ch) in s.chars().enumerate() {
            let rows = glyph(ch);
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..5 {
                    if bits & (16 >> col) != 0 {
                        self.fill(x + (6 * k + col) * SCALE, y + r * SCALE, SCALE, SCALE, c);
                    }
                }
            }
        }
    }
}

/// The key's rows: a heading (`None` colour) or a colour and its meaning.
fn entries() -> Vec<(Option<[u8; 4]>, &'static str)> {
    vec![
        (None, "stencil_light*.png: the count per pixel"),
        (Some(HEAT_ZERO), "0: lit"),
        (Some(HEAT_ONE), "1: in one volume"),
        (Some(HEAT_TWO), "2: in two volumes"),
        (Some(HEAT_MANY), "3 to 127"),
        (Some(HEAT_NEGATIVE), "negative: a broken volume"),
        (None, "mismatch_light*.png, shadowmap_light*.png"),
        (
            Some(COUNT_MISMATCH_COLOR),
            "count mismatch (stencil not the CPU count)",
        ),
        (
            Some(SHADOW_MISMATCH_COLOR),
            "shadow mismatch (shadowed / lit wrong)",
        ),
        (Some(BOTH_MISMATCH_COLOR), "both mismatches"),
        (
            Some(BAND_COLOR),
            "boundary band: no verdict (half bright: a mismatch in it)",
        ),
        (None, "anything else: the lit image, dimmed"),
    ]
}

/// The key as an RGBA image (`width`, `height`, pixels top row first).
///
/// ```
/// let (w, h, pixels) = shadow_volume::validate::color_key();
/// assert_eq!(pixels.len(), (w * h) as usize);
/// assert!(pixels.contains(&shadow_volume::render::HEAT_NEGATIVE));
/// assert!(pixels.contains(&shadow_volume::validate::BOTH_MISMATCH_COLOR));
/// ```
#[must_use]
pub fn color_key() -> (u32, u32, Vec<[u8; 4]>) {
    let rows = entries();
    let longest = rows.iter().map(|(_, t)| t.len()).max().unwrap_or(0);
    let width = 16 + SWATCH + 10 + longest * 6 * SCALE + 16;
    let height = 16 + rows.len() * LINE + 8;
    let background = [24, 24, 28, 255];
    let mut canvas = Canvas {
        width,
        height,
        pixels: vec![background; width * height],
    };
    let white = [235, 235, 235, 255];
    for (i, (colour, text)) in rows.iter().enumerate() {
        let y = 16 + i * LINE;
        match colour {
            Some(c) => {
                // a light frame so black and grey swatches show
                canvas.fill(16, y, SWATCH, SWATCH, [120, 120, 120, 255]);
                canvas.fill(17, y + 1, SWATCH - 2, SWATCH - 2, *c);
                canvas.text(16 + SWATCH + 10, y + 1, text, white);
            }
            None => canvas.text(16, y + 1, text, [255, 255, 160, 255]),
        }
    }
    (width as u32, height as u32, canvas.pixels)
}
