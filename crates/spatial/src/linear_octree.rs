//! The object octree of the paper's §3.1, linear storage: nodes in depth-first order,
//! each with the index of the node after its subtree (its *skip* offset), and the
//! objects of a subtree in one contiguous range. Built from the linked [`Octree`]; the
//! form that culls fastest and that the viewer downloads.

use meshwalk_geom::Aabb;

use crate::blob::{BlobError, Reader, Writer};
use crate::octree::{Octree, MAX_DEPTH, NONE};

/// One node of a [`LinearOctree`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearNode {
    /// Tight bounds of every object in the subtree (not the loose cube: tighter boxes
    /// cull more).
    pub bounds: Aabb,
    /// Index of the first node after this subtree; the node's descendants are
    /// `index + 1 .. skip`.
    pub skip: u32,
    /// First of the node's own objects in the item arrays.
    pub first_item: u32,
    /// End of the subtree's objects: the subtree holds `first_item .. end_item`, the
    /// node itself `first_item .. first_item + own_items`.
    pub end_item: u32,
    /// How many objects the node itself holds.
    pub own_items: u32,
}

/// Object octree in depth-first array form with skip offsets; subtrees without objects
/// are left out.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct LinearOctree {
    pub(crate) nodes: Vec<LinearNode>,
    pub(crate) item_ids: Vec<u32>,
    pub(crate) item_boxes: Vec<Aabb>,
}

const MAGIC: &[u8; 4] = b"MWOC";
const VERSION: u32 = 1;
const NODE_BYTES: usize = 24 + 16;
const ITEM_BYTES: usize = 4 + 24;

impl LinearOctree {
    /// The linear form of `tree`.
    #[must_use]
    pub fn from_octree(tree: &Octree) -> Self {
        let mut out = LinearOctree {
            nodes: Vec::new(),
            item_ids: Vec::with_capacity(tree.len()),
            item_boxes: Vec::with_capacity(tree.len()),
        };
        let boxes: Vec<Option<Aabb>> = {
            let mut v = Vec::new();
            for (id, b) in tree.objects() {
                if v.len() <= id as usize {
                    v.resize(id as usize + 1, None);
                }
                v[id as usize] = Some(b);
            }
            v
        };
        out.emit(tree, 0, &boxes);
        out
    }

    fn emit(&mut self, tree: &Octree, node: u32, boxes: &[Option<Aabb>]) -> Option<Aabb> {
        let n = &tree.nodes[node as usize];
        let index = self.nodes.len();
        let first_item = self.item_ids.len() as u32;
        self.nodes.push(LinearNode {
            bounds: Aabb::EMPTY,
            skip: 0,
            first_item,
            end_item: 0,
            own_items: n.items.len() as u32,
        });
        let mut bounds = Aabb::EMPTY;
        for &id in &n.items {
            if let Some(b) = boxes[id as usize] {
                self.item_ids.push(id);
                self.item_boxes.push(b);
                bounds = bounds.union(&b);
            }
        }
        if n.first_child != NONE {
            for child in n.first_child..n.first_child + 8 {
                if let Some(b) = self.emit(tree, child, boxes) {
                    bounds = bounds.union(&b);
                }
            }
        }
        if self.item_ids.len() as u32 == first_item {
            self.nodes.truncate(index);
            return None;
        }
        let skip = self.nodes.len() as u32;
        let end_item = self.item_ids.len() as u32;
        let node = &mut self.nodes[index];
        node.bounds = bounds;
        node.skip = skip;
        node.end_item = end_item;
        Some(bounds)
    }

    /// The nodes, depth-first.
    #[must_use]
    pub fn nodes(&self) -> &[LinearNode] {
        &self.nodes
    }

    /// Object ids in subtree order.
    #[must_use]
    pub fn item_ids(&self) -> &[u32] {
        &self.item_ids
    }

    /// Number of objects.
    #[must_use]
    pub fn len(&self) -> usize {
        self.item_ids.len()
    }

