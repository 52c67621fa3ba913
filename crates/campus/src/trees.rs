//! Trees: trunks and canopies of five species common on campuses around Hangzhou,
//! grouped into one object per grove or per stretch of avenue (at most 100 m).
//!
//! Why groups and not one object per tree: the viewer pays one draw call per visible
//! object, and a few hundred trees would cost more draw calls than the rest of the
//! campus together; a grove is still small enough for the octree to cull it when out
//! of view, and a long-press can still say what the trees are ("Ginkgo grove — …").

use std::f64::consts::TAU;

use meshwalk_geom::{DMat4, DVec3};
use meshwalk_mesh::RawObject;

use crate::buffer::{placement, MeshBuffer};
use crate::palette::Surface;
use crate::plan::{self, Rect, BOUNDARY, LAKE};
use crate::rng::Rng;
use crate::shapes::{frustum, Icospheres};

/// The species, and what a long-press says about them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Species {
    Camphor,
    Ginkgo,
    Pine,
    Willow,
    Osmanthus,
}

impl Species {
    fn describe(self) -> (&'static str, &'static str) {
        match self {
            Species::Camphor => (
                "Camphor trees",
                "Evergreen camphor laurels, Hangzhou's city tree",
            ),
            Species::Ginkgo => (
                "Ginkgo trees",
                "Ginkgos; their leaves turn gold in November",
            ),
            Species::Pine => ("Pines", "Masson pines, planted when the campus opened"),
            Species::Willow => (
                "Weeping willows",
                "Willows along the water, as on the West Lake's causeways",
            ),
            Species::Osmanthus => (
                "Osmanthus",
                "Sweet osmanthus, Hangzhou's city flower; it scents the campus in September",
            ),
        }
    }
}

/// Where a grove's trees stand.
enum Layout {
    /// Evenly spaced along a line.
    Row {
        from: (f64, f64),
        to: (f64, f64),
        spacing_m: f64,
    },
    /// Scattered in a rectangle, at least 4 m apart.
    Scatter { area: Rect, count: usize },
    /// Around the lake, just outside its bank.
    Lakeside { count: usize },
}

struct Grove {
    place: &'static str,
    species: Species,
    layout: Layout,
}

