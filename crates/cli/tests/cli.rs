//! The `meshwalk` binary as a user runs it: output, exit codes, and never losing a file.

mod common;

use std::path::Path;
use std::process::Command;

use common::{meshwalk, shared, stderr, stdout, workspace, TempDir};

const CAMPUS: &str = "examples/models/campus-mini.obj";

#[test]
fn info_describes_the_demo_campus() {
    let output = meshwalk(&["info", CAMPUS]);
    assert!(output.status.success(), "{}", stderr(&output));
    let text = stdout(&output);
    for expected in [
        "objects     3",
        "triangles   26",
        "vertices    20",
        "Library",
        "Dormitory 1",
        "brick",
        "4 boundary edges",
    ] {
        assert!(text.contains(expected), "missing {expected:?} in\n{text}");
    }
}

#[test]
fn info_json_is_machine_readable() {
    let output = meshwalk(&["info", "--json", CAMPUS]);
    assert!(output.status.success(), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_str(&stdout(&output)).unwrap();
    assert_eq!(report["objects"], 3);
    assert_eq!(report["triangles"], 26);
    assert_eq!(
        report["bounds"]["max"],
        serde_json::json!([30.0, 18.0, 30.0])
    );
    assert_eq!(report["per_object"][1]["name"], "Library");
    assert_eq!(report["topology"]["non_manifold_edges"], 0);
}

/// Object names come from the file: printed, a control character is its escape, so
/// that a name cannot clear the screen or set the terminal's title.
#[test]
fn info_prints_names_that_cannot_steer_the_terminal() {
    let dir = TempDir::new("names");
    let model = dir.join("escape.obj");
    std::fs::write(
        &model,
        "o a\x1b[2Jb\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\no c\nv 0 0 1\nf 1 2 4\n",
    )
    .unwrap();
    let output = meshwalk(&["info", &model]);
    assert!(output.status.success(), "{}", stderr(&output));
    let text = stdout(&output);
    assert!(!text.contains('\x1b'), "{text:?}");
    assert!(text.contains("a\\u{1b}[2Jb"), "{text}");
}

/// A file that cannot be read among several is said, and the rest are described
/// still (it stopped at the first); the run fails, saying how many.
#[test]
fn info_describes_every_file_it_can_and_fails_for_the_others() {
    let output = meshwalk(&["info", "--json", CAMPUS, "no/such.obj", CAMPUS]);
    assert_eq!(output.status.code(), Some(1));
    let reports: Vec<serde_json::Value> = serde_json::Deserializer::from_str(&stdout(&output))
        .into_iter()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(reports.len(), 2);
    let message = stderr(&output);
    assert!(
        message.contains("error: no/such.obj: cannot open"),
        "{message}"
    );
    assert!(
        message.ends_with("error: 1 of 3 files could not be read\n"),
        "{message}"
    );
}

#[test]
fn a_bad_file_is_one_line_naming_the_place_and_a_failure() {
    let dir = TempDir::new("bad");
    let bad = dir.join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nf 1 2 7\n").unwrap();
    let output = meshwalk(&["info", &bad]);
    assert_eq!(output.status.code(), Some(1));
    let message = stderr(&output);
    assert_eq!(message.lines().count(), 1, "{message}");
    assert!(
        message.starts_with("error: ") && message.contains("bad.obj:3: vertex index 7"),
        "{message}"
    );
}

#[test]
fn missing_and_unknown_files_fail_clearly() {
    let output = meshwalk(&["info", "no/such/model.obj"]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        stderr(&output).contains("no/such/model.obj: cannot open"),
        "{}",
        stderr(&output)
    );
    let output = meshwalk(&["info", "README.md"]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        stderr(&output).contains("unknown model format"),
        "{}",
        stderr(&output)
    );
}

#[test]
fn convert_never_overwrites_unless_forced() {
    let dir = TempDir::new("overwrite");
    let out = dir.join("campus.obj");
    std::fs::write(&out, "precious").unwrap();
    let output = meshwalk(&["convert", CAMPUS, &out]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        stderr(&output).contains("already exists (pass --force to overwrite)"),
        "{}",
        stderr(&output)
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious");
    assert!(
        !Path::new(&dir.join("campus.mtl")).exists(),
        "nothing is written when one file is refused"
    );

    let output = meshwalk(&["convert", "--force", CAMPUS, &out]);
    assert!(output.status.success(), "{}", stderr(&output));
    let again = meshwalk(&["info", "--json", &out]);
    let report: serde_json::Value = serde_json::from_str(&stdout(&again)).unwrap();
    assert_eq!(report["triangles"], 26);
    assert_eq!(
        report["materials"][1]["name"], "brick",
        "the MTL was written beside the OBJ"
    );
}

#[test]
fn convert_refuses_an_unknown_output_format() {
    let dir = TempDir::new("format");
    let output = meshwalk(&["convert", CAMPUS, &dir.join("campus.fbx")]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        stderr(&output).contains("unknown output format (expected .obj or .glb)"),
        "{}",
        stderr(&output)
    );
}

#[test]
fn help_explains_the_options() {
    let text = stdout(&meshwalk(&["convert", "--help"]));
    for expected in ["--up", "--asset-root", "--force", ".glb"] {
        assert!(text.contains(expected), "missing {expected} in\n{text}");
    }
}

#[test]
fn serve_prints_its_url_and_serves_the_site() {
    use std::io::{BufRead, BufReader, Read, Write};
    let dir = TempDir::new("serve");
    let site = dir.join("site");
    let built = meshwalk(&["build", "examples/models/campus-mini.obj", "-o", &site]);
    assert!(built.status.success(), "{}", stderr(&built));
    let mut child = Command::new(env!("CARGO_BIN_EXE_meshwalk"))
        .args(["serve", &site, "--port", "0"])
        .current_dir(workspace())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut url = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut url)
        .unwrap();
    let address = url
        .trim()
        .trim_start_matches("http://")
        .trim_end_matches('/');
    assert!(
        address.starts_with("127.0.0.1:"),
        "loopback by default: {url}"
    );
    let mut stream = std::net::TcpStream::connect(address).unwrap();
    stream
        .set_read_timeout(Some(std::time::Duration::from_secs(10)))
        .unwrap();
    write!(
        stream,
        "GET /manifest.json HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut response = String::new();
    stream.read_to_string(&mut response).unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(response.starts_with("HTTP/1.1 200"), "{response}");
    assert!(response.contains("\"format\""), "{response}");
}

/// A folder that is not a site would be served whole (its `.git`, its keys), to the
/// network with `--host 0.0.0.0`: refused in one line.
#[test]
fn serve_refuses_a_folder_that_is_not_a_site() {
    let output = meshwalk(&["serve", "examples/models", "--port", "0"]);
    assert_eq!(output.status.code(), Some(1));
    assert_eq!(
        stderr(&output).trim(),
        "error: examples/models is not a meshwalk site (no manifest.json): give the folder \
         `meshwalk build` wrote"
    );
    let dir = TempDir::new("serve-corrupt");
    std::fs::write(dir.0.join("manifest.json"), "{\"mine\": 1}").unwrap();
    let output = meshwalk(&["serve", &dir.join(""), "--port", "0"]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        stderr(&output).contains("(its manifest.json is not a meshwalk manifest)"),
        "{}",
        stderr(&output)
    );
}

#[test]
fn serve_refuses_a_missing_site_in_one_line() {
    let output = meshwalk(&["serve", "no/such/site"]);
    assert_eq!(output.status.code(), Some(1));
    assert_eq!(
        stderr(&output).trim(),
        "error: cannot open the site folder no/such/site: No such file or directory (os error 2)"
    );
}

fn triangles_in(file: &str) -> u64 {
    let output = meshwalk(&["info", "--json", file]);
    assert!(output.status.success(), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_str(&stdout(&output)).unwrap();
    report["triangles"].as_u64().unwrap()
}

/// `meshwalk compare --json` of `other` against `reference`.
fn compare_report(reference: &str, other: &str) -> serde_json::Value {
    let output = meshwalk(&["compare", "--json", reference, other]);
    assert!(output.status.success(), "{}", stderr(&output));
    serde_json::from_str(&stdout(&output)).unwrap()
}

#[test]
fn simplify_reaches_a_ratio_and_reports_it() {
    let Some(fandisk) = shared("models/fandisk.obj") else {
        return;
    };
    let dir = TempDir::new("simplify");
    let out = dir.join("fandisk.glb");
    let output = meshwalk(&["simplify", &fandisk, &out, "--ratio", "0.1"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let message = stderr(&output);
    assert!(
        message.contains("12946 → 1294 triangles (10.0 %)"),
        "{message}"
    );
    assert!(
        message.contains("of the bounding-box diagonal"),
        "{message}"
    );
    assert_eq!(triangles_in(&out), 1294);
}

/// `--max-error` stops at the bound: the summary reports an error under it, `compare`
/// measures the output within 1.7 times it (the simplifier's models test), and the run
/// ends (it went round two collapses forever before).
#[test]
fn simplify_keeps_an_error_bound() {
    let Some(spot) = shared("models/spot.obj") else {
        return;
    };
    let dir = TempDir::new("bound");
    let out = dir.join("spot.glb");
    let output = meshwalk(&["simplify", &spot, &out, "--max-error", "0.01"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let message = stderr(&output);
    let reported: f64 = (message.split("error ").nth(1))
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|e| e.parse().ok())
        .unwrap_or_else(|| panic!("no error in:\n{message}"));
    assert!(reported > 0.0 && reported <= 0.01, "{message}");
    let kept = triangles_in(&out);
    assert!(kept < triangles_in(&spot) / 4, "{kept}");
    let measured = compare_report(&spot, &out)["hausdorff"].as_f64().unwrap();
    assert!(measured <= 1.7 * 0.01, "{measured}");
}

#[test]
fn simplify_writes_one_file_per_level() {
    let Some(spot) = shared("models/spot.obj") else {
        return;
    };
    let dir = TempDir::new("lods");
    let output = meshwalk(&[
        "simplify",
        &spot,
        &dir.join("spot.glb"),
        "--lods",
        "0.5,0.25,0.1",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let counts: Vec<u64> = (1..=3)
        .map(|level| triangles_in(&dir.join(&format!("spot-lod{level}.glb"))))
        .collect();
    assert_eq!(counts, [2928, 1464, 586]);
    // Each level's error is of the original, its steps summed: it never goes down (it
    // was each step's own, and could).
    let errors: Vec<f64> = (stderr(&output).lines())
        .filter_map(|l| l.split_once("; error ")?.1.split_once(' ')?.0.parse().ok())
        .collect();
    assert_eq!(errors.len(), 3, "{}", stderr(&output));
    assert!(errors.windows(2).all(|w| w[0] < w[1]), "{errors:?}");
    assert!(
        stderr(&output).contains("of the bounding-box diagonal (the levels' steps summed)"),
        "{}",
        stderr(&output)
    );
}

/// Outputs are checked before any work: a level that exists stops the run before the
/// first is written, and an unknown format before anything is simplified (the one line
/// on stderr is the error, no summary).
#[test]
fn simplify_refuses_its_outputs_before_the_work() {
    let dir = TempDir::new("refuse");
    let existing = dir.join("campus-lod2.glb");
    std::fs::write(&existing, "precious").unwrap();
    let output = meshwalk(&[
        "simplify",
        CAMPUS,
        &dir.join("campus.glb"),
        "--lods",
        "0.5,0.25",
    ]);
    assert_eq!(output.status.code(), Some(1));
    let message = stderr(&output);
    assert_eq!(message.lines().count(), 1, "{message}");
    assert!(
        message.contains("campus-lod2.glb: already exists (pass --force to overwrite)"),
        "{message}"
    );
    assert!(!Path::new(&dir.join("campus-lod1.glb")).exists());
    assert_eq!(std::fs::read_to_string(&existing).unwrap(), "precious");
    let output = meshwalk(&["simplify", CAMPUS, &dir.join("campus.fbx")]);
    assert_eq!(output.status.code(), Some(1));
    let message = stderr(&output);
    assert_eq!(message.lines().count(), 1, "{message}");
    assert!(message.contains("unknown output format"), "{message}");
}

/// The tree's faces share positions but hardly ever normals: with seams kept nothing
/// collapses, and the note says how to go on; `--tear-seams` reaches the target.
#[test]
fn simplify_tears_seams_only_when_asked() {
    let Some(tree) = shared("models/tree.obj") else {
        return;
    };
    let dir = TempDir::new("seams");
    let kept = dir.join("kept.glb");
    let output = meshwalk(&["simplify", &tree, &kept, "--ratio", "0.25"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let message = stderr(&output);
    assert!(message.contains("stopped short of the target"), "{message}");
    assert!(
        message.contains("would have torn a UV or normal seam"),
        "{message}"
    );
    assert!(message.contains("--tear-seams"), "{message}");
    assert_eq!(triangles_in(&kept), 760);
    let torn = dir.join("torn.glb");
    let output = meshwalk(&["simplify", &tree, &torn, "--ratio", "0.25", "--tear-seams"]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(
        !stderr(&output).contains("stopped short"),
        "{}",
        stderr(&output)
    );
    assert_eq!(triangles_in(&torn), 190);
    // Under an error bound too: the seams keep the whole tree, and the note says so.
    let bounded = dir.join("bounded.glb");
    for tearing in [false, true] {
        let mut args = vec![
            "simplify",
            &tree,
            &bounded,
            "--max-error",
            "0.005",
            "--force",
        ];
        if tearing {
            args.push("--tear-seams");
        }
        let output = meshwalk(&args);
        assert!(output.status.success(), "{}", stderr(&output));
        let message = stderr(&output);
        assert_eq!(
            message.contains("--tear-seams lets the seams go"),
            !tearing,
            "{message}"
        );
        assert_eq!(triangles_in(&bounded) == 760, !tearing, "{message}");
    }
}

/// Beetle cannot reach 1 %: the note says what held it back — mostly faces that would
/// fold and the sheets of its non-manifold edges — and, once seams may tear, no longer
/// suggests tearing them.
#[test]
fn simplify_says_what_stopped_it_short() {
    let Some(beetle) = shared("models/beetle.obj") else {
        return;
    };
    let dir = TempDir::new("short");
    let out = dir.join("beetle.glb");
    for extra in [None, Some("--tear-seams")] {
        let mut args = vec!["simplify", &beetle, &out, "--ratio", "0.01"];
        args.extend(extra);
        args.push("--force");
        let output = meshwalk(&args);
        assert!(output.status.success(), "{}", stderr(&output));
        let message = stderr(&output);
        let note = message
            .lines()
            .find(|l| l.starts_with("note:"))
            .unwrap_or_else(|| panic!("no note:\n{message}"));
        assert!(
            note.contains("`VWBUG` stopped short of the target"),
            "{note}"
        );
        assert!(note.contains("non-manifold edges"), "{note}");
        assert!(
            note.contains("would have flipped or folded a face"),
            "{note}"
        );
        assert_eq!(note.contains("--tear-seams"), extra.is_none(), "{note}");
    }
}

/// A scene's budget below what its objects can reach: every object goes as far as it
/// can, and the note says so and what held them back, as it does for one object — the
/// bathroom at a tenth stops at 600 triangles, its walls' UV seams kept, and reaches the
/// tenth once they may tear.
#[test]
fn simplify_says_when_a_scene_s_budget_is_below_its_objects_reach() {
    let Some(bathroom) = shared("scenes/koupelna/koupelna4.3DS") else {
        return;
    };
    let dir = TempDir::new("scene-short");
    let out = dir.join("bathroom.glb");
    let output = meshwalk(&["simplify", &bathroom, &out, "--ratio", "0.1"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let message = stderr(&output);
    let note = message
        .lines()
        .find(|l| l.starts_with("note:"))
        .unwrap_or_else(|| panic!("no note:\n{message}"));
    assert!(
        note.contains("6 objects (e.g. `steny`) stopped short of the target"),
        "{note}"
    );
    assert!(
        note.contains("would have torn a UV or normal seam"),
        "{note}"
    );
    assert!(note.contains("--tear-seams"), "{note}");
    let budget = (triangles_in(&bathroom) as f64 * 0.1).round() as u64;
    assert!(triangles_in(&out) > budget, "{}", triangles_in(&out));
    let output = meshwalk(&[
        "simplify",
        &bathroom,
        &out,
        "--ratio",
        "0.1",
        "--tear-seams",
        "--force",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(!stderr(&output).contains("note:"), "{}", stderr(&output));
    assert_eq!(triangles_in(&out), budget);
}

/// `--triangles` on a scene shares the budget by error, not by size: a house of 83
/// objects at a quarter of its triangles keeps its slabs and roofs (12 triangles each,
/// which `--ratio 0.25 --per-object` presses into tetrahedra) and takes the triangles
/// from where they can be spared, at under a tenth of the error (0.23 % of the diagonal
/// against 7.4 %). `--ratio 0.25` alone shares the same budget the same way.
#[test]
fn simplify_shares_a_triangle_budget_among_objects_by_error() {
    let Some(house) = shared("scenes/fzk_haus/fzk_haus.obj") else {
        return;
    };
    let dir = TempDir::new("share");
    let hausdorff = |file: &str| compare_report(&house, file)["hausdorff"].as_f64().unwrap();
    let (by_error, by_ratio) = (dir.join("by-error.glb"), dir.join("by-ratio.glb"));
    let budget = triangles_in(&house) / 4;
    let output = meshwalk(&[
        "simplify",
        &house,
        &by_error,
        "--triangles",
        &budget.to_string(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let output = meshwalk(&[
        "simplify",
        &house,
        &by_ratio,
        "--ratio",
        "0.25",
        "--per-object",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let shared_ratio = dir.join("shared-ratio.glb");
    let output = meshwalk(&["simplify", &house, &shared_ratio, "--ratio", "0.25"]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(
        (triangles_in(&house) as f64 * 0.25).round() as u64,
        budget,
        "the house's quarter is a whole number of triangles"
    );
    assert!(
        std::fs::read(&shared_ratio).unwrap() == std::fs::read(&by_error).unwrap(),
        "--ratio 0.25 on the house wrote other bytes than --triangles {budget}"
    );
    // A ratio the simplifier would refuse is refused before the plan, not turned into
    // a budget that keeps everything.
    let output = meshwalk(&["simplify", &house, &dir.join("bad.glb"), "--ratio", "1.5"]);
    assert!(!output.status.success());
    assert!(
        stderr(&output).contains("--ratio is 1.5, expected 0..=1"),
        "{}",
        stderr(&output)
    );
    let kept = triangles_in(&by_error);
    assert!(kept <= budget + budget / 100, "{kept} of {budget}");
    let (shared_by_error, per_object) = (hausdorff(&by_error), hausdorff(&by_ratio));
    eprintln!(
        "house at a quarter: {kept} triangles by error, Hausdorff {shared_by_error:.4}; \
         {} per object, {per_object:.4}",
        triangles_in(&by_ratio)
    );
    assert!(
        shared_by_error < per_object / 10.0,
        "{shared_by_error} vs {per_object}"
    );
}

/// A scene's objects are simplified side by side, in whatever order the threads take
/// them; the output must not depend on it: two runs on the house (83 objects) write the
/// same bytes.
#[test]
fn simplify_writes_the_same_bytes_however_the_objects_are_scheduled() {
    let Some(house) = shared("scenes/fzk_haus/fzk_haus.obj") else {
        return;
    };
    let dir = TempDir::new("same");
    let outputs = ["first.glb", "second.glb"].map(|name| {
        let path = dir.join(name);
        let output = meshwalk(&["simplify", &house, &path, "--ratio", "0.3", "--per-object"]);
        assert!(output.status.success(), "{}", stderr(&output));
        std::fs::read(&path).unwrap()
    });
    assert!(outputs[0] == outputs[1], "two runs wrote different bytes");
}

/// `--lods` on a scene shares each level's triangles by error too: the house's first
/// two levels (a half and a quarter) come within 1 % of their budgets at under a tenth
/// of the Hausdorff error that `--ratio --per-object` reaches (0.01 % against 6.9 % at a
/// half, 0.23 % against 7.4 % at a quarter), and each level is coarser than the one
/// before.
#[test]
fn simplify_shares_every_lod_level_by_error() {
    let Some(house) = shared("scenes/fzk_haus/fzk_haus.obj") else {
        return;
    };
    let dir = TempDir::new("share-lods");
    let hausdorff = |file: &str| compare_report(&house, file)["hausdorff"].as_f64().unwrap();
    let output = meshwalk(&[
        "simplify",
        &house,
        &dir.join("house.glb"),
        "--lods",
        "0.5,0.25",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let total = triangles_in(&house);
    let mut previous = total;
    for (level, ratio) in [(1, "0.5"), (2, "0.25")] {
        let lod = dir.join(&format!("house-lod{level}.glb"));
        let per_object = dir.join(&format!("per-object-{ratio}.glb"));
        let output = meshwalk(&[
            "simplify",
            &house,
            &per_object,
            "--ratio",
            ratio,
            "--per-object",
        ]);
        assert!(output.status.success(), "{}", stderr(&output));
        let (kept, budget) = (
            triangles_in(&lod),
            (ratio.parse::<f64>().unwrap() * total as f64) as u64,
        );
        assert!(
            kept <= budget + budget / 100 && kept < previous,
            "level {level}: {kept} of {budget}"
        );
        let (by_error, by_size) = (hausdorff(&lod), hausdorff(&per_object));
        eprintln!("house level {level}: {kept} triangles, Hausdorff {by_error:.4}; per object {by_size:.4}");
        assert!(
            by_error < by_size / 10.0,
            "level {level}: {by_error} vs {by_size}"
        );
        previous = kept;
    }
}

/// The texture-aware cost keeps spot's texture steadier (the bench measures by how much)
/// and refuses a negative weight in one line.
#[test]
fn simplify_weighs_the_texture_when_asked() {
    let Some(spot) = shared("models/spot.obj") else {
        return;
    };
    let dir = TempDir::new("uv-weight");
    let slide = |file: &str| {
        compare_report(&spot, file)["uv"]["reference_to_other"]["mean"]
            .as_f64()
            .unwrap()
    };
    let mut slides = Vec::new();
    for weight in ["0", "0.3"] {
        let out = dir.join(&format!("spot-{weight}.glb"));
        let output = meshwalk(&[
            "simplify",
            &spot,
            &out,
            "--ratio",
            "0.25",
            "--uv-weight",
            weight,
        ]);
        assert!(output.status.success(), "{}", stderr(&output));
        slides.push(slide(&out));
    }
    assert!(slides[1] < 0.8 * slides[0], "texture slides {slides:?}");
    let output = meshwalk(&["simplify", &spot, &dir.join("x.glb"), "--uv-weight", "-1"]);
    assert_eq!(output.status.code(), Some(1));
    let message = stderr(&output);
    assert_eq!(message.lines().count(), 1, "{message}");
    assert!(message.contains("--uv-weight is -1"), "{message}");
}

#[test]
fn simplify_keeps_every_face_facing_its_nearest_original_when_strict() {
    let Some(cow) = shared("models/cow.obj") else {
        return;
    };
    let dir = TempDir::new("strict");
    let out = dir.join("cow.glb");
    let output = meshwalk(&[
        "simplify",
        &cow,
        &out,
        "--ratio",
        "0.1",
        "--strict-orientation",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("5804 → 580 triangles"),
        "{}",
        stderr(&output)
    );
    assert_eq!(triangles_in(&out), 580);
}

#[test]
fn simplify_rejects_rising_levels() {
    let output = meshwalk(&["simplify", CAMPUS, "x.glb", "--lods", "0.5,0.5"]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        stderr(&output).contains("--lods needs decreasing fractions")
            && stderr(&output).contains("(0.5 does not come below 0.5)"),
        "{}",
        stderr(&output)
    );
}

/// `--lods` takes values that start with a hyphen (a negative fraction is refused by
/// range), so an option right after it is read as its value: the error says to give
/// the fractions first, not only that `--force` is an invalid value.
#[test]
fn simplify_says_lods_needs_its_fractions_before_the_next_option() {
    let output = meshwalk(&["simplify", CAMPUS, "x.glb", "--lods", "--force"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(
        stderr(&output).contains("--lods needs its fractions before the next option"),
        "{}",
        stderr(&output)
    );
}

/// `--lods` names its files after OUT, which must be a model's name as without it: a
/// folder wrote `out-lod1.glb` beside it, and `..` wrote `../lod-lod1.glb`.
#[test]
fn simplify_lods_refuses_a_folder_for_out() {
    let dir = TempDir::new("lods-folder");
    for out in [dir.join(""), dir.join("level")] {
        let output = meshwalk(&["simplify", CAMPUS, &out, "--lods", "0.5"]);
        assert_eq!(output.status.code(), Some(1), "{out}");
        assert!(
            stderr(&output).contains("unknown output format (expected .obj or .glb)"),
            "{out}: {}",
            stderr(&output)
        );
    }
    let parent = Path::new(&dir.0).parent().unwrap();
    assert!(std::fs::read_dir(&dir.0).unwrap().next().is_none());
    assert!(!parent
        .join(format!(
            "{}-lod1.glb",
            dir.0.file_name().unwrap().to_string_lossy()
        ))
        .exists());
}

/// A model whose every triangle has its corners at one point simplifies to nothing, and
/// a file of no triangles is no model (every reader refuses it): it is not written.
#[test]
fn simplify_writes_no_model_of_no_triangles() {
    let dir = TempDir::new("nothing-left");
    let input = dir.join("point.obj");
    std::fs::write(&input, "v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n").unwrap();
    let out = dir.join("point.glb");
    let output = meshwalk(&["simplify", &input, &out, "--max-error", "0.01"]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        stderr(&output).ends_with(&format!(
            "error: {input}: nothing is left to write: every triangle (1) is degenerate \
             (corners at one point)\n"
        )),
        "{}",
        stderr(&output)
    );
    assert!(!Path::new(&out).exists());
}

/// A busy port is said before the campus is built (it was said after the build).
#[test]
fn demo_says_a_busy_port_before_building() {
    let busy = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = busy.local_addr().unwrap().port().to_string();
    let dir = TempDir::new("demo-port");
    let site = dir.join("site");
    let output = meshwalk(&["demo", "--port", &port, "-o", &site, "--detail", "0.05"]);
    assert_eq!(output.status.code(), Some(1));
    assert_eq!(
        stderr(&output).trim_end(),
        format!("error: port {port} is in use: pick another with --port")
    );
    assert!(!Path::new(&site).exists());
}

/// The campus detail is a number in range; NaN went through `clamp` untouched.
#[test]
fn demo_refuses_a_detail_out_of_range() {
    for detail in ["nan", "0", "5", "inf"] {
        let output = meshwalk(&["demo", "--no-serve", "--detail", detail, "-o", "x"]);
        assert_eq!(output.status.code(), Some(2), "{detail}");
        assert!(
            stderr(&output).contains("the campus detail is a number from 0.01 to 4"),
            "{detail}: {}",
            stderr(&output)
        );
    }
}

/// A negative number is a value out of range, not an unknown flag: the one line says
/// which option and what it expects, and nothing is written; a missing output folder
/// is refused before the work too.
#[test]
fn simplify_refuses_out_of_range_numbers_and_missing_folders_in_one_line() {
    let dir = TempDir::new("range");
    let out = dir.join("campus.glb");
    for (flag, value, expected) in [
        ("--ratio", "-0.5", "--ratio is -0.5, expected 0..=1"),
        (
            "--max-error",
            "-1",
            "--max-error is -1, expected a finite number ≥ 0",
        ),
        (
            "--feature-weight",
            "-2",
            "--feature-weight is -2, expected a finite number ≥ 1",
        ),
        (
            "--inner-feature-weight",
            "-3",
            "--inner-feature-weight is -3, expected a finite number ≥ 1",
        ),
        (
            "--crease-angle",
            "-5",
            "--crease-angle is -5, expected degrees in 0..=180",
        ),
        (
            "--lods",
            "-0.5,0.2",
            "--lods needs decreasing fractions between 0 and 1, e.g. 0.5,0.25,0.1 (-0.5 is not \
             between 0 and 1)",
        ),
    ] {
        let output = meshwalk(&["simplify", CAMPUS, &out, flag, value]);
        assert_eq!(output.status.code(), Some(1), "{flag} {value}");
        let message = stderr(&output);
        assert_eq!(
            message.trim_end(),
            format!("error: {expected}"),
            "{flag} {value}"
        );
    }
    assert!(!Path::new(&out).exists());
    let nowhere = dir.join("missing/campus.glb");
    let output = meshwalk(&["simplify", CAMPUS, &nowhere]);
    assert_eq!(output.status.code(), Some(1));
    let message = stderr(&output);
    assert_eq!(message.lines().count(), 1, "{message}");
    assert!(message.contains("no folder"), "{message}");
    assert!(!message.contains("simplified"), "{message}");
}

/// A sample count is an allocation: one past the cap is refused in a line, not tried
/// (99,999,999,999 aborted on a 2.4 TB allocation).
#[test]
fn compare_refuses_a_sample_count_past_its_cap() {
    let output = meshwalk(&["compare", CAMPUS, CAMPUS, "--samples", "99999999999"]);
    assert_eq!(output.status.code(), Some(2));
    let message = stderr(&output);
    assert!(
        message.contains("99999999999 is not in 0..=10000000"),
        "{message}"
    );
}

/// A model at 10³⁰ has a diagonal of 1.7·10³⁰, whose f32 square overflowed: the report
/// said "inf units" and its JSON a null diagonal. The units follow the figures.
#[test]
fn compare_reports_a_huge_model_in_finite_units() {
    let dir = TempDir::new("compare-huge");
    let tetrahedron = |top: &str| {
        format!(
            "v 0 0 0\nv 1e30 0 0\nv 0 1e30 0\nv 0 0 {top}\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
        )
    };
    let (a, b) = (dir.join("a.obj"), dir.join("b.obj"));
    std::fs::write(&a, tetrahedron("1e30")).unwrap();
    std::fs::write(&b, tetrahedron("1.1e30")).unwrap();
    let report = compare_report(&a, &b);
    let diagonal = report["diagonal"].as_f64().unwrap();
    assert!(
        (diagonal / 3f64.sqrt() / 1e30 - 1.0).abs() < 1e-6,
        "{report}"
    );
    let output = meshwalk(&["compare", &a, &b]);
    assert!(output.status.success(), "{}", stderr(&output));
    let text = stdout(&output);
    let units: f64 = (text.split_once("% of the diagonal (").unwrap().1)
        .split_once(" units")
        .unwrap()
        .0
        .parse()
        .unwrap();
    let hausdorff = report["hausdorff"].as_f64().unwrap();
    assert!(
        (units / (hausdorff * diagonal) - 1.0).abs() < 1e-5,
        "{text}"
    );
}

#[test]
fn compare_measures_a_simplified_copy_and_nothing_for_the_same_model() {
    let Some(spot) = shared("models/spot.obj") else {
        return;
    };
    let dir = TempDir::new("compare");
    let simplified = dir.join("spot.glb");
    let output = meshwalk(&[
        "simplify",
        &spot,
        &simplified,
        "--ratio",
        "0.25",
        "--placement",
        "optimal",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let itself = compare_report(&spot, &spot);
    assert!(itself["hausdorff"].as_f64().unwrap() < 1e-9, "{itself}");
    // Spot is textured: the texture deviation is there, 0 for the same model.
    let uv_mean =
        |report: &serde_json::Value| report["uv"]["reference_to_other"]["mean"].as_f64().unwrap();
    assert!(uv_mean(&itself) < 1e-9, "{itself}");
    let report = compare_report(&spot, &simplified);
    let hausdorff = report["hausdorff"].as_f64().unwrap();
    assert!(hausdorff > 0.0 && hausdorff < 0.01, "{hausdorff}");
    assert!(
        uv_mean(&report) > 0.0 && uv_mean(&report) < 0.01,
        "{report}"
    );
    assert_eq!(
        compare_report(&spot, &simplified),
        compare_report(&spot, &simplified),
        "seeded: same figures"
    );
}
