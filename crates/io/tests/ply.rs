//! The PLY loader, through the public API. There is no PLY among the shared models, so
//! the files are written here, in memory, in all three encodings.

use std::path::Path;
use std::time::Instant;

use meshwalk_geom::{DVec3, Vec2, Vec3};
use meshwalk_io::{load, load_bytes, Format, LoadError, LoadOptions, Loaded, NoAssets};
use meshwalk_mesh::IndexedMesh;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Encoding {
    Ascii,
    Little,
    Big,
}

const ENCODINGS: [Encoding; 3] = [Encoding::Ascii, Encoding::Little, Encoding::Big];

/// A PLY file written value by value, in any encoding.
struct PlyWriter {
    encoding: Encoding,
    header: String,
    body: Vec<u8>,
}

impl PlyWriter {
    /// `declarations` are the `element` and `property` lines, each ending in a newline.
    fn new(encoding: Encoding, declarations: &str) -> Self {
        let format = match encoding {
            Encoding::Ascii => "ascii",
            Encoding::Little => "binary_little_endian",
            Encoding::Big => "binary_big_endian",
        };
        PlyWriter {
            encoding,
            header: format!(
                "ply\nformat {format} 1.0\ncomment written by meshwalk's tests\n\
                 {declarations}end_header\n"
            ),
            body: Vec::new(),
        }
    }

    fn put(&mut self, ty: &str, value: f64) -> &mut Self {
        if self.encoding == Encoding::Ascii {
            self.body.extend_from_slice(format!("{value} ").as_bytes());
            return self;
        }
        let mut bytes = match ty {
            "char" => (value as i8).to_le_bytes().to_vec(),
            "uchar" => (value as u8).to_le_bytes().to_vec(),
            "short" => (value as i16).to_le_bytes().to_vec(),
            "ushort" => (value as u16).to_le_bytes().to_vec(),
            "int" => (value as i32).to_le_bytes().to_vec(),
            "uint" => (value as u32).to_le_bytes().to_vec(),
            "float" => (value as f32).to_le_bytes().to_vec(),
            "double" => value.to_le_bytes().to_vec(),
            _ => panic!("this writer has no type {ty}"),
        };
        if self.encoding == Encoding::Big {
            bytes.reverse();
        }
        self.body.extend_from_slice(&bytes);
        self
    }

    fn end_item(&mut self) {
        if self.encoding == Encoding::Ascii {
            self.body.push(b'\n');
        }
    }

    /// Byte offset in the finished file of what the next `put` writes.
    fn offset(&self) -> usize {
        self.header.len() + self.body.len()
    }

    /// Line in the finished file of what the next `put` writes (ascii).
    fn line(&self) -> usize {
        let newlines = |bytes: &[u8]| bytes.iter().filter(|&&b| b == b'\n').count();
        newlines(self.header.as_bytes()) + newlines(&self.body) + 1
    }

    fn finish(self) -> Vec<u8> {
        let mut bytes = self.header.into_bytes();
        bytes.extend_from_slice(&self.body);
        bytes
    }
}

/// A mesh as a PLY writer sees it: polygons, optional per-vertex normals and uvs.
#[derive(Clone, Default)]
struct PlyMesh {
    positions: Vec<[f64; 3]>,
    normals: Option<Vec<[f32; 3]>>,
    uvs: Option<Vec<[f32; 2]>>,
    faces: Vec<Vec<u32>>,
}

impl PlyMesh {
    /// Writes the mesh with coordinates of type `coordinate` (`float` or `double`).
    fn write(&self, encoding: Encoding, coordinate: &str) -> Vec<u8> {
        let mut declarations = format!("element vertex {}\n", self.positions.len());
        for name in ["x", "y", "z"] {
            declarations += &format!("property {coordinate} {name}\n");
        }
        if self.normals.is_some() {
            declarations += "property float nx\nproperty float ny\nproperty float nz\n";
        }
        if self.uvs.is_some() {
            declarations += "property float u\nproperty float v\n";
        }
        declarations += &format!(
            "element face {}\nproperty list uchar int vertex_indices\n",
            self.faces.len()
        );
        let mut ply = PlyWriter::new(encoding, &declarations);
        for (i, position) in self.positions.iter().enumerate() {
            for &value in position {
                ply.put(coordinate, value);
            }
            for &value in self.normals.iter().flat_map(|n| &n[i]) {
                ply.put("float", f64::from(value));
            }
            for &value in self.uvs.iter().flat_map(|uv| &uv[i]) {
                ply.put("float", f64::from(value));
            }
            ply.end_item();
        }
        for face in &self.faces {
            write_face(&mut ply, face);
        }
        ply.finish()
    }
}

