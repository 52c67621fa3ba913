//! Recorded walks: the text format that drives [`Walker::replay`](crate::Walker::replay)
//! from a file, so the same walk can be replayed natively and in WebAssembly and the two
//! compared bit for bit (the issue's walk replay).
//!
//! ```text
//! # comment
//! scene corner              what the walk is against (a name the reader knows)
//! start 0.0 1.7 0.0 0.0     eye x y z, time (s)
//! input 0.01667 1.4 1.4     a frame at time t whose horizontal velocity (m/s) vx vz
//!                           was held since the previous frame
//! end 1.74 1.7 1.74         the eye after the last frame
//! ```
//!
//! Numbers are f32 decimals as Rust prints them, which read back to the same bits.

use meshwalk_geom::Vec3;

use crate::{CollisionIndex, Walker};

/// A parsed walk trace.
#[derive(Clone, Debug, PartialEq)]
pub struct WalkTrace {
    /// The scene the walk is against.
    pub scene: String,
    /// The eye at the start.
    pub start: Vec3,
    /// The time of the start, seconds.
    pub start_time_s: f32,
    /// Each frame's time (s) and the horizontal velocity (m/s) held up to it.
    pub inputs: Vec<(f32, Vec3)>,
    /// The recorded end, if the trace has one.
    pub end: Option<Vec3>,
}

/// A line of a trace that cannot be read.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("walk trace line {line}: {message}")]
pub struct TraceError {
    /// The line, counting from 1.
    pub line: usize,
    /// What is wrong with it.
    pub message: String,
}

impl WalkTrace {
    /// Reads a trace.
    pub fn parse(text: &str) -> Result<WalkTrace, TraceError> {
        let mut trace = WalkTrace {
            scene: String::new(),
            start: Vec3::ZERO,
            start_time_s: 0.0,
            inputs: Vec::new(),
            end: None,
        };
        for (index, line) in text.lines().enumerate() {
            let fail = |message: String| TraceError {
                line: index + 1,
                message,
            };
            let line = line.split('#').next().unwrap_or("").trim();
            let mut words = line.split_whitespace();
            let Some(key) = words.next() else { continue };
            if key == "scene" {
                trace.scene = words.collect::<Vec<_>>().join(" ");
                continue;
            }
            let numbers = words
                .map(|w| {
                    w.parse::<f32>()
                        .map_err(|_| fail(format!("`{w}` is not a number")))
                })
                .collect::<Result<Vec<f32>, _>>()?;
            match (key, numbers.as_slice()) {
                ("start", &[x, y, z, t]) => {
                    trace.start = Vec3::new(x, y, z);
                    trace.start_time_s = t;
                }
                ("input", &[t, vx, vz]) => trace.inputs.push((t, Vec3::new(vx, 0.0, vz))),
                ("end", &[x, y, z]) => trace.end = Some(Vec3::new(x, y, z)),
                _ => return Err(fail(format!("`{line}` is not a start, input or end line"))),
            }
        }
        Ok(trace)
    }

    /// Replays the trace through `walker` against `index`; returns the last eye.
    pub fn replay(
        &self,
        walker: &Walker,
        index: &CollisionIndex,
        on_step: impl FnMut(Vec3),
    ) -> Vec3 {
        walker.replay(index, self.start, self.start_time_s, &self.inputs, on_step)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trace_reads_back_its_numbers_and_names_a_bad_line() {
        let trace = WalkTrace::parse(
            "scene wall # a wall\nstart 0 1.7 0 0\ninput 0.5 1 -1\nend 0.5 1.7 -0.5\n",
        )
        .unwrap();
        assert_eq!(trace.scene, "wall");
        assert_eq!(trace.inputs, [(0.5, Vec3::new(1.0, 0.0, -1.0))]);
        assert_eq!(trace.end, Some(Vec3::new(0.5, 1.7, -0.5)));
        let error = WalkTrace::parse("start 0 1.7 0 0\ninput 0.5 x 1\n").unwrap_err();
        assert_eq!(error.to_string(), "walk trace line 2: `x` is not a number");
    }
}
