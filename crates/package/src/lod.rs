//! An object's LOD chain: level 0 is full detail, each next level is simplified from
//! the one before it (not from level 0), so a level is never finer than its
//! predecessor and the simplifier's work shrinks level by level.

use meshwalk_mesh::IndexedMesh;
use meshwalk_simplify::{simplify, SimplifyError, SimplifyOptions, Target};

/// A level stops the chain unless it keeps at most this fraction of its predecessor's
/// triangles: a level that saves less costs a request and bytes for nothing.
const MIN_STEP_REDUCTION: f64 = 0.9;

/// The chain stops before a level whose error exceeds this fraction of the object's
/// diagonal: beyond it the level no longer looks like the object (a quad turned into
/// one triangle is off by 35 %), and the coarse bundle is the scene's first view.
const MAX_RELATIVE_ERROR: f32 = 0.1;

/// One level of detail.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Level {
    pub mesh: IndexedMesh,
    /// World-space error against level 0, metres.
    pub error_m: f32,
}

/// The levels after level 0 (`mesh` itself, error 0) for `ratios` (of level 0's
/// triangles, decreasing).
///
/// Each step simplifies the previous level keeping UV / normal seams closed, and, when
/// that falls short of the target, again with seams free to move: a mesh that is nearly
/// all seams (flat-shaded boxes, per-face UVs) cannot lose a vertex otherwise, and
/// freeing them keeps the geometry closed and changes only a coarse level's shading.
/// Half-edge collapse never removes a connected component (a window frame is a closed
/// shell of its own), so a step still short of its target then drops whole components,
/// smallest first, while they are smaller than the error the chain may still spend: a
/// component of diagonal `d` that vanishes is at most `d` from the surface that stays.
/// `error_m` accumulates each step's error in metres: the distance from level 0 is at
/// most the sum of the steps' distances (triangle inequality). A step's error is the one
/// the simplifier reports, an estimate: `compare` measures up to 1.25 times it with
/// either placement, 1.54 in one case (`the_reported_error_is_what_compare_measures`), so
/// the sum is a close guide for choosing a level, not a strict bound.
///
/// `base` gives every step's options but its target and seam handling, which each step
/// sets itself.
pub(crate) fn chain(
    mesh: &IndexedMesh,
    ratios: &[f32],
    base: &SimplifyOptions,
) -> Result<Vec<Level>, SimplifyError> {
    let full = mesh.triangle_count();
    let max_error_m = MAX_RELATIVE_ERROR * mesh.aabb().diagonal();
    let mut levels: Vec<Level> = Vec::new();
    for &ratio in ratios {
        let (previous, previous_error) =
            levels.last().map_or((mesh, 0.0), |l| (&l.mesh, l.error_m));
        let target = ((f64::from(ratio) * full as f64).round() as usize).max(1);
        // A level that would save too little is not made (ratios of 0.99 and 0.98 made
        // two levels of 1 % each); the next ratio may still save enough.
        if target as f64 > MIN_STEP_REDUCTION * previous.triangle_count() as f64 {
            continue;
        }
        let budget_m = max_error_m - previous_error;
        let Some((simplified, error)) = step(previous, target, budget_m, base)? else {
            break;
        };
        levels.push(Level {
            mesh: simplified,
            error_m: previous_error + error,
        });
    }
    Ok(levels)
}

/// One simplification of `mesh` towards `target` triangles within `budget_m` of error;
/// `None` when it cannot save enough within the budget to be worth a level.
fn step(
    mesh: &IndexedMesh,
    target: usize,
    budget_m: f32,
    base: &SimplifyOptions,
) -> Result<Option<(IndexedMesh, f32)>, SimplifyError> {
    let worth = |m: &IndexedMesh| {
        m.triangle_count() > 0
            && m.triangle_count() as f64 <= MIN_STEP_REDUCTION * mesh.triangle_count() as f64
    };
    for keep_seams in [true, false] {
        let (simplified, error_m) = simplify_to(mesh, target, keep_seams, base)?;
        if simplified.triangle_count() <= target && error_m <= budget_m {
            return Ok(Some((simplified, error_m)));
        }
    }
    // Collapses alone cannot get there within the budget: small shells are in the way,
    // and a simplifier that cannot reach its target keeps collapsing what it can, at
    // any cost. Drop small shells first, smallest first, until the target is met or
    // only shells too large to drop are left, then simplify the rest.
    let (pruned, dropped_m) =
        drop_small_components(mesh, target, budget_m).unwrap_or_else(|| (mesh.clone(), 0.0));
    if pruned.triangle_count() <= target {
        return Ok(worth(&pruned).then_some((pruned, dropped_m)));
    }
    let (simplified, error_m) = simplify_to(&pruned, target, false, base)?;
    if error_m <= budget_m && worth(&simplified) {
        return Ok(Some((simplified, error_m.max(dropped_m))));
    }
    Ok(worth(&pruned).then_some((pruned, dropped_m)))
}

