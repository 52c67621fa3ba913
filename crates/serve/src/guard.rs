//! The middleware in front of `ServeDir`: methods, request paths, headers.
//!
//! `ServeDir` already rejects `..` after percent-decoding, and [`crate::confine`]
//! catches whatever resolves outside the site; refusing suspicious paths here as well
//! means a traversal attempt gets a plain 403 before any file system call, whatever a
//! future `ServeDir` does with it.

use std::borrow::Cow;

use axum::body::Body;
use axum::extract::Request;
use axum::http::{header, HeaderValue, Method, StatusCode};
use axum::middleware::Next;
use axum::response::Response;
use percent_encoding::percent_decode_str;

use crate::headers;

/// Refuses what a static site never needs, serves the rest, then sets the site's headers.
pub(crate) async fn site_guard(request: Request, next: Next) -> Response {
    if request.method() != Method::GET && request.method() != Method::HEAD {
        return method_not_allowed();
    }
    let path = request.uri().path();
    if !is_safe_path(path) {
        return forbidden();
    }
    let mime = headers::content_type(path);
    let mut response = next.run(request).await;
    let status = response.status();
    headers::set_site_headers(status, response.headers_mut(), mime);
    response
}

/// Whether every segment of a raw (still percent-encoded) request path is a plain name.
///
/// Empty segments are allowed: `//etc/passwd` names `etc/passwd` inside the site,
/// which is harmless (and `ServeDir` reads it that way).
pub(crate) fn is_safe_path(raw_path: &str) -> bool {
    raw_path.split('/').all(is_safe_segment)
}

/// A segment is unsafe when, decoded, it starts with `.` — `.` and `..`, and hidden
/// names: a site has none, and a folder's `.git` or `.env` is no page to hand out — or
/// hides a separator or NUL.
///
/// An encoded `/` (`%2f`) or a backslash would let one segment climb past the check
/// of its neighbours; NUL truncates paths in C APIs.
fn is_safe_segment(raw_segment: &str) -> bool {
    let decoded: Cow<'_, [u8]> = percent_decode_str(raw_segment).into();
    !decoded.starts_with(b".") && !decoded.iter().any(|&b| matches!(b, b'/' | b'\\' | 0))
}

fn forbidden() -> Response {
    let mut response = Response::new(Body::from("403 Forbidden\n"));
    *response.status_mut() = StatusCode::FORBIDDEN;
    set_plain_text(&mut response);
    response
}

fn method_not_allowed() -> Response {
    let mut response = Response::new(Body::from("405 Method Not Allowed\n"));
    *response.status_mut() = StatusCode::METHOD_NOT_ALLOWED;
    response
        .headers_mut()
        .insert(header::ALLOW, HeaderValue::from_static("GET, HEAD"));
    set_plain_text(&mut response);
    response
}

fn set_plain_text(response: &mut Response) {
    response.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("text/plain; charset=utf-8"),
    );
}

#[cfg(test)]
mod tests {
    use super::is_safe_path;

    #[test]
    fn plain_paths_pass() {
        for path in [
            "/",
            "/index.html",
            "/lod/0/Library.glb",
            "//etc/passwd",
            "/a..b/c...",
            "/%20x.glb",
        ] {
            assert!(is_safe_path(path), "{path}");
        }
    }

    #[test]
    fn traversal_is_refused() {
        for path in [
            "/../secret",
            "/a/../../secret",
            "/%2e%2e/secret",
            "/%2E%2e/secret",
            "/.%2e/secret",
            "/..%2fsecret",
            "/..%2Fsecret",
            "/%2fetc/passwd",
            "/..\\secret",
            "/..%5csecret",
            "/a%00.glb",
            "/./index.html",
            "/.git/config",
            "/.env",
            "/lod/%2emeshwalk-building",
        ] {
            assert!(!is_safe_path(path), "{path}");
        }
    }
}
