//! Closed primitive solids shared by buildings, trees and street furniture. Every
//! shape here is watertight on its own (each edge between two of its faces, once in
//! each direction), which `tests` below checks.

use std::collections::HashMap;
use std::f64::consts::TAU;

use meshwalk_geom::DVec3;

use crate::buffer::MeshBuffer;
use crate::palette::Surface;

/// Points on a horizontal ellipse at height `y`, counter-clockwise seen from above
/// (+X towards −Z), starting on +X.
pub(crate) fn ellipse(centre: DVec3, radii: (f64, f64), y: f64, segments: usize) -> Vec<DVec3> {
    (0..segments)
        .map(|i| {
            let a = TAU * i as f64 / segments as f64;
            DVec3::new(
                centre.x + radii.0 * a.cos(),
                y,
                centre.z - radii.1 * a.sin(),
            )
        })
        .collect()
}

/// A closed truncated cone standing on `base`: a post, a trunk, a column. A top radius
/// of zero makes a cone. The side is smooth, the caps flat.
pub(crate) fn frustum(
    buffer: &mut MeshBuffer,
    side: Surface,
    cap: Surface,
    base: DVec3,
    radii: (f64, f64),
    height: f64,
    segments: usize,
) {
    let (r0, r1) = radii;
    let top = base + DVec3::Y * height;
    let bottom_ring = ellipse(base, (r0, r0), base.y, segments);
    let slope = (r0 - r1) / height;
    let normal_at = |p: DVec3| {
        let radial = DVec3::new(p.x - base.x, 0.0, p.z - base.z).normalize_or_zero();
        radial + DVec3::Y * slope
    };
    let mut positions = bottom_ring.clone();
    let mut normals: Vec<DVec3> = bottom_ring.iter().map(|&p| normal_at(p)).collect();
    let mut triangles = Vec::new();
    let n = segments as u32;
    if r1 <= 0.0 {
        // One apex per segment so each triangle's apex normal is its own face's.
        for i in 0..n {
            let mid = (bottom_ring[i as usize] + bottom_ring[((i + 1) % n) as usize]) * 0.5;
            positions.push(top);
            normals.push(normal_at(mid));
            triangles.push([i, (i + 1) % n, n + i]);
        }
    } else {
        let top_ring = ellipse(top, (r1, r1), top.y, segments);
        positions.extend(&top_ring);
        normals.extend(bottom_ring.iter().map(|&p| normal_at(p)));
        for i in 0..n {
            let j = (i + 1) % n;
            triangles.push([i, j, n + j]);
            triangles.push([i, n + j, n + i]);
        }
        buffer.polygon(cap, &top_ring);
    }
    buffer.smooth(side, &positions, &normals, &triangles);
    let mut bottom_cap = bottom_ring;
    bottom_cap.reverse();
    buffer.polygon(cap, &bottom_cap);
}

/// A closed band between two horizontal loops (outer and inner, same length, both
/// counter-clockwise from above) from `y0` to `y1`: a basin rim, a lake's stone bank,
/// a fountain. Flat-shaded quads.
pub(crate) fn ring(
    buffer: &mut MeshBuffer,
    surface: Surface,
    outer: &[DVec3],
    inner: &[DVec3],
    y0: f64,
    y1: f64,
) {
    let at = |p: DVec3, y: f64| DVec3::new(p.x, y, p.z);
    let n = outer.len();
    for i in 0..n {
        let j = (i + 1) % n;
        let (o0, o1, i0, i1) = (outer[i], outer[j], inner[i], inner[j]);
        buffer.quad(surface, at(o0, y0), at(o1, y0), at(o1, y1), at(o0, y1));
        buffer.quad(surface, at(i1, y0), at(i0, y0), at(i0, y1), at(i1, y1));
        buffer.quad(surface, at(o0, y1), at(o1, y1), at(i1, y1), at(i0, y1));
        buffer.quad(surface, at(i0, y0), at(i1, y0), at(o1, y0), at(o0, y0));
    }
}

