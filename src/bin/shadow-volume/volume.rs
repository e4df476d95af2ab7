//! `volume [MESH]`: builds the stencil shadow volume of a mesh (by default
//! the built-in torus) for one light, verifies it (closedness and winding),
//! prints its statistics and optionally writes it as a homogeneous OBJ;
//! with `--gpu-mesh`, also builds the static edge-quad mesh a vertex shader
//! extrudes (`volume::edge_mesh`), checks its emulated extrusion for the
//! light, reports its sizes and writes it to `--out` instead.

use std::path::{Path, PathBuf};

use lexopt::prelude::*;
use serde_json::{json, Map, Value};
use shadow_volume::mesh::shapes;
use shadow_volume::volume::edge_mesh::{emulate, EdgeMesh};
use shadow_volume::volume::Caps;
use shadow_volume::watertight::{WatertightReport, WindingReport};
use shadow_volume::{Caster, Light, Scheme, TopologyReport, VolumeBuilder, VolumeOptions};

use crate::args::{
    check_volume, one_of, parse_light, parse_precision, parse_scheme, parse_weld_distance,
    path_json, print_verdict, refuse_overwriting, repair_mesh, require_triangles, value, vec4_json,
    vec4_text, verdict_json, write_file,
};
use crate::Failure;

/// The command line of `volume`.
struct Opts {
    path: Option<PathBuf>,
    light: Option<Light>,
    options: VolumeOptions,
    out: Option<PathBuf>,
    as_json: bool,
    /// `--repair [--weld D]`: repair the mesh first.
    repair: Option<f32>,
    /// `--gpu-mesh`: build the static edge-quad mesh; `--out` writes it.
    gpu_mesh: bool,
}

/// What `--gpu-mesh` reports: the static mesh's sizes and whether its
/// emulated extrusion for the light is watertight.
struct GpuMesh {
    scheme: Scheme,
    vertices: usize,
    triangles: usize,
    side_quads: usize,
    far_cap_triangles: usize,
    bytes: usize,
    watertight: bool,
}

/// What `volume` reports: the statistics of the build and the verdict.
struct Built {
    path: PathBuf,
    light: Light,
    stats: shadow_volume::volume::VolumeStats,
    loops: usize,
    mesh_closed: bool,
    closed: WatertightReport,
    winding: WindingReport,
    topology: TopologyReport,
    repair: Option<Value>,
    gpu: Option<GpuMesh>,
}

pub(crate) fn volume(parser: &mut lexopt::Parser) -> Result<(), Failure> {
    let opts = parse(parser)?;
    let built = build(&opts)?;
    if opts.as_json {
        println!("{}", json(&built, opts.out.as_deref()));
    } else {
        print_text(&built, opts.out.as_deref());
    }
    // sides only (`--caps none`, for z-pass) are open by design
    let capped = opts.options.caps == Caps::Both;
    if let Some(g) = built.gpu.as_ref().filter(|g| !g.watertight) {
        return Err(Failure::input(format!(
            "{}: the emulated GPU volume ({} edge mesh) is not watertight",
            built.path.display(),
            g.scheme.name()
        )));
    }
    if !capped || (built.closed.is_watertight() && built.winding.is_consistent()) {
        Ok(())
    } else {
        Err(Failure::input(format!(
            "{}: the volume is not watertight ({} defects)",
            built.path.display(),
            built.closed.defect_count
        )))
    }
}

fn parse(parser: &mut lexopt::Parser) -> Result<Opts, Failure> {
    let mut opts = Opts {
        path: None,
        light: None,
        options: VolumeOptions::DEFAULT,
        out: None,
        as_json: false,
        repair: None,
        gpu_mesh: false,
    };
    let mut weld = 0.0;
    while let Some(arg) = parser.next()? {
        match arg {
            Long("light") => opts.light = Some(parse_light(&value(parser)?)?),
            Long("precision") => {
                opts.options = opts
                    .options
                    .with_precision(parse_precision(&value(parser)?)?)
            }
            Long("scheme") => {
                opts.options = opts.options.with_scheme(parse_scheme(&value(parser)?)?)
            }
            Long("caps") => {
                // Without a camera there is nothing to decide from: a
                // volume that is right for every view has caps.
                let caps = one_of(
                    &value(parser)?,
                    "--caps",
                    &[
                        ("auto", Caps::Both),
                        ("none", Caps::None),
                        ("both", Caps::Both),
                    ],
                )?;
                opts.options = opts.options.with_caps(caps);
            }
            Long("out") => opts.out = Some(parser.value()?.into()),
            Long("json") => opts.as_json = true,
            Long("gpu-mesh") => opts.gpu_mesh = true,
            Long("repair") => opts.repair = Some(0.0),
            Long("weld") => weld = parse_weld_distance(&value(parser)?)?,
            Value(v) if opts.path.is_none() => opts.path = Some(v.into()),
            other => return Err(other.unexpected().into()),
        }
    }
    if let Some(r) = &mut opts.repair {
        *r = weld;
    } else if weld != 0.0 {
        return Err(Failure::usage("--weld needs --repair"));
    }
    if let (Some(input), Some(out)) = (&opts.path, &opts.out) {
        refuse_overwriting(input, out)?;
    }
    Ok(opts)
}

