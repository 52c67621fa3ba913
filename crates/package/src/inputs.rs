//! From what the user named (model files, folders, a `scene.toml`) to one scene in the
//! package's model frame: every object's transform, the sources' units and origins
//! baked into its vertices, so later stages and the viewer never apply a transform.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use meshwalk_geom::{Aabb, DVec3, Mat3, Mat4, Vec3};
use meshwalk_io::{Format, LoadOptions};
use meshwalk_mesh::{IndexedMesh, Material, Scene, UpAxis};
use rayon::prelude::*;

use crate::config::{SceneConfig, SCENE_FILE};
use crate::site;
use crate::BuildError;

/// The model files and the `scene.toml` found among the inputs.
#[derive(Debug, Default)]
pub(crate) struct Gathered {
    /// Model files, folders expanded in path order, each file once.
    pub models: Vec<PathBuf>,
    /// The one `scene.toml`, if any.
    pub config: Option<PathBuf>,
    /// What was passed over and why, for the build's warnings.
    pub skipped: Vec<String>,
}

/// Expands folders (recursively, in path order, skipping hidden entries) into the model
/// files they hold. A folder's own `scene.toml` (top level only) and a `scene.toml`
/// named directly are the scene's configuration; two of them are an error, since which
/// one wins would be a guess.
///
/// Sites are never read from: the folder `site`, so that building `.` into `./site`
/// twice does not take the first build's GLBs for inputs, and any other folder holding
/// a site (a copy of an older one), which is said. Each file and folder is read once
/// however many ways lead to it, so a link to a folder above it cannot loop.
pub(crate) fn gather(inputs: &[PathBuf], site: &Path) -> Result<Gathered, BuildError> {
    let mut walk = Walk {
        site: site.canonicalize().ok(),
        ..Walk::default()
    };
    for input in inputs {
        let metadata = std::fs::metadata(input).map_err(|e| BuildError::Input {
            path: input.clone(),
            message: e.to_string(),
        })?;
        if metadata.is_dir() {
            if walk.is_site(input) {
                return Err(BuildError::Input {
                    path: input.clone(),
                    message: "is a site, whose files are a build's output, not models".into(),
                });
            }
            let config = input.join(SCENE_FILE);
            if config.is_file() {
                set_config(&mut walk.gathered, config)?;
            }
            let before = walk.gathered.models.len();
            walk.folder(input)?;
            if walk.gathered.models.len() == before {
                return Err(BuildError::Input {
                    path: input.clone(),
                    message: "holds no model file (.obj, .3ds, .gltf, .glb, .ply)".into(),
                });
            }
        } else if input.file_name().is_some_and(|n| n == SCENE_FILE) {
            set_config(&mut walk.gathered, input.clone())?;
        } else if Format::from_path(input).is_some() {
            walk.model(input.clone());
        } else {
            return Err(BuildError::Input {
                path: input.clone(),
                message:
                    "is neither a model (.obj, .3ds, .gltf, .glb, .ply), a folder, nor scene.toml"
                        .into(),
            });
        }
    }
    if walk.gathered.models.is_empty() {
        return Err(BuildError::NoModels);
    }
    Ok(walk.gathered)
}

fn set_config(gathered: &mut Gathered, path: PathBuf) -> Result<(), BuildError> {
    if let Some(first) = &gathered.config {
        return Err(BuildError::Input {
            path,
            message: format!(
                "a second scene configuration (the first is {})",
                first.display()
            ),
        });
    }
    gathered.config = Some(path);
    Ok(())
}

/// [`gather`]'s state: what it found, and the real paths it has read.
#[derive(Default)]
struct Walk {
    gathered: Gathered,
    site: Option<PathBuf>,
    folders: HashSet<PathBuf>,
    /// Real path of each model taken → the path it was taken as.
    files: HashMap<PathBuf, PathBuf>,
}

impl Walk {
    /// Whether `folder` is the site being built or holds another.
    fn is_site(&self, folder: &Path) -> bool {
        let real = folder.canonicalize().ok();
        (real.is_some() && real == self.site) || site::is_site(folder)
    }

    fn folder(&mut self, folder: &Path) -> Result<(), BuildError> {
        let real = folder.canonicalize().map_err(|e| BuildError::Input {
            path: folder.to_path_buf(),
            message: e.to_string(),
        })?;
        if !self.folders.insert(real) {
            return Ok(()); // Reached again through a link.
        }
        let entries = std::fs::read_dir(folder).map_err(|e| BuildError::Input {
            path: folder.to_path_buf(),
            message: e.to_string(),
        })?;
        let mut paths: Vec<PathBuf> = entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| {
                !p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with('.'))
            })
            .collect();
        paths.sort();
        for path in paths {
            if path.is_dir() {
                if self.is_site(&path) {
                    self.skip_site(&path);
                } else {
                    self.folder(&path)?;
                }
            } else if Format::from_path(&path).is_some() {
                self.model(path);
            }
        }
        Ok(())
    }

    fn skip_site(&mut self, folder: &Path) {
        let real = folder.canonicalize().ok();
        if real.is_some() && real == self.site {
            return; // The output: never an input, and no news.
        }
        self.gathered.skipped.push(format!(
            "{}: skipped, a site (its files are a build's output, not models)",
            folder.display()
        ));
    }

    /// Takes the model file `path` unless the same file was taken already.
    fn model(&mut self, path: PathBuf) {
        let real = path.canonicalize().unwrap_or_else(|_| path.clone());
        match self.files.get(&real) {
            Some(first) => self.gathered.skipped.push(format!(
                "{}: skipped, the same file as {}",
                path.display(),
                first.display()
            )),
            None => {
                self.files.insert(real, path.clone());
                self.gathered.models.push(path);
            }
        }
    }
}

