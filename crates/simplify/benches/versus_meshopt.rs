//! meshwalk's simplifier next to meshoptimizer's `meshopt_simplify`, same input, same
//! triangle target, single thread, simplification call only; median of 11 runs (and the same
//! for `Placement::Optimal`). `Placement::Optimal` is also set beside Open3D's
//! `simplify_quadric_decimation`, the full-collapse peer, when its outputs are there.
//!
//! `cargo bench -p meshwalk-simplify --bench versus_meshopt` (`make bench` first makes
//! Open3D's outputs with `tools/open3d-peer/run.sh`)
//!
//! Quality is measured the same way for all: [`compare`] (symmetric Hausdorff and mean
//! surface distance, % of the original's bbox diagonal, seeded) of each output against
//! the original. The table is printed and written to `BENCHMARKS.md` with the machine.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use meshwalk_mesh::{topology_stats, IndexedMesh, Origin};
use meshwalk_simplify::{
    compare, simplify, CompareOptions, Placement, Simplified, SimplifyOptions, Target,
};

const MODELS: [&str; 5] = ["stanford-bunny", "fandisk", "rocker-arm", "spot", "beetle"];
const RATIOS: [f32; 3] = [0.5, 0.25, 0.1];
const RUNS: usize = 11;
/// Where `tools/open3d-peer/run.sh` writes by default; `MESHWALK_OPEN3D_DIR` overrides.
const OPEN3D_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../target/open3d-peer");

fn median(mut times: Vec<Duration>) -> f64 {
    times.sort_unstable();
    times[times.len() / 2].as_secs_f64() * 1e3
}

/// The first object of the model at `path` and the scene origin it was loaded with.
fn load_mesh(path: &Path, origin: Origin) -> Result<(IndexedMesh, Origin), String> {
    let options = meshwalk_io::LoadOptions {
        origin,
        ..meshwalk_io::LoadOptions::default()
    };
    let loaded = meshwalk_io::load(path, &options).map_err(|e| format!("{e:?}"))?;
    let origin = Origin::Fixed(loaded.scene.origin);
    let object = loaded.scene.objects.into_iter().next();
    let mesh = object
        .ok_or_else(|| "no object in the file".to_string())?
        .mesh;
    Ok((mesh, origin))
}

