//! The meshwalk scene package: from model files (or a scene in memory) to the static
//! files a viewer downloads — a manifest, LOD mesh bundles as GLB, the linear octree
//! and the collision index. The format is specified in `docs/FORMAT.md`; [`Manifest`]
//! is its table of contents as Rust types.
//!
//! ```no_run
//! use meshwalk_package::{build_site, BuildOptions, NoProgress};
//!
//! let options = BuildOptions::new("site");
//! let report = build_site(&["campus/".into()], &options, &NoProgress)?;
//! println!(
//!     "{} objects, {} → {} triangles, {} bytes{}",
//!     report.objects,
//!     report.source_triangles,
//!     report.coarse_triangles,
//!     report.bytes_written,
//!     if report.reused { " (reused)" } else { "" },
//! );
//! # Ok::<(), meshwalk_package::BuildError>(())
//! ```
//!
//! Modules: `config` (`scene.toml`), `inputs` (gathering, loading, merging into the
//! model frame), `lod` (LOD chains), `layout` (which bundle holds which level),
//! `build` (the stages and the report), `site` (writing SITE safely).

mod build;
pub mod config;
mod inputs;
mod layout;
mod lod;
pub mod manifest;
mod reach;
mod site;

use std::path::PathBuf;
use std::time::Duration;

pub use build::{build_scene_site, build_site};
pub use config::{ConfigError, SceneConfig};
pub use manifest::{Manifest, ManifestError};
use meshwalk_mesh::UpAxis;
pub use site::is_site;

/// The levels `meshwalk build` makes unless told otherwise: half, a quarter, a tenth
/// and three hundredths of the full-detail triangles. The last is what the first view
/// downloads: on the demo campus a tenth is still 5 MB of GLB, three hundredths under 2.
pub const DEFAULT_LOD_RATIOS: [f32; 4] = [0.5, 0.25, 0.1, 0.03];

/// How to build a site.
#[derive(Clone, Debug, PartialEq)]
pub struct BuildOptions {
    /// The site folder to write.
    pub site: PathBuf,
    /// LOD ratios, replacing `scene.toml`'s and [`DEFAULT_LOD_RATIOS`].
    pub lod_ratios: Option<Vec<f32>>,
    /// The sources' up axis, replacing `scene.toml`'s (default Y).
    pub up: Option<UpAxis>,
    /// The folder models may read assets from (default: each model's own folder).
    pub asset_root: Option<PathBuf>,
    /// The built viewer to copy into the site; `None` writes a placeholder page.
    pub viewer: Option<PathBuf>,
    /// Rebuild even when the inputs and options are unchanged.
    pub force: bool,
    /// Empty the site folder first (implies `force`).
    pub clean: bool,
}

impl BuildOptions {
    /// Default options writing to `site`.
    #[must_use]
    pub fn new(site: impl Into<PathBuf>) -> Self {
        BuildOptions {
            site: site.into(),
            lod_ratios: None,
            up: None,
            asset_root: None,
            viewer: None,
            force: false,
            clean: false,
        }
    }
}

/// A stage of the build, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Stage {
    /// Reading the models (or generating the scene) and hashing them.
    Load,
    /// Simplifying every object into its LOD chain.
    Simplify,
    /// Building the octree and the collision index (alongside `Simplify`).
    Index,
    /// Encoding the GLB bundles and blobs.
    Encode,
    /// Writing the site.
    Write,
}

impl Stage {
    /// Every stage, in order.
    pub const ALL: [Stage; 5] = [
        Stage::Load,
        Stage::Simplify,
        Stage::Index,
        Stage::Encode,
        Stage::Write,
    ];

    /// A short lowercase name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Stage::Load => "load",
            Stage::Simplify => "simplify",
            Stage::Index => "index",
            Stage::Encode => "encode",
            Stage::Write => "write",
        }
    }
}

/// Receives the build's progress; called from several threads at once.
pub trait Progress: Sync {
    /// `stage` starts with `total` units of work (objects, files, …).
    fn start(&self, stage: Stage, total: u64);
    /// `units` more units of `stage` are done.
    fn advance(&self, stage: Stage, units: u64);
    /// `stage` is over.
    fn finish(&self, stage: Stage);
}

