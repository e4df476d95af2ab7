//! How much work a file may cause. The loaders' limits bound what is read
//! (2^26 triangles); what is *built* from it — adjacency, caster, volume,
//! the verifier, the GPU frame — costs a few hundred bytes per triangle
//! more, so a 300 KB glTF that instances one mesh a thousand times could
//! load and then abort in an allocation. Each command therefore turns the
//! memory this process may still use (the address-space limit, or the
//! machine's available memory, whichever is smaller) into a triangle limit
//! for the loader, by what it needs per triangle (measured, with a margin),
//! and a file beyond it is refused in one line before anything is built.

use std::path::Path;

use shadow_volume::io::load::{LoadError, LoadLimits};

use crate::Failure;

/// What one command needs per triangle after loading, at peak (virtual
/// memory, which an address-space limit counts). Measured on a glTF that
/// instances a 65,522-triangle grid 16 times (1.05M triangles, half a
/// vertex per triangle): the smallest `ulimit -v` that runs, minus the
/// process's baseline — inspect 210, volume 490 (the verifier's rays
/// included), repair about 520 (peak RSS), validate about 1,650 (peak RSS,
/// lavapipe's GPU buffers in host memory) — rounded up by about a quarter.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Work {
    /// The command, as the message names it.
    pub(crate) command: &'static str,
    /// Bytes per triangle at peak.
    pub(crate) bytes_per_triangle: u64,
}

pub(crate) const INSPECT: Work = Work {
    command: "inspect",
    bytes_per_triangle: 256,
};
pub(crate) const VOLUME: Work = Work {
    command: "volume",
    bytes_per_triangle: 640,
};
pub(crate) const REPAIR: Work = Work {
    command: "repair",
    bytes_per_triangle: 640,
};
pub(crate) const VALIDATE: Work = Work {
    command: "validate",
    bytes_per_triangle: 2048,
};

/// The memory this process may still allocate, in bytes, and what bounds
/// it; `None` where the system does not say (then only the loaders' own
/// limits apply).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct MemoryLeft {
    pub(crate) bytes: u64,
    pub(crate) by: &'static str,
}

/// Reads the address-space limit and the process's size
/// (`/proc/self/limits`, `/proc/self/status`) and the machine's available
/// memory and free swap (`/proc/meminfo`).
pub(crate) fn memory_left() -> Option<MemoryLeft> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok();
    let status = std::fs::read_to_string("/proc/self/status").ok();
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok();
    memory_left_from(limits.as_deref(), status.as_deref(), meminfo.as_deref())
}

/// [`memory_left`] from the three files' texts.
fn memory_left_from(
    limits: Option<&str>,
    status: Option<&str>,
    meminfo: Option<&str>,
) -> Option<MemoryLeft> {
    let kb = |text: Option<&str>, key: &str| -> Option<u64> {
        let line = text?.lines().find(|l| l.starts_with(key))?;
        let n = line[key.len()..]
            .split_whitespace()
            .next()?
            .parse::<u64>()
            .ok()?;
        n.checked_mul(1024)
    };
    // "Max address space   <soft>   <hard>   bytes"
    let address_limit = limits
        .and_then(|t| t.lines().find(|l| l.starts_with("Max address space")))
        .and_then(|l| l["Max address space".len()..].split_whitespace().next())
        .and_then(|soft| soft.parse::<u64>().ok());
    let by_address = address_limit.map(|limit| MemoryLeft {
        bytes: limit.saturating_sub(kb(status, "VmSize:").unwrap_or(0)),
        by: "the address-space limit",
    });
    let available = kb(meminfo, "MemAvailable:")
        .map(|a| a.saturating_add(kb(meminfo, "SwapFree:").unwrap_or(0)));
    let by_memory = available.map(|bytes| MemoryLeft {
        bytes,
        by: "the available memory",
    });
    match (by_address, by_memory) {
        (Some(a), Some(m)) => Some(if a.bytes <= m.bytes { a } else { m }),
        (a, m) => a.or(m),
    }
}

/// The loader's limits for `work` with `left` to spend and `loaded`
/// triangles already loaded for the same command: the default limits,
/// with at most as many triangles as the memory pays for.
pub(crate) fn limits_for(work: Work, left: Option<MemoryLeft>, loaded: usize) -> LoadLimits {
    let mut limits = LoadLimits::default();
    if let Some(left) = left {
        let affordable =
            usize::try_from(left.bytes / work.bytes_per_triangle).unwrap_or(usize::MAX);
        limits.max_triangles = limits.max_triangles.min(affordable.saturating_sub(loaded));
    }
    limits
}

/// The one line for a file refused by the memory-derived triangle limit;
/// `None` when `e` is not that refusal (the loader's message stands).
pub(crate) fn refusal(
    path: &Path,
    e: &LoadError,
    work: Work,
    left: Option<MemoryLeft>,
    limits: &LoadLimits,
) -> Option<Failure> {
    let (
        LoadError::TooLarge {
            what: "triangle",
            limit,
        },
        Some(left),
    ) = (e, left)
    else {
        return None;
    };
    (*limit == limits.max_triangles && *limit < LoadLimits::default().max_triangles).then(|| {
        Failure::input(format!(
            "{}: more than {limit} triangles (instances included): `{}` needs about {} bytes \
             per triangle and this process has about {} MiB left ({}); refused before \
             building anything",
            path.display(),
            work.command,
            work.bytes_per_triangle,
            left.bytes >> 20,
            left.by
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: &str =
        "Limit                     Soft Limit           Hard Limit           Units\n\
        Max address space         3221225472           unlimited            bytes\n";
    const UNLIMITED: &str =
        "Max address space         unlimited            unlimited            bytes\n";
    const STATUS: &str = "Name:\tshadow-volume\nVmSize:\t  102400 kB\n";
    const MEMINFO: &str = "MemTotal: 24000000 kB\nMemAvailable: 20000000 kB\nSwapFree: 1000 kB\n";

    #[test]
    fn the_smaller_of_the_address_space_and_the_available_memory_bounds() {
        let capped = memory_left_from(Some(LIMITS), Some(STATUS), Some(MEMINFO)).unwrap();
        assert_eq!(capped.bytes, 3_221_225_472 - 102_400 * 1024);
        assert_eq!(capped.by, "the address-space limit");
        let free = memory_left_from(Some(UNLIMITED), Some(STATUS), Some(MEMINFO)).unwrap();
        assert_eq!(free.bytes, (20_000_000 + 1000) * 1024);
        assert_eq!(free.by, "the available memory");
        assert_eq!(memory_left_from(None, None, None), None);
    }

    #[test]
    fn the_triangle_limit_is_what_the_memory_pays_for() {
        let left = MemoryLeft {
            bytes: 640 * 1_000_000,
            by: "test",
        };
        assert_eq!(limits_for(VOLUME, Some(left), 0).max_triangles, 1_000_000);
        assert_eq!(
            limits_for(VOLUME, Some(left), 400_000).max_triangles,
            600_000
        );
        // plenty of memory: the loader's own limit
        let lots = MemoryLeft {
            bytes: u64::MAX,
            by: "test",
        };
        assert_eq!(
            limits_for(INSPECT, Some(lots), 0).max_triangles,
            LoadLimits::default().max_triangles
        );
        assert_eq!(limits_for(INSPECT, None, 0), LoadLimits::default());
    }
}