/// One object in the model frame.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PackObject {
    pub name: String,
    pub description: Option<String>,
    pub properties: std::collections::BTreeMap<String, String>,
    /// Model-frame geometry; material indices into [`PackScene::materials`].
    pub mesh: IndexedMesh,
}

/// Every input merged into the model frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct PackScene {
    pub objects: Vec<PackObject>,
    pub materials: Vec<Material>,
    /// Where model (0, 0, 0) is in the sources' coordinates, metres.
    pub source_origin_m: DVec3,
    /// Metres per unit of the first source: the unit `scene.toml`'s coordinates are in.
    pub source_meters_per_unit: f64,
    /// The sources' up axis: `scene.toml`'s coordinates are the sources' own, turned
    /// upright as their vertices are.
    pub source_up: UpAxis,
}

/// A `[spawn]` closer to the models than this is never said to be far from them (see
/// [`PackScene::spawn_far_outside`]), whatever their size: a street or a square around
/// a single building.
const SPAWN_SLACK_M: f32 = 100.0;

impl PackScene {
    /// The bounds of every object, model frame.
    pub fn bounds(&self) -> Aabb {
        (self.objects.iter()).fold(Aabb::EMPTY, |b, o| b.union(&o.mesh.aabb()))
    }

    /// A point of `scene.toml`'s frame (the first source's units and coordinates) in the
    /// model frame.
    pub fn to_model(&self, p: [f64; 3]) -> Vec3 {
        // As the loaders turn a Z-up source's vertices (x, y, z) → (x, z, −y); the
        // spawn and the georeference's origin stayed Z-up, 0.6 m off in a bathroom.
        let [x, y, z] = p;
        let upright = match self.source_up {
            UpAxis::Y => DVec3::new(x, y, z),
            UpAxis::Z => DVec3::new(x, z, -y),
        };
        (upright * self.source_meters_per_unit - self.source_origin_m).as_vec3()
    }

    /// How far (metres) the model-frame point `spawn` lies outside the models, when that
    /// is more than the models' own size and [`SPAWN_SLACK_M`]: a walker put there
    /// stands in empty space, out of sight of everything (a coordinate in the wrong
    /// unit, or in a frame other than the first model's).
    pub fn spawn_far_outside(&self, spawn: Vec3) -> Option<f32> {
        let bounds = self.bounds();
        if bounds.is_empty() {
            return None;
        }
        let outside = (bounds.min - spawn).max(spawn - bounds.max).max(Vec3::ZERO);
        let distance = outside.length();
        (distance > SPAWN_SLACK_M.max(bounds.size().max_element())).then_some(distance)
    }
}

/// Loads every model (in parallel, results in input order) with `up` and `asset_root`;
/// returns the scenes and the loaders' warnings.
pub(crate) fn load_all(
    models: &[PathBuf],
    up: UpAxis,
    asset_root: Option<&Path>,
    progress: &(dyn Fn() + Sync),
) -> Result<(Vec<Scene>, Vec<String>), BuildError> {
    let options = LoadOptions {
        up,
        asset_root: asset_root.map(Path::to_path_buf),
        ..LoadOptions::default()
    };
    let loaded: Vec<_> = models
        .par_iter()
        .map(|path| {
            let result = meshwalk_io::load(path, &options);
            progress();
            result
        })
        .collect();
    let mut scenes = Vec::with_capacity(loaded.len());
    let mut warnings = Vec::new();
    for result in loaded {
        let loaded = result?;
        warnings.extend(loaded.warnings.iter().map(ToString::to_string));
        scenes.push(loaded.scene);
    }
    Ok((scenes, warnings))
}

/// The names under `config`'s `[objects]` that no object of `scenes` has, in order.
pub(crate) fn unmatched_objects<'a>(
    scenes: &'a [Scene],
    config: &'a SceneConfig,
) -> impl Iterator<Item = &'a str> {
    config.objects.keys().map(String::as_str).filter(|name| {
        !(scenes.iter())
            .flat_map(|s| &s.objects)
            .any(|o| o.name == *name)
    })
}

