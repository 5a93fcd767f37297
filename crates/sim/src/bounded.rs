//! Reading input files with bounds: only regular files, a size limit for
//! whole-file reads (configs) and a line-length limit for streamed reads
//! (logs), so `/dev/zero`, a FIFO or a file with no newline cannot exhaust
//! memory or hang, and bytes that are not UTF-8 are reported by line.

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

/// The largest config file read (TOML): 1 MiB.
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;
/// The longest line of a log: 64 MiB (a 2D image of 4 million readings
/// fits; a log line with no newline in sight does not).
pub const MAX_LINE_BYTES: usize = 64 << 20;

/// Why a bounded read failed. The caller adds the file name.
#[derive(Debug, thiserror::Error)]
pub enum BoundedError {
    /// The OS refused (missing file, no permission, …).
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// A directory, device, FIFO or socket.
    #[error("not a regular file (it is {0}); give a file")]
    NotRegular(&'static str),
    /// Larger than the limit.
    #[error("{size} bytes, more than the {limit} bytes a config file may have")]
    TooLarge {
        /// Bytes in the file.
        size: u64,
        /// The limit.
        limit: u64,
    },
    /// A line longer than [`MAX_LINE_BYTES`].
    #[error("line {line}: longer than {limit} bytes (is this the right file?)")]
    LineTooLong {
        /// 1-based line number.
        line: u64,
        /// The limit.
        limit: usize,
    },
    /// Bytes that are not UTF-8.
    #[error("line {line}, byte {byte}: not UTF-8 text")]
    NotUtf8 {
        /// 1-based line number.
        line: u64,
        /// 1-based byte offset within the line.
        byte: usize,
    },
    /// An invisible U+FEFF (a byte-order mark) after the start of the
    /// file, e.g. where two files were concatenated.
    #[error(
        "line {line}, byte {byte}: an invisible U+FEFF character (a byte-order mark, bytes EF BB BF) inside the text; remove it (a byte-order mark is allowed only at the very start of a file)"
    )]
    ByteOrderMark {
        /// 1-based line number.
        line: u64,
        /// 1-based byte offset within the line.
        byte: usize,
    },
}

/// The UTF-8 byte-order mark, U+FEFF.
pub const BOM: char = '\u{feff}';

/// `text` without a leading byte-order mark (U+FEFF), which some editors
/// write at the start of a UTF-8 file.
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix(BOM).unwrap_or(text)
}

/// The lines of a whole text: each of `\n`, `\r\n` and a lone `\r` (old
/// Mac files) ends a line, as [`Lines`] reads them.
pub fn text_lines(text: &str) -> impl Iterator<Item = &str> {
    let mut rest = Some(text).filter(|s| !s.is_empty());
    std::iter::from_fn(move || {
        let r = rest?;
        match r.find(['\n', '\r']) {
            Some(i) => {
                let skip = if r[i..].starts_with("\r\n") { 2 } else { 1 };
                rest = Some(&r[i + skip..]).filter(|s| !s.is_empty());
                Some(&r[..i])
            }
            None => {
                rest = None;
                Some(r)
            }
        }
    })
}

fn kind_name(t: std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if t.is_dir() {
        "a directory"
    } else if t.is_char_device() || t.is_block_device() {
        "a device"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a file"
    }
}

/// Open `path` for reading if it is a regular file (symbolic links are
/// followed).
pub fn open_regular(path: &Path) -> Result<File, BoundedError> {
    let meta = std::fs::metadata(path)?;
    if !meta.file_type().is_file() {
        return Err(BoundedError::NotRegular(kind_name(meta.file_type())));
    }
    Ok(File::open(path)?)
}

/// Read a whole regular file of at most `limit` bytes as UTF-8 text (a
/// leading byte-order mark dropped).
pub fn read_text(path: &Path, limit: u64) -> Result<String, BoundedError> {
    let f = open_regular(path)?;
    let size = f.metadata()?.len();
    if size > limit {
        return Err(BoundedError::TooLarge { size, limit });
    }
    let mut bytes = Vec::with_capacity(size as usize);
    f.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(BoundedError::TooLarge {
            size: bytes.len() as u64,
            limit,
        });
    }
    if bytes.starts_with(BOM_BYTES) {
        bytes.drain(..BOM_BYTES.len());
    }
    utf8(bytes, 1)
}

fn utf8(bytes: Vec<u8>, first_line: u64) -> Result<String, BoundedError> {
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let newlines = good.iter().filter(|&&b| b == b'\n').count() as u64;
        let line_start = good.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1);
        BoundedError::NotUtf8 {
            line: first_line + newlines,
            byte: good.len() - line_start + 1,
        }
    })
}

/// Lines of a reader, each at most `limit` bytes, as UTF-8 text without
/// the line ending (`\n`, `\r\n`, or a lone `\r` as old Mac files end
/// their lines). A byte-order mark at the start of the first line is
/// dropped; one anywhere else is an error naming the line. Errors carry
/// the line number.
pub struct Lines<R> {
    reader: R,
    limit: usize,
    line: u64,
    failed: bool,
    /// The last line ended with `\r`: a `\n` right after it belongs to it.
    after_cr: bool,
}

impl Lines<BufReader<File>> {
    /// The lines of a regular file, at most [`MAX_LINE_BYTES`] each.
    pub fn open(path: &Path) -> Result<Self, BoundedError> {
        Ok(Lines::new(
            BufReader::new(open_regular(path)?),
            MAX_LINE_BYTES,
        ))
    }
}

impl<R: BufRead> Lines<R> {
    /// Lines of `reader`, at most `limit` bytes each.
    pub fn new(reader: R, limit: usize) -> Self {
        Lines {
            reader,
            limit,
            line: 0,
            failed: false,
            after_cr: false,
        }
    }

