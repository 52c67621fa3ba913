//! Stanford PLY: an ascii header that declares elements and their properties, then the
//! elements' items in order, as ascii text or binary of either byte order.
//!
//! Only `vertex` (x, y, z, optional normals and texture coordinates) and `face` (the
//! `vertex_indices` or `vertex_index` list) are read; every other element and property
//! is skipped, which in binary means walking its list properties item by item. Header
//! counts are checked against the bytes that remain before anything is reserved, so a
//! header that lies costs an error, not memory.

use std::path::Path;

use meshwalk_geom::{DVec3, Vec2, Vec3};
use meshwalk_mesh::{vertex_normals, Material, MaterialRange, RawObject, SceneBuilder};

use crate::{Built, Context, Location};

pub(crate) fn parse(bytes: &[u8], context: &mut Context) -> Built {
    let parsed = parse_header(bytes).and_then(|header| {
        let plans = plan_elements(&header)?;
        match header.encoding {
            Encoding::Ascii => {
                let values = Ascii {
                    bytes,
                    pos: header.body_start,
                    line: header.body_line,
                };
                read_body(&header, &plans, values)
            }
            Encoding::Binary(order) => {
                let values = Binary {
                    bytes,
                    pos: header.body_start,
                    order,
                };
                read_body(&header, &plans, values)
            }
        }
    });
    let (geometry, leftover) = parsed.map_err(|f| context.error(f.location, f.message))?;
    if let Some(location) = leftover {
        context.warn(location, "data after the last element is ignored");
    }
    into_builder(geometry, object_name(context.path))
        .map_err(|f| context.error(f.location, f.message))
}

/// A problem found while reading, before it is given the file's name.
struct Fault {
    location: Location,
    message: String,
}

impl Fault {
    fn new(location: Location, message: impl Into<String>) -> Self {
        Fault {
            location,
            message: message.into(),
        }
    }