fn groves() -> Vec<Grove> {
    use Species::{Camphor, Ginkgo, Osmanthus, Pine, Willow};
    let row = |place, species, from, to, spacing_m| Grove {
        place,
        species,
        layout: Layout::Row {
            from,
            to,
            spacing_m,
        },
    };
    let scatter = |place, species, area, count| Grove {
        place,
        species,
        layout: Layout::Scatter { area, count },
    };
    vec![
        row(
            "Central Avenue, west",
            Camphor,
            (-9.5, 27.0),
            (-9.5, 146.0),
            8.0,
        ),
        row(
            "Central Avenue, east",
            Camphor,
            (9.5, 27.0),
            (9.5, 146.0),
            8.0,
        ),
        row(
            "Ring Road, north",
            Camphor,
            (-184.0, -143.0),
            (184.0, -143.0),
            11.0,
        ),
        row(
            "Ring Road, south",
            Camphor,
            (-184.0, 143.0),
            (184.0, 143.0),
            11.0,
        ),
        row(
            "Ring Road, west",
            Ginkgo,
            (-183.0, -138.0),
            (-183.0, 138.0),
            11.0,
        ),
        row(
            "Ring Road, east",
            Ginkgo,
            (183.0, -138.0),
            (183.0, 138.0),
            11.0,
        ),
        row(
            "North Road",
            Ginkgo,
            (-184.0, -102.5),
            (184.0, -102.5),
            11.0,
        ),
        row("South Road", Camphor, (-184.0, 69.0), (184.0, 69.0), 11.0),
        row("West Road", Ginkgo, (-68.0, -140.0), (-68.0, 140.0), 11.0),
        row("East Road", Ginkgo, (55.0, -140.0), (55.0, 140.0), 11.0),
        Grove {
            place: "Mirror Lake",
            species: Willow,
            layout: Layout::Lakeside { count: 34 },
        },
        scatter(
            "south-west lawn",
            Camphor,
            Rect::new(-185.0, -70.0, 82.0, 140.0),
            50,
        ),
        scatter(
            "behind the Library",
            Ginkgo,
            Rect::new(-50.0, 50.0, -90.0, -68.0),
            26,
        ),
        scatter(
            "north lawn",
            Pine,
            Rect::new(-56.0, 56.0, -145.0, -100.0),
            30,
        ),
        scatter(
            "north-west corner",
            Pine,
            Rect::new(-185.0, -136.0, -145.0, -100.0),
            26,
        ),
        scatter(
            "west lawn",
            Pine,
            Rect::new(-185.0, -132.0, -90.0, 70.0),
            44,
        ),
        scatter(
            "around the plaza",
            Osmanthus,
            Rect::new(-56.0, 56.0, -36.0, 34.0),
            44,
        ),
        scatter(
            "south-east lawn",
            Camphor,
            Rect::new(66.0, 95.0, 80.0, 145.0),
            16,
        ),
        scatter(
            "between the dormitories",
            Osmanthus,
            Rect::new(68.0, 185.0, -145.0, -100.0),
            28,
        ),
        scatter(
            "north of the lake",
            Camphor,
            Rect::new(66.0, 186.0, -90.0, -50.0),
            22,
        ),
        scatter(
            "south of the lake",
            Ginkgo,
            Rect::new(66.0, 186.0, 42.0, 70.0),
            16,
        ),
        scatter(
            "west of the Library",
            Camphor,
            Rect::new(-56.0, -14.0, -90.0, -30.0),
            16,
        ),
        scatter(
            "east of the Library",
            Camphor,
            Rect::new(14.0, 56.0, -90.0, -30.0),
            16,
        ),
        scatter(
            "south of the plaza",
            Osmanthus,
            Rect::new(-56.0, 56.0, 28.0, 70.0),
            22,
        ),
    ]
}

/// Where trees may not stand: paved ground, buildings and the lake.
pub(crate) struct Clearance<'a> {
    pub(crate) paved: &'a [Rect],
    pub(crate) buildings: &'a [Rect],
}

impl Clearance<'_> {
    fn allows(&self, x: f64, z: f64) -> bool {
        let inside = BOUNDARY.grown(-2.5).contains(x, z);
        let on_paving = self.paved.iter().any(|r| r.grown(1.5).contains(x, z));
        let at_building = self.buildings.iter().any(|r| r.grown(3.5).contains(x, z));
        inside && !on_paving && !at_building && LAKE.reach(x, z) > 1.08
    }
}

/// Every grove as objects; `detail` scales the number of trees and their canopies.
pub(crate) fn build(detail: f64, rng: &Rng, clearance: &Clearance) -> Vec<RawObject> {
    let mut spheres = Icospheres::default();
    let level = if detail >= 0.5 { 2 } else { 1 };
    let mut objects = Vec::new();
    for (g, grove) in groves().iter().enumerate() {
        let mut rng = rng.fork(g as u64 + 1);
        for (chunk, spots) in spots(grove, detail, &mut rng, clearance)
            .into_iter()
            .enumerate()
        {
            if spots.is_empty() {
                continue;
            }
            let mut buffer = MeshBuffer::default();
            for &(x, z) in &spots {
                let yaw = rng.range(0.0, TAU);
                let frame = placement(DVec3::new(x, 0.0, z), yaw);
                buffer.with_frame(frame, |b| {
                    tree(b, grove.species, &mut rng, &mut spheres, level)
                });
            }
            let (what, about) = grove.species.describe();
            let name = format!("{what} ({})", grove.place);
            let description = format!("{} trees. {about}", spots.len());
            let properties = [
                ("kind", crate::kind::TREES.to_owned()),
                ("trees", spots.len().to_string()),
                ("chunk", chunk.to_string()),
            ];
            objects.push(buffer.into_object(&name, &description, &properties));
        }
    }
    objects
}

