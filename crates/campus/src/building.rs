//! A building: four façades on a rectangular footprint, a floor, a roof, an entrance
//! with a canopy or portico, and its entrance steps (a separate object, so a
//! long-press on the steps can say what they are and the walker's stairs are easy to
//! find).
//!
//! The walls, floor and roof form one closed shell; frames, door leaves, canopies,
//! columns, plant rooms and chimneys are closed shells of their own that dip into it.
//! So every building is watertight (each edge shared by exactly two faces) and a
//! walker meets a wall everywhere at walking height.

use meshwalk_geom::{DMat4, DVec3};
use meshwalk_mesh::RawObject;

use crate::buffer::{placement, MeshBuffer};
use crate::facade::{Facade, Fill, Opening};
use crate::palette::Surface;
use crate::roof::{Roof, WallTop, PARAPET_M};
use crate::shapes::frustum;
use crate::stairs::{Flight, MIN_TREAD_M};

/// Height of the ground floor above the ground: three risers of entrance steps.
pub(crate) const PLINTH_M: f64 = 0.45;

/// A façade of the footprint x ∈ [0, width], z ∈ [0, depth], named by the side it
/// faces when the building is not turned (−Z is north).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Side {
    South,
    East,
    North,
    West,
}

impl Side {
    const ALL: [Side; 4] = [Side::South, Side::East, Side::North, Side::West];
}

/// Everything that tells one building from another.
#[derive(Clone, Debug)]
pub(crate) struct Building {
    pub(crate) name: &'static str,
    pub(crate) description: &'static str,
    /// Centre of the footprint in the campus frame (x east, z south).
    pub(crate) centre: (f64, f64),
    /// Turn about +Y, radians, counter-clockwise seen from above.
    pub(crate) yaw: f64,
    /// Footprint along the building's own x and z.
    pub(crate) size: (f64, f64),
    pub(crate) storeys: usize,
    pub(crate) storey_m: f64,
    /// Target bay width; each façade takes a whole number of equal bays.
    pub(crate) bay_m: f64,
    pub(crate) window_m: f64,
    /// Window sill and head above each storey's floor.
    pub(crate) sill_m: f64,
    pub(crate) lintel_m: f64,
    pub(crate) door_m: f64,
    /// The door's head above the ground floor: the window head, or below the sill.
    pub(crate) door_head_m: f64,
    pub(crate) entrance: Side,
    pub(crate) wall: Surface,
    pub(crate) roof: Roof,
    /// A columned porch with a wide canopy instead of a plain door canopy.
    pub(crate) portico: bool,
    /// A balcony under every upper-storey window of the long façades.
    pub(crate) balconies: bool,
}

/// A built building: its object, its steps' object, and where the steps meet the
/// ground (for the path that leads there).
#[derive(Debug)]
pub(crate) struct Built {
    pub(crate) objects: Vec<RawObject>,
    /// Foot of the entrance steps, campus frame.
    pub(crate) entrance_foot: DVec3,
    /// Horizontal unit vector out of the entrance.
    pub(crate) entrance_out: DVec3,
}

/// The v stations shared by all four façades, and which rows hold what.
struct Levels {
    vs: Vec<f64>,
    /// (sill, head) station indices per storey.
    windows: Vec<(usize, usize)>,
    /// Station index of the door's head (the door starts at the plinth, index 1).
    door_top: usize,
    /// Station index of the last ceiling.
    top: usize,
}

impl Building {
    /// The campus-frame rectangle the building stands on (its bounds when turned).
    pub(crate) fn footprint(&self) -> crate::plan::Rect {
        let (c, s) = (self.yaw.cos().abs(), self.yaw.sin().abs());
        let half_x = (self.size.0 * c + self.size.1 * s) / 2.0;
        let half_z = (self.size.0 * s + self.size.1 * c) / 2.0;
        let (x, z) = self.centre;
        crate::plan::Rect::new(x - half_x, x + half_x, z - half_z, z + half_z)
    }

