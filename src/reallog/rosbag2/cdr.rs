//! A small, bounded reader of CDR (XCDR1, the encoding of ROS 2 messages):
//! a 4-byte encapsulation header (`00 01` little-endian or `00 00`
//! big-endian, then two option bytes), then the fields, each aligned to its
//! size (at most 8) from the end of the header. A length is checked
//! against the bytes left before anything is allocated.

/// A CDR message being read.
pub struct Cdr<'a> {
    body: &'a [u8],
    pos: usize,
    little: bool,
}

impl<'a> Cdr<'a> {
    /// Start reading a serialised message (the encapsulation header first).
    pub fn new(data: &'a [u8]) -> Result<Self, String> {
        if data.len() < 4 {
            return Err(format!(
                "{} bytes: shorter than the 4-byte CDR header",
                data.len()
            ));
        }
        let little = match (data[0], data[1]) {
            (0, 1) => true,
            (0, 0) => false,
            (a, b) => {
                return Err(format!(
                    "CDR encapsulation {a:02x} {b:02x}: only plain CDR (00 00 big-endian, 00 01 little-endian) is read"
                ));
            }
        };
        Ok(Cdr {
            body: &data[4..],
            pos: 0,
            little,
        })
    }

    /// `n` bytes aligned to `align` (1, 4 or 8).
    fn take(&mut self, n: usize, align: usize, what: &str) -> Result<&'a [u8], String> {
        let at = self.pos.div_ceil(align) * align;
        if at.checked_add(n).is_none_or(|end| end > self.body.len()) {
            return Err(format!(
                "the message ends before {what} (byte {at} of {}; truncated or another type?)",
                self.body.len()
            ));
        }
        self.pos = at + n;
        Ok(&self.body[at..at + n])
    }

    /// A `uint32`.
    pub fn u32(&mut self, what: &str) -> Result<u32, String> {
        let b: [u8; 4] = self.take(4, 4, what)?.try_into().expect("4 bytes");
        Ok(if self.little {
            u32::from_le_bytes(b)
        } else {
            u32::from_be_bytes(b)
        })
    }

    /// An `int32`.
    pub fn i32(&mut self, what: &str) -> Result<i32, String> {
        Ok(self.u32(what)? as i32)
    }

    /// A `float32`.
    pub fn f32(&mut self, what: &str) -> Result<f32, String> {
        Ok(f32::from_bits(self.u32(what)?))
    }

    /// A `float64`.
    pub fn f64(&mut self, what: &str) -> Result<f64, String> {
        let b: [u8; 8] = self.take(8, 8, what)?.try_into().expect("8 bytes");
        Ok(f64::from_bits(if self.little {
            u64::from_le_bytes(b)
        } else {
            u64::from_be_bytes(b)
        }))
    }

    /// Skip `n` `float64` values.
    pub fn skip_f64(&mut self, n: usize, what: &str) -> Result<(), String> {
        for _ in 0..n {
            self.f64(what)?;
        }
        Ok(())
    }

    /// A sequence's element count, at most what the bytes left can hold
    /// at `size` bytes an element.
    fn count(&mut self, size: usize, what: &str) -> Result<usize, String> {
        let n = self.u32(what)? as usize;
        let left = self.body.len() - self.pos;
        if n.checked_mul(size).is_none_or(|b| b > left) {
            return Err(format!(
                "{what}: {n} elements announced, but only {left} bytes are left (truncated or another type?)"
            ));
        }
        Ok(n)
    }

    /// A `string` (length with its NUL, UTF-8 bytes, NUL).
    pub fn string(&mut self, what: &str) -> Result<String, String> {
        let n = self.count(1, what)?;
        let b = self.take(n, 1, what)?;
        let b = b.strip_suffix(&[0]).unwrap_or(b);
        String::from_utf8(b.to_vec()).map_err(|_| format!("{what} is not UTF-8"))
    }

    /// A `float32[]` sequence.
    pub fn f32_seq(&mut self, what: &str) -> Result<Vec<f32>, String> {
        let n = self.count(4, what)?;
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(self.f32(what)?);
        }
        Ok(v)
    }

    /// Skip a `float32[]` sequence.
    pub fn skip_f32_seq(&mut self, what: &str) -> Result<(), String> {
        let n = self.count(4, what)?;
        for _ in 0..n {
            self.f32(what)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_aligned_from_the_header_and_lengths_bounded() {
        // LE header, u32 7, pad to 8, f64 1.5, string "ab"
        let mut b = vec![0, 1, 0, 0];
        b.extend(7u32.to_le_bytes());
        b.extend([0; 4]);
        b.extend(1.5f64.to_le_bytes());
        b.extend(3u32.to_le_bytes());
        b.extend(b"ab\0");
        let mut c = Cdr::new(&b).unwrap();
        assert_eq!(c.u32("a").unwrap(), 7);
        assert_eq!(c.f64("b").unwrap(), 1.5);
        assert_eq!(c.string("s").unwrap(), "ab");
        assert!(c.u32("end").unwrap_err().contains("ends before end"));
        // a huge count is refused before any allocation
        let mut b = vec![0, 0, 0, 0];
        b.extend(u32::MAX.to_be_bytes());
        let e = Cdr::new(&b).unwrap().f32_seq("ranges").unwrap_err();
        assert!(e.contains("4294967295 elements announced"), "{e}");
        assert!(Cdr::new(&[0, 7, 0, 0]).err().unwrap().contains("00 07"));
        assert!(Cdr::new(&[0]).is_err());
    }
}