fn write_face(ply: &mut PlyWriter, face: &[u32]) {
    ply.put("uchar", face.len() as f64);
    for &index in face {
        ply.put("int", f64::from(index));
    }
    ply.end_item();
}

fn load_ply(bytes: &[u8]) -> Result<Loaded, LoadError> {
    load_bytes(
        bytes,
        Format::Ply,
        Path::new("scan.ply"),
        &NoAssets,
        &LoadOptions::default(),
    )
}

fn load_mesh(bytes: &[u8]) -> IndexedMesh {
    let loaded = load_ply(bytes).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.scene.objects.len(), 1);
    let object = &loaded.scene.objects[0];
    assert_eq!(object.name, "scan");
    assert_eq!(loaded.scene.materials[0].name, "default");
    assert_eq!(object.mesh.validate(), Ok(()));
    object.mesh.clone()
}

/// Asserts that loading fails with a message that starts with the file and `place`
/// (`:3` for a line, `: byte 120` for an offset) and contains `words`.
fn assert_refused(bytes: &[u8], place: &str, words: &str) {
    let message = load_ply(bytes)
        .map(|_| ())
        .expect_err("the file should be refused")
        .to_string();
    let start = format!("scan.ply{place}: ");
    assert!(
        message.starts_with(&start),
        "expected {start:?}…: {message}"
    );
    assert!(message.contains(words), "expected {words:?} in: {message}");
    assert!(!message.contains('\n'), "{message}");
}

/// A unit square in z = 0 with normals, uvs, one triangle and one quad:
///
/// ```text
///  3 ─── 2 ─── 4
///  │   ╱ │     │
///  │ ╱   │     │
///  0 ─── 1 ─── 5
/// ```
fn square_and_quad() -> PlyMesh {
    PlyMesh {
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [2.0, 1.0, 0.0],
            [2.0, 0.0, 0.0],
        ],
        normals: Some(vec![[0.0, 0.0, 1.0]; 6]),
        uvs: Some(vec![
            [0.0, 0.0],
            [0.5, 0.0],
            [0.5, 1.0],
            [0.0, 1.0],
            [1.0, 1.0],
            [1.0, 0.0],
        ]),
        faces: vec![vec![0, 1, 2], vec![0, 2, 3], vec![1, 5, 4, 2]],
    }
}

#[test]
fn all_three_encodings_load_the_same_mesh() {
    let mesh = square_and_quad();
    let meshes: Vec<IndexedMesh> = ENCODINGS
        .iter()
        .map(|&encoding| load_mesh(&mesh.write(encoding, "float")))
        .collect();
    let expected_positions: Vec<Vec3> = mesh
        .positions
        .iter()
        .map(|p| DVec3::from_array(*p).as_vec3())
        .collect();
    assert_eq!(meshes[0].positions, expected_positions);
    assert_eq!(
        meshes[0].indices,
        [0, 1, 2, 0, 2, 3, 1, 5, 4, 1, 4, 2],
        "the quad is fanned from its first corner"
    );
    assert_eq!(meshes[0].normals, Some(vec![Vec3::Z; 6]));
    let uvs = mesh.uvs.as_ref().unwrap().iter().map(|&uv| Vec2::from(uv));
    assert_eq!(meshes[0].uvs, Some(uvs.collect()));
    assert_eq!(
        meshes[0], meshes[1],
        "ascii and binary little-endian differ"
    );
    assert_eq!(meshes[0], meshes[2], "ascii and binary big-endian differ");
}