    fn height_m(&self) -> f64 {
        PLINTH_M + self.storeys as f64 * self.storey_m
    }

    fn levels(&self) -> Levels {
        let mut vs = vec![0.0, PLINTH_M];
        let mut windows = Vec::new();
        let mut door_top = None;
        for k in 0..self.storeys {
            let floor = PLINTH_M + k as f64 * self.storey_m;
            if k == 0 && self.door_head_m < self.sill_m {
                vs.push(floor + self.door_head_m);
                door_top = Some(vs.len() - 1);
            }
            vs.push(floor + self.sill_m);
            vs.push(floor + self.lintel_m);
            windows.push((vs.len() - 2, vs.len() - 1));
            door_top.get_or_insert(vs.len() - 1);
            vs.push(floor + self.storey_m);
        }
        let top = vs.len() - 1;
        if self.roof == Roof::Flat {
            vs.push(vs[top] + PARAPET_M);
        }
        Levels {
            vs,
            windows,
            door_top: door_top.unwrap_or(top),
            top,
        }
    }

    fn side_length(&self, side: Side) -> f64 {
        match side {
            Side::South | Side::North => self.size.0,
            Side::East | Side::West => self.size.1,
        }
    }

    /// u stations of one façade (wall, window, wall per bay) and the door's bay.
    fn stations(&self, side: Side) -> (Vec<f64>, Option<usize>) {
        let length = self.side_length(side);
        let bays = (length / self.bay_m).round().max(1.0) as usize;
        let bay = length / bays as f64;
        let door_bay = (side == self.entrance).then_some(bays / 2);
        let mut us = Vec::with_capacity(3 * bays + 1);
        for b in 0..bays {
            let opening = if door_bay == Some(b) {
                self.door_m
            } else {
                self.window_m
            };
            let margin = ((bay - opening) / 2.0).max(0.3);
            let start = b as f64 * bay;
            us.extend([start, start + margin, start + bay - margin]);
        }
        us.push(length);
        (us, door_bay)
    }

    /// Wall frame of a façade in the footprint frame: origin at its left end seen from
    /// outside, u to the right, outward +z.
    fn facade_frame(&self, side: Side) -> DMat4 {
        let (w, d) = self.size;
        let (origin, right) = match side {
            Side::South => (DVec3::new(0.0, 0.0, d), DVec3::X),
            Side::East => (DVec3::new(w, 0.0, d), DVec3::NEG_Z),
            Side::North => (DVec3::new(w, 0.0, 0.0), DVec3::NEG_X),
            Side::West => (DVec3::ZERO, DVec3::Z),
        };
        let out = right.cross(DVec3::Y);
        DMat4::from_cols(
            right.extend(0.0),
            DVec3::Y.extend(0.0),
            out.extend(0.0),
            origin.extend(1.0),
        )
    }

    /// Footprint frame to campus frame.
    fn frame(&self) -> DMat4 {
        let centre = DVec3::new(self.centre.0, 0.0, self.centre.1);
        placement(centre, self.yaw)
            * DMat4::from_translation(DVec3::new(-self.size.0 / 2.0, 0.0, -self.size.1 / 2.0))
    }

    fn openings(
        &self,
        us: &[f64],
        door_bay: Option<usize>,
        levels: &Levels,
        framed: bool,
    ) -> Vec<Opening> {
        let bays = (us.len() - 1) / 3;
        let mut openings = Vec::new();
        for b in 0..bays {
            let i0 = 3 * b + 1;
            let door_here = door_bay == Some(b);
            if door_here {
                openings.push(Opening {
                    i0,
                    i1: i0 + 1,
                    j0: 1,
                    j1: levels.door_top,
                    fill: Fill::Door,
                });
            }
            for &(j0, j1) in &levels.windows {
                if door_here && j0 < levels.door_top {
                    continue;
                }
                openings.push(Opening {
                    i0,
                    i1: i0 + 1,
                    j0,
                    j1,
                    fill: Fill::Window { framed },
                });
            }
        }
        openings
    }

