use glam::{DVec3, Vec3};

use crate::Aabb;

/// A triangle by its three corners, counter-clockwise seen from the front.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// First corner (V0 in the paper's eq. 7–10).
    pub a: Vec3,
    /// Second corner (V1).
    pub b: Vec3,
    /// Third corner (V2).
    pub c: Vec3,
}

impl Triangle {
    /// The triangle with the given corners.
    #[inline]
    #[must_use]
    pub const fn new(a: Vec3, b: Vec3, c: Vec3) -> Self {
        Triangle { a, b, c }
    }

    /// `(b − a) × (c − a)`: front-facing normal, twice the area long.
    #[inline]
    #[must_use]
    pub fn scaled_normal(&self) -> Vec3 {
        (self.b - self.a).cross(self.c - self.a)
    }

    /// Unit front-facing normal; `None` for a degenerate triangle.
    #[inline]
    #[must_use]
    pub fn normal(&self) -> Option<Vec3> {
        self.scaled_normal().try_normalize()
    }

    /// Area.
    #[inline]
    #[must_use]
    pub fn area(&self) -> f32 {
        0.5 * self.scaled_normal().length()
    }

    /// The smallest box containing the triangle.
    #[inline]
    #[must_use]
    pub fn aabb(&self) -> Aabb {
        Aabb::new(
            self.a.min(self.b).min(self.c),
            self.a.max(self.b).max(self.c),
        )
    }

    /// Centroid.
    #[inline]
    #[must_use]
    pub fn centroid(&self) -> Vec3 {
        (self.a + self.b + self.c) / 3.0
    }

    /// The point of the triangle closest to `p` (Ericson, *Real-Time Collision
    /// Detection* §5.1.5: Voronoi regions of corners, then edges, then the face).
    ///
    /// In f32, which is fast but ill-conditioned on a sliver with a corner near 180°:
    /// its edge tests subtract products of dot products, and for a 50 m × 2 cm sliver
    /// the point it gives for one 15 cm off the sliver can lie 0.31 m from the right one.
    /// Queries in world space that must hold there (a walker's clearance, picking) use
    /// [`Triangle::closest_point_precise`]; the simplifier's measures, on its normalised
    /// coordinates, keep the speed (its outputs on the shared models are the same in f64).
    #[must_use]
    pub fn closest_point(&self, p: Vec3) -> Vec3 {
        let (a, b, c) = (self.a, self.b, self.c);
        let ab = b - a;
        let ac = c - a;
        let ap = p - a;
        let d1 = ab.dot(ap);
        let d2 = ac.dot(ap);
        if d1 <= 0.0 && d2 <= 0.0 {
            return a;
        }
        let bp = p - b;
        let d3 = ab.dot(bp);
        let d4 = ac.dot(bp);
        if d3 >= 0.0 && d4 <= d3 {
            return b;
        }
        let vc = d1 * d4 - d3 * d2;
        if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
            let v = d1 / (d1 - d3);
            return a + ab * v;
        }
        let cp = p - c;
        let d5 = ab.dot(cp);
        let d6 = ac.dot(cp);
        if d6 >= 0.0 && d5 <= d6 {
            return c;
        }
        let vb = d5 * d2 - d1 * d6;
        if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
            let w = d2 / (d2 - d6);
            return a + ac * w;
        }
        let va = d3 * d6 - d5 * d4;
        if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
            let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
            return b + (c - b) * w;
        }
        let sum = va + vb + vc;
        if sum <= 0.0 {
            // Degenerate (zero-area) triangle that no region claimed: fall back to the
            // nearest corner, which is within the triangle's extent of the answer.
            return [a, b, c]
                .into_iter()
                .min_by(|x, y| x.distance_squared(p).total_cmp(&y.distance_squared(p)))
                .unwrap_or(a);
        }
        let denom = 1.0 / sum;
        let v = vb * denom;
        let w = vc * denom;
        a + ab * v + ac * w
    }

    /// [`Triangle::closest_point`] computed in f64 ([`closest_point_on_triangle`]): right
    /// to f32 rounding on slivers too, for about a fifth more time.
    #[must_use]
    pub fn closest_point_precise(&self, p: Vec3) -> Vec3 {
        let [a, b, c] = [self.a, self.b, self.c].map(Vec3::as_dvec3);
        closest_point_on_triangle(a, b, c, p.as_dvec3()).as_vec3()
    }
}

/// The point of triangle `abc` closest to `p`, in f64: [`Triangle::closest_point`]'s
/// regions, for measurements (surface distances between meshes) whose f32 rounding
/// would be of the order of what they measure. A degenerate triangle gives the closest
/// point of its three edges.
#[must_use]
pub fn closest_point_on_triangle(a: DVec3, b: DVec3, c: DVec3, p: DVec3) -> DVec3 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = va + vb + vc;
    if denom.abs() <= f64::MIN_POSITIVE || !denom.is_finite() {
        let on_segment = |a: DVec3, b: DVec3| {
            let ab = b - a;
            let l = ab.length_squared();
            let t = if l > 0.0 {
                ((p - a).dot(ab) / l).clamp(0.0, 1.0)
            } else {
                0.0
            };
            a + ab * t
        };
        return [on_segment(a, b), on_segment(b, c), on_segment(c, a)]
            .into_iter()
            .min_by(|x, y| x.distance_squared(p).total_cmp(&y.distance_squared(p)))
            .unwrap_or(a);
    }
    let v = vb / denom;
    let w = vc / denom;
    a + ab * v + ac * w
}

