//! The 3DS loader: real files from shared/, then small files built here chunk by chunk,
//! one per feature and one per class of damage.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use meshwalk_geom::{Aabb, Vec3};
use meshwalk_io::{load, load_bytes, Format, LoadError, LoadOptions, Loaded, NoAssets};
use meshwalk_mesh::{Scene, TextureSource};

// ── real files ──────────────────────────────────────────────────────────────────────

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");

/// Loads a file from shared/, or says why not and returns `None` (CI may lack it).
fn load_shared(relative: &str) -> Option<Loaded> {
    let path = PathBuf::from(SHARED).join(relative);
    if !path.exists() {
        eprintln!("skipping: {} not found", path.display());
        return None;
    }
    let loaded = load(&path, &LoadOptions::default());
    let loaded = loaded.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.scene.validate(), Ok(()));
    Some(loaded)
}

fn object_names(scene: &Scene) -> Vec<&str> {
    scene.objects.iter().map(|o| o.name.as_str()).collect()
}

fn material_names(scene: &Scene) -> Vec<&str> {
    scene.materials.iter().map(|m| m.name.as_str()).collect()
}

fn triangles_per_object(scene: &Scene) -> Vec<usize> {
    let counts = scene.objects.iter().map(|o| o.mesh.triangle_count());
    counts.collect()
}

/// Texture references whose file was found, in material order.
fn resolved_textures(scene: &Scene) -> Vec<&str> {
    let textures = scene.materials.iter().filter_map(|m| m.texture.as_ref());
    textures
        .filter(|t| matches!(t.source, TextureSource::File(_)))
        .map(|t| t.uri.as_str())
        .collect()
}

fn assert_bounds(actual: Aabb, min: [f32; 3], max: [f32; 3]) {
    let close = |a: Vec3, b: [f32; 3]| (a - Vec3::from(b)).abs().max_element() < 1e-3;
    assert!(
        close(actual.min, min) && close(actual.max, max),
        "bounds {actual:?}, expected {min:?}–{max:?}"
    );
}

// From `assimp info portalgun.3ds` (assimp 5.2.5): 4117 faces, one mesh, material
// 'PortalGun' with texture color.jpg. assimp's bounds are Y-up, (x, y, z) → (x, z, −y),
// with an identity node transform: min (−0.935712, −0.407620, −0.928784), max
// (0.952647, 0.635062, 1.261540), which are the raw Z-up bounds below.
const PORTALGUN_TRIANGLES: usize = 4117;
// The file's own vertex chunk (0x4110) count: it has no smoothing groups, so nothing
// is split. assimp reports 4531 after joining its unindexed 12351 corners, not comparable.
const PORTALGUN_VERTICES: usize = 3870;

#[test]
fn portalgun_loads_with_its_texture() {
    let Some(loaded) = load_shared("models/portalgun/portalgun.3ds") else {
        return;
    };
    let scene = &loaded.scene;
    assert_eq!(object_names(scene), ["PortalGun"]);
    assert_eq!(scene.triangle_count(), PORTALGUN_TRIANGLES);
    assert_eq!(scene.vertex_count(), PORTALGUN_VERTICES);
    assert_bounds(
        scene.aabb(),
        [-0.935712, -1.26154, -0.40762],
        [0.952647, 0.928784, 0.635062],
    );
    assert_eq!(material_names(scene), ["PortalGun"]);
    assert_eq!(resolved_textures(scene), ["color.jpg"]);
    assert_eq!(scene.materials[0].base_color, [0.5, 0.5, 0.5, 1.0]);
    let mesh = &scene.objects[0].mesh;
    assert!(mesh.normals.is_none(), "the file has no smoothing groups");
    assert_eq!(mesh.uvs.as_ref().map(Vec::len), Some(PORTALGUN_VERTICES));
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}

// Triangles per object: the sums of `assimp info`'s per-material meshes (steny is
// meshes 0–5: 118 + 120 + 751 + 138 + 65 + 126); the total, 2,614, and the six meshes
// are also in shared/scenes/SOURCES.md. The three Omni lights carry no mesh.
const KOUPELNA4_OBJECTS: [&str; 6] = ["steny", "Box01", "Box02", "Box03", "gula1", "gula02"];
const KOUPELNA4_TRIANGLES: [usize; 6] = [1318, 80, 80, 80, 528, 528];
// Ours: vertices after splitting by smoothing group (assimp's counts are unindexed).
const KOUPELNA4_VERTICES: usize = 2445;
// Material names and maps as `assimp info` lists them; SOURCES.md: 7 and 7, all present.
const KOUPELNA4_MATERIALS: [&str; 7] = [
    "podlaha",
    "modra",
    "01 - Default",
    "cervena",
    "drevo",
    "zelena",
    "zluta",
];
const KOUPELNA4_TEXTURES: [&str; 7] = [
    "PODLAHA.JPG",
    "ZED_MOD.JPG",
    "ZED.JPG",
    "CERVENA.JPG",
    "DRV.JPG",
    "ZED_ZEL.JPG",
    "glass.png",
];

