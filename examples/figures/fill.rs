//! `fill`: the fragments each light's volumes rasterise with whole volumes,
//! a spot light's scissor and clamped volumes (`validate --cull`), on the
//! default scene, a ranged spot light over it and three shared meshes —
//! the table of docs/performance.md ("Only what the scene needs") as bars,
//! each scene's whole fill 1.

use std::path::Path;

use glam::Vec3;
use plotters::prelude::*;
use shadow_volume::render::Renderer;
use shadow_volume::validate::{default_scene, scene_for_mesh, validate, Scene, ValidateOptions};
use shadow_volume::{Cull, Light};

use super::plot;
use super::Error;

/// One light of one scene: fragments under each cull.
#[derive(Debug, Clone)]
pub struct Row {
    pub scene: String,
    pub light: String,
    /// `none`, `scissor`, `clamp`.
    pub fragments: [u64; 3],
}

const CULLS: [Cull; 3] = [Cull::None, Cull::Scissor, Cull::Clamp];

fn scenes() -> Vec<(String, Scene)> {
    let mut out = vec![("default scene".to_string(), default_scene())];
    let mut spot = default_scene();
    spot.lights = vec![
        Light::spot(Vec3::new(2.2, 3.6, 3.2), Vec3::new(0.2, -0.6, -1.0), 0.5)
            .and_then(|l| l.with_range(2.5))
            .expect("a spot light"),
    ];
    out.push(("default scene".into(), spot));
    let data = super::root().join("../shared/data");
    for (name, rel) in [
        ("bunny", "GeometryCollective__fieldgen/data/bunny.obj"),
        (
            "beetle",
            "alecjacobson__common-3d-test-models/data/beetle.obj",
        ),
        ("cow", "alecjacobson__common-3d-test-models/data/cow.obj"),
    ] {
        match shadow_volume::io::load::load_file(&data.join(rel)) {
            Ok(s) => out.push((name.into(), scene_for_mesh(s.mesh, name))),
            Err(e) => eprintln!("note: {name} skipped ({e})"),
        }
    }
    out
}

/// Validates every scene under every cull (each must pass) and collects
/// the fill.
pub fn measure() -> Result<Vec<Row>, Error> {
    let renderer = Renderer::new()?;
    let mut rows = Vec::new();
    for (name, scene) in scenes() {
        let mut per_light: Vec<Row> = Vec::new();
        for (k, cull) in CULLS.into_iter().enumerate() {
            let v = validate(&renderer, &scene, &ValidateOptions::DEFAULT.with_cull(cull))?;
            if !v.is_clean() {
                return Err(
                    format!("{name} under {}: mismatches outside the band", cull.name()).into(),
                );
            }
            for (l, light) in v.lights.iter().enumerate() {
                if per_light.len() <= l {
                    let kind = match (light.light.w == 0.0, light.spot.is_some()) {
                        (true, _) => "directional",
                        (false, false) => "point",
                        (false, true) => "ranged spot",
                    };
                    per_light.push(Row {
                        scene: name.clone(),
                        light: kind.into(),
                        fragments: [0; 3],
                    });
                }
                per_light[l].fragments[k] = light.volume_fragments.drawn;
            }
        }
        for r in &per_light {
            eprintln!("{} / {}: {:?}", r.scene, r.light, r.fragments);
        }
        rows.extend(per_light);
    }
    Ok(rows)
}

/// `scene,light,none,scissor,clamp`.
pub fn write_csv(rows: &[Row], path: &Path) -> Result<(), Error> {
    let mut s = String::from("scene,light,none,scissor,clamp\n");
    for r in rows {
        let [a, b, c] = r.fragments;
        s += &format!("{},{},{a},{b},{c}\n", r.scene, r.light);
    }
    std::fs::write(path, s)?;
    Ok(())
}

/// Grouped bars: per scene and light, each cull's fill over the whole
/// volumes', the group's name above it.
pub fn draw(rows: &[Row], out: &Path) -> Result<(), Error> {
    plot::render(out, |root| {
        let n = rows.len();
        let mut chart = ChartBuilder::on(root)
            .caption(
                "fill of the shadow volumes: fragments drawn, as a fraction of whole volumes' (1024 × 768)",
                ("sans-serif", 20),
            )
            .margin(14)
            .x_label_area_size(10)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..n as f64, 0.0..1.4)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .disable_x_axis()
            .y_desc("fragments drawn / fragments of whole volumes")
            .light_line_style(RGBColor(230, 230, 230))
            .draw()?;
        chart.draw_series(rows.iter().enumerate().map(|(i, r)| {
            Text::new(
                format!("{} ({})", r.scene, r.light),
                (i as f64 + 0.08, 1.08),
                ("sans-serif", 14).into_font(),
            )
        }))?;
        for (k, cull) in CULLS.into_iter().enumerate() {
            let c = plot::colour(k);
            let bars = rows.iter().enumerate().map(move |(i, r)| {
                let whole = r.fragments[0].max(1) as f64;
                let x0 = i as f64 + 0.12 + 0.26 * k as f64;
                Rectangle::new(
                    [(x0, 0.0), (x0 + 0.24, r.fragments[k] as f64 / whole)],
                    c.filled(),
                )
            });
            chart
                .draw_series(bars)?
                .label(cull.name())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 12, y + 6)], c.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .draw()?;
        Ok(())
    })
}
