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

/// Read a whole regular file of at most `limit` bytes as UTF-8 text.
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
/// the line ending (`\n` or `\r\n`). Errors carry the line number.
pub struct Lines<R> {
    reader: R,
    limit: usize,
    line: u64,
    failed: bool,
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
        }
    }

    fn read_line(&mut self) -> Result<Option<String>, BoundedError> {
        let mut buf = Vec::new();
        let n = (&mut self.reader)
            .take(self.limit as u64 + 1)
            .read_until(b'\n', &mut buf)?;
        if n == 0 {
            return Ok(None);
        }
        self.line += 1;
        if buf.last() == Some(&b'\n') {
            buf.pop();
            if buf.last() == Some(&b'\r') {
                buf.pop();
            }
        } else if buf.len() > self.limit {
            return Err(BoundedError::LineTooLong {
                line: self.line,
                limit: self.limit,
            });
        }
        utf8(buf, self.line).map(Some)
    }
}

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
}
