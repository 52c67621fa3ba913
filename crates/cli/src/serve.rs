use std::net::IpAddr;
use std::path::PathBuf;

use clap::Args;
use meshwalk_serve::{qr_code, serve_blocking, urls_for, ServeOptions, DEFAULT_HOST, DEFAULT_PORT};

/// `meshwalk serve SITE`.
#[derive(Args, Debug)]
pub struct ServeArgs {
    /// The site folder to serve (what `meshwalk build` writes).
    pub site: PathBuf,
    /// Address to listen on. The default answers only this machine; `0.0.0.0` opens the
    /// site to phones on the same network and prints a QR code to scan.
    #[arg(long, default_value_t = DEFAULT_HOST)]
    pub host: IpAddr,
    /// Port to listen on.
    #[arg(long, default_value_t = DEFAULT_PORT)]
    pub port: u16,
}

pub fn run(args: &ServeArgs) -> anyhow::Result<()> {
    // Any other folder would be handed out whole, to the network with --host 0.0.0.0.
    if args.site.is_dir() && !meshwalk_package::is_site(&args.site) {
        let why = if args.site.join("manifest.json").exists() {
            "its manifest.json is not a meshwalk manifest"
        } else {
            "no manifest.json"
        };
        anyhow::bail!(
            "{} is not a meshwalk site ({why}): give the folder `meshwalk build` wrote",
            args.site.display()
        );
    }
    let options = ServeOptions {
        root: args.site.clone(),
        host: args.host,
        port: args.port,
    };
    serve_blocking(&options, |address| {
        let urls = urls_for(address);
        eprintln!("serving {} (Ctrl-C stops)", args.site.display());
        for url in &urls {
            println!("{url}");
        }
        if address.ip().is_unspecified() {
            if let Some(qr) = urls.get(1).and_then(|url| qr_code(url).ok()) {
                eprintln!("scan to open on a phone on this network:\n{qr}");
            }
        }
    })?;
    Ok(())
}
