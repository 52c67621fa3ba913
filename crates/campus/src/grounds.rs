//! Everything on the ground that is not a building or a tree: roads, paths, the plaza
//! and its fountain, the Library's forecourt, the lake and its bank, the lakeside
//! terrace and its steps, the campus wall and gate, street lamps and benches.
//!
//! Surfaces sit at distinct heights (roads 3 cm, paths 5 cm, plazas 6 cm above the
//! lawn) and never overlap at the same height, so no two tops flicker against each
//! other; every step between them is far below a stair riser.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use meshwalk_geom::DVec3;
use meshwalk_mesh::RawObject;

use crate::buffer::{placement, MeshBuffer};
use crate::kind;
use crate::palette::Surface;
use crate::plan::{
    self, Rect, BOUNDARY, FORECOURT, GATE_HALF_WIDTH_M, LAKE, PLAZA, TERRACE, TERRACE_HEIGHT_M,
};
use crate::rng::Rng;
use crate::shapes::{ellipse, frustum, paved_slab, ring};
use crate::stairs::{Flight, MIN_TREAD_M};

const ROAD_TOP_M: f64 = 0.03;
const PATH_TOP_M: f64 = 0.05;
/// Top of the plaza and the forecourt.
pub(crate) const PLAZA_TOP_M: f64 = 0.06;
/// Slabs reach this far below the lawn, so no gap shows at their edges.
const SLAB_BOTTOM_M: f64 = -0.1;
const WATER_LEVEL_M: f64 = -0.45;

/// The walker starts on the plaza, south of the fountain, facing the Library.
pub(crate) const SPAWN: DVec3 = DVec3::new(0.0, PLAZA_TOP_M, 12.0);

/// An entrance a path must reach: the foot of its steps, the way out, its width.
pub(crate) type Entrance = (DVec3, DVec3, f64);

/// The objects, and the rectangles they pave (trees keep off them).
pub(crate) fn build(entrances: &[Entrance], detail: f64, rng: &Rng) -> (Vec<RawObject>, Vec<Rect>) {
    let roads = plan::roads();
    let mut paved: Vec<Rect> = roads
        .iter()
        .flat_map(|r| r.pieces.iter().copied())
        .collect();
    paved.extend([PLAZA, FORECOURT, TERRACE]);
    let mut objects = Vec::new();
    for road in &roads {
        objects.push(road_object(road));
    }
    let (paths, path_rects) = paths(entrances, &paved);
    objects.push(paths);
    paved.extend(path_rects);
    objects.push(plaza(detail));
    objects.push(fountain(detail));
    objects.extend(lake(detail));
    objects.extend(terrace());
    objects.extend(campus_wall(detail));
    objects.extend(lamps(&roads, &paved));
    objects.extend(benches(&mut rng.fork(7)));
    (objects, paved)
}

fn properties(kind: &str) -> Vec<(&'static str, String)> {
    vec![("kind", kind.to_owned())]
}

/// A road: asphalt slabs with dashed centre lines along each piece.
fn road_object(road: &plan::Road) -> RawObject {
    let mut buffer = MeshBuffer::default();
    for piece in &road.pieces {
        buffer.cuboid(
            Surface::Asphalt,
            DVec3::new(piece.x0, SLAB_BOTTOM_M, piece.z0),
            DVec3::new(piece.x1, ROAD_TOP_M, piece.z1),
        );
        let along_x = piece.x1 - piece.x0 > piece.z1 - piece.z0;
        let (start, end) = if along_x {
            (piece.x0, piece.x1)
        } else {
            (piece.z0, piece.z1)
        };
        let centre = if along_x {
            (piece.z0 + piece.z1) / 2.0
        } else {
            (piece.x0 + piece.x1) / 2.0
        };
        let mut s = start + 2.0;
        while s + 3.0 < end - 2.0 {
            let (a, b) = (s, s + 3.0);
            let (min, max) = if along_x {
                (
                    DVec3::new(a, 0.02, centre - 0.075),
                    DVec3::new(b, ROAD_TOP_M + 0.005, centre + 0.075),
                )
            } else {
                (
                    DVec3::new(centre - 0.075, 0.02, a),
                    DVec3::new(centre + 0.075, ROAD_TOP_M + 0.005, b),
                )
            };
            buffer.cuboid(Surface::Marking, min, max);
            s += 8.0;
        }
    }
    buffer.into_object(road.name, road.description, &properties(kind::ROAD))
}

