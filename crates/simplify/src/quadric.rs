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
//! Stored in f32, each in a frame of its own: the coordinates are offsets from the
//! vertex's input position, not from the mesh's centre. In a shared frame the three terms
//! of vᵀQv are O(1) and cancel to the error at a vertex lying near its planes, so f32
//! leaves a residue of ~1e-7 of the bbox diagonal² — the order of the errors to rank. In
//! the vertex's own frame its planes pass through (or near) the origin, b and c start at
//! ~0, and every term is of the order of the error itself, so f32 keeps ~7 digits of
//! *that*. Merging a quadric into another vertex's moves it into that frame
//! ([`Quadric::moved`]), exactly: the translated quadric's constant term is the first
//! one's error at the new origin, which the collapse had just ranked. Half the bytes of
//! f64 is what makes the passes fast: the quadrics of a 35k-vertex model then stay in the
//! L2 cache with the fans and positions.

use std::cmp::Ordering;

use meshwalk_geom::{DVec3, Vec3};

/// Points [`Quadric::eval_lanes`] evaluates at once: eight f32 lanes, two SSE registers.
pub(crate) const LANES: usize = 8;

/// The symmetric 4×4 matrix Σ wᵢ pᵢ pᵢᵀ in its 10 distinct coefficients, plus Σ wᵢ, in
/// the frame of one vertex (see the module notes).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Quadric {
    a00: f32,
    a11: f32,
    a22: f32,
    a01: f32,
    a02: f32,
    a12: f32,
    b0: f32,
    b1: f32,
    b2: f32,
    c: f32,
    pub(crate) weight: f32,
}

