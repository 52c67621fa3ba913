//! The 3DS chunk layer: a 6-byte header (u16 id, u32 length including the header, both
//! little-endian) followed by the chunk's own fields and then its sub-chunks.
//!
//! Everything that reads file bytes goes through [`Children`] and [`Fields`], which
//! check every length against what is left before using it, so the parsers above them
//! cannot read out of bounds or reserve memory that the file does not back.

pub(super) use crate::diagnostic::Fault;
use crate::Location;

/// Size of a chunk header: u16 id, u32 length.
pub(super) const HEADER_BYTES: usize = 6;

pub(super) type Read<T> = Result<T, Fault>;

/// One chunk whose length has been checked against its parent's end.
#[derive(Clone, Copy, Debug)]
pub(super) struct Chunk<'a> {
    pub id: u16,
    /// Byte offset of the header in the file.
    pub offset: usize,
    /// Everything after the header, up to the chunk's end.
    pub body: &'a [u8],
}

impl<'a> Chunk<'a> {
    /// Where the chunk is, for diagnostics.
    pub fn location(&self) -> Location {
        Location::Chunk {
            id: self.id,
            offset: self.offset as u64,
        }
    }

    /// A fault located at this chunk.
    pub fn fault(&self, message: impl Into<String>) -> Fault {
        Fault {
            location: self.location(),
            message: message.into(),
        }
    }

    /// A reader for the chunk's own fields, which precede its sub-chunks.
    pub fn fields(&self) -> Fields<'a> {
        Fields {
            chunk: *self,
            rest: self.body,
        }
    }

    /// The sub-chunks of a chunk that has no fields of its own.
    pub fn children(&self) -> Children<'a> {
        self.fields().children()
    }
}

/// The top-level chunks of a file.
pub(super) fn top_level(bytes: &[u8]) -> Children<'_> {
    Children {
        rest: bytes,
        offset: 0,
        parent: None,
        failed: false,
    }
}

/// The sub-chunks in a run of bytes; stops after the first fault.
pub(super) struct Children<'a> {
    rest: &'a [u8],
    /// Byte offset of `rest` in the file.
    offset: usize,
    /// The enclosing chunk, `None` for the file itself.
    parent: Option<Chunk<'a>>,
    failed: bool,
}

impl<'a> Iterator for Children<'a> {
    type Item = Read<Chunk<'a>>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed || self.rest.is_empty() {
            return None;
        }
        let chunk = self.next_chunk();
        self.failed = chunk.is_err();
        Some(chunk)
    }
}

impl<'a> Children<'a> {
    fn next_chunk(&mut self) -> Read<Chunk<'a>> {
        let Some((header, _)) = self.rest.split_first_chunk::<HEADER_BYTES>() else {
            return Err(Fault {
                location: Location::Byte(self.offset as u64),
                message: format!(
                    "{} bytes left in {} are too few for a chunk header",
                    self.rest.len(),
                    self.enclosure()
                ),
            });
        };
        let [i0, i1, l0, l1, l2, l3] = *header;
        let id = u16::from_le_bytes([i0, i1]);
        let length = u32::from_le_bytes([l0, l1, l2, l3]);
        let at = Location::Chunk {
            id,
            offset: self.offset as u64,
        };
        let fault = |message: String| Fault {
            location: at.clone(),
            message,
        };
        if (length as usize) < HEADER_BYTES {
            return Err(fault(format!(
                "length {length} is shorter than the {HEADER_BYTES}-byte chunk header"
            )));
        }
        let Some((whole, rest)) = self.rest.split_at_checked(length as usize) else {
            return Err(fault(format!(
                "length {length} runs past the end of {} ({} bytes left)",
                self.enclosure(),
                self.rest.len()
            )));
        };
        let chunk = Chunk {
            id,
            offset: self.offset,
            body: whole.get(HEADER_BYTES..).unwrap_or_default(),
        };
        self.rest = rest;
        self.offset += whole.len();
        Ok(chunk)
    }

    /// What the chunks are inside of, for messages.
    fn enclosure(&self) -> String {
        match self.parent {
            Some(parent) => format!(
                "its parent chunk 0x{:04X} at byte {}",
                parent.id, parent.offset
            ),
            None => "the file".into(),
        }
    }
}

/// Reads a chunk's fields front to back; every read checks the bytes left.
pub(super) struct Fields<'a> {
    chunk: Chunk<'a>,
    rest: &'a [u8],
}

impl<'a> Fields<'a> {
    /// The sub-chunks that follow the fields read so far.
    pub fn children(self) -> Children<'a> {
        let consumed = self.chunk.body.len() - self.rest.len();
        Children {
            rest: self.rest,
            offset: self.chunk.offset + HEADER_BYTES + consumed,
            parent: Some(self.chunk),
            failed: false,
        }
    }

    fn array<const N: usize>(&mut self, what: &str) -> Read<[u8; N]> {
        let Some((value, rest)) = self.rest.split_first_chunk::<N>() else {
            return Err(self.chunk.fault(format!(
                "ends before its {what} ({N} bytes needed, {} left)",
                self.rest.len()
            )));
        };
        self.rest = rest;
        Ok(*value)
    }

    pub fn u8(&mut self, what: &str) -> Read<u8> {
        self.array(what).map(u8::from_le_bytes)
    }

    pub fn u16(&mut self, what: &str) -> Read<u16> {
        self.array(what).map(u16::from_le_bytes)
    }

    pub fn u32(&mut self, what: &str) -> Read<u32> {
        self.array(what).map(u32::from_le_bytes)
    }

    /// An f32 as stored, which may be NaN or infinite.
    pub fn f32(&mut self, what: &str) -> Read<f32> {
        self.array(what).map(f32::from_le_bytes)
    }

    /// An f32 that must be finite: NaN or infinity in a 3DS file means damage.
    pub fn finite_f32(&mut self, what: &str) -> Read<f32> {
        let value = self.f32(what)?;
        if !value.is_finite() {
            return Err(self
                .chunk
                .fault(format!("{what} is {value}, not a finite number")));
        }
        Ok(value)
    }

    /// A u16 count of items of `item_bytes` each, checked against the bytes left so
    /// that a damaged count cannot make the caller reserve memory the file lacks.
    pub fn count(&mut self, item_bytes: usize, what: &str) -> Read<usize> {
        let count = usize::from(self.u16(&format!("{what} count"))?);
        let needed = count * item_bytes;
        if needed > self.rest.len() {
            return Err(self.chunk.fault(format!(
                "{count} {what} need {needed} bytes but only {} are left in the chunk",
                self.rest.len()
            )));
        }
        Ok(count)
    }

    /// A NUL-terminated name. 3DS predates UTF-8 and exporters write their code page,
    /// so bytes that are not UTF-8 are read as Latin-1: every byte stays a distinct
    /// character and names that differ in the file differ here.
    pub fn name(&mut self, what: &str) -> Read<String> {
        let Some(end) = self.rest.iter().position(|&b| b == 0) else {
            return Err(self
                .chunk
                .fault(format!("{what} has no terminating NUL byte")));
        };
        let (text, rest) = self.rest.split_at(end);
        self.rest = rest.get(1..).unwrap_or_default();
        Ok(match std::str::from_utf8(text) {
            Ok(text) => text.to_owned(),
            Err(_) => text.iter().map(|&b| char::from(b)).collect(),
        })
    }
}
