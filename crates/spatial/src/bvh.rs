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
const BINS: usize = 16;
/// Cost of visiting a node, in triangle tests, for the surface-area heuristic; above 1
/// it makes leaves of a few triangles, which keeps the node array small.
const TRAVERSAL_COST: f32 = 1.5;

/// One node: `count > 0` is a leaf over triangles `first .. first + count`; `count == 0`
/// an interior node with children `first` and `first + 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BvhNode {
    pub bounds: Aabb,
    pub first: u32,
    pub count: u32,
}

#[derive(Clone, Copy)]
struct Prim {
    bounds: Aabb,
    id: u32,
}

impl Prim {
    #[inline]
    fn centre(&self, axis: usize) -> f32 {
        0.5 * (self.bounds.min[axis] + self.bounds.max[axis])
    }
}

#[derive(Clone, Copy)]
struct Bin {
    count: u32,
    bounds: Aabb,
    centres: Aabb,
}

const EMPTY_BIN: Bin = Bin {
    count: 0,
    bounds: Aabb::EMPTY,
    centres: Aabb::EMPTY,
};

/// Builds over the boxes of `n` triangles; returns the nodes and the triangle order the
/// leaves refer to. Binned SAH on a primitive array partitioned in place (sequential
/// passes, no index chasing), each node's bounds carried down from its parent's bins.
pub(crate) fn build(boxes: &[Aabb]) -> (Vec<BvhNode>, Vec<u32>) {
    let n = boxes.len();
    let mut nodes = Vec::with_capacity((n / 2).max(1));
    nodes.push(BvhNode {
        bounds: Aabb::EMPTY,
        first: 0,
        count: 0,
    });
    if n == 0 {
        return (nodes, Vec::new());
    }
    let mut prims: Vec<Prim> = boxes
        .iter()
        .enumerate()
        .map(|(i, &bounds)| Prim {
            bounds,
            id: i as u32,
        })
        .collect();
    let mut bounds = Aabb::EMPTY;
    let mut centres = Aabb::EMPTY;
    for p in &prims {
        bounds = bounds.union(&p.bounds);
        centres.grow(p.bounds.center());
    }
    let mut stack = vec![(0usize, 0usize, n, bounds, centres, 1usize)];
    let mut bins = [EMPTY_BIN; BINS];
    while let Some((index, start, end, bounds, centres, depth)) = stack.pop() {
        let count = end - start;
        nodes[index].bounds = bounds;
        let leaf = |nodes: &mut Vec<BvhNode>| {
            nodes[index].first = start as u32;
            nodes[index].count = count as u32;
        };
        if count <= 1 {
            leaf(&mut nodes);
            continue;
        }
        let extent = centres.max - centres.min;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let lo = centres.min[axis];
        let width = extent[axis];
        let slice = &mut prims[start..end];
        let (mid, left, right) = if width > 0.0 {
            let scale = BINS as f32 * (1.0 - 1e-6) / width;
            let bin_of = |p: &Prim| (((p.centre(axis) - lo) * scale) as usize).min(BINS - 1);
            bins.fill(EMPTY_BIN);
            for p in slice.iter() {
                let b = &mut bins[bin_of(p)];
                b.count += 1;
                b.bounds = b.bounds.union(&p.bounds);
                b.centres.grow(p.bounds.center());
            }
            let mut right_area = [0.0f32; BINS];
            let mut acc = Aabb::EMPTY;
            let mut acc_count = 0u32;
            let mut right_count = [0u32; BINS];
            for i in (1..BINS).rev() {
                acc = acc.union(&bins[i].bounds);
                acc_count += bins[i].count;
                right_area[i] = half_area(&acc);
                right_count[i] = acc_count;
            }
            let mut acc = Aabb::EMPTY;
            let mut acc_count = 0u32;
            let mut best = (f32::INFINITY, 0usize);
            for i in 1..BINS {
                acc = acc.union(&bins[i - 1].bounds);
                acc_count += bins[i - 1].count;
                if acc_count == 0 || right_count[i] == 0 {
                    continue;
                }
                let cost =
                    half_area(&acc) * acc_count as f32 + right_area[i] * right_count[i] as f32;
                if cost < best.0 {
                    best = (cost, i);
                }
            }
            let area = half_area(&bounds).max(f32::MIN_POSITIVE);
            let split_cost = TRAVERSAL_COST + best.0 / area;
            let can_split = best.1 != 0;
            if count <= MAX_LEAF && (!can_split || count as f32 <= split_cost) {
                leaf(&mut nodes);
                continue;
            }
            if !can_split || depth > MAX_BVH_DEPTH - 20 {
                // Halving keeps the depth logarithmic whatever the SAH would do.
                (count / 2, None, None)
            } else {
                let split = best.1;
                let mut i = 0;
                let mut j = slice.len();
                while i < j {
                    if bin_of(&slice[i]) < split {
                        i += 1;
                    } else {
                        j -= 1;
                        slice.swap(i, j);
                    }
                }
                let sum = |bins: &[Bin]| {
                    bins.iter().fold((Aabb::EMPTY, Aabb::EMPTY), |(b, c), bin| {
                        (b.union(&bin.bounds), c.union(&bin.centres))
                    })
                };
                (i, Some(sum(&bins[..split])), Some(sum(&bins[split..])))
            }
        } else if count <= MAX_LEAF {
            leaf(&mut nodes);
            continue;
        } else {
            // Coincident centres: halve by position in the list.
            (count / 2, None, None)
        };
        let measure = |s: &[Prim]| {
            s.iter().fold((Aabb::EMPTY, Aabb::EMPTY), |(b, mut c), p| {
                c.grow(p.bounds.center());
                (b.union(&p.bounds), c)
            })
        };
        let left = left.unwrap_or_else(|| measure(&prims[start..start + mid]));
        let right = right.unwrap_or_else(|| measure(&prims[start + mid..end]));
        let l = nodes.len();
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
        nodes[index].first = l as u32;
        nodes[index].count = 0;
        stack.push((l + 1, start + mid, end, right.0, right.1, depth + 1));
        stack.push((l, start, start + mid, left.0, left.1, depth + 1));
    }
    (nodes, prims.iter().map(|p| p.id).collect())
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