#[test]
fn koupelna4_has_six_meshes_with_per_face_materials() {
    let Some(loaded) = load_shared("scenes/koupelna/koupelna4.3DS") else {
        return;
    };
    let scene = &loaded.scene;
    assert_eq!(object_names(scene), KOUPELNA4_OBJECTS);
    assert_eq!(triangles_per_object(scene), KOUPELNA4_TRIANGLES);
    assert_eq!(scene.triangle_count(), 2614);
    assert_eq!(scene.vertex_count(), KOUPELNA4_VERTICES);
    assert_eq!(material_names(scene), KOUPELNA4_MATERIALS);
    assert_eq!(resolved_textures(scene), KOUPELNA4_TEXTURES);
    // SOURCES.md gives the raw bounds rounded, (−170, −111, −8.7)–(100, 211, 105); these
    // digits are from a separate throwaway Python reader of the 0x4110 chunks.
    assert_bounds(
        scene.aabb(),
        [-169.96194, -111.31139, -8.686538],
        [99.75434, 210.61934, 105.08629],
    );
    // The walls use six materials, one range each (assimp's meshes 0–5).
    let walls = &scene.objects[0].mesh;
    let ranges: Vec<(u32, u32)> = walls
        .material_ranges
        .iter()
        .map(|r| (r.material, r.triangle_count))
        .collect();
    assert_eq!(
        ranges,
        [(0, 118), (1, 120), (2, 751), (3, 138), (4, 65), (5, 126)]
    );
    assert!(scene.objects.iter().all(|o| o.mesh.normals.is_some()));
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}

// From `assimp info koupelna5.3DS`: ten meshes, one per object, with these face
// counts; 4,088 triangles and 10 meshes in SOURCES.md.
const KOUPELNA5_OBJECTS: [&str; 10] = [
    "Box01",
    "Box02",
    "Box03",
    "Box04",
    "Sphere01",
    "Sphere02",
    "Sphere03",
    "Cylinder01",
    "Cylinder02",
    "Box05",
];
const KOUPELNA5_TRIANGLES: [usize; 10] = [896, 48, 48, 48, 960, 960, 960, 60, 60, 48];
const KOUPELNA5_VERTICES: usize = 3054;
const KOUPELNA5_MATERIALS: [&str; 4] = [
    "01 - Default",
    "01 - Default3",
    "01 - Default34",
    "01 - Default345",
];

#[test]
fn koupelna5_warns_about_its_missing_map_and_loads() {
    let Some(loaded) = load_shared("scenes/koupelna/koupelna5.3DS") else {
        return;
    };
    let scene = &loaded.scene;
    assert_eq!(object_names(scene), KOUPELNA5_OBJECTS);
    assert_eq!(triangles_per_object(scene), KOUPELNA5_TRIANGLES);
    assert_eq!(scene.triangle_count(), 4088);
    assert_eq!(scene.vertex_count(), KOUPELNA5_VERTICES);
    assert_eq!(material_names(scene), KOUPELNA5_MATERIALS);
    // Raw vertex bounds, from the same Python reader as koupelna4's.
    assert_bounds(
        scene.aabb(),
        [-217.80795, -189.32344, -0.72879],
        [186.26709, 207.88086, 190.26598],
    );
    assert_eq!(
        resolved_textures(scene),
        ["ZED.JPG", "ZED_MOD.JPG", "CERVENA.JPG"]
    );
    let missing = scene.materials[2].texture.as_ref().map(|t| &t.source);
    assert_eq!(missing, Some(&TextureSource::Missing));
    assert_eq!(loaded.warnings.len(), 1, "{:?}", loaded.warnings);
    let warning = loaded.warnings[0].to_string();
    assert!(
        warning.contains("ZED_ZLU.JPG") && warning.contains("was not found"),
        "{warning}"
    );
}

