//! Nothing outside the site folder is ever served, however the path is spelled.

use crate::support::{get, TempSite};

fn site_with_index() -> TempSite {
    let site = TempSite::new();
    site.write("index.html", b"campus");
    site.write("sub/index.html", b"sub");
    site
}

#[test]
fn dot_dot_backslashes_and_nul_are_refused_with_403() {
    let site = site_with_index();
    let server = site.serve();
    for target in [
        "/../outside/secret.txt",
        "/sub/../../outside/secret.txt",
        "/%2e%2e/outside/secret.txt",
        "/%2E%2E/outside/secret.txt",
        "/.%2e/outside/secret.txt",
        "/..%2foutside%2fsecret.txt",
        "/..%2Foutside/secret.txt",
        "/..%5coutside%5csecret.txt",
        "/..\\outside\\secret.txt",
        "/sub\\..\\..\\outside\\secret.txt",
        "/sub/..%5c..%5coutside/secret.txt",
        "/index.html%00/../../outside/secret.txt",
        "http://127.0.0.1/../outside/secret.txt",
    ] {
        let reply = get(server.local_addr(), target, &[]);
        assert_eq!(reply.status, 403, "{target}");
        assert!(!reply.leaks_secret(), "{target}");
    }
    server.shutdown().unwrap();
}

#[test]
fn absolute_paths_stay_inside_the_site() {
    let site = site_with_index();
    let secret = site.secret();
    let secret = secret.to_str().unwrap();
    assert!(secret.starts_with('/') || cfg!(windows), "{secret}");
    let encoded = secret.replace('/', "%2f");
    for target in [
        format!("/{secret}"),
        format!("//{secret}"),
        format!("/{encoded}"),
        format!("/{}{secret}", "../".repeat(12)),
        "//etc/passwd".to_owned(),
        "/etc/passwd".to_owned(),
    ] {
        let server = site.serve();
        let reply = get(server.local_addr(), &target, &[]);
        assert!(
            matches!(reply.status, 403 | 404),
            "{target} gave {}",
            reply.status
        );
        assert!(!reply.leaks_secret(), "{target}");
        assert!(
            !reply.body.starts_with(b"root:"),
            "{target} served /etc/passwd"
        );
        server.shutdown().unwrap();
    }
}

#[cfg(unix)]
mod symlinks {
    use std::path::Path;

    use super::*;

    #[test]
    fn a_link_to_a_file_outside_is_404() {
        let site = site_with_index();
        site.symlink("leak.txt", &site.secret());
        site.symlink("relative-leak.txt", Path::new("../outside/secret.txt"));
        let server = site.serve();
        for target in ["/leak.txt", "/relative-leak.txt"] {
            let reply = get(server.local_addr(), target, &[]);
            assert_eq!(reply.status, 404, "{target}");
            assert!(!reply.leaks_secret(), "{target}");
        }
        server.shutdown().unwrap();
    }

    #[test]
    fn a_link_to_a_folder_outside_is_404() {
        let site = site_with_index();
        site.symlink("leakdir", &site.base.join("outside"));
        std::fs::write(site.base.join("outside/index.html"), crate::support::SECRET).unwrap();
        let server = site.serve();
        for target in ["/leakdir/secret.txt", "/leakdir/", "/leakdir/index.html"] {
            let reply = get(server.local_addr(), target, &[]);
            assert_eq!(reply.status, 404, "{target}");
            assert!(!reply.leaks_secret(), "{target}");
        }
        server.shutdown().unwrap();
    }

    #[test]
    fn a_precompressed_twin_linked_outside_falls_back_to_the_plain_file() {
        let site = site_with_index();
        site.write("lod/Lake.glb", b"PLAIN-LAKE");
        site.symlink("lod/Lake.glb.gz", &site.secret());
        let server = site.serve();
        let reply = get(
            server.local_addr(),
            "/lod/Lake.glb",
            &[("Accept-Encoding", "gzip")],
        );
        assert_eq!(reply.status, 200);
        assert_eq!(reply.body, b"PLAIN-LAKE");
        assert_eq!(reply.header("content-encoding"), None);
        server.shutdown().unwrap();
    }

    #[test]
    fn links_that_stay_inside_are_served() {
        let site = site_with_index();
        site.write("lod/Library.glb", b"LIBRARY");
        site.symlink("alias.glb", Path::new("lod/Library.glb"));
        site.symlink("levels", Path::new("lod"));
        let server = site.serve();
        for target in ["/alias.glb", "/levels/Library.glb"] {
            let reply = get(server.local_addr(), target, &[]);
            assert_eq!(reply.status, 200, "{target}");
            assert_eq!(reply.body, b"LIBRARY", "{target}");
            assert_eq!(
                reply.header("content-type"),
                Some("model/gltf-binary"),
                "{target}"
            );
        }
        server.shutdown().unwrap();
    }

    #[test]
    fn a_site_folder_reached_through_a_link_is_served() {
        let site = site_with_index();
        let link = site.base.join("site-link");
        std::os::unix::fs::symlink(site.site(), &link).unwrap();
        let mut options = meshwalk_serve::ServeOptions::new(&link);
        options.port = 0;
        let server = meshwalk_serve::spawn(&options).unwrap();
        assert_eq!(get(server.local_addr(), "/index.html", &[]).body, b"campus");
        assert_eq!(
            get(server.local_addr(), "/../outside/secret.txt", &[]).status,
            403
        );
        server.shutdown().unwrap();
    }
}
