//! Sites built from real models: every GLB passes glTF-Validator, the manifest matches
//! the documented schema, the blobs read back to what was built, two builds give the
//! same bytes at any thread count, unchanged inputs are reused, and a failed build
//! leaves no manifest.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use sha2::Digest;

use meshwalk_io::LoadOptions;
use meshwalk_package::manifest::{MANIFEST_FILE, OCTREE_FILE, PICK_FILE};
use meshwalk_package::{build_site, BuildError, BuildOptions, Manifest, NoProgress};
use meshwalk_spatial::{
    CollisionIndex, CollisionOptions, LinearOctree, MeshInput, Octree, OctreeOptions,
};

const WORKSPACE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
const CAMPUS_MINI: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../examples/models/campus-mini.obj"
);
const SHARED_MODELS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/models");
const SHARED_SCENES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/scenes");

/// A temporary folder removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let path =
            std::env::temp_dir().join(format!("meshwalk-package-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).unwrap();
        TempDir(path)
    }

    fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn options(site: &Path) -> BuildOptions {
    BuildOptions::new(site)
}

fn read_manifest(site: &Path) -> Manifest {
    let text = std::fs::read_to_string(site.join(MANIFEST_FILE)).unwrap();
    Manifest::from_json(&text).unwrap()
}

/// Every file under `folder`, relative path → bytes.
fn contents(folder: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, folder: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        for entry in std::fs::read_dir(folder).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(root, &path, out);
            } else {
                let bytes = std::fs::read(&path).unwrap();
                out.insert(path.strip_prefix(root).unwrap().to_path_buf(), bytes);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(folder, folder, &mut out);
    out
}

/// Runs the Khronos validator once over every GLB the manifest lists.
fn assert_glbs_validate(site: &Path, manifest: &Manifest) {
    let validator = Path::new(WORKSPACE).join("tools/gltf-validator");
    assert!(
        validator.join("node_modules").exists(),
        "run: npm ci --prefix tools/gltf-validator (make test does)"
    );
    let files: Vec<PathBuf> = manifest.files.iter().map(|f| site.join(&f.path)).collect();
    let output = Command::new("node")
        .arg(validator.join("validate.mjs"))
        .args(&files)
        .output()
        .expect("node runs");
    let report = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "glTF-Validator:\n{report}");
    assert_eq!(report.lines().count(), files.len(), "{report}");
}

/// Validates `site`'s manifest.json against docs/scene-package.schema.json.
fn assert_manifest_matches_schema(site: &Path) {
    let schema_path = Path::new(WORKSPACE).join("docs/scene-package.schema.json");
    let schema: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(schema_path).unwrap()).unwrap();
    let instance: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(site.join(MANIFEST_FILE)).unwrap()).unwrap();
    let validator = jsonschema::validator_for(&schema).expect("the schema compiles");
    let errors: Vec<String> = validator
        .iter_errors(&instance)
        .map(|e| format!("{} at {}", e, e.instance_path))
        .collect();
    assert!(
        errors.is_empty(),
        "manifest breaks the schema:\n{}",
        errors.join("\n")
    );
}

/// The manifest's own consistency: ids, levels, file/node cross references, sizes and
/// hashes of what is on disk.
fn assert_manifest_consistent(site: &Path, manifest: &Manifest) {
    for (id, object) in manifest.objects.iter().enumerate() {
        assert_eq!(object.id as usize, id);
        assert!(!object.levels.is_empty());
        assert!(object
            .levels
            .windows(2)
            .all(|w| w[1].triangles < w[0].triangles && w[1].error_m >= w[0].error_m));
        assert_eq!(object.levels[0].error_m, 0.0);
        for level in &object.levels {
            let file = &manifest.files[level.file as usize];
            assert_eq!(
                file.objects[level.node as usize] as usize, id,
                "{}",
                file.path
            );
        }
        assert_eq!(
            object.levels.last().unwrap().file,
            0,
            "last level in coarse.glb"
        );
    }
    for (path, bytes, sha256) in manifest.listed_files() {
        let data = std::fs::read(site.join(path)).unwrap();
        assert_eq!(data.len() as u64, bytes, "{path}");
        let digest: String = sha2::Sha256::digest(&data)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        assert_eq!(digest, sha256, "{path}");
    }
}