/// From the foot of every building's steps straight out to the first paved surface.
fn paths(entrances: &[Entrance], paved: &[Rect]) -> (RawObject, Vec<Rect>) {
    let mut buffer = MeshBuffer::default();
    let mut rects = Vec::new();
    let mut strips: Vec<(DVec3, DVec3, f64, f64, f64)> = entrances
        .iter()
        .map(|&(foot, out, door)| {
            let reach = (1..240)
                .map(|k| f64::from(k) * 0.25)
                .find(|&s| {
                    let p = foot + out * s;
                    paved.iter().any(|r| r.contains(p.x, p.z))
                })
                .unwrap_or(4.0);
            (foot, out, door + 1.2, -0.3, reach + 0.5)
        })
        .collect();
    // The plaza's side paths to the west and east roads.
    strips.push((
        DVec3::new(PLAZA.x0, 0.0, 0.0),
        DVec3::NEG_X,
        4.0,
        -0.5,
        28.5,
    ));
    strips.push((DVec3::new(PLAZA.x1, 0.0, 0.0), DVec3::X, 4.0, -0.5, 28.5));
    for (start, out, width, from, to) in strips {
        let yaw = out.x.atan2(out.z);
        let cells = (
            (width.round() as usize).max(1),
            ((to - from).round() as usize).max(1),
        );
        buffer.with_frame(placement(start, yaw), |b| {
            paved_slab(
                b,
                Surface::Concrete,
                (-width / 2.0, width / 2.0),
                (from, to),
                (SLAB_BOTTOM_M, PATH_TOP_M),
                cells,
                |_, k| {
                    if k % 5 == 4 {
                        Surface::PavingDark
                    } else {
                        Surface::Paving
                    }
                },
            );
        });
        let (a, b) = (start + out * from, start + out * to);
        let side = DVec3::new(out.z, 0.0, -out.x) * (width / 2.0);
        let (p, q) = ((a - side).min(b + side), (a - side).max(b + side));
        rects.push(Rect::new(p.x, q.x, p.z, q.z));
    }
    let object = buffer.into_object(
        "Paths",
        "Footpaths to the building entrances",
        &properties(kind::ROAD),
    );
    (object, rects)
}

/// The central plaza and the Library's forecourt: granite paving in a grid of bands.
fn plaza(detail: f64) -> RawObject {
    let mut buffer = MeshBuffer::default();
    let cell = (2.0 / detail.sqrt()).max(2.0);
    for rect in [PLAZA, FORECOURT] {
        let cells = (
            (((rect.x1 - rect.x0) / cell).round() as usize).max(2),
            (((rect.z1 - rect.z0) / cell).round() as usize).max(2),
        );
        paved_slab(
            &mut buffer,
            Surface::Stone,
            (rect.x0, rect.x1),
            (rect.z0, rect.z1),
            (SLAB_BOTTOM_M, PLAZA_TOP_M),
            cells,
            |i, k| {
                if i % 5 == 0 || k % 5 == 0 {
                    Surface::PavingDark
                } else {
                    Surface::Paving
                }
            },
        );
    }
    buffer.into_object(
        "Central Plaza",
        "The square before the Library, where the graduation photo is taken each June",
        &properties(kind::PLAZA),
    )
}

fn segments(base: f64, detail: f64, min: usize) -> usize {
    ((base * detail).round() as usize).max(min)
}

