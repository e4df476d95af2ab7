//! The library's public API read from its sources, every feature on: each
//! public item with every path a user can name it by (its defining module,
//! if public, and each `pub use` in a public module), the way rustdoc's
//! JSON would list them.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use super::{is_ident, library_modules, strip, use_tree};

/// An item, known by the module that defines it and its name.
pub type ItemId = (Vec<String>, String);

/// One `pub` item or `use` at the top level of a file.
#[derive(Debug, Clone)]
struct Decl {
    /// `struct`, `enum`, `fn`, …, `mod`, or `use`.
    kind: String,
    name: String,
    /// Declared `pub` (not `pub(crate)` or narrower).
    public: bool,
    /// Marked `#[doc(hidden)]`.
    hidden: bool,
    /// For `use`: the path it brings in, as written (segments).
    target: Vec<String>,
}

/// The top-level declarations of one file (items inside `impl`, `fn` and
/// inline modules are not seen).
fn declarations(code: &[char]) -> Vec<Decl> {
    let mut out = Vec::new();
    let mut depth = 0usize;
    let mut i = 0;
    // where the current declaration's attributes began
    let mut decl_start = 0;
    while i < code.len() {
        let c = code[i];
        if c == '{' {
            depth += 1;
            i += 1;
            continue;
        }
        if c == '}' {
            depth = depth.saturating_sub(1);
            i += 1;
            if depth == 0 {
                decl_start = i;
            }
            continue;
        }
        if c == ';' && depth == 0 {
            i += 1;
            decl_start = i;
            continue;
        }
        if depth > 0 || !is_ident(c) || (i > 0 && is_ident(code[i - 1])) {
            i += 1;
            continue;
        }
        let word = |j: usize| -> (String, usize) {
            let mut j = j;
            while code.get(j).is_some_and(|c| c.is_whitespace()) {
                j += 1;
            }
            let s = j;
            while code.get(j).is_some_and(|c| is_ident(*c)) {
                j += 1;
            }
            (code[s..j].iter().collect(), j)
        };
        let (first, mut j) = word(i);
        let attrs: String = code[decl_start..i].iter().collect();
        let hidden = attrs.replace(' ', "").contains("doc(hidden)");
        let mut public = false;
        let mut kw = first.clone();
        if first == "pub" {
            let mut k = j;
            while code.get(k).is_some_and(|c| c.is_whitespace()) {
                k += 1;
            }
            if code.get(k) == Some(&'(') {
                while code.get(k).is_some_and(|c| *c != ')') {
                    k += 1;
                }
                j = k + 1;
            } else {
                public = true;
            }
            (kw, j) = word(j);
        }
        while matches!(kw.as_str(), "unsafe" | "async" | "extern") {
            (kw, j) = word(j);
        }
        if kw == "const" {
            let (next, k) = word(j);
            if next == "fn" || next == "unsafe" {
                kw = "fn".into();
                j = k;
                if next == "unsafe" {
                    j = word(j).1;
                }
            }
        }
        match kw.as_str() {
            "struct" | "enum" | "trait" | "fn" | "const" | "static" | "type" | "union" | "mod" => {
                let (name, k) = word(j);
                out.push(Decl {
                    kind: kw,
                    name,
                    public,
                    hidden,
                    target: Vec::new(),
                });
                i = k;
            }
            "use" => {
                let mut k = j;
                while code.get(k).is_some_and(|c| c.is_whitespace()) {
                    k += 1;
                }
                let (paths, end) = use_tree(code, k, Vec::new());
                for mut p in paths {
                    let alias = p
                        .last()
                        .and_then(|l| l.strip_prefix("as:"))
                        .map(String::from);
                    if alias.is_some() {
                        p.pop();
                    }
                    let Some(name) = alias.or_else(|| p.last().cloned()) else {
                        continue;
                    };
                    out.push(Decl {
                        kind: "use".into(),
                        name,
                        public,
                        hidden,
                        target: p,
                    });
                }
                i = end.max(k + 1);
            }
            _ => i = j.max(i + 1),
        }
    }
    out
}

