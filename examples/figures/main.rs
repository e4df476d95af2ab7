//! The charts of `docs/accuracy.md` and `docs/performance.md`, one
//! command per figure, each writing `docs/images/NAME.png`:
//!
//! ```sh
//! cargo run --release --example figures -- pareto     # from docs/data/techniques.csv
//! cargo run --release --example figures -- scaling    # measures, writes docs/data/scaling.csv
//! cargo run --release --example figures -- precision  # measures, writes docs/data/precision.csv
//! cargo run --release --example figures -- fill       # validates, writes docs/data/fill.csv
//! ```
//!
//! `pareto [CSV]` draws time per frame against mismatched pixels (and,
//! for soft shadows, against the lit-fraction error) from the technique
//! table (columns `scene,technique,setting,ms_per_frame,mismatched_pixels,
//! lit_fraction_error,pixels,adapter`); without `docs/data/techniques.csv`
//! it falls back to `docs/data/techniques.sample.csv`. `scaling` times
//! adjacency (ours, meshopt, parry3d), `Caster::new` and the per-light pass
//! on tori of 1k … 4M triangles (`--max N` for a shorter run,
//! `--plot-only` to redraw from the CSV).
//! `precision` counts the faces `Fast` and `F64` misclassify on the
//! tilted wall against the light's distance from its plane. `fill`
//! validates five scenes under each `--cull` and draws the fragments
//! their volumes rasterise (needs a GPU adapter and `../shared/data`).
//!
//! Text is drawn with plotters' ab_glyph backend and the Ubuntu Light font
//! that `epaint_default_fonts` embeds: no system font is needed.

mod fill;
mod pareto;
mod plot;
mod precision;
mod scaling;

use std::path::{Path, PathBuf};

type Error = Box<dyn std::error::Error>;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn main() -> Result<(), Error> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(name) = args.first() else {
        eprintln!(
            "usage: figures pareto [CSV] | scaling [--max N] [--plot-only] | precision | fill"
        );
        std::process::exit(2);
    };
    plot::register_font()?;
    let images = root().join("docs/images");
    let data = root().join("docs/data");
    std::fs::create_dir_all(&images)?;
    std::fs::create_dir_all(&data)?;
    match name.as_str() {
        "pareto" => {
            let csv = match args.get(1) {
                Some(p) => PathBuf::from(p),
                None => {
                    let real = data.join("techniques.csv");
                    if real.is_file() {
                        real
                    } else {
                        eprintln!("note: no docs/data/techniques.csv, drawing the sample");
                        data.join("techniques.sample.csv")
                    }
                }
            };
            let out = images.join("pareto.png");
            pareto::draw(&csv, &out)?;
            done(&out);
        }
        "scaling" => {
            let max = match args.iter().position(|a| a == "--max") {
                Some(i) => args.get(i + 1).ok_or("--max N")?.parse()?,
                None => 4_200_000,
            };
            let csv = data.join("scaling.csv");
            let rows = if args.iter().any(|a| a == "--plot-only") {
                scaling::read_csv(&csv)?
            } else {
                let rows = scaling::measure(max);
                scaling::write_csv(&rows, &csv)?;
                done(&csv);
                rows
            };
            let out = images.join("scaling.png");
            scaling::draw(&rows, &out)?;
            done(&out);
        }
        "precision" => {
            let rows = precision::measure();
            let csv = data.join("precision.csv");
            precision::write_csv(&rows, &csv)?;
            let out = images.join("precision.png");
            precision::draw(&rows, &out)?;
            done(&csv);
            done(&out);
        }
        "fill" => {
            let rows = fill::measure()?;
            let csv = data.join("fill.csv");
            fill::write_csv(&rows, &csv)?;
            let out = images.join("fill.png");
            fill::draw(&rows, &out)?;
            done(&csv);
            done(&out);
        }
        other => {
            eprintln!("unknown figure {other:?}: pareto, scaling, precision or fill");
            std::process::exit(2);
        }
    }
    Ok(())
}

fn done(path: &Path) {
    eprintln!("wrote {}", path.display());
}
