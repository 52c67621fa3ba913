//! What the CLI's integration tests share: running the built `meshwalk`, its output as
//! text, temporary folders and the shared models.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root, where the tests run the binary.
pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs the built `meshwalk` with `args` from the repository root.
pub fn meshwalk(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_meshwalk"))
        .args(args)
        .current_dir(workspace())
        .output()
        .expect("meshwalk runs")
}

pub fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// A temporary folder removed when dropped; `name` must be unique within a test binary
/// (the process id tells the binaries apart).
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(name: &str) -> Self {
        let path = std::env::temp_dir().join(format!("meshwalk-cli-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).unwrap();
        TempDir(path)
    }

    pub fn join(&self, name: &str) -> String {
        self.0.join(name).display().to_string()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `../shared/RELATIVE` from the repository root, or `None` (saying so) when missing.
pub fn shared(relative: &str) -> Option<String> {
    let path = workspace().join("../shared").join(relative);
    if path.exists() {
        Some(path.display().to_string())
    } else {
        eprintln!("skipping: {} not found", path.display());
        None
    }
}
