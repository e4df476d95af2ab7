//! The crate's own sources read as a graph, for the architecture tests
//! (`tests/layout.rs`, `tests/public_api.rs`): no build needed. Strings,
//! characters and comments are blanked first; `use` trees are expanded;
//! paths resolve through re-exports to the file that defines an item.
#![allow(dead_code)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

pub mod api;

/// Every `.rs` file under `dir`, sorted.
pub fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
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

/// A file's code with strings, character literals and comments blanked, so
/// that braces and `::` are only the code's.
pub fn strip(text: &str) -> String {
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

pub fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The paths a use tree starting at `s[i..]` names, each as segments
/// (`a::{b, c::d}` → `[a, b]`, `[a, c, d]`); returns them and where the
/// tree ends.
pub fn use_tree(s: &[char], mut i: usize, prefix: Vec<String>) -> (Vec<Vec<String>>, usize) {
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
pub fn file_graph() -> BTreeMap<String, BTreeSet<String>> {
    file_edges()
        .into_iter()
        .map(|(f, deps)| (f, deps.into_keys().collect()))
        .collect()
}

/// The library's files (the binary under `src/bin/` left out), each as its
/// path relative to `src/` and its module path (`volume/per_light/caps/mod.rs` →
/// `[volume, per_light, caps]`, `lib.rs` → `[]`).
pub fn library_modules() -> Vec<(String, Vec<String>)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    files
        .iter()
        .filter_map(|p| {
            let rel = p
                .strip_prefix(&src)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            if rel.starts_with("bin/") {
                return None;
            }
            let stem = rel.trim_end_matches(".rs");
            let stem = stem.strip_suffix("/mod").unwrap_or(stem);
            let module = if stem == "lib" {
                Vec::new()
            } else {
                stem.split('/').map(String::from).collect()
            };
            Some((rel, module))
        })
        .collect()
}

/// [`file_graph`] with, for each edge, the paths that make it.
pub fn file_edges() -> BTreeMap<String, BTreeMap<String, Vec<String>>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut module_of = BTreeMap::new();
    let mut file_of: BTreeMap<Vec<String>, String> = BTreeMap::new();
    for (rel, module) in library_modules() {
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
pub fn file_cycles() -> Vec<Vec<String>> {
    cycles(&file_graph())
}

/// Every circle of `g`: its strongly connected components with more than
/// one node (Tarjan), each sorted.
pub fn cycles(g: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct Tarjan<'g> {
        g: &'g BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'g str, usize>,
        low: BTreeMap<&'g str, usize>,
        on_stack: BTreeSet<&'g str>,
        stack: Vec<&'g str>,
        out: Vec<Vec<String>>,
    }
    impl<'g> Tarjan<'g> {
        fn connect(&mut self, v: &'g str) {
            let n = self.index.len();
            self.index.insert(v, n);
            self.low.insert(v, n);
            self.stack.push(v);
            self.on_stack.insert(v);
            let g = self.g;
            for w in &g[v] {
                let Some((w, _)) = g.get_key_value(w.as_str()) else {
                    continue;
                };
                let w = w.as_str();
                if !self.index.contains_key(w) {
                    self.connect(w);
                    let lw = self.low[w];
                    let lv = self.low.get_mut(v).unwrap();
                    *lv = (*lv).min(lw);
                } else if self.on_stack.contains(w) {
                    let iw = self.index[w];
                    let lv = self.low.get_mut(v).unwrap();
                    *lv = (*lv).min(iw);
                }
            }
            if self.low[v] == self.index[v] {
                let mut comp = Vec::new();
                loop {
                    let w = self.stack.pop().unwrap();
                    self.on_stack.remove(w);
                    comp.push(w.to_string());
                    if w == v {
                        break;
                    }
                }
                if comp.len() > 1 {
                    comp.sort();
                    self.out.push(comp);
                }
            }
        }
    }
    let mut t = Tarjan {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        on_stack: BTreeSet::new(),
        stack: Vec::new(),
        out: Vec::new(),
    };
    for v in g.keys() {
        if !t.index.contains_key(v.as_str()) {
            t.connect(v);
        }
    }
    t.out
}
