//! Which full-detail triangles a ground walker can reach: the walking collision index
//! (`collision.bin`) is built from these only.
//!
//! Over an XZ grid of [`CELL_M`] cells:
//!
//! 1. the **ground** of a cell is the lowest surface under it (the lowest point of every
//!    triangle clipped to the cell's column);
//! 2. its **standing level** is the highest point, at most [`MARGIN_M`] above the ground,
//!    of any non-vertical triangle over it (a terrace deck, a stair tread, a plinth, a
//!    sloping lawn), and at least the ground; taken as the largest over the cell and its
//!    eight neighbours, so that a body at a cell's edge is covered;
//! 3. a triangle is kept when its lowest point is at most H_r above the standing level
//!    of *any* cell it overlaps, i.e. within the band `[ground, ground + H_r + margin]`
//!    where the margin is what the walker can stand on there. A kept triangle is kept
//!    whole, so a wall that starts on the ground stays whole however tall it is; what
//!    goes are roofs, upper storeys that start above the band, and tree canopies over a
//!    lawn.
//!
//! Why it is safe: the walker is kept on the ground by gravity (it steps up at most a
//! step height, never jumps, and falls onto what is below), so its feet are on a surface
//! it could climb to from the ground, and its eye is H_p ≤ H_r above its feet; the
//! collision grid only has cells up to H_r above each column's ground anyway (paper
//! §3.2). A walker whose feet are on a surface at most `MARGIN_M` above the ground (a
//! terrace, stairs, a raised ground floor) meets exactly the triangles it met in the
//! full index: whatever it can touch starts below its feet + H_r ≤ the standing level
//! of its cell (or a neighbour's) + H_r. "Non-vertical" is read by |normal.y|, not by
//! winding, so a model with inverted faces loses nothing.
//!
//! What it gives up: a walker higher than `MARGIN_M` above the ground under it (an upper
//! floor reached by stairs, a terrace over a basement or a lake bed) sees obstacles only
//! up to the band of the cells under it; and one moving more than a cell (2 m) in a
//! single step off a raised surface before gravity brings it down. The pick index
//! (`pick.bin`, the coarsest level of everything) is separate, so picking still names
//! roofs and trees.

use meshwalk_geom::Vec3;
use meshwalk_spatial::MeshInput;

/// Edge of a ground cell, metres: about a walker's stride, fine enough that a sloping
/// lawn or a kerb moves the ground under a cell by little.
pub(crate) const CELL_M: f32 = 2.0;

/// How far above the ground a walker may stand and still meet every obstacle up to H_r
/// over its feet: a raised terrace, a plinth, a flight of stairs or a ramp up to 2 m; the
/// demo's highest is the 1.5 m Lakeside Terrace, its plinths are 0.45 m.
pub(crate) const MARGIN_M: f32 = 2.0;

/// A triangle whose unit normal has |y| above this can be stood on (anything but a wall
/// within about 6° of vertical): generous, since a wrongly standable triangle only keeps
/// more.
const STANDABLE_NORMAL_Y: f32 = 0.1;

/// The grid has at most this many cells along X and along Z (the cell grows for huge
/// scenes, which only makes the ground lower, i.e. keeps more triangles).
const MAX_CELLS_PER_AXIS: usize = 2048;

