//! A raw HTTP/1.1 client and a throwaway site folder, shared by the server tests.
//!
//! The client is hand-written so the tests pin the bytes on the wire (no client
//! normalises `..` or percent-encoding away) and CI compiles no HTTP client crate.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

use meshwalk_serve::{spawn, RunningServer, ServeOptions};

/// Bound on every read and write, so a stuck server fails a test instead of hanging it.
const IO_TIMEOUT: Duration = Duration::from_secs(10);

/// The bytes of a file outside the site that no request may return.
pub const SECRET: &[u8] = b"TOP-SECRET-BYTES-NEVER-SERVED";

/// One parsed response.
#[derive(Debug)]
pub struct Reply {
    /// Status code.
    pub status: u16,
    /// Headers in order, names lower-cased.
    pub headers: Vec<(String, String)>,
    /// Body, de-chunked.
    pub body: Vec<u8>,
}

impl Reply {
    /// The first header called `name` (lower case).
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    /// Whether the body contains the secret anywhere.
    pub fn leaks_secret(&self) -> bool {
        self.body.windows(SECRET.len()).any(|w| w == SECRET)
    }
}

/// Sends `METHOD target HTTP/1.1` with `headers`, reads the whole reply.
pub fn request(addr: SocketAddr, method: &str, target: &str, headers: &[(&str, &str)]) -> Reply {
    let mut stream = TcpStream::connect_timeout(&addr, IO_TIMEOUT).expect("connect");
    stream.set_read_timeout(Some(IO_TIMEOUT)).unwrap();
    stream.set_write_timeout(Some(IO_TIMEOUT)).unwrap();
    let mut head = format!("{method} {target} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n");
    for (name, value) in headers {
        head.push_str(&format!("{name}: {value}\r\n"));
    }
    head.push_str("\r\n");
    stream.write_all(head.as_bytes()).expect("send request");
    let mut raw = Vec::new();
    stream.read_to_end(&mut raw).expect("read reply");
    parse(&raw, method == "HEAD")
}

/// `GET target` with `headers`.
pub fn get(addr: SocketAddr, target: &str, headers: &[(&str, &str)]) -> Reply {
    request(addr, "GET", target, headers)
}

fn parse(raw: &[u8], is_head: bool) -> Reply {
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .unwrap_or_else(|| panic!("no end of head in {:?}", String::from_utf8_lossy(raw)));
    let head = std::str::from_utf8(&raw[..split]).expect("head is text");
    let mut lines = head.split("\r\n");
    let status_line = lines.next().unwrap();
    let status = status_line
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("bad status line {status_line:?}"));
    let headers: Vec<(String, String)> = lines
        .map(|line| {
            let (name, value) = line.split_once(':').expect("header has a colon");
            (name.trim().to_ascii_lowercase(), value.trim().to_owned())
        })
        .collect();
    let rest = &raw[split + 4..];
    let chunked = headers
        .iter()
        .any(|(n, v)| n == "transfer-encoding" && v.contains("chunked"));
    let body = if is_head {
        Vec::new()
    } else if chunked {
        dechunk(rest)
    } else {
        rest.to_vec()
    };
    Reply {
        status,
        headers,
        body,
    }
}

fn dechunk(mut rest: &[u8]) -> Vec<u8> {
    let mut body = Vec::new();
    loop {
        let line_end = rest
            .windows(2)
            .position(|w| w == b"\r\n")
            .expect("chunk size line");
        let size_text = std::str::from_utf8(&rest[..line_end]).unwrap();
        let size = usize::from_str_radix(size_text.split(';').next().unwrap().trim(), 16).unwrap();
        rest = &rest[line_end + 2..];
        if size == 0 {
            return body;
        }
        body.extend_from_slice(&rest[..size]);
        rest = &rest[size + 2..];
    }
}

/// A temp folder holding `site/` (what is served) and `outside/secret.txt` beside it.
pub struct TempSite {
    /// The temp folder, removed on drop.
    pub base: PathBuf,
}

impl TempSite {
    /// A fresh, empty `site/` and the secret outside it.
    pub fn new() -> Self {
        static NEXT: AtomicU32 = AtomicU32::new(0);
        let base = std::env::temp_dir().join(format!(
            "meshwalk-serve-test-{}-{}",
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&base);
        std::fs::create_dir_all(base.join("site")).unwrap();
        std::fs::create_dir_all(base.join("outside")).unwrap();
        std::fs::write(base.join("outside/secret.txt"), SECRET).unwrap();
        Self { base }
    }

    /// The served folder.
    pub fn site(&self) -> PathBuf {
        self.base.join("site")
    }

    /// The secret file outside the site.
    pub fn secret(&self) -> PathBuf {
        self.base.join("outside/secret.txt")
    }

    /// Writes `bytes` at `relative` inside the site, making folders as needed.
    pub fn write(&self, relative: &str, bytes: &[u8]) {
        let path = self.site().join(relative);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, bytes).unwrap();
    }

    /// A symlink at `relative` inside the site pointing at `target`.
    #[cfg(unix)]
    pub fn symlink(&self, relative: &str, target: &Path) {
        std::os::unix::fs::symlink(target, self.site().join(relative)).unwrap();
    }

    /// Serves the site on 127.0.0.1 with a port the system picks.
    pub fn serve(&self) -> RunningServer {
        let mut options = ServeOptions::new(self.site());
        options.port = 0;
        spawn(&options).expect("server starts")
    }
}

impl Drop for TempSite {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.base);
    }
}

/// `len` bytes, each the low byte of its offset, so any slice shows where it came from.
pub fn counting_bytes(len: usize) -> Vec<u8> {
    (0..len).map(|i| i as u8).collect()
}
