//! The OBJ loader against the shared real models and against every class of bad input.

use std::path::Path;

mod common;

use common::{shared, TempDir};
use meshwalk_geom::Vec3;
use meshwalk_io::{load, load_bytes, Format, LoadOptions, NoAssets};
use meshwalk_mesh::{TextureSource, UpAxis};

fn parse(text: &str) -> Result<meshwalk_io::Loaded, meshwalk_io::LoadError> {
    parse_bytes(text.as_bytes())
}

fn parse_bytes(bytes: &[u8]) -> Result<meshwalk_io::Loaded, meshwalk_io::LoadError> {
    load_bytes(
        bytes,
        Format::Obj,
        Path::new("test.obj"),
        &NoAssets,
        &LoadOptions::default(),
    )
}

fn error(text: &str) -> String {
    parse(text).expect_err("must be rejected").to_string()
}

struct Expected {
    file: &'static str,
    objects: usize,
    triangles: usize,
    vertices: usize,
    min: [f32; 3],
    max: [f32; 3],
}

/// Triangles, vertices and bounds cross-checked with trimesh 5.2.5
/// (`trimesh.load(f, process=False, force='scene', split_object=True,
/// group_material=False)`: sum of faces and vertices over geometries, `scene.bounds`),
/// which agreed on every file but CornellBox-Original, where trimesh mis-resolves
/// negative indices (see shared/scenes/SOURCES.md) and the bounds are those that
/// SOURCES.md gives. Object counts are OBJ `o`/`g` groups holding faces.
const SHARED_MODELS: &[Expected] = &[
    Expected {
        file: "models/beetle.obj",
        objects: 1,
        triangles: 2053,
        vertices: 1254,
        min: [-0.2167, 0.3061, -0.2538],
        max: [0.1435, 0.609, 0.6378],
    },
    Expected {
        file: "models/cow.obj",
        objects: 1,
        triangles: 5804,
        vertices: 2903,
        min: [-4.4458, -3.637, -1.7014],
        max: [5.9981, 2.7597, 1.7014],
    },
    Expected {
        file: "models/fandisk.obj",
        objects: 1,
        triangles: 12946,
        vertices: 6475,
        min: [0.0, 12.6055, -2.6803],
        max: [4.8279, 17.85, 0.0],
    },
    Expected {
        file: "models/rocker-arm.obj",
        objects: 1,
        triangles: 20088,
        vertices: 10044,
        min: [-0.1517, -0.2575, -0.5],
        max: [0.1517, 0.2575, 0.5],
    },
    Expected {
        file: "models/spot.obj",
        objects: 1,
        triangles: 5856,
        vertices: 3225,
        min: [-0.4716, -0.7368, -0.6689],
        max: [0.4716, 0.9536, 1.049],
    },
    Expected {
        file: "models/stanford-bunny.obj",
        objects: 1,
        triangles: 69451,
        vertices: 34834,
        min: [-0.0947, 0.033, -0.0619],
        max: [0.061, 0.1873, 0.0588],
    },
    Expected {
        file: "models/suzanne.obj",
        objects: 1,
        triangles: 968,
        vertices: 507,
        min: [-3.8612, 0.2673, 3.2523],
        max: [-1.1269, 2.2361, 4.9555],
    },
    Expected {
        file: "models/teapot.obj",
        objects: 1,
        triangles: 6320,
        vertices: 3644,
        min: [-3.0, 0.0, -2.0],
        max: [3.434, 3.15, 2.0],
    },
    Expected {
        file: "models/tree.obj",
        objects: 1,
        triangles: 760,
        vertices: 1636,
        min: [-0.7346, -0.0374, -0.7432],
        max: [0.6498, 1.1451, 0.5551],
    },
    Expected {
        file: "scenes/cornell_box/CornellBox-Glossy.obj",
        objects: 8,
        triangles: 1112,
        vertices: 676,
        min: [-1.02, -0.0001, -1.04],
        max: [1.0, 1.59, 0.99],
    },
    // 8 group names, but `g shortBox` comes *after* the short box's faces, so by the
    // OBJ rules those faces are in `leftWall` and `g tallBox` holds no face: 7 objects.
    Expected {
        file: "scenes/cornell_box/CornellBox-Original.obj",
        objects: 7,
        triangles: 36,
        vertices: 64,
        min: [-1.02, 0.0, -1.04],
        max: [1.0, 1.99, 0.99],
    },
    Expected {
        file: "scenes/fzk_haus/fzk_haus.obj",
        objects: 83,
        triangles: 21668,
        vertices: 11154,
        min: [-3.0, -1.0, -13.0],
        max: [15.0, 6.3177, 3.0],
    },
];

