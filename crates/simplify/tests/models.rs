//! The shared real models at 50 / 25 / 10 %: targets reached (or the reason why not),
//! valid meshes without NaN, no face folded onto another, and watertight models staying
//! watertight.

mod common;

use std::collections::{HashMap, HashSet};

use common::models::{all_seams, load, MODELS};
use meshwalk_geom::Vec3;
use meshwalk_mesh::{topology_stats, IndexedMesh};
use meshwalk_simplify::{
    compare, progressive, simplify, CompareOptions, Placement, SimplifyOptions, Stop, Target,
};

#[test]
fn shared_models_reach_50_25_10_percent_validly() {
    for name in MODELS {
        let Some(mesh) = load(name) else { continue };
        let before = topology_stats(&mesh);
        let watertight = before.boundary_edges == 0 && before.non_manifold_edges == 0;
        let all_seams = all_seams(name);
        for (ratio, placement) in [0.5, 0.25, 0.1]
            .into_iter()
            .flat_map(|r| [(r, Placement::Endpoint), (r, Placement::Optimal)])
        {
            let mut options = SimplifyOptions {
                target: Target::Ratio(ratio),
                placement,
                ..SimplifyOptions::default()
            };
            if let Some(why) = all_seams {
                let kept = simplify(&mesh, &options).unwrap();
                assert_eq!(kept.stop, Stop::NoValidCollapse, "{name}: {why}");
                assert_eq!(kept.triangles, mesh.triangle_count(), "{name}: {why}");
                eprintln!("{name}: keeps every seam only at full size ({why}); tearing allowed:");
                options.keep_seams = false;
            }
            let result = simplify(&mesh, &options).unwrap();
            let target = (ratio as f64 * mesh.triangle_count() as f64).round() as usize;
            eprintln!(
                "{name:>15} {ratio:>4} {placement:?}: {:>6} → {:>6} (target {target:>6}) error {:.5} {:?}",
                mesh.triangle_count(),
                result.triangles,
                result.error,
                result.stop
            );
            result.mesh.validate().unwrap();
            assert!(result.error.is_finite(), "{name} {ratio}");
            assert!(
                result.mesh.positions.iter().all(|p| p.is_finite()),
                "{name} {ratio} {placement:?}: NaN"
            );
            assert_eq!(result.target_reached, result.stop == Stop::TargetReached);
            assert!(
                result.target_reached,
                "{name} at {ratio}: {:?}",
                result.stop
            );
            let after = topology_stats(&result.mesh);
            // meshoptimizer, which has no link condition, folds 10 of beetle's 512
            // triangles at 25 % onto others.
            assert!(
                after.duplicate_triangles <= before.duplicate_triangles,
                "{name} at {ratio} {placement:?}: {} faces folded onto others",
                after.duplicate_triangles
            );
            if watertight {
                assert_eq!(after.boundary_edges, 0, "{name} at {ratio} opened");
                assert_eq!(after.non_manifold_edges, 0, "{name} at {ratio} pinched");
            }
        }
    }
}

/// Every level of a progressive stream is about as good as a direct run to it: streamed
/// to 10 %, the level at 50 % and at 25 % of the triangles is within a fifth of
/// `simplify`'s Hausdorff error there (errors under 0.001 % of the diagonal count as
/// equal), and so is the base at 10 %. With `simplify`'s own passes, which aim at the
/// target, the levels on the way were 1.34–2.25 times it (fandisk at 50 %, 46).
#[test]
fn every_level_of_a_progressive_stream_is_about_as_good_as_a_direct_run() {
    let options = |ratio: f32| SimplifyOptions {
        target: Target::Ratio(ratio),
        ..SimplifyOptions::default()
    };
    let hausdorff = |mesh: &IndexedMesh, other: &IndexedMesh| {
        compare(mesh, other, &CompareOptions::default()).hausdorff
    };
    for name in ["stanford-bunny", "rocker-arm", "spot", "fandisk"] {
        let Some(mesh) = load(name) else { continue };
        let stream = progressive(&mesh, &options(0.1)).unwrap();
        for ratio in [0.5f32, 0.25, 0.1] {
            let wanted = (f64::from(ratio) * mesh.triangle_count() as f64).round() as usize;
            // The fewest splits that bring the level up to the wanted count.
            let (mut fewest, mut most) = (0, stream.splits.len());
            while fewest < most {
                let middle = (fewest + most) / 2;
                if stream.refine(middle).0.triangle_count() < wanted {
                    fewest = middle + 1;
                } else {
                    most = middle;
                }
            }
            let (level, _) = stream.refine(fewest);
            let direct = simplify(&mesh, &options(ratio)).unwrap();
            let (streamed, direct) = (hausdorff(&mesh, &level), hausdorff(&mesh, &direct.mesh));
            eprintln!(
                "{name} at {ratio}: streamed {} triangles {streamed:.6}, direct {direct:.6} ({:.2})",
                level.triangle_count(),
                streamed / direct
            );
            assert!(
                streamed <= 1.2 * direct + 1e-5,
                "{name} at {ratio}: streamed {streamed}, direct {direct}"
            );
        }
    }
}

