//! The `shadow-volume` command-line tool.
//!
//! ```text
//! shadow-volume inspect MESH [--weld exact|DISTANCE] [--json]
//! shadow-volume volume [MESH] [--light X,Y,Z,W] [--precision fast|f64|exact]
//!     [--scheme auto|closed|robust] [--caps auto|none|both] [--out FILE.obj] [--json]
//! shadow-volume verify VOLUME.obj [--json]
//! shadow-volume validate [MESH ...] [--light X,Y,Z,W]... [--camera EYE:TARGET:FOVY]
//!     [--size WxH] [--method auto|zpass|zfail] [--precision fast|f64|exact]
//!     [--scheme auto|closed|robust] [--soft N [--soft-radius R]] [--out DIR] [--json]
//! shadow-volume generate DIR
//! ```
//!
//! Errors are one line on stderr and a non-zero exit code (1 for a bad
//! input file, 2 for a bad command line).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use lexopt::prelude::*;
use serde_json::{json, Map, Value};
use shadow_volume::topology::TopologyValue;
use shadow_volume::verify::{check_closed, check_winding, WatertightReport, WindingReport};
use shadow_volume::volume::Caps;
use shadow_volume::weld::{weld_exact, weld_within};
use shadow_volume::{
    load, shapes, Adjacency, Caster, Light, Precision, Scheme, TopologyReport, VolumeBuilder,
    VolumeOptions,
};

const USAGE: &str = "usage:
  shadow-volume inspect MESH [--weld exact|DISTANCE] [--json]
  shadow-volume volume [MESH] [--light X,Y,Z,W] [--precision fast|f64|exact]
      [--scheme auto|closed|robust] [--caps auto|none|both] [--out FILE.obj] [--json]
  shadow-volume verify VOLUME.obj [--json]
  shadow-volume validate [MESH ...] [--light X,Y,Z,W]... [--camera EYE:TARGET:FOVY]
      [--size WxH] [--method auto|zpass|zfail] [--precision fast|f64|exact]
      [--scheme auto|closed|robust] [--soft N [--soft-radius R]] [--out DIR] [--json]
  shadow-volume generate DIR";

/// A failure with its exit code.
struct Failure {
    code: u8,
    message: String,
}

impl Failure {
    fn usage(message: impl std::fmt::Display) -> Self {
        Self {
            code: 2,
            message: format!("{message} (see 'shadow-volume help')"),
        }
    }
    fn input(message: impl std::fmt::Display) -> Self {
        Self {
            code: 1,
            message: message.to_string(),
        }
    }
}

impl From<lexopt::Error> for Failure {
    fn from(e: lexopt::Error) -> Self {
        Self::usage(e)
    }
}

fn main() -> ExitCode {
    // A panic is a bug; still, the user gets one line, not a backtrace.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("shadow-volume: internal error: {info}");
    }));
    match std::panic::catch_unwind(run) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(f)) => {
            eprintln!("shadow-volume: {}", f.message);
            ExitCode::from(f.code)
        }
        Err(_) => ExitCode::from(101),
    }
}

fn run() -> Result<(), Failure> {
    let mut parser = lexopt::Parser::from_env();
    let command = match parser.next()? {
        Some(Value(cmd)) => cmd.string()?,
        Some(Long("help") | Short('h')) | None => {
            println!("{USAGE}");
            return Ok(());
        }
        Some(other) => return Err(other.unexpected().into()),
    };
    match command.as_str() {
        "inspect" => inspect(&mut parser),
        "volume" => volume(&mut parser),
        "verify" => verify(&mut parser),
        "validate" => validate(&mut parser),
        "generate" => generate(&mut parser),
        "help" => {
            println!("{USAGE}");
            Ok(())
        }
        other => Err(Failure::usage(format!("unknown command '{other}'"))),
    }
}

enum WeldArg {
    Exact,
    Within(f32),
}

fn parse_weld(s: &str) -> Result<WeldArg, Failure> {
    if s == "exact" {
        return Ok(WeldArg::Exact);
    }
    match s.parse::<f32>() {
        Ok(d) if d.is_finite() && d >= 0.0 => Ok(WeldArg::Within(d)),
        _ => Err(Failure::usage(format!(
            "--weld takes 'exact' or a non-negative distance, not '{s}'"
        ))),
    }
}

