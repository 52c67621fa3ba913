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

use meshwalk_mesh::{IndexedMesh, Origin};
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
        let root = json::parse(&text).map_err(|e| fail(&e))?;
        let version = root
            .get("open3d_version")
            .and_then(json::Value::as_str)
            .ok_or_else(|| fail("no \"open3d_version\" string"))?
            .to_string();
        let runs = root
            .get("runs")
            .and_then(json::Value::as_f64)
            .unwrap_or(0.0) as usize;
        let results = root
            .get("results")
            .and_then(json::Value::as_array)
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
            let file = match result.get("file").and_then(json::Value::as_str) {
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

fn main() {
    let mut table = String::new();
    // The first 14 columns are read by other tools: new columns go after them.
    table.push_str(
        "| model | target | meshwalk tris | meshwalk ms | meshopt tris | meshopt ms | time ratio | meshwalk Hausdorff % | meshopt Hausdorff % | meshwalk mean % | meshopt mean % | optimal ms | optimal Hausdorff % | optimal mean % | Open3D tris | Open3D ms | Open3D Hausdorff % | Open3D mean % |\n",
    );
    table.push_str(
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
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
                        " {} | {:.2} | {:.4} | {:.4} |\n",
                        peer.triangles,
                        peer.ms,
                        peer.hausdorff * 100.0,
                        peer.mean * 100.0
                    ));
                }
                Some(Err(why)) => {
                    eprintln!("Open3D cells empty: {why}");
                    row.push_str(" — | — | — | — |\n");
                }
                None => row.push_str(" — | — | — | — |\n"),
            }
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
    let summary = format!(
        "Verdict (unrounded Hausdorff): meshwalk endpoint Hausdorff ≤ meshopt's: {} of {} rows. \
         {open3d_summary}\n",
        endpoint_vs_meshopt.wins, endpoint_vs_meshopt.rows
    );
    print!("\n{summary}");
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
         {open3d_note}\n\n\
         Machine: {}. (A shared machine; absolute times vary run to run, ratios less.)\n\n{table}\n{summary}",
        compare_options.area_samples,
        machine()
    );
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/BENCHMARKS.md");
    if let Err(e) = std::fs::write(path, report) {
        eprintln!("could not write {path}: {e}");
    }
}

/// Just enough JSON to read `timings.json`: the whole grammar (RFC 8259), no
/// serialisation. The bench's only dev-dependencies are the peer and the loader, and a
/// serde stack for one small file written by our own script is not worth adding to them.
mod json {
    use std::collections::BTreeMap;

    /// A parsed JSON value.
    #[derive(Debug, PartialEq)]
    pub enum Value {
        Null,
        Bool(bool),
        Number(f64),
        String(String),
        Array(Vec<Value>),
        Object(BTreeMap<String, Value>),
    }

    impl Value {
        /// The member `key` of an object.
        pub fn get(&self, key: &str) -> Option<&Value> {
            match self {
                Value::Object(members) => members.get(key),
                _ => None,
            }
        }

        pub fn as_f64(&self) -> Option<f64> {
            match self {
                Value::Number(n) => Some(*n),
                _ => None,
            }
        }

        pub fn as_str(&self) -> Option<&str> {
            match self {
                Value::String(s) => Some(s),
                _ => None,
            }
        }

        pub fn as_array(&self) -> Option<&[Value]> {
            match self {
                Value::Array(items) => Some(items),
                _ => None,
            }
        }
    }

    /// Parses one JSON document; the error names the byte offset where it went wrong.
    pub fn parse(text: &str) -> Result<Value, String> {
        let mut parser = Parser {
            text: text.as_bytes(),
            at: 0,
        };
        let value = parser.value(0)?;
        parser.skip_space();
        if parser.at != parser.text.len() {
            return Err(parser.error("text after the JSON value"));
        }
        Ok(value)
    }

    /// Deeper nesting than this is refused rather than risking the stack.
    const MAX_DEPTH: usize = 64;

