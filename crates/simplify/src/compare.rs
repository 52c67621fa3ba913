//! Surface distance between two meshes, the way MeshLab's Metro measures it (Cignoni et
//! al. 1998): sample one surface — every vertex, plus points spread over the triangles in
//! proportion to their area — and take each sample's exact distance to the other
//! surface (closest point on its triangles, through [`crate::bvh`]); then the other way.
//! The symmetric Hausdorff distance is the larger of the two maxima.
//!
//! When both meshes have texture coordinates, the same samples also measure how far the
//! texture slides: each sample's UV (interpolated on its own triangle) against the UV of
//! the other surface at the closest point.
//!
//! Unlike Metro, sampling is seeded: the same meshes and options give the same numbers
//! bit for bit, so two simplifications can be compared exactly.

use meshwalk_geom::{DVec3, Vec2};
use meshwalk_mesh::IndexedMesh;

use crate::bvh::{Bvh, Near};

/// How to sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CompareOptions {
    /// Area-weighted points per direction, on top of every vertex (Metro samples about
    /// ten per vertex; 100,000 resolves a 70,000-triangle scan to a few % of its error).
    pub area_samples: usize,
    /// Seed of the sampling.
    pub seed: u64,
}

impl Default for CompareOptions {
    fn default() -> Self {
        CompareOptions {
            area_samples: 100_000,
            seed: 0x6d65_7368_7761_6c6b,
        }
    }
}

/// One direction of [`Comparison`]: from the samples of one mesh to the other surface
/// (distances, or for the `uv_` fields texture-coordinate deviations).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OneSided {
    /// Largest over the samples.
    pub max: f32,
    /// Mean over the samples.
    pub mean: f32,
    /// Samples taken (vertices + area samples).
    pub samples: usize,
}

/// Distances between two surfaces, as fractions of the first mesh's bbox diagonal (of
/// absolute units when that diagonal is 0). ∞ when exactly one mesh has no triangles; 0
/// when neither has any.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Comparison {
    /// Symmetric Hausdorff distance: the larger of the two one-sided maxima.
    pub hausdorff: f32,
    /// Mean surface distance: the mean over the samples of both directions.
    pub mean: f32,
    /// From `a`'s samples to `b`.
    pub a_to_b: OneSided,
    /// From `b`'s samples to `a`.
    pub b_to_a: OneSided,
    /// How far the texture slides from `a` to `b`, when both have texture coordinates:
    /// for each of `a`'s samples, |uv − uv'| between its UV and `b`'s UV at the closest
    /// point of `b`, in UV units (fractions of the texture, not of the diagonal). Where
    /// the closest point is tied between triangles — at a UV seam, where two charts
    /// meet — the smallest deviation among them counts. `None` unless both have UVs.
    pub uv_a_to_b: Option<OneSided>,
    /// The same from `b`'s samples to `a`.
    pub uv_b_to_a: Option<OneSided>,
    /// `a`'s bbox diagonal, in `a`'s units (in f64: a model at 10³⁰ has one, whose f32
    /// square overflows).
    pub diagonal: f64,
}

/// Compares the surfaces of `a` and `b` (see the module documentation).
#[must_use]
pub fn compare(a: &IndexedMesh, b: &IndexedMesh, options: &CompareOptions) -> Comparison {
    let aabb = a.aabb();
    let diagonal = if a.positions.is_empty() {
        0.0
    } else {
        (aabb.max.as_dvec3() - aabb.min.as_dvec3()).length()
    };
    let scale = 1.0 / unit_length(diagonal);
    // Seam ties: a closest point on the other chart's side of a seam is the same edge
    // point computed from another triangle, so its distance differs by rounding only, a
    // few 10⁻¹⁴ of the coordinates involved (the turned seam tests see such ties).
    // 10⁻⁹ of the diagonal is far above that and far below any real difference between
    // the meshes; the 10⁻⁶·d term keeps the margin above the rounding when a sample
    // lies far from the other surface (its own coordinates, and so the rounding, then
    // grow with d).
    let tie = 1e-9 * diagonal;
    let slack = |d: f64| tie.max(1e-6 * d);
    let (a_to_b, uv_a_to_b) = one_sided(a, b, options, options.seed, scale, slack);
    let (b_to_a, uv_b_to_a) = one_sided(
        b,
        a,
        options,
        options.seed ^ 0x9e37_79b9_7f4a_7c15,
        scale,
        slack,
    );
    let total = a_to_b.samples + b_to_a.samples;
    let mean = if total == 0 {
        0.0
    } else {
        (f64::from(a_to_b.mean) * a_to_b.samples as f64
            + f64::from(b_to_a.mean) * b_to_a.samples as f64)
            / total as f64
    };
    Comparison {
        hausdorff: a_to_b.max.max(b_to_a.max),
        mean: mean as f32,
        a_to_b,
        b_to_a,
        uv_a_to_b,
        uv_b_to_a,
        diagonal,
    }
}

