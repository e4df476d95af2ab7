//! Reading an untrusted path: regular files only, never past a size.

use std::path::Path;

use super::error::LoadError;

/// Reads a whole regular file of at most `max_bytes` bytes.
///
/// Anything else is refused before it is opened for reading — a FIFO
/// would block, `/dev/zero` or `/dev/urandom` would never end — whether
/// named directly or through a symlink ([`LoadError::NotAFile`]). The size
/// is checked from the metadata first and again while reading, so a file
/// that grows meanwhile stops at the limit ([`LoadError::FileTooLarge`]).
///
/// ```
/// use shadow_volume::io::load::{read_regular_file, LoadError};
/// # #[cfg(unix)] {
/// assert!(matches!(read_regular_file("/dev/zero".as_ref(), 1 << 20), Err(LoadError::NotAFile { .. })));
/// # }
/// let path = std::env::temp_dir().join(format!("sv-read-doc-{}", std::process::id()));
/// std::fs::write(&path, b"12345").unwrap();
/// assert!(matches!(read_regular_file(&path, 4), Err(LoadError::FileTooLarge { limit: 4, .. })));
/// assert_eq!(read_regular_file(&path, 5)?, b"12345");
/// # std::fs::remove_file(&path).ok();
/// # Ok::<(), LoadError>(())
/// ```
pub fn read_regular_file(path: &Path, max_bytes: u64) -> Result<Vec<u8>, LoadError> {
    use std::io::Read;
    let io = |source| LoadError::Io {
        path: path.to_path_buf(),
        source,
    };
    let not_a_file = |meta: &std::fs::Metadata| LoadError::NotAFile {
        path: path.to_path_buf(),
        kind: file_kind(meta),
    };
    let too_large = || LoadError::FileTooLarge {
        path: path.to_path_buf(),
        limit: max_bytes,
    };
    // Follows symlinks: a link to a FIFO is refused like the FIFO.
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(not_a_file(&meta));
    }
    if meta.len() > max_bytes {
        return Err(too_large());
    }
    let file = open_no_block(path).map_err(io)?;
    // The path may have been replaced between the two looks: check the
    // opened file itself.
    let meta = file.metadata().map_err(io)?;
    if !meta.is_file() {
        return Err(not_a_file(&meta));
    }
    let expected = meta.len().min(max_bytes);
    let mut out = Vec::with_capacity(usize::try_from(expected).unwrap_or(0));
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut out)
        .map_err(io)?;
    if out.len() as u64 > max_bytes {
        return Err(too_large());
    }
    Ok(out)
}

/// Opens for reading without blocking on a FIFO (`O_NONBLOCK` on Unix; a
/// regular file ignores the flag).
fn open_no_block(path: &Path) -> std::io::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(all(
        target_os = "linux",
        any(target_arch = "x86_64", target_arch = "aarch64")
    ))]
    {
        use std::os::unix::fs::OpenOptionsExt;
        const O_NONBLOCK: i32 = 0o4000;
        options.custom_flags(O_NONBLOCK);
    }
    options.open(path)
}

/// A word for what a non-regular file is.
fn file_kind(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "FIFO";
        }
        if t.is_char_device() || t.is_block_device() {
            return "device";
        }
        if t.is_socket() {
            return "socket";
        }
    }
    if meta.is_dir() {
        "directory"
    } else {
        "not a regular file"
    }
}
