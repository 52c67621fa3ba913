//! The demo campus as a package. A small campus is checked on every run (valid GLBs,
//! schema, blobs); the full one, with the numbers the issue asks for (coarsest view
//! under 2 MB, coarsest level at most 10 % of full detail, build under 60 s), is
//! `#[ignore]`d because it wants a release build:
//!
//! ```text
//! cargo test --release -p meshwalk-package --test demo -- --ignored --nocapture
//! ```
//!
//! which also prints the layout comparison FORMAT.md quotes: requests and bytes to
//! refine the view from the spawn point with per-node bundles versus per-object files.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use meshwalk_campus::{generate, Campus, CampusOptions};
use meshwalk_geom::{look_at_rh, perspective_rh_gl, Aabb, DepthRange, Frustum, Vec3};
use meshwalk_io::{load_bytes, to_glb, Format, LoadOptions, NoAssets};
use meshwalk_mesh::Scene;
use meshwalk_package::config::{GeoConfig, SpawnConfig};
use meshwalk_package::manifest::MANIFEST_FILE;
use meshwalk_package::{
    build_scene_site, BuildOptions, BuildReport, Manifest, NoProgress, SceneConfig,
};
use meshwalk_spatial::lod::{select_level, LodCamera};
use meshwalk_spatial::{CollisionIndex, LinearOctree};

const WORKSPACE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