#[test]
fn a_quad_becomes_two_triangles() {
    let quad = PlyMesh {
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ],
        faces: vec![vec![0, 1, 2, 3]],
        ..Default::default()
    };
    for encoding in ENCODINGS {
        let mesh = load_mesh(&quad.write(encoding, "float"));
        assert_eq!(mesh.indices, [0, 1, 2, 0, 2, 3], "{encoding:?}");
        assert_eq!(mesh.material_ranges[0].triangle_count, 2);
    }
}

#[test]
fn missing_normals_are_computed_smooth() {
    let mut mesh = square_and_quad();
    mesh.normals = None;
    let loaded = load_mesh(&mesh.write(Encoding::Little, "float"));
    assert_eq!(loaded.normals, Some(vec![Vec3::Z; 6]));
}

#[test]
fn stored_normals_are_normalised_and_zero_ones_computed() {
    let mut mesh = square_and_quad();
    mesh.normals = Some(vec![
        [0.0, 0.0, 2.0],
        [0.0, 0.0, 0.0],
        [3.0, 4.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, 1.0],
    ]);
    let normals = load_mesh(&mesh.write(Encoding::Ascii, "float"))
        .normals
        .unwrap();
    assert_eq!(normals[0], Vec3::Z);
    assert_eq!(
        normals[1],
        Vec3::Z,
        "a zero normal is computed from the faces"
    );
    assert!((normals[2] - Vec3::new(0.6, 0.8, 0.0)).length() < 1e-6);
}

/// Colours and a confidence between the coordinates, an edge element, and an element
/// whose list must be walked item by item, before and after the faces.
const CLUTTERED_HEADER: &str = "element vertex 3
property uchar red
property float x
property uchar green
property float y
property float z
property uchar blue
property float confidence
element edge 2
property int vertex1
property int vertex2
element cluster 2
property list uchar int members
property double weight
element face 1
property uchar flags
property list uchar uint vertex_indices
property list ushort float texcoord
element material 1
property float ambient_red
";

fn write_cluttered(encoding: Encoding) -> Vec<u8> {
    let mut ply = PlyWriter::new(encoding, CLUTTERED_HEADER);
    for [x, y, z] in [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        ply.put("uchar", 200.0).put("float", x).put("uchar", 100.0);
        ply.put("float", y).put("float", z).put("uchar", 50.0);
        ply.put("float", 0.75).end_item();
    }
    for edge in [[0.0, 1.0], [1.0, 2.0]] {
        ply.put("int", edge[0]).put("int", edge[1]).end_item();
    }
    for members in [&[0.0, 1.0, 2.0][..], &[2.0]] {
        ply.put("uchar", members.len() as f64);
        for &member in members {
            ply.put("int", member);
        }
        ply.put("double", 0.5).end_item();
    }
    ply.put("uchar", 7.0);
    ply.put("uchar", 3.0)
        .put("uint", 0.0)
        .put("uint", 1.0)
        .put("uint", 2.0);
    ply.put("ushort", 6.0);
    for value in [0.0, 0.0, 1.0, 0.0, 0.0, 1.0] {
        ply.put("float", value);
    }
    ply.end_item();
    ply.put("float", 0.2).end_item();
    ply.finish()
}

#[test]
fn extra_properties_and_elements_are_skipped() {
    for encoding in ENCODINGS {
        let loaded = load_ply(&write_cluttered(encoding)).unwrap_or_else(|e| panic!("{e}"));
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
        let mesh = &loaded.scene.objects[0].mesh;
        assert_eq!(
            mesh.positions,
            [Vec3::ZERO, Vec3::X, Vec3::Y],
            "{encoding:?}"
        );
        assert_eq!(mesh.indices, [0, 1, 2], "{encoding:?}");
        assert_eq!(mesh.uvs, None, "per-face texcoord lists are not vertex uvs");
    }
}

