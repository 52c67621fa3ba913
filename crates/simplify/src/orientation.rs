//! The strictest orientation test ([`crate::SimplifyOptions::strict_orientation`]): a
//! face that a collapse makes must face the way the input face nearest to its centroid
//! does — of the faces tied for nearest, the one it agrees with best, since a centroid
//! over a crease or a corner is as near to the faces on every side of it.
//!
//! Finding the nearest input face exactly (a BVH walk) costs about 4,300 instructions a
//! face on the bunny, which made a strict run 3 to 6 times as long as a plain one on the
//! shared models. But the answer seldom needs the nearest face. The new face's own input
//! triangle bounds the distance to it; if every input face within that distance agrees
//! with the new face, so does the nearest. A uniform grid keeps, for each cell, the input
//! faces that meet it (by their bounding box; a long sliver exactly) and a cone around
//! their normals, so that test is a dot product per cell. Distances are measured only
//! where a cell holds faces that face apart — a thin part, a sharp crease — and then only
//! to the faces that can decide. The answer is the same as the exact search's in every
//! case (a test compares the two; the shared models' strict outputs were byte-identical
//! before and after), and a strict run now takes 1.4–3.0 times a plain one
//! (crates/simplify/BENCHMARKS.md). The BVH remains for the queries the grid does not
//! cover cheaply.

use meshwalk_geom::{triangle_intersects_aabb, Aabb, DVec3, Triangle, Vec3};

use crate::bvh::{point_triangle_distance_squared, Bvh, Near};
use crate::weld::Topology;

/// Input faces within this distance (a fraction of the bbox diagonal: the working
/// frame's unit) of the nearest count as tied for nearest: far above rounding, far below
/// any feature.
const NEAREST_TIE: f64 = 1e-6;

/// The smallest dot product of unit normals [`InputFaces::agrees`] accepts: a hair above
/// 0, so that a face the f32 working positions put just past 90° from its nearest input
/// face, and the input's own coordinates just short of it, cannot slip through.
const NEAREST_AGREEMENT: f64 = 1e-3;

/// Grid cell edge, in edges of an equilateral triangle of the input's mean area. Smaller
/// cells hold fewer faces to measure in the thin parts and at creases but need more per
/// query; 1.5 to 3 were within 10 % of each other on the shared models at 10 %, 2 the
/// best over all.
const CELL_EDGES: f64 = 2.0;

/// Cells per input triangle at most: a sparse scene's bounding box would otherwise ask
/// for cells that are nearly all empty. Beyond it the cells grow.
const MAX_CELLS_PER_TRIANGLE: f64 = 2.0;

/// Cells that the faces' boxes span, per input triangle on average, at most: more means
/// faces far larger than the cells (a ground plane under fine detail), and the cells
/// double until it holds.
const MAX_ENTRIES_PER_TRIANGLE: usize = 16;

/// A face whose box spans more cells than this is listed only in those it meets.
const EXACT_REGISTRATION_CELLS: usize = 8;

/// A query whose box meets more cells than this goes to the BVH. Most meet one to
/// eight; the few whose centroid lies far from its own input face (a face stretched
/// across a removed region) meet hundreds, mostly empty and passed in a comparison
/// each — cheaper than building the BVH for them on a small model.
const MAX_QUERY_CELLS: usize = 4096;

/// The input's faces in the working frame, for the test.
pub(crate) struct InputFaces {
    corners: Vec<[DVec3; 3]>,
    /// Unit normal of each face (zero for a degenerate one, which agrees with nothing).
    normals: Vec<DVec3>,
    grid: Option<Grid>,
    /// Built on the first query that needs it.
    bvh: Option<Bvh>,
    near: Vec<Near>,
}

/// A uniform grid over the input faces' bounding box.
struct Grid {
    min: DVec3,
    inverse_cell: f64,
    dims: [usize; 3],
    /// The last cell index along each axis, as a float.
    last: [f64; 3],
    /// The faces whose bounding box meets cell i are `faces[offset[i]..offset[i + 1]]`.
    offset: Vec<u32>,
    faces: Vec<u32>,
    /// Per cell, the axis of a cone around its faces' normals and the dot product with it
    /// above which a unit normal agrees with every one of them (above 1: no normal is
    /// known to; below −1: the cell is empty). In f32, with a margin for its rounding:
    /// 16 bytes a cell.
    cone: Vec<(Vec3, f32)>,
}

