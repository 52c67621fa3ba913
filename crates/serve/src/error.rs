//! The one error type of the crate.

use std::io;
use std::net::SocketAddr;
use std::path::PathBuf;

/// Why the server could not start or stopped.
///
/// Messages are one line, written for the person who typed `meshwalk serve`.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// Another process already listens on the port.
    #[error("port {port} is in use: pick another with --port")]
    PortInUse {
        /// The port that was asked for.
        port: u16,
    },
    /// The address could not be bound for another reason (not this machine's address, no permission).
    #[error("cannot listen on {addr}")]
    Bind {
        /// The address that was asked for.
        addr: SocketAddr,
        /// What the operating system said.
        source: io::Error,
    },
    /// The site folder does not exist or cannot be resolved.
    #[error("cannot open the site folder {}", path.display())]
    SiteFolder {
        /// The folder as given.
        path: PathBuf,
        /// What the operating system said.
        source: io::Error,
    },
    /// The site path names something that is not a folder.
    #[error("{} is not a folder: give the folder `meshwalk build` wrote", path.display())]
    NotAFolder {
        /// The path as given.
        path: PathBuf,
    },
    /// The async runtime or the server thread could not be started.
    #[error("cannot start the server runtime: {0}")]
    Runtime(io::Error),
    /// Accepting connections failed after the server had started.
    #[error("the server stopped: {0}")]
    Stopped(io::Error),
    /// The server thread panicked.
    #[error("the server thread panicked")]
    Panicked,
    /// The text does not fit in a QR code.
    #[error("cannot draw a QR code: {0}")]
    QrCode(#[from] qrcode::types::QrError),
}
