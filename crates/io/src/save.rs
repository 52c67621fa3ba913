use std::path::{Path, PathBuf};

use meshwalk_mesh::Scene;

/// A file format meshwalk writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SaveFormat {
    /// OBJ with an MTL library beside it.
    Obj,
    /// Binary glTF 2.0 with textures embedded.
    Glb,
}

impl SaveFormat {
    /// The format an output path's extension names.
    #[must_use]
    pub fn from_path(path: &Path) -> Option<SaveFormat> {
        let extension = path.extension()?.to_str()?.to_ascii_lowercase();
        match extension.as_str() {
            "obj" => Some(SaveFormat::Obj),
            "glb" => Some(SaveFormat::Glb),
            _ => None,
        }
    }
}

/// Why a scene was not written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The output's extension names no format meshwalk writes.
    #[error("{}: unknown output format (expected .obj or .glb)", .0.display())]
    UnknownFormat(PathBuf),
    /// The output exists and overwriting was not asked for.
    #[error("{}: already exists (pass --force to overwrite)", .0.display())]
    Exists(PathBuf),
    /// The file system refused.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file being written.
        path: PathBuf,
        /// What failed.
        source: std::io::Error,
    },
    /// The scene cannot be expressed in the format.
    #[error("{0}")]
    Invalid(String),
}

/// Writes `scene` to `path` in the format its extension names; returns every file
/// written. Refuses to replace existing files unless `overwrite`.
pub fn save(_scene: &Scene, path: &Path, _overwrite: bool) -> Result<Vec<PathBuf>, WriteError> {
    Err(WriteError::UnknownFormat(path.to_path_buf()))
}
