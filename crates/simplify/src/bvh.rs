//! A small bounding-volume hierarchy over triangles for exact closest-point queries
//! (what [`crate::compare()`] needs): flat arrays, built once by median splits, queried
//! with an explicit stack, nearer child first. Two queries: the distance alone, and the
//! nearest triangles with where on them the closest point lies (for the texture
//! coordinates there).
//!
//! Layout: `nodes[0]` is the root; an inner node's children are `first` and `first + 1`;
//! a leaf holds `triangles[first..first + count]` (indices into the mesh's triangles).

use meshwalk_geom::{closest_point_on_triangle, DVec3};

/// Triangles per leaf at most: a few exact distance tests cost less than a deeper tree.
const LEAF_SIZE: usize = 4;

#[derive(Clone, Copy)]
struct Node {
    min: DVec3,
    max: DVec3,
    first: u32,
    /// Triangles in a leaf; 0 for an inner node.
    count: u32,
}

/// Closest points on a fixed set of triangles.
pub(crate) struct Bvh {
    nodes: Vec<Node>,
    triangles: Vec<u32>,
    corners: Vec<[DVec3; 3]>,
    stack: Vec<u32>,
}

/// One of the triangles nearest a query point, from [`Bvh::nearest`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Near {
    /// Index of the triangle.
    pub(crate) triangle: u32,
    /// Squared distance from the query point.
    pub(crate) distance_squared: f64,
    /// Barycentric weights of the triangle's corners at its point closest to the query.
    pub(crate) weights: DVec3,
}

