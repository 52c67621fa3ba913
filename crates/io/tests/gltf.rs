//! glTF loader and GLB writer: a real Blender export, one test per class of bad input
//! (each built in memory and asserting that the message names the place), and the
//! scene → GLB → scene round trip.

use std::path::{Path, PathBuf};

use meshwalk_geom::{DMat4, DVec3, Vec2, Vec3};
use meshwalk_io::{
    load_bytes, to_glb, Diagnostic, Format, FsAssets, LoadOptions, Loaded, NoAssets,
};
use meshwalk_mesh::{
    Material, MaterialRange, Origin, RawObject, Scene, SceneBuilder, Texture, TextureSource,
};
use serde_json::{json, Value};

const COLLISION_WORLD: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/models/collision-world.glb"
);

/// A 2×2 RGB PNG (red, green / blue, white).
const PNG_2X2: [u8; 75] = [
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52,
    0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x02, 0x08, 0x02, 0x00, 0x00, 0x00, 0xfd, 0xd4, 0x9a,
    0x73, 0x00, 0x00, 0x00, 0x12, 0x49, 0x44, 0x41, 0x54, 0x78, 0xda, 0x63, 0xf8, 0xcf, 0xc0, 0xc0,
    0x00, 0xc2, 0x0c, 0xff, 0x81, 0x00, 0x00, 0x1f, 0xee, 0x05, 0xfb, 0xf1, 0xab, 0xba, 0x77, 0x00,
    0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82,
];

fn load(bytes: &[u8], name: &str) -> Result<Loaded, Diagnostic> {
    load_bytes(
        bytes,
        Format::Gltf,
        Path::new(name),
        &NoAssets,
        &LoadOptions::default(),
    )
}

fn load_error(bytes: &[u8], name: &str) -> String {
    match load(bytes, name) {
        Ok(loaded) => panic!("{name} loaded with {} objects", loaded.scene.objects.len()),
        Err(error) => error.to_string(),
    }
}

fn assert_names(message: &str, expected: &str) {
    assert!(
        message.contains(expected),
        "{message:?} does not contain {expected:?}"
    );
}

/// A GLB container around `json` and `bin` (padded as the spec asks).
fn glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut text = serde_json::to_vec(json).unwrap();
    text.resize(text.len().next_multiple_of(4), b' ');
    let mut bin = bin.to_vec();
    bin.resize(bin.len().next_multiple_of(4), 0);
    let total = 12 + 8 + text.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((text.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(text);
    if !bin.is_empty() {
        out.extend((bin.len() as u32).to_le_bytes());
        out.extend(b"BIN\0");
        out.extend(bin);
    }
    out
}

/// A unit right triangle in XY: three f32 positions, then three u16 indices.
fn triangle_bin(positions: [[f32; 3]; 3], indices: [u16; 3]) -> Vec<u8> {
    let mut bin: Vec<u8> = positions
        .iter()
        .flatten()
        .flat_map(|c| c.to_le_bytes())
        .collect();
    bin.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    bin
}

const TRIANGLE: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

/// A document drawing `triangle_bin` from buffer 0 (of `byte_length` bytes, at `uri`
/// when given, else the BIN chunk) through bufferView 0 (positions) and 1 (indices).
fn triangle_json(byte_length: usize, uri: Option<&str>) -> Value {
    let mut buffer = json!({ "byteLength": byte_length });
    if let Some(uri) = uri {
        buffer["uri"] = json!(uri);
    }
    json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "name": "Wall", "mesh": 0 }],
        "meshes": [{ "name": "wall-mesh", "primitives": [{ "attributes": { "POSITION": 0 }, "indices": 1 }] }],
        "buffers": [buffer],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 36 },
            { "buffer": 0, "byteOffset": 36, "byteLength": 6 }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
              "min": [0, 0, 0], "max": [1, 1, 0] },
            { "bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR" }
        ]
    })
}