/// The grove's tree positions, in chunks of at most 100 m along a row (one chunk for
/// scattered groves).
fn spots(grove: &Grove, detail: f64, rng: &mut Rng, clearance: &Clearance) -> Vec<Vec<(f64, f64)>> {
    match grove.layout {
        Layout::Row {
            from,
            to,
            spacing_m,
        } => {
            let length = ((to.0 - from.0).powi(2) + (to.1 - from.1).powi(2)).sqrt();
            let spacing = spacing_m / detail.min(1.0);
            let count = (length / spacing).floor() as usize + 1;
            let mut chunks = vec![Vec::new(); (length / 100.0).ceil().max(1.0) as usize];
            for k in 0..count {
                let s = k as f64 * spacing;
                let t = s / length.max(1e-9);
                let (x, z) = (from.0 + (to.0 - from.0) * t, from.1 + (to.1 - from.1) * t);
                if clearance.allows(x, z) {
                    let chunk = ((s / 100.0) as usize).min(chunks.len() - 1);
                    chunks[chunk].push((x, z));
                }
            }
            chunks
        }
        Layout::Scatter { area, count } => {
            let wanted = (count as f64 * detail).round() as usize;
            let mut placed: Vec<(f64, f64)> = Vec::with_capacity(wanted);
            for _ in 0..wanted * 20 {
                if placed.len() == wanted {
                    break;
                }
                let (x, z) = (rng.range(area.x0, area.x1), rng.range(area.z0, area.z1));
                let crowded = placed
                    .iter()
                    .any(|&(px, pz)| (px - x).powi(2) + (pz - z).powi(2) < 16.0);
                if !crowded && clearance.allows(x, z) {
                    placed.push((x, z));
                }
            }
            vec![placed]
        }
        Layout::Lakeside { count } => {
            let wanted = ((count as f64 * detail).round() as usize).max(1);
            let (a, b) = LAKE.radii;
            let spots = (0..wanted)
                .map(|k| {
                    let angle = TAU * (k as f64 + rng.range(-0.3, 0.3)) / wanted as f64;
                    let reach = rng.range(1.12, 1.2);
                    (
                        LAKE.centre.0 + reach * a * angle.cos(),
                        LAKE.centre.1 - reach * b * angle.sin(),
                    )
                })
                .filter(|&(x, z)| {
                    clearance.allows(x, z) && !plan::TERRACE.grown(3.0).contains(x, z)
                })
                .collect();
            vec![spots]
        }
    }
}