fn inspect(parser: &mut lexopt::Parser) -> Result<(), Failure> {
    let mut path: Option<PathBuf> = None;
    let mut weld = WeldArg::Exact;
    let mut as_json = false;
    while let Some(arg) = parser.next()? {
        match arg {
            Long("weld") => weld = parse_weld(&parser.value()?.string()?)?,
            Long("json") => as_json = true,
            Value(v) if path.is_none() => path = Some(v.into()),
            other => return Err(other.unexpected().into()),
        }
    }
    let path = path.ok_or_else(|| Failure::usage("inspect needs a MESH file"))?;
    let scene = load::load_file(&path).map_err(Failure::input)?;
    let mesh = &scene.mesh;
    let w = match weld {
        WeldArg::Exact => weld_exact(mesh.positions()),
        WeldArg::Within(d) => weld_within(mesh.positions(), d).map_err(Failure::usage)?,
    };
    let report = TopologyReport::from_adjacency(&Adjacency::with_weld(mesh, w));
    if as_json {
        let mut obj = Map::new();
        obj.insert("file".into(), json!(path.display().to_string()));
        for (name, value) in report.entries() {
            obj.insert(name.into(), entry_json(value));
        }
        obj.insert("input_vertices".into(), json!(mesh.positions().len()));
        obj.insert("primitives".into(), json!(scene.primitives));
        obj.insert("skipped_primitives".into(), json!(scene.skipped_primitives));
        println!("{}", Value::Object(obj));
    } else {
        println!("{}", path.display());
        for (name, value) in report.entries() {
            println!("  {name:<22} {value}");
        }
        println!("  {:<22} {}", "input_vertices", mesh.positions().len());
        if scene.skipped_primitives > 0 {
            println!(
                "  {:<22} {} (points/lines)",
                "skipped_primitives", scene.skipped_primitives
            );
        }
    }
    Ok(())
}

fn entry_json(value: TopologyValue) -> Value {
    match value {
        TopologyValue::Count(n) => json!(n),
        TopologyValue::Signed(n) => json!(n),
        TopologyValue::Bool(b) => json!(b),
    }
}

/// Writes the project's procedural meshes as OBJ files into `dir`.
fn generate(parser: &mut lexopt::Parser) -> Result<(), Failure> {
    let mut dir: Option<PathBuf> = None;
    while let Some(arg) = parser.next()? {
        match arg {
            Value(v) if dir.is_none() => dir = Some(v.into()),
            other => return Err(other.unexpected().into()),
        }
    }
    let dir = dir.ok_or_else(|| Failure::usage("generate needs a DIR"))?;
    std::fs::create_dir_all(&dir).map_err(|e| Failure::input(format!("{}: {e}", dir.display())))?;
    for (name, mesh) in shapes::catalogue() {
        let file = dir.join(format!("{name}.obj"));
        write_file(&file, &shadow_volume::export::mesh_to_obj(&mesh))?;
        println!("{}", file.display());
    }
    Ok(())
}

fn write_file(path: &Path, text: &str) -> Result<(), Failure> {
    std::fs::write(path, text).map_err(|e| Failure::input(format!("{}: {e}", path.display())))
}

fn parse_light(s: &str) -> Result<Light, Failure> {
    let v: Vec<f32> = s
        .split(',')
        .map(|x| x.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| Failure::usage(format!("--light takes X,Y,Z,W numbers, not '{s}'")))?;
    let [x, y, z, w] = v[..] else {
        return Err(Failure::usage(format!(
            "--light takes four numbers X,Y,Z,W, not '{s}'"
        )));
    };
    Light::from_homogeneous(glam::Vec4::new(x, y, z, w)).map_err(Failure::usage)
}

fn parse_precision(s: &str) -> Result<Precision, Failure> {
    match s {
        "fast" => Ok(Precision::Fast),
        "f64" => Ok(Precision::F64),
        "exact" => Ok(Precision::Exact),
        _ => Err(Failure::usage(format!(
            "--precision takes fast, f64 or exact, not '{s}'"
        ))),
    }
}

