//! `inspect MESH`: loads a mesh, welds its vertices (exactly or within a
//! distance) and prints its topology report (closedness, boundaries,
//! non-manifold edges and vertices, components, Euler characteristic).

use std::path::PathBuf;

use lexopt::prelude::*;
use serde_json::{json, Map, Value};
use shadow_volume::mesh::{weld_exact, weld_within, Orientation, TopologyValue};
use shadow_volume::{Adjacency, TopologyReport};

use crate::args::{parse_weld, path_json, value, WeldArg};
use crate::Failure;

pub(crate) fn inspect(parser: &mut lexopt::Parser) -> Result<(), Failure> {
    let mut path: Option<PathBuf> = None;
    let mut weld = WeldArg::Exact;
    let mut as_json = false;
    while let Some(arg) = parser.next()? {
        match arg {
            Long("weld") => weld = parse_weld(&value(parser)?)?,
            Long("json") => as_json = true,
            Value(v) if path.is_none() => path = Some(v.into()),
            other => return Err(other.unexpected().into()),
        }
    }
    let path = path.ok_or_else(|| Failure::usage("inspect needs a MESH file"))?;
    let scene = crate::args::load_mesh(&path, crate::budget::INSPECT, 0)?;
    let mesh = &scene.mesh;
    let w = match weld {
        WeldArg::Exact => weld_exact(mesh.positions()),
        WeldArg::Within(d) => weld_within(mesh.positions(), d).map_err(Failure::usage)?,
    };
    let adjacency = Adjacency::with_weld(mesh, w);
    let report = TopologyReport::from_adjacency(&adjacency);
    // no faces at all is no mesh; faces a weld collapses are reported
    if report.faces == 0 {
        crate::args::require_casting(&path, mesh, &report)?;
    }
    // which components face in (or have no certain volume), by first face
    let listed = |o: Orientation| -> Vec<Value> {
        TopologyReport::components(&adjacency)
            .iter()
            .filter(|c| c.orientation == o)
            .take(100)
            .map(|c| json!({"first_face": c.first_face, "faces": c.faces}))
            .collect()
    };
    let (inverted, flat) = if report.inverted_components + report.flat_components > 0 {
        (listed(Orientation::Inward), listed(Orientation::Flat))
    } else {
        (Vec::new(), Vec::new())
    };
    if as_json {
        let mut obj = Map::new();
        obj.insert("file".into(), path_json(&path));
        for (name, value) in report.entries() {
            obj.insert(name.into(), entry_json(value));
        }
        obj.insert("input_vertices".into(), json!(mesh.positions().len()));
        obj.insert("primitives".into(), json!(scene.primitives));
        obj.insert("skipped_primitives".into(), json!(scene.skipped_primitives));
        obj.insert("inverted".into(), json!(inverted));
        obj.insert("flat".into(), json!(flat));
        println!("{}", Value::Object(obj));
    } else {
        println!("{}", path.display());
        for (name, value) in report.entries() {
            println!("  {name:<22} {value}");
        }
        println!("  {:<22} {}", "input_vertices", mesh.positions().len());
        for (what, list) in [("inverted", &inverted), ("flat", &flat)] {
            for c in list {
                println!(
                    "  {what} component: first face {}, {} faces",
                    c["first_face"], c["faces"]
                );
            }
        }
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
