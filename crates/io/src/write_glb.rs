//! Writes scenes as binary glTF 2.0 that the Khronos glTF-Validator accepts with no
//! errors (checked by `tests/glb_validator.rs`).
//!
//! Layout: one node and one mesh per object; one primitive per material range, all of
//! an object's primitives sharing its vertex accessors; one bufferView per vertex
//! attribute and per object's indices (u16 when every index fits below the primitive
//! restart value 0xFFFF, else u32), every view 4-byte aligned in the single binary
//! buffer. Node transforms stay relative to the scene origin, which is written with the
//! units into `asset.extras` (see the gltf loader's module documentation), so the
//! written file round-trips through meshwalk. The same scene always gives the same
//! bytes: nothing here iterates a hash map, and JSON keys are sorted.

use std::collections::BTreeMap;

use meshwalk_geom::{Mat3, Mat4, Vec2, Vec3};
use meshwalk_mesh::{vertex_normals, Material, Object, Scene, TextureSource};
use serde::Serialize;
use serde_json::value::RawValue;
use serde_json::{json, Map, Value};

use crate::gltf::{frame_extras, sniff_mime};
use crate::WriteError;

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;
const REPEAT: u32 = 10497;
const LINEAR: u32 = 9729;
const LINEAR_MIPMAP_LINEAR: u32 = 9987;

/// Encodes `scene` as one binary glTF 2.0 file. Textures whose bytes cannot be read
/// or are neither PNG nor JPEG (all glTF core allows) are left out, and the material
/// keeps its base colour; the only errors are scenes glTF cannot express.
pub fn to_glb(scene: &Scene) -> Result<Vec<u8>, WriteError> {
    scene.validate().map_err(|(index, error)| {
        let name = scene.objects.get(index).map_or("", |o| o.name.as_str());
        WriteError::Invalid(format!("object {index} ({name:?}): {error}"))
    })?;
    let units_valid = scene.meters_per_unit.is_finite() && scene.meters_per_unit > 0.0;
    if !(scene.origin.is_finite() && units_valid) {
        return Err(WriteError::Invalid(format!(
            "the scene origin {} or metres per unit {} is not a finite frame",
            scene.origin, scene.meters_per_unit
        )));
    }
    let mut binary = Binary::default();
    let mut images = Images::default();
    let materials: Vec<Value> = scene
        .materials
        .iter()
        .map(|m| material_json(m, &mut images, &mut binary))
        .collect();
    let mut nodes = Vec::new();
    let mut meshes = Vec::new();
    for object in &scene.objects {
        let mesh = (object.mesh.triangle_count() > 0).then(|| {
            meshes.push(compact(&mesh_json(object, &mut binary)));
            meshes.len() - 1
        });
        nodes.push(compact(&node_json(object, mesh)));
    }
    // Keys in sorted order, as a JSON map would have them.
    let mut root: BTreeMap<&str, Box<RawValue>> = BTreeMap::new();
    let asset = json!({
        "version": "2.0",
        "generator": concat!("meshwalk ", env!("CARGO_PKG_VERSION")),
        "extras": frame_extras(scene.origin, scene.meters_per_unit),
    });
    root.insert("asset", compact(&asset));
    root.insert("scene", compact(&0));
    let mut default_scene = Map::new();
    if !nodes.is_empty() {
        default_scene.insert("nodes".into(), json!((0..nodes.len()).collect::<Vec<_>>()));
    }
    root.insert("scenes", compact(&[default_scene]));
    insert_nonempty(&mut root, "nodes", &nodes);
    insert_nonempty(&mut root, "meshes", &meshes);
    insert_nonempty(&mut root, "materials", &materials);
    if !images.json.is_empty() {
        root.insert("images", compact(&images.json));
        root.insert("textures", compact(&images.textures));
        let sampler = json!({ "wrapS": REPEAT, "wrapT": REPEAT, "magFilter": LINEAR, "minFilter": LINEAR_MIPMAP_LINEAR });
        root.insert("samplers", compact(&[sampler]));
    }
    if !binary.bytes.is_empty() {
        root.insert(
            "buffers",
            compact(&[json!({ "byteLength": binary.bytes.len() })]),
        );
        root.insert("bufferViews", compact(&binary.views));
        root.insert("accessors", compact(&binary.accessors));
    }
    let text = serde_json::to_vec(&root)
        .map_err(|e| WriteError::Invalid(format!("cannot encode the glTF JSON: {e}")))?;
    container(text, binary.bytes)
}

