//! `validate --technique NAME[:SETTING]`: every shadow technique of the
//! notes against the same CPU truth, on the validated scene
//! (`shadow_volume::validate::techniques`). `--technique list` prints the
//! names, `--technique all` runs the chart's settings. Each run adds a
//! line to the text report and an entry to the JSON's `techniques`.

use serde_json::{json, Value};
use shadow_volume::render::Renderer;
use shadow_volume::validate::Scene;
use shadow_volume::validate::{Technique, TechniqueOptions, TechniqueResult, TechniqueRunner};

use crate::progress::Reporter;
use crate::Failure;

/// What `--technique` asked for.
pub(crate) enum TechniqueArg {
    /// Print the names and exit.
    List,
    /// Run these.
    Run(Vec<Technique>),
}

/// `list`, `all` or `NAME[:SETTING]`.
pub(crate) fn parse_technique(v: &str) -> Result<TechniqueArg, Failure> {
    match v {
        "list" => Ok(TechniqueArg::List),
        "all" => Ok(TechniqueArg::Run(Technique::chart())),
        v => Technique::parse(v)
            .map(|t| TechniqueArg::Run(vec![t]))
            .map_err(Failure::usage),
    }
}

/// Runs the techniques on `scene`, reporting progress.
pub(crate) fn run_techniques(
    renderer: &Renderer,
    scene: &Scene,
    techniques: &[Technique],
    quiet: bool,
) -> Result<Vec<TechniqueResult>, Failure> {
    if techniques.is_empty() {
        return Ok(Vec::new());
    }
    let progress = Reporter::new("techniques", quiet);
    progress.note(&format!("{} technique setting(s)", techniques.len()));
    let mut runner =
        TechniqueRunner::new(renderer, scene, TechniqueOptions::DEFAULT).map_err(Failure::input)?;
    let mut results = Vec::with_capacity(techniques.len());
    for &t in techniques {
        progress.note(&format!("technique {t}"));
        results.push(runner.run(t).map_err(Failure::input)?);
    }
    progress.finish();
    Ok(results)
}

/// The text report: a header and the library's line per technique.
pub(crate) fn table(results: &[TechniqueResult]) -> String {
    let mut s = String::new();
    if results.is_empty() {
        return s;
    }
    s.push_str("techniques (mismatches against the CPU shadow truth; soft: the lit fraction of the area light):\n");
    for r in results {
        s.push_str(&format!("  {r}"));
    }
    s
}

/// Volume techniques with mismatches outside the band (the others are
/// expected to miss): one line, or `None`.
pub(crate) fn failure(results: &[TechniqueResult]) -> Option<String> {
    let bad: Vec<String> = results
        .iter()
        .filter(|r| {
            matches!(r.technique, Technique::Volumes { .. }) && r.mismatched_outside_band > 0
        })
        .map(|r| {
            format!(
                "{} has {} mismatches outside the band",
                r.technique, r.mismatched_outside_band
            )
        })
        .collect();
    (!bad.is_empty()).then(|| bad.join("; "))
}

/// The JSON `techniques` array.
pub(crate) fn json(results: &[TechniqueResult]) -> Value {
    Value::Array(
        results
            .iter()
            .map(|r| {
                json!({
                    "technique": r.technique.name(),
                    "setting": r.technique.setting(),
                    "soft": r.technique.is_soft(),
                    "ms_per_frame": r.ms_per_frame,
                    "ms_volumes": r.ms_volumes,
                    "lights": r.lights,
                    "pixels": r.pixels,
                    "mismatched_pixels": r.mismatched_pixels,
                    "mismatched_outside_band": r.mismatched_outside_band,
                    "receiver_mismatches_outside_band": r.receiver_mismatches_outside_band,
                    "lit_fraction_error": r.lit_fraction_error,
                    "max_lit_fraction_error": r.max_lit_fraction_error,
                    "reference_samples": r.reference_samples,
                })
            })
            .collect(),
    )
}
