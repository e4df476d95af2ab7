//! `validate [MESH ...]`: renders a scene (by default the built-in one) on
//! the GPU with stencil shadow volumes and checks every pixel's stencil
//! count against the CPU ground truth, per light; optionally soft shadows
//! (`--soft`) and a shadow-map baseline (`--shadow-map`). Writes the images
//! into `--out` and prints a table or (`--json`) one JSON object.
//!
//! The steps: [`parse`] the command line, build and patch the [`scene`],
//! [`run`] the validation, then emit [`json()`] or the [`table`].

use std::path::PathBuf;

use glam::Vec3;
use lexopt::prelude::*;
use serde_json::{json, Value};
use shadow_volume::render::{Renderer, VolumePath};
use shadow_volume::validate::{
    default_scene, scene_for_mesh, Scene, SoftValidation, ValidateOptions, Validation,
};
use shadow_volume::Light;
use shadow_volume::Method;

use crate::args::{
    checked, on_terminal, one_of, parse_light, parse_precision, parse_scheme, parse_vec3,
    parse_weld_distance, repair_mesh, require_triangles, value, vec4_json,
};
use crate::progress::Reporter;
use crate::Failure;

/// The version of the JSON layout: 2 added `schema`, `passed` (overall
/// and per light), `first_defects` per light and `scheme` per caster.
const JSON_SCHEMA: u32 = 2;

/// The command line of `validate`.
struct Opts {
    meshes: Vec<PathBuf>,
    lights: Vec<Light>,
    /// Eye, target and vertical field of view (radians).
    camera: Option<Camera>,
    size: Option<(u32, u32)>,
    options: ValidateOptions,
    out: PathBuf,
    as_json: bool,
    /// Soft shadows: the number of light samples.
    soft: Option<usize>,
    soft_radius: f32,
    /// Report mismatches but exit 0 (demonstrations such as forced z-pass).
    allow_mismatch: bool,
    /// No progress on stderr.
    quiet: bool,
    /// `--repair [--weld D]`: repair each mesh first.
    repair: Option<f32>,
    weld: f32,
    /// `--technique`: the techniques to measure besides the validation.
    techniques: Vec<shadow_volume::validate::Technique>,
    /// `--technique list`: print the names and exit.
    list_techniques: bool,
}

/// What a run produced: the hard-shadow validation, the soft one if asked
/// for, and the images written.
struct Outcome {
    report: Validation,
    soft: Option<SoftValidation>,
    written: Vec<PathBuf>,
    techniques: Vec<shadow_volume::validate::TechniqueResult>,
}

pub(crate) fn validate(parser: &mut lexopt::Parser) -> Result<(), Failure> {
    let opts = parse(parser)?;
    if opts.list_techniques {
        print!("{}", shadow_volume::validate::Technique::list());
        return Ok(());
    }
    let scene = scene(&opts)?;
    let outcome = run(&scene, &opts)?;
    if opts.as_json {
        println!("{}", json(&outcome));
    } else {
        // the tables are the library's Display impls
        print!("{}", outcome.report);
        if let Some(soft) = &outcome.soft {
            print!("{soft}");
        }
        print!("{}", crate::techniques::table(&outcome.techniques));
        for p in &outcome.written {
            println!("  wrote {}", p.display());
        }
    }
    match failure(&outcome) {
        Some(why) if !opts.allow_mismatch => Err(Failure::input(format!(
            "validation failed: {why} (the mismatch maps are in {}; --allow-mismatch to accept)",
            opts.out.display()
        ))),
        _ => Ok(()),
    }
}

/// Whether a light has mismatches outside the band: the lights that do,
/// in one line.
fn failure(outcome: &Outcome) -> Option<String> {
    let bad: Vec<String> = outcome
        .report
        .lights
        .iter()
        .enumerate()
        .filter(|(_, l)| !l.is_clean())
        .map(|(i, l)| {
            format!(
                "light {i} has {} count and {} shadow mismatches outside the boundary band",
                l.count_mismatches_outside_band, l.shadow_mismatches_outside_band
            )
        })
        .collect();
    let bad: Vec<String> = bad
        .into_iter()
        .chain(crate::techniques::failure(&outcome.techniques))
        .collect();
    (!bad.is_empty()).then(|| bad.join("; "))
}

