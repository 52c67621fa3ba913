//! Where everything goes: the campus's buildings with their names and descriptions,
//! the road network, and the areas kept clear of trees.
//!
//! The campus frame: x east, y up, z south (so −z is north), metres, the origin at the
//! centre of the central plaza on the ground. The layout follows a Chinese university
//! campus like the paper's: a south gate and a central avenue leading to a plaza
//! before the Library, teaching buildings to the west, dormitories to the north-east, a
//! lake to the east, the gymnasium and canteen near the south road.

use std::f64::consts::FRAC_PI_2;

use crate::building::{Building, Side};
use crate::palette::Surface;
use crate::roof::Roof;

/// An axis-aligned rectangle on the ground: x ∈ [x0, x1], z ∈ [z0, z1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rect {
    pub(crate) x0: f64,
    pub(crate) x1: f64,
    pub(crate) z0: f64,
    pub(crate) z1: f64,
}

impl Rect {
    pub(crate) fn new(x0: f64, x1: f64, z0: f64, z1: f64) -> Self {
        Rect { x0, x1, z0, z1 }
    }

    pub(crate) fn grown(&self, by: f64) -> Rect {
        Rect::new(self.x0 - by, self.x1 + by, self.z0 - by, self.z1 + by)
    }

    pub(crate) fn contains(&self, x: f64, z: f64) -> bool {
        (self.x0..=self.x1).contains(&x) && (self.z0..=self.z1).contains(&z)
    }
}

/// The lake: an ellipse with its water level below the ground.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lake {
    pub(crate) centre: (f64, f64),
    pub(crate) radii: (f64, f64),
}

impl Lake {
    /// 0 at the centre, 1 on the bank's outer edge.
    pub(crate) fn reach(&self, x: f64, z: f64) -> f64 {
        let dx = (x - self.centre.0) / self.radii.0;
        let dz = (z - self.centre.1) / self.radii.1;
        (dx * dx + dz * dz).sqrt()
    }
}

pub(crate) const LAKE: Lake = Lake {
    centre: (125.0, 5.0),
    radii: (48.0, 32.0),
};

/// The central plaza, paved.
pub(crate) const PLAZA: Rect = Rect {
    x0: -30.0,
    x1: 30.0,
    z0: -22.0,
    z1: 22.0,
};

/// The Library's forecourt, between the plaza and the portico.
pub(crate) const FORECOURT: Rect = Rect {
    x0: -12.0,
    x1: 12.0,
    z0: -35.0,
    z1: -22.0,
};

/// The lakeside terrace (a raised platform reached by a flight of steps).
pub(crate) const TERRACE: Rect = Rect {
    x0: 117.0,
    x1: 133.0,
    z0: -46.0,
    z1: -36.0,
};

/// Height of the terrace's top above the ground.
pub(crate) const TERRACE_HEIGHT_M: f64 = 1.5;

/// The campus wall's inner face runs along this rectangle, with the south gate at x = 0.
pub(crate) const BOUNDARY: Rect = Rect {
    x0: -198.0,
    x1: 198.0,
    z0: -158.0,
    z1: 158.0,
};

/// Half the width of the gate in the south wall.
pub(crate) const GATE_HALF_WIDTH_M: f64 = 8.0;

/// A named road as the rectangles that pave it; no two roads' rectangles overlap (a
/// crossing belongs to the road that runs through it), so no two tops coincide.
#[derive(Clone, Debug)]
pub(crate) struct Road {
    pub(crate) name: &'static str,
    pub(crate) description: &'static str,
    pub(crate) pieces: Vec<Rect>,
}

/// Roads run east–west along z = const (full length) and north–south along
/// x = const, cut where they meet an east–west road.
pub(crate) fn roads() -> Vec<Road> {
    let east_west = |z: f64, half: f64| Rect::new(-194.0, 194.0, z - half, z + half);
    let north_south = |x: f64, half: f64, spans: &[(f64, f64)]| -> Vec<Rect> {
        spans
            .iter()
            .map(|&(z0, z1)| Rect::new(x - half, x + half, z0, z1))
            .collect()
    };
    let between = [(-146.0, -99.0), (-91.0, 71.0), (79.0, 146.0)];
    let mut ring = vec![east_west(-150.0, 4.0), east_west(150.0, 4.0)];
    ring.extend(north_south(-190.0, 4.0, &between));
    ring.extend(north_south(190.0, 4.0, &between));
    let mut avenue = north_south(0.0, 6.0, &[(22.0, 71.0), (79.0, 146.0)]);
    avenue.push(Rect::new(-6.0, 6.0, 154.0, 176.0));
    vec![
        Road {
            name: "Ring Road",
            description: "The road around the campus, inside the campus wall",
            pieces: ring,
        },
        Road {
            name: "Central Avenue",
            description: "From the South Gate to the central plaza and the Library",
            pieces: avenue,
        },
        Road {
            name: "North Road",
            description: "Between the Library and the Laboratory and dormitories",
            pieces: vec![east_west(-95.0, 4.0)],
        },
        Road {
            name: "South Road",
            description: "Past the Administration, Canteen and Gymnasium",
            pieces: vec![east_west(75.0, 4.0)],
        },
        Road {
            name: "West Road",
            description: "Along the teaching buildings",
            pieces: north_south(-62.0, 4.0, &between),
        },
        Road {
            name: "East Road",
            description: "Between the plaza and the lake",
            pieces: north_south(62.0, 4.0, &between),
        },
    ]
}

