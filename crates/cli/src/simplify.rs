use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::bail;
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use meshwalk_io::printable;
use meshwalk_mesh::{Object, Scene};
use meshwalk_simplify::{
    error_profile, simplify_with_progress, Placement, Refusals, SimplifyError, SimplifyOptions,
    Stop, Target, DEFAULT_CREASE_ANGLE_DEG, DEFAULT_FEATURE_WEIGHT, DEFAULT_INNER_FEATURE_WEIGHT,
};
use rayon::prelude::*;

use crate::load_args::LoadArgs;

/// `meshwalk simplify IN OUT`.
#[derive(Args, Debug)]
pub struct SimplifyArgs {
    /// The model to simplify (.obj, .3ds, .gltf, .glb, .ply).
    pub input: PathBuf,
    /// Where to write the result (.glb or .obj); with --lods, one file per level,
    /// named OUT-lod1, OUT-lod2, ….
    pub output: PathBuf,
    /// Keep this fraction of the triangles (default 0.5 when no target is given). On a
    /// scene of many objects the fraction is of the whole scene, shared among the objects
    /// by the error each reduction costs, as with `--triangles` (see `--per-object`).
    #[arg(long, group = "target", allow_negative_numbers = true)]
    pub ratio: Option<f32>,
    /// Keep about this many triangles in all, shared among objects by the error each
    /// reduction costs: a simple box keeps its triangles, a dense scan gives up what it
    /// can spare (each object is simplified twice: once to plan, once to its share).
    #[arg(long, group = "target")]
    pub triangles: Option<usize>,
    /// Collapse while the error stays under this fraction of the scene's bounding-box
    /// diagonal (e.g. 0.001). The error is the simplifier's estimate: under bounds of 1 %
    /// and 0.2 %, `meshwalk compare` measures up to 1.52 times the bound on the shared
    /// models (1.64 with `--placement optimal`).
    #[arg(long, group = "target", allow_negative_numbers = true)]
    pub max_error: Option<f32>,
    /// Several levels in one run, each simplified from the previous: fractions of the
    /// original's triangles, decreasing (e.g. 0.5,0.25,0.1). On a scene of many objects
    /// each level's triangles are shared by error, as with `--triangles`.
    #[arg(
        long,
        group = "target",
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_parser = parse_lod_ratio
    )]
    pub lods: Option<Vec<f32>>,
    /// With `--ratio` or `--lods` on a scene: keep the fraction of every object's own
    /// triangles instead of sharing the scene's by error. Each object then loses as much
    /// as any other, however little it can spare: a house of 83 objects at a quarter
    /// comes out at 7.4 % Hausdorff error of its diagonal this way, 0.23 % shared.
    #[arg(long, conflicts_with_all = ["triangles", "max_error"])]
    pub per_object: bool,
    /// The paper's W_a: how much costlier it is to move a vertex of the outline (a
    /// boundary or non-manifold edge) than an ordinary one.
    #[arg(long, default_value_t = DEFAULT_FEATURE_WEIGHT, allow_negative_numbers = true)]
    pub feature_weight: f32,
    /// The same for a vertex on inner feature edges only: creases, material borders, UV
    /// or normal seams. 1 by default: their face and constraint planes hold them already,
    /// and weighing them too left the smooth parts coarser (crates/simplify/BENCHMARKS.md).
    #[arg(long, default_value_t = DEFAULT_INNER_FEATURE_WEIGHT, allow_negative_numbers = true)]
    pub inner_feature_weight: f32,
    /// Where a collapsed edge's vertex goes: onto one of its endpoints (half-edge
    /// collapse: the result keeps a subset of the original vertices, with their UVs and
    /// normals; where the surface lies farthest from the original, each kept vertex is
    /// then chosen again among the original vertices it merged) or to the point of
    /// least quadric error (smaller error, new positions).
    #[arg(long, value_enum, default_value_t = PlacementArg::Endpoint)]
    pub placement: PlacementArg,
    /// Edges whose faces meet at more than this dihedral angle (degrees) are creases.
    #[arg(long, default_value_t = DEFAULT_CREASE_ANGLE_DEG, allow_negative_numbers = true)]
    pub crease_angle: f32,
    /// Texture-aware cost: how much a collapse's texture slide counts against its
    /// geometric error (0: geometry only). With W > 0 a collapse that moves the UVs under
    /// a vertex by d (a fraction of the texture) costs as much as moving the vertex by
    /// √W·d of the bounding-box diagonal. On spot at 25 %, 0.1 cuts the mean texture
    /// slide by a fifth for 5 % more mean geometric error (0.3: a quarter, for 13 %)
    /// (crates/simplify/BENCHMARKS.md), and takes about 1.8 times as long. Models
    /// without UVs ignore it.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub uv_weight: f32,
    /// The strictest orientation test: every face a collapse changes must face the way
    /// the original face nearest to it does, which also catches faces that span a fold
    /// or a thin part (an ear, a leg) and would show their back. 1.4–3.0 times slower on
    /// the shared models (most where they have sharp creases or thin parts), more where
    /// many small parts crowd together (a CAD export of a gun: 12 times, a house: 6), and
    /// on such models it may stop short of low targets rather than break the rule.
    #[arg(long)]
    pub strict_orientation: bool,
    /// Let collapses tear UV and normal seams: where a model's faces share positions but
    /// not UVs or normals everywhere (flat-shaded or per-face UV exports), kept seams
    /// leave nothing to collapse. The surface stays closed; the texture layout and the
    /// shading may not.
    #[arg(long)]
    pub tear_seams: bool,
    /// Replace existing outputs.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

