//! One property per test, on meshes small enough to draw.

mod common;

use common::{cube, face_normal, grid, one_material, planar_uvs, sphere};
use meshwalk_geom::{Vec2, Vec3};
use meshwalk_mesh::{topology_stats, IndexedMesh, MaterialRange};
use meshwalk_simplify::{
    compare, error_profile, progressive, simplify, CompareOptions, Placement, SimplifyError,
    SimplifyOptions, Stop, Target,
};

fn run(mesh: &IndexedMesh, target: Target) -> meshwalk_simplify::Simplified {
    let options = SimplifyOptions {
        target,
        ..SimplifyOptions::default()
    };
    let result = simplify(mesh, &options).unwrap();
    result.mesh.validate().unwrap();
    assert!(result.error.is_finite());
    result
}

/// The first triangle of a mesh around the origin (a sphere) that faces inward, if any.
fn turned_inward(mesh: &IndexedMesh) -> Option<usize> {
    (0..mesh.triangle_count()).find(|&t| {
        let [a, b, c] = mesh.triangle(t).map(|i| mesh.positions[i as usize]);
        face_normal(mesh, t).dot(a + b + c) <= 0.0
    })
}

fn origins(result: &meshwalk_simplify::Simplified) -> Vec<u32> {
    result.vertex_origin.clone()
}

/// A flat 3 × 3 grid keeps only its corners, at no error:
///
/// ```text
///  12 ── 13 ── 14 ── 15          12 ──────────── 15
///   │ ╱  │ ╱  │ ╱  │             │           ╱  │
///   8 ── 9 ── 10 ── 11           │       ╱      │
///   │ ╱  │ ╱  │ ╱  │     ──▶     │   ╱          │
///   4 ── 5 ── 6 ── 7             │╱             │
///   │ ╱  │ ╱  │ ╱  │             0 ──────────── 3
///   0 ── 1 ── 2 ── 3
/// ```
#[test]
fn flat_grid_collapses_to_its_corners_at_zero_error() {
    let result = run(&grid(3, 3), Target::Triangles(2));
    assert_eq!(result.triangles, 2);
    assert_eq!(result.stop, Stop::TargetReached);
    assert_eq!(origins(&result), [0, 3, 12, 15]);
    assert!(result.error < 1e-6, "{}", result.error);
    for t in 0..2 {
        assert!(face_normal(&result.mesh, t).z > 0.0);
    }
}

#[test]
fn flat_grid_within_a_tiny_error_bound_also_goes_to_its_corners() {
    let result = run(&grid(4, 4), Target::MaxError(1e-5));
    assert_eq!(result.triangles, 2);
    assert_eq!(origins(&result), [0, 4, 20, 24]);
    assert!(result.target_reached);
}

/// A cube with 2 × 2 quads per face: face centres and crease midpoints go at no cost,
/// the 8 corners (three creases meet) stay until a target forces them.
#[test]
fn cube_keeps_its_eight_corners() {
    let mesh = cube(2);
    assert_eq!(mesh.triangle_count(), 48);
    let result = run(&mesh, Target::MaxError(1e-4));
    assert_eq!(result.triangles, 12);
    assert_eq!(result.stop, Stop::ErrorBound);
    let mut corners: Vec<[u32; 3]> = result
        .mesh
        .positions
        .iter()
        .map(|p| p.to_array().map(|c| c as u32))
        .collect();
    corners.sort_unstable();
    corners.dedup();
    assert_eq!(corners.len(), 8);
    assert!(result
        .mesh
        .positions
        .iter()
        .all(|p| p.to_array().iter().all(|&c| c == 0.0 || c == 1.0)));
    assert!(result.error < 1e-6);
    let stats = topology_stats(&result.mesh);
    assert_eq!((stats.boundary_edges, stats.non_manifold_edges), (0, 0));
}

#[test]
fn a_forced_cube_goes_below_twelve_triangles_and_stays_closed() {
    let result = run(&cube(2), Target::Triangles(4));
    assert!(result.triangles < 12, "{}", result.triangles);
    assert!(result.error > 0.0);
    let stats = topology_stats(&result.mesh);
    assert_eq!((stats.boundary_edges, stats.non_manifold_edges), (0, 0));
    if !result.target_reached {
        assert_eq!(result.stop, Stop::NoValidCollapse);
    }
}