fn load(name: &str) -> Option<(IndexedMesh, Origin)> {
    let path = format!(
        "{}/../../../shared/models/{name}.obj",
        env!("CARGO_MANIFEST_DIR")
    );
    if !Path::new(&path).exists() {
        eprintln!("skipping: {path} not found");
        return None;
    }
    Some(load_mesh(Path::new(&path), Origin::Auto).unwrap_or_else(|e| panic!("{path}: {e}")))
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

/// One row of Open3D's `timings.json`.
struct PeerCase {
    target: usize,
    triangles: usize,
    ms: f64,
    file: PathBuf,
}

/// Open3D's outputs, as `tools/open3d-peer/simplify.py` leaves them.
struct Open3d {
    version: String,
    runs: usize,
    dir: PathBuf,
    /// By model name and ratio in whole percent (the file names' spelling).
    cases: HashMap<(String, u32), PeerCase>,
}

/// An Open3D output measured against the original.
struct PeerRow {
    triangles: usize,
    ms: f64,
    hausdorff: f32,
    mean: f32,
}

fn percent(ratio: f64) -> u32 {
    (ratio * 100.0).round() as u32
}

fn open3d_dir() -> PathBuf {
    let dir =
        std::env::var_os("MESHWALK_OPEN3D_DIR").map_or_else(|| OPEN3D_DIR.into(), PathBuf::from);
    // Without the "crates/simplify/../.." detour in what the bench prints.
    dir.canonicalize().unwrap_or(dir)
}

impl Open3d {
    /// `Ok(None)` when the folder has no `timings.json` (the peer was not run);
    /// an error names what in it could not be read.
    fn load(dir: PathBuf) -> Result<Option<Open3d>, String> {
        let timings = dir.join("timings.json");
        let text = match std::fs::read_to_string(&timings) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(format!("{}: {e}", timings.display())),
        };
        let fail = |what: &str| format!("{}: {what}", timings.display());
        let root: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| fail(&e.to_string()))?;
        let version = root
            .get("open3d_version")
            .and_then(serde_json::Value::as_str)
            .ok_or_else(|| fail("no \"open3d_version\" string"))?
            .to_string();
        let runs = root
            .get("runs")
            .and_then(serde_json::Value::as_f64)
            .unwrap_or(0.0) as usize;
        let results = root
            .get("results")
            .and_then(serde_json::Value::as_array)
            .ok_or_else(|| fail("no \"results\" array"))?;
        let mut cases = HashMap::new();
        for (i, result) in results.iter().enumerate() {
            let field = |key: &str| {
                result
                    .get(key)
                    .ok_or_else(|| fail(&format!("results[{i}] has no \"{key}\"")))
            };
            let number = |key: &str| {
                field(key)?
                    .as_f64()
                    .ok_or_else(|| fail(&format!("results[{i}].{key} is not a number")))
            };
            let model = field("model")?
                .as_str()
                .ok_or_else(|| fail(&format!("results[{i}].model is not a string")))?
                .to_string();
            let ratio = number("ratio")?;
            // NAME-RATIO.obj is the folder's naming rule; "file" says so explicitly.
            let file = match result.get("file").and_then(serde_json::Value::as_str) {
                Some(file) => dir.join(file),
                None => dir.join(format!("{model}-{}.obj", percent(ratio))),
            };
            let case = PeerCase {
                target: number("target")? as usize,
                triangles: number("triangles")? as usize,
                ms: number("ms")?,
                file,
            };
            cases.insert((model, percent(ratio)), case);
        }
        Ok(Some(Open3d {
            version,
            runs,
            dir,
            cases,
        }))
    }

    /// Open3D's output for `name` at `ratio`, measured against `original` (loaded with
    /// `origin`), or why there is none to measure.
    fn measure(
        &self,
        name: &str,
        ratio: f32,
        target: usize,
        original: &IndexedMesh,
        origin: Origin,
        compare_options: &CompareOptions,
    ) -> Result<PeerRow, String> {
        let key = (name.to_string(), percent(f64::from(ratio)));
        let case = self
            .cases
            .get(&key)
            .ok_or_else(|| format!("no {name} {} % in {}", key.1, self.dir.display()))?;
        // A different target means Open3D was given a different file (or ratio) than the
        // bench: its distances would not be comparable.
        if case.target != target {
            return Err(format!(
                "{name} {} %: Open3D's target is {} triangles, the bench's {target}",
                key.1, case.target
            ));
        }
        // The original's origin, so that both are in one frame even where the loader
        // would recentre a far-off model on its own bounding box.
        let (mesh, _) =
            load_mesh(&case.file, origin).map_err(|e| format!("{}: {e}", case.file.display()))?;
        if mesh.triangle_count() != case.triangles {
            eprintln!(
                "{}: {} triangles loaded, Open3D reported {}",
                case.file.display(),
                mesh.triangle_count(),
                case.triangles
            );
        }
        let quality = compare(original, &mesh, compare_options);
        Ok(PeerRow {
            triangles: mesh.triangle_count(),
            ms: case.ms,
            hausdorff: quality.hausdorff,
            mean: quality.mean,
        })
    }
}

/// Rows where the first of each pair is at most the second, and how many pairs.
#[derive(Default)]
struct Tally {
    wins: usize,
    rows: usize,
}

impl Tally {
    fn add<T: PartialOrd>(&mut self, ours: T, theirs: T) {
        self.rows += 1;
        if ours <= theirs {
            self.wins += 1;
        }
    }
}