/// The `--placement` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PlacementArg {
    /// Half-edge collapse, the paper's choice.
    Endpoint,
    /// Full collapse to the quadric's minimiser (eq. 5).
    Optimal,
}

pub fn run(args: &SimplifyArgs) -> anyhow::Result<()> {
    // Every output is checked before the work, so that nothing is simplified in vain
    // and no level is written before a later one is refused.
    match &args.lods {
        Some(ratios) => {
            check_lod_ratios(ratios)?;
            // OUT itself is not written, but it names the levels' format and folder.
            meshwalk_io::check_output(&args.output, true)?;
            for level in 1..=ratios.len() {
                meshwalk_io::check_output(&level_path(&args.output, level), args.force)?;
            }
        }
        None => meshwalk_io::check_output(&args.output, args.force)?,
    }
    let loaded = args.load.load(&args.input)?;
    let original = loaded.scene;
    let shared = original.objects.len() > 1;
    let total = original.triangle_count() as f64;
    match &args.lods {
        Some(ratios) => {
            // On a scene every level's budget is shared by error, from one plan.
            let plan = if shared && !args.per_object {
                Some(Plan::new(&original, args)?)
            } else {
                None
            };
            let mut previous = (original.clone(), 1.0);
            let mut carried = 0.0;
            for (level, &ratio) in ratios.iter().enumerate() {
                let budget = match &plan {
                    Some(plan) => {
                        Budget::Shares(plan.shares((f64::from(ratio) * total).round() as usize))
                    }
                    None => Budget::Each(Target::Ratio(ratio / previous.1)),
                };
                let chain = Chain {
                    original: &original,
                    error: carried,
                };
                let (simplified, error) = simplify_scene(&previous.0, &budget, args, Some(chain))?;
                let output = level_path(&args.output, level + 1);
                report(&original, &simplified, &output, args)?;
                previous = (simplified, ratio);
                carried = error;
            }
        }
        None => {
            let target = match (args.ratio, args.triangles, args.max_error) {
                (_, Some(n), _) => Target::Triangles(n),
                (_, _, Some(e)) => Target::MaxError(e),
                (ratio, _, _) => Target::Ratio(ratio.unwrap_or(0.5)),
            };
            // Refused here as the simplifier would refuse them, before a bad ratio
            // becomes a budget (which would be no budget at all) or a bad error bound is
            // rescaled to each object's diagonal (and named by another value).
            base_options(args, target)
                .check()
                .map_err(|e| simplify_error(e, ""))?;
            let budget = match target {
                Target::Triangles(n) if shared => {
                    Budget::Shares(Plan::new(&original, args)?.shares(n))
                }
                Target::Ratio(r) if shared && !args.per_object => {
                    let n = (f64::from(r) * total).round() as usize;
                    Budget::Shares(Plan::new(&original, args)?.shares(n))
                }
                target => Budget::Each(target),
            };
            let (simplified, _) = simplify_scene(&original, &budget, args, None)?;
            report(&original, &simplified, &args.output, args)?;
        }
    }
    Ok(())
}

/// One of `--lods`' fractions. The option takes values that start with a hyphen (so that
/// a negative fraction reaches [`check_lod_ratios`]), and with them the next option when
/// `--lods` was left without its list.
fn parse_lod_ratio(value: &str) -> Result<f32, String> {
    if value.starts_with("--") {
        return Err(format!(
            "--lods needs its fractions before the next option, e.g. --lods 0.5,0.25,0.1 {value}"
        ));
    }
    value
        .parse()
        .map_err(|_| "--lods takes fractions, e.g. 0.5,0.25,0.1".to_string())
}

