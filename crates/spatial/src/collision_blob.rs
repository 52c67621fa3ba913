//! The collision index as a compact little-endian blob, for the viewer to download.

use meshwalk_geom::Vec3;

use crate::blob::{BlobError, Reader, Writer};
use crate::bvh::{checked_depth, BvhNode};
use crate::grid::{Column, Grid, MAX_COLUMN_LAYERS, MAX_LAYERS};
use crate::CollisionIndex;

const MAGIC: &[u8; 4] = b"MWCI";
/// 2: shared vertices and indexed triangles; one fixed-size record per grid column.
const VERSION: u32 = 2;

impl CollisionIndex {
    /// The blob: `"MWCI"`, version 2, bounds, H_r; vertex positions (3 × f32);
    /// triangles (3 × u32 vertex indices) and their input ids; object starts; BVH nodes
    /// (bounds, first, count); the grid (origin, cell width, cell height, nx, nz, ny, wide, stride, `nx · nz ·
    /// stride` column-record words, triangle references). All little-endian, u32
    /// counts before each array.
    #[must_use]
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer::header(MAGIC, VERSION);
        w.aabb(&self.bounds);
        w.f32(self.height_limit);
        w.u32(self.positions.len() as u32);
        for &p in &self.positions {
            w.vec3(p);
        }
        w.u32(self.tris.len() as u32);
        for t in &self.tris {
            for &v in t {
                w.u32(v);
            }
        }
        for &id in &self.tri_ids {
            w.u32(id);
        }
        w.u32(self.object_starts.len() as u32);
        for &s in &self.object_starts {
            w.u32(s);
        }
        w.u32(self.bvh.len() as u32);
        for n in &self.bvh {
            w.aabb(&n.bounds);
            w.u32(n.first);
            w.u32(n.count);
        }
        let g = &self.grid;
        w.vec3(g.origin);
        w.f32(g.cell);
        w.f32(g.layer);
        w.u32(g.nx);
        w.u32(g.nz);
        w.u32(g.ny);
        w.u32(g.wide as u32);
        w.u32(g.stride);
        for &word in &g.table {
            w.u32(word);
        }
        w.u32(g.refs.len() as u32);
        for &r in &g.refs {
            w.u32(r);
        }
        w.bytes
    }

    /// Reads a blob written by [`CollisionIndex::to_bytes`], checking every count,
    /// index and range, so that no query on the result can go out of bounds or loop.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, BlobError> {
        let corrupt = |m| Err(BlobError::Corrupt(m));
        let mut r = Reader::header(bytes, MAGIC, "collision index", VERSION)?;
        let bounds = r.aabb()?;
        let height_limit = r.f32()?;
        if height_limit <= 0.0 {
            return corrupt("height limit not positive");
        }
        let nv = r.u32()? as usize;
        r.expect_records(nv, 12)?;
        let mut positions = Vec::with_capacity(nv);
        for _ in 0..nv {
            positions.push(r.vec3()?);
        }
        let n = r.u32()? as usize;
        r.expect_records(n, 16)?;
        let mut tris = Vec::with_capacity(n);
        for _ in 0..n {
            let t = [r.u32()?, r.u32()?, r.u32()?];
            if t.iter().any(|&v| v as usize >= nv) {
                return corrupt("triangle vertex out of range");
            }
            tris.push(t);
        }
        let mut tri_ids = Vec::with_capacity(n);
        for _ in 0..n {
            tri_ids.push(r.u32()?);
        }
        let m = r.u32()? as usize;
        r.expect_records(m, 4)?;
        let mut object_starts = Vec::with_capacity(m);
        for _ in 0..m {
            object_starts.push(r.u32()?);
        }
        if object_starts.first() != Some(&0) || object_starts.windows(2).any(|w| w[0] > w[1]) {
            return corrupt("object starts not increasing from 0");
        }
        let total = *object_starts.last().unwrap_or(&0);
        if tri_ids.iter().any(|&id| id >= total) {
            return corrupt("triangle id beyond the objects");
        }
        let nodes = r.u32()? as usize;
        r.expect_records(nodes, 32)?;
        let mut bvh = Vec::with_capacity(nodes);
        for _ in 0..nodes {
            bvh.push(BvhNode {
                bounds: r.aabb()?,
                first: r.u32()?,
                count: r.u32()?,
            });
        }
        let bvh_ok = if n == 0 {
            bvh.len() == 1
        } else {
            checked_depth(&bvh, n).is_some()
        };
        if !bvh_ok {
            return corrupt("BVH structure");
        }
        let origin: Vec3 = r.vec3()?;
        let cell = r.f32()?;
        let layer = r.f32()?;
        let (nx, nz, ny) = (r.u32()?, r.u32()?, r.u32()?);
        let (wide, stride) = (r.u32()?, r.u32()?);
        if wide > 1 {
            return corrupt("grid layout flag");
        }
        let wide = wide == 1;
        if cell <= 0.0 || layer <= 0.0 || nx == 0 || nz == 0 || ny == 0 || ny >= MAX_LAYERS {
            return corrupt("grid dimensions");
        }
        if !(2..=MAX_COLUMN_LAYERS + 2).contains(&stride) {
            return corrupt("grid column stride");
        }
        let size = bounds.size();
        let expected = |extent: f32, edge: f32| (extent * (1.0 / edge)).floor() as u64 + 1;
        if (nx as u64, nz as u64, ny as u64)
            != (
                expected(size.x, cell),
                expected(size.z, cell),
                expected(size.y, layer),
            )
        {
            return corrupt("grid dimensions do not match the bounds");
        }
        let words = (nx as usize)
            .checked_mul(nz as usize)
            .and_then(|c| c.checked_mul(stride as usize))
            .ok_or(BlobError::Corrupt("grid dimensions overflow"))?;
        r.expect_records(words, 4)?;
        let mut table = Vec::with_capacity(words);
        for _ in 0..words {
            table.push(r.u32()?);
        }
        let refs_len = r.u32()? as usize;
        r.expect_records(refs_len, 4)?;
        let mut refs = Vec::with_capacity(refs_len);
        for _ in 0..refs_len {
            refs.push(r.u32()?);
        }
        r.finish()?;
        let layer_capacity = if wide { stride - 2 } else { 2 * (stride - 2) };
        let grid = Grid {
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
        };
        for rec in grid.table.chunks_exact(stride as usize) {
            let col = Column::unpack(rec[0]);
            if col.pack() != rec[0]
                || col.layers > layer_capacity
                || col.base_layer + col.layers > ny
                || (col.layers == 0 && !col.complete)
            {
                return corrupt("grid column");
            }
            let mut end = rec[1] as usize;
            for k in 0..col.layers as usize {
                let range = grid.cell_range(rec, k);
                if range.start != end || range.end < range.start || range.end > grid.refs.len() {
                    return corrupt("grid cell offsets");
                }
                end = range.end;
            }
        }
        if grid.refs.iter().any(|&t| t as usize >= n) {
            return corrupt("cell references a missing triangle");
        }
        Ok(CollisionIndex {
            bounds,
            height_limit,
            positions,
            tris,
            tri_ids,
            object_starts,
            bvh,
            grid,
        })
    }
}
