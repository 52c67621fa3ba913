//! Wavefront OBJ: the format campus models most often arrive in.
//!
//! What becomes what:
//! - `o` and `g` start objects (a building per group is the common export); a name seen
//!   again continues its object, so a building split by a later `g` stays one thing.
//!   Faces before any `o`/`g` go to an object named after the file.
//! - `usemtl` starts a material range; `mtllib` names MTL files read through the asset
//!   source (missing or refused libraries are warnings, not failures).
//! - Faces are fan-triangulated; indices may be negative (relative to the elements read
//!   *so far*, which is what the spec says and what trimesh gets wrong).
//! - OBJ indexes positions, UVs and normals separately; each distinct (position, uv,
//!   normal) corner becomes one vertex of its object.
//!
//! A forward reference (a face naming a vertex defined later in the file) is an error:
//! the spec does not allow it and resolving it would need a second pass.

use std::borrow::Cow;
use std::collections::{HashMap, HashSet};

use ahash::AHashMap;

use meshwalk_geom::{DVec3, Vec2, Vec3};
use meshwalk_mesh::{vertex_normals, Material, MaterialRange, RawObject, SceneBuilder};

use crate::decimal::parse_f64;
use crate::{mtl, Built, Context, Diagnostic, Location};

pub(crate) fn parse(bytes: &[u8], context: &mut Context) -> Built {
    // Checked once for the whole file; bytes that are not UTF-8 read as U+FFFD. The
    // strict check goes first: its ASCII fast path is several times quicker than the
    // lossy one's (17M of the 217M instructions reading the bunny took).
    let text = match std::str::from_utf8(bytes) {
        Ok(text) => Cow::Borrowed(text),
        Err(_) => String::from_utf8_lossy(bytes),
    };
    let mut reader = ObjReader::new(context);
    for (number, line) in logical_lines(&text) {
        reader.line = number;
        reader.statement(&line)?;
    }
    Ok(reader.finish())
}

/// Lines joined across trailing-backslash continuations, numbered by their first
/// physical line; borrowed from `text` unless they continue. A file without a line feed
/// but with carriage returns ends its lines with those (classic Mac OS): read by line
/// feeds, it was one line, and "contained no triangles".
fn logical_lines(text: &str) -> impl Iterator<Item = (usize, Cow<'_, str>)> + '_ {
    let end = if !text.contains('\n') && text.contains('\r') {
        '\r'
    } else {
        '\n'
    };
    let mut physical = text.split(end).enumerate();
    std::iter::from_fn(move || {
        let (index, first) = physical.next()?;
        if !first.trim_end().ends_with('\\') {
            return Some((index + 1, Cow::Borrowed(first)));
        }
        let mut line = first.to_owned();
        while line.trim_end().ends_with('\\') {
            let trimmed = line.trim_end().len() - 1;
            line.truncate(trimmed);
            match physical.next() {
                Some((_, next)) => line.push_str(next),
                None => break,
            }
        }
        Some((index + 1, Cow::Owned(line)))
    })
}

/// A face corner's indices into the file's position, UV and normal lists.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct Corner {
    position: u32,
    uv: Option<u32>,
    normal: Option<u32>,
}

/// An object being assembled; becomes a [`RawObject`] at the end.
struct ObjectBuild {
    object: RawObject,
    /// Each distinct corner's vertex. aHash rather than std's SipHash: hashing the
    /// corners was 85M of the 311M instructions reading the bunny took, and aHash's keys
    /// are as random, so a file still cannot be made to collide.
    corners: AHashMap<Corner, u32>,
    uvs: Vec<Option<Vec2>>,
    normals: Vec<Option<Vec3>>,
}

impl ObjectBuild {
    fn new(name: String) -> Self {
        ObjectBuild {
            object: RawObject::named(name),
            corners: AHashMap::default(),
            uvs: Vec::new(),
            normals: Vec::new(),
        }
    }
}

/// `ObjReader::position_vertex`'s user for a position no plain corner used yet.
const NO_OBJECT: u32 = u32::MAX;