#[test]
fn shared_models_load_with_the_independently_checked_counts_and_bounds() {
    for expected in SHARED_MODELS {
        let Some(path) = shared(expected.file) else {
            continue;
        };
        let loaded = load(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        let scene = &loaded.scene;
        assert_eq!(scene.validate(), Ok(()), "{}", expected.file);
        assert_eq!(
            scene.objects.len(),
            expected.objects,
            "{} objects",
            expected.file
        );
        assert_eq!(
            scene.triangle_count(),
            expected.triangles,
            "{} triangles",
            expected.file
        );
        assert_eq!(
            scene.vertex_count(),
            expected.vertices,
            "{} vertices",
            expected.file
        );
        let bounds = scene.aabb();
        let close = |a: Vec3, b: [f32; 3]| (a - Vec3::from(b)).abs().max_element() < 1e-4;
        assert!(
            close(bounds.min, expected.min),
            "{} min {}",
            expected.file,
            bounds.min
        );
        assert!(
            close(bounds.max, expected.max),
            "{} max {}",
            expected.file,
            bounds.max
        );
    }
}

#[test]
fn named_objects_and_materials_of_a_building_survive() {
    let Some(path) = shared("scenes/fzk_haus/fzk_haus.obj") else {
        return;
    };
    let loaded = load(&path, &LoadOptions::default()).unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let door = loaded
        .scene
        .objects
        .iter()
        .find(|o| o.name == "IfcDoor_Haustuer_2jTRqchjf7oB0yhQ6462T0")
        .expect("the front door is an object");
    let material = &loaded.scene.materials[door.mesh.material_ranges[0].material as usize];
    assert!(
        material.name.starts_with("IfcSurfaceStyleRendering-"),
        "{}",
        material.name
    );
    assert!(
        loaded.scene.materials.iter().any(|m| m.base_color[3] < 1.0),
        "glass keeps d < 1"
    );
}

#[test]
fn cornell_box_negative_indices_give_the_documented_bounds() {
    let Some(path) = shared("scenes/cornell_box/CornellBox-Original.obj") else {
        return;
    };
    let scene = load(&path, &LoadOptions::default()).unwrap().scene;
    let names: Vec<&str> = scene.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "floor",
            "ceiling",
            "backWall",
            "rightWall",
            "leftWall",
            "shortBox",
            "light"
        ]
    );
    let materials: Vec<&str> = scene.materials.iter().map(|m| m.name.as_str()).collect();
    for name in ["floor", "shortBox", "tallBox", "light"] {
        assert!(
            materials.contains(&name),
            "material {name} in {materials:?}"
        );
    }
}

#[test]
fn a_missing_mtl_is_a_warning_naming_it() {
    let Some(path) = shared("models/beetle.obj") else {
        return;
    };
    let loaded = load(&path, &LoadOptions::default()).unwrap();
    let warnings: Vec<String> = loaded.warnings.iter().map(ToString::to_string).collect();
    assert!(
        warnings[0].contains("beetle.obj:3: material library `VWBugMesh002.mtl` was not found"),
        "{warnings:?}"
    );
}

#[test]
fn quads_polygons_groups_and_relative_indices() {
    // A unit square as a quad, then a pentagon group reusing the same corners through
    // negative indices relative to the five vertices defined so far.
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\n\
                o square\nf 1 2 3 4\n\
                g roof part\nf -5 -4 -3 -1 -2\n\
                o square\nf 1 3 4\n";
    let scene = parse(text).unwrap().scene;
    let names: Vec<&str> = scene.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(
        names,
        ["square", "roof part"],
        "a repeated name continues its object"
    );
    assert_eq!(scene.objects[0].mesh.triangle_count(), 3);
    assert_eq!(scene.objects[1].mesh.triangle_count(), 3);
    assert_eq!(scene.objects[0].mesh.indices[..6], [0, 1, 2, 0, 2, 3]);
    // Back in the square after the roof used the same positions: its own vertices again.
    assert_eq!(scene.objects[0].mesh.indices[6..], [0, 2, 3]);
    assert_eq!(scene.objects[0].mesh.vertex_count(), 4);
    assert_eq!(scene.objects[1].mesh.vertex_count(), 5);
}

#[test]
fn faces_before_any_group_are_named_after_the_file() {
    let scene = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap().scene;
    assert_eq!(scene.objects[0].name, "test");
    assert_eq!(scene.materials[0].name, "default");
}

