//! Content types and caching headers for the files a meshwalk site holds.
//!
//! `mime_guess` (used by `ServeDir`) gets most of these right, but gives
//! `application/javascript` for `.mjs`, octet-stream for `.ktx2`, and no charset for
//! text. Browsers refuse to compile wasm streamed without `application/wasm` and
//! refuse module scripts without a JavaScript type, so the site's own types are set
//! here explicitly rather than left to a guess table that may change.

use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use percent_encoding::percent_decode_str;

/// Extension (lower case) → Content-Type, for every kind of file `meshwalk build` writes.
const SITE_TYPES: &[(&str, &str)] = &[
    ("html", "text/html; charset=utf-8"),
    ("js", "text/javascript; charset=utf-8"),
    ("mjs", "text/javascript; charset=utf-8"),
    ("css", "text/css; charset=utf-8"),
    ("json", "application/json"),
    ("map", "application/json"),
    ("wasm", "application/wasm"),
    ("glb", "model/gltf-binary"),
    ("gltf", "model/gltf+json"),
    ("bin", "application/octet-stream"),
    ("ktx2", "image/ktx2"),
    ("png", "image/png"),
    ("jpg", "image/jpeg"),
    ("jpeg", "image/jpeg"),
    ("webp", "image/webp"),
    ("svg", "image/svg+xml"),
    ("txt", "text/plain; charset=utf-8"),
];

/// The Content-Type for a request path, when it is one of the site's own kinds.
///
/// A path ending in `/` is a folder, served as its `index.html`.
pub(crate) fn content_type(request_path: &str) -> Option<&'static str> {
    let raw_name = request_path.rsplit('/').next().unwrap_or_default();
    if raw_name.is_empty() {
        return Some("text/html; charset=utf-8");
    }
    // Decoded, so that `Main%20Hall.glb` and `a%2Eglb` are typed by the name served.
    let name = percent_decode_str(raw_name).decode_utf8_lossy();
    let (_, extension) = name.rsplit_once('.')?;
    SITE_TYPES
        .iter()
        .find(|(known, _)| known.eq_ignore_ascii_case(extension))
        .map(|&(_, mime)| mime)
}

/// Sets the site's headers on a response from `ServeDir`.
///
/// `no-cache` goes on every file, not only `index.html` and the manifest: the
/// builder may rewrite a GLB under the same name, and a browser that heuristically
/// cached it from Last-Modified would pair a fresh manifest with a stale mesh.
/// Revalidation costs one 304 per file, cheap on a LAN.
pub(crate) fn set_site_headers(
    status: StatusCode,
    headers: &mut HeaderMap,
    mime: Option<&'static str>,
) {
    if !(status.is_success() || status == StatusCode::NOT_MODIFIED) {
        return;
    }
    headers.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
    headers.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    if let (Some(mime), true) = (mime, status.is_success()) {
        headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(mime));
    }
}

#[cfg(test)]
mod tests {
    use super::content_type;

    #[test]
    fn site_kinds_have_their_types() {
        assert_eq!(content_type("/core.wasm"), Some("application/wasm"));
        assert_eq!(
            content_type("/lod/0/Library.GLB"),
            Some("model/gltf-binary")
        );
        assert_eq!(content_type("/a.gltf"), Some("model/gltf+json"));
        assert_eq!(
            content_type("/viewer.mjs"),
            Some("text/javascript; charset=utf-8")
        );
        assert_eq!(content_type("/t/brick.ktx2"), Some("image/ktx2"));
        assert_eq!(content_type("/"), Some("text/html; charset=utf-8"));
        assert_eq!(content_type("/sub/"), Some("text/html; charset=utf-8"));
        assert_eq!(content_type("/Main%20Hall.glb"), Some("model/gltf-binary"));
        assert_eq!(content_type("/core%2Ewasm"), Some("application/wasm"));
    }

    #[test]
    fn unknown_kinds_are_left_to_serve_dir() {
        assert_eq!(content_type("/README"), None);
        assert_eq!(content_type("/a.glb.gz"), None);
        assert_eq!(content_type("/archive.tar"), None);
    }
}