fn parse(parser: &mut lexopt::Parser) -> Result<Opts, Failure> {
    let mut o = Opts {
        meshes: Vec::new(),
        lights: Vec::new(),
        camera: None,
        size: None,
        options: ValidateOptions::DEFAULT,
        out: PathBuf::from("out"),
        as_json: false,
        soft: None,
        soft_radius: 0.4,
        allow_mismatch: false,
        quiet: false,
        repair: None,
        weld: 0.0,
        techniques: Vec::new(),
        list_techniques: false,
    };
    while let Some(arg) = parser.next()? {
        match arg {
            Long("light") => o.lights.push(parse_light(&value(parser)?)?),
            Long("spot") => o.lights.push(crate::args::parse_spot(&value(parser)?)?),
            Long("camera") => o.camera = Some(parse_camera(&value(parser)?)?),
            Long("size") => o.size = Some(parse_size(&value(parser)?)?),
            Long("method") => {
                o.options.method = one_of(
                    &value(parser)?,
                    "--method",
                    &[
                        ("auto", None),
                        ("zpass", Some(Method::ZPass)),
                        ("zfail", Some(Method::ZFail)),
                    ],
                )?
            }
            Long("precision") => o.options.volume.precision = parse_precision(&value(parser)?)?,
            Long("scheme") => o.options.volume.scheme = parse_scheme(&value(parser)?)?,
            Long("path") => {
                o.options.path = one_of(
                    &value(parser)?,
                    "--path",
                    &[
                        ("cpu", VolumePath::Cpu),
                        ("gpu", VolumePath::Gpu),
                        ("compute", VolumePath::Compute),
                    ],
                )?
            }
            Long("soft") => {
                o.soft = Some(checked(
                    &value(parser)?,
                    |n| (1..=4096).contains(n),
                    "--soft takes a sample count 1..4096",
                )?)
            }
            Long("soft-radius") => {
                o.soft_radius = checked(
                    &value(parser)?,
                    |r: &f32| r.is_finite() && *r >= 0.0,
                    "--soft-radius takes a distance >= 0",
                )?
            }
            Long("shadow-map") => {
                o.options.shadow_map = Some(checked(
                    &value(parser)?,
                    |n| (64..=8192).contains(n),
                    "--shadow-map takes a map size 64..8192",
                )?)
            }
            Long("technique") => match crate::techniques::parse_technique(&value(parser)?)? {
                crate::techniques::TechniqueArg::List => o.list_techniques = true,
                crate::techniques::TechniqueArg::Run(t) => o.techniques.extend(t),
            },
            Long("out") => o.out = parser.value()?.into(),
            Long("json") => o.as_json = true,
            Long("allow-mismatch") => o.allow_mismatch = true,
            Long("world-space") => o.options.camera_relative = false,
            Long("cull") => o.options.cull = crate::args::parse_cull(&value(parser)?)?,
            Long("quiet") | Short('q') => o.quiet = true,
            Long("repair") => o.repair = Some(0.0),
            Long("weld") => o.weld = parse_weld_distance(&value(parser)?)?,
            Value(v) => o.meshes.push(v.into()),
            other => return Err(other.unexpected().into()),
        }
    }
    match &mut o.repair {
        Some(r) => *r = o.weld,
        None if o.weld != 0.0 => return Err(Failure::usage("--weld needs --repair")),
        None => {}
    }
    Ok(o)
}

/// `EYE:TARGET:FOVY[:UP]`, the field of view in degrees (returned in
/// radians); without UP, +Z — or +Y for a view along the Z axis (a view
/// from straight above or below has no other up).
fn parse_camera(v: &str) -> Result<Camera, Failure> {
    let parts: Vec<&str> = v.split(':').collect();
    let (eye, target, fov, up) = match parts[..] {
        [eye, target, fov] => (eye, target, fov, None),
        [eye, target, fov, up] => (eye, target, fov, Some(up)),
        _ => {
            return Err(Failure::usage(format!(
                "--camera takes EYE:TARGET:FOVY or EYE:TARGET:FOVY:UP, not '{v}'"
            )))
        }
    };
    let fov: f32 = checked(
        fov,
        |f: &f32| *f > 0.0 && *f < 180.0,
        "--camera FOVY is degrees in (0, 180)",
    )?;
    let (eye, target) = (
        parse_vec3(eye, "--camera EYE")?,
        parse_vec3(target, "--camera TARGET")?,
    );
    let up = match up {
        Some(up) => parse_vec3(up, "--camera UP")?,
        None if (target - eye).cross(Vec3::Z) == Vec3::ZERO => Vec3::Y,
        None => Vec3::Z,
    };
    Ok(Camera {
        eye,
        target,
        fov_y: fov.to_radians(),
        up,
    })
}

