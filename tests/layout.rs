//! The folder listing is the architecture: these checks keep it so. They
//! read the crate's own sources (no build needed) and fail when a module
//! imports a stage it must not, when the top-level modules' imports form
//! a cycle, when code imports through the crate root's re-exports instead
//! of the defining module, or when a source file grows past 700 lines.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

mod source;
use source::{cycles, file_cycles, file_edges, file_graph, library_modules, sources};

/// The library's source files (the binary under `src/bin/` excluded), as
/// (top-level module, path relative to `src/`, code lines without
/// comments).
fn library() -> Vec<(String, String, Vec<String>)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    library_modules()
        .into_iter()
        .filter(|(rel, _)| rel != "main.rs")
        .map(|(rel, module)| {
            let top = module.first().map_or("lib", String::as_str).to_string();
            let text = std::fs::read_to_string(src.join(&rel)).unwrap();
            let code = text
                .lines()
                .map(str::trim_start)
                .filter(|l| !l.starts_with("//"))
                .map(String::from)
                .collect();
            (top, rel, code)
        })
        .collect()
}

/// The top-level modules a line refers to through `crate::`.
fn crate_refs(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(i) = rest.find("crate::") {
        let after = &rest[i + 7..];
        let name: String = after
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        if !name.is_empty() {
            out.push(name);
        }
        rest = after;
    }
    out
}

/// `module → modules it refers to`, over every non-comment line.
fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (top, _, code) in library() {
        if top == "lib" {
            continue;
        }
        let deps = g.entry(top.clone()).or_default();
        for line in &code {
            for r in crate_refs(line) {
                if r != top {
                    deps.insert(r);
                }
            }
        }
    }
    g
}

/// What the per-mesh stages (`mesh`, `repair`) never import.
const PER_MESH_NEVER: &[&str] = &[
    "volume",
    "render",
    "io",
    "load",
    "truth",
    "validate",
    "watertight",
    "light",
];