struct ObjReader<'c, 'a> {
    context: &'c mut Context<'a>,
    line: usize,
    positions: Vec<DVec3>,
    /// For each position, the object whose plain corner (`f 1 2 3`: no UV, no normal)
    /// used it last and that corner's vertex there: looked up before the object's
    /// corner map, which it caches. Most files' corners are plain, a position's corners
    /// come from one object, and hashing every corner had cost a sixth of reading one.
    position_vertex: Vec<(u32, u32)>,
    uvs: Vec<Vec2>,
    /// Unit normals; a zero vector marks a `vn 0 0 0`, replaced by a computed normal.
    normals: Vec<Vec3>,
    builder: SceneBuilder,
    materials_by_name: HashMap<String, u32>,
    /// The `mtllib` lines read so far: a library named again adds nothing (the first
    /// definition of a material wins), and reading it again for every line made a file
    /// that names one 5,000 times read it 5,000 times.
    libraries_named: HashSet<String>,
    objects: Vec<ObjectBuild>,
    objects_by_name: HashMap<String, usize>,
    current_name: Option<String>,
    current_object: Option<usize>,
    current_material: Option<u32>,
    default_material: Option<u32>,
    /// Reused per face so a million faces do not allocate a million vectors.
    face_scratch: Vec<u32>,
}

impl<'c, 'a> ObjReader<'c, 'a> {
    fn new(context: &'c mut Context<'a>) -> Self {
        ObjReader {
            context,
            line: 0,
            positions: Vec::new(),
            position_vertex: Vec::new(),
            uvs: Vec::new(),
            normals: Vec::new(),
            builder: SceneBuilder::default(),
            materials_by_name: HashMap::new(),
            libraries_named: HashSet::new(),
            objects: Vec::new(),
            objects_by_name: HashMap::new(),
            current_name: None,
            current_object: None,
            current_material: None,
            default_material: None,
            face_scratch: Vec::new(),
        }
    }

    fn error(&self, message: impl Into<String>) -> Diagnostic {
        self.context.error(Location::Line(self.line), message)
    }

    fn statement(&mut self, line: &str) -> Result<(), Diagnostic> {
        let line = line.trim();
        let (keyword, rest) = line
            .split_once(|c: char| c.is_ascii_whitespace())
            .map_or((line, ""), |(k, r)| (k, r.trim()));
        match keyword {
            "v" => {
                let [x, y, z] = self.numbers::<3>("v", rest, 3)?;
                self.positions.push(DVec3::new(x, y, z));
                self.position_vertex.push((NO_OBJECT, 0));
            }
            "vt" => {
                let [u, v] = self.numbers::<2>("vt", rest, 1)?;
                self.uvs.push(Vec2::new(u as f32, v as f32));
            }
            "vn" => {
                let [x, y, z] = self.numbers::<3>("vn", rest, 3)?;
                let normal = DVec3::new(x, y, z).as_vec3();
                self.normals
                    .push(normal.try_normalize().unwrap_or(Vec3::ZERO));
            }
            "f" => self.face(rest)?,
            "o" | "g" => {
                // `g a b` puts the faces in two groups; one object named by both is the
                // closest a scene of distinct objects can come.
                let name = words(rest).collect::<Vec<_>>().join(" ");
                self.current_name = (!name.is_empty()).then_some(name);
                self.current_object = None;
            }
            "usemtl" => self.current_material = Some(self.material_named(rest)),
            "mtllib" => self.material_libraries(rest),
            _ => {}
        }
        Ok(())
    }

    /// Parses `N` numbers, of which the first `required` must be present (the others
    /// default to 0); further values (a `w`, vertex colours) are ignored.
    fn numbers<const N: usize>(
        &self,
        keyword: &str,
        rest: &str,
        required: usize,
    ) -> Result<[f64; N], Diagnostic> {
        let mut values = [0.0; N];
        let mut tokens = words(rest);
        for (i, value) in values.iter_mut().enumerate() {
            let Some(token) = tokens.next() else {
                if i < required {
                    return Err(self.error(format!("`{keyword}` needs {required} numbers")));
                }
                break;
            };
            *value =
                parse_f64(token).map_err(|_| self.error(format!("`{token}` is not a number")))?;
            if !value.is_finite() {
                return Err(self.error(format!("`{token}` is not a finite number")));
            }
            // Stored as f32 in the end (after recentring, which only shrinks values).
            if value.abs() > f64::from(f32::MAX) {
                return Err(self.error(format!("`{token}` is out of range")));
            }
        }
        Ok(values)
    }

    fn face(&mut self, rest: &str) -> Result<(), Diagnostic> {
        let object = self.object_for_faces();
        let mut corners = std::mem::take(&mut self.face_scratch);
        corners.clear();
        for token in words(rest) {
            let corner = self.corner(token)?;
            corners.push(self.vertex(object, corner));
        }
        if corners.len() < 3 {
            return Err(self.error(format!(
                "a face needs at least 3 vertices, this one has {}",
                corners.len()
            )));
        }
        let material = self.face_material();
        let build = &mut self.objects[object].object;
        for i in 1..corners.len() - 1 {
            build
                .indices
                .extend([corners[0], corners[i], corners[i + 1]]);
            extend_material_ranges(&mut build.material_ranges, material);
        }
        self.face_scratch = corners;
        Ok(())
    }

