//! Writing a scene to disk without losing what the user had: existing files are
//! replaced only when asked, and each file is written beside its destination and then
//! renamed over it, so an interrupted write leaves the old file whole.

use std::path::{Component, Path, PathBuf};

use meshwalk_mesh::{Scene, TextureSource};

use crate::{to_glb, to_obj};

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
    #[error("cannot write {}", path.display())]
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
/// written (for OBJ: the OBJ, its MTL, and any embedded textures extracted beside it).
/// Refuses to replace an existing file unless `overwrite`, checking all of them
/// before writing any.
pub fn save(scene: &Scene, path: &Path, overwrite: bool) -> Result<Vec<PathBuf>, WriteError> {
    let format =
        SaveFormat::from_path(path).ok_or_else(|| WriteError::UnknownFormat(path.into()))?;
    let files = match format {
        SaveFormat::Glb => vec![(path.to_path_buf(), to_glb(scene)?)],
        SaveFormat::Obj => obj_files(scene, path)?,
    };
    if !overwrite {
        if let Some((existing, _)) = files.iter().find(|(p, _)| p.exists()) {
            return Err(WriteError::Exists(existing.clone()));
        }
    }
    for (file, bytes) in &files {
        write_replacing(file, bytes)?;
    }
    Ok(files.into_iter().map(|(p, _)| p).collect())
}

/// Whether [`save`] could write to `path`: a format it writes, a folder to write it
/// in, and unless `overwrite`, no file there yet (nor, for OBJ, its MTL). For a command
/// to refuse before long work rather than after it; [`save`] checks again, every file
/// it writes.
pub fn check_output(path: &Path, overwrite: bool) -> Result<(), WriteError> {
    let format =
        SaveFormat::from_path(path).ok_or_else(|| WriteError::UnknownFormat(path.into()))?;
    let folder = (path.parent())
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !folder.is_dir() {
        return Err(WriteError::Io {
            path: path.into(),
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!("no folder {}", folder.display()),
            ),
        });
    }
    if overwrite {
        return Ok(());
    }
    let mtl = (format == SaveFormat::Obj).then(|| path.with_extension("mtl"));
    match std::iter::once(path.to_path_buf())
        .chain(mtl)
        .find(|p| p.exists())
    {
        Some(existing) => Err(WriteError::Exists(existing)),
        None => Ok(()),
    }
}

/// The OBJ, its MTL, and as `<stem>-texture<i>.<ext>` files beside them the embedded
/// textures (an MTL can only point at files) and those of files outside the output's
/// folder: a path climbing out of it is one that meshwalk, reading the OBJ again,
/// refuses (it reads only under the model's folder unless told otherwise), so a
/// converted model would have lost its textures.
fn obj_files(scene: &Scene, path: &Path) -> Result<Vec<(PathBuf, Vec<u8>)>, WriteError> {
    let folder = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let folder = folder.canonicalize().map_err(|source| WriteError::Io {
        path: folder.into(),
        source,
    })?;
    let stem = path
        .file_stem()
        .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
    let mtl_path = path.with_extension("mtl");
    let mut files = Vec::new();
    let references: Vec<Option<String>> = scene
        .materials
        .iter()
        .enumerate()
        .map(|(i, material)| match &material.texture.as_ref()?.source {
            TextureSource::File(texture) => {
                let reference = relative_reference(&folder, texture);
                let inside = !reference.starts_with("../") && Path::new(&reference).is_relative();
                match std::fs::read(texture) {
                    Ok(bytes) if !inside => {
                        let extension = (texture.extension())
                            .map_or("png".into(), |e| e.to_string_lossy().to_lowercase());
                        let name = format!("{stem}-texture{i}.{extension}");
                        files.push((path.with_file_name(&name), bytes));
                        Some(name)
                    }
                    _ => Some(reference),
                }
            }
            TextureSource::Embedded { mime_type, bytes } => {
                let extension = if mime_type == "image/png" {
                    "png"
                } else {
                    "jpg"
                };
                let name = format!("{stem}-texture{i}.{extension}");
                files.push((path.with_file_name(&name), bytes.clone()));
                Some(name)
            }
            TextureSource::Missing => None,
        })
        .collect();
    let mtl_name = mtl_path
        .file_name()
        .map_or("scene.mtl".into(), |n| n.to_string_lossy().into_owned());
    let text = to_obj(scene, &mtl_name, &references);
    files.insert(0, (mtl_path, text.mtl.into_bytes()));
    files.insert(0, (path.to_path_buf(), text.obj.into_bytes()));
    Ok(files)
}

/// `target` as a path relative to `folder` with `/` separators (both canonical), or
/// absolute when they share no root.
fn relative_reference(folder: &Path, target: &Path) -> String {
    let from: Vec<Component> = folder.components().collect();
    let to: Vec<Component> = target.components().collect();
    let common = from.iter().zip(&to).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return target.display().to_string();
    }
    let ups = std::iter::repeat_n("..".to_string(), from.len() - common);
    let downs = to[common..]
        .iter()
        .map(|c| c.as_os_str().to_string_lossy().into_owned());
    ups.chain(downs).collect::<Vec<_>>().join("/")
}

fn write_replacing(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let io = |source| WriteError::Io {
        path: path.into(),
        source,
    };
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    let partial = PathBuf::from(partial);
    std::fs::write(&partial, bytes).map_err(io)?;
    std::fs::rename(&partial, path).map_err(|e| {
        let _ = std::fs::remove_file(&partial);
        io(e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn references_climb_out_of_the_output_folder_when_needed() {
        let folder = Path::new("/out/site");
        assert_eq!(
            relative_reference(folder, Path::new("/out/site/a.png")),
            "a.png"
        );
        assert_eq!(
            relative_reference(folder, Path::new("/models/tex/a.png")),
            "../../models/tex/a.png"
        );
    }
}
