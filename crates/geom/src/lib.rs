//! Geometric primitives shared by every meshwalk crate.
//!
//! One primitive per module; the math itself is glam's.
//!
//! ```
//! use meshwalk_geom::{Aabb, Vec3};
//! let mut bounds = Aabb::EMPTY;
//! bounds.grow(Vec3::new(1.0, 2.0, 3.0));
//! bounds.grow(Vec3::new(-1.0, 0.0, 5.0));
//! assert_eq!(bounds.size(), Vec3::new(2.0, 2.0, 2.0));
//! ```

mod aabb;

pub use aabb::Aabb;
pub use glam::{DMat4, DVec3, DVec4, Mat3, Mat4, Vec2, Vec3, Vec4};
