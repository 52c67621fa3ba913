//! The benchmark table, printed: one collision check (a 10 cm walker segment at
//! eye height near a wall) on generated cities of 1k … 1M triangles by brute-force
//! Möller–Trumbore, meshwalk's index and parry3d's `TriMesh::cast_local_ray`; a full
//! walker step; picking rays; index build time and memory; frustum culling of 1k / 10k
//! / 100k objects by the octree against a structure-of-arrays loop.
//!
//! `cargo bench -p meshwalk-spatial --bench spatial` (add `-- quick` for 1k/10k/100k
//! only, `-- 1m` or `-- 10m` for one large city; `-- collision` skips culling).

use std::hint::black_box;
use std::time::{Duration, Instant};

use meshwalk_geom::{look_at_rh, perspective_rh_gl, Aabb, DepthRange, Frustum, Ray, Segment, Vec3};
use meshwalk_spatial::city::City;
use meshwalk_spatial::{
    CollisionIndex, CollisionOptions, LinearOctree, Octree, OctreeOptions, Walker, WalkerOptions,
};
use parry3d::query::RayCast;

struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }
}

/// CPU time of this thread, seconds: on a shared, loaded machine the wall clock also
/// counts other processes' time slices.
fn thread_cpu_s() -> f64 {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::ThreadCPUTime);
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// Mean ns per call of `f` over `items`, repeated for at least `budget`.
fn mean_ns<T>(items: &[T], budget: Duration, mut f: impl FnMut(&T)) -> f64 {
    let start = Instant::now();
    let mut calls = 0u64;
    while start.elapsed() < budget || calls == 0 {
        for item in items {
            f(item);
        }
        calls += items.len() as u64;
    }
    start.elapsed().as_nanos() as f64 / calls as f64
}

/// ns per call of each of two workloads: the median over batches of 64 consecutive
/// items, the two measured in alternation (ten rounds each of `budget / 10`), so that a
/// stretch of load from other processes falls on both — on a shared machine a plain
/// mean is not robust.
fn paired_batch_median_ns<A, B>(
    a: &[A],
    mut fa: impl FnMut(&A),
    b: &[B],
    mut fb: impl FnMut(&B),
    budget: Duration,
) -> (f64, f64) {
    let (mut ta, mut tb) = (Vec::new(), Vec::new());
    let round = budget / 10;
    for _ in 0..10 {
        for (times, run) in [(&mut ta, 0), (&mut tb, 1)] {
            let start = Instant::now();
            while start.elapsed() < round {
                let n = if run == 0 { a.len() } else { b.len() };
                for c in (0..n).step_by(64) {
                    let t = Instant::now();
                    let end = (c + 64).min(n);
                    if run == 0 {
                        a[c..end].iter().for_each(&mut fa);
                    } else {
                        b[c..end].iter().for_each(&mut fb);
                    }
                    times.push(t.elapsed().as_nanos() as f64 / (end - c) as f64);
                }
            }
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    (median(&mut ta), median(&mut tb))
}

/// Median ns of single calls.
fn median_ns<T>(items: &[T], mut f: impl FnMut(&T)) -> f64 {
    let mut times: Vec<u64> = items
        .iter()
        .map(|item| {
            let t = Instant::now();
            f(item);
            t.elapsed().as_nanos() as u64
        })
        .collect();
    times.sort_unstable();
    times[times.len() / 2] as f64
}

/// Walker segments: a point 0–50 cm from a random building wall at eye height, 10 cm
/// in a random horizontal direction.
fn wall_segments(city: &City, n: usize, rng: &mut Rng) -> Vec<Segment> {
    (0..n)
        .map(|_| {
            let o = &city.objects[1
                + (rng.unit() * (city.objects.len() - 1) as f32) as usize
                    % (city.objects.len() - 1)];
            let (a, b) = (o.aabb.min, o.aabb.max);
            let (u, off) = (rng.unit(), rng.range(0.0, 0.5));
            let p = match (rng.unit() * 4.0) as u32 {
                0 => Vec3::new(a.x - off, 1.7, a.z + u * (b.z - a.z)),
                1 => Vec3::new(b.x + off, 1.7, a.z + u * (b.z - a.z)),
                2 => Vec3::new(a.x + u * (b.x - a.x), 1.7, a.z - off),
                _ => Vec3::new(a.x + u * (b.x - a.x), 1.7, b.z + off),
            };
            let angle = rng.range(0.0, std::f32::consts::TAU);
            Segment::new(p, p + Vec3::new(angle.cos(), 0.0, angle.sin()) * 0.1)
        })
        .collect()
}

fn to_parry(v: Vec3) -> parry3d::math::Vector {
    parry3d::math::Vector::new(v.x, v.y, v.z)
}

/// The first hit of `s` by Möller–Trumbore in f64 on every triangle of the city,
/// without slack: the reference that settles a disagreement.
fn f64_first_hit(city: &City, s: &Segment) -> Option<f64> {
    let v = |p: Vec3| [p.x as f64, p.y as f64, p.z as f64];
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let (o, d) = (v(s.start), sub(v(s.end), v(s.start)));
    let mut best: Option<f64> = None;
    for obj in &city.objects {
        for t in obj.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| v(obj.positions[t[k] as usize]));
            let (e1, e2) = (sub(b, a), sub(c, a));
            let p = cross(d, e2);
            let det = dot(p, e1);
            if det == 0.0 {
                continue;
            }
            let tv = sub(o, a);
            let u = dot(tv, p) / det;
            let q = cross(tv, e1);
            let w = dot(d, q) / det;
            let tt = dot(e2, q) / det;
            if u >= 0.0 && w >= 0.0 && u + w <= 1.0 && (0.0..=1.0).contains(&tt) {
                best = Some(best.map_or(tt, |x: f64| x.min(tt)));
            }
        }
    }
    best
}

