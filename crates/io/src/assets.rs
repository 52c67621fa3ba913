//! The only way a loader opens a file other than the model itself. Every reference a
//! model makes (an MTL library, a texture, a glTF buffer) goes through an
//! [`AssetSource`], which refuses anything outside the asset root, so a model cannot
//! make meshwalk read `/etc/passwd` through `mtllib ../../../etc/passwd`.

use std::collections::HashMap;
use std::fmt;
use std::path::{Component, Path, PathBuf};
use std::sync::{Mutex, PoisonError};

/// Why a referenced file was not provided. Loaders turn this into a warning and carry on
/// without the asset (or fail, where the asset is the geometry itself).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum AssetRefusal {
    /// The reference is a URL (`http://…`, `file:…`); meshwalk never fetches.
    Url,
    /// The reference is an absolute path.
    Absolute,
    /// The reference leads outside the asset root.
    OutsideRoot(PathBuf),
    /// The reference resolves inside the root but no such file exists.
    NotFound(PathBuf),
    /// The reference names a folder (or a device, a pipe), not a file.
    NotAFile(PathBuf),
    /// The file exists but could not be read.
    Unreadable(PathBuf, String),
    /// Loading from memory: there is no folder to look in.
    NoFileSystem,
}

impl fmt::Display for AssetRefusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AssetRefusal::Url => write!(f, "is a URL, and meshwalk reads only local files"),
            AssetRefusal::Absolute => write!(
                f,
                "is an absolute path (only paths relative to the model are read)"
            ),
            AssetRefusal::OutsideRoot(root) => write!(
                f,
                "leads outside the asset root {} (widen it with --asset-root)",
                root.display()
            ),
            AssetRefusal::NotFound(path) => write!(f, "was not found at {}", path.display()),
            AssetRefusal::NotAFile(path) => {
                write!(f, "names {}, which is not a file", path.display())
            }
            AssetRefusal::Unreadable(path, why) => {
                write!(f, "could not be read from {}: {why}", path.display())
            }
            AssetRefusal::NoFileSystem => write!(f, "cannot be opened when loading from memory"),
        }
    }
}

/// Provides the files a model refers to.
pub trait AssetSource {
    /// Resolves `reference` (as written in the model, relative to the model's folder) to
    /// an existing file inside the asset root.
    fn locate(&self, reference: &str) -> Result<PathBuf, AssetRefusal>;

    /// Reads the file `reference` resolves to.
    fn read(&self, reference: &str) -> Result<(PathBuf, Vec<u8>), AssetRefusal> {
        let path = self.locate(reference)?;
        let bytes = std::fs::read(&path)
            .map_err(|e| AssetRefusal::Unreadable(path.clone(), e.to_string()))?;
        Ok((path, bytes))
    }
}

/// No files at all: for models loaded from memory (tests, fuzzing).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoAssets;

impl AssetSource for NoAssets {
    fn locate(&self, _reference: &str) -> Result<PathBuf, AssetRefusal> {
        Err(AssetRefusal::NoFileSystem)
    }
}

/// Files under one root folder, references resolved against the model's own folder.
#[derive(Debug)]
pub struct FsAssets {
    base: PathBuf,
    root: PathBuf,
    /// Each reference's answer, once worked out: a reference to a missing file lists its
    /// folder, and a model naming it on every line (20,000 `map_Kd` of a missing
    /// texture, in a folder of 5,000 files) listed the folder 20,000 times.
    answers: Mutex<HashMap<String, Result<PathBuf, AssetRefusal>>>,
}

impl FsAssets {
    /// References resolve against `base` (the model's folder) and must stay inside
    /// `root`. Both are canonicalised here so that symlinks cannot lead out.
    pub fn new(base: &Path, root: &Path) -> std::io::Result<Self> {
        Ok(FsAssets {
            base: base.canonicalize()?,
            root: root.canonicalize()?,
            answers: Mutex::default(),
        })
    }

