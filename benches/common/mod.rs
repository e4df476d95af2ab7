//! What the benches share: reading criterion's medians back for the
//! tables they print at the end of a run.

use std::path::PathBuf;
use std::time::SystemTime;

/// The median point estimate, in nanoseconds, of benchmark `id` in
/// criterion's folder `group` (the group name with `/` as `_`), read from
/// its `new/estimates.json` under `$CARGO_TARGET_DIR` (when that holds a
/// `criterion` folder) or this crate's `target`. `None` when the file is
/// missing or unreadable, or older than `since` (not written by this run:
/// a contender filtered out or failed shows as missing, not as an old
/// figure).
pub fn median_ns(group: &str, id: &str, since: SystemTime) -> Option<f64> {
    let root = std::env::var_os("CARGO_TARGET_DIR")
        .map(|d| PathBuf::from(d).join("criterion"))
        .filter(|d| d.exists())
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/target/criterion")));
    let path = root.join(group).join(id).join("new/estimates.json");
    if std::fs::metadata(&path).ok()?.modified().ok()? < since {
        return None;
    }
    let text = std::fs::read_to_string(path).ok()?;
    let rest = &text[text.find("\"median\"")?..];
    let rest = &rest[rest.find("\"point_estimate\":")? + "\"point_estimate\":".len()..];
    let end = rest.find([',', '}'])?;
    rest[..end].trim().parse().ok()
}
