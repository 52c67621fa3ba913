//! Errors before serving, and stopping.

use std::net::{Ipv4Addr, TcpListener, TcpStream};

use meshwalk_serve::{serve_blocking, spawn, ServeError, ServeOptions, DEFAULT_HOST, DEFAULT_PORT};

use crate::support::TempSite;

#[test]
fn defaults_are_loopback_8080() {
    let options = ServeOptions::new("site");
    assert_eq!(options.host, DEFAULT_HOST);
    assert!(options.host.is_loopback());
    assert_eq!(options.port, DEFAULT_PORT);
    assert_eq!(DEFAULT_PORT, 8080);
}

#[test]
fn a_taken_port_is_a_typed_error_naming_the_flag() {
    let site = TempSite::new();
    let taken = TcpListener::bind((Ipv4Addr::LOCALHOST, 0)).unwrap();
    let port = taken.local_addr().unwrap().port();
    let mut options = ServeOptions::new(site.site());
    options.port = port;

    let error = spawn(&options).unwrap_err();
    assert!(
        matches!(error, ServeError::PortInUse { port: p } if p == port),
        "{error:?}"
    );
    assert_eq!(
        error.to_string(),
        format!("port {port} is in use: pick another with --port")
    );

    let mut ready_called = false;
    let blocking = serve_blocking(&options, |_| ready_called = true).unwrap_err();
    assert!(
        matches!(blocking, ServeError::PortInUse { .. }),
        "{blocking:?}"
    );
    assert!(!ready_called);
}

#[test]
fn a_missing_site_folder_is_an_error() {
    let site = TempSite::new();
    let mut options = ServeOptions::new(site.base.join("no-such-site"));
    options.port = 0;
    let error = spawn(&options).unwrap_err();
    assert!(matches!(error, ServeError::SiteFolder { .. }), "{error:?}");
    assert!(error.to_string().contains("no-such-site"), "{error}");
}

#[test]
fn a_file_as_site_folder_is_an_error() {
    let site = TempSite::new();
    site.write("index.html", b"x");
    let mut options = ServeOptions::new(site.site().join("index.html"));
    options.port = 0;
    let error = spawn(&options).unwrap_err();
    assert!(matches!(error, ServeError::NotAFolder { .. }), "{error:?}");
}

#[test]
fn shutdown_stops_listening() {
    let site = TempSite::new();
    let server = site.serve();
    let addr = server.local_addr();
    assert_eq!(addr.ip(), DEFAULT_HOST);
    assert_ne!(addr.port(), 0);
    server.shutdown().unwrap();
    assert!(
        TcpStream::connect(addr).is_err(),
        "still listening on {addr}"
    );
}
