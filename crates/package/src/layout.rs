//! Which file holds which level (the layout of `docs/FORMAT.md`): every object's last
//! level in one coarse bundle, so one request shows the whole scene; each finer level
//! of each object in a file of its own, so refining fetches exactly what the camera
//! needs. (Bundling the finer levels per octree node was measured on the demo campus
//! and fetched four to five times the bytes for two thirds of the requests: a node
//! near the walker also holds large, far-reaching objects — tree rows, lawns — that
//! the view does not need at that level.)

use meshwalk_io::to_glb;
use meshwalk_mesh::{IndexedMesh, Material, Object, Scene, TextureSource};
use meshwalk_spatial::LinearOctree;

use crate::manifest::{MaterialEntry, TextureEntry, COARSE_FILE};

/// One planned bundle: which level of which objects, in node order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Bundle {
    /// Path in the site.
    pub path: String,
    /// The level index of its members; `None` for the coarse bundle.
    pub level: Option<u32>,
    /// The octree node whose objects it holds; `None` for the coarse bundle.
    pub octree_node: Option<u32>,
    /// `(object id, level index)` of GLB node `k`.
    pub members: Vec<(u32, u32)>,
}

/// The files for objects with `level_counts[id]` levels each, placed in `octree`: the
/// coarse bundle first, then one file per finer (object, level), by level, then by
/// object. Each finer file records the octree node that holds its object.
pub(crate) fn plan(level_counts: &[usize], octree: &LinearOctree) -> Vec<Bundle> {
    let coarse = Bundle {
        path: COARSE_FILE.into(),
        level: None,
        octree_node: None,
        members: level_counts
            .iter()
            .enumerate()
            .map(|(id, &count)| (id as u32, count as u32 - 1))
            .collect(),
    };
    let mut node_of = vec![0u32; level_counts.len()];
    for (index, node) in octree.nodes().iter().enumerate() {
        let own = node.first_item as usize..(node.first_item + node.own_items) as usize;
        for &id in &octree.item_ids()[own] {
            node_of[id as usize] = index as u32;
        }
    }
    let mut bundles = vec![coarse];
    let finest_levels = level_counts.iter().copied().max().unwrap_or(1) - 1;
    for level in 0..finest_levels as u32 {
        for (id, &count) in level_counts.iter().enumerate() {
            if (level as usize) + 1 < count {
                bundles.push(Bundle {
                    path: format!("lod/l{level}/o{id}.glb"),
                    level: Some(level),
                    octree_node: Some(node_of[id]),
                    members: vec![(id as u32, level)],
                });
            }
        }
    }
    bundles
}

/// A bundle's GLB and the manifest materials its GLB materials are.
pub(crate) struct Encoded {
    pub glb: Vec<u8>,
    pub materials: Vec<u32>,
}

/// Encodes the members as one GLB: node `k` is member `k`, named after its object,
/// untransformed, holding only the materials its members use (renumbered in manifest
/// order). `mesh(id, level)` gives a member's geometry.
pub(crate) fn encode<'a>(
    bundle: &Bundle,
    names: &[String],
    materials: &[Material],
    source_origin: meshwalk_geom::DVec3,
    mesh: impl Fn(u32, u32) -> &'a IndexedMesh,
) -> Result<Encoded, meshwalk_io::WriteError> {
    let mut used: Vec<u32> = bundle
        .members
        .iter()
        .flat_map(|&(id, level)| mesh(id, level).material_ranges.iter().map(|r| r.material))
        .collect();
    used.sort_unstable();
    used.dedup();
    let objects = bundle
        .members
        .iter()
        .map(|&(id, level)| {
            let mut mesh = mesh(id, level).clone();
            for range in &mut mesh.material_ranges {
                range.material = used
                    .binary_search(&range.material)
                    .expect("collected above") as u32;
            }
            Object {
                name: names[id as usize].clone(),
                mesh,
                ..Object::default()
            }
        })
        .collect();
    let scene = Scene {
        objects,
        materials: used
            .iter()
            .map(|&m| materials[m as usize].clone())
            .collect(),
        origin: source_origin,
        ..Scene::default()
    };
    Ok(Encoded {
        glb: to_glb(&scene)?,
        materials: used,
    })
}

/// The manifest's view of a material: what the GLB writer makes of it.
pub(crate) fn material_entry(material: &Material) -> MaterialEntry {
    // As the GLB writer does: factors in 0..=1, a NaN channel taken as white.
    let color = material
        .base_color
        .map(|c| if c.is_nan() { 1.0 } else { c.clamp(0.0, 1.0) });
    let texture = material.texture.as_ref().and_then(|t| {
        let mime_type = match &t.source {
            TextureSource::File(path) => meshwalk_io::image_mime_type(&std::fs::read(path).ok()?)?,
            TextureSource::Embedded { bytes, .. } => meshwalk_io::image_mime_type(bytes)?,
            TextureSource::Missing => return None,
        };
        Some(TextureEntry {
            uri: t.uri.clone(),
            mime_type: mime_type.into(),
        })
    });
    MaterialEntry {
        name: material.name.clone(),
        base_color: color,
        alpha_mode: if color[3] < 1.0 { "BLEND" } else { "OPAQUE" }.into(),
        texture,
    }
}
