//! Writing SITE so that a manifest, when there is one, always describes complete files:
//! the old manifest goes before any file is replaced, every file is written to a
//! temporary name and renamed into place, and the new manifest is renamed in last.
//! Nothing the build did not write is deleted, except with `--clean`, and a folder that
//! holds files but no site is not written into at all.
//!
//! While a build writes, the old manifest waits under [`BUILDING_FILE`] (an empty file
//! when there was none): an interrupted build leaves it, and it tells the next build
//! that the folder is a site being built, and which files the last complete build
//! wrote (for removing the stale ones).

use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use crate::manifest::{Manifest, MANIFEST_FILE};
use crate::BuildError;

/// SHA-256 of `bytes`, lowercase hex.
pub(crate) fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

/// Lowercase hex of `bytes`.
pub(crate) fn hex(bytes: &[u8]) -> String {
    use std::fmt::Write;
    bytes
        .iter()
        .fold(String::with_capacity(2 * bytes.len()), |mut s, b| {
            let _ = write!(s, "{b:02x}");
            s
        })
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> BuildError + '_ {
    move |source| BuildError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Where the old manifest waits while a build writes (see the module documentation).
/// Hidden, so that `serve` never serves it.
pub(crate) const BUILDING_FILE: &str = ".meshwalk-building";

/// The manifest in `site`, if there is a readable one.
pub(crate) fn read_manifest(site: &Path) -> Option<Manifest> {
    read_manifest_file(&site.join(MANIFEST_FILE))
}

fn read_manifest_file(path: &Path) -> Option<Manifest> {
    let text = std::fs::read_to_string(path).ok()?;
    Manifest::from_json(&text).ok()
}

/// The manifest of the last complete build of `site`: its manifest, or the one an
/// interrupted build retired.
pub(crate) fn last_complete_manifest(site: &Path) -> Option<Manifest> {
    read_manifest(site).or_else(|| read_manifest_file(&site.join(BUILDING_FILE)))
}

/// Whether `folder` is a meshwalk site: it has a meshwalk manifest, or a build is
/// writing it (or was, and was interrupted).
pub fn is_site(folder: &Path) -> bool {
    read_manifest(folder).is_some() || folder.join(BUILDING_FILE).is_file()
}

/// Refuses to build into `site` when it is a file, or a folder that holds anything but
/// no meshwalk site (no manifest, and no build under way): the build would replace
/// whatever there has a site file's name (a page of the user's called `index.html`).
pub(crate) fn check_site_folder(site: &Path) -> Result<(), BuildError> {
    let entries = match std::fs::read_dir(site) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(_) if site.exists() => return Err(BuildError::NotAFolder(site.to_path_buf())),
        Err(e) => return Err(io_error(site)(e)),
    };
    if !is_site(site) && entries.count() > 0 {
        return Err(BuildError::ForeignFolder(site.to_path_buf()));
    }
    Ok(())
}

/// Whether every file `manifest` lists is in `site` with its size and hash.
pub(crate) fn intact(site: &Path, manifest: &Manifest) -> bool {
    manifest.listed_files().all(|(path, bytes, sha256)| {
        std::fs::read(site.join(path))
            .is_ok_and(|b| b.len() as u64 == bytes && sha256_hex(&b) == sha256)
    })
}

/// What [`write_atomic`] appends to a file's name while it writes it.
const TEMPORARY_EXTENSION: &str = "meshwalk-tmp";

/// Writes `bytes` to `path` through a temporary file in the same folder, so the path
/// holds either its old content or all of the new.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), BuildError> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(io_error(parent))?;
    }
    let mut temporary = path.as_os_str().to_owned();
    temporary.push(".");
    temporary.push(TEMPORARY_EXTENSION);
    let temporary = PathBuf::from(temporary);
    std::fs::write(&temporary, bytes).map_err(io_error(&temporary))?;
    std::fs::rename(&temporary, path).map_err(|source| {
        let _ = std::fs::remove_file(&temporary);
        BuildError::Io {
            path: path.to_path_buf(),
            source,
        }
    })
}

/// Refuses to empty `site` when it is, or contains, one of the paths the build reads
/// (inputs, the viewer, the asset root) or the working directory.
pub(crate) fn check_clean<'a>(
    site: &Path,
    read: impl Iterator<Item = &'a PathBuf>,
) -> Result<(), BuildError> {
    let Ok(site_real) = site.canonicalize() else {
        return Ok(()); // Not there yet: nothing to clean.
    };
    let cwd = std::env::current_dir().ok();
    for inside in read.cloned().chain(cwd) {
        if inside
            .canonicalize()
            .is_ok_and(|p| p.starts_with(&site_real))
        {
            return Err(BuildError::UnsafeClean {
                site: site.to_path_buf(),
                inside,
            });
        }
    }
    Ok(())
}