/// A grid with a bump in the middle: the outline stays the square — border vertices
/// only slide along the border, the corners stay.
///
/// ```text
///   20 ─ 21 ─ 22 ─ 23 ─ 24
///    │ ╱  │ ╱  │ ╱  │ ╱  │
///   15 ─ 16 ─ 17 ─ 18 ─ 19
///    │ ╱  │ ╱  │ ╱  │ ╱  │        12 is lifted to z = 1
///   10 ─ 11 ─ 12 ─ 13 ─ 14
///    │ ╱  │ ╱  │ ╱  │ ╱  │
///    5 ─  6 ─  7 ─  8 ─  9
///    │ ╱  │ ╱  │ ╱  │ ╱  │
///    0 ─  1 ─  2 ─  3 ─  4
/// ```
#[test]
fn boundary_square_keeps_its_border() {
    let mut mesh = grid(4, 4);
    mesh.positions[12].z = 1.0;
    let result = run(&mesh, Target::MaxError(1e-3));
    assert!(result.triangles < 32);
    let origin = origins(&result);
    for corner in [0, 4, 20, 24] {
        assert!(origin.contains(&corner), "corner {corner} lost: {origin:?}");
    }
    assert!(origin.contains(&12), "the bump went");
    let mut edges = std::collections::BTreeMap::new();
    for [a, b, c] in result.mesh.triangles() {
        for (x, y) in [(a, b), (b, c), (c, a)] {
            *edges.entry((x.min(y), x.max(y))).or_insert(0) += 1;
        }
    }
    let mut perimeter = 0.0;
    for (&(a, b), &count) in &edges {
        if count == 1 {
            let (pa, pb) = (
                result.mesh.positions[a as usize],
                result.mesh.positions[b as usize],
            );
            assert!(
                (pa.x == pb.x && (pa.x == 0.0 || pa.x == 4.0))
                    || (pa.y == pb.y && (pa.y == 0.0 || pa.y == 4.0)),
                "border edge {pa} – {pb} is off the square"
            );
            perimeter += (pb - pa).length();
        }
    }
    assert_eq!(perimeter, 16.0);
}

/// Two UV charts meeting along x = 2; the seam vertices are split (L and R copies):
///
/// ```text
///   10 ── 11 ── 12L|12R ── 13 ── 14        chart L: u = x / 10
///    │ ╱  │ ╱   │     │ ╱  │ ╱  │          chart R: u = 0.5 + x / 10
///    5 ──  6 ──  7L|7R ──  8 ──  9
///    │ ╱  │ ╱   │     │ ╱  │ ╱  │
///    0 ──  1 ──  2L|2R ──  3 ──  4
/// ```
///
/// Everything collapses but each side's rectangle (2L, 12L, 2R = 15, 12R = 17); no triangle mixes the charts and the
/// seam stays closed by position.
#[test]
fn a_seam_between_two_uv_charts_stays_consistent_on_both_sides() {
    let mut mesh = grid(4, 2);
    planar_uvs(&mut mesh);
    let uvs = mesh.uvs.as_mut().unwrap();
    for (uv, p) in uvs.iter_mut().zip(&mesh.positions) {
        if p.x > 2.0 {
            uv.x += 0.5;
        }
    }
    let mut right_copy = std::collections::BTreeMap::new();
    for v in [2u32, 7, 12] {
        let p = mesh.positions[v as usize];
        right_copy.insert(v, mesh.positions.len() as u32);
        mesh.positions.push(p);
        uvs.push(Vec2::new(0.5 + p.x / 10.0, p.y / 10.0));
    }
    // Right-chart triangles (x ≥ 2) use the R copies.
    for t in 0..mesh.triangle_count() {
        let corners = mesh.triangle(t);
        let right = corners.iter().any(|&i| mesh.positions[i as usize].x > 2.0);
        if right {
            for k in 0..3 {
                if let Some(&r) = right_copy.get(&mesh.indices[3 * t + k]) {
                    mesh.indices[3 * t + k] = r;
                }
            }
        }
    }
    let chart = |v: u32, mesh: &IndexedMesh| mesh.uvs.as_ref().unwrap()[v as usize].x >= 0.5;
    let before = topology_stats(&mesh);
    let result = run(&mesh, Target::MaxError(1e-4));
    assert_eq!(result.triangles, 4);
    assert_eq!(result.stop, Stop::ErrorBound);
    for t in result.mesh.triangles() {
        let sides: Vec<bool> = t.iter().map(|&v| chart(v, &result.mesh)).collect();
        assert!(sides.iter().all(|&s| s == sides[0]), "mixed charts: {t:?}");
    }
    let mut kept = origins(&result);
    kept.sort_unstable();
    assert_eq!(kept, [0, 2, 4, 10, 12, 14, 15, 17]);
    let after = topology_stats(&result.mesh);
    assert_eq!(after.non_manifold_edges, 0);
    assert_eq!(before.boundary_edges, 12);
    assert_eq!(after.boundary_edges, 6, "the seam opened");
}