/// One tree at the origin of the current frame.
fn tree(
    buffer: &mut MeshBuffer,
    species: Species,
    rng: &mut Rng,
    spheres: &mut Icospheres,
    level: usize,
) {
    let scale = rng.range(0.85, 1.15);
    let o = DVec3::ZERO;
    match species {
        Species::Camphor => {
            let trunk = 3.0 * scale;
            let r = 0.25 * scale;
            frustum(
                buffer,
                Surface::Bark,
                Surface::Bark,
                o - DVec3::Y * 0.1,
                (r, r * 0.6),
                trunk + 1.0,
                10,
            );
            for k in 0..2 {
                let turn = DMat4::from_rotation_y(k as f64 * 2.6 + rng.range(-0.4, 0.4));
                let lean = DMat4::from_rotation_z(rng.range(0.5, 0.8));
                let at = DMat4::from_translation(DVec3::Y * (trunk - 0.4));
                buffer.with_frame(at * turn * lean, |b| {
                    frustum(
                        b,
                        Surface::Bark,
                        Surface::Bark,
                        DVec3::ZERO,
                        (r * 0.45, r * 0.25),
                        2.2 * scale,
                        7,
                    );
                });
            }
            let centre = DVec3::Y * (trunk + 2.2 * scale);
            for _ in 0..8 {
                let offset = DVec3::new(
                    rng.range(-1.8, 1.8),
                    rng.range(-0.6, 0.9),
                    rng.range(-1.8, 1.8),
                ) * scale;
                let radius = rng.range(1.7, 2.4) * scale;
                let radii = DVec3::new(radius, radius * 0.8, radius);
                lump(
                    buffer,
                    spheres,
                    level,
                    centre + offset,
                    radii,
                    rng,
                    Surface::LeavesCamphor,
                    0.0,
                );
            }
        }
        Species::Ginkgo => {
            let trunk = 4.5 * scale;
            frustum(
                buffer,
                Surface::Bark,
                Surface::Bark,
                o - DVec3::Y * 0.1,
                (0.22 * scale, 0.12 * scale),
                trunk + 1.5,
                10,
            );
            for (y, r) in [(3.0, 1.9), (4.3, 1.7), (5.5, 1.35), (6.6, 0.9)] {
                let radii = DVec3::new(r, r * 0.85, r) * scale;
                lump(
                    buffer,
                    spheres,
                    level,
                    DVec3::Y * y * scale,
                    radii,
                    rng,
                    Surface::LeavesGinkgo,
                    0.0,
                );
            }
        }
        Species::Pine => {
            frustum(
                buffer,
                Surface::Bark,
                Surface::Bark,
                o - DVec3::Y * 0.1,
                (0.2 * scale, 0.1 * scale),
                3.0 * scale,
                8,
            );
            for k in 0..4 {
                let k = k as f64;
                let base = DVec3::Y * (1.6 + 1.25 * k) * scale;
                let radius = (2.2 - 0.45 * k) * scale;
                frustum(
                    buffer,
                    Surface::LeavesPine,
                    Surface::LeavesPine,
                    base,
                    (radius, 0.0),
                    2.4 * scale,
                    14,
                );
            }
        }
        Species::Willow => {
            let lean = DMat4::from_rotation_z(rng.range(-0.15, 0.15));
            buffer.with_frame(lean, |b| {
                frustum(
                    b,
                    Surface::Bark,
                    Surface::Bark,
                    o - DVec3::Y * 0.1,
                    (0.3 * scale, 0.18 * scale),
                    4.0 * scale,
                    10,
                );
            });
            for _ in 0..4 {
                let offset = DVec3::new(
                    rng.range(-1.2, 1.2),
                    rng.range(4.6, 5.2),
                    rng.range(-1.2, 1.2),
                ) * scale;
                let radii = DVec3::new(2.4, 1.6, 2.4) * scale;
                lump(
                    buffer,
                    spheres,
                    level,
                    offset,
                    radii,
                    rng,
                    Surface::LeavesWillow,
                    1.4,
                );
            }
        }
        Species::Osmanthus => {
            frustum(
                buffer,
                Surface::Bark,
                Surface::Bark,
                o - DVec3::Y * 0.1,
                (0.12 * scale, 0.08 * scale),
                1.4 * scale,
                8,
            );
            for k in 0..2 {
                let offset =
                    DVec3::new(0.5 - k as f64, 2.0 + 0.4 * k as f64, rng.range(-0.4, 0.4)) * scale;
                let radius = rng.range(1.1, 1.5) * scale;
                lump(
                    buffer,
                    spheres,
                    level,
                    offset,
                    DVec3::splat(radius),
                    rng,
                    Surface::LeavesOsmanthus,
                    0.0,
                );
            }
        }
    }
}

/// An ellipsoid of leaves with a bumpy outline; `droop` stretches its lower half down
/// (a willow's hanging branches).
#[allow(clippy::too_many_arguments)]
fn lump(
    buffer: &mut MeshBuffer,
    spheres: &mut Icospheres,
    level: usize,
    centre: DVec3,
    radii: DVec3,
    rng: &mut Rng,
    surface: Surface,
    droop: f64,
) {
    let (unit, triangles) = spheres.get(level);
    let mut positions = Vec::with_capacity(unit.len());
    let mut normals = Vec::with_capacity(unit.len());
    for &v in unit {
        let bump = 1.0 + rng.range(-0.1, 0.1);
        let mut p = v * radii * bump;
        if v.y < 0.0 {
            p.y *= 1.0 + droop;
        }
        positions.push(centre + p);
        normals.push(v / radii);
    }
    buffer.smooth(surface, &positions, &normals, triangles);
}
