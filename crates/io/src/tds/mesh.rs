//! Named objects (0x4000) and their triangle meshes (0x4100).

use meshwalk_geom::{DVec3, Vec2};
use meshwalk_mesh::{MaterialRange, RawObject, SceneBuilder};

use super::chunk::{Chunk, Read};
use super::material::Palette;
use super::smoothing::{split_by_smoothing, MAX_MASKS_PER_VERTEX};
use crate::{Context, Location};

const TRI_MESH: u16 = 0x4100;
const VERTICES: u16 = 0x4110;
const FACES: u16 = 0x4120;
const FACE_MATERIALS: u16 = 0x4130;
const UVS: u16 = 0x4140;
const SMOOTHING: u16 = 0x4150;
const LOCAL_MATRIX: u16 = 0x4160;

/// A triangle mesh as the file has it, before material names are resolved.
#[derive(Default)]
struct TriMesh {
    positions: Vec<DVec3>,
    /// Texture coordinates and the chunk they came from.
    uvs: Option<(Vec<Vec2>, Location)>,
    faces: Vec<[u32; 3]>,
    groups: Vec<MaterialGroup>,
    /// One smoothing mask per face, when the file has them, and their chunk.
    smoothing: Option<(Vec<u32>, Location)>,
}

/// A face material group (0x4130): the faces drawn with one material.
struct MaterialGroup {
    material: String,
    /// Indices into the mesh's faces, each checked to be in range.
    faces: Vec<u16>,
    location: Location,
}

/// Adds one object per triangle mesh in a named object chunk; lights and cameras have
/// none and add nothing.
pub(super) fn parse_object(
    chunk: Chunk,
    palette: &mut Palette,
    builder: &mut SceneBuilder,
    context: &mut Context,
) -> Read<()> {
    let mut fields = chunk.fields();
    let name = fields.name("object name")?;
    for child in fields.children() {
        let child = child?;
        if child.id == TRI_MESH {
            let mut mesh = parse_tri_mesh(child)?;
            drop_mismatched_uvs(&mut mesh, &name, context);
            let object = assemble(name.clone(), mesh, palette, builder, context);
            builder.objects.push(object);
        }
    }
    Ok(())
}

fn parse_tri_mesh(chunk: Chunk) -> Read<TriMesh> {
    let mut mesh = TriMesh::default();
    let mut faces_chunk = None;
    for child in chunk.children() {
        let child = child?;
        match child.id {
            VERTICES => mesh.positions = vertices(child)?,
            FACES => {
                parse_faces(child, &mut mesh)?;
                faces_chunk = Some(child);
            }
            UVS => mesh.uvs = Some((uvs(child)?, child.location())),
            LOCAL_MATRIX => local_matrix(child)?,
            _ => {}
        }
    }
    if let Some(faces_chunk) = faces_chunk {
        check_face_vertices(&mesh, faces_chunk)?;
    }
    Ok(mesh)
}

fn vertices(chunk: Chunk) -> Read<Vec<DVec3>> {
    let mut fields = chunk.fields();
    let count = fields.count(12, "vertices")?;
    let mut positions = Vec::with_capacity(count);
    for vertex in 0..count {
        let xyz = [0; 3].map(|_| fields.f32("vertex coordinate"));
        let [x, y, z] = finite(chunk, xyz, || format!("vertex {vertex}"))?;
        positions.push(DVec3::new(f64::from(x), f64::from(y), f64::from(z)));
    }
    Ok(positions)
}

fn uvs(chunk: Chunk) -> Read<Vec<Vec2>> {
    let mut fields = chunk.fields();
    let count = fields.count(8, "texture coordinates")?;
    let mut uvs = Vec::with_capacity(count);
    for vertex in 0..count {
        let uv = [0; 2].map(|_| fields.f32("texture coordinate"));
        let [u, v] = finite(chunk, uv, || format!("texture coordinate {vertex}"))?;
        uvs.push(Vec2::new(u, v));
    }
    Ok(uvs)
}