fn triangle_glb() -> Vec<u8> {
    glb(&triangle_json(42, None), &triangle_bin(TRIANGLE, [0, 1, 2]))
}

fn data_uri(bytes: &[u8]) -> String {
    use base64::Engine;
    let encoded = base64::engine::general_purpose::STANDARD.encode(bytes);
    format!("data:application/octet-stream;base64,{encoded}")
}

#[test]
fn a_minimal_glb_loads() {
    let loaded = load(&triangle_glb(), "wall.glb").unwrap();
    let object = &loaded.scene.objects[0];
    assert_eq!(object.name, "Wall");
    assert_eq!(object.mesh.indices, [0, 1, 2]);
    assert_eq!(object.mesh.positions[2], Vec3::Y);
    assert_eq!(loaded.scene.materials[0].name, "default");
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}

// Expected values for /work/shared/models/collision-world.glb, cross-checked with
// trimesh 4 (`trimesh.load(path)`: scene bounds, sum of faces and vertices over
// geometry) and `assimp info` (4887 vertices, 3094 faces, node "Mesh_0", material
// "Material.001" with an embedded base-colour texture). The bounds equal the
// POSITION accessor's min/max: the only node has no transform.
const WORLD_OBJECTS: [&str; 1] = ["Mesh_0"];
const WORLD_TRIANGLES: usize = 3094;
const WORLD_VERTICES: usize = 4887;
const WORLD_MIN: [f32; 3] = [-0.903_149_6, 0.0, -12.3];
const WORLD_MAX: [f32; 3] = [23.896_85, 1.6, 12.4];

#[test]
fn collision_world_matches_trimesh_and_assimp() {
    let Ok(bytes) = std::fs::read(COLLISION_WORLD) else {
        eprintln!("skipping: {COLLISION_WORLD} not found");
        return;
    };
    let loaded = load(&bytes, "collision-world.glb").unwrap();
    let scene = &loaded.scene;
    let names: Vec<&str> = scene.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, WORLD_OBJECTS);
    assert_eq!(scene.triangle_count(), WORLD_TRIANGLES);
    assert_eq!(scene.vertex_count(), WORLD_VERTICES);
    let bounds = scene.aabb();
    assert!(
        (bounds.min - Vec3::from(WORLD_MIN)).abs().max_element() < 1e-6,
        "{bounds:?}"
    );
    assert!(
        (bounds.max - Vec3::from(WORLD_MAX)).abs().max_element() < 1e-6,
        "{bounds:?}"
    );
    let mesh = &scene.objects[0].mesh;
    assert!(mesh.normals.is_some() && mesh.uvs.is_some());
    assert_eq!(scene.materials.len(), 1);
    assert_eq!(scene.materials[0].name, "Material.001");
    let texture = scene.materials[0].texture.as_ref().unwrap();
    assert!(
        matches!(&texture.source, TextureSource::Embedded { mime_type, bytes } if mime_type == "image/png" && bytes.len() == 20722),
        "{:?}",
        texture.uri
    );
    scene.validate().unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}

#[test]
fn truncated_glb_names_the_header() {
    let bytes = triangle_glb();
    assert_names(
        &load_error(&bytes[..40], "level.glb"),
        "level.glb: byte 8: truncated GLB",
    );
    assert_names(
        &load_error(&bytes[..7], "level.glb"),
        "level.glb: byte 0: truncated GLB",
    );
}

#[test]
fn glb_chunk_length_past_the_end_names_the_chunk() {
    let mut bytes = triangle_glb();
    let json_length = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let bin_header = 20 + json_length;
    bytes[bin_header..bin_header + 4].copy_from_slice(&1000u32.to_le_bytes());
    let message = load_error(&bytes, "level.glb");
    assert_names(
        &message,
        &format!("level.glb: byte {bin_header}: GLB chunk of 1000 bytes runs past the end"),
    );
}

