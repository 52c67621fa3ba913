//! Loaders build scenes in f64 and hand them over here, where the two decisions that
//! need the whole scene are made once: the up-axis conversion and the origin.

use std::collections::BTreeMap;

use meshwalk_geom::{DMat4, DVec3, DVec4, Mat4, Vec2, Vec3};

use crate::{IndexedMesh, Material, MaterialRange, Object, Scene, UpAxis};

/// Coordinates whose magnitude exceeds this many units are recentred: beyond 4096 an
/// f32 resolves less than half a millimetre (its spacing there is 2⁻¹¹), which is
/// where walking through a model starts to jitter.
pub const RECENTRE_THRESHOLD: f64 = 4096.0;

/// How [`SceneBuilder::finish`] chooses the scene origin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Origin {
    /// Zero for models near the origin; the bounding-box centre, rounded to whole
    /// units, for models whose coordinates exceed [`RECENTRE_THRESHOLD`].
    #[default]
    Auto,
    /// This origin, e.g. to give several files one shared frame.
    Fixed(DVec3),
}

/// An object as a loader produces it: positions still in f64 source coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct RawObject {
    /// See [`Object::name`].
    pub name: String,
    /// See [`Object::description`].
    pub description: Option<String>,
    /// See [`Object::properties`].
    pub properties: BTreeMap<String, String>,
    /// Positions in the object's local frame, full precision.
    pub positions: Vec<DVec3>,
    /// See [`IndexedMesh::normals`].
    pub normals: Option<Vec<Vec3>>,
    /// See [`IndexedMesh::uvs`].
    pub uvs: Option<Vec<Vec2>>,
    /// See [`IndexedMesh::indices`].
    pub indices: Vec<u32>,
    /// See [`IndexedMesh::material_ranges`].
    pub material_ranges: Vec<MaterialRange>,
    /// Local frame to source frame.
    pub transform: DMat4,
}

impl RawObject {
    /// An empty object with the given name and an identity transform.
    #[must_use]
    pub fn named(name: impl Into<String>) -> Self {
        RawObject {
            name: name.into(),
            description: None,
            properties: BTreeMap::new(),
            positions: Vec::new(),
            normals: None,
            uvs: None,
            indices: Vec::new(),
            material_ranges: Vec::new(),
            transform: DMat4::IDENTITY,
        }
    }
}

/// Collects a loader's objects and materials, then makes the [`Scene`].
#[derive(Clone, Debug)]
pub struct SceneBuilder {
    /// Objects in source order.
    pub objects: Vec<RawObject>,
    /// Materials in source order.
    pub materials: Vec<Material>,
    /// The source's up axis; Z is converted to Y by `finish`.
    pub source_up: UpAxis,
    /// See [`Scene::meters_per_unit`].
    pub meters_per_unit: f64,
}

impl Default for SceneBuilder {
    fn default() -> Self {
        SceneBuilder {
            objects: Vec::new(),
            materials: Vec::new(),
            source_up: UpAxis::Y,
            meters_per_unit: 1.0,
        }
    }
}

/// (x, y, z) Z-up to (x, z, −y) Y-up: a rotation, so normals and winding survive.
const Z_UP_TO_Y_UP: DMat4 = DMat4::from_cols(
    DVec4::new(1.0, 0.0, 0.0, 0.0),
    DVec4::new(0.0, 0.0, -1.0, 0.0),
    DVec4::new(0.0, 1.0, 0.0, 0.0),
    DVec4::new(0.0, 0.0, 0.0, 1.0),
);

impl SceneBuilder {
    /// Appends a material and returns its index.
    pub fn add_material(&mut self, material: Material) -> u32 {
        self.materials.push(material);
        (self.materials.len() - 1) as u32
    }

