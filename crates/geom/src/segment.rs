use glam::Vec3;

/// The straight motion from `start` to `end`, parameterised by `t ∈ [0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Where the segment starts (`t = 0`): this frame's eye in the paper's §3.2.
    pub start: Vec3,
    /// Where it ends (`t = 1`): the next frame's eye.
    pub end: Vec3,
}

impl Segment {
    /// The segment from `start` to `end`.
    #[inline]
    #[must_use]
    pub const fn new(start: Vec3, end: Vec3) -> Self {
        Segment { start, end }
    }

    /// `end − start`.
    #[inline]
    #[must_use]
    pub fn delta(&self) -> Vec3 {
        self.end - self.start
    }

    /// Length of the segment.
    #[inline]
    #[must_use]
    pub fn length(&self) -> f32 {
        self.delta().length()
    }

    /// The point at parameter `t` (0 at `start`, 1 at `end`).
    #[inline]
    #[must_use]
    pub fn at(&self, t: f32) -> Vec3 {
        self.start + self.delta() * t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_runs_from_start_to_end() {
        let s = Segment::new(Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0));
        assert_eq!(s.at(0.5), Vec3::X);
        assert_eq!(s.length(), 2.0);
    }
}