#[test]
fn buffer_shorter_than_its_byte_length_names_the_buffer() {
    let bytes = glb(
        &triangle_json(400, None),
        &triangle_bin(TRIANGLE, [0, 1, 2]),
    );
    let message = load_error(&bytes, "level.glb");
    assert_names(
        &message,
        "level.glb: buffer 0: byteLength is 400 but the BIN chunk holds only 44 bytes",
    );
}

#[test]
fn buffer_view_past_its_buffer_names_the_view() {
    let mut json = triangle_json(42, None);
    json["bufferViews"][1]["byteOffset"] = json!(40);
    let bytes = glb(&json, &triangle_bin(TRIANGLE, [0, 1, 2]));
    assert_names(
        &load_error(&bytes, "level.glb"),
        "level.glb: bufferView 1: bytes 40..46 run past buffer 0, which has 42 bytes",
    );
}

#[test]
fn accessor_past_its_view_names_the_accessor() {
    let mut json = triangle_json(42, None);
    json["accessors"][0]["count"] = json!(4);
    let bytes = glb(&json, &triangle_bin(TRIANGLE, [0, 1, 2]));
    assert_names(
        &load_error(&bytes, "level.glb"),
        "level.glb: accessor 0: 4 elements of 12 bytes need 48 bytes but bufferView 0 has 36",
    );
}

#[test]
fn index_out_of_range_names_the_primitive_and_accessor() {
    let bytes = glb(&triangle_json(42, None), &triangle_bin(TRIANGLE, [0, 1, 3]));
    assert_names(
        &load_error(&bytes, "level.glb"),
        "level.glb: mesh 0 primitive 0: index 3 (element 2 of accessor 1) is not below the vertex count 3",
    );
}

#[test]
fn nan_position_in_a_data_uri_names_the_accessor() {
    let mut positions = TRIANGLE;
    positions[1][2] = f32::NAN;
    let uri = data_uri(&triangle_bin(positions, [0, 1, 2]));
    let json = triangle_json(42, Some(&uri));
    let message = load_error(&serde_json::to_vec(&json).unwrap(), "level.gltf");
    assert_names(&message, "level.gltf: accessor 0: element 1 is not finite");
}

#[test]
fn a_data_uri_buffer_loads() {
    let uri = data_uri(&triangle_bin(TRIANGLE, [2, 1, 0]));
    let json = triangle_json(42, Some(&uri));
    let loaded = load(&serde_json::to_vec(&json).unwrap(), "level.gltf").unwrap();
    assert_eq!(loaded.scene.objects[0].mesh.indices, [2, 1, 0]);
}

/// A fresh folder `root/models` under the system temp dir, with `secret.bin` beside
/// `models` (outside the asset root) and `wall.bin` inside it.
fn asset_folder(test: &str) -> (PathBuf, FsAssets) {
    let root = std::env::temp_dir().join(format!("meshwalk-gltf-{test}-{}", std::process::id()));
    let models = root.join("models");
    std::fs::create_dir_all(&models).unwrap();
    let bin = triangle_bin(TRIANGLE, [0, 1, 2]);
    std::fs::write(root.join("secret.bin"), &bin).unwrap();
    std::fs::write(models.join("wall.bin"), &bin).unwrap();
    std::fs::write(models.join("wall texture.png"), PNG_2X2).unwrap();
    let assets = FsAssets::new(&models, &models).unwrap();
    (root, assets)
}

fn load_with(json: &Value, assets: &FsAssets) -> Result<Loaded, Diagnostic> {
    let bytes = serde_json::to_vec(json).unwrap();
    load_bytes(
        &bytes,
        Format::Gltf,
        Path::new("models/level.gltf"),
        assets,
        &LoadOptions::default(),
    )
}

