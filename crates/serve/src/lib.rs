//! The static server behind `meshwalk serve SITE`.
//!
//! It serves a folder written by `meshwalk build` to browsers and phones:
//!
//! - the site's own content types (`application/wasm`, `model/gltf-binary`, …),
//!   set explicitly rather than guessed;
//! - precompressed `x.br` / `x.gz` files beside `x`, when the client accepts them;
//! - Range requests, ETag / Last-Modified and their conditional requests (from
//!   tower-http's `ServeDir`), and `Cache-Control: no-cache` so a rebuilt site shows;
//! - nothing outside the folder: `..` in any spelling, encoded separators, NUL and
//!   backslashes are refused with 403, and symlinks that resolve outside are 404;
//! - only GET and HEAD; loopback unless the caller names another host.
//!
//! ```no_run
//! use meshwalk_serve::{qr_code, serve_blocking, urls_for, ServeOptions};
//!
//! let mut options = ServeOptions::new("site");
//! options.host = "0.0.0.0".parse().unwrap();
//! serve_blocking(&options, |addr| {
//!     for url in urls_for(addr) {
//!         println!("serving on {url}");
//!     }
//!     // The first URL is loopback; the next, if any, is one a phone on the LAN can open.
//!     if let Some(Ok(qr)) = urls_for(addr).get(1).map(|lan| qr_code(lan)) {
//!         print!("{qr}");
//!     }
//! })?;
//! # Ok::<(), meshwalk_serve::ServeError>(())
//! ```
//!
//! Tests and other async callers bind port 0 with [`spawn`] or [`Server::bind`] and
//! read the real address back.

mod confine;
mod error;
mod guard;
mod headers;
mod lan;
mod qr;
mod server;

use std::net::{IpAddr, Ipv4Addr};
use std::path::PathBuf;

pub use error::ServeError;
pub use lan::{lan_urls, urls_for};
pub use qr::qr_code;
pub use server::{check_port, serve_blocking, spawn, RunningServer, Server};

/// The host `meshwalk serve` listens on unless told otherwise: this machine only.
pub const DEFAULT_HOST: IpAddr = IpAddr::V4(Ipv4Addr::LOCALHOST);

/// The port `meshwalk serve` listens on unless told otherwise.
pub const DEFAULT_PORT: u16 = 8080;

/// What to serve and where to listen.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ServeOptions {
    /// The site folder; everything served lies inside it.
    pub root: PathBuf,
    /// The address to listen on; [`DEFAULT_HOST`] unless the user chose another.
    pub host: IpAddr,
    /// The port to listen on; 0 lets the system pick one.
    pub port: u16,
}

impl ServeOptions {
    /// Serve `root` on [`DEFAULT_HOST`]:[`DEFAULT_PORT`].
    #[must_use]
    pub fn new(root: impl Into<PathBuf>) -> Self {
        Self {
            root: root.into(),
            host: DEFAULT_HOST,
            port: DEFAULT_PORT,
        }
    }
}