/// `simplify` to `target` triangles, with the error in metres.
fn simplify_to(
    mesh: &IndexedMesh,
    target: usize,
    keep_seams: bool,
    base: &SimplifyOptions,
) -> Result<(IndexedMesh, f32), SimplifyError> {
    let options = SimplifyOptions {
        target: Target::Triangles(target),
        keep_seams,
        ..*base
    };
    let result = simplify(mesh, &options)?;
    Ok((result.mesh, result.error * mesh.aabb().diagonal()))
}

/// `mesh` without its smallest connected components (vertices joined by position, so
/// seams do not split a component), removed smallest diagonal first while more than
/// `target` triangles remain and the component's diagonal is within `max_diagonal_m`;
/// with the largest diagonal removed. `None` when nothing can go, or everything would.
fn drop_small_components(
    mesh: &IndexedMesh,
    target: usize,
    max_diagonal_m: f32,
) -> Option<(IndexedMesh, f32)> {
    let component = components(mesh);
    let count = component
        .iter()
        .copied()
        .max()
        .map_or(0, |c| c as usize + 1);
    let mut boxes = vec![meshwalk_geom::Aabb::EMPTY; count];
    let mut triangles = vec![0usize; count];
    for (t, &c) in component.iter().enumerate() {
        for v in mesh.triangle(t) {
            boxes[c as usize].grow(mesh.positions[v as usize]);
        }
        triangles[c as usize] += 1;
    }
    let mut order: Vec<usize> = (0..count).collect();
    // Ties broken by component number (first triangle order): deterministic.
    order.sort_by(|&a, &b| {
        boxes[a]
            .diagonal()
            .total_cmp(&boxes[b].diagonal())
            .then(a.cmp(&b))
    });
    let mut remaining = mesh.triangle_count();
    let mut dropped = vec![false; count];
    let mut largest = 0.0f32;
    for c in order {
        let diagonal = boxes[c].diagonal();
        if remaining <= target || diagonal > max_diagonal_m || remaining == triangles[c] {
            break;
        }
        dropped[c] = true;
        remaining -= triangles[c];
        largest = largest.max(diagonal);
    }
    if remaining == mesh.triangle_count() {
        return None;
    }
    let keep: Vec<bool> = component.iter().map(|&c| !dropped[c as usize]).collect();
    Some((keep_triangles(mesh, &keep), largest))
}

/// For each triangle, its connected component (numbered in order of first triangle),
/// triangles being connected when they share a vertex position.
fn components(mesh: &IndexedMesh) -> Vec<u32> {
    let mut welded: std::collections::HashMap<[u32; 3], u32> = std::collections::HashMap::new();
    let vertex: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            let next = welded.len() as u32;
            *welded.entry(p.to_array().map(f32::to_bits)).or_insert(next)
        })
        .collect();
    let mut parent: Vec<u32> = (0..welded.len() as u32).collect();
    fn root(parent: &mut [u32], mut v: u32) -> u32 {
        while parent[v as usize] != v {
            parent[v as usize] = parent[parent[v as usize] as usize];
            v = parent[v as usize];
        }
        v
    }
    for t in mesh.triangles() {
        let a = root(&mut parent, vertex[t[0] as usize]);
        for &i in &t[1..] {
            let b = root(&mut parent, vertex[i as usize]);
            parent[b as usize] = a;
        }
    }
    let mut number = vec![u32::MAX; parent.len()];
    let mut next = 0;
    mesh.triangles()
        .map(|t| {
            let r = root(&mut parent, vertex[t[0] as usize]) as usize;
            if number[r] == u32::MAX {
                number[r] = next;
                next += 1;
            }
            number[r]
        })
        .collect()
}