    /// Parses `v`, `v/vt`, `v//vn` or `v/vt/vn`.
    fn corner(&self, token: &str) -> Result<Corner, Diagnostic> {
        let mut parts = slash_parts(token);
        let position = parts.next().unwrap_or("");
        let uv = parts.next().filter(|s| !s.is_empty());
        let normal = parts.next().filter(|s| !s.is_empty());
        if parts.next().is_some() {
            return Err(self.error(format!("`{token}` is not a face vertex")));
        }
        Ok(Corner {
            position: self.resolve(position, self.positions.len(), "vertex")?,
            uv: uv
                .map(|s| self.resolve(s, self.uvs.len(), "texture coordinate"))
                .transpose()?,
            normal: normal
                .map(|s| self.resolve(s, self.normals.len(), "normal"))
                .transpose()?,
        })
    }

    /// Turns a 1-based or negative (relative) OBJ index into a 0-based one.
    fn resolve(&self, token: &str, defined: usize, what: &str) -> Result<u32, Diagnostic> {
        let index = match plain_index(token) {
            Some(index) => index,
            None => token
                .parse::<i64>()
                .map_err(|_| self.error(format!("`{token}` is not a {what} index")))?,
        };
        let resolved = match index {
            0 => {
                return Err(self.error(format!(
                    "{what} index 0 is not valid (OBJ indices start at 1)"
                )))
            }
            i if i > 0 => i - 1,
            i => defined as i64 + i,
        };
        if resolved < 0 || resolved >= defined as i64 {
            return Err(self.error(format!(
                "{what} index {index} is out of range: {defined} defined so far"
            )));
        }
        Ok(resolved as u32)
    }

    fn vertex(&mut self, object: usize, corner: Corner) -> u32 {
        // The object as `position_vertex` records it, if the corner is plain.
        let plain_user = (u32::try_from(object).ok())
            .filter(|&user| user != NO_OBJECT && corner.uv.is_none() && corner.normal.is_none());
        let slot = corner.position as usize;
        if let Some(user) = plain_user {
            let (last_user, vertex) = self.position_vertex[slot];
            if last_user == user {
                return vertex;
            }
        }
        let build = &mut self.objects[object];
        let fresh = build.object.positions.len() as u32;
        let vertex = *build.corners.entry(corner).or_insert(fresh);
        if let Some(user) = plain_user {
            self.position_vertex[slot] = (user, vertex);
        }
        if vertex != fresh {
            return vertex;
        }
        build
            .object
            .positions
            .push(self.positions[corner.position as usize]);
        build.uvs.push(corner.uv.map(|i| self.uvs[i as usize]));
        build
            .normals
            .push(corner.normal.map(|i| self.normals[i as usize]));
        vertex
    }

    fn object_for_faces(&mut self) -> usize {
        if let Some(object) = self.current_object {
            return object;
        }
        let name = self
            .current_name
            .clone()
            .unwrap_or_else(|| file_stem(self.context));
        let object = match self.objects_by_name.get(&name) {
            Some(&object) => object,
            None => {
                self.objects.push(ObjectBuild::new(name.clone()));
                self.objects_by_name.insert(name, self.objects.len() - 1);
                self.objects.len() - 1
            }
        };
        self.current_object = Some(object);
        object
    }

    fn face_material(&mut self) -> u32 {
        if let Some(material) = self.current_material {
            return material;
        }
        *self
            .default_material
            .get_or_insert_with(|| self.builder.add_material(Material::named("default")))
    }

    /// The index of the material `name`, creating a plain one (with a warning) when no
    /// library defined it: the faces keep their grouping even without the MTL.
    fn material_named(&mut self, name: &str) -> u32 {
        if let Some(&material) = self.materials_by_name.get(name) {
            return material;
        }
        self.context.warn(
            Location::Line(self.line),
            format!("material `{name}` is not defined by any loaded MTL library"),
        );
        let material = self.builder.add_material(Material::named(name));
        self.materials_by_name.insert(name.to_string(), material);
        material
    }

    fn material_libraries(&mut self, rest: &str) {
        if self.libraries_named.contains(rest) {
            return;
        }
        // Names may contain spaces; most files name one library, so try the whole rest
        // of the line first and only then split it.
        if self.context.assets.locate(rest).is_ok() || !rest.contains(' ') {
            self.material_library(rest);
        } else {
            for name in words(rest) {
                self.material_library(name);
            }
            self.libraries_named.insert(rest.to_owned());
        }
    }