    /// Builds the building and its entrance steps; `detail` below ½ drops window frames.
    pub(crate) fn build(&self, detail: f64) -> Built {
        let levels = self.levels();
        let framed = detail >= 0.5;
        let stations: Vec<(Vec<f64>, Option<usize>)> =
            Side::ALL.iter().map(|&s| self.stations(s)).collect();
        let mut buffer = MeshBuffer::default();
        let frame = self.frame();
        buffer.with_frame(frame, |buffer| {
            for (side, (us, door_bay)) in Side::ALL.iter().zip(&stations) {
                Facade {
                    frame: self.facade_frame(*side),
                    us,
                    vs: &levels.vs,
                    openings: self.openings(us, *door_bay, &levels, framed),
                    wall: self.wall,
                    plinth_rows: 1,
                }
                .build(buffer);
            }
            let outer = |y: f64| self.wall_loop(&stations, y, 0.0);
            let inset = |y: f64, t: f64| self.wall_loop(&stations, y, t);
            let mut floor = outer(0.0);
            floor.reverse();
            buffer.polygon(Surface::Concrete, &floor);
            let top = WallTop {
                outer: &outer,
                inset: &inset,
                top_m: levels.vs[levels.top],
                size: self.size,
            };
            self.roof.build(buffer, self.wall, &top, detail);
        });
        if self.balconies {
            for (side, (us, _)) in Side::ALL.iter().zip(&stations) {
                if self.side_length(*side) >= self.size.0.max(self.size.1) {
                    buffer.with_frame(frame * self.facade_frame(*side), |b| self.balconies(b, us));
                }
            }
        }
        let (us, door_bay) = &stations[Side::ALL
            .iter()
            .position(|&s| s == self.entrance)
            .unwrap_or(0)];
        let door_bay = door_bay.unwrap_or(0);
        let door_centre = (us[3 * door_bay + 1] + us[3 * door_bay + 2]) / 2.0;
        let door_head = levels.vs[levels.door_top];
        let entrance_frame = self.facade_frame(self.entrance);
        buffer.with_frame(frame * entrance_frame, |buffer| {
            if self.portico {
                portico(buffer, door_centre, door_head, detail);
            } else {
                let half = self.door_m / 2.0 + 0.8;
                buffer.cuboid(
                    Surface::Concrete,
                    DVec3::new(door_centre - half, door_head + 0.12, -0.05),
                    DVec3::new(door_centre + half, door_head + 0.32, 1.8),
                );
            }
        });
        let flight = Flight {
            x0: door_centre - self.door_m / 2.0 - if self.portico { 1.5 } else { 0.6 },
            width_m: self.door_m + if self.portico { 3.0 } else { 1.2 },
            height_m: PLINTH_M,
            landing_m: if self.portico { 2.0 } else { 1.2 },
            back_m: 0.05,
        };
        let mut steps = MeshBuffer::default();
        steps.with_frame(frame * entrance_frame, |b| {
            flight.build(b, Surface::Stone, Surface::Concrete)
        });
        let to_campus = frame * entrance_frame;
        let building = buffer.into_object(self.name, self.description, &self.properties());
        let steps = steps.into_object(
            &format!("{} entrance steps", self.name),
            &format!(
                "{} steps of {:.0} mm up to the {} entrance",
                flight.risers(),
                flight.riser_m() * 1000.0,
                self.name
            ),
            &[
                ("kind", "stairs".to_owned()),
                ("risers", flight.risers().to_string()),
                ("riser_m", format!("{:.3}", flight.riser_m())),
                ("tread_m", format!("{MIN_TREAD_M:.3}")),
                ("serves", self.name.to_owned()),
            ],
        );
        Built {
            objects: vec![building, steps],
            entrance_foot: to_campus.transform_point3(DVec3::new(door_centre, 0.0, flight.run_m())),
            entrance_out: to_campus.transform_vector3(DVec3::Z),
        }
    }