/// The attribute-aware cost's own table: the textured benchmark model at 25 % and 10 %,
/// geometry-only and with `uv_weight`, beside meshoptimizer positions-only and with its
/// UV attribute weights — Hausdorff and how far the texture slides (`compare`'s UV
/// deviation: the larger of the two one-sided means, in fractions of the texture; the
/// maxima are left out, as they come from samples that meet the other chart at a seam).
fn texture_table(compare_options: &CompareOptions) -> String {
    const MODEL: &str = "spot";
    const UV_WEIGHT: f32 = 0.1;
    const MESHOPT_UV_WEIGHT: f32 = 1.0;
    let mut table = format!(
        "## Texture (`uv_weight`)\n\n{MODEL}: meshwalk endpoint placement with `uv_weight` 0 and \
         {UV_WEIGHT}; meshoptimizer positions-only and `simplify_with_attributes` with both UV \
         weights {MESHOPT_UV_WEIGHT}. UV slide: the larger one-sided mean texture-coordinate \
         deviation (fraction of the texture).\n\n\
         | target | variant | tris | ms | Hausdorff % | mean % | UV slide |\n\
         |---|---|---:|---:|---:|---:|---:|\n"
    );
    let Some((mesh, _)) = load(MODEL) else {
        return table;
    };
    let Some(uvs) = mesh.uvs.clone() else {
        table.push_str("(no UVs)\n");
        return table;
    };
    let positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
    let attributes: Vec<f32> = uvs.iter().flat_map(|uv| uv.to_array()).collect();
    let unlocked = vec![false; mesh.vertex_count()];
    for ratio in [0.25f32, 0.1] {
        let target = (f64::from(ratio) * mesh.triangle_count() as f64).round() as usize;
        let ours = |uv_weight: f32| {
            let options = SimplifyOptions {
                target: Target::Triangles(target),
                uv_weight,
                ..SimplifyOptions::default()
            };
            let mesh = &mesh;
            move || simplify(mesh, &options).expect("valid mesh").mesh
        };
        let theirs = |weight: Option<f32>| {
            let (mesh, positions, attributes, unlocked) =
                (&mesh, &positions, &attributes, &unlocked);
            move || {
                let indices = match weight {
                    None => meshopt::simplify_decoder(
                        &mesh.indices,
                        positions,
                        3 * target,
                        f32::MAX,
                        meshopt::SimplifyOptions::None,
                        None,
                    ),
                    Some(w) => meshopt::simplify_with_attributes_and_locks_decoder(
                        &mesh.indices,
                        positions,
                        attributes,
                        &[w, w],
                        // Bytes from one vertex's UV to the next; no vertex locked.
                        std::mem::size_of::<[f32; 2]>(),
                        unlocked,
                        3 * target,
                        f32::MAX,
                        meshopt::SimplifyOptions::None,
                        None,
                    ),
                };
                IndexedMesh {
                    indices,
                    material_ranges: Vec::new(),
                    ..mesh.clone()
                }
            }
        };
        let variants: [(String, Box<dyn Fn() -> IndexedMesh + '_>); 4] = [
            ("meshwalk".into(), Box::new(ours(0.0))),
            (
                format!("meshwalk uv_weight {UV_WEIGHT}"),
                Box::new(ours(UV_WEIGHT)),
            ),
            ("meshopt".into(), Box::new(theirs(None))),
            (
                format!("meshopt attributes {MESHOPT_UV_WEIGHT}"),
                Box::new(theirs(Some(MESHOPT_UV_WEIGHT))),
            ),
        ];
        let mut times = vec![Vec::with_capacity(RUNS); variants.len()];
        let mut outputs = vec![IndexedMesh::default(); variants.len()];
        // Interleaved, so that all see the same machine load.
        for _ in 0..RUNS {
            for (k, (_, run)) in variants.iter().enumerate() {
                let start = Instant::now();
                outputs[k] = run();
                times[k].push(start.elapsed());
            }
        }
        for (((name, _), output), times) in variants.iter().zip(&outputs).zip(times) {
            let quality = compare(&mesh, output, compare_options);
            let slide = [quality.uv_a_to_b, quality.uv_b_to_a]
                .iter()
                .flatten()
                .map(|side| side.mean)
                .fold(0.0f64, |a, b| a.max(f64::from(b)));
            table.push_str(&format!(
                "| {:.0} % | {name} | {} | {:.2} | {:.4} | {:.4} | {slide:.5} |\n",
                ratio * 100.0,
                output.triangle_count(),
                median(times),
                quality.hausdorff * 100.0,
                quality.mean * 100.0,
            ));
        }
    }
    table
}

/// `strict_orientation`'s own table: what the strictest orientation test costs against
/// the default run of the same model and target (interleaved), in time, triangles
/// reached and Hausdorff error — on the benchmark models and two with thin parts, where
/// the default leaves faces pointing away from the nearest original face.
fn orientation_table(compare_options: &CompareOptions) -> String {
    let mut table = String::from(
        "## Strict orientation (`strict_orientation`)\n\nmeshwalk endpoint placement, default \
         and with `strict_orientation` (every changed face against the original face nearest \
         to it), interleaved; time ratio = strict / default.\n\n\
         | model | target | default tris | default ms | strict tris | strict ms | time ratio | \
         default Hausdorff % | strict Hausdorff % |\n|---|---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for name in MODELS.into_iter().chain(["cow", "teapot"]) {
        let Some((mesh, _)) = load(name) else {
            continue;
        };
        for ratio in [0.25f32, 0.1] {
            let options = SimplifyOptions {
                target: Target::Ratio(ratio),
                ..SimplifyOptions::default()
            };
            let variants = [
                options,
                SimplifyOptions {
                    strict_orientation: true,
                    ..options
                },
            ];
            let mut times = [Vec::with_capacity(RUNS), Vec::with_capacity(RUNS)];
            let mut outputs = [None, None];
            for _ in 0..RUNS {
                for (k, options) in variants.iter().enumerate() {
                    let start = Instant::now();
                    outputs[k] = Some(simplify(&mesh, options).expect("valid mesh"));
                    times[k].push(start.elapsed());
                }
            }
            let [plain, strict] = outputs.map(|o| o.expect("ran"));
            let [plain_ms, strict_ms] = times.map(median);
            let [plain_error, strict_error] =
                [&plain, &strict].map(|r| compare(&mesh, &r.mesh, compare_options).hausdorff);
            table.push_str(&format!(
                "| {name} | {:.0} % | {} | {plain_ms:.2} | {} | {strict_ms:.2} | {:.2} | {:.4} | {:.4} |\n",
                ratio * 100.0,
                plain.triangles,
                strict.triangles,
                strict_ms / plain_ms,
                plain_error * 100.0,
                strict_error * 100.0,
            ));
        }
    }
    table
}

fn main() {
    let mut table = String::new();
    // The first 14 columns are read by other tools: new columns go after them.
    table.push_str(
        "| model | target | meshwalk tris | meshwalk ms | meshopt tris | meshopt ms | time ratio | meshwalk Hausdorff % | meshopt Hausdorff % | meshwalk mean % | meshopt mean % | optimal ms | optimal Hausdorff % | optimal mean % | Open3D tris | Open3D ms | Open3D Hausdorff % | Open3D mean % | meshopt folded faces |\n",
    );
    table.push_str(
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let dir = open3d_dir();
    let open3d = match Open3d::load(dir.clone()) {
        Ok(Some(open3d)) => {
            println!(
                "Open3D {}: {} cases from {}",
                open3d.version,
                open3d.cases.len(),
                dir.display()
            );
            Some(open3d)
        }
        Ok(None) => {
            println!(
                "Open3D skipped: no timings.json in {} (MESHWALK_OPEN3D_DIR); make it with \
                 `make bench` or tools/open3d-peer/run.sh",
                dir.display()
            );
            None
        }
        Err(e) => {
            println!("Open3D skipped: {e}");
            None
        }
    };
    print!("{table}");
    let compare_options = CompareOptions::default();
    let (mut endpoint_vs_meshopt, mut optimal_vs_open3d) = (Tally::default(), Tally::default());
    let mut optimal_faster = Tally::default();
    // Rows where meshopt's output folds faces onto others: its collapses keep no link
    // condition, ours do (and a test holds every output to none).
    let mut folded_rows = Vec::new();
    for name in MODELS {
        let Some((mesh, origin)) = load(name) else {
            continue;
        };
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
            endpoint_vs_meshopt.add(our_quality.hausdorff, their_quality.hausdorff);
            let their_folds = topology_stats(&theirs).duplicate_triangles;
            if their_folds > 0 {
                folded_rows.push(format!("{name} {:.0} %", ratio * 100.0));
            }
            let mut row = format!(
                "| {name} | {:.0} % | {} | {our_ms:.2} | {} | {their_ms:.2} | {:.2} | {:.4} | {:.4} | {:.4} | {:.4} | {optimal_ms:.2} | {:.4} | {:.4} |",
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
            let peer = open3d
                .as_ref()
                .map(|open3d| open3d.measure(name, ratio, target, &mesh, origin, &compare_options));
            match peer {
                Some(Ok(peer)) => {
                    optimal_vs_open3d.add(optimal_quality.hausdorff, peer.hausdorff);
                    optimal_faster.add(optimal_ms, peer.ms);
                    row.push_str(&format!(
                        " {} | {:.2} | {:.4} | {:.4} |",
                        peer.triangles,
                        peer.ms,
                        peer.hausdorff * 100.0,
                        peer.mean * 100.0
                    ));
                }
                Some(Err(why)) => {
                    eprintln!("Open3D cells empty: {why}");
                    row.push_str(" — | — | — | — |");
                }
                None => row.push_str(" — | — | — | — |"),
            }
            row.push_str(&format!(" {their_folds} |\n"));
            print!("{row}");
            table.push_str(&row);
        }
    }
    let open3d_summary = if open3d.is_none() {
        "Open3D: skipped (`make bench` or tools/open3d-peer/run.sh makes its outputs).".to_string()
    } else if optimal_vs_open3d.rows == 0 {
        "Open3D: no row could be measured (see the messages above the table).".to_string()
    } else {
        format!(
            "meshwalk optimal Hausdorff ≤ Open3D's: {} of {} rows; meshwalk optimal faster \
             than Open3D: {} of {} rows.",
            optimal_vs_open3d.wins,
            optimal_vs_open3d.rows,
            optimal_faster.wins,
            optimal_faster.rows
        )
    };
    let folded = if folded_rows.is_empty() {
        "none".to_string()
    } else {
        folded_rows.join(", ")
    };
    let summary = format!(
        "Verdict (unrounded Hausdorff): meshwalk endpoint Hausdorff ≤ meshopt's: {} of {} rows. \
         {open3d_summary} Rows where meshopt folds faces onto others (triangles repeating \
         another's three corners, which the link condition refuses meshwalk): {folded}.\n",
        endpoint_vs_meshopt.wins, endpoint_vs_meshopt.rows
    );
    print!("\n{summary}");
    let texture = texture_table(&compare_options);
    print!("\n{texture}");
    let orientation = orientation_table(&compare_options);
    print!("\n{orientation}");
    let open3d_note = match &open3d {
        Some(o) => format!(
            "Open3D columns: Open3D {}'s `simplify_quadric_decimation` (full collapse, the \
             peer of optimal placement) through its Python module, single thread, that call \
             only, median of {} runs, run by `tools/open3d-peer/run.sh` before this bench \
             (so not interleaved); its outputs are read back from OBJ and measured by the same \
             `compare`.",
            o.version, o.runs
        ),
        None => "Open3D columns: not run (`make bench` or `tools/open3d-peer/run.sh` makes \
                 them)."
            .to_string(),
    };
    let report = format!(
        "# meshwalk-simplify vs meshoptimizer\n\n\
         `cargo bench -p meshwalk-simplify --bench versus_meshopt` — single thread, simplification \
         call only, median of {RUNS} interleaved runs each; meshoptimizer through the `meshopt` \
         crate 0.6.2, positions only, no error limit. Hausdorff and mean: `compare` of each \
         output against the original ({} area samples + every vertex, both directions, seeded), \
         % of the original's bbox diagonal. Time ratio = meshwalk / meshopt (≤ 1 is faster). \
         meshwalk columns: endpoint placement (half-edge collapse, the default); optimal: \
         `Placement::Optimal` (full collapse, eq. 5), timed in the same interleaved runs. \
         {open3d_note} meshopt folded faces: triangles of meshopt's output that repeat \
         another's three corners (`topology_stats`' duplicate triangles), the surface folded \
         flat onto itself; meshwalk refuses such collapses (the link condition), and a test \
         holds its every output to none.\n\n\
         Machine: {}. (A shared machine; absolute times vary run to run, ratios less.)\n\n{table}\n{summary}\n{texture}\n{orientation}",
        compare_options.area_samples,
        machine()
    );
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/BENCHMARKS.md");
    if let Err(e) = std::fs::write(path, report) {
        eprintln!("could not write {path}: {e}");
    }
}
