use std::net::IpAddr;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use meshwalk_campus::{generate, Campus, CampusOptions, MAX_DETAIL, MIN_DETAIL};
use meshwalk_package::config::{GeoConfig, SpawnConfig};
use meshwalk_package::{build_scene_site, SceneConfig};
use meshwalk_serve::{check_port, DEFAULT_HOST, DEFAULT_PORT};

use crate::build::{announce_viewer, print_summary, Bars, SiteArgs};
use crate::serve::ServeArgs;

/// `meshwalk demo [-o SITE]`.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// The site folder to write.
    #[arg(short, long, value_name = "SITE", default_value = "target/demo-site")]
    pub output: PathBuf,
    #[command(flatten)]
    pub site: SiteArgs,
    /// Build only; do not serve.
    #[arg(long)]
    pub no_serve: bool,
    /// Address to serve on (`0.0.0.0` opens it to phones on this network).
    #[arg(long, default_value_t = DEFAULT_HOST)]
    pub host: IpAddr,
    /// Port to serve on.
    #[arg(long, default_value_t = DEFAULT_PORT)]
    pub port: u16,
    /// Campus detail: 1 is the demo (about 1.4 M triangles); lower is faster.
    #[arg(long, default_value_t = 1.0, hide = true, value_parser = parse_detail)]
    pub detail: f64,
}

fn parse_detail(value: &str) -> Result<f64, String> {
    let range = MIN_DETAIL..=MAX_DETAIL;
    match value.parse::<f64>() {
        Ok(detail) if range.contains(&detail) => Ok(detail),
        _ => Err(format!(
            "the campus detail is a number from {MIN_DETAIL} to {MAX_DETAIL} (1 is the demo)"
        )),
    }
}

pub fn run(args: &DemoArgs) -> anyhow::Result<()> {
    if !args.no_serve {
        // Said before the campus is built, not after.
        check_port(args.host, args.port)?;
    }
    let options = args.site.options(&args.output)?;
    announce_viewer(&options);
    let started = Instant::now();
    let campus = generate(&CampusOptions {
        detail: args.detail,
        ..CampusOptions::default()
    });
    eprintln!(
        "generated the demo campus: {} objects, {} triangles in {:.2} s",
        campus.scene.objects.len(),
        campus.scene.triangle_count(),
        started.elapsed().as_secs_f64()
    );
    let config = campus_config(&campus);
    let bars = Bars::new();
    let report = build_scene_site(campus.scene, &config, &options, &bars)
        .with_context(|| format!("cannot build {}", args.output.display()))?;
    bars.clear();
    print_summary(&report);
    if args.no_serve {
        return Ok(());
    }
    crate::serve::run(&ServeArgs {
        site: args.output.clone(),
        host: args.host,
        port: args.port,
    })
}

/// What a `scene.toml` would say about the campus.
fn campus_config(campus: &Campus) -> SceneConfig {
    let geo = campus.georeference;
    SceneConfig {
        eye_height_m: Some(campus.eye_height_m as f32),
        georeference: Some(GeoConfig {
            latitude_deg: geo.latitude_deg,
            longitude_deg: geo.longitude_deg,
            altitude_m: geo.altitude_m,
            heading_deg: geo.heading_deg,
            origin: [0.0; 3],
        }),
        spawn: Some(SpawnConfig {
            position: campus.spawn.to_array(),
            yaw_deg: campus.spawn_heading_deg as f32,
        }),
        ..SceneConfig::default()
    }
}
