//! What several commands share: parsing of option values (`--weld`,
//! `--light`, `--precision`, `--scheme`, vectors, checked numbers, one of a
//! few names), file writing, and the watertightness verdict that `volume`
//! and `verify` both compute and print.

use std::fmt::Display;
use std::path::Path;
use std::str::FromStr;

use glam::{DVec3, Vec3, Vec4};
use lexopt::ValueExt;
use serde_json::{json, Map, Value};
use shadow_volume::repair::{repair, RepairError, RepairOptions, RepairReport};
use shadow_volume::watertight::{
    check_closed, check_winding, Defect, WatertightReport, WindingReport,
};
use shadow_volume::{Light, Mesh, ParseNameError, Precision, Scheme, TopologyReport};

use crate::budget::{self, Work};
use crate::Failure;

/// The next option's value as a string.
pub(crate) fn value(parser: &mut lexopt::Parser) -> Result<String, Failure> {
    Ok(parser.value()?.string()?)
}

/// Whether stderr is a terminal, where progress lines go.
pub(crate) fn on_terminal() -> bool {
    std::io::IsTerminal::is_terminal(&std::io::stderr())
}

/// `s` as the value of `flag`, one of the `choices` by name; the error
/// lists the names ("FLAG takes a, b or c, not 'S'").
pub(crate) fn one_of<T: Copy>(s: &str, flag: &str, choices: &[(&str, T)]) -> Result<T, Failure> {
    if let Some(&(_, v)) = choices.iter().find(|(name, _)| *name == s) {
        return Ok(v);
    }
    let names: Vec<&str> = choices.iter().map(|(name, _)| *name).collect();
    Err(Failure::usage(format!(
        "{flag} takes {}, not '{s}'",
        or_list(&names)
    )))
}

/// `s` as one of an option's names (`FromStr` of the library's options);
/// the usage error says which names `flag` takes, as [`one_of`].
pub(crate) fn named<T: FromStr<Err = ParseNameError>>(s: &str, flag: &str) -> Result<T, Failure> {
    s.parse::<T>()
        .map_err(|e| Failure::usage(format!("{flag} takes {}, not '{s}'", or_list(e.names()))))
}

