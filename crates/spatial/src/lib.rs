//! meshwalk's spatial core: the paper's §3.
//!
//! - [`Octree`] / [`LinearOctree`]: the object octree (§3.1) in its two storages, linked
//!   for updates and linear for culling and download; [`LinearOctree::cull`] gives the
//!   objects a frustum can see.
//! - [`lod`]: the level of detail per visible object by projected screen-space error.
//!
//! ```
//! use meshwalk_geom::{look_at_rh, perspective_rh_gl, Aabb, DepthRange, Frustum, Vec3};
//! use meshwalk_spatial::{LinearOctree, Octree, OctreeOptions};
//!
//! let boxes: Vec<Aabb> = (0..100)
//!     .map(|i| Aabb::new(Vec3::new(i as f32 * 3.0, 0.0, 0.0), Vec3::new(i as f32 * 3.0 + 1.0, 1.0, 1.0)))
//!     .collect();
//! let tree = Octree::build(&boxes, OctreeOptions::default()).unwrap();
//! let linear = LinearOctree::from_octree(&tree);
//! let view_projection = perspective_rh_gl(1.0, 1.0, 0.1, 1000.0)
//!     * look_at_rh(Vec3::new(-10.0, 0.5, 0.5), Vec3::new(0.0, 0.5, 0.5), Vec3::Y);
//! let frustum = Frustum::from_view_projection(view_projection, DepthRange::NegativeOneToOne).unwrap();
//! let mut visible = Vec::new();
//! linear.cull(&frustum, &mut visible);
//! assert_eq!(visible.len(), 100);
//! ```

mod blob;
mod bvh;
pub mod city;
mod collision;
mod collision_blob;
mod cull;
mod grid;
mod linear_octree;
pub mod lod;
mod octree;
mod pick;
mod walk_trace;
mod walker;

pub use blob::BlobError;
pub use collision::{BuildError, CollisionIndex, CollisionOptions, Hit, MeshInput};
pub use linear_octree::{LinearNode, LinearOctree};
pub use octree::{Octree, OctreeError, OctreeOptions, MAX_DEPTH};
pub use walk_trace::{TraceError, WalkTrace};
pub use walker::{Walker, WalkerError, WalkerOptions};
