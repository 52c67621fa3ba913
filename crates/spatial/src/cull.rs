//! Frustum culling of the object octree (paper §3.1): walk the tree against the six
//! planes, and under a node that is inside a plane stop testing that plane — under a
//! node inside all six, emit the whole subtree without a test.

use meshwalk_geom::{Containment, Frustum, PlaneMask};

use crate::octree::{Octree, MAX_DEPTH, NONE};
use crate::LinearOctree;

impl LinearOctree {
    /// Replaces the contents of `visible` with the ids of the objects whose boxes are
    /// not outside `frustum`, in subtree order. Exactly the objects for which
    /// [`Frustum::classify_aabb`] is not `Outside`; allocation-free once `visible` has
    /// grown to the answer's size.
    pub fn cull(&self, frustum: &Frustum, visible: &mut Vec<u32>) {
        visible.clear();
        // Masks of the open ancestors and where their subtrees end.
        let mut stack = [(0u32, 0 as PlaneMask); MAX_DEPTH as usize + 2];
        let mut depth = 0usize;
        let mut mask = Frustum::ALL_PLANES;
        let mut i = 0usize;
        let end = self.nodes.len();
        while i < end {
            while depth > 0 && stack[depth - 1].0 as usize <= i {
                depth -= 1;
                mask = if depth > 0 {
                    stack[depth - 1].1
                } else {
                    Frustum::ALL_PLANES
                };
            }
            let node = &self.nodes[i];
            let (containment, remaining) = frustum.classify_aabb_masked(&node.bounds, mask);
            match containment {
                Containment::Outside => i = node.skip as usize,
                Containment::Inside => {
                    let range = node.first_item as usize..node.end_item as usize;
                    visible.extend_from_slice(&self.item_ids[range]);
                    i = node.skip as usize;
                }
                Containment::Intersecting => {
                    let own = node.first_item as usize..(node.first_item + node.own_items) as usize;
                    for (id, b) in self.item_ids[own.clone()].iter().zip(&self.item_boxes[own]) {
                        if frustum.classify_aabb_masked(b, remaining).0 != Containment::Outside {
                            visible.push(*id);
                        }
                    }
                    if node.skip as usize > i + 1 && depth < stack.len() {
                        stack[depth] = (node.skip, remaining);
                        depth += 1;
                        mask = remaining;
                    }
                    i += 1;
                }
            }
        }
    }
}

impl Octree {
    /// Replaces the contents of `visible` with the ids of the objects whose boxes are
    /// not outside `frustum` — the same set as [`LinearOctree::cull`], in another order.
    /// Nodes are tested by their loose boxes; the root is not tested, since it also
    /// holds the objects outside its cube.
    pub fn cull(&self, frustum: &Frustum, visible: &mut Vec<u32>) {
        visible.clear();
        let mut stack = [(0u32, 0 as PlaneMask); 8 * MAX_DEPTH as usize + 8];
        let mut top = 1usize;
        stack[0] = (0, Frustum::ALL_PLANES);
        while top > 0 {
            top -= 1;
            let (index, mask) = stack[top];
            let node = &self.nodes[index as usize];
            let remaining = if index == 0 || mask == 0 {
                mask
            } else {
                match frustum.classify_aabb_masked(&node.loose_box(), mask) {
                    (Containment::Outside, _) => continue,
                    (_, remaining) => remaining,
                }
            };
            for &id in &node.items {
                if remaining == 0
                    || frustum
                        .classify_aabb_masked(
                            &self.get(id).unwrap_or(meshwalk_geom::Aabb::EMPTY),
                            remaining,
                        )
                        .0
                        != Containment::Outside
                {
                    visible.push(id);
                }
            }
            if node.first_child != NONE {
                for child in node.first_child..node.first_child + 8 {
                    stack[top] = (child, remaining);
                    top += 1;
                }
            }
        }
    }
}
