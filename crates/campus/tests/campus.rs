//! The demo campus's promises, checked on a reduced-detail campus (fast in debug);
//! the default-detail figures (Library triangles, campus total, time) are `#[ignore]`d
//! tests to run in release: `cargo test -p meshwalk-campus --release -- --ignored`.

use std::collections::HashMap;
use std::sync::OnceLock;
use std::time::Instant;

use meshwalk_campus::{generate, kind, Campus, CampusOptions, DEFAULT_SEED, EYE_HEIGHT_M};
use meshwalk_geom::Vec3;
use meshwalk_mesh::{topology_stats, IndexedMesh, Object};

/// Buildings keep their layout at any detail; frames appear from ½ up.
const SMALL: CampusOptions = CampusOptions {
    seed: DEFAULT_SEED,
    detail: 0.05,
};

fn small() -> &'static Campus {
    static CAMPUS: OnceLock<Campus> = OnceLock::new();
    CAMPUS.get_or_init(|| generate(&SMALL))
}

fn of_kind<'a>(campus: &'a Campus, wanted: &'a str) -> impl Iterator<Item = &'a Object> + 'a {
    campus
        .scene
        .objects
        .iter()
        .filter(move |o| o.properties.get("kind").map(String::as_str) == Some(wanted))
}

fn mesh_bytes(campus: &Campus) -> Vec<u8> {
    let mut bytes = Vec::new();
    for object in &campus.scene.objects {
        bytes.extend(object.name.as_bytes());
        for p in &object.mesh.positions {
            bytes.extend(p.to_array().iter().flat_map(|c| c.to_le_bytes()));
        }
        bytes.extend(object.mesh.indices.iter().flat_map(|i| i.to_le_bytes()));
    }
    bytes
}

#[test]
fn two_generations_give_identical_bytes() {
    let again = generate(&SMALL);
    assert_eq!(mesh_bytes(small()), mesh_bytes(&again));
    assert_eq!(small().scene, again.scene);
}

#[test]
fn another_seed_moves_the_trees_but_not_the_buildings() {
    let other = generate(&CampusOptions { seed: 7, ..SMALL });
    let trees = |c: &Campus| {
        of_kind(c, kind::TREES)
            .flat_map(|o| o.mesh.positions.clone())
            .collect::<Vec<_>>()
    };
    assert_ne!(trees(small()), trees(&other));
    let library = |c: &Campus| {
        c.scene
            .objects
            .iter()
            .find(|o| o.name == "Library")
            .cloned()
    };
    assert_eq!(library(small()), library(&other));
}

#[test]
fn the_library_and_eleven_more_buildings_have_names_and_descriptions() {
    let buildings: Vec<&Object> = of_kind(small(), kind::BUILDING).collect();
    let names: Vec<&str> = buildings.iter().map(|o| o.name.as_str()).collect();
    for expected in [
        "Library",
        "Teaching Building A",
        "Teaching Building B",
        "Teaching Building C",
        "Laboratory",
        "Dormitory 1",
        "Dormitory 2",
        "Dormitory 3",
        "Gymnasium",
        "Canteen",
        "Administration",
        "Student Centre",
    ] {
        assert!(
            names.contains(&expected),
            "{expected} missing from {names:?}"
        );
    }
    assert_eq!(buildings.len(), 12);
    for b in &buildings {
        let description = b.description.as_deref().unwrap_or("");
        assert!(description.len() > 20, "{}: {description:?}", b.name);
        assert!(b.properties.contains_key("storeys"), "{}", b.name);
    }
    let library = buildings.iter().find(|o| o.name == "Library").unwrap();
    assert!(library
        .description
        .as_deref()
        .unwrap()
        .contains("open 8:00–22:00"));
    // Every object says what it is.
    for o in &small().scene.objects {
        assert!(
            o.properties.contains_key("kind") && o.description.is_some(),
            "{}",
            o.name
        );
    }
}

#[test]
fn every_mesh_and_the_scene_validate() {
    let scene = &small().scene;
    for object in &scene.objects {
        assert_eq!(object.mesh.validate(), Ok(()), "{}", object.name);
        assert!(object.mesh.triangle_count() > 0, "{} is empty", object.name);
        let normals = object.mesh.normals.as_ref().expect("normals");
        assert!(
            normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-4),
            "{}",
            object.name
        );
    }
    assert_eq!(scene.validate(), Ok(()));
    assert_eq!(scene.origin, meshwalk_geom::DVec3::ZERO);
}

