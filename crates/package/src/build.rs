//! The build's stages, in order: load (and hash), simplify alongside index, encode,
//! write. Each stage is a function; [`build_site`] and [`build_scene_site`] only differ
//! in where the scene comes from.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use meshwalk_geom::{Aabb, Ray, Vec3};
use meshwalk_mesh::{IndexedMesh, Scene, UpAxis};
use meshwalk_simplify::SimplifyOptions;
use meshwalk_spatial::{
    CollisionIndex, CollisionOptions, LinearOctree, MeshInput, Octree, OctreeOptions,
};
use rayon::prelude::*;
use sha2::{Digest, Sha256};

use crate::config::{check_lod_ratios, SceneConfig, UpName};
use crate::inputs::{gather, load_all, merge, unmatched_objects, PackScene};
use crate::layout::{encode, material_entry, plan, Bundle};
use crate::lod::{chain, Level};
use crate::manifest::{
    BuildKey, CollisionEntry, Frame, Georeference, LevelEntry, Manifest, MeshFile, ObjectEntry,
    OctreeEntry, PickEntry, Spawn, Totals, COLLISION_FILE, FORMAT_NAME, FORMAT_VERSION,
    MANIFEST_FILE, OCTREE_FILE, PICK_FILE,
};
use crate::reach;
use crate::site;
use crate::{BuildError, BuildOptions, BuildReport, Progress, Stage, DEFAULT_LOD_RATIOS};

/// The generator string written into manifests.
const GENERATOR: &str = concat!("meshwalk ", env!("CARGO_PKG_VERSION"));

/// Builds a site from model files and folders (see [`BuildOptions`]); `inputs` may
/// include one `scene.toml`, and a folder's own `scene.toml` is used too.
pub fn build_site(
    inputs: &[PathBuf],
    options: &BuildOptions,
    progress: &dyn Progress,
) -> Result<BuildReport, BuildError> {
    let started = Instant::now();
    site::check_site_folder(&options.site)?;
    let gathered = gather(inputs, &options.site)?;
    let config = match &gathered.config {
        Some(path) => SceneConfig::read(path)?,
        None => SceneConfig::default(),
    };
    let up = options.up.unwrap_or(match config.up {
        Some(UpName::Z) => UpAxis::Z,
        _ => UpAxis::Y,
    });
    progress.start(Stage::Load, gathered.models.len() as u64);
    let (scenes, load_warnings) =
        load_all(&gathered.models, up, options.asset_root.as_deref(), &|| {
            progress.advance(Stage::Load, 1)
        })?;
    let mut warnings = gathered.skipped;
    warnings.extend(load_warnings);
    if let Some(path) = &gathered.config {
        // A misspelt name would otherwise leave its object as it was without a word.
        warnings.extend(unmatched_objects(&scenes, &config).map(|name| {
            format!(
                "{}: [objects.\"{name}\"] names no object of the models",
                path.display()
            )
        }));
    }
    let scene = merge(scenes, &config);
    if let (Some(path), Some(spawn)) = (&gathered.config, config.spawn) {
        if let Some(distance) = scene.spawn_far_outside(scene.to_model(spawn.position)) {
            let [x, y, z] = spawn.position;
            warnings.push(format!(
                "{}: [spawn] at ({x}, {y}, {z}) is {distance:.0} m outside the models: the \
                 walker starts in empty space (is it in the first model's units and frame?)",
                path.display()
            ));
        }
    }
    run(scene, &config, options, inputs, warnings, started, progress)
}

/// Builds a site from a scene already in memory (the generated demo campus), with
/// `config` saying what `scene.toml` would.
pub fn build_scene_site(
    scene: Scene,
    config: &SceneConfig,
    options: &BuildOptions,
    progress: &dyn Progress,
) -> Result<BuildReport, BuildError> {
    let started = Instant::now();
    site::check_site_folder(&options.site)?;
    progress.start(Stage::Load, 1);
    let scene = merge(vec![scene], config);
    progress.advance(Stage::Load, 1);
    run(scene, config, options, &[], Vec::new(), started, progress)
}

