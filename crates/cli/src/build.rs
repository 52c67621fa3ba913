use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;

use anyhow::Context;
use clap::Args;
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use meshwalk_mesh::UpAxis;
use meshwalk_package::{build_site, BuildOptions, BuildReport, Progress, Stage};

use crate::load_args::Up;

/// `meshwalk build INPUT... -o SITE`.
#[derive(Args, Debug)]
pub struct BuildArgs {
    /// Model files (.obj, .3ds, .gltf, .glb, .ply), folders of them, and optionally one
    /// scene.toml naming and describing objects, the georeference, spawn and LODs.
    #[arg(required = true, value_name = "INPUT")]
    pub inputs: Vec<PathBuf>,
    /// The site folder to write: static files for any web host.
    #[arg(short, long, value_name = "SITE")]
    pub output: PathBuf,
    #[command(flatten)]
    pub site: SiteArgs,
    /// The sources' up axis (default: scene.toml's, else y).
    #[arg(long, value_enum)]
    pub up: Option<Up>,
    /// Folder models may read their MTL and textures from (default: each model's own).
    #[arg(long, value_name = "DIR")]
    pub asset_root: Option<PathBuf>,
    /// Triangles each level keeps, as fractions of full detail, finest first
    /// (default: scene.toml's, else 0.5,0.25,0.1,0.03).
    #[arg(long, value_name = "RATIOS", value_delimiter = ',')]
    pub lods: Option<Vec<f32>>,
}

/// Options `build` and `demo` share.
#[derive(Args, Debug)]
pub struct SiteArgs {
    /// The built viewer to copy into the site (default: web/dist of the current folder
    /// or of the workspace the executable was built in; without one, a placeholder page).
    #[arg(long, value_name = "DIR")]
    pub viewer: Option<PathBuf>,
    /// Rebuild even when inputs and options are unchanged.
    #[arg(long)]
    pub force: bool,
    /// Empty the site folder first (files the build did not write are removed too).
    #[arg(long)]
    pub clean: bool,
}

impl SiteArgs {
    /// Build options for `site`, with the viewer resolved.
    pub fn options(&self, site: &Path) -> anyhow::Result<BuildOptions> {
        let viewer = match &self.viewer {
            Some(dir) if dir.join("index.html").is_file() => Some(dir.clone()),
            Some(dir) if dir.is_dir() => anyhow::bail!(
                "--viewer {}: no index.html, so not a built viewer (`npm run build` in web/ \
                 makes web/dist)",
                dir.display()
            ),
            Some(dir) => anyhow::bail!("--viewer {}: not a folder", dir.display()),
            None => default_viewer(),
        };
        Ok(BuildOptions {
            viewer,
            force: self.force,
            clean: self.clean,
            ..BuildOptions::new(site)
        })
    }
}

/// `web/dist` of the current folder, else of the first ancestor of the executable that
/// has one (`target/release/meshwalk` sits two levels below the workspace).
fn default_viewer() -> Option<PathBuf> {
    let relative = Path::new("web").join("dist");
    let built = |dist: &Path| dist.join("index.html").is_file();
    if built(&relative) {
        return Some(relative);
    }
    let executable = std::env::current_exe().ok()?;
    executable
        .ancestors()
        .skip(1)
        .map(|a| a.join(&relative))
        .find(|candidate| built(candidate))
}

pub fn run(args: &BuildArgs) -> anyhow::Result<()> {
    let options = BuildOptions {
        lod_ratios: args.lods.clone(),
        up: args.up.map(|up| match up {
            Up::Y => UpAxis::Y,
            Up::Z => UpAxis::Z,
        }),
        asset_root: args.asset_root.clone(),
        ..args.site.options(&args.output)?
    };
    announce_viewer(&options);
    let bars = Bars::new();
    let report = build_site(&args.inputs, &options, &bars)
        .with_context(|| format!("cannot build {}", args.output.display()))?;
    bars.clear();
    print_summary(&report);
    Ok(())
}

/// Says where the viewer comes from, or that there is none, before the work starts.
pub fn announce_viewer(options: &BuildOptions) {
    match &options.viewer {
        Some(viewer) => eprintln!("viewer: {}", viewer.display()),
        None => eprintln!(
            "viewer: not built (no web/dist); writing a placeholder index.html — build the viewer and run again"
        ),
    }
}