#[test]
fn a_list_among_vertex_properties_is_skipped() {
    let declarations = "element vertex 3
property float x
property list uchar short tags
property float y
property float z
property float s
property float t
element face 1
property list uchar int vertex_index
";
    for encoding in ENCODINGS {
        let mut ply = PlyWriter::new(encoding, declarations);
        for (i, [x, y, z]) in [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
            .into_iter()
            .enumerate()
        {
            ply.put("float", x).put("uchar", i as f64);
            for tag in 0..i {
                ply.put("short", -(tag as f64));
            }
            ply.put("float", y).put("float", z);
            ply.put("float", x).put("float", y).end_item();
        }
        write_face(&mut ply, &[0, 1, 2]);
        let mesh = load_mesh(&ply.finish());
        assert_eq!(
            mesh.positions,
            [Vec3::ZERO, Vec3::X, Vec3::Y],
            "{encoding:?}"
        );
        assert_eq!(mesh.uvs, Some(vec![Vec2::ZERO, Vec2::X, Vec2::Y]));
    }
}

#[test]
fn georeferenced_doubles_keep_their_precision() {
    let easting = 512_345.678;
    let northing = 5_412_345.678;
    let scan = PlyMesh {
        positions: vec![
            [easting, northing, 40.0],
            [easting + 0.001, northing, 40.0],
            [easting, northing + 2.5, 40.125],
        ],
        faces: vec![vec![0, 1, 2]],
        ..Default::default()
    };
    for encoding in ENCODINGS {
        let loaded = load_ply(&scan.write(encoding, "double")).unwrap_or_else(|e| panic!("{e}"));
        let scene = &loaded.scene;
        assert_ne!(scene.origin, DVec3::ZERO);
        for (stored, source) in scene.objects[0].mesh.positions.iter().zip(&scan.positions) {
            let restored = stored.as_dvec3() + scene.origin;
            let error = (restored - DVec3::from_array(*source)).length();
            assert!(error < 1e-4, "{encoding:?}: {restored} is {error} off");
        }
        let normal = scene.objects[0].mesh.normals.as_ref().unwrap()[0];
        assert!(normal.is_normalized(), "{normal}");
    }
}

#[test]
fn crlf_headers_and_bodies_load() {
    let text = "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\n\
                property float y\r\nproperty float z\r\nelement face 1\r\n\
                property list uchar int vertex_indices\r\nend_header\r\n\
                0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n";
    assert_eq!(load_mesh(text.as_bytes()).indices, [0, 1, 2]);
}

#[test]
fn degenerate_faces_load() {
    let sliver = PlyMesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
        faces: vec![vec![0, 1, 2], vec![0, 0, 1]],
        ..Default::default()
    };
    let mesh = load_mesh(&sliver.write(Encoding::Little, "float"));
    assert_eq!(mesh.triangle_count(), 2);
    assert!(mesh.normals.unwrap().iter().all(|n| n.is_normalized()));
}

#[test]
fn the_pyramid_fixture_loads() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/models/pyramid.ply");
    let loaded = load(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let object = &loaded.scene.objects[0];
    assert_eq!(object.name, "pyramid");
    assert_eq!(object.mesh.vertex_count(), 5);
    assert_eq!(object.mesh.triangle_count(), 6);
    assert_eq!(object.mesh.validate(), Ok(()));
    let apex = object.mesh.normals.as_ref().unwrap()[4];
    assert!(
        (apex - Vec3::Y).length() < 1e-6,
        "the apex faces up: {apex}"
    );
}

/// The vertices and triangles of a triangles-only OBJ (v and f lines only).
fn read_obj_triangles(text: &str) -> (Vec<DVec3>, Vec<u32>) {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for line in text.lines() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let xyz: Vec<f64> = words.map(|w| w.parse().unwrap()).collect();
                positions.push(DVec3::new(xyz[0], xyz[1], xyz[2]));
            }
            Some("f") => {
                let corner = |w: &str| w.split('/').next().unwrap().parse::<u32>().unwrap() - 1;
                indices.extend(words.map(corner));
            }
            _ => {}
        }
    }
    (positions, indices)
}

