//! A mesh node's primitives, merged into one object: one material range per primitive,
//! vertices shared where primitives share their vertex accessors.

use std::collections::HashMap;

use ::gltf::json;
use json::mesh::{Mode, Semantic};
use json::validation::Checked;
use meshwalk_geom::{DVec3, Vec2, Vec3};
use meshwalk_mesh::{vertex_normals, Material, MaterialRange, RawObject, SceneBuilder};

use super::accessor::{read_indices, read_vectors};
use super::buffers::Buffers;
use super::nodes::MeshNode;
use crate::{Context, Diagnostic, Location};

/// The geometry of mesh `mesh` (of node `node`, for the error), its primitives merged
/// into one object that [`place`] names and places; primitives without a material get
/// the scene's "default" material, created the first time one is needed.
pub(super) fn mesh_object(
    root: &json::Root,
    buffers: &mut Buffers,
    (node, mesh): (usize, usize),
    builder: &mut SceneBuilder,
    default_material: &mut Option<u32>,
    context: &mut Context,
) -> Result<RawObject, Diagnostic> {
    let primitives = &mesh_of(root, node, mesh, context)?.primitives;
    let mut merged = Merged::default();
    for (index, primitive) in primitives.iter().enumerate() {
        let here = Location::Item(format!("mesh {mesh} primitive {index}"));
        let material = match primitive.material {
            Some(m) if (m.value()) < builder.materials.len() => m.value() as u32,
            _ => *default_material
                .get_or_insert_with(|| builder.add_material(Material::named("default"))),
        };
        merged.add(buffers, primitive, material, here, context)?;
    }
    Ok(merged.into_object(String::new()))
}

/// Mesh `mesh`, which node `node` names.
pub(super) fn mesh_of<'a>(
    root: &'a json::Root,
    node: usize,
    mesh: usize,
    context: &Context,
) -> Result<&'a json::Mesh, Diagnostic> {
    root.meshes.get(mesh).ok_or_else(|| {
        context.error(
            Location::Item(format!("node {node}")),
            format!("mesh {mesh} does not exist"),
        )
    })
}

/// `geometry` (its mesh's, from [`mesh_object`]) as the object of node `placed`: its
/// name (the node's, else the mesh's), transform and extras.
pub(super) fn place(root: &json::Root, placed: &MeshNode, mut geometry: RawObject) -> RawObject {
    let node = root.nodes.get(placed.node);
    geometry.name = node
        .and_then(|n| n.name.clone())
        .or_else(|| root.meshes.get(placed.mesh).and_then(|m| m.name.clone()))
        .unwrap_or_else(|| format!("node {}", placed.node));
    geometry.transform = placed.world;
    if let Some(extras) = node.and_then(|n| n.extras.as_deref()) {
        describe(&mut geometry, extras.get());
    }
    geometry
}

/// The POSITION, NORMAL and TEXCOORD_0 accessors of a primitive.
type VertexAccessors = (usize, Option<usize>, Option<usize>);

/// The object as its primitives are added.
#[derive(Default)]
struct Merged {
    positions: Vec<DVec3>,
    normals: Vec<Vec3>,
    /// Vertex ranges whose primitive had no normals; filled in from the faces.
    without_normals: Vec<std::ops::Range<usize>>,
    uvs: Vec<Vec2>,
    any_uvs: bool,
    indices: Vec<u32>,
    ranges: Vec<MaterialRange>,
    /// First vertex and vertex count of each (POSITION, NORMAL, TEXCOORD_0) triple
    /// already added, so primitives sharing vertex accessors share vertices.
    vertex_blocks: HashMap<VertexAccessors, (u32, usize)>,
}

impl Merged {
    fn add(
        &mut self,
        buffers: &mut Buffers,
        primitive: &json::mesh::Primitive,
        material: u32,
        here: Location,
        context: &mut Context,
    ) -> Result<(), Diagnostic> {
        let mode = match primitive.mode {
            Checked::Valid(mode @ (Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan)) => {
                mode
            }
            Checked::Valid(other) => {
                context.warn(
                    here,
                    format!("is drawn as {other:?}, not triangles; skipped"),
                );
                return Ok(());
            }
            Checked::Invalid => {
                context.warn(here, "has an unknown mode; skipped");
                return Ok(());
            }
        };
        let attribute = |semantic| {
            primitive
                .attributes
                .get(&Checked::Valid(semantic))
                .map(|a| a.value())
        };
        let Some(position) = attribute(Semantic::Positions) else {
            context.warn(here, "has no POSITION attribute; skipped");
            return Ok(());
        };
        let key = (
            position,
            attribute(Semantic::Normals),
            attribute(Semantic::TexCoords(0)),
        );
        let (base, vertex_count) = match self.vertex_blocks.get(&key) {
            Some(&block) => block,
            None => {
                let block = self.add_vertices(buffers, key, &here, context)?;
                self.vertex_blocks.insert(key, block);
                block
            }
        };
        let corners = match primitive.indices {
            Some(accessor) => {
                let accessor = accessor.value();
                let indices = read_indices(buffers, accessor, context)?;
                check_indices(&indices, accessor, vertex_count, &here, context)?;
                indices
            }
            None => (0..vertex_count as u32).collect(),
        };
        let triangles = triangulate(mode, &corners);
        if mode == Mode::Triangles && corners.len() % 3 != 0 {
            context.warn(
                here,
                format!(
                    "{} indices do not make whole triangles; the last {} are ignored",
                    corners.len(),
                    corners.len() % 3
                ),
            );
        }
        if triangles.is_empty() {
            return Ok(());
        }
        self.ranges.push(MaterialRange {
            material,
            first_triangle: (self.indices.len() / 3) as u32,
            triangle_count: triangles.len() as u32,
        });
        self.indices
            .extend(triangles.into_iter().flatten().map(|i| base + i));
        Ok(())
    }

