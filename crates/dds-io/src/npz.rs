//! Arrays in an `.npz` archive (NumPy's zip of `.npy` files), through
//! `npyz` and `zip`: written uncompressed with fixed timestamps, so the same
//! arrays give the same bytes; read stored or deflate-compressed
//! (`np.savez_compressed`), with a size check before allocating.

use npyz::WriterBuilder;
use std::io::{Read, Seek, Write};

/// The writer under a zip archive: it passes its first error on, then
/// takes every later write and seek as a sink would. An archive abandoned
/// on an error (a full disk) is finalised by `zip`'s drop, which would
/// otherwise fail again and print `ZipWriter::drop: …` to stderr, glued
/// before the command's own error.
pub struct Abandon<W> {
    inner: W,
    failed: bool,
    pos: u64,
    end: u64,
}

impl<W> Abandon<W> {
    /// Wrap `inner`.
    pub fn new(inner: W) -> Self {
        Abandon {
            inner,
            failed: false,
            pos: 0,
            end: 0,
        }
    }

    /// The writer inside.
    pub fn into_inner(self) -> W {
        self.inner
    }

    fn moved(&mut self, pos: u64) -> u64 {
        self.pos = pos;
        self.end = self.end.max(pos);
        pos
    }
}

impl<W: Write> Write for Abandon<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.failed {
            self.moved(self.pos + buf.len() as u64);
            return Ok(buf.len());
        }
        let n = self.inner.write(buf).inspect_err(|_| self.failed = true)?;
        self.moved(self.pos + n as u64);
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        if self.failed {
            return Ok(());
        }
        self.inner.flush().inspect_err(|_| self.failed = true)
    }
}

impl<W: Seek> Seek for Abandon<W> {
    fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
        use std::io::SeekFrom;
        if !self.failed {
            let p = self.inner.seek(to).inspect_err(|_| self.failed = true)?;
            if let SeekFrom::End(d) = to {
                self.end = p.saturating_add_signed(-d);
            }
            return Ok(self.moved(p));
        }
        let p = match to {
            SeekFrom::Start(p) => p,
            SeekFrom::Current(d) => self.pos.saturating_add_signed(d),
            SeekFrom::End(d) => self.end.saturating_add_signed(d),
        };
        Ok(self.moved(p))
    }
}

/// The options of every entry written: stored, fixed timestamp and
/// permissions, so the same arrays give the same bytes.
pub fn zip_options() -> zip::write::SimpleFileOptions {
    zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .last_modified_time(zip::DateTime::default())
        .unix_permissions(0o644)
}

/// Write the array `name` of `shape` (C order) as an `.npy` entry.
pub fn put<T: npyz::AutoSerialize, W: Write + Seek>(
    zip: &mut zip::ZipWriter<W>,
    name: &str,
    shape: &[u64],
    data: impl IntoIterator<Item = T>,
) -> std::io::Result<()> {
    zip.start_file(npyz::npz::file_name_from_array_name(name), zip_options())
        .map_err(std::io::Error::other)?;
    let mut w = npyz::WriteOptions::new()
        .default_dtype()
        .shape(shape)
        .writer(zip)
        .begin_nd()?;
    w.extend(data)?;
    w.finish()
}

/// Write the string `s` as a (1,) unicode array `name`.
pub fn put_str<W: Write + Seek>(
    zip: &mut zip::ZipWriter<W>,
    name: &str,
    s: &str,
) -> std::io::Result<()> {
    zip.start_file(npyz::npz::file_name_from_array_name(name), zip_options())
        .map_err(std::io::Error::other)?;
    let n = s.chars().count().max(1);
    let dtype = npyz::DType::Plain(format!("<U{n}").parse().map_err(std::io::Error::other)?);
    let mut w = npyz::WriteOptions::<str>::new()
        .dtype(dtype)
        .shape(&[1])
        .writer(zip)
        .begin_nd()?;
    w.push(s)?;
    w.finish()
}

/// The values of a named array, in C order, in one of the dtypes the
/// files hold.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// float64
    F64(Vec<f64>),
    /// float32
    F32(Vec<f32>),
    /// int32
    I32(Vec<i32>),
    /// int64
    I64(Vec<i64>),
    /// uint64
    U64(Vec<u64>),
    /// uint8
    U8(Vec<u8>),
    /// one unicode string, a (1,) array
    Str(String),
}

/// A named array of an archive: what a writer lists, in the order written.
#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    /// The name (`np.load(path)[name]`).
    pub name: String,
    /// The shape.
    pub shape: Vec<u64>,
    /// The values (as many as the shape says).
    pub values: Values,
}

impl Array {
    /// An array named `name` of `shape`.
    pub fn new(name: impl Into<String>, shape: &[u64], values: Values) -> Self {
        Array {
            name: name.into(),
            shape: shape.to_vec(),
            values,
        }
    }
}

