//! Triangle / axis-aligned box overlap.
//!
//! The paper (§3.2) stores a triangle in a cell when the projections of the two overlap
//! on the three coordinate axes — that is the boxes overlapping, a conservative test that
//! also accepts triangles passing near a cell's corner. The exact test adds the other
//! separating axes of Akenine-Möller ("Fast 3D triangle-box overlap testing", 2001):
//! the triangle's normal and the nine cross products of its edges with the box axes.
//! Touching counts as overlap, so a triangle on a cell face is kept by both cells.

use glam::Vec3;

use crate::{Aabb, Triangle};

/// The paper's three-axis test: the triangle's and the box's projections overlap on x,
/// y and z. Cheap, conservative; the first stage of [`triangle_intersects_aabb`].
#[inline]
#[must_use]
pub fn triangle_aabb_projections_overlap(triangle: &Triangle, aabb: &Aabb) -> bool {
    let t = triangle.aabb();
    t.min.cmple(aabb.max).all() && t.max.cmpge(aabb.min).all()
}

/// Exact separating-axis test: true when the closed triangle and the closed box share a
/// point (up to float rounding, which errs towards overlap).
#[must_use]
pub fn triangle_intersects_aabb(triangle: &Triangle, aabb: &Aabb) -> bool {
    if !triangle_aabb_projections_overlap(triangle, aabb) {
        return false;
    }
    let center = aabb.center();
    let half = (aabb.max - aabb.min) * 0.5;
    let v0 = triangle.a - center;
    let v1 = triangle.b - center;
    let v2 = triangle.c - center;
    let edges = [v1 - v0, v2 - v1, v0 - v2];
    let separated = |axis: Vec3| {
        let p0 = v0.dot(axis);
        let p1 = v1.dot(axis);
        let p2 = v2.dot(axis);
        let r = half.dot(axis.abs());
        // A relative slack keeps rounding from separating a triangle that touches.
        let slack = 1e-6 * (r + p0.abs().max(p1.abs()).max(p2.abs()));
        p0.min(p1).min(p2) > r + slack || p0.max(p1).max(p2) < -r - slack
    };
    for edge in edges {
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            if separated(axis.cross(edge)) {
                return false;
            }
        }
    }
    !separated(edges[0].cross(edges[1]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> Aabb {
        Aabb::new(Vec3::ZERO, Vec3::ONE)
    }

    #[test]
    fn triangle_inside_touching_and_outside() {
        let b = unit_box();
        let inside = Triangle::new(Vec3::splat(0.2), Vec3::splat(0.5), Vec3::new(0.8, 0.2, 0.5));
        assert!(triangle_intersects_aabb(&inside, &b));
        let on_face = Triangle::new(
            Vec3::new(1.0, 0.2, 0.2),
            Vec3::new(1.0, 0.8, 0.2),
            Vec3::new(1.0, 0.5, 0.8),
        );
        assert!(
            triangle_intersects_aabb(&on_face, &b),
            "touching a face counts"
        );
        let away = Triangle::new(Vec3::splat(2.0), Vec3::splat(3.0), Vec3::new(2.0, 3.0, 2.0));
        assert!(!triangle_intersects_aabb(&away, &b));
    }

    #[test]
    fn corner_passing_triangle_is_rejected_only_by_the_exact_test() {
        // A large triangle cutting past the (1,1,1) corner: x + y + z = 3.3, its box
        // overlaps the unit box but the plane does not reach the corner (sum 3).
        let t = Triangle::new(
            Vec3::new(3.3, 0.0, 0.0),
            Vec3::new(0.0, 3.3, 0.0),
            Vec3::new(0.0, 0.0, 3.3),
        );
        let b = unit_box();
        assert!(triangle_aabb_projections_overlap(&t, &b));
        assert!(!triangle_intersects_aabb(&t, &b));
        let closer = Triangle::new(
            Vec3::new(2.9, 0.0, 0.0),
            Vec3::new(0.0, 2.9, 0.0),
            Vec3::new(0.0, 0.0, 2.9),
        );
        assert!(triangle_intersects_aabb(&closer, &b));
    }

    #[test]
    fn edge_axis_separates_a_triangle_beside_a_corner() {
        // In the plane z = 0.5 (which cuts the box), seen from above:
        //
        //   y
        //   2.1 *---*      the triangle is x + y ≥ 2.1; the box's corner (1, 1)
        //   1 +-+ \  |      has x + y = 2, so only the axis edge × z separates them.
        //     | |  \ |
        //   0 +-+---*
        //     0 1   2.1 x
        let t = Triangle::new(
            Vec3::new(2.1, 0.0, 0.5),
            Vec3::new(2.1, 2.1, 0.5),
            Vec3::new(0.0, 2.1, 0.5),
        );
        let b = unit_box();
        assert!(triangle_aabb_projections_overlap(&t, &b));
        assert!(!triangle_intersects_aabb(&t, &b));
    }

    #[test]
    fn matches_dense_sampling_on_random_cases() {
        // Seeded: whenever a sample point of the triangle lies in the box, the exact
        // test must say overlap (it may also say overlap for cases sampling misses).
        let mut state = 0x1234_5678_u32;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            (state as f32 / u32::MAX as f32) * 3.0 - 1.0
        };
        let b = unit_box();
        let mut overlaps = 0;
        for _ in 0..2000 {
            let t = Triangle::new(
                Vec3::new(next(), next(), next()),
                Vec3::new(next(), next(), next()),
                Vec3::new(next(), next(), next()),
            );
            let exact = triangle_intersects_aabb(&t, &b);
            let mut sampled = false;
            for i in 0..=16 {
                for j in 0..=(16 - i) {
                    let q = t.a + (t.b - t.a) * (i as f32 / 16.0) + (t.c - t.a) * (j as f32 / 16.0);
                    sampled |= b.contains_point(q);
                }
            }
            if sampled {
                assert!(exact, "{t:?}");
                overlaps += 1;
            }
            if exact {
                // Overlap claimed: the box grown by a sample spacing must contain a sample.
                let grown = Aabb::new(b.min - Vec3::splat(0.5), b.max + Vec3::splat(0.5));
                let mut near = false;
                for i in 0..=16 {
                    for j in 0..=(16 - i) {
                        let q =
                            t.a + (t.b - t.a) * (i as f32 / 16.0) + (t.c - t.a) * (j as f32 / 16.0);
                        near |= grown.contains_point(q);
                    }
                }
                assert!(near, "{t:?}");
            }
        }
        assert!(overlaps > 100);
    }
}
