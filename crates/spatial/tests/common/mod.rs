//! Shared by the integration tests: a tiny seeded PRNG and scene generators.
#![allow(dead_code)]

use meshwalk_geom::{Aabb, Vec3};
use meshwalk_spatial::{CollisionIndex, CollisionOptions, MeshInput};

/// xorshift64*: deterministic, seedable, good enough for test inputs.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }

    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    pub fn vec3(&mut self, lo: Vec3, hi: Vec3) -> Vec3 {
        Vec3::new(
            self.range(lo.x, hi.x),
            self.range(lo.y, hi.y),
            self.range(lo.z, hi.z),
        )
    }
}

/// `count` object boxes scattered over a `size` × `size` metre city: mostly small
/// (lamp posts, benches), some buildings, a few large (a park, a road).
pub fn city_boxes(rng: &mut Rng, count: usize, size: f32) -> Vec<Aabb> {
    (0..count)
        .map(|_| {
            let c = rng.vec3(Vec3::new(0.0, 0.0, 0.0), Vec3::new(size, 0.0, size));
            let r = rng.unit();
            let half = if r < 0.7 {
                Vec3::new(
                    rng.range(0.2, 2.0),
                    rng.range(0.5, 3.0),
                    rng.range(0.2, 2.0),
                )
            } else if r < 0.98 {
                Vec3::new(
                    rng.range(4.0, 20.0),
                    rng.range(5.0, 40.0),
                    rng.range(4.0, 20.0),
                )
            } else {
                Vec3::new(
                    rng.range(20.0, size / 4.0),
                    1.0,
                    rng.range(20.0, size / 4.0),
                )
            };
            Aabb::new(
                c - Vec3::new(half.x, 0.0, half.z),
                c + Vec3::new(half.x, 2.0 * half.y, half.z),
            )
        })
        .collect()
}

/// ../shared/models/collision-world.glb as collision input, or `None` (with a note)
/// where the shared models are absent.
pub fn collision_world() -> Option<CollisionIndex> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/models/collision-world.glb"
    );
    let scene = match meshwalk_io::load(std::path::Path::new(path), &Default::default()) {
        Ok(loaded) => loaded.scene,
        Err(e) => {
            eprintln!("skipping: {path} does not load ({e})");
            return None;
        }
    };
    let positions: Vec<Vec<Vec3>> = scene
        .objects
        .iter()
        .map(|o| o.world_positions().collect())
        .collect();
    let inputs: Vec<MeshInput> = scene
        .objects
        .iter()
        .zip(&positions)
        .map(|(o, p)| MeshInput {
            positions: p,
            indices: &o.mesh.indices,
        })
        .collect();
    Some(CollisionIndex::build(&inputs, &CollisionOptions::default()).unwrap())
}