#[test]
fn fandisk_converted_to_binary_ply_keeps_every_vertex_and_triangle() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/models/fandisk.obj");
    let Ok(text) = std::fs::read_to_string(&path) else {
        eprintln!("skipping: {} not found", path.display());
        return;
    };
    let (positions, indices) = read_obj_triangles(&text);
    let fandisk = PlyMesh {
        positions: positions.iter().map(|p| p.to_array()).collect(),
        faces: indices.chunks(3).map(<[u32]>::to_vec).collect(),
        ..Default::default()
    };
    let loaded = load_ply(&fandisk.write(Encoding::Little, "double")).unwrap();
    assert_eq!(loaded.scene.origin, DVec3::ZERO);
    let mesh = &loaded.scene.objects[0].mesh;
    assert_eq!(mesh.triangle_count(), 12_946);
    assert_eq!(mesh.indices, indices);
    let expected: Vec<Vec3> = positions.iter().map(|p| p.as_vec3()).collect();
    assert_eq!(mesh.positions, expected);
}

/// 1M vertices and 2M triangles; meaningful in release only:
/// `cargo test --release -p meshwalk-io --test ply -- --ignored`.
#[test]
#[ignore = "timing; run in release"]
fn a_million_vertex_binary_file_loads_in_well_under_a_second() {
    let side = 1000;
    let mut grid = PlyMesh::default();
    for row in 0..side {
        for column in 0..side {
            grid.positions
                .push([f64::from(column), f64::from(row), 0.0]);
        }
    }
    for row in 0..side - 1 {
        for column in 0..side - 1 {
            let corner = row * side + column;
            grid.faces.push(vec![corner, corner + 1, corner + side + 1]);
            grid.faces
                .push(vec![corner, corner + side + 1, corner + side]);
        }
    }
    let bytes = grid.write(Encoding::Little, "float");
    let start = Instant::now();
    let loaded = load_ply(&bytes).unwrap();
    let elapsed = start.elapsed();
    eprintln!("{} bytes loaded in {elapsed:?}", bytes.len());
    assert_eq!(loaded.scene.objects[0].mesh.vertex_count(), 1_000_000);
    assert!(elapsed.as_secs_f64() < 0.5, "{elapsed:?}");
}

// One test per class of bad input, each naming the place.

const TRIANGLE_HEADER: &str = "element vertex 3
property float x
property float y
property float z
element face 1
property list uchar int vertex_indices
";

#[test]
fn a_file_that_is_not_ply_is_refused() {
    assert_refused(b"solid cube\n", ":1", "not a PLY file");
}

#[test]
fn a_truncated_header_is_refused() {
    assert_refused(
        b"ply\nformat ascii 1.0\nelement ver",
        ":3",
        "the file ends inside the header",
    );
}

#[test]
fn a_header_without_end_header_is_refused() {
    assert_refused(
        b"ply\nformat ascii 1.0\nelement vertex 0\n",
        ":4",
        "the header ends without `end_header`",
    );
}

#[test]
fn an_unknown_format_is_refused() {
    assert_refused(
        b"ply\nformat binary_middle_endian 1.0\nend_header\n",
        ":2",
        "unknown format `binary_middle_endian`",
    );
}

#[test]
fn an_unknown_property_type_is_refused() {
    let text = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n";
    assert_refused(text.as_bytes(), ":4", "unknown property type `float128`");
}

#[test]
fn a_property_before_any_element_is_refused() {
    let text = "ply\nformat ascii 1.0\nproperty float x\nend_header\n";
    assert_refused(text.as_bytes(), ":3", "before any `element`");
}

#[test]
fn a_vertex_element_without_z_is_refused() {
    let text = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n\
                property float y\nend_header\n0 0\n";
    assert_refused(text.as_bytes(), ":3", "element vertex has no `z` property");
}