/// What every stage after loading needs to know.
struct Settings {
    ratios: Vec<f32>,
    /// Every LOD step's options but its target (`[simplify]` in `scene.toml`).
    simplify: SimplifyOptions,
    eye_height_m: f32,
}

fn run(
    scene: PackScene,
    config: &SceneConfig,
    options: &BuildOptions,
    inputs: &[PathBuf],
    mut warnings: Vec<String>,
    started: Instant,
    progress: &dyn Progress,
) -> Result<BuildReport, BuildError> {
    if scene.objects.is_empty() {
        return Err(BuildError::Empty);
    }
    let ratios = options
        .lod_ratios
        .clone()
        .or_else(|| config.lod_ratios.clone())
        .unwrap_or_else(|| DEFAULT_LOD_RATIOS.to_vec());
    check_lod_ratios(&ratios).map_err(BuildError::Options)?;
    if ratios.is_empty() {
        // Allowed (a small scene needs none), but then the first view is everything.
        warnings.push(
            "no levels of detail (the LOD ratios are an empty list): the first view downloads \
             every object at full detail"
                .into(),
        );
    }
    let settings = Settings {
        ratios,
        simplify: config.simplify.unwrap_or_default().options(),
        eye_height_m: config
            .eye_height_m
            .unwrap_or(CollisionOptions::default().eye_height_m),
    };
    let key = build_key(&scene, config, &settings);
    progress.finish(Stage::Load);
    let mut times = vec![(Stage::Load, started.elapsed())];

    if options.clean {
        // What the build reads must survive the emptying.
        let read = (inputs.iter())
            .chain(&options.viewer)
            .chain(&options.asset_root);
        site::check_clean(&options.site, read)?;
    } else if !options.force {
        if let Some(previous) = site::read_manifest(&options.site) {
            if previous.build.key == key && site::intact(&options.site, &previous) {
                return reuse(previous, options, warnings, times, started);
            }
        }
    }

    let (levels, index, simplify_time, index_time) =
        simplify_and_index(&scene, &settings, progress)?;
    times.push((Stage::Simplify, simplify_time));
    let stage = Instant::now();
    let pick = pick_index(&scene, &levels)?;
    times.push((Stage::Index, index_time + stage.elapsed()));
    let (octree, collision) = index;

    let stage = Instant::now();
    let level_counts: Vec<usize> = levels.iter().map(|l| l.len() + 1).collect();
    let bundles = plan(&level_counts, &octree);
    progress.start(Stage::Encode, bundles.len() as u64 + 2);
    let mesh_of = |id: u32, level: u32| -> &IndexedMesh {
        match level {
            0 => &scene.objects[id as usize].mesh,
            l => &levels[id as usize][l as usize - 1].mesh,
        }
    };
    let names: Vec<String> = scene.objects.iter().map(|o| o.name.clone()).collect();
    let encoded: Vec<_> = bundles
        .par_iter()
        .map(|bundle| {
            let result = encode(
                bundle,
                &names,
                &scene.materials,
                scene.source_origin_m,
                mesh_of,
            )
            .map_err(|source| BuildError::Encode {
                path: bundle.path.clone(),
                source,
            });
            progress.advance(Stage::Encode, 1);
            result
        })
        .collect();
    let octree_bytes = octree.to_bytes();
    let collision_bytes = collision.to_bytes();
    let pick_bytes = pick.to_bytes();
    progress.advance(Stage::Encode, 2);
    let mut files = Vec::with_capacity(bundles.len() + 3);
    let mut mesh_files = Vec::with_capacity(bundles.len());
    for (bundle, encoded) in bundles.iter().zip(encoded) {
        let encoded = encoded?;
        mesh_files.push(mesh_file(bundle, &encoded.glb, encoded.materials));
        files.push((bundle.path.clone(), encoded.glb));
    }
    let manifest = assemble(
        &scene,
        config,
        &settings,
        key,
        &levels,
        &bundles,
        mesh_files,
        (&octree, &octree_bytes),
        (&collision, &collision_bytes),
        (&pick, &pick_bytes),
    );
    files.push((OCTREE_FILE.into(), octree_bytes));
    files.push((COLLISION_FILE.into(), collision_bytes));
    files.push((PICK_FILE.into(), pick_bytes));
    progress.finish(Stage::Encode);
    times.push((Stage::Encode, stage.elapsed()));

    let stage = Instant::now();
    progress.start(Stage::Write, files.len() as u64 + 1);
    let (bytes_written, viewer_files) = write(&files, &manifest, options, progress)?;
    progress.finish(Stage::Write);
    times.push((Stage::Write, stage.elapsed()));
    Ok(report(
        manifest,
        options,
        false,
        bytes_written,
        viewer_files,
        warnings,
        times,
        started,
    ))
}

