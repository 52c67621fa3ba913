//! A file system backend for `ServeDir` that never leaves the site folder.
//!
//! `ServeDir` refuses `..` in request paths but follows symlinks, so a link inside
//! the site (or a precompressed `x.glb.gz` beside a real `x.glb`) could hand out any
//! file the process can read. Every open and every metadata call goes through
//! [`confine`]: the path is canonicalised and must stay under the canonical root.
//! An escaping path reads as `NotFound`, which `ServeDir` answers with 404 and, for a
//! precompressed variant, falls back to the plain file — the same as if the link
//! were absent.
//!
//! There is a window between the check and the open in which a component could be
//! swapped for a link; closing it needs `openat2(RESOLVE_BENEATH)`, which is more
//! than a local walkthrough server warrants. The check opens the canonical path, so
//! only a link created inside that window could escape.

use std::future::Future;
use std::io;
use std::path::{Path, PathBuf};
use std::pin::Pin;
use std::sync::Arc;

use tower_http::services::fs::{Backend, TokioBackend, TokioFile};

type BoxFuture<T> = Pin<Box<dyn Future<Output = io::Result<T>> + Send>>;

/// `TokioBackend`, confined to one canonical folder.
#[derive(Clone, Debug)]
pub(crate) struct ConfinedBackend {
    root: Arc<Path>,
}

impl ConfinedBackend {
    /// `root` must already be canonical, or every request would read as escaping.
    pub(crate) fn new(root: &Path) -> Self {
        Self { root: root.into() }
    }
}

impl Backend for ConfinedBackend {
    type File = TokioFile;
    type Metadata = std::fs::Metadata;
    type OpenFuture = BoxFuture<TokioFile>;
    type MetadataFuture = BoxFuture<std::fs::Metadata>;

    fn open(&self, path: PathBuf) -> Self::OpenFuture {
        let root = Arc::clone(&self.root);
        Box::pin(async move { TokioBackend.open(confine(&root, &path).await?).await })
    }

    fn metadata(&self, path: PathBuf) -> Self::MetadataFuture {
        let root = Arc::clone(&self.root);
        Box::pin(async move { TokioBackend.metadata(confine(&root, &path).await?).await })
    }
}

/// The canonical form of `path`, or `NotFound` when it resolves outside `root`.
pub(crate) async fn confine(root: &Path, path: &Path) -> io::Result<PathBuf> {
    let resolved = tokio::fs::canonicalize(path).await?;
    if resolved.starts_with(root) {
        Ok(resolved)
    } else {
        Err(io::Error::new(
            io::ErrorKind::NotFound,
            "resolves outside the site folder",
        ))
    }
}