fn check_lod_ratios(ratios: &[f32]) -> anyhow::Result<()> {
    const NEEDS: &str = "--lods needs decreasing fractions between 0 and 1, e.g. 0.5,0.25,0.1";
    if let Some(r) = ratios.iter().find(|&&r| !(r > 0.0 && r < 1.0)) {
        bail!("{NEEDS} ({r} is not between 0 and 1)");
    }
    if let Some(w) = ratios.windows(2).find(|w| w[1] >= w[0]) {
        bail!("{NEEDS} ({} does not come below {})", w[1], w[0]);
    }
    if ratios.is_empty() {
        bail!("{NEEDS}");
    }
    Ok(())
}

/// `campus.glb` level 2 → `campus-lod2.glb`.
fn level_path(output: &Path, level: usize) -> PathBuf {
    let stem = output
        .file_stem()
        .map_or("lod".into(), |s| s.to_string_lossy().into_owned());
    let extension = output
        .extension()
        .map_or("glb".into(), |e| e.to_string_lossy().into_owned());
    output.with_file_name(format!("{stem}-lod{level}.{extension}"))
}

/// What each object of a scene is simplified to.
enum Budget {
    /// The same target for every object; an error bound relative to the scene becomes
    /// one relative to each object's own diagonal.
    Each(Target),
    /// Each object's share of a triangle budget, in object order (see [`Plan`]).
    Shares(Vec<Share>),
}

/// An object's part of a scene's triangle budget.
#[derive(Clone, Copy, Debug)]
struct Share {
    triangles: usize,
    /// Where the budget is below what the objects can reach, each gets as few triangles
    /// as it can go to: what held it back there.
    held_back: Option<Refusals>,
}

/// The simplifier's options from the command line, with `target`.
fn base_options(args: &SimplifyArgs, target: Target) -> SimplifyOptions {
    SimplifyOptions {
        target,
        feature_weight: args.feature_weight,
        inner_feature_weight: args.inner_feature_weight,
        crease_angle_deg: args.crease_angle,
        placement: match args.placement {
            PlacementArg::Endpoint => Placement::Endpoint,
            PlacementArg::Optimal => Placement::Optimal,
        },
        keep_seams: !args.tear_seams,
        uv_weight: args.uv_weight,
        strict_orientation: args.strict_orientation,
    }
}

/// A level of `--lods` and the levels before it.
#[derive(Clone, Copy)]
struct Chain<'a> {
    /// The model the first level was simplified from.
    original: &'a Scene,
    /// The error of the level simplified now from, as a fraction of `original`'s
    /// diagonal: the steps' errors summed.
    error: f32,
}