/// "a, b or c".
fn or_list(names: &[&str]) -> String {
    match names.split_last() {
        Some((last, [])) => last.to_string(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// `s` parsed as a `T` that passes `valid`; otherwise the usage error
/// "WHAT, not 'S'".
pub(crate) fn checked<T: FromStr>(
    s: &str,
    valid: impl Fn(&T) -> bool,
    what: &str,
) -> Result<T, Failure> {
    s.parse::<T>()
        .ok()
        .filter(valid)
        .ok_or_else(|| Failure::usage(format!("{what}, not '{s}'")))
}

/// How `inspect` welds vertices.
pub(crate) enum WeldArg {
    Exact,
    Within(f32),
}

pub(crate) fn parse_weld(s: &str) -> Result<WeldArg, Failure> {
    if s == "exact" {
        return Ok(WeldArg::Exact);
    }
    checked(
        s,
        |d: &f32| d.is_finite() && *d >= 0.0,
        "--weld takes 'exact' or a non-negative distance",
    )
    .map(WeldArg::Within)
}

/// `--weld DISTANCE` of `--repair`: a finite distance ≥ 0.
pub(crate) fn parse_weld_distance(s: &str) -> Result<f32, Failure> {
    checked(
        s,
        |d: &f32| d.is_finite() && *d >= 0.0,
        "--weld takes a non-negative distance",
    )
}

/// Comma-separated numbers.
fn numbers(s: &str) -> Result<Vec<f32>, std::num::ParseFloatError> {
    s.split(',').map(|x| x.trim().parse::<f32>()).collect()
}

pub(crate) fn parse_light(s: &str) -> Result<Light, Failure> {
    let v = numbers(s)
        .map_err(|_| Failure::usage(format!("--light takes X,Y,Z,W numbers, not '{s}'")))?;
    let [x, y, z, w] = v[..] else {
        return Err(Failure::usage(format!(
            "--light takes four numbers X,Y,Z,W, not '{s}'"
        )));
    };
    Light::from_homogeneous(Vec4::new(x, y, z, w)).map_err(Failure::usage)
}

/// `X,Y,Z:DX,DY,DZ:ANGLE_DEG[:RANGE]`: a spot light at X,Y,Z pointing
/// along DX,DY,DZ, lighting within ANGLE_DEG degrees of its axis (a
/// half-angle in (0, 90]) and, with RANGE, only that far.
pub(crate) fn parse_spot(s: &str) -> Result<Light, Failure> {
    let parts: Vec<&str> = s.split(':').collect();
    let (at, dir, angle, range) = match parts[..] {
        [at, dir, angle] => (at, dir, angle, None),
        [at, dir, angle, range] => (at, dir, angle, Some(range)),
        _ => {
            return Err(Failure::usage(format!(
                "--spot takes X,Y,Z:DX,DY,DZ:ANGLE_DEG[:RANGE], not '{s}'"
            )))
        }
    };
    let (at, dir) = (
        parse_vec3(at, "--spot X,Y,Z")?,
        parse_vec3(dir, "--spot DX,DY,DZ")?,
    );
    let angle: f32 = checked(
        angle.trim(),
        |a: &f32| *a > 0.0 && *a <= 90.0,
        "--spot ANGLE_DEG is degrees in (0, 90]",
    )?;
    let light = Light::spot(at, dir, angle.to_radians())
        .map_err(|e| Failure::usage(format!("--spot: {e}")))?;
    match range {
        None => Ok(light),
        Some(r) => {
            let r: f32 = checked(
                r.trim(),
                |r: &f32| *r > 0.0,
                "--spot RANGE is a distance > 0",
            )?;
            light
                .with_range(r)
                .map_err(|e| Failure::usage(format!("--spot: {e}")))
        }
    }
}

/// Three finite numbers X,Y,Z; `what` names the value in errors.
pub(crate) fn parse_vec3(s: &str, what: &str) -> Result<Vec3, Failure> {
    let v =
        numbers(s).map_err(|_| Failure::usage(format!("{what} takes X,Y,Z numbers, not '{s}'")))?;
    match v[..] {
        [x, y, z] if x.is_finite() && y.is_finite() && z.is_finite() => Ok(Vec3::new(x, y, z)),
        _ => Err(Failure::usage(format!(
            "{what} takes three finite numbers X,Y,Z, not '{s}'"
        ))),
    }
}

pub(crate) fn parse_precision(s: &str) -> Result<Precision, Failure> {
    named(s, "--precision")
}

pub(crate) fn parse_scheme(s: &str) -> Result<Scheme, Failure> {
    named(s, "--scheme")
}

pub(crate) fn parse_cull(s: &str) -> Result<shadow_volume::Cull, Failure> {
    named(s, "--cull")
}

/// An I/O or parse error about a file: "PATH: ERROR", exit code 1.
pub(crate) fn file_failure(path: &Path, e: impl Display) -> Failure {
    Failure::input(format!("{}: {e}", path.display()))
}

/// Loads a mesh file for `work`, `loaded` triangles being loaded for it
/// already: at most as many triangles as the memory left pays for
/// (`budget`). The error names the file once (the I/O errors of the
/// loader already start with it).
pub(crate) fn load_mesh(
    path: &Path,
    work: Work,
    loaded: usize,
) -> Result<shadow_volume::io::load::LoadedScene, Failure> {
    use shadow_volume::io::load::{load_file_with, LoadError};
    let left = budget::memory_left();
    let limits = budget::limits_for(work, left, loaded);
    load_file_with(path, &limits).map_err(|e| {
        if let Some(refused) = budget::refusal(path, &e, work, left, &limits) {
            return refused;
        }
        match e {
            LoadError::Io { .. } | LoadError::NotAFile { .. } | LoadError::FileTooLarge { .. } => {
                Failure::input(e)
            }
            other => file_failure(path, other),
        }
    })
}

/// Refuses to write `out` when it is the input file itself (the same
/// path after resolving links, or the same file by device and inode).
pub(crate) fn refuse_overwriting(input: &Path, out: &Path) -> Result<(), Failure> {
    let same = match (std::fs::canonicalize(input), std::fs::canonicalize(out)) {
        (Ok(a), Ok(b)) => a == b || same_inode(&a, &b),
        _ => false,
    };
    if same {
        return Err(Failure::usage(format!(
            "--out {} is the input file: refusing to overwrite it",
            out.display()
        )));
    }
    Ok(())
}

#[cfg(unix)]
fn same_inode(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_inode(_: &Path, _: &Path) -> bool {
    false
}

/// An input mesh must have a triangle that casts (not degenerate, not a
/// duplicate): an empty OBJ, a README, a glTF renamed `.obj` load as no
/// triangles, and nothing about them is "watertight".
pub(crate) fn require_triangles(path: &Path, mesh: &Mesh) -> Result<(), Failure> {
    require_casting(path, mesh, &TopologyReport::of(mesh))
}

/// [`require_triangles`] with the mesh's report already at hand.
pub(crate) fn require_casting(path: &Path, mesh: &Mesh, r: &TopologyReport) -> Result<(), Failure> {
    if r.faces > r.degenerate_faces + r.duplicate_faces {
        return Ok(());
    }
    Err(file_failure(
        path,
        format!(
            "no triangles to cast a shadow ({} vertices, {} faces, {} degenerate): \
             not a mesh, or not in the format its extension names",
            mesh.positions().len(),
            r.faces,
            r.degenerate_faces
        ),
    ))
}

/// `--repair`: the repaired mesh and its report as JSON (every change per
/// kind, then the result's closedness).
pub(crate) fn repair_mesh(path: &Path, mesh: &Mesh, weld: f32) -> Result<(Mesh, Value), Failure> {
    let options = RepairOptions::DEFAULT.with_weld_distance(weld);
    let (fixed, report) = repair(mesh, &options).map_err(|e| match e {
        RepairError::NothingLeft { .. } => file_failure(path, e),
        other => Failure::usage(other),
    })?;
    Ok((fixed, repair_json(&report)))
}

/// A [`RepairReport`] as one JSON object.
pub(crate) fn repair_json(report: &RepairReport) -> Value {
    let mut obj = Map::new();
    for (name, n) in report.entries() {
        obj.insert(name.into(), json!(n));
    }
    obj.insert("closed".into(), json!(report.topology.closed));
    obj.insert(
        "closed_outward".into(),
        json!(report.topology.closed_outward()),
    );
    Value::Object(obj)
}

pub(crate) fn write_file(path: &Path, text: &str) -> Result<(), Failure> {
    shadow_volume::io::replace_file(path, |w| w.write_all(text.as_bytes()))
        .map_err(|e| file_failure(path, e))
}

/// A path as a JSON string.
pub(crate) fn path_json(path: &Path) -> Value {
    json!(path.display().to_string())
}

/// A homogeneous light position as a JSON array `[x, y, z, w]`.
pub(crate) fn vec4_json(v: Vec4) -> Value {
    json!([v.x, v.y, v.z, v.w])
}

/// A homogeneous light position as text: `(x, y, z, w)`.
pub(crate) fn vec4_text(v: Vec4) -> String {
    format!("({}, {}, {}, {})", v.x, v.y, v.z, v.w)
}

/// Points for the geometric check: a jittered grid over the volume's
/// finite part, grown by half its size, limited so that the check stays
/// within a budget of ray/triangle tests. The box is computed in `f64` and
/// clamped to the finite `f32` range, so coordinates near `f32::MAX` never
/// turn a probe into an infinity (which no ray could decide).
fn probe_points(positions: &[[f32; 4]], triangles: usize) -> Vec<Vec3> {
    let finite: Vec<DVec3> = positions
        .iter()
        .filter(|p| p[3] != 0.0)
        .map(|p| DVec3::new(p[0].into(), p[1].into(), p[2].into()) / f64::from(p[3]))
        .collect();
    let Some(&first) = finite.first() else {
        return vec![Vec3::new(0.1, 0.2, 0.3)];
    };
    let (lo, hi) = finite
        .iter()
        .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    let pad = (hi - lo) * 0.5 + DVec3::splat(1e-3);
    let max = DVec3::splat(f64::from(f32::MAX));
    let (lo, hi) = ((lo - pad).clamp(-max, max), (hi + pad).clamp(-max, max));
    const BUDGET: usize = 4_000_000;
    let n = (BUDGET / (3 * triangles.max(1))).clamp(2, 27);
    let side = (n as f64).cbrt().ceil() as usize;
    let mut pts = Vec::new();
    for i in 0..side {
        for j in 0..side {
            for k in 0..side {
                if pts.len() < n {
                    let t = DVec3::new(
                        (i as f64 + 0.37) / side as f64,
                        (j as f64 + 0.61) / side as f64,
                        (k as f64 + 0.53) / side as f64,
                    );
                    // lo + (hi − lo)·t, finite in f64, inside the f32 range
                    pts.push((lo + (hi - lo) * t).clamp(-max, max).as_vec3());
                }
            }
        }
    }
    pts
}

/// The verifier on a volume's buffers: the closedness check and the
/// winding check at [`probe_points`] sized for `triangles`.
pub(crate) fn check_volume(
    positions: &[[f32; 4]],
    indices: &[u32],
    triangles: usize,
) -> (WatertightReport, WindingReport) {
    let closed = check_closed(positions, indices);
    let winding = check_winding(positions, indices, &probe_points(positions, triangles), 3);
    (closed, winding)
}

/// The verifier's verdict as JSON fields.
pub(crate) fn verdict_json(
    obj: &mut Map<String, Value>,
    closed: &WatertightReport,
    winding: &WindingReport,
) {
    let watertight = closed.is_watertight() && winding.is_consistent();
    obj.insert("watertight".into(), json!(watertight));
    obj.insert("defects".into(), json!(closed.defect_count));
    obj.insert(
        "first_defects".into(),
        json!(closed
            .defects
            .iter()
            .take(10)
            .map(defect_json)
            .collect::<Vec<_>>()),
    );
    obj.insert("winding_points".into(), json!(winding.points_checked));
    obj.insert("winding_consistent".into(), json!(winding.is_consistent()));
}

/// One defect as a JSON object: its `kind` and the indices it carries.
fn defect_json(d: &Defect) -> Value {
    match *d {
        Defect::IndexOutOfRange { triangle, index } => {
            json!({"kind": "index_out_of_range", "triangle": triangle, "index": index})
        }
        Defect::InvalidVertex { vertex } => json!({"kind": "invalid_vertex", "vertex": vertex}),
        Defect::DegenerateTriangle { triangle } => {
            json!({"kind": "degenerate_triangle", "triangle": triangle})
        }
        Defect::UnmatchedEdge {
            from,
            to,
            forward,
            backward,
            triangle,
        } => json!({"kind": "unmatched_edge", "from": from, "to": to, "forward": forward,
                    "backward": backward, "triangle": triangle}),
        Defect::UnmatchedEdgeByPosition {
            from,
            to,
            forward,
            backward,
            triangle,
        } => json!({"kind": "unmatched_edge_by_position", "from": from, "to": to,
                    "forward": forward, "backward": backward, "triangle": triangle}),
        Defect::TJunction { from, to, vertex } => {
            json!({"kind": "t_junction", "from": from, "to": to, "vertex": vertex})
        }
        _ => json!({"kind": "other", "description": format!("{d:?}")}),
    }
}

/// The verifier's verdict as indented `name value` lines.
pub(crate) fn print_verdict(closed: &WatertightReport, winding: &WindingReport) {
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
