//! Surface distance between two meshes, the way MeshLab's Metro measures it (Cignoni et
//! al. 1998): sample one surface — every vertex, plus points spread over the triangles in
//! proportion to their area — and take each sample's exact distance to the other
//! surface (closest point on its triangles, through [`crate::bvh`]); then the other way.
//! The symmetric Hausdorff distance is the larger of the two maxima.
//!
//! Unlike Metro, sampling is seeded: the same meshes and options give the same numbers
//! bit for bit, so two simplifications can be compared exactly.

use meshwalk_geom::DVec3;
use meshwalk_mesh::IndexedMesh;

use crate::bvh::Bvh;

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

/// One direction of [`Comparison`]: from the samples of one mesh to the other surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OneSided {
    /// Largest sample distance.
    pub max: f32,
    /// Mean sample distance.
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
    let scale = if diagonal > 0.0 && diagonal.is_finite() {
        1.0 / diagonal
    } else {
        1.0
    };
    let a_to_b = one_sided(a, b, options, options.seed, scale);
    let b_to_a = one_sided(b, a, options, options.seed ^ 0x9e37_79b9_7f4a_7c15, scale);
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
    }
}

fn corners(mesh: &IndexedMesh) -> Vec<[DVec3; 3]> {
    mesh.triangles()
        .map(|t| t.map(|v| mesh.positions[v as usize].as_dvec3()))
        .collect()
}

/// The samples of `from`: its referenced vertices, then area-weighted points.
pub(crate) fn samples(from: &IndexedMesh, area_samples: usize, seed: u64) -> Vec<DVec3> {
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
        }
    }
    points
}

fn one_sided(
    from: &IndexedMesh,
    to: &IndexedMesh,
    options: &CompareOptions,
    seed: u64,
    scale: f64,
) -> OneSided {
    let points = samples(from, options.area_samples, seed);
    let to_triangles = corners(to);
    if to_triangles.is_empty() || from.indices.is_empty() {
        let none = from.indices.is_empty() && to_triangles.is_empty();
        let d = if none { 0.0 } else { f32::INFINITY };
        return OneSided {
            max: d,
            mean: d,
            samples: if none { 0 } else { points.len() },
        };
    }
    let mut bvh = Bvh::new(to_triangles);
    let (mut max, mut sum) = (0.0f64, 0.0f64);
    for &p in &points {
        let d = bvh.distance_squared(p).sqrt();
        max = max.max(d);
        sum += d;
    }
    OneSided {
        max: (max * scale) as f32,
        mean: (sum / points.len() as f64 * scale) as f32,
        samples: points.len(),
    }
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
            let points = samples(&a, options.area_samples, options.seed);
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