#[test]
fn buffer_uris_are_read_only_inside_the_asset_root() {
    let (root, assets) = asset_folder("buffers");
    let loaded = load_with(&triangle_json(42, Some("wall.bin")), &assets).unwrap();
    assert_eq!(loaded.scene.triangle_count(), 1);
    let refused = [
        ("../secret.bin", "leads outside the asset root"),
        ("/etc/hostname", "is an absolute path"),
        ("http://example.com/wall.bin", "is a URL"),
    ];
    for (uri, why) in refused {
        let message = load_with(&triangle_json(42, Some(uri)), &assets)
            .unwrap_err()
            .to_string();
        assert_names(
            &message,
            &format!("models/level.gltf: buffer 0: uri {uri:?} {why}"),
        );
    }
    std::fs::remove_dir_all(root).unwrap();
}

fn textured(json: &mut Value, image: Value) {
    json["meshes"][0]["primitives"][0]["material"] = json!(0);
    json["materials"] = json!([{ "name": "brick", "pbrMetallicRoughness": {
        "baseColorFactor": [0.5, 0.25, 1.0, 1.0], "baseColorTexture": { "index": 0 } } }]);
    json["textures"] = json!([{ "source": 0 }]);
    json["images"] = json!([image]);
}

#[test]
fn refused_image_uris_are_warnings_and_missing_textures() {
    let (root, assets) = asset_folder("images");
    let mut json = triangle_json(42, Some("wall.bin"));
    textured(&mut json, json!({ "uri": "wall%20texture.png" }));
    let loaded = load_with(&json, &assets).unwrap();
    let material = &loaded.scene.materials[0];
    assert_eq!(material.base_color, [0.5, 0.25, 1.0, 1.0]);
    let texture = material.texture.as_ref().unwrap();
    assert!(matches!(&texture.source, TextureSource::File(p) if p.ends_with("wall texture.png")));
    for (uri, why) in [
        ("../secret.png", "leads outside the asset root"),
        ("/etc/passwd", "is an absolute path"),
        ("https://example.com/a.png", "is a URL"),
    ] {
        textured(&mut json, json!({ "uri": uri }));
        let loaded = load_with(&json, &assets).unwrap();
        let texture = loaded.scene.materials[0].texture.as_ref().unwrap();
        assert_eq!(texture.source, TextureSource::Missing);
        assert_eq!(loaded.warnings.len(), 1);
        assert_names(
            &loaded.warnings[0].to_string(),
            &format!("models/level.gltf: image 0: uri {uri:?} {why}"),
        );
    }
    std::fs::remove_dir_all(root).unwrap();
}

#[test]
fn node_cycle_names_the_node() {
    let mut json = triangle_json(42, None);
    json["nodes"] = json!([
        { "name": "a", "children": [1] },
        { "name": "b", "children": [2] },
        { "name": "c", "mesh": 0, "children": [0] }
    ]);
    let bytes = glb(&json, &triangle_bin(TRIANGLE, [0, 1, 2]));
    assert_names(
        &load_error(&bytes, "level.glb"),
        "level.glb: node 0: is reached twice",
    );
    // Without a scene, a cycle leaves no node to start from: said as such, not as "no
    // triangles".
    json.as_object_mut().unwrap().remove("scenes");
    json.as_object_mut().unwrap().remove("scene");
    let bytes = glb(&json, &triangle_bin(TRIANGLE, [0, 1, 2]));
    assert_names(
        &load_error(&bytes, "loop.glb"),
        "loop.glb: nodes: have no root: with no scene, every node is another's child, a cycle",
    );
}

#[test]
fn absurd_depth_names_the_node() {
    let mut json = triangle_json(42, None);
    let chain: Vec<Value> = (0..300)
        .map(|i| json!({ "children": [i + 1] }))
        .chain([json!({ "mesh": 0 })])
        .collect();
    json["nodes"] = json!(chain);
    let bytes = glb(&json, &triangle_bin(TRIANGLE, [0, 1, 2]));
    assert_names(
        &load_error(&bytes, "level.glb"),
        "level.glb: node 256: is nested deeper than 256 levels",
    );
}

#[test]
fn empty_json_names_what_is_missing() {
    assert_names(
        &load_error(b"{}", "level.gltf"),
        "level.gltf:1: column 2: invalid glTF JSON: missing field `asset`",
    );
    assert_names(
        &load_error(b" \n ", "level.gltf"),
        "level.gltf:2: column 1: invalid glTF JSON: EOF while parsing",
    );
}

