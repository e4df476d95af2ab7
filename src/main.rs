//! The `shadow-volume` command-line tool.
//!
//! ```text
//! shadow-volume inspect MESH [--weld exact|DISTANCE] [--json]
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
use shadow_volume::weld::{weld_exact, weld_within};
use shadow_volume::{load, shapes, Adjacency, TopologyReport};

const USAGE: &str = "usage:
  shadow-volume inspect MESH [--weld exact|DISTANCE] [--json]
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
            message: format!("{message}\n{USAGE}"),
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
    let scene = load::load_file(&path).map_err(|e| Failure::input(e))?;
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
    std::fs::create_dir_all(&dir)
        .map_err(|e| Failure::input(format!("{}: {e}", dir.display())))?;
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
