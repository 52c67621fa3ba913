//! No flipped faces on the shared real models (issue #3), at 50 / 25 / 10 %, with either
//! placement:
//!
//! - every output triangle has an area;
//! - every output triangle faces the way its own input triangle did (dot > 0) — the
//!   simplifier's guarantee: its flip test compares each collapse with the step before,
//!   and a second test with the face's input, so that a face turning a little at each
//!   of many collapses cannot end up backwards;
//! - the criterion, each output triangle's normal against the normal of the
//!   original triangle nearest to its centroid (dot > 0), holds on every case with
//!   `SimplifyOptions::strict_orientation`, which tests it for every face a collapse
//!   changes. By default (1.4–3.0 times faster) it is held to the counts in
//!   [`NEAREST_FACE_AWAY`]: the faces that fail face their own input's way but span a
//!   fold or a thin part (a cow's ear, the teapot's knob, a beetle's leg) so that their
//!   centroid lies nearer the surface on the other side; meshoptimizer, printed
//!   alongside, fails it on the same models.

mod common;

use common::models::{all_seams, load, MODELS};
use common::nearest::{distance, Nearest};
use meshwalk_geom::DVec3;
use meshwalk_mesh::IndexedMesh;
use meshwalk_simplify::{simplify, Placement, SimplifyOptions, Target};

const RATIOS: [f32; 3] = [0.5, 0.25, 0.1];

/// Output faces that point away from the original's nearest face, at most, per model and
/// placement at 50 / 25 / 10 % — what the simplifier reached when this was written. A
/// case above its count fails (a regression); lower the counts as the engine improves.
/// Every model not listed must have none.
const NEAREST_FACE_AWAY: [(&str, Placement, [usize; 3]); 10] = [
    ("beetle", Placement::Endpoint, [3, 4, 2]),
    ("beetle", Placement::Optimal, [4, 2, 4]),
    ("cow", Placement::Endpoint, [9, 8, 8]),
    ("cow", Placement::Optimal, [3, 1, 12]),
    ("teapot", Placement::Endpoint, [0, 1, 1]),
    ("teapot", Placement::Optimal, [0, 0, 7]),
    ("suzanne", Placement::Endpoint, [4, 9, 2]),
    ("suzanne", Placement::Optimal, [8, 10, 4]),
    ("tree", Placement::Endpoint, [11, 15, 14]),
    ("tree", Placement::Optimal, [11, 15, 14]),
];

/// Original faces farther from the centroid than the nearest one by at most this
/// fraction of the bbox diagonal count as nearest too, and the output face is compared
/// with the one among them it agrees with best. A centroid whose closest point lies on
/// an original edge or corner is at the same distance from every face there: on a
/// crease (fandisk's are up to 90°) or at a cone tip, which of them a search returns
/// first is an accident of rounding and tree order, and the face on the far side of the
/// crease can be perpendicular to the output face that follows the near side. The same
/// holds where the original has two coincident sheets facing apart (a double-sided
/// leaf). In f64 such distances agree to a few ulps; 1e-6 is far above that and far
/// below any feature of the models, so only genuinely tied faces join.
const TIE_TOLERANCE: f64 = 1e-6;

/// How one simplified mesh compares with its original.
struct Faces {
    triangles: usize,
    /// Output triangles with zero area.
    degenerate: Vec<usize>,
    /// Output triangles facing away from their own input triangle.
    turned: Vec<usize>,
    /// Output triangles whose best dot product with the nearest original faces is ≤ 0.
    away: usize,
    /// The smallest best dot product, and its triangle.
    worst: (f64, usize),
    /// Triangles among tied nearest faces of which some agree and some do not: the tie
    /// rule decided them.
    ties_decided: usize,
}

fn unit_normal(mesh: &IndexedMesh, corners: [u32; 3]) -> Option<DVec3> {
    let [a, b, c] = corners.map(|i| mesh.positions[i as usize].as_dvec3());
    // `try_normalize` refuses exactly the faces with no direction: a zero (or, from f32
    // corners, underflowing) cross product.
    (b - a).cross(c - a).try_normalize()
}

