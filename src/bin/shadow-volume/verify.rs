//! `verify VOLUME.obj`: re-verifies a shadow volume from its OBJ file alone
//! (as `volume --out` writes it): closedness and winding; exit code 1 when
//! it is not watertight.

use std::path::PathBuf;

use lexopt::prelude::*;
use serde_json::{json, Map, Value};

use crate::args::{check_volume, file_failure, path_json, print_verdict, verdict_json};
use crate::Failure;

pub(crate) fn verify(parser: &mut lexopt::Parser) -> Result<(), Failure> {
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
    // Only a regular file, of at most the loaders' default size limit: a
    // FIFO or /dev/zero is refused before it is read.
    let max = shadow_volume::io::load::LoadLimits::default().max_file_bytes;
    let bytes = shadow_volume::io::load::read_regular_file(&path, max).map_err(Failure::input)?;
    let text = String::from_utf8(bytes).map_err(|e| {
        file_failure(
            &path,
            format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })?;
    let (positions, indices) = shadow_volume::io::export::read_homogeneous_obj(&text)
        .map_err(|e| file_failure(&path, e))?;
    let (closed, winding) = check_volume(&positions, &indices, indices.len() / 3);
    if as_json {
        let mut obj = Map::new();
        obj.insert("file".into(), path_json(&path));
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