/// `value` as compact JSON text. The document is assembled from such pieces, each
/// written as soon as it is made: held as a tree of JSON maps to the end, every map
/// costs a B-tree node of several hundred bytes, and 200,000 objects took 1.5 GB.
fn compact(value: &(impl Serialize + ?Sized)) -> Box<RawValue> {
    // What is compacted here is JSON values and lists of them, all of which serialize.
    serde_json::value::to_raw_value(value).expect("a JSON value serializes")
}

/// glTF forbids empty arrays, so empty lists are left out.
fn insert_nonempty<'a>(
    root: &mut BTreeMap<&'a str, Box<RawValue>>,
    key: &'a str,
    values: &[impl Serialize],
) {
    if !values.is_empty() {
        root.insert(key, compact(values));
    }
}

/// The binary buffer and the views and accessors into it.
#[derive(Default)]
struct Binary {
    bytes: Vec<u8>,
    views: Vec<Box<RawValue>>,
    accessors: Vec<Box<RawValue>>,
}

impl Binary {
    /// Appends `data` as a new 4-byte aligned buffer view; returns its index.
    fn view(&mut self, data: &[u8], target: Option<u32>) -> usize {
        let mut view = json!({
            "buffer": 0,
            "byteOffset": self.bytes.len(),
            "byteLength": data.len(),
        });
        if let (Some(target), Value::Object(map)) = (target, &mut view) {
            map.insert("target".into(), json!(target));
        }
        self.bytes.extend_from_slice(data);
        self.bytes.resize(self.bytes.len().next_multiple_of(4), 0);
        self.views.push(compact(&view));
        self.views.len() - 1
    }

    /// Appends an accessor; returns its index.
    fn accessor(&mut self, accessor: Value) -> usize {
        self.accessors.push(compact(&accessor));
        self.accessors.len() - 1
    }

    /// A float vertex attribute in a view of its own; `bounds` adds min and max.
    fn attribute<const N: usize>(
        &mut self,
        values: &[[f32; N]],
        kind: &str,
        bounds: bool,
    ) -> usize {
        let bytes: Vec<u8> = values
            .iter()
            .flatten()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let view = self.view(&bytes, Some(ARRAY_BUFFER));
        let mut accessor = json!({
            "bufferView": view,
            "componentType": FLOAT,
            "count": values.len(),
            "type": kind,
        });
        if let (true, Value::Object(map)) = (bounds, &mut accessor) {
            let (min, max) = component_bounds(values);
            map.insert("min".into(), json!(min.as_slice()));
            map.insert("max".into(), json!(max.as_slice()));
        }
        self.accessor(accessor)
    }
}

fn component_bounds<const N: usize>(values: &[[f32; N]]) -> ([f32; N], [f32; N]) {
    let mut min = [f32::INFINITY; N];
    let mut max = [f32::NEG_INFINITY; N];
    for value in values {
        for ((lo, hi), &c) in min.iter_mut().zip(max.iter_mut()).zip(value) {
            *lo = lo.min(c);
            *hi = hi.max(c);
        }
    }
    (min, max)
}

/// Images written so far, each with its texture (texture `i` shows image `i`).
#[derive(Default)]
struct Images {
    json: Vec<Value>,
    textures: Vec<Value>,
    /// The source each image came from, so materials sharing a file share its image.
    sources: Vec<TextureSource>,
}

impl Images {
    /// The texture index for `source`, writing its image the first time; `None` when
    /// its bytes cannot be had or are not PNG or JPEG.
    fn texture(
        &mut self,
        name: &str,
        source: &TextureSource,
        binary: &mut Binary,
    ) -> Option<usize> {
        if let Some(known) = self.sources.iter().position(|s| s == source) {
            return Some(known);
        }
        let bytes = match source {
            TextureSource::File(path) => std::fs::read(path).ok()?,
            TextureSource::Embedded { bytes, .. } => bytes.clone(),
            TextureSource::Missing => return None,
        };
        let mime_type = sniff_mime(&bytes)?;
        let view = binary.view(&bytes, None);
        self.json
            .push(json!({ "bufferView": view, "mimeType": mime_type, "name": name }));
        self.textures
            .push(json!({ "sampler": 0, "source": self.json.len() - 1 }));
        self.sources.push(source.clone());
        Some(self.textures.len() - 1)
    }
}