/// Two materials side by side on a flat grid: the material border is a feature, so
/// each half keeps its own rectangle and the ranges stay in order.
///
/// ```text
///   8 ── 9 ── 10 ── 11          material 0: x < 2, material 1: x > 2 ... as ranges
///   │ ╱  │ ╱  ║ ╱  │
///   4 ── 5 ── 6 ── 7 ...
/// ```
#[test]
fn a_material_border_on_a_flat_grid_is_kept() {
    // Triangles sorted so that the left half (x < 2) comes first: one range each.
    let base = grid(4, 2);
    let mut left = Vec::new();
    let mut right = Vec::new();
    for t in base.triangles() {
        let cx: f32 = t.iter().map(|&v| base.positions[v as usize].x).sum::<f32>() / 3.0;
        if cx < 2.0 {
            left.extend(t)
        } else {
            right.extend(t)
        }
    }
    let (nl, nr) = (left.len() as u32 / 3, right.len() as u32 / 3);
    let mesh = IndexedMesh {
        indices: [left, right].concat(),
        material_ranges: vec![
            MaterialRange {
                material: 0,
                first_triangle: 0,
                triangle_count: nl,
            },
            MaterialRange {
                material: 1,
                first_triangle: nl,
                triangle_count: nr,
            },
        ],
        ..base
    };
    let result = run(&mesh, Target::MaxError(1e-4));
    assert_eq!(result.triangles, 4);
    assert_eq!(
        result.mesh.material_ranges,
        [
            MaterialRange {
                material: 0,
                first_triangle: 0,
                triangle_count: 2
            },
            MaterialRange {
                material: 1,
                first_triangle: 2,
                triangle_count: 2
            },
        ]
    );
    let mut kept = origins(&result);
    kept.sort_unstable();
    assert_eq!(kept, [0, 2, 4, 10, 12, 14]);
}

/// A closed sphere stays closed at every target, down to what the link condition allows.
#[test]
fn watertight_stays_watertight() {
    let mesh = sphere(8, 12);
    let stats = topology_stats(&mesh);
    assert_eq!((stats.boundary_edges, stats.non_manifold_edges), (0, 0));
    assert_eq!(turned_inward(&mesh), None, "the sphere faces outward");
    for target in [100, 50, 20, 8, 4, 0] {
        let result = run(&mesh, Target::Triangles(target));
        let stats = topology_stats(&result.mesh);
        assert_eq!(
            (
                stats.boundary_edges,
                stats.non_manifold_edges,
                stats.degenerate_triangles
            ),
            (0, 0, 0),
            "at {target}"
        );
        assert!(result.triangles >= 4);
    }
}

/// A sphere with a pinhole: one of its triangles is replaced by a ring of six around a
/// hole a twentieth its size (three boundary edges, an inradius of 0.1 % of the
/// diagonal). The link condition alone would keep the hole, and the triangles around it,
/// at every target; the simplifier closes it on the way down, and what comes out is
/// closed, manifold, faces outward and within a quarter of the Hausdorff error of the
/// whole sphere simplified to as many triangles (1.93 against 1.72 % of the diagonal).
#[test]
fn a_pinhole_closes_and_the_sphere_is_whole_again() {
    let mut mesh = sphere(16, 24);
    let t = 200;
    let [a, b, c] = mesh.triangle(t);
    let centre =
        (mesh.positions[a as usize] + mesh.positions[b as usize] + mesh.positions[c as usize])
            / 3.0;
    let [p, q, r] = [a, b, c].map(|v| {
        mesh.positions
            .push((centre + (mesh.positions[v as usize] - centre) * 0.05).normalize());
        mesh.positions.len() as u32 - 1
    });
    mesh.indices.splice(
        3 * t..3 * t + 3,
        [a, b, q, a, q, p, b, c, r, b, r, q, c, a, p, c, p, r],
    );
    mesh.material_ranges[0].triangle_count += 5;
    let stats = topology_stats(&mesh);
    assert_eq!((stats.boundary_edges, stats.non_manifold_edges), (3, 0));
    let result = run(&mesh, Target::Ratio(0.25));
    assert!(result.target_reached);
    let stats = topology_stats(&result.mesh);
    assert_eq!(
        (stats.boundary_edges, stats.non_manifold_edges),
        (0, 0),
        "the pinhole is still open"
    );
    assert_eq!(turned_inward(&result.mesh), None, "flipped");
    let closed = compare(&mesh, &result.mesh, &CompareOptions::default()).hausdorff;
    let whole = run(&sphere(16, 24), Target::Triangles(result.triangles));
    let sphere_alone = compare(&sphere(16, 24), &whole.mesh, &CompareOptions::default());
    assert!(
        closed < 1.25 * sphere_alone.hausdorff,
        "{closed} against {}",
        sphere_alone.hausdorff
    );
}

/// A flat disk's rim is a boundary loop like a hole's, and down to three edges it would
/// close the same way — folding the disk onto itself into two coincident sheets. It
/// stays a disk: one boundary loop, every face facing +z.
#[test]
fn a_disk_whose_rim_is_down_to_three_edges_does_not_fold_shut() {
    let mesh = grid(4, 4);
    let result = run(&mesh, Target::Triangles(1));
    let stats = topology_stats(&result.mesh);
    assert!(stats.boundary_edges >= 3, "{stats:?}");
    assert_eq!(stats.duplicate_triangles, 0);
    for t in 0..result.triangles {
        assert!(face_normal(&result.mesh, t).z > 0.0, "{t} folded over");
    }
}

