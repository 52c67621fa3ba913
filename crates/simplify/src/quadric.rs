//! Garland–Heckbert quadric error metrics (Garland & Heckbert 1997; the paper's eq. 1–5).
//!
//! A plane p = [a, b, c, d] with a² + b² + c² = 1 gives K_p = p pᵀ, and vᵀ K_p v (v = [x, y,
//! z, 1]) is the squared distance from v to the plane. A vertex's quadric is the weighted
//! sum of the K_p of its faces' planes; the weight (√(2 · face area), or edge length × a
//! factor for a constraint plane — both linear in the mesh's scale, as meshoptimizer
//! weighs them: an area weight lets a few large faces drown the small ones that carry a
//! silhouette's detail) is summed alongside, so that `eval / weight` is a weighted *mean*
//! squared distance — independent of how many faces were merged in, and comparable across
//! a mesh with faces of very different sizes (meshoptimizer normalises the same way).
//!
//! Stored in f64: at a vertex lying on all of its planes the three terms of vᵀQv cancel to
//! ~0, and f32 leaves a residue of ~1e-7 of the terms — the same order as the errors we
//! want to rank (1e-6 of the squared bbox diagonal is an error of 0.1 %). Positions are
//! first normalised to the unit bbox diagonal (see `crate::weld`), so the terms are O(1).

use std::cmp::Ordering;

use meshwalk_geom::DVec3;

/// The symmetric 4×4 matrix Σ wᵢ pᵢ pᵢᵀ in its 10 distinct coefficients, plus Σ wᵢ.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Quadric {
    a00: f64,
    a11: f64,
    a22: f64,
    a01: f64,
    a02: f64,
    a12: f64,
    b0: f64,
    b1: f64,
    b2: f64,
    c: f64,
    pub(crate) weight: f64,
}

impl Quadric {
    /// w · K_p for the plane through `point` with unit `normal`.
    #[inline]
    pub(crate) fn from_plane(normal: DVec3, point: DVec3, weight: f64) -> Quadric {
        let d = -normal.dot(point);
        let [a, b, c] = normal.to_array();
        Quadric {
            a00: weight * a * a,
            a11: weight * b * b,
            a22: weight * c * c,
            a01: weight * a * b,
            a02: weight * a * c,
            a12: weight * b * c,
            b0: weight * a * d,
            b1: weight * b * d,
            b2: weight * c * d,
            c: weight * d * d,
            weight,
        }
    }

    #[inline]
    pub(crate) fn add(&mut self, other: &Quadric) {
        self.a00 += other.a00;
        self.a11 += other.a11;
        self.a22 += other.a22;
        self.a01 += other.a01;
        self.a02 += other.a02;
        self.a12 += other.a12;
        self.b0 += other.b0;
        self.b1 += other.b1;
        self.b2 += other.b2;
        self.c += other.c;
        self.weight += other.weight;
    }

    /// vᵀ Q v: the weighted sum of squared distances from `v` to the planes. Clamped at 0,
    /// since rounding can take a true 0 slightly negative.
    #[inline]
    pub(crate) fn eval(&self, v: DVec3) -> f64 {
        let [x, y, z] = v.to_array();
        let r = x * (self.a00 * x + 2.0 * (self.a01 * y + self.a02 * z + self.b0))
            + y * (self.a11 * y + 2.0 * (self.a12 * z + self.b1))
            + z * (self.a22 * z + 2.0 * self.b2)
            + self.c;
        r.max(0.0)
    }

    /// [`Quadric::eval`] divided by the weight: a weighted mean squared distance. (The
    /// collapse engine forms it from cached parts; see `Engine::cost`.)
    #[cfg(test)]
    pub(crate) fn error(&self, v: DVec3) -> f64 {
        if self.weight > 0.0 {
            self.eval(v) / self.weight
        } else {
            0.0
        }
    }

    /// The point minimising vᵀQv (eq. 5: A v = −b with A the upper 3×3 block), or `None`
    /// when A is singular — a flat or cylindrical neighbourhood, where a whole plane or
    /// line of points is optimal. "Singular" is judged relative to the matrix's own scale,
    /// so that tiny and huge faces are treated alike.
    #[allow(dead_code)] // for optimal placement, not wired yet
    pub(crate) fn minimiser(&self) -> Option<DVec3> {
        let (a00, a11, a22) = (self.a00, self.a11, self.a22);
        let (a01, a02, a12) = (self.a01, self.a02, self.a12);
        let c00 = a11 * a22 - a12 * a12;
        let c01 = a02 * a12 - a01 * a22;
        let c02 = a01 * a12 - a02 * a11;
        let det = a00 * c00 + a01 * c01 + a02 * c02;
        let scale = a00 + a11 + a22;
        // det ~ scale³ for a well-conditioned A; 1e-6 (three eigenvalues in a ratio no
        // worse than ~1:1e-6 of the trace) keeps solutions that stay near the planes.
        if det.abs().partial_cmp(&(1e-6 * scale * scale * scale)) != Some(Ordering::Greater) {
            return None;
        }
        let c11 = a00 * a22 - a02 * a02;
        let c12 = a01 * a02 - a00 * a12;
        let c22 = a00 * a11 - a01 * a01;
        let inv = 1.0 / det;
        let (b0, b1, b2) = (-self.b0, -self.b1, -self.b2);
        let v = DVec3::new(
            (c00 * b0 + c01 * b1 + c02 * b2) * inv,
            (c01 * b0 + c11 * b1 + c12 * b2) * inv,
            (c02 * b0 + c12 * b1 + c22 * b2) * inv,
        );
        v.is_finite().then_some(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plane_quadric_measures_squared_distance() {
        let q = Quadric::from_plane(DVec3::Z, DVec3::new(5.0, 7.0, 1.0), 2.0);
        assert_eq!(q.eval(DVec3::new(3.0, -4.0, 4.0)), 2.0 * 9.0);
        assert_eq!(q.error(DVec3::new(3.0, -4.0, 4.0)), 9.0);
        assert_eq!(q.error(DVec3::new(0.0, 0.0, 1.0)), 0.0);
    }

    #[test]
    fn three_orthogonal_planes_have_their_corner_as_minimiser() {
        let corner = DVec3::new(1.0, 2.0, 3.0);
        let mut q = Quadric::from_plane(DVec3::X, corner, 1.0);
        q.add(&Quadric::from_plane(DVec3::Y, corner, 1.0));
        q.add(&Quadric::from_plane(DVec3::Z, corner, 1.0));
        let v = q.minimiser().unwrap();
        assert!((v - corner).length() < 1e-12);
    }

    #[test]
    fn two_planes_are_singular() {
        let mut q = Quadric::from_plane(DVec3::X, DVec3::ZERO, 1.0);
        q.add(&Quadric::from_plane(DVec3::Y, DVec3::ZERO, 1.0));
        assert_eq!(q.minimiser(), None);
    }
}
