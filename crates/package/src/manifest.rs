//! `manifest.json`, the package's table of contents, as Rust types. The field names
//! and meanings are those of `docs/FORMAT.md`; `docs/scene-package.schema.json` is the
//! same contract as a JSON Schema, and a test checks the two agree.

use std::collections::BTreeMap;

use meshwalk_geom::Aabb;
use serde::{Deserialize, Serialize};

/// The value of [`Manifest::format`].
pub const FORMAT_NAME: &str = "meshwalk-scene-package";

/// The package format version this crate writes and reads.
pub const FORMAT_VERSION: u32 = 1;

/// Where the manifest lives inside a site.
pub const MANIFEST_FILE: &str = "manifest.json";

/// The bundle with every object's coarsest level: always `files[0]`.
pub const COARSE_FILE: &str = "lod/coarse.glb";

/// The octree blob's path inside a site.
pub const OCTREE_FILE: &str = "octree.bin";

/// The collision index blob's path inside a site.
pub const COLLISION_FILE: &str = "collision.bin";

/// The pick index blob's path inside a site.
pub const PICK_FILE: &str = "pick.bin";

/// A whole manifest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Always [`FORMAT_NAME`].
    pub format: String,
    /// [`FORMAT_VERSION`] for what this crate writes.
    pub version: u32,
    /// The program that wrote it, e.g. `meshwalk 0.1.0`.
    pub generator: String,
    /// What the package was built from.
    pub build: BuildKey,
    /// The model frame.
    pub frame: Frame,
    /// Box of every object, model frame.
    pub bounds: Bounds,
    /// Where the model is on Earth, when the inputs say.
    pub georeference: Option<Georeference>,
    /// Where the walker starts.
    pub spawn: Spawn,
    /// H_p: the eye's height above the feet, metres.
    pub eye_height_m: f32,
    /// Materials, referenced by [`MeshFile::materials`].
    pub materials: Vec<MaterialEntry>,
    /// The mesh bundles; `files[0]` is [`COARSE_FILE`].
    pub files: Vec<MeshFile>,
    /// The objects; `objects[i].id == i`.
    pub objects: Vec<ObjectEntry>,
    /// The linear octree blob.
    pub octree: OctreeEntry,
    /// The walking collision index blob.
    pub collision: CollisionEntry,
    /// The pick index blob.
    pub pick: PickEntry,
    /// Counts over the package.
    pub totals: Totals,
}

/// The content key a rebuild compares to decide whether the output can be reused.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct BuildKey {
    /// SHA-256 (hex) of the inputs' content and every build option.
    pub key: String,
}

/// The model frame: always Y up, metres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Always `+y`.
    pub up: String,
    /// Always `m`.
    pub units: String,
    /// Where model-frame (0, 0, 0) is in the sources' coordinates (after up-axis
    /// conversion), metres.
    pub source_origin: [f64; 3],
}

impl Default for Frame {
    fn default() -> Self {
        Frame {
            up: "+y".into(),
            units: "m".into(),
            source_origin: [0.0; 3],
        }
    }
}

/// A box, model frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    /// Smallest corner.
    pub min: [f32; 3],
    /// Largest corner.
    pub max: [f32; 3],
}

impl From<Aabb> for Bounds {
    fn from(aabb: Aabb) -> Self {
        Bounds {
            min: aabb.min.to_array(),
            max: aabb.max.to_array(),
        }
    }
}

impl From<Bounds> for Aabb {
    fn from(bounds: Bounds) -> Self {
        Aabb::new(bounds.min.into(), bounds.max.into())
    }
}

/// WGS84 position and heading of the model (see FORMAT.md for the mapping).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Georeference {
    /// Latitude of `origin_model`, degrees north.
    pub latitude_deg: f64,
    /// Longitude of `origin_model`, degrees east.
    pub longitude_deg: f64,
    /// Ellipsoidal height of `origin_model`, metres.
    pub altitude_m: f64,
    /// Azimuth of the model's −Z axis, degrees clockwise from true north, in [0, 360).
    pub heading_deg: f64,
    /// The model-frame point at that position.
    pub origin_model: [f32; 3],
}

/// Where the walker starts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spawn {
    /// The feet, model frame.
    pub position: [f32; 3],
    /// View direction, degrees clockwise seen from above, from −Z.
    pub yaw_deg: f32,
}

/// A material as the GLBs show it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MaterialEntry {
    /// The source's name for it.
    pub name: String,
    /// Linear RGBA, each in 0..=1.
    pub base_color: [f32; 4],
    /// `OPAQUE`, or `BLEND` when alpha is below 1.
    pub alpha_mode: String,
    /// The colour texture embedded in the GLBs that use this material.
    pub texture: Option<TextureEntry>,
}

/// A texture embedded in the GLBs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TextureEntry {
    /// The reference as the source wrote it.
    pub uri: String,
    /// `image/png` or `image/jpeg`.
    pub mime_type: String,
}