/// Twice the signed volume sum, and whether every welded edge is used once in each
/// direction (closed and consistently oriented).
fn volume_and_orientation(mesh: &IndexedMesh) -> (f64, bool) {
    let key = |p: Vec3| p.to_array().map(|c| (c + 0.0).to_bits());
    let mut directed: HashMap<([u32; 3], [u32; 3]), u32> = HashMap::new();
    let mut volume = 0.0;
    for t in mesh.triangles() {
        let p = t.map(|i| mesh.positions[i as usize]);
        volume += f64::from(p[0].dot(p[1].cross(p[2]))) / 6.0;
        for k in 0..3 {
            *directed
                .entry((key(p[k]), key(p[(k + 1) % 3])))
                .or_default() += 1;
        }
    }
    let oriented = directed
        .iter()
        .all(|(&(a, b), &n)| n == 1 && directed.get(&(b, a)) == Some(&1));
    (volume, oriented)
}

#[test]
fn buildings_and_stairs_are_closed_outward_solids() {
    let closed = of_kind(small(), kind::BUILDING).chain(of_kind(small(), kind::STAIRS));
    let mut checked = 0;
    for object in closed {
        let stats = topology_stats(&object.mesh);
        assert_eq!(stats.boundary_edges, 0, "{}: {stats:?}", object.name);
        assert_eq!(stats.non_manifold_edges, 0, "{}: {stats:?}", object.name);
        assert_eq!(stats.degenerate_triangles, 0, "{}: {stats:?}", object.name);
        let (volume, oriented) = volume_and_orientation(&object.mesh);
        assert!(
            oriented,
            "{}: an edge is not matched by its reverse",
            object.name
        );
        assert!(volume > 0.0, "{}: volume {volume}", object.name);
        checked += 1;
    }
    assert_eq!(checked, 12 + 13);
}

#[test]
fn framed_windows_keep_buildings_closed() {
    // At detail ½ windows get frames: more shells, still all closed.
    let campus = generate(&CampusOptions {
        detail: 0.5,
        ..SMALL
    });
    let dormitory = campus
        .scene
        .objects
        .iter()
        .find(|o| o.name == "Dormitory 1")
        .unwrap();
    let stats = topology_stats(&dormitory.mesh);
    assert_eq!(
        (stats.boundary_edges, stats.non_manifold_edges),
        (0, 0),
        "{stats:?}"
    );
    let small_dormitory = small()
        .scene
        .objects
        .iter()
        .find(|o| o.name == "Dormitory 1")
        .unwrap();
    assert!(dormitory.mesh.triangle_count() > 2 * small_dormitory.mesh.triangle_count());
}