    /// Converts to Y-up, picks the origin, and stores positions as f32 relative to it.
    #[must_use]
    pub fn finish(mut self, origin: Origin) -> Scene {
        if self.source_up == UpAxis::Z {
            self.objects.iter_mut().for_each(rotate_z_up_to_y_up);
        }
        let origin = match origin {
            Origin::Fixed(origin) => origin,
            Origin::Auto => automatic_origin(&self.objects),
        };
        Scene {
            objects: self
                .objects
                .into_iter()
                .map(|o| into_object(o, origin))
                .collect(),
            materials: self.materials,
            source_up: self.source_up,
            meters_per_unit: self.meters_per_unit,
            origin,
        }
    }
}

fn rotate_z_up_to_y_up(object: &mut RawObject) {
    if object.transform == DMat4::IDENTITY {
        for p in &mut object.positions {
            *p = Z_UP_TO_Y_UP.transform_point3(*p);
        }
        let rotation = Z_UP_TO_Y_UP.as_mat4();
        for n in object.normals.iter_mut().flatten() {
            *n = rotation.transform_vector3(*n);
        }
    } else {
        object.transform = Z_UP_TO_Y_UP * object.transform;
    }
}

fn automatic_origin(objects: &[RawObject]) -> DVec3 {
    let mut min = DVec3::splat(f64::INFINITY);
    let mut max = DVec3::splat(f64::NEG_INFINITY);
    for object in objects {
        for &p in &object.positions {
            let p = object.transform.transform_point3(p);
            min = min.min(p);
            max = max.max(p);
        }
    }
    if min.x > max.x || min.abs().max(max.abs()).max_element() <= RECENTRE_THRESHOLD {
        return DVec3::ZERO;
    }
    ((min + max) * 0.5).round()
}

fn into_object(raw: RawObject, origin: DVec3) -> Object {
    let (positions, transform) = if raw.transform == DMat4::IDENTITY {
        let positions = raw.positions.iter().map(|&p| (p - origin).as_vec3());
        (positions.collect(), Mat4::IDENTITY)
    } else {
        let mut transform = raw.transform;
        transform.w_axis -= origin.extend(0.0);
        let positions = raw.positions.iter().map(|p| p.as_vec3());
        (positions.collect(), transform.as_mat4())
    };
    Object {
        name: raw.name,
        description: raw.description,
        properties: raw.properties,
        mesh: IndexedMesh {
            positions,
            normals: raw.normals,
            uvs: raw.uvs,
            indices: raw.indices,
            material_ranges: raw.material_ranges,
        },
        transform,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_triangle_at(offset: DVec3) -> SceneBuilder {
        let mut builder = SceneBuilder::default();
        builder.objects.push(RawObject {
            positions: vec![offset, offset + DVec3::X * 0.001, offset + DVec3::Z],
            indices: vec![0, 1, 2],
            ..RawObject::named("t")
        });
        builder
    }

    #[test]
    fn national_grid_coordinates_are_recentred_and_keep_millimetres() {
        let offset = DVec3::new(512_345.678, 40.0, 5_412_345.678);
        let scene = one_triangle_at(offset).finish(Origin::Auto);
        assert_eq!(
            scene.origin,
            (offset + DVec3::new(0.0005, 0.0, 0.5)).round()
        );
        let p = scene.objects[0].mesh.positions[1].as_dvec3() + scene.origin;
        assert!((p - (offset + DVec3::X * 0.001)).length() < 1e-4, "{p}");
    }

    #[test]
    fn small_models_keep_a_zero_origin() {
        let scene = one_triangle_at(DVec3::new(10.0, 0.0, 10.0)).finish(Origin::Auto);
        assert_eq!(scene.origin, DVec3::ZERO);
    }

    #[test]
    fn z_up_becomes_y_up() {
        let mut builder = one_triangle_at(DVec3::ZERO);
        builder.source_up = UpAxis::Z;
        let scene = builder.finish(Origin::Auto);
        // The source's +Z (up) is stored as +Y; its +Y (north) as −Z.
        assert_eq!(scene.objects[0].mesh.positions[2], Vec3::Y);
        assert_eq!(scene.source_up, UpAxis::Z);
    }
}
