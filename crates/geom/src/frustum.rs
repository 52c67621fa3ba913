use glam::{Mat4, Vec3, Vec4};

use crate::{Aabb, Plane};

/// Where a box lies relative to a frustum (or to the planes a mask leaves active).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Containment {
    /// Entirely on the outer side of at least one plane: certainly invisible.
    Outside,
    /// On the inner side of every plane: everything in it is visible.
    Inside,
    /// Neither of the above (near an edge or corner of the frustum this is conservative:
    /// a box can be reported intersecting although it lies just outside).
    Intersecting,
}

/// Bit `i` set means plane `i` still has to be tested; [`Frustum::ALL_PLANES`] is the
/// mask at the root of a hierarchy.
pub type PlaneMask = u8;

/// Clip-space depth convention of the projection matrix a frustum is extracted from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DepthRange {
    /// OpenGL / WebGL / three.js: near plane at z_ndc = −1 (`perspective_rh_gl`).
    #[default]
    NegativeOneToOne,
    /// Direct3D / Vulkan / wgpu: near plane at z_ndc = 0 (`Mat4::perspective_rh`).
    ZeroToOne,
}

/// The six planes of a view frustum, normals pointing inwards, in the order
/// left, right, bottom, top, near, far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frustum {
    /// Left, right, bottom, top, near, far.
    pub planes: [Plane; 6],
}

impl Frustum {
    /// The mask with all six planes active.
    pub const ALL_PLANES: PlaneMask = 0b11_1111;

    /// A plane that every point is inside: stands in for a plane that the projection
    /// does not have (the far plane of an infinite projection).
    const EVERYWHERE: Plane = Plane {
        normal: Vec3::ZERO,
        d: f32::MAX,
    };

    /// The frustum of a view-projection matrix (Gribb–Hartmann plane extraction);
    /// `None` when the matrix is not finite. A plane that degenerates (the far plane
    /// of an infinite projection) accepts everything.
    #[must_use]
    pub fn from_view_projection(view_projection: Mat4, depth: DepthRange) -> Option<Self> {
        if !view_projection.is_finite() {
            return None;
        }
        let r0 = view_projection.row(0);
        let r1 = view_projection.row(1);
        let r2 = view_projection.row(2);
        let r3 = view_projection.row(3);
        let near = match depth {
            DepthRange::NegativeOneToOne => r3 + r2,
            DepthRange::ZeroToOne => r2,
        };
        let coefficients: [Vec4; 6] = [r3 + r0, r3 - r0, r3 + r1, r3 - r1, near, r3 - r2];
        let planes = coefficients.map(|c| Plane::from_coefficients(c).unwrap_or(Self::EVERYWHERE));
        Some(Frustum { planes })
    }

    /// True when `p` is inside or on every plane.
    #[inline]
    #[must_use]
    pub fn contains_point(&self, p: Vec3) -> bool {
        self.planes
            .iter()
            .all(|plane| plane.signed_distance(p) >= 0.0)
    }

    /// Where `aabb` lies against all six planes.
    #[inline]
    #[must_use]
    pub fn classify_aabb(&self, aabb: &Aabb) -> Containment {
        self.classify_aabb_masked(aabb, Self::ALL_PLANES).0
    }