/// The triangles of `mesh` whose `keep` is set, in order, over the vertices they use
/// (in order), with material ranges recounted.
fn keep_triangles(mesh: &IndexedMesh, keep: &[bool]) -> IndexedMesh {
    let mut new_index = vec![u32::MAX; mesh.vertex_count()];
    let mut used = Vec::new();
    let mut indices = Vec::new();
    for (t, corners) in mesh.triangles().enumerate() {
        if !keep[t] {
            continue;
        }
        for v in corners {
            if new_index[v as usize] == u32::MAX {
                new_index[v as usize] = used.len() as u32;
                used.push(v as usize);
            }
            indices.push(new_index[v as usize]);
        }
    }
    let mut material_ranges = Vec::new();
    let mut first_triangle = 0;
    for range in &mesh.material_ranges {
        let span =
            range.first_triangle as usize..(range.first_triangle + range.triangle_count) as usize;
        let count = keep[span].iter().filter(|&&k| k).count() as u32;
        if count > 0 {
            material_ranges.push(meshwalk_mesh::MaterialRange {
                material: range.material,
                first_triangle,
                triangle_count: count,
            });
            first_triangle += count;
        }
    }
    let pick = |values: &[_]| used.iter().map(|&v| values[v]).collect();
    IndexedMesh {
        positions: pick(&mesh.positions),
        normals: mesh
            .normals
            .as_deref()
            .map(|n| used.iter().map(|&v| n[v]).collect()),
        uvs: mesh
            .uvs
            .as_deref()
            .map(|uv| used.iter().map(|&v| uv[v]).collect()),
        indices,
        material_ranges,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use meshwalk_geom::Vec3;
    use meshwalk_mesh::MaterialRange;
    use meshwalk_simplify::Placement;

    /// A flat n × n grid of quads in the xz plane, `2 n²` triangles.
    fn grid(n: u32) -> IndexedMesh {
        let mut mesh = IndexedMesh::default();
        for z in 0..=n {
            for x in 0..=n {
                mesh.positions.push(Vec3::new(x as f32, 0.0, z as f32));
            }
        }
        for z in 0..n {
            for x in 0..n {
                let i = z * (n + 1) + x;
                mesh.indices
                    .extend([i, i + n + 1, i + 1, i + 1, i + n + 1, i + n + 2]);
            }
        }
        mesh.material_ranges = vec![MaterialRange {
            material: 0,
            first_triangle: 0,
            triangle_count: 2 * n * n,
        }];
        mesh
    }

    #[test]
    fn a_grid_gets_every_level_with_decreasing_triangles() {
        let levels = chain(&grid(10), &[0.5, 0.25, 0.1], &SimplifyOptions::default()).unwrap();
        let triangles: Vec<usize> = levels.iter().map(|l| l.mesh.triangle_count()).collect();
        // Each level at its target, or one collapse (two triangles) under it.
        for (&reached, target) in triangles.iter().zip([100, 50, 20]) {
            assert!(reached <= target && reached + 2 >= target, "{triangles:?}");
        }
        assert!(levels.windows(2).all(|w| w[0].error_m <= w[1].error_m));
    }

    /// A level that would save under a tenth of its predecessor is not made, as the
    /// format says; a later ratio that saves enough still is.
    #[test]
    fn levels_that_save_too_little_are_not_made() {
        let levels = chain(&grid(10), &[0.99, 0.98, 0.5], &SimplifyOptions::default()).unwrap();
        let triangles: Vec<usize> = levels.iter().map(|l| l.mesh.triangle_count()).collect();
        assert_eq!(triangles.len(), 1, "{triangles:?}");
        assert!(triangles[0] <= 100, "{triangles:?}");
    }

    /// `[simplify]` reaches every step: on a curved grid, endpoint placement keeps a
    /// subset of the input positions and optimal placement moves some.
    #[test]
    fn the_base_options_reach_every_step() {
        let mut mesh = grid(10);
        for p in &mut mesh.positions {
            p.y = 0.05 * (p.x - 5.0).powi(2) + 0.03 * (p.z - 5.0).powi(2);
        }
        let moved = |placement| {
            let base = SimplifyOptions {
                placement,
                ..SimplifyOptions::default()
            };
            let levels = chain(&mesh, &[0.5, 0.25], &base).unwrap();
            assert_eq!(levels.len(), 2);
            (levels.iter())
                .flat_map(|l| &l.mesh.positions)
                .filter(|p| !mesh.positions.contains(p))
                .count()
        };
        assert_eq!(moved(Placement::Endpoint), 0);
        assert!(moved(Placement::Optimal) > 0);
    }

    #[test]
    fn small_separate_shells_go_when_collapses_cannot_reach_the_target() {
        // A 10 × 10 grid (200 triangles) with 30 tiny quads floating above it: the
        // grid simplifies, the quads (separate components) can only vanish whole.
        let mut mesh = grid(10);
        for k in 0..30u32 {
            let base = mesh.positions.len() as u32;
            let (x, z) = ((k % 10) as f32, (k / 10) as f32);
            for (dx, dz) in [(0.0, 0.0), (0.1, 0.0), (0.1, 0.1), (0.0, 0.1)] {
                mesh.positions.push(Vec3::new(x + dx, 1.0, z + dz));
            }
            mesh.indices
                .extend([base, base + 2, base + 1, base, base + 3, base + 2]);
        }
        mesh.material_ranges[0].triangle_count += 60;
        let levels = chain(&mesh, &[0.1], &SimplifyOptions::default()).unwrap();
        let level = &levels[0];
        assert!(
            level.mesh.triangle_count() <= 26,
            "{}",
            level.mesh.triangle_count()
        );
        assert!(level.mesh.validate().is_ok());
        // The quads' diagonal is the error spent on them.
        assert!(
            level.error_m >= 0.1 * 2f32.sqrt() - 1e-6,
            "{}",
            level.error_m
        );
    }

    #[test]
    fn a_single_quad_stays_one_level() {
        let levels = chain(&grid(1), &[0.5, 0.25, 0.1], &SimplifyOptions::default()).unwrap();
        assert!(levels.is_empty());
    }
}