/// Merges `scenes` into one model frame: metres (the config's `meters_per_unit`
/// replacing each scene's own when set), recentred on the first scene's origin, every
/// transform applied; then renames and describes objects as the config says.
pub(crate) fn merge(scenes: Vec<Scene>, config: &SceneConfig) -> PackScene {
    let meters = |scene: &Scene| config.meters_per_unit.unwrap_or(scene.meters_per_unit);
    let source_origin_m = scenes.first().map_or(DVec3::ZERO, |s| s.origin * meters(s));
    let mut merged = PackScene {
        source_origin_m,
        source_meters_per_unit: scenes.first().map_or(1.0, meters),
        source_up: scenes.first().map_or(UpAxis::Y, |s| s.source_up),
        ..PackScene::default()
    };
    for scene in scenes {
        let scale = meters(&scene);
        let offset = (scene.origin * scale - source_origin_m).as_vec3();
        let material_base = merged.materials.len() as u32;
        for object in scene.objects {
            let mut mesh = bake(object.mesh, object.transform, scale as f32, offset);
            for range in &mut mesh.material_ranges {
                range.material += material_base;
            }
            let overrides = config.objects.get(&object.name);
            merged.objects.push(PackObject {
                name: overrides
                    .and_then(|o| o.name.clone())
                    .unwrap_or(object.name),
                description: overrides
                    .and_then(|o| o.description.clone())
                    .or(object.description),
                properties: object.properties,
                mesh,
            });
        }
        merged.materials.extend(scene.materials);
    }
    merged.objects.retain(|o| o.mesh.triangle_count() > 0);
    for object in &mut merged.objects {
        drop_unused_uvs(&mut object.mesh, &merged.materials);
    }
    merged
}

/// Texture coordinates of a mesh none of whose materials has a texture draw nothing,
/// yet they cost 8 bytes a vertex in every level and their seams hold the simplifier
/// back; they go.
fn drop_unused_uvs(mesh: &mut IndexedMesh, materials: &[Material]) {
    let textured = mesh.material_ranges.iter().any(|r| {
        materials[r.material as usize]
            .texture
            .as_ref()
            .is_some_and(|t| !matches!(t.source, meshwalk_mesh::TextureSource::Missing))
    });
    if !textured {
        mesh.uvs = None;
    }
}

/// `mesh` with `transform`, then the unit scale, then `offset` applied to its
/// positions (and the transform's normal matrix to its normals).
fn bake(mut mesh: IndexedMesh, transform: Mat4, scale: f32, offset: Vec3) -> IndexedMesh {
    let placed = Mat4::from_translation(offset) * Mat4::from_scale(Vec3::splat(scale)) * transform;
    if placed == Mat4::IDENTITY {
        return mesh;
    }
    for p in &mut mesh.positions {
        *p = placed.transform_point3(*p);
    }
    if transform != Mat4::IDENTITY {
        let normal_matrix = Mat3::from_mat4(transform).inverse().transpose();
        for n in mesh.normals.iter_mut().flatten() {
            let turned = normal_matrix * *n;
            *n = turned.try_normalize().unwrap_or(*n);
        }
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use meshwalk_mesh::{MaterialRange, Object};

    fn triangle_scene(origin: DVec3, meters_per_unit: f64) -> Scene {
        let mesh = IndexedMesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Z],
            indices: vec![0, 1, 2],
            material_ranges: vec![MaterialRange {
                material: 0,
                first_triangle: 0,
                triangle_count: 1,
            }],
            ..IndexedMesh::default()
        };
        Scene {
            objects: vec![Object {
                name: "t".into(),
                mesh,
                transform: Mat4::from_translation(Vec3::new(0.0, 2.0, 0.0)),
                ..Object::default()
            }],
            materials: vec![Material::named("m")],
            origin,
            meters_per_unit,
            ..Scene::default()
        }
    }

    #[test]
    fn merging_bakes_transforms_units_and_origins_and_renumbers_materials() {
        let first = triangle_scene(DVec3::new(100.0, 0.0, 0.0), 1.0);
        let second = triangle_scene(DVec3::new(10_100.0, 0.0, 0.0), 0.01);
        let merged = merge(vec![first, second], &SceneConfig::default());
        assert_eq!(merged.source_origin_m, DVec3::new(100.0, 0.0, 0.0));
        assert_eq!(
            merged.objects[0].mesh.positions[1],
            Vec3::new(1.0, 2.0, 0.0)
        );
        // 10 100 cm is 101 m, 1 m east of the first origin; the cm triangle is small.
        assert_eq!(
            merged.objects[1].mesh.positions[0],
            Vec3::new(1.0, 0.02, 0.0)
        );
        assert_eq!(
            merged.objects[1].mesh.positions[1],
            Vec3::new(1.01, 0.02, 0.0)
        );
        assert_eq!(merged.objects[1].mesh.material_ranges[0].material, 1);
        assert_eq!(merged.materials.len(), 2);
    }
}
