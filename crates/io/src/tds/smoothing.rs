//! Vertex normals from 3DS smoothing groups.
//!
//! Each face carries a 32-bit mask; two faces meeting at a vertex are smoothed together
//! there when their masks share a bit, and mask 0 means "smooth with nothing" (a hard
//! face). The relation is not transitive (masks 1, 3 and 2 around one vertex: the middle
//! face blends with both, the outer two with it only), so each face corner sums the
//! area-weighted normals of exactly the faces it shares a bit with, as 3ds Max does.
//! Corners of one vertex that end with the same normal share a vertex; the others split
//! it (this is the per-face smoothing that three.js #19817 and assimp #6280 report lost).

use std::collections::HashMap;

use meshwalk_geom::{DVec3, Vec3};

/// Beyond this many distinct masks at one vertex, blending by shared bits costs the
/// square of their number (65,535 faces of distinct masks around one vertex: 4·10⁹ mask
/// tests, minutes for one file). Real files have a handful, so past the limit faces
/// there blend only with faces of the very same mask, and the caller warns.
pub(super) const MAX_MASKS_PER_VERTEX: usize = 256;

/// A mesh's vertices split so that each carries one normal.
pub(super) struct Smoothed {
    /// For each new vertex, the source vertex it copies.
    pub source_vertex: Vec<u32>,
    /// Unit normal of each new vertex.
    pub normals: Vec<Vec3>,
    /// Three new-vertex indices per face, in face order.
    pub indices: Vec<u32>,
    /// Vertices with more than [`MAX_MASKS_PER_VERTEX`] distinct masks.
    pub crowded_vertices: usize,
}

/// One face corner, sorted so that the corners of a vertex, and within them those of a
/// mask, are adjacent.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Corner {
    vertex: u32,
    mask: u32,
    /// Face × 3 + corner within the face.
    index: u32,
}

/// Splits vertices by smoothing group. Every face index must be below
/// `positions.len()`, and `masks` holds one mask per face.
///
/// Cost: a sort of the corners, plus, at each vertex, a pass over its distinct masks
/// for each distinct mask, at most [`MAX_MASKS_PER_VERTEX`] of them.
pub(super) fn split_by_smoothing(
    positions: &[DVec3],
    faces: &[[u32; 3]],
    masks: &[u32],
) -> Smoothed {
    // Twice the face area along the face normal: summing these weights faces by area.
    let area_normals: Vec<DVec3> = faces
        .iter()
        .map(|face| {
            let [a, b, c] = face.map(|v| positions[v as usize]);
            (b - a).cross(c - a)
        })
        .collect();
    let mut corners: Vec<Corner> = faces
        .iter()
        .zip(masks)
        .enumerate()
        .flat_map(|(face, (vertices, &mask))| {
            (0..3).map(move |k| Corner {
                vertex: vertices[k],
                mask,
                index: (face * 3 + k) as u32,
            })
        })
        .collect();
    corners.sort_unstable();

    let mut smoothed = Smoothed {
        source_vertex: Vec::new(),
        normals: Vec::new(),
        indices: vec![0; corners.len()],
        crowded_vertices: 0,
    };
    let mut new_vertices: HashMap<(u32, [u32; 3]), u32> = HashMap::new();
    let area_normal_of = |corner: &Corner| area_normals[corner.index as usize / 3];
    for at_vertex in corners.chunk_by(|a, b| a.vertex == b.vertex) {
        let groups: Vec<(u32, DVec3)> = at_vertex
            .chunk_by(|a, b| a.mask == b.mask)
            .map(|group| (group[0].mask, group.iter().map(area_normal_of).sum()))
            .collect();
        let blend_by_bits = groups.len() <= MAX_MASKS_PER_VERTEX;
        if !blend_by_bits {
            smoothed.crowded_vertices += 1;
        }
        let by_mask = at_vertex.chunk_by(|a, b| a.mask == b.mask);
        for (group, &(mask, own)) in by_mask.zip(&groups) {
            let shared: DVec3 = if blend_by_bits {
                let sharing = groups.iter().filter(|(other, _)| other & mask != 0);
                sharing.map(|(_, normal)| *normal).sum()
            } else {
                own
            };
            for corner in group {
                let area_normal = if mask == 0 {
                    area_normal_of(corner)
                } else {
                    shared
                };
                // Degenerate faces have no direction; +Y matches meshwalk-mesh's
                // fallback, and such faces are invisible anyway.
                let normal = area_normal.try_normalize().unwrap_or(DVec3::Y).as_vec3();
                // Adding zero turns −0 into +0, so equal directions get equal keys.
                let key = (
                    corner.vertex,
                    (normal + Vec3::ZERO).to_array().map(f32::to_bits),
                );
                let vertex = *new_vertices.entry(key).or_insert_with(|| {
                    smoothed.source_vertex.push(corner.vertex);
                    smoothed.normals.push(normal);
                    (smoothed.normals.len() - 1) as u32
                });
                smoothed.indices[corner.index as usize] = vertex;
            }
        }
    }
    smoothed
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three triangles fanned around vertex 0, each facing its own way, so that any
    /// two that blend give a normal neither has alone:
    ///
    /// ```text
    ///        2            A = (0, 1, 2) faces +Z
    ///      B │ A          B = (0, 2, 3) faces (1, 0, 1)
    ///   3 ── 0 ── 1       C = (0, 3, 4) faces (1, 1, 1)
    ///      C │
    ///        4            (3 and 4 are lifted to z = 1)
    /// ```
    fn fan(masks: [u32; 3]) -> Smoothed {
        let positions = [
            DVec3::ZERO,
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(-1.0, 0.0, 1.0),
            DVec3::new(0.0, -1.0, 1.0),
        ];
        split_by_smoothing(&positions, &[[0, 1, 2], [0, 2, 3], [0, 3, 4]], &masks)
    }

    fn centre_normals(smoothed: &Smoothed) -> Vec<Vec3> {
        (0..3)
            .map(|face| smoothed.normals[smoothed.indices[face * 3] as usize])
            .collect()
    }

    #[test]
    fn one_group_shares_one_normal_per_vertex() {
        let smoothed = fan([1, 1, 1]);
        assert_eq!(smoothed.normals.len(), 5);
        let normals = centre_normals(&smoothed);
        assert_eq!(normals[0], normals[2]);
    }

    #[test]
    fn overlapping_masks_are_not_transitive() {
        let smoothed = fan([1, 3, 2]);
        let [a, b, c] = centre_normals(&smoothed)[..] else {
            panic!("three faces")
        };
        assert_ne!(a, b);
        assert_ne!(b, c);
        assert_ne!(a, c, "faces of masks 1 and 2 do not blend");
        assert_eq!(
            smoothed.source_vertex.iter().filter(|&&v| v == 0).count(),
            3
        );
    }

    #[test]
    fn mask_zero_gives_face_normals() {
        let smoothed = fan([0, 0, 0]);
        assert_eq!(centre_normals(&smoothed)[0], Vec3::Z);
        assert_eq!(smoothed.normals.len(), 9, "no corner is shared");
    }
}
