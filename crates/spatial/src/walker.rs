//! The walker of the paper's §3.2, with what the paper leaves out: a body radius, sliding
//! along walls, steps up stairs, gravity onto the ground, and no tunnelling at any speed.
//!
//! # Algorithm (one [`Walker::step`])
//!
//! The walker is its eye E, feet at E − H_p. The horizontal part of the desired motion
//! is swept — never just tested at its end — by two segments: one from the eye and
//! one from the *knee*, just above the step height (so a kerb or a stair tread passes
//! under it and a waist-high wall does not). The earliest hit of either stops the move
//! where the body's radius r (plus a skin) still separates the wall's plane from the
//! eye; what is left of the motion is projected onto the wall (slide) and swept again,
//! at most [`WalkerOptions::max_slides`] times. Then a vertical segment from the eye
//! down finds the ground: above the knee means an overhang in the body (the move is
//! refused); within the step height means a stair, climbed if the head has room; below
//! means a fall, at once, onto the ground (up to [`WalkerOptions::max_drop_m`]; no
//! ground within it refuses the move, so the walker does not leave the world).
//!
//! Every piece of the eye's path is a swept segment, so a 100 m frame into a wall ends
//! in front of it; and when the walk slid, the chord from start to end is checked too
//! (a slide around a building's corner can make it cut another wall), falling back to
//! the first straight leg. A wall met at a grazing angle can be missed by the sweeps
//! along the motion and end up nearer than r to the eye (never through it): at the end
//! of the step the nearest wall within r of the eye (from the grid cells around it)
//! pushes the eye out to r plus the skin, along a path itself checked (a gap narrower than the
//! body refuses the move instead).

use meshwalk_geom::{Segment, Vec3};
use thiserror::Error;

use crate::CollisionIndex;

/// The walker's body and its rules.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkerOptions {
    /// H_p: eye above feet, metres.
    pub eye_height_m: f32,
    /// Body radius: the least distance kept between the eye and a wall, metres.
    pub radius_m: f32,
    /// Highest step climbed without a jump, metres.
    pub step_height_m: f32,
    /// Deepest fall taken in one step, metres.
    pub max_drop_m: f32,
    /// Extra clearance kept beyond the radius so rounding never reaches the wall.
    pub skin_m: f32,
    /// How many times one step may slide along walls.
    pub max_slides: u32,
}

impl Default for WalkerOptions {
    /// A 1.7 m eye, 25 cm radius, 35 cm steps (stairs are ≤ 20 cm, kerbs ~15 cm),
    /// 50 m falls, 1 cm skin, 3 slides (a corner takes two).
    fn default() -> Self {
        WalkerOptions {
            eye_height_m: 1.7,
            radius_m: 0.25,
            step_height_m: 0.35,
            max_drop_m: 50.0,
            skin_m: 0.01,
            max_slides: 3,
        }
    }
}

/// Why walker options were refused.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum WalkerError {
    /// A length is negative, zero where it must not be, or not finite.
    #[error("walker option {0} out of range")]
    BadOption(&'static str),
}

/// Moves an eye through a [`CollisionIndex`] by the rules in [`WalkerOptions`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Walker {
    options: WalkerOptions,
}

/// Horizontal directions probed for walls nearer than the radius at the end of a step,
/// where the grid does not reach. Constants, not sines and cosines, so that a replay
/// gives the same bits wherever the platform's libm differs.
const CLEARANCE_PROBES: [Vec3; 4] = [Vec3::X, Vec3::Z, Vec3::NEG_X, Vec3::NEG_Z];

/// How far above the step height the knee probe runs.
const KNEE_ABOVE_STEP_M: f32 = 0.02;