/// No face of a simplified sphere turns inward.
#[test]
fn no_face_flips_on_a_sphere() {
    let result = run(&sphere(16, 24), Target::Triangles(20));
    assert!(result.target_reached);
    assert_eq!(turned_inward(&result.mesh), None, "flipped");
}

/// A star-shaped flat fan: pulling the centre onto a tip would fold the far triangles,
/// so whatever collapses, every face still faces +z.
///
/// ```text
///            1
///       8   ╱ ╲   2
///        ╲ ╱   ╲ ╱
///     7 ── 0(centre) ── 3       tips 1,3,5,7 at radius 2, notches 2,4,6,8 at 0.5
///        ╱ ╲   ╱ ╲
///       6   ╲ ╱   4
///            5
/// ```
#[test]
fn a_flat_star_never_flips() {
    let mut mesh = IndexedMesh::default();
    mesh.positions.push(Vec3::ZERO);
    for k in 0..8 {
        let angle = std::f32::consts::TAU * k as f32 / 8.0;
        let radius = if k % 2 == 0 { 2.0 } else { 0.5 };
        mesh.positions
            .push(Vec3::new(angle.cos(), angle.sin(), 0.0) * radius);
    }
    for k in 0..8 {
        mesh.indices.extend([0, 1 + k, 1 + (k + 1) % 8]);
    }
    let mesh = one_material(mesh);
    let result = run(&mesh, Target::Triangles(0));
    assert!(result.triangles >= 1);
    for t in 0..result.triangles {
        assert!(face_normal(&result.mesh, t).z > 0.0, "triangle {t} flipped");
    }
}

/// Degenerate input: a triangle with a repeated index, one with a repeated position, a
/// zero-area sliver, an exact duplicate vertex and an unreferenced vertex.
///
/// ```text
///   3 ──── 2          0 1 4   sliver: 4 lies on 0–1
///   │    ╱ │          0 0 1   repeated index     (dropped)
///   │  ╱   │          1 5 2   5 duplicates 1     (dropped: 1 and 5 share a position)
///   0 ─4── 1          6       unreferenced
/// ```
#[test]
fn degenerate_input_is_handled() {
    let mut mesh = IndexedMesh {
        positions: vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::Y,
            Vec3::new(0.5, 0.0, 0.0),
            Vec3::X,
            Vec3::splat(9.0),
        ],
        indices: vec![0, 1, 2, 0, 2, 3, 0, 4, 1, 0, 0, 1, 1, 5, 2],
        ..Default::default()
    };
    mesh = one_material(mesh);
    let result = run(&mesh, Target::Triangles(0));
    assert!(result.triangles <= 3);
    assert!(result.mesh.positions.iter().all(|p| p.is_finite()));
    assert!(!result.vertex_origin.contains(&6));
    assert!(!result.vertex_origin.contains(&5));
}

#[test]
fn an_empty_mesh_simplifies_to_itself() {
    let result = run(&IndexedMesh::default(), Target::Ratio(0.5));
    assert_eq!(result.triangles, 0);
    assert!(result.target_reached);
    assert_eq!(result.error, 0.0);
}

#[test]
fn bad_options_are_refused() {
    let options = SimplifyOptions {
        target: Target::Ratio(1.5),
        ..SimplifyOptions::default()
    };
    assert!(matches!(
        simplify(&grid(1, 1), &options),
        Err(SimplifyError::InvalidOption { name: "ratio", .. })
    ));
    let options = SimplifyOptions {
        feature_weight: f32::NAN,
        ..SimplifyOptions::default()
    };
    assert!(simplify(&grid(1, 1), &options).is_err());
    let options = SimplifyOptions {
        inner_feature_weight: 0.5,
        ..SimplifyOptions::default()
    };
    assert!(matches!(
        simplify(&grid(1, 1), &options),
        Err(SimplifyError::InvalidOption {
            name: "inner feature weight",
            ..
        })
    ));
    let mut broken = grid(1, 1);
    broken.indices.push(0);
    assert!(matches!(
        simplify(&broken, &SimplifyOptions::default()),
        Err(SimplifyError::InvalidMesh(_))
    ));
}

#[test]
fn output_is_deterministic() {
    let mut mesh = sphere(20, 30);
    // Break the symmetry so that many costs differ only in the last bits.
    for (i, p) in mesh.positions.iter_mut().enumerate() {
        *p *= 1.0 + 0.01 * ((i * 7919 % 13) as f32 / 13.0);
    }
    let a = run(&mesh, Target::Ratio(0.2));
    let b = run(&mesh, Target::Ratio(0.2));
    assert_eq!(a, b);
}

