//! Segment and ray against a triangle: Möller–Trumbore, as the paper's eq. 7–10.
//!
//! With T = O − V0, E1 = V1 − V0, E2 = V2 − V0, P = D × E2, Q = T × E1 and
//! det = P · E1, the hit is at t = (Q · E2) / det with barycentrics u = (T · P) / det,
//! v = (D · Q) / det. The tests run on the undivided numerators, in the paper's order,
//! so a rejected triangle costs no division: det = 0 (parallel), u ∉ [0, det],
//! v < 0 or u + v > det, t outside the segment, and last |det| small relative to the
//! lengths involved (nearly parallel: t would be rounding noise) — evaluated together,
//! without early exits (see [`moller_trumbore`]). Both faces are hit (walls are walls
//! from either side).

use glam::Vec3;

use crate::{Ray, Segment, Triangle};

/// Barycentric slack, relative to det: a segment through the shared edge of two
/// triangles must hit one of them despite rounding (three.js #21755 lost hits on
/// axis-aligned walls this way), so the test errs towards a hit by this fraction.
const EDGE_SLACK: f32 = 1e-6;

/// |det| at or below this fraction of |D|·|E1|·|E2| counts as parallel: the sine of
/// the angle between the direction and the plane is below ~1e-7, where t would be noise.
const PARALLEL_SINE_SQ: f32 = 1e-14;

/// Where a segment or ray meets a triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    /// For a segment, the parameter in `[0, 1]`; for a ray, the distance.
    pub t: f32,
    /// Barycentric weight of `b`.
    pub u: f32,
    /// Barycentric weight of `c`.
    pub v: f32,
}

/// Möller–Trumbore for the points `origin + direction · t`, `t ∈ [0, t_max]`.
///
/// Two branches instead of the classic form's five early exits: first whether the
/// segment reaches the triangle's plane within `[0, t_max]` (the usual rejection in a
/// collision cell, and a well-predicted one), then the barycentric tests together —
/// which of them rejects varies from triangle to triangle, and the mispredicted
/// branches cost more than the products they would save. The accepted set is exactly
/// the early-exit form's (the tests are a conjunction; only their order changed).
#[inline(always)]
#[must_use]
pub fn moller_trumbore(
    origin: Vec3,
    direction: Vec3,
    triangle: &Triangle,
    t_max: f32,
) -> Option<TriangleHit> {
    let e1 = triangle.b - triangle.a;
    let e2 = triangle.c - triangle.a;
    let p = direction.cross(e2);
    let det = p.dot(e1);
    // Flip so that det > 0; u, v and t keep their signs relative to det. (a − o is
    // exactly −(o − a), so this is the same as subtracting the other way round.)
    let sign = 1.0f32.copysign(det);
    let det_abs = det.abs();
    let t_vec = (origin - triangle.a) * sign;
    let q = t_vec.cross(e1);
    let t = e2.dot(q);
    // The plane test first, as a branch: most triangles a segment is tested against lie
    // in planes it does not reach (a wall it walks beside, the floor under a level
    // step), so this branch is well predicted and skips the rest.
    if !((det_abs > 0.0) & (t >= 0.0) & (t <= t_max * det_abs)) {
        return None;
    }
    let slack = EDGE_SLACK * det_abs;
    let u = t_vec.dot(p);
    let v = direction.dot(q);
    let inside =
        (u >= -slack) & (u <= det_abs + slack) & (v >= -slack) & (u + v <= det_abs + slack);
    if !inside {
        return None;
    }
    // The relative half of the |det| ≈ 0 test, last because it costs three more
    // products and the barycentric tests above already reject nearly every parallel
    // case (their interval [0, det] is tiny).
    let scale = direction.length_squared() * e1.length_squared() * e2.length_squared();
    if det_abs * det_abs <= PARALLEL_SINE_SQ * scale {
        return None;
    }
    let inv = 1.0 / det_abs;
    Some(TriangleHit {
        t: t * inv,
        u: u * inv,
        v: v * inv,
    })
}

/// The first point of `segment` on `triangle`; `t` in `[0, 1]` along the segment.
#[inline]
#[must_use]
pub fn intersect_segment_triangle(segment: &Segment, triangle: &Triangle) -> Option<TriangleHit> {
    moller_trumbore(segment.start, segment.delta(), triangle, 1.0)
}