fn parse_scheme(s: &str) -> Result<Scheme, Failure> {
    match s {
        "auto" => Ok(Scheme::Auto),
        "closed" => Ok(Scheme::Closed),
        "robust" => Ok(Scheme::Robust),
        _ => Err(Failure::usage(format!(
            "--scheme takes auto, closed or robust, not '{s}'"
        ))),
    }
}

/// Points for the geometric check: a jittered grid over the volume's
/// finite part, grown by half its size, limited so that the check stays
/// within a budget of ray/triangle tests.
fn probe_points(positions: &[[f32; 4]], triangles: usize) -> Vec<glam::Vec3> {
    let finite: Vec<glam::Vec3> = positions
        .iter()
        .filter(|p| p[3] != 0.0)
        .map(|p| glam::Vec3::new(p[0], p[1], p[2]) / p[3])
        .collect();
    let Some(&first) = finite.first() else {
        return vec![glam::Vec3::new(0.1, 0.2, 0.3)];
    };
    let (lo, hi) = finite
        .iter()
        .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    let pad = (hi - lo) * 0.5 + glam::Vec3::splat(1e-3);
    let (lo, hi) = (lo - pad, hi + pad);
    const BUDGET: usize = 4_000_000;
    let n = (BUDGET / (3 * triangles.max(1))).clamp(2, 27);
    let side = (n as f32).cbrt().ceil() as usize;
    let mut pts = Vec::new();
    for i in 0..side {
        for j in 0..side {
            for k in 0..side {
                if pts.len() < n {
                    let t = glam::Vec3::new(
                        (i as f32 + 0.37) / side as f32,
                        (j as f32 + 0.61) / side as f32,
                        (k as f32 + 0.53) / side as f32,
                    );
                    pts.push(lo + (hi - lo) * t);
                }
            }
        }
    }
    pts
}

/// The verifier's verdict as JSON fields.
fn verdict_json(obj: &mut Map<String, Value>, closed: &WatertightReport, winding: &WindingReport) {
    let watertight = closed.is_watertight() && winding.is_consistent();
    obj.insert("watertight".into(), json!(watertight));
    obj.insert("defects".into(), json!(closed.defect_count));
    obj.insert(
        "first_defects".into(),
        json!(closed
            .defects
            .iter()
            .take(10)
            .map(|d| format!("{d:?}"))
            .collect::<Vec<_>>()),
    );
    obj.insert("winding_points".into(), json!(winding.points_checked));
    obj.insert("winding_consistent".into(), json!(winding.is_consistent()));
}

fn print_verdict(closed: &WatertightReport, winding: &WindingReport) {
    println!(
        "  {:<22} {}",
        "watertight",
        closed.is_watertight() && winding.is_consistent()
    );
    println!("  {:<22} {}", "defects", closed.defect_count);
    for d in closed.defects.iter().take(10) {
        println!("    {d:?}");
    }
    println!(
        "  {:<22} {} points, consistent: {}",
        "winding check",
        winding.points_checked,
        winding.is_consistent()
    );
}

