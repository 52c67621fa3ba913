//! meshwalk's simplifier next to meshoptimizer's `meshopt_simplify`, same input, same
//! triangle target, single thread, simplification call only; median of 7 runs.
//!
//! `cargo bench -p meshwalk-simplify --bench versus_meshopt`
//!
//! Errors are each library's own report (meshwalk: [`Simplified::error`]; meshoptimizer:
//! its `result_error`), both relative to the mesh extent but not the same measure; the
//! Hausdorff comparison waits for `meshwalk compare`.

use std::path::Path;
use std::time::{Duration, Instant};

use meshwalk_mesh::IndexedMesh;
use meshwalk_simplify::{simplify, Simplified, SimplifyOptions, Target};

const MODELS: [&str; 5] = ["stanford-bunny", "fandisk", "rocker-arm", "spot", "beetle"];
const RATIOS: [f32; 3] = [0.5, 0.25, 0.1];
const RUNS: usize = 7;

fn median(mut times: Vec<Duration>) -> f64 {
    times.sort_unstable();
    times[times.len() / 2].as_secs_f64() * 1e3
}

fn load(name: &str) -> Option<IndexedMesh> {
    let path = format!(
        "{}/../../../shared/models/{name}.obj",
        env!("CARGO_MANIFEST_DIR")
    );
    if !Path::new(&path).exists() {
        eprintln!("skipping: {path} not found");
        return None;
    }
    let loaded = meshwalk_io::load(Path::new(&path), &meshwalk_io::LoadOptions::default())
        .unwrap_or_else(|e| panic!("{path}: {e:?}"));
    Some(loaded.scene.objects.into_iter().next()?.mesh)
}

fn main() {
    println!(
        "| model | target | meshwalk tris | meshwalk ms | meshwalk error | meshopt tris | meshopt ms | meshopt error | time ratio |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|");
    for name in MODELS {
        let Some(mesh) = load(name) else { continue };
        let positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
        for ratio in RATIOS {
            let target = (f64::from(ratio) * mesh.triangle_count() as f64).round() as usize;
            let options = SimplifyOptions {
                target: Target::Triangles(target),
                ..SimplifyOptions::default()
            };
            let mut ours: Option<Simplified> = None;
            let mut times = Vec::with_capacity(RUNS);
            for _ in 0..RUNS {
                let start = Instant::now();
                let result = simplify(&mesh, &options).expect("valid mesh");
                times.push(start.elapsed());
                ours = Some(result);
            }
            let ours = ours.expect("ran");
            let our_ms = median(times);

            let mut their_error = 0.0f32;
            let mut their_indices = Vec::new();
            let mut times = Vec::with_capacity(RUNS);
            for _ in 0..RUNS {
                let start = Instant::now();
                their_indices = meshopt::simplify_decoder(
                    &mesh.indices,
                    &positions,
                    3 * target,
                    f32::MAX,
                    meshopt::SimplifyOptions::None,
                    Some(&mut their_error),
                );
                times.push(start.elapsed());
            }
            let their_ms = median(times);
            println!(
                "| {name} | {:.0} % | {} | {our_ms:.2} | {:.5} | {} | {their_ms:.2} | {their_error:.5} | {:.2} |",
                ratio * 100.0,
                ours.triangles,
                ours.error,
                their_indices.len() / 3,
                our_ms / their_ms,
            );
        }
    }
}
