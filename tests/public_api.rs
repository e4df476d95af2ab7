//! One way in: every public item of the library has exactly one path a
//! user can name it by, no `pub use` is hidden, and the whole list is
//! `tests/public-api.txt` — so any change to the public API shows in a
//! diff. After a deliberate change, regenerate the list with
//! `SHADOW_VOLUME_BLESS=1 cargo test --test public_api`.

use std::collections::BTreeMap;

mod source;
use source::api::{public_paths, Target};

fn listing() -> String {
    let mut lines: Vec<String> = public_paths()
        .iter()
        .map(|p| {
            let what = match &p.target {
                Target::Item(_, kind) => kind.clone(),
                Target::Module(_) => "mod".into(),
                Target::External(e) => format!("= {e}"),
            };
            format!("{} {what}", p.path)
        })
        .collect();
    lines.sort();
    lines.join("\n") + "\n"
}

#[test]
fn every_public_item_has_one_path() {
    let mut by_item: BTreeMap<Target, Vec<String>> = BTreeMap::new();
    for p in public_paths() {
        if matches!(p.target, Target::Item(..) | Target::Module(_)) {
            by_item
                .entry(p.target.clone())
                .or_default()
                .push(p.path.clone());
        }
    }
    let twice: Vec<String> = by_item
        .values()
        .filter(|paths| paths.len() > 1)
        .map(|paths| paths.join(" = "))
        .collect();
    // the reader sees through re-exports: Caster is one item
    assert!(by_item.len() > 50, "{} items", by_item.len());
    assert!(
        twice.is_empty(),
        "{} items have more than one public path:\n{}",
        twice.len(),
        twice.join("\n")
    );
}

#[test]
fn no_public_reexport_is_hidden() {
    let hidden: Vec<String> = public_paths()
        .into_iter()
        .filter(|p| p.hidden)
        .map(|p| p.path)
        .collect();
    assert!(hidden.is_empty(), "hidden re-exports: {hidden:?}");
}

#[test]
fn the_public_api_is_the_listed_one() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/public-api.txt");
    let now = listing();
    if std::env::var_os("SHADOW_VOLUME_BLESS").is_some() {
        std::fs::write(&path, &now).unwrap();
    }
    let listed = std::fs::read_to_string(&path).unwrap_or_default();
    let (was, is): (Vec<&str>, Vec<&str>) = (listed.lines().collect(), now.lines().collect());
    let gone: Vec<&&str> = was.iter().filter(|l| !is.contains(l)).collect();
    let new: Vec<&&str> = is.iter().filter(|l| !was.contains(l)).collect();
    assert!(
        gone.is_empty() && new.is_empty(),
        "the public API changed (regenerate with SHADOW_VOLUME_BLESS=1 after a deliberate change)\n\
         gone: {gone:#?}\nnew: {new:#?}"
    );
}