#[test]
fn a_truncated_binary_body_is_refused() {
    // The last face is a quad: a uchar count and 4 ints.
    let mut bytes = square_and_quad().write(Encoding::Little, "float");
    let last_face = bytes.len() - 17;
    bytes.truncate(bytes.len() - 3);
    assert_refused(
        &bytes,
        &format!(": byte {last_face}"),
        "face 2 lists 4 values but only 13 bytes remain",
    );
    let mut bytes = write_cluttered(Encoding::Big);
    let material = bytes.len() - 4;
    bytes.truncate(bytes.len() - 1);
    assert_refused(
        &bytes,
        &format!(": byte {material}"),
        "element material declares 1 items of at least 4 bytes each, but only 3 bytes remain",
    );
}

#[test]
fn a_truncated_ascii_body_is_refused() {
    let mut ply = PlyWriter::new(Encoding::Ascii, TRIANGLE_HEADER);
    ply.put("float", 0.0)
        .put("float", 0.0)
        .put("float", 0.0)
        .end_item();
    ply.put("float", 1.0)
        .put("float", 0.0)
        .put("float", 0.0)
        .end_item();
    ply.put("float", 0.0)
        .put("float", 1.0)
        .put("float", 0.0)
        .end_item();
    ply.put("uchar", 3.0).put("int", 0.0).put("int", 1.0);
    let line = ply.line();
    assert_refused(
        &ply.finish(),
        &format!(":{line}"),
        "face 0 is cut off by the end of the file",
    );
}

#[test]
fn a_count_larger_than_the_file_is_refused_without_allocating() {
    let declarations = TRIANGLE_HEADER.replace("element vertex 3", "element vertex 4000000000");
    let mut ply = PlyWriter::new(Encoding::Little, &declarations);
    let body_start = ply.offset();
    ply.put("float", 0.0);
    let start = Instant::now();
    assert_refused(
        &ply.finish(),
        &format!(": byte {body_start}"),
        "element vertex declares 4000000000 items of at least 12 bytes each, \
         but only 4 bytes remain",
    );
    assert!(start.elapsed().as_secs_f64() < 0.1);
}

#[test]
fn an_ascii_count_larger_than_the_file_is_refused() {
    let declarations = TRIANGLE_HEADER.replace("element face 1", "element face 1000");
    let mut ply = PlyWriter::new(Encoding::Ascii, &declarations);
    for _ in 0..9 {
        ply.put("float", 0.0);
    }
    ply.end_item();
    let line = ply.line();
    ply.put("uchar", 3.0)
        .put("int", 0.0)
        .put("int", 1.0)
        .put("int", 2.0);
    assert_refused(
        &ply.finish(),
        &format!(":{line}"),
        "element face declares 1000 items",
    );
}

fn triangle_with_face(encoding: Encoding, corners: &[f64]) -> (Vec<u8>, usize, usize) {
    let mut ply = PlyWriter::new(encoding, TRIANGLE_HEADER);
    for [x, y, z] in [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        ply.put("float", x)
            .put("float", y)
            .put("float", z)
            .end_item();
    }
    let (offset, line) = (ply.offset(), ply.line());
    ply.put("uchar", corners.len() as f64);
    for &corner in corners {
        ply.put("int", corner);
    }
    ply.end_item();
    (ply.finish(), offset, line)
}

#[test]
fn an_index_out_of_range_is_refused() {
    let (bytes, face_offset, _) = triangle_with_face(Encoding::Little, &[0.0, 1.0, 7.0]);
    assert_refused(
        &bytes,
        &format!(": byte {}", face_offset + 1 + 2 * 4),
        "face 0 uses vertex 7 but there are 3 vertices",
    );
}

#[test]
fn a_negative_index_is_refused() {
    let (bytes, _, line) = triangle_with_face(Encoding::Ascii, &[0.0, -1.0, 2.0]);
    assert_refused(
        &bytes,
        &format!(":{line}"),
        "face 0 uses negative vertex index -1",
    );
    let (bytes, face_offset, _) = triangle_with_face(Encoding::Big, &[0.0, -1.0, 2.0]);
    assert_refused(
        &bytes,
        &format!(": byte {}", face_offset + 1 + 4),
        "face 0 uses negative vertex index -1",
    );
}

