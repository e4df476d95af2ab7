//! The folder listing is the architecture: these checks keep it so. They
//! read the crate's own sources (no build needed) and fail when a module
//! imports a stage it must not, when the top-level modules' imports form
//! a cycle, when code imports through the crate root's re-exports instead
//! of the defining module, or when a source file grows past 700 lines.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The library's source files (the binary under `src/bin/` excluded), as
/// (top-level module, path relative to `src/`, code lines without
/// comments).
fn library() -> Vec<(String, String, Vec<String>)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    files
        .into_iter()
        .filter_map(|p| {
            let rel = p
                .strip_prefix(&src)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            if rel.starts_with("bin/") || rel == "main.rs" {
                return None;
            }
            let top = rel
                .split('/')
                .next()
                .unwrap()
                .trim_end_matches(".rs")
                .to_string();
            let text = std::fs::read_to_string(&p).unwrap();
            let code = text
                .lines()
                .map(str::trim_start)
                .filter(|l| !l.starts_with("//"))
                .map(String::from)
                .collect();
            Some((top, rel, code))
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

/// A file's code with strings, character literals and comments blanked, so
/// that braces and `::` are only the code's.
fn strip(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c == '/' && b.get(i + 1) == Some(&'/') {
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && b.get(i + 1) == Some(&'*') {
            i += 2;
            while i + 1 < b.len() && !(b[i] == '*' && b[i + 1] == '/') {
                i += 1;
            }
            i += 2;
        } else if c == 'r'
            && (b.get(i + 1) == Some(&'"') || b.get(i + 1) == Some(&'#'))
            && (i == 0 || !is_ident(b[i - 1]))
        {
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= b.len() {
                    break;
                }
                if b[j] == '"' && (0..hashes).all(|h| b.get(j + 1 + h) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            out.push_str("\"\"");
            i = j;
        } else if c == '"' {
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
            out.push_str("\"\"");
        } else if c == '\'' && b.get(i + 2) == Some(&'\'') {
            out.push_str("' '");
            i += 3;
        } else if c == '\'' && b.get(i + 1) == Some(&'\\') {
            i += 2;
            while i < b.len() && b[i] != '\'' {
                i += 1;
            }
            i += 1;
            out.push_str("' '");
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The paths a use tree starting at `s[i..]` names, each as segments
/// (`a::{b, c::d}` → `[a, b]`, `[a, c, d]`); returns them and where the
/// tree ends.
fn use_tree(s: &[char], mut i: usize, prefix: Vec<String>) -> (Vec<Vec<String>>, usize) {
    let mut path = prefix;
    loop {
        while s.get(i).is_some_and(|c| c.is_whitespace()) {
            i += 1;
        }
        if s.get(i) == Some(&'{') {
            i += 1;
            let mut all = Vec::new();
            loop {
                while s.get(i).is_some_and(|c| c.is_whitespace() || *c == ',') {
                    i += 1;
                }
                if i >= s.len() || s[i] == '}' {
                    return (all, i + 1);
                }
                let (mut paths, j) = use_tree(s, i, path.clone());
                all.append(&mut paths);
                if j <= i {
                    return (all, i + 1);
                }
                i = j;
            }
        }
        if s.get(i) == Some(&'*') {
            return (vec![path], i + 1);
        }
        let start = i;
        while s.get(i).is_some_and(|c| is_ident(*c)) {
            i += 1;
        }
        if i == start {
            return (vec![path], i);
        }
        let seg: String = s[start..i].iter().collect();
        if seg != "self" || path.is_empty() {
            path.push(seg);
        }
        if s.get(i) == Some(&':') && s.get(i + 1) == Some(&':') {
            i += 2;
            continue;
        }
        // `name as alias`: the alias rides along as a last `as:` segment
        let mut j = i;
        while s.get(j).is_some_and(|c| c.is_whitespace()) {
            j += 1;
        }
        if s.get(j) == Some(&'a')
            && s.get(j + 1) == Some(&'s')
            && s.get(j + 2).is_some_and(|c| c.is_whitespace())
        {
            j += 2;
            while s.get(j).is_some_and(|c| c.is_whitespace()) {
                j += 1;
            }
            let a = j;
            while s.get(j).is_some_and(|c| is_ident(*c)) {
                j += 1;
            }
            path.push(format!("as:{}", s[a..j].iter().collect::<String>()));
            return (vec![path], j);
        }
        return (vec![path], i);
    }
}

/// `file → files it imports` over the library's sources (files as paths
/// relative to `src/`): every `crate::`, `super::` and `self::` path,
/// `use` groups expanded, and a parent's bare `child::` paths, resolved
/// to the file of the longest module prefix. Inline modules (`mod tests
/// { use super::*; }`) resolve `super` from where they sit.
fn file_graph() -> BTreeMap<String, BTreeSet<String>> {
    file_edges()
        .into_iter()
        .map(|(f, deps)| (f, deps.into_keys().collect()))
        .collect()
}

/// [`file_graph`] with, for each edge, the paths that make it.
fn file_edges() -> BTreeMap<String, BTreeMap<String, Vec<String>>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let mut module_of = BTreeMap::new();
    let mut file_of: BTreeMap<Vec<String>, String> = BTreeMap::new();
    for p in &files {
        let rel = p
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if rel.starts_with("bin/") {
            continue;
        }
        let stem = rel.trim_end_matches(".rs");
        let stem = stem.strip_suffix("/mod").unwrap_or(stem);
        let module: Vec<String> = if stem == "lib" {
            Vec::new()
        } else {
            stem.split('/').map(String::from).collect()
        };
        file_of.insert(module.clone(), rel.clone());
        module_of.insert(rel, module);
    }
    // every file's paths, absolute, and whether each came from a `use`
    let mut named: BTreeMap<String, Vec<(Vec<String>, bool)>> = BTreeMap::new();
    for (rel, module) in &module_of {
        let code: Vec<char> = strip(&std::fs::read_to_string(src.join(rel)).unwrap())
            .chars()
            .collect();
        let children: BTreeSet<String> = file_of
            .keys()
            .filter(|m| m.len() == module.len() + 1 && m.starts_with(module))
            .map(|m| m.last().unwrap().clone())
            .collect();
        let deps = named.entry(rel.clone()).or_default();
        // inline modules open at these brace depths
        let mut inline: Vec<(usize, String)> = Vec::new();
        let mut depth = 0usize;
        let mut i = 0;
        while i < code.len() {
            let c = code[i];
            if c == '{' {
                depth += 1;
                i += 1;
                continue;
            }
            if c == '}' {
                depth = depth.saturating_sub(1);
                while inline.last().is_some_and(|(d, _)| *d > depth) {
                    inline.pop();
                }
                i += 1;
                continue;
            }
            if !is_ident(c) || (i > 0 && (is_ident(code[i - 1]) || code[i - 1] == ':')) {
                i += 1;
                continue;
            }
            let start = i;
            while i < code.len() && is_ident(code[i]) {
                i += 1;
            }
            let word: String = code[start..i].iter().collect();
            if word == "mod" {
                let mut j = i;
                while code.get(j).is_some_and(|c| c.is_whitespace()) {
                    j += 1;
                }
                let s = j;
                while code.get(j).is_some_and(|c| is_ident(*c)) {
                    j += 1;
                }
                let name: String = code[s..j].iter().collect();
                while code.get(j).is_some_and(|c| c.is_whitespace()) {
                    j += 1;
                }
                if code.get(j) == Some(&'{') {
                    inline.push((depth + 1, name));
                }
                continue;
            }
            let rooted = matches!(word.as_str(), "crate" | "super" | "self")
                || (children.contains(&word) && inline.is_empty());
            if !rooted || code.get(i) != Some(&':') || code.get(i + 1) != Some(&':') {
                continue;
            }
            let before: String = code[start.saturating_sub(8)..start].iter().collect();
            if before.trim_end().ends_with("(in") {
                // `pub(in crate::render)`: a visibility, not an import
                i = use_tree(&code, start, Vec::new()).1.max(i);
                continue;
            }
            let is_use = code[..start]
                .iter()
                .rev()
                .collect::<String>()
                .trim_start()
                .starts_with("esu");
            let (paths, end) = use_tree(&code, start, Vec::new());
            i = end.max(i);
            let here: Vec<String> = module
                .iter()
                .cloned()
                .chain(inline.iter().map(|(_, n)| n.clone()))
                .collect();
            for p in paths {
                let mut abs = here.clone();
                let mut segs = p.into_iter().peekable();
                match segs.peek().map(String::as_str) {
                    Some("crate") => {
                        abs.clear();
                        segs.next();
                    }
                    Some("self") => {
                        segs.next();
                    }
                    _ => {}
                }
                while segs.peek().map(String::as_str) == Some("super") {
                    abs.pop();
                    segs.next();
                }
                abs.extend(segs);
                deps.push((abs, is_use));
            }
        }
    }
    // what each file's `use`s bring in by name: resolving through them
    // sends `super::Name` to the file that defines `Name`, not to the
    // parent that re-exports it
    let mut brought: BTreeMap<&String, BTreeMap<String, Vec<String>>> = BTreeMap::new();
    for (rel, paths) in &named {
        let table = brought.entry(rel).or_default();
        for (p, is_use) in paths {
            let mut p = p.clone();
            let alias = p
                .last()
                .and_then(|l| l.strip_prefix("as:"))
                .map(String::from);
            if alias.is_some() {
                p.pop();
            }
            if let (true, Some(name)) = (*is_use, alias.or_else(|| p.last().cloned())) {
                table.insert(name, p);
            }
        }
    }
    fn resolve(
        abs: &[String],
        file_of: &BTreeMap<Vec<String>, String>,
        brought: &BTreeMap<&String, BTreeMap<String, Vec<String>>>,
        hops: usize,
    ) -> Option<String> {
        let n = (0..=abs.len())
            .rev()
            .find(|n| file_of.contains_key(&abs[..*n]))?;
        let file = &file_of[&abs[..n]];
        if let (Some(next), true) = (abs.get(n), hops < 8) {
            if let Some(to) = brought.get(file).and_then(|t| t.get(next)) {
                if to.as_slice() != abs {
                    let mut full = to.clone();
                    full.extend_from_slice(&abs[n + 1..]);
                    return resolve(&full, file_of, brought, hops + 1).or(Some(file.clone()));
                }
            }
        }
        Some(file.clone())
    }
    let mut g: BTreeMap<String, BTreeMap<String, Vec<String>>> = BTreeMap::new();
    for (rel, paths) in &named {
        let deps = g.entry(rel.clone()).or_default();
        for (p, _) in paths {
            let p: Vec<String> = p
                .iter()
                .filter(|s| !s.starts_with("as:"))
                .cloned()
                .collect();
            if let Some(t) = resolve(&p, &file_of, &brought, 0) {
                if &t != rel {
                    deps.entry(t).or_default().push(p.join("::"));
                }
            }
        }
    }
    g
}

/// Every import circle among files (Tarjan's strongly connected
/// components with more than one file).
fn file_cycles() -> Vec<Vec<String>> {
    let g = file_graph();
    let names: Vec<&String> = g.keys().collect();
    let index: BTreeMap<&String, usize> = names.iter().enumerate().map(|(i, n)| (*n, i)).collect();
    let n = names.len();
    let (mut idx, mut low, mut on) = (vec![usize::MAX; n], vec![0; n], vec![false; n]);
    let (mut stack, mut next, mut out) = (Vec::new(), 0, Vec::new());
    fn connect(
        v: usize,
        g: &BTreeMap<String, BTreeSet<String>>,
        names: &[&String],
        index: &BTreeMap<&String, usize>,
        st: &mut (
            &mut Vec<usize>,
            &mut Vec<usize>,
            &mut Vec<bool>,
            &mut Vec<usize>,
            &mut usize,
            &mut Vec<Vec<String>>,
        ),
    ) {
        st.0[v] = *st.4;
        st.1[v] = *st.4;
        *st.4 += 1;
        st.3.push(v);
        st.2[v] = true;
        for d in &g[names[v]] {
            let Some(&w) = index.get(d) else { continue };
            if st.0[w] == usize::MAX {
                connect(w, g, names, index, st);
                st.1[v] = st.1[v].min(st.1[w]);
            } else if st.2[w] {
                st.1[v] = st.1[v].min(st.0[w]);
            }
        }
        if st.1[v] == st.0[v] {
            let mut comp = Vec::new();
            loop {
                let w = st.3.pop().unwrap();
                st.2[w] = false;
                comp.push(names[w].clone());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                st.5.push(comp);
            }
        }
    }
    for v in 0..n {
        if idx[v] == usize::MAX {
            connect(
                v,
                &g,
                &names,
                &index,
                &mut (&mut idx, &mut low, &mut on, &mut stack, &mut next, &mut out),
            );
        }
    }
    out
}

#[test]
fn no_file_imports_one_that_imports_it_back() {
    let cycles = file_cycles();
    let g = file_graph();
    // the resolver sees through use groups, super and children
    assert!(
        g["volume/caster.rs"].contains("mesh/adjacency.rs"),
        "{:?}",
        g["volume/caster.rs"]
    );
    assert!(g["volume/mod.rs"].contains("volume/caster.rs"));
    assert!(
        cycles.is_empty(),
        "import circles among files:\n{}",
        cycles
            .iter()
            .map(|c| c.join(" ↔ "))
            .collect::<Vec<_>>()
            .join("\n")
    );
}
#[test]
#[ignore]
fn print_cycle_edges() {
    let g = file_edges();
    for c in file_cycles() {
        for f in &c {
            for (d, why) in g[f].iter().filter(|(d, _)| c.contains(d)) {
                println!("{f} -> {d}: {why:?}");
            }
        }
        println!();
    }
}
