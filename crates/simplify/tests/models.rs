//! The shared real models at 50 / 25 / 10 %: targets reached (or the reason why not),
//! valid meshes without NaN, and watertight models staying watertight.

mod common;

use common::models::{all_seams, load, MODELS};
use meshwalk_mesh::topology_stats;
use meshwalk_simplify::{
    compare, simplify, CompareOptions, Placement, SimplifyOptions, Stop, Target,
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
            if watertight {
                let after = topology_stats(&result.mesh);
                assert_eq!(after.boundary_edges, 0, "{name} at {ratio} opened");
                assert_eq!(after.non_manifold_edges, 0, "{name} at {ratio} pinched");
            }
        }
    }
}

/// The progressive stream of a real model at 10 % rebuilds it bit for bit.
#[test]
fn progressive_streams_rebuild_shared_models_exactly() {
    for name in ["fandisk", "spot", "rocker-arm"] {
        let Some(mesh) = load(name) else { continue };
        let options = SimplifyOptions {
            target: Target::Ratio(0.1),
            ..SimplifyOptions::default()
        };
        let pm = meshwalk_simplify::progressive(&mesh, &options).unwrap();
        assert!(pm.base.target_reached, "{name}");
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

/// The error a run reports is the error a user measures: `compare`'s Hausdorff distance
/// of the result from the input is at most a quarter above `Simplified::error` with the
/// default placement, so that `--max-error` means what it says. (Ranked by the quadric
/// alone, which does not see a tip being cut off, it was up to 2.8 times the reported
/// error.) A full collapse also drags along, unseen, what its moved vertex absorbed
/// before; there the measured error reaches 1.6 times the reported one (cow, 25 %).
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
        for (placement, most) in [(Placement::Endpoint, 1.25), (Placement::Optimal, 1.75)] {
            for ratio in [0.25, 0.1] {
                let options = SimplifyOptions {
                    target: Target::Ratio(ratio),
                    placement,
                    ..SimplifyOptions::default()
                };
                let result = simplify(&mesh, &options).unwrap();
                let measured = compare(&mesh, &result.mesh, &sampling).hausdorff;
                assert!(
                    measured <= most * result.error,
                    "{name} at {ratio}, {placement:?}: reported {}, measured {measured}",
                    result.error
                );
            }
        }
    }
}