/// The LOD chains of every object (in parallel, in object order) and, at the same time,
/// the octree and the collision index over full detail; with each side's wall time.
#[allow(clippy::type_complexity)]
fn simplify_and_index(
    scene: &PackScene,
    settings: &Settings,
    progress: &dyn Progress,
) -> Result<
    (
        Vec<Vec<Level>>,
        (LinearOctree, CollisionIndex),
        Duration,
        Duration,
    ),
    BuildError,
> {
    let total: u64 = scene
        .objects
        .iter()
        .map(|o| o.mesh.triangle_count() as u64)
        .sum();
    progress.start(Stage::Simplify, total);
    progress.start(Stage::Index, 2);
    let ((levels, simplify_time), (index, index_time)) = rayon::join(
        || {
            let start = Instant::now();
            let levels: Result<Vec<Vec<Level>>, BuildError> = scene
                .objects
                .par_iter()
                .map(|object| {
                    let levels = chain(&object.mesh, &settings.ratios, &settings.simplify);
                    let levels = levels.map_err(|source| BuildError::Simplify {
                        object: object.name.clone(),
                        source,
                    });
                    progress.advance(Stage::Simplify, object.mesh.triangle_count() as u64);
                    levels
                })
                .collect();
            progress.finish(Stage::Simplify);
            (levels, start.elapsed())
        },
        || {
            let start = Instant::now();
            let index = index(scene, settings, progress);
            progress.finish(Stage::Index);
            (index, start.elapsed())
        },
    );
    Ok((levels?, index?, simplify_time, index_time))
}

/// The linear octree over the objects' full-detail boxes and the walking collision index
/// over their full-detail triangles (never a render level: a simplified wall may have
/// gaps) that a ground walker can reach (see [`reach`]).
fn index(
    scene: &PackScene,
    settings: &Settings,
    progress: &dyn Progress,
) -> Result<(LinearOctree, CollisionIndex), BuildError> {
    let boxes: Vec<Aabb> = scene.objects.iter().map(|o| o.mesh.aabb()).collect();
    let octree = LinearOctree::from_octree(&Octree::build(&boxes, OctreeOptions::default())?);
    progress.advance(Stage::Index, 1);
    let meshes: Vec<MeshInput<'_>> = scene
        .objects
        .iter()
        .map(|o| MeshInput {
            positions: &o.mesh.positions,
            indices: &o.mesh.indices,
        })
        .collect();
    let options = CollisionOptions {
        eye_height_m: settings.eye_height_m,
        ..CollisionOptions::default()
    };
    let kept = reach::reachable(&meshes, options.height_limit_m(), reach::MARGIN_M);
    let meshes: Vec<MeshInput<'_>> = meshes
        .iter()
        .zip(&kept)
        .map(|(m, indices)| MeshInput {
            positions: m.positions,
            indices,
        })
        .collect();
    let collision = CollisionIndex::build(&meshes, &options)?;
    progress.advance(Stage::Index, 1);
    Ok((octree, collision))
}