    /// Reads and appends one primitive's vertices; returns their first index and count.
    fn add_vertices(
        &mut self,
        buffers: &mut Buffers,
        (position, normal, uv): VertexAccessors,
        here: &Location,
        context: &Context,
    ) -> Result<(u32, usize), Diagnostic> {
        let positions = finite(
            read_vectors::<3>(buffers, position, context)?,
            position,
            context,
        )?;
        let count = positions.len();
        let base = self.positions.len();
        if u32::try_from(base + count).is_err() {
            return Err(context.error(here.clone(), "has more than 2^32 vertices in one object"));
        }
        let same_count = |accessor: usize, values_len: usize| {
            if values_len == count {
                Ok(())
            } else {
                Err(context.error(
                    here.clone(),
                    format!("accessor {accessor} has {values_len} elements but POSITION (accessor {position}) has {count}"),
                ))
            }
        };
        match normal {
            Some(accessor) => {
                let normals = finite(
                    read_vectors::<3>(buffers, accessor, context)?,
                    accessor,
                    context,
                )?;
                same_count(accessor, normals.len())?;
                // Exporters write slightly unnormalised normals; a zero one gets +Y.
                self.normals.extend(
                    normals
                        .iter()
                        .map(|&n| Vec3::from(n).try_normalize().unwrap_or(Vec3::Y)),
                );
            }
            None => {
                self.without_normals.push(base..base + count);
                self.normals.resize(base + count, Vec3::Y);
            }
        }
        match uv {
            Some(accessor) => {
                let uvs = finite(
                    read_vectors::<2>(buffers, accessor, context)?,
                    accessor,
                    context,
                )?;
                same_count(accessor, uvs.len())?;
                // glTF's v grows downwards, meshwalk's upwards.
                self.uvs
                    .extend(uvs.iter().map(|&[u, v]| Vec2::new(u, 1.0 - v)));
                self.any_uvs = true;
            }
            None => self.uvs.resize(base + count, Vec2::ZERO),
        }
        self.positions
            .extend(positions.iter().map(|&p| Vec3::from(p).as_dvec3()));
        Ok((base as u32, count))
    }

    fn into_object(self, name: String) -> RawObject {
        let vertex_count = self.positions.len();
        let normals = if self.without_normals.iter().map(|r| r.len()).sum::<usize>() == vertex_count
        {
            None
        } else {
            let mut normals = self.normals;
            if !self.without_normals.is_empty() {
                let positions: Vec<Vec3> = self.positions.iter().map(|p| p.as_vec3()).collect();
                let computed = vertex_normals(&positions, &self.indices);
                for range in self.without_normals {
                    if let (Some(target), Some(source)) =
                        (normals.get_mut(range.clone()), computed.get(range))
                    {
                        target.copy_from_slice(source);
                    }
                }
            }
            Some(normals)
        };
        RawObject {
            positions: self.positions,
            normals,
            uvs: self.any_uvs.then_some(self.uvs),
            indices: self.indices,
            material_ranges: self.ranges,
            ..RawObject::named(name)
        }
    }
}

/// The vectors, or an error naming the first that is NaN or infinite.
fn finite<const N: usize>(
    values: Vec<[f32; N]>,
    accessor: usize,
    context: &Context,
) -> Result<Vec<[f32; N]>, Diagnostic> {
    match values.iter().position(|v| !v.iter().all(|c| c.is_finite())) {
        None => Ok(values),
        Some(element) => Err(context.error(
            Location::Item(format!("accessor {accessor}")),
            format!(
                "element {element} is not finite ({:?})",
                values.get(element).copied().unwrap_or([0.0; N])
            ),
        )),
    }
}

fn check_indices(
    indices: &[u32],
    accessor: usize,
    vertex_count: usize,
    here: &Location,
    context: &Context,
) -> Result<(), Diagnostic> {
    match indices.iter().position(|&i| i as usize >= vertex_count) {
        None => Ok(()),
        Some(element) => Err(context.error(
            here.clone(),
            format!(
                "index {} (element {element} of accessor {accessor}) is not below the vertex count {vertex_count}",
                indices.get(element).copied().unwrap_or_default()
            ),
        )),
    }
}

/// Triangles of a list, strip or fan, each counter-clockwise like its first.
fn triangulate(mode: Mode, corners: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::TriangleStrip => corners
            .windows(3)
            .enumerate()
            // Every second triangle of a strip is wound the other way.
            .map(|(i, w)| {
                if i % 2 == 0 {
                    [w[0], w[1], w[2]]
                } else {
                    [w[1], w[0], w[2]]
                }
            })
            .collect(),
        Mode::TriangleFan => match corners.split_first() {
            Some((&hub, rim)) => rim.windows(2).map(|w| [hub, w[0], w[1]]).collect(),
            None => Vec::new(),
        },
        _ => corners
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect(),
    }
}

/// Node extras: a string `description` describes the object; other strings, numbers
/// and booleans become its properties.
fn describe(object: &mut RawObject, extras: &str) {
    let Ok(serde_json::Value::Object(entries)) = serde_json::from_str(extras) else {
        return;
    };
    for (key, value) in entries {
        let text = match value {
            serde_json::Value::String(text) => text,
            serde_json::Value::Number(number) => number.to_string(),
            serde_json::Value::Bool(flag) => flag.to_string(),
            _ => continue,
        };
        if key == "description" {
            object.description = Some(text);
        } else {
            object.properties.insert(key, text);
        }
    }
}
