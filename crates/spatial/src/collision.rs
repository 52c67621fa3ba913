//! The collision index of the paper's §3.2 and the queries on it: the first hit along a
//! walker's segment, whether a segment is blocked, and (in `pick`) picking.
//!
//! Built from full-detail geometry, never from a render LOD: a simplified wall may have
//! a gap the walker would slip through.
//!
//! Two structures over the same triangles: the height-limited cell grid
//! ([`grid`](crate::grid)), which answers a walker's short segments by visiting the
//! few cells along them — the paper's point broad phase, the eye's cell found by
//! arithmetic instead of 8 box tests — and a BVH over every triangle, which answers
//! picking rays and any segment that leaves the grid's height band.
//!
//! Both refer to one copy of the triangles: vertex positions (renumbered in BVH order,
//! so that the corners of a leaf's or a cell's triangles sit together) and three u32
//! vertex indices per triangle, in BVH leaf order. A walker query is allocation-free
//! and divides nothing on its usual path (a segment inside the scene's bounds and one
//! cell).

use meshwalk_geom::{moller_trumbore, Aabb, Ray, Segment, Triangle, Vec3};
use thiserror::Error;

use crate::bvh::{self, BvhNode, SlabRay, MAX_BVH_DEPTH};
use crate::grid::{Grid, GridWalk};

/// One object's triangles, in world space.
#[derive(Clone, Copy, Debug)]
pub struct MeshInput<'a> {
    /// World-space vertex positions.
    pub positions: &'a [Vec3],
    /// Three indices per triangle.
    pub indices: &'a [u32],
}

/// How the collision index is built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollisionOptions {
    /// H_p: the walker's eye height above its feet, metres.
    pub eye_height_m: f32,
    /// H_o: the height of the tallest obstacle the walker must collide with, metres.
    pub obstacle_height_m: f32,
    /// Edge of a collision cell in metres; `None` chooses from the triangle sizes.
    pub cell_size_m: Option<f32>,
}

impl Default for CollisionOptions {
    /// A 1.7 m eye and obstacles up to 2.5 m (a door lintel, a bus shelter roof).
    fn default() -> Self {
        CollisionOptions {
            eye_height_m: 1.7,
            obstacle_height_m: 2.5,
            cell_size_m: None,
        }
    }
}

impl CollisionOptions {
    /// H_r = max(H_p, H_o): cells exist only this far above each column's ground.
    #[must_use]
    pub fn height_limit_m(&self) -> f32 {
        self.eye_height_m.max(self.obstacle_height_m)
    }
}

/// Why a collision index could not be built.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum BuildError {
    /// An object's index count is not a multiple of three.
    #[error("object {object}: {count} indices do not make whole triangles")]
    NotTriangles {
        /// Which object.
        object: usize,
        /// How many indices it has.
        count: usize,
    },
    /// An index names a vertex the object does not have.
    #[error("object {object}: index {index} is out of range")]
    IndexOutOfRange {
        /// Which object.
        object: usize,
        /// The bad index.
        index: u32,
    },
    /// A vertex used by a triangle is NaN or infinite.
    #[error("object {object}: a vertex is not finite")]
    NonFiniteVertex {
        /// Which object.
        object: usize,
    },
    /// An option is out of range.
    #[error("collision options out of range: {0}")]
    BadOptions(&'static str),
    /// More triangles than 32-bit ids.
    #[error("too many triangles for 32-bit ids")]
    TooManyTriangles,
}

/// What a query met.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Index of the object in the build input.
    pub object: u32,
    /// Index of the triangle within its object.
    pub triangle: u32,
    /// The point met, world space.
    pub point: Vec3,
    /// Distance from the query's origin to `point`, metres.
    pub distance: f32,
    /// Unit normal of the triangle, turned towards the query's origin.
    pub normal: Vec3,
}

/// The collision and picking index over a scene's full-detail triangles.
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionIndex {
    pub(crate) bounds: Aabb,
    pub(crate) height_limit: f32,
    /// Vertex positions, numbered in order of first use by `tris`.
    pub(crate) positions: Vec<Vec3>,
    /// Triangles in BVH leaf order, as indices into `positions`.
    pub(crate) tris: Vec<[u32; 3]>,
    /// Global input index (objects concatenated) of each triangle.
    pub(crate) tri_ids: Vec<u32>,
    /// Object `i` owns global triangles `object_starts[i] .. object_starts[i + 1]`.
    pub(crate) object_starts: Vec<u32>,
    pub(crate) bvh: Vec<BvhNode>,
    pub(crate) grid: Grid,
}