/// The pick index: every object's coarsest level (what the first view draws, so a long
/// press names what the finger is on), object ids the manifest's, with cells over the
/// whole height of the scene (picking uses the BVH; the cells are few and large).
fn pick_index(scene: &PackScene, levels: &[Vec<Level>]) -> Result<CollisionIndex, BuildError> {
    let meshes: Vec<MeshInput<'_>> = scene
        .objects
        .iter()
        .zip(levels)
        .map(|(object, chain)| {
            let mesh = chain.last().map_or(&object.mesh, |l| &l.mesh);
            MeshInput {
                positions: &mesh.positions,
                indices: &mesh.indices,
            }
        })
        .collect();
    let bounds = scene.bounds();
    let size = bounds.size();
    let height = if size.y.is_finite() {
        size.y.max(1.0) + 1.0
    } else {
        1.0
    };
    let options = CollisionOptions {
        eye_height_m: height,
        obstacle_height_m: height,
        cell_size_m: pick_cell_size(size, height),
    };
    Ok(CollisionIndex::build(&meshes, &options)?)
}

/// Cells of the pick index: the longest of the scene's horizontal sides and the
/// `height` it covers, over [`PICK_CELLS`] (the cells only serve walker-style segment
/// queries, which nothing asks of this index).
fn pick_cell_size(size: Vec3, height: f32) -> Option<f32> {
    let side = size.x.max(size.z).max(height);
    (side.is_finite() && side > 0.0).then(|| side / PICK_CELLS)
}

/// Cells of the pick index's grid along its longest side, the height it covers
/// included: cells sized by the horizontal sides alone stacked layer on layer for a
/// tall or a small scene (a 20 m tower base 150 m high: 17 × 17 × 301 cells for 10
/// triangles; the bunny in millimetres, 4.4 MB; at a micrometre a unit, the grid did
/// not fit in memory).
const PICK_CELLS: f32 = 16.0;

/// SHA-256 over everything that shapes the output: the format and generator, the
/// settings, the configuration, and the merged scene's content (texture bytes
/// included), so a changed MTL or texture rebuilds even when the model file did not
/// change.
fn build_key(scene: &PackScene, config: &SceneConfig, settings: &Settings) -> String {
    let mut h = Sha256::new();
    let mut field = |bytes: &[u8]| {
        h.update((bytes.len() as u64).to_le_bytes());
        h.update(bytes);
    };
    field(FORMAT_NAME.as_bytes());
    field(&FORMAT_VERSION.to_le_bytes());
    field(GENERATOR.as_bytes());
    // The code itself (see build.rs): one version number spans many simplifiers.
    field(env!("MESHWALK_CODE_KEY").as_bytes());
    field(&floats(&settings.ratios));
    // The simplifier's settings as they stand, defaults included: a version whose
    // defaults differ builds anew.
    field(format!("{:?}", settings.simplify).as_bytes());
    field(&settings.eye_height_m.to_le_bytes());
    // What the walking and pick indices are built from.
    field(b"collision: reachable from standing levels; pick: coarsest levels");
    field(&reach::MARGIN_M.to_le_bytes());
    field(&reach::CELL_M.to_le_bytes());
    field(serde_json::to_string(config).unwrap_or_default().as_bytes());
    for c in scene.source_origin_m.to_array() {
        field(&c.to_le_bytes());
    }
    field(&scene.source_meters_per_unit.to_le_bytes());
    for material in &scene.materials {
        field(material.name.as_bytes());
        field(&floats(material.base_color));
        if let Some(texture) = &material.texture {
            field(texture.uri.as_bytes());
            match &texture.source {
                meshwalk_mesh::TextureSource::File(path) => {
                    field(&std::fs::read(path).unwrap_or_default());
                }
                meshwalk_mesh::TextureSource::Embedded { bytes, .. } => field(bytes),
                meshwalk_mesh::TextureSource::Missing => field(b"missing"),
            }
        }
    }
    for object in &scene.objects {
        field(object.name.as_bytes());
        field(object.description.as_deref().unwrap_or("\0").as_bytes());
        for (k, v) in &object.properties {
            field(k.as_bytes());
            field(v.as_bytes());
        }
        let mesh = &object.mesh;
        field(&floats(mesh.positions.iter().flat_map(|p| p.to_array())));
        if let Some(normals) = &mesh.normals {
            field(&floats(normals.iter().flat_map(|n| n.to_array())));
        }
        if let Some(uvs) = &mesh.uvs {
            field(&floats(uvs.iter().flat_map(|uv| uv.to_array())));
        }
        field(
            &mesh
                .indices
                .iter()
                .flat_map(|i| i.to_le_bytes())
                .collect::<Vec<u8>>(),
        );
        for r in &mesh.material_ranges {
            field(
                &[r.material, r.first_triangle, r.triangle_count]
                    .map(u32::to_le_bytes)
                    .concat(),
            );
        }
    }
    site::hex(&h.finalize())
}

