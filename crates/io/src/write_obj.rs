//! Writes scenes as OBJ + MTL text. Positions are written in the source's coordinates
//! (the scene origin added back in f64), so a georeferenced model keeps its
//! coordinates; object transforms are applied, since OBJ has none.

use std::fmt::Write as _;

use meshwalk_geom::{Mat3, Vec3};
use meshwalk_mesh::{Object, Scene};

/// The text of an OBJ file and of the MTL library it names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ObjFiles {
    /// The `.obj` text.
    pub obj: String,
    /// The `.mtl` text.
    pub mtl: String,
}

/// Encodes `scene` as OBJ text naming the library `mtl_name`; `texture_references[i]`
/// is what the library's `map_Kd` says for material `i` (none: no map).
#[must_use]
pub fn to_obj(scene: &Scene, mtl_name: &str, texture_references: &[Option<String>]) -> ObjFiles {
    let mut obj = format!(
        "# meshwalk {}: {} objects, {} triangles\nmtllib {mtl_name}\n",
        env!("CARGO_PKG_VERSION"),
        scene.objects.len(),
        scene.triangle_count()
    );
    // OBJ indices are global and 1-based.
    let mut first_vertex = 1;
    for (index, object) in scene.objects.iter().enumerate() {
        write_object(&mut obj, scene, index, object, first_vertex);
        first_vertex += object.mesh.vertex_count();
    }
    ObjFiles {
        obj,
        mtl: mtl_text(scene, texture_references),
    }
}

fn write_object(
    out: &mut String,
    scene: &Scene,
    index: usize,
    object: &Object,
    first_vertex: usize,
) {
    let name = one_line(&object.name);
    let name = if name.is_empty() {
        format!("object{index}")
    } else {
        name
    };
    let _ = writeln!(out, "o {name}");
    let origin = scene.origin;
    for p in object.world_positions() {
        if origin == meshwalk_geom::DVec3::ZERO {
            let _ = writeln!(out, "v {} {} {}", p.x, p.y, p.z);
        } else {
            let p = p.as_dvec3() + origin;
            let _ = writeln!(out, "v {} {} {}", p.x, p.y, p.z);
        }
    }
    let mesh = &object.mesh;
    for uv in mesh.uvs.iter().flatten() {
        let _ = writeln!(out, "vt {} {}", uv.x, uv.y);
    }
    let normal_matrix = Mat3::from_mat4(object.transform).inverse().transpose();
    for &n in mesh.normals.iter().flatten() {
        let n = if object.transform == meshwalk_geom::Mat4::IDENTITY {
            n
        } else {
            (normal_matrix * n).try_normalize().unwrap_or(Vec3::Y)
        };
        let _ = writeln!(out, "vn {} {} {}", n.x, n.y, n.z);
    }
    let corner = |i: u32| {
        let i = first_vertex + i as usize;
        match (mesh.uvs.is_some(), mesh.normals.is_some()) {
            (false, false) => format!("{i}"),
            (true, false) => format!("{i}/{i}"),
            (false, true) => format!("{i}//{i}"),
            (true, true) => format!("{i}/{i}/{i}"),
        }
    };
    for range in &mesh.material_ranges {
        let material = &scene.materials[range.material as usize];
        let _ = writeln!(out, "usemtl {}", one_line(&material.name));
        let first = range.first_triangle as usize;
        for t in first..first + range.triangle_count as usize {
            let [a, b, c] = mesh.triangle(t).map(corner);
            let _ = writeln!(out, "f {a} {b} {c}");
        }
    }
}

fn mtl_text(scene: &Scene, texture_references: &[Option<String>]) -> String {
    let mut mtl = format!("# meshwalk {}\n", env!("CARGO_PKG_VERSION"));
    for (i, material) in scene.materials.iter().enumerate() {
        let [r, g, b, a] = material.base_color;
        let _ = writeln!(
            mtl,
            "\nnewmtl {}\nKd {r} {g} {b}\nd {a}",
            one_line(&material.name)
        );
        if let Some(Some(reference)) = texture_references.get(i) {
            let _ = writeln!(mtl, "map_Kd {reference}");
        }
    }
    mtl
}

/// OBJ statements end at the line's end, so a name must not contain one.
fn one_line(name: &str) -> String {
    name.replace(['\n', '\r'], " ").trim().to_string()
}