/// Progress bars per stage on stderr; drawn only when stderr is a terminal.
pub struct Bars {
    multi: MultiProgress,
    bars: Mutex<Vec<(Stage, ProgressBar)>>,
}

impl Bars {
    pub fn new() -> Self {
        let target = if std::io::stderr().is_terminal() {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        };
        Bars {
            multi: MultiProgress::with_draw_target(target),
            bars: Mutex::new(Vec::new()),
        }
    }

    fn bar(&self, stage: Stage) -> Option<ProgressBar> {
        let bars = self.bars.lock().ok()?;
        bars.iter()
            .find(|(s, _)| *s == stage)
            .map(|(_, b)| b.clone())
    }

    /// Removes the bars before the summary is printed.
    pub fn clear(&self) {
        let _ = self.multi.clear();
    }
}

impl Progress for Bars {
    fn start(&self, stage: Stage, total: u64) {
        let style = ProgressStyle::with_template("{prefix:>9} [{bar:30}] {percent:>3}% {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
        let bar = self.multi.add(ProgressBar::new(total));
        bar.set_style(style);
        bar.set_prefix(stage.name());
        bar.enable_steady_tick(Duration::from_millis(200));
        if let Ok(mut bars) = self.bars.lock() {
            bars.push((stage, bar));
        }
    }

    fn advance(&self, stage: Stage, units: u64) {
        if let Some(bar) = self.bar(stage) {
            bar.inc(units);
        }
    }

    fn finish(&self, stage: Stage) {
        if let Some(bar) = self.bar(stage) {
            bar.finish();
        }
    }
}

/// The summary: objects, triangles in and per level, bytes, time per stage.
pub fn print_summary(report: &BuildReport) {
    for warning in &report.warnings {
        eprintln!("warning: {warning}");
    }
    let site = report.site.display();
    if report.reused {
        println!("{site}: inputs and options unchanged, reused the existing package");
    } else {
        println!("{site}: built");
    }
    println!("objects      {}", report.objects);
    println!("triangles    {} at full detail", report.source_triangles);
    for (level, triangles) in report.triangles_per_level.iter().enumerate() {
        println!(
            "  level {level}    {triangles} ({})",
            percent(*triangles, report.source_triangles)
        );
    }
    println!(
        "  coarsest   {} ({})",
        report.coarse_triangles,
        percent(report.coarse_triangles, report.source_triangles)
    );
    println!(
        "files        {} GLB bundles + octree + collision and pick indices, {}",
        report.mesh_files,
        megabytes(report.package_bytes)
    );
    println!(
        "first view   {} (lod/coarse.glb + octree.bin; manifest.json {})",
        megabytes(report.coarse_view_bytes),
        megabytes(report.manifest_bytes)
    );
    println!(
        "collision    {} (collision.bin: {} full-detail triangles a walker can reach)",
        megabytes(report.manifest.collision.bytes),
        report.manifest.collision.triangles
    );
    println!(
        "picking      {} (pick.bin: {} triangles of the coarsest levels)",
        megabytes(report.manifest.pick.bytes),
        report.manifest.pick.triangles
    );
    println!(
        "walkable     {} (the first view with both indices: what a phone downloads before it walks)",
        megabytes(
            report.coarse_view_bytes + report.manifest.collision.bytes + report.manifest.pick.bytes
        )
    );
    println!("written      {}", megabytes(report.bytes_written));
    if report.viewer_files > 0 {
        println!("viewer       {} files copied", report.viewer_files);
    } else {
        println!("viewer       not built: placeholder index.html");
    }
    let stages: Vec<String> = report
        .stage_times
        .iter()
        .map(|(stage, time)| format!("{} {:.2} s", stage.name(), time.as_secs_f64()))
        .collect();
    println!(
        "time         {}; total {:.2} s (simplify and index run side by side)",
        stages.join(", "),
        report.total_time.as_secs_f64()
    );
}

fn percent(part: u64, whole: u64) -> String {
    format!("{:.1} %", 100.0 * part as f64 / whole.max(1) as f64)
}

fn megabytes(bytes: u64) -> String {
    format!("{:.2} MB ({bytes} bytes)", bytes as f64 / 1e6)
}
