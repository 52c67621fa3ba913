//! meshwalk's loaders and writers. Every loader returns the same [`Scene`]
//! (see meshwalk-mesh for its conventions) and never falls over on a bad file: a
//! malformed input is a [`LoadError`] naming the file and the place, never a panic, a
//! hang, or an allocation larger than the file justifies.
//!
//! | format | read | write |
//! |---|---|---|
//! | OBJ + MTL | [`obj`](crate::Format::Obj) | yes |
//! | Autodesk 3DS | [`tds`](crate::Format::Tds) | — |
//! | glTF 2.0 (`.gltf`, `.glb`) | [`gltf`](crate::Format::Gltf) | GLB |
//! | PLY (ascii, binary LE/BE) | [`ply`](crate::Format::Ply) | — |
//!
//! ```no_run
//! let loaded = meshwalk_io::load("campus/library.obj".as_ref(), &Default::default())?;
//! for warning in &loaded.warnings {
//!     eprintln!("warning: {warning}");
//! }
//! println!("{} triangles", loaded.scene.triangle_count());
//! # Ok::<(), meshwalk_io::LoadError>(())
//! ```

mod assets;
mod decimal;
mod diagnostic;
mod gltf;
mod mtl;
mod obj;
mod ply;
mod save;
mod tds;
mod write_glb;
mod write_obj;

use std::io::Read;
use std::path::{Path, PathBuf};

pub use assets::{AssetRefusal, AssetSource, FsAssets, NoAssets};
pub use diagnostic::{printable, Diagnostic, LoadError, Location};
use meshwalk_mesh::{Origin, Scene, SceneBuilder, Texture, TextureSource, UpAxis};
pub use save::{check_output, save, SaveFormat, WriteError};
pub use write_glb::to_glb;
pub use write_obj::{to_obj, ObjFiles};

/// A file format meshwalk reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ, with MTL material libraries.
    Obj,
    /// Autodesk 3D Studio.
    Tds,
    /// glTF 2.0, JSON (`.gltf`) or binary (`.glb`); told apart by content.
    Gltf,
    /// Stanford PLY.
    Ply,
}

impl Format {
    /// The format a file's extension names, case-insensitively.
    #[must_use]
    pub fn from_path(path: &Path) -> Option<Format> {
        let extension = path.extension()?.to_str()?.to_ascii_lowercase();
        match extension.as_str() {
            "obj" => Some(Format::Obj),
            "3ds" => Some(Format::Tds),
            "gltf" | "glb" => Some(Format::Gltf),
            "ply" => Some(Format::Ply),
            _ => None,
        }
    }

    /// The extensions this format is recognised by.
    #[must_use]
    pub fn extensions(self) -> &'static [&'static str] {
        match self {
            Format::Obj => &["obj"],
            Format::Tds => &["3ds"],
            Format::Gltf => &["gltf", "glb"],
            Format::Ply => &["ply"],
        }
    }
}

/// The image type a texture's first bytes announce: `image/png` or `image/jpeg`, the two
/// that glTF core allows (the GLB writer embeds only these), else `None`.
#[must_use]
pub fn image_mime_type(bytes: &[u8]) -> Option<&'static str> {
    gltf::sniff_mime(bytes)
}

/// What is wrong with `texture` as a GLB's image, if anything: its first bytes are
/// neither PNG nor JPEG, the two a GLB carries, so the ones meshwalk writes leave it out
/// (which they did without a word). For a loader's warning.
pub(crate) fn image_problem(texture: &Texture) -> Option<String> {
    let head = match &texture.source {
        TextureSource::File(path) => {
            let mut head = [0u8; 8];
            let read = std::fs::File::open(path).and_then(|mut f| f.read(&mut head));
            head[..read.unwrap_or(0)].to_vec()
        }
        TextureSource::Embedded { bytes, .. } => bytes[..bytes.len().min(8)].to_vec(),
        TextureSource::Missing => return None,
    };
    image_mime_type(&head).is_none().then(|| {
        format!(
            "texture `{}` is neither a PNG nor a JPEG image; a GLB leaves it out",
            texture.uri
        )
    })
}

/// How to load.
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// The source's up axis; Z-up models are converted to meshwalk's Y-up.
    pub up: UpAxis,
    /// How to choose the scene origin (automatic recentring for georeferenced models).
    pub origin: Origin,
    /// The folder the model may read assets from; the model's own folder when `None`.
    pub asset_root: Option<PathBuf>,
}

/// A loaded scene and what the loader noticed on the way.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The scene.
    pub scene: Scene,
    /// Problems that did not stop the load: a missing MTL or texture, a skipped
    /// primitive, a reference outside the asset root.
    pub warnings: Vec<Diagnostic>,
}