/// Where `ray` meets `triangle` within `max_distance`; `t` is the distance.
#[inline]
#[must_use]
pub fn intersect_ray_triangle(
    ray: &Ray,
    triangle: &Triangle,
    max_distance: f32,
) -> Option<TriangleHit> {
    moller_trumbore(ray.origin, ray.direction, triangle, max_distance)
}

#[cfg(test)]
mod tests {
    use super::*;

    //  c (0,1)
    //  | \
    //  a--b (1,0)      in the z = 0 plane
    fn unit() -> Triangle {
        Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y)
    }

    #[test]
    fn segment_through_the_face_hits_at_the_crossing() {
        let s = Segment::new(Vec3::new(0.25, 0.25, 1.0), Vec3::new(0.25, 0.25, -3.0));
        let hit = intersect_segment_triangle(&s, &unit()).unwrap();
        assert_eq!(hit.t, 0.25);
        assert_eq!((hit.u, hit.v), (0.25, 0.25));
        let back = Segment::new(s.end, s.start);
        assert_eq!(
            intersect_segment_triangle(&back, &unit()).unwrap().t,
            0.75,
            "back face"
        );
    }

    #[test]
    fn each_early_rejection() {
        let t = unit();
        let parallel = Segment::new(Vec3::new(0.2, 0.2, 0.0), Vec3::new(0.4, 0.2, 0.0));
        assert!(
            intersect_segment_triangle(&parallel, &t).is_none(),
            "|det| ≈ 0"
        );
        let u_low = Segment::new(Vec3::new(-0.1, 0.2, 1.0), Vec3::new(-0.1, 0.2, -1.0));
        assert!(intersect_segment_triangle(&u_low, &t).is_none(), "u < 0");
        let u_high = Segment::new(Vec3::new(1.1, 0.0, 1.0), Vec3::new(1.1, 0.0, -1.0));
        assert!(intersect_segment_triangle(&u_high, &t).is_none(), "u > det");
        let v_low = Segment::new(Vec3::new(0.5, -0.1, 1.0), Vec3::new(0.5, -0.1, -1.0));
        assert!(intersect_segment_triangle(&v_low, &t).is_none(), "v < 0");
        let beyond = Segment::new(Vec3::new(0.6, 0.6, 1.0), Vec3::new(0.6, 0.6, -1.0));
        assert!(
            intersect_segment_triangle(&beyond, &t).is_none(),
            "u + v > det"
        );
        let short = Segment::new(Vec3::new(0.2, 0.2, 2.0), Vec3::new(0.2, 0.2, 1.0));
        assert!(intersect_segment_triangle(&short, &t).is_none(), "t > 1");
        let behind = Segment::new(Vec3::new(0.2, 0.2, -1.0), Vec3::new(0.2, 0.2, -2.0));
        assert!(intersect_segment_triangle(&behind, &t).is_none(), "t < 0");
    }

    #[test]
    fn segment_ending_on_the_face_hits() {
        let s = Segment::new(Vec3::new(0.2, 0.2, 1.0), Vec3::new(0.2, 0.2, 0.0));
        assert_eq!(intersect_segment_triangle(&s, &unit()).unwrap().t, 1.0);
    }

    #[test]
    fn shared_edge_of_an_axis_aligned_wall_is_hit() {
        // Regression for three.js #21755: a wall quad x = 5 split along its diagonal;
        // rays aimed exactly at the diagonal must hit one of the halves.
        let a = Vec3::new(5.0, 0.0, 0.0);
        let b = Vec3::new(5.0, 0.0, 3.0);
        let c = Vec3::new(5.0, 3.0, 3.0);
        let d = Vec3::new(5.0, 3.0, 0.0);
        let halves = [Triangle::new(a, b, c), Triangle::new(a, c, d)];
        for i in 0..=100 {
            let s = i as f32 / 100.0 * 3.0;
            let target = Vec3::new(5.0, s, s);
            let origin = Vec3::new(0.1, 1.7, 1.3);
            let ray = Ray::new(origin, target - origin).unwrap();
            assert!(
                halves
                    .iter()
                    .any(|h| intersect_ray_triangle(&ray, h, 100.0).is_some()),
                "missed the diagonal at {s}"
            );
        }
    }

    #[test]
    fn ray_distance_is_metric() {
        let ray = Ray::new(Vec3::new(0.25, 0.25, 4.0), Vec3::new(0.0, 0.0, -2.0)).unwrap();
        assert_eq!(intersect_ray_triangle(&ray, &unit(), 10.0).unwrap().t, 4.0);
        assert!(intersect_ray_triangle(&ray, &unit(), 3.9).is_none());
    }
}
