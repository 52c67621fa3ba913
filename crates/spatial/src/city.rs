//! A deterministic generated city of subdivided box buildings on a ground grid: the
//! scene of the benchmarks and of the tunnelling tests, at any size from a thousand to
//! millions of triangles.

use meshwalk_geom::{Aabb, Vec3};

use crate::MeshInput;

/// Distance between block centres, metres.
pub const BLOCK_M: f32 = 30.0;

/// One object of the city: the ground or a building.
#[derive(Clone, Debug, PartialEq)]
pub struct CityObject {
    /// World-space vertices.
    pub positions: Vec<Vec3>,
    /// Three per triangle, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
    /// Bounds of the object.
    pub aabb: Aabb,
}

/// The generated city: object 0 is the ground, the others are buildings.
#[derive(Clone, Debug, PartialEq)]
pub struct City {
    /// Ground first, then one object per building.
    pub objects: Vec<CityObject>,
    /// Blocks per side; the city spans `[0, side · BLOCK_M]` in x and z.
    pub side: usize,
}

impl City {
    /// A city of about `target_triangles` triangles (at least one building), the same
    /// for the same `seed`. Buildings stand one per block, 8–20 m wide and 6–60 m tall,
    /// leaving streets at least 10 m wide; each of their five faces is cut into k × k
    /// quads; the ground is one quad per block.
    #[must_use]
    pub fn generate(target_triangles: usize, seed: u64) -> City {
        let mut rng = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut unit = move || {
            rng ^= rng >> 12;
            rng ^= rng << 25;
            rng ^= rng >> 27;
            (rng.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 40) as f32 / (1u64 << 24) as f32
        };
        let buildings = (target_triangles / 2000).max(1);
        let side = (buildings as f32).sqrt().ceil() as usize;
        let k = (((target_triangles as f32) / (10.0 * buildings as f32))
            .sqrt()
            .round() as usize)
            .max(1);
        let mut objects = Vec::with_capacity(buildings + 1);
        // Ground: one quad per block, a little beyond the blocks.
        let mut ground = Builder::default();
        let n = side + 2;
        for i in 0..=n {
            for j in 0..=n {
                ground.positions.push(Vec3::new(
                    (i as f32 - 1.0) * BLOCK_M,
                    0.0,
                    (j as f32 - 1.0) * BLOCK_M,
                ));
            }
        }
        for i in 0..n {
            for j in 0..n {
                let a = (i * (n + 1) + j) as u32;
                let b = a + (n + 1) as u32;
                ground
                    .indices
                    .extend_from_slice(&[a, a + 1, b + 1, a, b + 1, b]);
            }
        }
        objects.push(ground.finish());
        for index in 0..buildings {
            let (bx, bz) = ((index % side) as f32, (index / side) as f32);
            let w = 8.0 + 12.0 * unit();
            let d = 8.0 + 12.0 * unit();
            let h = 6.0 + 54.0 * unit();
            let cx = (bx + 0.5) * BLOCK_M + (unit() - 0.5) * (BLOCK_M - 10.0 - w).max(0.0);
            let cz = (bz + 0.5) * BLOCK_M + (unit() - 0.5) * (BLOCK_M - 10.0 - d).max(0.0);
            let min = Vec3::new(cx - 0.5 * w, 0.0, cz - 0.5 * d);
            let max = Vec3::new(cx + 0.5 * w, h, cz + 0.5 * d);
            objects.push(subdivided_box(min, max, k));
        }
        City { objects, side }
    }

    /// The objects as collision-index input.
    #[must_use]
    pub fn inputs(&self) -> Vec<MeshInput<'_>> {
        self.objects
            .iter()
            .map(|o| MeshInput {
                positions: &o.positions,
                indices: &o.indices,
            })
            .collect()
    }

    /// Total triangles.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|o| o.indices.len() / 3).sum()
    }

    /// Extent of the city.
    #[must_use]
    pub fn aabb(&self) -> Aabb {
        self.objects
            .iter()
            .fold(Aabb::EMPTY, |acc, o| acc.union(&o.aabb))
    }

    /// True when `p` is inside (or on) a building.
    #[must_use]
    pub fn inside_building(&self, p: Vec3) -> bool {
        self.objects[1..].iter().any(|o| o.aabb.contains_point(p))
    }
}

#[derive(Default)]
struct Builder {
    positions: Vec<Vec3>,
    indices: Vec<u32>,
}

impl Builder {
    /// A k × k grid of quads from `origin` along `u` and `v` (outward = u × v).
    fn face(&mut self, origin: Vec3, u: Vec3, v: Vec3, k: usize) {
        let base = self.positions.len() as u32;
        for i in 0..=k {
            for j in 0..=k {
                self.positions
                    .push(origin + u * (i as f32 / k as f32) + v * (j as f32 / k as f32));
            }
        }
        let row = (k + 1) as u32;
        for i in 0..k as u32 {
            for j in 0..k as u32 {
                let a = base + i * row + j;
                let b = a + row;
                self.indices
                    .extend_from_slice(&[a, b, b + 1, a, b + 1, a + 1]);
            }
        }
    }

    fn finish(self) -> CityObject {
        let aabb = Aabb::from_points(self.positions.iter().copied());
        CityObject {
            positions: self.positions,
            indices: self.indices,
            aabb,
        }
    }
}

fn subdivided_box(min: Vec3, max: Vec3, k: usize) -> CityObject {
    let s = max - min;
    let (x, y, z) = (Vec3::X * s.x, Vec3::Y * s.y, Vec3::Z * s.z);
    let mut b = Builder::default();
    b.face(min, y, z, k); // −x
    b.face(min + x, z, y, k); // +x
    b.face(min, x, y, k); // −z
    b.face(min + z, y, x, k); // +z
    b.face(min + y, z, x, k); // roof
    b.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_near_the_target_and_deterministic() {
        for target in [1000usize, 20_000, 100_000] {
            let city = City::generate(target, 1);
            let n = city.triangle_count();
            assert!(
                n as f32 > 0.7 * target as f32 && (n as f32) < 1.4 * target as f32,
                "{target}: {n}"
            );
            assert_eq!(city, City::generate(target, 1));
        }
    }

    #[test]
    fn streets_separate_buildings() {
        let city = City::generate(50_000, 3);
        for (i, a) in city.objects[1..].iter().enumerate() {
            for b in &city.objects[i + 2..] {
                let gap = (a.aabb.min - b.aabb.max).max(b.aabb.min - a.aabb.max);
                assert!(gap.x >= 9.9 || gap.z >= 9.9);
            }
        }
    }
}
