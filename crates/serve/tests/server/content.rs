//! Content types, ranges, precompressed variants, caching, folders and methods.

use crate::support::{counting_bytes, get, request, TempSite};

/// A site with one file of each kind `meshwalk build` writes.
fn typed_site() -> TempSite {
    let site = TempSite::new();
    site.write("index.html", b"<!doctype html><title>campus</title>");
    site.write("manifest.json", b"{\"version\":1}");
    site.write("viewer.wasm", b"\0asm\x01\0\0\0");
    site.write("viewer.js", b"export {};");
    site.write("viewer.mjs", b"export {};");
    site.write("viewer.css", b"body{}");
    site.write("lod/Library.glb", b"glTF\x02\0\0\0");
    site.write("lod/Library.gltf", b"{}");
    site.write("lod/Library.bin", b"\0\0\0\0");
    site.write("tex/brick.ktx2", b"\xabKTX 20\xbb");
    site.write("tex/brick.png", b"\x89PNG");
    site.write("tex/brick.jpg", b"\xff\xd8\xff");
    site
}

#[test]
fn site_files_have_their_content_types() {
    let site = typed_site();
    let server = site.serve();
    let addr = server.local_addr();
    for (path, expected) in [
        ("/", "text/html; charset=utf-8"),
        ("/index.html", "text/html; charset=utf-8"),
        ("/manifest.json", "application/json"),
        ("/viewer.wasm", "application/wasm"),
        ("/viewer.js", "text/javascript; charset=utf-8"),
        ("/viewer.mjs", "text/javascript; charset=utf-8"),
        ("/viewer.css", "text/css; charset=utf-8"),
        ("/lod/Library.glb", "model/gltf-binary"),
        ("/lod/Library.gltf", "model/gltf+json"),
        ("/lod/Library.bin", "application/octet-stream"),
        ("/tex/brick.ktx2", "image/ktx2"),
        ("/tex/brick.png", "image/png"),
        ("/tex/brick.jpg", "image/jpeg"),
    ] {
        let reply = get(addr, path, &[]);
        assert_eq!(reply.status, 200, "{path}");
        assert_eq!(reply.header("content-type"), Some(expected), "{path}");
        assert_eq!(
            reply.header("x-content-type-options"),
            Some("nosniff"),
            "{path}"
        );
    }
    server.shutdown().unwrap();
}

#[test]
fn bodies_are_the_files_bytes_and_head_has_none() {
    let site = typed_site();
    let server = site.serve();
    let reply = get(server.local_addr(), "/viewer.wasm", &[]);
    assert_eq!(reply.body, b"\0asm\x01\0\0\0");
    assert_eq!(reply.header("content-length"), Some("8"));
    let head = request(server.local_addr(), "HEAD", "/viewer.wasm", &[]);
    assert_eq!(head.status, 200);
    assert_eq!(head.header("content-type"), Some("application/wasm"));
    assert_eq!(head.header("content-length"), Some("8"));
    server.shutdown().unwrap();
}

#[test]
fn folders_serve_index_html_and_unknown_paths_404() {
    let site = typed_site();
    site.write("sub/index.html", b"sub page");
    site.write("empty/readme.txt", b"no index here");
    let server = site.serve();
    let addr = server.local_addr();
    assert_eq!(get(addr, "/sub/", &[]).body, b"sub page");
    // Without the slash the page's relative URLs would resolve one level up.
    let redirect = get(addr, "/sub", &[]);
    assert!(
        matches!(redirect.status, 301 | 307 | 308),
        "{}",
        redirect.status
    );
    assert_eq!(redirect.header("location"), Some("/sub/"));
    assert_eq!(get(addr, "/empty/", &[]).status, 404);
    assert_eq!(get(addr, "/missing.glb", &[]).status, 404);
    assert_eq!(get(addr, "/lod/missing/", &[]).status, 404);
    assert_eq!(get(addr, "/index.html/", &[]).status, 404);
    server.shutdown().unwrap();
}

#[test]
fn only_get_and_head_are_allowed() {
    let site = typed_site();
    let server = site.serve();
    for method in ["POST", "PUT", "DELETE", "OPTIONS", "PATCH"] {
        let reply = request(
            server.local_addr(),
            method,
            "/index.html",
            &[("Content-Length", "0")],
        );
        assert_eq!(reply.status, 405, "{method}");
        assert_eq!(reply.header("allow"), Some("GET, HEAD"), "{method}");
    }
    server.shutdown().unwrap();
}

