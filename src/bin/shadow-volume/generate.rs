//! `generate DIR`: writes the project's procedural meshes (the shapes
//! catalogue) as OBJ files into `DIR`, one path a line on stdout.

use std::path::PathBuf;

use lexopt::prelude::*;
use shadow_volume::mesh::shapes;

use crate::args::{file_failure, write_file};
use crate::Failure;

pub(crate) fn generate(parser: &mut lexopt::Parser) -> Result<(), Failure> {
    let mut dir: Option<PathBuf> = None;
    while let Some(arg) = parser.next()? {
        match arg {
            Value(v) if dir.is_none() => dir = Some(v.into()),
            other => return Err(other.unexpected().into()),
        }
    }
    let dir = dir.ok_or_else(|| Failure::usage("generate needs a DIR"))?;
    std::fs::create_dir_all(&dir).map_err(|e| file_failure(&dir, e))?;
    for (name, mesh) in shapes::catalogue() {
        let file = dir.join(format!("{name}.obj"));
        write_file(&file, &shadow_volume::io::export::mesh_to_obj(&mesh))?;
        println!("{}", file.display());
    }
    Ok(())
}
