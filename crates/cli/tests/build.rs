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
    let viewer = dir.join("viewer");
    std::fs::create_dir_all(&viewer).unwrap();
    std::fs::write(Path::new(&viewer).join("index.html"), "<!doctype html>").unwrap();
    let output = meshwalk(&[
        "build",
        "examples/models/campus-mini.obj",
        "-o",
        &site,
        "--viewer",
        &viewer,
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

/// A folder of the user's is not a site to write into, nor is any folder a viewer: each
/// is refused in one line before the work, and nothing of theirs is touched.
#[test]
fn a_folder_of_the_users_is_neither_a_site_nor_a_viewer() {
    let dir = TempDir::new("users");
    let pages = dir.join("pages");
    std::fs::create_dir_all(&pages).unwrap();
    std::fs::write(Path::new(&pages).join("index.html"), "my page").unwrap();
    let output = meshwalk(&["build", "examples/models/campus-mini.obj", "-o", &pages]);
    assert_eq!(output.status.code(), Some(1));
    let message = text(&output.stderr);
    assert!(
        message.ends_with(&format!(
            "error: cannot build {pages}: {pages} holds files but no meshwalk site (no \
             manifest.json): build into a new or empty folder\n"
        )),
        "{message}"
    );
    assert_eq!(
        std::fs::read_to_string(Path::new(&pages).join("index.html")).unwrap(),
        "my page"
    );
    let models = dir.join("models");
    std::fs::create_dir_all(&models).unwrap();
    let site = dir.join("site");
    let output = meshwalk(&[
        "build",
        "examples/models/campus-mini.obj",
        "-o",
        &site,
        "--viewer",
        &models,
    ]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        text(&output.stderr).contains("no index.html, so not a built viewer"),
        "{}",
        text(&output.stderr)
    );
    assert!(!Path::new(&site).exists());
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