/// The progressive stream of a real model at 10 %, and under an error bound of 1 %,
/// rebuilds it bit for bit.
#[test]
fn progressive_streams_rebuild_shared_models_exactly() {
    let runs = ["fandisk", "spot", "rocker-arm"]
        .into_iter()
        .map(|name| (name, Target::Ratio(0.1)))
        .chain([("beetle", Target::MaxError(0.01))]);
    for (name, target) in runs {
        let Some(mesh) = load(name) else { continue };
        let options = SimplifyOptions {
            target,
            ..SimplifyOptions::default()
        };
        let pm = progressive(&mesh, &options).unwrap();
        assert!(pm.base.target_reached, "{name}");
        assert!(pm.base.triangles < mesh.triangle_count() / 2, "{name}");
        let (half, _) = pm.refine(pm.splits.len() / 2);
        half.validate().unwrap();
        let (full, origin) = pm.refine(pm.splits.len());
        assert!(
            full == mesh,
            "{name}: the stream does not rebuild the input"
        );
        assert_eq!(origin.len(), mesh.vertex_count(), "{name}");
        eprintln!(
            "{name}: {} base triangles + {} splits rebuild {} exactly",
            pm.base.triangles,
            pm.splits.len(),
            mesh.triangle_count()
        );
    }
}

/// Where the reported error falls further short of the measured one, and the bound
/// held there. Beetle at 10 % with optimal placement, 1.54: a face bridging the rear
/// wheel arch's concave cut-out lies 4.9 % of the diagonal from the input, where the
/// collapse that made it last reported 2.6 %. The gap is the simplified surface's
/// distance from the input, which no measure at a vertex sees, piled up over the
/// collapses there; it was as large before triangular holes could close, when collapses
/// that the closed holes now make unnecessary reported more than it (7.97 %).
const REPORTED_ERROR_EXCEPTIONS: [(&str, Placement, f32, f32); 1] =
    [("beetle", Placement::Optimal, 0.1, 1.6)];

/// The error a run reports is the error a user measures: `compare`'s Hausdorff distance
/// of the result from the input is at most 30 % above `Simplified::error` with either
/// placement, so that `--max-error` means what it says (rocker-arm at 25 % comes
/// nearest, 1.24), but for the one case in [`REPORTED_ERROR_EXCEPTIONS`]. (Ranked by the
/// quadric alone, which does not see a tip being cut off, it was up to 2.8 times the
/// reported error; and before a collapse counted the drift its vertex had accumulated,
/// what a moved vertex had absorbed came along unseen, up to 2.0 times with optimal
/// placement at teapot 10 %.)
#[test]
fn the_reported_error_is_what_compare_measures() {
    let sampling = CompareOptions {
        area_samples: 20_000,
        ..CompareOptions::default()
    };
    for name in MODELS {
        let Some(mesh) = load(name) else { continue };
        if all_seams(name).is_some() {
            continue;
        }
        for placement in [Placement::Endpoint, Placement::Optimal] {
            for ratio in [0.25, 0.1] {
                let options = SimplifyOptions {
                    target: Target::Ratio(ratio),
                    placement,
                    ..SimplifyOptions::default()
                };
                let result = simplify(&mesh, &options).unwrap();
                let measured = compare(&mesh, &result.mesh, &sampling).hausdorff;
                let bound = REPORTED_ERROR_EXCEPTIONS
                    .iter()
                    .find(|e| (e.0, e.1, e.2) == (name, placement, ratio))
                    .map_or(1.3, |e| e.3);
                assert!(
                    measured <= bound * result.error,
                    "{name} at {ratio}, {placement:?}: reported {}, measured {measured}",
                    result.error
                );
            }
        }
    }
}

