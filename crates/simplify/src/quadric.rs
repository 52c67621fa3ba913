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
//! f64 (44 a vertex): what a city-block scene's millions of vertices hold in memory.

use std::cmp::Ordering;

use meshwalk_geom::{DVec3, Vec2, Vec3};

/// Points [`Quadric::eval_lanes`] evaluates at once: eight f32 lanes, two SSE registers.
pub(crate) const LANES: usize = 8;

/// `x`, or 0 if it is negative (or NaN): `x.max(0.0)`'s result in one `maxss`, where
/// `f32::max` spends five more instructions on NaN in a loop that evaluates every
/// candidate collapse.
#[inline]
fn non_negative(x: f32) -> f32 {
    if x > 0.0 {
        x
    } else {
        0.0
    }
}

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
            out[k] = non_negative(self.raw_at(x[k], y[k], z[k]));
        }
        out
    }

    /// vᵀ Q v (v in this quadric's frame): the weighted sum of squared distances from `v`
    /// to the planes. Clamped at 0, since rounding can take a true 0 slightly negative.
    #[inline]
    pub(crate) fn eval(&self, v: Vec3) -> f32 {
        non_negative(self.raw(v))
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

/// The texture-coordinate error of one attribute copy of a vertex (Garland & Heckbert
/// 1998, "Simplifying surfaces with color and texture using quadric error metrics", in
/// the gradient form meshoptimizer uses): over each face the UV is an affine function of
/// position, uv(p) = G p + d, and a copy standing at p with UV s has error
/// Σ_f w_f |G_f p + d_f − s|² — how far the texture would slide there. Kept, like
/// [`Quadric`], in a frame of its own: positions from the vertex's input position and
/// UVs from the copy's own UV, so that every face it starts with has d = 0.
///
/// Stored: A = Σ w Σ_k g_k g_kᵀ (both UV components' gradients g_k), b = Σ w Σ_k d_k g_k,
/// e_k = Σ w g_k, c = Σ w Σ_k d_k², f_k = Σ w d_k and Σ w, so that
/// error(p, s) = pᵀAp + 2 b·p − 2 Σ_k s_k e_k·p + c − 2 Σ_k s_k f_k + Σw |s|².
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct UvQuadric {
    a: [f32; 6],
    b: [f32; 3],
    e: [[f32; 3]; 2],
    c: f32,
    f: [f32; 2],
    weight: f32,
}

impl UvQuadric {
    /// `weight` times the error of a face whose UV components have gradients `g`, in the
    /// frame of one of its corners (which the face's UV function passes through).
    pub(crate) fn from_gradients(g: [DVec3; 2], weight: f64) -> UvQuadric {
        let a = |i: usize, j: usize| (weight * (g[0][i] * g[0][j] + g[1][i] * g[1][j])) as f32;
        UvQuadric {
            a: [a(0, 0), a(1, 1), a(2, 2), a(0, 1), a(0, 2), a(1, 2)],
            b: [0.0; 3],
            e: g.map(|g| (g * weight).as_vec3().to_array()),
            c: 0.0,
            f: [0.0; 2],
            weight: weight as f32,
        }
    }

    pub(crate) fn add(&mut self, other: &UvQuadric) {
        for (x, y) in self.a.iter_mut().zip(other.a) {
            *x += y;
        }
        for (x, y) in self.b.iter_mut().zip(other.b) {
            *x += y;
        }
        for (e, o) in self.e.iter_mut().zip(other.e) {
            for (x, y) in e.iter_mut().zip(o) {
                *x += y;
            }
        }
        self.c += other.c;
        self.f[0] += other.f[0];
        self.f[1] += other.f[1];
        self.weight += other.weight;
    }

    fn a_times(&self, p: Vec3) -> Vec3 {
        let [a00, a11, a22, a01, a02, a12] = self.a;
        Vec3::new(
            a00 * p.x + a01 * p.y + a02 * p.z,
            a01 * p.x + a11 * p.y + a12 * p.z,
            a02 * p.x + a12 * p.y + a22 * p.z,
        )
    }

    /// The error of standing at `p` with UV `s` (both in this quadric's frame),
    /// unclamped.
    fn raw(&self, p: Vec3, s: Vec2) -> f32 {
        let [e0, e1] = self.e.map(Vec3::from_array);
        p.dot(self.a_times(p)) + 2.0 * Vec3::from_array(self.b).dot(p)
            - 2.0 * (s.x * e0.dot(p) + s.y * e1.dot(p))
            + self.c
            - 2.0 * (s.x * self.f[0] + s.y * self.f[1])
            + self.weight * s.length_squared()
    }

    /// [`UvQuadric::raw`] clamped at 0 (rounding can take a true 0 below).
    pub(crate) fn eval(&self, p: Vec3, s: Vec2) -> f32 {
        self.raw(p, s).max(0.0)
    }

    /// The same quadric in the frame whose origin is at position `t` and UV `sigma` in
    /// this one's: each face's offset d becomes d + g·t − σ, so A and e stay,
    /// b' = b + A t − Σ σ_k e_k, f'_k = f_k + e_k·t − σ_k Σw and c' = error(t, σ).
    pub(crate) fn moved(&self, t: Vec3, sigma: Vec2) -> UvQuadric {
        let [e0, e1] = self.e.map(Vec3::from_array);
        let b = Vec3::from_array(self.b) + self.a_times(t) - e0 * sigma.x - e1 * sigma.y;
        UvQuadric {
            b: b.to_array(),
            c: self.raw(t, sigma),
            f: [
                self.f[0] + e0.dot(t) - sigma.x * self.weight,
                self.f[1] + e1.dot(t) - sigma.y * self.weight,
            ],
            ..*self
        }
    }
}

/// The gradients of a face's two UV components over its plane (each the vector g in the
/// plane with g·(P1 − P0) = Δ₁ and g·(P2 − P0) = Δ₂), or `None` for a degenerate face.
pub(crate) fn uv_gradients(p: [DVec3; 3], uv: [Vec2; 3]) -> Option<[DVec3; 2]> {
    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
    let (e11, e12, e22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let det = e11 * e22 - e12 * e12;
    // Zero area (or NaN): no plane to spread the UVs over.
    if det.partial_cmp(&(1e-30 * e11 * e22)) != Some(Ordering::Greater) {
        return None;
    }
    let gradient = |k: usize| {
        let d1 = f64::from(uv[1][k] - uv[0][k]);
        let d2 = f64::from(uv[2][k] - uv[0][k]);
        let alpha = (d1 * e22 - d2 * e12) / det;
        let beta = (d2 * e11 - d1 * e12) / det;
        e1 * alpha + e2 * beta
    };
    let g = [gradient(0), gradient(1)];
    g.iter().all(|g| g.is_finite()).then_some(g)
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

    /// A face whose UV is u = x, v = 2y: standing off the UV the face predicts costs the
    /// squared difference, and a moved quadric measures the same from its new origin.
    #[test]
    fn a_uv_quadric_measures_how_far_the_texture_slides() {
        let p = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let uv = [Vec2::ZERO, Vec2::new(1.0, 0.0), Vec2::new(0.0, 2.0)];
        let g = uv_gradients(p, uv).unwrap();
        assert!((g[0] - DVec3::X).length() < 1e-12 && (g[1] - DVec3::Y * 2.0).length() < 1e-12);
        let q = UvQuadric::from_gradients(g, 1.5);
        // At (0.5, 0.25) the face says UV (0.5, 0.5); (0.5, 0.5) there costs nothing.
        assert!(q.eval(Vec3::new(0.5, 0.25, 0.0), Vec2::new(0.5, 0.5)) < 1e-6);
        let off = q.eval(Vec3::new(0.5, 0.25, 0.0), Vec2::new(0.8, 0.1));
        assert!((off - 1.5 * (0.09 + 0.16)).abs() < 1e-5, "{off}");
        let (t, sigma) = (Vec3::new(0.25, -0.5, 0.1), Vec2::new(0.3, -0.2));
        let moved = q.moved(t, sigma);
        for (at, s) in [
            (Vec3::ZERO, Vec2::ZERO),
            (Vec3::new(0.1, 0.2, 0.3), Vec2::new(0.4, -0.1)),
        ] {
            let (here, there) = (moved.eval(at, s), q.eval(at + t, s + sigma));
            assert!(
                (here - there).abs() <= 1e-5 * there.max(1.0),
                "{here} vs {there}"
            );
        }
        assert_eq!(
            uv_gradients([DVec3::ZERO, DVec3::X, DVec3::X * 2.0], uv),
            None
        );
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