impl Quadric {
    /// w · K_p for the plane with unit `normal` whose signed distance from the frame's
    /// origin is `offset` (n · origin + d: 0 for a plane through the origin).
    #[inline]
    pub(crate) fn from_plane(normal: DVec3, offset: f64, weight: f64) -> Quadric {
        let [a, b, c] = normal.to_array();
        let d = offset;
        let q = [
            a * a,
            b * b,
            c * c,
            a * b,
            a * c,
            b * c,
            a * d,
            b * d,
            c * d,
            d * d,
        ]
        .map(|x| (weight * x) as f32);
        Quadric {
            a00: q[0],
            a11: q[1],
            a22: q[2],
            a01: q[3],
            a02: q[4],
            a12: q[5],
            b0: q[6],
            b1: q[7],
            b2: q[8],
            c: q[9],
            weight: weight as f32,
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

    /// The same quadric in the frame whose origin is at `t` in this one's: Q'(v) = Q(v + t),
    /// so A stays, b' = A t + b and c' = Q(t).
    #[inline]
    pub(crate) fn moved(&self, t: Vec3) -> Quadric {
        let [x, y, z] = t.to_array();
        let b0 = self.a00 * x + self.a01 * y + self.a02 * z + self.b0;
        let b1 = self.a01 * x + self.a11 * y + self.a12 * z + self.b1;
        let b2 = self.a02 * x + self.a12 * y + self.a22 * z + self.b2;
        Quadric {
            b0,
            b1,
            b2,
            c: self.raw(t),
            ..*self
        }
    }

    /// vᵀ Q v, unclamped.
    #[inline]
    fn raw(&self, v: Vec3) -> f32 {
        let [x, y, z] = v.to_array();
        self.raw_at(x, y, z)
    }

    #[inline]
    fn raw_at(&self, x: f32, y: f32, z: f32) -> f32 {
        x * (self.a00 * x + 2.0 * (self.a01 * y + self.a02 * z + self.b0))
            + y * (self.a11 * y + 2.0 * (self.a12 * z + self.b1))
            + z * (self.a22 * z + 2.0 * self.b2)
            + self.c
    }

    /// [`Quadric::eval`] at [`LANES`] points given as coordinate lanes: the same
    /// arithmetic lane by lane (so the same results), in a fixed-length loop the
    /// compiler turns into vector instructions.
    #[inline]
    pub(crate) fn eval_lanes(
        &self,
        x: &[f32; LANES],
        y: &[f32; LANES],
        z: &[f32; LANES],
    ) -> [f32; LANES] {
        let mut out = [0.0; LANES];
        for k in 0..LANES {
            out[k] = self.raw_at(x[k], y[k], z[k]).max(0.0);
        }
        out
    }

    /// vᵀ Q v (v in this quadric's frame): the weighted sum of squared distances from `v`
    /// to the planes. Clamped at 0, since rounding can take a true 0 slightly negative.
    #[inline]
    pub(crate) fn eval(&self, v: Vec3) -> f32 {
        self.raw(v).max(0.0)
    }

    /// [`Quadric::eval`] divided by the weight: a weighted mean squared distance. (The
    /// collapse engine forms it from cached parts; see `Engine::cost`.)
    #[cfg(test)]
    pub(crate) fn error(&self, v: Vec3) -> f32 {
        if self.weight > 0.0 {
            self.eval(v) / self.weight
        } else {
            0.0
        }
    }

    /// The point minimising vᵀQv (eq. 5: A v = −b with A the upper 3×3 block), in this
    /// quadric's frame, or `None` when A is singular — a flat or cylindrical neighbourhood,
    /// where a whole plane or line of points is optimal. "Singular" is judged relative to
    /// the matrix's own scale, so that tiny and huge faces are treated alike. Solved in
    /// f64: the determinant's cofactors cancel.
    pub(crate) fn minimiser(&self) -> Option<Vec3> {
        let f = |x: f32| f64::from(x);
        let (a00, a11, a22) = (f(self.a00), f(self.a11), f(self.a22));
        let (a01, a02, a12) = (f(self.a01), f(self.a02), f(self.a12));
        let c00 = a11 * a22 - a12 * a12;
        let c01 = a02 * a12 - a01 * a22;
        let c02 = a01 * a12 - a02 * a11;
        let det = a00 * c00 + a01 * c01 + a02 * c02;
        let scale = a00 + a11 + a22;
        // det ~ scale³ for a well-conditioned A; 1e-6 (three eigenvalues in a ratio no
        // worse than ~1:1e-6 of the trace) keeps solutions that stay near the planes.
        if det.abs().partial_cmp(&(1e-4 * scale * scale * scale)) != Some(Ordering::Greater) {
            return None;
        }
        let c11 = a00 * a22 - a02 * a02;
        let c12 = a01 * a02 - a00 * a12;
        let c22 = a00 * a11 - a01 * a01;
        let inv = 1.0 / det;
        let (b0, b1, b2) = (-f(self.b0), -f(self.b1), -f(self.b2));
        let v = DVec3::new(
            (c00 * b0 + c01 * b1 + c02 * b2) * inv,
            (c01 * b0 + c11 * b1 + c12 * b2) * inv,
            (c02 * b0 + c12 * b1 + c22 * b2) * inv,
        )
        .as_vec3();
        v.is_finite().then_some(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plane_quadric_measures_squared_distance() {
        // The plane z = 1, in a frame whose origin lies 1 below it.
        let q = Quadric::from_plane(DVec3::Z, -1.0, 2.0);
        assert_eq!(q.eval(Vec3::new(3.0, -4.0, 4.0)), 2.0 * 9.0);
        assert_eq!(q.error(Vec3::new(3.0, -4.0, 4.0)), 9.0);
        assert_eq!(q.error(Vec3::new(0.0, 0.0, 1.0)), 0.0);
    }

    #[test]
    fn a_moved_quadric_measures_from_its_new_origin() {
        let mut q = Quadric::from_plane(DVec3::new(0.6, 0.8, 0.0), 0.25, 1.5);
        q.add(&Quadric::from_plane(DVec3::Z, -0.5, 0.5));
        let t = Vec3::new(0.5, -0.25, 2.0);
        let moved = q.moved(t);
        for v in [
            Vec3::ZERO,
            Vec3::new(1.0, 2.0, -3.0),
            Vec3::new(-0.5, 0.25, -2.0),
        ] {
            let (here, there) = (moved.eval(v), q.eval(v + t));
            assert!(
                (here - there).abs() <= 1e-5 * there.max(1.0),
                "{here} vs {there}"
            );
        }
    }

    #[test]
    fn three_orthogonal_planes_have_their_corner_as_minimiser() {
        let corner = DVec3::new(1.0, 2.0, 3.0);
        let mut q = Quadric::from_plane(DVec3::X, -corner.x, 1.0);
        q.add(&Quadric::from_plane(DVec3::Y, -corner.y, 1.0));
        q.add(&Quadric::from_plane(DVec3::Z, -corner.z, 1.0));
        let v = q.minimiser().unwrap();
        assert!((v - corner.as_vec3()).length() < 1e-6);
    }

    #[test]
    fn two_planes_are_singular() {
        let mut q = Quadric::from_plane(DVec3::X, 0.0, 1.0);
        q.add(&Quadric::from_plane(DVec3::Y, 0.0, 1.0));
        assert_eq!(q.minimiser(), None);
    }
}