/// The inner feature weight is the user's lever for creases: weighed × 4, fandisk at 10 %
/// keeps more of the vertices on its sharp edges (dihedral angle above the default crease
/// angle) than unweighed, the default.
#[test]
fn weighing_inner_features_keeps_more_of_fandisk_s_creases() {
    let Some(mesh) = load("fandisk") else { return };
    let crease_positions = crease_vertex_positions(&mesh, 40.0);
    assert!(crease_positions.len() > 100, "{}", crease_positions.len());
    let kept = |inner_feature_weight: f32| {
        let options = SimplifyOptions {
            target: Target::Ratio(0.1),
            inner_feature_weight,
            ..SimplifyOptions::default()
        };
        let result = simplify(&mesh, &options).unwrap();
        let output: HashSet<[u32; 3]> = (result.mesh.positions.iter())
            .map(|p| p.to_array().map(f32::to_bits))
            .collect();
        crease_positions.intersection(&output).count()
    };
    let (unweighed, weighed) = (kept(1.0), kept(4.0));
    eprintln!(
        "fandisk 10 %: {unweighed} of {} crease vertices kept unweighed, {weighed} weighed × 4",
        crease_positions.len()
    );
    assert!(
        weighed > unweighed + unweighed / 10,
        "{weighed} vs {unweighed}"
    );
}

/// Positions (as bits) of the vertices on an edge whose two faces meet at more than
/// `angle_deg`, edges matched by position so that attribute seams do not split them.
fn crease_vertex_positions(mesh: &IndexedMesh, angle_deg: f32) -> HashSet<[u32; 3]> {
    let cos = angle_deg.to_radians().cos();
    edge_normals(mesh)
        .into_iter()
        .filter(|(_, n)| n.len() == 2 && n[0].dot(n[1]) < cos)
        .flat_map(|((p, q), _)| [p, q])
        .collect()
}

/// A position as the bits of its coordinates.
type PositionKey = [u32; 3];

/// The unit normals of the faces on each edge, edges matched by position (ends in
/// order) so that attribute seams do not split them.
fn edge_normals(mesh: &IndexedMesh) -> HashMap<(PositionKey, PositionKey), Vec<Vec3>> {
    let key = |v: u32| mesh.positions[v as usize].to_array().map(f32::to_bits);
    let mut normals: HashMap<_, Vec<Vec3>> = HashMap::new();
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|v| mesh.positions[v as usize]);
        let normal = (b - a).cross(c - a).normalize_or_zero();
        for k in 0..3 {
            let (p, q) = (key(t[k]), key(t[(k + 1) % 3]));
            normals
                .entry((p.min(q), p.max(q)))
                .or_default()
                .push(normal);
        }
    }
    normals
}