/// A round stone basin with water and a two-tier column in the plaza's centre.
fn fountain(detail: f64) -> RawObject {
    let mut buffer = MeshBuffer::default();
    let n = segments(64.0, detail, 16);
    let outer = ellipse(DVec3::ZERO, (5.0, 5.0), 0.0, n);
    let inner = ellipse(DVec3::ZERO, (4.6, 4.6), 0.0, n);
    ring(&mut buffer, Surface::Stone, &outer, &inner, 0.0, 0.55);
    buffer.polygon(
        Surface::Water,
        &ellipse(DVec3::new(0.0, 0.4, 0.0), (4.62, 4.62), 0.4, n),
    );
    let m = segments(24.0, detail, 8);
    frustum(
        &mut buffer,
        Surface::Stone,
        Surface::Stone,
        DVec3::new(0.0, 0.3, 0.0),
        (0.6, 0.35),
        1.4,
        m,
    );
    frustum(
        &mut buffer,
        Surface::Stone,
        Surface::Stone,
        DVec3::new(0.0, 1.65, 0.0),
        (0.3, 1.3),
        0.35,
        m,
    );
    frustum(
        &mut buffer,
        Surface::Stone,
        Surface::Stone,
        DVec3::new(0.0, 1.95, 0.0),
        (0.2, 0.1),
        0.8,
        m,
    );
    buffer.into_object(
        "Fountain",
        "The plaza fountain; it runs from May to October",
        &properties(kind::FURNITURE),
    )
}

/// The water surface, and the stone bank around it (a low wall to walk against).
fn lake(detail: f64) -> Vec<RawObject> {
    let n = segments(128.0, detail, 24);
    let centre = DVec3::new(LAKE.centre.0, 0.0, LAKE.centre.1);
    let (a, b) = LAKE.radii;
    let mut water = MeshBuffer::default();
    water.polygon(
        Surface::Water,
        &ellipse(centre, (a * 0.975, b * 0.975), WATER_LEVEL_M, n),
    );
    let mut bank = MeshBuffer::default();
    let outer = ellipse(centre, (a * 1.005, b * 1.005), 0.0, n);
    let inner = ellipse(centre, (a * 0.955, b * 0.955), 0.0, n);
    ring(&mut bank, Surface::Stone, &outer, &inner, -0.8, 0.25);
    vec![
        water.into_object(
            "Lake",
            "Mirror Lake, home to the campus's koi and two black swans",
            &properties(kind::WATER),
        ),
        bank.into_object(
            "Lake bank",
            "The granite embankment around Mirror Lake",
            &properties(kind::WALL),
        ),
    ]
}

