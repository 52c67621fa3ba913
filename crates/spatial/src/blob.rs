//! Little-endian binary blobs: a versioned header, then fixed-size records. Reading is
//! bounds-checked throughout: a short or corrupt blob is a [`BlobError`], never a panic.

use meshwalk_geom::{Aabb, Vec3};
use thiserror::Error;

/// Why a blob could not be loaded.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum BlobError {
    /// The first four bytes are not this kind of blob's magic.
    #[error("not a {expected} blob (magic {found:?})")]
    BadMagic {
        /// Which kind was expected.
        expected: &'static str,
        /// The bytes found.
        found: [u8; 4],
    },
    /// The header names a format version this build does not read.
    #[error("{kind} blob version {found}, this build reads version {supported}")]
    UnsupportedVersion {
        /// Which kind of blob.
        kind: &'static str,
        /// Version in the header.
        found: u32,
        /// Version this build reads.
        supported: u32,
    },
    /// The blob ends before what its header announces.
    #[error("blob truncated: {needed} more bytes needed at offset {offset}")]
    Truncated {
        /// Where reading stopped.
        offset: usize,
        /// How many bytes were missing.
        needed: usize,
    },
    /// Bytes follow the last record.
    #[error("{extra} unexpected bytes after the end of the blob")]
    TrailingBytes {
        /// How many.
        extra: usize,
    },
    /// A count, offset, index or number is impossible.
    #[error("corrupt blob: {0}")]
    Corrupt(&'static str),
}

/// Appends little-endian values.
#[derive(Default)]
pub(crate) struct Writer {
    pub bytes: Vec<u8>,
}

impl Writer {
    pub fn header(magic: &[u8; 4], version: u32) -> Self {
        let mut w = Writer::default();
        w.bytes.extend_from_slice(magic);
        w.u32(version);
        w
    }

    pub fn u32(&mut self, v: u32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }

    pub fn f32(&mut self, v: f32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }

    pub fn vec3(&mut self, v: Vec3) {
        self.f32(v.x);
        self.f32(v.y);
        self.f32(v.z);
    }

    pub fn aabb(&mut self, b: &Aabb) {
        self.vec3(b.min);
        self.vec3(b.max);
    }
}

/// Reads little-endian values, checking every length.
pub(crate) struct Reader<'a> {
    bytes: &'a [u8],
    offset: usize,
}

impl<'a> Reader<'a> {
    /// Checks magic and version, leaving the reader after the header.
    pub fn header(
        bytes: &'a [u8],
        magic: &[u8; 4],
        kind: &'static str,
        version: u32,
    ) -> Result<Self, BlobError> {
        let mut r = Reader { bytes, offset: 0 };
        let found = r.take(4)?;
        if found != magic {
            let mut m = [0; 4];
            m.copy_from_slice(found);
            return Err(BlobError::BadMagic {
                expected: kind,
                found: m,
            });
        }
        let found = r.u32()?;
        if found != version {
            return Err(BlobError::UnsupportedVersion {
                kind,
                found,
                supported: version,
            });
        }
        Ok(r)
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], BlobError> {
        let end = self
            .offset
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len());
        match end {
            Some(end) => {
                let s = &self.bytes[self.offset..end];
                self.offset = end;
                Ok(s)
            }
            None => Err(BlobError::Truncated {
                offset: self.offset,
                needed: n.saturating_sub(self.bytes.len() - self.offset),
            }),
        }
    }

    /// Fails early when `count` records of `record_bytes` cannot fit in what is left,
    /// so a corrupt count never drives a huge allocation.
    pub fn expect_records(&self, count: usize, record_bytes: usize) -> Result<(), BlobError> {
        let needed = count
            .checked_mul(record_bytes)
            .ok_or(BlobError::Corrupt("record count overflows"))?;
        let left = self.bytes.len() - self.offset;
        if needed > left {
            return Err(BlobError::Truncated {
                offset: self.offset,
                needed: needed - left,
            });
        }
        Ok(())
    }

    pub fn u32(&mut self) -> Result<u32, BlobError> {
        let s = self.take(4)?;
        Ok(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
    }

    pub fn f32(&mut self) -> Result<f32, BlobError> {
        let v = f32::from_bits(self.u32()?);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(BlobError::Corrupt("non-finite number"))
        }
    }

    pub fn vec3(&mut self) -> Result<Vec3, BlobError> {
        Ok(Vec3::new(self.f32()?, self.f32()?, self.f32()?))
    }

    pub fn aabb(&mut self) -> Result<Aabb, BlobError> {
        let min = self.vec3()?;
        let max = self.vec3()?;
        Ok(Aabb::new(min, max))
    }

    pub fn finish(self) -> Result<(), BlobError> {
        let extra = self.bytes.len() - self.offset;
        if extra == 0 {
            Ok(())
        } else {
            Err(BlobError::TrailingBytes { extra })
        }
    }
}