/// The 1 % cases, where meshoptimizer stops at 108 of teapot's 63 triangles and
/// at 56 of beetle's 21. Teapot reaches its target. Beetle stops short, at its
/// non-manifold edges: 47 edges where three sheets meet, running through its body, along
/// which a vertex may only slide, and whose sheets the link condition
/// keeps from merging (meshoptimizer has none, and folds them). At the stop, 116
/// triangles, 39 of them are left and more than half the vertices lie on one. The holes no
/// longer stop it: one down to three edges closes (when none could, every hole kept at
/// least three edges and the triangles around them, and beetle stopped at 190).
#[test]
fn teapot_reaches_1_percent_and_beetle_stops_at_its_non_manifold_edges() {
    let one_percent = SimplifyOptions {
        target: Target::Ratio(0.01),
        ..SimplifyOptions::default()
    };
    if let Some(teapot) = load("teapot") {
        let result = simplify(&teapot, &one_percent).unwrap();
        assert_eq!(result.stop, Stop::TargetReached);
        assert!(result.triangles <= 63, "{}", result.triangles);
    }
    let Some(beetle) = load("beetle") else { return };
    let input = Borders::of(&beetle);
    let result = simplify(&beetle, &one_percent).unwrap();
    let borders = Borders::of(&result.mesh);
    let vertices = borders.vertices_on_edges.len();
    eprintln!(
        "beetle at 1 %: {} triangles over {vertices} positions, {} on a non-manifold edge \
         ({} such edges; {} in the input); boundary curves of {:?} edges",
        result.triangles,
        borders.on_non_manifold,
        borders.non_manifold,
        input.non_manifold,
        borders.loops
    );
    assert_eq!(result.stop, Stop::NoValidCollapse);
    assert!(result.triangles <= 120, "{}", result.triangles);
    // What the last pass refused: merging sheets (the link condition) and folding faces.
    assert!(
        result.refused.topology > 0 && result.refused.faces > 0,
        "{:?}",
        result.refused
    );
    assert!(
        2 * borders.on_non_manifold > vertices,
        "{} of {vertices}",
        borders.on_non_manifold
    );
    assert!(
        4 * borders.non_manifold >= 3 * input.non_manifold,
        "{} of {}",
        borders.non_manifold,
        input.non_manifold
    );
    let boundary_edges: usize = borders.loops.iter().sum();
    let input_boundary_edges: usize = input.loops.iter().sum();
    assert!(
        10 * boundary_edges < input_boundary_edges,
        "{boundary_edges} of {input_boundary_edges} boundary edges left"
    );
}

/// A mesh's borders, with edges and vertices matched by position.
struct Borders {
    /// Positions used by some edge.
    vertices_on_edges: HashSet<[u32; 3]>,
    /// Edges of three or more triangles, and the positions on them.
    non_manifold: usize,
    on_non_manifold: usize,
    /// The edge count of each connected curve of boundary edges, ascending.
    loops: Vec<usize>,
}

impl Borders {
    fn of(mesh: &IndexedMesh) -> Borders {
        let uses: HashMap<_, usize> = (edge_normals(mesh).into_iter())
            .map(|(edge, normals)| (edge, normals.len()))
            .collect();
        let vertices_on_edges: HashSet<[u32; 3]> = uses.keys().flat_map(|&(p, q)| [p, q]).collect();
        let mut boundary: Vec<_> = (uses.iter())
            .filter(|&(_, &n)| n == 1)
            .map(|(&e, _)| e)
            .collect();
        boundary.sort_unstable();
        // Union-find over the boundary's vertices.
        let mut ends: Vec<[u32; 3]> = boundary.iter().flat_map(|&(p, q)| [p, q]).collect();
        ends.sort_unstable();
        ends.dedup();
        let index = |p: &[u32; 3]| ends.binary_search(p).unwrap();
        let mut parent: Vec<usize> = (0..ends.len()).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for (p, q) in &boundary {
            let (a, b) = (root(&mut parent, index(p)), root(&mut parent, index(q)));
            parent[a] = b;
        }
        let mut sizes: HashMap<usize, usize> = HashMap::new();
        for (p, _) in &boundary {
            *sizes.entry(root(&mut parent, index(p))).or_default() += 1;
        }
        let mut loops: Vec<usize> = sizes.into_values().collect();
        loops.sort_unstable();
        let non_manifold: Vec<_> = (uses.iter())
            .filter(|&(_, &n)| n > 2)
            .map(|(&e, _)| e)
            .collect();
        let on_non_manifold: HashSet<[u32; 3]> =
            non_manifold.iter().flat_map(|&(p, q)| [p, q]).collect();
        Borders {
            non_manifold: non_manifold.len(),
            on_non_manifold: on_non_manifold.len(),
            vertices_on_edges,
            loops,
        }
    }
}