#[test]
fn a_face_with_two_vertices_is_refused() {
    let (bytes, face_offset, _) = triangle_with_face(Encoding::Little, &[0.0, 1.0]);
    assert_refused(
        &bytes,
        &format!(": byte {face_offset}"),
        "face 0 has 2 vertices, fewer than a face needs (3)",
    );
}

#[test]
fn a_nan_coordinate_is_refused() {
    let nan = PlyMesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, f64::NAN, 0.0], [0.0, 1.0, 0.0]],
        faces: vec![vec![0, 1, 2]],
        ..Default::default()
    };
    let header_len = |bytes: &[u8]| {
        let end = b"end_header\n";
        bytes.windows(end.len()).position(|w| w == end).unwrap() + end.len()
    };
    let bytes = nan.write(Encoding::Little, "float");
    let vertex_1 = header_len(&bytes) + 12;
    assert_refused(
        &bytes,
        &format!(": byte {vertex_1}"),
        "vertex 1 has a non-finite position",
    );
    let bytes = nan.write(Encoding::Ascii, "double");
    assert_refused(&bytes, ":12", "vertex 1 has a non-finite position");
    // A double past f32's range is named where it is, not once the scene is built.
    let huge = PlyMesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 1e300, 0.0], [0.0, 1.0, 0.0]],
        ..nan
    };
    let bytes = huge.write(Encoding::Ascii, "double");
    assert_refused(
        &bytes,
        ":12",
        "vertex 1 has a position (1e0, 1e300, 0e0) beyond f32's range",
    );
}

#[test]
fn a_word_where_a_number_belongs_is_refused() {
    let body = "0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n";
    let text = format!("ply\nformat ascii 1.0\n{TRIANGLE_HEADER}end_header\n{body}");
    assert_refused(
        text.as_bytes(),
        ":11",
        "vertex 1 has `zero` where a number was expected",
    );
}

#[test]
fn a_huge_list_count_is_refused() {
    let declarations = TRIANGLE_HEADER.replace("list uchar int", "list uint int");
    let mut ply = PlyWriter::new(Encoding::Little, &declarations);
    for _ in 0..9 {
        ply.put("float", 0.0);
    }
    let face_offset = ply.offset();
    ply.put("uint", 4_000_000_000.0)
        .put("int", 0.0)
        .put("int", 1.0);
    ply.put("int", 2.0);
    assert_refused(
        &ply.finish(),
        &format!(": byte {face_offset}"),
        "face 0 lists 4000000000 values but only 12 bytes remain",
    );
}

#[test]
fn a_second_vertex_element_is_refused() {
    let text = format!("ply\nformat ascii 1.0\n{TRIANGLE_HEADER}{TRIANGLE_HEADER}end_header\n");
    assert_refused(text.as_bytes(), ":9", "a second `vertex` element");
}

/// Seeded byte changes, truncations and insertions of valid files: each one loads or
/// is refused, never panics or hangs.
#[test]
fn mutated_files_load_or_fail_without_panicking() {
    let originals: Vec<Vec<u8>> = ENCODINGS
        .iter()
        .flat_map(|&e| [square_and_quad().write(e, "float"), write_cluttered(e)])
        .collect();
    let mut state = 0x9E37_79B9_7F4A_7C15_u64;
    let mut below = |bound: usize| {
        // xorshift64: deterministic, so a failing round reproduces.
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % bound as u64) as usize
    };
    for round in 0..3000 {
        let mut bytes = originals[round % originals.len()].clone();
        for _ in 0..1 + below(4) {
            let at = below(bytes.len());
            match below(3) {
                0 => bytes[at] = below(256) as u8,
                1 => bytes.truncate(at.max(1)),
                _ => bytes.insert(at, b"0 9-\n\xff"[below(6)]),
            }
        }
        let _ = load_ply(&bytes);
    }
}

#[test]
fn trailing_data_is_a_warning() {
    let mut bytes = square_and_quad().write(Encoding::Ascii, "float");
    bytes.extend_from_slice(b"42\n");
    let loaded = load_ply(&bytes).unwrap();
    assert_eq!(loaded.warnings.len(), 1);
    assert!(loaded.warnings[0]
        .to_string()
        .contains("after the last element"));
}