fn floats<'a>(values: impl IntoIterator<Item = impl std::borrow::Borrow<f32> + 'a>) -> Vec<u8> {
    values
        .into_iter()
        .flat_map(|v| v.borrow().to_le_bytes())
        .collect()
}

fn mesh_file(bundle: &Bundle, glb: &[u8], materials: Vec<u32>) -> MeshFile {
    MeshFile {
        path: bundle.path.clone(),
        bytes: glb.len() as u64,
        sha256: site::sha256_hex(glb),
        level: bundle.level,
        octree_node: bundle.octree_node,
        objects: bundle.members.iter().map(|&(id, _)| id).collect(),
        materials,
    }
}

/// The manifest of a built package.
#[allow(clippy::too_many_arguments)]
fn assemble(
    scene: &PackScene,
    config: &SceneConfig,
    settings: &Settings,
    key: String,
    levels: &[Vec<Level>],
    bundles: &[Bundle],
    files: Vec<MeshFile>,
    (octree, octree_bytes): (&LinearOctree, &[u8]),
    (collision, collision_bytes): (&CollisionIndex, &[u8]),
    (pick, pick_bytes): (&CollisionIndex, &[u8]),
) -> Manifest {
    // (object, level) → (file, node), read off the plan.
    let mut place = vec![Vec::new(); scene.objects.len()];
    for (f, bundle) in bundles.iter().enumerate() {
        for (node, &(id, level)) in bundle.members.iter().enumerate() {
            let slots = &mut place[id as usize];
            if slots.len() <= level as usize {
                slots.resize(level as usize + 1, (0, 0));
            }
            slots[level as usize] = (f as u32, node as u32);
        }
    }
    let mut bounds = Aabb::EMPTY;
    let objects: Vec<ObjectEntry> = scene
        .objects
        .iter()
        .enumerate()
        .map(|(id, object)| {
            let aabb = object.mesh.aabb();
            bounds = bounds.union(&aabb);
            let chain = std::iter::once((object.mesh.triangle_count(), 0.0)).chain(
                levels[id]
                    .iter()
                    .map(|l| (l.mesh.triangle_count(), l.error_m)),
            );
            ObjectEntry {
                id: id as u32,
                name: object.name.clone(),
                description: object.description.clone(),
                properties: object.properties.clone(),
                aabb: aabb.into(),
                levels: chain
                    .zip(&place[id])
                    .map(|((triangles, error_m), &(file, node))| LevelEntry {
                        triangles: triangles as u32,
                        error_m,
                        file,
                        node,
                    })
                    .collect(),
            }
        })
        .collect();
    let to_model = |p: [f64; 3]| scene.to_model(p).to_array();
    let georeference = config.georeference.map(|g| Georeference {
        latitude_deg: g.latitude_deg,
        longitude_deg: g.longitude_deg,
        altitude_m: g.altitude_m,
        heading_deg: heading(g.heading_deg),
        origin_model: to_model(g.origin),
    });
    let spawn = match config.spawn {
        Some(s) => Spawn {
            position: to_model(s.position),
            yaw_deg: s.yaw_deg,
        },
        None => default_spawn(&bounds, collision),
    };
    let package_bytes = files.iter().map(|f| f.bytes).sum::<u64>()
        + (octree_bytes.len() + collision_bytes.len() + pick_bytes.len()) as u64;
    let totals = Totals {
        objects: objects.len() as u32,
        source_triangles: objects
            .iter()
            .map(|o| u64::from(o.levels[0].triangles))
            .sum(),
        coarse_triangles: objects
            .iter()
            .map(|o| u64::from(o.levels.last().map_or(0, |l| l.triangles)))
            .sum(),
        files: files.len() as u32,
        bytes: package_bytes,
        coarse_bytes: files[0].bytes + octree_bytes.len() as u64,
    };
    Manifest {
        format: FORMAT_NAME.into(),
        version: FORMAT_VERSION,
        generator: GENERATOR.into(),
        build: BuildKey { key },
        frame: Frame {
            source_origin: scene.source_origin_m.to_array(),
            ..Frame::default()
        },
        bounds: bounds.into(),
        georeference,
        spawn,
        eye_height_m: settings.eye_height_m,
        materials: scene.materials.iter().map(material_entry).collect(),
        files,
        objects,
        octree: OctreeEntry {
            file: OCTREE_FILE.into(),
            bytes: octree_bytes.len() as u64,
            sha256: site::sha256_hex(octree_bytes),
            nodes: octree.nodes().len() as u32,
            items: octree.len() as u32,
        },
        collision: CollisionEntry {
            file: COLLISION_FILE.into(),
            bytes: collision_bytes.len() as u64,
            sha256: site::sha256_hex(collision_bytes),
            triangles: collision.triangle_count() as u32,
            cell_size_m: collision.cell_size_m(),
            height_limit_m: collision.height_limit_m(),
        },
        pick: PickEntry {
            file: PICK_FILE.into(),
            bytes: pick_bytes.len() as u64,
            sha256: site::sha256_hex(pick_bytes),
            triangles: pick.triangle_count() as u32,
        },
        totals,
    }
}

