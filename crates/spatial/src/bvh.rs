//! Bounding volume hierarchy over every triangle: the picking structure (picking is not
//! height-limited) and the fallback for walker queries that leave the collision grid's
//! height band. Binary; the top levels split by Morton code, ranges of at most
//! `SAH_RANGE` triangles by binned SAH; leaves of at most [`MAX_LEAF`] triangles (any
//! range of `MIN_LEAF` or fewer is one);
//! the two children of a node are adjacent, and always stored after their parent (the
//! loader relies on that to rule out cycles).

use meshwalk_geom::{Aabb, Vec3, Vec4};

/// Most triangles in a leaf.
pub(crate) const MAX_LEAF: usize = 24;
/// Traversal stack size; the build stays far below it and the loader checks it.
pub(crate) const MAX_BVH_DEPTH: usize = 60;
/// Ranges this small are leaves whatever the SAH says: the node array stays well under
/// the mesh's own size, and a picking ray tests a few more triangles.
const MIN_LEAF: usize = 16;
const BINS: usize = 16;
/// Ranges at most this long are built by the binned SAH; longer ones split by Morton code.
const SAH_RANGE: usize = 256;
/// Bits of the Morton codes (10 per axis).
const MORTON_BITS: u32 = 30;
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

/// A triangle's box with its id in the `w` lanes: four-wide min/max and sums, and 32
/// bytes to move in the in-place partition. The id's low 23 bits are the mantissa of
/// `lo.w` and its high 9 bits that of `hi.w`, both floats in [1, 2): never a denormal
/// in the sums (which would be slow) and never read as a number.
#[derive(Clone, Copy)]
struct Prim {
    lo: Vec4,
    hi: Vec4,
}

const ONE_BITS: u32 = 0x3F80_0000;
const MANTISSA: u32 = 0x007F_FFFF;

impl Prim {
    fn new(b: &Aabb, id: u32) -> Prim {
        Prim {
            lo: b.min.extend(f32::from_bits(ONE_BITS | (id & MANTISSA))),
            hi: b.max.extend(f32::from_bits(ONE_BITS | (id >> 23))),
        }
    }

    fn id(&self) -> u32 {
        (self.lo.w.to_bits() & MANTISSA) | ((self.hi.w.to_bits() & MANTISSA) << 23)
    }

    /// Twice the box centre (`lo + hi`); `w` is meaningless.
    #[inline]
    fn centre2(&self) -> Vec4 {
        self.lo + self.hi
    }
}

#[derive(Clone, Copy)]
struct Bin {
    count: u32,
    lo: Vec4,
    hi: Vec4,
    /// Bounds of the doubled centres.
    clo: Vec4,
    chi: Vec4,
}

const EMPTY_BIN: Bin = Bin {
    count: 0,
    lo: Vec4::splat(f32::INFINITY),
    hi: Vec4::splat(f32::NEG_INFINITY),
    clo: Vec4::splat(f32::INFINITY),
    chi: Vec4::splat(f32::NEG_INFINITY),
};

impl Bin {
    #[inline]
    fn add(&mut self, p: &Prim) {
        let c = p.centre2();
        self.count += 1;
        self.lo = self.lo.min(p.lo);
        self.hi = self.hi.max(p.hi);
        self.clo = self.clo.min(c);
        self.chi = self.chi.max(c);
    }

    #[inline]
    fn merge(&self, o: &Bin) -> Bin {
        Bin {
            count: self.count + o.count,
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
            clo: self.clo.min(o.clo),
            chi: self.chi.max(o.chi),
        }
    }

    fn half_area(&self) -> f32 {
        if self.count == 0 {
            return 0.0;
        }
        let d = self.hi - self.lo;
        d.x * d.y + d.y * d.z + d.z * d.x
    }

    fn bounds(&self) -> Aabb {
        Aabb::new(self.lo.truncate(), self.hi.truncate())
    }
}

