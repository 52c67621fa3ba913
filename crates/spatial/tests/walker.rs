//! The walker: named regression traces (corner, stairs, fast run at a wall, slide,
//! overhang) and the tunnelling test — many random steps of up to 100 m through a
//! generated city, none ending on the other side of a wall (brute force).

mod common;

use common::Rng;
use meshwalk_geom::Vec3;
use meshwalk_spatial::city::City;
use meshwalk_spatial::{
    CollisionIndex, CollisionOptions, MeshInput, WalkTrace, Walker, WalkerOptions,
};

/// Quads as (positions, indices), two triangles each.
#[derive(Default)]
struct Scene {
    positions: Vec<Vec3>,
    indices: Vec<u32>,
}

impl Scene {
    fn quad(&mut self, a: Vec3, b: Vec3, c: Vec3, d: Vec3) {
        let i = self.positions.len() as u32;
        self.positions.extend_from_slice(&[a, b, c, d]);
        self.indices
            .extend_from_slice(&[i, i + 1, i + 2, i, i + 2, i + 3]);
    }

    /// An axis-aligned box's six faces.
    fn solid(&mut self, min: Vec3, max: Vec3) {
        let p = |x: bool, y: bool, z: bool| {
            Vec3::new(
                if x { max.x } else { min.x },
                if y { max.y } else { min.y },
                if z { max.z } else { min.z },
            )
        };
        let (f, t) = (false, true);
        self.quad(p(f, f, f), p(f, f, t), p(f, t, t), p(f, t, f));
        self.quad(p(t, f, f), p(t, t, f), p(t, t, t), p(t, f, t));
        self.quad(p(f, f, f), p(f, t, f), p(t, t, f), p(t, f, f));
        self.quad(p(f, f, t), p(t, f, t), p(t, t, t), p(f, t, t));
        self.quad(p(f, f, f), p(t, f, f), p(t, f, t), p(f, f, t));
        self.quad(p(f, t, f), p(f, t, t), p(t, t, t), p(t, t, f));
    }

    fn floor(&mut self, half: f32) {
        self.quad(
            Vec3::new(-half, 0.0, -half),
            Vec3::new(-half, 0.0, half),
            Vec3::new(half, 0.0, half),
            Vec3::new(half, 0.0, -half),
        );
    }

    fn index(&self) -> CollisionIndex {
        let input = [MeshInput {
            positions: &self.positions,
            indices: &self.indices,
        }];
        CollisionIndex::build(&input, &CollisionOptions::default()).unwrap()
    }
}

fn walker() -> Walker {
    Walker::new(WalkerOptions::default()).unwrap()
}

const EYE: f32 = 1.7;

#[test]
fn fast_run_at_a_wall_stops_in_front_of_it() {
    // Regression for three.js #21921 (walking through walls at low frame rates):
    //
    //   eye ---- 100 m in one frame ---->|  wall x = 5, 10 cm thick
    let mut s = Scene::default();
    s.floor(200.0);
    s.solid(Vec3::new(5.0, 0.0, -50.0), Vec3::new(5.1, 3.0, 50.0));
    let index = s.index();
    let w = walker();
    for length in [0.5f32, 3.0, 10.0, 100.0] {
        let end = w.step(
            &index,
            Vec3::new(0.0, EYE, 0.0),
            Vec3::new(length, 0.0, 0.0),
        );
        let expected = (5.0 - 0.26f32).min(length);
        assert!((end.x - expected).abs() < 1e-4, "{length}: {end}");
        assert!((end.y - EYE).abs() < 1e-5);
    }
    // And again from where it stopped: it does not creep into the wall.
    let mut p = Vec3::new(0.0, EYE, 0.0);
    for _ in 0..100 {
        p = w.step(&index, p, Vec3::new(0.3, 0.0, 0.0));
    }
    assert!(p.x <= 5.0 - 0.25, "{p}");
}

#[test]
fn diagonal_run_slides_along_the_wall() {
    let mut s = Scene::default();
    s.floor(200.0);
    s.solid(Vec3::new(5.0, 0.0, -50.0), Vec3::new(5.1, 3.0, 50.0));
    let index = s.index();
    let end = walker().step(&index, Vec3::new(4.0, EYE, 0.0), Vec3::new(3.0, 0.0, 3.0));
    assert!((end.x - (5.0 - 0.26)).abs() < 1e-3, "{end}");
    assert!(end.z > 2.5, "kept most of the motion along the wall: {end}");
}

