//! Every GLB meshwalk writes must pass the Khronos glTF-Validator with no errors.
//! Writes GLBs of several scenes to a temp folder and runs
//! `tools/gltf-validator/validate.mjs` (node) over them.

use std::path::{Path, PathBuf};
use std::process::Command;

use meshwalk_geom::{DMat4, DVec3, Vec2, Vec3};
use meshwalk_io::{load_bytes, to_glb, Format, LoadOptions, NoAssets};
use meshwalk_mesh::{
    Material, MaterialRange, Origin, RawObject, Scene, SceneBuilder, Texture, TextureSource,
};

const WORKSPACE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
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

/// A `columns` × `rows` grid of unit squares in XZ, two triangles each.
fn grid(name: &str, columns: u32, rows: u32, material: u32) -> RawObject {
    let positions = (0..=rows)
        .flat_map(|r| (0..=columns).map(move |c| DVec3::new(f64::from(c), 0.0, f64::from(r))))
        .collect();
    let mut indices = Vec::new();
    for r in 0..rows {
        for c in 0..columns {
            let corner = r * (columns + 1) + c;
            let below = corner + columns + 1;
            indices.extend([corner, below, corner + 1, corner + 1, below, below + 1]);
        }
    }
    RawObject {
        positions,
        material_ranges: vec![MaterialRange {
            material,
            first_triangle: 0,
            triangle_count: indices.len() as u32 / 3,
        }],
        indices,
        ..RawObject::named(name)
    }
}

fn with_normals_and_uvs(mut object: RawObject) -> RawObject {
    let count = object.positions.len();
    object.normals = Some(vec![Vec3::Y; count]);
    object.uvs = Some(
        object
            .positions
            .iter()
            .map(|p| Vec2::new(p.x as f32 * 0.5, p.z as f32 * 0.5))
            .collect(),
    );
    object
}

/// Positions only, one material, no transform.
fn bare() -> Scene {
    let mut builder = SceneBuilder::default();
    let plain = builder.add_material(Material::named("plain"));
    builder.objects.push(grid("floor", 3, 2, plain));
    builder.finish(Origin::Auto)
}

/// Normals, uvs, an embedded and a file texture, transparency, several materials in
/// one object, rotations and scales, metadata, and an object too big for u16 indices.
fn furnished(texture_file: &Path) -> Scene {
    let mut builder = SceneBuilder::default();
    let stone = builder.add_material(Material {
        texture: Some(Texture {
            uri: "stone.png".into(),
            source: TextureSource::Embedded {
                mime_type: "image/png".into(),
                bytes: PNG_2X2.to_vec(),
            },
        }),
        ..Material::named("stone")
    });
    let glass = builder.add_material(Material {
        base_color: [0.3, 0.6, 0.9, 0.4],
        texture: Some(Texture {
            uri: "glass.png".into(),
            source: TextureSource::File(texture_file.to_path_buf()),
        }),
        ..Material::named("glass")
    });
    let unreadable = builder.add_material(Material {
        texture: Some(Texture {
            uri: "gone.png".into(),
            source: TextureSource::Missing,
        }),
        ..Material::named("unreadable")
    });
    let mut hall = with_normals_and_uvs(grid("hall", 4, 4, stone));
    hall.material_ranges = vec![
        MaterialRange {
            material: stone,
            first_triangle: 0,
            triangle_count: 10,
        },
        MaterialRange {
            material: glass,
            first_triangle: 10,
            triangle_count: 0,
        },
        MaterialRange {
            material: glass,
            first_triangle: 10,
            triangle_count: 12,
        },
        MaterialRange {
            material: unreadable,
            first_triangle: 22,
            triangle_count: 10,
        },
    ];
    hall.description = Some("The hall".into());
    hall.properties.insert("floor".into(), "1".into());
    hall.transform = DMat4::from_translation(DVec3::new(5.0, 0.0, -3.0))
        * DMat4::from_rotation_y(1.0)
        * DMat4::from_scale(DVec3::new(2.0, 1.0, -1.5));
    let mut field = with_normals_and_uvs(grid("field", 300, 250, glass));
    field.transform = DMat4::from_rotation_x(-0.25);
    builder.objects = vec![hall, field];
    builder.finish(Origin::Auto)
}

/// A transform glTF cannot store as a node matrix (shear), a zero normal, colour
/// factors outside [0, 1], a georeferenced origin and feet.
fn awkward() -> Scene {
    let mut builder = SceneBuilder {
        meters_per_unit: 0.3048,
        ..SceneBuilder::default()
    };
    let paint = builder.add_material(Material {
        base_color: [2.0, -1.0, f32::NAN, 1.0],
        ..Material::named("paint")
    });
    let mut sheared = with_normals_and_uvs(grid("sheared", 2, 2, paint));
    if let Some(normals) = &mut sheared.normals {
        normals[0] = Vec3::ZERO;
    }
    let site = DVec3::new(512_000.5, 12.0, 5_412_000.25);
    sheared.transform = DMat4::from_translation(site)
        * DMat4::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]);
    let mut offset = grid("beside", 1, 1, paint);
    offset.positions.iter_mut().for_each(|p| *p += site);
    builder.objects = vec![sheared, offset];
    builder.finish(Origin::Auto)
}

fn temp_folder() -> PathBuf {
    let folder =
        std::env::temp_dir().join(format!("meshwalk-glb-validator-{}", std::process::id()));
    std::fs::create_dir_all(&folder).unwrap();
    folder
}

#[test]
fn written_glbs_pass_the_khronos_validator() {
    let tool = Path::new(WORKSPACE).join("tools/gltf-validator");
    assert!(
        tool.join("node_modules/gltf-validator").is_dir(),
        "the glTF validator is not installed; run: npm ci --prefix tools/gltf-validator"
    );
    let folder = temp_folder();
    let texture_file = folder.join("glass.png");
    std::fs::write(&texture_file, PNG_2X2).unwrap();
    let mut scenes = vec![
        ("bare", bare()),
        ("furnished", furnished(&texture_file)),
        ("awkward", awkward()),
    ];
    match std::fs::read(COLLISION_WORLD) {
        Ok(bytes) => {
            let options = LoadOptions::default();
            let path = Path::new("collision-world.glb");
            let loaded = load_bytes(&bytes, Format::Gltf, path, &NoAssets, &options).unwrap();
            scenes.push(("collision-world", loaded.scene));
        }
        Err(_) => eprintln!("skipping collision-world: {COLLISION_WORLD} not found"),
    }
    let files: Vec<PathBuf> = scenes
        .iter()
        .map(|(name, scene)| {
            let file = folder.join(format!("{name}.glb"));
            std::fs::write(&file, to_glb(scene).unwrap()).unwrap();
            file
        })
        .collect();
    let output = Command::new("node")
        .arg(tool.join("validate.mjs"))
        .args(&files)
        .output()
        .expect("node runs (node 20 or later is needed)");
    let report = String::from_utf8_lossy(&output.stdout);
    eprintln!("{report}{}", String::from_utf8_lossy(&output.stderr));
    assert!(
        output.status.success(),
        "the validator found errors:\n{report}"
    );
    assert_eq!(report.lines().count(), files.len(), "one line per file");
    std::fs::remove_dir_all(folder).unwrap();
}
