//! The object octree of the paper's §3.1, linked storage.
//!
//! Items are scene objects with their world AABBs, never loose triangles, so a node can
//! be culled as a whole and an object keeps its identity.
//!
//! # Straddling rule: a loose octree (looseness 2)
//!
//! A node's *loose box* is its cube grown by half its edge on every side (twice the
//! edge). An object lives in the deepest node whose cube contains the object's centre
//! and whose half-edge is at least the object's largest half-extent; such an object
//! always lies inside that node's loose box. Why not "keep straddlers in the parent":
//! with that rule a small object on a splitting plane — a lamp post on the street along
//! the scene's centre line — sits in the root forever and is tested every frame, and
//! which objects straddle depends on where the planes fall, not on the objects. With
//! the loose rule an object's depth depends only on its size, insertion and moves are
//! O(depth) with no geometric test beyond the centre's octant, and the price (children
//! overlap, so culling visits a few more nodes) is paid back by the linear storage,
//! which culls against the *tight* bounds of each subtree instead of the loose boxes
//! (see [`LinearOctree`](crate::LinearOctree)). Objects outside the root cube, or larger
//! than it, stay in the root.
//!
//! A node splits when it holds more than [`OctreeOptions::max_items_per_node`] objects,
//! is shallower than [`OctreeOptions::max_depth`], and at least one of its objects
//! would move down. Nodes are never merged when they empty: updates stay O(depth),
//! and the linear storage drops empty subtrees.

use meshwalk_geom::{Aabb, Vec3};
use thiserror::Error;

/// Deepest level any octree may reach; bounds the fixed traversal stacks.
pub const MAX_DEPTH: u32 = 16;

pub(crate) const NONE: u32 = u32::MAX;

/// Why an octree operation was refused.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum OctreeError {
    /// A box had a NaN or infinite coordinate.
    #[error("object box has a non-finite coordinate")]
    NonFiniteBox,
    /// A box had `min > max` on some axis.
    #[error("object box is empty")]
    EmptyBox,
    /// No object has this id.
    #[error("no object with id {0}")]
    UnknownObject(u32),
    /// `max_depth` exceeds [`MAX_DEPTH`] or `max_items_per_node` is zero.
    #[error("octree options out of range: {0}")]
    BadOptions(&'static str),
    /// More objects than ids.
    #[error("too many objects for 32-bit ids")]
    TooManyObjects,
}

/// How far an octree subdivides.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OctreeOptions {
    /// Deepest level (the root is level 0); at most [`MAX_DEPTH`].
    pub max_depth: u32,
    /// A node holding more objects than this splits (when not at `max_depth`).
    pub max_items_per_node: usize,
}

impl Default for OctreeOptions {
    /// Depth 10 and 16 objects per node: 16 keeps the per-object tests in a straddled
    /// leaf cheap next to the node test that precedes them.
    fn default() -> Self {
        OctreeOptions {
            max_depth: 10,
            max_items_per_node: 16,
        }
    }
}

#[derive(Clone, Debug)]
pub(crate) struct Node {
    pub center: Vec3,
    pub half: f32,
    pub depth: u32,
    /// First of 8 consecutive children, or `NONE` for a leaf.
    pub first_child: u32,
    pub items: Vec<u32>,
}

impl Node {
    /// The cube grown by half its edge on each side: every object of this node is in it.
    pub fn loose_box(&self) -> Aabb {
        Aabb::new(
            self.center - Vec3::splat(2.0 * self.half),
            self.center + Vec3::splat(2.0 * self.half),
        )
    }
}

#[derive(Clone, Copy, Debug)]
struct Slot {
    aabb: Aabb,
    /// `NONE` for a free id.
    node: u32,
    /// Position in the node's item list.
    index: u32,
}

/// Object octree, linked storage: nodes point to their children, objects to their node,
/// so an object is inserted, removed or moved in O(depth).
#[derive(Clone, Debug)]
pub struct Octree {
    pub(crate) nodes: Vec<Node>,
    slots: Vec<Slot>,
    free: Vec<u32>,
    len: usize,
    options: OctreeOptions,
}

fn check_box(aabb: &Aabb) -> Result<(), OctreeError> {
    if !(aabb.min.is_finite() && aabb.max.is_finite()) {
        return Err(OctreeError::NonFiniteBox);
    }
    if aabb.is_empty() {
        return Err(OctreeError::EmptyBox);
    }
    Ok(())
}

impl Octree {
    /// An empty octree whose root cube encloses `bounds`.
    pub fn new(bounds: Aabb, options: OctreeOptions) -> Result<Self, OctreeError> {
        if options.max_depth > MAX_DEPTH {
            return Err(OctreeError::BadOptions("max_depth above MAX_DEPTH"));
        }
        if options.max_items_per_node == 0 {
            return Err(OctreeError::BadOptions("max_items_per_node is zero"));
        }
        check_box(&bounds)?;
        // Slightly larger than the bounds so objects on the far faces fall inside.
        let half = (0.5 * bounds.size().max_element()).max(1e-3) * (1.0 + 1e-4);
        let root = Node {
            center: bounds.center(),
            half,
            depth: 0,
            first_child: NONE,
            items: Vec::new(),
        };
        Ok(Octree {
            nodes: vec![root],
            slots: Vec::new(),
            free: Vec::new(),
            len: 0,
            options,
        })
    }