#[test]
fn a_sliver_at_eye_height_pushes_the_walker_out_as_a_plain_wall_does() {
    // A 50 m long, 2 cm high sliver at eye height in the plane x = 5 (the edge of a
    // rail or a window frame, cut as a CAD exporter may), its corner at the middle
    // nearly 180°. Set down 15 cm from it, the walker is pushed out to the radius and
    // skin, straight back. (With the f32 closest point, 0.31 m off along the sliver,
    // it stayed where it was at z = −7.)
    let mut s = Scene::default();
    s.floor(200.0);
    let v = |y: f32, z: f32| Vec3::new(5.0, y, z);
    let i = s.positions.len() as u32;
    s.positions.extend_from_slice(&[
        v(EYE - 0.01, -25.0),
        v(EYE - 0.01, 25.0),
        v(EYE + 0.01, 0.0),
    ]);
    s.indices.extend_from_slice(&[i, i + 1, i + 2]);
    let index = s.index();
    let w = walker();
    for z in [-20.0f32, -7.0, 0.0, 3.0, 12.0] {
        let pushed = w.step(&index, Vec3::new(4.85, EYE, z), Vec3::new(0.0, 0.0, 0.01));
        assert!((pushed.x - (5.0 - 0.26)).abs() < 1e-3, "at z {z}: {pushed}");
        assert!((pushed.z - (z + 0.01)).abs() < 1e-3, "at z {z}: {pushed}");
    }
}

#[test]
fn concave_corner_holds_the_walker_outside_both_walls() {
    //   z
    //   ^   |  wall x = 2
    //   |   |
    //   +---+  wall z = 2       walker runs into the corner from (0, 0)
    let mut s = Scene::default();
    s.floor(50.0);
    s.solid(Vec3::new(2.0, 0.0, -10.0), Vec3::new(2.2, 3.0, 2.2));
    s.solid(Vec3::new(-10.0, 0.0, 2.0), Vec3::new(2.2, 3.0, 2.2));
    let index = s.index();
    let w = walker();
    let mut p = Vec3::new(0.0, EYE, 0.0);
    for i in 0..200 {
        let motion = [
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, 0.2),
            Vec3::new(0.2, 0.0, 1.0),
        ][i % 3];
        let next = w.step(&index, p, motion * 0.7);
        assert!(
            !index.is_blocked(p, next),
            "step {i} crossed a wall: {p} -> {next}"
        );
        p = next;
        assert!(
            p.x <= 2.0 - 0.25 + 1e-4 && p.z <= 2.0 - 0.25 + 1e-4,
            "step {i}: {p}"
        );
    }
    assert!(p.x > 1.6 && p.z > 1.6, "reached the corner: {p}");
}

#[test]
fn stairs_are_climbed_and_a_high_step_is_not() {
    // Ten 18 cm steps, 30 cm deep, rising along +x from x = 1; then a 60 cm ledge.
    let mut s = Scene::default();
    s.floor(50.0);
    for i in 0..10 {
        let x = 1.0 + 0.3 * i as f32;
        s.solid(
            Vec3::new(x, 0.0, -2.0),
            Vec3::new(x + 0.3, 0.18 * (i + 1) as f32, 2.0),
        );
    }
    s.solid(Vec3::new(4.0, 0.0, -2.0), Vec3::new(6.0, 1.8, 2.0));
    s.solid(Vec3::new(6.0, 0.0, -2.0), Vec3::new(7.0, 2.4, 2.0));
    let index = s.index();
    let w = walker();
    let mut p = Vec3::new(0.0, EYE, 0.0);
    let mut trace = vec![p];
    for _ in 0..80 {
        p = w.step(&index, p, Vec3::new(0.1, 0.0, 0.0));
        trace.push(p);
    }
    assert!((p.y - (1.8 + EYE)).abs() < 1e-4, "on the landing: {p}");
    assert!(
        p.x < 6.0 - 0.25 + 1e-4,
        "stopped before the 60 cm ledge: {p}"
    );
    for pair in trace.windows(2) {
        assert!(
            pair[1].y - pair[0].y <= 0.35 + 1e-4,
            "no jump above the step height"
        );
        assert!(
            !index.is_blocked(pair[0], pair[1]),
            "{} -> {}",
            pair[0],
            pair[1]
        );
    }
    // Walking back down: gravity takes it to the floor again.
    for _ in 0..80 {
        p = w.step(&index, p, Vec3::new(-0.1, 0.0, 0.0));
    }
    assert!((p.y - EYE).abs() < 1e-4 && p.x < 1.0, "{p}");
}

