//! Helpers shared by the tests: tiny hand-made meshes here, the shared real models in
//! `models`, the nearest triangles of a mesh to a point in `nearest`.
#![allow(dead_code)]

pub mod models;
pub mod nearest;

use meshwalk_geom::{Vec2, Vec3};
use meshwalk_mesh::{IndexedMesh, MaterialRange};

/// One material over every triangle.
pub fn one_material(mut mesh: IndexedMesh) -> IndexedMesh {
    mesh.material_ranges = vec![MaterialRange {
        material: 0,
        first_triangle: 0,
        triangle_count: mesh.triangle_count() as u32,
    }];
    mesh
}

/// An `nx` × `ny` grid of unit quads in the z = 0 plane, facing +z, vertex (x, y) at
/// index y·(nx+1) + x, each quad split along its (x, y)–(x+1, y+1) diagonal:
///
/// ```text
///   y=1  3 ─── 4 ─── 5
///        │  ╱  │  ╱  │
///   y=0  0 ─── 1 ─── 2      (nx = 2, ny = 1)
/// ```
pub fn grid(nx: u32, ny: u32) -> IndexedMesh {
    let mut mesh = IndexedMesh::default();
    for y in 0..=ny {
        for x in 0..=nx {
            mesh.positions.push(Vec3::new(x as f32, y as f32, 0.0));
        }
    }
    let row = nx + 1;
    for y in 0..ny {
        for x in 0..nx {
            let i = y * row + x;
            mesh.indices
                .extend([i, i + 1, i + row + 1, i, i + row + 1, i + row]);
        }
    }
    one_material(mesh)
}

/// The unit cube [0, 1]³, each face an `n` × `n` grid, faces outward. Every face has its
/// own vertices; with no attributes they weld by position into one closed surface.
pub fn cube(n: u32) -> IndexedMesh {
    let faces = [
        (Vec3::X, Vec3::Y, Vec3::Z),
        (Vec3::ZERO, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::Z, Vec3::X),
        (Vec3::ZERO, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::ZERO, Vec3::Y, Vec3::X),
    ];
    let mut mesh = IndexedMesh::default();
    for (origin, u, v) in faces {
        let base = mesh.positions.len() as u32;
        for j in 0..=n {
            for i in 0..=n {
                let (s, t) = (i as f32 / n as f32, j as f32 / n as f32);
                mesh.positions.push(origin + u * s + v * t);
            }
        }
        let row = n + 1;
        for j in 0..n {
            for i in 0..n {
                let k = base + j * row + i;
                mesh.indices
                    .extend([k, k + 1, k + row + 1, k, k + row + 1, k + row]);
            }
        }
    }
    one_material(mesh)
}

/// A UV sphere: `rings` × `segments` quads, poles shared, closed.
pub fn sphere(rings: u32, segments: u32) -> IndexedMesh {
    let mut mesh = IndexedMesh::default();
    mesh.positions.push(Vec3::Y);
    for r in 1..rings {
        let phi = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..segments {
            let theta = std::f32::consts::TAU * s as f32 / segments as f32;
            mesh.positions.push(Vec3::new(
                phi.sin() * theta.cos(),
                phi.cos(),
                -phi.sin() * theta.sin(),
            ));
        }
    }
    mesh.positions.push(Vec3::NEG_Y);
    let south = mesh.positions.len() as u32 - 1;
    let at = |r: u32, s: u32| 1 + (r - 1) * segments + s % segments;
    for s in 0..segments {
        mesh.indices.extend([0, at(1, s), at(1, s + 1)]);
        mesh.indices
            .extend([south, at(rings - 1, s + 1), at(rings - 1, s)]);
    }
    for r in 1..rings - 1 {
        for s in 0..segments {
            let (a, b, c, d) = (at(r, s), at(r, s + 1), at(r + 1, s + 1), at(r + 1, s));
            mesh.indices.extend([a, d, c, a, c, b]);
        }
    }
    one_material(mesh)
}

/// Attaches the same UV to every vertex of `mesh` (u = x / 10, v = y / 10).
pub fn planar_uvs(mesh: &mut IndexedMesh) {
    mesh.uvs = Some(
        mesh.positions
            .iter()
            .map(|p| Vec2::new(p.x / 10.0, p.y / 10.0))
            .collect(),
    );
}

/// Face normal (twice the area) of triangle `t`.
pub fn face_normal(mesh: &IndexedMesh, t: usize) -> Vec3 {
    let [a, b, c] = mesh.triangle(t).map(|i| mesh.positions[i as usize]);
    (b - a).cross(c - a)
}
