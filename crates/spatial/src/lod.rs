//! Level of detail by projected screen-space error (paper §3.1).
//!
//! A level that deviates from the full mesh by at most `e` world units, seen at distance
//! `d` by a camera with vertical field of view `fov` on a viewport `h` pixels high,
//! deviates on screen by at most `e · h / (2 d tan(fov / 2))` pixels. The distance is
//! to the nearest point of the object's box, so the bound holds for every part of it.

use meshwalk_geom::{Aabb, Vec3};

/// The camera and the tolerance that choose levels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LodCamera {
    /// Eye position, world space.
    pub eye: Vec3,
    /// Viewport height in pixels.
    pub viewport_height_px: f32,
    /// Full vertical field of view in radians.
    pub fov_y_rad: f32,
    /// Largest acceptable screen-space error in pixels.
    pub max_error_px: f32,
}

impl LodCamera {
    /// Pixels per world unit at distance 1: `h / (2 tan(fov / 2))`.
    #[inline]
    #[must_use]
    pub fn pixels_per_unit_at_unit_distance(&self) -> f32 {
        self.viewport_height_px / (2.0 * (0.5 * self.fov_y_rad).tan())
    }

    /// Projected error in pixels of a world-space error `error` anywhere in `aabb`
    /// (infinite when the eye is inside the box).
    #[inline]
    #[must_use]
    pub fn projected_error_px(&self, error: f32, aabb: &Aabb) -> f32 {
        let nearest = self.eye.clamp(aabb.min, aabb.max);
        let distance = nearest.distance(self.eye);
        if distance <= 0.0 {
            return if error > 0.0 { f32::INFINITY } else { 0.0 };
        }
        error * self.pixels_per_unit_at_unit_distance() / distance
    }
}

/// The coarsest level whose projected error is within the tolerance. `level_errors[i]`
/// is the world-space error of level `i`, finest first (level 0 is normally the full
/// mesh with error 0) and non-decreasing; level 0 when none qualifies or the list is
/// empty.
#[must_use]
pub fn select_level(level_errors: &[f32], aabb: &Aabb, camera: &LodCamera) -> usize {
    let nearest = camera.eye.clamp(aabb.min, aabb.max);
    let distance = nearest.distance(camera.eye);
    // error · k / d ≤ max  ⇔  error ≤ max · d / k: one division for all levels.
    let budget = camera.max_error_px * distance / camera.pixels_per_unit_at_unit_distance();
    level_errors.iter().rposition(|&e| e <= budget).unwrap_or(0)
}

/// For each visible object, its level: `levels[k]` for `visible[k]`. `level_errors(id)`
/// gives object `id`'s list as for [`select_level`], `aabb(id)` its box. `levels` is
/// cleared first and reused.
pub fn select_levels<'a>(
    visible: &[u32],
    camera: &LodCamera,
    mut aabb: impl FnMut(u32) -> Aabb,
    mut level_errors: impl FnMut(u32) -> &'a [f32],
    levels: &mut Vec<u8>,
) {
    levels.clear();
    levels.extend(
        visible.iter().map(|&id| {
            select_level(level_errors(id), &aabb(id), camera).min(u8::MAX as usize) as u8
        }),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> LodCamera {
        // 90° fov on 1000 px: 500 px per unit at distance 1.
        LodCamera {
            eye: Vec3::ZERO,
            viewport_height_px: 1000.0,
            fov_y_rad: std::f32::consts::FRAC_PI_2,
            max_error_px: 1.0,
        }
    }

    fn box_at(distance: f32) -> Aabb {
        Aabb::new(
            Vec3::new(-1.0, -1.0, -distance - 2.0),
            Vec3::new(1.0, 1.0, -distance),
        )
    }

    #[test]
    fn projected_error_follows_the_formula() {
        let c = camera();
        assert!((c.pixels_per_unit_at_unit_distance() - 500.0).abs() < 1e-3);
        assert!((c.projected_error_px(0.01, &box_at(10.0)) - 0.5).abs() < 1e-4);
        assert_eq!(
            c.projected_error_px(0.01, &box_at(-1.0)),
            f32::INFINITY,
            "eye inside"
        );
    }

    #[test]
    fn farther_objects_get_coarser_levels() {
        let c = camera();
        // Errors 0, 1 cm, 4 cm, 16 cm: 1 px at 5 m, 20 m, 80 m.
        let errors = [0.0, 0.01, 0.04, 0.16];
        assert_eq!(select_level(&errors, &box_at(1.0), &c), 0);
        assert_eq!(select_level(&errors, &box_at(5.0), &c), 1);
        assert_eq!(select_level(&errors, &box_at(19.0), &c), 1);
        assert_eq!(select_level(&errors, &box_at(21.0), &c), 2);
        assert_eq!(select_level(&errors, &box_at(1000.0), &c), 3);
        assert_eq!(select_level(&[], &box_at(10.0), &c), 0);
        assert_eq!(
            select_level(&[0.5], &box_at(1.0), &c),
            0,
            "nothing fits: finest"
        );
        for level in 0..errors.len() {
            let d = [1.0, 5.0, 21.0, 1000.0][level];
            assert!(c.projected_error_px(errors[level], &box_at(d)) <= 1.0 + 1e-4);
        }
    }

    #[test]
    fn batch_matches_single() {
        let c = camera();
        let boxes = [box_at(1.0), box_at(30.0), box_at(500.0)];
        let errors = [0.0f32, 0.01, 0.04, 0.16];
        let mut levels = Vec::new();
        select_levels(
            &[2, 0, 1],
            &c,
            |id| boxes[id as usize],
            |_| &errors[..],
            &mut levels,
        );
        assert_eq!(levels, vec![3, 0, 2]);
    }
}
