//! Accumulates one object's triangles in f64 world coordinates, grouped by surface so
//! the finished mesh has one material range per surface.

use std::collections::BTreeMap;

use meshwalk_geom::{DMat4, DVec3, Vec2, Vec3};
use meshwalk_mesh::{MaterialRange, RawObject};

use crate::palette::Surface;

/// Positions are snapped to this many steps per metre. Two code paths that compute the
/// same corner (a façade's last station and the next façade's first, a rotated
/// building's corners) then store bit-identical f32s, so the corner welds and the solid
/// stays closed; 1/1024 m is exact in f32 up to 8 km and far below what a walker sees.
const SNAP_PER_M: f64 = 1024.0;

/// One object's geometry under construction. Callers place parts in a local frame
/// ([`MeshBuffer::with_frame`]); vertices are stored in the campus frame.
#[derive(Debug)]
pub(crate) struct MeshBuffer {
    frame: DMat4,
    positions: Vec<DVec3>,
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    triangles: Vec<Vec<u32>>,
}

impl Default for MeshBuffer {
    fn default() -> Self {
        MeshBuffer {
            frame: DMat4::IDENTITY,
            positions: Vec::new(),
            normals: Vec::new(),
            uvs: Vec::new(),
            triangles: vec![Vec::new(); Surface::ALL.len()],
        }
    }
}

/// A rigid placement: a turn of `yaw` radians about +Y (counter-clockwise seen from
/// above), then a move to `at`.
pub(crate) fn placement(at: DVec3, yaw: f64) -> DMat4 {
    DMat4::from_translation(at) * DMat4::from_rotation_y(yaw)
}

impl MeshBuffer {
    /// Runs `build` with `frame` (rigid) composed onto the current frame.
    pub(crate) fn with_frame<R>(&mut self, frame: DMat4, build: impl FnOnce(&mut Self) -> R) -> R {
        let saved = self.frame;
        self.frame = saved * frame;
        let result = build(self);
        self.frame = saved;
        result
    }

    pub(crate) fn triangle_count(&self) -> usize {
        self.triangles.iter().map(|t| t.len() / 3).sum()
    }

    /// Adds a vertex given in the current frame; returns its index.
    pub(crate) fn vertex(&mut self, local: DVec3, local_normal: DVec3) -> u32 {
        let p = (self.frame.transform_point3(local) * SNAP_PER_M).round() / SNAP_PER_M;
        let n = self
            .frame
            .transform_vector3(local_normal)
            .try_normalize()
            .unwrap_or(DVec3::Y);
        self.positions.push(p);
        self.normals.push(n.as_vec3());
        self.uvs.push(metre_uv(p, n));
        (self.positions.len() - 1) as u32
    }

    pub(crate) fn triangle(&mut self, surface: Surface, corners: [u32; 3]) {
        self.triangles[surface.index()].extend(corners);
    }

    /// A flat planar polygon, counter-clockwise seen from its front. Triangles and
    /// quads (convex, no three corners in line) are split from the first corner; longer
    /// polygons are convex with stations along their edges and are fanned from the
    /// centroid, which no edge passes through, so no triangle is degenerate.
    pub(crate) fn polygon(&mut self, surface: Surface, corners: &[DVec3]) {
        let normal = newell_normal(corners);
        let first = self.positions.len() as u32;
        for &c in corners {
            self.vertex(c, normal);
        }
        let n = corners.len() as u32;
        if n <= 4 {
            for k in 1..n - 1 {
                self.triangle(surface, [first, first + k, first + k + 1]);
            }
        } else {
            let centroid = corners.iter().sum::<DVec3>() / f64::from(n);
            let centre = self.vertex(centroid, normal);
            for k in 0..n {
                self.triangle(surface, [centre, first + k, first + (k + 1) % n]);
            }
        }
    }

    pub(crate) fn quad(&mut self, surface: Surface, a: DVec3, b: DVec3, c: DVec3, d: DVec3) {
        self.polygon(surface, &[a, b, c, d]);
    }

    /// A closed axis-aligned box (in the current frame), 12 triangles.
    pub(crate) fn cuboid(&mut self, surface: Surface, min: DVec3, max: DVec3) {
        let p = |x: bool, y: bool, z: bool| {
            DVec3::new(
                if x { max.x } else { min.x },
                if y { max.y } else { min.y },
                if z { max.z } else { min.z },
            )
        };
        let (f, t) = (false, true);
        self.quad(surface, p(f, f, t), p(t, f, t), p(t, t, t), p(f, t, t)); // +Z
        self.quad(surface, p(t, f, f), p(f, f, f), p(f, t, f), p(t, t, f)); // −Z
        self.quad(surface, p(t, f, t), p(t, f, f), p(t, t, f), p(t, t, t)); // +X
        self.quad(surface, p(f, f, f), p(f, f, t), p(f, t, t), p(f, t, f)); // −X
        self.quad(surface, p(f, t, t), p(t, t, t), p(t, t, f), p(f, t, f)); // +Y
        self.quad(surface, p(f, f, f), p(t, f, f), p(t, f, t), p(f, f, t)); // −Y
    }

