//! Shared by the figures: the embedded font, PNG output, colours, marker
//! shapes and the log-log chart with its styled axes.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::FontStyle;

use super::Error;

/// Image size of every figure.
pub const SIZE: (u32, u32) = (1100, 700);

/// Registers the embedded Ubuntu Light as "sans-serif".
pub fn register_font() -> Result<(), Error> {
    plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        epaint_default_fonts::UBUNTU_LIGHT,
    )
    .map_err(|_| "the embedded font does not parse")?;
    Ok(())
}

/// Draws into an RGB buffer of [`SIZE`] with `f`, then writes it as PNG.
pub fn render(
    out: &Path,
    f: impl FnOnce(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<(), Error>,
) -> Result<(), Error> {
    let (w, h) = SIZE;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        f(&root)?;
        root.present()?;
    }
    let file = std::fs::File::create(out)?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header()?.write_image_data(&buf)?;
    Ok(())
}

/// A colour per series index (Tableau 10).
pub fn colour(i: usize) -> RGBColor {
    const C: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
    ];
    let (r, g, b) = C[i % C.len()];
    RGBColor(r, g, b)
}

/// The smallest and largest of `v` (positive values only), widened by a
/// factor for a log axis; `(0.1, 10)` when there is none.
pub fn log_range(v: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = v
        .filter(|x| *x > 0.0 && x.is_finite())
        .fold((f64::INFINITY, 0f64), |(lo, hi), x| (lo.min(x), hi.max(x)));
    if lo > hi {
        return 0.1..10.0;
    }
    lo / 2.0..hi * 2.0
}

/// Axis labels for a log axis: plain numbers from 1e-3 to 1e5 (three
/// significant digits), `2e-5` style beyond.
pub fn sci(v: &f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    if (1e-3..1e5).contains(&a) {
        let digits = (2 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.0e}")
    }
}

/// The chart type of every figure: log-log.
pub type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<LogCoord<f64>, LogCoord<f64>>>;

/// Where a log-log chart sits: caption size, margin and label areas.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    pub caption_size: u32,
    pub margin: u32,
    pub x_label_area: u32,
    pub y_label_area: u32,
}

impl Frame {
    /// A chart filling the image (`scaling`, `precision`).
    pub const FULL: Frame = Frame {
        caption_size: 20,
        margin: 14,
        x_label_area: 48,
        y_label_area: 70,
    };
    /// A chart in a panel of a split image (`pareto`).
    pub const PANEL: Frame = Frame {
        caption_size: 22,
        margin: 12,
        x_label_area: 44,
        y_label_area: 64,
    };
}

/// A log-log chart over `xs` × `ys` on `area`, captioned, with its mesh
/// drawn the one way every figure draws it: axis descriptions `x_desc`
/// and `y_desc`, eight labels an axis written by [`sci`], light grid lines.
pub fn log_log<'b>(
    area: &DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>,
    frame: Frame,
    caption: &str,
    xs: std::ops::Range<f64>,
    ys: std::ops::Range<f64>,
    x_desc: &str,
    y_desc: &str,
) -> Result<Chart<'b, 'b>, Error> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", frame.caption_size))
        .margin(frame.margin)
        .x_label_area_size(frame.x_label_area)
        .y_label_area_size(frame.y_label_area)
        .build_cartesian_2d(xs.log_scale(), ys.log_scale())?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&sci)
        .y_label_formatter(&sci)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    Ok(chart)
}

/// Draws `pts` as markers of shape `shape` (circle, triangle, square,
/// cross) and, with a label, a legend entry with the same marker.
pub fn points<'a>(
    chart: &mut Chart<'a, 'a>,
    pts: &[(f64, f64)],
    shape: usize,
    style: ShapeStyle,
    label: Option<&str>,
) -> Result<(), Error> {
    macro_rules! draw {
        ($mk:expr) => {{
            let a = chart.draw_series(pts.iter().map(|&p| EmptyElement::at(p) + $mk((0, 0))))?;
            if let Some(l) = label {
                a.label(l)
                    .legend(move |(x, y)| EmptyElement::at((x, y)) + $mk((0, 0)));
            }
        }};
    }
    match shape % 4 {
        0 => draw!(|c| Circle::new(c, 5, style)),
        1 => draw!(|c| TriangleMarker::new(c, 6, style)),
        2 => draw!(|(x, y): (i32, i32)| Rectangle::new([(x - 4, y - 4), (x + 4, y + 4)], style)),
        _ => draw!(|c| Cross::new(c, 5, style)),
    }
    Ok(())
}

/// Draws `pts` as a line with markers, labelled in the legend.
pub fn line<'a>(
    chart: &mut Chart<'a, 'a>,
    pts: &[(f64, f64)],
    shape: usize,
    colour: RGBColor,
    label: &str,
) -> Result<(), Error> {
    chart.draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2)))?;
    points(chart, pts, shape, colour.filled(), Some(label))
}

/// The legend box, top right unless `pos` says otherwise.
pub fn legend<'a>(chart: &mut Chart<'a, 'a>, pos: SeriesLabelPosition) -> Result<(), Error> {
    chart
        .configure_series_labels()
        .position(pos)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()?;
    Ok(())
}
