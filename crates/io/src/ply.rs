//! Stanford PLY: an ascii header that declares elements and their properties, then the
//! elements' items in order, as ascii text or binary of either byte order.
//!
//! Only `vertex` (x, y, z, optional normals and texture coordinates) and `face` (the
//! `vertex_indices` or `vertex_index` list) are read; every other element and property
//! is skipped, which in binary means walking its list properties item by item. Header
//! counts are checked against the bytes that remain before anything is reserved, so a
//! header that lies costs an error, not memory.

mod body;
mod header;
mod plan;
mod values;

use std::path::Path;

use meshwalk_geom::{DVec3, Vec3};
use meshwalk_mesh::{vertex_normals, Material, MaterialRange, RawObject, SceneBuilder};

use self::body::{read_body, Geometry};
use self::header::{parse_header, Encoding, Fault};
use self::plan::plan_elements;
use self::values::{Ascii, Binary};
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
    let (geometry, leftover) = parsed.map_err(|f| context.fail(f))?;
    if let Some(location) = leftover {
        context.warn(location, "data after the last element is ignored");
    }
    into_builder(geometry, object_name(context.path)).map_err(|f| context.fail(f))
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
