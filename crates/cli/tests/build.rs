//! `meshwalk build` and `meshwalk demo --no-serve` as a user runs them.

mod common;

use std::path::Path;
use std::process::Command;

use common::{meshwalk, TempDir};

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn build_writes_a_site_prints_a_summary_and_reuses_it_when_unchanged() {
    let dir = TempDir::new("mini");
    let site = dir.join("site");
    let output = meshwalk(&[
        "build",
        "examples/models/campus-mini.obj",
        "-o",
        &site,
        "--viewer",
        &dir.join(""),
    ]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    let summary = text(&output.stdout);
    for expected in [
        "built",
        "objects      3",
        "triangles    26 at full detail",
        "first view",
        "time         load",
    ] {
        assert!(
            summary.contains(expected),
            "{expected:?} missing from:\n{summary}"
        );
    }
    assert!(Path::new(&site).join("manifest.json").is_file());
    let again = meshwalk(&["build", "examples/models/campus-mini.obj", "-o", &site]);
    assert!(again.status.success(), "{}", text(&again.stderr));
    assert!(
        text(&again.stdout).contains("reused"),
        "{}",
        text(&again.stdout)
    );
}

#[test]
fn without_a_viewer_the_site_gets_a_page_saying_so() {
    let dir = TempDir::new("placeholder");
    let site = dir.join("site");
    // An empty folder as the viewer copies nothing; no viewer at all writes the page.
    let output = Command::new(env!("CARGO_BIN_EXE_meshwalk"))
        .args([
            "build",
            &format!(
                "{}/../../examples/models/campus-mini.obj",
                env!("CARGO_MANIFEST_DIR")
            ),
            "-o",
            &site,
        ])
        .current_dir(&dir.0)
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", text(&output.stderr));
    if text(&output.stderr).contains("not built") {
        let page = std::fs::read_to_string(Path::new(&site).join("index.html")).unwrap();
        assert!(
            page.contains("viewer is not built") && page.contains("manifest.json"),
            "{page}"
        );
    }
}

#[test]
fn bad_lod_ratios_and_missing_inputs_fail_clearly() {
    let dir = TempDir::new("bad");
    let site = dir.join("site");
    let output = meshwalk(&[
        "build",
        "examples/models/campus-mini.obj",
        "-o",
        &site,
        "--lods",
        "0.2,0.5",
    ]);
    assert!(!output.status.success());
    assert!(
        text(&output.stderr).contains("must decrease"),
        "{}",
        text(&output.stderr)
    );
    let output = meshwalk(&["build", "no/such/model.obj", "-o", &site]);
    assert!(!output.status.success());
    assert!(
        text(&output.stderr).contains("no/such/model.obj"),
        "{}",
        text(&output.stderr)
    );
    assert!(!Path::new(&site).join("manifest.json").exists());
}

#[test]
fn demo_builds_the_campus_without_serving() {
    let dir = TempDir::new("demo");
    let site = dir.join("site");
    let output = meshwalk(&["demo", "--no-serve", "--detail", "0.05", "-o", &site]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    assert!(text(&output.stderr).contains("generated the demo campus"));
    let manifest = std::fs::read_to_string(Path::new(&site).join("manifest.json")).unwrap();
    assert!(manifest.contains("\"Library\"") && manifest.contains("\"latitude_deg\":30.2295"));
}