impl InputFaces {
    /// The faces of `topo` as the engine starts: working triangle t is input face t
    /// until the run ends.
    pub(crate) fn new(topo: &Topology) -> InputFaces {
        let corner = |v: u32| topo.position[v as usize];
        let corners: Vec<[DVec3; 3]> = (topo.corner_vertex.chunks_exact(3))
            .map(|t| [corner(t[0]), corner(t[1]), corner(t[2])])
            .collect();
        let normals: Vec<DVec3> = (corners.iter())
            .map(|&[a, b, c]| (b - a).cross(c - a).normalize_or_zero())
            .collect();
        InputFaces {
            grid: Grid::new(&corners, &normals),
            corners,
            normals,
            bvh: None,
            near: Vec::new(),
        }
    }

    /// Whether the face (p, pa, pb), made from working triangle `source`, faces the way
    /// the input's nearest face does.
    pub(crate) fn agrees(&mut self, p: Vec3, pa: Vec3, pb: Vec3, source: u32) -> bool {
        let (p, pa, pb) = (p.as_dvec3(), pa.as_dvec3(), pb.as_dvec3());
        let Some(normal) = (pa - p).cross(pb - p).try_normalize() else {
            return false;
        };
        let centre = (p + pa + pb) / 3.0;
        self.decide_in_grid(centre, normal, source as usize)
            .unwrap_or_else(|| self.decide_by_search(centre, normal))
    }

    /// The exact search: the input faces tied for nearest to `centre`, and whether one
    /// agrees with `normal`.
    fn decide_by_search(&mut self, centre: DVec3, normal: DVec3) -> bool {
        let bvh = (self.bvh).get_or_insert_with(|| Bvh::new(self.corners.clone()));
        bvh.nearest(centre, |_| NEAREST_TIE, &mut self.near);
        (self.near.iter()).any(|n| self.agree(normal, n.triangle as usize))
    }

    /// Whether the plane of face f lies within √`distance2` of `centre` (as the face
    /// must, to lie that near; a degenerate face has no plane and may).
    fn plane_within(&self, centre: DVec3, f: u32, distance2: f64) -> bool {
        let height = self.normals[f as usize].dot(centre - self.corners[f as usize][0]);
        height * height <= distance2 * (1.0 + 1e-9)
    }

    fn agree(&self, normal: DVec3, face: usize) -> bool {
        normal.dot(self.normals[face]) > NEAREST_AGREEMENT
    }

    /// The search's answer from the grid, or `None` where the grid cannot give it
    /// cheaply. The input face `source` agrees with `normal` (else `None`), so the
    /// nearest agreeing face lies no farther from `centre` than it does: the bound. The
    /// search refuses only if a disagreeing face lies nearer than every agreeing one, or
    /// tied with the nearest; where none lies within the bound, it accepts. Else the
    /// nearest of those sets the nearest distance d, and the search accepts if an
    /// agreeing face lies within d plus the tie.
    fn decide_in_grid(&self, centre: DVec3, normal: DVec3, source: usize) -> Option<bool> {
        let grid = self.grid.as_ref()?;
        if !self.agree(normal, source) {
            return None;
        }
        let distance2 = |f: u32| {
            let [a, b, c] = self.corners[f as usize];
            point_triangle_distance_squared(centre, a, b, c)
        };
        let bound2 = distance2(source as u32);
        let normal32 = normal.as_vec3();
        let mut nearest_away = f64::INFINITY;
        grid.near(centre, bound2)?.any(grid.dims, |cell| {
            let (axis, threshold) = grid.cone[cell];
            if normal32.dot(axis) <= threshold {
                for &f in grid.faces_in(cell) {
                    if !self.agree(normal, f as usize) && self.plane_within(centre, f, bound2) {
                        let d = distance2(f);
                        if d <= bound2 {
                            nearest_away = nearest_away.min(d);
                        }
                    }
                }
            }
            false
        });
        if nearest_away == f64::INFINITY {
            return Some(true);
        }
        // As the search widens its reach from the nearest distance.
        let reach = nearest_away.max((nearest_away.sqrt() + NEAREST_TIE).powi(2));
        if bound2 <= reach {
            return Some(true);
        }
        Some(grid.near(centre, reach)?.any(grid.dims, |cell| {
            (grid.faces_in(cell).iter()).any(|&f| {
                self.agree(normal, f as usize)
                    && self.plane_within(centre, f, reach)
                    && distance2(f) <= reach
            })
        }))
    }
}