    fn material_library(&mut self, reference: &str) {
        if !self.libraries_named.insert(reference.to_owned()) {
            return;
        }
        let location = Location::Line(self.line);
        let (path, bytes) = match self.context.assets.read(reference) {
            Ok(found) => found,
            Err(refusal) => {
                let message =
                    format!("material library `{reference}` {refusal}; using plain materials");
                self.context.warn(location, message);
                return;
            }
        };
        for material in mtl::parse(&bytes, &path, reference, self.context) {
            if !self.materials_by_name.contains_key(&material.name) {
                let name = material.name.clone();
                let index = self.builder.add_material(material);
                self.materials_by_name.insert(name, index);
            }
        }
    }

    fn finish(mut self) -> SceneBuilder {
        self.builder.objects = self.objects.into_iter().map(finish_object).collect();
        self.builder
    }
}

/// `s` split at ASCII whitespace, as `str::split_ascii_whitespace` splits it, but
/// scanning bytes: std's decodes chars through a filtered split. Cutting at ASCII bytes
/// keeps every token valid UTF-8 (no multi-byte sequence contains one). With
/// [`slash_parts`], [`plain_index`] and the strict UTF-8 check, reading the bunny went
/// from 217M to 168M instructions.
fn words(s: &str) -> impl Iterator<Item = &str> {
    let bytes = s.as_bytes();
    let mut at = 0;
    std::iter::from_fn(move || {
        while at < bytes.len() && bytes[at].is_ascii_whitespace() {
            at += 1;
        }
        let start = at;
        while at < bytes.len() && !bytes[at].is_ascii_whitespace() {
            at += 1;
        }
        (start < at).then(|| &s[start..at])
    })
}

/// `token` split at '/', as `str::split('/')` splits it, scanning bytes: std's searches
/// each piece with memchr, which costs more on corners a few bytes long than the search.
fn slash_parts(token: &str) -> impl Iterator<Item = &str> {
    let mut rest = Some(token);
    std::iter::from_fn(move || {
        let piece = rest?;
        match piece.bytes().position(|b| b == b'/') {
            Some(slash) => {
                rest = Some(&piece[slash + 1..]);
                Some(&piece[..slash])
            }
            None => {
                rest = None;
                Some(piece)
            }
        }
    })
}

/// The value of an index written as plain digits (what nearly every face corner is),
/// without std's general integer parsing; `None` for anything else (a sign, a
/// non-digit, more digits than certainly fit), which that parsing then reads or refuses.
fn plain_index(token: &str) -> Option<i64> {
    if token.is_empty() || token.len() > 18 {
        return None;
    }
    let mut index = 0;
    for &byte in token.as_bytes() {
        let digit = byte.wrapping_sub(b'0');
        if digit > 9 {
            return None;
        }
        index = 10 * index + i64::from(digit);
    }
    Some(index)
}

fn file_stem(context: &Context) -> String {
    context
        .path
        .file_stem()
        .map_or_else(|| "object".into(), |s| s.to_string_lossy().into_owned())
}

fn extend_material_ranges(ranges: &mut Vec<MaterialRange>, material: u32) {
    match ranges.last_mut() {
        Some(last) if last.material == material => last.triangle_count += 1,
        last => {
            let first_triangle = last.map_or(0, |r| r.first_triangle + r.triangle_count);
            ranges.push(MaterialRange {
                material,
                first_triangle,
                triangle_count: 1,
            });
        }
    }
}

/// Vertices that had no UV get (0, 0); vertices with no (or a zero) normal get the
/// smooth normal of their faces, so an attribute is either on every vertex or on none.
fn finish_object(build: ObjectBuild) -> RawObject {
    let mut object = build.object;
    if build.uvs.iter().any(Option::is_some) {
        object.uvs = Some(
            build
                .uvs
                .iter()
                .map(|uv| uv.unwrap_or(Vec2::ZERO))
                .collect(),
        );
    }
    if build.normals.iter().any(Option::is_some) {
        let missing = |n: &Option<Vec3>| n.is_none_or(|n| n == Vec3::ZERO);
        let computed = if build.normals.iter().any(missing) {
            // Relative to a vertex of the object, so georeferenced coordinates keep
            // their precision in f32.
            let base = object.positions.first().copied().unwrap_or_default();
            let positions: Vec<Vec3> = object
                .positions
                .iter()
                .map(|&p| (p - base).as_vec3())
                .collect();
            vertex_normals(&positions, &object.indices)
        } else {
            Vec::new()
        };
        let normals = build.normals.iter().enumerate().map(|(i, n)| match n {
            Some(n) if *n != Vec3::ZERO => *n,
            _ => computed[i],
        });
        object.normals = Some(normals.collect());
    }
    object
}
