//! One wall of a building as a grid of cells: plain wall, or part of a recessed
//! opening (a window with its frame, a door with its leaves).
//!
//! The grid's u stations (bays: wall, window, wall) and v stations (storeys: plinth,
//! sill, window, lintel band) run across the whole wall, so every cell edge is shared
//! by exactly the two cells beside it and an opening's reveals follow the same
//! stations: the wall is watertight without any stitching. All walls of a building
//! share the v stations, so they also meet at the corners edge for edge, and the
//! roof and the floor take the stations of the walls' top and bottom rows.

use meshwalk_geom::{DMat4, DVec3};

use crate::buffer::MeshBuffer;
use crate::palette::Surface;

/// How far window glass sits behind the wall's face.
const WINDOW_DEPTH_M: f64 = 0.25;
/// How far a door sits behind the wall's face: a doorway a walker steps into.
const DOOR_DEPTH_M: f64 = 0.35;
/// Window frame bars: width seen from the front, and how far they stand out of the glass.
const FRAME_BAR_M: f64 = 0.06;

/// What fills an opening.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Fill {
    /// Glass; with frame bars (perimeter, mullion, transom) when `framed`.
    Window { framed: bool },
    /// A closed pair of door leaves with handles.
    Door,
}

/// Cells [i0, i1) × [j0, j1) of the grid, recessed.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Opening {
    pub(crate) i0: usize,
    pub(crate) i1: usize,
    pub(crate) j0: usize,
    pub(crate) j1: usize,
    pub(crate) fill: Fill,
}

/// A wall in its own frame: u to the right seen from outside, v up, the outside
/// towards +z (the frame maps (u, v, z) to the building).
#[derive(Clone, Debug)]
pub(crate) struct Facade<'a> {
    /// Wall frame to building frame (rigid).
    pub(crate) frame: DMat4,
    pub(crate) us: &'a [f64],
    pub(crate) vs: &'a [f64],
    pub(crate) openings: Vec<Opening>,
    pub(crate) wall: Surface,
    /// Rows below this index are the stone plinth.
    pub(crate) plinth_rows: usize,
}

impl Facade<'_> {
    pub(crate) fn build(&self, buffer: &mut MeshBuffer) {
        buffer.with_frame(self.frame, |buffer| {
            self.build_walls(buffer);
            for opening in &self.openings {
                self.build_opening(buffer, opening);
            }
        });
    }

    fn point(&self, i: usize, j: usize, depth: f64) -> DVec3 {
        DVec3::new(self.us[i], self.vs[j], -depth)
    }

    fn build_walls(&self, buffer: &mut MeshBuffer) {
        let (nu, nv) = (self.us.len() - 1, self.vs.len() - 1);
        let mut open = vec![false; nu * nv];
        for o in &self.openings {
            for i in o.i0..o.i1 {
                for j in o.j0..o.j1 {
                    open[j * nu + i] = true;
                }
            }
        }
        for j in 0..nv {
            let surface = if j < self.plinth_rows {
                Surface::Stone
            } else {
                self.wall
            };
            for i in (0..nu).filter(|&i| !open[j * nu + i]) {
                self.cell(buffer, surface, i, j, 0.0);
            }
        }
    }

    fn cell(&self, buffer: &mut MeshBuffer, surface: Surface, i: usize, j: usize, depth: f64) {
        buffer.quad(
            surface,
            self.point(i, j, depth),
            self.point(i + 1, j, depth),
            self.point(i + 1, j + 1, depth),
            self.point(i, j + 1, depth),
        );
    }

    /// The reveals follow the opening's rim counter-clockwise (seen from outside), one
    /// quad per rim segment, so they share the wall cells' edges; the back is the
    /// opening's cells pushed in.
    fn build_opening(&self, buffer: &mut MeshBuffer, o: &Opening) {
        let depth = match o.fill {
            Fill::Window { .. } => WINDOW_DEPTH_M,
            Fill::Door => DOOR_DEPTH_M,
        };
        let mut rim = Vec::new();
        rim.extend((o.i0..o.i1).map(|i| (i, o.j0)));
        rim.extend((o.j0..o.j1).map(|j| (o.i1, j)));
        rim.extend((o.i0 + 1..=o.i1).rev().map(|i| (i, o.j1)));
        rim.extend((o.j0 + 1..=o.j1).rev().map(|j| (o.i0, j)));
        for (k, &(i, j)) in rim.iter().enumerate() {
            let (ni, nj) = rim[(k + 1) % rim.len()];
            let surface = if j == o.j0 && nj == o.j0 {
                Surface::Stone
            } else {
                Surface::Concrete
            };
            buffer.quad(
                surface,
                self.point(i, j, 0.0),
                self.point(ni, nj, 0.0),
                self.point(ni, nj, depth),
                self.point(i, j, depth),
            );
        }
        let back = match o.fill {
            Fill::Window { .. } => Surface::Glass,
            Fill::Door => Surface::Door,
        };
        for i in o.i0..o.i1 {
            for j in o.j0..o.j1 {
                self.cell(buffer, back, i, j, depth);
            }
        }
        let (u0, u1, v0, v1) = (self.us[o.i0], self.us[o.i1], self.vs[o.j0], self.vs[o.j1]);
        match o.fill {
            Fill::Window { framed: true } => window_frame(buffer, (u0, u1), (v0, v1), depth),
            Fill::Window { framed: false } => {}
            Fill::Door => door_leaves(buffer, (u0, u1), (v0, v1), depth),
        }
    }
}