/// Loads `path` as the builder does and returns its full-detail objects, baked.
fn full_detail(path: &str) -> Vec<(Vec<meshwalk_geom::Vec3>, Vec<u32>)> {
    let scene = meshwalk_io::load(Path::new(path), &LoadOptions::default())
        .unwrap()
        .scene;
    scene
        .objects
        .iter()
        .map(|o| (o.world_positions().collect(), o.mesh.indices.clone()))
        .collect()
}

#[test]
fn campus_mini_builds_a_valid_site_whose_blobs_are_what_was_built() {
    let site = TempDir::new("mini");
    let report = build_site(&[CAMPUS_MINI.into()], &options(site.path()), &NoProgress).unwrap();
    assert!(!report.reused);
    assert_eq!(report.objects, 3);
    assert_eq!(report.source_triangles, 26);
    let manifest = read_manifest(site.path());
    assert_eq!(manifest, report.manifest);
    assert_manifest_matches_schema(site.path());
    assert_manifest_consistent(site.path(), &manifest);
    assert_glbs_validate(site.path(), &manifest);
    assert_eq!(manifest.objects[1].name, "Library");
    assert!(site.path().join("index.html").is_file(), "placeholder page");

    // The octree blob is the octree of the objects' boxes, ids = manifest ids.
    let octree_blob = std::fs::read(site.path().join(OCTREE_FILE)).unwrap();
    let octree = LinearOctree::from_bytes(&octree_blob).unwrap();
    let boxes: Vec<_> = manifest.objects.iter().map(|o| o.aabb.into()).collect();
    let expected =
        LinearOctree::from_octree(&Octree::build(&boxes, OctreeOptions::default()).unwrap());
    assert_eq!(octree, expected);
    let mut ids = octree.item_ids().to_vec();
    ids.sort_unstable();
    assert_eq!(ids, [0, 1, 2]);

    // The collision blob is the index of the full-detail triangles a ground walker can
    // reach: on this flat lawn at y = 0, with nothing to stand on above it, those
    // starting at most H_r up (the two roofs, at 12 and 18 m, are left out; the walls
    // from the ground are kept whole).
    let collision_blob = std::fs::read(site.path().join(&manifest.collision.file)).unwrap();
    let collision = CollisionIndex::from_bytes(&collision_blob).unwrap();
    let options = CollisionOptions {
        eye_height_m: manifest.eye_height_m,
        ..CollisionOptions::default()
    };
    let band = options.height_limit_m();
    let objects: Vec<_> = full_detail(CAMPUS_MINI)
        .into_iter()
        .map(|(positions, indices)| {
            let kept: Vec<u32> = indices
                .chunks_exact(3)
                .filter(|t| t.iter().any(|&i| positions[i as usize].y <= band))
                .flatten()
                .copied()
                .collect();
            (positions, kept)
        })
        .collect();
    let inputs: Vec<MeshInput<'_>> = objects
        .iter()
        .map(|(positions, indices)| MeshInput { positions, indices })
        .collect();
    assert_eq!(collision, CollisionIndex::build(&inputs, &options).unwrap());
    assert_eq!(collision.to_bytes(), collision_blob);
    assert_eq!(collision.triangle_count(), 26 - 4, "both roofs left out");
    assert_eq!(manifest.collision.triangles, 22);

    // The pick blob indexes every object's coarsest level, ids = manifest ids: a ray
    // down onto the Library's roof names it, though the walking index has no roof.
    let pick_blob = std::fs::read(site.path().join(&manifest.pick.file)).unwrap();
    assert_eq!(manifest.pick.file, PICK_FILE);
    let pick = CollisionIndex::from_bytes(&pick_blob).unwrap();
    assert_eq!(pick.to_bytes(), pick_blob);
    assert_eq!(pick.triangle_count() as u32, manifest.pick.triangles);
    let coarse: u32 = manifest
        .objects
        .iter()
        .map(|o| o.levels.last().unwrap().triangles)
        .sum();
    assert_eq!(manifest.pick.triangles, coarse);
    let library: meshwalk_geom::Aabb = manifest.objects[1].aabb.into();
    let above = library.center() + meshwalk_geom::Vec3::new(0.0, 100.0, 0.0);
    let down = meshwalk_geom::Ray::new(above, meshwalk_geom::Vec3::NEG_Y).unwrap();
    let hit = pick.pick(&down, 1000.0).expect("the roof is pickable");
    assert_eq!(hit.object, 1);
    assert!((hit.point.y - library.max.y).abs() < 1e-3, "{hit:?}");
    let walk_hit = collision.pick(&down, 1000.0).expect("the lawn or floor");
    assert!(walk_hit.point.y < 1e-3, "no roof to walk on: {walk_hit:?}");
}

