//! The collision index against brute-force Möller–Trumbore: random seeded segments
//! (short walker steps near walls, long ones anywhere, some above the height band) and
//! picking rays, on a generated city and on ../shared/models/collision-world.glb.

mod common;

use common::Rng;
use meshwalk_geom::{Ray, Segment, Vec3};
use meshwalk_spatial::city::City;
use meshwalk_spatial::{CollisionIndex, CollisionOptions, Hit, MeshInput};

fn same_hit(got: Option<Hit>, want: Option<Hit>, what: &str) {
    match (got, want) {
        (None, None) => {}
        (Some(g), Some(w)) => {
            let tol = 1e-4 * (1.0 + w.distance);
            assert!(
                (g.distance - w.distance).abs() <= tol,
                "{what}: distance {} vs brute force {}",
                g.distance,
                w.distance
            );
            if (g.object, g.triangle) != (w.object, w.triangle) {
                // Two triangles met at the same distance (a shared edge): equally right.
                assert!(
                    (g.point - w.point).length() <= tol,
                    "{what}: {g:?} vs {w:?}"
                );
            }
        }
        _ => panic!("{what}: {got:?} vs brute force {want:?}"),
    }
}

fn check_segments(
    index: &CollisionIndex,
    rng: &mut Rng,
    count: usize,
    near_wall: impl Fn(&mut Rng) -> Vec3,
) {
    let b = index.bounds();
    for k in 0..count {
        let (start, end) = match k % 4 {
            // A walker step: 5–30 cm at eye height near a wall.
            0 | 1 => {
                let p = near_wall(rng) + Vec3::new(0.0, rng.range(0.2, 1.9), 0.0);
                let dir = Vec3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-0.1, 0.1),
                    rng.range(-1.0, 1.0),
                );
                (p, p + dir.normalize_or(Vec3::X) * rng.range(0.05, 0.3))
            }
            // Anywhere in the scene, any length, including far above the height band.
            2 => (rng.vec3(b.min, b.max), rng.vec3(b.min, b.max)),
            // Vertical: gravity and step-up probes.
            _ => {
                let p = rng.vec3(b.min, b.max);
                (p, p - Vec3::new(0.0, rng.range(0.0, 30.0), 0.0))
            }
        };
        let s = Segment::new(start, end);
        let want = index.brute_force_first_hit(start, end - start, 1.0);
        same_hit(
            index.segment_first_hit(&s),
            want,
            &format!("segment {k} {start} -> {end}"),
        );
        assert_eq!(
            index.is_blocked(start, end),
            want.is_some(),
            "is_blocked {k}"
        );
    }
}

fn check_picks(index: &CollisionIndex, rng: &mut Rng, count: usize) {
    let b = index.bounds();
    for k in 0..count {
        let origin = rng.vec3(b.min, b.max);
        let target = rng.vec3(b.min, b.max);
        let Some(ray) = Ray::new(origin, target - origin) else {
            continue;
        };
        let max_distance = rng.range(1.0, 2.0 * b.diagonal());
        let want = index.brute_force_first_hit(ray.origin, ray.direction, max_distance);
        same_hit(index.pick(&ray, max_distance), want, &format!("pick {k}"));
    }
}

fn near_city_wall(city: &City) -> impl Fn(&mut Rng) -> Vec3 + '_ {
    move |rng: &mut Rng| {
        let o = &city.objects[1 + rng.below(city.objects.len() - 1)];
        let p = o.aabb.min + (o.aabb.max - o.aabb.min) * Vec3::new(rng.unit(), 0.0, rng.unit());
        // Push onto one of the four walls, then 0–40 cm out or in.
        let side = rng.below(4);
        let off = rng.range(-0.4, 0.4);
        match side {
            0 => Vec3::new(o.aabb.min.x + off, 0.0, p.z),
            1 => Vec3::new(o.aabb.max.x + off, 0.0, p.z),
            2 => Vec3::new(p.x, 0.0, o.aabb.min.z + off),
            _ => Vec3::new(p.x, 0.0, o.aabb.max.z + off),
        }
    }
}

#[test]
fn city_segments_and_picks_equal_brute_force() {
    for (seed, target) in [(1u64, 1000usize), (2, 12_000)] {
        let city = City::generate(target, seed);
        let index = CollisionIndex::build(&city.inputs(), &CollisionOptions::default()).unwrap();
        assert_eq!(index.triangle_count(), city.triangle_count());
        let mut rng = Rng::new(seed);
        check_segments(&index, &mut rng, 1500, near_city_wall(&city));
        check_picks(&index, &mut rng, 500);
    }
}

