//! `compare`: exact cases.

mod common;

use common::grid;
use meshwalk_simplify::{compare, CompareOptions};

/// Fewer samples than the default, so that the debug build stays quick.
const OPTIONS: CompareOptions = CompareOptions {
    area_samples: 5_000,
    seed: 42,
};

#[test]
fn identical_meshes_are_at_distance_zero() {
    let mesh = grid(6, 4);
    let result = compare(&mesh, &mesh, &OPTIONS);
    // Area samples are interpolated, so they may sit an ulp off the plane.
    assert!(result.hausdorff < 1e-12, "{result:?}");
    assert!(result.mean < 1e-12, "{result:?}");
    assert_eq!(result.a_to_b.samples, 35 + 5_000);
}

/// A 4 × 3 grid and its copy lifted by d: every sample is exactly d from the other
/// plane, and the first grid's diagonal is 5.
#[test]
fn a_plane_shifted_by_d_is_d_over_the_diagonal_away() {
    let a = grid(4, 3);
    let mut b = a.clone();
    let d = 0.25;
    for p in &mut b.positions {
        p.z += d;
    }
    let result = compare(&a, &b, &OPTIONS);
    let expected = d / 5.0;
    assert!((result.hausdorff - expected).abs() < 1e-6, "{result:?}");
    assert!((result.mean - expected).abs() < 1e-6, "{result:?}");
    assert!((result.b_to_a.max - expected).abs() < 1e-6, "{result:?}");
}

#[test]
fn comparison_is_deterministic_and_seeded() {
    let a = grid(5, 5);
    let mut b = a.clone();
    for (i, p) in b.positions.iter_mut().enumerate() {
        p.z = (i % 7) as f32 * 0.05;
    }
    let options = OPTIONS;
    assert_eq!(compare(&a, &b, &options), compare(&a, &b, &options));
    let other = CompareOptions { seed: 1, ..options };
    assert_ne!(compare(&a, &b, &options).mean, compare(&a, &b, &other).mean);
}

#[test]
fn an_empty_mesh_is_infinitely_far_from_a_surface() {
    let a = grid(1, 1);
    let empty = meshwalk_mesh::IndexedMesh::default();
    assert_eq!(compare(&a, &empty, &OPTIONS).hausdorff, f32::INFINITY);
    assert_eq!(compare(&empty, &empty, &OPTIONS).hausdorff, 0.0);
}