    /// The stations of all four façades at height `y`, moved `inset` inwards, as one
    /// loop counter-clockwise from above; each façade's last station is the next one's
    /// first and is taken once. An inset loop maps each façade's stations linearly onto
    /// the shortened side, so it keeps their number and the coping has no T-junction.
    fn wall_loop(&self, stations: &[(Vec<f64>, Option<usize>)], y: f64, inset: f64) -> Vec<DVec3> {
        let mut points = Vec::new();
        for (side, (us, _)) in Side::ALL.iter().zip(stations) {
            let length = self.side_length(*side);
            let frame = self.facade_frame(*side);
            let scale = (length - 2.0 * inset) / length;
            for &u in &us[..us.len() - 1] {
                points.push(frame.transform_point3(DVec3::new(inset + u * scale, y, -inset)));
            }
        }
        points
    }

    /// Balconies in wall coordinates: a slab at each upper floor in front of each
    /// window column, a railing on three sides; all closed boxes reaching into the wall.
    fn balconies(&self, buffer: &mut MeshBuffer, us: &[f64]) {
        let bays = (us.len() - 1) / 3;
        for k in 1..self.storeys {
            let floor = PLINTH_M + k as f64 * self.storey_m;
            for b in 0..bays {
                let (u0, u1) = (us[3 * b + 1] - 0.4, us[3 * b + 2] + 0.4);
                let p = |u: f64, v: f64, z: f64| DVec3::new(u, v, z);
                buffer.cuboid(
                    Surface::Concrete,
                    p(u0, floor - 0.15, -0.05),
                    p(u1, floor, 1.2),
                );
                buffer.cuboid(
                    Surface::Metal,
                    p(u0, floor - 0.03, 1.12),
                    p(u1, floor + 1.0, 1.2),
                );
                buffer.cuboid(
                    Surface::Metal,
                    p(u0, floor - 0.02, -0.05),
                    p(u0 + 0.06, floor + 0.98, 1.15),
                );
                buffer.cuboid(
                    Surface::Metal,
                    p(u1 - 0.06, floor - 0.02, -0.05),
                    p(u1, floor + 0.98, 1.15),
                );
            }
        }
    }

    fn properties(&self) -> Vec<(&'static str, String)> {
        let roof = match self.roof {
            Roof::Flat => "flat",
            Roof::Gable => "gable",
            Roof::Vault => "vault",
        };
        vec![
            ("kind", "building".to_owned()),
            ("storeys", self.storeys.to_string()),
            ("height_m", format!("{:.2}", self.height_m())),
            (
                "footprint_m",
                format!("{:.1} x {:.1}", self.size.0, self.size.1),
            ),
            ("roof", roof.to_owned()),
        ]
    }
}

/// A deep canopy on six columns in front of the door (the Library's).
fn portico(buffer: &mut MeshBuffer, centre: f64, door_head: f64, detail: f64) {
    let slab = (door_head + 0.1, door_head + 0.5);
    let depth = 4.5;
    buffer.cuboid(
        Surface::Stone,
        DVec3::new(centre - 8.0, slab.0, -0.05),
        DVec3::new(centre + 8.0, slab.1, depth),
    );
    let segments = ((20.0 * detail).round() as usize).max(8);
    for offset in [-7.4, -5.0, -2.6, 2.6, 5.0, 7.4] {
        let base = DVec3::new(centre + offset, 0.0, depth - 0.6);
        buffer.cuboid(
            Surface::Stone,
            base - DVec3::new(0.4, 0.0, 0.4),
            base + DVec3::new(0.4, 0.3, 0.4),
        );
        let shaft = base + DVec3::Y * 0.28;
        frustum(
            buffer,
            Surface::Plaster,
            Surface::Plaster,
            shaft,
            (0.3, 0.26),
            slab.0 - 0.3,
            segments,
        );
        let capital = DVec3::new(base.x, slab.0 - 0.3, base.z);
        buffer.cuboid(
            Surface::Stone,
            capital - DVec3::new(0.38, 0.0, 0.38),
            capital + DVec3::new(0.38, 0.32, 0.38),
        );
    }
}