/// Heights of a flight's up-facing faces, lowest first, and each level's bounds.
fn levels(mesh: &IndexedMesh) -> Vec<(f32, Vec3, Vec3)> {
    let mut levels: Vec<(f32, Vec3, Vec3)> = Vec::new();
    for t in mesh.triangles() {
        let p = t.map(|i| mesh.positions[i as usize]);
        let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
        if n.y < 0.99 {
            continue;
        }
        let (lo, hi) = (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
        match levels.iter_mut().find(|l| (l.0 - p[0].y).abs() < 0.005) {
            Some(level) => {
                level.1 = level.1.min(lo);
                level.2 = level.2.max(hi);
            }
            None => levels.push((p[0].y, lo, hi)),
        }
    }
    levels.sort_by(|a, b| a.0.total_cmp(&b.0));
    levels
}

#[test]
fn stairs_have_low_risers_and_deep_treads() {
    let flights: Vec<&Object> = of_kind(small(), kind::STAIRS).collect();
    assert!(flights.iter().any(|o| o.name == "Terrace steps"));
    assert!(flights.iter().any(|o| o.name == "Library entrance steps"));
    for flight in flights {
        let levels = levels(&flight.mesh);
        assert!(levels.len() >= 2, "{}: {levels:?}", flight.name);
        let mut below = 0.0;
        for &(y, lo, hi) in &levels {
            assert!(
                y - below <= 0.17,
                "{}: riser {} at {y}",
                flight.name,
                y - below
            );
            let depth = (hi - lo).x.min((hi - lo).z);
            assert!(depth >= 0.28, "{}: tread {depth} at {y}", flight.name);
            below = y;
        }
        let riser: f32 = flight.properties["riser_m"].parse().unwrap();
        assert!(riser <= 0.17);
    }
}

/// The highest up-facing triangle under (x, z) below `ceiling`, with its object.
fn ground_under(campus: &Campus, x: f32, z: f32, ceiling: f32) -> Option<(f32, &Object)> {
    let mut best: Option<(f32, &Object)> = None;
    for object in &campus.scene.objects {
        let bounds = object.world_aabb();
        if x < bounds.min.x || x > bounds.max.x || z < bounds.min.z || z > bounds.max.z {
            continue;
        }
        for t in object.mesh.triangles() {
            let [a, b, c] = t.map(|i| object.mesh.positions[i as usize]);
            let n = (b - a).cross(c - a);
            if n.y <= 0.0 {
                continue;
            }
            // Barycentric coordinates of (x, z) in the triangle's xz projection.
            let d = (b.x - a.x) * (c.z - a.z) - (c.x - a.x) * (b.z - a.z);
            let u = ((x - a.x) * (c.z - a.z) - (c.x - a.x) * (z - a.z)) / d;
            let v = ((b.x - a.x) * (z - a.z) - (x - a.x) * (b.z - a.z)) / d;
            if u < 0.0 || v < 0.0 || u + v > 1.0 {
                continue;
            }
            let y = a.y + u * (b.y - a.y) + v * (c.y - a.y);
            if y <= ceiling && best.is_none_or(|(h, _)| y > h) {
                best = Some((y, object));
            }
        }
    }
    best
}

#[test]
fn the_walker_starts_on_open_paving_outside_every_building() {
    let campus = small();
    let spawn = campus.spawn.as_vec3();
    for building in of_kind(campus, kind::BUILDING) {
        let b = building.world_aabb();
        let inside =
            spawn.x >= b.min.x && spawn.x <= b.max.x && spawn.z >= b.min.z && spawn.z <= b.max.z;
        assert!(
            !inside,
            "the spawn point is inside {}'s bounds",
            building.name
        );
    }
    let eye = spawn.y + EYE_HEIGHT_M as f32;
    let (y, object) =
        ground_under(campus, spawn.x, spawn.z, eye + 1.0).expect("ground under the spawn point");
    assert!(
        (y - spawn.y).abs() < 0.002,
        "ground at {y}, feet at {}",
        spawn.y
    );
    assert_eq!(object.properties["kind"], kind::PLAZA, "{}", object.name);
    assert_eq!(campus.eye_height_m, 1.6);
    assert!(campus.ground_height_m.abs() < 1e-9);
    let g = campus.georeference;
    assert!((30.0..30.5).contains(&g.latitude_deg) && (119.8..120.3).contains(&g.longitude_deg));
}

#[test]
fn the_glb_writer_accepts_the_campus() {
    let glb = meshwalk_io::to_glb(&small().scene).expect("writes");
    assert_eq!(&glb[..4], b"glTF");
}

#[test]
#[ignore = "default detail: run in release (cargo test -p meshwalk-campus --release -- --ignored)"]
fn the_default_campus_has_a_20k_library_and_1_to_2_million_triangles() {
    let start = Instant::now();
    let campus = generate(&CampusOptions::default());
    let elapsed = start.elapsed();
    let scene = &campus.scene;
    for building in of_kind(&campus, kind::BUILDING) {
        println!(
            "{:>24} {:>7} triangles",
            building.name,
            building.mesh.triangle_count()
        );
    }
    let total = scene.triangle_count();
    let by_kind = |k| {
        of_kind(&campus, k)
            .map(|o| o.mesh.triangle_count())
            .sum::<usize>()
    };
    for k in [
        kind::BUILDING,
        kind::STAIRS,
        kind::TREES,
        kind::LAWN,
        kind::ROAD,
        kind::PLAZA,
        kind::WATER,
        kind::WALL,
        kind::FURNITURE,
    ] {
        println!("{k:>24} {:>7} triangles", by_kind(k));
    }
    println!(
        "{} objects, {total} triangles, {} vertices, generated in {elapsed:?}",
        scene.objects.len(),
        scene.vertex_count()
    );
    let library = scene.objects.iter().find(|o| o.name == "Library").unwrap();
    assert!(
        (15_000..=30_000).contains(&library.mesh.triangle_count()),
        "{}",
        library.mesh.triangle_count()
    );
    assert!((1_000_000..=2_000_000).contains(&total), "{total}");
    assert_eq!(scene.validate(), Ok(()));
    for object in of_kind(&campus, kind::BUILDING) {
        let stats = topology_stats(&object.mesh);
        assert_eq!(
            (stats.boundary_edges, stats.non_manifold_edges),
            (0, 0),
            "{}: {stats:?}",
            object.name
        );
    }
}