/// Loads the mesh, builds and verifies its volume and writes it to
/// `--out` if asked.
fn build(opts: &Opts) -> Result<Built, Failure> {
    // Without a mesh: the built-in torus (the same as data/torus.obj) and a
    // point light above it.
    let (path, mesh) = match &opts.path {
        Some(p) => {
            let scene = crate::args::load_mesh(p, crate::budget::VOLUME, 0)?;
            require_triangles(p, &scene.mesh)?;
            (p.clone(), scene.mesh)
        }
        None => (
            PathBuf::from("built-in torus"),
            shapes::torus(glam::Vec3::ZERO, 2.0, 0.6, 48, 24),
        ),
    };
    let light = match opts.light {
        Some(l) => l,
        None => Light::point(glam::Vec3::new(1.0, 2.0, 6.0)).map_err(Failure::usage)?,
    };
    let (mesh, repair) = match opts.repair {
        Some(weld) => {
            let (fixed, report) = repair_mesh(&path, &mesh, weld)?;
            (fixed, Some(report))
        }
        None => (mesh, None),
    };
    let caster = Caster::new(&mesh);
    let mut builder = VolumeBuilder::new();
    let v = builder
        .build_buffers(&caster, light, &opts.options)
        .map_err(Failure::input)?;
    let loops = shadow_volume::volume::silhouette_loops(builder.silhouette());
    let (closed, winding) = check_volume(&v.positions, &v.indices, v.stats.triangles);
    let gpu = if opts.gpu_mesh {
        Some(gpu_mesh(&caster, light, opts)?)
    } else {
        None
    };
    if let (Some(out), false) = (&opts.out, opts.gpu_mesh) {
        let tris = v.triangles();
        write_file(
            out,
            &shadow_volume::io::export::homogeneous_to_obj(&v.positions, &tris),
        )?;
    }
    Ok(Built {
        path,
        light,
        stats: v.stats,
        loops: loops.len(),
        mesh_closed: caster.report().closed,
        closed,
        winding,
        topology: *caster.report(),
        repair,
        gpu,
    })
}

/// `--gpu-mesh`: the static edge-quad mesh under the requested scheme
/// (`auto` resolved by the topology), its emulated extrusion for `light`
/// checked, and the mesh's positions written to `--out` (`w = 1`; its
/// quads have zero area until a shader extrudes them).
fn gpu_mesh(caster: &Caster, light: Light, opts: &Opts) -> Result<GpuMesh, Failure> {
    let mesh = EdgeMesh::new(caster, opts.options.scheme).map_err(Failure::input)?;
    let extruded = emulate(&mesh, light).buffers();
    let watertight =
        shadow_volume::watertight::check_closed(&extruded.positions, &extruded.indices)
            .is_watertight();
    if let Some(out) = &opts.out {
        let positions: Vec<[f32; 4]> = mesh
            .vertices
            .iter()
            .map(|v| [v.position[0], v.position[1], v.position[2], 1.0])
            .collect();
        let tris: Vec<[u32; 3]> = mesh
            .indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        write_file(
            out,
            &shadow_volume::io::export::homogeneous_to_obj(&positions, &tris),
        )?;
    }
    Ok(GpuMesh {
        scheme: mesh.scheme,
        vertices: mesh.vertex_count(),
        triangles: mesh.triangle_count(),
        side_quads: mesh.side_quads(),
        far_cap_triangles: mesh.far_cap_triangles(),
        bytes: mesh.byte_size(),
        watertight,
    })
}

