//! Camera matrices (right-handed, looking down −z), as three.js builds them; the glam
//! build in this workspace carries no projection constructors.

use glam::{Mat4, Vec3, Vec4};

/// Perspective projection to OpenGL clip space (z_ndc ∈ [−1, 1]); `fov_y_rad` is the
/// full vertical field of view.
#[must_use]
pub fn perspective_rh_gl(fov_y_rad: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    let f = 1.0 / (0.5 * fov_y_rad).tan();
    let range = 1.0 / (near - far);
    Mat4::from_cols(
        Vec4::new(f / aspect, 0.0, 0.0, 0.0),
        Vec4::new(0.0, f, 0.0, 0.0),
        Vec4::new(0.0, 0.0, (near + far) * range, -1.0),
        Vec4::new(0.0, 0.0, 2.0 * near * far * range, 0.0),
    )
}

/// Perspective projection to Direct3D / wgpu clip space (z_ndc ∈ [0, 1]).
#[must_use]
pub fn perspective_rh(fov_y_rad: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    let f = 1.0 / (0.5 * fov_y_rad).tan();
    let range = far / (near - far);
    Mat4::from_cols(
        Vec4::new(f / aspect, 0.0, 0.0, 0.0),
        Vec4::new(0.0, f, 0.0, 0.0),
        Vec4::new(0.0, 0.0, range, -1.0),
        Vec4::new(0.0, 0.0, near * range, 0.0),
    )
}

/// Perspective projection with the far plane at infinity, z_ndc ∈ [0, 1].
#[must_use]
pub fn perspective_infinite_rh(fov_y_rad: f32, aspect: f32, near: f32) -> Mat4 {
    let f = 1.0 / (0.5 * fov_y_rad).tan();
    Mat4::from_cols(
        Vec4::new(f / aspect, 0.0, 0.0, 0.0),
        Vec4::new(0.0, f, 0.0, 0.0),
        Vec4::new(0.0, 0.0, -1.0, -1.0),
        Vec4::new(0.0, 0.0, -near, 0.0),
    )
}

/// World-to-view matrix of an eye at `eye` looking at `target`, `up` roughly up.
#[must_use]
pub fn look_at_rh(eye: Vec3, target: Vec3, up: Vec3) -> Mat4 {
    let f = (target - eye).normalize_or(Vec3::NEG_Z);
    let s = f.cross(up).normalize_or(Vec3::X);
    let u = s.cross(f);
    Mat4::from_cols(
        Vec4::new(s.x, u.x, -f.x, 0.0),
        Vec4::new(s.y, u.y, -f.y, 0.0),
        Vec4::new(s.z, u.z, -f.z, 0.0),
        Vec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gl_projection_maps_near_and_far_to_the_clip_range() {
        let m = perspective_rh_gl(1.0, 1.5, 0.5, 50.0);
        assert!((m.project_point3(Vec3::new(0.0, 0.0, -0.5)).z + 1.0).abs() < 1e-5);
        assert!((m.project_point3(Vec3::new(0.0, 0.0, -50.0)).z - 1.0).abs() < 1e-5);
        let m = perspective_rh(1.0, 1.5, 0.5, 50.0);
        assert!(m.project_point3(Vec3::new(0.0, 0.0, -0.5)).z.abs() < 1e-5);
        assert!((m.project_point3(Vec3::new(0.0, 0.0, -50.0)).z - 1.0).abs() < 1e-5);
    }

    #[test]
    fn look_at_puts_the_target_on_the_negative_z_axis() {
        let view = look_at_rh(Vec3::new(1.0, 2.0, 3.0), Vec3::new(1.0, 2.0, -7.0), Vec3::Y);
        let p = view.transform_point3(Vec3::new(1.0, 2.0, -7.0));
        assert!((p - Vec3::new(0.0, 0.0, -10.0)).length() < 1e-5);
        let side = look_at_rh(Vec3::ZERO, Vec3::X, Vec3::Y).transform_point3(Vec3::X * 2.0);
        assert!((side - Vec3::new(0.0, 0.0, -2.0)).length() < 1e-5);
    }
}