#[test]
fn two_builds_give_identical_bytes_at_any_thread_count() {
    let models = Path::new(SHARED_MODELS);
    let input: PathBuf = if models.join("rocker-arm.obj").is_file() {
        models.join("rocker-arm.obj")
    } else {
        eprintln!(
            "skipping the large model: {} is missing",
            models.join("rocker-arm.obj").display()
        );
        CAMPUS_MINI.into()
    };
    let one = TempDir::new("det-one");
    let many = TempDir::new("det-many");
    let single = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    single
        .install(|| {
            build_site(
                std::slice::from_ref(&input),
                &options(one.path()),
                &NoProgress,
            )
        })
        .unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .unwrap();
    pool.install(|| {
        build_site(
            std::slice::from_ref(&input),
            &options(many.path()),
            &NoProgress,
        )
    })
    .unwrap();
    let (a, b) = (contents(one.path()), contents(many.path()));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (path, bytes) in &a {
        assert!(
            bytes == &b[path],
            "{} differs between builds",
            path.display()
        );
    }
}

#[test]
fn unchanged_inputs_are_reused_and_a_changed_input_rebuilds() {
    let work = TempDir::new("reuse");
    let model = work.path().join("campus.obj");
    std::fs::copy(CAMPUS_MINI, &model).unwrap();
    std::fs::copy(
        Path::new(CAMPUS_MINI).with_extension("mtl"),
        work.path().join("campus-mini.mtl"),
    )
    .unwrap();
    let site = work.path().join("site");
    let first = build_site(std::slice::from_ref(&model), &options(&site), &NoProgress).unwrap();
    assert!(!first.reused);
    let before = contents(&site);
    let second = build_site(std::slice::from_ref(&model), &options(&site), &NoProgress).unwrap();
    assert!(second.reused, "unchanged inputs reuse the package");
    assert_eq!(second.bytes_written, 0);
    assert_eq!(contents(&site), before);

    let forced = BuildOptions {
        force: true,
        ..options(&site)
    };
    assert!(
        !build_site(std::slice::from_ref(&model), &forced, &NoProgress)
            .unwrap()
            .reused
    );

    // A changed MTL (not the OBJ) changes the content key.
    let mtl = work.path().join("campus-mini.mtl");
    let text = std::fs::read_to_string(&mtl)
        .unwrap()
        .replace("Kd 0.62", "Kd 0.7");
    std::fs::write(&mtl, text).unwrap();
    let third = build_site(std::slice::from_ref(&model), &options(&site), &NoProgress).unwrap();
    assert!(!third.reused);
    assert_ne!(third.manifest.build.key, first.manifest.build.key);

    // Other options are part of the key too.
    let coarser = BuildOptions {
        lod_ratios: Some(vec![0.3]),
        ..options(&site)
    };
    assert!(
        !build_site(std::slice::from_ref(&model), &coarser, &NoProgress)
            .unwrap()
            .reused
    );

    // And so are the simplifier's settings in scene.toml.
    let again = build_site(std::slice::from_ref(&model), &options(&site), &NoProgress).unwrap();
    let config = work.path().join("scene.toml");
    std::fs::write(&config, "[simplify]\nplacement = \"optimal\"\n").unwrap();
    let optimal = build_site(&[model, config], &options(&site), &NoProgress).unwrap();
    assert!(!optimal.reused);
    assert_ne!(optimal.manifest.build.key, again.manifest.build.key);
}

