//! Every GLB `meshwalk simplify` writes passes the Khronos glTF-Validator (issue #3).
//! Simplifies real shared models with the built binary, runs
//! `tools/gltf-validator/validate.mjs` (node) over every file written, and loads each
//! back with `meshwalk info --json` to check the triangle count the command reported.

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;
mod common;

use common::{meshwalk, shared, stderr, workspace, TempDir};
use std::time::Instant;

/// `meshwalk info --json FILE`.
fn info(file: &str) -> serde_json::Value {
    let output = meshwalk(&["info", "--json", file]);
    assert!(output.status.success(), "info {file}: {}", stderr(&output));
    serde_json::from_slice(&output.stdout).unwrap()
}

/// The `wrote OUT: BEFORE → AFTER triangles (…)` lines simplify prints to stderr, by OUT.
fn reported(message: &str) -> BTreeMap<String, (u64, u64)> {
    message
        .lines()
        .filter_map(|line| {
            let rest = line.strip_prefix("wrote ")?;
            let (path, counts) = rest.rsplit_once(": ")?;
            let (before, after) = counts.split_once(" → ")?;
            let after = after.split_once(" triangles")?.0;
            Some((
                path.to_string(),
                (before.parse().ok()?, after.parse().ok()?),
            ))
        })
        .collect()
}

/// The attribute names of every primitive in a GLB's JSON chunk.
fn glb_attributes(file: &str) -> BTreeSet<String> {
    let bytes = std::fs::read(file).unwrap();
    assert_eq!(&bytes[0..4], b"glTF", "{file} is a GLB");
    let length = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    assert_eq!(&bytes[16..20], b"JSON", "{file}: first chunk is JSON");
    let json: serde_json::Value = serde_json::from_slice(&bytes[20..20 + length]).unwrap();
    json["meshes"]
        .as_array()
        .into_iter()
        .flatten()
        .flat_map(|mesh| mesh["primitives"].as_array().into_iter().flatten())
        .flat_map(|primitive| primitive["attributes"].as_object().into_iter().flatten())
        .map(|(name, _)| name.clone())
        .collect()
}

/// Runs the Khronos validator over `files`; panics naming each file with errors.
fn validate(files: &[String]) {
    let tool = workspace().join("tools/gltf-validator");
    assert!(
        tool.join("node_modules/gltf-validator").is_dir(),
        "the glTF validator is not installed; run: npm ci --prefix tools/gltf-validator"
    );
    let output = Command::new("node")
        .arg(tool.join("validate.mjs"))
        .args(files)
        .output()
        .expect("node runs (node 20 or later is needed)");
    let report = String::from_utf8_lossy(&output.stdout);
    eprintln!("{report}{}", String::from_utf8_lossy(&output.stderr));
    assert_eq!(report.lines().count(), files.len(), "one line per file");
    let failing: Vec<&str> = report
        .lines()
        .filter(|line| !line.contains(": 0 errors,"))
        .collect();
    assert!(
        output.status.success() && failing.is_empty(),
        "the validator found errors:\n{}",
        failing.join("\n")
    );
}

/// What one case expects of the run.
struct Case<'a> {
    /// Model path under ../shared.
    model: &'a str,
    /// Options after `simplify IN OUT`.
    options: &'a [&'a str],
    /// Output file name in the temp folder.
    output: &'a str,
    /// The files the run must write (names in the temp folder).
    written: &'a [&'a str],
    /// Attributes every written GLB must keep.
    attributes: &'a [&'a str],
}

