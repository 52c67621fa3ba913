//! The paper's height-limited collision cells (§3.2).
//!
//! Space is cut into cubes of edge `cell`; a *column* is the stack of cubes over one
//! (x, z) square. A walker of eye height H_p cannot touch what is far above the ground,
//! so in each column cells exist only from the column's ground (the lowest point of any
//! triangle over it) up to H_r = max(H_p, H_o) above it: tall buildings produce few
//! cells. A column whose triangles all lie within its cells is *complete* — a query
//! anywhere in it is answered here; in an incomplete column a query that climbs above
//! the cells is answered by the BVH instead (a walker on the stairs of a tower), so the
//! height limit saves memory without ever missing a wall.
//!
//! A triangle is stored in every cell it overlaps: the paper's three-axis projection
//! test first, then the exact separating-axis test, against the cell grown by a small
//! margin so that a segment crossing a cell corner, which float rounding may walk past,
//! still meets the triangle in a cell it visits.

use meshwalk_geom::{
    triangle_aabb_projections_overlap, triangle_intersects_aabb, Aabb, Triangle, Vec3,
};

/// Margin around each cell, as a fraction of its edge, when assigning triangles.
const CELL_MARGIN: f32 = 1e-3;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Column {
    /// Index of the column's lowest cell in `cell_starts`.
    pub first_cell: u32,
    /// Global layer of the lowest cell.
    pub base_layer: u32,
    /// Number of cells (0 for a column over nothing).
    pub layers: u32,
    /// Every triangle over the column lies within its cells.
    pub complete: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Grid {
    pub origin: Vec3,
    pub cell: f32,
    pub nx: u32,
    pub nz: u32,
    /// Layers from `origin.y` to the top of the scene.
    pub ny: u32,
    pub columns: Vec<Column>,
    /// CSR: the triangles of cell `c` are `refs[cell_starts[c] .. cell_starts[c + 1]]`.
    pub cell_starts: Vec<u32>,
    pub refs: Vec<u32>,
}

/// What a grid walk concluded.
pub(crate) enum GridWalk {
    /// The grid answered; the hit, if any, is in the caller's `best`.
    Answered,
    /// The segment climbs above the cells of an incomplete column.
    LeftBand,
}

impl Grid {
    /// Indexes `tris` in cells up to `height_limit` above each column's ground.
    pub fn build(tris: &[[Vec3; 3]], bounds: &Aabb, cell: f32, height_limit: f32) -> Grid {
        let origin = bounds.min;
        let size = bounds.size();
        let inv = 1.0 / cell;
        let nx = ((size.x * inv).floor() as u32 + 1).max(1);
        let nz = ((size.z * inv).floor() as u32 + 1).max(1);
        let ny = ((size.y * inv).floor() as u32 + 1).max(1);
        let col_range = |lo: f32, hi: f32, n: u32, o: f32| {
            let a = (((lo - o) * inv - CELL_MARGIN).floor().max(0.0) as u32).min(n - 1);
            let b = (((hi - o) * inv + CELL_MARGIN).floor().max(0.0) as u32).min(n - 1);
            (a, b)
        };
        let ncols = (nx * nz) as usize;
        let mut ground = vec![f32::INFINITY; ncols];
        let mut top = vec![f32::NEG_INFINITY; ncols];
        for t in tris {
            let b = Triangle::new(t[0], t[1], t[2]).aabb();
            let (x0, x1) = col_range(b.min.x, b.max.x, nx, origin.x);
            let (z0, z1) = col_range(b.min.z, b.max.z, nz, origin.z);
            for z in z0..=z1 {
                for x in x0..=x1 {
                    let c = (z * nx + x) as usize;
                    ground[c] = ground[c].min(b.min.y);
                    top[c] = top[c].max(b.max.y);
                }
            }
        }
        let layer_of = |y: f32| (((y - origin.y) * inv).floor().max(0.0) as u32).min(ny - 1);
        let mut columns = Vec::with_capacity(ncols);
        let mut cells = 0u32;
        for c in 0..ncols {
            if ground[c] > top[c] {
                columns.push(Column {
                    first_cell: cells,
                    base_layer: 0,
                    layers: 0,
                    complete: true,
                });
                continue;
            }
            let base = layer_of(ground[c] - CELL_MARGIN * cell);
            let limit = layer_of(ground[c] + height_limit);
            let highest = layer_of(top[c] + CELL_MARGIN * cell);
            let last = limit.min(highest);
            columns.push(Column {
                first_cell: cells,
                base_layer: base,
                layers: last - base + 1,
                complete: highest <= last,
            });
            cells += last - base + 1;
        }
        // (cell, triangle) pairs, then a counting sort into CSR.
        let mut pairs: Vec<(u32, u32)> = Vec::with_capacity(tris.len() * 4);
        let margin = Vec3::splat(CELL_MARGIN * cell);
        for (ti, t) in tris.iter().enumerate() {
            let tri = Triangle::new(t[0], t[1], t[2]);
            let b = tri.aabb();
            let (x0, x1) = col_range(b.min.x, b.max.x, nx, origin.x);
            let (z0, z1) = col_range(b.min.z, b.max.z, nz, origin.z);
            let (y0, y1) = col_range(b.min.y, b.max.y, ny, origin.y);
            let single = x0 == x1 && z0 == z1 && y0 == y1;
            for z in z0..=z1 {
                for x in x0..=x1 {
                    let col = columns[(z * nx + x) as usize];
                    let lo = y0.max(col.base_layer);
                    let hi = y1.min(col.base_layer + col.layers.saturating_sub(1));
                    if col.layers == 0 || lo > hi {
                        continue;
                    }
                    for y in lo..=hi {
                        let min = origin + Vec3::new(x as f32, y as f32, z as f32) * cell;
                        let cell_box = Aabb::new(min - margin, min + Vec3::splat(cell) + margin);
                        let keep = single
                            || (triangle_aabb_projections_overlap(&tri, &cell_box)
                                && triangle_intersects_aabb(&tri, &cell_box));
                        if keep {
                            pairs.push((col.first_cell + (y - col.base_layer), ti as u32));
                        }
                    }
                }
            }
        }
        let mut cell_starts = vec![0u32; cells as usize + 1];
        for &(c, _) in &pairs {
            cell_starts[c as usize + 1] += 1;
        }
        for i in 1..cell_starts.len() {
            cell_starts[i] += cell_starts[i - 1];
        }
        let mut fill = cell_starts.clone();
        let mut refs = vec![0u32; pairs.len()];
        for &(c, t) in &pairs {
            refs[fill[c as usize] as usize] = t;
            fill[c as usize] += 1;
        }
        Grid {
            origin,
            cell,
            nx,
            nz,
            ny,
            columns,
            cell_starts,
            refs,
        }
    }

    /// Walks the cells along `origin + t · delta`, `t ∈ [t_enter, t_exit]` (already
    /// clipped to the scene's bounds), calling `visit` with each cell's triangles;
    /// `visit` returns the parameter of the best hit so far (or `f32::INFINITY`), and the
    /// walk stops once that hit lies before the end of the current cell (3D DDA,
    /// Amanatides–Woo).
    pub fn walk(
        &self,
        origin: Vec3,
        delta: Vec3,
        t_enter: f32,
        t_exit: f32,
        mut visit: impl FnMut(&[u32]) -> f32,
    ) -> GridWalk {
        let inv_cell = 1.0 / self.cell;
        let p = (origin + delta * t_enter - self.origin) * inv_cell;
        let n = [self.nx, self.ny, self.nz];
        let mut cell = [0i64; 3];
        let mut step = [0i64; 3];
        let mut t_next = [f32::INFINITY; 3];
        let mut t_step = [f32::INFINITY; 3];
        for a in 0..3 {
            let c = (p[a].floor() as i64).clamp(0, n[a] as i64 - 1);
            cell[a] = c;
            let d = delta[a] * inv_cell;
            if d > 0.0 {
                step[a] = 1;
                t_step[a] = 1.0 / d;
                t_next[a] = t_enter + ((c + 1) as f32 - p[a]) / d;
            } else if d < 0.0 {
                step[a] = -1;
                t_step[a] = -1.0 / d;
                t_next[a] = t_enter + (c as f32 - p[a]) / d;
            }
        }
        let mut best = f32::INFINITY;
        loop {
            let column = &self.columns[(cell[2] as u32 * self.nx + cell[0] as u32) as usize];
            let layer = cell[1] as u32;
            let cell_exit = t_next[0].min(t_next[1]).min(t_next[2]);
            if layer >= column.base_layer && layer < column.base_layer + column.layers {
                let c = (column.first_cell + layer - column.base_layer) as usize;
                let tris =
                    &self.refs[self.cell_starts[c] as usize..self.cell_starts[c + 1] as usize];
                if !tris.is_empty() {
                    best = visit(tris);
                }
            } else if !column.complete && layer >= column.base_layer + column.layers {
                return GridWalk::LeftBand;
            }
            if best <= cell_exit || cell_exit > t_exit {
                return GridWalk::Answered;
            }
            let a = if t_next[0] <= t_next[1] && t_next[0] <= t_next[2] {
                0
            } else if t_next[1] <= t_next[2] {
                1
            } else {
                2
            };
            cell[a] += step[a];
            if cell[a] < 0 || cell[a] >= n[a] as i64 {
                return GridWalk::Answered;
            }
            t_next[a] += t_step[a];
        }
    }
}