/// Progress that goes nowhere.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn start(&self, _: Stage, _: u64) {}
    fn advance(&self, _: Stage, _: u64) {}
    fn finish(&self, _: Stage) {}
}

/// What a build did.
#[derive(Clone, Debug, PartialEq)]
pub struct BuildReport {
    /// The site folder.
    pub site: PathBuf,
    /// True when the inputs and options were unchanged and the previous package was
    /// kept as it was (only the viewer was copied again).
    pub reused: bool,
    /// Objects in the package.
    pub objects: usize,
    /// Full-detail triangles.
    pub source_triangles: u64,
    /// For each level index `l`, the triangles drawn when every object shows level `l`
    /// (or its last level, when its chain is shorter).
    pub triangles_per_level: Vec<u64>,
    /// Triangles of every object's last level (the coarse bundle).
    pub coarse_triangles: u64,
    /// Mesh bundles in the package.
    pub mesh_files: usize,
    /// Bytes of the package's files written now (0 when reused), manifest included.
    pub bytes_written: u64,
    /// Bytes of the package (bundles and blobs), whether written now or reused.
    pub package_bytes: u64,
    /// Bytes of the first complete view: the coarse bundle and the octree.
    pub coarse_view_bytes: u64,
    /// Bytes of `manifest.json`.
    pub manifest_bytes: u64,
    /// Files copied from the viewer folder (0 when a placeholder page was written).
    pub viewer_files: usize,
    /// Wall time of each stage that ran, in [`Stage`] order. `Simplify` and `Index` run
    /// at the same time, so the total is less than the sum.
    pub stage_times: Vec<(Stage, Duration)>,
    /// Wall time of the whole build.
    pub total_time: Duration,
    /// What the loaders warned about.
    pub warnings: Vec<String>,
    /// The manifest as written (or kept).
    pub manifest: Manifest,
}

/// Why a build failed. The site folder then has no manifest describing files that are
/// not there (see `docs/FORMAT.md`, writing rules).
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// An input path is unusable.
    #[error("{}: {message}", path.display())]
    Input {
        /// The input.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// The inputs hold no model file.
    #[error("no model files among the inputs")]
    NoModels,
    /// A model failed to load.
    #[error(transparent)]
    Load(#[from] meshwalk_io::LoadError),
    /// `scene.toml` is unusable.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// An option is out of range.
    #[error("{0}")]
    Options(String),
    /// The loaded scene has no triangles.
    #[error("the inputs hold no triangles")]
    Empty,
    /// The simplifier refused an object.
    #[error("object {object:?}: {source}")]
    Simplify {
        /// The object's name.
        object: String,
        /// Why.
        source: meshwalk_simplify::SimplifyError,
    },
    /// The octree refused the objects' boxes.
    #[error("octree: {0}")]
    Octree(#[from] meshwalk_spatial::OctreeError),
    /// The collision index refused the geometry.
    #[error("collision index: {0}")]
    Collision(#[from] meshwalk_spatial::BuildError),
    /// A GLB could not be encoded.
    #[error("{path}: {source}")]
    Encode {
        /// The bundle's path in the site.
        path: String,
        /// Why.
        source: meshwalk_io::WriteError,
    },
    /// The file system refused.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The site folder is a file.
    #[error("{}: is a file, not a site folder", .0.display())]
    NotAFolder(PathBuf),
    /// The site folder holds files but no meshwalk site: building would replace them.
    #[error(
        "{} holds files but no meshwalk site (no manifest.json): build into a new or empty folder",
        .0.display()
    )]
    ForeignFolder(PathBuf),
    /// `--clean` would empty a folder that holds the inputs or the working directory.
    #[error("refusing to clean {}: it contains {}", site.display(), inside.display())]
    UnsafeClean {
        /// The site folder.
        site: PathBuf,
        /// What it contains.
        inside: PathBuf,
    },
}