/// A box in wall coordinates: u and v ranges, and the depths (behind the wall face)
/// of its front and back.
fn wall_box(
    buffer: &mut MeshBuffer,
    surface: Surface,
    u: (f64, f64),
    v: (f64, f64),
    d: (f64, f64),
) {
    buffer.cuboid(
        surface,
        DVec3::new(u.0, v.0, -d.1),
        DVec3::new(u.1, v.1, -d.0),
    );
}

/// Frame bars as separate closed boxes that reach into the reveals and behind the
/// glass, each with corners of its own (depths and extents differ bar to bar), so no
/// bar shares an edge with the wall or another bar and every shell stays manifold.
fn window_frame(buffer: &mut MeshBuffer, (u0, u1): (f64, f64), (v0, v1): (f64, f64), depth: f64) {
    let f = FRAME_BAR_M;
    let reach = 0.02;
    let perimeter = (depth - 0.06, depth + 0.01);
    let s = Surface::Frame;
    wall_box(
        buffer,
        s,
        (u0 - reach, u1 + reach),
        (v0 - reach, v0 + f),
        perimeter,
    );
    wall_box(
        buffer,
        s,
        (u0 - reach, u1 + reach),
        (v1 - f, v1 + reach),
        perimeter,
    );
    let inner_v = (v0 + f / 2.0, v1 - f / 2.0);
    wall_box(buffer, s, (u0 - reach, u0 + f), inner_v, perimeter);
    wall_box(buffer, s, (u1 - f, u1 + reach), inner_v, perimeter);
    let mid = (u0 + u1) / 2.0;
    wall_box(
        buffer,
        s,
        (mid - f / 2.0, mid + f / 2.0),
        inner_v,
        (depth - 0.04, depth + 0.015),
    );
    let transom = v0 + 0.7 * (v1 - v0);
    let inner_u = (u0 + f / 2.0, u1 - f / 2.0);
    wall_box(
        buffer,
        s,
        inner_u,
        (transom - f / 2.0, transom + f / 2.0),
        (depth - 0.05, depth + 0.02),
    );
}

/// Two leaves standing slightly proud of the door panel, a slit between them, and a
/// handle on each.
fn door_leaves(buffer: &mut MeshBuffer, (u0, u1): (f64, f64), (v0, v1): (f64, f64), depth: f64) {
    let mid = (u0 + u1) / 2.0;
    let leaf_depth = (depth - 0.04, depth + 0.01);
    let v = (v0 + 0.01, v1 - 0.06);
    wall_box(
        buffer,
        Surface::Door,
        (u0 + 0.04, mid - 0.006),
        v,
        leaf_depth,
    );
    wall_box(
        buffer,
        Surface::Door,
        (mid + 0.006, u1 - 0.04),
        v,
        leaf_depth,
    );
    let handle_v = (v0 + 1.0, v0 + 1.15);
    let handle_depth = (depth - 0.09, depth - 0.035);
    wall_box(
        buffer,
        Surface::Metal,
        (mid - 0.12, mid - 0.09),
        handle_v,
        handle_depth,
    );
    wall_box(
        buffer,
        Surface::Metal,
        (mid + 0.09, mid + 0.12),
        handle_v,
        handle_depth,
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::tests::closed_volume;

    /// A façade is open at its border; closing it with a box behind makes a solid
    /// whose only edges are the grid's, so the solid test checks the grid.
    #[test]
    fn a_facade_with_a_window_and_a_two_row_door_closes_into_a_solid() {
        let us = [0.0, 1.0, 2.5, 3.5, 4.0, 5.0];
        let vs = [0.0, 0.45, 1.0, 2.5, 3.0];
        let facade = Facade {
            frame: DMat4::IDENTITY,
            us: &us,
            vs: &vs,
            openings: vec![
                Opening {
                    i0: 1,
                    i1: 2,
                    j0: 1,
                    j1: 3,
                    fill: Fill::Door,
                },
                Opening {
                    i0: 3,
                    i1: 4,
                    j0: 2,
                    j1: 3,
                    fill: Fill::Window { framed: false },
                },
            ],
            wall: Surface::Brick,
            plinth_rows: 1,
        };
        let mut buffer = MeshBuffer::default();
        facade.build(&mut buffer);
        // Close the wall's border: a fan over the border stations, 1 m behind.
        let mut border: Vec<DVec3> = Vec::new();
        border.extend(us[..us.len() - 1].iter().map(|&u| DVec3::new(u, 0.0, 0.0)));
        border.extend(vs[..vs.len() - 1].iter().map(|&v| DVec3::new(5.0, v, 0.0)));
        border.extend(us[1..].iter().rev().map(|&u| DVec3::new(u, 3.0, 0.0)));
        border.extend(vs[1..].iter().rev().map(|&v| DVec3::new(0.0, v, 0.0)));
        let back: Vec<DVec3> = border.iter().map(|p| *p - DVec3::Z).collect();
        for k in 0..border.len() {
            let l = (k + 1) % border.len();
            buffer.quad(Surface::Brick, border[l], border[k], back[k], back[l]);
        }
        let reversed: Vec<DVec3> = back.iter().rev().copied().collect();
        buffer.polygon(Surface::Brick, &reversed);
        let v = closed_volume(buffer);
        let removed = 1.5 * 2.05 * DOOR_DEPTH_M + 0.5 * 1.5 * WINDOW_DEPTH_M;
        // The door's leaves and handles add a little.
        assert!(v > 15.0 - removed && v < 15.0 - removed + 0.2, "{v}");
    }
}
