//! Every shadow technique of the lecture notes on one chart: runs each
//! technique at each setting of `Technique::chart()` on the default scene
//! and two shared meshes, against the same per-pixel CPU truth, timed on
//! the same adapter, and writes `docs/data/techniques.csv` and
//! `docs/data/techniques.md` (a markdown table).
//!
//! ```text
//! cargo run --release --example techniques
//! cargo run --release --example techniques -- --size 320x240 --runs 2 --repeats 3 --reference 256 \
//!     --out docs/data [--technique NAME[:SETTING] ...] [--scene default|bunny|dragon ...] \
//!     [--images DIR]
//! ```
//!
//! CSV columns: `scene,technique,setting,ms_per_frame,mismatched_pixels,
//! lit_fraction_error,pixels,adapter` — `mismatched_pixels` outside the
//! truth's boundary band, `lit_fraction_error` empty for hard techniques,
//! `pixels` the surface pixels compared (summed over the lights).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use glam::Vec3;
use shadow_volume::render::{write_png, Renderer};
use shadow_volume::validate::{default_scene, scene_for_mesh, Scene};
use shadow_volume::validate::{Technique, TechniqueResult};
use shadow_volume::validate::{TechniqueOptions, TechniqueRunner};
use shadow_volume::Mesh;

/// The shared meshes of the chart (y up, turned z up as the tests do).
const MESHES: [(&str, &str); 2] = [
    ("bunny", "GeometryCollective__fieldgen/data/bunny.obj"),
    ("dragon", "rohan-sawhney__correspondence/data/dragon.obj"),
];

fn load_z_up(path: &Path) -> Result<Mesh, String> {
    let loaded =
        shadow_volume::io::load::load_file(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let (positions, triangles) = loaded.mesh.into_parts();
    let turned = positions
        .iter()
        .map(|p| Vec3::new(p.x, -p.z, p.y))
        .collect();
    Mesh::new(turned, triangles).map_err(|e| e.to_string())
}

fn scene(name: &str) -> Result<Scene, String> {
    if name == "default" {
        return Ok(default_scene());
    }
    let (_, rel) = MESHES
        .iter()
        .find(|(n, _)| *n == name)
        .ok_or_else(|| format!("unknown scene {name}: default, bunny or dragon"))?;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    if !dir.join("SOURCES.md").is_file() {
        return Err(format!(
            "scene {name} needs the shared meshes at {} (not found); --scene default runs without them",
            dir.display()
        ));
    }
    Ok(scene_for_mesh(load_z_up(&dir.join(rel))?, name))
}

struct Args {
    size: (u32, u32),
    /// `--runs K`: measure every row K times, keep the smallest median
    /// (a shared machine's load only ever adds time).
    runs: usize,
    options: TechniqueOptions,
    out: PathBuf,
    techniques: Vec<Technique>,
    scenes: Vec<String>,
    /// `--images DIR`: each run's mismatch (or error) image.
    images: Option<PathBuf>,
}

fn parse() -> Result<Args, String> {
    let mut a = Args {
        size: (320, 240),
        runs: 1,
        options: TechniqueOptions::DEFAULT,
        out: PathBuf::from("docs/data"),
        techniques: Vec::new(),
        scenes: Vec::new(),
        images: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or_else(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--size" => {
                let v = value()?;
                let (w, h) = v.split_once('x').ok_or("--size WxH")?;
                a.size = (
                    w.parse().map_err(|_| "--size WxH")?,
                    h.parse().map_err(|_| "--size WxH")?,
                );
            }
            "--runs" => a.runs = value()?.parse().map_err(|_| "--runs K")?,
            "--repeats" => a.options.repeats = value()?.parse().map_err(|_| "--repeats N")?,
            "--reference" => {
                a.options.reference_samples = value()?.parse().map_err(|_| "--reference N")?;
            }
            "--out" => a.out = PathBuf::from(value()?),
            "--technique" => a
                .techniques
                .push(Technique::parse(&value()?).map_err(|e| e.to_string())?),
            "--scene" => a.scenes.push(value()?),
            "--images" => a.images = Some(PathBuf::from(value()?)),
            _ => return Err(format!("unknown argument {flag}")),
        }
    }
    if a.techniques.is_empty() {
        a.techniques = Technique::chart();
    }
    if a.scenes.is_empty() {
        a.scenes = ["default", "bunny", "dragon"].map(String::from).to_vec();
    }
    Ok(a)
}

fn csv_row(scene: &str, r: &TechniqueResult) -> String {
    let error = r
        .lit_fraction_error
        .map_or(String::new(), |e| format!("{e:.6}"));
    let adapter = format!("{} ({})", r.adapter.name, r.adapter.backend).replace(',', ";");
    format!(
        "{scene},{},{},{:.3},{},{error},{},{adapter}\n",
        r.technique.name(),
        r.technique.setting(),
        r.ms_per_frame,
        r.mismatched_outside_band,
        r.pixels
    )
}

fn main() -> Result<(), String> {
    let args = parse()?;
    let renderer = Renderer::new().map_err(|e| e.to_string())?;
    eprintln!("adapter: {}", renderer.adapter());
    let mut csv = String::from(
        "scene,technique,setting,ms_per_frame,mismatched_pixels,lit_fraction_error,pixels,adapter\n",
    );
    let mut md = format!(
        "Every technique on one chart: {}×{} pixels, the smallest of {} runs' medians of {} timed frames, {} CPU reference samples for the soft rows; adapter {}.\n\n\
         | scene | technique | setting | ms/frame | mismatched px (outside band) | of px | on receivers | lit-fraction error (mean) |\n\
         |---|---|---|---:|---:|---:|---:|---:|\n",
        args.size.0,
        args.size.1,
        args.runs,
        args.options.repeats,
        args.options.reference_samples,
        renderer.adapter()
    );
    for name in &args.scenes {
        let mut s = scene(name)?;
        (s.width, s.height) = args.size;
        let mut runner =
            TechniqueRunner::new(&renderer, &s, args.options).map_err(|e| e.to_string())?;
        for &t in &args.techniques {
            let mut r = runner.run(t).map_err(|e| format!("{name} {t}: {e}"))?;
            for _ in 1..args.runs {
                let again = runner.run(t).map_err(|e| format!("{name} {t}: {e}"))?;
                r.ms_per_frame = r.ms_per_frame.min(again.ms_per_frame);
            }
            eprint!("{name:<8} {r}");
            if let Some(dir) = &args.images {
                std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
                let file = dir.join(format!("{name}_{}_{}.png", t.name(), t.setting()));
                write_png(&file, r.width, r.height, &r.image).map_err(|e| e.to_string())?;
            }
            csv.push_str(&csv_row(name, &r));
            let _ = writeln!(
                md,
                "| {name} | {} | {} | {:.2} | {} | {} | {} | {} |",
                t.name(),
                t.setting(),
                r.ms_per_frame,
                r.mismatched_outside_band,
                r.pixels,
                r.receiver_mismatches_outside_band
                    .map_or("–".into(), |n| n.to_string()),
                r.lit_fraction_error
                    .map_or("–".into(), |e| format!("{e:.4}")),
            );
        }
    }
    std::fs::create_dir_all(&args.out).map_err(|e| e.to_string())?;
    for (file, text) in [("techniques.csv", &csv), ("techniques.md", &md)] {
        let path = args.out.join(file);
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}
