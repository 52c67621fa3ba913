//! Any bytes given to the Gltf loader give a scene that keeps every invariant, or an
//! error; never a panic, a hang, or an outsized allocation (libFuzzer's -rss_limit_mb).
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use meshwalk_io::{load_bytes, Format, LoadOptions, NoAssets};

fuzz_target!(|data: &[u8]| {
    let path = Path::new("fuzz.gltf");
    if let Ok(loaded) = load_bytes(data, Format::Gltf, path, &NoAssets, &LoadOptions::default()) {
        assert_eq!(loaded.scene.validate(), Ok(()));
    }
});