/// `scene.toml` renames and describes the objects it names, and warns of a name that
/// matches none (a typo would otherwise leave its object as it was without a word).
#[test]
fn scene_toml_describes_its_objects_and_warns_of_a_name_that_matches_none() {
    let work = TempDir::new("config-names");
    let model = work.path().join("campus.obj");
    std::fs::copy(CAMPUS_MINI, &model).unwrap();
    let config = work.path().join("scene.toml");
    std::fs::write(
        &config,
        "[objects.\"Libary\"]\ndescription = \"misspelt\"\n[objects.\"Library\"]\ndescription = \"Books\"\n",
    )
    .unwrap();
    let site = work.path().join("site");
    let report = build_site(&[model, config.clone()], &options(&site), &NoProgress).unwrap();
    let library = (report.manifest.objects.iter())
        .find(|o| o.name == "Library")
        .unwrap();
    assert_eq!(library.description.as_deref(), Some("Books"));
    let about_names: Vec<&String> = (report.warnings.iter())
        .filter(|w| w.contains("[objects."))
        .collect();
    assert_eq!(
        about_names,
        [&format!(
            "{}: [objects.\"Libary\"] names no object of the models",
            config.display()
        )]
    );
}

/// An empty list of LOD ratios is allowed, and said: the first view is then every
/// object at full detail (it was taken without a word).
#[test]
fn no_levels_of_detail_are_warned_of() {
    let work = TempDir::new("no-lods");
    let site = work.path().join("site");
    let options = BuildOptions {
        lod_ratios: Some(Vec::new()),
        ..options(&site)
    };
    let report = build_site(&[CAMPUS_MINI.into()], &options, &NoProgress).unwrap();
    assert!(
        report
            .warnings
            .iter()
            .any(|w| w.starts_with("no levels of detail")),
        "{:?}",
        report.warnings
    );
    assert!(report.manifest.objects.iter().all(|o| o.levels.len() == 1));
}

/// A `[spawn]` far outside the models (a coordinate in millimetres, or in another
/// frame) is kept as asked but warned of; one on or near them is not.
#[test]
fn scene_toml_warns_of_a_spawn_far_outside_the_models() {
    let work = TempDir::new("config-spawn");
    let model = work.path().join("campus.obj");
    std::fs::copy(CAMPUS_MINI, &model).unwrap();
    let config = work.path().join("scene.toml");
    let site = work.path().join("site");
    let about_spawn = |position: &str| {
        std::fs::write(&config, format!("[spawn]\nposition = {position}\n")).unwrap();
        let report = build_site(
            &[model.clone(), config.clone()],
            &options(&site),
            &NoProgress,
        )
        .unwrap();
        let warnings: Vec<String> = (report.warnings.into_iter())
            .filter(|w| w.contains("[spawn]"))
            .collect();
        (warnings, report.manifest.spawn.position)
    };
    let (near, _) = about_spawn("[0.0, 0.0, 40.0]");
    assert_eq!(near, Vec::<String>::new());
    let (far, position) = about_spawn("[1e9, 0.0, 0.0]");
    assert_eq!(position[0], 1e9, "kept as asked");
    assert_eq!(far.len(), 1, "{far:?}");
    assert!(
        far[0].starts_with(&format!(
            "{}: [spawn] at (1000000000, 0, 0) is ",
            config.display()
        )) && far[0].contains(" m outside the models"),
        "{far:?}"
    );
}