/// A building with the campus's usual window and storey proportions.
#[allow(clippy::too_many_arguments)]
fn building(
    name: &'static str,
    description: &'static str,
    centre: (f64, f64),
    yaw: f64,
    size: (f64, f64),
    storeys: usize,
    entrance: Side,
    wall: Surface,
    roof: Roof,
) -> Building {
    Building {
        name,
        description,
        centre,
        yaw,
        size,
        storeys,
        storey_m: 3.6,
        bay_m: 3.6,
        window_m: 1.8,
        sill_m: 0.9,
        lintel_m: 3.0,
        door_m: 2.0,
        door_head_m: 3.0,
        entrance,
        wall,
        roof,
        portico: false,
        balconies: false,
    }
}

/// The twelve buildings.
pub(crate) fn buildings() -> Vec<Building> {
    use Side::{East, North, South, West};
    let teaching = |name, description, z| {
        building(
            name,
            description,
            (-100.0, z),
            0.0,
            (54.0, 18.0),
            5,
            East,
            Surface::Plaster,
            Roof::Flat,
        )
    };
    let dormitory = |name, description, x| Building {
        storey_m: 3.0,
        lintel_m: 2.4,
        door_head_m: 2.4,
        window_m: 1.5,
        bay_m: 3.3,
        balconies: true,
        ..building(
            name,
            description,
            (x, -122.0),
            FRAC_PI_2,
            (40.0, 13.0),
            6,
            West,
            Surface::BrickLight,
            Roof::Gable,
        )
    };
    vec![
        Building {
            bay_m: 4.0,
            window_m: 2.2,
            door_m: 2.4,
            portico: true,
            ..building(
                "Library",
                "Six floors of reading rooms and the campus archive; open 8:00–22:00",
                (0.0, -52.0),
                0.0,
                (44.0, 26.0),
                6,
                South,
                Surface::Brick,
                Roof::Flat,
            )
        },
        teaching(
            "Teaching Building A",
            "Lecture halls A101–A520; the mathematics and physics departments",
            -70.0,
        ),
        teaching(
            "Teaching Building B",
            "Lecture halls B101–B520 and the language centre",
            -25.0,
        ),
        teaching(
            "Teaching Building C",
            "Seminar rooms C101–C520 and the computing labs",
            20.0,
        ),
        Building {
            storey_m: 4.2,
            lintel_m: 3.4,
            door_head_m: 3.4,
            door_m: 2.6,
            ..building(
                "Laboratory",
                "Chemistry and materials laboratories; access with a lab card",
                (-100.0, -122.0),
                0.0,
                (60.0, 22.0),
                4,
                South,
                Surface::BrickLight,
                Roof::Flat,
            )
        },
        dormitory(
            "Dormitory 1",
            "Undergraduate housing, 240 rooms; quiet hours 23:00–7:00",
            95.0,
        ),
        dormitory(
            "Dormitory 2",
            "Undergraduate housing, 240 rooms; laundry on the ground floor",
            125.0,
        ),
        dormitory(
            "Dormitory 3",
            "Graduate housing, 200 rooms and a common kitchen",
            155.0,
        ),
        Building {
            storey_m: 9.0,
            sill_m: 4.5,
            lintel_m: 8.2,
            door_head_m: 3.0,
            door_m: 3.2,
            bay_m: 6.0,
            window_m: 4.0,
            ..building(
                "Gymnasium",
                "Basketball and badminton hall with 1,200 seats; open 6:30–21:30",
                (125.0, 100.0),
                0.0,
                (56.0, 36.0),
                1,
                North,
                Surface::Concrete,
                Roof::Vault,
            )
        },
        Building {
            storey_m: 4.5,
            lintel_m: 3.6,
            door_head_m: 3.6,
            door_m: 3.0,
            bay_m: 4.5,
            window_m: 3.0,
            ..building(
                "Canteen",
                "Two dining halls for 2,000 students; breakfast 6:30, lunch 11:00, dinner 17:00",
                (34.0, 100.0),
                0.0,
                (40.0, 26.0),
                2,
                West,
                Surface::Plaster,
                Roof::Flat,
            )
        },
        building(
            "Administration",
            "The president's office, registrar and admissions; open on weekdays 8:30–17:00",
            (-34.0, 100.0),
            0.0,
            (40.0, 22.0),
            4,
            East,
            Surface::Brick,
            Roof::Flat,
        ),
        building(
            "Student Centre",
            "Clubs, a bookshop, a café and the campus post office",
            (-38.0, 48.0),
            0.0,
            (30.0, 20.0),
            3,
            East,
            Surface::BrickLight,
            Roof::Gable,
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn road_pieces_do_not_overlap() {
        let pieces: Vec<Rect> = roads().into_iter().flat_map(|r| r.pieces).collect();
        for (i, a) in pieces.iter().enumerate() {
            for b in &pieces[i + 1..] {
                let overlap_x = a.x0.max(b.x0) < a.x1.min(b.x1);
                let overlap_z = a.z0.max(b.z0) < a.z1.min(b.z1);
                assert!(!(overlap_x && overlap_z), "{a:?} overlaps {b:?}");
            }
        }
    }
}