    /// Where `aabb` lies against the planes in `mask`, and the mask of the planes the box
    /// still straddles: the children of a box need test only those, since a box inside
    /// a plane has everything it contains inside that plane too.
    #[inline]
    #[must_use]
    pub fn classify_aabb_masked(&self, aabb: &Aabb, mask: PlaneMask) -> (Containment, PlaneMask) {
        let center = aabb.center();
        let half = (aabb.max - aabb.min) * 0.5;
        let mut remaining = mask;
        for (i, plane) in self.planes.iter().enumerate() {
            let bit = 1 << i;
            if mask & bit == 0 {
                continue;
            }
            let distance = plane.signed_distance(center);
            let radius = plane.normal.abs().dot(half);
            if distance + radius < 0.0 {
                return (Containment::Outside, 0);
            }
            if distance - radius >= 0.0 {
                remaining &= !bit;
            }
        }
        let containment = if remaining == 0 {
            Containment::Inside
        } else {
            Containment::Intersecting
        };
        (containment, remaining)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{look_at_rh, perspective_infinite_rh, perspective_rh, perspective_rh_gl};

    fn camera() -> Frustum {
        // Eye at the origin looking down −z, 90° vertical fov, square, near 1, far 100.
        let projection = perspective_rh_gl(std::f32::consts::FRAC_PI_2, 1.0, 1.0, 100.0);
        let view = look_at_rh(Vec3::ZERO, Vec3::NEG_Z, Vec3::Y);
        Frustum::from_view_projection(projection * view, DepthRange::NegativeOneToOne).unwrap()
    }

    #[test]
    fn planes_are_unit_and_face_inwards() {
        let f = camera();
        for plane in &f.planes {
            assert!((plane.normal.length() - 1.0).abs() < 1e-5);
        }
        assert!(f.contains_point(Vec3::new(0.0, 0.0, -10.0)));
        assert!(!f.contains_point(Vec3::new(0.0, 0.0, 10.0)));
        assert!(
            !f.contains_point(Vec3::new(0.0, 0.0, -0.5)),
            "before the near plane"
        );
        assert!(
            !f.contains_point(Vec3::new(0.0, 0.0, -101.0)),
            "beyond the far plane"
        );
        assert!(f.contains_point(Vec3::new(9.0, 0.0, -10.0)));
        assert!(!f.contains_point(Vec3::new(11.0, 0.0, -10.0)));
        assert!((f.planes[4].signed_distance(Vec3::new(0.0, 0.0, -3.0)) - 2.0).abs() < 1e-5);
    }

    #[test]
    fn zero_to_one_depth_has_the_same_near_plane() {
        let projection = perspective_rh(std::f32::consts::FRAC_PI_2, 1.0, 1.0, 100.0);
        let f = Frustum::from_view_projection(projection, DepthRange::ZeroToOne).unwrap();
        assert!((f.planes[4].signed_distance(Vec3::new(0.0, 0.0, -3.0)) - 2.0).abs() < 1e-5);
        assert!((f.planes[5].signed_distance(Vec3::new(0.0, 0.0, -90.0)) - 10.0).abs() < 1e-3);
    }

    #[test]
    fn boxes_are_classified() {
        let f = camera();
        let inside = Aabb::new(Vec3::new(-1.0, -1.0, -11.0), Vec3::new(1.0, 1.0, -9.0));
        let outside = Aabb::new(Vec3::new(-1.0, -1.0, 9.0), Vec3::new(1.0, 1.0, 11.0));
        let straddling = Aabb::new(Vec3::new(-1.0, -1.0, -2.0), Vec3::new(1.0, 1.0, 2.0));
        assert_eq!(f.classify_aabb(&inside), Containment::Inside);
        assert_eq!(f.classify_aabb(&outside), Containment::Outside);
        assert_eq!(f.classify_aabb(&straddling), Containment::Intersecting);
        let near_only = Aabb::new(Vec3::new(-0.2, -0.2, -1.5), Vec3::new(0.2, 0.2, -0.5));
        let (c, mask) = f.classify_aabb_masked(&near_only, Frustum::ALL_PLANES);
        assert_eq!(c, Containment::Intersecting);
        assert_eq!(mask, 1 << 4, "only the near plane is straddled");
    }

    #[test]
    fn infinite_far_plane_accepts_everything_far_away() {
        let projection = perspective_infinite_rh(1.0, 1.0, 0.1);
        let f = Frustum::from_view_projection(projection, DepthRange::ZeroToOne).unwrap();
        assert!(f.contains_point(Vec3::new(0.0, 0.0, -1.0e6)));
    }

    #[test]
    fn non_finite_matrix_is_refused() {
        let mut m = Mat4::IDENTITY;
        m.x_axis.x = f32::NAN;
        assert!(Frustum::from_view_projection(m, DepthRange::ZeroToOne).is_none());
    }
}