/// Compares every triangle of `simplified` with the faces of `original` (indexed in
/// `index`) nearest to its centroid, and — where `sources` names each one's input
/// triangle — with that triangle.
fn faces(
    index: &Nearest,
    original: &IndexedMesh,
    simplified: &IndexedMesh,
    sources: Option<&[u32]>,
) -> Faces {
    let aabb = original.aabb();
    let tolerance = TIE_TOLERANCE * (aabb.max.as_dvec3() - aabb.min.as_dvec3()).length();
    let input: Vec<[u32; 3]> = original.triangles().collect();
    let mut result = Faces {
        triangles: simplified.triangle_count(),
        degenerate: Vec::new(),
        turned: Vec::new(),
        away: 0,
        worst: (f64::INFINITY, usize::MAX),
        ties_decided: 0,
    };
    let mut candidates = Vec::new();
    for (t, corners) in simplified.triangles().enumerate() {
        let Some(normal) = unit_normal(simplified, corners) else {
            result.degenerate.push(t);
            continue;
        };
        if let Some(sources) = sources {
            // A degenerate input triangle has no way to face.
            let own = unit_normal(original, input[sources[t] as usize]);
            if own.is_some_and(|own| normal.dot(own) <= 0.0) {
                result.turned.push(t);
            }
        }
        let [a, b, c] = corners.map(|i| simplified.positions[i as usize].as_dvec3());
        index.nearest((a + b + c) / 3.0, tolerance, &mut candidates);
        assert!(!candidates.is_empty(), "the original has no face");
        let (mut best, mut least) = (f64::NEG_INFINITY, f64::INFINITY);
        for &(s, _) in &candidates {
            let [p, q, r] = index.corners(s);
            let dot = normal.dot((q - p).cross(r - p).normalize());
            best = best.max(dot);
            least = least.min(dot);
        }
        if best <= 0.0 {
            result.away += 1;
        } else if least <= 0.0 {
            result.ties_decided += 1;
        }
        if best < result.worst.0 {
            result.worst = (best, t);
        }
    }
    result
}

/// meshoptimizer's result at the same triangle count, positions only.
fn meshopt_result(mesh: &IndexedMesh, triangles: usize) -> IndexedMesh {
    let positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
    IndexedMesh {
        indices: meshopt::simplify_decoder(
            &mesh.indices,
            &positions,
            3 * triangles,
            f32::MAX,
            meshopt::SimplifyOptions::None,
            None,
        ),
        material_ranges: Vec::new(),
        ..mesh.clone()
    }
}