fn collision_table(sizes: &[usize]) {
    println!("## One collision check, generated city (ns/query; ratios vs meshwalk)\n");
    println!("| triangles | brute force | meshwalk segment | parry3d cast_local_ray | brute/meshwalk | parry/meshwalk | walker step median | pick median meshwalk / parry3d | build ms meshwalk / parry3d (wall; thread CPU) | build s per M tri (wall; CPU) | index / mesh MB | index/mesh | index B/tri | cells, refs |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for &target in sizes {
        let city = City::generate(target, 1);
        let tris = city.triangle_count();
        let inputs = city.inputs();
        let t = Instant::now();
        let cpu = thread_cpu_s();
        let index = CollisionIndex::build(&inputs, &CollisionOptions::default()).unwrap();
        let build_cpu_ms = (thread_cpu_s() - cpu) * 1e3;
        let build_ms = t.elapsed().as_secs_f64() * 1e3;
        let mut vertices = Vec::new();
        let mut indices = Vec::new();
        for o in &city.objects {
            let base = vertices.len() as u32;
            vertices.extend(o.positions.iter().map(|&p| to_parry(p)));
            indices.extend(
                o.indices
                    .chunks_exact(3)
                    .map(|t| [base + t[0], base + t[1], base + t[2]]),
            );
        }
        let mesh_bytes: usize = city
            .objects
            .iter()
            .map(|o| o.positions.len() * 12 + o.indices.len() * 4)
            .sum();
        let t = Instant::now();
        let cpu = thread_cpu_s();
        let parry_mesh = parry3d::shape::TriMesh::new(vertices, indices).unwrap();
        let parry_build_cpu_ms = (thread_cpu_s() - cpu) * 1e3;
        let parry_build_ms = t.elapsed().as_secs_f64() * 1e3;

        let mut rng = Rng(0x1234_5678_9abc_def1 ^ target as u64);
        let segments = wall_segments(&city, 20_000, &mut rng);
        let rays: Vec<parry3d::query::Ray> = segments
            .iter()
            .map(|s| parry3d::query::Ray::new(to_parry(s.start), to_parry(s.delta())))
            .collect();
        let (ours, parry) = paired_batch_median_ns(
            &segments,
            |s| {
                black_box(index.segment_first_hit(black_box(s)));
            },
            &rays,
            |r| {
                black_box(parry_mesh.cast_local_ray(black_box(r), 1.0, true));
            },
            Duration::from_millis(600),
        );
        // Same answers (hit or not, and where) on every segment; where meshwalk and
        // parry3d differ, an f64 brute force says which is right.
        let (mut disagree, mut ours_wrong) = (0, 0);
        let same = |a: Option<f32>, b: Option<f32>| match (a, b) {
            (Some(x), Some(y)) => (x - y).abs() < 1e-3,
            (None, None) => true,
            _ => false,
        };
        for (s, r) in segments.iter().zip(&rays) {
            let a = index.segment_first_hit(s).map(|h| h.distance / s.length());
            let b = parry_mesh.cast_local_ray(r, 1.0, true);
            if !same(a, b) {
                disagree += 1;
                let exact = f64_first_hit(&city, s).map(|t| t as f32);
                if !same(a, exact) {
                    ours_wrong += 1;
                    eprintln!(
                        "meshwalk differs from f64 on {s:?}: {a:?} vs {exact:?} (parry3d {b:?})"
                    );
                }
            }
        }
        let brute_n = (2_000_000 / tris).clamp(3, 2000);
        let brute = mean_ns(&segments[..brute_n], Duration::from_millis(200), |s| {
            black_box(index.brute_force_first_hit(s.start, s.delta(), 1.0));
        });
        let walker = Walker::new(WalkerOptions::default()).unwrap();
        let motions: Vec<(Vec3, Vec3)> = segments.iter().map(|s| (s.start, s.delta())).collect();
        let step = median_ns(&motions, |(p, m)| {
            black_box(walker.step(&index, *p, *m));
        });
        let b = index.bounds();
        let picks: Vec<Ray> = (0..20_000)
            .filter_map(|_| {
                let o = Vec3::new(
                    rng.range(b.min.x, b.max.x),
                    1.7,
                    rng.range(b.min.z, b.max.z),
                );
                let a = rng.range(0.0, std::f32::consts::TAU);
                Ray::new(o, Vec3::new(a.cos(), rng.range(-0.3, 0.1), a.sin()))
            })
            .collect();
        let pick = median_ns(&picks, |r| {
            black_box(index.pick(r, 1e4));
        });
        let parry_picks: Vec<parry3d::query::Ray> = picks
            .iter()
            .map(|r| parry3d::query::Ray::new(to_parry(r.origin), to_parry(r.direction)))
            .collect();
        let parry_pick = median_ns(&parry_picks, |r| {
            black_box(parry_mesh.cast_local_ray(r, 1e4, true));
        });
        let (cells, refs) = index.cell_stats();
        println!(
            "| {tris} | {brute:.0} | {ours:.0} | {parry:.0} | {:.0} | {:.2} | {step:.0} | {pick:.0} / {parry_pick:.0} | {build_ms:.1} / {parry_build_ms:.1}; {build_cpu_ms:.1} / {parry_build_cpu_ms:.1} | {:.3}; {:.3} | {:.1} / {:.1} | {:.2} | {:.1} | {cells}, {refs} |{}",
            brute / ours,
            parry / ours,
            build_ms / 1e3 / (tris as f64 / 1e6),
            build_cpu_ms / 1e3 / (tris as f64 / 1e6),
            index.memory_bytes() as f64 / 1e6,
            mesh_bytes as f64 / 1e6,
            index.memory_bytes() as f64 / mesh_bytes as f64,
            index.memory_bytes() as f64 / tris as f64,
            if disagree > 0 {
                format!(" {disagree} answers differ from parry3d ({ours_wrong} where meshwalk differs from an f64 brute force)")
            } else {
                String::new()
            },
        );
    }
    println!();
}