#[test]
fn uvs_normals_and_seams_become_vertices() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n\
                vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\nvt 0.5 0.5\n\
                vn 0 0 2\n\
                f 1/1/1 2/2/1 3/3/1\nf 2/5/1 4/4/1 3/3/1\n";
    let mesh = &parse(text).unwrap().scene.objects[0].mesh;
    // Corner 2 appears with two different UVs: a seam, so two vertices.
    assert_eq!(mesh.vertex_count(), 5);
    assert_eq!(
        mesh.uvs.as_ref().unwrap()[3],
        meshwalk_geom::Vec2::new(0.5, 0.5)
    );
    assert_eq!(
        mesh.normals.as_ref().unwrap()[0],
        Vec3::Z,
        "normals are normalised"
    );
}

#[test]
fn missing_normals_on_some_corners_are_computed() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2 3\n";
    let normals = parse(text).unwrap().scene.objects[0]
        .mesh
        .normals
        .clone()
        .unwrap();
    assert_eq!(normals, [Vec3::Z; 3]);
}

#[test]
fn line_continuations_join_lines() {
    let scene = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 \\\n 2 3\n")
        .unwrap()
        .scene;
    assert_eq!(scene.triangle_count(), 1);
}

/// Classic Mac OS ended lines with a carriage return alone: such a file read as one
/// line and "contained no triangles". Its lines count for errors too.
#[test]
fn carriage_returns_alone_end_lines() {
    let scene = parse("v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r").unwrap().scene;
    assert_eq!(scene.triangle_count(), 1);
    assert_eq!(
        error("v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 9\r"),
        "test.obj:4: vertex index 9 is out of range: 3 defined so far"
    );
}

#[test]
fn bytes_that_are_not_utf8_read_as_replacement_characters_and_keep_line_numbers() {
    let bytes = b"o caf\xe9\nv 0 0 0\nv 1 0 \\\n0\nv 0 1 0\nf 1 2 3\nf 1 2 7\n";
    let error = parse_bytes(bytes)
        .expect_err("must be rejected")
        .to_string();
    assert_eq!(
        error,
        "test.obj:7: vertex index 7 is out of range: 3 defined so far"
    );
    let scene = parse_bytes(&bytes[..bytes.len() - 8]).unwrap().scene;
    assert_eq!(scene.objects[0].name, "caf\u{fffd}");
    assert_eq!(scene.triangle_count(), 1);
}

#[test]
fn degenerate_faces_and_duplicate_vertices_load() {
    let scene = parse("v 0 0 0\nv 0 0 0\nv 1 0 0\nf 1 2 3\nf 1 1 3\n")
        .unwrap()
        .scene;
    let stats = meshwalk_mesh::topology_stats(&scene.objects[0].mesh);
    assert_eq!(stats.degenerate_triangles, 2);
    assert_eq!(stats.duplicate_vertices, 1);
}

#[test]
fn z_up_models_are_turned_upright() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 0 5\nf 1 2 3\n";
    let options = LoadOptions {
        up: UpAxis::Z,
        ..LoadOptions::default()
    };
    let loaded = load_bytes(
        text.as_bytes(),
        Format::Obj,
        Path::new("t.obj"),
        &NoAssets,
        &options,
    )
    .unwrap();
    assert_eq!(loaded.scene.aabb().max, Vec3::new(1.0, 5.0, 0.0));
}

#[test]
fn georeferenced_coordinates_keep_millimetres() {
    let text = "v 512345.001 5412345.002 10\nv 512346.004 5412345.002 10\nv 512345.001 5412346.003 10\nf 1 2 3\n";
    let scene = parse(text).unwrap().scene;
    assert_eq!(
        scene.origin,
        meshwalk_geom::DVec3::new(512346.0, 5412346.0, 10.0)
    );
    let p = scene.objects[0].mesh.positions[1].as_dvec3() + scene.origin;
    assert!(
        (p - meshwalk_geom::DVec3::new(512346.004, 5412345.002, 10.0)).length() < 1e-4,
        "{p}"
    );
}

// One test per class of bad input: each names the file and the line.

#[test]
fn zero_index_is_rejected() {
    assert_eq!(
        error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"),
        "test.obj:4: vertex index 0 is not valid (OBJ indices start at 1)"
    );
}

#[test]
fn out_of_range_index_is_rejected() {
    assert_eq!(
        error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"),
        "test.obj:4: vertex index 4 is out of range: 3 defined so far"
    );
    assert_eq!(
        error("v 0 0 0\nf -1 -2 -3\n"),
        "test.obj:2: vertex index -2 is out of range: 1 defined so far"
    );
    assert_eq!(
        error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\n"),
        "test.obj:4: texture coordinate index 1 is out of range: 0 defined so far"
    );
    assert_eq!(
        error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//9 2 3\n"),
        "test.obj:4: normal index 9 is out of range: 0 defined so far"
    );
}