#[test]
fn low_ceiling_and_overhang_refuse_the_move() {
    // A slab from 1.0 to 1.2 m: the eye passes over it... no — it is in the body.
    let mut s = Scene::default();
    s.floor(50.0);
    s.solid(Vec3::new(2.0, 1.0, -5.0), Vec3::new(4.0, 1.2, 5.0));
    let index = s.index();
    let w = walker();
    let mut p = Vec3::new(0.0, EYE, 0.0);
    for _ in 0..100 {
        p = w.step(&index, p, Vec3::new(0.1, 0.0, 0.0));
    }
    assert!(p.x < 2.0 + 1e-4, "did not walk into the table: {p}");
}

#[test]
fn walking_off_the_world_is_refused() {
    let mut s = Scene::default();
    s.floor(5.0);
    let index = s.index();
    let p = walker().step(&index, Vec3::new(4.0, EYE, 0.0), Vec3::new(3.0, 0.0, 0.0));
    assert_eq!(p, Vec3::new(4.0, EYE, 0.0));
}

/// What a tunnelling run saw.
#[derive(Debug, Default)]
struct Tally {
    moved: usize,
    refused: usize,
}

/// `steps` random steps (random direction, length log-uniform from 1 cm to 100 m),
/// from a fresh `spawn` point every 100 steps; each step's chord checked against brute
/// force (no wall or floor crossed) and its end by `check_end`.
fn tunnel(
    index: &CollisionIndex,
    steps: usize,
    seed: u64,
    mut spawn: impl FnMut(&mut Rng) -> Vec3,
    check_end: impl Fn(Vec3) -> Result<(), String>,
) -> Tally {
    let w = walker();
    let mut rng = Rng::new(seed);
    let mut p = spawn(&mut rng);
    let mut tally = Tally::default();
    for i in 0..steps {
        if i % 100 == 0 {
            p = spawn(&mut rng);
        }
        let angle = rng.range(0.0, std::f32::consts::TAU);
        let length = 0.01 * 10f32.powf(4.0 * rng.unit());
        let next = w.step(index, p, Vec3::new(angle.cos(), 0.0, angle.sin()) * length);
        assert!(
            index.brute_force_first_hit(p, next - p, 1.0).is_none(),
            "step {i} went through a wall or floor: {p} -> {next}"
        );
        if let Err(e) = check_end(next) {
            panic!("step {i} {p} -> {next}: {e}");
        }
        if next == p {
            tally.refused += 1;
        } else {
            tally.moved += 1;
        }
        p = next;
    }
    tally
}

fn tunnelling(city: &City, steps: usize, seed: u64) -> Tally {
    let index = CollisionIndex::build(&city.inputs(), &CollisionOptions::default()).unwrap();
    let b = city.aabb();
    let street = |rng: &mut Rng| loop {
        let p = Vec3::new(
            rng.range(b.min.x + 1.0, b.max.x - 1.0),
            EYE,
            rng.range(b.min.z + 1.0, b.max.z - 1.0),
        );
        let body = [
            Vec3::ZERO,
            Vec3::X * 0.3,
            Vec3::NEG_X * 0.3,
            Vec3::Z * 0.3,
            Vec3::NEG_Z * 0.3,
        ];
        if body.iter().all(|&o| !city.inside_building(p + o)) {
            return p;
        }
    };
    let tally = tunnel(&index, steps, seed, street, |next| {
        if city.inside_building(next) {
            return Err("ended inside a building".into());
        }
        if (next.y - EYE).abs() >= 1e-3 {
            return Err("left the ground".into());
        }
        Ok(())
    });
    assert!(tally.moved > tally.refused, "{tally:?}");
    tally
}