/// Checks every shared model at every ratio with `placement`; with
/// `strict_orientation` on, no face may point away from the nearest original face at
/// all, whatever [`NEAREST_FACE_AWAY`] records.
fn check(placement: Placement, strict_orientation: bool) {
    let mut failures = Vec::new();
    let mut cases = 0;
    for name in MODELS {
        let Some(mesh) = load(name) else { continue };
        let index = Nearest::new(&mesh);
        let allowed = NEAREST_FACE_AWAY
            .iter()
            .find(|&&(model, p, _)| model == name && p == placement && !strict_orientation)
            .map_or([0; 3], |&(_, _, counts)| counts);
        for (ratio, allowed) in RATIOS.into_iter().zip(allowed) {
            let options = SimplifyOptions {
                target: Target::Ratio(ratio),
                placement,
                // Otherwise an all-seams model keeps every face and the test is empty
                // (models.rs checks that it does).
                keep_seams: all_seams(name).is_none(),
                strict_orientation,
                ..SimplifyOptions::default()
            };
            let result = simplify(&mesh, &options).unwrap();
            assert!(result.triangles > 0, "{name} {ratio}: nothing left to test");
            let f = faces(&index, &mesh, &result.mesh, Some(&result.source_triangle));
            let theirs = faces(
                &index,
                &mesh,
                &meshopt_result(&mesh, result.triangles),
                None,
            );
            cases += 1;
            let case = format!(
                "{name} {} % {}{}",
                (ratio * 100.0).round(),
                format!("{placement:?}").to_lowercase(),
                if strict_orientation {
                    format!(", strict orientation, stopped {:?}", result.stop)
                } else {
                    String::new()
                }
            );
            eprintln!(
                "{case:>28}: {:>5} faces, {} zero-area, {} turned, {} away from the nearest (allowed {allowed}; meshopt {} of {}), worst dot {:+.3} at triangle {}, {} decided by a tie",
                f.triangles,
                f.degenerate.len(),
                f.turned.len(),
                f.away,
                theirs.away,
                theirs.triangles,
                f.worst.0,
                f.worst.1,
                f.ties_decided
            );
            if !f.degenerate.is_empty() {
                failures.push(format!(
                    "{case}: {} of {} faces have zero area (triangles {:?})",
                    f.degenerate.len(),
                    f.triangles,
                    &f.degenerate[..f.degenerate.len().min(10)]
                ));
            }
            if !f.turned.is_empty() {
                failures.push(format!(
                    "{case}: {} of {} faces face away from their own input triangle (triangles {:?})",
                    f.turned.len(),
                    f.triangles,
                    &f.turned[..f.turned.len().min(10)]
                ));
            }
            if f.away > allowed {
                failures.push(format!(
                    "{case}: {} of {} faces ({:.2} %) point away from the nearest original face (at most {allowed} before), worst dot {:.2} at triangle {}",
                    f.away,
                    f.triangles,
                    100.0 * f.away as f64 / f.triangles as f64,
                    f.worst.0,
                    f.worst.1
                ));
            }
        }
    }
    eprintln!("{cases} cases checked");
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn no_face_turns_from_its_input_nor_beyond_the_recorded_nearest_face_counts_endpoint() {
    check(Placement::Endpoint, false);
}

#[test]
fn no_face_turns_from_its_input_nor_beyond_the_recorded_nearest_face_counts_optimal() {
    check(Placement::Optimal, false);
}

#[test]
fn with_strict_orientation_no_face_points_away_from_the_nearest_original_face_endpoint() {
    check(Placement::Endpoint, true);
}

#[test]
fn with_strict_orientation_no_face_points_away_from_the_nearest_original_face_optimal() {
    check(Placement::Optimal, true);
}

/// The index finds what a search of every face finds: the same smallest distance and
/// the same tied faces, on a model with creases and corners (every point near an edge
/// or a corner has several nearest faces), for points on, near and far from it.
#[test]
fn the_nearest_face_index_agrees_with_brute_force() {
    let mesh = common::cube(3);
    let index = Nearest::new(&mesh);
    let corners: Vec<[DVec3; 3]> = mesh
        .triangles()
        .map(|t| t.map(|i| mesh.positions[i as usize].as_dvec3()))
        .collect();
    let tolerance = 1e-9;
    // A fixed LCG: the same points every run.
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut points: Vec<DVec3> = (0..500)
        .map(|_| DVec3::new(next(), next(), next()) * 3.0 - 1.0)
        .collect();
    // Exactly equidistant points: over an edge midpoint, a corner, a face centre.
    points.extend([
        DVec3::new(0.5, -1.0, -1.0),
        DVec3::new(2.0, 2.0, 2.0),
        DVec3::new(0.5, 0.5, 0.5),
    ]);
    let mut found = Vec::new();
    for p in points {
        index.nearest(p, tolerance, &mut found);
        let all: Vec<f64> = corners.iter().map(|t| distance(t, p)).collect();
        let min = all.iter().copied().fold(f64::INFINITY, f64::min);
        let mut expected: Vec<u32> = (0..all.len() as u32)
            .filter(|&t| all[t as usize] <= min + tolerance)
            .collect();
        let mut got: Vec<u32> = found.iter().map(|&(t, _)| t).collect();
        expected.sort_unstable();
        got.sort_unstable();
        assert_eq!(got, expected, "at {p}");
        for &(t, d) in &found {
            assert_eq!(d, all[t as usize], "at {p}");
        }
    }
    // Ties where they are exact: over a corner, the faces around it on its three sides;
    // from the centre, the two triangles of each side's middle cell, whose shared
    // diagonal runs through the side's centre.
    index.nearest(DVec3::new(2.0, 2.0, 2.0), tolerance, &mut found);
    assert!(found.len() >= 3, "{found:?}");
    assert!(found.iter().all(|&(_, d)| (d - 3f64.sqrt()).abs() < 1e-12));
    index.nearest(DVec3::splat(0.5), tolerance, &mut found);
    assert_eq!(found.len(), 12, "{found:?}");
}