fn volume(parser: &mut lexopt::Parser) -> Result<(), Failure> {
    let mut path: Option<PathBuf> = None;
    let mut light: Option<Light> = None;
    let mut options = VolumeOptions::DEFAULT;
    let mut out: Option<PathBuf> = None;
    let mut as_json = false;
    while let Some(arg) = parser.next()? {
        match arg {
            Long("light") => light = Some(parse_light(&parser.value()?.string()?)?),
            Long("precision") => {
                options = options.with_precision(parse_precision(&parser.value()?.string()?)?)
            }
            Long("scheme") => {
                options = options.with_scheme(parse_scheme(&parser.value()?.string()?)?)
            }
            Long("caps") => {
                let caps = match parser.value()?.string()?.as_str() {
                    // Without a camera there is nothing to decide from: a
                    // volume that is right for every view has caps.
                    "auto" | "both" => Caps::Both,
                    "none" => Caps::None,
                    other => {
                        return Err(Failure::usage(format!(
                            "--caps takes auto, none or both, not '{other}'"
                        )))
                    }
                };
                options = options.with_caps(caps);
            }
            Long("out") => out = Some(parser.value()?.into()),
            Long("json") => as_json = true,
            Value(v) if path.is_none() => path = Some(v.into()),
            other => return Err(other.unexpected().into()),
        }
    }
    // Without a mesh: the built-in torus (the same as data/torus.obj) and a
    // point light above it.
    let (path, mesh) = match path {
        Some(p) => {
            let scene = load::load_file(&p).map_err(Failure::input)?;
            (p, scene.mesh)
        }
        None => (
            PathBuf::from("built-in torus"),
            shapes::torus(glam::Vec3::ZERO, 2.0, 0.6, 48, 24),
        ),
    };
    let light = match light {
        Some(l) => l,
        None => Light::point(glam::Vec3::new(1.0, 2.0, 6.0)).map_err(Failure::usage)?,
    };
    let caster = Caster::new(&mesh);
    let mut builder = VolumeBuilder::new();
    let v = builder
        .build_buffers(&caster, light, &options)
        .map_err(Failure::input)?;
    let loops = shadow_volume::silhouette::silhouette_loops(builder.silhouette());
    let closed = check_closed(&v.positions, &v.indices);
    let winding = check_winding(
        &v.positions,
        &v.indices,
        &probe_points(&v.positions, v.stats.triangles),
        3,
    );
    if let Some(out) = &out {
        let tris = v.triangles();
        write_file(
            out,
            &shadow_volume::export::homogeneous_to_obj(&v.positions, &tris),
        )?;
    }
    let s = &v.stats;
    let l = light.homogeneous();
    if as_json {
        let mut obj = Map::new();
        obj.insert("file".into(), json!(path.display().to_string()));
        obj.insert("light".into(), json!([l.x, l.y, l.z, l.w]));
        obj.insert("faces".into(), json!(s.faces));
        obj.insert("faces_lit".into(), json!(s.faces_lit));
        obj.insert("silhouette_edges".into(), json!(s.silhouette_edges));
        obj.insert("silhouette_loops".into(), json!(loops.len()));
        obj.insert("side_quads".into(), json!(s.side_quads));
        obj.insert("side_triangles".into(), json!(s.side_triangles));
        obj.insert("light_cap_triangles".into(), json!(s.light_cap_triangles));
        obj.insert("dark_cap_triangles".into(), json!(s.dark_cap_triangles));
        obj.insert("triangles".into(), json!(s.triangles));
        obj.insert("vertices".into(), json!(s.vertices));
        obj.insert("scheme".into(), json!(s.scheme.name()));
        obj.insert("precision".into(), json!(s.precision.name()));
        obj.insert("exact_fallbacks".into(), json!(s.exact_fallbacks));
        obj.insert("mesh_closed".into(), json!(caster.report().closed));
        verdict_json(&mut obj, &closed, &winding);
        if let Some(out) = &out {
            obj.insert("out".into(), json!(out.display().to_string()));
        }
        println!("{}", Value::Object(obj));
    } else {
        println!(
            "{} lit by ({}, {}, {}, {})",
            path.display(),
            l.x,
            l.y,
            l.z,
            l.w
        );
        let rows: [(&str, String); 13] = [
            ("scheme", s.scheme.name().into()),
            ("precision", s.precision.name().into()),
            ("faces", s.faces.to_string()),
            ("faces_lit", s.faces_lit.to_string()),
            ("silhouette_edges", s.silhouette_edges.to_string()),
            ("silhouette_loops", loops.len().to_string()),
            ("side_quads", s.side_quads.to_string()),
            ("light_cap_triangles", s.light_cap_triangles.to_string()),
            ("dark_cap_triangles", s.dark_cap_triangles.to_string()),
            ("triangles", s.triangles.to_string()),
            ("vertices", s.vertices.to_string()),
            ("exact_fallbacks", s.exact_fallbacks.to_string()),
            ("mesh_closed", caster.report().closed.to_string()),
        ];
        for (k, val) in rows {
            println!("  {k:<22} {val}");
        }
        print_verdict(&closed, &winding);
        if let Some(out) = &out {
            println!("  {:<22} {}", "written", out.display());
        }
    }
    Ok(())
}