#[test]
fn invalid_json_names_line_and_column() {
    let text =
        b"{\n  \"asset\": { \"version\": \"2.0\" },\n  \"nodes\": [ { \"name\": \"a\" ] }\n}";
    assert_names(
        &load_error(text, "level.gltf"),
        "level.gltf:3: column 28: invalid glTF JSON: expected `,` or `}`",
    );
    let bytes = glb(&json!({}), &[]);
    assert_names(
        &load_error(&bytes, "level.glb"),
        "level.glb: JSON chunk line 1: column 2: invalid glTF JSON",
    );
}

#[test]
fn dangling_references_name_the_json_path() {
    let mut json = triangle_json(42, None);
    json["meshes"][0]["primitives"][0]["indices"] = json!(9);
    let bytes = glb(&json, &triangle_bin(TRIANGLE, [0, 1, 2]));
    assert_names(
        &load_error(&bytes, "level.glb"),
        "level.glb: meshes[0].primitives[0].indices: refers to an item that does not exist",
    );
}

/// Every truncation and every single-byte corruption of a small GLB either loads or
/// fails with a diagnostic: no panic, whatever byte a damaged file has.
#[test]
fn damaged_glbs_fail_cleanly() {
    for bytes in [triangle_glb(), to_glb(&survey_scene()).unwrap()] {
        for length in 0..bytes.len() {
            let _ = load(&bytes[..length], "cut.glb");
        }
        for at in 0..bytes.len() {
            // Zero, a digit, a sign and a bracket damage the JSON in different ways.
            for value in [0x00, b'9', b'-', b'[', 0xFF] {
                let mut damaged = bytes.clone();
                damaged[at] = value;
                let _ = load(&damaged, "damaged.glb");
            }
        }
    }
}

