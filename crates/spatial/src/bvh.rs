//! Bounding volume hierarchy over every triangle: the picking structure (picking is not
//! height-limited) and the fallback for walker queries that leave the collision grid's
//! height band. Binary, binned-SAH built, leaves of at most [`MAX_LEAF`] triangles;
//! the two children of a node are adjacent, and always stored after their parent (the
//! loader relies on that to rule out cycles).

use meshwalk_geom::{Aabb, Vec3};

/// Most triangles in a leaf.
pub(crate) const MAX_LEAF: usize = 8;
/// Traversal stack size; the build stays far below it and the loader checks it.
pub(crate) const MAX_BVH_DEPTH: usize = 60;
const BINS: usize = 12;

/// One node: `count > 0` is a leaf over triangles `first .. first + count`; `count == 0`
/// an interior node with children `first` and `first + 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BvhNode {
    pub bounds: Aabb,
    pub first: u32,
    pub count: u32,
}

/// Builds over the boxes and centroids of `n` triangles; returns the nodes and the
/// triangle order the leaves refer to.
pub(crate) fn build(boxes: &[Aabb], centroids: &[Vec3]) -> (Vec<BvhNode>, Vec<u32>) {
    let n = boxes.len();
    let mut order: Vec<u32> = (0..n as u32).collect();
    let mut nodes = Vec::with_capacity((2 * n / 3).max(1));
    nodes.push(BvhNode {
        bounds: Aabb::EMPTY,
        first: 0,
        count: 0,
    });
    if n == 0 {
        return (nodes, order);
    }
    let mut stack = vec![(0usize, 0usize, n)];
    let mut bins = [(0u32, Aabb::EMPTY); BINS];
    while let Some((index, start, end)) = stack.pop() {
        let mut bounds = Aabb::EMPTY;
        let mut centre_bounds = Aabb::EMPTY;
        for &t in &order[start..end] {
            bounds = bounds.union(&boxes[t as usize]);
            centre_bounds.grow(centroids[t as usize]);
        }
        let count = end - start;
        nodes[index].bounds = bounds;
        let make_leaf = |nodes: &mut Vec<BvhNode>| {
            nodes[index].first = start as u32;
            nodes[index].count = count as u32;
        };
        if count <= 2 {
            make_leaf(&mut nodes);
            continue;
        }
        let extent = centre_bounds.max - centre_bounds.min;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let lo = centre_bounds.min[axis];
        let width = extent[axis];
        let mut mid = start;
        if width > 0.0 {
            let scale = BINS as f32 / width;
            let bin_of = |c: Vec3| (((c[axis] - lo) * scale) as usize).min(BINS - 1);
            bins.fill((0, Aabb::EMPTY));
            for &t in &order[start..end] {
                let b = &mut bins[bin_of(centroids[t as usize])];
                b.0 += 1;
                b.1 = b.1.union(&boxes[t as usize]);
            }
            // Surface-area heuristic over the BINS − 1 split planes.
            let mut right_area = [0.0f32; BINS];
            let mut right_count = [0u32; BINS];
            let (mut acc_box, mut acc_count) = (Aabb::EMPTY, 0);
            for i in (1..BINS).rev() {
                acc_box = acc_box.union(&bins[i].1);
                acc_count += bins[i].0;
                right_area[i] = half_area(&acc_box);
                right_count[i] = acc_count;
            }
            let (mut acc_box, mut acc_count) = (Aabb::EMPTY, 0);
            let mut best = (f32::INFINITY, 0usize);
            for i in 1..BINS {
                acc_box = acc_box.union(&bins[i - 1].1);
                acc_count += bins[i - 1].0;
                if acc_count == 0 || right_count[i] == 0 {
                    continue;
                }
                let cost =
                    half_area(&acc_box) * acc_count as f32 + right_area[i] * right_count[i] as f32;
                if cost < best.0 {
                    best = (cost, i);
                }
            }
            // Leaf cost: one box test saved per triangle against 1 traversal step.
            let leaf_cost = half_area(&bounds) * (count as f32 - 1.0);
            if best.1 == 0 || (best.0 >= leaf_cost && count <= MAX_LEAF) {
                if count <= MAX_LEAF {
                    make_leaf(&mut nodes);
                    continue;
                }
            } else {
                let split = best.1;
                let slice = &mut order[start..end];
                let mut i = 0;
                let mut j = slice.len();
                while i < j {
                    if bin_of(centroids[slice[i] as usize]) < split {
                        i += 1;
                    } else {
                        j -= 1;
                        slice.swap(i, j);
                    }
                }
                mid = start + i;
            }
        } else if count <= MAX_LEAF {
            make_leaf(&mut nodes);
            continue;
        }
        if mid == start || mid == end {
            // Coincident centroids or a failed split: halve by position in the list.
            mid = start + count / 2;
        }
        let left = nodes.len();
        nodes.push(BvhNode {
            bounds: Aabb::EMPTY,
            first: 0,
            count: 0,
        });
        nodes.push(BvhNode {
            bounds: Aabb::EMPTY,
            first: 0,
            count: 0,
        });
        nodes[index].first = left as u32;
        nodes[index].count = 0;
        stack.push((left + 1, mid, end));
        stack.push((left, start, mid));
    }
    (nodes, order)
}

fn half_area(b: &Aabb) -> f32 {
    if b.is_empty() {
        return 0.0;
    }
    let d = b.max - b.min;
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// The ray `origin + t · direction`, with reciprocals ready for slab tests.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SlabRay {
    pub origin: Vec3,
    pub inv_direction: Vec3,
}

impl SlabRay {
    pub fn new(origin: Vec3, direction: Vec3) -> Self {
        // A zero component becomes a tiny one of the same sign: the slab test then
        // needs no special case for rays parallel to a face (and gives no NaN).
        let safe = |d: f32| {
            if d.abs() < 1e-30 {
                1e-30f32.copysign(d)
            } else {
                d
            }
        };
        let d = Vec3::new(safe(direction.x), safe(direction.y), safe(direction.z));
        SlabRay {
            origin,
            inv_direction: d.recip(),
        }
    }

    /// Entry parameter of the ray into `b` when it enters within `[0, t_max]`.
    #[inline]
    pub fn enter(&self, b: &Aabb, t_max: f32) -> Option<f32> {
        let t0 = (b.min - self.origin) * self.inv_direction;
        let t1 = (b.max - self.origin) * self.inv_direction;
        let near = t0.min(t1).max_element().max(0.0);
        let far = t0.max(t1).min_element().min(t_max);
        (near <= far).then_some(near)
    }
}

/// Depth of the tree (1 for a lone leaf), or `None` when a node's children are not
/// after it, out of range, or deeper than [`MAX_BVH_DEPTH`].
pub(crate) fn checked_depth(nodes: &[BvhNode], triangles: usize) -> Option<usize> {
    let mut deepest = 0;
    let mut stack = vec![(0usize, 1usize)];
    let mut visited = 0usize;
    while let Some((i, depth)) = stack.pop() {
        visited += 1;
        if depth > MAX_BVH_DEPTH || visited > nodes.len() {
            return None;
        }
        deepest = deepest.max(depth);
        let node = nodes.get(i)?;
        if node.count > 0 {
            let end = (node.first as usize).checked_add(node.count as usize)?;
            if end > triangles {
                return None;
            }
        } else {
            let left = node.first as usize;
            if left <= i || left + 1 >= nodes.len() {
                return None;
            }
            stack.push((left, depth + 1));
            stack.push((left + 1, depth + 1));
        }
    }
    Some(deepest)
}
