//! What a user checks after `meshwalk convert`: nothing they had is lost on the way
//! OBJ → GLB → OBJ, and every GLB written from every real model passes the Khronos
//! glTF-Validator.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

use common::{shared, TempDir, WORKSPACE};
use meshwalk_io::{check_output, load, save, LoadOptions};
use meshwalk_mesh::Scene;

fn load_scene(path: &Path) -> Scene {
    load(path, &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

/// Every vertex of every object in source coordinates, with its UV and normal.
fn assert_same_scene(before: &Scene, after: &Scene, what: &str) {
    let names = |s: &Scene| s.objects.iter().map(|o| o.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(before), names(after), "{what}: object names");
    let materials = |s: &Scene| {
        s.materials
            .iter()
            .map(|m| m.name.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(
        materials(before),
        materials(after),
        "{what}: material names"
    );
    assert_eq!(before.origin, after.origin, "{what}: origin");
    for (a, b) in before.objects.iter().zip(&after.objects) {
        assert_eq!(a.mesh.indices, b.mesh.indices, "{what}: {} indices", a.name);
        assert_eq!(
            a.mesh.material_ranges, b.mesh.material_ranges,
            "{what}: {} ranges",
            a.name
        );
        let world_a: Vec<_> = a.world_positions().collect();
        let world_b: Vec<_> = b.world_positions().collect();
        assert_eq!(world_a, world_b, "{what}: {} positions", a.name);
        match (&a.mesh.uvs, &b.mesh.uvs) {
            (Some(ua), Some(ub)) => {
                for (x, y) in ua.iter().zip(ub) {
                    assert!(
                        (*x - *y).abs().max_element() < 1e-6,
                        "{what}: {} uv {x} vs {y}",
                        a.name
                    );
                }
            }
            (ua, ub) => assert_eq!(ua.is_some(), ub.is_some(), "{what}: {} has uvs", a.name),
        }
        match (&a.mesh.normals, &b.mesh.normals) {
            (Some(na), Some(nb)) => {
                for (x, y) in na.iter().zip(nb) {
                    assert!(
                        (*x - *y).length() < 1e-6,
                        "{what}: {} normal {x} vs {y}",
                        a.name
                    );
                }
            }
            (na, nb) => assert_eq!(na.is_some(), nb.is_some(), "{what}: {} has normals", a.name),
        }
    }
}

#[test]
fn obj_to_glb_to_obj_keeps_positions_uvs_normals_and_names() {
    let inputs = [
        Some(Path::new(WORKSPACE).join("examples/models/campus-mini.obj")),
        shared("models/spot.obj"),
        shared("scenes/fzk_haus/fzk_haus.obj"),
        shared("scenes/cornell_box/CornellBox-Glossy.obj"),
    ];
    let dir = TempDir::new("obj-glb-obj");
    for input in inputs.into_iter().flatten() {
        let stem = input.file_stem().unwrap().to_string_lossy().into_owned();
        let original = load_scene(&input);
        let glb = dir.0.join(format!("{stem}.glb"));
        save(&original, &glb, false).unwrap();
        let via_glb = load_scene(&glb);
        assert_same_scene(&original, &via_glb, &format!("{stem} → GLB"));
        let obj = dir.0.join(format!("{stem}-again.obj"));
        save(&via_glb, &obj, false).unwrap();
        let again = load_scene(&obj);
        assert_same_scene(&original, &again, &format!("{stem} → GLB → OBJ"));
    }
}

#[test]
fn writing_is_deterministic() {
    let Some(input) = shared("scenes/fzk_haus/fzk_haus.obj") else {
        return;
    };
    let scene = load_scene(&input);
    assert_eq!(
        meshwalk_io::to_glb(&scene).unwrap(),
        meshwalk_io::to_glb(&scene).unwrap()
    );
    let obj = |s: &Scene| meshwalk_io::to_obj(s, "a.mtl", &[]);
    assert_eq!(obj(&scene), obj(&load_scene(&input)));
}

#[test]
fn every_real_model_converts_to_a_valid_glb() {
    let validator = Path::new(WORKSPACE).join("tools/gltf-validator");
    assert!(
        validator.join("node_modules").exists(),
        "run: npm ci --prefix tools/gltf-validator (make test does)"
    );
    let mut inputs: Vec<PathBuf> = [
        "models/beetle.obj",
        "models/cow.obj",
        "models/fandisk.obj",
        "models/rocker-arm.obj",
        "models/spot.obj",
        "models/stanford-bunny.obj",
        "models/suzanne.obj",
        "models/teapot.obj",
        "models/tree.obj",
        "models/portalgun/portalgun.3ds",
        "models/collision-world.glb",
        "scenes/cornell_box/CornellBox-Original.obj",
        "scenes/cornell_box/CornellBox-Glossy.obj",
        "scenes/fzk_haus/fzk_haus.obj",
        "scenes/koupelna/koupelna4.3DS",
        "scenes/koupelna/koupelna5.3DS",
    ]
    .iter()
    .filter_map(|f| shared(f))
    .collect();
    inputs.push(Path::new(WORKSPACE).join("examples/models/campus-mini.obj"));
    inputs.push(Path::new(WORKSPACE).join("examples/models/pyramid.ply"));
    let dir = TempDir::new("validate");
    let outputs: Vec<PathBuf> = inputs
        .iter()
        .enumerate()
        .map(|(i, input)| {
            let output = dir.0.join(format!(
                "{i}-{}.glb",
                input.file_stem().unwrap().to_string_lossy()
            ));
            save(&load_scene(input), &output, false).unwrap();
            output
        })
        .collect();
    let run = Command::new("node")
        .arg(validator.join("validate.mjs"))
        .args(&outputs)
        .output()
        .expect("node runs (install Node.js 20 or later)");
    let report = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "glTF-Validator found errors:\n{report}{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert_eq!(
        report.lines().filter(|l| l.contains(": 0 errors")).count(),
        outputs.len(),
        "{report}"
    );
}

/// `check_output` refuses what `save` would: an unknown format, a folder that is not
/// there, and without overwrite an existing file, the MTL beside an OBJ included.
#[test]
fn check_output_refuses_what_save_would() {
    let dir = TempDir::new("check-output");
    let obj = dir.0.join("hall.obj");
    assert!(check_output(&obj, false).is_ok());
    std::fs::write(dir.0.join("hall.mtl"), "newmtl kept").unwrap();
    let refused = check_output(&obj, false).unwrap_err().to_string();
    assert!(refused.contains("hall.mtl: already exists"), "{refused}");
    assert!(check_output(&obj, true).is_ok());
    let unknown = check_output(&dir.0.join("hall.fbx"), true)
        .unwrap_err()
        .to_string();
    assert!(unknown.contains("unknown output format"), "{unknown}");
    let nowhere = dir.0.join("missing").join("hall.glb");
    let refused = check_output(&nowhere, true).unwrap_err();
    let source = std::error::Error::source(&refused).map(ToString::to_string);
    let message = format!("{refused}: {}", source.unwrap_or_default());
    assert!(
        message.contains("hall.glb")
            && message.contains("no folder")
            && message.contains("missing"),
        "{message}"
    );
    assert!(check_output(Path::new("hall.glb"), true).is_ok());
}

/// An OBJ written away from its textures stands alone: a texture outside its folder is
/// copied beside it (a path climbing out of the folder is one meshwalk refuses to read
/// the OBJ back with), one inside is pointed at where it is.
#[test]
fn an_obj_written_elsewhere_carries_its_textures_along() {
    let dir = TempDir::new("obj-textures");
    let models = dir.0.join("models");
    std::fs::create_dir_all(&models).unwrap();
    std::fs::write(models.join("brick.png"), b"\x89PNG\r\n\x1a\nnot much more").unwrap();
    std::fs::write(models.join("hall.mtl"), "newmtl brick\nmap_Kd brick.png\n").unwrap();
    let hall = models.join("hall.obj");
    std::fs::write(
        &hall,
        "mtllib hall.mtl\nusemtl brick\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n",
    )
    .unwrap();
    let elsewhere = dir.0.join("out");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let copy = elsewhere.join("copy.obj");
    let written = save(&load_scene(&hall), &copy, false).unwrap();
    assert!(
        written.contains(&elsewhere.join("copy-texture0.png")),
        "{written:?}"
    );
    let again = load(&copy, &LoadOptions::default()).unwrap();
    assert!(again.warnings.is_empty(), "{:?}", again.warnings);
    let texture = again.scene.materials[0].texture.as_ref().unwrap();
    assert_eq!(texture.uri, "copy-texture0.png");
    let beside = models.join("beside.obj");
    let written = save(&load_scene(&hall), &beside, false).unwrap();
    assert_eq!(written.len(), 2, "{written:?}");
    let mtl = std::fs::read_to_string(models.join("beside.mtl")).unwrap();
    assert!(mtl.contains("map_Kd brick.png"), "{mtl}");
}