/// A raised paved platform by the lake with a low parapet, reached by a flight of ten
/// steps from the lakeside lawn.
fn terrace() -> Vec<RawObject> {
    let r = TERRACE;
    let top = TERRACE_HEIGHT_M;
    let mut platform = MeshBuffer::default();
    let cells = (((r.x1 - r.x0) as usize), ((r.z1 - r.z0) as usize));
    paved_slab(
        &mut platform,
        Surface::Stone,
        (r.x0, r.x1),
        (r.z0, r.z1),
        (SLAB_BOTTOM_M, top),
        cells,
        |i, k| {
            if (i + k) % 2 == 0 {
                Surface::Paving
            } else {
                Surface::PavingDark
            }
        },
    );
    let stairs_x = ((r.x0 + r.x1) / 2.0 - 4.0, (r.x0 + r.x1) / 2.0 + 4.0);
    let (y0, y1) = (top - 0.02, top + 0.9);
    let wall = |p: &mut MeshBuffer, x0: f64, x1: f64, z0: f64, z1: f64| {
        p.cuboid(
            Surface::Stone,
            DVec3::new(x0, y0, z0),
            DVec3::new(x1, y1, z1),
        );
    };
    wall(&mut platform, r.x0, r.x1, r.z0, r.z0 + 0.3);
    wall(&mut platform, r.x0, r.x0 + 0.3, r.z0 + 0.25, r.z1);
    wall(&mut platform, r.x1 - 0.3, r.x1, r.z0 + 0.25, r.z1);
    wall(&mut platform, r.x0 + 0.25, stairs_x.0, r.z1 - 0.3, r.z1);
    wall(&mut platform, stairs_x.1, r.x1 - 0.25, r.z1 - 0.3, r.z1);
    let flight = Flight {
        x0: 0.0,
        width_m: stairs_x.1 - stairs_x.0,
        height_m: top,
        landing_m: MIN_TREAD_M,
        back_m: 0.0,
    };
    let mut steps = MeshBuffer::default();
    steps.with_frame(placement(DVec3::new(stairs_x.0, 0.0, r.z1), 0.0), |b| {
        flight.build(b, Surface::Stone, Surface::Stone);
    });
    vec![
        platform.into_object(
            "Lakeside Terrace",
            "A viewing terrace over Mirror Lake; the open-air English corner meets here on Thursdays",
            &properties(kind::PLAZA),
        ),
        steps.into_object(
            "Terrace steps",
            &format!("{} steps of {:.0} mm from the lakeside lawn up to the terrace", flight.risers(), flight.riser_m() * 1000.0),
            &[
                ("kind", kind::STAIRS.to_owned()),
                ("risers", flight.risers().to_string()),
                ("riser_m", format!("{:.3}", flight.riser_m())),
                ("tread_m", format!("{MIN_TREAD_M:.3}")),
                ("serves", "Lakeside Terrace".to_owned()),
            ],
        ),
    ]
}