/// Random steps over collision-world.glb from standing points (a floor under the feet,
/// headroom, no wall within the radius); every end must stand on a floor exactly H_p
/// below the eye (brute force), so nothing ends inside or under a floor.
fn tunnelling_world(index: &CollisionIndex, steps: usize, seed: u64) -> Tally {
    let b = index.bounds();
    let stand = |rng: &mut Rng| loop {
        let x = rng.range(b.min.x, b.max.x);
        let z = rng.range(b.min.z, b.max.z);
        let top = Vec3::new(x, b.max.y, z);
        let Some(floor) =
            index.segment_first_hit(&meshwalk_geom::Segment::new(top, Vec3::new(x, b.min.y, z)))
        else {
            continue;
        };
        if floor.normal.y < 0.7 {
            continue;
        }
        let p = floor.point + Vec3::new(0.0, EYE, 0.0);
        let clear = (0..8).all(|k| {
            let a = k as f32 * std::f32::consts::TAU / 8.0;
            let d = Vec3::new(a.cos(), 0.0, a.sin()) * 0.3;
            !index.is_blocked(p, p + d) && !index.is_blocked(p - Vec3::Y, p - Vec3::Y + d)
        });
        if clear && !index.is_blocked(floor.point + Vec3::Y * 0.05, p + Vec3::Y * 0.05) {
            return p;
        }
    };
    let tally = tunnel(index, steps, seed, stand, |next| {
        let below = index.brute_force_first_hit(next, Vec3::NEG_Y, EYE + 0.01);
        match below {
            Some(h) if (h.distance - EYE).abs() < 1e-3 => Ok(()),
            other => Err(format!("not standing on a floor: {other:?}")),
        }
    });
    assert!(tally.moved > tally.refused, "{tally:?}");
    tally
}

#[test]
fn no_tunnelling_through_a_city() {
    tunnelling(&City::generate(3000, 7), 2500, 7);
}

#[test]
fn no_tunnelling_through_collision_world() {
    if let Some(index) = common::collision_world() {
        tunnelling_world(&index, 1200, 11);
    }
}