/// A chain of three levels: each level is a subset of the previous one, reaches its
/// triangle count of the *original*, and names original vertices.
#[test]
fn a_lod_chain_nests_its_levels() {
    use meshwalk_simplify::lod_chain;
    let mesh = sphere(16, 24);
    let levels = lod_chain(&mesh, &[0.5, 0.25, 0.1], &SimplifyOptions::default()).unwrap();
    assert_eq!(levels.len(), 3);
    let n = mesh.triangle_count() as f64;
    for (level, ratio) in levels.iter().zip([0.5, 0.25, 0.1]) {
        level.mesh.validate().unwrap();
        assert!(level.target_reached);
        assert!(level.triangles <= (ratio * n).round() as usize);
        for (v, &origin) in level.vertex_origin.iter().enumerate() {
            assert_eq!(level.mesh.positions[v], mesh.positions[origin as usize]);
        }
        let stats = topology_stats(&level.mesh);
        assert_eq!((stats.boundary_edges, stats.non_manifold_edges), (0, 0));
    }
    for pair in levels.windows(2) {
        assert!(pair[1]
            .vertex_origin
            .iter()
            .all(|v| pair[0].vertex_origin.contains(v)));
        assert!(pair[1].error >= pair[0].error);
    }
    assert!(lod_chain(&mesh, &[0.5, 0.6], &SimplifyOptions::default()).is_err());
}

/// Optimal placement (full collapse to the quadric minimiser) on a sphere: it moves
/// vertices off the input (so the result is no longer a subset), stays closed and
/// outward-facing, has no NaN, and its positions stay near the sphere — closer on
/// average than half-edge collapses get.
#[test]
fn optimal_placement_moves_vertices_and_keeps_the_sphere() {
    let mesh = sphere(16, 24);
    let optimal = SimplifyOptions {
        target: Target::Triangles(60),
        placement: Placement::Optimal,
        ..SimplifyOptions::default()
    };
    let result = simplify(&mesh, &optimal).unwrap();
    result.mesh.validate().unwrap();
    assert!(result.target_reached);
    assert!(result.error.is_finite());
    let moved = result
        .mesh
        .positions
        .iter()
        .zip(&result.vertex_origin)
        .filter(|(p, &v)| **p != mesh.positions[v as usize])
        .count();
    assert!(moved > 0, "no vertex moved");
    let stats = topology_stats(&result.mesh);
    assert_eq!(
        (
            stats.boundary_edges,
            stats.non_manifold_edges,
            stats.degenerate_triangles
        ),
        (0, 0, 0)
    );
    assert_eq!(turned_inward(&result.mesh), None);
    for p in &result.mesh.positions {
        assert!(p.is_finite());
        assert!((p.length() - 1.0).abs() < 0.1, "{p:?} left the unit sphere");
    }
    let endpoint = simplify(
        &mesh,
        &SimplifyOptions {
            placement: Placement::Endpoint,
            ..optimal
        },
    )
    .unwrap();
    let options = CompareOptions::default();
    let (o, e) = (
        compare(&mesh, &result.mesh, &options),
        compare(&mesh, &endpoint.mesh, &options),
    );
    assert!(
        o.mean <= e.mean,
        "optimal {} vs endpoint {}",
        o.mean,
        e.mean
    );
}

/// Optimal placement leaves feature vertices where they are: a flat grid's border
/// (and so its corners) stays on the input, at no error.
#[test]
fn optimal_placement_keeps_borders_in_place() {
    let mesh = grid(4, 4);
    let result = simplify(
        &mesh,
        &SimplifyOptions {
            target: Target::MaxError(1e-5),
            placement: Placement::Optimal,
            ..SimplifyOptions::default()
        },
    )
    .unwrap();
    assert_eq!(result.triangles, 2);
    assert_eq!(origins(&result), [0, 4, 20, 24]);
    for (p, &v) in result.mesh.positions.iter().zip(&result.vertex_origin) {
        assert_eq!(*p, mesh.positions[v as usize]);
    }
}

/// Checks a progressive mesh: the unrefined level is at the target, every prefix of the
/// split stream gives a valid mesh one collapse finer, and the whole stream gives back
/// the input bit for bit.
fn check_progressive(mesh: &IndexedMesh, target: Target) -> usize {
    let options = SimplifyOptions {
        target,
        ..SimplifyOptions::default()
    };
    let pm = progressive(mesh, &options).unwrap();
    assert!(pm.base.target_reached, "{:?}", pm.base.stop);
    let (base, origin) = pm.refine(0);
    assert_eq!((&base, &origin), (&pm.base.mesh, &pm.base.vertex_origin));
    let mut triangles = base.triangle_count();
    for k in 1..=pm.splits.len() {
        let (level, _) = pm.refine(k);
        level.validate().unwrap();
        let added = level.triangle_count() - triangles;
        assert_eq!(added, pm.splits[k - 1].restored.len(), "split {k}");
        assert!((1..=2).contains(&added), "split {k} adds {added}");
        triangles = level.triangle_count();
    }
    let (full, origin) = pm.refine(pm.splits.len());
    assert_eq!(&full, mesh, "the full stream does not rebuild the input");
    assert_eq!(origin, (0..mesh.vertex_count() as u32).collect::<Vec<_>>());
    pm.splits.len()
}