// ── a chunk writer ──────────────────────────────────────────────────────────────────

fn chunk(id: u16, body: &[u8]) -> Vec<u8> {
    let length = u32::try_from(body.len() + 6).expect("test chunks fit in u32");
    [&id.to_le_bytes()[..], &length.to_le_bytes(), body].concat()
}

fn container(id: u16, children: &[Vec<u8>]) -> Vec<u8> {
    chunk(id, &children.concat())
}

fn c_string(text: &str) -> Vec<u8> {
    [text.as_bytes(), &[0]].concat()
}

fn count(n: usize) -> Vec<u8> {
    u16::try_from(n)
        .expect("counts fit in u16")
        .to_le_bytes()
        .to_vec()
}

fn floats(values: impl IntoIterator<Item = f32>) -> Vec<u8> {
    values.into_iter().flat_map(f32::to_le_bytes).collect()
}

fn file(editor: &[Vec<u8>]) -> Vec<u8> {
    container(0x4D4D, &[container(0x3D3D, editor)])
}

fn object(name: &str, children: &[Vec<u8>]) -> Vec<u8> {
    chunk(0x4000, &[c_string(name), children.concat()].concat())
}

fn tri_mesh(children: &[Vec<u8>]) -> Vec<u8> {
    container(0x4100, children)
}

fn vertices(points: &[[f32; 3]]) -> Vec<u8> {
    let body = [
        count(points.len()),
        floats(points.iter().flatten().copied()),
    ];
    chunk(0x4110, &body.concat())
}

fn uvs(points: &[[f32; 2]]) -> Vec<u8> {
    let body = [
        count(points.len()),
        floats(points.iter().flatten().copied()),
    ];
    chunk(0x4140, &body.concat())
}

/// A face list (0x4120) with its nested chunks; every face's flags are 0.
fn faces(triangles: &[[u16; 3]], nested: &[Vec<u8>]) -> Vec<u8> {
    let corners = triangles.iter().flat_map(|t| [t[0], t[1], t[2], 0]);
    let list: Vec<u8> = corners.flat_map(u16::to_le_bytes).collect();
    chunk(
        0x4120,
        &[count(triangles.len()), list, nested.concat()].concat(),
    )
}

fn material_group(material: &str, faces: &[u16]) -> Vec<u8> {
    let list: Vec<u8> = faces.iter().flat_map(|f| f.to_le_bytes()).collect();
    chunk(
        0x4130,
        &[c_string(material), count(faces.len()), list].concat(),
    )
}

fn smoothing(masks: &[u32]) -> Vec<u8> {
    chunk(
        0x4150,
        &masks
            .iter()
            .flat_map(|m| m.to_le_bytes())
            .collect::<Vec<_>>(),
    )
}

fn material(name: &str, properties: &[Vec<u8>]) -> Vec<u8> {
    let name = chunk(0xA000, &c_string(name));
    chunk(0xAFFF, &[name, properties.concat()].concat())
}

fn diffuse_u8(rgb: [u8; 3]) -> Vec<u8> {
    container(0xA020, &[chunk(0x0011, &rgb)])
}

fn texture_map(file_name: &str) -> Vec<u8> {
    container(0xA200, &[chunk(0xA300, &c_string(file_name))])
}

/// A unit square in z = 0, as two counter-clockwise triangles:
///
/// ```text
///   3 ──── 2
///   │ 1  ╱ │
///   │  ╱ 0 │
///   0 ──── 1
/// ```
const SQUARE: [[f32; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 1.0, 0.0],
    [0.0, 1.0, 0.0],
];
const SQUARE_FACES: [[u16; 3]; 2] = [[0, 1, 2], [0, 2, 3]];

fn square(nested: &[Vec<u8>]) -> Vec<u8> {
    object(
        "square",
        &[tri_mesh(&[vertices(&SQUARE), faces(&SQUARE_FACES, nested)])],
    )
}

fn load_3ds(bytes: &[u8]) -> Result<Loaded, LoadError> {
    let options = LoadOptions::default();
    load_bytes(
        bytes,
        Format::Tds,
        Path::new("test.3ds"),
        &NoAssets,
        &options,
    )
}

fn loads(bytes: &[u8]) -> Loaded {
    let loaded = load_3ds(bytes).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.scene.validate(), Ok(()));
    loaded
}

fn error(bytes: &[u8]) -> String {
    match load_3ds(bytes) {
        Ok(_) => panic!("a damaged file loaded"),
        Err(e) => e.to_string(),
    }
}

