//! `make demo`'s promise, checked: the demo campus builds into a site whose manifest, a
//! mesh bundle and the viewer's WebAssembly are served with the right MIME types.

use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// One GET over loopback: status line, headers and body.
fn get(address: &str, path: &str) -> (String, Vec<u8>) {
    let mut stream = std::net::TcpStream::connect(address).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(20)))
        .unwrap();
    write!(
        stream,
        "GET {path} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut response = Vec::new();
    stream.read_to_end(&mut response).unwrap();
    let split = response
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("a complete response");
    let head = String::from_utf8_lossy(&response[..split]).to_ascii_lowercase();
    (head, response[split + 4..].to_vec())
}

fn find_wasm(folder: &Path) -> Option<PathBuf> {
    std::fs::read_dir(folder)
        .ok()?
        .filter_map(Result::ok)
        .find_map(|entry| {
            let path = entry.path();
            if path.is_dir() {
                find_wasm(&path)
            } else {
                (path.extension()? == "wasm").then_some(path)
            }
        })
}

#[test]
fn the_demo_site_serves_its_manifest_meshes_and_wasm_with_their_mime_types() {
    let viewer = workspace().join("web/dist");
    assert!(
        viewer.join("index.html").exists(),
        "web/dist is missing: run `make viewer` (make test does)"
    );
    let site = std::env::temp_dir().join(format!("meshwalk-demo-site-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&site);
    let meshwalk = env!("CARGO_BIN_EXE_meshwalk");
    let built = Command::new(meshwalk)
        .args(["demo", "--no-serve", "--detail", "0.05", "--viewer"])
        .arg(&viewer)
        .arg("-o")
        .arg(&site)
        .output()
        .unwrap();
    assert!(
        built.status.success(),
        "{}",
        String::from_utf8_lossy(&built.stderr)
    );

    let mut server = Command::new(meshwalk)
        .args(["serve", "--port", "0"])
        .arg(&site)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut url = String::new();
    BufReader::new(server.stdout.take().unwrap())
        .read_line(&mut url)
        .unwrap();
    let address = url
        .trim()
        .trim_start_matches("http://")
        .trim_end_matches('/')
        .to_string();

    let (head, body) = get(&address, "/manifest.json");
    let manifest: serde_json::Value = serde_json::from_slice(&body).expect("the manifest is JSON");
    let glb = manifest["files"][0]["path"]
        .as_str()
        .expect("a first mesh file")
        .to_string();
    let wasm = find_wasm(&site).expect("the viewer's wasm was copied into the site");
    let wasm = format!("/{}", wasm.strip_prefix(&site).unwrap().display());
    let (glb_head, glb_body) = get(&address, &format!("/{glb}"));
    let (wasm_head, wasm_body) = get(&address, &wasm);
    let (index_head, _) = get(&address, "/");
    server.kill().unwrap();
    server.wait().unwrap();
    let _ = std::fs::remove_dir_all(&site);

    assert!(
        head.starts_with("http/1.1 200") && head.contains("content-type: application/json"),
        "{head}"
    );
    assert!(
        glb_head.contains("content-type: model/gltf-binary"),
        "{glb_head}"
    );
    assert_eq!(&glb_body[..4], b"glTF");
    assert!(
        wasm_head.contains("content-type: application/wasm"),
        "{wasm_head}"
    );
    assert_eq!(&wasm_body[..4], b"\0asm");
    assert!(
        index_head.contains("content-type: text/html"),
        "{index_head}"
    );
}
