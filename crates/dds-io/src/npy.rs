//! One NumPy `.npy` array read from a file or an `.npz` entry, with every
//! length it states checked against the bytes there are before anything is
//! allocated, and Fortran-order arrays transposed into C order (the order
//! every reader here indexes in).
//!
//! The format: the magic `\x93NUMPY`, a version (1, 2 or 3), the header's
//! length (2 bytes in version 1, 4 in versions 2 and 3), the header (a
//! Python dict: `descr`, `fortran_order`, `shape`), then the data.

use npyz::{NpyFile, NpyHeader, Order};
use std::io::Read;

/// The largest header read, in bytes (NumPy's own limit is 10 000).
pub const MAX_HEADER_BYTES: u64 = 1 << 16;

/// The largest array read, in elements.
pub const MAX_ELEMENTS: u64 = 1 << 32;

/// A parsed header and what the data must be.
pub struct Header {
    /// The parsed header.
    pub header: NpyHeader,
    /// Bytes of data after the header.
    pub available: u64,
}

/// Read the header of an array whose whole length is `len` bytes from `r`
/// (at its start), checking the header's length and then the data's
/// against `len`; `r` is left at the first byte of the data.
pub fn header(r: &mut impl Read, len: u64) -> Result<Header, String> {
    let mut pre = [0u8; 12];
    let short = |e: std::io::Error| format!("truncated or unreadable .npy prefix ({e})");
    let head = len.min(8) as usize;
    r.read_exact(&mut pre[..head]).map_err(short)?;
    if head < 6 || &pre[..6] != b"\x93NUMPY" {
        return Err("not a NumPy .npy file (no \\x93NUMPY magic at its start)".into());
    }
    if len < 10 {
        return Err(format!(
            "truncated: {len} bytes, a NumPy .npy file starts with at least 10"
        ));
    }
    let (prefix, header_len) = match pre[6] {
        1 => {
            r.read_exact(&mut pre[8..10]).map_err(short)?;
            (10, u16::from_le_bytes([pre[8], pre[9]]) as u64)
        }
        2 | 3 if len >= 12 => {
            r.read_exact(&mut pre[8..12]).map_err(short)?;
            (
                12,
                u32::from_le_bytes([pre[8], pre[9], pre[10], pre[11]]) as u64,
            )
        }
        2 | 3 => {
            return Err(format!(
                "truncated: {len} bytes, a version {} .npy file starts with at least 12",
                pre[6]
            ));
        }
        v => {
            return Err(format!(
                ".npy format version {v}.{}: this diffeolab reads versions 1, 2 and 3",
                pre[7]
            ));
        }
    };
    if header_len > len - prefix {
        return Err(format!(
            "truncated: the .npy header says it is {header_len} bytes long, the file has {} after its {prefix}-byte prefix",
            len - prefix
        ));
    }
    if header_len > MAX_HEADER_BYTES {
        return Err(format!(
            "the .npy header says it is {header_len} bytes long; at most {MAX_HEADER_BYTES} are read (NumPy writes well under 1000)"
        ));
    }
    let mut text = pre[..prefix as usize].to_vec();
    text.resize((prefix + header_len) as usize, 0);
    r.read_exact(&mut text[prefix as usize..]).map_err(short)?;
    let header = NpyHeader::from_reader(&text[..])
        .map_err(|e| format!("not a readable .npy header: {e}"))?;
    let available = len - prefix - header_len;
    check_data(&header, available)?;
    Ok(Header { header, available })
}

/// The number of elements checked against [`MAX_ELEMENTS`] and against
/// the `available` bytes of data.
fn check_data(h: &NpyHeader, available: u64) -> Result<(), String> {
    let shape = h.shape();
    let count = shape.iter().try_fold(1u64, |a, &b| a.checked_mul(b));
    let Some(count) = count.filter(|&c| c <= MAX_ELEMENTS) else {
        return Err(format!(
            "shape {shape:?}: more than {MAX_ELEMENTS} elements; this diffeolab reads smaller arrays"
        ));
    };
    if let Some(item) = h.dtype().num_bytes() {
        let needed = count.saturating_mul(item as u64);
        if needed > available {
            return Err(format!(
                "truncated: header says {needed} bytes of data (shape {shape:?}, {item} bytes each), file has {available}"
            ));
        }
    }
    Ok(())
}

/// The data after [`header`], read from `r`, in C order.
pub fn data<T: npyz::Deserialize + Clone>(h: Header, r: impl Read) -> Result<Vec<T>, String> {
    let order = h.header.order();
    let shape = h.header.shape().to_vec();
    let available = h.available;
    let v = NpyFile::with_header(h.header, r)
        .into_vec::<T>()
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::UnexpectedEof => {
                format!("truncated: fewer than the {available} bytes of data stated")
            }
            _ => e.to_string(),
        })?;
    Ok(match order {
        Order::C => v,
        Order::Fortran => c_order(&shape, v),
    })
}

/// The elements of a Fortran-order array of `shape` (first index fastest)
/// in C order (last index fastest).
pub fn c_order<T: Clone>(shape: &[u64], f: Vec<T>) -> Vec<T> {
    if shape.iter().filter(|&&s| s > 1).count() <= 1 {
        return f;
    }
    let k = shape.len();
    let dims: Vec<usize> = shape.iter().map(|&s| s as usize).collect();
    let mut stride = vec![1usize; k];
    for j in 1..k {
        stride[j] = stride[j - 1] * dims[j - 1];
    }
    let (mut index, mut at) = (vec![0usize; k], 0usize);
    let mut out = Vec::with_capacity(f.len());
    for _ in 0..f.len() {
        out.push(f[at].clone());
        for j in (0..k).rev() {
            index[j] += 1;
            at += stride[j];
            if index[j] < dims[j] {
                break;
            }
            at -= stride[j] * dims[j];
            index[j] = 0;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fortran_array_reads_in_c_order() {
        // a 2 × 3 array [[0, 1, 2], [3, 4, 5]] stored column after column
        assert_eq!(
            c_order(&[2, 3], vec![0, 3, 1, 4, 2, 5]),
            vec![0, 1, 2, 3, 4, 5]
        );
        // 2 × 2 × 2: value = 4 r + 2 c + p, stored with r fastest
        let f: Vec<u32> = (0..8)
            .map(|o| {
                let (r, c, p) = (o % 2, (o / 2) % 2, o / 4);
                4 * r + 2 * c + p
            })
            .collect();
        assert_eq!(c_order(&[2, 2, 2], f), (0..8).collect::<Vec<u32>>());
        assert_eq!(c_order(&[1, 4, 1], vec![1, 2, 3, 4]), vec![1, 2, 3, 4]);
    }

    #[test]
    fn stated_lengths_are_checked_against_the_file() {
        let mut v2 = b"\x93NUMPY\x02\x00".to_vec();
        v2.extend_from_slice(&0xffff_fff0u32.to_le_bytes());
        v2.push(b'{');
        let e = header(&mut &v2[..], v2.len() as u64).err().unwrap();
        assert!(e.contains("4294967280 bytes long, the file has 1"), "{e}");
        let e = header(&mut &b"\x93NUMPY"[..], 6).err().unwrap();
        assert!(e.contains("truncated: 6 bytes"), "{e}");
    }
}