/// A `--camera`: where it is, where it looks, its field of view (radians)
/// and its up direction.
#[derive(Debug, Clone, Copy)]
struct Camera {
    eye: Vec3,
    target: Vec3,
    fov_y: f32,
    up: Vec3,
}

/// `WxH`, each in 1..=8192.
fn parse_size(v: &str) -> Result<(u32, u32), Failure> {
    v.split_once(['x', 'X'])
        .and_then(|(w, h)| Some((w.parse::<u32>().ok()?, h.parse::<u32>().ok()?)))
        .filter(|&(w, h)| (1..=8192).contains(&w) && (1..=8192).contains(&h))
        .ok_or_else(|| Failure::usage(format!("--size takes WxH (1..8192), not '{v}'")))
}

/// The built-in scene, or one of the given meshes merged; then the
/// command line's lights, camera and size.
fn scene(o: &Opts) -> Result<Scene, Failure> {
    let mut scene = if o.meshes.is_empty() {
        default_scene()
    } else {
        load_meshes(&o.meshes, o.repair)?
    };
    if !o.lights.is_empty() {
        scene.lights = o.lights.clone();
    }
    if let Some(c) = o.camera {
        scene.eye = c.eye;
        scene.target = c.target;
        scene.fov_y = c.fov_y;
        scene.up = c.up;
    }
    if let Some((w, h)) = o.size {
        scene.width = w;
        scene.height = h;
    }
    if let Err(e) = scene.camera() {
        return Err(match o.camera {
            Some(_) => Failure::usage(format!("--camera: {e}")),
            // the automatic camera of a mesh too large to frame in f32
            None => Failure::input(format!(
                "{}: the automatic camera cannot frame this mesh ({e}): give \
                 --camera EYE:TARGET:FOVY",
                meshes_name(&o.meshes)
            )),
        });
    }
    Ok(scene)
}

/// The meshes' paths as one name: `a.obj + b.glb`.
fn meshes_name(meshes: &[PathBuf]) -> String {
    meshes
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(" + ")
}

/// The meshes merged into one, in a scene named after them all.
fn load_meshes(meshes: &[PathBuf], repair: Option<f32>) -> Result<Scene, Failure> {
    let mut merged = shadow_volume::Mesh::default();
    for (i, p) in meshes.iter().enumerate() {
        if on_terminal() {
            eprint!("\rloading {}/{}: {}", i + 1, meshes.len(), p.display());
        }
        let scene = crate::args::load_mesh(p, crate::budget::VALIDATE, merged.triangles().len())?;
        require_triangles(p, &scene.mesh)?;
        let mesh = match repair {
            Some(weld) => repair_mesh(p, &scene.mesh, weld)?.0,
            None => scene.mesh,
        };
        merged.append(&mesh).map_err(Failure::input)?;
    }
    let name = meshes_name(meshes);
    Ok(scene_for_mesh(merged, &name))
}

/// Renders and validates the scene, then soft shadows if asked for; writes
/// the images into `--out`.
fn run(scene: &Scene, o: &Opts) -> Result<Outcome, Failure> {
    if o.soft.is_some() {
        // Refused before the hard-shadow pass, not after it.
        shadow_volume::validate::soft_batch(scene.width, scene.height).map_err(Failure::input)?;
    }
    let renderer = Renderer::new().map_err(Failure::input)?;
    let progress = Reporter::new("validating", o.quiet);
    progress.note(&format!(
        "validating {}x{} with {} light(s) on {}",
        scene.width,
        scene.height,
        scene.lights.len(),
        renderer.adapter().name
    ));
    let report =
        shadow_volume::validate::validate_with_progress(&renderer, scene, &o.options, &|p| {
            progress.report(p)
        })
        .map_err(Failure::input)?;
    progress.finish();
    let mut written = report.write_images(&o.out).map_err(Failure::input)?;
    let soft = match o.soft {
        Some(n) => {
            let radius = o.soft_radius;
            let progress = Reporter::new("soft shadows", o.quiet);
            progress.note(&format!(
                "soft shadows: {n} light samples over a sphere of radius {radius}"
            ));
            let s = shadow_volume::validate::validate_soft_with_progress(
                &renderer,
                scene,
                &o.options,
                n,
                radius,
                &|p| progress.report(p),
            )
            .map_err(Failure::input)?;
            progress.finish();
            written.extend(s.write_images(&o.out).map_err(Failure::input)?);
            Some(s)
        }
        None => None,
    };
    let techniques = crate::techniques::run_techniques(&renderer, scene, &o.techniques, o.quiet)?;
    Ok(Outcome {
        report,
        soft,
        written,
        techniques,
    })
}