/// A heading in degrees as the manifest holds it, in [0, 360). `rem_euclid` alone rounds
/// a tiny negative heading (-1e-20) up to 360 itself.
fn heading(degrees: f64) -> f64 {
    let turned = degrees.rem_euclid(360.0);
    if turned < 360.0 {
        turned
    } else {
        0.0
    }
}

/// Without a configured spawn: on the ground near the scene's south edge (+Z), in the
/// middle east–west, looking north (−Z) across it. The ground is the lowest surface
/// under that point, not the first one a ray from above meets: that was the roof of a
/// closed room (the Cornell box's ceiling), with the walker on top of it, outside.
fn default_spawn(bounds: &Aabb, collision: &CollisionIndex) -> Spawn {
    let size = bounds.size();
    let x = bounds.center().x;
    let z = bounds.max.z - 0.05 * size.z;
    // Below a hit by this much, the next cast starts past the surface it hit.
    let step = (1e-5 * size.y).max(1e-3);
    let mut from = Vec3::new(x, bounds.max.y + 1.0, z);
    let mut ground = None;
    for _ in 0..MAX_SPAWN_LAYERS {
        let reach = from.y - bounds.min.y + 1.0;
        let Some(hit) = Ray::new(from, Vec3::NEG_Y).and_then(|ray| collision.pick(&ray, reach))
        else {
            break;
        };
        ground = Some(hit.point.y);
        from = Vec3::new(x, hit.point.y - step, z);
    }
    Spawn {
        position: [x, ground.unwrap_or(bounds.min.y), z],
        yaw_deg: 0.0,
    }
}

/// Most surfaces [`default_spawn`] passes through on its way down: the floors of a tall
/// building, and then some.
const MAX_SPAWN_LAYERS: usize = 256;