/// Height of a collision cell over its width (rounded so that H_r is a whole number of
/// layers). Below 1: a walker's segments are
/// horizontal, so a flatter cell holds fewer pieces of the walls it crosses, and the
/// floor falls out of the eye's layer.
const LAYER_RATIO: f32 = 0.4;

/// Cell width over the median triangle's √(2 · area): a cell holds a few pieces of a wall.
const CELL_OVER_TRIANGLE: f32 = 1.2;

/// The smallest cell [`CollisionIndex::build`] chooses, in metres. A model of small
/// triangles (an IFC house: window frames, handrails; median √(2 · area) 5 cm) made 6 cm
/// cells at 0.05, 108 layers of them in the 2.5 m band: 23.2 MB for 21,668 triangles
/// (the site's collision.bin 14.4 MB, most of what a phone loads before it walks). At
/// 0.25 m: 1.16 MB, and a 10 cm walker segment took 519 ns instead of 587 (median of 15
/// interleaved rounds of 20,000 segments near its surfaces, the same hits); at 0.5 m,
/// 0.76 MB and 620 ns. A walker moves a few centimetres a frame, so a cell of a quarter
/// metre still holds only the walls around it.
const MIN_AUTO_CELL_M: f32 = 0.25;

/// Bounds grown by this fraction of their diagonal (and a millimetre) before clipping
/// queries, so that triangles on the boundary are inside.
const BOUNDS_MARGIN: f32 = 1e-4;

