//! The shared real models (`../shared/models` next to the repository) and their loader,
//! so that every test over them runs on the same list, loaded the same way.

use std::path::Path;

use meshwalk_mesh::{IndexedMesh, MaterialRange};

pub const MODELS: [&str; 9] = [
    "stanford-bunny",
    "fandisk",
    "rocker-arm",
    "spot",
    "beetle",
    "cow",
    "teapot",
    "suzanne",
    "tree",
];

/// Models on which a seam-keeping run cannot move at all, and why: tests over them run
/// with `keep_seams: false`, or they would test nothing.
const ALL_SEAMS: [(&str, &str); 1] = [(
    "tree",
    "1,498 UV copies on 413 positions: nearly every triangle is its own UV chart",
)];

/// Why `name` cannot simplify with its seams kept, if it cannot.
pub fn all_seams(name: &str) -> Option<&'static str> {
    ALL_SEAMS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, why)| *why)
}

/// The model as one mesh, or `None` (with a message naming the file) when the shared
/// models are not checked out next to the repository.
pub fn load(name: &str) -> Option<IndexedMesh> {
    let path = format!(
        "{}/../../../shared/models/{name}.obj",
        env!("CARGO_MANIFEST_DIR")
    );
    if !Path::new(&path).exists() {
        eprintln!("skipping: {path} not found");
        return None;
    }
    let loaded = meshwalk_io::load(Path::new(&path), &meshwalk_io::LoadOptions::default())
        .unwrap_or_else(|e| panic!("{path}: {e:?}"));
    let mut objects = loaded.scene.objects.into_iter();
    let mut mesh = objects.next().expect("one object").mesh;
    // Several objects (groups) become one mesh, so the whole model is simplified at once.
    for object in objects {
        let offset = mesh.positions.len() as u32;
        let first = mesh.triangle_count() as u32;
        mesh.positions.extend(&object.mesh.positions);
        mesh.indices
            .extend(object.mesh.indices.iter().map(|i| i + offset));
        match (&mut mesh.uvs, &object.mesh.uvs) {
            (Some(a), Some(b)) => a.extend(b),
            _ => mesh.uvs = None,
        }
        match (&mut mesh.normals, &object.mesh.normals) {
            (Some(a), Some(b)) => a.extend(b),
            _ => mesh.normals = None,
        }
        mesh.material_ranges
            .extend(object.mesh.material_ranges.iter().map(|r| MaterialRange {
                first_triangle: r.first_triangle + first,
                ..*r
            }));
    }
    Some(mesh)
}