/// Files larger than this are refused before being read: far beyond any model a phone
/// can show, and a guard against reading a device or a runaway file into memory.
pub const MAX_FILE_BYTES: u64 = 4 << 30;

/// Loads the model at `path`, its format chosen by extension.
pub fn load(path: &Path, options: &LoadOptions) -> Result<Loaded, LoadError> {
    let fail = |message: String| Diagnostic::new(path, Location::File, message);
    let format = Format::from_path(path).ok_or_else(|| {
        fail("unknown model format (expected .obj, .3ds, .gltf, .glb or .ply)".into())
    })?;
    let metadata = std::fs::metadata(path).map_err(|e| fail(format!("cannot open: {e}")))?;
    if !metadata.is_file() {
        return Err(fail("is not a file".into()));
    }
    if metadata.len() > MAX_FILE_BYTES {
        return Err(fail(format!(
            "is {} bytes, larger than meshwalk reads",
            metadata.len()
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    let base = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let root = options.asset_root.as_deref().unwrap_or(base);
    let assets = FsAssets::new(base, root)
        .map_err(|e| fail(format!("cannot open asset root {}: {e}", root.display())))?;
    load_bytes(&bytes, format, path, &assets, options)
}

/// Loads a model held in memory. `path` only names it in diagnostics; references to
/// other files go through `assets` ([`NoAssets`] to allow none).
pub fn load_bytes(
    bytes: &[u8],
    format: Format,
    path: &Path,
    assets: &dyn AssetSource,
    options: &LoadOptions,
) -> Result<Loaded, LoadError> {
    let mut context = Context {
        path,
        assets,
        warnings: Vec::new(),
        unsaid: 0,
    };
    if bytes.is_empty() {
        return Err(context.error(Location::File, "file is empty"));
    }
    let mut builder = match format {
        Format::Obj => obj::parse(bytes, &mut context)?,
        Format::Tds => tds::parse(bytes, &mut context)?,
        Format::Gltf => gltf::parse(bytes, &mut context)?,
        Format::Ply => ply::parse(bytes, &mut context)?,
    };
    builder.objects.retain(|o| !o.indices.is_empty());
    if builder.objects.is_empty() {
        return Err(context.error(Location::File, "contains no triangles"));
    }
    builder.source_up = options.up;
    let scene = builder.finish(options.origin);
    // Each loader checks its input where it can name the place; this is the last guard
    // for what only shows once the scene is assembled (f32 overflow after a transform).
    if let Err((object, problem)) = scene.validate() {
        let name = &scene.objects[object].name;
        return Err(context.error(Location::File, format!("object `{name}`: {problem}")));
    }
    if context.unsaid > 0 {
        let more = format!(
            "{} more warnings (only the first {MAX_WARNINGS} are listed)",
            context.unsaid
        );
        context.warnings.push(context.error(Location::File, more));
    }
    Ok(Loaded {
        scene,
        warnings: context.warnings,
    })
}

/// Most warnings a load lists; the rest are counted. A file can hold a fault on every
/// line, and a list of millions says no more than the first hundred (an OBJ naming a
/// library of 5,000 bad lines 5,000 times ran out of memory on 25 million).
const MAX_WARNINGS: usize = 100;

/// What a loader gets besides the bytes: the file's name for diagnostics, the way to
/// open referenced files, and somewhere to put warnings.
pub(crate) struct Context<'a> {
    pub path: &'a Path,
    pub assets: &'a dyn AssetSource,
    pub warnings: Vec<Diagnostic>,
    /// Warnings past [`MAX_WARNINGS`], counted only.
    pub unsaid: usize,
}

impl Context<'_> {
    /// A diagnostic at `location` of the file being loaded.
    pub fn error(&self, location: Location, message: impl Into<String>) -> Diagnostic {
        Diagnostic::new(self.path, location, message)
    }

    /// The diagnostic for a parser's fault in the file being loaded.
    pub fn fail(&self, fault: diagnostic::Fault) -> Diagnostic {
        self.error(fault.location, fault.message)
    }

    /// Records a warning at `location` of the file being loaded.
    pub fn warn(&mut self, location: Location, message: impl Into<String>) {
        self.warn_in(self.path, location, message);
    }

    /// Records a warning at `location` of `path`, a file the one being loaded refers
    /// to (a material library).
    pub fn warn_in(&mut self, path: &Path, location: Location, message: impl Into<String>) {
        if self.warnings.len() < MAX_WARNINGS {
            self.warnings.push(Diagnostic::new(path, location, message));
        } else {
            self.unsaid += 1;
        }
    }
}

/// Shared by the loaders so a scene built from pieces can be handed back.
pub(crate) type Built = Result<SceneBuilder, Diagnostic>;