    /// The bytes of the next line without its end; `None` at the end.
    fn read_bytes(&mut self) -> Result<Option<Vec<u8>>, BoundedError> {
        let mut buf = Vec::new();
        let mut ended = false;
        while !ended {
            let chunk = self.reader.fill_buf()?;
            if chunk.is_empty() {
                break;
            }
            if std::mem::take(&mut self.after_cr) && chunk[0] == b'\n' {
                self.reader.consume(1);
                continue;
            }
            let used = match chunk.iter().position(|&b| b == b'\n' || b == b'\r') {
                Some(i) => {
                    buf.extend_from_slice(&chunk[..i]);
                    self.after_cr = chunk[i] == b'\r';
                    ended = true;
                    i + 1
                }
                None => {
                    buf.extend_from_slice(chunk);
                    chunk.len()
                }
            };
            self.reader.consume(used);
            if buf.len() > self.limit {
                self.line += 1;
                return Err(BoundedError::LineTooLong {
                    line: self.line,
                    limit: self.limit,
                });
            }
        }
        Ok((ended || !buf.is_empty()).then_some(buf))
    }

    fn read_line(&mut self) -> Result<Option<String>, BoundedError> {
        let Some(mut buf) = self.read_bytes()? else {
            return Ok(None);
        };
        self.line += 1;
        if self.line == 1 && buf.starts_with(BOM_BYTES) {
            buf.drain(..BOM_BYTES.len());
        }
        let text = utf8(buf, self.line)?;
        if let Some(i) = text.find(BOM) {
            return Err(BoundedError::ByteOrderMark {
                line: self.line,
                byte: i + 1,
            });
        }
        Ok(Some(text))
    }
}

const BOM_BYTES: &[u8] = "\u{feff}".as_bytes();

impl<R: BufRead> Iterator for Lines<R> {
    type Item = Result<String, BoundedError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        let r = self.read_line().transpose();
        if matches!(r, Some(Err(_))) {
            self.failed = true;
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_and_directories_are_refused() {
        assert!(matches!(
            open_regular(Path::new("/dev/zero")),
            Err(BoundedError::NotRegular("a device"))
        ));
        assert!(matches!(
            read_text(Path::new("/tmp"), 10),
            Err(BoundedError::NotRegular("a directory"))
        ));
    }

    #[test]
    fn size_limit_and_utf8_line_are_reported() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("a.toml");
        std::fs::write(&p, "a = 1\nb = 2\n").unwrap();
        assert_eq!(read_text(&p, 100).unwrap(), "a = 1\nb = 2\n");
        assert!(matches!(
            read_text(&p, 5),
            Err(BoundedError::TooLarge { size: 12, limit: 5 })
        ));
        std::fs::write(&p, b"a = 1\nb = \xff\n").unwrap();
        let e = read_text(&p, 100).unwrap_err();
        assert!(
            matches!(e, BoundedError::NotUtf8 { line: 2, byte: 5 }),
            "{e}"
        );
    }

    #[test]
    fn lines_are_bounded_and_numbered() {
        let text: &[u8] = b"ab\r\ncd\nxxxxxxxxxx\nlast";
        let got: Vec<_> = Lines::new(text, 4).collect();
        assert_eq!(got[0].as_ref().unwrap(), "ab");
        assert_eq!(got[1].as_ref().unwrap(), "cd");
        assert!(matches!(
            got[2],
            Err(BoundedError::LineTooLong { line: 3, limit: 4 })
        ));
        assert_eq!(got.len(), 3, "iteration stops at the first error");
        let bad: &[u8] = b"ok\n\xc3(\n";
        let got: Vec<_> = Lines::new(bad, 100).collect();
        assert!(matches!(
            got[1],
            Err(BoundedError::NotUtf8 { line: 2, byte: 1 })
        ));
        let exact: &[u8] = b"abcd\nabcd";
        assert_eq!(Lines::new(exact, 4).filter(|l| l.is_ok()).count(), 2);
    }

    fn all(bytes: &[u8]) -> Vec<String> {
        // a 1-byte buffer: every line end is split across reads
        let r = BufReader::with_capacity(1, bytes);
        Lines::new(r, 100).map(|l| l.unwrap()).collect()
    }

    #[test]
    fn every_line_end_ends_a_line() {
        let want = ["a", "b", "", "c", "d"];
        for text in [
            &b"a\nb\n\nc\nd\n"[..],
            b"a\r\nb\r\n\r\nc\r\nd",
            b"a\rb\r\rc\rd\r",
            b"a\rb\r\n\nc\nd",
        ] {
            assert_eq!(all(text), want, "{:?}", String::from_utf8_lossy(text));
            let whole = std::str::from_utf8(text).unwrap();
            assert_eq!(text_lines(whole).collect::<Vec<_>>(), want, "{whole:?}");
        }
        assert!(all(b"").is_empty());
        assert_eq!(text_lines("").count(), 0);
    }

    #[test]
    fn a_leading_bom_is_dropped_and_any_other_is_named() {
        assert_eq!(all("\u{feff}a\nb".as_bytes()), ["a", "b"]);
        let got: Vec<_> = Lines::new("a\nxy\u{feff}1\n".as_bytes(), 100).collect();
        assert!(
            matches!(
                got[1],
                Err(BoundedError::ByteOrderMark { line: 2, byte: 3 })
            ),
            "{got:?}"
        );
        let e = got[1].as_ref().unwrap_err().to_string();
        assert!(e.contains("U+FEFF"), "{e}");
        assert_eq!(strip_bom("\u{feff}x"), "x");
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("b.toml");
        std::fs::write(&p, "\u{feff}a = 1\n").unwrap();
        assert_eq!(read_text(&p, 100).unwrap(), "a = 1\n");
    }
}
