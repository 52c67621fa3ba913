//! meshwalk's simplifier next to meshoptimizer's `meshopt_simplify`, same input, same
//! triangle target, single thread, simplification call only; median of 11 runs (and the same
//! for `Placement::Optimal`).
//!
//! `cargo bench -p meshwalk-simplify --bench versus_meshopt`
//!
//! Quality is measured the same way for both: [`compare`] (symmetric Hausdorff and mean
//! surface distance, % of the original's bbox diagonal, seeded) of each output against
//! the original. The table is printed and written to `BENCHMARKS.md` with the machine.

use std::path::Path;
use std::time::{Duration, Instant};

use meshwalk_mesh::IndexedMesh;
use meshwalk_simplify::{
    compare, simplify, CompareOptions, Placement, Simplified, SimplifyOptions, Target,
};

const MODELS: [&str; 5] = ["stanford-bunny", "fandisk", "rocker-arm", "spot", "beetle"];
const RATIOS: [f32; 3] = [0.5, 0.25, 0.1];
const RUNS: usize = 11;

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

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| {
            info.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let date = std::process::Command::new("date")
        .arg("-u")
        .arg("+%Y-%m-%d %H:%M UTC")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|d| d.trim().to_string())
        .unwrap_or_default();
    format!("{cpu}, nproc {cores}, {date}")
}

fn main() {
    let mut table = String::new();
    table.push_str(
        "| model | target | meshwalk tris | meshwalk ms | meshopt tris | meshopt ms | time ratio | meshwalk Hausdorff % | meshopt Hausdorff % | meshwalk mean % | meshopt mean % | optimal ms | optimal Hausdorff % | optimal mean % |\n",
    );
    table.push_str("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    print!("{table}");
    let compare_options = CompareOptions::default();
    for name in MODELS {
        let Some(mesh) = load(name) else { continue };
        let positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
        for ratio in RATIOS {
            let target = (f64::from(ratio) * mesh.triangle_count() as f64).round() as usize;
            let options = SimplifyOptions {
                target: Target::Triangles(target),
                ..SimplifyOptions::default()
            };
            // Interleaved, so that both see the same machine load.
            let optimal_options = SimplifyOptions {
                placement: Placement::Optimal,
                ..options
            };
            let mut ours: Option<Simplified> = None;
            let mut optimal: Option<Simplified> = None;
            let mut optimal_times = Vec::with_capacity(RUNS);
            let mut their_indices = Vec::new();
            let (mut our_times, mut their_times) =
                (Vec::with_capacity(RUNS), Vec::with_capacity(RUNS));
            for _ in 0..RUNS {
                let start = Instant::now();
                let result = simplify(&mesh, &options).expect("valid mesh");
                our_times.push(start.elapsed());
                ours = Some(result);
                let start = Instant::now();
                their_indices = meshopt::simplify_decoder(
                    &mesh.indices,
                    &positions,
                    3 * target,
                    f32::MAX,
                    meshopt::SimplifyOptions::None,
                    None,
                );
                their_times.push(start.elapsed());
                let start = Instant::now();
                let result = simplify(&mesh, &optimal_options).expect("valid mesh");
                optimal_times.push(start.elapsed());
                optimal = Some(result);
            }
            let optimal = optimal.expect("ran");
            let optimal_ms = median(optimal_times);
            let ours = ours.expect("ran");
            let (our_ms, their_ms) = (median(our_times), median(their_times));
            let theirs = IndexedMesh {
                indices: their_indices,
                material_ranges: Vec::new(),
                ..mesh.clone()
            };
            let our_quality = compare(&mesh, &ours.mesh, &compare_options);
            let their_quality = compare(&mesh, &theirs, &compare_options);
            let optimal_quality = compare(&mesh, &optimal.mesh, &compare_options);
            let row = format!(
                "| {name} | {:.0} % | {} | {our_ms:.2} | {} | {their_ms:.2} | {:.2} | {:.4} | {:.4} | {:.4} | {:.4} | {optimal_ms:.2} | {:.4} | {:.4} |\n",
                ratio * 100.0,
                ours.triangles,
                theirs.indices.len() / 3,
                our_ms / their_ms,
                our_quality.hausdorff * 100.0,
                their_quality.hausdorff * 100.0,
                our_quality.mean * 100.0,
                their_quality.mean * 100.0,
                optimal_quality.hausdorff * 100.0,
                optimal_quality.mean * 100.0,
            );
            print!("{row}");
            table.push_str(&row);
        }
    }
    let report = format!(
        "# meshwalk-simplify vs meshoptimizer\n\n\
         `cargo bench -p meshwalk-simplify --bench versus_meshopt` — single thread, simplification \
         call only, median of {RUNS} interleaved runs each; meshoptimizer through the `meshopt` \
         crate 0.6.2, positions only, no error limit. Hausdorff and mean: `compare` of each \
         output against the original ({} area samples + every vertex, both directions, seeded), \
         % of the original's bbox diagonal. Time ratio = meshwalk / meshopt (≤ 1 is faster). \
         meshwalk columns: endpoint placement (half-edge collapse, the default); optimal: \
         `Placement::Optimal` (full collapse, eq. 5), timed in the same interleaved runs.\n\n\
         Machine: {}. (A shared machine; absolute times vary run to run, ratios less.)\n\n{table}",
        compare_options.area_samples,
        machine()
    );
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/BENCHMARKS.md");
    if let Err(e) = std::fs::write(path, report) {
        eprintln!("could not write {path}: {e}");
    }
}