/// Four vertices of a unit square, drawn as a strip, a fan and a non-indexed list;
/// a line primitive is skipped with a warning.
#[test]
fn strips_fans_lists_and_lines() {
    let square: [[f32; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
    ];
    let bin: Vec<u8> = square
        .iter()
        .flatten()
        .flat_map(|c| c.to_le_bytes())
        .collect();
    let primitive = |mode: u32| json!({ "attributes": { "POSITION": 0 }, "mode": mode });
    let json = json!({
        "asset": { "version": "2.0" },
        "nodes": [{ "mesh": 0, "translation": [10, 0, 0], "rotation": [0, std::f32::consts::FRAC_1_SQRT_2, 0, std::f32::consts::FRAC_1_SQRT_2],
                    "extras": { "description": "A square", "floor": "2", "height": 3.5, "nested": {} } }],
        "meshes": [{ "name": "square", "primitives": [primitive(5), primitive(6), primitive(1), primitive(4)] }],
        "buffers": [{ "byteLength": 48, "uri": data_uri(&bin) }],
        "bufferViews": [{ "buffer": 0, "byteLength": 48 }],
        "accessors": [{ "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3" }]
    });
    let loaded = load(&serde_json::to_vec(&json).unwrap(), "square.gltf").unwrap();
    let object = &loaded.scene.objects[0];
    assert_eq!(object.name, "square", "no node name: the mesh's");
    assert_eq!(object.description.as_deref(), Some("A square"));
    assert_eq!(
        object.properties.get("floor").map(String::as_str),
        Some("2")
    );
    assert_eq!(
        object.properties.get("height").map(String::as_str),
        Some("3.5")
    );
    assert_eq!(object.properties.len(), 2);
    // Strip 0-1-2, 2-1-3 (second one rewound); fan 0-1-2, 0-2-3; list 0-1-2 (4th vertex ignored).
    assert_eq!(
        object.mesh.indices,
        [0, 1, 2, 2, 1, 3, 0, 1, 2, 0, 2, 3, 0, 1, 2]
    );
    assert_eq!(
        object.mesh.vertex_count(),
        4,
        "primitives sharing POSITION share vertices"
    );
    let ranges: Vec<u32> = object
        .mesh
        .material_ranges
        .iter()
        .map(|r| r.triangle_count)
        .collect();
    assert_eq!(ranges, [2, 2, 1]);
    assert_eq!(loaded.warnings.len(), 2, "{:?}", loaded.warnings);
    assert_names(
        &loaded.warnings[0].to_string(),
        "square.gltf: mesh 0 primitive 2: is drawn as Lines",
    );
    assert_names(
        &loaded.warnings[1].to_string(),
        "mesh 0 primitive 3: 4 indices do not make whole triangles",
    );
    // A quarter turn about +Y takes +X to −Z, then the node moves it by 10 in X.
    let corner = object.transform.transform_point3(Vec3::X);
    assert!(
        (corner - Vec3::new(10.0, 0.0, -1.0)).length() < 1e-6,
        "{corner}"
    );
}

#[test]
fn sparse_accessors_replace_elements() {
    let mut bin = triangle_bin(TRIANGLE, [0, 1, 2]);
    bin.extend([0, 0]);
    bin.extend(1u16.to_le_bytes());
    bin.extend([0, 0]);
    bin.extend([5.0f32, 6.0, 7.0].iter().flat_map(|c| c.to_le_bytes()));
    let mut json = triangle_json(bin.len(), None);
    json["bufferViews"].as_array_mut().unwrap().extend([
        json!({ "buffer": 0, "byteOffset": 44, "byteLength": 2 }),
        json!({ "buffer": 0, "byteOffset": 48, "byteLength": 12 }),
    ]);
    json["accessors"][0]["sparse"] = json!({ "count": 1,
        "indices": { "bufferView": 2, "componentType": 5123 }, "values": { "bufferView": 3 } });
    let loaded = load(&glb(&json, &bin), "sparse.glb").unwrap();
    assert_eq!(
        loaded.scene.objects[0].mesh.positions[1],
        Vec3::new(5.0, 6.0, 7.0)
    );
    json["accessors"][0]["sparse"]["count"] = json!(2);
    assert_names(
        &load_error(&glb(&json, &bin), "sparse.glb"),
        "sparse.glb: accessor 0: 2 sparse indices of 2 bytes from byte 0 run past bufferView 2",
    );
}

/// A georeferenced two-object scene: a recentred origin, a rotated object, two
/// materials (one with an embedded texture), normals and uvs, and metadata.
fn survey_scene() -> Scene {
    let mut builder = SceneBuilder {
        meters_per_unit: 0.01,
        ..SceneBuilder::default()
    };
    let stone = builder.add_material(Material::named("stone"));
    let glass = builder.add_material(Material {
        base_color: [0.2, 0.4, 0.6, 0.5],
        texture: Some(Texture {
            uri: "glass.png".into(),
            source: TextureSource::Embedded {
                mime_type: "image/png".into(),
                bytes: PNG_2X2.to_vec(),
            },
        }),
        ..Material::named("glass")
    });
    let site = DVec3::new(512_345.678, 40.25, 5_412_345.125);
    let quad = [
        DVec3::ZERO,
        DVec3::X * 3.0,
        DVec3::new(3.0, 2.5, 0.0),
        DVec3::Y * 2.5,
    ];
    let mut hall = RawObject {
        positions: quad.iter().map(|&p| p + site).collect(),
        normals: Some(vec![Vec3::Z; 4]),
        uvs: Some(vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::new(0.0, 0.75)]),
        indices: vec![0, 1, 2, 0, 2, 3],
        material_ranges: vec![
            MaterialRange {
                material: stone,
                first_triangle: 0,
                triangle_count: 1,
            },
            MaterialRange {
                material: glass,
                first_triangle: 1,
                triangle_count: 1,
            },
        ],
        ..RawObject::named("Hall")
    };
    hall.description = Some("Main hall, 1931".into());
    hall.properties.insert("architect".into(), "E. Gray".into());
    let kiosk = RawObject {
        positions: quad.to_vec(),
        indices: vec![0, 1, 2],
        material_ranges: vec![MaterialRange {
            material: stone,
            first_triangle: 0,
            triangle_count: 1,
        }],
        transform: DMat4::from_translation(site + DVec3::new(20.0, 0.0, -5.0))
            * DMat4::from_rotation_y(0.5),
        ..RawObject::named("Kiosk")
    };
    builder.objects = vec![hall, kiosk];
    builder.finish(Origin::Auto)
}

