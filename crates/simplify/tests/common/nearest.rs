//! The triangles of a mesh nearest to a point: a small BVH with exact point-to-triangle
//! distances, in f64 so that a point equidistant to several faces (on the shared edge of
//! a crease, at a shared corner) gets the same distance to each, to the last few bits.
//!
//! The simplifier's own BVH is private, and meshwalk-spatial answers rays and segments,
//! not closest points; so the tests carry this one.

use meshwalk_geom::{closest_point_on_triangle, DVec3};
use meshwalk_mesh::IndexedMesh;

/// Triangles per leaf: few enough that a query tests a handful of triangles, enough
/// that the tree stays shallow.
const LEAF: usize = 4;

struct Node {
    lo: DVec3,
    hi: DVec3,
    /// Leaf: first index into `order`. Inner: the second child (the first follows the
    /// node itself).
    first: u32,
    /// Triangles in a leaf; 0 for an inner node.
    count: u32,
}

/// A BVH over a mesh's non-degenerate triangles.
pub struct Nearest {
    corners: Vec<[DVec3; 3]>,
    /// Triangle numbers, leaf by leaf.
    order: Vec<u32>,
    nodes: Vec<Node>,
}

impl Nearest {
    /// Indexes every triangle of `mesh` with a non-zero area: a zero-area face has no
    /// normal to compare with, and is no surface a point can be nearest to.
    pub fn new(mesh: &IndexedMesh) -> Self {
        let corners: Vec<[DVec3; 3]> = mesh
            .triangles()
            .map(|t| t.map(|i| mesh.positions[i as usize].as_dvec3()))
            .collect();
        let mut order: Vec<u32> = (0..corners.len() as u32)
            .filter(|&t| {
                let [a, b, c] = corners[t as usize];
                (b - a).cross(c - a) != DVec3::ZERO
            })
            .collect();
        let mut nodes = Vec::with_capacity(2 * order.len() / LEAF + 1);
        if !order.is_empty() {
            let len = order.len();
            build(&corners, &mut order, 0, len, &mut nodes);
        }
        Nearest {
            corners,
            order,
            nodes,
        }
    }

    /// The corners of triangle `t`.
    pub fn corners(&self, t: u32) -> [DVec3; 3] {
        self.corners[t as usize]
    }

    /// Every indexed triangle whose distance to `p` is within `tolerance` of the
    /// smallest, as (triangle, distance) in no particular order, into `out` (cleared
    /// first). Empty only for a mesh with no indexed triangle.
    pub fn nearest(&self, p: DVec3, tolerance: f64, out: &mut Vec<(u32, f64)>) {
        out.clear();
        if self.nodes.is_empty() {
            return;
        }
        let mut best = f64::INFINITY;
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            let bound = best + tolerance;
            if box_distance_squared(node, p) > bound * bound {
                continue;
            }
            if node.count > 0 {
                let leaf = &self.order[node.first as usize..(node.first + node.count) as usize];
                for &t in leaf {
                    let d = distance(&self.corners[t as usize], p);
                    if d <= best + tolerance {
                        out.push((t, d));
                    }
                    best = best.min(d);
                }
            } else {
                // Nearer child last, so that it is searched first and shrinks `best`
                // before the farther one is tested.
                let (a, b) = (n + 1, node.first);
                let (da, db) = (
                    box_distance_squared(&self.nodes[a as usize], p),
                    box_distance_squared(&self.nodes[b as usize], p),
                );
                if da <= db {
                    stack.extend([b, a]);
                } else {
                    stack.extend([a, b]);
                }
            }
        }
        // Candidates met before the minimum was found may be too far from it.
        out.retain(|&(_, d)| d <= best + tolerance);
    }
}

/// Builds the subtree over `order[start..end]`, median split along the longest axis of
/// the triangles' centroids.
fn build(
    corners: &[[DVec3; 3]],
    order: &mut [u32],
    start: usize,
    end: usize,
    nodes: &mut Vec<Node>,
) {
    let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    let (mut clo, mut chi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for &t in &order[start..end] {
        let [a, b, c] = corners[t as usize];
        lo = lo.min(a).min(b).min(c);
        hi = hi.max(a).max(b).max(c);
        let centroid = (a + b + c) / 3.0;
        clo = clo.min(centroid);
        chi = chi.max(centroid);
    }
    let index = nodes.len();
    nodes.push(Node {
        lo,
        hi,
        first: start as u32,
        count: (end - start) as u32,
    });
    if end - start <= LEAF {
        return;
    }
    let extent = chi - clo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let key = |t: &u32| {
        let [a, b, c] = corners[*t as usize];
        (a + b + c)[axis]
    };
    let mid = (end - start) / 2;
    order[start..end].select_nth_unstable_by(mid, |x, y| key(x).total_cmp(&key(y)));
    build(corners, order, start, start + mid, nodes);
    let second = nodes.len() as u32;
    build(corners, order, start + mid, end, nodes);
    nodes[index].first = second;
    nodes[index].count = 0;
}

fn box_distance_squared(node: &Node, p: DVec3) -> f64 {
    (node.lo - p)
        .max(p - node.hi)
        .max(DVec3::ZERO)
        .length_squared()
}

/// Distance from `p` to the triangle `[a, b, c]`.
pub fn distance(&[a, b, c]: &[DVec3; 3], p: DVec3) -> f64 {
    closest_point_on_triangle(a, b, c, p).distance(p)
}
