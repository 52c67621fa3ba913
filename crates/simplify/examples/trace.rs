//! Runs the simplifier on one shared model: `cargo run --release --example trace -- NAME RATIO`.
//!
//! Prints meshwalk's and meshoptimizer's times (`RUNS=n`: medians of n interleaved runs).
//! `HASH=1` prints a fingerprint of the output instead, to show that a change meant to be
//! pure speed leaves every output byte as it was; `QUALITY=1` prints both Hausdorff
//! errors (`DUMP=dir` writes both outputs as OBJ). Options: `PLACEMENT=optimal`,
//! `NEAREST=1` (strict orientation), `UVW`, `FW`, `IFW`, `CREASE`.
use std::path::Path;
use std::time::Instant;

use meshwalk_simplify::{simplify, SimplifyOptions, Target};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("beetle", String::as_str);
    let ratio: f32 = args.get(2).map_or(0.25, |r| r.parse().expect("ratio"));
    let path = format!(
        "{}/../../../shared/models/{name}.obj",
        env!("CARGO_MANIFEST_DIR")
    );
    let loaded =
        meshwalk_io::load(Path::new(&path), &meshwalk_io::LoadOptions::default()).expect("loads");
    let mesh = loaded
        .scene
        .objects
        .into_iter()
        .next()
        .expect("object")
        .mesh;
    let env = |k: &str, d: f32| {
        std::env::var(k)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(d)
    };
    let options = SimplifyOptions {
        target: Target::Ratio(ratio),
        feature_weight: env("FW", meshwalk_simplify::DEFAULT_FEATURE_WEIGHT),
        inner_feature_weight: env("IFW", meshwalk_simplify::DEFAULT_INNER_FEATURE_WEIGHT),
        crease_angle_deg: env("CREASE", meshwalk_simplify::DEFAULT_CREASE_ANGLE_DEG),
        placement: if std::env::var("PLACEMENT").as_deref() == Ok("optimal") {
            meshwalk_simplify::Placement::Optimal
        } else {
            meshwalk_simplify::Placement::Endpoint
        },
        uv_weight: env("UVW", 0.0),
        strict_orientation: std::env::var_os("NEAREST").is_some(),
        ..SimplifyOptions::default()
    };
    if std::env::var_os("HASH").is_some() {
        // A fingerprint of the output, to check that a change leaves it byte for byte.
        let result = simplify(&mesh, &options).expect("valid");
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        let mut eat = |x: u32| h = (h ^ u64::from(x)).wrapping_mul(0x0100_0000_01b3);
        result.mesh.indices.iter().for_each(|&i| eat(i));
        for p in &result.mesh.positions {
            p.to_array().iter().for_each(|c| eat(c.to_bits()));
        }
        eat(result.error.to_bits());
        println!(
            "{name} {ratio}: {} triangles, output {h:016x}",
            result.triangles
        );
        return;
    }
    if std::env::var_os("QUALITY").is_some() {
        let result = simplify(&mesh, &options).expect("valid");
        let q = meshwalk_simplify::compare(
            &mesh,
            &result.mesh,
            &meshwalk_simplify::CompareOptions::default(),
        );
        let positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
        let target = (f64::from(ratio) * mesh.triangle_count() as f64).round() as usize;
        let theirs = meshwalk_mesh::IndexedMesh {
            indices: meshopt::simplify_decoder(
                &mesh.indices,
                &positions,
                3 * target,
                f32::MAX,
                meshopt::SimplifyOptions::None,
                None,
            ),
            material_ranges: Vec::new(),
            ..mesh.clone()
        };
        if let Some(dir) = std::env::var_os("DUMP") {
            let write = |m: &meshwalk_mesh::IndexedMesh, file: &str| {
                let mut out = String::new();
                for p in &m.positions {
                    out.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
                }
                for t in m.indices.chunks_exact(3) {
                    out.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
                }
                std::fs::write(Path::new(&dir).join(file), out).expect("writes");
            };
            write(&result.mesh, "ours.obj");
            write(&theirs, "theirs.obj");
        }
        let t = meshwalk_simplify::compare(
            &mesh,
            &theirs,
            &meshwalk_simplify::CompareOptions::default(),
        );
        println!(
            "{name} {ratio}: hausdorff {:.4} % (a→b {:.4}, b→a {:.4}, reported {:.4}) mean {:.4} % | meshopt {:.4} % (a→b {:.4}, b→a {:.4}) mean {:.4} % | {}",
            q.hausdorff * 100.0,
            q.a_to_b.max * 100.0,
            q.b_to_a.max * 100.0,
            result.error * 100.0,
            q.mean * 100.0,
            t.hausdorff * 100.0,
            t.a_to_b.max * 100.0,
            t.b_to_a.max * 100.0,
            t.mean * 100.0,
            if q.hausdorff <= t.hausdorff { "ok" } else { "WORSE" }
        );
        return;
    }
    let runs: usize = std::env::var("RUNS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(1);
    let positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
    let target = (f64::from(ratio) * mesh.triangle_count() as f64).round() as usize;
    let (mut ours, mut theirs) = (Vec::new(), Vec::new());
    for _ in 0..runs {
        let start = Instant::now();
        let indices = meshopt::simplify_decoder(
            &mesh.indices,
            &positions,
            3 * target,
            f32::MAX,
            meshopt::SimplifyOptions::None,
            None,
        );
        theirs.push(start.elapsed().as_secs_f64() * 1e3);
        if runs == 1 {
            println!("meshopt: {}", indices.len() / 3);
        }
        let start = Instant::now();
        let result = simplify(&mesh, &options).expect("valid");
        ours.push(start.elapsed().as_secs_f64() * 1e3);
        if runs > 1 {
            continue;
        }
        println!(
            "{name} {ratio}: {} -> {} in {:.2} ms, error {:.5}, {:?}",
            mesh.triangle_count(),
            result.triangles,
            start.elapsed().as_secs_f64() * 1e3,
            result.error,
            result.stop
        );
    }
    ours.sort_by(f64::total_cmp);
    theirs.sort_by(f64::total_cmp);
    let (a, b) = (ours[runs / 2], theirs[runs / 2]);
    let (c, d) = (ours[0], theirs[0]);
    println!(
        "{name} {ratio}: meshwalk {a:.2} ms, meshopt {b:.2} ms, ratio {:.2} (fastest: {c:.2} vs {d:.2}, ratio {:.2})",
        a / b,
        c / d
    );
}