#[test]
fn forbidden_import_directions_do_not_exist() {
    // a module may have several rows: what each row names is forbidden
    let forbidden: [(&str, &[&str]); 7] = [
        ("mesh", PER_MESH_NEVER),
        // predicates sits below the per-mesh stages: their list and mesh
        ("predicates", PER_MESH_NEVER),
        ("predicates", &["mesh"]),
        (
            "volume",
            &["watertight", "truth", "render", "validate", "io", "load"],
        ),
        // repair is a per-mesh stage too: it imports mesh and predicates
        ("repair", PER_MESH_NEVER),
        ("render", &["validate", "truth"]),
        ("truth", &["render", "validate"]),
    ];
    let mut bad = Vec::new();
    for (top, rel, code) in library() {
        for (module, never) in forbidden {
            if top != module {
                continue;
            }
            for (n, line) in code.iter().enumerate() {
                for r in crate_refs(line) {
                    if never.contains(&r.as_str()) {
                        bad.push(format!(
                            "src/{rel}: `{line}` ({module} must not use {r}) [code line {n}]"
                        ));
                    }
                }
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn top_level_modules_import_no_cycle() {
    let g = graph();
    // depth-first search for a back edge
    fn visit(
        n: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        match state.get(n) {
            Some(2) => return None,
            Some(1) => {
                let start = path.iter().position(|p| p == n).unwrap();
                let mut cycle = path[start..].to_vec();
                cycle.push(n.to_string());
                return Some(cycle);
            }
            _ => {}
        }
        state.insert(n.to_string(), 1);
        path.push(n.to_string());
        for d in g.get(n).into_iter().flatten() {
            if g.contains_key(d) {
                if let Some(c) = visit(d, g, state, path) {
                    return Some(c);
                }
            }
        }
        path.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in g.keys() {
        if let Some(cycle) = visit(n, &g, &mut state, &mut Vec::new()) {
            panic!("import cycle: {}", cycle.join(" → "));
        }
    }
    // the stages the docs name exist and depend downwards
    assert!(g["volume"].contains("mesh") && g["volume"].contains("light"));
    assert!(g["truth"].contains("predicates"));
}

#[test]
fn code_imports_by_the_defining_module_not_the_crate_root() {
    let mut bad = Vec::new();
    for (top, rel, code) in library() {
        if top == "lib" {
            continue;
        }
        for line in &code {
            let mut rest = line.as_str();
            while let Some(i) = rest.find("crate::") {
                let after = &rest[i + 7..];
                if after.starts_with(|c: char| c.is_ascii_uppercase()) || after.starts_with('{') {
                    bad.push(format!("src/{rel}: `{line}`"));
                }
                rest = after;
            }
        }
    }
    assert!(
        bad.is_empty(),
        "imports through lib.rs re-exports:\n{}",
        bad.join("\n")
    );
}

#[test]
fn no_source_file_is_over_700_lines() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let long: Vec<String> = files
        .iter()
        .filter_map(|p| {
            let n = std::fs::read_to_string(p).unwrap().lines().count();
            (n > 700).then(|| format!("{} ({n} lines)", p.display()))
        })
        .collect();
    assert!(long.is_empty(), "split these by concern: {long:?}");
    assert!(files.len() > 20, "the walk found the sources");
}

#[test]
fn no_file_imports_one_that_imports_it_back() {
    let cycles = file_cycles();
    let g = file_graph();
    // the resolver sees through use groups, super and children
    assert!(
        g["volume/per_mesh/caster.rs"].contains("mesh/adjacency.rs"),
        "{:?}",
        g["volume/per_mesh/caster.rs"]
    );
    assert!(g["volume/mod.rs"].contains("volume/per_mesh/caster.rs"));
    let edges = file_edges();
    let mut why = Vec::new();
    for c in &cycles {
        why.push(c.join(" ↔ "));
        for f in c {
            for (d, paths) in edges[f].iter().filter(|(d, _)| c.contains(d)) {
                why.push(format!("  {f} → {d}: {}", paths.join(", ")));
            }
        }
    }
    assert!(
        cycles.is_empty(),
        "import circles among files:\n{}",
        why.join("\n")
    );
}

/// The modules inside each folder (its files and sub-folders, each taken
/// whole) import no circle either: `volume/per_light/` may read
/// `volume/per_mesh/`, never both ways. A folder's own `mod.rs`, which
/// declares its children and re-exports them, is left out.
#[test]
fn no_module_inside_a_folder_imports_one_that_imports_it_back() {
    let g = file_graph();
    // the child of `folder` that `file` lies in ("x" for "folder/x.rs" and
    // "folder/x/…"), None for the folder's own mod.rs or a file elsewhere
    let child = |folder: &str, file: &str| -> Option<String> {
        let rest = file.strip_prefix(folder)?;
        let first = rest.split('/').next()?;
        (first != "mod.rs" && first != "lib.rs").then(|| first.trim_end_matches(".rs").to_string())
    };
    let mut folders: BTreeSet<String> = BTreeSet::from([String::new()]);
    for f in g.keys() {
        let parts: Vec<&str> = f.split('/').collect();
        for k in 1..parts.len() {
            folders.insert(parts[..k].join("/") + "/");
        }
    }
    let mut bad = Vec::new();
    let mut checked = 0;
    for folder in &folders {
        let mut m: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for (f, deps) in &g {
            let Some(a) = child(folder, f) else { continue };
            let entry = m.entry(a.clone()).or_default();
            for d in deps {
                if let Some(b) = child(folder, d).filter(|b| *b != a) {
                    entry.insert(b);
                }
            }
        }
        checked += usize::from(m.len() > 1);
        for c in cycles(&m) {
            bad.push(format!("src/{folder}: {}", c.join(" ↔ ")));
        }
    }
    assert!(checked >= 10, "the walk found the folders: {folders:?}");
    assert!(
        bad.is_empty(),
        "import circles among modules:\n{}",
        bad.join("\n")
    );
}
