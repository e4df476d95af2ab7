//! `repair MESH --out FIXED.obj [--weld D] [--json]`: repairs a mesh
//! (weld, degenerate and duplicate faces, orientation, holes, outward; see
//! `shadow_volume::repair`), writes it as OBJ and reports every change per
//! kind and the result's topology.

use std::path::PathBuf;

use lexopt::prelude::*;
use serde_json::{json, Map, Value};

use crate::args::{
    parse_weld_distance, path_json, refuse_overwriting, repair_mesh, require_triangles, value,
    write_file,
};
use crate::Failure;

pub(crate) fn repair(parser: &mut lexopt::Parser) -> Result<(), Failure> {
    let mut path: Option<PathBuf> = None;
    let mut out: Option<PathBuf> = None;
    let mut weld = 0.0;
    let mut as_json = false;
    while let Some(arg) = parser.next()? {
        match arg {
            Long("out") => out = Some(parser.value()?.into()),
            Long("weld") => weld = parse_weld_distance(&value(parser)?)?,
            Long("json") => as_json = true,
            Value(v) if path.is_none() => path = Some(v.into()),
            other => return Err(other.unexpected().into()),
        }
    }
    let path = path.ok_or_else(|| Failure::usage("repair needs a MESH file"))?;
    let out = out.ok_or_else(|| Failure::usage("repair needs --out FIXED.obj"))?;
    refuse_overwriting(&path, &out)?;
    let scene = crate::args::load_mesh(&path, crate::budget::REPAIR, 0)?;
    require_triangles(&path, &scene.mesh)?;
    let (fixed, report) = repair_mesh(&path, &scene.mesh, weld)?;
    write_file(&out, &shadow_volume::io::export::mesh_to_obj(&fixed))?;
    if as_json {
        let mut obj = Map::new();
        obj.insert("file".into(), path_json(&path));
        obj.insert("out".into(), path_json(&out));
        obj.insert("input_faces".into(), json!(scene.mesh.triangles().len()));
        obj.insert("faces".into(), json!(fixed.triangles().len()));
        obj.insert("vertices".into(), json!(fixed.positions().len()));
        obj.insert("repair".into(), report);
        println!("{}", Value::Object(obj));
    } else {
        println!("{} -> {}", path.display(), out.display());
        if let Some(r) = report.as_object() {
            for (k, v) in r {
                println!("  {k:<26} {v}");
            }
        }
    }
    Ok(())
}