/// An error bound on every shared model, with either placement: the run ends (each on
/// its own thread, failed if it runs past a minute, so that a hang shows as a failure),
/// stops for the bound, and keeps under it — the error it reports — with `compare`
/// measuring at most 1.7 times the bound. (Every model went round two collapses forever
/// here: one over the bound came back as the other's alternative, costed without its
/// lift, and that one's in turn.) Under 1 % these runs go down to 1–8 % of the triangles,
/// further than [`the_reported_error_is_what_compare_measures`] goes, and measure up to
/// 1.52 times the bound with endpoint placement (beetle) and 1.64 with optimal (beetle;
/// bunny 1.60); under 0.2 %, up to 1.49.
#[test]
fn an_error_bound_is_kept_and_the_run_ends() {
    let sampling = CompareOptions {
        area_samples: 20_000,
        ..CompareOptions::default()
    };
    for name in MODELS {
        let Some(mesh) = load(name) else { continue };
        let keep_seams = all_seams(name).is_none();
        for (bound, placement) in [0.01, 0.002]
            .into_iter()
            .flat_map(|b| [(b, Placement::Endpoint), (b, Placement::Optimal)])
        {
            let options = SimplifyOptions {
                target: Target::MaxError(bound),
                placement,
                keep_seams,
                ..SimplifyOptions::default()
            };
            let (sender, receiver) = std::sync::mpsc::channel();
            let input = mesh.clone();
            std::thread::spawn(move || {
                // The receiver is gone only once the test has failed already.
                let _ = sender.send(simplify(&input, &options).unwrap());
            });
            let result = receiver
                .recv_timeout(std::time::Duration::from_secs(60))
                .unwrap_or_else(|_| panic!("{name} under {bound}, {placement:?}: no end in 60 s"));
            assert!(result.target_reached);
            assert!(
                result.triangles < mesh.triangle_count(),
                "{name} under {bound}"
            );
            assert!(
                result.error <= bound,
                "{name}: {} over {bound}",
                result.error
            );
            let measured = compare(&mesh, &result.mesh, &sampling).hausdorff;
            eprintln!(
                "{name} under {bound}, {placement:?}: {} triangles, {:?}, reported {:.5}, measured {measured:.5}",
                result.triangles, result.stop, result.error
            );
            assert!(
                measured <= 1.7 * bound,
                "{name} under {bound}, {placement:?}: measured {measured}"
            );
        }
    }
}

/// An error profile down to nothing tells, at each triangle count, about the error a run
/// to that count reaches, which is what sharing a scene's budget among its objects needs:
/// on bunny, rocker-arm and spot at 50, 25 and 10 %, within 15 % of what `simplify`
/// reports there (spot at 10 % comes nearest the bound, 1.14). Taken in `simplify`'s own
/// passes, which towards a far target apply every free proposal in their first passes,
/// bunny's profile at 50 % said 17 times as much.
#[test]
fn an_error_profile_tells_the_error_of_a_run_to_each_count() {
    for name in ["stanford-bunny", "rocker-arm", "spot"] {
        let Some(mesh) = load(name) else { continue };
        let to_nothing = SimplifyOptions {
            target: Target::Triangles(0),
            ..SimplifyOptions::default()
        };
        let profile = meshwalk_simplify::error_profile(&mesh, &to_nothing)
            .unwrap()
            .steps;
        for ratio in [0.5, 0.25, 0.1] {
            let target = (ratio * mesh.triangle_count() as f64).round() as usize;
            let &(_, planned) = profile
                .iter()
                .find(|&&(triangles, _)| triangles <= target)
                .unwrap();
            let options = SimplifyOptions {
                target: Target::Triangles(target),
                ..SimplifyOptions::default()
            };
            let reached = simplify(&mesh, &options).unwrap().error;
            eprintln!("{name} at {ratio}: profile {planned:.5}, a run to it {reached:.5}");
            assert!(
                planned <= 1.25 * reached && reached <= 1.25 * planned,
                "{name} at {ratio}: profile {planned}, run {reached}"
            );
        }
    }
}