impl Comparison {
    /// A distance of this comparison (a fraction of the diagonal) in `a`'s units.
    #[must_use]
    pub fn in_units(&self, fraction: f32) -> f64 {
        f64::from(fraction) * unit_length(self.diagonal)
    }
}

/// The length that distances are fractions of: the diagonal, or 1 (absolute units) when
/// that is 0 or not finite.
fn unit_length(diagonal: f64) -> f64 {
    if diagonal > 0.0 && diagonal.is_finite() {
        diagonal
    } else {
        1.0
    }
}

fn corners(mesh: &IndexedMesh) -> Vec<[DVec3; 3]> {
    mesh.triangles()
        .map(|t| t.map(|v| mesh.positions[v as usize].as_dvec3()))
        .collect()
}

/// A texture coordinate in f64, as a point of the z = 0 plane (the geometry crate has no
/// f64 2-vector; distances come out the same).
fn uv_point(uv: Vec2) -> DVec3 {
    uv.extend(0.0).as_dvec3()
}

/// The samples of `from`: its referenced vertices, then area-weighted points; and, when
/// `uvs` (`from`'s texture coordinates) are given, each sample's UV (otherwise none).
pub(crate) fn samples(
    from: &IndexedMesh,
    area_samples: usize,
    seed: u64,
    uvs: Option<&[Vec2]>,
) -> (Vec<DVec3>, Vec<DVec3>) {
    let triangles = corners(from);
    let mut used = vec![false; from.positions.len()];
    for &v in &from.indices {
        used[v as usize] = true;
    }
    let mut points: Vec<DVec3> = from
        .positions
        .iter()
        .zip(&used)
        .filter(|(_, &u)| u)
        .map(|(p, _)| p.as_dvec3())
        .collect();
    let mut sample_uvs: Vec<DVec3> = uvs.map_or_else(Vec::new, |uvs| {
        uvs.iter()
            .zip(&used)
            .filter(|(_, &u)| u)
            .map(|(&uv, _)| uv_point(uv))
            .collect()
    });
    let mut cumulative = Vec::with_capacity(triangles.len());
    let mut total = 0.0;
    for [a, b, c] in &triangles {
        total += 0.5 * (*b - *a).cross(*c - *a).length();
        cumulative.push(total);
    }
    if total > 0.0 && total.is_finite() {
        let mut rng = SplitMix(seed);
        points.reserve(area_samples);
        for _ in 0..area_samples {
            let r = rng.unit() * total;
            let t = cumulative
                .partition_point(|&c| c <= r)
                .min(triangles.len() - 1);
            let [a, b, c] = triangles[t];
            // Uniform on the triangle (Osada et al. 2002).
            let (s, u) = (rng.unit().sqrt(), rng.unit());
            points.push(a * (1.0 - s) + b * (s * (1.0 - u)) + c * (s * u));
            if let Some(uvs) = uvs {
                let [a, b, c] = [0, 1, 2].map(|k| uv_point(uvs[from.indices[3 * t + k] as usize]));
                sample_uvs.push(a * (1.0 - s) + b * (s * (1.0 - u)) + c * (s * u));
            }
        }
    }
    (points, sample_uvs)
}

