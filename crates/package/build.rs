//! `MESHWALK_CODE_KEY`: a hash of the source of every crate whose code shapes a package
//! (this one, the simplifier, the spatial indices, the mesh model, the loaders, the
//! geometry) and of the locked dependency versions. The build key folds it in, so that
//! a site built by other code — the same version number, but a changed simplifier — is
//! rebuilt rather than taken for the current one's output.

use std::fs;
use std::path::{Path, PathBuf};

/// The workspace crates (folders under `crates/`) whose code decides a package's bytes.
const SHAPING_CRATES: [&str; 6] = ["package", "simplify", "spatial", "mesh", "io", "geom"];

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let workspace = manifest
        .ancestors()
        .nth(2)
        .expect("crates/package lies two folders down the workspace");
    let mut files = Vec::new();
    for name in SHAPING_CRATES {
        let source = workspace.join("crates").join(name).join("src");
        println!("cargo:rerun-if-changed={}", source.display());
        collect(&source, &mut files);
    }
    let lock = workspace.join("Cargo.lock");
    println!("cargo:rerun-if-changed={}", lock.display());
    files.push(lock);
    // Sorted, and hashed by their path within the workspace: where the checkout lies
    // does not change the key.
    files.sort();
    let mut hash = Fnv1a::default();
    for file in &files {
        let relative = file.strip_prefix(workspace).unwrap_or(file);
        hash.field(relative.to_string_lossy().as_bytes());
        hash.field(&fs::read(file).unwrap_or_default());
    }
    println!("cargo:rustc-env=MESHWALK_CODE_KEY={:016x}", hash.0);
}

/// Every `.rs` file under `dir`.
fn collect(dir: &Path, files: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            collect(&path, files);
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
}

/// 64-bit FNV-1a: enough to tell one checkout's code from another's (the key is not a
/// defence against anyone), and no build dependency.
struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Fnv1a {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    /// `bytes`, preceded by their length so that two fields cannot run into each other.
    fn field(&mut self, bytes: &[u8]) {
        for &b in (bytes.len() as u64).to_le_bytes().iter().chain(bytes) {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }
}