/// Byte offset of `part` in `whole`: where the chunk written as `part` sits in the file.
fn offset_of(whole: &[u8], part: &[u8]) -> usize {
    let found = whole.windows(part.len()).position(|w| w == part);
    found.expect("the part is in the file")
}

// ── features ────────────────────────────────────────────────────────────────────────

#[test]
fn two_material_groups_give_two_ranges() {
    let bytes = file(&[
        material("brick", &[diffuse_u8([255, 0, 0])]),
        material("glass", &[diffuse_u8([0, 0, 255])]),
        // Listed glass first, so the loader must reorder to keep one range each.
        square(&[material_group("glass", &[0]), material_group("brick", &[1])]),
    ]);
    let loaded = loads(&bytes);
    let scene = &loaded.scene;
    assert_eq!(material_names(scene), ["brick", "glass"]);
    let mesh = &scene.objects[0].mesh;
    let ranges: Vec<(u32, u32, u32)> = mesh
        .material_ranges
        .iter()
        .map(|r| (r.material, r.first_triangle, r.triangle_count))
        .collect();
    assert_eq!(ranges, [(0, 0, 1), (1, 1, 1)]);
    assert_eq!(
        mesh.indices,
        [0, 2, 3, 0, 1, 2],
        "brick's face 1 comes first"
    );
    assert_eq!(scene.materials[0].base_color, [1.0, 0.0, 0.0, 1.0]);
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}

#[test]
fn ungrouped_faces_share_one_white_default_material() {
    let bytes = file(&[
        material("brick", &[]),
        square(&[material_group("brick", &[0])]),
        square(&[]),
    ]);
    let scene = loads(&bytes).scene;
    assert_eq!(material_names(&scene), ["brick", "default"]);
    assert_eq!(scene.materials[1].base_color, [1.0; 4]);
    let materials_of = |object: usize| -> Vec<u32> {
        let ranges = &scene.objects[object].mesh.material_ranges;
        ranges.iter().map(|r| r.material).collect()
    };
    assert_eq!(materials_of(0), [0, 1]);
    assert_eq!(materials_of(1), [1]);
}

#[test]
fn a_group_naming_an_undefined_material_gets_a_white_one_and_a_warning() {
    let group = material_group("marble", &[0, 1]);
    let bytes = file(&[square(std::slice::from_ref(&group))]);
    let loaded = loads(&bytes);
    assert_eq!(material_names(&loaded.scene), ["marble"]);
    assert_eq!(loaded.scene.materials[0].base_color, [1.0; 4]);
    let warnings: Vec<String> = loaded.warnings.iter().map(|w| w.to_string()).collect();
    let at = offset_of(&bytes, &group);
    assert_eq!(
        warnings,
        [format!(
            "test.3ds: chunk 0x4130 at byte {at}: material 'marble' is not defined; using white"
        )]
    );
}

#[test]
fn a_material_defined_twice_keeps_faces_on_the_first() {
    let second = material("brick", &[diffuse_u8([0, 0, 0])]);
    let bytes = file(&[
        material("brick", &[diffuse_u8([255, 0, 0])]),
        second.clone(),
        square(&[material_group("brick", &[0, 1])]),
    ]);
    let loaded = loads(&bytes);
    let mesh = &loaded.scene.objects[0].mesh;
    assert_eq!(mesh.material_ranges[0].material, 0);
    let at = offset_of(&bytes, &second);
    assert_eq!(
        loaded.warnings[0].to_string(),
        format!("test.3ds: chunk 0xAFFF at byte {at}: material 'brick' is defined twice; faces use the first")
    );
}

#[test]
fn materials_defined_after_the_objects_are_found() {
    let bytes = file(&[
        square(&[material_group("late", &[0, 1])]),
        material("late", &[]),
    ]);
    let loaded = loads(&bytes);
    assert_eq!(material_names(&loaded.scene), ["late"]);
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}

#[test]
fn plain_colour_wins_over_gamma_and_transparency_becomes_alpha() {
    let diffuse = container(
        0xA020,
        &[
            chunk(0x0012, &[10, 10, 10]),
            chunk(0x0010, &floats([0.25, 0.5, 1.0])),
        ],
    );
    let transparency = container(0xA050, &[chunk(0x0030, &25u16.to_le_bytes())]);
    let bytes = file(&[
        material("tinted", &[diffuse, transparency]),
        square(&[material_group("tinted", &[0, 1])]),
    ]);
    let scene = loads(&bytes).scene;
    assert_eq!(scene.materials[0].base_color, [0.25, 0.5, 1.0, 0.75]);
}

