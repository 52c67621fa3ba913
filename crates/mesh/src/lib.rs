//! meshwalk's scene model: what every loader produces and every later stage consumes.
//!
//! A [`Scene`] is a list of named [`Object`]s (a building, a door, a tree), each with an
//! [`IndexedMesh`] of triangles, a transform, and the metadata that a long-press shows.
//! Materials live on the scene and are referenced by the meshes' [`MaterialRange`]s.
//!
//! Conventions, fixed here so no stage has to guess:
//! - Y is up and lengths are in the source's units times [`Scene::meters_per_unit`];
//!   loaders convert Z-up sources when asked ([`UpAxis`]).
//! - Stored positions are f32 *relative to* [`Scene::origin`] (f64), so georeferenced
//!   models in national-grid metres keep millimetres instead of centimetres.
//! - Texture coordinates use OpenGL's convention: v grows upwards (OBJ, 3DS, PLY);
//!   glTF's flipped v is converted at its loader and writer.
//!
//! ```
//! use meshwalk_mesh::{IndexedMesh, MaterialRange, Origin, RawObject, SceneBuilder};
//! use meshwalk_geom::DVec3;
//!
//! let mut builder = SceneBuilder::default();
//! let material = builder.add_material(meshwalk_mesh::Material::named("stone"));
//! builder.objects.push(RawObject {
//!     positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
//!     indices: vec![0, 1, 2],
//!     material_ranges: vec![MaterialRange { material, first_triangle: 0, triangle_count: 1 }],
//!     ..RawObject::named("Library")
//! });
//! let scene = builder.finish(Origin::Auto);
//! assert_eq!(scene.objects[0].name, "Library");
//! assert_eq!(scene.triangle_count(), 1);
//! ```

mod builder;
mod material;
mod mesh;
mod normals;
mod scene;
mod topology;

pub use builder::{Origin, RawObject, SceneBuilder, RECENTRE_THRESHOLD};
pub use material::{Material, Texture, TextureSource};
pub use mesh::{IndexedMesh, MaterialRange, MeshError};
pub use normals::vertex_normals;
pub use scene::{Object, Scene, UpAxis};
pub use topology::{topology_stats, TopologyStats};