/// Removes everything inside `site` (not `site` itself).
pub(crate) fn clean(site: &Path) -> Result<(), BuildError> {
    let Ok(entries) = std::fs::read_dir(site) else {
        return Ok(());
    };
    for entry in entries {
        let path = entry.map_err(io_error(site))?.path();
        let removed = if path.is_dir() && !path.is_symlink() {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
        removed.map_err(io_error(&path))?;
    }
    Ok(())
}

/// Takes the old manifest out of the way before any file it lists is replaced: moved to
/// [`BUILDING_FILE`], or if there is none, an empty one made (unless an interrupted
/// build's is there, which still names the last complete build's files).
pub(crate) fn retire_manifest(site: &Path) -> Result<(), BuildError> {
    let (manifest, building) = (site.join(MANIFEST_FILE), site.join(BUILDING_FILE));
    match std::fs::rename(&manifest, &building) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            if !building.is_file() {
                std::fs::write(&building, b"").map_err(io_error(&building))?;
            }
            Ok(())
        }
        Err(e) => Err(io_error(&manifest)(e)),
        Ok(()) => Ok(()),
    }
}

/// Ends a build whose manifest is in place: the retired one goes, and so do temporary
/// files that an interrupted write left.
pub(crate) fn finish(site: &Path) -> Result<(), BuildError> {
    let building = site.join(BUILDING_FILE);
    match std::fs::remove_file(&building) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io_error(&building)(e)),
        _ => {}
    }
    remove_temporaries(site)
}

/// Removes every `*.meshwalk-tmp` file under `folder` (they are only ever ours).
fn remove_temporaries(folder: &Path) -> Result<(), BuildError> {
    let Ok(entries) = std::fs::read_dir(folder) else {
        return Ok(());
    };
    for entry in entries.filter_map(Result::ok) {
        let path = entry.path();
        let Ok(kind) = entry.file_type() else {
            continue;
        };
        if kind.is_dir() {
            remove_temporaries(&path)?;
        } else if kind.is_file() && path.extension().is_some_and(|e| e == TEMPORARY_EXTENSION) {
            std::fs::remove_file(&path).map_err(io_error(&path))?;
        }
    }
    Ok(())
}

/// Removes the files `old` listed that `new` does not, and the folders that leaves
/// empty: they were written by an earlier build.
pub(crate) fn remove_stale(site: &Path, old: &Manifest, new: &Manifest) -> Result<(), BuildError> {
    let keep: std::collections::HashSet<&str> = new.listed_files().map(|(p, _, _)| p).collect();
    for (path, _, _) in old.listed_files() {
        if keep.contains(path) || !is_relative_inside(path) {
            continue;
        }
        let full = site.join(path);
        match std::fs::remove_file(&full) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io_error(&full)(e)),
            _ => {}
        }
        let mut folder = full.parent();
        while let Some(f) = folder.filter(|f| *f != site) {
            if std::fs::remove_dir(f).is_err() {
                break; // Not empty (or not ours to judge): leave it.
            }
            folder = f.parent();
        }
    }
    Ok(())
}

/// Paths a manifest may name: relative, `/`-separated, no `..`.
fn is_relative_inside(path: &str) -> bool {
    !path.starts_with('/')
        && !path.contains('\\')
        && path.split('/').all(|c| !c.is_empty() && c != "..")
}

/// Copies the files of `viewer` into `site` (recursively, skipping any
/// `manifest.json`, which is the package's); returns how many.
pub(crate) fn copy_viewer(viewer: &Path, site: &Path) -> Result<usize, BuildError> {
    let mut copied = 0;
    let entries = std::fs::read_dir(viewer).map_err(io_error(viewer))?;
    let mut paths: Vec<PathBuf> = entries.filter_map(Result::ok).map(|e| e.path()).collect();
    paths.sort();
    for path in paths {
        let Some(name) = path.file_name() else {
            continue;
        };
        let target = site.join(name);
        if path.is_dir() {
            copied += copy_viewer(&path, &target)?;
        } else if name != MANIFEST_FILE {
            let bytes = std::fs::read(&path).map_err(io_error(&path))?;
            write_atomic(&target, &bytes)?;
            copied += 1;
        }
    }
    Ok(copied)
}

/// The page written when there is no built viewer: says so and lists the package.
pub(crate) fn placeholder_index(manifest: &Manifest) -> String {
    let escape = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
            .replace('"', "&quot;")
    };
    let mut objects = String::new();
    for object in &manifest.objects {
        let triangles: Vec<String> = object
            .levels
            .iter()
            .map(|l| l.triangles.to_string())
            .collect();
        objects.push_str(&format!(
            "<li>{} — {} triangles</li>\n",
            escape(&object.name),
            triangles.join(" / ")
        ));
    }
    format!(
        "<!doctype html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>meshwalk: viewer not built</title></head>\n<body>\n\
         <h1>The meshwalk viewer is not built</h1>\n\
         <p>This site holds a scene package (<a href=\"{MANIFEST_FILE}\">{MANIFEST_FILE}</a>) \
         but no viewer. Build it (<code>make demo</code> does) and run <code>meshwalk build</code> \
         again, or pass <code>--viewer DIR</code>.</p>\n\
         <p>{} objects, {} triangles at full detail, {} at the coarsest level.</p>\n<ul>\n{objects}</ul>\n\
         </body>\n</html>\n",
        manifest.totals.objects, manifest.totals.source_triangles, manifest.totals.coarse_triangles
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn manifest_paths_outside_the_site_are_never_touched() {
        assert!(is_relative_inside("lod/l0/n3.glb"));
        for bad in ["../x", "/etc/passwd", "lod/../../x", "a//b", "a\\b", ""] {
            assert!(!is_relative_inside(bad), "{bad}");
        }
    }

    #[test]
    fn sha256_of_nothing_is_the_known_value() {
        assert_eq!(
            sha256_hex(b""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
    }
}
