//! Text input shared by the OBJ reader and the volume-file reader: lines
//! under every line-ending convention.

/// The lines of a text, ended by `\n`, `\r\n` or a lone `\r` (classic Mac
/// OS files), without their terminators; a final terminator is followed
/// by one empty line, as `split` gives.
pub(crate) fn text_lines(bytes: &[u8]) -> impl Iterator<Item = &[u8]> {
    let mut rest = Some(bytes);
    std::iter::from_fn(move || {
        let r = rest?;
        match r.iter().position(|&b| b == b'\n' || b == b'\r') {
            Some(i) => {
                let crlf = r[i] == b'\r' && r.get(i + 1) == Some(&b'\n');
                rest = r.get(i + 1 + usize::from(crlf)..);
                Some(&r[..i])
            }
            None => {
                rest = None;
                Some(r)
            }
        }
    })
}