#[test]
fn a_progressive_sphere_rebuilds_exactly() {
    let mesh = one_material(sphere(8, 12));
    let splits = check_progressive(&mesh, Target::Triangles(8));
    assert!(splits > 30, "{splits}");
}

/// A UV seam and two materials: splits restore the right attribute copy on each side.
#[test]
fn a_progressive_mesh_with_seams_and_materials_rebuilds_exactly() {
    let mut mesh = grid(6, 4);
    planar_uvs(&mut mesh);
    let uvs = mesh.uvs.as_mut().unwrap();
    let mut right_copy = std::collections::BTreeMap::new();
    for v in 0..mesh.positions.len() as u32 {
        let p = mesh.positions[v as usize];
        if p.x == 3.0 {
            right_copy.insert(v, mesh.positions.len() as u32);
            mesh.positions.push(p);
            uvs.push(Vec2::new(0.5 + p.x / 10.0, p.y / 10.0));
        }
    }
    for t in 0..mesh.triangle_count() {
        let right = mesh
            .triangle(t)
            .iter()
            .any(|&i| mesh.positions[i as usize].x > 3.0);
        if right {
            for k in 0..3 {
                if let Some(&r) = right_copy.get(&mesh.indices[3 * t + k]) {
                    mesh.indices[3 * t + k] = r;
                }
            }
        }
    }
    let half = mesh.triangle_count() as u32 / 2;
    mesh.material_ranges = vec![
        MaterialRange {
            material: 0,
            first_triangle: 0,
            triangle_count: half,
        },
        MaterialRange {
            material: 1,
            first_triangle: half,
            triangle_count: mesh.triangle_count() as u32 - half,
        },
    ];
    mesh.validate().unwrap();
    let splits = check_progressive(&mesh, Target::Triangles(4));
    assert!(splits > 10, "{splits}");
}

/// The largest UV error of a simplified flat grid in the z = 0 plane: at every input
/// vertex, the UV the simplified triangle over it interpolates against the input's.
fn worst_uv_slide(input: &IndexedMesh, simplified: &IndexedMesh) -> f32 {
    let uvs = simplified.uvs.as_ref().expect("UVs kept");
    let mut worst = 0.0f32;
    for (p, uv) in input.positions.iter().zip(input.uvs.as_ref().expect("UVs")) {
        let found = simplified.triangles().find_map(|t| {
            let [a, b, c] = t.map(|i| simplified.positions[i as usize]);
            // Barycentrics of p in the triangle's xy projection.
            let det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
            let u = ((p.x - a.x) * (c.y - a.y) - (c.x - a.x) * (p.y - a.y)) / det;
            let v = ((b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y)) / det;
            let inside = -1e-5..=1.0 + 1e-5;
            (inside.contains(&u) && inside.contains(&v) && inside.contains(&(u + v))).then(|| {
                let [ua, ub, uc] = t.map(|i| uvs[i as usize]);
                ua + (ub - ua) * u + (uc - ua) * v
            })
        });
        worst = worst.max((found.expect("the grid stays covered") - *uv).length());
    }
    worst
}

/// A flat grid whose texture is stretched along x (u = x², v = y): geometry alone has no
/// reason to keep any inner vertex, so the texture slides; the attribute-aware cost keeps
/// the columns the stretch needs, and the texture stays within a fraction of that.
#[test]
fn the_uv_weight_keeps_a_stretched_texture_in_place() {
    let mut mesh = one_material(grid(16, 16));
    mesh.uvs = Some(
        mesh.positions
            .iter()
            .map(|p| Vec2::new((p.x / 16.0).powi(2), p.y / 16.0))
            .collect(),
    );
    let slide = |uv_weight: f32| {
        let options = SimplifyOptions {
            target: Target::Ratio(0.25),
            uv_weight,
            ..SimplifyOptions::default()
        };
        let result = simplify(&mesh, &options).unwrap();
        assert!(result.target_reached);
        worst_uv_slide(&mesh, &result.mesh)
    };
    let (geometric, aware) = (slide(0.0), slide(1.0));
    eprintln!("UV slide {aware} with the weight, {geometric} without");
    assert!(
        aware < 0.5 * geometric,
        "UV slide {aware} with the weight, {geometric} without"
    );
}

