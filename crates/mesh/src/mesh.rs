use meshwalk_geom::{Aabb, Vec2, Vec3};

/// A run of consecutive triangles drawn with one material.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MaterialRange {
    /// Index into [`crate::Scene::materials`].
    pub material: u32,
    /// First triangle of the run.
    pub first_triangle: u32,
    /// Number of triangles in the run.
    pub triangle_count: u32,
}

/// An indexed triangle mesh with optional per-vertex normals and texture coordinates.
///
/// Invariants (checked by [`IndexedMesh::validate`]): `indices.len()` is a multiple of 3,
/// every index is below `positions.len()`, `normals` and `uvs` have one entry per
/// position when present, every value is finite, and `material_ranges` cover the
/// triangles in order without gaps or overlaps.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IndexedMesh {
    /// Vertex positions, relative to the scene origin when the object's transform is the
    /// identity, otherwise in the object's local frame.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals.
    pub normals: Option<Vec<Vec3>>,
    /// Texture coordinates, v up.
    pub uvs: Option<Vec<Vec2>>,
    /// Three indices per triangle, counter-clockwise seen from the front.
    pub indices: Vec<u32>,
    /// Which material each triangle uses.
    pub material_ranges: Vec<MaterialRange>,
}

/// A broken [`IndexedMesh`] invariant.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum MeshError {
    /// The index buffer does not hold whole triangles.
    #[error("{0} indices do not make whole triangles")]
    PartialTriangle(usize),
    /// An index points past the vertex arrays.
    #[error("triangle {triangle} uses vertex {index}, but there are only {vertex_count} vertices")]
    IndexOutOfRange {
        /// The offending triangle.
        triangle: usize,
        /// The offending index.
        index: u32,
        /// Number of vertices.
        vertex_count: usize,
    },
    /// An attribute array has the wrong length.
    #[error("{attribute} has {len} entries for {vertex_count} vertices")]
    AttributeLength {
        /// `normals` or `uvs`.
        attribute: &'static str,
        /// Its length.
        len: usize,
        /// Number of vertices.
        vertex_count: usize,
    },
    /// A NaN or infinite value.
    #[error("{attribute} of vertex {vertex} is not finite")]
    NotFinite {
        /// `position`, `normal` or `uv`.
        attribute: &'static str,
        /// The vertex.
        vertex: usize,
    },
    /// An object's transform, or its geometry placed by it, is not finite.
    #[error("the object's transform or its transformed bounds are not finite")]
    TransformNotFinite,
    /// Material ranges do not tile the triangles.
    #[error("material ranges do not cover triangles 0..{0} in order")]
    MaterialRanges(usize),
    /// The geometry spans farther than an f32 measures: every coordinate is finite,
    /// but the size of the box around them is not, and every distance taken as a
    /// fraction of it would be 0.
    #[error("spans farther than f32 coordinates measure (its bounding box's size overflows)")]
    SizeNotFinite,
}

impl IndexedMesh {
    /// Number of triangles.
    #[inline]
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Number of vertices.
    #[inline]
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// The three vertex indices of triangle `t`.
    #[inline]
    #[must_use]
    pub fn triangle(&self, t: usize) -> [u32; 3] {
        [
            self.indices[3 * t],
            self.indices[3 * t + 1],
            self.indices[3 * t + 2],
        ]
    }

    /// Iterates the triangles as index triples.
    pub fn triangles(&self) -> impl Iterator<Item = [u32; 3]> + '_ {
        self.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]])
    }

    /// Bounds of the positions in the mesh's own frame.
    #[must_use]
    pub fn aabb(&self) -> Aabb {
        Aabb::from_points(self.positions.iter().copied())
    }

    /// Checks every invariant listed on the type.
    pub fn validate(&self) -> Result<(), MeshError> {
        let vertex_count = self.positions.len();
        if self.indices.len() % 3 != 0 {
            return Err(MeshError::PartialTriangle(self.indices.len()));
        }
        if let Some(i) = self
            .indices
            .iter()
            .position(|&i| i as usize >= vertex_count)
        {
            return Err(MeshError::IndexOutOfRange {
                triangle: i / 3,
                index: self.indices[i],
                vertex_count,
            });
        }
        check_attribute("normals", self.normals.as_ref().map(Vec::len), vertex_count)?;
        check_attribute("uvs", self.uvs.as_ref().map(Vec::len), vertex_count)?;
        first_non_finite("position", self.positions.iter().map(|p| p.is_finite()))?;
        if let Some(normals) = &self.normals {
            first_non_finite("normal", normals.iter().map(|n| n.is_finite()))?;
        }
        if let Some(uvs) = &self.uvs {
            first_non_finite("uv", uvs.iter().map(|uv| uv.is_finite()))?;
        }
        let mut next = 0u32;
        for range in &self.material_ranges {
            if range.first_triangle != next {
                return Err(MeshError::MaterialRanges(self.triangle_count()));
            }
            next += range.triangle_count;
        }
        if next as usize != self.triangle_count() {
            return Err(MeshError::MaterialRanges(self.triangle_count()));
        }
        Ok(())
    }
}

fn check_attribute(
    attribute: &'static str,
    len: Option<usize>,
    vertex_count: usize,
) -> Result<(), MeshError> {
    match len {
        Some(len) if len != vertex_count => Err(MeshError::AttributeLength {
            attribute,
            len,
            vertex_count,
        }),
        _ => Ok(()),
    }
}

fn first_non_finite(
    attribute: &'static str,
    mut finite: impl Iterator<Item = bool>,
) -> Result<(), MeshError> {
    match finite.position(|ok| !ok) {
        Some(vertex) => Err(MeshError::NotFinite { attribute, vertex }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn triangle() -> IndexedMesh {
        IndexedMesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            indices: vec![0, 1, 2],
            material_ranges: vec![MaterialRange {
                material: 0,
                first_triangle: 0,
                triangle_count: 1,
            }],
            ..Default::default()
        }
    }

    #[test]
    fn a_single_triangle_is_valid() {
        assert_eq!(triangle().validate(), Ok(()));
    }

    #[test]
    fn out_of_range_index_is_reported_with_its_triangle() {
        let mut mesh = triangle();
        mesh.indices[2] = 3;
        assert_eq!(
            mesh.validate(),
            Err(MeshError::IndexOutOfRange {
                triangle: 0,
                index: 3,
                vertex_count: 3
            })
        );
    }

    #[test]
    fn nan_position_is_reported() {
        let mut mesh = triangle();
        mesh.positions[1].y = f32::NAN;
        assert_eq!(
            mesh.validate(),
            Err(MeshError::NotFinite {
                attribute: "position",
                vertex: 1
            })
        );
    }

    #[test]
    fn material_ranges_must_cover_every_triangle() {
        let mut mesh = triangle();
        mesh.material_ranges.clear();
        assert_eq!(mesh.validate(), Err(MeshError::MaterialRanges(1)));
    }
}
