//! The body's values in order, from ascii text or binary of either byte order.

use super::header::{ByteOrder, Fault, Scalar};
use crate::Location;

/// The values of a PLY body, one after another.
pub(super) trait Values {
    /// Reads the next value, stored as `ty`.
    fn value(&mut self, ty: Scalar) -> Result<f64, Fault>;

    /// Skips `count` values stored as `ty`; the caller has checked they can fit.
    fn skip(&mut self, ty: Scalar, count: u64) -> Result<(), Fault> {
        for _ in 0..count {
            self.value(ty)?;
        }
        Ok(())
    }

    /// Where the next value starts.
    fn location(&mut self) -> Location;

    /// The fewest bytes a value of type `ty` can take.
    fn least_bytes(&self, ty: Scalar) -> u64;

    /// Bytes that values can still come from.
    fn bytes_left(&self) -> u64;

    /// Whether `needed` bytes, counted at [`Values::least_bytes`] a value, can follow.
    fn fits(&self, needed: u64) -> bool {
        needed <= self.bytes_left()
    }

    /// The next `len` bytes, when items of a fixed binary size can be decoded in place.
    fn fixed_block(&mut self, _len: u64) -> Option<Block<'_>> {
        None
    }

    /// Whether anything besides whitespace follows.
    fn has_more(&mut self) -> bool;
}

/// Binary items of a fixed size, in one slice.
pub(super) struct Block<'a> {
    pub(super) bytes: &'a [u8],
    /// Byte offset of `bytes` in the file.
    pub(super) offset: usize,
    pub(super) order: ByteOrder,
}

pub(super) struct Binary<'a> {
    pub(super) bytes: &'a [u8],
    pub(super) pos: usize,
    pub(super) order: ByteOrder,
}

impl Values for Binary<'_> {
    fn value(&mut self, ty: Scalar) -> Result<f64, Fault> {
        let value = self
            .bytes
            .get(self.pos..)
            .and_then(|rest| ty.decode(rest, self.order))
            .ok_or_else(|| cut_off(Location::Byte(self.pos as u64)))?;
        self.pos += ty.size();
        Ok(value)
    }

    fn skip(&mut self, ty: Scalar, count: u64) -> Result<(), Fault> {
        let end = usize::try_from(count)
            .ok()
            .and_then(|count| count.checked_mul(ty.size()))
            .and_then(|len| self.pos.checked_add(len))
            .filter(|&end| end <= self.bytes.len())
            .ok_or_else(|| cut_off(Location::Byte(self.pos as u64)))?;
        self.pos = end;
        Ok(())
    }

    fn location(&mut self) -> Location {
        Location::Byte(self.pos as u64)
    }

    fn least_bytes(&self, ty: Scalar) -> u64 {
        ty.size() as u64
    }

    fn bytes_left(&self) -> u64 {
        self.bytes.len().saturating_sub(self.pos) as u64
    }

    fn fixed_block(&mut self, len: u64) -> Option<Block<'_>> {
        let len = usize::try_from(len).ok()?;
        let bytes = self.bytes.get(self.pos..)?.get(..len)?;
        let offset = self.pos;
        self.pos += len;
        Some(Block {
            bytes,
            offset,
            order: self.order,
        })
    }

    fn has_more(&mut self) -> bool {
        self.pos < self.bytes.len()
    }
}

pub(super) struct Ascii<'a> {
    pub(super) bytes: &'a [u8],
    pub(super) pos: usize,
    pub(super) line: usize,
}

impl Ascii<'_> {
    fn skip_whitespace(&mut self) {
        while let Some(&byte) = self.bytes.get(self.pos) {
            if !byte.is_ascii_whitespace() {
                break;
            }
            self.line += usize::from(byte == b'\n');
            self.pos += 1;
        }
    }
}

impl Values for Ascii<'_> {
    fn value(&mut self, ty: Scalar) -> Result<f64, Fault> {
        self.skip_whitespace();
        let rest = self.bytes.get(self.pos..).unwrap_or_default();
        let len = rest
            .iter()
            .position(u8::is_ascii_whitespace)
            .unwrap_or(rest.len());
        let token = rest.get(..len).unwrap_or_default();
        if token.is_empty() {
            return Err(cut_off(Location::Line(self.line)));
        }
        self.pos += len;
        let text = std::str::from_utf8(token).unwrap_or_default();
        let value = if ty.is_integer() {
            text.parse::<i64>().ok().map(|v| v as f64)
        } else {
            text.parse::<f64>().ok()
        };
        value.ok_or_else(|| {
            let shown = String::from_utf8_lossy(token.get(..24).unwrap_or(token));
            let expected = if ty.is_integer() {
                "an integer"
            } else {
                "a number"
            };
            Fault::new(
                Location::Line(self.line),
                format!("has `{shown}` where {expected} was expected"),
            )
        })
    }

    fn location(&mut self) -> Location {
        self.skip_whitespace();
        Location::Line(self.line)
    }

    /// A digit and a separator.
    fn least_bytes(&self, _ty: Scalar) -> u64 {
        2
    }

    fn bytes_left(&self) -> u64 {
        self.bytes.len().saturating_sub(self.pos) as u64
    }

    /// The last value of the file may lack its separator.
    fn fits(&self, needed: u64) -> bool {
        needed <= self.bytes_left() + 1
    }

    fn has_more(&mut self) -> bool {
        self.skip_whitespace();
        self.pos < self.bytes.len()
    }
}

pub(super) fn cut_off(location: Location) -> Fault {
    Fault::new(location, "is cut off by the end of the file")
}