/// Builds over the boxes (`box_of(i)`) of `n` triangles; returns the nodes and the triangle order the
/// leaves refer to. Binned SAH on a primitive array partitioned in place (sequential
/// passes, no index chasing), each node's bounds carried down from its parent's bins.
pub(crate) fn build(n: usize, box_of: impl Fn(usize) -> Aabb) -> (Vec<BvhNode>, Vec<u32>) {
    let mut nodes = Vec::with_capacity((n / 3).max(1));
    nodes.push(BvhNode {
        bounds: Aabb::EMPTY,
        first: 0,
        count: 0,
    });
    if n == 0 {
        return (nodes, Vec::new());
    }
    let mut prims: Vec<Prim> = (0..n).map(|i| Prim::new(&box_of(i), i as u32)).collect();
    let mut root = EMPTY_BIN;
    for p in &prims {
        root.add(p);
    }
    // Top levels: sort by the Morton code of the centres and split where a code bit
    // changes, down to ranges of `SAH_RANGE`, which the binned SAH then builds while
    // they sit in cache (an LBVH on top of SAH: the full-SAH top levels were passes
    // over every primitive, memory-bound, one per level).
    let codes = morton_sort(&mut prims, &root);
    let mut tasks = Vec::new();
    let mut top = vec![(0usize, 0usize, n, MORTON_BITS as i32 - 1, 1usize)];
    while let Some((index, start, end, bit, depth)) = top.pop() {
        if end - start <= SAH_RANGE {
            tasks.push((index, start, end, depth));
            continue;
        }
        let mut b = bit;
        let mut mid = None;
        while b >= 0 {
            let mask = 1u32 << b;
            if codes[start] & mask != codes[end - 1] & mask {
                mid = Some(start + codes[start..end].partition_point(|c| c & mask == 0));
                break;
            }
            b -= 1;
        }
        // Equal codes (coincident centres): halve.
        let mid = mid.unwrap_or(start + (end - start) / 2);
        let l = split_node(&mut nodes, index);
        top.push((l + 1, mid, end, b - 1, depth + 1));
        top.push((l, start, mid, b - 1, depth + 1));
    }
    drop(codes);
    let mut bins = [EMPTY_BIN; BINS];
    for (index, start, end, depth) in tasks {
        let mut node = EMPTY_BIN;
        for p in &prims[start..end] {
            node.add(p);
        }
        let mut stack = vec![(index, start, end, node, depth)];
        while let Some((index, start, end, node, depth)) = stack.pop() {
            let count = end - start;
            nodes[index].bounds = node.bounds();
            let leaf = |nodes: &mut Vec<BvhNode>| {
                nodes[index].first = start as u32;
                nodes[index].count = count as u32;
            };
            if count <= 1 {
                leaf(&mut nodes);
                continue;
            }
            let extent = node.chi - node.clo;
            let axis = if extent.x >= extent.y && extent.x >= extent.z {
                0
            } else if extent.y >= extent.z {
                1
            } else {
                2
            };
            let lo = node.clo[axis];
            let width = extent[axis];
            let slice = &mut prims[start..end];
            let split = if width > 0.0 {
                let scale = BINS as f32 * (1.0 - 1e-6) / width;
                let bin_of = |p: &Prim| (((p.centre2()[axis] - lo) * scale) as usize).min(BINS - 1);
                bins.fill(EMPTY_BIN);
                for p in slice.iter() {
                    bins[bin_of(p)].add(p);
                }
                let mut right = [EMPTY_BIN; BINS];
                let mut acc = EMPTY_BIN;
                for i in (1..BINS).rev() {
                    acc = acc.merge(&bins[i]);
                    right[i] = acc;
                }
                let mut acc = EMPTY_BIN;
                let mut best = (f32::INFINITY, 0usize, EMPTY_BIN);
                for i in 1..BINS {
                    acc = acc.merge(&bins[i - 1]);
                    if acc.count == 0 || right[i].count == 0 {
                        continue;
                    }
                    let cost = acc.half_area() * acc.count as f32
                        + right[i].half_area() * right[i].count as f32;
                    if cost < best.0 {
                        best = (cost, i, acc);
                    }
                }
                let area = node.half_area().max(f32::MIN_POSITIVE);
                let split_cost = TRAVERSAL_COST + best.0 / area;
                let can_split = best.1 != 0;
                if count <= MIN_LEAF
                    || (count <= MAX_LEAF && (!can_split || count as f32 <= split_cost))
                {
                    leaf(&mut nodes);
                    continue;
                }
                if !can_split || depth > MAX_BVH_DEPTH - 20 {
                    None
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
                    Some((i, best.2, right[split]))
                }
            } else if count <= MAX_LEAF {
                leaf(&mut nodes);
                continue;
            } else {
                None
            };
            // Coincident centres, no useful split or too deep: halve by position in the
            // list, which keeps the depth logarithmic.
            let (mid, left, right) = split.unwrap_or_else(|| {
                let mid = count / 2;
                let measure = |s: &[Prim]| {
                    let mut b = EMPTY_BIN;
                    for p in s {
                        b.add(p);
                    }
                    b
                };
                (
                    mid,
                    measure(&prims[start..start + mid]),
                    measure(&prims[start + mid..end]),
                )
            });
            let l = split_node(&mut nodes, index);
            stack.push((l + 1, start + mid, end, right, depth + 1));
            stack.push((l, start, start + mid, left, depth + 1));
        }
    }
    // Interior bounds from the children, deepest first (children follow parents).
    for i in (0..nodes.len()).rev() {
        let node = nodes[i];
        if node.count == 0 && node.first as usize > i {
            let (a, b) = (node.first as usize, node.first as usize + 1);
            nodes[i].bounds = nodes[a].bounds.union(&nodes[b].bounds);
        }
    }
    (nodes, prims.iter().map(Prim::id).collect())
}

