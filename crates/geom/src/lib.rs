//! Geometric primitives shared by every meshwalk crate.
//!
//! One primitive per module, one primitive test per module (triangle/box separating
//! axes, segment/triangle Möller–Trumbore, frustum/box); the math itself is glam's.
//!
//! ```
//! use meshwalk_geom::{intersect_segment_triangle, Aabb, Segment, Triangle, Vec3};
//! let mut bounds = Aabb::EMPTY;
//! bounds.grow(Vec3::new(1.0, 2.0, 3.0));
//! bounds.grow(Vec3::new(-1.0, 0.0, 5.0));
//! assert_eq!(bounds.size(), Vec3::new(2.0, 2.0, 2.0));
//!
//! let wall = Triangle::new(Vec3::ZERO, Vec3::new(0.0, 3.0, 0.0), Vec3::new(0.0, 0.0, 3.0));
//! let step = Segment::new(Vec3::new(-0.5, 1.0, 1.0), Vec3::new(0.5, 1.0, 1.0));
//! assert_eq!(intersect_segment_triangle(&step, &wall).unwrap().t, 0.5);
//! ```

mod aabb;
mod frustum;
mod plane;
mod projection;
mod ray;
mod segment;
mod segment_triangle;
mod triangle;
mod triangle_box;

pub use aabb::Aabb;
pub use frustum::{Containment, DepthRange, Frustum, PlaneMask};
pub use glam::{DMat4, DVec3, DVec4, Mat3, Mat4, Vec2, Vec3, Vec4};
pub use plane::Plane;
pub use projection::{look_at_rh, perspective_infinite_rh, perspective_rh, perspective_rh_gl};
pub use ray::Ray;
pub use segment::Segment;
pub use segment_triangle::{
    intersect_ray_triangle, intersect_segment_triangle, moller_trumbore, TriangleHit,
};
pub use triangle::{closest_point_on_triangle, Triangle};
pub use triangle_box::{triangle_aabb_projections_overlap, triangle_intersects_aabb};
