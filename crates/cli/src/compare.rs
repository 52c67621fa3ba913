use std::path::PathBuf;

use clap::Args;
use meshwalk_simplify::{compare, CompareOptions};

use crate::load_args::LoadArgs;

/// `meshwalk compare A B`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// The reference model (distances are fractions of its bounding-box diagonal).
    pub reference: PathBuf,
    /// The model to measure against it, e.g. a simplified copy.
    pub other: PathBuf,
    /// Points sampled on each surface by area, besides every vertex.
    #[arg(long, default_value_t = CompareOptions::default().area_samples)]
    pub samples: usize,
    /// Seed of the sampling: the same seed gives the same figures.
    #[arg(long, default_value_t = CompareOptions::default().seed)]
    pub seed: u64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

pub fn run(args: &CompareArgs) -> anyhow::Result<()> {
    let reference = args.load.load(&args.reference)?.scene;
    let other = args.load.load(&args.other)?.scene;
    let a = reference.merged_surface();
    let options = CompareOptions {
        area_samples: args.samples,
        seed: args.seed,
    };
    let result = compare(&a, &other.merged_surface(), &options);
    let diagonal = a.aabb().diagonal();
    if args.json {
        let report = serde_json::json!({
            "hausdorff": result.hausdorff,
            "mean": result.mean,
            "reference_to_other": result.a_to_b.max,
            "other_to_reference": result.b_to_a.max,
            "diagonal": diagonal,
            "samples": result.a_to_b.samples + result.b_to_a.samples,
        });
        println!("{report}");
    } else {
        println!(
            "Hausdorff {:.4} % of the diagonal ({:.6} units), mean {:.4} %",
            100.0 * result.hausdorff,
            result.hausdorff * diagonal,
            100.0 * result.mean
        );
        println!(
            "  reference → other {:.4} %, other → reference {:.4} %, {} samples, diagonal {diagonal:.6}",
            100.0 * result.a_to_b.max,
            100.0 * result.b_to_a.max,
            result.a_to_b.samples + result.b_to_a.samples
        );
    }
    Ok(())
}