#[test]
fn fixed_cell_sizes_and_height_limits_agree_with_brute_force() {
    let city = City::generate(4000, 9);
    for (cell, limit) in [(0.3f32, 0.5f32), (2.0, 2.0), (7.0, 100.0)] {
        let options = CollisionOptions {
            eye_height_m: limit,
            obstacle_height_m: 0.0,
            cell_size_m: Some(cell),
        };
        let index = CollisionIndex::build(&city.inputs(), &options).unwrap();
        let mut rng = Rng::new(cell.to_bits() as u64);
        check_segments(&index, &mut rng, 800, near_city_wall(&city));
    }
}

/// A corner of a room finely tessellated (5 cm triangles, as an IFC export's frames and
/// rails are): the cell chosen is no smaller than a quarter metre, so the index stays
/// near the size of its triangles (33 bytes a triangle; at the 6 cm cells the triangles
/// asked for, 68, and the shared IFC house took 23 MB for 21,668 triangles), and still
/// answers as brute force does.
#[test]
fn fine_triangles_get_cells_a_walker_needs_not_smaller() {
    let step = 0.05;
    let n = 60;
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    // Three 3 m squares: the floor and two walls, each n × n quads of two triangles.
    let planes: [fn(f32, f32) -> Vec3; 3] = [
        |u, v| Vec3::new(u, 0.0, v),
        |u, v| Vec3::new(u, v, 0.0),
        |u, v| Vec3::new(0.0, v, u),
    ];
    for at in planes {
        let first = positions.len() as u32;
        for i in 0..=n {
            for j in 0..=n {
                positions.push(at(i as f32 * step, j as f32 * step));
            }
        }
        let corner = |i: u32, j: u32| first + i * (n + 1) + j;
        for i in 0..n {
            for j in 0..n {
                let (a, b, c, d) = (
                    corner(i, j),
                    corner(i + 1, j),
                    corner(i, j + 1),
                    corner(i + 1, j + 1),
                );
                indices.extend([a, b, d, a, d, c]);
            }
        }
    }
    let inputs = [MeshInput {
        positions: &positions,
        indices: &indices,
    }];
    let index = CollisionIndex::build(&inputs, &CollisionOptions::default()).unwrap();
    let triangles = indices.len() / 3;
    eprintln!(
        "{triangles} triangles: cell {} m, {} bytes",
        index.cell_size_m(),
        index.memory_bytes()
    );
    assert_eq!(index.cell_size_m(), 0.25);
    assert!(
        index.memory_bytes() < 50 * triangles,
        "{} bytes for {triangles} triangles",
        index.memory_bytes()
    );
    let mut rng = Rng::new(7);
    check_segments(&index, &mut rng, 800, |rng: &mut Rng| {
        Vec3::new(rng.range(0.0, 3.0), 0.0, rng.range(0.0, 0.4))
    });
}

#[test]
fn height_limit_keeps_cells_low() {
    // A 60 m tower indexed only up to H_r: its cells cover the bottom 2.5 m.
    let tall = City::generate(1000, 4);
    assert!(
        tall.objects[1].aabb.max.y > 30.0,
        "seed 4 gives a tall tower"
    );
    let options = CollisionOptions {
        cell_size_m: Some(1.0),
        ..CollisionOptions::default()
    };
    let low = CollisionIndex::build(&tall.inputs(), &options).unwrap();
    let all = CollisionIndex::build(
        &tall.inputs(),
        &CollisionOptions {
            obstacle_height_m: 1000.0,
            ..options
        },
    )
    .unwrap();
    let (low_cells, low_refs) = low.cell_stats();
    let (all_cells, all_refs) = all.cell_stats();
    // The ground's one-layer columns are the same in both; the tower's are not.
    let ground = CollisionIndex::build(&tall.inputs()[..1], &options).unwrap();
    let (ground_cells, ground_refs) = ground.cell_stats();
    let (low_cells, all_cells) = (low_cells - ground_cells, all_cells - ground_cells);
    let (low_refs, all_refs) = (low_refs - ground_refs, all_refs - ground_refs);
    assert!(low_cells * 5 < all_cells, "{low_cells} vs {all_cells}");
    assert!(low_refs * 5 < all_refs, "{low_refs} vs {all_refs}");
    // Yet a segment at the top of the tower is still answered (by the BVH).
    let top = tall.objects[1].aabb.max;
    let inside = Vec3::new(top.x - 1.0, top.y - 1.0, top.z - 1.0);
    let hit = low
        .segment_first_hit(&Segment::new(inside, inside + Vec3::Y * 5.0))
        .unwrap();
    assert!((hit.point.y - top.y).abs() < 1e-3);
    assert_eq!(hit.normal, Vec3::NEG_Y);
}

