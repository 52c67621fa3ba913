//! Reads vertices and faces into one object's geometry and skips every other element.

use meshwalk_geom::{DVec3, Vec2, Vec3};

use super::header::{Element, Fault, Header, Kind, Scalar};
use super::plan::{FacePlan, Plan, Role, Slots, VertexPlan, SLOTS};
use super::values::{cut_off, Block, Values};
use crate::Location;

/// What the body yields: one object's vertices and triangles.
pub(super) struct Geometry {
    pub(super) vertices: Vertices,
    pub(super) indices: Vec<u32>,
}

#[derive(Default)]
pub(super) struct Vertices {
    pub(super) positions: Vec<DVec3>,
    /// As stored, not yet normalised.
    pub(super) normals: Option<Vec<Vec3>>,
    pub(super) uvs: Option<Vec<Vec2>>,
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
        // Stored as f32 in the end (after recentring, which only shrinks values), as the
        // OBJ reader checks too; else the scene's last check said "not finite", nowhere.
        if position.abs().max_element() > f64::from(f32::MAX) {
            let [x, y, z] = position.to_array();
            return Err(format!(
                "has a position ({x:e}, {y:e}, {z:e}) beyond f32's range"
            ));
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
pub(super) fn read_body<V: Values>(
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