/// A models folder is read once however many ways lead into it: a link to itself or to
/// its parent (which hung the build) adds nothing, nor does a file named twice, and a
/// copy of an older site inside it is passed over, each with a word.
#[cfg(unix)]
#[test]
fn each_model_is_read_once_and_sites_are_not_models() {
    let work = TempDir::new("gather");
    let models = work.path().join("models");
    std::fs::create_dir_all(&models).unwrap();
    let model = models.join("campus.obj");
    std::fs::copy(CAMPUS_MINI, &model).unwrap();
    std::os::unix::fs::symlink(".", models.join("self")).unwrap();
    std::os::unix::fs::symlink("..", models.join("up")).unwrap();
    let old_site = models.join("old-site");
    build_site(
        std::slice::from_ref(&model),
        &options(&old_site),
        &NoProgress,
    )
    .unwrap();
    let site = work.path().join("site");
    let report = build_site(
        &[models.clone(), model.clone()],
        &options(&site),
        &NoProgress,
    )
    .unwrap();
    assert_eq!(
        report.manifest.objects.len(),
        3,
        "campus-mini's three objects, once"
    );
    let skipped: Vec<&String> = (report.warnings.iter())
        .filter(|w| w.contains("skipped"))
        .collect();
    assert_eq!(
        skipped,
        [
            &format!(
                "{}: skipped, a site (its files are a build's output, not models)",
                old_site.display()
            ),
            &format!(
                "{}: skipped, the same file as {}",
                model.display(),
                model.display()
            ),
        ]
    );
    let error = build_site(&[old_site], &options(&site), &NoProgress).unwrap_err();
    assert!(
        error
            .to_string()
            .ends_with("is a site, whose files are a build's output, not models"),
        "{error}"
    );
}

/// `scene.toml`'s points are the sources' own coordinates: with `up = "z"` they turn
/// upright with the vertices (they stayed Z-up, the walker 0.6 m off in a bathroom).
#[test]
fn spawn_and_georeference_turn_upright_with_a_z_up_source() {
    let work = TempDir::new("z-up");
    let model = work.path().join("floor.obj");
    std::fs::write(
        &model,
        "v 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\nf 1 2 3\nf 1 3 4\n",
    )
    .unwrap();
    let config = work.path().join("scene.toml");
    std::fs::write(
        &config,
        "up = \"z\"\n[spawn]\nposition = [1.0, 2.0, 3.0]\n[georeference]\nlatitude_deg = 1\nlongitude_deg = 2\norigin = [4.0, 5.0, 6.0]\n",
    )
    .unwrap();
    let site = work.path().join("site");
    let report = build_site(&[model, config], &options(&site), &NoProgress).unwrap();
    assert_eq!(report.manifest.spawn.position, [1.0, 3.0, -2.0]);
    let georeference = report.manifest.georeference.unwrap();
    assert_eq!(georeference.origin_model, [4.0, 6.0, -5.0]);
}

/// Without a `[spawn]`, the walker starts on the lowest surface under the default
/// point: in a closed room that is its floor, not the top of its ceiling (the first
/// surface a ray from above meets), where it stood outside.
#[test]
fn the_default_spawn_in_a_closed_room_is_on_its_floor() {
    let work = TempDir::new("room");
    let model = work.path().join("room.obj");
    // A 4 × 3 × 4 m box, faces inward.
    let corners = "v 0 0 0\nv 4 0 0\nv 4 0 4\nv 0 0 4\nv 0 3 0\nv 4 3 0\nv 4 3 4\nv 0 3 4\n";
    let faces = "f 1 2 3\nf 1 3 4\nf 5 7 6\nf 5 8 7\nf 1 5 6\nf 1 6 2\nf 2 6 7\nf 2 7 3\n\
                 f 3 7 8\nf 3 8 4\nf 4 8 5\nf 4 5 1\n";
    std::fs::write(&model, format!("{corners}{faces}")).unwrap();
    let site = work.path().join("site");
    let report = build_site(&[model], &options(&site), &NoProgress).unwrap();
    let [x, y, z] = report.manifest.spawn.position;
    assert!(y.abs() < 1e-3, "{x} {y} {z}");
    assert!(
        (0.0..4.0).contains(&x) && (0.0..4.0).contains(&z),
        "{x} {y} {z}"
    );
}