#[test]
fn hit_names_object_and_triangle() {
    // Two objects: a floor quad and a wall quad at x = 2.
    //
    //      wall (object 1)
    //        |
    //   o----|->      eye ray from x = 0 hits the wall at distance 2
    //  ======|====  floor (object 0)
    let floor = [
        Vec3::new(-5.0, 0.0, -5.0),
        Vec3::new(5.0, 0.0, -5.0),
        Vec3::new(5.0, 0.0, 5.0),
        Vec3::new(-5.0, 0.0, 5.0),
    ];
    let wall = [
        Vec3::new(2.0, 0.0, -5.0),
        Vec3::new(2.0, 3.0, -5.0),
        Vec3::new(2.0, 3.0, 5.0),
        Vec3::new(2.0, 0.0, 5.0),
    ];
    let quad = [0u32, 1, 2, 0, 2, 3];
    let inputs = [
        MeshInput {
            positions: &floor,
            indices: &quad,
        },
        MeshInput {
            positions: &wall,
            indices: &quad,
        },
    ];
    let index = CollisionIndex::build(&inputs, &CollisionOptions::default()).unwrap();
    let ray = Ray::new(Vec3::new(0.0, 1.7, 1.0), Vec3::X).unwrap();
    let hit = index.pick(&ray, 100.0).unwrap();
    assert_eq!(hit.object, 1);
    assert_eq!(
        hit.triangle, 1,
        "z = 1 is in the second half of the wall quad"
    );
    assert!((hit.distance - 2.0).abs() < 1e-6);
    assert_eq!(hit.normal, Vec3::NEG_X);
    let down = index
        .segment_first_hit(&Segment::new(
            Vec3::new(0.0, 1.7, 0.0),
            Vec3::new(0.0, -1.0, 0.0),
        ))
        .unwrap();
    assert_eq!(down.object, 0);
    assert!((down.distance - 1.7).abs() < 1e-6);
    assert!(index.is_blocked(Vec3::new(1.9, 1.0, 0.0), Vec3::new(2.1, 1.0, 0.0)));
    assert!(!index.is_blocked(Vec3::new(1.0, 1.0, 0.0), Vec3::new(1.9, 1.0, 0.0)));
    assert!(index.pick(&ray, 1.5).is_none(), "beyond max_distance");
}

#[test]
fn pick_near_forgives_a_fingertip() {
    // A 0.2 m pole 10 m ahead, and a ray passing 0.3 m beside it: 1.7° off.
    let pole: Vec<Vec3> = [(-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)]
        .iter()
        .flat_map(|&(x, z)| [Vec3::new(x, 0.0, z - 10.0), Vec3::new(x, 3.0, z - 10.0)])
        .collect();
    let sides = [
        0u32, 2, 3, 0, 3, 1, 2, 4, 5, 2, 5, 3, 4, 6, 7, 4, 7, 5, 6, 0, 1, 6, 1, 7,
    ];
    let inputs = [MeshInput {
        positions: &pole,
        indices: &sides,
    }];
    let index = CollisionIndex::build(&inputs, &CollisionOptions::default()).unwrap();
    let ray = Ray::new(Vec3::new(0.4, 1.5, 0.0), Vec3::NEG_Z).unwrap();
    assert!(index.pick(&ray, 100.0).is_none());
    let hit = index.pick_near(&ray, 0.05, 100.0).unwrap();
    assert_eq!(hit.object, 0);
    assert!((hit.point.x - 0.1).abs() < 1e-4, "{:?}", hit.point);
    assert!(
        index.pick_near(&ray, 0.01, 100.0).is_none(),
        "1.7° is outside a 0.57° cone"
    );
    let straight = Ray::new(Vec3::new(0.0, 1.5, 0.0), Vec3::NEG_Z).unwrap();
    assert_eq!(
        index.pick_near(&straight, 0.05, 100.0),
        index.pick(&straight, 100.0)
    );
}

#[test]
fn collision_world_equals_brute_force() {
    let Some(index) = common::collision_world() else {
        return;
    };
    eprintln!(
        "collision-world: {} triangles, cell {:.2} m, {:?} cells/refs",
        index.triangle_count(),
        index.cell_size_m(),
        index.cell_stats()
    );
    let mut rng = Rng::new(42);
    let b = index.bounds();
    check_segments(&index, &mut rng, 1500, |rng: &mut Rng| {
        rng.vec3(b.min, b.max)
    });
    check_picks(&index, &mut rng, 500);
}

