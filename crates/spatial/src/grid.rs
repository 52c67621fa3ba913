//! The paper's height-limited collision cells (§3.2).
//!
//! Space is cut into boxes `cell` wide in x and z and `layer` tall (flatter than wide,
//! since a walker's segments are horizontal); a *column* is the stack of cells over one
//! (x, z) square. A walker of eye height H_p cannot touch what is far above the ground,
//! so in each column cells exist only from the column's ground (the lowest point of any
//! triangle over it) up to H_r = max(H_p, H_o) above it: tall buildings produce few
//! cells. A column whose triangles all lie within its cells is *complete* — a query
//! anywhere in it is answered here; in an incomplete column a query that climbs above
//! the cells is answered by the BVH instead (a walker on the stairs of a tower), so the
//! height limit saves memory without ever missing a wall.
//!
//! A triangle is stored in every cell it overlaps: the paper's three-axis projection
//! test first, then the exact separating-axis test (in 2-D for a triangle lying in a
//! coordinate plane; a corner inside the cell settles it at once), against the cell
//! grown by a small
//! margin so that a segment crossing a cell corner, which float rounding may walk past,
//! still meets the triangle in a cell it visits.
//!
//! # Layout
//!
//! One fixed-size record of `stride` u32 per column, so that finding a cell's triangles
//! costs one memory access before the triangle references themselves: a header
//! (`base_layer | layers << 20 | complete << 31`), the column's first offset into
//! `refs`, then the end of each layer's references relative to it as u16, two to a
//! word (layers past the column's own repeat its end). A grid where some column holds
//! 2^16 references or more is *wide*: u32 absolute ends, cell `k` holding
//! `refs[rec[1 + k] .. rec[2 + k]]`.

use meshwalk_geom::{
    triangle_aabb_projections_overlap, triangle_intersects_aabb, Aabb, Triangle, Vec3,
};

/// Margin around each cell, as a fraction of its edge, when assigning triangles.
const CELL_MARGIN: f32 = 1e-3;
/// Most layers a grid may have (20 bits of the column header).
pub(crate) const MAX_LAYERS: u32 = 1 << 20;
/// Most layers one column may have (11 bits of the column header).
pub(crate) const MAX_COLUMN_LAYERS: u32 = (1 << 11) - 1;

/// A column's header, unpacked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Column {
    /// Global layer of the lowest cell.
    pub base_layer: u32,
    /// Number of cells (0 for a column over nothing).
    pub layers: u32,
    /// Every triangle over the column lies within its cells.
    pub complete: bool,
}

impl Column {
    #[inline]
    pub fn unpack(h: u32) -> Column {
        Column {
            base_layer: h & (MAX_LAYERS - 1),
            layers: (h >> 20) & MAX_COLUMN_LAYERS,
            complete: h >> 31 != 0,
        }
    }