/// Our sources describe diffuse surfaces, hence not metallic and fully rough.
fn material_json(material: &Material, images: &mut Images, binary: &mut Binary) -> Value {
    // The validator requires factors in [0, 1]; a NaN channel is taken as white.
    let color = material
        .base_color
        .map(|c| if c.is_nan() { 1.0 } else { c.clamp(0.0, 1.0) });
    let mut pbr = json!({
        "baseColorFactor": color,
        "metallicFactor": 0.0,
        "roughnessFactor": 1.0,
    });
    let texture = material
        .texture
        .as_ref()
        .and_then(|t| images.texture(&t.uri, &t.source, binary));
    if let (Some(texture), Value::Object(map)) = (texture, &mut pbr) {
        map.insert("baseColorTexture".into(), json!({ "index": texture }));
    }
    let mut value = json!({ "name": material.name, "pbrMetallicRoughness": pbr });
    if let (true, Value::Object(map)) = (color[3] < 1.0, &mut value) {
        map.insert("alphaMode".into(), json!("BLEND"));
    }
    value
}

/// An object's node: its name, its mesh, its transform unless the identity (or baked
/// into the vertices, see [`placement`]), and its description and properties as flat
/// string extras, which the loader reads back (a property itself named `description`
/// gives way to the description).
fn node_json(object: &Object, mesh: Option<usize>) -> Value {
    let mut node = Map::new();
    node.insert("name".into(), json!(object.name));
    if let Some(mesh) = mesh {
        node.insert("mesh".into(), json!(mesh));
    }
    if let Placement::Matrix(matrix) = placement(object.transform) {
        node.insert("matrix".into(), json!(matrix.to_cols_array()));
    }
    let mut extras: Map<String, Value> = object
        .properties
        .iter()
        .map(|(key, value)| (key.clone(), json!(value)))
        .collect();
    if let Some(description) = &object.description {
        extras.insert("description".into(), json!(description));
    }
    if !extras.is_empty() {
        node.insert("extras".into(), Value::Object(extras));
    }
    Value::Object(node)
}

/// How an object's transform is written.
enum Placement {
    /// The identity: no matrix at all.
    Identity,
    /// As the node's matrix.
    Matrix(Mat4),
    /// Applied to the vertices: glTF node matrices must decompose into translation,
    /// rotation and scale, and a sheared or projective transform does not.
    Baked(Mat4),
}

fn placement(transform: Mat4) -> Placement {
    if transform == Mat4::IDENTITY {
        return Placement::Identity;
    }
    let (scale, rotation, translation) = transform.to_scale_rotation_translation();
    let recomposed = Mat4::from_scale_rotation_translation(scale, rotation, translation);
    let tolerance = 1e-5
        * transform
            .to_cols_array()
            .iter()
            .fold(1.0f32, |m, c| m.max(c.abs()));
    let decomposes = scale.cmpne(Vec3::ZERO).all()
        && recomposed.is_finite()
        && recomposed.abs_diff_eq(transform, tolerance);
    if decomposes {
        Placement::Matrix(transform)
    } else {
        Placement::Baked(transform)
    }
}

