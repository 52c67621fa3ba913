//! `compare`: exact cases.

mod common;

use common::grid;
use meshwalk_geom::{Mat3, Vec2, Vec3};
use meshwalk_mesh::IndexedMesh;
use meshwalk_simplify::{compare, CompareOptions, Comparison, OneSided};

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
    let empty = IndexedMesh::default();
    assert_eq!(compare(&a, &empty, &OPTIONS).hausdorff, f32::INFINITY);
    assert_eq!(compare(&empty, &empty, &OPTIONS).hausdorff, 0.0);
}

/// `mesh` with texture coordinates (x, y) · `scale` + `offset` from its positions.
fn textured(mut mesh: IndexedMesh, scale: f32, offset: Vec2) -> IndexedMesh {
    mesh.uvs = Some(
        mesh.positions
            .iter()
            .map(|p| Vec2::new(p.x, p.y) * scale + offset)
            .collect(),
    );
    mesh
}

/// Both directions' UV deviations, which must be there.
fn uv_sides(result: &Comparison) -> [OneSided; 2] {
    [result.uv_a_to_b, result.uv_b_to_a].map(|side| side.expect("both meshes have UVs"))
}

#[test]
fn identical_textured_meshes_have_no_uv_deviation() {
    let mesh = textured(grid(6, 4), 0.1, Vec2::ZERO);
    let result = compare(&mesh, &mesh, &OPTIONS);
    for side in uv_sides(&result) {
        assert!(side.max < 1e-9, "{result:?}");
        assert_eq!(side.samples, 35 + 5_000);
    }
}

/// Every UV of the copy is δ off, |δ| = 0.05: every sample deviates by exactly that, both
/// ways, and the geometric figures are those of the same meshes without UVs.
#[test]
fn uvs_shifted_by_delta_deviate_by_delta() {
    let a = textured(grid(5, 3), 0.15, Vec2::ZERO);
    let b = textured(grid(5, 3), 0.15, Vec2::new(0.03, 0.04));
    let result = compare(&a, &b, &OPTIONS);
    for side in uv_sides(&result) {
        assert!((side.mean - 0.05).abs() < 1e-6, "{result:?}");
        assert!((side.max - 0.05).abs() < 1e-6, "{result:?}");
    }
    let plain = compare(&grid(5, 3), &grid(5, 3), &OPTIONS);
    assert_eq!(result.a_to_b, plain.a_to_b);
    assert_eq!(result.b_to_a, plain.b_to_a);
}

/// Two unit quads side by side whose UV charts meet at a seam along x = 1: the right
/// quad has its own copies of the seam's vertices, with UVs half a texture to the right.
/// Heights z = `base` + `ridge` · (1 − |x − 1|): a ridge along the seam when `ridge` > 0.
/// The strip is then turned and moved off the axes, so that closest points carry
/// rounding, as a real model's do (on the axes, the seam's ties come out exact).
///
/// ```text
///   (0,1) ─── (1,1)(1,1) ─── (2,1)
///     │  left   │  │  right  │
///   (0,0) ─── (1,0)(1,0) ─── (2,0)
/// ```
fn seam_strip(base: f32, ridge: f32) -> IndexedMesh {
    let turn = Mat3::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
    let mut mesh = IndexedMesh::default();
    for (x0, u0) in [(0.0, 0.0), (1.0, 0.5)] {
        let first = mesh.positions.len() as u32;
        for (dx, y) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
            let x = x0 + dx;
            let z = base + ridge * (1.0 - (x - 1.0f32).abs());
            mesh.positions
                .push(turn * Vec3::new(x, y, z) + Vec3::new(3.7, -1.3, 2.9));
            mesh.uvs
                .get_or_insert_with(Vec::new)
                .push(Vec2::new(u0 + 0.25 * dx, 0.25 * y));
        }
        mesh.indices.extend([0, 1, 3, 0, 3, 2].map(|k| first + k));
    }
    mesh
}

/// A sample on the seam (each copy of a seam vertex is one) is as near the other chart's
/// triangles as its own: the tie goes to the chart whose UVs match, also when the
/// closest point lies off the sample (the copy lifted by 0.1, whose f32 corners put it a
/// few 10⁻⁸ off parallel).
#[test]
fn a_seam_matched_with_itself_has_no_uv_deviation() {
    let strip = seam_strip(0.0, 0.0);
    for other in [seam_strip(0.0, 0.0), seam_strip(0.1, 0.0)] {
        let result = compare(&strip, &other, &OPTIONS);
        for side in uv_sides(&result) {
            assert!(side.max < 1e-6, "{result:?}");
        }
    }
}

/// Samples of a flat strip above a ridge along the seam find their closest point on the
/// ridge edge, the same point computed from either chart's triangle and so equal only up
/// to rounding: the tolerance still counts it a tie, and no sample jumps to the other
/// chart (half a texture away; sliding down the slopes moves the UVs by under 0.025).
#[test]
fn a_tie_up_to_rounding_on_a_seam_edge_keeps_the_chart() {
    let result = compare(&seam_strip(0.5, 0.0), &seam_strip(0.0, 0.2), &OPTIONS);
    for side in uv_sides(&result) {
        assert!(side.max < 0.025, "{result:?}");
    }
}

#[test]
fn without_uvs_on_either_side_there_is_no_uv_deviation() {
    let plain = grid(3, 3);
    let with_uvs = textured(grid(3, 3), 0.3, Vec2::ZERO);
    for (a, b) in [(&plain, &with_uvs), (&with_uvs, &plain), (&plain, &plain)] {
        let result = compare(a, b, &OPTIONS);
        assert_eq!((result.uv_a_to_b, result.uv_b_to_a), (None, None));
    }
}