impl Walker {
    /// A walker with checked options.
    pub fn new(options: WalkerOptions) -> Result<Self, WalkerError> {
        let o = &options;
        let ok = |v: f32| v.is_finite() && v >= 0.0;
        if !(ok(o.eye_height_m) && o.eye_height_m > 0.0) {
            return Err(WalkerError::BadOption("eye_height_m"));
        }
        if !ok(o.radius_m) {
            return Err(WalkerError::BadOption("radius_m"));
        }
        if !ok(o.step_height_m) || o.step_height_m + KNEE_ABOVE_STEP_M >= o.eye_height_m {
            return Err(WalkerError::BadOption("step_height_m"));
        }
        if !ok(o.max_drop_m) {
            return Err(WalkerError::BadOption("max_drop_m"));
        }
        if !(ok(o.skin_m) && o.skin_m > 0.0) {
            return Err(WalkerError::BadOption("skin_m"));
        }
        Ok(Walker { options })
    }

    /// The options.
    #[must_use]
    pub fn options(&self) -> WalkerOptions {
        self.options
    }

    /// Where the eye at `eye` ends after trying to move by `desired_motion` (its
    /// vertical part is ignored: gravity decides height). Allocation-free; returns
    /// `eye` unchanged when the move is refused or the input is not finite.
    #[must_use]
    pub fn step(&self, index: &CollisionIndex, eye: Vec3, desired_motion: Vec3) -> Vec3 {
        if !(eye.is_finite() && desired_motion.is_finite()) {
            return eye;
        }
        let o = &self.options;
        let clearance = o.radius_m + o.skin_m;
        let knee = Vec3::new(
            0.0,
            -(o.eye_height_m - o.step_height_m - KNEE_ABOVE_STEP_M),
            0.0,
        );
        let mut pos = eye;
        let mut first_leg = eye;
        let mut legs = 0u32;
        let mut motion = Vec3::new(desired_motion.x, 0.0, desired_motion.z);
        for _ in 0..o.max_slides.max(1) {
            if legs == 1 {
                first_leg = pos;
            }
            legs += 1;
            let length = motion.length();
            if length < 1e-6 {
                break;
            }
            let dir = motion / length;
            let reach = dir * (length + clearance);
            let mut first: Option<(f32, Vec3)> = None;
            for offset in [Vec3::ZERO, knee] {
                let start = pos + offset;
                if let Some((_, distance, normal)) =
                    index.segment_first_geometry(&Segment::new(start, start + reach))
                {
                    if first.is_none_or(|(d, _)| distance < d) {
                        first = Some((distance, normal));
                    }
                }
            }
            let Some((distance, normal)) = first else {
                pos += motion;
                break;
            };
            let wall = Vec3::new(normal.x, 0.0, normal.z).normalize_or_zero();
            let approach = -dir.dot(wall);
            let allowed = if approach > 1e-3 {
                distance - clearance / approach
            } else {
                distance - clearance
            };
            let allowed = allowed.clamp(0.0, length);
            pos += dir * allowed;
            let rest = dir * (length - allowed);
            motion = if wall == Vec3::ZERO {
                Vec3::ZERO
            } else {
                rest - wall * rest.dot(wall)
            };
        }
        let pos = if pos == eye {
            pos
        } else {
            match self.keep_clear(index, pos) {
                Some(p) => p,
                None => return eye,
            }
        };
        let end = self.settle(index, eye, pos);
        // A path that slid around a corner can have its chord eye → end cut a wall of
        // another building, which a frame-to-frame renderer (or a replay that
        // interpolates) would show as passing through it: keep only the first,
        // straight leg then.
        if legs > 1 && end != eye && index.is_blocked(eye, end) {
            let Some(first_leg) = self.keep_clear(index, first_leg) else {
                return eye;
            };
            let end = self.settle(index, eye, first_leg);
            if end != eye && index.is_blocked(eye, end) {
                return eye;
            }
            return end;
        }
        end
    }

