//! The ground: lawns as a height field, flat at [`GROUND_HEIGHT_M`] except for the
//! lake's basin, cut into square tiles so the octree can cull what is out of view.

use meshwalk_geom::DVec3;
use meshwalk_mesh::RawObject;

use crate::buffer::MeshBuffer;
use crate::palette::Surface;
use crate::plan::LAKE;

/// Height of the open ground.
pub(crate) const GROUND_HEIGHT_M: f64 = 0.0;
/// Depth of the lake bed.
const LAKE_BED_M: f64 = -1.2;
/// The bank slopes from the lake's rim (reach 1) down to the bed at this reach.
const BANK_FOOT_REACH: f64 = 0.9;
const TILE_M: f64 = 80.0;
/// The ground extends past the campus wall on every side.
const EXTENT: (f64, f64, f64, f64) = (-240.0, 240.0, -200.0, 200.0);

/// Ground height at (x, z): flat lawns, the lake's sloping bank and flat bed.
pub(crate) fn height(x: f64, z: f64) -> f64 {
    let reach = LAKE.reach(x, z);
    if reach >= 1.0 {
        GROUND_HEIGHT_M
    } else if reach > BANK_FOOT_REACH {
        let t = (reach - BANK_FOOT_REACH) / (1.0 - BANK_FOOT_REACH);
        LAKE_BED_M + (GROUND_HEIGHT_M - LAKE_BED_M) * t
    } else {
        LAKE_BED_M
    }
}

/// Ground tiles, one object each; cells are 2 m at detail 1, coarser below.
pub(crate) fn build(detail: f64) -> Vec<RawObject> {
    let cell_target = 2.0 / detail.sqrt();
    let cells = ((TILE_M / cell_target).round() as usize).clamp(2, 400);
    let (x0, x1, z0, z1) = EXTENT;
    let (nx, nz) = (((x1 - x0) / TILE_M) as usize, ((z1 - z0) / TILE_M) as usize);
    let mut objects = Vec::with_capacity(nx * nz);
    for tx in 0..nx {
        for tz in 0..nz {
            let origin = (x0 + tx as f64 * TILE_M, z0 + tz as f64 * TILE_M);
            let mut buffer = MeshBuffer::default();
            tile(&mut buffer, origin, cells);
            objects.push(buffer.into_object(
                "Lawn",
                "Campus lawns; the grass is open to everyone",
                &[
                    ("kind", crate::kind::LAWN.to_owned()),
                    ("tile", format!("{tx},{tz}")),
                ],
            ));
        }
    }
    objects
}

/// A grid of shared vertices with normals from the height's central differences;
/// cells under water are soil.
fn tile(buffer: &mut MeshBuffer, (x0, z0): (f64, f64), cells: usize) {
    let step = TILE_M / cells as f64;
    let n = cells + 1;
    let mut positions = Vec::with_capacity(n * n);
    let mut normals = Vec::with_capacity(n * n);
    for k in 0..n {
        for i in 0..n {
            let (x, z) = (x0 + i as f64 * step, z0 + k as f64 * step);
            positions.push(DVec3::new(x, height(x, z), z));
            let e = step * 0.5;
            let dx = height(x + e, z) - height(x - e, z);
            let dz = height(x, z + e) - height(x, z - e);
            normals.push(DVec3::new(-dx, 2.0 * e, -dz));
        }
    }
    let mut grass = Vec::new();
    let mut soil = Vec::new();
    for k in 0..cells {
        for i in 0..cells {
            let a = (k * n + i) as u32;
            let (b, c, d) = (a + 1, a + n as u32 + 1, a + n as u32);
            // a → d → c turns from +z towards +x: counter-clockwise seen from above.
            let under_water = [a, b, c, d]
                .iter()
                .any(|&v| positions[v as usize].y < GROUND_HEIGHT_M - 0.3);
            let list = if under_water { &mut soil } else { &mut grass };
            list.extend([[a, d, c], [a, c, b]]);
        }
    }
    let first = buffer.vertices(&positions, &normals);
    for (surface, triangles) in [(Surface::Grass, grass), (Surface::Soil, soil)] {
        for t in triangles {
            buffer.triangle(surface, t.map(|v| first + v));
        }
    }
}
