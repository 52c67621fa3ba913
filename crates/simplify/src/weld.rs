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

/// "No vertex" / "no corner".
pub(crate) const NONE: u32 = u32::MAX;

/// Triangles over welded vertices.
///
/// Invariants: corner `c` belongs to triangle `c / 3`; `corner_vertex[c]` is a welded
/// vertex and `corner_attribute[c]` an input vertex with that position; no triangle
/// repeats a welded vertex; `source_triangle` increases.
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
    /// Welded vertex and attribute copy of each input vertex: with the input's indices
    /// and `source_triangle`, the corners the working triangles started with.
    pub(crate) welded_of_input: Vec<u32>,
    pub(crate) copy_of_input: Vec<u32>,
    /// The normalisation: input position = `centre` + position × `diagonal`.
    pub(crate) centre: DVec3,
    pub(crate) diagonal: f64,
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

#[inline]
fn hash<const N: usize>(key: &[u32; N]) -> usize {
    let mut h = 0u64;
    for &x in key {
        h = (h.rotate_left(5) ^ u64::from(x)).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
    (h ^ (h >> 29)) as usize
}

/// Maps each element to the smallest index with an equal key (open addressing; indices
/// are inserted in increasing order, so the first one met is the smallest).
fn first_equal<const N: usize>(count: usize, key: impl Fn(usize) -> [u32; N]) -> Vec<u32> {
    let capacity = (2 * count).next_power_of_two().max(16);
    let mask = capacity - 1;
    let mut table = vec![NONE; capacity];
    let mut first = vec![0u32; count];
    for (i, slot_of_i) in first.iter_mut().enumerate() {
        let k = key(i);
        let mut h = hash(&k) & mask;
        loop {
            let slot = table[h];
            if slot == NONE {
                table[h] = i as u32;
                *slot_of_i = i as u32;
                break;
            }
            if key(slot as usize) == k {
                *slot_of_i = slot;
                break;
            }
            h = (h + 1) & mask;
        }
    }
    first
}

impl Topology {
    /// Welds `mesh` (which must be valid); triangles with a repeated welded vertex go.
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
        let same_position = first_equal(n, position_key);
        let duplicate_of = if mesh.normals.is_some() || mesh.uvs.is_some() {
            first_equal(n, attribute_key)
        } else {
            same_position.clone()
        };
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

        let triangle_count = mesh.triangle_count();
        let mut triangle_material = vec![0u32; triangle_count];
        for range in &mesh.material_ranges {
            let first = range.first_triangle as usize;
            triangle_material[first..first + range.triangle_count as usize].fill(range.material);
        }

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

        Topology {
            position,
            corner_vertex,
            corner_attribute,
            source_triangle,
            material,
            welded_of_input: welded,
            copy_of_input: duplicate_of,
            centre,
            diagonal: 1.0 / scale,
        }
    }

    /// Number of working triangles.
    #[inline]
    pub(crate) fn triangle_count(&self) -> usize {
        self.source_triangle.len()
    }

    /// The two other corners of corner `c`'s triangle, in winding order after `c`.
    #[inline]
    pub(crate) fn others(c: u32) -> (usize, usize) {
        let t = (c / 3 * 3) as usize;
        match c % 3 {
            0 => (t + 1, t + 2),
            1 => (t + 2, t),
            _ => (t, t + 1),
        }
    }
}

/// One corner of a vertex's fan: the corner and the vertices after and before it in its
/// triangle's winding (stored here so that walking a fan reads no other array).
#[derive(Clone, Copy, Default)]
pub(crate) struct FanEntry {
    pub(crate) corner: u32,
    pub(crate) next: u32,
    pub(crate) prev: u32,
}

/// Each welded vertex's corners as one flat array (CSR): the corners of vertex `v` are
/// `entry[offset[v]..offset[v + 1]]`, in increasing order. Rebuilt once per pass, which
/// costs one sweep over the corners — less than keeping lists linked through collapses.
#[derive(Default)]
pub(crate) struct Fans {
    pub(crate) offset: Vec<u32>,
    pub(crate) entry: Vec<FanEntry>,
}

impl Fans {
    /// Rebuilds the fans of `vertex_count` vertices from `corner_vertex`, leaving out the
    /// triangles whose first corner is [`NONE`] (the collapse engine's dead ones).
    pub(crate) fn rebuild(&mut self, corner_vertex: &[u32], vertex_count: usize) {
        // offset[v + 1] counts v's corners, then becomes the start of v's fan, then (as
        // the fill advances it) its end — which is the start of v + 1's.
        self.offset.clear();
        self.offset.resize(vertex_count + 1, 0);
        let live = || {
            corner_vertex
                .chunks_exact(3)
                .enumerate()
                .filter(|(_, tri)| tri[0] != NONE)
        };
        for (_, tri) in live() {
            for &v in tri {
                self.offset[v as usize + 1] += 1;
            }
        }
        let mut start = 0;
        for slot in &mut self.offset[1..] {
            let count = *slot;
            *slot = start;
            start += count;
        }
        // Every entry is written below, so the old ones need no clearing.
        let corners = start as usize;
        self.entry
            .resize(corners.max(self.entry.len()), FanEntry::default());
        self.entry.truncate(corners);
        for (t, tri) in live() {
            let corner = 3 * t as u32;
            for (k, next, prev) in [
                (0, tri[1], tri[2]),
                (1, tri[2], tri[0]),
                (2, tri[0], tri[1]),
            ] {
                let slot = &mut self.offset[tri[k] as usize + 1];
                self.entry[*slot as usize] = FanEntry {
                    corner: corner + k as u32,
                    next,
                    prev,
                };
                *slot += 1;
            }
        }
    }

    /// The fan of `v`.
    #[inline]
    pub(crate) fn of(&self, v: u32) -> &[FanEntry] {
        &self.entry[self.offset[v as usize] as usize..self.offset[v as usize + 1] as usize]
    }
}