/// The `--gpu-mesh` report as `(key, value)` pairs, for JSON and text.
fn gpu_rows(g: &GpuMesh) -> [(&'static str, Value); 7] {
    [
        ("gpu_scheme", json!(g.scheme.name())),
        ("gpu_vertices", json!(g.vertices)),
        ("gpu_triangles", json!(g.triangles)),
        ("gpu_side_quads", json!(g.side_quads)),
        ("gpu_far_cap_triangles", json!(g.far_cap_triangles)),
        ("gpu_bytes", json!(g.bytes)),
        ("gpu_watertight", json!(g.watertight)),
    ]
}

fn json(b: &Built, out: Option<&Path>) -> Value {
    let s = &b.stats;
    let mut obj = Map::new();
    obj.insert("file".into(), path_json(&b.path));
    obj.insert("light".into(), vec4_json(b.light.homogeneous()));
    obj.insert("faces".into(), json!(s.faces));
    obj.insert("faces_lit".into(), json!(s.faces_lit));
    obj.insert("silhouette_edges".into(), json!(s.silhouette_edges));
    obj.insert("silhouette_loops".into(), json!(b.loops));
    obj.insert("side_quads".into(), json!(s.side_quads));
    obj.insert("side_triangles".into(), json!(s.side_triangles));
    obj.insert("light_cap_triangles".into(), json!(s.light_cap_triangles));
    obj.insert("dark_cap_triangles".into(), json!(s.dark_cap_triangles));
    obj.insert("triangles".into(), json!(s.triangles));
    obj.insert("vertices".into(), json!(s.vertices));
    obj.insert("scheme".into(), json!(s.scheme.name()));
    obj.insert("precision".into(), json!(s.precision.name()));
    obj.insert("exact_fallbacks".into(), json!(s.exact_fallbacks));
    obj.insert("mesh_closed".into(), json!(b.mesh_closed));
    obj.insert("scheme_reason".into(), json!(scheme_reason(b)));
    obj.insert("light_on_surface".into(), json!(s.light_on_surface));
    obj.insert(
        "inverted_components".into(),
        json!(b.topology.inverted_components),
    );
    obj.insert("flat_components".into(), json!(b.topology.flat_components));
    obj.insert("duplicate_faces".into(), json!(b.topology.duplicate_faces));
    if let Some(r) = &b.repair {
        obj.insert("repair".into(), r.clone());
    }
    if let Some(g) = &b.gpu {
        for (k, v) in gpu_rows(g) {
            obj.insert(k.into(), v);
        }
    }
    verdict_json(&mut obj, &b.closed, &b.winding);
    if let Some(out) = out {
        obj.insert("out".into(), path_json(out));
    }
    Value::Object(obj)
}

/// Why the scheme is what it is, in a few words (`Auto` resolved).
fn scheme_reason(b: &Built) -> &'static str {
    let t = &b.topology;
    if b.stats.light_on_surface && b.stats.scheme == Scheme::Robust && t.closed_outward() {
        "light on the surface"
    } else if !t.closed {
        "open or non-manifold mesh"
    } else if t.inverted_components > 0 {
        "inverted component"
    } else if t.flat_components > 0 {
        "zero-volume component"
    } else {
        "closed, outward mesh"
    }
}

fn print_text(b: &Built, out: Option<&Path>) {
    let s = &b.stats;
    println!(
        "{} lit by {}",
        b.path.display(),
        vec4_text(b.light.homogeneous())
    );
    let rows: [(&str, String); 15] = [
        ("scheme", s.scheme.name().into()),
        ("scheme_reason", scheme_reason(b).into()),
        ("light_on_surface", s.light_on_surface.to_string()),
        ("precision", s.precision.name().into()),
        ("faces", s.faces.to_string()),
        ("faces_lit", s.faces_lit.to_string()),
        ("silhouette_edges", s.silhouette_edges.to_string()),
        ("silhouette_loops", b.loops.to_string()),
        ("side_quads", s.side_quads.to_string()),
        ("light_cap_triangles", s.light_cap_triangles.to_string()),
        ("dark_cap_triangles", s.dark_cap_triangles.to_string()),
        ("triangles", s.triangles.to_string()),
        ("vertices", s.vertices.to_string()),
        ("exact_fallbacks", s.exact_fallbacks.to_string()),
        ("mesh_closed", b.mesh_closed.to_string()),
    ];
    for (k, val) in rows {
        println!("  {k:<22} {val}");
    }
    if let Some(g) = &b.gpu {
        for (k, val) in gpu_rows(g) {
            let val = val.as_str().map_or_else(|| val.to_string(), str::to_string);
            println!("  {k:<22} {val}");
        }
    }
    if let Some(r) = b.repair.as_ref().and_then(Value::as_object) {
        for (k, v) in r {
            println!("  repair {k:<15} {v}");
        }
    }
    print_verdict(&b.closed, &b.winding);
    if let Some(out) = out {
        println!("  {:<22} {}", "written", out.display());
    }
}