    /// Adds shared vertices; returns the index of the first.
    pub(crate) fn vertices(&mut self, positions: &[DVec3], normals: &[DVec3]) -> u32 {
        let first = self.positions.len() as u32;
        for (&p, &n) in positions.iter().zip(normals) {
            self.vertex(p, n);
        }
        first
    }

    /// A smooth shell: shared vertices with the given normals, triangles indexing them.
    pub(crate) fn smooth(
        &mut self,
        surface: Surface,
        positions: &[DVec3],
        normals: &[DVec3],
        triangles: &[[u32; 3]],
    ) {
        let first = self.vertices(positions, normals);
        for t in triangles {
            self.triangle(surface, t.map(|i| first + i));
        }
    }

    /// The finished object: triangles grouped by surface, in [`Surface::ALL`] order.
    pub(crate) fn into_object(
        self,
        name: &str,
        description: &str,
        properties: &[(&str, String)],
    ) -> RawObject {
        let mut indices = Vec::with_capacity(self.triangle_count() * 3);
        let mut material_ranges = Vec::new();
        for (material, triangles) in self.triangles.iter().enumerate() {
            if triangles.is_empty() {
                continue;
            }
            material_ranges.push(MaterialRange {
                material: material as u32,
                first_triangle: (indices.len() / 3) as u32,
                triangle_count: (triangles.len() / 3) as u32,
            });
            indices.extend_from_slice(triangles);
        }
        let properties: BTreeMap<String, String> = properties
            .iter()
            .map(|(k, v)| ((*k).to_owned(), v.clone()))
            .collect();
        RawObject {
            description: Some(description.to_owned()),
            properties,
            positions: self.positions,
            normals: Some(self.normals),
            uvs: Some(self.uvs),
            indices,
            material_ranges,
            ..RawObject::named(name)
        }
    }
}

/// The unit normal of a planar polygon by Newell's method, robust to collinear corners.
fn newell_normal(corners: &[DVec3]) -> DVec3 {
    let mut n = DVec3::ZERO;
    for (i, &a) in corners.iter().enumerate() {
        let b = corners[(i + 1) % corners.len()];
        n += DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    n.try_normalize().unwrap_or(DVec3::Y)
}

/// Texture coordinates in metres on the plane through `p` with normal `n`: u runs
/// along the horizontal tangent (to the right seen from the front), v up the face
/// (north on floors), so a brick texture tiles at true scale on every wall.
fn metre_uv(p: DVec3, n: DVec3) -> Vec2 {
    let right = DVec3::Y.cross(n).try_normalize().unwrap_or(DVec3::X);
    let up = n.cross(right);
    Vec2::new(p.dot(right) as f32, p.dot(up) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cuboid_faces_outwards_and_has_metre_uvs_on_walls() {
        let mut buffer = MeshBuffer::default();
        buffer.cuboid(Surface::Brick, DVec3::ZERO, DVec3::new(2.0, 3.0, 4.0));
        let object = buffer.into_object("box", "", &[]);
        let normals = object.normals.unwrap();
        for t in object.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| object.positions[t[k] as usize]);
            let n = (b - a).cross(c - a).normalize();
            assert!((n - normals[t[0] as usize].as_dvec3()).length() < 1e-6);
            // Outward: the face's centre lies on the side the normal points to.
            let centre = (a + b + c) / 3.0 - DVec3::new(1.0, 1.5, 2.0);
            assert!(centre.dot(n) > 0.0);
        }
        // The +Z face: u = x, v = y.
        let uvs = object.uvs.unwrap();
        assert_eq!(uvs[2], Vec2::new(2.0, 3.0));
    }

    #[test]
    fn snapping_welds_corners_computed_two_ways() {
        let mut buffer = MeshBuffer::default();
        let a = buffer.vertex(DVec3::new(0.1 + 0.2, 0.0, 0.0), DVec3::Y);
        let b = buffer.vertex(DVec3::new(0.3, 0.0, 0.0), DVec3::Y);
        assert_eq!(buffer.positions[a as usize], buffer.positions[b as usize]);
    }
}