/// Simplifies, validates every GLB in the output folder and checks each against the
/// summary: the file loads, holds the reported triangles, keeps the input's objects,
/// materials and the required attributes. Returns each file's (before, after) and what
/// simplify printed to stderr.
fn simplify_and_validate(case: &Case) -> Option<(Vec<(u64, u64)>, String)> {
    let model = shared(case.model)?;
    let started = Instant::now();
    let dir = TempDir::new(&case.output.replace('.', "-"));
    let out = dir.join(case.output);
    let mut args = vec!["simplify", model.as_str(), out.as_str()];
    args.extend(case.options);
    let output = meshwalk(&args);
    let message = stderr(&output);
    eprintln!("{message}");
    assert!(output.status.success(), "simplify {model}: {message}");

    let mut on_disk: Vec<String> = std::fs::read_dir(&dir.0)
        .unwrap()
        .map(|entry| entry.unwrap().path().display().to_string())
        .collect();
    on_disk.sort();
    let mut expected: Vec<String> = case.written.iter().map(|name| dir.join(name)).collect();
    expected.sort();
    assert_eq!(on_disk, expected, "the files simplify wrote");
    let summary = reported(&message);
    assert_eq!(
        summary.keys().cloned().collect::<Vec<_>>(),
        expected,
        "one summary line per file written:\n{message}"
    );

    validate(&expected);

    let input = info(&model);
    let counts = expected
        .iter()
        .map(|file| {
            let (before, after) = summary[file];
            assert_eq!(Some(before), input["triangles"].as_u64(), "{file}: before");
            assert!(after <= before, "{file}: {before} → {after}");
            let loaded = info(file);
            assert_eq!(
                loaded["triangles"].as_u64(),
                Some(after),
                "{file}: triangles"
            );
            assert_eq!(loaded["objects"], input["objects"], "{file}: objects");
            assert_eq!(
                loaded["materials"].as_array().map(Vec::len),
                input["materials"].as_array().map(Vec::len),
                "{file}: materials"
            );
            let attributes = glb_attributes(file);
            for attribute in case.attributes {
                assert!(
                    attributes.contains(*attribute),
                    "{file}: no {attribute} in {attributes:?}"
                );
            }
            (before, after)
        })
        .collect();
    eprintln!(
        "{} {}: {:.2} s",
        case.model,
        case.options.join(" "),
        started.elapsed().as_secs_f64()
    );
    Some((counts, message))
}

#[test]
fn spot_with_uv_seams_at_a_quarter_both_placements() {
    for placement in ["endpoint", "optimal"] {
        let output = format!("spot-{placement}.glb");
        let Some((counts, _)) = simplify_and_validate(&Case {
            model: "models/spot.obj",
            options: &["--ratio", "0.25", "--placement", placement],
            output: &output,
            written: &[&output],
            attributes: &["POSITION", "TEXCOORD_0"],
        }) else {
            return;
        };
        let (before, after) = counts[0];
        assert!(after * 3 < before, "{placement}: {before} → {after}");
    }
}

#[test]
fn beetle_with_normals_at_a_tenth() {
    let Some((counts, _)) = simplify_and_validate(&Case {
        model: "models/beetle.obj",
        options: &["--ratio", "0.1"],
        output: "beetle.glb",
        written: &["beetle.glb"],
        attributes: &["POSITION", "NORMAL"],
    }) else {
        return;
    };
    let (before, after) = counts[0];
    assert!(after * 5 < before, "{before} → {after}");
}

#[test]
fn fandisk_levels_each_validate() {
    let Some((counts, _)) = simplify_and_validate(&Case {
        model: "models/fandisk.obj",
        options: &["--lods", "0.5,0.25,0.1"],
        output: "fandisk.glb",
        written: &["fandisk-lod1.glb", "fandisk-lod2.glb", "fandisk-lod3.glb"],
        attributes: &["POSITION"],
    }) else {
        return;
    };
    assert!(
        counts.windows(2).all(|pair| pair[1].1 < pair[0].1),
        "levels shrink: {counts:?}"
    );
}

/// koupelna4: six objects, seven textured materials (JPG and PNG, embedded in the GLB).
#[test]
fn several_objects_and_textured_materials_at_a_half() {
    let Some((counts, _)) = simplify_and_validate(&Case {
        model: "scenes/koupelna/koupelna4.3DS",
        options: &["--ratio", "0.5"],
        output: "koupelna4.glb",
        written: &["koupelna4.glb"],
        attributes: &["POSITION", "TEXCOORD_0"],
    }) else {
        return;
    };
    let (before, after) = counts[0];
    assert!(after < before, "{before} → {after}");
}

/// The tree is nearly all seams: simplify may stop short of the target (today it keeps
/// all 760 triangles), but then it must say so, and what it writes must still be valid.
#[test]
fn tree_of_seams_writes_a_valid_glb_and_says_when_it_stops_short() {
    let Some((counts, message)) = simplify_and_validate(&Case {
        model: "models/tree.obj",
        options: &["--ratio", "0.5"],
        output: "tree.glb",
        written: &["tree.glb"],
        attributes: &["POSITION", "NORMAL", "TEXCOORD_0"],
    }) else {
        return;
    };
    let (before, after) = counts[0];
    if after > before / 2 + 1 {
        assert!(
            message.contains("stopped short of the target"),
            "{before} → {after} without a note:\n{message}"
        );
    }
}
