use std::collections::BTreeMap;

use meshwalk_geom::{Aabb, DVec3, Mat4, Vec3};

use crate::{IndexedMesh, Material, MeshError};

/// Which axis the source file considers up. Scenes are always stored Y-up; this
/// records what the loader converted from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum UpAxis {
    /// glTF's convention, and meshwalk's.
    #[default]
    Y,
    /// Common for OBJ, 3DS and CAD / GIS exports: (x, y, z) is stored as (x, z, −y).
    Z,
}

/// One named thing in a scene: a building, a wall, a tree.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Object {
    /// The name the source gave it; what a long-press shows.
    pub name: String,
    /// Free text shown under the name.
    pub description: Option<String>,
    /// Any further key/value metadata the source carried.
    pub properties: BTreeMap<String, String>,
    /// The geometry, in the object's local frame.
    pub mesh: IndexedMesh,
    /// Local frame to scene frame (relative to [`Scene::origin`]).
    pub transform: Mat4,
}

impl Object {
    /// Vertex positions in the scene frame.
    pub fn world_positions(&self) -> impl Iterator<Item = Vec3> + '_ {
        self.mesh
            .positions
            .iter()
            .map(|&p| self.transform.transform_point3(p))
    }

    /// Bounds in the scene frame.
    #[must_use]
    pub fn world_aabb(&self) -> Aabb {
        Aabb::from_points(self.world_positions())
    }
}

/// A loaded model: objects, the materials they use, and the frame they live in.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The objects, in source order.
    pub objects: Vec<Object>,
    /// Materials referenced by the meshes' material ranges.
    pub materials: Vec<Material>,
    /// The up axis of the source, before conversion to Y-up.
    pub source_up: UpAxis,
    /// Length of one model unit in metres (1 for metres, 0.01 for centimetres).
    pub meters_per_unit: f64,
    /// Where stored coordinates are relative to, in the source's own coordinates
    /// (after up-axis conversion); non-zero for georeferenced models.
    pub origin: DVec3,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            objects: Vec::new(),
            materials: Vec::new(),
            source_up: UpAxis::Y,
            meters_per_unit: 1.0,
            origin: DVec3::ZERO,
        }
    }
}

impl Scene {
    /// Triangles over all objects.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.triangle_count()).sum()
    }

    /// Vertices over all objects.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.vertex_count()).sum()
    }

    /// Bounds of every object in the scene frame (relative to the origin).
    #[must_use]
    pub fn aabb(&self) -> Aabb {
        self.objects
            .iter()
            .fold(Aabb::EMPTY, |b, o| b.union(&o.world_aabb()))
    }

    /// Every object's triangles in one mesh, positions in the scene frame, without
    /// attributes or materials: the surface as a whole, e.g. to measure how far a
    /// simplified scene lies from its original.
    #[must_use]
    pub fn merged_surface(&self) -> IndexedMesh {
        let mut merged = IndexedMesh::default();
        for object in &self.objects {
            let first = merged.positions.len() as u32;
            merged.positions.extend(object.world_positions());
            merged
                .indices
                .extend(object.mesh.indices.iter().map(|&i| first + i));
        }
        merged
    }

    /// Checks every mesh's invariants and that material ranges name existing
    /// materials; the error names the first offending object.
    pub fn validate(&self) -> Result<(), (usize, MeshError)> {
        for (i, object) in self.objects.iter().enumerate() {
            object.mesh.validate().map_err(|e| (i, e))?;
            let bounds = object.world_aabb();
            let bounds_finite =
                bounds.is_empty() || (bounds.min.is_finite() && bounds.max.is_finite());
            if !(object.transform.is_finite() && bounds_finite) {
                return Err((i, MeshError::TransformNotFinite));
            }
            if !bounds.is_empty() && !bounds.size().is_finite() {
                return Err((i, MeshError::SizeNotFinite));
            }
            let material_count = self.materials.len();
            if object
                .mesh
                .material_ranges
                .iter()
                .any(|r| r.material as usize >= material_count)
            {
                return Err((i, MeshError::MaterialRanges(object.mesh.triangle_count())));
            }
        }
        // Objects each of a measurable size may still lie too far apart to measure.
        let bounds = self.aabb();
        if !bounds.is_empty() && !bounds.size().is_finite() {
            return Err((self.objects.len() - 1, MeshError::SizeNotFinite));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Coordinates each finite can span more than an f32 holds: the box's size is
    /// infinite and every distance taken as a fraction of it 0 (`simplify` reported an
    /// error of 0 on such a model). One object, or two far apart, is refused.
    #[test]
    fn a_scene_whose_size_overflows_is_refused() {
        let object = |xs: [f32; 2]| Object {
            mesh: IndexedMesh {
                positions: vec![
                    Vec3::new(xs[0], 0.0, 0.0),
                    Vec3::new(xs[1], 1.0, 0.0),
                    Vec3::Z,
                ],
                indices: vec![0, 1, 2],
                material_ranges: vec![crate::MaterialRange {
                    material: 0,
                    first_triangle: 0,
                    triangle_count: 1,
                }],
                ..IndexedMesh::default()
            },
            ..Object::default()
        };
        let scene = |objects| Scene {
            objects,
            materials: vec![Material::named("m")],
            ..Scene::default()
        };
        let wide = scene(vec![object([-3e38, 3e38])]);
        assert_eq!(wide.validate(), Err((0, MeshError::SizeNotFinite)));
        let apart = scene(vec![object([-3e38, -3e38]), object([3e38, 3e38])]);
        assert_eq!(apart.validate(), Err((1, MeshError::SizeNotFinite)));
        let large = scene(vec![object([-1e30, -1e30]), object([1e30, 1e30])]);
        assert_eq!(large.validate(), Ok(()));
    }

    #[test]
    fn the_merged_surface_places_every_object() {
        let triangle = IndexedMesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            indices: vec![0, 1, 2],
            ..IndexedMesh::default()
        };
        let object = |x: f32| Object {
            mesh: triangle.clone(),
            transform: Mat4::from_translation(Vec3::new(x, 0.0, 0.0)),
            ..Object::default()
        };
        let scene = Scene {
            objects: vec![object(0.0), object(10.0)],
            ..Scene::default()
        };
        let merged = scene.merged_surface();
        assert_eq!(merged.indices, [0, 1, 2, 3, 4, 5]);
        assert_eq!(merged.positions[4], Vec3::new(11.0, 0.0, 0.0));
    }

    #[test]
    fn an_object_without_geometry_is_valid_but_an_infinite_transform_is_not() {
        let mut scene = Scene {
            objects: vec![Object::default()],
            ..Scene::default()
        };
        scene.objects[0].transform = Mat4::IDENTITY;
        assert_eq!(scene.validate(), Ok(()));
        scene.objects[0].transform.w_axis.x = f32::INFINITY;
        assert_eq!(scene.validate(), Err((0, MeshError::TransformNotFinite)));
    }
}