/// The crate's modules: path → (declared `pub` in its parent, its
/// declarations).
fn modules() -> BTreeMap<Vec<String>, (bool, Vec<Decl>)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut decls: BTreeMap<Vec<String>, Vec<Decl>> = BTreeMap::new();
    for (rel, module) in library_modules() {
        let code: Vec<char> = strip(&std::fs::read_to_string(src.join(rel)).unwrap())
            .chars()
            .collect();
        decls.insert(module, declarations(&code));
    }
    let mut out = BTreeMap::new();
    for (m, d) in &decls {
        let public = match m.split_last() {
            None => true,
            Some((name, parent)) => decls.get(parent).is_some_and(|pd| {
                pd.iter()
                    .any(|x| x.kind == "mod" && &x.name == name && x.public)
            }),
        };
        out.insert(m.clone(), (public, d.clone()));
    }
    out
}

/// What a path names.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub enum Target {
    /// An item of this crate, with its kind.
    Item(ItemId, String),
    /// A module of this crate.
    Module(Vec<String>),
    /// Something outside the crate (`glam`, `wgpu::…`).
    External(String),
}

/// `path` as written in module `here` made absolute.
fn absolute(
    here: &[String],
    path: &[String],
    mods: &BTreeMap<Vec<String>, (bool, Vec<Decl>)>,
) -> Option<Vec<String>> {
    let mut segs = path.iter().peekable();
    let mut abs: Vec<String> = here.to_vec();
    match segs.peek().map(|s| s.as_str()) {
        Some("crate") => {
            abs.clear();
            segs.next();
        }
        Some("self") => {
            segs.next();
        }
        Some("super") => {}
        Some(first) => {
            let mut child = here.to_vec();
            child.push(first.to_string());
            if !mods.contains_key(&child) {
                return None; // an external crate
            }
        }
        None => return None,
    }
    while segs.peek().map(|s| s.as_str()) == Some("super") {
        abs.pop();
        segs.next();
    }
    abs.extend(segs.cloned());
    Some(abs)
}

/// What absolute path `abs` names, following `use`s.
fn resolve(
    abs: &[String],
    mods: &BTreeMap<Vec<String>, (bool, Vec<Decl>)>,
    hops: usize,
) -> Option<Target> {
    let n = (0..=abs.len())
        .rev()
        .find(|n| mods.contains_key(&abs[..*n]))?;
    let module = &abs[..n];
    let rest = &abs[n..];
    match rest {
        [] => Some(Target::Module(module.to_vec())),
        [name] => {
            let decls = &mods[module].1;
            if let Some(d) = decls
                .iter()
                .find(|d| d.kind != "use" && d.kind != "mod" && &d.name == name)
            {
                return Some(Target::Item(
                    (module.to_vec(), name.clone()),
                    d.kind.clone(),
                ));
            }
            let u = decls.iter().find(|d| d.kind == "use" && &d.name == name)?;
            if hops > 8 {
                return None;
            }
            match absolute(module, &u.target, mods) {
                Some(t) => resolve(&t, mods, hops + 1),
                None => Some(Target::External(u.target.join("::"))),
            }
        }
        _ => None, // an enum variant or an associated item
    }
}

/// One public path: `shadow_volume::…`, what it names, and whether the
/// `pub use` that makes it is `#[doc(hidden)]`.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct PublicPath {
    pub path: String,
    pub target: Target,
    pub hidden: bool,
}

/// Every public path of the library.
pub fn public_paths() -> Vec<PublicPath> {
    let mods = modules();
    let reachable =
        |m: &Vec<String>| (0..=m.len()).all(|k| mods.get(&m[..k]).is_some_and(|(p, _)| *p));
    let mut out = BTreeSet::new();
    for (m, (_, decls)) in &mods {
        if !reachable(m) {
            continue;
        }
        let prefix = std::iter::once("shadow_volume".to_string())
            .chain(m.iter().cloned())
            .collect::<Vec<_>>()
            .join("::");
        for d in decls.iter().filter(|d| d.public) {
            let target = match d.kind.as_str() {
                "mod" => {
                    let mut c = m.clone();
                    c.push(d.name.clone());
                    Some(Target::Module(c))
                }
                "use" => match absolute(m, &d.target, &mods) {
                    Some(abs) => resolve(&abs, &mods, 0),
                    None => Some(Target::External(d.target.join("::"))),
                },
                kind => Some(Target::Item((m.clone(), d.name.clone()), kind.to_string())),
            };
            if let Some(target) = target {
                out.insert(PublicPath {
                    path: format!("{prefix}::{}", d.name),
                    target,
                    hidden: d.hidden,
                });
            }
        }
    }
    out.into_iter().collect()
}