/// A straight run of wall: the side it belongs to and two opposite corners (x, z).
type WallRun = (&'static str, (f64, f64), (f64, f64));

/// A low brick wall with pillars along the boundary, one object per side, and the
/// South Gate.
fn campus_wall(detail: f64) -> Vec<RawObject> {
    let b = BOUNDARY;
    let (height, thick) = (1.2, 0.3);
    // The wall runs, their inner faces on the boundary.
    let g = GATE_HALF_WIDTH_M + 1.0;
    let runs: [WallRun; 5] = [
        ("north", (b.x0 - thick, b.z0 - thick), (b.x1 + thick, b.z0)),
        ("east", (b.x1, b.z0 - 0.05), (b.x1 + thick, b.z1 + 0.05)),
        ("west", (b.x0 - thick, b.z0 - 0.05), (b.x0, b.z1 + 0.05)),
        ("south", (b.x0 - thick, b.z1), (-g, b.z1 + thick)),
        ("south", (g, b.z1), (b.x1 + thick, b.z1 + thick)),
    ];
    let mut sides: Vec<(&str, MeshBuffer)> = Vec::new();
    for (name, (x0, z0), (x1, z1)) in runs {
        let index = match sides.iter().position(|(n, _)| *n == name) {
            Some(index) => index,
            None => {
                sides.push((name, MeshBuffer::default()));
                sides.len() - 1
            }
        };
        let buffer = &mut sides[index].1;
        buffer.cuboid(
            Surface::Brick,
            DVec3::new(x0, -0.05, z0),
            DVec3::new(x1, height, z1),
        );
        buffer.cuboid(
            Surface::Stone,
            DVec3::new(x0 - 0.05, height - 0.03, z0 - 0.05),
            DVec3::new(x1 + 0.05, height + 0.08, z1 + 0.05),
        );
        let along_x = x1 - x0 > z1 - z0;
        let length = if along_x { x1 - x0 } else { z1 - z0 };
        let spacing = 6.0 / detail.clamp(0.25, 1.0);
        let count = (length / spacing).floor() as usize;
        for k in 0..=count {
            let s = 0.3 + (length - 0.6) * k as f64 / count.max(1) as f64;
            let c = if along_x {
                DVec3::new(x0 + s, 0.0, (z0 + z1) / 2.0)
            } else {
                DVec3::new((x0 + x1) / 2.0, 0.0, z0 + s)
            };
            buffer.cuboid(
                Surface::Brick,
                c + DVec3::new(-0.27, -0.04, -0.27),
                c + DVec3::new(0.27, height + 0.3, 0.27),
            );
            buffer.cuboid(
                Surface::Stone,
                c + DVec3::new(-0.32, height + 0.28, -0.32),
                c + DVec3::new(0.32, height + 0.38, 0.32),
            );
        }
    }
    let mut objects: Vec<RawObject> = sides
        .into_iter()
        .map(|(side, buffer)| {
            buffer.into_object(
                "Campus wall",
                "The campus's boundary wall",
                &[("kind", kind::WALL.to_owned()), ("side", side.to_owned())],
            )
        })
        .collect();
    let mut gate = MeshBuffer::default();
    let z = b.z1 + thick / 2.0;
    for x in [-g - 0.2, g + 0.2] {
        gate.cuboid(
            Surface::Stone,
            DVec3::new(x - 1.0, -0.05, z - 1.0),
            DVec3::new(x + 1.0, 6.5, z + 1.0),
        );
    }
    gate.cuboid(
        Surface::Stone,
        DVec3::new(-g - 1.4, 6.3, z - 0.8),
        DVec3::new(g + 1.4, 7.5, z + 0.8),
    );
    gate.cuboid(
        Surface::Metal,
        DVec3::new(-5.0, 6.6, z + 0.78),
        DVec3::new(5.0, 7.2, z + 0.9),
    );
    objects.push(gate.into_object(
        "South Gate",
        "The main gate, on the campus's south side",
        &properties(kind::WALL),
    ));
    objects
}

/// A street lamp in its own frame: standing at the origin, its arm reaching towards +x.
fn lamp(buffer: &mut MeshBuffer, segments: usize) {
    frustum(
        buffer,
        Surface::Metal,
        Surface::Metal,
        DVec3::new(0.0, -0.05, 0.0),
        (0.18, 0.13),
        0.6,
        segments,
    );
    frustum(
        buffer,
        Surface::Metal,
        Surface::Metal,
        DVec3::new(0.0, 0.5, 0.0),
        (0.08, 0.05),
        5.4,
        segments,
    );
    buffer.cuboid(
        Surface::Metal,
        DVec3::new(-0.04, 5.7, -0.04),
        DVec3::new(1.3, 5.78, 0.04),
    );
    buffer.cuboid(
        Surface::Metal,
        DVec3::new(0.9, 5.6, -0.16),
        DVec3::new(1.5, 5.76, 0.16),
    );
    buffer.cuboid(
        Surface::LampGlass,
        DVec3::new(0.95, 5.52, -0.12),
        DVec3::new(1.45, 5.62, 0.12),
    );
}

/// Lamps beside every road piece, every 25 m (15 m on the avenue, both sides), where
/// the spot is not paved; the lamp's arm reaches over the road.
fn lamps(roads: &[plan::Road], paved: &[Rect]) -> Vec<RawObject> {
    let segments = 10;
    roads
        .iter()
        .map(|road| {
            let mut buffer = MeshBuffer::default();
            let avenue = road.name == "Central Avenue";
            let spacing = if avenue { 15.0 } else { 25.0 };
            for piece in &road.pieces {
                let along_x = piece.x1 - piece.x0 > piece.z1 - piece.z0;
                let (start, end) = if along_x {
                    (piece.x0, piece.x1)
                } else {
                    (piece.z0, piece.z1)
                };
                let sides: &[f64] = if avenue { &[-1.0, 1.0] } else { &[1.0] };
                let mut s = start + spacing / 2.0;
                while s < end - 2.0 {
                    for &side in sides {
                        let (at, yaw) = if along_x {
                            let z = if side > 0.0 {
                                piece.z1 + 1.0
                            } else {
                                piece.z0 - 1.0
                            };
                            (
                                DVec3::new(s, 0.0, z),
                                if side > 0.0 { FRAC_PI_2 } else { -FRAC_PI_2 },
                            )
                        } else {
                            let x = if side > 0.0 {
                                piece.x1 + 1.0
                            } else {
                                piece.x0 - 1.0
                            };
                            (DVec3::new(x, 0.0, s), if side > 0.0 { PI } else { 0.0 })
                        };
                        if paved.iter().any(|r| r.grown(0.3).contains(at.x, at.z)) {
                            continue;
                        }
                        buffer.with_frame(placement(at, yaw), |b| lamp(b, segments));
                    }
                    s += spacing;
                }
            }
            buffer.into_object(
                &format!("Street lamps ({})", road.name),
                "LED street lamps, lit from dusk to 23:00",
                &properties(kind::FURNITURE),
            )
        })
        .collect()
}

/// A wooden bench in its own frame: the seat faces +z.
fn bench(buffer: &mut MeshBuffer, base: f64) {
    let w = |x: f64, y: f64, z: f64| DVec3::new(x, base + y, z);
    buffer.cuboid(Surface::Wood, w(-0.9, 0.42, -0.22), w(0.9, 0.48, 0.22));
    buffer.cuboid(Surface::Wood, w(-0.9, 0.55, -0.26), w(0.9, 0.95, -0.2));
    for x in [-0.75, 0.75] {
        buffer.cuboid(
            Surface::Metal,
            w(x - 0.04, -0.01, -0.24),
            w(x + 0.04, 0.44, 0.2),
        );
        buffer.cuboid(
            Surface::Metal,
            w(x - 0.03, 0.4, -0.25),
            w(x + 0.03, 0.97, -0.19),
        );
    }
}

/// Benches along the plaza's sides and around the lake, facing the water.
fn benches(rng: &mut Rng) -> Vec<RawObject> {
    let mut plaza = MeshBuffer::default();
    for x in [-22.0, -12.0, 12.0, 22.0] {
        for (z, yaw) in [(PLAZA.z0 + 2.0, 0.0), (PLAZA.z1 - 2.0, PI)] {
            plaza.with_frame(placement(DVec3::new(x, 0.0, z), yaw), |b| {
                bench(b, PLAZA_TOP_M)
            });
        }
    }
    for z in [-12.0, -4.0, 4.0, 12.0] {
        for (x, yaw) in [(PLAZA.x0 + 2.0, FRAC_PI_2), (PLAZA.x1 - 2.0, -FRAC_PI_2)] {
            plaza.with_frame(placement(DVec3::new(x, 0.0, z), yaw), |b| {
                bench(b, PLAZA_TOP_M)
            });
        }
    }
    let mut lakeside = MeshBuffer::default();
    let (a, b) = LAKE.radii;
    for k in 0..14 {
        let angle = TAU * (k as f64 + rng.range(-0.2, 0.2)) / 14.0;
        let at = DVec3::new(
            LAKE.centre.0 + 1.08 * a * angle.cos(),
            0.0,
            LAKE.centre.1 - 1.08 * b * angle.sin(),
        );
        if TERRACE.grown(3.0).contains(at.x, at.z) {
            continue;
        }
        let towards = DVec3::new(LAKE.centre.0, 0.0, LAKE.centre.1) - at;
        let yaw = towards.x.atan2(towards.z);
        lakeside.with_frame(placement(at, yaw), |b| bench(b, 0.0));
    }
    vec![
        plaza.into_object(
            "Benches",
            "Benches around the plaza",
            &properties(kind::FURNITURE),
        ),
        lakeside.into_object(
            "Benches",
            "Benches by Mirror Lake",
            &properties(kind::FURNITURE),
        ),
    ]
}
