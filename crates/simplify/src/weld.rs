//! The working topology: the input's triangles over *position-welded* vertices.
//!
//! Loaders split a vertex wherever its UV or normal differs between faces (a seam), so
//! the input's vertex graph has cracks where the surface has none. Connectivity —
//! boundaries, the link condition, which vertex may collapse onto which — is decided on
//! vertices welded by exact position; each triangle corner also remembers its attribute
//! vertex (an input vertex index), which is what the output indexes.
//!
//! Vertices equal in every attribute are merged to the first of them before anything
//! else: they are not a seam, only a duplicate (meshoptimizer's "teapot" weakness).
//!
//! Positions are stored in f64, translated to the bbox centre and divided by the bbox
//! diagonal, so every error computed from them is already relative to the diagonal.

use meshwalk_geom::DVec3;
use meshwalk_mesh::IndexedMesh;

/// "No corner" in the per-vertex corner lists.
pub(crate) const NONE: u32 = u32::MAX;

/// Triangles over welded vertices, with per-vertex lists of incident corners.
///
/// Invariants: corner `c` belongs to triangle `c / 3`; `corner_vertex[c]` is a welded
/// vertex and `corner_attribute[c]` an input vertex with that position; the list of
/// vertex `v` (`head[v]`, then `next[c]` until [`NONE`], ending at `tail[v]`) holds
/// exactly the corners of live triangles with `corner_vertex == v`.
pub(crate) struct Topology {
    /// Normalised position per welded vertex.
    pub(crate) position: Vec<DVec3>,
    /// Welded vertex of each corner.
    pub(crate) corner_vertex: Vec<u32>,
    /// Input vertex (attribute copy) of each corner.
    pub(crate) corner_attribute: Vec<u32>,
    /// Input triangle each working triangle came from (increasing).
    pub(crate) source_triangle: Vec<u32>,
    /// Material of each working triangle.
    pub(crate) material: Vec<u32>,
    /// First corner in each welded vertex's list.
    pub(crate) head: Vec<u32>,
    /// Last corner in each welded vertex's list.
    pub(crate) tail: Vec<u32>,
    /// Next corner in the same vertex's list.
    pub(crate) next: Vec<u32>,
}

/// −0 reads as +0 so that the two weld.
#[inline]
fn canonical_bits(x: f32) -> u32 {
    if x == 0.0 {
        0
    } else {
        x.to_bits()
    }
}

/// Maps each element to the smallest index with an equal key.
fn first_equal<K: Ord>(count: usize, key: impl Fn(usize) -> K) -> Vec<u32> {
    let keys: Vec<K> = (0..count).map(key).collect();
    let mut order: Vec<u32> = (0..count as u32).collect();
    // Stable, so each run of equal keys starts with its smallest index.
    order.sort_by(|&a, &b| keys[a as usize].cmp(&keys[b as usize]));
    let mut first = vec![0u32; count];
    let mut run_start = 0;
    for i in 0..order.len() {
        if i > 0 && keys[order[i] as usize] != keys[order[run_start] as usize] {
            run_start = i;
        }
        first[order[i] as usize] = order[run_start];
    }
    first
}

impl Topology {
    /// Welds `mesh` (which must be valid) and links every corner into its vertex list.
    pub(crate) fn new(mesh: &IndexedMesh) -> Topology {
        let n = mesh.positions.len();
        let position_key = |i: usize| mesh.positions[i].to_array().map(canonical_bits);
        let attribute_key = |i: usize| {
            let mut key = [0u32; 8];
            key[..3].copy_from_slice(&position_key(i));
            if let Some(normals) = &mesh.normals {
                key[3..6].copy_from_slice(&normals[i].to_array().map(canonical_bits));
            }
            if let Some(uvs) = &mesh.uvs {
                key[6..].copy_from_slice(&uvs[i].to_array().map(canonical_bits));
            }
            key
        };
        let duplicate_of = if mesh.normals.is_some() || mesh.uvs.is_some() {
            first_equal(n, attribute_key)
        } else {
            first_equal(n, position_key)
        };
        let same_position = first_equal(n, position_key);
        // Welded ids in order of first occurrence, so the numbering is deterministic.
        let mut welded = vec![NONE; n];
        let mut representative = Vec::new();
        for v in 0..n {
            let first = same_position[v] as usize;
            if welded[first] == NONE {
                welded[first] = representative.len() as u32;
                representative.push(first);
            }
            welded[v] = welded[first];
        }

        let aabb = mesh.aabb();
        let (min, max) = (aabb.min.as_dvec3(), aabb.max.as_dvec3());
        let centre = if n == 0 {
            DVec3::ZERO
        } else {
            (min + max) * 0.5
        };
        let diagonal = if n == 0 { 0.0 } else { (max - min).length() };
        let scale = if diagonal > 0.0 && diagonal.is_finite() {
            1.0 / diagonal
        } else {
            1.0
        };
        let position = representative
            .iter()
            .map(|&v| (mesh.positions[v].as_dvec3() - centre) * scale)
            .collect();

        let mut triangle_material = vec![0u32; mesh.triangle_count()];
        for range in &mesh.material_ranges {
            let first = range.first_triangle as usize;
            triangle_material[first..first + range.triangle_count as usize].fill(range.material);
        }

        let triangle_count = mesh.triangle_count();
        let mut corner_vertex = Vec::with_capacity(3 * triangle_count);
        let mut corner_attribute = Vec::with_capacity(3 * triangle_count);
        let mut source_triangle = Vec::with_capacity(triangle_count);
        let mut material = Vec::with_capacity(triangle_count);
        for (t, corners) in mesh.triangles().enumerate() {
            let w = corners.map(|v| welded[v as usize]);
            if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] {
                continue;
            }
            corner_vertex.extend(w);
            corner_attribute.extend(corners.map(|v| duplicate_of[v as usize]));
            source_triangle.push(t as u32);
            material.push(triangle_material[t]);
        }

        let vertex_count = representative.len();
        let mut head = vec![NONE; vertex_count];
        let mut tail = vec![NONE; vertex_count];
        let mut next = vec![NONE; corner_vertex.len()];
        for (c, &v) in corner_vertex.iter().enumerate() {
            let v = v as usize;
            if head[v] == NONE {
                head[v] = c as u32;
            } else {
                next[tail[v] as usize] = c as u32;
            }
            tail[v] = c as u32;
        }

        Topology {
            position,
            corner_vertex,
            corner_attribute,
            source_triangle,
            material,
            head,
            tail,
            next,
        }
    }

    /// Number of working triangles (live or not).
    #[inline]
    pub(crate) fn triangle_count(&self) -> usize {
        self.source_triangle.len()
    }

    /// The two other corners of corner `c`'s triangle, in winding order after `c`.
    #[inline]
    pub(crate) fn others(c: u32) -> (usize, usize) {
        let t = (c / 3 * 3) as usize;
        let k = (c % 3) as usize;
        (t + (k + 1) % 3, t + (k + 2) % 3)
    }
}
