//! The node hierarchy, flattened to the nodes that carry a mesh and their world
//! transforms.

use ::gltf::json;
use meshwalk_geom::{DMat4, DVec3, DVec4};

use crate::{Context, Diagnostic, Location};

/// Deeper hierarchies are refused: no exporter nests this deep, and a crafted file
/// must not make the walk unbounded.
pub(super) const MAX_DEPTH: usize = 256;

/// A node with a mesh, and where it sits.
pub(super) struct MeshNode {
    /// Index into the document's nodes.
    pub node: usize,
    /// Index into the document's meshes.
    pub mesh: usize,
    /// Node frame to the document's frame.
    pub world: DMat4,
}

/// Every mesh node under the roots of the default scene (scene 0 when none is named;
/// every parentless node when there are no scenes), depth first in document order.
/// `root_transform` goes in front of each root's own transform.
pub(super) fn mesh_nodes(
    root: &json::Root,
    root_transform: DMat4,
    context: &Context,
) -> Result<Vec<MeshNode>, Diagnostic> {
    let mut reached = vec![false; root.nodes.len()];
    let mut found = Vec::new();
    let roots = scene_roots(root);
    if roots.is_empty() && root.scenes.is_empty() && !root.nodes.is_empty() {
        // Every node a child of another: they form a cycle (it read "no triangles").
        return Err(context.error(
            Location::Item("nodes".into()),
            "have no root: with no scene, every node is another's child, a cycle",
        ));
    }
    let mut pending: Vec<(usize, DMat4, usize)> = roots
        .into_iter()
        .rev()
        .map(|node| (node, root_transform, 1))
        .collect();
    while let Some((index, parent, depth)) = pending.pop() {
        let here = || Location::Item(format!("node {index}"));
        let node = root
            .nodes
            .get(index)
            .ok_or_else(|| context.error(here(), "does not exist"))?;
        match reached.get_mut(index) {
            Some(seen) if *seen => {
                return Err(context.error(
                    here(),
                    "is reached twice (a cycle, or a node with two parents)",
                ))
            }
            Some(seen) => *seen = true,
            None => return Err(context.error(here(), "does not exist")),
        }
        if depth > MAX_DEPTH {
            return Err(context.error(here(), format!("is nested deeper than {MAX_DEPTH} levels")));
        }
        let world = parent * local_transform(node).map_err(|why| context.error(here(), why))?;
        if !world.is_finite() {
            return Err(context.error(here(), "has a world transform that is not finite"));
        }
        if let Some(mesh) = node.mesh {
            found.push(MeshNode {
                node: index,
                mesh: mesh.value(),
                world,
            });
        }
        let children = node.children.iter().flatten().rev();
        pending.extend(children.map(|child| (child.value(), world, depth + 1)));
    }
    Ok(found)
}

fn scene_roots(root: &json::Root) -> Vec<usize> {
    let scene = root
        .scene
        .and_then(|s| root.scenes.get(s.value()))
        .or(root.scenes.first());
    if let Some(scene) = scene {
        return scene.nodes.iter().map(|n| n.value()).collect();
    }
    let mut is_child = vec![false; root.nodes.len()];
    for child in root.nodes.iter().flat_map(|n| n.children.iter().flatten()) {
        if let Some(flag) = is_child.get_mut(child.value()) {
            *flag = true;
        }
    }
    (0..root.nodes.len()).filter(|&n| !is_child[n]).collect()
}

/// The node's matrix, or its translation × rotation × scale.
fn local_transform(node: &json::Node) -> Result<DMat4, String> {
    if let Some(matrix) = node.matrix {
        return Ok(DMat4::from_cols_array(&matrix.map(f64::from)));
    }
    let translation = node
        .translation
        .map_or(DVec3::ZERO, |t| DVec3::from(t.map(f64::from)));
    let scale = node
        .scale
        .map_or(DVec3::ONE, |s| DVec3::from(s.map(f64::from)));
    let [x, y, z, w] = node
        .rotation
        .map_or([0.0, 0.0, 0.0, 1.0], |r| r.0.map(f64::from));
    let length = (x * x + y * y + z * z + w * w).sqrt();
    if !(length > 0.0 && length.is_finite()) {
        return Err("has a rotation quaternion of zero or infinite length".into());
    }
    let rotation = rotation_matrix([x / length, y / length, z / length, w / length]);
    Ok(DMat4::from_cols(
        rotation.x_axis * scale.x,
        rotation.y_axis * scale.y,
        rotation.z_axis * scale.z,
        translation.extend(1.0),
    ))
}

/// The rotation a unit quaternion (x, y, z, w) stands for.
fn rotation_matrix([x, y, z, w]: [f64; 4]) -> DMat4 {
    DMat4::from_cols(
        DVec4::new(
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y + w * z),
            2.0 * (x * z - w * y),
            0.0,
        ),
        DVec4::new(
            2.0 * (x * y - w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z + w * x),
            0.0,
        ),
        DVec4::new(
            2.0 * (x * z + w * y),
            2.0 * (y * z - w * x),
            1.0 - 2.0 * (x * x + y * y),
            0.0,
        ),
        DVec4::W,
    )
}