#[test]
fn blob_round_trips() {
    for target in [1000usize, 8000] {
        let city = City::generate(target, 3);
        let index = CollisionIndex::build(&city.inputs(), &CollisionOptions::default()).unwrap();
        let bytes = index.to_bytes();
        assert_eq!(CollisionIndex::from_bytes(&bytes).unwrap(), index);
    }
    let empty = CollisionIndex::build(&[], &CollisionOptions::default()).unwrap();
    assert_eq!(
        CollisionIndex::from_bytes(&empty.to_bytes()).unwrap(),
        empty
    );
    assert!(empty
        .segment_first_hit(&Segment::new(Vec3::ZERO, Vec3::ONE))
        .is_none());
}

#[test]
fn corrupted_blobs_are_rejected_without_panic() {
    use meshwalk_spatial::BlobError;
    let city = City::generate(1000, 5);
    let index = CollisionIndex::build(&city.inputs(), &CollisionOptions::default()).unwrap();
    let bytes = index.to_bytes();
    assert!(matches!(
        CollisionIndex::from_bytes(b"MWOC\x01\0\0\0"),
        Err(BlobError::BadMagic { .. })
    ));
    for cut in [0, 5, 8, 40, bytes.len() / 3, bytes.len() - 1] {
        assert!(
            CollisionIndex::from_bytes(&bytes[..cut]).is_err(),
            "cut at {cut}"
        );
    }
    let mut rng = Rng::new(99);
    let b = index.bounds();
    let mut rejected = 0;
    for _ in 0..400 {
        let mut blob = bytes.clone();
        for _ in 0..1 + rng.below(3) {
            let at = 8 + rng.below(blob.len() - 8);
            blob[at] ^= 1 << rng.below(8);
        }
        match CollisionIndex::from_bytes(&blob) {
            // Accepted flips (inside a coordinate, say) must still answer safely.
            Ok(i) => {
                for _ in 0..20 {
                    let (p, q) = (rng.vec3(b.min, b.max), rng.vec3(b.min, b.max));
                    let _ = i.segment_first_hit(&Segment::new(p, q));
                    if let Some(ray) = Ray::new(p, q - p) {
                        let _ = i.pick_near(&ray, 0.05, 100.0);
                    }
                }
            }
            Err(_) => rejected += 1,
        }
    }
    assert!(rejected > 20, "{rejected}");
}

/// The one segment of the bench's 20,000 at 100k triangles on which meshwalk and parry3d
/// disagreed. It starts exactly on the +z wall of building 30 (z = 107.1856, the
/// bench's 0–50 cm offset rounding to nothing) and goes into the building. The closed
/// segment meets the wall at its start, so the hit at distance 0 is right: parry3d's
/// triangle test picks its barycentric branch by the sign of the origin's plane
/// distance, which is exactly 0 here, and for a ray along +normal it then rejects the
/// hit. Brute force agrees with the index; the bench now settles each disagreement
/// with an f64 reference instead of counting it against meshwalk.
#[test]
fn parry_disagreement_at_100k_segment_starting_on_a_wall() {
    let start = Vec3::new(164.80809, 1.7, 107.1856);
    let end = Vec3::new(164.84279, 1.7, 107.09181);
    // Triangle 1185 of building 30 in `City::generate(100_000, 1)`.
    let wall = [
        Vec3::new(164.36617, 0.0, 107.1856),
        Vec3::new(165.18968, 4.17393, 107.1856),
        Vec3::new(165.18968, 0.0, 107.1856),
    ];
    let indices = [0u32, 1, 2];
    let input = [MeshInput {
        positions: &wall,
        indices: &indices,
    }];
    let index = CollisionIndex::build(&input, &CollisionOptions::default()).unwrap();
    let hit = index
        .segment_first_hit(&Segment::new(start, end))
        .expect("a segment starting on a wall and entering it is blocked at once");
    assert_eq!(hit.distance, 0.0);
    assert!(index.is_blocked(start, end));
    // Either way through the plane, from exactly on it: hit at the start (walls are
    // two-sided and closed).
    let out = Vec3::new(164.84279, 1.7, 107.27939);
    assert_eq!(
        index
            .segment_first_hit(&Segment::new(start, out))
            .map(|h| h.distance),
        Some(0.0)
    );

    // And in the city itself, against brute force.
    let city = City::generate(100_000, 1);
    let index = CollisionIndex::build(&city.inputs(), &CollisionOptions::default()).unwrap();
    let got = index.segment_first_hit(&Segment::new(start, end));
    same_hit(
        got,
        index.brute_force_first_hit(start, end - start, 1.0),
        "100k city",
    );
    let got = got.unwrap();
    assert_eq!((got.object, got.triangle, got.distance), (30, 1185, 0.0));
}