/// The triangles (three indices each, as in `meshes[i].indices`) of each object that
/// reach below `height_limit_m` (H_r) over the standing level of a cell they overlap,
/// for a walker standing at most `margin_m` above the ground. A triangle with a
/// non-finite or out-of-range vertex is kept, so that the collision index reports it.
pub(crate) fn reachable(
    meshes: &[MeshInput<'_>],
    height_limit_m: f32,
    margin_m: f32,
) -> Vec<Vec<u32>> {
    let Some(grid) = Grounds::build(meshes, margin_m) else {
        return meshes.iter().map(|m| m.indices.to_vec()).collect();
    };
    meshes
        .iter()
        .map(|mesh| {
            let mut kept = Vec::new();
            for t in mesh.indices.chunks_exact(3) {
                let keep = match corners(mesh, t) {
                    Some(v) => {
                        let low = v[0].y.min(v[1].y).min(v[2].y);
                        let mut reaches = false;
                        grid.each_cell(&v, |cell, _, _| {
                            reaches |= low <= grid.stand[cell] + height_limit_m;
                        });
                        reaches
                    }
                    None => true,
                };
                if keep {
                    kept.extend_from_slice(t);
                }
            }
            // An incomplete last triangle goes through as it was (the index refuses it).
            kept.extend_from_slice(mesh.indices.chunks_exact(3).remainder());
            kept
        })
        .collect()
}

/// The three corners of a triangle, when they exist and are finite.
fn corners(mesh: &MeshInput<'_>, t: &[u32]) -> Option<[Vec3; 3]> {
    let mut v = [Vec3::ZERO; 3];
    for k in 0..3 {
        v[k] = *mesh.positions.get(t[k] as usize)?;
        if !v[k].is_finite() {
            return None;
        }
    }
    Some(v)
}

/// The lowest surface under each cell of an XZ grid over the scene.
struct Grounds {
    min_x: f32,
    min_z: f32,
    cell: f32,
    nx: usize,
    nz: usize,
    /// Per cell (x fastest), the lowest y of any triangle over it; +∞ for none.
    ground: Vec<f32>,
    /// Per cell, the standing level (see the module docs), neighbours included.
    stand: Vec<f32>,
}

impl Grounds {
    fn build(meshes: &[MeshInput<'_>], margin_m: f32) -> Option<Grounds> {
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for mesh in meshes {
            for t in mesh.indices.chunks_exact(3) {
                if let Some(v) = corners(mesh, t) {
                    for p in v {
                        lo = lo.min(p);
                        hi = hi.max(p);
                    }
                }
            }
        }
        if !(lo.x <= hi.x && lo.z <= hi.z) {
            return None;
        }
        let span = (hi.x - lo.x).max(hi.z - lo.z);
        let cell = CELL_M.max(span / MAX_CELLS_PER_AXIS as f32 * 1.0001);
        let count = |extent: f32| ((extent / cell).floor() as usize + 1).min(MAX_CELLS_PER_AXIS);
        let (nx, nz) = (count(hi.x - lo.x), count(hi.z - lo.z));
        let mut grid = Grounds {
            min_x: lo.x,
            min_z: lo.z,
            cell,
            nx,
            nz,
            ground: vec![f32::INFINITY; nx * nz],
            stand: Vec::new(),
        };
        let mut ground = std::mem::take(&mut grid.ground);
        for mesh in meshes {
            for t in mesh.indices.chunks_exact(3) {
                if let Some(v) = corners(mesh, t) {
                    grid.each_cell(&v, |cell, low, _| ground[cell] = ground[cell].min(low));
                }
            }
        }
        grid.ground = ground;
        // The highest standable point within the margin over each cell's ground.
        let mut top = grid.ground.clone();
        for mesh in meshes {
            for t in mesh.indices.chunks_exact(3) {
                let Some(v) = corners(mesh, t) else { continue };
                let n = (v[1] - v[0]).cross(v[2] - v[0]);
                let length = n.length();
                if !(length > 0.0 && (n.y / length).abs() > STANDABLE_NORMAL_Y) {
                    continue;
                }
                grid.each_cell(&v, |cell, low, high| {
                    let reach = grid.ground[cell] + margin_m;
                    if low <= reach {
                        top[cell] = top[cell].max(high.min(reach));
                    }
                });
            }
        }
        // Neighbours included, so that a body at the edge of a raised cell is covered.
        grid.stand = top.clone();
        for iz in 0..nz {
            for ix in 0..nx {
                let mut best = f32::NEG_INFINITY;
                for jz in iz.saturating_sub(1)..(iz + 2).min(nz) {
                    for jx in ix.saturating_sub(1)..(ix + 2).min(nx) {
                        let t = top[jz * nx + jx];
                        if t.is_finite() {
                            best = best.max(t);
                        }
                    }
                }
                grid.stand[iz * nx + ix] = best;
            }
        }
        Some(grid)
    }

    /// Calls `f(cell, lowest y, highest y of the triangle over that cell)` for every
    /// cell whose column the triangle (clipped exactly in XZ) meets, boundaries included.
    fn each_cell(&self, v: &[Vec3; 3], mut f: impl FnMut(usize, f32, f32)) {
        let cell_of = |c: f32, min: f32, n: usize| {
            (((c - min) / self.cell).floor().max(0.0) as usize).min(n - 1)
        };
        let (x0, x1) = (
            cell_of(v[0].x.min(v[1].x).min(v[2].x), self.min_x, self.nx),
            cell_of(v[0].x.max(v[1].x).max(v[2].x), self.min_x, self.nx),
        );
        let (z0, z1) = (
            cell_of(v[0].z.min(v[1].z).min(v[2].z), self.min_z, self.nz),
            cell_of(v[0].z.max(v[1].z).max(v[2].z), self.min_z, self.nz),
        );
        if x0 == x1 && z0 == z1 {
            f(
                z0 * self.nx + x0,
                v[0].y.min(v[1].y).min(v[2].y),
                v[0].y.max(v[1].y).max(v[2].y),
            );
            return;
        }
        for iz in z0..=z1 {
            for ix in x0..=x1 {
                // The first and last cells reach to ±∞, so a triangle on the grid's
                // rounding edge is never lost.
                let edge = |i: usize, n: usize, min: f32| {
                    let a = if i == 0 {
                        f32::NEG_INFINITY
                    } else {
                        min + i as f32 * self.cell
                    };
                    let b = if i + 1 == n {
                        f32::INFINITY
                    } else {
                        min + (i + 1) as f32 * self.cell
                    };
                    (a, b)
                };
                let (ax, bx) = edge(ix, self.nx, self.min_x);
                let (az, bz) = edge(iz, self.nz, self.min_z);
                if let Some((low, high)) = clipped_range(v, ax, bx, az, bz) {
                    f(iz * self.nx + ix, low, high);
                }
            }
        }
    }
}

/// The lowest and highest y of the triangle's part over the rectangle `[ax, bx] × [az,
/// bz]` in XZ (Sutherland–Hodgman; y is linear over the triangle, so both are corners of
/// the clipped polygon); `None` when the triangle's projection misses it.
fn clipped_range(v: &[Vec3; 3], ax: f32, bx: f32, az: f32, bz: f32) -> Option<(f32, f32)> {
    let mut poly: Vec<Vec3> = v.to_vec();
    let mut next = Vec::with_capacity(8);
    // (axis, bound, keep the side >= bound)
    let planes = [(0, ax, true), (0, bx, false), (2, az, true), (2, bz, false)];
    for (axis, bound, above) in planes {
        if !bound.is_finite() {
            continue;
        }
        let inside = |p: &Vec3| {
            let c = if axis == 0 { p.x } else { p.z };
            if above {
                c >= bound
            } else {
                c <= bound
            }
        };
        next.clear();
        for i in 0..poly.len() {
            let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
            let (pin, qin) = (inside(&p), inside(&q));
            if pin {
                next.push(p);
            }
            if pin != qin {
                let (pc, qc) = if axis == 0 { (p.x, q.x) } else { (p.z, q.z) };
                let s = ((bound - pc) / (qc - pc)).clamp(0.0, 1.0);
                next.push(p + (q - p) * s);
            }
        }
        std::mem::swap(&mut poly, &mut next);
        if poly.is_empty() {
            return None;
        }
    }
    let low = poly.iter().map(|p| p.y).reduce(f32::min)?;
    let high = poly.iter().map(|p| p.y).reduce(f32::max)?;
    Some((low, high))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quad's two triangles.
    const QUAD: [u32; 6] = [0, 1, 2, 0, 2, 3];

    fn quad(corners: [[f32; 3]; 4]) -> Vec<Vec3> {
        corners.iter().map(|&c| Vec3::from_array(c)).collect()
    }

    fn kept(meshes: &[Vec<Vec3>], height_limit_m: f32, margin_m: f32) -> Vec<usize> {
        let inputs: Vec<MeshInput<'_>> = meshes
            .iter()
            .map(|p| MeshInput {
                positions: p,
                indices: &QUAD,
            })
            .collect();
        reachable(&inputs, height_limit_m, margin_m)
            .iter()
            .map(|t| t.len() / 3)
            .collect()
    }

    #[test]
    fn walls_stay_roofs_and_canopies_go_parapets_stay() {
        let lawn = quad([
            [-20.0, 0.0, -20.0],
            [20.0, 0.0, -20.0],
            [20.0, 0.0, 20.0],
            [-20.0, 0.0, 20.0],
        ]);
        // A wall from the ground to 10 m along x = 5.
        let wall = quad([
            [5.0, 0.0, -5.0],
            [5.0, 0.0, 5.0],
            [5.0, 10.0, 5.0],
            [5.0, 10.0, -5.0],
        ]);
        // A flat roof at 8 m over the wall.
        let roof = quad([
            [-5.0, 8.0, -5.0],
            [5.0, 8.0, -5.0],
            [5.0, 8.0, 5.0],
            [-5.0, 8.0, 5.0],
        ]);
        // A tree canopy from 3 to 6 m over the lawn (a slanted quad).
        let canopy = quad([
            [-15.0, 3.0, -15.0],
            [-11.0, 3.0, -15.0],
            [-11.0, 6.0, -11.0],
            [-15.0, 6.0, -11.0],
        ]);
        // A terrace: its deck at 1.5 m over the lawn (its own floor), and a parapet
        // from 1.5 m to 2.6 m on its edge.
        let deck = quad([
            [10.0, 1.5, 10.0],
            [18.0, 1.5, 10.0],
            [18.0, 1.5, 18.0],
            [10.0, 1.5, 18.0],
        ]);
        let parapet = quad([
            [10.0, 1.5, 18.0],
            [18.0, 1.5, 18.0],
            [18.0, 2.6, 18.0],
            [10.0, 2.6, 18.0],
        ]);
        // An awning 3.5 m up over the deck's far corner, and the same over the lawn.
        let awning = quad([
            [16.0, 3.5, 16.0],
            [17.0, 3.5, 16.0],
            [17.0, 3.5, 17.0],
            [16.0, 3.5, 17.0],
        ]);
        let lawn_awning = quad([
            [-16.0, 3.5, 16.0],
            [-15.0, 3.5, 16.0],
            [-15.0, 3.5, 17.0],
            [-16.0, 3.5, 17.0],
        ]);
        let scene = [lawn, wall, roof, canopy, deck, parapet, awning, lawn_awning];
        assert_eq!(
            kept(&scene, 2.5, 0.0),
            vec![2, 2, 0, 0, 2, 2, 0, 0],
            "band 2.5 m + 0: lawn, wall, deck and parapet kept; roof, canopy, awnings dropped"
        );
        // With the margin, a walker on the 1.5 m deck reaches 1.5 + 2.5 = 4 m: the awning
        // over the deck is kept, the one over the lawn and the canopy (nothing to stand
        // on under them within 2 m) are not.
        assert_eq!(kept(&scene, 2.5, MARGIN_M), vec![2, 2, 0, 0, 2, 2, 2, 0]);
    }

    #[test]
    fn standing_reaches_into_the_neighbouring_cells_and_ignores_winding() {
        let lawn = quad([
            [-20.0, 0.0, -20.0],
            [20.0, 0.0, -20.0],
            [20.0, 0.0, 20.0],
            [-20.0, 0.0, 20.0],
        ]);
        // A 1.5 m deck over x in [0, 1] wound downwards, and a sign 3.5 m up over x in
        // [2.5, 3] (the next cell but within a body of the deck's cell's neighbour).
        let deck = quad([
            [0.0, 1.5, 0.0],
            [0.0, 1.5, 1.0],
            [1.0, 1.5, 1.0],
            [1.0, 1.5, 0.0],
        ]);
        let sign = quad([
            [2.5, 3.5, 0.0],
            [3.0, 3.5, 0.0],
            [3.0, 3.5, 1.0],
            [2.5, 3.5, 1.0],
        ]);
        let far = quad([
            [9.0, 3.5, 0.0],
            [9.5, 3.5, 0.0],
            [9.5, 3.5, 1.0],
            [9.0, 3.5, 1.0],
        ]);
        assert_eq!(
            kept(&[lawn, deck, sign, far], 2.5, MARGIN_M),
            vec![2, 2, 2, 0]
        );
    }

    #[test]
    fn a_hillside_wall_uses_the_ground_under_it() {
        // A ramp from y = 0 at x = 0 to y = 10 at x = 20, and a wall standing on its top
        // end from 10 to 13 m: the ground there is 9..10 m, not the ramp's foot.
        let ramp = quad([
            [0.0, 0.0, -2.0],
            [20.0, 10.0, -2.0],
            [20.0, 10.0, 2.0],
            [0.0, 0.0, 2.0],
        ]);
        let wall = quad([
            [19.0, 9.5, -2.0],
            [19.0, 9.5, 2.0],
            [19.0, 13.0, 2.0],
            [19.0, 13.0, -2.0],
        ]);
        let roof = quad([
            [15.0, 16.0, -2.0],
            [19.0, 16.0, -2.0],
            [19.0, 16.0, 2.0],
            [15.0, 16.0, 2.0],
        ]);
        assert_eq!(
            kept(&[ramp.clone(), wall.clone(), roof.clone()], 2.5, 0.0),
            vec![2, 2, 0]
        );
        // The ramp is standable: within 2 m over each cell's ground, so the band there
        // is H_r + 2 m at most, still below the roof.
        assert_eq!(
            kept(&[ramp.clone(), wall.clone(), roof.clone()], 2.5, MARGIN_M),
            vec![2, 2, 0]
        );
    }

    #[test]
    fn a_floating_object_is_its_own_ground_and_bad_triangles_pass() {
        let alone = quad([
            [0.0, 50.0, 0.0],
            [1.0, 50.0, 0.0],
            [1.0, 50.0, 1.0],
            [0.0, 50.0, 1.0],
        ]);
        let bad = vec![Vec3::new(f32::NAN, 0.0, 0.0); 4];
        assert_eq!(kept(&[alone, bad], 2.5, MARGIN_M), vec![2, 2]);
    }
}