/// The full-size run, 1,000,000 steps each through a 20k-triangle city and
/// collision-world.glb: `cargo test --release -p meshwalk-spatial --test walker --
/// --ignored --nocapture` (`MESHWALK_TUNNEL_STEPS` to change the count).
#[test]
#[ignore = "long; run in release"]
fn no_tunnelling_long() {
    let steps = std::env::var("MESHWALK_TUNNEL_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let t = std::time::Instant::now();
    let city = tunnelling(&City::generate(20_000, 8), steps, 8);
    eprintln!(
        "city (20k triangles): {steps} steps, {} moved, {} refused, 0 crossings, {:.1} s",
        city.moved,
        city.refused,
        t.elapsed().as_secs_f64()
    );
    let t = std::time::Instant::now();
    if let Some(index) = common::collision_world() {
        let world = tunnelling_world(&index, steps, 9);
        eprintln!(
            "collision-world ({} triangles): {steps} steps, {} moved, {} refused, 0 crossings, {:.1} s",
            index.triangle_count(),
            world.moved,
            world.refused,
            t.elapsed().as_secs_f64()
        );
    }
}

#[test]
fn grazing_wall_keeps_the_radius() {
    // A long wall at 3° to the walk, closing in from the side: the sweeps along +x never
    // meet it ahead, yet the body must stay r from its plane.
    //
    //   z
    //   ^   ___________-------------   wall, 3° to x
    //   |  eye --> --> --> -->
    let mut s = Scene::default();
    s.floor(200.0);
    let angle = 3f32.to_radians();
    let along = Vec3::new(angle.cos(), 0.0, -angle.sin());
    let a = Vec3::new(-10.0, 0.0, 1.0);
    let b = a + along * 150.0;
    let up = Vec3::new(0.0, 3.0, 0.0);
    s.quad(a, b, b + up, a + up);
    let index = s.index();
    let normal = Vec3::new(angle.sin(), 0.0, angle.cos());
    let distance = |p: Vec3| (p - a).dot(normal).abs();
    let w = walker();
    for (start, stride) in [
        (Vec3::new(-5.0, EYE, 0.3), 0.2f32),
        (Vec3::new(-5.0, EYE, 0.6), 2.0),
    ] {
        let mut p = start;
        for i in 0..40 {
            let next = w.step(&index, p, Vec3::new(stride, 0.0, 0.0));
            assert!(!index.is_blocked(p, next), "step {i} crossed the wall");
            p = next;
            assert!(
                distance(p) >= 0.25 - 1e-4,
                "step {i}: {p} is {} m from the wall",
                distance(p)
            );
        }
        assert!(p.x > start.x + 5.0, "still walks along the wall: {p}");
    }
}

/// The scenes the walk traces name.
fn trace_scene(name: &str) -> CollisionIndex {
    let mut s = Scene::default();
    match name {
        // A wall x = 5, 10 cm thick, 100 m long.
        "wall" => {
            s.floor(200.0);
            s.solid(Vec3::new(5.0, 0.0, -50.0), Vec3::new(5.1, 3.0, 50.0));
        }
        // The concave corner of walls x = 2 and z = 2.
        "corner" => {
            s.floor(50.0);
            s.solid(Vec3::new(2.0, 0.0, -10.0), Vec3::new(2.2, 3.0, 2.2));
            s.solid(Vec3::new(-10.0, 0.0, 2.0), Vec3::new(2.2, 3.0, 2.2));
        }
        // Ten 18 cm steps up along +x from x = 1 to a landing at 1.8 m, then a 60 cm ledge.
        "stairs" => {
            s.floor(50.0);
            for i in 0..10 {
                let x = 1.0 + 0.3 * i as f32;
                s.solid(
                    Vec3::new(x, 0.0, -2.0),
                    Vec3::new(x + 0.3, 0.18 * (i + 1) as f32, 2.0),
                );
            }
            s.solid(Vec3::new(4.0, 0.0, -2.0), Vec3::new(6.0, 1.8, 2.0));
            s.solid(Vec3::new(6.0, 0.0, -2.0), Vec3::new(7.0, 2.4, 2.0));
        }
        other => panic!("unknown trace scene {other}"),
    }
    s.index()
}

/// Replays every trace in tests/traces/ and checks its end bit for bit (and that no
/// frame crossed a wall). Beside each trace lies its scene's collision blob, from which
/// the viewer's tests replay the same trace in WebAssembly (web/tests/unit/replay.test.ts);
/// this test keeps the blobs equal to the scenes. `MESHWALK_BLESS_TRACES=1` rewrites the
/// `end` lines and the blobs instead, after a deliberate change to the walker or the blob.
#[test]
fn walk_replays_match_their_traces() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/traces");
    let bless = std::env::var_os("MESHWALK_BLESS_TRACES").is_some();
    let mut names: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "trace"))
        .collect();
    names.sort();
    assert!(names.len() >= 3, "{names:?}");
    let w = walker();
    for path in names {
        let text = std::fs::read_to_string(&path).unwrap();
        let trace = WalkTrace::parse(&text).unwrap();
        let index = trace_scene(&trace.scene);
        let blob_path = path.with_file_name(format!("{}.collision.bin", trace.scene));
        if bless {
            std::fs::write(&blob_path, index.to_bytes()).unwrap();
        } else {
            let committed = std::fs::read(&blob_path).unwrap_or_default();
            assert!(
                committed == index.to_bytes(),
                "{} is stale: run MESHWALK_BLESS_TRACES=1 cargo test -p meshwalk-spatial --test walker",
                blob_path.display()
            );
        }
        let mut previous = trace.start;
        let end = trace.replay(&w, &index, |eye| {
            assert!(
                !index.is_blocked(previous, eye),
                "{}: {previous} -> {eye} crossed a wall",
                path.display()
            );
            previous = eye;
        });
        // The same replay twice gives the same bits.
        assert_eq!(
            trace
                .replay(&w, &index, |_| {})
                .to_array()
                .map(f32::to_bits),
            end.to_array().map(f32::to_bits)
        );
        if bless {
            let kept: Vec<&str> = text.lines().filter(|l| !l.starts_with("end")).collect();
            let out = format!("{}\nend {} {} {}\n", kept.join("\n"), end.x, end.y, end.z);
            std::fs::write(&path, out).unwrap();
            continue;
        }
        let want = trace.end.expect("trace has an end line");
        assert_eq!(
            end.to_array().map(f32::to_bits),
            want.to_array().map(f32::to_bits),
            "{}: replay ends at {end}, trace says {want}",
            path.display()
        );
    }
}
