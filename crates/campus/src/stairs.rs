//! Straight flights of steps, closed solids a walker climbs: every riser at most
//! [`MAX_RISER_M`], every tread at least [`MIN_TREAD_M`] (comfortable outdoor steps;
//! the walker's step-up height must exceed the riser).

use meshwalk_geom::DVec3;

use crate::buffer::MeshBuffer;
use crate::palette::Surface;

/// The highest riser the campus uses.
pub(crate) const MAX_RISER_M: f64 = 0.15;
/// The shallowest tread the campus uses.
pub(crate) const MIN_TREAD_M: f64 = 0.32;

/// A flight rising `height_m` from the ground (y = 0) to a top level that reaches back
/// to z = −`back_m` (into the wall or platform it serves); it descends towards +z across
/// x ∈ [x0, x0 + width_m].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Flight {
    pub(crate) x0: f64,
    pub(crate) width_m: f64,
    pub(crate) height_m: f64,
    /// Depth of the top level in front of z = 0.
    pub(crate) landing_m: f64,
    pub(crate) back_m: f64,
}

impl Flight {
    pub(crate) fn risers(&self) -> usize {
        (self.height_m / MAX_RISER_M - 1e-9).ceil().max(1.0) as usize
    }

    pub(crate) fn riser_m(&self) -> f64 {
        self.height_m / self.risers() as f64
    }

    /// How far the foot of the flight lies in front of z = 0.
    pub(crate) fn run_m(&self) -> f64 {
        self.landing_m + (self.risers() - 1) as f64 * MIN_TREAD_M
    }

    /// The flight as columns seen from the side, one per level, then the faces.
    ///
    /// ```text
    ///  y  ┌───────┐          level 0 (the landing), height H
    ///     │       └──┐       level 1, H − r: its column's left edge is the
    ///     │          └──┐    previous column's lower right edge, so the taller
    ///     │   0    1  2 │    column carries a station at the shorter one's height
    ///     └─────────────┘ z  (no T-junction on the sides)
    /// ```
    pub(crate) fn build(&self, buffer: &mut MeshBuffer, tread: Surface, side: Surface) {
        let n = self.risers();
        let r = self.riser_m();
        let (x0, x1) = (self.x0, self.x0 + self.width_m);
        let height = |c: usize| self.height_m - c as f64 * r;
        let start = |c: usize| {
            if c == 0 {
                -self.back_m
            } else {
                self.landing_m + (c - 1) as f64 * MIN_TREAD_M
            }
        };
        let end = |c: usize| self.landing_m + c as f64 * MIN_TREAD_M;
        let p = |x: f64, y: f64, z: f64| DVec3::new(x, y, z);
        for c in 0..n {
            let (s0, s1, h) = (start(c), end(c), height(c));
            let below = if c + 1 < n { height(c + 1) } else { 0.0 };
            // Side columns, counter-clockwise in (z, y) for the −x side.
            let mut profile = vec![(s0, 0.0), (s1, 0.0)];
            if c + 1 < n {
                profile.push((s1, below));
            }
            profile.extend([(s1, h), (s0, h)]);
            let left: Vec<DVec3> = profile.iter().map(|&(s, y)| p(x0, y, s)).collect();
            let right: Vec<DVec3> = profile.iter().rev().map(|&(s, y)| p(x1, y, s)).collect();
            buffer.polygon(side, &left);
            buffer.polygon(side, &right);
            buffer.quad(
                tread,
                p(x0, h, s1),
                p(x1, h, s1),
                p(x1, h, s0),
                p(x0, h, s0),
            );
            buffer.quad(
                tread,
                p(x0, below, s1),
                p(x1, below, s1),
                p(x1, h, s1),
                p(x0, h, s1),
            );
            buffer.quad(
                side,
                p(x0, 0.0, s0),
                p(x1, 0.0, s0),
                p(x1, 0.0, s1),
                p(x0, 0.0, s1),
            );
        }
        let (sb, top) = (-self.back_m, self.height_m);
        buffer.quad(
            side,
            p(x1, 0.0, sb),
            p(x0, 0.0, sb),
            p(x0, top, sb),
            p(x1, top, sb),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::tests::closed_volume;

    #[test]
    fn a_flight_is_closed_with_the_expected_volume() {
        let flight = Flight {
            x0: -1.0,
            width_m: 2.0,
            height_m: 0.45,
            landing_m: 1.2,
            back_m: 0.05,
        };
        assert_eq!(flight.risers(), 3);
        let mut buffer = MeshBuffer::default();
        flight.build(&mut buffer, Surface::Stone, Surface::Concrete);
        let v = closed_volume(buffer);
        // Landing column, then two lower steps.
        let exact = 2.0 * (1.25 * 0.45 + MIN_TREAD_M * 0.30 + MIN_TREAD_M * 0.15);
        assert!((v - exact).abs() < 1e-3, "{v} vs {exact}");
    }

    #[test]
    fn a_single_riser_flight_is_closed() {
        let flight = Flight {
            x0: 0.0,
            width_m: 1.0,
            height_m: 0.1,
            landing_m: 0.5,
            back_m: 0.0,
        };
        let mut buffer = MeshBuffer::default();
        flight.build(&mut buffer, Surface::Stone, Surface::Concrete);
        assert!(closed_volume(buffer) > 0.0);
    }
}