#[test]
fn a_texture_that_cannot_be_opened_is_a_warning_naming_it() {
    let bytes = file(&[
        material("wall", &[texture_map("WALL.JPG")]),
        square(&[material_group("wall", &[0, 1])]),
    ]);
    let loaded = loads(&bytes);
    let texture = loaded.scene.materials[0].texture.as_ref();
    assert_eq!(texture.map(|t| t.uri.as_str()), Some("WALL.JPG"));
    assert_eq!(texture.map(|t| &t.source), Some(&TextureSource::Missing));
    assert_eq!(loaded.warnings.len(), 1);
    let warning = loaded.warnings[0].to_string();
    assert!(
        warning.contains("chunk 0xA300") && warning.contains("WALL.JPG"),
        "{warning}"
    );
}

#[test]
fn object_names_are_kept_exactly() {
    // A leading space, an inner double space, and "Dveře" in code page 1250 (0xF8 = ř),
    // which is not UTF-8 and so is read byte for byte as Latin-1.
    let mut name_chunk = c_string(" Door  1 Dve");
    name_chunk.pop();
    name_chunk.extend([0xF8, b'e', 0]);
    let mesh = tri_mesh(&[vertices(&SQUARE), faces(&SQUARE_FACES, &[])]);
    let bytes = file(&[
        chunk(0x4000, &[name_chunk, mesh.clone()].concat()),
        object("Café", &[mesh]),
    ]);
    let scene = loads(&bytes).scene;
    assert_eq!(object_names(&scene), [" Door  1 Dve\u{f8}e", "Café"]);
}

#[test]
fn lights_and_cameras_are_skipped() {
    let light = chunk(0x4600, &floats([1.0, 2.0, 3.0]));
    let camera = chunk(0x4700, &floats([0.0; 8]));
    let bytes = file(&[
        object("Omni01", &[light]),
        square(&[]),
        object("Camera01", &[camera]),
    ]);
    assert_eq!(object_names(&loads(&bytes).scene), ["square"]);
}

#[test]
fn unknown_chunks_are_skipped_by_their_length() {
    let junk = chunk(0x1234, &[0xFF; 40]);
    let bytes = file(&[
        junk.clone(),
        object(
            "square",
            &[tri_mesh(&[
                junk.clone(),
                vertices(&SQUARE),
                faces(&SQUARE_FACES, &[junk]),
            ])],
        ),
    ]);
    assert_eq!(loads(&bytes).scene.triangle_count(), 2);
}

#[test]
fn a_second_face_list_replaces_the_first_with_its_groups() {
    let first = faces(
        &SQUARE_FACES,
        &[material_group("brick", &[1]), smoothing(&[1, 1])],
    );
    let second = faces(&[[0, 1, 2]], &[]);
    let mesh = tri_mesh(&[vertices(&SQUARE), first, second]);
    let scene = loads(&file(&[object("square", &[mesh])])).scene;
    assert_eq!(scene.triangle_count(), 1);
    assert_eq!(material_names(&scene), ["default"]);
    assert!(scene.objects[0].mesh.normals.is_none());
}

#[test]
fn uvs_come_through_and_a_mismatched_count_is_dropped_with_a_warning() {
    let square_uvs = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let with = |uv_chunk: Vec<u8>| {
        let mesh = tri_mesh(&[vertices(&SQUARE), uv_chunk, faces(&SQUARE_FACES, &[])]);
        file(&[object("square", &[mesh])])
    };
    let loaded = loads(&with(uvs(&square_uvs)));
    let uv = loaded.scene.objects[0].mesh.uvs.clone();
    assert_eq!(uv.map(|uv| uv[2].to_array()), Some([1.0, 1.0]));

    let short = uvs(&square_uvs[..3]);
    let bytes = with(short.clone());
    let loaded = loads(&bytes);
    assert!(loaded.scene.objects[0].mesh.uvs.is_none());
    let at = offset_of(&bytes, &short);
    assert_eq!(
        loaded.warnings[0].to_string(),
        format!("test.3ds: chunk 0x4140 at byte {at}: object 'square' has 3 texture coordinates for 4 vertices; its texture coordinates are dropped")
    );
}

