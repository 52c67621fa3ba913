//! Finger-tolerant picking: when the exact ray under a fingertip hits nothing, the
//! object nearest to the ray within a cone (a fingertip covers many pixels).

use meshwalk_geom::{Ray, Vec3};

use crate::bvh::MAX_BVH_DEPTH;
use crate::{CollisionIndex, Hit};

impl CollisionIndex {
    /// [`pick`](CollisionIndex::pick) when the ray hits something within
    /// `max_distance`; otherwise the triangle closest in angle to the ray among those
    /// within `angular_radius_rad` of it (ties to the nearer), with `point` the
    /// triangle's point closest to the ray. The cone does not look for occluders: it
    /// names what the finger was nearest to, not what is visible there.
    #[must_use]
    pub fn pick_near(&self, ray: &Ray, angular_radius_rad: f32, max_distance: f32) -> Option<Hit> {
        if let Some(hit) = self.pick(ray, max_distance) {
            return Some(hit);
        }
        if self.tris.is_empty() || angular_radius_rad.is_nan() || angular_radius_rad <= 0.0 {
            return None;
        }
        let (o, d) = (ray.origin, ray.direction);
        let mut best: Option<(f32, f32, u32, Vec3)> = None;
        let mut stack = [0u32; MAX_BVH_DEPTH + 2];
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let node = &self.bvh[stack[top] as usize];
            let center = node.bounds.center();
            let radius = 0.5 * node.bounds.diagonal();
            let v = center - o;
            let dist = v.length();
            if dist - radius > max_distance {
                continue;
            }
            if dist > radius {
                let angle = (v.dot(d) / dist).clamp(-1.0, 1.0).acos();
                let allowed = angular_radius_rad + (radius / dist).min(1.0).asin();
                if angle > allowed {
                    continue;
                }
            }
            if node.count == 0 {
                stack[top] = node.first;
                stack[top + 1] = node.first + 1;
                top += 2;
                continue;
            }
            for i in node.first..node.first + node.count {
                let tri = self.tri(i);
                // The triangle's point nearest the axis, found by alternating between
                // the axis point at the triangle point's depth and back (two rounds
                // settle it for triangles small next to their distance).
                let mut p = tri.centroid();
                for _ in 0..2 {
                    let depth = (p - o).dot(d).max(0.0);
                    p = tri.closest_point_precise(o + d * depth);
                }
                let w = p - o;
                let along = w.dot(d);
                let distance = w.length();
                if along <= 0.0 || distance > max_distance {
                    continue;
                }
                let angle = (along / distance).clamp(-1.0, 1.0).acos();
                if angle > angular_radius_rad {
                    continue;
                }
                let better = match best {
                    None => true,
                    Some((a, dd, _, _)) => angle < a || (angle == a && distance < dd),
                };
                if better {
                    best = Some((angle, distance, i, p));
                }
            }
        }
        let (_, distance, i, point) = best?;
        let mut hit = self.hit(o, d, distance, i);
        hit.point = point;
        hit.distance = distance;
        Some(hit)
    }
}