    pub fn pack(&self) -> u32 {
        self.base_layer | (self.layers << 20) | (u32::from(self.complete) << 31)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Grid {
    pub origin: Vec3,
    /// Edge of a cell in x and z.
    pub cell: f32,
    /// Height of a cell (a layer).
    pub layer: f32,
    /// `1 / (cell, layer, cell)`, kept so that a query divides nothing.
    pub inv_size: Vec3,
    pub nx: u32,
    pub nz: u32,
    /// Layers from `origin.y` to the top of the scene.
    pub ny: u32,
    /// Column records hold u32 offsets (else u16 ones relative to the column's start).
    pub wide: bool,
    /// u32 per column record.
    pub stride: u32,
    /// `nx · nz` column records, row by row in z.
    pub table: Vec<u32>,
    pub refs: Vec<u32>,
}

/// What a grid walk concluded.
pub(crate) enum GridWalk {
    /// The grid answered; the hit, if any, is in the caller's `best`.
    Answered,
    /// The segment climbs above the cells of an incomplete column.
    LeftBand,
}

/// Exact overlap (touching counts, rounding errs towards overlap) of a box and a
/// triangle lying in the plane `axis` = constant, when their projections on the three
/// axes overlap: what separating axes remain are the triangle's edge normals in that
/// plane.
fn flat_triangle_overlaps(tri: &Triangle, axis: usize, b: &Aabb) -> bool {
    let (i, j) = match axis {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    let c = b.center();
    let h = (b.max - b.min) * 0.5;
    let v = [tri.a, tri.b, tri.c].map(|p| (p[i] - c[i], p[j] - c[j]));
    for k in 0..3 {
        let (p, q) = (v[k], v[(k + 1) % 3]);
        let n = (q.1 - p.1, p.0 - q.0);
        let r = h[i] * n.0.abs() + h[j] * n.1.abs();
        let d = v.map(|w| w.0 * n.0 + w.1 * n.1);
        let lo = d[0].min(d[1]).min(d[2]);
        let hi = d[0].max(d[1]).max(d[2]);
        let slack = 1e-6 * (r + lo.abs().max(hi.abs()));
        if lo > r + slack || hi < -r - slack {
            return false;
        }
    }
    true
}

impl Grid {
    /// Indexes the triangles (`corners(i)` for `i < count`) in cells up to
    /// `height_limit` above each column's ground.
    pub fn build(
        count: usize,
        corners: impl Fn(usize) -> [Vec3; 3],
        bounds: &Aabb,
        cell: f32,
        layer: f32,
        height_limit: f32,
    ) -> Grid {
        let origin = bounds.min;
        let size = bounds.size();
        let inv = 1.0 / cell;
        let inv_layer = 1.0 / layer;
        let nx = ((size.x * inv).floor() as u32 + 1).max(1);
        let nz = ((size.z * inv).floor() as u32 + 1).max(1);
        let ny = ((size.y * inv_layer).floor() as u32 + 1).clamp(1, MAX_LAYERS - 1);
        let range = |lo: f32, hi: f32, n: u32, o: f32, inv: f32| {
            // Truncation of a non-negative number is its floor (and libm's floorf is a
            // call on baseline x86-64).
            let a = ((((lo - o) * inv - CELL_MARGIN).max(0.0)) as u32).min(n - 1);
            let b = ((((hi - o) * inv + CELL_MARGIN).max(0.0)) as u32).min(n - 1);
            (a, b)
        };
        let col_range = |lo: f32, hi: f32, n: u32, o: f32| range(lo, hi, n, o, inv);
        let ncols = (nx as usize) * (nz as usize);
        let mut ground = vec![f32::INFINITY; ncols];
        let mut top = vec![f32::NEG_INFINITY; ncols];
        for i in 0..count {
            let t = corners(i);
            let b = Aabb::new(t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2]));
            let (x0, x1) = col_range(b.min.x, b.max.x, nx, origin.x);
            let (z0, z1) = col_range(b.min.z, b.max.z, nz, origin.z);
            for z in z0..=z1 {
                let row = z as usize * nx as usize;
                for c in row + x0 as usize..=row + x1 as usize {
                    ground[c] = ground[c].min(b.min.y);
                    top[c] = top[c].max(b.max.y);
                }
            }
        }
        let layer_of = |y: f32| ((((y - origin.y) * inv_layer).max(0.0)) as u32).min(ny - 1);
        let mut columns = Vec::with_capacity(ncols);
        let mut most = 0u32;
        for c in 0..ncols {
            if ground[c] > top[c] {
                columns.push(Column {
                    base_layer: 0,
                    layers: 0,
                    complete: true,
                });
                continue;
            }
            let base = layer_of(ground[c] - CELL_MARGIN * layer);
            let limit = layer_of(ground[c] + height_limit)
                .min(base + MAX_COLUMN_LAYERS - 1)
                .max(base);
            let highest = layer_of(top[c] + CELL_MARGIN * layer);
            let last = limit.min(highest);
            let layers = last - base + 1;
            most = most.max(layers);
            columns.push(Column {
                base_layer: base,
                layers,
                complete: highest <= last,
            });
        }
        drop((ground, top));
        let step = Vec3::new(cell, layer, cell);
        let margin = step * CELL_MARGIN;
        let for_each_cell = |i: usize, f: &mut dyn FnMut(usize, u32)| {
            let t = corners(i);
            let tri = Triangle::new(t[0], t[1], t[2]);
            let b = &Aabb::new(t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2]));
            let (x0, x1) = col_range(b.min.x, b.max.x, nx, origin.x);
            let (z0, z1) = col_range(b.min.z, b.max.z, nz, origin.z);
            let (y0, y1) = range(b.min.y, b.max.y, ny, origin.y, inv_layer);
            let single = x0 == x1 && z0 == z1 && y0 == y1;
            // A triangle in a coordinate plane (the city's walls, floors and roofs) needs
            // only the 2-D test in that plane.
            let flat = (0..3).find(|&a| b.min[a] == b.max[a]);
            for z in z0..=z1 {
                for x in x0..=x1 {
                    let c = z as usize * nx as usize + x as usize;
                    let col = columns[c];
                    if col.layers == 0 {
                        continue;
                    }
                    let lo = y0.max(col.base_layer);
                    let hi = y1.min(col.base_layer + col.layers - 1);
                    for y in lo..=hi {
                        let keep = single || {
                            let min = origin + Vec3::new(x as f32, y as f32, z as f32) * step;
                            let cell_box = Aabb::new(min - margin, min + step + margin);
                            // A corner inside the cell settles it without the SAT.
                            cell_box.contains_point(tri.a)
                                || cell_box.contains_point(tri.b)
                                || cell_box.contains_point(tri.c)
                                || match flat {
                                    Some(axis) => {
                                        triangle_aabb_projections_overlap(&tri, &cell_box)
                                            && flat_triangle_overlaps(&tri, axis, &cell_box)
                                    }
                                    None => {
                                        triangle_aabb_projections_overlap(&tri, &cell_box)
                                            && triangle_intersects_aabb(&tri, &cell_box)
                                    }
                                }
                        };
                        if keep {
                            f(c, y - col.base_layer);
                        }
                    }
                }
            }
        };
        // (cell, triangle) pairs — cell as column · most + layer — then a counting sort.
        let most_us = most.max(1) as usize;
        let mut pairs: Vec<(u32, u32)> = Vec::with_capacity(count);
        for i in 0..count {
            for_each_cell(i, &mut |c, k| {
                pairs.push(((c * most_us + k as usize) as u32, i as u32));
            });
        }
        let mut starts = vec![0u32; ncols * most_us + 1];
        for &(cell, _) in &pairs {
            starts[cell as usize + 1] += 1;
        }
        for i in 1..starts.len() {
            starts[i] += starts[i - 1];
        }
        let total = starts[ncols * most_us];
        let mut refs = vec![0u32; total as usize];
        let mut cursor = starts.clone();
        for &(cell, t) in &pairs {
            let at = &mut cursor[cell as usize];
            refs[*at as usize] = t;
            *at += 1;
        }
        drop((pairs, cursor));
        // Column records: narrow (u16 ends relative to the column's start, two to a
        // word) unless some column holds 2^16 references or more.
        let wide = (0..ncols).any(|c| starts[(c + 1) * most_us] - starts[c * most_us] > 0xffff);
        let stride = if wide { most + 2 } else { 2 + most.div_ceil(2) };
        let mut table = vec![0u32; ncols * stride as usize];
        for (c, col) in columns.iter().enumerate() {
            let rec = &mut table[c * stride as usize..(c + 1) * stride as usize];
            let first = starts[c * most_us];
            rec[0] = col.pack();
            rec[1] = first;
            for k in 0..most as usize {
                // Layers past the column's own repeat its end.
                let end = starts[c * most_us + k.min(col.layers.max(1) as usize - 1) + 1];
                let end = if col.layers == 0 { first } else { end };
                if wide {
                    rec[2 + k] = end;
                } else {
                    rec[2 + k / 2] |= (end - first) << (16 * (k % 2));
                }
            }
        }
        Grid {
            origin,
            cell,
            layer,
            inv_size: Vec3::new(cell, layer, cell).recip(),
            nx,
            nz,
            ny,
            wide,
            stride,
            table,
            refs,
        }
    }

    /// The references of layer `k` (< its layer count) of the column record `rec`.
    #[inline]
    pub fn cell_range(&self, rec: &[u32], k: usize) -> std::ops::Range<usize> {
        if self.wide {
            rec[1 + k] as usize..rec[2 + k] as usize
        } else {
            let first = rec[1] as usize;
            let end = |k: usize| ((rec[2 + k / 2] >> (16 * (k % 2))) & 0xffff) as usize;
            let begin = if k == 0 { 0 } else { end(k - 1) };
            first + begin..first + end(k)
        }
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.table
            .chunks_exact(self.stride as usize)
            .map(|r| Column::unpack(r[0]).layers as usize)
            .sum()
    }

    /// Calls `visit` with the triangles of each cell overlapping the box `lo ..= hi`
    /// (clamped to the grid); false, having visited nothing, when part of the box is
    /// above the cells of an incomplete column (the grid cannot answer there).
    pub fn visit_box(&self, lo: Vec3, hi: Vec3, mut visit: impl FnMut(&[u32])) -> bool {
        let a = ((lo - self.origin) * self.inv_size).max(Vec3::ZERO);
        let b = ((hi - self.origin) * self.inv_size).max(Vec3::ZERO);
        let (x0, x1) = ((a.x as u32).min(self.nx - 1), (b.x as u32).min(self.nx - 1));
        let (y0, y1) = ((a.y as u32).min(self.ny - 1), (b.y as u32).min(self.ny - 1));
        let (z0, z1) = ((a.z as u32).min(self.nz - 1), (b.z as u32).min(self.nz - 1));
        let stride = self.stride as usize;
        for pass in 0..2 {
            for z in z0..=z1 {
                for x in x0..=x1 {
                    let c = (z as usize * self.nx as usize + x as usize) * stride;
                    let rec = &self.table[c..c + stride];
                    let col = Column::unpack(rec[0]);
                    if pass == 0 {
                        if !col.complete && y1 >= col.base_layer + col.layers {
                            return false;
                        }
                        continue;
                    }
                    for y in y0..=y1 {
                        let k = y.wrapping_sub(col.base_layer);
                        if k < col.layers {
                            let k = k as usize;
                            visit(&self.refs[self.cell_range(rec, k)]);
                        }
                    }
                }
            }
        }
        true
    }

    /// Walks the cells along `origin + t · delta`, `t ∈ [t_enter, t_exit]` (already
    /// clipped to the scene's bounds), calling `visit` with each cell's triangles;
    /// `visit` returns the parameter of the best hit so far (or `f32::INFINITY`), and the
    /// walk stops once that hit lies before the end of the current cell (3D DDA,
    /// Amanatides–Woo). A segment inside one cell (a walker's step, mostly) skips the
    /// DDA set-up.
    #[inline]
    pub fn walk(
        &self,
        origin: Vec3,
        delta: Vec3,
        t_enter: f32,
        t_exit: f32,
        mut visit: impl FnMut(&[u32]) -> f32,
    ) -> GridWalk {
        let inv_cell = self.inv_size;
        let p = (origin + delta * t_enter - self.origin) * inv_cell;
        let q = (origin + delta * t_exit - self.origin) * inv_cell;
        // Non-negative after clipping up to rounding: truncation is floor.
        let cx = (p.x.max(0.0) as u32).min(self.nx - 1);
        let cy = (p.y.max(0.0) as u32).min(self.ny - 1);
        let cz = (p.z.max(0.0) as u32).min(self.nz - 1);
        let ex = (q.x.max(0.0) as u32).min(self.nx - 1);
        let ey = (q.y.max(0.0) as u32).min(self.ny - 1);
        let ez = (q.z.max(0.0) as u32).min(self.nz - 1);
        let stride = self.stride as usize;
        // The cell's triangles, or `Err` above an incomplete column's cells.
        let cell_refs = |x: u32, y: u32, z: u32| -> Result<&[u32], ()> {
            let c = (z as usize * self.nx as usize + x as usize) * stride;
            let rec = &self.table[c..c + stride];
            let col = Column::unpack(rec[0]);
            let k = y.wrapping_sub(col.base_layer);
            if k < col.layers {
                let k = k as usize;
                Ok(&self.refs[self.cell_range(rec, k)])
            } else if !col.complete && y >= col.base_layer + col.layers {
                Err(())
            } else {
                Ok(&[])
            }
        };
        if (cx, cy, cz) == (ex, ey, ez) {
            return match cell_refs(cx, cy, cz) {
                Ok(tris) => {
                    if !tris.is_empty() {
                        visit(tris);
                    }
                    GridWalk::Answered
                }
                Err(()) => GridWalk::LeftBand,
            };
        }
        let d = delta * inv_cell;
        let axis = |c: u32, p: f32, d: f32| -> (i32, f32, f32) {
            if d > 0.0 {
                (1, t_enter + ((c + 1) as f32 - p) / d, 1.0 / d)
            } else if d < 0.0 {
                (-1, t_enter + (c as f32 - p) / d, -1.0 / d)
            } else {
                (0, f32::INFINITY, f32::INFINITY)
            }
        };
        let (sx, mut nx_t, dx) = axis(cx, p.x, d.x);
        let (sy, mut ny_t, dy) = axis(cy, p.y, d.y);
        let (sz, mut nz_t, dz) = axis(cz, p.z, d.z);
        let (mut x, mut y, mut z) = (cx, cy, cz);
        let mut best = f32::INFINITY;
        loop {
            match cell_refs(x, y, z) {
                Ok(tris) => {
                    if !tris.is_empty() {
                        best = visit(tris);
                    }
                }
                Err(()) => return GridWalk::LeftBand,
            }
            let cell_exit = nx_t.min(ny_t).min(nz_t);
            if best <= cell_exit || cell_exit > t_exit {
                return GridWalk::Answered;
            }
            if nx_t <= ny_t && nx_t <= nz_t {
                x = x.wrapping_add_signed(sx);
                if x >= self.nx {
                    return GridWalk::Answered;
                }
                nx_t += dx;
            } else if ny_t <= nz_t {
                y = y.wrapping_add_signed(sy);
                if y >= self.ny {
                    return GridWalk::Answered;
                }
                ny_t += dy;
            } else {
                z = z.wrapping_add_signed(sz);
                if z >= self.nz {
                    return GridWalk::Answered;
                }
                nz_t += dz;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_test_agrees_with_the_full_separating_axis_test() {
        let mut state = 0x9e37_79b9_u32;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            (state as f32 / u32::MAX as f32) * 3.0 - 1.0
        };
        let b = Aabb::new(Vec3::ZERO, Vec3::ONE);
        let mut overlaps = 0;
        for k in 0..6000 {
            let axis = k % 3;
            let plane = next();
            let mut corner = || {
                let mut p = Vec3::new(next(), next(), next());
                p[axis] = plane;
                p
            };
            let t = Triangle::new(corner(), corner(), corner());
            if !triangle_aabb_projections_overlap(&t, &b) {
                continue;
            }
            let exact = triangle_intersects_aabb(&t, &b);
            assert_eq!(flat_triangle_overlaps(&t, axis, &b), exact, "{t:?}");
            overlaps += exact as u32;
        }
        assert!(overlaps > 300, "{overlaps}");
    }
}
