//! The PLY header: value types, elements, properties.

pub(super) use crate::diagnostic::Fault;
use crate::Location;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum ByteOrder {
    Little,
    Big,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Encoding {
    Ascii,
    Binary(ByteOrder),
}

/// A PLY value type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    pub(super) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    pub(super) fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// The value at the start of `bytes`; every PLY type fits an f64 exactly.
    pub(super) fn decode(self, bytes: &[u8], order: ByteOrder) -> Option<f64> {
        Some(match self {
            Scalar::I8 => f64::from(i8::from_le_bytes(ordered(bytes, order)?)),
            Scalar::U8 => f64::from(u8::from_le_bytes(ordered(bytes, order)?)),
            Scalar::I16 => f64::from(i16::from_le_bytes(ordered(bytes, order)?)),
            Scalar::U16 => f64::from(u16::from_le_bytes(ordered(bytes, order)?)),
            Scalar::I32 => f64::from(i32::from_le_bytes(ordered(bytes, order)?)),
            Scalar::U32 => f64::from(u32::from_le_bytes(ordered(bytes, order)?)),
            Scalar::F32 => f64::from(f32::from_le_bytes(ordered(bytes, order)?)),
            Scalar::F64 => f64::from_le_bytes(ordered(bytes, order)?),
        })
    }
}

/// The first `N` bytes in little-endian order, whichever order the file stores.
fn ordered<const N: usize>(bytes: &[u8], order: ByteOrder) -> Option<[u8; N]> {
    let mut array: [u8; N] = bytes.get(..N)?.try_into().ok()?;
    if order == ByteOrder::Big {
        array.reverse();
    }
    Some(array)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

pub(super) struct Property {
    pub(super) name: String,
    pub(super) kind: Kind,
    pub(super) line: usize,
}

pub(super) struct Element {
    pub(super) name: String,
    pub(super) count: u64,
    pub(super) properties: Vec<Property>,
    pub(super) line: usize,
}

impl Element {
    pub(super) fn find(&self, name: &str) -> Option<(usize, &Property)> {
        self.properties
            .iter()
            .enumerate()
            .find(|(_, p)| p.name == name)
    }

    /// Bytes per item when no property is a list.
    pub(super) fn fixed_stride(&self) -> Option<usize> {
        self.properties
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(ty) => Some(ty.size()),
                Kind::List { .. } => None,
            })
            .sum()
    }
}

pub(super) struct Header {
    pub(super) encoding: Encoding,
    pub(super) elements: Vec<Element>,
    /// Byte offset of the first item.
    pub(super) body_start: usize,
    /// Line of the first item, for ascii.
    pub(super) body_line: usize,
}

pub(super) fn parse_header(bytes: &[u8]) -> Result<Header, Fault> {
    let mut lines = HeaderLines {
        bytes,
        pos: 0,
        line: 0,
    };
    if lines.next_line()?.map(|l| l.text) != Some("ply") {
        return Err(Fault::new(
            Location::Line(1),
            "not a PLY file: it does not start with `ply`",
        ));
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        let at = Location::Line(lines.line + 1);
        let Some(HeaderLine { text, terminated }) = lines.next_line()? else {
            return Err(Fault::new(at, "the header ends without `end_header`"));
        };
        let line = lines.line;
        let words: Vec<&str> = text.split_whitespace().collect();
        match words.as_slice() {
            ["end_header"] => break,
            _ if !terminated => {
                return Err(Fault::new(at, "the file ends inside the header"));
            }
            [] | ["comment" | "obj_info", ..] => {}
            ["format", rest @ ..] => encoding = Some(parse_format(rest, line)?),
            ["element", rest @ ..] => elements.push(parse_element(rest, line)?),
            ["property", rest @ ..] => {
                let element = elements.last_mut().ok_or_else(|| {
                    Fault::new(at.clone(), "`property` comes before any `element`")
                })?;
                element.properties.push(parse_property(rest, line)?);
            }
            [keyword, ..] => {
                return Err(Fault::new(
                    at,
                    format!("unknown header keyword `{keyword}`"),
                ));
            }
        }
    }
    let encoding = encoding.ok_or_else(|| {
        Fault::new(
            Location::Line(lines.line),
            "the header has no `format` line",
        )
    })?;
    Ok(Header {
        encoding,
        elements,
        body_start: lines.pos,
        body_line: lines.line + 1,
    })
}

struct HeaderLines<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
}

struct HeaderLine<'a> {
    text: &'a str,
    /// Whether a newline follows; the file ending mid-line leaves the header cut off.
    terminated: bool,
}

impl<'a> HeaderLines<'a> {
    fn next_line(&mut self) -> Result<Option<HeaderLine<'a>>, Fault> {
        let rest = self.bytes.get(self.pos..).unwrap_or_default();
        if rest.is_empty() {
            return Ok(None);
        }
        let raw = rest.split(|&b| b == b'\n').next().unwrap_or_default();
        let terminated = raw.len() < rest.len();
        self.pos += raw.len() + usize::from(terminated);
        self.line += 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let text = std::str::from_utf8(raw)
            .map_err(|_| Fault::new(Location::Line(self.line), "the header line is not text"))?;
        Ok(Some(HeaderLine { text, terminated }))
    }
}

fn parse_format(words: &[&str], line: usize) -> Result<Encoding, Fault> {
    let at = || Location::Line(line);
    let [name, version] = words else {
        return Err(Fault::new(at(), "expected `format ENCODING 1.0`"));
    };
    let encoding = match *name {
        "ascii" => Encoding::Ascii,
        "binary_little_endian" => Encoding::Binary(ByteOrder::Little),
        "binary_big_endian" => Encoding::Binary(ByteOrder::Big),
        _ => {
            return Err(Fault::new(
                at(),
                format!(
                    "unknown format `{name}` (expected ascii, binary_little_endian \
                     or binary_big_endian)"
                ),
            ));
        }
    };
    if !matches!(*version, "1.0" | "1") {
        return Err(Fault::new(
            at(),
            format!("unsupported PLY version `{version}` (expected 1.0)"),
        ));
    }
    Ok(encoding)
}

fn parse_element(words: &[&str], line: usize) -> Result<Element, Fault> {
    let [name, count] = words else {
        return Err(Fault::new(
            Location::Line(line),
            "expected `element NAME COUNT`",
        ));
    };
    let count = count.parse::<u64>().map_err(|_| {
        Fault::new(
            Location::Line(line),
            format!("element count `{count}` is not a whole number"),
        )
    })?;
    Ok(Element {
        name: (*name).to_owned(),
        count,
        properties: Vec::new(),
        line,
    })
}

fn parse_property(words: &[&str], line: usize) -> Result<Property, Fault> {
    let at = || Location::Line(line);
    let scalar = |name: &str| {
        Scalar::from_name(name)
            .ok_or_else(|| Fault::new(at(), format!("unknown property type `{name}`")))
    };
    let (kind, name) = match words {
        ["list", count, item, name] => {
            let count = scalar(count)?;
            if !count.is_integer() {
                return Err(Fault::new(
                    at(),
                    format!("list `{name}` has a count that is not an integer type"),
                ));
            }
            let item = scalar(item)?;
            (Kind::List { count, item }, name)
        }
        [ty, name] => (Kind::Scalar(scalar(ty)?), name),
        _ => {
            return Err(Fault::new(
                at(),
                "expected `property TYPE NAME` or `property list COUNT_TYPE ITEM_TYPE NAME`",
            ));
        }
    };
    Ok(Property {
        name: (*name).to_owned(),
        kind,
        line,
    })
}