    /// Names the item a fault happened in; item-level messages are predicates, so this
    /// reads `face 3 uses vertex 77 but there are 40 vertices`.
    fn in_item(self, element: &str, item: u64) -> Fault {
        Fault {
            location: self.location,
            message: format!("{element} {item} {}", self.message),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ByteOrder {
    Little,
    Big,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Binary(ByteOrder),
}

/// A PLY value type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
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

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// The value at the start of `bytes`; every PLY type fits an f64 exactly.
    fn decode(self, bytes: &[u8], order: ByteOrder) -> Option<f64> {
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
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

struct Property {
    name: String,
    kind: Kind,
    line: usize,
}

struct Element {
    name: String,
    count: u64,
    properties: Vec<Property>,
    line: usize,
}

impl Element {
    fn find(&self, name: &str) -> Option<(usize, &Property)> {
        self.properties
            .iter()
            .enumerate()
            .find(|(_, p)| p.name == name)
    }

    /// Bytes per item when no property is a list.
    fn fixed_stride(&self) -> Option<usize> {
        self.properties
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(ty) => Some(ty.size()),
                Kind::List { .. } => None,
            })
            .sum()
    }
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Byte offset of the first item.
    body_start: usize,
    /// Line of the first item, for ascii.
    body_line: usize,
}

fn parse_header(bytes: &[u8]) -> Result<Header, Fault> {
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

/// What each vertex property is read into: an index into a vertex's slots.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    X,
    Y,
    Z,
    Nx,
    Ny,
    Nz,
    U,
    V,
}

const SLOTS: usize = 8;

type Slots = [f64; SLOTS];

/// Texture coordinate names in the order they are looked for.
const UV_NAMES: [[&str; 2]; 4] = [
    ["u", "v"],
    ["s", "t"],
    ["texture_u", "texture_v"],
    ["texture_s", "texture_t"],
];

struct VertexPlan {
    /// The role of each property; `None` is skipped.
    roles: Vec<Option<Role>>,
    has_normals: bool,
    has_uvs: bool,
}

struct FacePlan {
    /// Which property holds the polygon's vertex indices.
    list: usize,
    count: Scalar,
    item: Scalar,
}

enum Plan {
    Vertex(VertexPlan),
    Face(FacePlan),
    Skip,
}

fn plan_elements(header: &Header) -> Result<Vec<Plan>, Fault> {
    let mut seen_vertex = false;
    let mut seen_face = false;
    header
        .elements
        .iter()
        .map(|element| {
            let seen = match element.name.as_str() {
                "vertex" => &mut seen_vertex,
                "face" => &mut seen_face,
                _ => return Ok(Plan::Skip),
            };
            if std::mem::replace(seen, true) {
                return Err(Fault::new(
                    Location::Line(element.line),
                    format!("a second `{}` element", element.name),
                ));
            }
            if element.name == "vertex" {
                plan_vertices(element).map(Plan::Vertex)
            } else {
                plan_faces(element).map(Plan::Face)
            }
        })
        .collect()
}

fn plan_vertices(element: &Element) -> Result<VertexPlan, Fault> {
    if element.count > u64::from(u32::MAX) {
        return Err(Fault::new(
            Location::Line(element.line),
            format!(
                "{} vertices are more than 32-bit indices can address",
                element.count
            ),
        ));
    }
    let mut roles = vec![None; element.properties.len()];
    for (name, role) in [("x", Role::X), ("y", Role::Y), ("z", Role::Z)] {
        let Some((i, property)) = element.find(name) else {
            return Err(Fault::new(
                Location::Line(element.line),
                format!("element vertex has no `{name}` property"),
            ));
        };
        if !matches!(property.kind, Kind::Scalar(_)) {
            return Err(Fault::new(
                Location::Line(property.line),
                format!("vertex property `{name}` is a list, not a number"),
            ));
        }
        assign(&mut roles, i, role);
    }
    let scalar = |name: &str| {
        element
            .find(name)
            .filter(|(_, p)| matches!(p.kind, Kind::Scalar(_)))
            .map(|(i, _)| i)
    };
    let normals = [scalar("nx"), scalar("ny"), scalar("nz")];
    let has_normals = normals.iter().all(Option::is_some);
    if has_normals {
        for (i, role) in normals.into_iter().zip([Role::Nx, Role::Ny, Role::Nz]) {
            assign(&mut roles, i.unwrap_or_default(), role);
        }
    }
    let uvs = UV_NAMES
        .iter()
        .find_map(|[u, v]| Some((scalar(u)?, scalar(v)?)));
    if let Some((u, v)) = uvs {
        assign(&mut roles, u, Role::U);
        assign(&mut roles, v, Role::V);
    }
    Ok(VertexPlan {
        roles,
        has_normals,
        has_uvs: uvs.is_some(),
    })
}

fn assign(roles: &mut [Option<Role>], property: usize, role: Role) {
    if let Some(slot) = roles.get_mut(property) {
        *slot = Some(role);
    }
}

fn plan_faces(element: &Element) -> Result<FacePlan, Fault> {
    let found = element
        .find("vertex_indices")
        .or_else(|| element.find("vertex_index"));
    let Some((list, property)) = found else {
        return Err(Fault::new(
            Location::Line(element.line),
            "element face has no `vertex_indices` list",
        ));
    };
    match property.kind {
        Kind::List { count, item } if item.is_integer() => Ok(FacePlan { list, count, item }),
        _ => Err(Fault::new(
            Location::Line(property.line),
            format!("`{}` must be a list of integers", property.name),
        )),
    }
}

/// The values of a PLY body, one after another.
trait Values {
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
struct Block<'a> {
    bytes: &'a [u8],
    /// Byte offset of `bytes` in the file.
    offset: usize,
    order: ByteOrder,
}

struct Binary<'a> {
    bytes: &'a [u8],
    pos: usize,
    order: ByteOrder,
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

struct Ascii<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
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

fn cut_off(location: Location) -> Fault {
    Fault::new(location, "is cut off by the end of the file")
}

/// What the body yields: one object's vertices and triangles.
struct Geometry {
    vertices: Vertices,
    indices: Vec<u32>,
}

#[derive(Default)]
struct Vertices {
    positions: Vec<DVec3>,
    /// As stored, not yet normalised.
    normals: Option<Vec<Vec3>>,
    uvs: Option<Vec<Vec2>>,
}

impl Vertices {
    fn with_capacity(count: usize, plan: &VertexPlan) -> Self {
        Vertices {
            positions: Vec::with_capacity(count),
            normals: plan.has_normals.then(|| Vec::with_capacity(count)),
            uvs: plan.has_uvs.then(|| Vec::with_capacity(count)),
        }
    }

    /// Adds a vertex, or says (as a predicate) which of its values is not finite.
    fn push(&mut self, slots: &Slots) -> Result<(), String> {
        let slot = |role: Role| slots[role as usize];
        let position = DVec3::new(slot(Role::X), slot(Role::Y), slot(Role::Z));
        if !position.is_finite() {
            return Err(format!("has a non-finite position {position}"));
        }
        self.positions.push(position);
        if let Some(normals) = &mut self.normals {
            let normal = DVec3::new(slot(Role::Nx), slot(Role::Ny), slot(Role::Nz));
            normals.push(normal.as_vec3());
        }
        if let Some(uvs) = &mut self.uvs {
            let uv = Vec2::new(slot(Role::U) as f32, slot(Role::V) as f32);
            if !uv.is_finite() {
                return Err(format!("has a non-finite texture coordinate {uv}"));
            }
            uvs.push(uv);
        }
        Ok(())
    }
}

/// Reads the elements in header order; the location is of data left after them.
fn read_body<V: Values>(
    header: &Header,
    plans: &[Plan],
    mut values: V,
) -> Result<(Geometry, Option<Location>), Fault> {
    let vertex_count = header
        .elements
        .iter()
        .find(|e| e.name == "vertex")
        .map_or(0, |e| e.count);
    let mut geometry = Geometry {
        vertices: Vertices::default(),
        indices: Vec::new(),
    };
    for (element, plan) in header.elements.iter().zip(plans) {
        check_count(element, plan, &mut values)?;
        match plan {
            Plan::Vertex(plan) => {
                geometry.vertices = read_vertices(element, plan, &mut values)?;
            }
            Plan::Face(face) => {
                // Faces of fewer than 3 corners are refused, so the bytes left bound
                // the triangles too.
                let least_face = least_item_bytes(element, plan, 3, &values);
                let faces = element.count.min(values.bytes_left() / least_face.max(1));
                let indices = usize::try_from(faces.saturating_mul(3)).unwrap_or_default();
                geometry.indices.reserve(indices);
                read_faces(element, face, vertex_count, &mut values, &mut geometry)?;
            }
            Plan::Skip => skip_element(element, &mut values)?,
        }
    }
    let leftover = values.has_more().then(|| values.location());
    Ok((geometry, leftover))
}

/// The fewest bytes an item can take; `corners` is counted for the face list.
fn least_item_bytes<V: Values>(element: &Element, plan: &Plan, corners: u64, values: &V) -> u64 {
    element
        .properties
        .iter()
        .enumerate()
        .map(|(i, property)| match property.kind {
            Kind::Scalar(ty) => values.least_bytes(ty),
            Kind::List { count, item } => {
                let least_len = match plan {
                    Plan::Face(face) if face.list == i => corners,
                    _ => 0,
                };
                values.least_bytes(count) + least_len * values.least_bytes(item)
            }
        })
        .sum()
}

/// Refuses an element whose items cannot fit in what is left of the file, before
/// anything is reserved for them.
fn check_count<V: Values>(element: &Element, plan: &Plan, values: &mut V) -> Result<(), Fault> {
    let least = least_item_bytes(element, plan, 0, values);
    let bytes_left = values.bytes_left();
    if !element
        .count
        .checked_mul(least)
        .is_some_and(|needed| values.fits(needed))
    {
        return Err(Fault::new(
            values.location(),
            format!(
                "element {} declares {} items of at least {least} bytes each, \
                 but only {bytes_left} bytes remain",
                element.name, element.count
            ),
        ));
    }
    Ok(())
}

fn read_vertices<V: Values>(
    element: &Element,
    plan: &VertexPlan,
    values: &mut V,
) -> Result<Vertices, Fault> {
    // check_count has bounded the count by the bytes left.
    let count = usize::try_from(element.count).unwrap_or_default();
    let mut vertices = Vertices::with_capacity(count, plan);
    if let Some(stride) = element.fixed_stride() {
        if let Some(block) = values.fixed_block(element.count.saturating_mul(stride as u64)) {
            read_vertex_block(&block, stride, &fixed_fields(element, plan), &mut vertices)?;
            return Ok(vertices);
        }
    }
    for vertex in 0..element.count {
        read_vertex(element, plan, values, &mut vertices)
            .map_err(|fault| fault.in_item("vertex", vertex))?;
    }
    Ok(vertices)
}

fn read_vertex<V: Values>(
    element: &Element,
    plan: &VertexPlan,
    values: &mut V,
    vertices: &mut Vertices,
) -> Result<(), Fault> {
    let start = values.location();
    let mut slots = [0.0; SLOTS];
    for (property, role) in element.properties.iter().zip(&plan.roles) {
        match (property.kind, role) {
            (Kind::Scalar(ty), Some(role)) => slots[*role as usize] = values.value(ty)?,
            (kind, _) => skip_property(kind, values)?,
        }
    }
    vertices
        .push(&slots)
        .map_err(|message| Fault::new(start, message))
}

/// A vertex value's place inside a fixed-size binary item.
struct Field {
    role: Role,
    offset: usize,
    ty: Scalar,
}

fn fixed_fields(element: &Element, plan: &VertexPlan) -> Vec<Field> {
    let mut offset = 0;
    let mut fields = Vec::new();
    for (property, role) in element.properties.iter().zip(&plan.roles) {
        if let Kind::Scalar(ty) = property.kind {
            if let Some(role) = *role {
                fields.push(Field { role, offset, ty });
            }
            offset += ty.size();
        }
    }
    fields
}

/// The fast path for the common binary file: every vertex has the same layout, so
/// values are decoded at fixed offsets without walking the properties.
fn read_vertex_block(
    block: &Block,
    stride: usize,
    fields: &[Field],
    vertices: &mut Vertices,
) -> Result<(), Fault> {
    for (vertex, item) in block.bytes.chunks_exact(stride.max(1)).enumerate() {
        let start = Location::Byte((block.offset + vertex * stride) as u64);
        let mut slots = [0.0; SLOTS];
        for field in fields {
            slots[field.role as usize] = item
                .get(field.offset..)
                .and_then(|bytes| field.ty.decode(bytes, block.order))
                .ok_or_else(|| cut_off(start.clone()).in_item("vertex", vertex as u64))?;
        }
        vertices
            .push(&slots)
            .map_err(|message| Fault::new(start, format!("vertex {vertex} {message}")))?;
    }
    Ok(())
}

fn read_faces<V: Values>(
    element: &Element,
    plan: &FacePlan,
    vertex_count: u64,
    values: &mut V,
    geometry: &mut Geometry,
) -> Result<(), Fault> {
    for face in 0..element.count {
        read_face(element, plan, vertex_count, values, &mut geometry.indices)
            .map_err(|fault| fault.in_item("face", face))?;
    }
    Ok(())
}

fn read_face<V: Values>(
    element: &Element,
    plan: &FacePlan,
    vertex_count: u64,
    values: &mut V,
    indices: &mut Vec<u32>,
) -> Result<(), Fault> {
    for (i, property) in element.properties.iter().enumerate() {
        if i == plan.list {
            read_polygon(plan, vertex_count, values, indices)?;
        } else {
            skip_property(property.kind, values)?;
        }
    }
    Ok(())
}

/// Fan-triangulates a polygon: (0, 1, 2), (0, 2, 3), … — exact for the convex
/// polygons PLY writers produce, and it keeps the polygon's winding.
fn read_polygon<V: Values>(
    plan: &FacePlan,
    vertex_count: u64,
    values: &mut V,
    indices: &mut Vec<u32>,
) -> Result<(), Fault> {
    let start = values.location();
    let corners = list_len(plan.count, plan.item, values)?;
    if corners < 3 {
        return Err(Fault::new(
            start,
            format!("has {corners} vertices, fewer than a face needs (3)"),
        ));
    }
    let first = vertex_index(plan.item, vertex_count, values)?;
    let mut previous = vertex_index(plan.item, vertex_count, values)?;
    for _ in 2..corners {
        let next = vertex_index(plan.item, vertex_count, values)?;
        indices.extend_from_slice(&[first, previous, next]);
        previous = next;
    }
    Ok(())
}

fn vertex_index<V: Values>(ty: Scalar, vertex_count: u64, values: &mut V) -> Result<u32, Fault> {
    let start = values.location();
    let index = values.value(ty)?;
    if index < 0.0 {
        return Err(Fault::new(
            start,
            format!("uses negative vertex index {index}"),
        ));
    }
    if index >= vertex_count as f64 {
        return Err(Fault::new(
            start,
            format!("uses vertex {index} but there are {vertex_count} vertices"),
        ));
    }
    Ok(index as u32)
}

/// Reads a list's length and checks that its values can fit in what is left.
fn list_len<V: Values>(count: Scalar, item: Scalar, values: &mut V) -> Result<u64, Fault> {
    let start = values.location();
    let len = values.value(count)?;
    if len < 0.0 {
        return Err(Fault::new(
            start,
            format!("has a negative list length {len}"),
        ));
    }
    let len = len as u64;
    let bytes_left = values.bytes_left();
    if !len
        .checked_mul(values.least_bytes(item))
        .is_some_and(|needed| values.fits(needed))
    {
        return Err(Fault::new(
            start,
            format!("lists {len} values but only {bytes_left} bytes remain"),
        ));
    }
    Ok(len)
}

fn skip_property<V: Values>(kind: Kind, values: &mut V) -> Result<(), Fault> {
    match kind {
        Kind::Scalar(ty) => values.skip(ty, 1),
        Kind::List { count, item } => {
            let len = list_len(count, item, values)?;
            values.skip(item, len)
        }
    }
}

fn skip_element<V: Values>(element: &Element, values: &mut V) -> Result<(), Fault> {
    if element.properties.is_empty() {
        return Ok(());
    }
    if let Some(stride) = element.fixed_stride() {
        if values
            .fixed_block(element.count.saturating_mul(stride as u64))
            .is_some()
        {
            return Ok(());
        }
    }
    for item in 0..element.count {
        for property in &element.properties {
            skip_property(property.kind, values)
                .map_err(|fault| fault.in_item(&element.name, item))?;
        }
    }
    Ok(())
}

fn object_name(path: &Path) -> String {
    path.file_stem()
        .map_or_else(|| "ply".to_owned(), |s| s.to_string_lossy().into_owned())
}

fn into_builder(geometry: Geometry, name: String) -> Result<SceneBuilder, Fault> {
    let Geometry { vertices, indices } = geometry;
    let triangle_count = u32::try_from(indices.len() / 3).map_err(|_| {
        Fault::new(
            Location::File,
            "has more triangles than 32-bit counts can hold",
        )
    })?;
    let normals = unit_normals(&vertices.positions, &indices, vertices.normals);
    let mut builder = SceneBuilder::default();
    let material = builder.add_material(Material::named("default"));
    builder.objects.push(RawObject {
        positions: vertices.positions,
        normals: Some(normals),
        uvs: vertices.uvs,
        indices,
        material_ranges: vec![MaterialRange {
            material,
            first_triangle: 0,
            triangle_count,
        }],
        ..RawObject::named(name)
    });
    Ok(builder)
}

/// The file's normals, normalised; where a file has none, or a zero or non-finite
/// one, smooth normals computed from the faces instead.
fn unit_normals(positions: &[DVec3], indices: &[u32], stored: Option<Vec<Vec3>>) -> Vec<Vec3> {
    let Some(stored) = stored else {
        return smooth_normals(positions, indices);
    };
    let mut smooth: Option<Vec<Vec3>> = None;
    stored
        .iter()
        .enumerate()
        .map(|(i, normal)| {
            normal.try_normalize().unwrap_or_else(|| {
                let smooth = smooth.get_or_insert_with(|| smooth_normals(positions, indices));
                smooth.get(i).copied().unwrap_or(Vec3::Y)
            })
        })
        .collect()
}

/// Computed relative to the first vertex so georeferenced coordinates keep their
/// precision when narrowed to f32.
fn smooth_normals(positions: &[DVec3], indices: &[u32]) -> Vec<Vec3> {
    let anchor = positions.first().copied().unwrap_or_default();
    let local: Vec<Vec3> = positions.iter().map(|&p| (p - anchor).as_vec3()).collect();
    vertex_normals(&local, indices)
}