#[test]
fn degenerate_faces_load() {
    // A repeated index and a zero-area sliver (three points on a line), both smoothed.
    let points = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let triangles = [[0, 0, 1], [0, 1, 2], [0, 1, 3]];
    let mesh = tri_mesh(&[
        vertices(&points),
        faces(&triangles, &[smoothing(&[1, 1, 1])]),
    ]);
    let scene = loads(&file(&[object("sliver", &[mesh])])).scene;
    assert_eq!(scene.triangle_count(), 3);
    let normals = scene.objects[0].mesh.normals.as_ref().expect("normals");
    assert!(normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-6));
}

/// A unit cube; vertex i is at (i & 1, i >> 1 & 1, i >> 2 & 1). Two counter-clockwise
/// (outward-facing) triangles per side, in the order −Z, +Z, −Y, +Y, −X, +X.
fn cube(masks: &[u32; 12]) -> Scene {
    let points: Vec<[f32; 3]> = (0..8)
        .map(|i| [i & 1, i >> 1 & 1, i >> 2 & 1].map(|c| c as f32))
        .collect();
    let triangles = [
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    let mesh = tri_mesh(&[vertices(&points), faces(&triangles, &[smoothing(masks)])]);
    loads(&file(&[object("cube", &[mesh])])).scene
}

#[test]
fn smoothing_mask_zero_gives_hard_edges() {
    let scene = cube(&[0; 12]);
    let mesh = &scene.objects[0].mesh;
    assert_eq!(mesh.vertex_count(), 24, "each corner once per side");
    let normals = mesh.normals.as_ref().expect("normals");
    let sides = [
        Vec3::NEG_Z,
        Vec3::Z,
        Vec3::NEG_Y,
        Vec3::Y,
        Vec3::NEG_X,
        Vec3::X,
    ];
    for (triangle, corners) in mesh.indices.chunks_exact(3).enumerate() {
        for &vertex in corners {
            assert_eq!(
                normals[vertex as usize],
                sides[triangle / 2],
                "triangle {triangle}"
            );
        }
    }
}

#[test]
fn one_smoothing_group_shares_area_weighted_normals() {
    let scene = cube(&[1; 12]);
    let mesh = &scene.objects[0].mesh;
    assert_eq!(mesh.vertex_count(), 8);
    let normals = mesh.normals.as_ref().expect("normals");
    let normal_at = |p: Vec3| {
        let vertex = mesh.positions.iter().position(|&q| q == p).expect("vertex");
        normals[vertex]
    };
    // One triangle of each side touches the origin; at (1, 0, 0) two of −Z, two of −Y
    // and one of +X do, so area weighting tilts it away from the diagonal.
    assert!(normal_at(Vec3::ZERO).abs_diff_eq(-Vec3::ONE.normalize(), 1e-6));
    let expected = Vec3::new(1.0, -2.0, -2.0) / 3.0;
    assert!(normal_at(Vec3::X).abs_diff_eq(expected, 1e-6));
}

#[test]
fn sides_in_their_own_groups_split_only_at_the_edges() {
    let masks = [1, 1, 2, 2, 4, 4, 8, 8, 16, 16, 32, 32];
    let mesh = &cube(&masks).objects[0].mesh;
    assert_eq!(mesh.vertex_count(), 24);
}

#[test]
fn trailing_bytes_after_the_main_chunk_are_a_warning() {
    let mut bytes = file(&[square(&[])]);
    let end = bytes.len();
    bytes.extend([0; 3]);
    let loaded = loads(&bytes);
    assert_eq!(
        loaded.warnings[0].to_string(),
        format!("test.3ds: byte {end}: 3 bytes after the main chunk are ignored")
    );
}

// ── damage ──────────────────────────────────────────────────────────────────────────

#[test]
fn a_truncated_file_names_the_chunk_that_runs_out() {
    let bytes = file(&[square(&[])]);
    let cut = &bytes[..bytes.len() / 2];
    assert_eq!(
        error(cut),
        format!(
            "test.3ds: chunk 0x4D4D at byte 0: length {} runs past the end of the file ({} bytes left)",
            bytes.len(),
            cut.len()
        )
    );
}

#[test]
fn a_chunk_longer_than_its_parent_is_an_error() {
    let good = faces(&SQUARE_FACES, &[]);
    let mut long = good.clone();
    long[2..6].copy_from_slice(&(good.len() as u32 + 10).to_le_bytes());
    // Padding after the mesh keeps the overlong chunk inside the file.
    let mesh = tri_mesh(&[vertices(&SQUARE), long.clone()]);
    let padding = chunk(0x1234, &[0; 16]);
    let bytes = file(&[object("square", &[mesh.clone(), padding])]);
    let (at, mesh_at) = (offset_of(&bytes, &long), offset_of(&bytes, &mesh));
    assert_eq!(
        error(&bytes),
        format!(
            "test.3ds: chunk 0x4120 at byte {at}: length {} runs past the end of its parent chunk 0x4100 at byte {mesh_at} ({} bytes left)",
            good.len() + 10,
            good.len()
        )
    );
}

#[test]
fn a_chunk_length_below_the_header_size_is_an_error() {
    let mut short = vertices(&SQUARE);
    short[2..6].copy_from_slice(&3u32.to_le_bytes());
    let bytes = file(&[object("square", &[tri_mesh(&[short.clone()])])]);
    let at = offset_of(&bytes, &short);
    assert_eq!(
        error(&bytes),
        format!(
            "test.3ds: chunk 0x4110 at byte {at}: length 3 is shorter than the 6-byte chunk header"
        )
    );
}

#[test]
fn a_partial_chunk_header_is_an_error() {
    let editor = container(0x3D3D, &[square(&[])]);
    let mut editor_body = editor[6..].to_vec();
    editor_body.extend([0x00, 0x40, 0x10]);
    let bytes = container(0x4D4D, &[chunk(0x3D3D, &editor_body)]);
    let at = bytes.len() - 3;
    assert_eq!(
        error(&bytes),
        format!("test.3ds: byte {at}: 3 bytes left in its parent chunk 0x3D3D at byte 6 are too few for a chunk header")
    );
}

#[test]
fn a_vertex_count_beyond_the_chunk_is_an_error() {
    let mut lying = vertices(&SQUARE);
    lying[6..8].copy_from_slice(&5u16.to_le_bytes());
    let bytes = file(&[object("square", &[tri_mesh(std::slice::from_ref(&lying))])]);
    let at = offset_of(&bytes, &lying);
    assert_eq!(
        error(&bytes),
        format!("test.3ds: chunk 0x4110 at byte {at}: 5 vertices need 60 bytes but only 48 are left in the chunk")
    );
}

#[test]
fn a_huge_count_in_a_tiny_file_fails_at_once() {
    // 65535 faces claimed in a 40-byte file: refused before anything is reserved.
    let lying = chunk(0x4120, &count(65535));
    let bytes = file(&[object("x", &[tri_mesh(std::slice::from_ref(&lying))])]);
    let at = offset_of(&bytes, &lying);
    let started = Instant::now();
    assert_eq!(
        error(&bytes),
        format!("test.3ds: chunk 0x4120 at byte {at}: 65535 faces need 524280 bytes but only 0 are left in the chunk")
    );
    assert!(started.elapsed() < Duration::from_secs(1));
}

#[test]
fn a_face_index_past_the_vertices_is_an_error() {
    let list = faces(&[[0, 1, 2], [0, 2, 7]], &[]);
    let bytes = file(&[object(
        "square",
        &[tri_mesh(&[vertices(&SQUARE), list.clone()])],
    )]);
    let at = offset_of(&bytes, &list);
    assert_eq!(
        error(&bytes),
        format!(
            "test.3ds: chunk 0x4120 at byte {at}: face 1 uses vertex 7 but the mesh has 4 vertices"
        )
    );
}

#[test]
fn a_material_group_face_past_the_faces_is_an_error() {
    let group = material_group("brick", &[0, 2]);
    let bytes = file(&[square(std::slice::from_ref(&group))]);
    let at = offset_of(&bytes, &group);
    assert_eq!(
        error(&bytes),
        format!("test.3ds: chunk 0x4130 at byte {at}: material group 'brick' lists face 2 but the mesh has 2 faces")
    );
}

#[test]
fn a_short_smoothing_chunk_is_an_error() {
    let masks = smoothing(&[1]);
    let bytes = file(&[square(std::slice::from_ref(&masks))]);
    let at = offset_of(&bytes, &masks);
    assert_eq!(
        error(&bytes),
        format!("test.3ds: chunk 0x4150 at byte {at}: holds 4 bytes, too few for the smoothing masks of 2 faces")
    );
}

#[test]
fn a_nan_vertex_is_an_error() {
    let mut points = SQUARE;
    points[2][1] = f32::NAN;
    let list = vertices(&points);
    let bytes = file(&[object("square", &[tri_mesh(std::slice::from_ref(&list))])]);
    let at = offset_of(&bytes, &list);
    assert_eq!(
        error(&bytes),
        format!("test.3ds: chunk 0x4110 at byte {at}: vertex 2 is (1, NaN, 0), not finite")
    );
}

#[test]
fn an_infinite_uv_or_matrix_entry_is_an_error() {
    let bad_uvs = uvs(&[[0.0, f32::INFINITY]]);
    let bytes = file(&[object(
        "square",
        &[tri_mesh(std::slice::from_ref(&bad_uvs))],
    )]);
    let at = offset_of(&bytes, &bad_uvs);
    let message = error(&bytes);
    assert_eq!(
        message,
        format!(
            "test.3ds: chunk 0x4140 at byte {at}: texture coordinate 0 is (0, inf), not finite"
        )
    );

    let mut entries = [0.0; 12];
    entries[9] = f32::NEG_INFINITY;
    let matrix = chunk(0x4160, &floats(entries));
    let bytes = file(&[object("square", &[tri_mesh(std::slice::from_ref(&matrix))])]);
    let at = offset_of(&bytes, &matrix);
    assert_eq!(
        error(&bytes),
        format!(
            "test.3ds: chunk 0x4160 at byte {at}: local matrix entry is -inf, not a finite number"
        )
    );
}

#[test]
fn a_name_without_its_terminator_is_an_error() {
    let unterminated = chunk(0x4000, b"Box01");
    let bytes = file(&[unterminated]);
    assert_eq!(
        error(&bytes),
        "test.3ds: chunk 0x4000 at byte 12: object name has no terminating NUL byte"
    );
}

#[test]
fn a_file_of_another_format_is_refused_plainly() {
    assert_eq!(
        error(b"\x89PNG\r\n\x1a\n...."),
        "test.3ds: byte 0: not a 3DS file: it does not start with the main chunk 0x4D4D"
    );
}

#[test]
fn deeply_nested_chunks_are_skipped_without_recursion() {
    // 100,000 editor chunks, each inside the last, beside a real object: the parser
    // only descends where the format nests, so this depth costs one skip.
    let depth = 100_000u32;
    let headers = (0..depth).map(|level| {
        [
            &0x3D3Du16.to_le_bytes()[..],
            &((depth - level) * 6).to_le_bytes(),
        ]
        .concat()
    });
    let nest: Vec<u8> = headers.flatten().collect();
    let started = Instant::now();
    let scene = loads(&file(&[nest, square(&[])])).scene;
    assert_eq!(object_names(&scene), ["square"]);
    assert!(started.elapsed() < Duration::from_secs(2));
}

#[test]
fn a_vertex_where_thousands_of_smoothing_masks_meet_stays_fast() {
    // The largest fan a 3DS mesh holds: 65,533 faces around one apex, every face with its
    // own mask. Blending each with all that share a bit would take 4·10⁹ mask tests,
    // minutes. The bounded blending took 1.2 s in a debug build on a shared host having
    // a slow day, failing a bound of 1 s: the bound below only catches a return to the
    // quadratic work, which the warning checked after it rules out more exactly.
    let faces_count = 65_533u16;
    let ring = (0..=faces_count).map(|i| {
        let angle = f32::from(i) * std::f32::consts::TAU / f32::from(faces_count);
        [angle.cos(), angle.sin(), 0.0]
    });
    let points: Vec<[f32; 3]> = std::iter::once([0.0, 0.0, 1.0]).chain(ring).collect();
    let triangles: Vec<[u16; 3]> = (1..=faces_count).map(|i| [0, i, i + 1]).collect();
    let masks: Vec<u32> = (1..=u32::from(faces_count)).collect();
    let masks_chunk = smoothing(&masks);
    let mesh = tri_mesh(&[vertices(&points), faces(&triangles, &[masks_chunk])]);
    let bytes = file(&[object("cone", &[mesh])]);
    let started = Instant::now();
    let loaded = loads(&bytes);
    assert!(
        started.elapsed() < Duration::from_secs(10),
        "{:?}",
        started.elapsed()
    );
    assert_eq!(loaded.scene.triangle_count(), usize::from(faces_count));
    assert_eq!(loaded.warnings.len(), 1);
    let warning = loaded.warnings[0].to_string();
    assert!(
        warning.contains("chunk 0x4150")
            && warning.contains("more than 256 smoothing masks meet (1 of them)"),
        "{warning}"
    );
}