/// Simplifies every object to its part of `budget`, the objects side by side (each
/// result depends on its object alone, so the output does not depend on the order they
/// finish in), and says the error: of this step, or in a `chain` of levels, the steps'
/// errors summed, each of the original's diagonal (a bound, as `lod_chain`'s: a level
/// is not compared with the original). Returns the result and that error.
fn simplify_scene(
    scene: &Scene,
    budget: &Budget,
    args: &SimplifyArgs,
    chain: Option<Chain<'_>>,
) -> anyhow::Result<(Scene, f32)> {
    let started = Instant::now();
    let mut worst_error = 0.0f32;
    let mut short_of_target = Vec::new();
    // What held those objects back, summed.
    let mut refused = Refusals::default();
    let scene_diagonal = scene.aabb().diagonal();
    let bar = progress_bar(scene.triangle_count(), "simplify");
    let simplified: Vec<_> = (scene.objects.par_iter().enumerate())
        .map(|(i, object)| {
            let options = base_options(args, object_target(budget, i, object, scene_diagonal));
            bar.set_message(object.name.clone());
            let triangles = object.mesh.triangle_count() as u64;
            // Within an object the simplifier reports its passes, so one huge scan moves
            // the bar too; the objects running beside it add their own parts.
            let mut shown = 0;
            let mut progress = |fraction: f32| {
                let done = ((f64::from(fraction) * triangles as f64) as u64).min(triangles);
                bar.inc(done.saturating_sub(shown));
                shown = shown.max(done);
            };
            let result = simplify_with_progress(&object.mesh, &options, &mut progress);
            bar.inc(triangles - shown);
            result.map_err(|e| simplify_error(e, &object.name))
        })
        .collect();
    let mut result = scene.clone();
    for (i, (object, simplified)) in result.objects.iter_mut().zip(simplified).enumerate() {
        let simplified = simplified?;
        if scene_diagonal > 0.0 {
            let object_diagonal = object.mesh.aabb().diagonal();
            worst_error = worst_error.max(simplified.error * object_diagonal / scene_diagonal);
        }
        // Under an error bound the target counts as met, but a run that the rules kept
        // from collapsing anything under it (a model of seams everywhere) has not met it.
        let refused_all = simplified.stop == Stop::ErrorBound
            && simplified.triangles == object.mesh.triangle_count()
            && simplified.refused != Refusals::default();
        let held_back = match budget {
            _ if !simplified.target_reached || refused_all => Some(simplified.refused),
            Budget::Shares(shares) => shares[i].held_back,
            Budget::Each(_) => None,
        };
        if let Some(r) = held_back {
            short_of_target.push(object.name.clone());
            refused.topology += r.topology;
            refused.seams += r.seams;
            refused.faces += r.faces;
        }
        object.mesh = simplified.mesh;
    }
    bar.finish_and_clear();
    let (error, summed) = match chain {
        Some(chain) => {
            let original_diagonal = chain.original.aabb().diagonal();
            let step = if original_diagonal > 0.0 {
                worst_error * scene_diagonal / original_diagonal
            } else {
                worst_error
            };
            (chain.error + step, " (the levels' steps summed)")
        }
        None => (worst_error, ""),
    };
    eprintln!(
        "simplified in {:.1} ms; error {error:.5} of the bounding-box diagonal{summed}",
        started.elapsed().as_secs_f64() * 1e3,
    );
    if let Some(first) = short_of_target.first() {
        let objects = match short_of_target.len() {
            1 => format!("`{}`", printable(first)),
            n => format!("{n} objects (e.g. `{}`)", printable(first)),
        };
        eprintln!(
            "note: {objects} stopped short of the target: {}",
            why_short(&refused, args.tear_seams)
        );
    }
    Ok((result, error))
}

/// Object i's target within `budget`; a maximum error is of the scene's diagonal
/// (`scene_diagonal`), so it is rescaled to the object's own.
fn object_target(budget: &Budget, i: usize, object: &Object, scene_diagonal: f32) -> Target {
    match *budget {
        Budget::Shares(ref shares) => Target::Triangles(shares[i].triangles),
        Budget::Each(Target::MaxError(e)) => {
            let diagonal = object.mesh.aabb().diagonal();
            Target::MaxError(if diagonal > 0.0 {
                e * scene_diagonal / diagonal
            } else {
                e
            })
        }
        Budget::Each(target) => target,
    }
}

/// What refused the collapses left to objects that stopped short, in words, with a hint
/// where an option would let them go on.
fn why_short(refused: &Refusals, tearing: bool) -> String {
    let reasons: Vec<String> = [
        (
            refused.topology,
            "would have pinched the surface or merged sheets at borders and non-manifold edges",
        ),
        (refused.seams, "would have torn a UV or normal seam"),
        (refused.faces, "would have flipped or folded a face"),
    ]
    .iter()
    .filter(|(count, _)| *count > 0)
    .map(|(count, what)| format!("{count} {what}"))
    .collect();
    let hint = if refused.seams > 0 && !tearing {
        " (--tear-seams lets the seams go)"
    } else {
        ""
    };
    if reasons.is_empty() {
        "nothing was left to collapse".into()
    } else {
        format!("of the collapses left, {}{hint}", reasons.join(", "))
    }
}

/// How to share a budget of triangles among a scene's objects by the error each reduction
/// costs, rather than by their size: every object is simplified once as far as it goes
/// ([`error_profile`]), and each is then given the triangles it has where its error, as
/// a fraction of the scene's diagonal, reaches the one threshold at which the scene fits
/// the budget. A box that cannot lose a triangle without losing its shape keeps them,
/// and a dense scan gives up what it can spare. (fzk_haus, a house of 83 objects, at a
/// quarter of its triangles: Hausdorff 0.23 % of its diagonal shared by error, 7.4 %
/// shared by size, which pressed its 12-triangle floor slab and roofs into tetrahedra;
/// 0.98 % when the profiles were taken in `simplify`'s own passes, which said far more
/// error than a run to each count reaches.) Deterministic: ties go in object order.
struct Plan {
    /// Each object's triangles before any collapse.
    counts: Vec<usize>,
    /// What held each object back at the end of its profile, as far as it goes.
    held_back: Vec<Refusals>,
    /// Every collapse of every object, as (error in scene terms, object, triangles after),
    /// in the order the budget gives them up.
    steps: Vec<(f32, usize, usize)>,
}