/// The pick index's cells cover the scene's height too: cells sized by the horizontal
/// sides alone stacked a layer each for a tall scene (a 2 m post 150 m high was 189 KB
/// of pick.bin for a few triangles; at a micrometre a unit it did not fit in memory).
#[test]
fn a_tall_thin_scene_has_a_small_pick_index() {
    let work = TempDir::new("tall");
    let model = work.path().join("post.obj");
    let mut obj = String::new();
    for (x, z) in [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)] {
        obj += &format!("v {x} 0 {z}\nv {x} 150 {z}\n");
    }
    for k in 0..4 {
        let (a, b) = (1 + 2 * k, 1 + 2 * ((k + 1) % 4));
        obj += &format!("f {a} {b} {}\nf {a} {} {}\n", b + 1, b + 1, a + 1);
    }
    std::fs::write(&model, obj).unwrap();
    let site = work.path().join("site");
    let report = build_site(&[model], &options(&site), &NoProgress).unwrap();
    assert!(
        report.manifest.pick.bytes < 4096,
        "{}",
        report.manifest.pick.bytes
    );
}

#[test]
fn a_failed_build_leaves_no_manifest_and_foreign_files_survive() {
    let work = TempDir::new("fail");
    let site = work.path().join("site");
    build_site(&[CAMPUS_MINI.into()], &options(&site), &NoProgress).unwrap();
    std::fs::write(site.join("notes.txt"), "mine").unwrap();
    // A folder where the coarse bundle goes makes the next write fail.
    let coarse = site.join("lod/coarse.glb");
    std::fs::remove_file(&coarse).unwrap();
    std::fs::create_dir_all(coarse.join("blocker")).unwrap();
    let forced = BuildOptions {
        force: true,
        ..options(&site)
    };
    let error = build_site(&[CAMPUS_MINI.into()], &forced, &NoProgress).unwrap_err();
    assert!(matches!(error, BuildError::Io { .. }), "{error}");
    assert!(
        !site.join(MANIFEST_FILE).exists(),
        "no manifest describing missing files"
    );
    assert!(site.join("notes.txt").exists());

    // The next build finishes the site, and leaves nothing of its own making but it:
    // no retired manifest, no temporary file (one an interrupted write left).
    std::fs::remove_dir_all(coarse).unwrap();
    std::fs::write(site.join("lod/bundle-9.glb.meshwalk-tmp"), "half").unwrap();
    build_site(&[CAMPUS_MINI.into()], &forced, &NoProgress).unwrap();
    let leftovers: Vec<PathBuf> = (contents(&site).into_keys())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            name.starts_with('.') || name.ends_with(".meshwalk-tmp")
        })
        .collect();
    assert_eq!(leftovers, Vec::<PathBuf>::new());
    assert!(site.join("notes.txt").exists());

    // --clean empties the site, yet refuses a site that holds the inputs.
    let clean = BuildOptions {
        clean: true,
        ..options(&site)
    };
    build_site(&[CAMPUS_MINI.into()], &clean, &NoProgress).unwrap();
    assert!(!site.join("notes.txt").exists());
    assert!(site.join(MANIFEST_FILE).exists());
    let inside = site.join("model.obj");
    std::fs::copy(CAMPUS_MINI, &inside).unwrap();
    let error = build_site(&[inside], &clean, &NoProgress).unwrap_err();
    assert!(matches!(error, BuildError::UnsafeClean { .. }), "{error}");
    // … or the viewer it copies (it deleted the viewer, then failed to copy it).
    let viewer = site.join("dist");
    std::fs::create_dir_all(&viewer).unwrap();
    std::fs::write(viewer.join("index.html"), "<!doctype html>").unwrap();
    let with_viewer = BuildOptions {
        viewer: Some(viewer.clone()),
        ..clean
    };
    let error = build_site(&[CAMPUS_MINI.into()], &with_viewer, &NoProgress).unwrap_err();
    assert!(matches!(error, BuildError::UnsafeClean { .. }), "{error}");
    assert!(viewer.join("index.html").exists());
}

