use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use meshwalk_io::{LoadOptions, Loaded};
use meshwalk_mesh::UpAxis;

/// Options shared by every command that reads a model.
#[derive(Args, Clone, Debug)]
pub struct LoadArgs {
    /// The model's up axis. glTF is Y-up by definition; OBJ, 3DS and many campus and
    /// CAD exports are Z-up, and `--up z` turns them upright.
    #[arg(long, value_enum, default_value_t = Up::Y)]
    pub up: Up,

    /// Folder the model may read its MTL, textures and buffers from (default: the
    /// model's own folder). Widen it for exports that keep textures in a sibling folder;
    /// nothing outside it is ever opened.
    #[arg(long, value_name = "DIR")]
    pub asset_root: Option<PathBuf>,
}

/// The `--up` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Up {
    /// Y is up (glTF, and meshwalk's own convention).
    Y,
    /// Z is up.
    Z,
}

impl LoadArgs {
    /// Loads `path` and prints the loader's warnings to stderr.
    pub fn load(&self, path: &Path) -> anyhow::Result<Loaded> {
        let options = LoadOptions {
            up: match self.up {
                Up::Y => UpAxis::Y,
                Up::Z => UpAxis::Z,
            },
            asset_root: self.asset_root.clone(),
            ..LoadOptions::default()
        };
        let loaded = meshwalk_io::load(path, &options)?;
        for warning in &loaded.warnings {
            eprintln!("warning: {warning}");
        }
        Ok(loaded)
    }
}