    /// True when there are no objects.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.item_ids.is_empty()
    }

    /// The compact little-endian blob: `"MWOC"`, version, node count, item count, then
    /// per node bounds (6 × f32) and skip, first item, end item, own items (4 × u32),
    /// then per item its id (u32) and box (6 × f32).
    #[must_use]
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer::header(MAGIC, VERSION);
        w.u32(self.nodes.len() as u32);
        w.u32(self.item_ids.len() as u32);
        for n in &self.nodes {
            w.aabb(&n.bounds);
            w.u32(n.skip);
            w.u32(n.first_item);
            w.u32(n.end_item);
            w.u32(n.own_items);
        }
        for (id, b) in self.item_ids.iter().zip(&self.item_boxes) {
            w.u32(*id);
            w.aabb(b);
        }
        w.bytes
    }

    /// Reads a blob written by [`LinearOctree::to_bytes`], checking every count, range
    /// and nesting so that culling the result cannot go out of bounds or loop.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, BlobError> {
        let mut r = Reader::header(bytes, MAGIC, "octree", VERSION)?;
        let node_count = r.u32()? as usize;
        let item_count = r.u32()? as usize;
        r.expect_records(node_count, NODE_BYTES)?;
        let mut nodes = Vec::with_capacity(node_count);
        for _ in 0..node_count {
            nodes.push(LinearNode {
                bounds: r.aabb()?,
                skip: r.u32()?,
                first_item: r.u32()?,
                end_item: r.u32()?,
                own_items: r.u32()?,
            });
        }
        r.expect_records(item_count, ITEM_BYTES)?;
        let mut item_ids = Vec::with_capacity(item_count);
        let mut item_boxes = Vec::with_capacity(item_count);
        for _ in 0..item_count {
            item_ids.push(r.u32()?);
            item_boxes.push(r.aabb()?);
        }
        r.finish()?;
        let tree = LinearOctree {
            nodes,
            item_ids,
            item_boxes,
        };
        tree.validate()?;
        Ok(tree)
    }

    /// Checks the invariants culling relies on: depth-first nesting of skips and item
    /// ranges, depth within [`MAX_DEPTH`], and every box inside its node's bounds.
    fn validate(&self) -> Result<(), BlobError> {
        let corrupt = |m| Err(BlobError::Corrupt(m));
        let n = self.nodes.len();
        if n == 0 {
            return if self.item_ids.is_empty() {
                Ok(())
            } else {
                corrupt("items without nodes")
            };
        }
        // (skip, end_item) of the open ancestors.
        let mut stack: Vec<(u32, u32)> = Vec::new();
        let mut next_item = 0u32;
        for (i, node) in self.nodes.iter().enumerate() {
            while stack.last().is_some_and(|&(skip, _)| skip as usize <= i) {
                stack.pop();
            }
            if i > 0 && stack.is_empty() {
                return corrupt("more than one root");
            }
            let (parent_skip, parent_end) = stack
                .last()
                .copied()
                .unwrap_or((n as u32, self.item_ids.len() as u32));
            if node.skip as usize <= i || node.skip > parent_skip {
                return corrupt("skip offset outside its parent");
            }
            let own_end = node.first_item.checked_add(node.own_items);
            if node.first_item != next_item
                || own_end.is_none_or(|e| e > node.end_item)
                || node.end_item > parent_end
                || node.end_item <= node.first_item
            {
                return corrupt("item range outside its parent");
            }
            if node.bounds.is_empty() {
                return corrupt("empty node bounds");
            }
            next_item = node.first_item + node.own_items;
            if node.skip as usize == i + 1 && next_item != node.end_item {
                return corrupt("leaf item range mismatch");
            }
            stack.push((node.skip, node.end_item));
            if stack.len() > MAX_DEPTH as usize + 1 {
                return corrupt("deeper than MAX_DEPTH");
            }
            for b in &self.item_boxes[node.first_item as usize..next_item as usize] {
                let inside =
                    node.bounds.min.cmple(b.min).all() && node.bounds.max.cmpge(b.max).all();
                if !inside {
                    return corrupt("object box outside its node");
                }
            }
        }
        if self.nodes[0].skip as usize != n || next_item as usize != self.item_ids.len() {
            return corrupt("nodes do not cover every item");
        }
        // Children's bounds inside parents' (culling emits a subtree whole when its
        // bounds are inside the frustum).
        let mut stack: Vec<usize> = Vec::new();
        for (i, node) in self.nodes.iter().enumerate() {
            while stack
                .last()
                .is_some_and(|&p| self.nodes[p].skip as usize <= i)
            {
                stack.pop();
            }
            if let Some(&p) = stack.last() {
                let pb = self.nodes[p].bounds;
                if !(pb.min.cmple(node.bounds.min).all() && pb.max.cmpge(node.bounds.max).all()) {
                    return corrupt("child bounds outside parent");
                }
            }
            stack.push(i);
        }
        Ok(())
    }
}