/// Re-verifies a volume from its OBJ file alone.
fn verify(parser: &mut lexopt::Parser) -> Result<(), Failure> {
    let mut path: Option<PathBuf> = None;
    let mut as_json = false;
    while let Some(arg) = parser.next()? {
        match arg {
            Long("json") => as_json = true,
            Value(v) if path.is_none() => path = Some(v.into()),
            other => return Err(other.unexpected().into()),
        }
    }
    let path = path.ok_or_else(|| Failure::usage("verify needs a VOLUME.obj file"))?;
    let text = std::fs::read_to_string(&path)
        .map_err(|e| Failure::input(format!("{}: {e}", path.display())))?;
    let (positions, indices) = shadow_volume::export::read_homogeneous_obj(&text)
        .map_err(|e| Failure::input(format!("{}: {e}", path.display())))?;
    let closed = check_closed(&positions, &indices);
    let winding = check_winding(
        &positions,
        &indices,
        &probe_points(&positions, indices.len() / 3),
        3,
    );
    if as_json {
        let mut obj = Map::new();
        obj.insert("file".into(), json!(path.display().to_string()));
        obj.insert("vertices".into(), json!(positions.len()));
        obj.insert("triangles".into(), json!(indices.len() / 3));
        verdict_json(&mut obj, &closed, &winding);
        println!("{}", Value::Object(obj));
    } else {
        println!("{}", path.display());
        println!("  {:<22} {}", "vertices", positions.len());
        println!("  {:<22} {}", "triangles", indices.len() / 3);
        print_verdict(&closed, &winding);
    }
    if closed.is_watertight() && winding.is_consistent() {
        Ok(())
    } else {
        Err(Failure::input(format!(
            "{}: not watertight ({} defects)",
            path.display(),
            closed.defect_count
        )))
    }
}

fn parse_vec3(s: &str, what: &str) -> Result<glam::Vec3, Failure> {
    let v: Vec<f32> = s
        .split(',')
        .map(|x| x.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| Failure::usage(format!("{what} takes X,Y,Z numbers, not '{s}'")))?;
    match v[..] {
        [x, y, z] if x.is_finite() && y.is_finite() && z.is_finite() => {
            Ok(glam::Vec3::new(x, y, z))
        }
        _ => Err(Failure::usage(format!(
            "{what} takes three finite numbers X,Y,Z, not '{s}'"
        ))),
    }
}