    fn resolve(&self, reference: &str) -> Result<PathBuf, AssetRefusal> {
        // Windows exporters write `textures\wall.jpg`.
        let reference = reference.trim().replace('\\', "/");
        if is_url(&reference) {
            return Err(AssetRefusal::Url);
        }
        if reference.starts_with('/') || has_drive_letter(&reference) {
            return Err(AssetRefusal::Absolute);
        }
        let joined = lexically_normal(&self.base.join(&reference));
        if !joined.starts_with(&self.root) {
            return Err(AssetRefusal::OutsideRoot(self.root.clone()));
        }
        let found = find_case_insensitively(&joined).ok_or(AssetRefusal::NotFound(joined))?;
        // A symlink inside the root may still point outside it.
        let canonical = found
            .canonicalize()
            .map_err(|e| AssetRefusal::Unreadable(found.clone(), e.to_string()))?;
        if !canonical.starts_with(&self.root) {
            return Err(AssetRefusal::OutsideRoot(self.root.clone()));
        }
        if !canonical.is_file() {
            return Err(AssetRefusal::NotAFile(canonical));
        }
        Ok(canonical)
    }
}

impl AssetSource for FsAssets {
    fn locate(&self, reference: &str) -> Result<PathBuf, AssetRefusal> {
        let answers = |answers: &mut HashMap<String, _>| {
            (answers.entry(reference.to_owned()))
                .or_insert_with(|| self.resolve(reference))
                .clone()
        };
        // A poisoned lock only means another load panicked: its answers are still sound.
        answers(&mut self.answers.lock().unwrap_or_else(PoisonError::into_inner))
    }
}

fn is_url(reference: &str) -> bool {
    match reference.split_once(':') {
        // One letter before the colon is a drive (`C:`), not a scheme.
        Some((scheme, _)) => {
            scheme.len() > 1
                && scheme
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
        }
        None => false,
    }
}

fn has_drive_letter(reference: &str) -> bool {
    let bytes = reference.as_bytes();
    bytes.len() >= 2 && bytes[0].is_ascii_alphabetic() && bytes[1] == b':'
}

/// Resolves `.` and `..` without touching the file system (so a missing file still
/// gets a meaningful path in the warning).
fn lexically_normal(path: &Path) -> PathBuf {
    let mut normal = PathBuf::new();
    for component in path.components() {
        match component {
            Component::CurDir => {}
            Component::ParentDir => {
                normal.pop();
            }
            other => normal.push(other),
        }
    }
    normal
}

/// The path itself if it exists, else a sibling whose name differs only in ASCII case:
/// 3DS files name textures in 8.3 upper case (`ZED.JPG`) that ship as `zed.jpg`.
fn find_case_insensitively(path: &Path) -> Option<PathBuf> {
    if path.exists() {
        return Some(path.to_path_buf());
    }
    let name = path.file_name()?.to_str()?;
    let entries = std::fs::read_dir(path.parent()?).ok()?;
    entries
        .filter_map(Result::ok)
        .map(|entry| entry.path())
        .filter(|candidate| {
            candidate
                .file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.eq_ignore_ascii_case(name))
        })
        .min()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urls_and_drives_are_told_apart() {
        assert!(is_url("http://example.com/a.png"));
        assert!(is_url("file:///etc/passwd"));
        assert!(!is_url("C:/textures/a.png"));
        assert!(has_drive_letter("C:/textures/a.png"));
        assert!(!is_url("wall.png"));
    }

    /// A folder under a file's name is said to be one (it read "was not found at" a
    /// path that exists), and asking again gets the same answer.
    #[test]
    fn a_folder_is_not_a_file_and_each_answer_stands() {
        let root = std::env::temp_dir().join(format!("meshwalk-assets-{}", std::process::id()));
        std::fs::create_dir_all(root.join("lib.mtl")).unwrap();
        let assets = FsAssets::new(&root, &root).unwrap();
        let folder = root.canonicalize().unwrap().join("lib.mtl");
        for _ in 0..2 {
            assert_eq!(
                assets.locate("lib.mtl"),
                Err(AssetRefusal::NotAFile(folder.clone()))
            );
        }
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn dot_dot_is_resolved_lexically() {
        assert_eq!(
            lexically_normal(Path::new("/a/b/../../c/./d.png")),
            PathBuf::from("/c/d.png")
        );
    }
}