#[test]
fn a_range_gives_206_with_exactly_those_bytes() {
    let site = TempSite::new();
    let bytes = counting_bytes(1000);
    site.write("lod/Library.glb", &bytes);
    let server = site.serve();
    let addr = server.local_addr();

    let reply = get(addr, "/lod/Library.glb", &[("Range", "bytes=10-19")]);
    assert_eq!(reply.status, 206);
    assert_eq!(reply.header("content-range"), Some("bytes 10-19/1000"));
    assert_eq!(reply.header("content-length"), Some("10"));
    assert_eq!(reply.header("content-type"), Some("model/gltf-binary"));
    assert_eq!(reply.body, &bytes[10..20]);

    let tail = get(addr, "/lod/Library.glb", &[("Range", "bytes=-5")]);
    assert_eq!(tail.status, 206);
    assert_eq!(tail.header("content-range"), Some("bytes 995-999/1000"));
    assert_eq!(tail.body, &bytes[995..]);

    let past_end = get(addr, "/lod/Library.glb", &[("Range", "bytes=2000-2010")]);
    assert_eq!(past_end.status, 416);
    assert_eq!(past_end.header("content-range"), Some("bytes */1000"));

    let plain = get(addr, "/lod/Library.glb", &[]);
    assert_eq!(plain.header("accept-ranges"), Some("bytes"));
    server.shutdown().unwrap();
}

/// A site where `Library.glb` has a gzip twin and `viewer.wasm` a brotli one.
///
/// The twins hold marker bytes, not real compressed data: the server must pick the
/// file by name and label it, never decode it.
fn precompressed_site() -> TempSite {
    let site = TempSite::new();
    site.write("lod/Library.glb", b"PLAIN-GLB");
    site.write("lod/Library.glb.gz", b"GZIP-GLB");
    site.write("viewer.wasm", b"PLAIN-WASM");
    site.write("viewer.wasm.br", b"BROTLI-WASM");
    site
}

#[test]
fn precompressed_twins_are_served_when_accepted() {
    let site = precompressed_site();
    let server = site.serve();
    let addr = server.local_addr();

    let glb = get(
        addr,
        "/lod/Library.glb",
        &[("Accept-Encoding", "gzip, deflate, br")],
    );
    assert_eq!(glb.status, 200);
    assert_eq!(glb.body, b"GZIP-GLB");
    assert_eq!(glb.header("content-encoding"), Some("gzip"));
    assert_eq!(glb.header("content-type"), Some("model/gltf-binary"));
    assert!(glb
        .header("vary")
        .is_some_and(|v| v.eq_ignore_ascii_case("accept-encoding")));

    let wasm = get(addr, "/viewer.wasm", &[("Accept-Encoding", "gzip, br")]);
    assert_eq!(wasm.body, b"BROTLI-WASM");
    assert_eq!(wasm.header("content-encoding"), Some("br"));
    assert_eq!(wasm.header("content-type"), Some("application/wasm"));
    server.shutdown().unwrap();
}

#[test]
fn plain_files_are_served_when_the_encoding_is_not_accepted() {
    let site = precompressed_site();
    let server = site.serve();
    let addr = server.local_addr();
    for accept in [None, Some("identity"), Some("br"), Some("gzip;q=0")] {
        let headers: Vec<(&str, &str)> =
            accept.map(|a| ("Accept-Encoding", a)).into_iter().collect();
        let glb = get(addr, "/lod/Library.glb", &headers);
        assert_eq!(glb.body, b"PLAIN-GLB", "{accept:?}");
        assert_eq!(glb.header("content-encoding"), None, "{accept:?}");
    }
    let wasm = get(addr, "/viewer.wasm", &[("Accept-Encoding", "gzip")]);
    assert_eq!(wasm.body, b"PLAIN-WASM");
    assert_eq!(wasm.header("content-encoding"), None);
    server.shutdown().unwrap();
}

#[test]
fn etag_and_last_modified_give_304_and_files_are_revalidated() {
    let site = TempSite::new();
    site.write("manifest.json", b"{\"version\":1}");
    let server = site.serve();
    let addr = server.local_addr();

    let first = get(addr, "/manifest.json", &[]);
    assert_eq!(first.status, 200);
    assert_eq!(first.header("cache-control"), Some("no-cache"));
    let etag = first.header("etag").expect("an ETag").to_owned();
    let last_modified = first
        .header("last-modified")
        .expect("a Last-Modified")
        .to_owned();

    let by_etag = get(addr, "/manifest.json", &[("If-None-Match", &etag)]);
    assert_eq!(by_etag.status, 304);
    assert!(by_etag.body.is_empty());
    assert_eq!(by_etag.header("etag"), Some(etag.as_str()));
    assert_eq!(by_etag.header("cache-control"), Some("no-cache"));

    let by_date = get(
        addr,
        "/manifest.json",
        &[("If-Modified-Since", &last_modified)],
    );
    assert_eq!(by_date.status, 304);

    let stale = get(
        addr,
        "/manifest.json",
        &[("If-None-Match", "\"not-this-one\"")],
    );
    assert_eq!(stale.status, 200);
    assert_eq!(stale.body, b"{\"version\":1}");
    server.shutdown().unwrap();
}