#[test]
fn scenes_round_trip_through_glb() {
    let scene = survey_scene();
    assert_ne!(scene.origin, DVec3::ZERO, "the scene is recentred");
    let bytes = to_glb(&scene).unwrap();
    assert_eq!(
        bytes,
        to_glb(&scene).unwrap(),
        "the same scene gives the same bytes"
    );
    let loaded = load(&bytes, "survey.glb").unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let back = loaded.scene;
    assert_eq!(back.origin, scene.origin);
    assert_eq!(back.meters_per_unit, 0.01);
    assert_eq!(
        back.materials, scene.materials,
        "names, colours and the embedded texture"
    );
    assert_eq!(back.objects.len(), scene.objects.len());
    for (read, written) in back.objects.iter().zip(&scene.objects) {
        assert_eq!(read.name, written.name);
        assert_eq!(read.description, written.description);
        assert_eq!(read.properties, written.properties);
        assert_eq!(read.mesh.positions, written.mesh.positions, "{}", read.name);
        assert_eq!(read.mesh.indices, written.mesh.indices);
        assert_eq!(read.mesh.material_ranges, written.mesh.material_ranges);
        assert_eq!(read.transform, written.transform, "{}", read.name);
        assert_close(
            read.mesh
                .normals
                .as_deref()
                .map(|n| n.iter().flat_map(|v| v.to_array()).collect()),
            written
                .mesh
                .normals
                .as_deref()
                .map(|n| n.iter().flat_map(|v| v.to_array()).collect()),
        );
        assert_close(
            read.mesh
                .uvs
                .as_deref()
                .map(|n| n.iter().flat_map(|v| v.to_array()).collect()),
            written
                .mesh
                .uvs
                .as_deref()
                .map(|n| n.iter().flat_map(|v| v.to_array()).collect()),
        );
    }
}

fn assert_close(read: Option<Vec<f32>>, written: Option<Vec<f32>>) {
    assert_eq!(read.is_some(), written.is_some());
    for (r, w) in read
        .unwrap_or_default()
        .iter()
        .zip(written.unwrap_or_default())
    {
        assert!((r - w).abs() <= 1e-6, "{r} vs {w}");
    }
}

#[test]
fn collision_world_round_trips_through_glb() {
    let Ok(bytes) = std::fs::read(COLLISION_WORLD) else {
        eprintln!("skipping: {COLLISION_WORLD} not found");
        return;
    };
    let scene = load(&bytes, "collision-world.glb").unwrap().scene;
    let back = load(&to_glb(&scene).unwrap(), "rewritten.glb")
        .unwrap()
        .scene;
    assert_eq!(back.triangle_count(), WORLD_TRIANGLES);
    assert_eq!(
        back.objects[0].mesh.positions,
        scene.objects[0].mesh.positions
    );
    assert_eq!(back.materials[0].texture, scene.materials[0].texture);
}

