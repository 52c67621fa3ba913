//! Binding, the router, and the three ways to run: async, blocking, on a thread.

use std::future::Future;
use std::io;
use std::net::{IpAddr, SocketAddr};
use std::path::{Path, PathBuf};
use std::thread::JoinHandle;

use axum::Router;
use tokio::net::TcpListener;
use tokio::sync::oneshot;
use tower_http::services::ServeDir;

use crate::confine::ConfinedBackend;
use crate::{guard, ServeError, ServeOptions};

/// A bound, not yet running server.
///
/// Binding first and running second lets a caller bind port 0 and learn the real
/// address (for a URL or a test) before the first request can arrive.
#[derive(Debug)]
pub struct Server {
    listener: TcpListener,
    app: Router,
    local_addr: SocketAddr,
}

impl Server {
    /// Checks the site folder and binds `options.host:options.port`.
    ///
    /// Must be called inside a tokio runtime.
    pub async fn bind(options: &ServeOptions) -> Result<Self, ServeError> {
        let root = site_root(&options.root)?;
        let addr = SocketAddr::new(options.host, options.port);
        let listener = TcpListener::bind(addr)
            .await
            .map_err(|source| bind_error(addr, source))?;
        let local_addr = listener
            .local_addr()
            .map_err(|source| bind_error(addr, source))?;
        Ok(Self {
            listener,
            app: app(&root),
            local_addr,
        })
    }

    /// The address actually bound: the real port when port 0 was asked for.
    #[must_use]
    pub fn local_addr(&self) -> SocketAddr {
        self.local_addr
    }

    /// Serves until the process ends.
    pub async fn run(self) -> Result<(), ServeError> {
        self.run_until(std::future::pending()).await
    }

    /// Serves until `shutdown` completes, then lets requests in flight finish.
    pub async fn run_until<F>(self, shutdown: F) -> Result<(), ServeError>
    where
        F: Future<Output = ()> + Send + 'static,
    {
        axum::serve(self.listener, self.app)
            .with_graceful_shutdown(shutdown)
            .await
            .map_err(ServeError::Stopped)
    }
}

/// Binds, calls `ready` with the bound address, and serves until the process ends.
///
/// Builds its own multi-threaded tokio runtime, for callers (the CLI) that are not async.
pub fn serve_blocking(
    options: &ServeOptions,
    ready: impl FnOnce(SocketAddr),
) -> Result<(), ServeError> {
    runtime()?.block_on(async {
        let server = Server::bind(options).await?;
        ready(server.local_addr());
        server.run().await
    })
}

/// Binds and serves on a background thread until [`RunningServer::shutdown`] or drop.
///
/// Errors in binding are returned here, before the thread starts.
pub fn spawn(options: &ServeOptions) -> Result<RunningServer, ServeError> {
    let runtime = runtime()?;
    let server = runtime.block_on(Server::bind(options))?;
    let local_addr = server.local_addr();
    let (stop, stopped) = oneshot::channel::<()>();
    let thread = std::thread::Builder::new()
        .name("meshwalk-serve".into())
        .spawn(move || {
            // A dropped sender stops the server too, so the result of `stopped` is moot.
            runtime.block_on(server.run_until(async {
                let _ = stopped.await;
            }))
        })
        .map_err(ServeError::Runtime)?;
    Ok(RunningServer {
        local_addr,
        stop: Some(stop),
        thread: Some(thread),
    })
}

/// A server serving on its own thread; see [`spawn`].
#[derive(Debug)]
pub struct RunningServer {
    local_addr: SocketAddr,
    stop: Option<oneshot::Sender<()>>,
    thread: Option<JoinHandle<Result<(), ServeError>>>,
}

impl RunningServer {
    /// The address actually bound.
    #[must_use]
    pub fn local_addr(&self) -> SocketAddr {
        self.local_addr
    }

    /// Stops accepting, waits for requests in flight and for the thread to end.
    pub fn shutdown(mut self) -> Result<(), ServeError> {
        self.signal_stop();
        match self.thread.take().map(JoinHandle::join) {
            Some(Ok(result)) => result,
            Some(Err(_)) => Err(ServeError::Panicked),
            None => Ok(()),
        }
    }

    fn signal_stop(&mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
    }
}

impl Drop for RunningServer {
    /// Signals the server to stop without waiting: a hung client must not hang a drop.
    fn drop(&mut self) {
        self.signal_stop();
    }
}

/// The site's router: the guard in front of a confined `ServeDir`.
///
/// Brotli is offered before gzip; `ServeDir` picks by the client's q-values and falls
/// back to the plain file when no accepted variant exists on disk.
fn app(root: &Path) -> Router {
    let files = ServeDir::with_backend(root, ConfinedBackend::new(root))
        .precompressed_br()
        .precompressed_gzip();
    Router::new()
        .fallback_service(files)
        .layer(axum::middleware::from_fn(guard::site_guard))
}

/// The canonical site folder, which the confinement check compares against.
fn site_root(root: &Path) -> Result<PathBuf, ServeError> {
    let canonical = std::fs::canonicalize(root).map_err(|source| ServeError::SiteFolder {
        path: root.to_path_buf(),
        source,
    })?;
    if canonical.is_dir() {
        Ok(canonical)
    } else {
        Err(ServeError::NotAFolder {
            path: root.to_path_buf(),
        })
    }
}

/// Whether `host:port` can be listened on now, for a command that serves after long
/// work (`meshwalk demo` builds a campus first) to say at once that it cannot. The
/// port is let go again: another process may still take it before the server does.
pub fn check_port(host: IpAddr, port: u16) -> Result<(), ServeError> {
    let addr = SocketAddr::new(host, port);
    std::net::TcpListener::bind(addr)
        .map(drop)
        .map_err(|source| bind_error(addr, source))
}

fn bind_error(addr: SocketAddr, source: io::Error) -> ServeError {
    if source.kind() == io::ErrorKind::AddrInUse {
        ServeError::PortInUse { port: addr.port() }
    } else {
        ServeError::Bind { addr, source }
    }
}

fn runtime() -> Result<tokio::runtime::Runtime, ServeError> {
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .thread_name("meshwalk-serve-worker")
        .build()
        .map_err(ServeError::Runtime)
}