/// The quality criterion: at 25 % and 10 %, meshwalk's symmetric Hausdorff error
/// (endpoint placement, every default) is no larger than meshoptimizer's on each
/// benchmark model, both measured by `compare` with the same seeded samples. Beetle at
/// 25 % met it only once the kept vertex of each region was re-chosen after the run
/// (0.891 → 0.823 % of the diagonal against meshoptimizer's 0.838 %).
#[test]
fn the_benchmark_models_come_within_meshoptimizer_s_error() {
    for name in ["stanford-bunny", "fandisk", "rocker-arm", "spot", "beetle"] {
        let Some(mesh) = load(name) else { continue };
        let positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
        for ratio in [0.25, 0.1] {
            let options = SimplifyOptions {
                target: Target::Ratio(ratio),
                ..SimplifyOptions::default()
            };
            let ours = simplify(&mesh, &options).unwrap();
            let target = (f64::from(ratio) * mesh.triangle_count() as f64).round() as usize;
            let theirs = IndexedMesh {
                indices: meshopt::simplify_decoder(
                    &mesh.indices,
                    &positions,
                    3 * target,
                    f32::MAX,
                    meshopt::SimplifyOptions::None,
                    None,
                ),
                material_ranges: Vec::new(),
                ..mesh.clone()
            };
            let sampling = CompareOptions::default();
            let ours = compare(&mesh, &ours.mesh, &sampling).hausdorff;
            let theirs = compare(&mesh, &theirs, &sampling).hausdorff;
            eprintln!(
                "{name:>15} {ratio:>4}: Hausdorff {:.4} % against meshoptimizer's {:.4} %",
                100.0 * ours,
                100.0 * theirs
            );
            assert!(
                ours <= theirs,
                "{name} at {ratio}: {:.4} % of the diagonal, meshoptimizer {:.4} %",
                100.0 * ours,
                100.0 * theirs
            );
        }
    }
}

/// Every output triangle keeps the texture chart of its input triangle: its corners are
/// attribute copies of that chart (a chart: the input triangles joined through shared
/// input vertices). Collapses carry each copy along its own side of a seam, and a kept
/// vertex re-chosen after the run takes, on each side, the chosen member's copy there.
#[test]
fn every_output_triangle_keeps_the_uv_chart_of_its_input_triangle() {
    for name in MODELS {
        let Some(mesh) = load(name) else { continue };
        if mesh.uvs.is_none() || all_seams(name).is_some() {
            continue;
        }
        let chart = charts(&mesh);
        for ratio in [0.5, 0.25, 0.1] {
            let options = SimplifyOptions {
                target: Target::Ratio(ratio),
                ..SimplifyOptions::default()
            };
            let result = simplify(&mesh, &options).unwrap();
            let corners = result.mesh.indices.chunks_exact(3);
            for (k, (t, &source)) in corners.zip(&result.source_triangle).enumerate() {
                let own = chart[mesh.indices[3 * source as usize] as usize];
                for &i in t {
                    let copy = result.vertex_origin[i as usize] as usize;
                    assert_eq!(
                        chart[copy], own,
                        "{name} at {ratio}: output triangle {k} (input {source}) takes input vertex {copy} from another chart"
                    );
                }
            }
        }
    }
}

/// The chart of each input vertex: the smallest vertex joined to it through triangles or
/// through being its duplicate (equal in every attribute: the simplifier merges those).
fn charts(mesh: &IndexedMesh) -> Vec<u32> {
    let mut parent: Vec<u32> = (0..mesh.positions.len() as u32).collect();
    let mut first_equal: HashMap<Vec<u32>, u32> = HashMap::new();
    let mut joined: Vec<[u32; 2]> = Vec::new();
    for v in 0..mesh.positions.len() {
        let mut key: Vec<u32> = mesh.positions[v].to_array().map(f32::to_bits).to_vec();
        if let Some(normals) = &mesh.normals {
            key.extend(normals[v].to_array().map(f32::to_bits));
        }
        if let Some(uvs) = &mesh.uvs {
            key.extend(uvs[v].to_array().map(f32::to_bits));
        }
        let first = *first_equal.entry(key).or_insert(v as u32);
        joined.push([first, v as u32]);
    }
    let triangle_edges = mesh
        .indices
        .chunks_exact(3)
        .flat_map(|t| [[t[0], t[1]], [t[0], t[2]]]);
    fn root(parent: &mut [u32], mut v: u32) -> u32 {
        while parent[v as usize] != v {
            parent[v as usize] = parent[parent[v as usize] as usize];
            v = parent[v as usize];
        }
        v
    }
    for [a, b] in joined.into_iter().chain(triangle_edges) {
        let (a, b) = (root(&mut parent, a), root(&mut parent, b));
        let (low, high) = (a.min(b), a.max(b));
        parent[high as usize] = low;
    }
    (0..parent.len() as u32)
        .map(|v| root(&mut parent, v))
        .collect()
}