/// Writes the package: the old manifest retired first (or everything removed with
/// `clean`), then the files, the viewer, the stale files' removal and, last, the new
/// manifest. Returns the package bytes written and the viewer files copied.
fn write(
    files: &[(String, Vec<u8>)],
    manifest: &Manifest,
    options: &BuildOptions,
    progress: &dyn Progress,
) -> Result<(u64, usize), BuildError> {
    let root = &options.site;
    std::fs::create_dir_all(root).map_err(|source| BuildError::Io {
        path: root.clone(),
        source,
    })?;
    let previous = site::last_complete_manifest(root);
    if options.clean {
        site::clean(root)?;
    }
    site::retire_manifest(root)?;
    let mut bytes = 0;
    for (path, content) in files {
        site::write_atomic(&root.join(path), content)?;
        bytes += content.len() as u64;
        progress.advance(Stage::Write, 1);
    }
    let viewer_files = install_viewer(options.viewer.as_deref(), root, manifest)?;
    if let (Some(previous), false) = (&previous, options.clean) {
        site::remove_stale(root, previous, manifest)?;
    }
    let text = manifest.to_json();
    site::write_atomic(&root.join(MANIFEST_FILE), text.as_bytes())?;
    site::finish(root)?;
    progress.advance(Stage::Write, 1);
    Ok((bytes + text.len() as u64, viewer_files))
}

/// Copies the viewer, or writes the placeholder page when there is none.
fn install_viewer(
    viewer: Option<&Path>,
    site: &Path,
    manifest: &Manifest,
) -> Result<usize, BuildError> {
    match viewer {
        Some(viewer) => site::copy_viewer(viewer, site),
        None => {
            site::write_atomic(
                &site.join("index.html"),
                site::placeholder_index(manifest).as_bytes(),
            )?;
            Ok(0)
        }
    }
}

/// The unchanged package is kept; only the viewer is installed again (it may have been
/// rebuilt since).
fn reuse(
    manifest: Manifest,
    options: &BuildOptions,
    warnings: Vec<String>,
    times: Vec<(Stage, Duration)>,
    started: Instant,
) -> Result<BuildReport, BuildError> {
    let viewer_files = install_viewer(options.viewer.as_deref(), &options.site, &manifest)?;
    Ok(report(
        manifest,
        options,
        true,
        0,
        viewer_files,
        warnings,
        times,
        started,
    ))
}

#[allow(clippy::too_many_arguments)]
fn report(
    manifest: Manifest,
    options: &BuildOptions,
    reused: bool,
    bytes_written: u64,
    viewer_files: usize,
    warnings: Vec<String>,
    stage_times: Vec<(Stage, Duration)>,
    started: Instant,
) -> BuildReport {
    let deepest = manifest
        .objects
        .iter()
        .map(|o| o.levels.len())
        .max()
        .unwrap_or(0);
    let triangles_per_level = (0..deepest)
        .map(|l| {
            manifest
                .objects
                .iter()
                .map(|o| u64::from(o.levels[l.min(o.levels.len() - 1)].triangles))
                .sum()
        })
        .collect();
    BuildReport {
        site: options.site.clone(),
        reused,
        objects: manifest.objects.len(),
        source_triangles: manifest.totals.source_triangles,
        triangles_per_level,
        coarse_triangles: manifest.totals.coarse_triangles,
        mesh_files: manifest.files.len(),
        bytes_written,
        package_bytes: manifest.totals.bytes,
        coarse_view_bytes: manifest.totals.coarse_bytes,
        manifest_bytes: manifest.to_json().len() as u64,
        viewer_files,
        stage_times,
        total_time: started.elapsed(),
        warnings,
        manifest,
    }
}

#[cfg(test)]
mod tests {
    use super::heading;

    #[test]
    fn a_heading_is_in_0_to_360() {
        assert_eq!(heading(-1e-20), 0.0);
        assert_eq!(heading(-90.0), 270.0);
        assert_eq!(heading(720.5), 0.5);
        assert!(heading(-1e-12) < 360.0);
    }
}