impl Plan {
    fn new(scene: &Scene, args: &SimplifyArgs) -> anyhow::Result<Plan> {
        let counts: Vec<usize> = scene
            .objects
            .iter()
            .map(|o| o.mesh.triangle_count())
            .collect();
        let bar = progress_bar(scene.triangle_count(), "plan");
        let scene_diagonal = scene.aabb().diagonal();
        let as_far_as_it_goes = base_options(args, Target::Triangles(0));
        let profiles: Vec<_> = (scene.objects.par_iter())
            .map(|object| {
                bar.set_message(object.name.clone());
                let profile = error_profile(&object.mesh, &as_far_as_it_goes)
                    .map_err(|e| simplify_error(e, &object.name));
                bar.inc(object.mesh.triangle_count() as u64);
                profile
            })
            .collect();
        let (mut steps, mut held_back) = (Vec::new(), Vec::new());
        for (i, (object, profile)) in scene.objects.iter().zip(profiles).enumerate() {
            let scale = if scene_diagonal > 0.0 {
                object.mesh.aabb().diagonal() / scene_diagonal
            } else {
                1.0
            };
            let profile = profile?;
            for (triangles, error) in profile.steps {
                steps.push((error * scale, i, triangles));
            }
            held_back.push(profile.refused);
        }
        bar.finish_and_clear();
        // An object's errors never decrease along its collapses, so this keeps its order.
        steps.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(b.2.cmp(&a.2)));
        Ok(Plan {
            counts,
            held_back,
            steps,
        })
    }

    /// Each object's share of `total` triangles. A smaller total never gives an object
    /// more, so the levels of a LOD chain can each be simplified from the one before.
    /// Below what the objects can reach, every object goes as far as it can, and its
    /// share says what held it back.
    fn shares(&self, total: usize) -> Vec<Share> {
        let mut shares = self.counts.clone();
        let mut sum: usize = shares.iter().sum();
        for &(_, i, triangles) in &self.steps {
            if sum <= total {
                break;
            }
            sum -= shares[i] - triangles;
            shares[i] = triangles;
        }
        let short = sum > total;
        (shares.into_iter().zip(&self.held_back))
            .map(|(triangles, &refused)| Share {
                triangles,
                held_back: short.then_some(refused),
            })
            .collect()
    }
}

/// What went wrong simplifying `object`: a bad option is the command line's fault, named
/// by its flag, anything else the object's.
fn simplify_error(error: SimplifyError, object: &str) -> anyhow::Error {
    match error {
        SimplifyError::InvalidOption {
            name,
            value,
            expected,
        } => anyhow::anyhow!("{} is {value}, expected {expected}", flag(name)),
        e => anyhow::anyhow!("object `{object}`: {e}"),
    }
}

/// The command-line flag behind a [`SimplifyError::InvalidOption`]'s name.
fn flag(option: &str) -> String {
    match option {
        "LOD ratio" => "--lods".into(),
        name => format!("--{}", name.to_lowercase().replace(' ', "-")),
    }
}

/// A bar over the input's triangles for the step `name`, drawn only on a terminal (so
/// logs and tests see just the summary).
fn progress_bar(triangles: usize, name: &str) -> ProgressBar {
    let target = if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(Some(triangles as u64), target);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{name:<8} [{{bar:30}}] {{percent:>3}}% {{elapsed}} {{msg}}"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.enable_steady_tick(Duration::from_millis(200));
    bar
}

fn report(
    original: &Scene,
    simplified: &Scene,
    output: &Path,
    args: &SimplifyArgs,
) -> anyhow::Result<()> {
    let before = original.triangle_count();
    let after = simplified.triangle_count();
    // A file of no triangles is no model: every reader, ours included, refuses it.
    if after == 0 {
        bail!(
            "{}: nothing is left to write: every triangle ({before}) is degenerate (corners at \
             one point)",
            args.input.display()
        );
    }
    meshwalk_io::save(simplified, output, args.force)?;
    eprintln!(
        "wrote {}: {before} → {after} triangles ({:.1} %)",
        output.display(),
        100.0 * after as f64 / before.max(1) as f64
    );
    Ok(())
}
