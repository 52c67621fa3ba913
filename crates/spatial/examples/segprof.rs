//! Profiling helper: `cargo run --release -p meshwalk-spatial --example segprof -- N`.
use std::hint::black_box;
use std::time::Instant;

use meshwalk_geom::{Segment, Vec3};
use meshwalk_spatial::city::City;
use meshwalk_spatial::{CollisionIndex, CollisionOptions};

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000);
    let city = City::generate(n, 1);
    let inputs = city.inputs();
    let cpu = || {
        let t = rustix::time::clock_gettime(rustix::time::ClockId::ThreadCPUTime);
        t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
    };
    let t = Instant::now();
    let c0 = cpu();
    let index = CollisionIndex::build(&inputs, &CollisionOptions::default()).unwrap();
    eprintln!("build CPU {:.1} ms", (cpu() - c0) * 1e3);
    let mesh: usize = city
        .objects
        .iter()
        .map(|o| o.positions.len() * 12 + o.indices.len() * 4)
        .sum();
    eprintln!(
        "build {:?} cell {} stats {:?} memory {:.1} B/tri, {:.2}x mesh",
        t.elapsed(),
        index.cell_size_m(),
        index.cell_stats(),
        index.memory_bytes() as f64 / index.triangle_count() as f64,
        index.memory_bytes() as f64 / mesh as f64
    );
    let mut s = 0x1234_5678_9abc_def1u64;
    let mut unit = move || {
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        (s.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 40) as f32 / (1u64 << 24) as f32
    };
    let segs: Vec<Segment> = (0..20000)
        .map(|_| {
            let o = &city.objects[1
                + (unit() * (city.objects.len() - 1) as f32) as usize % (city.objects.len() - 1)];
            let (a, b) = (o.aabb.min, o.aabb.max);
            let (u, off) = (unit(), 0.5 * unit());
            let p = match (unit() * 4.0) as u32 {
                0 => Vec3::new(a.x - off, 1.7, a.z + u * (b.z - a.z)),
                1 => Vec3::new(b.x + off, 1.7, a.z + u * (b.z - a.z)),
                2 => Vec3::new(a.x + u * (b.x - a.x), 1.7, a.z - off),
                _ => Vec3::new(a.x + u * (b.x - a.x), 1.7, b.z + off),
            };
            let angle = unit() * std::f32::consts::TAU;
            Segment::new(p, p + Vec3::new(angle.cos(), 0.0, angle.sin()) * 0.1)
        })
        .collect();
    let secs: f64 = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3.0);
    let t = Instant::now();
    let mut calls = 0u64;
    let mut hits = 0u64;
    let walker = meshwalk_spatial::Walker::new(Default::default()).unwrap();
    let walk = std::env::var("WALK").is_ok();
    while t.elapsed().as_secs_f64() < secs {
        for s in &segs {
            if walk {
                hits += (black_box(walker.step(&index, s.start, s.delta())) != s.start) as u64;
            } else {
                hits += black_box(index.segment_first_hit(black_box(s))).is_some() as u64;
            }
        }
        calls += segs.len() as u64;
    }
    eprintln!(
        "{:.1} ns/query, {:.3} hit rate",
        t.elapsed().as_nanos() as f64 / calls as f64,
        hits as f64 / calls as f64
    );
}