    /// Replays recorded input: from `start` at time `start_time_s`, each `(time_s,
    /// velocity)` is a frame at `time_s` whose desired motion is `velocity` (m/s,
    /// horizontal) times the time since the previous frame. Calls `on_step` with each
    /// frame's eye and returns the last. Deterministic: f32 arithmetic in a fixed order
    /// and no libm, so a replay gives the same bits on every platform (the issue's
    /// walk replay, item 8).
    pub fn replay(
        &self,
        index: &CollisionIndex,
        start: Vec3,
        start_time_s: f32,
        inputs: &[(f32, Vec3)],
        mut on_step: impl FnMut(Vec3),
    ) -> Vec3 {
        let (mut eye, mut time) = (start, start_time_s);
        for &(t, velocity) in inputs {
            let dt = t - time;
            time = t;
            eye = self.step(index, eye, velocity * dt);
            on_step(eye);
        }
        eye
    }

    /// Pushes `pos` out of walls nearer than the radius — met at a grazing angle, which
    /// the sweeps along the motion can miss — found among the triangles of the grid
    /// cells around the eye ([`CollisionIndex::nearest_wall`]; probes where the grid
    /// does not reach), moving away from the nearest to the radius plus skin (twice,
    /// for a corner). `None` when a push would pass
    /// through something (a gap narrower than the body).
    fn keep_clear(&self, index: &CollisionIndex, pos: Vec3) -> Option<Vec3> {
        let o = &self.options;
        let clearance = o.radius_m + o.skin_m;
        // Far enough that a wall between two probes, at most 45° off the nearer one,
        // is still met within the clearance.
        let reach = clearance * std::f32::consts::SQRT_2;
        let knee = Vec3::new(
            0.0,
            -(o.eye_height_m - o.step_height_m - KNEE_ABOVE_STEP_M),
            0.0,
        );
        let mut p = pos;
        for _ in 0..2 {
            let nearest = match index.nearest_wall(p, o.radius_m) {
                Some(found) => found,
                None => self.probe_walls(index, p, reach),
            };
            let Some((d, n)) = nearest else {
                return Some(p);
            };
            let pushed = p + n * (clearance - d);
            if index.is_blocked(p, pushed) || index.is_blocked(p + knee, pushed + knee) {
                return None;
            }
            p = pushed;
        }
        Some(p)
    }

    /// [`Walker::keep_clear`]'s search where the grid does not reach: the nearest wall
    /// plane met by the [`CLEARANCE_PROBES`] horizontal segments of length `reach`.
    fn probe_walls(&self, index: &CollisionIndex, p: Vec3, reach: f32) -> Option<(f32, Vec3)> {
        let mut nearest: Option<(f32, Vec3)> = None;
        for dir in CLEARANCE_PROBES {
            let Some((t, tri)) = index.first_along(p, dir * reach, false) else {
                continue;
            };
            let normal = index.tri(tri).normal().unwrap_or(Vec3::Y);
            let mut n = Vec3::new(normal.x, 0.0, normal.z).normalize_or_zero();
            if n.dot(dir) > 0.0 {
                n = -n;
            }
            // Distance to the wall's plane, horizontally.
            let d = t * reach * (-dir.dot(n)).max(0.0);
            if n != Vec3::ZERO && d < self.options.radius_m && nearest.is_none_or(|(w, _)| d < w) {
                nearest = Some((d, n));
            }
        }
        nearest
    }

    /// Puts `pos` (reached from `eye` by free horizontal sweeps) on the ground below it,
    /// or returns `eye` when that is not allowed.
    fn settle(&self, index: &CollisionIndex, eye: Vec3, pos: Vec3) -> Vec3 {
        let o = &self.options;
        let feet = pos.y - o.eye_height_m;
        let bottom = pos - Vec3::new(0.0, o.eye_height_m + o.max_drop_m, 0.0);
        let Some((ground, _, _)) = index.segment_first_geometry(&Segment::new(pos, bottom)) else {
            return eye;
        };
        let floor = ground.y;
        if floor > feet + o.step_height_m + KNEE_ABOVE_STEP_M {
            return eye;
        }
        let target = Vec3::new(pos.x, floor + o.eye_height_m, pos.z);
        if target.y > pos.y {
            let head = target + Vec3::new(0.0, o.skin_m, 0.0);
            if index.is_blocked(pos, head) {
                return eye;
            }
        }
        target
    }
}