    /// The octree of `aabbs`; object `i` gets id `i`.
    pub fn build(aabbs: &[Aabb], options: OctreeOptions) -> Result<Self, OctreeError> {
        let mut bounds = Aabb::EMPTY;
        for b in aabbs {
            check_box(b)?;
            bounds = bounds.union(b);
        }
        if aabbs.is_empty() {
            bounds = Aabb::new(Vec3::ZERO, Vec3::ONE);
        }
        if aabbs.len() >= NONE as usize {
            return Err(OctreeError::TooManyObjects);
        }
        let mut tree = Octree::new(bounds, options)?;
        tree.slots.reserve(aabbs.len());
        for b in aabbs {
            tree.insert(*b)?;
        }
        Ok(tree)
    }

    /// Number of objects.
    #[must_use]
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when there are no objects.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of nodes, empty ones included.
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The options it was built with.
    #[must_use]
    pub fn options(&self) -> OctreeOptions {
        self.options
    }

    /// The box of object `id`.
    #[must_use]
    pub fn get(&self, id: u32) -> Option<Aabb> {
        self.slots
            .get(id as usize)
            .filter(|s| s.node != NONE)
            .map(|s| s.aabb)
    }

    /// Depth of the node holding object `id`.
    #[must_use]
    pub fn depth_of(&self, id: u32) -> Option<u32> {
        let slot = self.slots.get(id as usize).filter(|s| s.node != NONE)?;
        Some(self.nodes[slot.node as usize].depth)
    }

    /// Ids and boxes of every object.
    pub fn objects(&self) -> impl Iterator<Item = (u32, Aabb)> + '_ {
        self.slots
            .iter()
            .enumerate()
            .filter(|(_, s)| s.node != NONE)
            .map(|(i, s)| (i as u32, s.aabb))
    }

    /// Adds an object and returns its id (a freed id is reused).
    pub fn insert(&mut self, aabb: Aabb) -> Result<u32, OctreeError> {
        check_box(&aabb)?;
        let id = match self.free.pop() {
            Some(id) => id,
            None => {
                if self.slots.len() >= NONE as usize - 1 {
                    return Err(OctreeError::TooManyObjects);
                }
                self.slots.push(Slot {
                    aabb,
                    node: NONE,
                    index: 0,
                });
                (self.slots.len() - 1) as u32
            }
        };
        self.slots[id as usize].aabb = aabb;
        let node = self.target_node(&aabb);
        self.attach(id, node);
        self.len += 1;
        self.maybe_split(node);
        Ok(id)
    }

    /// Removes object `id`, returning its box.
    pub fn remove(&mut self, id: u32) -> Option<Aabb> {
        let slot = *self.slots.get(id as usize).filter(|s| s.node != NONE)?;
        self.detach(id);
        self.slots[id as usize].node = NONE;
        self.free.push(id);
        self.len -= 1;
        Some(slot.aabb)
    }

    /// Moves (or resizes) object `id` to `aabb`.
    pub fn update(&mut self, id: u32, aabb: Aabb) -> Result<(), OctreeError> {
        check_box(&aabb)?;
        let current = self
            .slots
            .get(id as usize)
            .filter(|s| s.node != NONE)
            .ok_or(OctreeError::UnknownObject(id))?
            .node;
        self.slots[id as usize].aabb = aabb;
        let target = self.target_node(&aabb);
        if target != current {
            self.detach(id);
            self.attach(id, target);
            self.maybe_split(target);
        }
        Ok(())
    }

    /// The deepest existing node that the loose rule allows for `aabb`.
    fn target_node(&self, aabb: &Aabb) -> u32 {
        let center = aabb.center();
        let half_extent = 0.5 * (aabb.max - aabb.min).max_element();
        let root = &self.nodes[0];
        if (center - root.center).abs().max_element() > root.half {
            return 0;
        }
        let mut node = 0u32;
        loop {
            let n = &self.nodes[node as usize];
            if n.first_child == NONE || half_extent > 0.5 * n.half {
                return node;
            }
            node = n.first_child + octant(n.center, center);
        }
    }

    fn attach(&mut self, id: u32, node: u32) {
        let items = &mut self.nodes[node as usize].items;
        let slot = &mut self.slots[id as usize];
        slot.node = node;
        slot.index = items.len() as u32;
        items.push(id);
    }

    fn detach(&mut self, id: u32) {
        let Slot { node, index, .. } = self.slots[id as usize];
        let items = &mut self.nodes[node as usize].items;
        items.swap_remove(index as usize);
        if let Some(&moved) = items.get(index as usize) {
            self.slots[moved as usize].index = index;
        }
    }

    fn maybe_split(&mut self, node: u32) {
        let n = &self.nodes[node as usize];
        if n.first_child != NONE
            || n.depth >= self.options.max_depth
            || n.items.len() <= self.options.max_items_per_node
        {
            return;
        }
        let child_half = 0.5 * n.half;
        let fits = |s: &Slot| 0.5 * (s.aabb.max - s.aabb.min).max_element() <= child_half;
        if !n.items.iter().any(|&id| fits(&self.slots[id as usize])) {
            return;
        }
        let (center, depth) = (n.center, n.depth);
        let first_child = self.nodes.len() as u32;
        for i in 0..8 {
            let offset = Vec3::new(
                if i & 1 != 0 { child_half } else { -child_half },
                if i & 2 != 0 { child_half } else { -child_half },
                if i & 4 != 0 { child_half } else { -child_half },
            );
            self.nodes.push(Node {
                center: center + offset,
                half: child_half,
                depth: depth + 1,
                first_child: NONE,
                items: Vec::new(),
            });
        }
        self.nodes[node as usize].first_child = first_child;
        let items = std::mem::take(&mut self.nodes[node as usize].items);
        for id in items {
            let slot = self.slots[id as usize];
            let target = if fits(&slot) {
                first_child + octant(center, slot.aabb.center())
            } else {
                node
            };
            self.attach(id, target);
        }
        for child in first_child..first_child + 8 {
            self.maybe_split(child);
        }
    }
}