/// Each node that uses a mesh is an object of its own (its name, its transform), the
/// mesh read once: a warning about it is said once, not once a node.
#[test]
fn a_mesh_that_several_nodes_use_is_an_object_each_and_warned_of_once() {
    let mut json = triangle_json(42, None);
    json["meshes"][0]["primitives"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "attributes": { "POSITION": 0 }, "mode": 1 }));
    json["nodes"] = json!([
        { "name": "Wall", "mesh": 0 },
        { "name": "Moved", "mesh": 0, "translation": [5, 0, 0] },
        { "mesh": 0 }
    ]);
    json["scenes"][0]["nodes"] = json!([0, 1, 2]);
    let loaded = load(&glb(&json, &triangle_bin(TRIANGLE, [0, 1, 2])), "walls.glb").unwrap();
    let names: Vec<&str> = (loaded.scene.objects.iter())
        .map(|o| o.name.as_str())
        .collect();
    assert_eq!(names, ["Wall", "Moved", "wall-mesh"]);
    let objects = &loaded.scene.objects;
    assert_eq!(objects[1].mesh.triangle_count(), 1);
    let moved = objects[1]
        .transform
        .transform_point3(objects[1].mesh.positions[0]);
    let first = objects[0]
        .transform
        .transform_point3(objects[0].mesh.positions[0]);
    assert!(
        (moved - first - Vec3::X * 5.0).length() < 1e-6,
        "{moved} {first}"
    );
    assert_eq!(loaded.warnings.len(), 1, "{:?}", loaded.warnings);
}

/// Nodes sharing a mesh multiply its vertices, each object holding its own copy: 600
/// nodes on a 100,000-vertex accessor (sparse, so the file is small) would be sixty
/// million vertices, and 10,000 such nodes took tens of gigabytes. Refused, counted
/// from the accessors before any is read, naming the node that goes past the limit.
#[test]
fn nodes_that_multiply_a_mesh_past_the_limit_are_refused_before_reading() {
    let mut bin = Vec::new();
    bin.extend(7u32.to_le_bytes());
    bin.extend([1.0f32, 2.0, 3.0].iter().flat_map(|c| c.to_le_bytes()));
    let json = json!({
        "asset": { "version": "2.0" },
        "scenes": [{ "nodes": (0..600).collect::<Vec<u32>>() }],
        "nodes": (0..600).map(|_| json!({ "mesh": 0 })).collect::<Vec<Value>>(),
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 } }] }],
        "buffers": [{ "byteLength": bin.len() }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 4 },
            { "buffer": 0, "byteOffset": 4, "byteLength": 12 }
        ],
        "accessors": [{ "componentType": 5126, "count": 100_000, "type": "VEC3",
            "min": [0, 0, 0], "max": [1, 2, 3],
            "sparse": { "count": 1, "indices": { "bufferView": 0, "componentType": 5125 },
                "values": { "bufferView": 1 } } }]
    });
    let message = load_error(&glb(&json, &bin), "forest.glb");
    assert_eq!(message.lines().count(), 1);
    assert_names(
        &message,
        "forest.glb: node 500: brings the mesh nodes' vertices past 50000000",
    );
}

/// A `.gltf` that an editor saved with a byte-order mark loads (it failed with
/// "expected value"), and a frame whose `metersPerUnit` is no unit (1e-320, which
/// scaled every position to 0) is warned of and taken as metres.
#[test]
fn a_byte_order_mark_is_skipped_and_a_unit_out_of_range_is_refused() {
    let bin = triangle_bin(TRIANGLE, [0, 1, 2]);
    let mut json = triangle_json(bin.len(), Some(&data_uri(&bin)));
    let mut text = b"\xEF\xBB\xBF".to_vec();
    text.extend(serde_json::to_vec(&json).unwrap());
    let loaded = load(&text, "bom.gltf").unwrap();
    assert_eq!(loaded.scene.objects[0].mesh.positions[2], Vec3::Y);
    json["asset"]["extras"] =
        json!({ "meshwalk": { "origin": [0, 0, 0], "metersPerUnit": 1e-320 } });
    let loaded = load(&serde_json::to_vec(&json).unwrap(), "tiny.gltf").unwrap();
    assert_eq!(loaded.scene.meters_per_unit, 1.0);
    assert_names(
        &loaded.warnings[0].to_string(),
        "tiny.gltf: asset: extras.meshwalk has no valid origin or metersPerUnit; defaults used",
    );
}
