use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Duration;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use meshwalk_mesh::{IndexedMesh, Scene};
use meshwalk_simplify::{compare, CompareOptions, OneSided};

use crate::load_args::LoadArgs;

/// Most area samples `--samples` takes: about 0.5 GB of points for both surfaces.
const MAX_SAMPLES: u64 = 10_000_000;

/// `meshwalk compare A B`.
#[derive(Args, Debug)]
#[command(
    after_help = "When both models have texture coordinates, it also prints how far \
the texture slides: at each sample, the distance between its UV and the other model's UV at \
the closest point, in UV units (fractions of the texture), mean and max each way."
)]
pub struct CompareArgs {
    /// The reference model (distances are fractions of its bounding-box diagonal).
    pub reference: PathBuf,
    /// The model to measure against it, e.g. a simplified copy.
    pub other: PathBuf,
    /// Points sampled on each surface by area, besides every vertex (at most ten
    /// million: each takes memory, and the figures settle long before).
    #[arg(
        long,
        default_value_t = CompareOptions::default().area_samples,
        value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(0..=MAX_SAMPLES),
    )]
    pub samples: usize,
    /// Seed of the sampling: the same seed gives the same figures.
    #[arg(long, default_value_t = CompareOptions::default().seed)]
    pub seed: u64,
    /// Print JSON instead of text (`uv` holds the texture deviations, null without UVs).
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

/// The scene's surface, with texture coordinates when every object has them (the
/// merged surface has none of its own).
fn surface(scene: &Scene) -> IndexedMesh {
    let mut surface = scene.merged_surface();
    surface.uvs = scene
        .objects
        .iter()
        .map(|o| o.mesh.uvs.as_deref())
        .collect::<Option<Vec<_>>>()
        .map(|uvs| uvs.concat());
    surface
}

pub fn run(args: &CompareArgs) -> anyhow::Result<()> {
    let reference = args.load.load(&args.reference)?.scene;
    let other = args.load.load(&args.other)?.scene;
    let a = surface(&reference);
    let options = CompareOptions {
        area_samples: args.samples,
        seed: args.seed,
    };
    let spinner = measuring(2 * args.samples);
    let result = compare(&a, &surface(&other), &options);
    spinner.finish_and_clear();
    let diagonal = result.diagonal;
    let uv = result.uv_a_to_b.zip(result.uv_b_to_a);
    if args.json {
        let side = |s: OneSided| serde_json::json!({ "mean": s.mean, "max": s.max });
        let report = serde_json::json!({
            "hausdorff": result.hausdorff,
            "mean": result.mean,
            "reference_to_other": result.a_to_b.max,
            "other_to_reference": result.b_to_a.max,
            "diagonal": diagonal,
            "samples": result.a_to_b.samples + result.b_to_a.samples,
            "uv": uv.map(|(ab, ba)| serde_json::json!({
                "reference_to_other": side(ab),
                "other_to_reference": side(ba),
            })),
        });
        println!("{report}");
    } else {
        println!(
            "Hausdorff {:.4} % of the diagonal ({} units), mean {:.4} %",
            100.0 * result.hausdorff,
            length(result.in_units(result.hausdorff)),
            100.0 * result.mean
        );
        println!(
            "  reference → other {:.4} %, other → reference {:.4} %, {} samples, diagonal {}",
            100.0 * result.a_to_b.max,
            100.0 * result.b_to_a.max,
            result.a_to_b.samples + result.b_to_a.samples,
            length(diagonal)
        );
        if let Some((ab, ba)) = uv {
            println!(
                "  texture slides (UV units): reference → other mean {:.6} max {:.6}, other → reference mean {:.6} max {:.6}",
                ab.mean, ab.max, ba.mean, ba.max
            );
        }
    }
    Ok(())
}

/// A length in the model's units: six decimals for the sizes models come in, scientific
/// notation far outside them (a city in millimetres, or a model at 10³⁰).
fn length(x: f64) -> String {
    if x == 0.0 || (1e-3..1e7).contains(&x.abs()) {
        format!("{x:.6}")
    } else {
        format!("{x:.6e}")
    }
}

/// A spinner with the time so far while the samples are measured (10 million take half
/// a minute, which was silence), on a terminal only.
fn measuring(samples: usize) -> ProgressBar {
    let target = if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let spinner = ProgressBar::with_draw_target(None, target);
    spinner.set_style(
        ProgressStyle::with_template("{spinner} measuring {msg} {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    spinner.set_message(format!("{samples} samples and the vertices of both"));
    spinner.enable_steady_tick(Duration::from_millis(200));
    spinner
}
