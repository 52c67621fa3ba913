//! Walk replay inside the browser's core: the trace files and the `Walker::replay` of
//! the native tests (crates/spatial/tests/traces), so the viewer's tests can check that
//! WebAssembly walks to the very bits the native build does.

use meshwalk_spatial::WalkTrace;
use wasm_bindgen::prelude::*;

use crate::Core;

impl Core {
    /// Replays a walk trace against the loaded collision index with the current walker;
    /// returns the last eye and then the trace's recorded `end` (NaN when it has none),
    /// both as the core reads them, so a caller compares bits without parsing decimals.
    pub fn try_replay_trace(&self, text: &str) -> Result<Vec<f32>, String> {
        let trace = WalkTrace::parse(text).map_err(|e| e.to_string())?;
        let index = self
            .collision
            .as_ref()
            .ok_or("no collision index is loaded")?;
        let end = trace.replay(&self.walker, index, |_| {});
        let recorded = trace.end.map_or([f32::NAN; 3], |e| e.to_array());
        Ok([end.to_array(), recorded].concat())
    }
}

#[wasm_bindgen]
impl Core {
    /// [`Core::try_replay_trace`] for JavaScript: `[x, y, z, recorded x, y, z]`.
    #[wasm_bindgen(js_name = replayTrace)]
    pub fn replay_trace(&self, text: &str) -> Result<Vec<f32>, JsError> {
        self.try_replay_trace(text).map_err(|e| JsError::new(&e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_corner_trace_replays_to_its_recorded_end() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../spatial/tests/traces");
        let text = std::fs::read_to_string(format!("{dir}/corner.trace")).unwrap();
        let blob = std::fs::read(format!("{dir}/corner.collision.bin")).unwrap();
        let mut core = Core::new();
        core.try_load_collision(&blob).unwrap();
        let answer = core.try_replay_trace(&text).unwrap();
        let bits: Vec<u32> = answer.iter().map(|v| v.to_bits()).collect();
        assert_eq!(bits[..3], bits[3..]);
    }
}