/// One mesh bundle (a GLB).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeshFile {
    /// Path relative to the manifest.
    pub path: String,
    /// Size in bytes.
    pub bytes: u64,
    /// SHA-256 of the file, hex.
    pub sha256: String,
    /// The level its objects have in it; `None` for the coarse bundle (each object's
    /// own last level).
    pub level: Option<u32>,
    /// The linear-octree node whose objects it holds; `None` for the coarse bundle.
    pub octree_node: Option<u32>,
    /// Node `k` of the GLB is object `objects[k]`.
    pub objects: Vec<u32>,
    /// GLB material `m` is manifest material `materials[m]`.
    pub materials: Vec<u32>,
}

/// One object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObjectEntry {
    /// Its index in [`Manifest::objects`].
    pub id: u32,
    /// What a long-press shows.
    pub name: String,
    /// Free text shown under the name.
    pub description: Option<String>,
    /// Further metadata from the source.
    pub properties: BTreeMap<String, String>,
    /// Full-detail bounds, model frame.
    pub aabb: Bounds,
    /// Levels of detail, finest first; at least one.
    pub levels: Vec<LevelEntry>,
}

/// One level of detail of one object.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LevelEntry {
    /// Triangles in this level.
    pub triangles: u32,
    /// World-space error of this level against full detail, metres.
    pub error_m: f32,
    /// Index into [`Manifest::files`].
    pub file: u32,
    /// Node index of the object inside that GLB.
    pub node: u32,
}

/// The octree blob.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OctreeEntry {
    /// Path relative to the manifest.
    pub file: String,
    /// Size in bytes.
    pub bytes: u64,
    /// SHA-256 of the file, hex.
    pub sha256: String,
    /// Linear octree nodes.
    pub nodes: u32,
    /// Objects in the octree.
    pub items: u32,
}

/// The collision index blob.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CollisionEntry {
    /// Path relative to the manifest.
    pub file: String,
    /// Size in bytes.
    pub bytes: u64,
    /// SHA-256 of the file, hex.
    pub sha256: String,
    /// Indexed triangles: the non-degenerate full-detail triangles a ground walker can
    /// reach (starting at most H_r above a surface it can stand on, see FORMAT.md).
    pub triangles: u32,
    /// Edge of a collision cell, metres.
    pub cell_size_m: f32,
    /// H_r: how far above the ground cells exist, metres.
    pub height_limit_m: f32,
}

/// The pick index blob: a `CollisionIndex` over every object's coarsest level, used
/// for picking only.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PickEntry {
    /// Path relative to the manifest.
    pub file: String,
    /// Size in bytes.
    pub bytes: u64,
    /// SHA-256 of the file, hex.
    pub sha256: String,
    /// Indexed (non-degenerate, coarsest-level) triangles.
    pub triangles: u32,
}

/// Counts over the package.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Totals {
    /// Objects.
    pub objects: u32,
    /// Full-detail triangles over all objects.
    pub source_triangles: u64,
    /// Last-level triangles over all objects: what the coarse bundle draws.
    pub coarse_triangles: u64,
    /// Mesh bundles.
    pub files: u32,
    /// Bytes of the bundles and blobs (not the manifest, not the viewer).
    pub bytes: u64,
    /// Bytes of the coarse bundle and the octree: the first complete view (the
    /// collision index, needed to walk, is counted in `bytes` only).
    pub coarse_bytes: u64,
}

impl Manifest {
    /// Parses a manifest and checks its format name and version.
    pub fn from_json(text: &str) -> Result<Manifest, ManifestError> {
        let manifest: Manifest = serde_json::from_str(text)?;
        if manifest.format != FORMAT_NAME {
            return Err(ManifestError::NotAPackage(manifest.format));
        }
        if manifest.version != FORMAT_VERSION {
            return Err(ManifestError::Version(manifest.version));
        }
        Ok(manifest)
    }

    /// The manifest as compact JSON, one line (stable: same manifest, same bytes);
    /// compact because the viewer downloads it before anything else.
    #[must_use]
    pub fn to_json(&self) -> String {
        let mut text = serde_json::to_string(self).expect("a manifest always encodes as JSON");
        text.push('\n');
        text
    }

    /// Every file the manifest lists (bundles, then octree, collision and pick), with
    /// its size and hash.
    pub fn listed_files(&self) -> impl Iterator<Item = (&str, u64, &str)> {
        self.files
            .iter()
            .map(|f| (f.path.as_str(), f.bytes, f.sha256.as_str()))
            .chain([
                (
                    self.octree.file.as_str(),
                    self.octree.bytes,
                    self.octree.sha256.as_str(),
                ),
                (
                    self.collision.file.as_str(),
                    self.collision.bytes,
                    self.collision.sha256.as_str(),
                ),
                (
                    self.pick.file.as_str(),
                    self.pick.bytes,
                    self.pick.sha256.as_str(),
                ),
            ])
    }
}

/// A manifest that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    /// Not JSON, or not shaped like a manifest.
    #[error("not a valid manifest: {0}")]
    Json(#[from] serde_json::Error),
    /// Some other JSON document.
    #[error("format is {0:?}, not {FORMAT_NAME:?}")]
    NotAPackage(String),
    /// A version this crate does not read.
    #[error("package version {0}, this meshwalk reads version {FORMAT_VERSION}")]
    Version(u32),
}