/// Progress rises pass by pass to 1 when the target is met, and watching it changes
/// nothing.
#[test]
fn progress_rises_to_one_and_changes_nothing() {
    let mesh = sphere(24, 48);
    let options = SimplifyOptions {
        target: Target::Ratio(0.1),
        ..SimplifyOptions::default()
    };
    let mut seen = Vec::new();
    let watched =
        meshwalk_simplify::simplify_with_progress(&mesh, &options, &mut |f| seen.push(f)).unwrap();
    assert_eq!(watched, simplify(&mesh, &options).unwrap());
    assert!(seen.len() > 1, "{seen:?}");
    assert!(seen.windows(2).all(|w| w[0] <= w[1]), "{seen:?}");
    assert!(seen.iter().all(|f| (0.0..=1.0).contains(f)), "{seen:?}");
    assert_eq!(seen.last(), Some(&1.0));
}

/// A collapse costs at least the height of what it cuts off, so an error bound keeps a
/// spike taller than the bound. The spike's faces are nearly vertical and so nearly
/// contain its base ring: by its quadric alone, moving the tip onto the ring costs a
/// third of the spike's height (ranked so, the tip went within this bound, at an error
/// of 0.22 of the diagonal).
#[test]
fn an_error_bound_keeps_a_spike_taller_than_the_bound() {
    let mut mesh = grid(8, 8);
    let tip = 4 * 9 + 4;
    mesh.positions[tip].z = 10.0;
    let diagonal = (mesh.aabb().max - mesh.aabb().min).length();
    let kept = run(&mesh, Target::MaxError(5.0 / diagonal));
    assert!(
        kept.triangles < mesh.triangle_count() / 4,
        "{}",
        kept.triangles
    );
    assert!(
        origins(&kept).contains(&(tip as u32)),
        "the tip went at error {}",
        kept.error
    );
    // With a bound above its height the spike may go, and the run goes on past it. (The
    // tip may still be a corner of what is left: the kept vertex of its region is
    // chosen for the result's distance from the input, not by the order of collapses.)
    let result = run(&mesh, Target::MaxError(11.0 / diagonal));
    assert!(
        result.triangles < kept.triangles,
        "{} triangles within the larger bound, {} within the smaller",
        result.triangles,
        kept.triangles
    );
}

/// A thin slab (a floor plate, a roof) pressed into a tetrahedron loses its far corners
/// within the planes of the faces that stay: the reported error must say how far they
/// are from those triangles, not from their planes (it said 0.19 of the diagonal where
/// `compare` measures 0.44).
#[test]
fn a_slab_reports_the_corner_it_cuts_off() {
    let mut mesh = cube(1);
    for p in &mut mesh.positions {
        *p *= Vec3::new(10.0, 6.0, 0.3);
    }
    let options = SimplifyOptions {
        target: Target::Triangles(4),
        ..SimplifyOptions::default()
    };
    let result = simplify(&mesh, &options).unwrap();
    assert_eq!(result.triangles, 4);
    let measured = compare(&mesh, &result.mesh, &CompareOptions::default()).hausdorff;
    assert!(
        measured <= 1.05 * result.error,
        "reported {}, measured {measured}",
        result.error
    );
}

/// The error profile follows one run collapse by collapse: triangles going down, the
/// error never going down, to the target. (How close its errors come to those of runs
/// to each count: `models.rs`.)
#[test]
fn the_error_profile_follows_a_run_to_the_target() {
    let mut mesh = sphere(12, 16);
    for (i, p) in mesh.positions.iter_mut().enumerate() {
        *p *= 1.0 + 0.02 * ((i * 7919 % 13) as f32 / 13.0);
    }
    let options = SimplifyOptions {
        target: Target::Ratio(0.2),
        ..SimplifyOptions::default()
    };
    let profile = error_profile(&mesh, &options).unwrap();
    assert!(profile.target_reached);
    let profile = profile.steps;
    let target = (0.2 * mesh.triangle_count() as f64).round() as usize;
    assert!(profile.len() > 10);
    assert!(profile
        .windows(2)
        .all(|w| w[1].0 < w[0].0 && w[1].1 >= w[0].1));
    assert!(profile[0].0 < mesh.triangle_count());
    let (last, error) = *profile.last().unwrap();
    assert!(last <= target && last + 2 >= target, "{last} for {target}");
    assert!(error > 0.0);
}

/// A profile down to nothing ends where the surface can go no further, and says what
/// held it there (a closed sphere: its last collapses would fold faces onto others).
#[test]
fn an_error_profile_to_nothing_says_what_held_it_back() {
    let mesh = sphere(12, 16);
    let to_nothing = SimplifyOptions {
        target: Target::Triangles(0),
        ..SimplifyOptions::default()
    };
    let profile = error_profile(&mesh, &to_nothing).unwrap();
    assert!(!profile.target_reached);
    assert!(profile.triangles > 0);
    assert_eq!(profile.steps.last().unwrap().0, profile.triangles);
    let refused = profile.refused;
    assert!(
        refused.topology + refused.seams + refused.faces > 0,
        "{} triangles, {refused:?}",
        profile.triangles
    );
}