fn city_objects(n: usize, rng: &mut Rng) -> Vec<Aabb> {
    // About 30 m of city per sqrt(object): lamps, benches, buildings.
    let size = 30.0 * (n as f32).sqrt();
    (0..n)
        .map(|_| {
            let c = Vec3::new(rng.range(0.0, size), 0.0, rng.range(0.0, size));
            let h = if rng.unit() < 0.7 {
                Vec3::new(
                    rng.range(0.2, 2.0),
                    rng.range(0.5, 3.0),
                    rng.range(0.2, 2.0),
                )
            } else {
                Vec3::new(
                    rng.range(4.0, 12.0),
                    rng.range(5.0, 30.0),
                    rng.range(4.0, 12.0),
                )
            };
            Aabb::new(
                c - Vec3::new(h.x, 0.0, h.z),
                c + Vec3::new(h.x, 2.0 * h.y, h.z),
            )
        })
        .collect()
}

fn culling_table() {
    println!("## Frustum culling, street-level views (µs/frame)\n");
    println!("| objects | visible | SoA brute force | linear octree | speed-up | linked octree |");
    println!("|---:|---:|---:|---:|---:|---:|");
    for n in [1_000usize, 10_000, 100_000] {
        let mut rng = Rng(0xfeed_beef ^ n as u64);
        let boxes = city_objects(n, &mut rng);
        let tree = Octree::build(&boxes, OctreeOptions::default()).unwrap();
        let linear = LinearOctree::from_octree(&tree);
        let size = 30.0 * (n as f32).sqrt();
        let frusta: Vec<Frustum> = (0..64)
            .map(|_| {
                let eye = Vec3::new(rng.range(0.0, size), 1.7, rng.range(0.0, size));
                let a = rng.range(0.0, std::f32::consts::TAU);
                let vp = perspective_rh_gl(1.0, 0.5, 0.1, 0.25 * size + 300.0)
                    * look_at_rh(eye, eye + Vec3::new(a.cos(), 0.0, a.sin()), Vec3::Y);
                Frustum::from_view_projection(vp, DepthRange::NegativeOneToOne).unwrap()
            })
            .collect();
        // Structure of arrays: centre and half extent per axis.
        let (cx, cy, cz): (Vec<f32>, Vec<f32>, Vec<f32>) = (
            boxes.iter().map(|b| b.center().x).collect(),
            boxes.iter().map(|b| b.center().y).collect(),
            boxes.iter().map(|b| b.center().z).collect(),
        );
        let (hx, hy, hz): (Vec<f32>, Vec<f32>, Vec<f32>) = (
            boxes.iter().map(|b| 0.5 * (b.max.x - b.min.x)).collect(),
            boxes.iter().map(|b| 0.5 * (b.max.y - b.min.y)).collect(),
            boxes.iter().map(|b| 0.5 * (b.max.z - b.min.z)).collect(),
        );
        let mut out = Vec::with_capacity(n);
        let mut soa_out: Vec<u32> = Vec::with_capacity(n);
        let mut octree_out: Vec<u32> = Vec::with_capacity(n);
        let (soa, ours) = paired_batch_median_ns(
            &frusta,
            |f| {
                soa_out.clear();
                for i in 0..n {
                    let mut inside = true;
                    for p in &f.planes {
                        let d = p.normal.x * cx[i] + p.normal.y * cy[i] + p.normal.z * cz[i] + p.d;
                        let r = p.normal.x.abs() * hx[i]
                            + p.normal.y.abs() * hy[i]
                            + p.normal.z.abs() * hz[i];
                        if d + r < 0.0 {
                            inside = false;
                            break;
                        }
                    }
                    if inside {
                        soa_out.push(i as u32);
                    }
                }
                black_box(&soa_out);
            },
            &frusta,
            |f| {
                linear.cull(f, &mut octree_out);
                black_box(&octree_out);
            },
            Duration::from_millis(600),
        );
        let mut expected = 0usize;
        for f in &frusta {
            linear.cull(f, &mut out);
            expected += out.len();
        }
        let linked = mean_ns(&frusta, Duration::from_millis(300), |f| {
            tree.cull(f, &mut out);
            black_box(&out);
        });
        println!(
            "| {n} | {:.1} % | {:.1} | {:.1} | {:.1}× | {:.1} |",
            100.0 * expected as f64 / (frusta.len() * n) as f64,
            soa / 1e3,
            ours / 1e3,
            soa / ours,
            linked / 1e3
        );
    }
    println!();
}

fn main() {
    let arg = |name: &str| std::env::args().any(|a| a == name);
    let sizes: &[usize] = if arg("quick") {
        &[1_000, 10_000, 100_000]
    } else if arg("1m") {
        &[1_000_000]
    } else if arg("10m") {
        &[10_000_000]
    } else {
        &[1_000, 2_000, 5_000, 10_000, 20_000, 100_000, 1_000_000]
    };
    collision_table(sizes);
    if !arg("collision") {
        culling_table();
    }
}