/// A box of grid cells: the cell ranges along x, y and z, inclusive.
#[derive(Clone, Copy)]
struct Block([(u32, u32); 3]);

impl Block {
    fn cells(self) -> usize {
        (self.0.iter())
            .map(|&(low, high)| (high - low + 1) as usize)
            .product()
    }

    /// Whether `f` holds for some cell of the block (of a grid `dims` cells a side),
    /// stopping at the first.
    fn any(self, dims: [usize; 3], mut f: impl FnMut(usize) -> bool) -> bool {
        let [(x0, x1), (y0, y1), (z0, z1)] = self.0.map(|(l, h)| (l as usize, h as usize));
        for k in z0..=z1 {
            for j in y0..=y1 {
                let row = (k * dims[1] + j) * dims[0];
                for i in x0..=x1 {
                    if f(row + i) {
                        return true;
                    }
                }
            }
        }
        false
    }
}

impl Grid {
    /// The grid over `corners` with unit `normals`, or `None` when no face has an area.
    fn new(corners: &[[DVec3; 3]], normals: &[DVec3]) -> Option<Grid> {
        let (mut min, mut max) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        let mut doubled_areas = Vec::with_capacity(corners.len());
        for (&[a, b, c], n) in corners.iter().zip(normals) {
            min = min.min(a).min(b).min(c);
            max = max.max(a).max(b).max(c);
            let doubled_area = n.dot((b - a).cross(c - a));
            if doubled_area > 0.0 {
                doubled_areas.push(doubled_area);
            }
        }
        let triangles = corners.len();
        let extent = max - min;
        // The edge of an equilateral triangle of the median area, √(2A · 2/√3): a few
        // huge faces (a wall, a floor) would make the mean's cells hold everything else.
        if doubled_areas.is_empty() {
            return None;
        }
        let middle = doubled_areas.len() / 2;
        let (_, &mut median, _) = doubled_areas.select_nth_unstable_by(middle, f64::total_cmp);
        let mut cell = CELL_EDGES * (median * 2.0 / 3f64.sqrt()).sqrt();
        if !(cell > 0.0 && extent.is_finite()) {
            return None;
        }
        let cell_budget = MAX_CELLS_PER_TRIANGLE * triangles as f64 + 64.0;
        let cells_of = |cell: f64| (extent / cell).floor() + DVec3::ONE;
        let volume = |n: DVec3| n.x * n.y * n.z;
        loop {
            while volume(cells_of(cell)) > cell_budget {
                cell *= 1.25;
            }
            let n = cells_of(cell);
            let mut grid = Grid {
                min,
                inverse_cell: 1.0 / cell,
                dims: [n.x as usize, n.y as usize, n.z as usize],
                last: (n - DVec3::ONE).to_array(),
                offset: Vec::new(),
                faces: Vec::new(),
                cone: Vec::new(),
            };
            let blocks: Vec<Block> = (corners.iter())
                .map(|&[a, b, c]| grid.block(a.min(b).min(c), a.max(b).max(c)))
                .collect();
            let entries: usize = blocks.iter().map(|b| b.cells()).sum();
            if entries <= MAX_ENTRIES_PER_TRIANGLE * triangles {
                grid.fill(corners, &blocks, normals);
                return Some(grid);
            }
            // Faces much larger than the cells: larger cells.
            cell *= 2.0;
        }
    }

