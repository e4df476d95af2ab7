//! `pareto`: time per frame against error, one point per technique and
//! setting, one marker shape per scene, from the technique table.
//! Left: hard shadows against mismatched pixels; right: soft shadows
//! against the mean lit-fraction error (rows with `lit_fraction_error`).

use std::collections::BTreeSet;
use std::path::Path;

use plotters::prelude::*;

use super::plot;
use super::Error;

/// One row of `techniques.csv`.
#[derive(Debug, Clone)]
pub struct Row {
    pub scene: String,
    pub technique: String,
    pub setting: String,
    pub ms_per_frame: f64,
    pub mismatched_pixels: f64,
    pub lit_fraction_error: Option<f64>,
    pub pixels: f64,
    pub adapter: String,
}

/// Reads the table: a header naming the columns (any order), then one row
/// per line; no quoting (the fields hold no commas).
pub fn read(path: &Path) -> Result<Vec<Row>, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines
        .next()
        .ok_or("empty CSV")?
        .split(',')
        .map(str::trim)
        .collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| format!("{}: no column {name}", path.display()))
    };
    let c = [
        col("scene")?,
        col("technique")?,
        col("setting")?,
        col("ms_per_frame")?,
        col("mismatched_pixels")?,
        col("lit_fraction_error")?,
        col("pixels")?,
        col("adapter")?,
    ];
    let mut rows = Vec::new();
    for (n, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let get = |i: usize| f.get(c[i]).copied().unwrap_or("");
        let num = |i: usize| -> Result<f64, Error> {
            get(i)
                .parse::<f64>()
                .map_err(|e| format!("line {}: {}: {e}", n + 2, header[c[i]]).into())
        };
        rows.push(Row {
            scene: get(0).into(),
            technique: get(1).into(),
            setting: get(2).into(),
            ms_per_frame: num(3)?,
            mismatched_pixels: num(4)?,
            lit_fraction_error: if get(5).is_empty() {
                None
            } else {
                Some(num(5)?)
            },
            pixels: num(6)?,
            adapter: get(7).into(),
        });
    }
    Ok(rows)
}

/// Where a zero error is drawn on the log axis (labelled in the caption).
fn floor(v: f64, zero_at: f64) -> f64 {
    if v > 0.0 {
        v
    } else {
        zero_at
    }
}

fn panel(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    rows: &[&Row],
    scenes: &[String],
    techniques: &[String],
    soft: bool,
) -> Result<(), Error> {
    let err = |r: &Row| {
        if soft {
            floor(r.lit_fraction_error.unwrap_or(0.0), 1e-5)
        } else {
            floor(r.mismatched_pixels, 0.5)
        }
    };
    let xs = plot::log_range(rows.iter().map(|r| err(r)));
    let ys = plot::log_range(rows.iter().map(|r| r.ms_per_frame));
    let (title, xdesc) = if soft {
        ("soft shadows", "mean lit-fraction error (0 drawn at 1e-5)")
    } else {
        (
            "hard shadows",
            "mismatched pixels outside the band (0 drawn at 0.5)",
        )
    };
    let mut chart = plot::log_log(
        area,
        plot::Frame::PANEL,
        title,
        xs,
        ys,
        xdesc,
        "ms per frame",
    )?;
    for (t, technique) in techniques.iter().enumerate() {
        let colour = plot::colour(t);
        let mut first = true;
        for (s, scene) in scenes.iter().enumerate() {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| &r.technique == technique && &r.scene == scene)
                .map(|r| (err(r), r.ms_per_frame))
                .collect();
            if pts.is_empty() {
                continue;
            }
            let label = first.then_some(technique.as_str());
            first = false;
            plot::points(&mut chart, &pts, s, colour.filled(), label)?;
        }
    }
    for (s, scene) in scenes.iter().enumerate() {
        if rows.iter().any(|r| &r.scene == scene) {
            plot::points(&mut chart, &[], s, BLACK.stroke_width(2), Some(scene))?;
        }
    }
    // the hard panel's upper left is empty (exact methods sit at 0, fast)
    let pos = if soft {
        SeriesLabelPosition::UpperRight
    } else {
        SeriesLabelPosition::UpperLeft
    };
    plot::legend(&mut chart, pos)?;
    Ok(())
}

/// Reads `csv` and draws the chart into `out`.
pub fn draw(csv: &Path, out: &Path) -> Result<(), Error> {
    let rows = read(csv)?;
    if rows.is_empty() {
        return Err(format!("{}: no rows", csv.display()).into());
    }
    let uniq = |f: fn(&Row) -> &str| -> Vec<String> {
        let mut seen = BTreeSet::new();
        rows.iter()
            .map(f)
            .filter(|s| seen.insert(s.to_string()))
            .map(String::from)
            .collect()
    };
    let scenes = uniq(|r| &r.scene);
    let techniques = uniq(|r| &r.technique);
    let adapters = uniq(|r| &r.adapter);
    let hard: Vec<&Row> = rows
        .iter()
        .filter(|r| r.lit_fraction_error.is_none())
        .collect();
    let soft: Vec<&Row> = rows
        .iter()
        .filter(|r| r.lit_fraction_error.is_some())
        .collect();
    let pixels = rows.iter().map(|r| r.pixels).fold(0f64, f64::max);
    let settings = rows
        .iter()
        .map(|r| r.setting.as_str())
        .collect::<BTreeSet<_>>()
        .len();
    eprintln!(
        "{} rows ({} hard, {} soft), {} scenes, {} techniques, {settings} settings",
        rows.len(),
        hard.len(),
        soft.len(),
        scenes.len(),
        techniques.len()
    );
    plot::render(out, |root| {
        let (top, body) = root.split_vertically(36);
        top.draw(&Text::new(
            format!(
                "time per frame against error, one point per technique and setting ({} px frames; {})",
                pixels,
                adapters.join(", ")
            ),
            (12, 8),
            ("sans-serif", 18),
        ))?;
        if soft.is_empty() {
            panel(&body, &hard, &scenes, &techniques, false)
        } else {
            let (l, r) = body.split_horizontally(plot::SIZE.0 * 3 / 5);
            panel(&l, &hard, &scenes, &techniques, false)?;
            panel(&r, &soft, &scenes, &techniques, true)
        }
    })
}