/// A temporary folder removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let path =
            std::env::temp_dir().join(format!("meshwalk-demo-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).unwrap();
        TempDir(path)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The configuration `meshwalk demo` gives the campus.
fn config(campus: &Campus) -> SceneConfig {
    let geo = campus.georeference;
    SceneConfig {
        eye_height_m: Some(campus.eye_height_m as f32),
        georeference: Some(GeoConfig {
            latitude_deg: geo.latitude_deg,
            longitude_deg: geo.longitude_deg,
            altitude_m: geo.altitude_m,
            heading_deg: geo.heading_deg,
            origin: [0.0; 3],
        }),
        spawn: Some(SpawnConfig {
            position: campus.spawn.to_array(),
            yaw_deg: campus.spawn_heading_deg as f32,
        }),
        ..SceneConfig::default()
    }
}

fn build(detail: f64, site: &Path) -> (BuildReport, f64) {
    let started = Instant::now();
    let campus = generate(&CampusOptions {
        detail,
        ..CampusOptions::default()
    });
    let generate_s = started.elapsed().as_secs_f64();
    let config = config(&campus);
    let report =
        build_scene_site(campus.scene, &config, &BuildOptions::new(site), &NoProgress).unwrap();
    (report, generate_s)
}

fn validate_glbs(site: &Path, manifest: &Manifest) {
    let validator = Path::new(WORKSPACE).join("tools/gltf-validator");
    assert!(
        validator.join("node_modules").exists(),
        "run: npm ci --prefix tools/gltf-validator (make test does)"
    );
    let output = Command::new("node")
        .arg(validator.join("validate.mjs"))
        .args(manifest.files.iter().map(|f| site.join(&f.path)))
        .output()
        .expect("node runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stdout)
    );
}

#[test]
fn a_small_campus_packages_validly_with_its_georeference_and_spawn() {
    let site = TempDir::new("small");
    let (report, _) = build(0.05, &site.0);
    let manifest = &report.manifest;
    validate_glbs(&site.0, manifest);
    let geo = manifest.georeference.expect("the campus is georeferenced");
    assert_eq!(geo.latitude_deg, meshwalk_campus::GEOREFERENCE.latitude_deg);
    assert_eq!(geo.heading_deg, meshwalk_campus::GEOREFERENCE.heading_deg);
    assert_eq!(manifest.eye_height_m, meshwalk_campus::EYE_HEIGHT_M as f32);
    assert!(manifest
        .objects
        .iter()
        .any(|o| o.name == "Library" && o.description.is_some()));
    let octree = std::fs::read(site.0.join(&manifest.octree.file)).unwrap();
    assert_eq!(
        LinearOctree::from_bytes(&octree).unwrap().len(),
        manifest.objects.len()
    );
    let collision = std::fs::read(site.0.join(&manifest.collision.file)).unwrap();
    let index = CollisionIndex::from_bytes(&collision).unwrap();
    assert_eq!(index.to_bytes(), collision);
    let pick = std::fs::read(site.0.join(&manifest.pick.file)).unwrap();
    let pick_index = CollisionIndex::from_bytes(&pick).unwrap();
    assert_eq!(pick_index.to_bytes(), pick);
    assert_eq!(pick_index.triangle_count() as u32, manifest.pick.triangles);
    assert!(
        index.triangle_count() < manifest.totals.source_triangles as usize,
        "canopies and roofs are out of the walking index"
    );
    assert!(site.0.join(MANIFEST_FILE).is_file());
}

/// Bytes of each (object, level) as a GLB of its own: the per-object layout's files.
fn per_object_bytes(site: &Path, manifest: &Manifest) -> BTreeMap<(u32, u32), u64> {
    let mut sizes = BTreeMap::new();
    for (f, file) in manifest.files.iter().enumerate() {
        let bytes = std::fs::read(site.join(&file.path)).unwrap();
        let scene = load_bytes(
            &bytes,
            Format::Gltf,
            Path::new(&file.path),
            &NoAssets,
            &LoadOptions::default(),
        )
        .unwrap()
        .scene;
        for (node, object) in scene.objects.iter().enumerate() {
            let id = file.objects[node];
            let level = manifest.objects[id as usize]
                .levels
                .iter()
                .position(|l| l.file as usize == f && l.node as usize == node)
                .unwrap() as u32;
            let alone = Scene {
                objects: vec![object.clone()],
                materials: scene.materials.clone(),
                ..Scene::default()
            };
            sizes.insert((id, level), to_glb(&alone).unwrap().len() as u64);
        }
    }
    sizes
}

/// Requests and bytes to refine the view from the spawn, looking `yaw_deg` from −Z,
/// once the coarse bundle is loaded: (per-node requests, bytes, per-object requests,
/// bytes, visible objects).
fn refine_from_spawn(
    manifest: &Manifest,
    octree: &LinearOctree,
    per_object: &BTreeMap<(u32, u32), u64>,
    yaw_deg: f32,
) -> (usize, u64, usize, u64, usize) {
    let feet = Vec3::from_array(manifest.spawn.position);
    let eye = feet + Vec3::Y * manifest.eye_height_m;
    let yaw = yaw_deg.to_radians();
    let forward = Vec3::new(yaw.sin(), 0.0, -yaw.cos());
    // A phone held upright: 60° vertical field of view, 800 px tall, 1 px tolerance.
    let projection = perspective_rh_gl(60f32.to_radians(), 0.5, 0.1, 2000.0);
    let view = look_at_rh(eye, eye + forward, Vec3::Y);
    let frustum =
        Frustum::from_view_projection(projection * view, DepthRange::NegativeOneToOne).unwrap();
    let mut visible = Vec::new();
    octree.cull(&frustum, &mut visible);
    let camera = LodCamera {
        eye,
        viewport_height_px: 800.0,
        fov_y_rad: 60f32.to_radians(),
        max_error_px: 1.0,
    };
    // The per-node alternative, estimated from the per-object files: one bundle per
    // (octree node, level) holding every object of that node that has the level.
    let mut node_bundles = BTreeSet::new();
    let (mut object_requests, mut object_bytes) = (0, 0);
    for &id in &visible {
        let object = &manifest.objects[id as usize];
        let errors: Vec<f32> = object.levels.iter().map(|l| l.error_m).collect();
        let aabb: Aabb = object.aabb.into();
        let level = select_level(&errors, &aabb, &camera);
        if level + 1 < object.levels.len() {
            let file = &manifest.files[object.levels[level].file as usize];
            node_bundles.insert((file.octree_node.unwrap(), level as u32));
            object_requests += 1;
            object_bytes += per_object[&(id, level as u32)];
        }
    }
    let node_bytes = node_bundles
        .iter()
        .map(|&(node, level)| {
            manifest
                .files
                .iter()
                .filter(|f| f.octree_node == Some(node) && f.level == Some(level))
                .map(|f| per_object[&(f.objects[0], level)])
                .sum::<u64>()
        })
        .sum();
    let node_files = node_bundles;
    (
        node_files.len(),
        node_bytes,
        object_requests,
        object_bytes,
        visible.len(),
    )
}

#[test]
#[ignore = "the full demo campus: run in release, see the module docs"]
fn the_demo_campus_meets_its_size_reduction_and_time_budgets() {
    let site = TempDir::new("full");
    let started = Instant::now();
    let (report, generate_s) = build(1.0, &site.0);
    let total_s = started.elapsed().as_secs_f64();
    let manifest = &report.manifest;
    let coarse = manifest.files[0].bytes;
    let manifest_bytes = std::fs::metadata(site.0.join(MANIFEST_FILE)).unwrap().len();
    println!(
        "demo: {} objects, {} triangles, levels {:?}, coarsest {} ({:.1} %)",
        report.objects,
        report.source_triangles,
        report.triangles_per_level,
        report.coarse_triangles,
        100.0 * report.coarse_triangles as f64 / report.source_triangles as f64
    );
    println!(
        "demo: coarse.glb {coarse} B, octree.bin {} B, manifest.json {manifest_bytes} B, collision.bin {} B ({} triangles), pick.bin {} B ({} triangles); {} bundles, package {} B",
        manifest.octree.bytes, manifest.collision.bytes, manifest.collision.triangles,
        manifest.pick.bytes, manifest.pick.triangles, report.mesh_files, report.package_bytes
    );
    let stages: Vec<String> = report
        .stage_times
        .iter()
        .map(|(s, t)| format!("{} {:.2} s", s.name(), t.as_secs_f64()))
        .collect();
    println!(
        "demo: generate {generate_s:.2} s, {}; total {total_s:.2} s",
        stages.join(", ")
    );

    let octree =
        LinearOctree::from_bytes(&std::fs::read(site.0.join(&manifest.octree.file)).unwrap())
            .unwrap();
    let per_object = per_object_bytes(&site.0, manifest);
    let coarse_per_object: u64 = manifest
        .objects
        .iter()
        .map(|o| per_object[&(o.id, o.levels.len() as u32 - 1)])
        .sum();
    println!(
        "layout: first view: coarse bundle 1 request {coarse} B; per-object {} requests {coarse_per_object} B",
        manifest.objects.len()
    );
    for yaw in [0.0, 90.0, 180.0, 270.0] {
        let (nodes, node_bytes, objects, object_bytes, visible) =
            refine_from_spawn(manifest, &octree, &per_object, yaw);
        println!(
            "layout: refine at spawn, yaw {yaw:>3}°: {visible} visible; per-node (estimated) {nodes} requests {node_bytes} B; per-object {objects} requests {object_bytes} B"
        );
    }
    validate_glbs(&site.0, manifest);

    assert!(
        coarse + manifest.octree.bytes + manifest_bytes < 2_000_000,
        "the coarsest complete view is {} bytes",
        coarse + manifest.octree.bytes + manifest_bytes
    );
    assert!(
        report.coarse_triangles * 10 <= report.source_triangles,
        "coarsest level above 10 %"
    );
    assert!(total_s < 60.0, "the demo took {total_s:.1} s to build");
}