/// A closed slab over [x0, x1] × [z0, z1] from `y0` to `y1` whose top is a grid of
/// `nx` × `nz` cells (paving stones), each cell's surface chosen by `cell`. The sides
/// carry the same stations as the top's border and the bottom is fanned from its
/// centre, so no edge has a vertex in its middle (no T-junctions).
#[allow(clippy::too_many_arguments)]
pub(crate) fn paved_slab(
    buffer: &mut MeshBuffer,
    side: Surface,
    (x0, x1): (f64, f64),
    (z0, z1): (f64, f64),
    (y0, y1): (f64, f64),
    (nx, nz): (usize, usize),
    cell: impl Fn(usize, usize) -> Surface,
) {
    let xs: Vec<f64> = (0..=nx)
        .map(|i| x0 + (x1 - x0) * i as f64 / nx as f64)
        .collect();
    let zs: Vec<f64> = (0..=nz)
        .map(|k| z0 + (z1 - z0) * k as f64 / nz as f64)
        .collect();
    let p = |i: usize, k: usize, y: f64| DVec3::new(xs[i], y, zs[k]);
    for i in 0..nx {
        for k in 0..nz {
            buffer.quad(
                cell(i, k),
                p(i, k + 1, y1),
                p(i + 1, k + 1, y1),
                p(i + 1, k, y1),
                p(i, k, y1),
            );
        }
    }
    // The border, counter-clockwise seen from above: along +X at z1, then −Z at x1, …
    let mut border = Vec::with_capacity(2 * (nx + nz));
    border.extend((0..nx).map(|i| (i, nz)));
    border.extend((0..nz).map(|k| (nx, nz - k)));
    border.extend((0..nx).map(|i| (nx - i, 0)));
    border.extend((0..nz).map(|k| (0, k)));
    for (m, &(i, k)) in border.iter().enumerate() {
        let (j, l) = border[(m + 1) % border.len()];
        buffer.quad(side, p(i, k, y0), p(j, l, y0), p(j, l, y1), p(i, k, y1));
    }
    let bottom: Vec<DVec3> = border.iter().rev().map(|&(i, k)| p(i, k, y0)).collect();
    buffer.polygon(side, &bottom);
}

/// Unit icospheres by subdivision level, built once each: 20·4ᴸ triangles.
#[derive(Debug, Default)]
pub(crate) struct Icospheres {
    levels: Vec<(Vec<DVec3>, Vec<[u32; 3]>)>,
}

impl Icospheres {
    /// Vertices (unit vectors) and outward counter-clockwise triangles.
    pub(crate) fn get(&mut self, level: usize) -> &(Vec<DVec3>, Vec<[u32; 3]>) {
        while self.levels.len() <= level {
            let next = match self.levels.last() {
                None => icosahedron(),
                Some((v, t)) => subdivide(v, t),
            };
            self.levels.push(next);
        }
        &self.levels[level]
    }
}

fn icosahedron() -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let g = (1.0 + 5f64.sqrt()) / 2.0;
    let vertices = [
        (-1.0, g, 0.0),
        (1.0, g, 0.0),
        (-1.0, -g, 0.0),
        (1.0, -g, 0.0),
        (0.0, -1.0, g),
        (0.0, 1.0, g),
        (0.0, -1.0, -g),
        (0.0, 1.0, -g),
        (g, 0.0, -1.0),
        (g, 0.0, 1.0),
        (-g, 0.0, -1.0),
        (-g, 0.0, 1.0),
    ]
    .map(|(x, y, z)| DVec3::new(x, y, z).normalize());
    let triangles = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    (vertices.to_vec(), triangles)
}

