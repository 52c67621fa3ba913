//! glTF 2.0 loader, `.gltf` (JSON) and `.glb` (binary) told apart by content.
//!
//! The gltf crate parses and validates the JSON; everything that touches bytes is done
//! here, so that no file outside the asset root is opened and no range is sliced before
//! it is checked against the real lengths: buffers come from the GLB BIN chunk, from
//! `data:` URIs, or from relative files through [`crate::AssetSource`] (a refused
//! geometry buffer is an error; a refused image a warning and a missing texture).
//!
//! What becomes of a document: every node under the default scene's roots that has a
//! mesh becomes one object, named after the node (else the mesh, else `node N`), placed
//! by its world transform. Its triangle, strip and fan primitives are merged into the
//! object, one material range each; points and lines are skipped with a warning. A
//! string `description` in the node's `extras` describes the object, other scalar
//! extras become its properties.
//!
//! # The scene frame in `asset.extras`
//!
//! GLB files meshwalk writes carry what glTF has no field for:
//!
//! ```json
//! "asset": { "extras": { "meshwalk": { "origin": [512000, 40, 5412000], "metersPerUnit": 0.01 } } }
//! ```
//!
//! `metersPerUnit` becomes [`meshwalk_mesh::Scene::meters_per_unit`] (glTF itself says
//! metres, so 1 when absent). `origin` is the written scene's origin, which its node
//! transforms and positions are relative to; the loader puts it back as a translation in
//! front of every root transform, so the objects land at their true coordinates and
//! `Origin::Auto` recentres them again exactly as the original scene was recentred.
//! The origin is not copied verbatim because the origin is the caller's choice
//! ([`crate::LoadOptions::origin`]), made after loading; what round-trips is every
//! vertex's true position.

mod accessor;
mod buffers;
mod container;
mod materials;
mod nodes;
mod primitives;

use std::collections::HashMap;

use ::gltf::json;
use json::mesh::Semantic;
use json::validation::{Checked, Error as ValidationError, Validate};
use meshwalk_geom::{DMat4, DVec3};
use meshwalk_mesh::{RawObject, SceneBuilder};

pub(crate) use materials::sniff_mime;

use crate::{Built, Context, Diagnostic, Location};

/// The key under `asset.extras` that holds meshwalk's scene frame.
pub(crate) const EXTRAS_KEY: &str = "meshwalk";

/// The scene frame as written under [`EXTRAS_KEY`].
pub(crate) fn frame_extras(origin: DVec3, meters_per_unit: f64) -> serde_json::Value {
    serde_json::json!({
        EXTRAS_KEY: {
            "origin": origin.to_array(),
            "metersPerUnit": meters_per_unit,
        }
    })
}

pub(crate) fn parse(bytes: &[u8], context: &mut Context) -> Built {
    let (json_bytes, bin) = if container::is_glb(bytes) {
        let glb = container::split(bytes, context)?;
        (glb.json, glb.bin)
    } else {
        (bytes, None)
    };
    let root = document(
        json_bytes,
        bin.is_some() || container::is_glb(bytes),
        context,
    )?;
    let (origin, meters_per_unit) = scene_frame(&root.asset, context);
    let mut buffers = buffers::Buffers::new(&root, bin, bytes.len());
    let mut builder = SceneBuilder {
        materials: materials::read(&root, &mut buffers, context),
        meters_per_unit,
        ..SceneBuilder::default()
    };
    let mut default_material = None;
    let placed = nodes::mesh_nodes(&root, DMat4::from_translation(origin), context)?;
    let mut uses: HashMap<usize, usize> = HashMap::new();
    for node in &placed {
        *uses.entry(node.mesh).or_default() += 1;
    }
    check_instanced_vertices(&root, &placed, context)?;
    // A mesh that several nodes use is read once (and warned of once); each node's
    // object is a copy, since every object carries its own vertices.
    let mut shared: HashMap<usize, RawObject> = HashMap::new();
    for node in &placed {
        let geometry = match shared.get(&node.mesh) {
            Some(geometry) => geometry.clone(),
            None => {
                let geometry = primitives::mesh_object(
                    &root,
                    &mut buffers,
                    (node.node, node.mesh),
                    &mut builder,
                    &mut default_material,
                    context,
                )?;
                if uses[&node.mesh] > 1 {
                    shared.insert(node.mesh, geometry.clone());
                }
                geometry
            }
        };
        builder
            .objects
            .push(primitives::place(&root, node, geometry));
    }
    Ok(builder)
}

/// Most vertices the mesh nodes of one file may come to. Each node that uses a mesh is
/// an object of its own, with its own copy of the mesh's vertices: 10,000 nodes on one
/// mesh of 120,000 vertices (a 159 KB file, its accessor a sparse one) asked for 1.2
/// billion, tens of gigabytes. Fifty million vertices (a few gigabytes in memory) is far
/// more than a walkthrough site can show, and far less than a machine's memory.
const MAX_INSTANCED_VERTICES: u64 = 50_000_000;

/// Refuses a file whose mesh nodes come to more than [`MAX_INSTANCED_VERTICES`]
/// vertices, counted from the accessors before any is read.
fn check_instanced_vertices(
    root: &json::Root,
    placed: &[nodes::MeshNode],
    context: &Context,
) -> Result<(), Diagnostic> {
    let mut total = 0u64;
    for node in placed {
        let mesh = primitives::mesh_of(root, node.node, node.mesh, context)?;
        let vertices: u64 = (mesh.primitives.iter())
            .filter_map(|p| p.attributes.get(&Checked::Valid(Semantic::Positions)))
            .filter_map(|a| root.accessors.get(a.value()))
            .map(|a| a.count.0)
            .sum();
        total = total.saturating_add(vertices);
        if total > MAX_INSTANCED_VERTICES {
            return Err(context.error(
                Location::Item(format!("node {}", node.node)),
                format!(
                    "brings the mesh nodes' vertices past {MAX_INSTANCED_VERTICES} (each node \
                     that uses a mesh is an object with its own copy; mesh {} has {vertices})",
                    node.mesh
                ),
            ));
        }
    }
    Ok(())
}

