//! OMG CDR (XCDR version 1, "plain" CDR), the encoding ROS 2 puts on the
//! wire: a 4-byte encapsulation header, then each primitive aligned to its
//! own size counted from the end of that header. Only what the two message
//! types of [`crate::msg`] need: 32-bit integers, doubles, strings, fixed
//! arrays of doubles.
//!
//! Encapsulation header (CDR spec, DDS-RTPS 10.2): two bytes of
//! representation identifier, big-endian -- `00 00` CDR big-endian, `00 01`
//! CDR little-endian -- then two option bytes, `00 00`. A string is a
//! `uint32` length that counts its terminating NUL, the UTF-8 bytes and the
//! NUL. Fixed arrays carry no length.
//!
//! The writer always writes little-endian (what every ROS 2 host of today
//! writes); the reader takes either.

use std::fmt;

/// The encapsulation header of little-endian plain CDR.
pub const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];
/// The encapsulation header of big-endian plain CDR.
pub const CDR_BE: [u8; 4] = [0x00, 0x00, 0x00, 0x00];

/// Longest string the reader accepts, in bytes: a frame id is a few dozen;
/// a length beyond this is a corrupt message, not a name.
pub const MAX_STRING: usize = 4096;

/// Why a payload could not be read.
#[derive(Clone, Debug, PartialEq)]
pub struct CdrError {
    /// The field being read (`pose.pose.position.x`).
    pub field: String,
    /// Offset into the payload, header included.
    pub offset: usize,
    pub problem: String,
}

impl fmt::Display for CdrError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} at byte {}: {}", self.field, self.offset, self.problem)
    }
}

impl std::error::Error for CdrError {}

/// Builds one little-endian CDR payload, header included.
pub struct Writer {
    buf: Vec<u8>,
}

impl Default for Writer {
    fn default() -> Self {
        Writer::new()
    }
}

impl Writer {
    pub fn new() -> Writer {
        let mut buf = Vec::with_capacity(64);
        buf.extend_from_slice(&CDR_LE);
        Writer { buf }
    }

    /// Pads with zeros to a multiple of `n` counted from the end of the header.
    fn align(&mut self, n: usize) {
        while !(self.buf.len() - CDR_LE.len()).is_multiple_of(n) {
            self.buf.push(0);
        }
    }

    pub fn i32(&mut self, v: i32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    pub fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    pub fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A string: length with the NUL, the bytes, the NUL. A string longer
    /// than [`MAX_STRING`] or holding a NUL cannot be read back: the
    /// callers only write names they checked ([`crate::names`]).
    pub fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }

    pub fn f64s(&mut self, vs: &[f64]) {
        for &v in vs {
            self.f64(v);
        }
    }

    pub fn finish(self) -> Vec<u8> {
        self.buf
    }
}

/// Reads one CDR payload, header included, of either byte order.
pub struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
    little: bool,
}