/// Which of the 8 children of a node centred at `center` contains `p` (bit 0: x, 1: y,
/// 2: z, set on the positive side).
#[inline]
pub(crate) fn octant(center: Vec3, p: Vec3) -> u32 {
    (p.x >= center.x) as u32 | ((p.y >= center.y) as u32) << 1 | ((p.z >= center.z) as u32) << 2
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(center: Vec3, half: f32) -> Aabb {
        Aabb::new(center - Vec3::splat(half), center + Vec3::splat(half))
    }

    #[test]
    fn small_object_on_the_centre_plane_goes_deep() {
        // The lamp post on the street along the scene's centre line (x = 0).
        let mut boxes: Vec<Aabb> = (0..64)
            .map(|i| {
                cube(
                    Vec3::new(
                        (i % 8) as f32 * 10.0 - 35.0,
                        0.0,
                        (i / 8) as f32 * 10.0 - 35.0,
                    ),
                    0.5,
                )
            })
            .collect();
        boxes.push(cube(Vec3::new(0.0, 0.0, 12.0), 0.2));
        let tree = Octree::build(
            &boxes,
            OctreeOptions {
                max_depth: 6,
                max_items_per_node: 4,
            },
        )
        .unwrap();
        assert!(
            tree.depth_of(64).unwrap() >= 2,
            "straddler is not kept at the root"
        );
        for (id, b) in tree.objects() {
            let slot = tree.slots[id as usize];
            let loose = tree.nodes[slot.node as usize].loose_box();
            assert!(loose.min.cmple(b.min).all() && loose.max.cmpge(b.max).all());
        }
    }

    #[test]
    fn large_object_stays_high() {
        let mut boxes: Vec<Aabb> = (0..40).map(|i| cube(Vec3::splat(i as f32), 0.1)).collect();
        boxes.push(cube(Vec3::splat(20.0), 19.0));
        let tree = Octree::build(
            &boxes,
            OctreeOptions {
                max_depth: 8,
                max_items_per_node: 2,
            },
        )
        .unwrap();
        assert_eq!(tree.depth_of(40), Some(0));
    }

    #[test]
    fn insert_remove_update_keep_ids_and_nodes_consistent() {
        let boxes: Vec<Aabb> = (0..100)
            .map(|i| cube(Vec3::new(i as f32, 0.0, 0.0), 0.3))
            .collect();
        let mut tree = Octree::build(&boxes, OctreeOptions::default()).unwrap();
        assert_eq!(tree.len(), 100);
        assert_eq!(tree.remove(10), Some(boxes[10]));
        assert_eq!(tree.remove(10), None);
        assert_eq!(tree.len(), 99);
        tree.update(20, cube(Vec3::new(50.0, 0.0, 0.0), 0.3))
            .unwrap();
        assert_eq!(tree.get(20), Some(cube(Vec3::new(50.0, 0.0, 0.0), 0.3)));
        assert_eq!(
            tree.update(10, boxes[0]),
            Err(OctreeError::UnknownObject(10))
        );
        assert_eq!(tree.insert(boxes[10]), Ok(10), "freed id is reused");
        for (id, _) in tree.objects() {
            let slot = tree.slots[id as usize];
            assert_eq!(
                tree.nodes[slot.node as usize].items[slot.index as usize],
                id
            );
        }
        let bad = Aabb::new(Vec3::ZERO, Vec3::new(f32::NAN, 1.0, 1.0));
        assert_eq!(tree.insert(bad), Err(OctreeError::NonFiniteBox));
        assert_eq!(tree.insert(Aabb::EMPTY), Err(OctreeError::NonFiniteBox));
    }
}