fn subdivide(vertices: &[DVec3], triangles: &[[u32; 3]]) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let mut vertices = vertices.to_vec();
    let mut midpoints: HashMap<(u32, u32), u32> = HashMap::new();
    let mut midpoint = |a: u32, b: u32, vertices: &mut Vec<DVec3>| {
        *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
            vertices.push(((vertices[a as usize] + vertices[b as usize]) * 0.5).normalize());
            (vertices.len() - 1) as u32
        })
    };
    let mut out = Vec::with_capacity(triangles.len() * 4);
    for &[a, b, c] in triangles {
        let ab = midpoint(a, b, &mut vertices);
        let bc = midpoint(b, c, &mut vertices);
        let ca = midpoint(c, a, &mut vertices);
        out.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
    }
    (vertices, out)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use meshwalk_mesh::{topology_stats, Origin, SceneBuilder};

    /// Builds the object, checks it is closed and consistently outward; returns its
    /// signed volume.
    pub(crate) fn closed_volume(buffer: MeshBuffer) -> f64 {
        let raw = buffer.into_object("t", "", &[]);
        let mut directed = std::collections::HashMap::new();
        let key = |p: DVec3| p.as_vec3().to_array().map(|c| (c + 0.0).to_bits());
        let mut volume = 0.0;
        for t in raw.indices.chunks_exact(3) {
            let p = [0, 1, 2].map(|k| raw.positions[t[k] as usize]);
            volume += p[0].dot(p[1].cross(p[2])) / 6.0;
            for k in 0..3 {
                *directed
                    .entry((key(p[k]), key(p[(k + 1) % 3])))
                    .or_insert(0) += 1;
            }
        }
        for (&(a, b), &count) in &directed {
            assert_eq!(count, 1, "edge used twice in one direction");
            assert_eq!(directed.get(&(b, a)), Some(&1), "edge without a twin");
        }
        let mut builder = SceneBuilder::default();
        builder.objects.push(raw);
        let scene = builder.finish(Origin::Fixed(DVec3::ZERO));
        let stats = topology_stats(&scene.objects[0].mesh);
        assert_eq!((stats.boundary_edges, stats.non_manifold_edges), (0, 0));
        assert_eq!(stats.degenerate_triangles, 0);
        volume
    }

    #[test]
    fn frustum_and_cone_are_closed() {
        let mut buffer = MeshBuffer::default();
        frustum(
            &mut buffer,
            Surface::Bark,
            Surface::Bark,
            DVec3::ONE,
            (0.5, 0.3),
            2.0,
            12,
        );
        let v = closed_volume(buffer);
        let exact = std::f64::consts::PI * 2.0 / 3.0 * (0.25 + 0.15 + 0.09);
        assert!((v - exact).abs() < 0.05 * exact, "{v} vs {exact}");
        let mut buffer = MeshBuffer::default();
        frustum(
            &mut buffer,
            Surface::Bark,
            Surface::Bark,
            DVec3::ZERO,
            (1.0, 0.0),
            2.0,
            16,
        );
        assert!(closed_volume(buffer) > 0.0);
    }

    #[test]
    fn ring_and_paved_slab_are_closed() {
        let mut buffer = MeshBuffer::default();
        let outer = ellipse(DVec3::ZERO, (5.0, 3.0), 0.0, 24);
        let inner = ellipse(DVec3::ZERO, (4.5, 2.5), 0.0, 24);
        ring(&mut buffer, Surface::Stone, &outer, &inner, -0.5, 0.2);
        assert!(closed_volume(buffer) > 0.0);
        let mut buffer = MeshBuffer::default();
        paved_slab(
            &mut buffer,
            Surface::Stone,
            (-3.0, 5.0),
            (1.0, 4.0),
            (0.0, 0.06),
            (4, 3),
            |i, k| {
                if (i + k) % 2 == 0 {
                    Surface::Paving
                } else {
                    Surface::PavingDark
                }
            },
        );
        let v = closed_volume(buffer);
        // 0.06 m snaps to 61/1024 m.
        assert!((v - 8.0 * 3.0 * 61.0 / 1024.0).abs() < 1e-6, "{v}");
    }

    #[test]
    fn icospheres_are_closed_and_outward() {
        let mut spheres = Icospheres::default();
        for level in 0..3 {
            let (v, t) = spheres.get(level).clone();
            assert_eq!(t.len(), 20 << (2 * level));
            let mut buffer = MeshBuffer::default();
            buffer.smooth(Surface::LeavesPine, &v, &v, &t);
            assert!(closed_volume(buffer) > 2.0);
        }
    }
}