/// Renders a scene on the GPU and checks every pixel's stencil count
/// against the CPU ground truth.
fn validate(parser: &mut lexopt::Parser) -> Result<(), Failure> {
    use shadow_volume::select::Method;
    use shadow_volume::validate::{default_scene, scene_for_mesh, ValidateOptions};
    let mut meshes: Vec<PathBuf> = Vec::new();
    let mut lights: Vec<Light> = Vec::new();
    let mut camera: Option<(glam::Vec3, glam::Vec3, f32)> = None;
    let mut size: Option<(u32, u32)> = None;
    let mut options = ValidateOptions::DEFAULT;
    let mut out = PathBuf::from("out");
    let mut as_json = false;
    let mut soft: Option<usize> = None;
    let mut soft_radius = 0.4f32;
    while let Some(arg) = parser.next()? {
        match arg {
            Long("light") => lights.push(parse_light(&parser.value()?.string()?)?),
            Long("camera") => {
                let v = parser.value()?.string()?;
                let parts: Vec<&str> = v.split(':').collect();
                let [eye, target, fov] = parts[..] else {
                    return Err(Failure::usage(format!(
                        "--camera takes EYE:TARGET:FOVY, not '{v}'"
                    )));
                };
                let fov: f32 = fov
                    .parse()
                    .ok()
                    .filter(|f: &f32| *f > 0.0 && *f < 180.0)
                    .ok_or_else(|| {
                        Failure::usage(format!("--camera FOVY is degrees in (0, 180), not '{fov}'"))
                    })?;
                camera = Some((
                    parse_vec3(eye, "--camera EYE")?,
                    parse_vec3(target, "--camera TARGET")?,
                    fov.to_radians(),
                ));
            }
            Long("size") => {
                let v = parser.value()?.string()?;
                let parsed = v
                    .split_once(['x', 'X'])
                    .and_then(|(w, h)| Some((w.parse::<u32>().ok()?, h.parse::<u32>().ok()?)))
                    .filter(|&(w, h)| (1..=8192).contains(&w) && (1..=8192).contains(&h));
                size = Some(parsed.ok_or_else(|| {
                    Failure::usage(format!("--size takes WxH (1..8192), not '{v}'"))
                })?);
            }
            Long("method") => {
                options.method = match parser.value()?.string()?.as_str() {
                    "auto" => None,
                    "zpass" => Some(Method::ZPass),
                    "zfail" => Some(Method::ZFail),
                    other => {
                        return Err(Failure::usage(format!(
                            "--method takes auto, zpass or zfail, not '{other}'"
                        )))
                    }
                }
            }
            Long("precision") => options.precision = parse_precision(&parser.value()?.string()?)?,
            Long("scheme") => options.scheme = parse_scheme(&parser.value()?.string()?)?,
            Long("soft") => {
                let v = parser.value()?.string()?;
                soft = Some(
                    v.parse::<usize>()
                        .ok()
                        .filter(|n| (1..=4096).contains(n))
                        .ok_or_else(|| {
                            Failure::usage(format!(
                                "--soft takes a sample count 1..4096, not '{v}'"
                            ))
                        })?,
                );
            }
            Long("soft-radius") => {
                let v = parser.value()?.string()?;
                soft_radius = v
                    .parse::<f32>()
                    .ok()
                    .filter(|r| r.is_finite() && *r >= 0.0)
                    .ok_or_else(|| {
                        Failure::usage(format!("--soft-radius takes a distance >= 0, not '{v}'"))
                    })?;
            }
            Long("shadow-map") => {
                let v = parser.value()?.string()?;
                options.shadow_map = Some(
                    v.parse::<u32>()
                        .ok()
                        .filter(|n| (64..=8192).contains(n))
                        .ok_or_else(|| {
                            Failure::usage(format!(
                                "--shadow-map takes a map size 64..8192, not '{v}'"
                            ))
                        })?,
                );
            }
            Long("out") => out = parser.value()?.into(),
            Long("json") => as_json = true,
            Value(v) => meshes.push(v.into()),
            other => return Err(other.unexpected().into()),
        }
    }
    let mut scene = if meshes.is_empty() {
        default_scene()
    } else {
        let mut merged = shadow_volume::Mesh::default();
        for (i, p) in meshes.iter().enumerate() {
            if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
                eprint!("\rloading {}/{}: {}", i + 1, meshes.len(), p.display());
            }
            let scene = load::load_file(p).map_err(Failure::input)?;
            merged.append(&scene.mesh).map_err(Failure::input)?;
        }
        let name = meshes
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(" + ");
        scene_for_mesh(merged, &name)
    };
    if !lights.is_empty() {
        scene.lights = lights;
    }
    if let Some((eye, target, fov)) = camera {
        scene.eye = eye;
        scene.target = target;
        scene.fov_y = fov;
    }
    if let Some((w, h)) = size {
        scene.width = w;
        scene.height = h;
    }
    let renderer = shadow_volume::render::Renderer::new().map_err(Failure::input)?;
    if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        eprintln!(
            "\rvalidating {}x{} with {} light(s) on {}",
            scene.width,
            scene.height,
            scene.lights.len(),
            renderer.adapter().name
        );
    }
    let report =
        shadow_volume::validate::validate(&renderer, &scene, &options).map_err(Failure::input)?;
    let mut written = report.write_images(&out).map_err(Failure::input)?;
    let soft = match soft {
        Some(n) => {
            if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
                eprintln!("soft shadows: {n} light samples over a sphere of radius {soft_radius}");
            }
            let s =
                shadow_volume::validate::validate_soft(&renderer, &scene, &options, n, soft_radius)
                    .map_err(Failure::input)?;
            written.extend(s.write_images(&out).map_err(Failure::input)?);
            Some(s)
        }
        None => None,
    };
    let soft_json = soft.as_ref().map(|s| {
        json!({
            "samples": s.samples,
            "radius": s.radius,
            "pixels": s.pixels,
            "penumbra_pixels": s.penumbra_pixels,
            "mean_error": s.mean_error,
            "max_error": s.max_error,
            "mean_error_outside_band": s.mean_error_outside_band,
            "max_error_outside_band": s.max_error_outside_band,
        })
    });
    if as_json {
        let a = &report.adapter;
        let lights: Vec<Value> = report
            .lights
            .iter()
            .map(|l| {
                json!({
                    "light": [l.light.x, l.light.y, l.light.z, l.light.w],
                    "method": l.method,
                    "pixels": l.pixels,
                    "shadowed_pixels": l.shadowed_pixels,
                    "count_mismatches": l.count_mismatches,
                    "shadow_mismatches": l.shadow_mismatches,
                    "boundary_pixels": l.boundary_pixels,
                    "count_mismatches_outside_band": l.count_mismatches_outside_band,
                    "shadow_mismatches_outside_band": l.shadow_mismatches_outside_band,
                    "casters": l.casters.iter().map(|c| json!({
                        "name": c.name,
                        "method": c.method.name(),
                        "triangles": c.triangles,
                        "triangles_saved": c.triangles_saved,
                    })).collect::<Vec<_>>(),
                })
            })
            .collect();
        let v = json!({
            "adapter": a.to_string(),
            "adapter_name": a.name,
            "backend": a.backend,
            "unclipped_depth": a.unclipped_depth,
            "width": report.width,
            "height": report.height,
            "lights": lights,
            "images": written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        });
        let mut v = v;
        if let (Some(obj), Some(p)) = (v.as_object_mut(), report.shadow_map) {
            let per_light: Vec<Value> = report
                .lights
                .iter()
                .map(|l| {
                    json!({
                        "light": [l.light.x, l.light.y, l.light.z, l.light.w],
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
        if let (Some(obj), Some(sj)) = (v.as_object_mut(), soft_json) {
            obj.insert("soft".into(), sj);
        }
        println!("{v}");
    } else {
        println!("adapter: {}", report.adapter);
        println!("image: {}x{}", report.width, report.height);
        println!(
            "  {:<28} {:>8} {:>9} {:>10} {:>10} {:>9} {:>10}",
            "light", "method", "shadowed", "count_mis", "shadow_mis", "boundary", "outside"
        );
        for l in &report.lights {
            let name = format!(
                "({}, {}, {}, {})",
                l.light.x, l.light.y, l.light.z, l.light.w
            );
            println!(
                "  {:<28} {:>8} {:>9} {:>10} {:>10} {:>9} {:>4}/{:<5}",
                name,
                l.method,
                l.shadowed_pixels,
                l.count_mismatches,
                l.shadow_mismatches,
                l.boundary_pixels,
                l.count_mismatches_outside_band,
                l.shadow_mismatches_outside_band
            );
            for c in &l.casters {
                println!(
                    "      {:<24} {:>6} {:>8} triangles, {} saved",
                    c.name,
                    c.method.name(),
                    c.triangles,
                    c.triangles_saved
                );
            }
        }
        println!("  (outside = count/shadow mismatches outside the boundary band)");
        if let Some(p) = report.shadow_map {
            println!(
                "shadow map {0}x{0} (bias constant {1}, slope scale {2}, clamp {3}):",
                p.size, p.constant, p.slope_scale, p.clamp
            );
            for l in &report.lights {
                println!(
                    "  ({}, {}, {}, {}): shadowed {}, shadow-map mismatches {} ({} outside the band)",
                    l.light.x,
                    l.light.y,
                    l.light.z,
                    l.light.w,
                    l.shadowed_pixels,
                    l.shadow_map_mismatches.unwrap_or(0),
                    l.shadow_map_mismatches_outside_band.unwrap_or(0)
                );
            }
        }
        if let Some(s) = &soft {
            println!(
                "soft shadows: {} samples, radius {}: {} penumbra pixels, lit-fraction error mean {:.5} max {:.3} (outside the band: mean {:.5}, max {:.3})",
                s.samples,
                s.radius,
                s.penumbra_pixels,
                s.mean_error,
                s.max_error,
                s.mean_error_outside_band,
                s.max_error_outside_band
            );
        }
        for p in &written {
            println!("  wrote {}", p.display());
        }
    }
    Ok(())
}