/// Sorts `prims` by the Morton code of their centres (10 bits per axis over the centre
/// bounds in `root`) and returns the sorted codes. LSD radix sort, three 10-bit passes.
fn morton_sort(prims: &mut Vec<Prim>, root: &Bin) -> Vec<u32> {
    let lo = root.clo;
    let extent = (root.chi - root.clo).max(Vec4::splat(f32::MIN_POSITIVE));
    let scale = Vec4::splat(1023.0) / extent;
    let spread = |v: u32| {
        let mut x = v & 0x3ff;
        x = (x | (x << 16)) & 0x0300_00ff;
        x = (x | (x << 8)) & 0x0300_f00f;
        x = (x | (x << 4)) & 0x030c_30c3;
        (x | (x << 2)) & 0x0924_9249
    };
    let mut keys: Vec<u64> = prims
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let q = ((p.centre2() - lo) * scale)
                .max(Vec4::ZERO)
                .min(Vec4::splat(1023.0));
            let code = spread(q.x as u32) | (spread(q.y as u32) << 1) | (spread(q.z as u32) << 2);
            (u64::from(code) << 32) | i as u64
        })
        .collect();
    let mut other = vec![0u64; keys.len()];
    for pass in 0..3 {
        let shift = 32 + 10 * pass;
        let mut counts = [0usize; 1025];
        for &k in &keys {
            counts[((k >> shift) & 0x3ff) as usize + 1] += 1;
        }
        for i in 1..1025 {
            counts[i] += counts[i - 1];
        }
        for &k in &keys {
            let b = ((k >> shift) & 0x3ff) as usize;
            other[counts[b]] = k;
            counts[b] += 1;
        }
        std::mem::swap(&mut keys, &mut other);
    }
    drop(other);
    let sorted: Vec<Prim> = keys
        .iter()
        .map(|&k| prims[(k & 0xffff_ffff) as usize])
        .collect();
    *prims = sorted;
    keys.iter().map(|&k| (k >> 32) as u32).collect()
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

/// Turns leaf `index` into an inner node whose two (still empty) children are appended;
/// returns the left child's index (the right one follows it).
fn split_node(nodes: &mut Vec<BvhNode>, index: usize) -> usize {
    let left = nodes.len();
    let empty = BvhNode {
        bounds: Aabb::EMPTY,
        first: 0,
        count: 0,
    };
    nodes.extend([empty, empty]);
    nodes[index].first = left as u32;
    nodes[index].count = 0;
    left
}