/// The values read, or a fault naming the item when one of them is NaN or infinite.
fn finite<const N: usize>(
    chunk: Chunk,
    values: [Read<f32>; N],
    item: impl Fn() -> String,
) -> Read<[f32; N]> {
    let mut finite = [0.0; N];
    for (slot, value) in finite.iter_mut().zip(values) {
        *slot = value?;
    }
    if finite.iter().any(|v| !v.is_finite()) {
        let values: Vec<String> = finite.iter().map(f32::to_string).collect();
        let message = format!("{} is ({}), not finite", item(), values.join(", "));
        return Err(chunk.fault(message));
    }
    Ok(finite)
}

/// The object's local frame at export time (a 3×3 rotation-scale, then the origin).
/// 3DS stores mesh vertices already in the scene frame, so meshwalk does not apply it;
/// it is still read so that a damaged one (too short, not finite) is reported.
fn local_matrix(chunk: Chunk) -> Read<()> {
    let mut fields = chunk.fields();
    for _ in 0..12 {
        fields.finite_f32("local matrix entry")?;
    }
    Ok(())
}

/// The face list (0x4120) and the chunks nested in it: material groups and smoothing.
fn parse_faces(chunk: Chunk, mesh: &mut TriMesh) -> Read<()> {
    let mut fields = chunk.fields();
    let count = fields.count(8, "faces")?;
    // A second face list replaces the first, with the groups and masks that index it.
    mesh.groups.clear();
    mesh.smoothing = None;
    mesh.faces = Vec::with_capacity(count);
    for _ in 0..count {
        let a = fields.u16("face vertex")?;
        let b = fields.u16("face vertex")?;
        let c = fields.u16("face vertex")?;
        // Edge visibility and UV wrap flags: nothing a viewer draws.
        fields.u16("face flags")?;
        mesh.faces.push([a, b, c].map(u32::from));
    }
    for child in fields.children() {
        let child = child?;
        match child.id {
            FACE_MATERIALS => mesh.groups.push(material_group(child, count)?),
            SMOOTHING => mesh.smoothing = Some((smoothing_masks(child, count)?, child.location())),
            _ => {}
        }
    }
    Ok(())
}

fn material_group(chunk: Chunk, face_count: usize) -> Read<MaterialGroup> {
    let mut fields = chunk.fields();
    let material = fields.name("material name")?;
    let count = fields.count(2, "face indices")?;
    let mut faces = Vec::with_capacity(count);
    for _ in 0..count {
        let face = fields.u16("face index")?;
        if usize::from(face) >= face_count {
            return Err(chunk.fault(format!(
                "material group '{material}' lists face {face} but the mesh has {face_count} faces"
            )));
        }
        faces.push(face);
    }
    Ok(MaterialGroup {
        material,
        faces,
        location: chunk.location(),
    })
}

fn smoothing_masks(chunk: Chunk, face_count: usize) -> Read<Vec<u32>> {
    // The chunk has no count: one u32 per face of the enclosing face list.
    if chunk.body.len() < face_count * 4 {
        return Err(chunk.fault(format!(
            "holds {} bytes, too few for the smoothing masks of {face_count} faces",
            chunk.body.len()
        )));
    }
    let mut fields = chunk.fields();
    (0..face_count)
        .map(|_| fields.u32("smoothing mask"))
        .collect()
}

fn check_face_vertices(mesh: &TriMesh, faces_chunk: Chunk) -> Read<()> {
    let vertex_count = mesh.positions.len();
    for (face, corners) in mesh.faces.iter().enumerate() {
        if let Some(&vertex) = corners.iter().find(|&&v| v as usize >= vertex_count) {
            return Err(faces_chunk.fault(format!(
                "face {face} uses vertex {vertex} but the mesh has {vertex_count} vertices"
            )));
        }
    }
    Ok(())
}