impl<'a> Reader<'a> {
    /// Checks the encapsulation header.
    pub fn new(buf: &'a [u8]) -> Result<Reader<'a>, CdrError> {
        let err = |problem: String| CdrError {
            field: "encapsulation header".into(),
            offset: 0,
            problem,
        };
        let Some(head) = buf.get(..4) else {
            return Err(err(format!(
                "the payload is {} bytes long; a CDR payload starts with a 4-byte header",
                buf.len()
            )));
        };
        let little = match [head[0], head[1]] {
            [0x00, 0x01] => true,
            [0x00, 0x00] => false,
            [a, b] => {
                return Err(err(format!(
                    "representation {a:02x} {b:02x} is not plain CDR (00 00 big-endian or 00 01 little-endian); XCDR2 and parameter lists are not read"
                )))
            }
        };
        Ok(Reader { buf, pos: 4, little })
    }

    fn take<const N: usize>(&mut self, field: &str) -> Result<[u8; N], CdrError> {
        // Alignment is to the value's size, from the end of the header.
        while !(self.pos - 4).is_multiple_of(N) {
            self.pos += 1;
        }
        let Some(bytes) = self.buf.get(self.pos..self.pos + N) else {
            return Err(CdrError {
                field: field.into(),
                offset: self.pos.min(self.buf.len()),
                problem: format!(
                    "the payload ends ({} bytes) before this {N}-byte value",
                    self.buf.len()
                ),
            });
        };
        let mut out = [0; N];
        out.copy_from_slice(bytes);
        self.pos += N;
        Ok(out)
    }

    pub fn i32(&mut self, field: &str) -> Result<i32, CdrError> {
        let b = self.take::<4>(field)?;
        Ok(if self.little {
            i32::from_le_bytes(b)
        } else {
            i32::from_be_bytes(b)
        })
    }

    pub fn u32(&mut self, field: &str) -> Result<u32, CdrError> {
        let b = self.take::<4>(field)?;
        Ok(if self.little {
            u32::from_le_bytes(b)
        } else {
            u32::from_be_bytes(b)
        })
    }

    /// A double; NaN and infinities are refused (no ROS pose or velocity
    /// has them, and a controller must not act on one).
    pub fn f64(&mut self, field: &str) -> Result<f64, CdrError> {
        let at = self.pos;
        let b = self.take::<8>(field)?;
        let v = if self.little {
            f64::from_le_bytes(b)
        } else {
            f64::from_be_bytes(b)
        };
        if !v.is_finite() {
            return Err(CdrError {
                field: field.into(),
                offset: at,
                problem: format!("{v} is not a finite number"),
            });
        }
        Ok(v)
    }

    pub fn string(&mut self, field: &str) -> Result<String, CdrError> {
        let len = self.u32(field)? as usize;
        let at = self.pos;
        let err = |problem: String| CdrError {
            field: field.into(),
            offset: at,
            problem,
        };
        if len == 0 {
            return Err(err(
                "string length 0: a CDR string counts its terminating NUL".into()
            ));
        }
        if len > MAX_STRING {
            return Err(err(format!(
                "string length {len} is over the {MAX_STRING}-byte limit"
            )));
        }
        let Some(bytes) = self.buf.get(at..at + len) else {
            return Err(err(format!(
                "string of {len} bytes runs past the payload's end ({} bytes)",
                self.buf.len()
            )));
        };
        let (text, nul) = bytes.split_at(len - 1);
        if nul != [0] || text.contains(&0) {
            return Err(err("string is not NUL-terminated exactly once".into()));
        }
        let s = std::str::from_utf8(text).map_err(|e| err(format!("string is not UTF-8: {e}")))?;
        self.pos += len;
        Ok(s.to_owned())
    }

    pub fn f64s<const N: usize>(&mut self, field: &str) -> Result<[f64; N], CdrError> {
        let mut out = [0.0; N];
        for (i, v) in out.iter_mut().enumerate() {
            *v = self.f64(&format!("{field}[{i}]"))?;
        }
        Ok(out)
    }

    /// Bytes not read yet (trailing padding is allowed and ignored).
    pub fn remaining(&self) -> usize {
        self.buf.len().saturating_sub(self.pos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitives_align_to_their_size_from_the_end_of_the_header() {
        let mut w = Writer::new();
        w.u32(7); // 4..8
        w.f64(1.0); // pads 8..12, then 12..20
        w.string("ab"); // 20..24 length 3, 24..27 "ab\0"
        w.i32(-1); // pads 27, then 28..32
        let b = w.finish();
        assert_eq!(
            b,
            [
                0, 1, 0, 0, 7, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xF0, 0x3F, 3, 0, 0, 0, b'a', b'b', 0,
                0, 0xFF, 0xFF, 0xFF, 0xFF
            ]
        );
        let mut r = Reader::new(&b).unwrap();
        assert_eq!(r.u32("a").unwrap(), 7);
        assert_eq!(r.f64("b").unwrap(), 1.0);
        assert_eq!(r.string("c").unwrap(), "ab");
        assert_eq!(r.i32("d").unwrap(), -1);
        assert_eq!(r.remaining(), 0);
    }

    #[test]
    fn big_endian_payloads_are_read() {
        // 00 00 = CDR big-endian; 1.0 big-endian is 3F F0 00 .. 00.
        let b = [0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0, 0, 0x3F, 0xF0, 0, 0, 0, 0, 0, 0];
        let mut r = Reader::new(&b).unwrap();
        assert_eq!(r.u32("n").unwrap(), 2);
        assert_eq!(r.f64("x").unwrap(), 1.0);
    }

    #[test]
    fn bad_payloads_name_the_field_and_the_offset() {
        let e = Reader::new(&[0, 1]).err().unwrap();
        assert!(e.to_string().contains("4-byte header"), "{e}");
        let e = Reader::new(&[0, 7, 0, 0]).err().unwrap();
        assert!(e.to_string().contains("00 07 is not plain CDR"), "{e}");
        let mut r = Reader::new(&[0, 1, 0, 0, 1, 2, 3]).unwrap();
        let e = r.f64("twist.linear.x").unwrap_err();
        assert_eq!(e.field, "twist.linear.x");
        assert_eq!(e.offset, 4);
        assert!(e.problem.contains("ends (7 bytes)"), "{e}");
        // NaN refused.
        let mut w = Writer::new();
        w.f64(f64::NAN);
        let b = w.finish();
        let e = Reader::new(&b).unwrap().f64("x").unwrap_err();
        assert!(e.problem.contains("not a finite number"), "{e}");
        // String without its NUL, and one that runs past the end.
        let b = [0, 1, 0, 0, 2, 0, 0, 0, b'a', b'b'];
        let e = Reader::new(&b).unwrap().string("frame_id").unwrap_err();
        assert!(e.problem.contains("NUL-terminated"), "{e}");
        let b = [0, 1, 0, 0, 9, 0, 0, 0, b'a', 0];
        let e = Reader::new(&b).unwrap().string("frame_id").unwrap_err();
        assert!(e.problem.contains("runs past"), "{e}");
        let b = [0, 1, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF];
        let e = Reader::new(&b).unwrap().string("frame_id").unwrap_err();
        assert!(e.problem.contains("over the 4096-byte limit"), "{e}");
    }
}