#[test]
fn huge_index_is_rejected_not_allocated() {
    let message = error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n");
    assert!(
        message.starts_with("test.obj:4: `99999999999999999999` is not a vertex index"),
        "{message}"
    );
}

/// Indices are read as Rust reads an `i64`: a plus sign and leading zeros are fine, and
/// an index of 18 or 19 digits is a number (out of range), not garbage.
#[test]
fn index_spellings_read_as_integers() {
    let triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let loaded = parse(&format!("{triangle}f +1 0002 -1\n")).expect("loads");
    assert_eq!(loaded.scene.objects[0].mesh.indices, [0, 1, 2]);
    for index in ["123456789012345678", "1234567890123456789"] {
        assert_eq!(
            error(&format!("{triangle}f 1 2 {index}\n")),
            format!("test.obj:4: vertex index {index} is out of range: 3 defined so far")
        );
    }
    // No-break space is not ASCII whitespace: it stays part of the token.
    assert_eq!(
        error(&format!("{triangle}f 1 2 \u{a0}3\n")),
        "test.obj:4: `\u{a0}3` is not a vertex index"
    );
    assert_eq!(
        error(&format!("{triangle}f 1/ 2/x 3\n")),
        "test.obj:4: `x` is not a texture coordinate index"
    );
}

#[test]
fn non_finite_coordinates_are_rejected() {
    assert_eq!(
        error("v 0 nan 0\n"),
        "test.obj:1: `nan` is not a finite number"
    );
    assert_eq!(
        error("v 0 0 0\nvt inf 0\n"),
        "test.obj:2: `inf` is not a finite number"
    );
    assert_eq!(
        error("v 1e999 0 0\n"),
        "test.obj:1: `1e999` is not a finite number"
    );
}

/// Found by `make fuzz-obj`: a coordinate of 300 digits is a finite f64 but overflows
/// the f32 the scene stores, which used to yield an infinite position.
#[test]
fn regression_fuzz_coordinate_beyond_f32_is_rejected() {
    let huge = format!("-{}20", "6".repeat(300));
    let message = error(&format!("v 0 0 0\nv 1 0 0\nv {huge} 0 0\nf 1 2 3\n"));
    assert_eq!(message, format!("test.obj:3: `{huge}` is out of range"));
}

#[test]
fn malformed_statements_are_rejected() {
    assert_eq!(error("v 0 0\n"), "test.obj:1: `v` needs 3 numbers");
    assert_eq!(error("v 0 x 0\n"), "test.obj:1: `x` is not a number");
    assert_eq!(
        error("v 0 0 0\nv 1 0 0\nf 1 2\n"),
        "test.obj:3: a face needs at least 3 vertices, this one has 2"
    );
    assert_eq!(
        error("v 0 0 0\nf 1/1/1/1 1 1\n"),
        "test.obj:2: `1/1/1/1` is not a face vertex"
    );
}

#[test]
fn empty_and_faceless_files_are_rejected() {
    assert_eq!(error(""), "test.obj: file is empty");
    assert_eq!(
        error("# only a comment\nv 0 0 0\n"),
        "test.obj: contains no triangles"
    );
}

#[test]
fn binary_garbage_is_rejected_without_panicking() {
    let garbage: Vec<u8> = (0..4096u32)
        .map(|i| (i.wrapping_mul(2654435761) >> 24) as u8)
        .collect();
    let result = load_bytes(
        &garbage,
        Format::Obj,
        Path::new("g.obj"),
        &NoAssets,
        &LoadOptions::default(),
    );
    assert!(result.is_err());
}

// No file outside the asset root is opened.

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl brick\nf 1 2 3\n";

#[test]
fn mtllib_escaping_the_model_folder_is_refused_with_a_warning() {
    let dir = TempDir::new("escape");
    write(&dir.0.join("secret.mtl"), "newmtl brick\nKd 1 0 0\n");
    let model = dir.0.join("models/house.obj");
    for reference in [
        "../secret.mtl",
        "/etc/passwd",
        "http://example.com/a.mtl",
        "file:///etc/passwd",
    ] {
        write(&model, &format!("mtllib {reference}\n{TRIANGLE}"));
        let loaded = load(&model, &LoadOptions::default()).unwrap();
        let brick = &loaded.scene.materials[0];
        assert_eq!(
            brick.base_color, [1.0; 4],
            "{reference}: the library must not be read"
        );
        let first = loaded.warnings[0].to_string();
        assert!(
            first.contains(&format!("material library `{reference}`")),
            "{first}"
        );
    }
}