/// UVs that do not match the vertices one to one cannot be attached to them. The
/// geometry is still sound, so this is a warning and the object loads untextured:
/// on a walkthrough an untextured wall beats a missing building.
fn drop_mismatched_uvs(mesh: &mut TriMesh, object: &str, context: &mut Context) {
    let Some((uvs, location)) = &mesh.uvs else {
        return;
    };
    if uvs.len() != mesh.positions.len() {
        let message = format!(
            "object '{object}' has {} texture coordinates for {} vertices; its texture coordinates are dropped",
            uvs.len(),
            mesh.positions.len()
        );
        context.warn(location.clone(), message);
        mesh.uvs = None;
    }
}

/// Orders the faces by material so that each material is one range, then splits
/// vertices by smoothing group.
fn assemble(
    name: String,
    mesh: TriMesh,
    palette: &mut Palette,
    builder: &mut SceneBuilder,
    context: &mut Context,
) -> RawObject {
    let face_materials = face_materials(&mesh, palette, builder, context);
    let mut order: Vec<usize> = (0..mesh.faces.len()).collect();
    order.sort_by_key(|&face| face_materials[face]);
    let material_ranges = material_ranges(order.iter().map(|&face| face_materials[face]));
    let faces: Vec<[u32; 3]> = order.iter().map(|&face| mesh.faces[face]).collect();
    let mut uvs = mesh.uvs.map(|(uvs, _)| uvs);
    let mut object = RawObject {
        material_ranges,
        ..RawObject::named(name)
    };
    match mesh.smoothing {
        Some((masks, location)) => {
            let masks: Vec<u32> = order.iter().map(|&face| masks[face]).collect();
            let smoothed = split_by_smoothing(&mesh.positions, &faces, &masks);
            if smoothed.crowded_vertices > 0 {
                let message = format!(
                    "object '{}' has vertices where more than {MAX_MASKS_PER_VERTEX} smoothing masks meet ({} of them); there, faces blend only with faces of the same mask",
                    object.name, smoothed.crowded_vertices
                );
                context.warn(location, message);
            }
            let sources = &smoothed.source_vertex;
            object.positions = sources
                .iter()
                .map(|&v| mesh.positions[v as usize])
                .collect();
            uvs = uvs.map(|uvs| sources.iter().map(|&v| uvs[v as usize]).collect());
            object.normals = Some(smoothed.normals);
            object.indices = smoothed.indices;
        }
        // Without smoothing groups the file says nothing about normals; leave them to
        // whoever draws the mesh rather than guess.
        None => {
            object.positions = mesh.positions;
            object.indices = faces.into_iter().flatten().collect();
        }
    }
    object.uvs = uvs;
    object
}

/// The material index of every face: its group's, the last group listing it winning,
/// or the default material for faces that no group lists.
fn face_materials(
    mesh: &TriMesh,
    palette: &mut Palette,
    builder: &mut SceneBuilder,
    context: &mut Context,
) -> Vec<u32> {
    let mut materials = vec![None; mesh.faces.len()];
    for group in &mesh.groups {
        let location = group.location.clone();
        let material = palette.resolve(&group.material, location, builder, context);
        for &face in &group.faces {
            materials[usize::from(face)] = Some(material);
        }
    }
    materials
        .into_iter()
        .map(|material| material.unwrap_or_else(|| palette.default_material(builder)))
        .collect()
}

fn material_ranges(materials: impl Iterator<Item = u32>) -> Vec<MaterialRange> {
    let mut ranges: Vec<MaterialRange> = Vec::new();
    for (triangle, material) in materials.enumerate() {
        match ranges.last_mut() {
            Some(last) if last.material == material => last.triangle_count += 1,
            _ => ranges.push(MaterialRange {
                material,
                first_triangle: triangle as u32,
                triangle_count: 1,
            }),
        }
    }
    ranges
}
