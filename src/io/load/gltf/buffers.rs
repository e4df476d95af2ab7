//! Buffers: buffer 0 of a GLB from its BIN chunk, `data:` URIs (RFC 2397)
//! and relative external files, each checked to hold exactly `byteLength`
//! bytes and loaded only when an accessor needs it.

use std::borrow::Cow;
use std::path::{Component, Path, PathBuf};

use ::gltf::json;

use crate::io::load::LoadError;

/// Lazily loaded buffer contents, each exactly `byteLength` long.
pub(super) struct Buffers<'a> {
    root: &'a json::Root,
    bin: Option<&'a [u8]>,
    base_dir: Option<&'a Path>,
    max_file_bytes: u64,
    loaded: Vec<Option<Cow<'a, [u8]>>>,
}

impl<'a> Buffers<'a> {
    /// The buffers of `root`, none loaded yet; `bin` is the GLB BIN chunk and
    /// `base_dir` the directory external files are resolved against.
    pub(super) fn new(
        root: &'a json::Root,
        bin: Option<&'a [u8]>,
        base_dir: Option<&'a Path>,
        max_file_bytes: u64,
    ) -> Self {
        Self {
            root,
            bin,
            base_dir,
            max_file_bytes,
            loaded: (0..root.buffers.len()).map(|_| None).collect(),
        }
    }

    /// The bytes of buffer `index`, loading them on first use.
    pub(super) fn get(&mut self, index: usize) -> Result<&[u8], LoadError> {
        let missing = !matches!(self.loaded.get(index), Some(Some(_)));
        if missing {
            let data = self.load(index)?;
            if let Some(slot) = self.loaded.get_mut(index) {
                *slot = Some(data);
            }
        }
        match self.loaded.get(index) {
            Some(Some(data)) => Ok(data),
            _ => Err(LoadError::Gltf(format!("buffer {index} does not exist"))),
        }
    }

    fn load(&self, index: usize) -> Result<Cow<'a, [u8]>, LoadError> {
        let err = |m: String| LoadError::Gltf(format!("buffer {index}: {m}"));
        let buffer = self
            .root
            .buffers
            .get(index)
            .ok_or_else(|| LoadError::Gltf(format!("buffer {index} does not exist")))?;
        let declared = usize::try_from(buffer.byte_length.0)
            .map_err(|_| err(format!("byteLength {} is too large", buffer.byte_length.0)))?;
        let data: Cow<'a, [u8]> = match &buffer.uri {
            None => match self.bin {
                Some(bin) if index == 0 => match bin.get(..declared) {
                    // The BIN chunk may carry up to 3 bytes of padding (more
                    // is tolerated); never fewer bytes than declared.
                    Some(data) => Cow::Borrowed(data),
                    None => {
                        return Err(err(format!(
                            "byteLength is {declared} but the GLB BIN chunk has {} bytes",
                            bin.len()
                        )))
                    }
                },
                _ if index == 0 => {
                    return Err(err("no uri, and the file has no GLB BIN chunk".to_owned()))
                }
                _ => {
                    return Err(err(
                        "no uri (only buffer 0 of a GLB may use the BIN chunk)".to_owned()
                    ))
                }
            },
            Some(uri)
                if uri
                    .get(..5)
                    .is_some_and(|s| s.eq_ignore_ascii_case("data:")) =>
            {
                Cow::Owned(decode_data_uri(uri.get(5..).unwrap_or_default()).map_err(err)?)
            }
            Some(uri) => {
                let Some(base) = self.base_dir else {
                    return Err(err(format!(
                        "refers to external file {uri:?}, but no base directory was given"
                    )));
                };
                let limit = self.max_file_bytes;
                Cow::Owned(read_external(base, uri, index, declared, limit).map_err(
                    |e| match e {
                        External::Load(e) => e,
                        External::Bad(m) => err(m),
                    },
                )?)
            }
        };
        if data.len() != declared {
            return Err(err(format!(
                "byteLength is {declared} but the data has {} bytes",
                data.len()
            )));
        }
        Ok(data)
    }
}

enum External {
    Load(LoadError),
    Bad(String),
}