/// The whole outcome as one JSON object.
fn json(outcome: &Outcome) -> Value {
    let report = &outcome.report;
    let a = &report.adapter;
    let lights: Vec<Value> = report
        .lights
        .iter()
        .map(|l| {
            json!({
                "light": vec4_json(l.light),
                "kind": match (l.light.w == 0.0, &l.spot) {
                    (true, _) => "directional",
                    (false, None) => "point",
                    (false, Some(_)) => "spot",
                },
                "spot": l.spot.map(|c| json!({
                    "direction": c.direction().to_array(),
                    "outer_angle_deg": c.outer_angle().to_degrees(),
                    "range": if c.range().is_finite() { json!(c.range()) } else { Value::Null },
                })),
                "method": l.method,
                "pixels": l.pixels,
                "shadowed_pixels": l.shadowed_pixels,
                "count_mismatches": l.count_mismatches,
                "shadow_mismatches": l.shadow_mismatches,
                "boundary_pixels": l.boundary_pixels,
                "count_mismatches_outside_band": l.count_mismatches_outside_band,
                "shadow_mismatches_outside_band": l.shadow_mismatches_outside_band,
                "model_count_mismatches": l.model_count_mismatches,
                "model_count_mismatches_outside_band": l.model_count_mismatches_outside_band,
                "passed": l.is_clean(),
                "volume_fragments": json!({
                    "cull": l.volume_fragments.cull.name(),
                    "none": l.volume_fragments.none,
                    "drawn": l.volume_fragments.drawn,
                }),
                "first_defects": l.first_mismatches.iter().map(|m| json!({
                    "pixel": [m.x, m.y],
                    "expected": m.expected,
                    "got": m.got,
                    "shadowed": m.shadowed,
                    "kind": m.kind.name(),
                })).collect::<Vec<_>>(),
                "casters": l.casters.iter().map(|c| json!({
                    "name": c.name,
                    "method": c.method.name(),
                    "triangles": c.triangles,
                    "triangles_saved": c.triangles_saved,
                    "volume_fragments": json!({
                        "none": c.volume_fragments.none,
                        "drawn": c.volume_fragments.drawn,
                    }),
                    "scheme": c.scheme.name(),
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    let mut v = json!({
        "schema": JSON_SCHEMA,
        "passed": report.is_clean(),
        "adapter": a.to_string(),
        "adapter_name": a.name,
        "backend": a.backend,
        "unclipped_depth": a.unclipped_depth,
        "path": report.path.name(),
        "render_origin": report.render_origin.to_array(),
        "width": report.width,
        "height": report.height,
        "lights": lights,
        "images": outcome.written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
    });
    if let (Some(obj), Some(p)) = (v.as_object_mut(), report.shadow_map) {
        let per_light: Vec<Value> = report
            .lights
            .iter()
            .map(|l| {
                json!({
                    "light": vec4_json(l.light),
                    "shadowed_pixels": l.shadowed_pixels,
                    "shadow_mismatches": l.shadow_map_mismatches,
                    "shadow_mismatches_outside_band": l.shadow_map_mismatches_outside_band,
                })
            })
            .collect();
        obj.insert(
            "shadow_map".into(),
            json!({
                "size": p.size,
                "bias": {
                    "constant": p.constant,
                    "slope_scale": p.slope_scale,
                    "clamp": p.clamp,
                },
                "lights": per_light,
            }),
        );
    }
    if let (Some(obj), false) = (v.as_object_mut(), outcome.techniques.is_empty()) {
        obj.insert(
            "techniques".into(),
            crate::techniques::json(&outcome.techniques),
        );
    }
    if let (Some(obj), Some(s)) = (v.as_object_mut(), &outcome.soft) {
        obj.insert(
            "soft".into(),
            json!({
                "samples": s.samples,
                "radius": s.radius,
                "pixels": s.pixels,
                "penumbra_pixels": s.penumbra_pixels,
                "mean_error": s.mean_error,
                "max_error": s.max_error,
                "mean_error_outside_band": s.mean_error_outside_band,
                "max_error_outside_band": s.max_error_outside_band,
            }),
        );
    }
    v
}
