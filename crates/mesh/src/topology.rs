use std::collections::HashMap;

use meshwalk_geom::Vec3;

use crate::IndexedMesh;

/// What `meshwalk info` reports about a mesh's connectivity. Edges are counted between
/// *positions*, not vertices: a UV or normal seam splits vertices but is no boundary.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TopologyStats {
    /// Distinct positions among the vertices.
    pub distinct_positions: usize,
    /// Vertices equal in every attribute to an earlier vertex.
    pub duplicate_vertices: usize,
    /// Vertices no triangle uses.
    pub unreferenced_vertices: usize,
    /// Triangles with zero area or a repeated position.
    pub degenerate_triangles: usize,
    /// Edges used by exactly one triangle: the mesh's open borders.
    pub boundary_edges: usize,
    /// Edges used by more than two triangles.
    pub non_manifold_edges: usize,
    /// Triangles over the same three positions as an earlier one, in either winding: a
    /// surface folded flat onto itself (a simplifier that ignores the link condition
    /// makes them).
    pub duplicate_triangles: usize,
}

/// Counts the connectivity facts of `mesh`.
#[must_use]
pub fn topology_stats(mesh: &IndexedMesh) -> TopologyStats {
    let (welded, distinct_positions) = weld_positions(&mesh.positions);
    let mut referenced = vec![false; mesh.positions.len()];
    let mut degenerate_triangles = 0;
    let mut edges = Vec::with_capacity(mesh.indices.len());
    let mut faces = Vec::with_capacity(mesh.triangle_count());
    for [a, b, c] in mesh.triangles() {
        for i in [a, b, c] {
            referenced[i as usize] = true;
        }
        let [wa, wb, wc] = [a, b, c].map(|i| welded[i as usize]);
        let [pa, pb, pc] = [a, b, c].map(|i| mesh.positions[i as usize]);
        if wa == wb || wb == wc || wa == wc || (pb - pa).cross(pc - pa) == Vec3::ZERO {
            degenerate_triangles += 1;
            continue;
        }
        edges.extend([edge_key(wa, wb), edge_key(wb, wc), edge_key(wc, wa)]);
        let mut corners = [wa, wb, wc];
        corners.sort_unstable();
        faces.push(corners);
    }
    faces.sort_unstable();
    let duplicate_triangles = faces.chunk_by(|a, b| a == b).map(|run| run.len() - 1).sum();
    edges.sort_unstable();
    let (mut boundary_edges, mut non_manifold_edges) = (0, 0);
    for run in edges.chunk_by(|a, b| a == b) {
        match run.len() {
            1 => boundary_edges += 1,
            2 => {}
            _ => non_manifold_edges += 1,
        }
    }
    TopologyStats {
        distinct_positions,
        duplicate_vertices: count_duplicate_vertices(mesh),
        unreferenced_vertices: referenced.iter().filter(|&&r| !r).count(),
        degenerate_triangles,
        boundary_edges,
        non_manifold_edges,
        duplicate_triangles,
    }
}

fn edge_key(a: u32, b: u32) -> u64 {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    (u64::from(lo) << 32) | u64::from(hi)
}

/// The bit pattern of `x`, with −0 read as +0 so the two weld.
fn canonical_bits(x: f32) -> u32 {
    if x == 0.0 {
        0
    } else {
        x.to_bits()
    }
}

/// Maps every vertex to the first vertex with the same position; returns the map and
/// the number of distinct positions.
fn weld_positions(positions: &[Vec3]) -> (Vec<u32>, usize) {
    let mut first: HashMap<[u32; 3], u32> = HashMap::with_capacity(positions.len());
    let welded = positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let key = p.to_array().map(canonical_bits);
            *first.entry(key).or_insert(i as u32)
        })
        .collect();
    (welded, first.len())
}

fn count_duplicate_vertices(mesh: &IndexedMesh) -> usize {
    let mut seen = std::collections::HashSet::with_capacity(mesh.positions.len());
    (0..mesh.positions.len())
        .filter(|&i| {
            let mut key = [0u32; 8];
            key[..3].copy_from_slice(&mesh.positions[i].to_array().map(canonical_bits));
            if let Some(normals) = &mesh.normals {
                key[3..6].copy_from_slice(&normals[i].to_array().map(canonical_bits));
            }
            if let Some(uvs) = &mesh.uvs {
                key[6..].copy_from_slice(&uvs[i].to_array().map(canonical_bits));
            }
            !seen.insert(key)
        })
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::MaterialRange;

    /// Two triangles sharing the diagonal of a unit square, the second one's copy of
    /// the shared corner split off as a separate vertex (a seam):
    ///
    /// ```text
    ///   3 ──── 2/4
    ///   │    ╱ │
    ///   │  ╱   │
    ///   0 ──── 1
    /// ```
    fn square_with_seam() -> IndexedMesh {
        IndexedMesh {
            positions: vec![
                Vec3::ZERO,
                Vec3::X,
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::Y,
                Vec3::new(1.0, 1.0, 0.0),
            ],
            indices: vec![0, 1, 4, 0, 2, 3],
            material_ranges: vec![MaterialRange {
                material: 0,
                first_triangle: 0,
                triangle_count: 2,
            }],
            ..Default::default()
        }
    }

    #[test]
    fn a_seam_is_not_a_boundary() {
        let stats = topology_stats(&square_with_seam());
        assert_eq!(stats.boundary_edges, 4);
        assert_eq!(stats.non_manifold_edges, 0);
        assert_eq!(stats.distinct_positions, 4);
        assert_eq!(stats.duplicate_vertices, 1);
        assert_eq!(stats.unreferenced_vertices, 0);
    }

    #[test]
    fn three_triangles_on_one_edge_are_non_manifold_and_degenerates_are_counted() {
        let mut mesh = square_with_seam();
        mesh.positions.push(Vec3::new(0.0, 0.0, 1.0));
        mesh.indices.extend([0, 2, 5, 0, 0, 1]);
        let stats = topology_stats(&mesh);
        assert_eq!(stats.non_manifold_edges, 1);
        assert_eq!(stats.degenerate_triangles, 1);
        assert_eq!(stats.duplicate_triangles, 0);
    }

    #[test]
    fn a_face_repeated_in_either_winding_is_a_duplicate() {
        let mut mesh = square_with_seam();
        // Triangle 0 1 4 again, reversed, and through the seam's other copy of 4: the
        // diagonal 0–2 now carries three triangles.
        mesh.indices.extend([0, 2, 1]);
        let stats = topology_stats(&mesh);
        assert_eq!(stats.duplicate_triangles, 1);
        assert_eq!(stats.non_manifold_edges, 1);
        assert_eq!(stats.boundary_edges, 2);
    }
}