/// Reads a relative-URI buffer file inside `base` (the glTF file's
/// folder), refusing URI schemes, absolute paths, `..` that climbs out
/// (also percent-encoded), symlinks whose target lies outside, non-files,
/// and files whose size is not `declared`. Refusals name only the URI as
/// written, never a path or size outside the folder.
fn read_external(
    base: &Path,
    uri: &str,
    buffer: usize,
    declared: usize,
    limit: u64,
) -> Result<Vec<u8>, External> {
    if let Some((scheme, _)) = uri.split_once(':') {
        let looks_like_scheme = scheme
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c));
        if looks_like_scheme && !scheme.is_empty() {
            return Err(External::Bad(format!(
                "URI {uri:?}: only data: URIs and relative paths are supported"
            )));
        }
    }
    let outside = || {
        External::Load(LoadError::OutsideFolder {
            buffer,
            uri: uri.to_owned(),
        })
    };
    let decoded = String::from_utf8(percent_decode(uri))
        .map_err(|_| External::Bad(format!("URI {uri:?} is not UTF-8 after percent-decoding")))?;
    if decoded.contains('\0') {
        return Err(External::Bad(format!("URI {uri:?} contains a NUL byte")));
    }
    // Lexically first: no root, no prefix, no `..` above the folder.
    let mut relative = PathBuf::new();
    for part in Path::new(&decoded).components() {
        match part {
            Component::Normal(p) => relative.push(p),
            Component::CurDir => {}
            Component::ParentDir => {
                if !relative.pop() {
                    return Err(outside());
                }
            }
            Component::RootDir | Component::Prefix(_) => return Err(outside()),
        }
    }
    // Then through symlinks: the real file must lie in the real folder.
    let path: PathBuf = base.join(&relative);
    let io = |source| {
        External::Load(LoadError::Io {
            path: path.clone(),
            source,
        })
    };
    let real_base = std::fs::canonicalize(base).map_err(io)?;
    let real = std::fs::canonicalize(&path).map_err(io)?;
    if !real.starts_with(&real_base) {
        return Err(outside());
    }
    let meta = std::fs::metadata(&real).map_err(io)?;
    if meta.is_file() && meta.len() != declared as u64 {
        return Err(External::Bad(format!(
            "byteLength is {declared} but {} has {} bytes",
            path.display(),
            meta.len()
        )));
    }
    crate::io::load::read_regular_file(&real, limit.min(declared as u64)).map_err(|e| {
        External::Load(match e {
            // Name the path as the URI gave it, not the resolved one.
            LoadError::NotAFile { kind, .. } => LoadError::NotAFile {
                path: path.clone(),
                kind,
            },
            LoadError::FileTooLarge { limit, .. } => LoadError::FileTooLarge {
                path: path.clone(),
                limit,
            },
            LoadError::Io { source, .. } => LoadError::Io {
                path: path.clone(),
                source,
            },
            other => other,
        })
    })
}

/// Decodes the part of a `data:` URI after the scheme (RFC 2397).
fn decode_data_uri(rest: &str) -> Result<Vec<u8>, String> {
    use base64::engine::{DecodePaddingMode, GeneralPurpose, GeneralPurposeConfig};
    use base64::Engine as _;
    const BASE64: GeneralPurpose = GeneralPurpose::new(
        &base64::alphabet::STANDARD,
        GeneralPurposeConfig::new()
            .with_decode_padding_mode(DecodePaddingMode::Indifferent)
            .with_decode_allow_trailing_bits(true),
    );
    let (header, data) = rest
        .split_once(',')
        .ok_or_else(|| "data: URI without a ',' separator".to_owned())?;
    if header.to_ascii_lowercase().ends_with(";base64") {
        BASE64
            .decode(data.trim_end())
            .map_err(|e| format!("invalid base64 in data: URI: {e}"))
    } else {
        Ok(percent_decode(data))
    }
}

fn percent_decode(s: &str) -> Vec<u8> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        match (bytes[i], bytes.get(i + 1), bytes.get(i + 2)) {
            (b'%', Some(&h), Some(&l)) if hex(h).is_some() && hex(l).is_some() => {
                let (h, l) = (hex(h).unwrap_or(0), hex(l).unwrap_or(0));
                out.push((h * 16 + l) as u8);
                i += 3;
            }
            (b, _, _) => {
                out.push(b);
                i += 1;
            }
        }
    }
    out
}
