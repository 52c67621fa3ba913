//! The shared real models at 50 / 25 / 10 %: targets reached (or the reason why not),
//! valid meshes without NaN, and watertight models staying watertight.

mod common;

use std::collections::{HashMap, HashSet};

use common::models::{all_seams, load, MODELS};
use meshwalk_geom::Vec3;
use meshwalk_mesh::{topology_stats, IndexedMesh};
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
/// of the result from the input is at most 30 % above `Simplified::error` with the
/// default placement, so that `--max-error` means what it says (bunny at 10 % comes
/// nearest, 1.26). (Ranked by the quadric alone, which does not see a tip being cut off,
/// it was up to 2.8 times the reported error.) A full collapse also drags along, unseen, what its moved vertex absorbed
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
        for (placement, most) in [(Placement::Endpoint, 1.3), (Placement::Optimal, 1.75)] {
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
    let key = |v: u32| mesh.positions[v as usize].to_array().map(f32::to_bits);
    let mut normals_of_edge: HashMap<([u32; 3], [u32; 3]), Vec<Vec3>> = HashMap::new();
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|v| mesh.positions[v as usize]);
        let normal = (b - a).cross(c - a).normalize_or_zero();
        for k in 0..3 {
            let (p, q) = (key(t[k]), key(t[(k + 1) % 3]));
            normals_of_edge
                .entry((p.min(q), p.max(q)))
                .or_default()
                .push(normal);
        }
    }
    let cos = angle_deg.to_radians().cos();
    normals_of_edge
        .into_iter()
        .filter(|(_, n)| n.len() == 2 && n[0].dot(n[1]) < cos)
        .flat_map(|((p, q), _)| [p, q])
        .collect()
}