#[cfg(test)]
mod tests {
    use super::*;

    /// In f64: the closest point in each region of a triangle (inside, beyond an edge,
    /// beyond a corner), the f32 method's answer to the same points, and a degenerate
    /// triangle measured to its edges.
    #[test]
    fn closest_point_on_triangle_in_every_region() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        let cases = [
            (DVec3::new(0.25, 0.25, 2.0), DVec3::new(0.25, 0.25, 0.0)),
            (DVec3::new(0.5, -1.0, 1.0), DVec3::new(0.5, 0.0, 0.0)),
            (DVec3::new(1.0, 1.0, 0.0), DVec3::new(0.5, 0.5, 0.0)),
            (DVec3::new(-1.0, -1.0, 3.0), a),
            (DVec3::new(2.0, -0.5, 0.0), b),
            (DVec3::new(-0.1, 3.0, -1.0), c),
        ];
        let single = Triangle::new(a.as_vec3(), b.as_vec3(), c.as_vec3());
        for (p, expected) in cases {
            let got = closest_point_on_triangle(a, b, c, p);
            assert!(got.distance(expected) < 1e-15, "{p} → {got}");
            assert!(
                single
                    .closest_point(p.as_vec3())
                    .distance(expected.as_vec3())
                    < 1e-6
            );
        }
        // All three corners on a line: the closest point of the segment.
        let flat =
            closest_point_on_triangle(a, DVec3::X * 2.0, DVec3::X, DVec3::new(1.5, 1.0, 0.0));
        assert!(flat.distance(DVec3::new(1.5, 0.0, 0.0)) < 1e-15, "{flat}");
    }

    /// A 50 m × 2 cm sliver whose corner at (0, 0.01, 0) is nearly 180°, and points 15
    /// cm in front of it: the f32 method is off by up to 0.31 m, the precise one by
    /// f32 rounding.
    #[test]
    fn a_sliver_s_closest_point_is_precise_in_f64() {
        let t = Triangle::new(
            Vec3::new(-25.0, -0.01, 0.0),
            Vec3::new(25.0, -0.01, 0.0),
            Vec3::new(0.0, 0.01, 0.0),
        );
        let mut f32_worst = 0.0f32;
        for x in [-20.0f32, -7.0, 3.0, 12.0] {
            let p = Vec3::new(x, -0.009, 0.15);
            let precise = t.closest_point_precise(p);
            assert!(
                precise.distance(Vec3::new(x, -0.009, 0.0)) < 1e-5,
                "{p} → {precise}"
            );
            f32_worst = f32_worst.max(t.closest_point(p).distance(precise));
        }
        assert!(
            f32_worst > 0.1,
            "the f32 method is right here now: {f32_worst}"
        );
    }

    //  c (0,1)
    //  | \
    //  a--b (1,0)      in the z = 0 plane
    fn unit() -> Triangle {
        Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y)
    }

    #[test]
    fn normal_area_and_box() {
        let t = unit();
        assert_eq!(t.normal(), Some(Vec3::Z));
        assert_eq!(t.area(), 0.5);
        assert_eq!(t.aabb(), Aabb::new(Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0)));
        assert!(Triangle::new(Vec3::ZERO, Vec3::X, Vec3::X * 2.0)
            .normal()
            .is_none());
    }

    #[test]
    fn closest_point_in_each_region() {
        let t = unit();
        let face = t.closest_point(Vec3::new(0.2, 0.2, 5.0));
        assert!((face - Vec3::new(0.2, 0.2, 0.0)).length() < 1e-6);
        assert_eq!(t.closest_point(Vec3::new(-1.0, -1.0, 0.0)), Vec3::ZERO);
        assert_eq!(t.closest_point(Vec3::new(3.0, -1.0, 0.0)), Vec3::X);
        assert_eq!(t.closest_point(Vec3::new(-1.0, 3.0, 0.0)), Vec3::Y);
        assert_eq!(
            t.closest_point(Vec3::new(0.5, -2.0, 1.0)),
            Vec3::new(0.5, 0.0, 0.0)
        );
        assert_eq!(
            t.closest_point(Vec3::new(-2.0, 0.5, 1.0)),
            Vec3::new(0.0, 0.5, 0.0)
        );
        let hyp = t.closest_point(Vec3::new(1.0, 1.0, 0.0));
        assert!((hyp - Vec3::new(0.5, 0.5, 0.0)).length() < 1e-6);
    }

    #[test]
    fn closest_point_is_never_farther_than_samples() {
        // Seeded comparison against dense barycentric sampling.
        let mut state = 0x9e37_79b9_u32;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            (state as f32 / u32::MAX as f32) * 4.0 - 2.0
        };
        for _ in 0..200 {
            let t = Triangle::new(
                Vec3::new(next(), next(), next()),
                Vec3::new(next(), next(), next()),
                Vec3::new(next(), next(), next()),
            );
            let p = Vec3::new(next(), next(), next());
            let best = t.closest_point(p).distance(p);
            for i in 0..=20 {
                for j in 0..=(20 - i) {
                    let (u, v) = (i as f32 / 20.0, j as f32 / 20.0);
                    let q = t.a + (t.b - t.a) * u + (t.c - t.a) * v;
                    assert!(best <= q.distance(p) + 1e-4);
                }
            }
        }
    }
}