/// A folder that holds files but no site is not built into: the build would replace
/// a page of the user's named `index.html` (or anything else under a site file's name).
/// A new or empty folder is fine.
#[test]
fn a_folder_that_holds_files_but_no_site_is_refused() {
    let work = TempDir::new("foreign");
    let folder = work.path().join("pages");
    std::fs::create_dir_all(&folder).unwrap();
    std::fs::write(folder.join("index.html"), "my page").unwrap();
    std::fs::write(folder.join(MANIFEST_FILE), "{\"mine\": 1}").unwrap();
    for clean in [false, true] {
        let options = BuildOptions {
            clean,
            ..options(&folder)
        };
        let error = build_site(&[CAMPUS_MINI.into()], &options, &NoProgress).unwrap_err();
        assert!(matches!(error, BuildError::ForeignFolder(_)), "{error}");
        assert!(
            error
                .to_string()
                .contains("holds files but no meshwalk site"),
            "{error}"
        );
    }
    assert_eq!(
        std::fs::read_to_string(folder.join("index.html")).unwrap(),
        "my page"
    );
    assert_eq!(contents(&folder).len(), 2, "nothing written");
    let file = work.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let error = build_site(&[CAMPUS_MINI.into()], &options(&file), &NoProgress).unwrap_err();
    assert_eq!(
        error.to_string(),
        format!("{}: is a file, not a site folder", file.display())
    );
    let empty = work.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    build_site(&[CAMPUS_MINI.into()], &options(&empty), &NoProgress).unwrap();
}

#[test]
fn files_of_the_previous_package_that_the_new_one_lacks_are_removed() {
    let models = Path::new(SHARED_MODELS);
    let input = models.join("stanford-bunny.obj");
    if !input.is_file() {
        eprintln!("skipping: {} is missing", input.display());
        return;
    }
    let site = TempDir::new("stale");
    let fine = BuildOptions {
        lod_ratios: Some(vec![0.5, 0.25, 0.1]),
        ..options(site.path())
    };
    let before = build_site(std::slice::from_ref(&input), &fine, &NoProgress).unwrap();
    assert!(before.manifest.files.len() > 1, "finer levels have bundles");
    let coarse_only = BuildOptions {
        lod_ratios: Some(vec![0.1]),
        ..options(site.path())
    };
    let after = build_site(&[input], &coarse_only, &NoProgress).unwrap();
    let listed: Vec<&str> = after.manifest.listed_files().map(|(p, _, _)| p).collect();
    for file in &before.manifest.files {
        let exists = site.path().join(&file.path).exists();
        assert_eq!(
            exists,
            listed.contains(&file.path.as_str()),
            "{}",
            file.path
        );
    }
}

#[test]
fn shared_models_and_scenes_build_into_a_valid_site() {
    let mut inputs = Vec::new();
    for folder in [SHARED_MODELS, SHARED_SCENES] {
        if Path::new(folder).is_dir() {
            inputs.push(PathBuf::from(folder));
        } else {
            eprintln!("skipping {folder}: missing");
        }
    }
    if inputs.is_empty() {
        return;
    }
    let site = TempDir::new("shared");
    let report = build_site(&inputs, &options(site.path()), &NoProgress).unwrap();
    eprintln!(
        "shared: {} objects, {} triangles → {} coarsest, {} bundles, {} bytes, {} warnings",
        report.objects,
        report.source_triangles,
        report.coarse_triangles,
        report.mesh_files,
        report.package_bytes,
        report.warnings.len()
    );
    let manifest = read_manifest(site.path());
    assert_manifest_matches_schema(site.path());
    assert_manifest_consistent(site.path(), &manifest);
    assert_glbs_validate(site.path(), &manifest);
    assert!(
        manifest.materials.iter().any(|m| m.texture.is_some()),
        "textured models keep textures"
    );
}