/// An object's mesh: shared vertex accessors, then one primitive per material range.
fn mesh_json(object: &Object, binary: &mut Binary) -> Value {
    let mesh = &object.mesh;
    let mut positions = mesh.positions.clone();
    let mut normals = mesh.normals.clone();
    if let Placement::Baked(transform) = placement(object.transform) {
        positions
            .iter_mut()
            .for_each(|p| *p = transform.transform_point3(*p));
        let normal_matrix = Mat3::from_mat4(transform).inverse().transpose();
        for n in normals.iter_mut().flatten() {
            *n = normal_matrix * *n;
        }
    }
    let mut attributes = Map::new();
    let position_values: Vec<[f32; 3]> = positions.iter().map(|p| p.to_array()).collect();
    attributes.insert(
        "POSITION".into(),
        json!(binary.attribute(&position_values, "VEC3", true)),
    );
    if let Some(normals) = normals {
        let normals = unit_normals(&normals, &positions, &mesh.indices);
        attributes.insert(
            "NORMAL".into(),
            json!(binary.attribute(&normals, "VEC3", false)),
        );
    }
    if let Some(uvs) = &mesh.uvs {
        // meshwalk's v grows upwards, glTF's downwards.
        let uvs: Vec<[f32; 2]> = uvs.iter().map(|&Vec2 { x, y }| [x, 1.0 - y]).collect();
        attributes.insert(
            "TEXCOORD_0".into(),
            json!(binary.attribute(&uvs, "VEC2", false)),
        );
    }
    let index_accessors = index_accessors(mesh, binary);
    let primitives: Vec<Value> = mesh
        .material_ranges
        .iter()
        .filter(|range| range.triangle_count > 0)
        .zip(index_accessors)
        .map(|(range, indices)| {
            json!({ "attributes": attributes, "indices": indices, "material": range.material })
        })
        .collect();
    json!({ "name": object.name, "primitives": primitives })
}

/// Unit normals, as the validator requires; one that does not normalise (zero, or
/// collapsed by a baked transform) is replaced by the smooth normal of its faces.
fn unit_normals(normals: &[Vec3], positions: &[Vec3], indices: &[u32]) -> Vec<[f32; 3]> {
    let mut smooth = None;
    normals
        .iter()
        .enumerate()
        .map(|(vertex, n)| {
            let unit = n.try_normalize().unwrap_or_else(|| {
                let smooth = smooth.get_or_insert_with(|| vertex_normals(positions, indices));
                smooth.get(vertex).copied().unwrap_or(Vec3::Y)
            });
            unit.to_array()
        })
        .collect()
}

/// One view holding the object's indices, one accessor per non-empty material range.
fn index_accessors(mesh: &meshwalk_mesh::IndexedMesh, binary: &mut Binary) -> Vec<usize> {
    // 0xFFFF is the primitive restart value, which glTF forbids as an index.
    let short = mesh.vertex_count() <= 0xFFFF;
    let (component, size, bytes): (u32, usize, Vec<u8>) = if short {
        let bytes = mesh
            .indices
            .iter()
            .flat_map(|&i| (i as u16).to_le_bytes())
            .collect();
        (UNSIGNED_SHORT, 2, bytes)
    } else {
        let bytes = mesh.indices.iter().flat_map(|&i| i.to_le_bytes()).collect();
        (UNSIGNED_INT, 4, bytes)
    };
    let view = binary.view(&bytes, Some(ELEMENT_ARRAY_BUFFER));
    mesh.material_ranges
        .iter()
        .filter(|range| range.triangle_count > 0)
        .map(|range| {
            binary.accessor(json!({
                "bufferView": view,
                "byteOffset": range.first_triangle as usize * 3 * size,
                "componentType": component,
                "count": range.triangle_count as usize * 3,
                "type": "SCALAR",
            }))
        })
        .collect()
}

/// The GLB container: header, JSON chunk padded with spaces, BIN chunk padded with
/// zeros (left out when there is no binary data).
fn container(mut json_text: Vec<u8>, mut bin: Vec<u8>) -> Result<Vec<u8>, WriteError> {
    json_text.resize(json_text.len().next_multiple_of(4), b' ');
    bin.resize(bin.len().next_multiple_of(4), 0);
    let bin_chunk = if bin.is_empty() { 0 } else { 8 + bin.len() };
    let total = 12 + 8 + json_text.len() + bin_chunk;
    let too_large = || {
        WriteError::Invalid(format!(
            "the scene needs {total} bytes of GLB, more than its 4 GiB limit"
        ))
    };
    let total_u32 = u32::try_from(total).map_err(|_| too_large())?;
    let mut glb = Vec::with_capacity(total);
    glb.extend_from_slice(b"glTF");
    glb.extend_from_slice(&2u32.to_le_bytes());
    glb.extend_from_slice(&total_u32.to_le_bytes());
    for (kind, data) in [(b"JSON", &json_text), (b"BIN\0", &bin)] {
        if data.is_empty() {
            continue;
        }
        glb.extend_from_slice(&(data.len() as u32).to_le_bytes());
        glb.extend_from_slice(kind);
        glb.extend_from_slice(data);
    }
    Ok(glb)
}