impl CollisionIndex {
    /// Indexes the triangles of `objects`; degenerate (zero-area) triangles are left
    /// out, since nothing can collide with them.
    pub fn build(
        objects: &[MeshInput<'_>],
        options: &CollisionOptions,
    ) -> Result<Self, BuildError> {
        let height_limit = options.height_limit_m();
        if !(height_limit.is_finite() && height_limit > 0.0) {
            return Err(BuildError::BadOptions("height limit must be positive"));
        }
        if let Some(c) = options.cell_size_m {
            if !(c.is_finite() && c > 0.0) {
                return Err(BuildError::BadOptions("cell size must be positive"));
            }
        }
        let total_vertices: usize = objects.iter().map(|m| m.positions.len()).sum();
        u32::try_from(total_vertices).map_err(|_| BuildError::TooManyTriangles)?;
        // Global vertex indices (objects' positions concatenated) per kept triangle.
        let mut input_tris: Vec<[u32; 3]> = Vec::new();
        let mut tri_ids = Vec::new();
        let mut object_starts = Vec::with_capacity(objects.len() + 1);
        let mut global = 0usize;
        let mut vertex_base = 0u32;
        let mut all_positions: Vec<Vec3> = Vec::with_capacity(total_vertices);
        for (object, mesh) in objects.iter().enumerate() {
            object_starts.push(u32::try_from(global).map_err(|_| BuildError::TooManyTriangles)?);
            if mesh.indices.len() % 3 != 0 {
                return Err(BuildError::NotTriangles {
                    object,
                    count: mesh.indices.len(),
                });
            }
            all_positions.extend_from_slice(mesh.positions);
            for t in mesh.indices.chunks_exact(3) {
                let mut v = [Vec3::ZERO; 3];
                for k in 0..3 {
                    v[k] =
                        *mesh
                            .positions
                            .get(t[k] as usize)
                            .ok_or(BuildError::IndexOutOfRange {
                                object,
                                index: t[k],
                            })?;
                    if !v[k].is_finite() {
                        return Err(BuildError::NonFiniteVertex { object });
                    }
                }
                if Triangle::new(v[0], v[1], v[2]).scaled_normal() != Vec3::ZERO {
                    input_tris.push([t[0], t[1], t[2]].map(|i| i + vertex_base));
                    tri_ids.push(u32::try_from(global).map_err(|_| BuildError::TooManyTriangles)?);
                }
                global += 1;
            }
            vertex_base += mesh.positions.len() as u32;
        }
        object_starts.push(u32::try_from(global).map_err(|_| BuildError::TooManyTriangles)?);

        let box_of = |i: usize| {
            let [a, b, c] = input_tris[i].map(|v| all_positions[v as usize]);
            Aabb::new(a.min(b).min(c), a.max(b).max(c))
        };
        let (mut bvh, order) = bvh::build(input_tris.len(), box_of);
        let bounds = if input_tris.is_empty() {
            Aabb::EMPTY
        } else {
            bvh[0].bounds
        };
        let bounds = if bounds.is_empty() {
            Aabb::new(Vec3::ZERO, Vec3::ZERO)
        } else {
            let m = Vec3::splat(BOUNDS_MARGIN * bounds.diagonal() + 1e-3);
            Aabb::new(bounds.min - m, bounds.max + m)
        };
        // The cell size from the input order, so that it does not depend on the BVH.
        let cell = options.cell_size_m.unwrap_or_else(|| {
            let corners = |i: usize| input_tris[i].map(|v| all_positions[v as usize]);
            auto_cell_size(input_tris.len(), &corners, &bounds)
        });
        if input_tris.is_empty() {
            bvh[0].bounds = bounds;
        }
        // Triangles in leaf order; vertices renumbered by first use, so that the
        // triangles of a leaf or a cell and their corners sit together in memory.
        let mut renumber = vec![u32::MAX; all_positions.len()];
        let mut positions = Vec::new();
        let tris: Vec<[u32; 3]> = order
            .iter()
            .map(|&i| {
                input_tris[i as usize].map(|v| {
                    let r = &mut renumber[v as usize];
                    if *r == u32::MAX {
                        *r = positions.len() as u32;
                        positions.push(all_positions[v as usize]);
                    }
                    *r
                })
            })
            .collect();
        drop((renumber, all_positions, input_tris));
        let tri_ids: Vec<u32> = order.iter().map(|&i| tri_ids[i as usize]).collect();
        let corners = |i: usize| tris[i].map(|v| positions[v as usize]);
        // A whole number of layers in H_r, so that the cells a column gets do not jump
        // with small changes of the cell size.
        let layers = (height_limit / (cell * LAYER_RATIO)).floor().max(1.0);
        let layer = height_limit / layers;
        let grid = Grid::build(tris.len(), corners, &bounds, cell, layer, height_limit);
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

    /// Number of indexed (non-degenerate) triangles.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    /// The box around every triangle (with a small margin).
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Edge of a collision cell, metres.
    #[must_use]
    pub fn cell_size_m(&self) -> f32 {
        self.grid.cell
    }

    /// H_r: how far above each column's ground cells exist.
    #[must_use]
    pub fn height_limit_m(&self) -> f32 {
        self.height_limit
    }

    /// Number of collision cells and of (cell, triangle) references.
    #[must_use]
    pub fn cell_stats(&self) -> (usize, usize) {
        (self.grid.cell_count(), self.grid.refs.len())
    }

    /// Bytes held by the index's arrays.
    #[must_use]
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        self.positions.len() * size_of::<Vec3>()
            + self.tris.len() * size_of::<[u32; 3]>()
            + self.tri_ids.len() * 4
            + self.object_starts.len() * 4
            + self.bvh.len() * size_of::<BvhNode>()
            + self.grid.table.len() * 4
            + self.grid.refs.len() * 4
    }

    /// The first triangle along `segment` (from `start` towards `end`), if any.
    #[must_use]
    pub fn segment_first_hit(&self, segment: &Segment) -> Option<Hit> {
        let delta = segment.delta();
        let (t, tri) = self.first_along(segment.start, delta, false)?;
        Some(self.hit(segment.start, delta, t, tri))
    }

    /// True when the straight motion from `from` to `to` meets a triangle.
    #[must_use]
    pub fn is_blocked(&self, from: Vec3, to: Vec3) -> bool {
        self.first_along(from, to - from, true).is_some()
    }

    /// Parameter in `[0, 1]` and triangle of the first hit along `origin + t · delta`:
    /// the grid when the segment stays in its height band, the BVH otherwise. With
    /// `any`, the first hit found rather than the nearest.
    pub(crate) fn first_along(&self, origin: Vec3, delta: Vec3, any: bool) -> Option<(f32, u32)> {
        if self.tris.is_empty() || !(origin.is_finite() && delta.is_finite()) {
            return None;
        }
        let (t0, t1) = clip(&self.bounds, origin, delta)?;
        let mut best = (f32::INFINITY, u32::MAX);
        let walk = self.grid.walk(origin, delta, t0, t1, |cell| {
            for &i in cell {
                let t_max = best.0.min(1.0);
                if let Some(h) = moller_trumbore(origin, delta, &self.tri(i), t_max) {
                    if h.t < best.0 || (h.t == best.0 && i < best.1) {
                        best = (h.t, i);
                        if any {
                            return f32::NEG_INFINITY;
                        }
                    }
                }
            }
            best.0
        });
        match walk {
            GridWalk::Answered => (best.1 != u32::MAX).then_some(best),
            GridWalk::LeftBand => self.bvh_first(origin, delta, 1.0, any),
        }
    }

    /// Nearest hit with `t ∈ [0, t_max]` by the BVH.
    pub(crate) fn bvh_first(
        &self,
        origin: Vec3,
        direction: Vec3,
        t_max: f32,
        any: bool,
    ) -> Option<(f32, u32)> {
        if self.tris.is_empty() {
            return None;
        }
        let ray = SlabRay::new(origin, direction);
        let mut best = (t_max, u32::MAX);
        let mut stack = [0u32; MAX_BVH_DEPTH + 2];
        let mut top = 0usize;
        let mut node = 0usize;
        loop {
            let n = &self.bvh[node];
            if n.count > 0 {
                for i in n.first..n.first + n.count {
                    if let Some(h) = moller_trumbore(origin, direction, &self.tri(i), best.0) {
                        if h.t < best.0 || best.1 == u32::MAX || (h.t == best.0 && i < best.1) {
                            best = (h.t, i);
                            if any {
                                return Some(best);
                            }
                        }
                    }
                }
            } else {
                let (l, r) = (n.first as usize, n.first as usize + 1);
                let tl = ray.enter(&self.bvh[l].bounds, best.0);
                let tr = ray.enter(&self.bvh[r].bounds, best.0);
                match (tl, tr) {
                    (Some(a), Some(b)) => {
                        let (near, far) = if a <= b { (l, r) } else { (r, l) };
                        stack[top] = far as u32;
                        top += 1;
                        node = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node = l;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = r;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop the next subtree still reachable before the best hit.
            loop {
                if top == 0 {
                    return (best.1 != u32::MAX).then_some(best);
                }
                top -= 1;
                let candidate = stack[top] as usize;
                if ray.enter(&self.bvh[candidate].bounds, best.0).is_some() {
                    node = candidate;
                    break;
                }
            }
        }
    }

    /// The wall nearest to `p` within `radius`: the distance to its closest point and
    /// the horizontal unit direction from that point to `p`, for triangles steeper than
    /// 60° (walls, not floors or ceilings). From the grid's cells around `p` in its
    /// layer; `None`
    /// where the grid does not reach (above an incomplete column's cells), `Some(None)`
    /// when no wall is that near.
    pub(crate) fn nearest_wall(&self, p: Vec3, radius: f32) -> Option<Option<(f32, Vec3)>> {
        if self.tris.is_empty() || !p.is_finite() {
            return Some(None);
        }
        let r = Vec3::splat(radius);
        let (lo, hi) = (p - r, p + r);
        let mut best: Option<(f32, Vec3)> = None;
        // The cells of the eye's own layer: a wall's closest point is level with it.
        let flat = Vec3::new(radius, 0.0, radius);
        let answered = self.grid.visit_box(p - flat, p + flat, |cell| {
            for &i in cell {
                let t = self.tri(i);
                let (tmin, tmax) = (t.a.min(t.b).min(t.c), t.a.max(t.b).max(t.c));
                if !(tmin.cmple(hi).all() && tmax.cmpge(lo).all()) {
                    continue;
                }
                let n = t.scaled_normal();
                if n.y * n.y > 0.25 * n.length_squared() {
                    continue;
                }
                let v = p - t.closest_point_precise(p);
                let d = v.length();
                let h = Vec3::new(v.x, 0.0, v.z).normalize_or_zero();
                if d < radius && h != Vec3::ZERO && best.is_none_or(|(b, _)| d < b) {
                    best = Some((d, h));
                }
            }
        });
        answered.then_some(best)
    }

    /// The reference answer: Möller–Trumbore against every triangle, nearest hit with
    /// parameter in `[0, t_max]` along `origin + t · direction`. For tests and benches.
    #[must_use]
    pub fn brute_force_first_hit(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<Hit> {
        let mut best = (t_max, u32::MAX);
        for i in 0..self.tris.len() {
            if let Some(h) = moller_trumbore(origin, direction, &self.tri(i as u32), best.0) {
                if h.t < best.0 || best.1 == u32::MAX {
                    best = (h.t, i as u32);
                }
            }
        }
        (best.1 != u32::MAX).then(|| self.hit(origin, direction, best.0, best.1))
    }

    /// Object, triangle and corners of indexed triangle `i`.
    pub(crate) fn resolve(&self, i: u32) -> (u32, u32, Triangle) {
        let global = self.tri_ids[i as usize];
        let object = self.object_starts.partition_point(|&s| s <= global) - 1;
        (
            object as u32,
            global - self.object_starts[object],
            self.tri(i),
        )
    }

    pub(crate) fn hit(&self, origin: Vec3, direction: Vec3, t: f32, i: u32) -> Hit {
        let (object, triangle, _) = self.resolve(i);
        let (point, distance, normal) = self.hit_geometry(origin, direction, t, i);
        Hit {
            object,
            triangle,
            point,
            distance,
            normal,
        }
    }

    /// Point, distance and normal (turned towards the origin) of a hit, without naming
    /// its object: what the walker needs.
    #[inline]
    pub(crate) fn hit_geometry(
        &self,
        origin: Vec3,
        direction: Vec3,
        t: f32,
        i: u32,
    ) -> (Vec3, f32, Vec3) {
        let point = origin + direction * t;
        let mut normal = self.tri(i).normal().unwrap_or(Vec3::Y);
        if normal.dot(direction) > 0.0 {
            normal = -normal;
        }
        (point, (direction * t).length(), normal)
    }

    /// [`CollisionIndex::segment_first_hit`]'s point, distance and normal.
    #[inline]
    pub(crate) fn segment_first_geometry(&self, segment: &Segment) -> Option<(Vec3, f32, Vec3)> {
        let delta = segment.delta();
        let (t, tri) = self.first_along(segment.start, delta, false)?;
        Some(self.hit_geometry(segment.start, delta, t, tri))
    }

    /// The first hit of a picking ray within `max_distance` metres.
    #[must_use]
    pub fn pick(&self, ray: &Ray, max_distance: f32) -> Option<Hit> {
        let (t, i) = self.bvh_first(ray.origin, ray.direction, max_distance, false)?;
        Some(self.hit(ray.origin, ray.direction, t, i))
    }

    /// Indexed triangle `i`.
    #[inline]
    pub(crate) fn tri(&self, i: u32) -> Triangle {
        let [a, b, c] = self.tris[i as usize];
        let p = &self.positions;
        Triangle::new(p[a as usize], p[b as usize], p[c as usize])
    }
}

/// The part `[t0, t1] ⊂ [0, 1]` of `origin + t · delta` inside `b`.
#[inline]
fn clip(b: &Aabb, origin: Vec3, delta: Vec3) -> Option<(f32, f32)> {
    let end = origin + delta;
    if b.contains_point(origin) && b.contains_point(end) {
        // The usual case, without the slab test's three divisions.
        return Some((0.0, 1.0));
    }
    let ray = SlabRay::new(origin, delta);
    let t0 = (b.min - origin) * ray.inv_direction;
    let t1 = (b.max - origin) * ray.inv_direction;
    let near = t0.min(t1).max_element().max(0.0);
    let far = t0.max(t1).min_element().min(1.0);
    (near <= far).then_some((near, far))
}

/// [`CELL_OVER_TRIANGLE`] × the median of √(2 · area) over a sample of triangles (the side of the quad a
/// triangle is half of), so a cell holds a few triangles of a wall, but no less than
/// [`MIN_AUTO_CELL_M`]; grown when the grid would have more columns than four per
/// triangle (a sparse scene of small parts).
fn auto_cell_size(count: usize, corners: &impl Fn(usize) -> [Vec3; 3], bounds: &Aabb) -> f32 {
    if count == 0 {
        return 1.0;
    }
    let stride = (count / 4096).max(1);
    let mut extents: Vec<f32> = (0..count)
        .step_by(stride)
        .map(|i| {
            let t = corners(i);
            (2.0 * Triangle::new(t[0], t[1], t[2]).area()).sqrt()
        })
        .collect();
    let mid = extents.len() / 2;
    let median = *extents.select_nth_unstable_by(mid, f32::total_cmp).1;
    let mut cell = (CELL_OVER_TRIANGLE * median).max(MIN_AUTO_CELL_M);
    let size = bounds.size();
    let max_columns = (4 * count).max(4096) as f32;
    let columns = (size.x / cell + 1.0) * (size.z / cell + 1.0);
    if columns > max_columns {
        cell *= (columns / max_columns).sqrt();
    }
    cell
}