    /// Lists each face in the cells of its block, and works out the cells' cones.
    fn fill(&mut self, corners: &[[DVec3; 3]], blocks: &[Block], normals: &[DVec3]) {
        let cell_count = self.dims.iter().product::<usize>();
        // A face goes to the cells its box meets, or where that box spans many (a long
        // slanted sliver), to those it meets itself: its normal in the others' cones
        // would stop them from deciding anything. Two passes, counting then filling
        // (offset[i + 1] counts, then starts), so that no (cell, face) list is held.
        let mut offset = vec![0u32; cell_count + 1];
        let mut faces = Vec::new();
        for pass in 0..2 {
            for (f, (&[a, b, c], block)) in corners.iter().zip(blocks).enumerate() {
                let triangle = (block.cells() > EXACT_REGISTRATION_CELLS)
                    .then(|| Triangle::new(a.as_vec3(), b.as_vec3(), c.as_vec3()));
                block.any(self.dims, |i| {
                    if triangle.as_ref().is_none_or(|t| self.meets(t, i)) {
                        if pass == 0 {
                            offset[i + 1] += 1;
                        } else {
                            faces[offset[i] as usize] = f as u32;
                            offset[i] += 1;
                        }
                    }
                    false
                });
            }
            if pass == 0 {
                for i in 0..cell_count {
                    offset[i + 1] += offset[i];
                }
                faces = vec![0u32; offset[cell_count] as usize];
            }
        }
        // The fill advanced each start to the next cell's: shift them back.
        offset.copy_within(0..cell_count, 1);
        offset[0] = 0;
        self.offset = offset;
        self.faces = faces;
        self.cone = (0..cell_count)
            .map(|i| cone(self.faces_in(i).iter().map(|&f| normals[f as usize])))
            .collect();
    }

    /// The cells that the box from `low` to `high` meets (clamped to the grid: every
    /// face lies inside it). Truncating is the floor here: below the grid's minimum the
    /// index clamps to 0 either way.
    fn block(&self, low: DVec3, high: DVec3) -> Block {
        let index = |x: f64, axis: usize| {
            let i = (x - self.min[axis]) * self.inverse_cell;
            // In range first: a float-to-usize conversion that saturates costs more.
            i.max(0.0).min(self.last[axis]) as u32
        };
        Block([
            (index(low.x, 0), index(high.x, 0)),
            (index(low.y, 1), index(high.y, 1)),
            (index(low.z, 2), index(high.z, 2)),
        ])
    }

    /// The cells that any point within √`distance2` of `centre` lies in, or `None` when
    /// they are more than [`MAX_QUERY_CELLS`].
    fn near(&self, centre: DVec3, distance2: f64) -> Option<Block> {
        // Widened a little: a closest point computed within that distance may round to
        // just outside it.
        let radius = distance2.sqrt() * (1.0 + 1e-9) + 1e-12;
        let block = self.block(centre - radius, centre + radius);
        (block.cells() <= MAX_QUERY_CELLS).then_some(block)
    }

    /// Whether `triangle` meets cell i, widened by a thousandth of a cell so that the
    /// test's f32 rounding cannot lose a face that touches it.
    fn meets(&self, triangle: &Triangle, i: usize) -> bool {
        let [nx, ny, _] = self.dims;
        let at = DVec3::new(
            (i % nx) as f64,
            (i / nx % ny) as f64,
            (i / (nx * ny)) as f64,
        );
        let size = 1.0 / self.inverse_cell;
        let low = self.min + (at - 1e-3) * size;
        let high = low + 1.002 * size;
        triangle_intersects_aabb(triangle, &Aabb::new(low.as_vec3(), high.as_vec3()))
    }

    fn faces_in(&self, cell: usize) -> &[u32] {
        &self.faces[self.offset[cell] as usize..self.offset[cell + 1] as usize]
    }
}