/// Messy meshes — jittered, split into UV charts at random, with fins on random edges
/// (non-manifold), zero-area triangles, two materials — simplify to valid meshes with
/// every option: no panic, no NaN, every output vertex an input vertex with its own
/// position under endpoint placement, and never more triangles than the input.
#[test]
fn messy_meshes_simplify_validly_with_every_option() {
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move |n: u32| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % u64::from(n)) as u32
    };
    for case in 0..24 {
        let mut mesh = sphere(5 + case % 4, 7 + case % 5);
        planar_uvs(&mut mesh);
        for p in &mut mesh.positions {
            *p += Vec3::new(next(100) as f32, next(100) as f32, next(100) as f32) * 2e-3;
        }
        let mut uvs = mesh.uvs.take().unwrap();
        // A seam: some corners take a copy of their vertex with another UV.
        for corner in 0..mesh.indices.len() {
            if next(9) == 0 {
                let v = mesh.indices[corner] as usize;
                mesh.positions.push(mesh.positions[v]);
                uvs.push(uvs[v] + Vec2::new(0.5, 0.0));
                mesh.indices[corner] = mesh.positions.len() as u32 - 1;
            }
        }
        let triangles = mesh.triangle_count() as u32;
        for _ in 0..3 {
            // A fin on an existing edge, and a zero-area triangle along one.
            let t = next(triangles) as usize;
            let [a, b, c] = mesh.triangle(t);
            let tip = mesh.positions[c as usize] * 1.3;
            mesh.positions.push(tip);
            uvs.push(Vec2::ZERO);
            let middle = (mesh.positions[a as usize] + mesh.positions[b as usize]) * 0.5;
            mesh.positions.push(middle);
            uvs.push(Vec2::ZERO);
            let n = mesh.positions.len() as u32;
            mesh.indices.extend([b, a, n - 2, a, b, n - 1]);
        }
        mesh.uvs = Some(uvs);
        let count = mesh.triangle_count() as u32;
        mesh.material_ranges = vec![
            MaterialRange {
                material: 0,
                first_triangle: 0,
                triangle_count: count / 2,
            },
            MaterialRange {
                material: 1,
                first_triangle: count / 2,
                triangle_count: count - count / 2,
            },
        ];
        mesh.validate().unwrap();
        for (placement, keep_seams, strict_orientation) in [
            (Placement::Endpoint, true, false),
            (Placement::Endpoint, false, false),
            (Placement::Endpoint, true, true),
            (Placement::Optimal, true, false),
        ] {
            for ratio in [0.5, 0.2, 0.05] {
                let options = SimplifyOptions {
                    target: Target::Ratio(ratio),
                    placement,
                    keep_seams,
                    strict_orientation,
                    ..SimplifyOptions::default()
                };
                let what = format!("case {case} at {ratio}, {placement:?}, seams kept {keep_seams}, strict {strict_orientation}");
                let result = simplify(&mesh, &options).unwrap();
                result
                    .mesh
                    .validate()
                    .unwrap_or_else(|e| panic!("{what}: {e:?}"));
                assert!(result.error.is_finite(), "{what}");
                assert!(result.triangles <= mesh.triangle_count(), "{what}");
                assert!(
                    result.mesh.positions.iter().all(|p| p.is_finite()),
                    "{what}"
                );
                if placement == Placement::Endpoint {
                    for (p, &v) in result.mesh.positions.iter().zip(&result.vertex_origin) {
                        assert_eq!(*p, mesh.positions[v as usize], "{what}");
                    }
                }
            }
        }
    }
}

/// A "book" of 20,000 triangles on one spine edge (a hostile file's shape): checking a
/// collapse reads both endpoints' fans, and each page collapsed onto the spine in a pass
/// of its own, so the run was quadratic (2.9 s in release, and two million pages did not
/// end). A vertex of so long a fan now stands, and the run ends at once, saying why.
#[test]
fn a_book_of_many_pages_on_one_spine_ends_at_once() {
    let mut mesh = IndexedMesh::default();
    mesh.positions
        .extend([Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0)]);
    for page in 0..20_000u32 {
        let angle = page as f32 * 1e-4;
        mesh.positions
            .push(Vec3::new(0.5, angle.cos(), angle.sin()));
        mesh.indices.extend([0, 1, 2 + page]);
    }
    let mesh = one_material(mesh);
    let (sender, receiver) = std::sync::mpsc::channel();
    let input = mesh.clone();
    std::thread::spawn(move || {
        // The receiver is gone only once the test has failed already.
        let _ = sender.send(run(&input, Target::Ratio(0.5)));
    });
    let result = receiver
        .recv_timeout(std::time::Duration::from_secs(60))
        .expect("no end in 60 s");
    assert!(!result.target_reached);
    assert!(result.refused.topology > 0, "{:?}", result.refused);
}