/// The parsed and validated JSON document.
fn document(json_bytes: &[u8], in_glb: bool, context: &Context) -> Result<json::Root, Diagnostic> {
    // The gltf crate would take JSON that starts with the GLB magic for a GLB again.
    if container::is_glb(json_bytes) {
        return Err(context.error(Location::File, "the GLB's JSON chunk is not JSON"));
    }
    // The spec asks for none, but editors on Windows write one: it says nothing.
    let json_bytes = json_bytes
        .strip_prefix(b"\xEF\xBB\xBF")
        .unwrap_or(json_bytes);
    let root = match ::gltf::Gltf::from_slice_without_validation(json_bytes) {
        Ok(gltf) => gltf.document.into_json(),
        Err(::gltf::Error::Deserialize(error)) => return Err(json_error(&error, in_glb, context)),
        Err(error) => return Err(context.error(Location::File, error.to_string())),
    };
    if !root.asset.version.starts_with("2.") {
        return Err(context.error(
            Location::Item("asset".into()),
            format!(
                "glTF version {} is not supported (expected 2.x)",
                root.asset.version
            ),
        ));
    }
    validate(&root, context)?;
    Ok(root)
}

/// Points at the line and column of bad JSON (within the JSON chunk of a GLB).
fn json_error(error: &serde_json::Error, in_glb: bool, context: &Context) -> Diagnostic {
    let full = error.to_string();
    // serde_json appends " at line L column C", which the location already says.
    let what = full
        .rsplit_once(" at line ")
        .map_or(full.as_str(), |(what, _)| what);
    let message = format!("column {}: invalid glTF JSON: {what}", error.column());
    if in_glb {
        let place = format!("JSON chunk line {}", error.line());
        return context.error(Location::Item(place), message);
    }
    context.error(Location::Line(error.line()), message)
}

/// The gltf crate's checks of references and enums, less one: a POSITION accessor's
/// `min` and `max` may be missing or malformed, since meshwalk computes bounds itself
/// and exporters do omit them.
fn validate(root: &json::Root, context: &Context) -> Result<(), Diagnostic> {
    check_position_references(root, context)?;
    let mut first = None;
    root.validate(root, json::Path::new, &mut |path, error| {
        let path = path().to_string();
        let bounds = path.ends_with(".min") || path.ends_with(".max");
        let tolerated =
            bounds && matches!(error, ValidationError::Missing | ValidationError::Invalid);
        if first.is_none() && !tolerated {
            first = Some((path, error));
        }
    });
    match first {
        None => Ok(()),
        Some((path, error)) => Err(context.error(Location::Item(path), validation_message(error))),
    }
}

/// The gltf crate looks up each POSITION accessor, to check its bounds, without
/// checking that it exists; this check comes first so that it never has to.
fn check_position_references(root: &json::Root, context: &Context) -> Result<(), Diagnostic> {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let position = primitive.attributes.get(&json::validation::Checked::Valid(
                json::mesh::Semantic::Positions,
            ));
            if let Some(accessor) = position.filter(|a| a.value() >= root.accessors.len()) {
                return Err(context.error(
                    Location::Item(format!("mesh {m} primitive {p}")),
                    format!(
                        "POSITION refers to accessor {}, which does not exist",
                        accessor.value()
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn validation_message(error: ValidationError) -> &'static str {
    match error {
        ValidationError::IndexOutOfBounds => "refers to an item that does not exist",
        ValidationError::Invalid => "has an invalid value",
        ValidationError::Missing => "is required but missing",
        ValidationError::Oversize => "is larger than this machine can address",
        ValidationError::Unsupported => "needs an extension meshwalk does not support",
    }
}

/// The origin and units meshwalk wrote into `asset.extras`, or zero and metres.
/// The units a frame's `metersPerUnit` may name: nanometres to a million kilometres.
/// Outside, it is a mistake (1e-320 was copied through, and every position scaled to 0).
const MIN_METERS_PER_UNIT: f64 = 1e-9;
const MAX_METERS_PER_UNIT: f64 = 1e9;

fn scene_frame(asset: &json::Asset, context: &mut Context) -> (DVec3, f64) {
    let default = (DVec3::ZERO, 1.0);
    let Some(extras) = asset.extras.as_deref() else {
        return default;
    };
    let Ok(value) = serde_json::from_str::<serde_json::Value>(extras.get()) else {
        return default;
    };
    let Some(frame) = value.get(EXTRAS_KEY) else {
        return default;
    };
    let origin = frame
        .get("origin")
        .and_then(|o| serde_json::from_value::<[f64; 3]>(o.clone()).ok())
        .map(DVec3::from_array)
        .filter(|o| o.is_finite());
    let meters_per_unit = frame
        .get("metersPerUnit")
        .and_then(serde_json::Value::as_f64)
        .filter(|m| (MIN_METERS_PER_UNIT..=MAX_METERS_PER_UNIT).contains(m));
    if origin.is_none() || meters_per_unit.is_none() {
        context.warn(
            Location::Item("asset".into()),
            format!("extras.{EXTRAS_KEY} has no valid origin or metersPerUnit; defaults used"),
        );
    }
    (
        origin.unwrap_or(default.0),
        meters_per_unit.unwrap_or(default.1),
    )
}