impl Bvh {
    /// Builds the hierarchy over `corners` (one entry per triangle).
    pub(crate) fn new(corners: Vec<[DVec3; 3]>) -> Bvh {
        let mut triangles: Vec<u32> = (0..corners.len() as u32).collect();
        let centroids: Vec<DVec3> = corners.iter().map(|t| (t[0] + t[1] + t[2]) / 3.0).collect();
        let mut nodes = Vec::with_capacity(2 * corners.len() / LEAF_SIZE + 1);
        if !corners.is_empty() {
            nodes.push(Node {
                min: DVec3::ZERO,
                max: DVec3::ZERO,
                first: 0,
                count: corners.len() as u32,
            });
            // (node, first, count) still to split or bound.
            let mut work = vec![(0usize, 0usize, corners.len())];
            while let Some((node, first, count)) = work.pop() {
                let range = &mut triangles[first..first + count];
                let (mut min, mut max) =
                    (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
                let (mut cmin, mut cmax) = (min, max);
                for &t in range.iter() {
                    for p in corners[t as usize] {
                        min = min.min(p);
                        max = max.max(p);
                    }
                    cmin = cmin.min(centroids[t as usize]);
                    cmax = cmax.max(centroids[t as usize]);
                }
                nodes[node].min = min;
                nodes[node].max = max;
                if count <= LEAF_SIZE {
                    nodes[node].first = first as u32;
                    nodes[node].count = count as u32;
                    continue;
                }
                let extent = cmax - cmin;
                let axis = if extent.x >= extent.y && extent.x >= extent.z {
                    0
                } else if extent.y >= extent.z {
                    1
                } else {
                    2
                };
                let half = count / 2;
                range.select_nth_unstable_by(half, |&a, &b| {
                    centroids[a as usize][axis]
                        .total_cmp(&centroids[b as usize][axis])
                        .then(a.cmp(&b))
                });
                let left = nodes.len();
                nodes[node].first = left as u32;
                nodes[node].count = 0;
                for _ in 0..2 {
                    nodes.push(Node {
                        min: DVec3::ZERO,
                        max: DVec3::ZERO,
                        first: 0,
                        count: 0,
                    });
                }
                work.push((left, first, half));
                work.push((left + 1, first + half, count - half));
            }
        }
        Bvh {
            nodes,
            triangles,
            corners,
            stack: Vec::with_capacity(64),
        }
    }

    /// The squared distance from `p` to the nearest triangle (∞ when there is none).
    /// Pushes an inner node's two children, the nearer to `p` last so that it is
    /// visited first.
    fn push_children(&mut self, node: Node, p: DVec3) {
        let (l, r) = (node.first, node.first + 1);
        let dl = box_distance_squared(&self.nodes[l as usize], p);
        let dr = box_distance_squared(&self.nodes[r as usize], p);
        let (far, near) = if dl < dr { (r, l) } else { (l, r) };
        self.stack.push(far);
        self.stack.push(near);
    }

    pub(crate) fn distance_squared(&mut self, p: DVec3) -> f64 {
        let mut best = f64::INFINITY;
        if self.nodes.is_empty() {
            return best;
        }
        self.stack.clear();
        self.stack.push(0);
        while let Some(n) = self.stack.pop() {
            let node = self.nodes[n as usize];
            if box_distance_squared(&node, p) >= best {
                continue;
            }
            if node.count > 0 {
                let first = node.first as usize;
                for &t in &self.triangles[first..first + node.count as usize] {
                    let [a, b, c] = self.corners[t as usize];
                    best = best.min(point_triangle_distance_squared(p, a, b, c));
                }
            } else {
                self.push_children(node, p);
            }
        }
        best
    }

    /// The squared distance from `p` to the nearest triangle, bit for bit what
    /// [`Bvh::distance_squared`] gives (both are the exact minimum: pruning only skips
    /// boxes no nearer than a triangle already measured), and in `near` every triangle
    /// whose distance is within `slack(d)` of that distance d, with the weights of its
    /// closest point. A walk of its own, so that the distance-only query keeps its
    /// tighter pruning and does no bookkeeping.
    pub(crate) fn nearest(
        &mut self,
        p: DVec3,
        slack: impl Fn(f64) -> f64,
        near: &mut Vec<Near>,
    ) -> f64 {
        near.clear();
        let mut best = f64::INFINITY;
        // Squared distance within which a triangle is kept (and a box is opened).
        let mut reach = f64::INFINITY;
        if self.nodes.is_empty() {
            return best;
        }
        self.stack.clear();
        self.stack.push(0);
        while let Some(n) = self.stack.pop() {
            let node = self.nodes[n as usize];
            if box_distance_squared(&node, p) > reach {
                continue;
            }
            if node.count > 0 {
                let first = node.first as usize;
                for &t in &self.triangles[first..first + node.count as usize] {
                    let [a, b, c] = self.corners[t as usize];
                    let d = point_triangle_distance_squared(p, a, b, c);
                    if d > reach {
                        continue;
                    }
                    near.push(Near {
                        triangle: t,
                        distance_squared: d,
                        weights: DVec3::ZERO,
                    });
                    if d < best {
                        best = d;
                        let distance = d.sqrt();
                        reach = d.max((distance + slack(distance)).powi(2));
                    }
                }
            } else {
                self.push_children(node, p);
            }
        }
        // Triangles kept before the nearest one was found may lie beyond the final reach.
        near.retain(|n| n.distance_squared <= reach);
        for n in near.iter_mut() {
            let [a, b, c] = self.corners[n.triangle as usize];
            n.weights = barycentric(a, b, c, closest_point_on_triangle(a, b, c, p));
        }
        best
    }
}

/// Barycentric weights of `q`, a point of triangle `abc`, for its corners (Ericson,
/// *Real-Time Collision Detection* §3.4). A triangle too thin for those to be accurate
/// (corner angle under about 10⁻⁵ rad, where the weights' rounding error grows past
/// 10⁻⁶) is treated as its longest edge, which is where its closest points lie.
fn barycentric(a: DVec3, b: DVec3, c: DVec3, q: DVec3) -> DVec3 {
    let (ab, ac, aq) = (b - a, c - a, q - a);
    let (d00, d01, d11) = (ab.dot(ab), ab.dot(ac), ac.dot(ac));
    let denom = d00 * d11 - d01 * d01;
    if denom > 1e-10 * d00 * d11 {
        let (d20, d21) = (aq.dot(ab), aq.dot(ac));
        let v = (d11 * d20 - d01 * d21) / denom;
        let w = (d00 * d21 - d01 * d20) / denom;
        return DVec3::new(1.0 - v - w, v, w);
    }
    // Weights along the edge from corner i to corner j.
    let edge = |from: DVec3, to: DVec3, i: usize, j: usize| {
        let e = to - from;
        let l = e.length_squared();
        let t = if l > 0.0 {
            ((q - from).dot(e) / l).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let mut weights = DVec3::ZERO;
        weights[i] = 1.0 - t;
        weights[j] = t;
        (l, weights)
    };
    [edge(a, b, 0, 1), edge(b, c, 1, 2), edge(c, a, 2, 0)]
        .into_iter()
        .max_by(|x, y| x.0.total_cmp(&y.0))
        .map_or(DVec3::X, |(_, weights)| weights)
}

#[inline]
fn box_distance_squared(node: &Node, p: DVec3) -> f64 {
    let d = (node.min - p).max(p - node.max).max(DVec3::ZERO);
    d.length_squared()
}

/// Exact squared distance from `p` to triangle `abc` (a degenerate triangle measures
/// to its edges).
#[inline]
pub(crate) fn point_triangle_distance_squared(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    p.distance_squared(closest_point_on_triangle(a, b, c, p))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compare::SplitMix;

    fn random_point(rng: &mut SplitMix, scale: f64) -> DVec3 {
        DVec3::new(rng.unit(), rng.unit(), rng.unit()) * scale
    }

    /// `count` triangles scattered over a 10-unit cube, each spanning up to `size`.
    fn random_triangles(rng: &mut SplitMix, count: usize, size: f64) -> Vec<[DVec3; 3]> {
        (0..count)
            .map(|_| {
                let a = random_point(rng, 10.0);
                [a, a + random_point(rng, size), a + random_point(rng, size)]
            })
            .collect()
    }

    #[test]
    fn closest_distance_matches_brute_force() {
        let mut rng = SplitMix(0x5eed);
        for round in 0..20 {
            let corners = random_triangles(&mut rng, 1 + round * 13, 2.0);
            let mut bvh = Bvh::new(corners.clone());
            for _ in 0..200 {
                let p = random_point(&mut rng, 12.0) - DVec3::ONE;
                let brute = corners
                    .iter()
                    .map(|&[a, b, c]| point_triangle_distance_squared(p, a, b, c))
                    .fold(f64::INFINITY, f64::min);
                assert_eq!(bvh.distance_squared(p), brute, "round {round}, point {p}");
            }
        }
    }

    /// `nearest` finds the same distance as `distance_squared`, keeps exactly the
    /// triangles within the slack of it, and its weights rebuild the closest points.
    #[test]
    fn nearest_matches_brute_force() {
        let mut rng = SplitMix(0xface);
        for round in 0..10 {
            let corners = random_triangles(&mut rng, 1 + round * 17, 3.0);
            let mut bvh = Bvh::new(corners.clone());
            let mut near = Vec::new();
            // A wide slack, so that several triangles qualify.
            let slack = |d: f64| 0.5 + 0.1 * d;
            for _ in 0..200 {
                let p = random_point(&mut rng, 12.0) - DVec3::ONE;
                let best = bvh.distance_squared(p);
                assert_eq!(bvh.nearest(p, slack, &mut near), best);
                let reach = (best.sqrt() + slack(best.sqrt())).powi(2);
                let mut expected: Vec<u32> = (0..corners.len() as u32)
                    .filter(|&t| {
                        let [a, b, c] = corners[t as usize];
                        point_triangle_distance_squared(p, a, b, c) <= reach
                    })
                    .collect();
                let mut got: Vec<u32> = near.iter().map(|n| n.triangle).collect();
                expected.sort_unstable();
                got.sort_unstable();
                assert_eq!(got, expected, "round {round}, point {p}");
                for n in &near {
                    let [a, b, c] = corners[n.triangle as usize];
                    let w = n.weights;
                    let rebuilt = a * w.x + b * w.y + c * w.z;
                    let closest = closest_point_on_triangle(a, b, c, p);
                    assert!(rebuilt.distance(closest) < 1e-9, "{rebuilt} vs {closest}");
                    assert!(w.min_element() >= -1e-12, "{w}");
                }
            }
        }
    }

    #[test]
    fn weights_of_a_degenerate_triangle_follow_its_longest_edge() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X * 4.0, DVec3::X);
        assert_eq!(
            barycentric(a, b, c, DVec3::X * 3.0),
            DVec3::new(0.25, 0.75, 0.0)
        );
        assert_eq!(barycentric(a, a, a, a), DVec3::new(0.0, 0.0, 1.0));
    }

    #[test]
    fn distances_to_a_triangle_by_region() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        let d = |p: DVec3| point_triangle_distance_squared(p, a, b, c);
        assert_eq!(d(DVec3::new(0.25, 0.25, 2.0)), 4.0);
        assert_eq!(d(DVec3::new(-1.0, -1.0, 0.0)), 2.0);
        assert_eq!(d(DVec3::new(0.5, -3.0, 0.0)), 9.0);
        assert!((d(DVec3::new(1.0, 1.0, 0.0)) - 0.5).abs() < 1e-15);
        // A degenerate (collinear) triangle is its longest edge.
        let line = point_triangle_distance_squared(DVec3::new(0.5, 1.0, 0.0), a, b, b * 0.5);
        assert_eq!(line, 1.0);
    }

    #[test]
    fn an_empty_tree_is_infinitely_far() {
        assert_eq!(
            Bvh::new(Vec::new()).distance_squared(DVec3::ZERO),
            f64::INFINITY
        );
    }
}