/// The cone (axis, agreement threshold) of [`Grid::cone`] around unit `normals`. A
/// normal n at angle β from the axis and a face normal within θ of it are at most β + θ
/// apart, so n agrees with all of them (a dot product above ε = cos φ) when β < φ − θ,
/// that is when n · axis > cos(φ − θ) = cos φ cos θ + sin φ sin θ.
fn cone(normals: impl Iterator<Item = DVec3> + Clone) -> (Vec3, f32) {
    let (never, always) = ((Vec3::ZERO, 2.0), (Vec3::ZERO, -2.0));
    let mut sum = DVec3::ZERO;
    let mut count = 0;
    for n in normals.clone() {
        if n == DVec3::ZERO {
            // A degenerate face agrees with nothing.
            return never;
        }
        sum += n;
        count += 1;
    }
    if count == 0 {
        return always;
    }
    let Some(axis) = sum.try_normalize() else {
        return never;
    };
    // cos θ, the least dot product with the axis; θ < φ unless it is at most ε.
    let cos_spread = normals.map(|n| axis.dot(n)).fold(1.0f64, f64::min);
    if cos_spread <= NEAREST_AGREEMENT {
        return never;
    }
    let sin = |cos: f64| (1.0 - cos * cos).max(0.0).sqrt();
    let threshold = NEAREST_AGREEMENT * cos_spread + sin(NEAREST_AGREEMENT) * sin(cos_spread);
    // The f32 axis, normal and dot product are each off by under 10⁻⁶; the margin is
    // ten times that, so the cone never claims an agreement the faces would not give.
    (axis.as_vec3(), (threshold + 1e-5) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compare::SplitMix;
    use meshwalk_mesh::IndexedMesh;

    /// A closed box of `n` × `n` quads a side with a thin slab's worth of depth (`depth`
    /// along z): two large faces close together and facing apart, as an ear or a leaf is.
    fn slab(n: u32, depth: f32) -> IndexedMesh {
        let mut mesh = IndexedMesh::default();
        let side = n + 1;
        let grid_face = |mesh: &mut IndexedMesh, z: f32, flip: bool| {
            let base = mesh.positions.len() as u32;
            for j in 0..side {
                for i in 0..side {
                    let (x, y) = (i as f32 / n as f32, j as f32 / n as f32);
                    mesh.positions.push(Vec3::new(x, y, z));
                }
            }
            for j in 0..n {
                for i in 0..n {
                    let v = base + j * side + i;
                    let quad = [v, v + 1, v + side + 1, v + side];
                    let tris = [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]];
                    for mut t in tris {
                        if flip {
                            t.swap(1, 2);
                        }
                        mesh.indices.extend(t);
                    }
                }
            }
        };
        grid_face(&mut mesh, depth, false);
        grid_face(&mut mesh, 0.0, true);
        mesh
    }

    /// Faces made by jittering input faces (by up to 0.2, 2 and 10 % of the diagonal),
    /// each asked of the grid and of the exact search: whatever the grid decides, the
    /// search decides the same. Returns how many the grid decided, refused and accepted.
    fn compare_with_search(mesh: &IndexedMesh, queries: usize) -> [usize; 2] {
        let topo = Topology::new(mesh);
        let mut faces = InputFaces::new(&topo);
        assert!(faces.grid.is_some(), "no grid to test");
        let mut rng = SplitMix(7);
        let mut decided = [0; 2];
        for _ in 0..queries {
            let source = (rng.unit() * topo.triangle_count() as f64) as usize;
            let scale = [0.002, 0.02, 0.1][(rng.unit() * 3.0) as usize];
            let mut jitter = |p: DVec3| {
                let d = DVec3::new(rng.unit(), rng.unit(), rng.unit()) * 2.0 - DVec3::ONE;
                (p + d * scale).as_vec3()
            };
            let corners = faces.corners[source].map(&mut jitter);
            let [p, pa, pb] = corners.map(Vec3::as_dvec3);
            let Some(normal) = (pa - p).cross(pb - p).try_normalize() else {
                continue;
            };
            let centre = (p + pa + pb) / 3.0;
            let exact = faces.decide_by_search(centre, normal);
            if let Some(answer) = faces.decide_in_grid(centre, normal, source) {
                assert_eq!(answer, exact, "face {corners:?} from input face {source}");
                decided[usize::from(answer)] += 1;
            }
            let [p, pa, pb] = corners;
            assert_eq!(faces.agrees(p, pa, pb, source as u32), exact);
        }
        decided
    }

    /// Both sheets of a thin slab, which face apart a little way from each other (as an
    /// ear's or a leaf's do), and its rim, a right-angled crease.
    #[test]
    fn the_grid_answers_as_the_exact_search_does() {
        let [refused, accepted] = compare_with_search(&slab(12, 0.02), 20_000);
        // Most queries must be decided in the grid, and both ways, or this tests little.
        assert!(
            refused + accepted > 10_000,
            "the grid decided {refused} + {accepted}"
        );
        assert!(
            refused > 100 && accepted > 100,
            "{refused} refused, {accepted} accepted"
        );
    }

    /// A thin twisted tube of long slivers, as CAD exporters tessellate a cylinder, over
    /// a finely meshed slab: each sliver's box spans many cells, so each is listed only
    /// in the cells it meets — and the answers still match.
    #[test]
    fn long_slivers_are_listed_where_they_lie() {
        let mut mesh = slab(24, 0.02);
        let base = mesh.positions.len() as u32;
        let segments = 64u32;
        let ring =
            |angle: f32, z: f32| Vec3::new(0.5 + 0.05 * angle.cos(), 0.5 + 0.05 * angle.sin(), z);
        for k in 0..segments {
            let angle = std::f32::consts::TAU * k as f32 / segments as f32;
            let twisted = angle + std::f32::consts::FRAC_PI_2;
            mesh.positions
                .extend([ring(angle, 0.1), ring(twisted, 1.0)]);
        }
        for k in 0..segments {
            let (a, b) = (base + 2 * k, base + 2 * ((k + 1) % segments));
            mesh.indices.extend([a, b, b + 1, a, b + 1, a + 1]);
        }
        let faces = InputFaces::new(&Topology::new(&mesh));
        let grid = faces.grid.as_ref().expect("a grid");
        let spans = |f: usize| {
            let [a, b, c] = faces.corners[f];
            grid.block(a.min(b).min(c), a.max(b).max(c)).cells()
        };
        let slivers = faces.corners.len() - 2 * segments as usize..faces.corners.len();
        let boxed: usize = slivers.clone().map(spans).sum();
        let listed = (grid.faces.iter())
            .filter(|&&f| slivers.contains(&(f as usize)))
            .count();
        assert!(
            boxed > EXACT_REGISTRATION_CELLS * slivers.len(),
            "the slivers' boxes span {boxed} cells"
        );
        // About half the cells their boxes span (measured: 1592 of 3102).
        assert!(
            3 * listed < 2 * boxed,
            "slivers listed {listed} times, boxes span {boxed} cells"
        );
        let [refused, accepted] = compare_with_search(&mesh, 10_000);
        assert!(
            refused > 0 && accepted > 0,
            "{refused} refused, {accepted} accepted"
        );
    }

    /// A huge quad under a fine slab: the cells grow to keep their count and their
    /// entries bounded, and still answer as the search does.
    #[test]
    fn a_sparse_scene_gets_coarser_cells_not_more_of_them() {
        let mut mesh = slab(40, 0.5);
        let base = mesh.positions.len() as u32;
        mesh.positions.extend([
            Vec3::new(-100.0, -100.0, -1.0),
            Vec3::new(100.0, -100.0, -1.0),
            Vec3::new(100.0, 100.0, -1.0),
            Vec3::new(-100.0, 100.0, -1.0),
        ]);
        (mesh.indices).extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        let faces = InputFaces::new(&Topology::new(&mesh));
        let grid = faces.grid.as_ref().expect("a grid, with large cells");
        let triangles = faces.corners.len();
        assert!(grid.cone.len() as f64 <= MAX_CELLS_PER_TRIANGLE * triangles as f64 + 64.0);
        assert!(grid.faces.len() <= MAX_ENTRIES_PER_TRIANGLE * triangles);
        compare_with_search(&mesh, 2_000);
    }
}
