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

use ::gltf::json;
use json::validation::{Error as ValidationError, Validate};
use meshwalk_geom::{DMat4, DVec3};
use meshwalk_mesh::SceneBuilder;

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
    for placed in nodes::mesh_nodes(&root, DMat4::from_translation(origin), context)? {
        let object = primitives::object(
            &root,
            &mut buffers,
            &placed,
            &mut builder,
            &mut default_material,
            context,
        )?;
        builder.objects.push(object);
    }
    Ok(builder)
}

/// The parsed and validated JSON document.
fn document(json_bytes: &[u8], in_glb: bool, context: &Context) -> Result<json::Root, Diagnostic> {
    // The gltf crate would take JSON that starts with the GLB magic for a GLB again.
    if container::is_glb(json_bytes) {
        return Err(context.error(Location::File, "the GLB's JSON chunk is not JSON"));
    }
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
        .filter(|m| m.is_finite() && *m > 0.0);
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