#[test]
fn asset_root_widens_what_may_be_read() {
    let dir = TempDir::new("root");
    write(
        &dir.0.join("materials/lib.mtl"),
        "newmtl brick\nKd 1 0 0\nmap_Kd brick.png\n",
    );
    write(&dir.0.join("materials/brick.png"), "not really a png");
    let model = dir.0.join("models/house.obj");
    write(&model, &format!("mtllib ../materials/lib.mtl\n{TRIANGLE}"));
    let options = LoadOptions {
        asset_root: Some(dir.0.clone()),
        ..LoadOptions::default()
    };
    let loaded = load(&model, &options).unwrap();
    // Read, but said to be no image a GLB can carry (it was dropped without a word).
    let warnings: Vec<String> = loaded.warnings.iter().map(ToString::to_string).collect();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].ends_with(
            "lib.mtl:3: texture `../materials/brick.png` is neither a PNG nor a JPEG image; \
             a GLB leaves it out"
        ),
        "{warnings:?}"
    );
    let brick = &loaded.scene.materials[0];
    assert_eq!(brick.base_color, [1.0, 0.0, 0.0, 1.0]);
    let texture = brick.texture.as_ref().unwrap();
    assert_eq!(
        texture.uri, "../materials/brick.png",
        "texture paths are relative to the MTL"
    );
    assert!(matches!(texture.source, TextureSource::File(_)));
}

#[test]
fn a_texture_outside_the_root_is_missing_with_a_warning() {
    let dir = TempDir::new("texture");
    write(&dir.0.join("outside.png"), "x");
    let model = dir.0.join("models/house.obj");
    write(
        &dir.0.join("models/lib.mtl"),
        "newmtl brick\nmap_Kd ../outside.png\nKd 1 two 3\n",
    );
    write(&model, &format!("mtllib lib.mtl\n{TRIANGLE}"));
    let loaded = load(&model, &LoadOptions::default()).unwrap();
    let texture = loaded.scene.materials[0].texture.as_ref().unwrap();
    assert_eq!(texture.source, TextureSource::Missing);
    let warnings: Vec<String> = loaded.warnings.iter().map(ToString::to_string).collect();
    assert!(
        warnings[0].contains("lib.mtl:2: texture `../outside.png` leads outside the asset root"),
        "{warnings:?}"
    );
    assert!(
        warnings[1].contains("lib.mtl:3: `Kd 1 two 3` is not a colour"),
        "{warnings:?}"
    );
}

/// A library named on every line is read once, and a load lists its first hundred
/// warnings and counts the rest: 5,000 `mtllib` lines on a library of 5,000 bad lines
/// were 25 million warnings, past 4 GB.
#[test]
fn a_library_named_again_is_read_once_and_warnings_are_capped() {
    let dir = TempDir::new("mtllib-again");
    let bad_lines = "Kd bad\n".repeat(300);
    write(
        &dir.0.join("lib.mtl"),
        &format!("newmtl brick\n{bad_lines}"),
    );
    let model = dir.0.join("house.obj");
    write(
        &model,
        &format!("{}{TRIANGLE}", "mtllib lib.mtl\n".repeat(1000)),
    );
    let loaded = load(&model, &LoadOptions::default()).unwrap();
    let warnings: Vec<String> = loaded.warnings.iter().map(ToString::to_string).collect();
    assert_eq!(warnings.len(), 101, "{:?}", &warnings[..3]);
    assert!(
        warnings[99].contains("lib.mtl:101: `Kd bad` is not a colour"),
        "{}",
        warnings[99]
    );
    assert!(
        warnings[100].ends_with("house.obj: 200 more warnings (only the first 100 are listed)"),
        "{}",
        warnings[100]
    );
    assert_eq!(loaded.scene.materials.len(), 1);
}

#[cfg(unix)]
#[test]
fn a_symlink_out_of_the_root_is_refused() {
    let dir = TempDir::new("symlink");
    write(&dir.0.join("secret.mtl"), "newmtl brick\nKd 1 0 0\n");
    let model = dir.0.join("models/house.obj");
    write(&model, &format!("mtllib link.mtl\n{TRIANGLE}"));
    std::os::unix::fs::symlink(dir.0.join("secret.mtl"), dir.0.join("models/link.mtl")).unwrap();
    let loaded = load(&model, &LoadOptions::default()).unwrap();
    assert_eq!(loaded.scene.materials[0].base_color, [1.0; 4]);
    assert!(loaded.warnings[0]
        .to_string()
        .contains("leads outside the asset root"));
}