/// Write `a` as an `.npy` entry.
pub fn put_array<W: Write + Seek>(zip: &mut zip::ZipWriter<W>, a: &Array) -> std::io::Result<()> {
    let (name, shape) = (a.name.as_str(), a.shape.as_slice());
    match &a.values {
        Values::F64(v) => put(zip, name, shape, v.iter().copied()),
        Values::F32(v) => put(zip, name, shape, v.iter().copied()),
        Values::I32(v) => put(zip, name, shape, v.iter().copied()),
        Values::I64(v) => put(zip, name, shape, v.iter().copied()),
        Values::U64(v) => put(zip, name, shape, v.iter().copied()),
        Values::U8(v) => put(zip, name, shape, v.iter().copied()),
        Values::Str(s) => put_str(zip, name, s),
    }
}

/// One array: its shape and values (in C order, whatever the order it
/// was stored in). The lengths its header states are checked against the
/// entry's size before anything is allocated.
pub fn get<T: npyz::Deserialize + Clone, R: Read + Seek>(
    zip: &mut zip::ZipArchive<R>,
    name: &str,
) -> Result<Option<(Vec<u64>, Vec<T>)>, String> {
    let file = match zip.by_name(&npyz::npz::file_name_from_array_name(name)) {
        Ok(f) => f,
        Err(zip::result::ZipError::FileNotFound) => return Ok(None),
        Err(e) => return Err(format!("array `{name}`: {e}")),
    };
    let stored = file.size();
    let mut file = file.take(stored.saturating_add(1));
    let named = |e: String| format!("array `{name}`: {e}");
    let header = crate::npy::header(&mut file, stored).map_err(named)?;
    let shape = header.header.shape().to_vec();
    // read the rest whole, so that the zip CRC-32 is checked at its end
    // (npyz alone stops at the last element and never sees it)
    let mut bytes = Vec::with_capacity(header.available.min(1 << 20) as usize);
    file.read_to_end(&mut bytes)
        .map_err(|e| format!("array `{name}`: damaged ({e})"))?;
    let data = crate::npy::data::<T>(header, &bytes[..]).map_err(named)?;
    Ok(Some((shape, data)))
}

/// The array `name`, which must be there with exactly `shape`.
pub fn need<T: npyz::Deserialize + Clone, R: Read + Seek>(
    zip: &mut zip::ZipArchive<R>,
    name: &str,
    shape: &[u64],
) -> Result<Vec<T>, String> {
    let (s, v) = get::<T, R>(zip, name)?.ok_or_else(|| format!("no array `{name}`"))?;
    if s != shape {
        return Err(format!(
            "array `{name}` has shape {s:?}, expected {shape:?}"
        ));
    }
    Ok(v)
}

/// `domain_shape` and `domain_wraps` as a domain, each side in [1, 2^20]
/// and at most 2^26 cells.
pub fn read_domain<R: Read + Seek>(
    zip: &mut zip::ZipArchive<R>,
) -> Result<dds::domain::Domain, String> {
    let shape: Vec<i64> = need(zip, "domain_shape", &[2])?;
    let wraps: Vec<u8> = need(zip, "domain_wraps", &[2])?;
    if shape.iter().any(|&s| !(1..=1 << 20).contains(&s)) || shape[0] * shape[1] > 1 << 26 {
        return Err(format!(
            "domain_shape {shape:?}: each side must be in [1, 2^20]"
        ));
    }
    let axis = |k: usize| dds::domain::Axis {
        len: shape[k] as usize,
        wraps: wraps[k] != 0,
    };
    Ok(dds::domain::Domain {
        rows: axis(0),
        cols: axis(1),
    })
}

/// Open `path` for reading when it is a regular file: a directory, device,
/// FIFO or socket is refused by name (the same words as the CLI's other
/// readers), so `/dev/zero` is never read.
pub fn open_regular(path: &std::path::Path) -> std::io::Result<std::fs::File> {
    use std::os::unix::fs::FileTypeExt;
    let t = std::fs::metadata(path)?.file_type();
    let kind = if t.is_file() {
        return std::fs::File::open(path);
    } else if t.is_dir() {
        "a directory"
    } else if t.is_block_device() || t.is_char_device() {
        "a device"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a file"
    };
    Err(std::io::Error::other(format!(
        "not a regular file (it is {kind}); give a file"
    )))
}

/// Open `path` (a regular file) as a zip archive.
pub fn open(
    path: &std::path::Path,
) -> Result<zip::ZipArchive<std::io::BufReader<std::fs::File>>, String> {
    let f = open_regular(path).map_err(|e| e.to_string())?;
    zip::ZipArchive::new(std::io::BufReader::new(f))
        .map_err(|e| format!("not an .npz (zip) archive: {e}"))
}

/// FNV-1a, 64 bits, continuing from `h` (start with [`FNV_START`]).
pub fn fnv1a(h: u64, bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(h, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

/// The FNV-1a offset basis.
pub const FNV_START: u64 = 0xcbf2_9ce4_8422_2325;