/// From `from`'s samples to `to`: the distances (scaled by `scale`) and, when both have
/// texture coordinates, the UV deviations, the tie between triangles being `slack` of
/// the distance (see [`compare`]).
fn one_sided(
    from: &IndexedMesh,
    to: &IndexedMesh,
    options: &CompareOptions,
    seed: u64,
    scale: f64,
    slack: impl Fn(f64) -> f64,
) -> (OneSided, Option<OneSided>) {
    let uvs = from.uvs.as_deref().zip(to.uvs.as_deref());
    let (points, from_uvs) = samples(from, options.area_samples, seed, uvs.map(|(f, _)| f));
    let to_triangles = corners(to);
    if to_triangles.is_empty() || from.indices.is_empty() {
        let none = from.indices.is_empty() && to_triangles.is_empty();
        let d = if none { 0.0 } else { f32::INFINITY };
        let side = OneSided {
            max: d,
            mean: d,
            samples: if none { 0 } else { points.len() },
        };
        return (side, uvs.map(|_| side));
    }
    let mut bvh = Bvh::new(to_triangles);
    let (mut max, mut sum) = (0.0f64, 0.0f64);
    let uv = if let Some((_, to_uvs)) = uvs {
        let to_uv_corners: Vec<[DVec3; 3]> = to
            .triangles()
            .map(|t| t.map(|v| uv_point(to_uvs[v as usize])))
            .collect();
        let (mut uv_max, mut uv_sum) = (0.0f64, 0.0f64);
        let mut near: Vec<Near> = Vec::new();
        for (&p, &uv) in points.iter().zip(&from_uvs) {
            // The same distance as the plain query below, so the geometric figures do
            // not depend on whether the meshes have UVs.
            let d = bvh.nearest(p, &slack, &mut near).sqrt();
            max = max.max(d);
            sum += d;
            let deviation = near
                .iter()
                .map(|n| {
                    let [a, b, c] = to_uv_corners[n.triangle as usize];
                    let w = n.weights;
                    (a * w.x + b * w.y + c * w.z).distance(uv)
                })
                .fold(f64::INFINITY, f64::min);
            uv_max = uv_max.max(deviation);
            uv_sum += deviation;
        }
        Some(OneSided {
            max: uv_max as f32,
            mean: (uv_sum / points.len() as f64) as f32,
            samples: points.len(),
        })
    } else {
        for &p in &points {
            let d = bvh.distance_squared(p).sqrt();
            max = max.max(d);
            sum += d;
        }
        None
    };
    let side = OneSided {
        max: (max * scale) as f32,
        mean: (sum / points.len() as f64 * scale) as f32,
        samples: points.len(),
    };
    (side, uv)
}

/// SplitMix64 (Steele et al. 2014): tiny, seedable, good enough for sampling.
pub(crate) struct SplitMix(pub(crate) u64);

impl SplitMix {
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub(crate) fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bvh::point_triangle_distance_squared;
    use meshwalk_geom::Vec3;

    /// A bumpy n × n grid (heights from `rng`), one material range not needed here.
    fn bumpy(n: u32, rng: &mut SplitMix, amplitude: f64) -> IndexedMesh {
        let mut mesh = IndexedMesh::default();
        for y in 0..=n {
            for x in 0..=n {
                let z = (rng.unit() * amplitude) as f32;
                mesh.positions.push(Vec3::new(x as f32, y as f32, z));
            }
        }
        for y in 0..n {
            for x in 0..n {
                let i = y * (n + 1) + x;
                mesh.indices
                    .extend([i, i + 1, i + n + 2, i, i + n + 2, i + n + 1]);
            }
        }
        mesh
    }

    #[test]
    fn matches_brute_force_on_small_meshes() {
        let mut rng = SplitMix(7);
        for round in 0..5 {
            let a = bumpy(3 + round, &mut rng, 1.0);
            let b = bumpy(2 + round, &mut rng, 1.5);
            let options = CompareOptions {
                area_samples: 300,
                seed: round as u64,
            };
            let result = compare(&a, &b, &options);
            let (points, _) = samples(&a, options.area_samples, options.seed, None);
            let tb = corners(&b);
            let brute = points
                .iter()
                .map(|&p| {
                    tb.iter()
                        .map(|&[x, y, z]| point_triangle_distance_squared(p, x, y, z))
                        .fold(f64::INFINITY, f64::min)
                        .sqrt()
                })
                .fold(0.0f64, f64::max);
            let diagonal = (a.aabb().max.as_dvec3() - a.aabb().min.as_dvec3()).length();
            assert_eq!(
                result.a_to_b.max,
                (brute * (1.0 / diagonal)) as f32,
                "round {round}"
            );
            assert_eq!(result.a_to_b.samples, a.positions.len() + 300);
        }
    }
}
