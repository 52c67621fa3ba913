use glam::{Vec3, Vec4};

/// An oriented plane `normal · p + d = 0`, `normal` of unit length; points with a
/// positive signed distance are on the side the normal points to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Unit normal.
    pub normal: Vec3,
    /// Offset: the signed distance of the origin is `d`.
    pub d: f32,
}

impl Plane {
    /// The plane through `point` with the given unit `normal` (not re-normalised).
    #[inline]
    #[must_use]
    pub fn from_point_normal(point: Vec3, normal: Vec3) -> Self {
        Plane {
            normal,
            d: -normal.dot(point),
        }
    }

    /// The plane `x·a + y·b + z·c + w = 0` from its coefficients `(a, b, c, w)`,
    /// normalised; `None` when `(a, b, c)` is zero or not finite.
    #[must_use]
    pub fn from_coefficients(coefficients: Vec4) -> Option<Self> {
        let length = coefficients.truncate().length();
        if !(length.is_finite() && length > 0.0 && coefficients.w.is_finite()) {
            return None;
        }
        let c = coefficients / length;
        Some(Plane {
            normal: c.truncate(),
            d: c.w,
        })
    }

    /// Signed distance of `p`: positive on the normal's side.
    #[inline]
    #[must_use]
    pub fn signed_distance(&self, p: Vec3) -> f32 {
        self.normal.dot(p) + self.d
    }

    /// The same plane facing the other way.
    #[inline]
    #[must_use]
    pub fn flipped(&self) -> Self {
        Plane {
            normal: -self.normal,
            d: -self.d,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_are_normalised() {
        let p = Plane::from_coefficients(Vec4::new(0.0, 2.0, 0.0, -4.0)).unwrap();
        assert_eq!(p.normal, Vec3::Y);
        assert_eq!(p.d, -2.0);
        assert_eq!(p.signed_distance(Vec3::new(5.0, 3.0, 1.0)), 1.0);
        assert_eq!(p.flipped().signed_distance(Vec3::new(5.0, 3.0, 1.0)), -1.0);
    }

    #[test]
    fn degenerate_coefficients_are_refused() {
        assert!(Plane::from_coefficients(Vec4::new(0.0, 0.0, 0.0, 1.0)).is_none());
        assert!(Plane::from_coefficients(Vec4::new(f32::NAN, 0.0, 1.0, 1.0)).is_none());
    }

    #[test]
    fn point_normal_contains_point() {
        let p = Plane::from_point_normal(Vec3::new(1.0, 2.0, 3.0), Vec3::X);
        assert_eq!(p.signed_distance(Vec3::new(1.0, -7.0, 9.0)), 0.0);
    }
}