    struct Parser<'a> {
        text: &'a [u8],
        at: usize,
    }

    impl Parser<'_> {
        fn error(&self, what: &str) -> String {
            format!("invalid JSON at byte {}: {what}", self.at)
        }

        fn skip_space(&mut self) {
            while let Some(b' ' | b'\t' | b'\n' | b'\r') = self.text.get(self.at) {
                self.at += 1;
            }
        }

        fn expect(&mut self, byte: u8) -> Result<(), String> {
            self.skip_space();
            if self.text.get(self.at) == Some(&byte) {
                self.at += 1;
                Ok(())
            } else {
                Err(self.error(&format!("expected '{}'", byte as char)))
            }
        }

        fn literal(&mut self, word: &str, value: Value) -> Result<Value, String> {
            if self.text[self.at..].starts_with(word.as_bytes()) {
                self.at += word.len();
                Ok(value)
            } else {
                Err(self.error("unknown literal"))
            }
        }

        fn value(&mut self, depth: usize) -> Result<Value, String> {
            if depth > MAX_DEPTH {
                return Err(self.error("nested too deeply"));
            }
            self.skip_space();
            match self.text.get(self.at) {
                None => Err(self.error("unexpected end")),
                Some(b'{') => self.object(depth),
                Some(b'[') => self.array(depth),
                Some(b'"') => self.string().map(Value::String),
                Some(b't') => self.literal("true", Value::Bool(true)),
                Some(b'f') => self.literal("false", Value::Bool(false)),
                Some(b'n') => self.literal("null", Value::Null),
                Some(_) => self.number(),
            }
        }

        fn object(&mut self, depth: usize) -> Result<Value, String> {
            self.at += 1;
            let mut members = BTreeMap::new();
            self.skip_space();
            if self.text.get(self.at) == Some(&b'}') {
                self.at += 1;
                return Ok(Value::Object(members));
            }
            loop {
                self.skip_space();
                if self.text.get(self.at) != Some(&b'"') {
                    return Err(self.error("expected a member name"));
                }
                let key = self.string()?;
                self.expect(b':')?;
                members.insert(key, self.value(depth + 1)?);
                self.skip_space();
                match self.text.get(self.at) {
                    Some(b',') => self.at += 1,
                    Some(b'}') => {
                        self.at += 1;
                        return Ok(Value::Object(members));
                    }
                    _ => return Err(self.error("expected ',' or '}'")),
                }
            }
        }

        fn array(&mut self, depth: usize) -> Result<Value, String> {
            self.at += 1;
            let mut items = Vec::new();
            self.skip_space();
            if self.text.get(self.at) == Some(&b']') {
                self.at += 1;
                return Ok(Value::Array(items));
            }
            loop {
                items.push(self.value(depth + 1)?);
                self.skip_space();
                match self.text.get(self.at) {
                    Some(b',') => self.at += 1,
                    Some(b']') => {
                        self.at += 1;
                        return Ok(Value::Array(items));
                    }
                    _ => return Err(self.error("expected ',' or ']'")),
                }
            }
        }

        fn eat(&mut self, byte: u8) -> bool {
            let found = self.text.get(self.at) == Some(&byte);
            self.at += usize::from(found);
            found
        }

        fn digits(&mut self) -> usize {
            let start = self.at;
            while let Some(b'0'..=b'9') = self.text.get(self.at) {
                self.at += 1;
            }
            self.at - start
        }

        /// `-? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [+-]? [0-9]+)?`, JSON's number grammar,
        /// which is narrower than what `f64::from_str` accepts ("+1", "1.", "inf").
        fn number(&mut self) -> Result<Value, String> {
            let start = self.at;
            self.eat(b'-');
            match self.text.get(self.at) {
                Some(b'0') => self.at += 1,
                Some(b'1'..=b'9') => {
                    self.digits();
                }
                _ => return Err(self.error("expected a value")),
            }
            if self.eat(b'.') && self.digits() == 0 {
                return Err(self.error("expected a digit after '.'"));
            }
            if self.eat(b'e') || self.eat(b'E') {
                if !self.eat(b'+') {
                    self.eat(b'-');
                }
                if self.digits() == 0 {
                    return Err(self.error("expected a digit in the exponent"));
                }
            }
            // ASCII digits and signs only, so always UTF-8 and always an f64 spelling.
            let span = std::str::from_utf8(&self.text[start..self.at]).unwrap_or_default();
            span.parse::<f64>()
                .map(Value::Number)
                .map_err(|_| self.error("unreadable number"))
        }

        fn hex4(&mut self) -> Result<u32, String> {
            let digits = self
                .text
                .get(self.at..self.at + 4)
                .and_then(|d| std::str::from_utf8(d).ok())
                .and_then(|d| u32::from_str_radix(d, 16).ok())
                .ok_or_else(|| self.error("expected four hex digits after \\u"))?;
            self.at += 4;
            Ok(digits)
        }

        fn string(&mut self) -> Result<String, String> {
            self.at += 1;
            let mut out = String::new();
            loop {
                let start = self.at;
                while let Some(&b) = self.text.get(self.at) {
                    if b == b'"' || b == b'\\' || b < 0x20 {
                        break;
                    }
                    self.at += 1;
                }
                // The input is a &str and the run stops only at ASCII bytes, so it is
                // whole UTF-8.
                out.push_str(std::str::from_utf8(&self.text[start..self.at]).unwrap_or_default());
                match self.text.get(self.at) {
                    Some(b'"') => {
                        self.at += 1;
                        return Ok(out);
                    }
                    Some(b'\\') => {
                        self.at += 1;
                        let escape = self.text.get(self.at).copied();
                        self.at += 1;
                        match escape {
                            Some(b'"') => out.push('"'),
                            Some(b'\\') => out.push('\\'),
                            Some(b'/') => out.push('/'),
                            Some(b'b') => out.push('\u{8}'),
                            Some(b'f') => out.push('\u{c}'),
                            Some(b'n') => out.push('\n'),
                            Some(b'r') => out.push('\r'),
                            Some(b't') => out.push('\t'),
                            Some(b'u') => {
                                let mut code = self.hex4()?;
                                // Characters outside the BMP come as a surrogate pair.
                                if (0xd800..0xdc00).contains(&code)
                                    && self.text[self.at..].starts_with(b"\\u")
                                {
                                    self.at += 2;
                                    let low = self.hex4()?;
                                    if !(0xdc00..0xe000).contains(&low) {
                                        return Err(self.error("unpaired surrogate"));
                                    }
                                    code = 0x10000 + ((code - 0xd800) << 10) + (low - 0xdc00);
                                }
                                out.push(
                                    char::from_u32(code)
                                        .ok_or_else(|| self.error("unpaired surrogate"))?,
                                );
                            }
                            _ => return Err(self.error("unknown escape")),
                        }
                    }
                    Some(_) => return Err(self.error("control character in a string")),
                    None => return Err(self.error("unterminated string")),
                }
            }
        }
    }
}
