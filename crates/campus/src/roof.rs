//! Roofs. A flat roof continues the walls' stations (parapet, coping, inner face,
//! membrane), so it closes the walls' shell. Pitched roofs and vaults are shells of
//! their own standing on the walls' flat top, so their eaves can overhang; each is
//! closed by itself and shares no vertex with the walls.

use std::f64::consts::FRAC_PI_2;

use meshwalk_geom::{DMat4, DVec3};

use crate::buffer::MeshBuffer;
use crate::palette::Surface;

/// Height of a flat roof's parapet above the roof.
pub(crate) const PARAPET_M: f64 = 1.0;
/// Thickness of the parapet wall.
const PARAPET_THICKNESS_M: f64 = 0.3;
/// Loose roof shells sink this far into the wall top so no face of theirs lies in the
/// walls' top plane (which would flicker where both are seen).
const SINK_M: f64 = 0.02;

/// A building's roof.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Roof {
    /// Flat, with a parapet and a plant room.
    Flat,
    /// A gable roof along the longer side, tiles, overhanging eaves.
    Gable,
    /// A barrel vault along the longer side (the gymnasium).
    Vault,
}

/// The walls' top, as the roof builders need it: the loop of wall stations at the top
/// (counter-clockwise from above) and the same stations moved inwards by the parapet
/// thickness, both given as functions of height.
pub(crate) struct WallTop<'a> {
    pub(crate) outer: &'a dyn Fn(f64) -> Vec<DVec3>,
    pub(crate) inset: &'a dyn Fn(f64, f64) -> Vec<DVec3>,
    /// Height of the last storey's ceiling.
    pub(crate) top_m: f64,
    /// Footprint, x ∈ [0, width], z ∈ [0, depth].
    pub(crate) size: (f64, f64),
}

impl Roof {
    pub(crate) fn build(self, buffer: &mut MeshBuffer, wall: Surface, top: &WallTop, detail: f64) {
        match self {
            Roof::Flat => flat(buffer, top),
            Roof::Gable | Roof::Vault => {
                let cap = (top.outer)(top.top_m);
                buffer.polygon(Surface::Concrete, &cap);
                let (width, depth) = top.size;
                // Roof frame: the ridge or vault axis along x over [0, length].
                let (frame, length, span) = if width >= depth {
                    (DMat4::IDENTITY, width, depth)
                } else {
                    let turn = DMat4::from_translation(DVec3::new(0.0, 0.0, depth))
                        * DMat4::from_rotation_y(FRAC_PI_2);
                    (turn, depth, width)
                };
                buffer.with_frame(frame, |buffer| {
                    if self == Roof::Gable {
                        gable(buffer, wall, length, span, top.top_m);
                    } else {
                        let segments = ((24.0 * detail).round() as usize).max(8);
                        vault(buffer, wall, length, span, top.top_m, segments);
                    }
                });
            }
        }
    }
}

/// The walls rise a parapet above the roof; the coping joins the outer loop to the
/// inset loop, the inner face runs down to the roof, the membrane closes it.
fn flat(buffer: &mut MeshBuffer, top: &WallTop) {
    let parapet_top = top.top_m + PARAPET_M;
    let outer = (top.outer)(parapet_top);
    let inner_top = (top.inset)(parapet_top, PARAPET_THICKNESS_M);
    let inner_roof = (top.inset)(top.top_m, PARAPET_THICKNESS_M);
    let n = outer.len();
    for i in 0..n {
        let j = (i + 1) % n;
        buffer.quad(
            Surface::Concrete,
            outer[i],
            outer[j],
            inner_top[j],
            inner_top[i],
        );
        buffer.quad(
            Surface::Concrete,
            inner_top[i],
            inner_top[j],
            inner_roof[j],
            inner_roof[i],
        );
    }
    buffer.polygon(Surface::RoofMembrane, &inner_roof);
    // A plant room on the roof (a closed box sunk into the membrane).
    let (w, d) = top.size;
    let half = DVec3::new((w * 0.12).min(4.0), 0.0, (d * 0.15).min(2.5));
    let centre = DVec3::new(w * 0.5, top.top_m - SINK_M, d * 0.5);
    buffer.cuboid(
        Surface::Concrete,
        centre - half,
        centre + half + DVec3::Y * 3.0,
    );
}

/// A prism: two tiled slopes meeting at the ridge, two gable triangles in the wall's
/// material, a flat soffit underneath; eaves overhang every wall.
fn gable(buffer: &mut MeshBuffer, wall: Surface, length: f64, span: f64, top_m: f64) {
    let overhang = 0.5;
    let (x0, x1, z0, z1) = (-overhang, length + overhang, -overhang, span + overhang);
    let yb = top_m - SINK_M;
    let yr = top_m + 0.3 * span;
    let zc = span / 2.0;
    let p = |x: f64, y: f64, z: f64| DVec3::new(x, y, z);
    buffer.quad(
        Surface::RoofTiles,
        p(x0, yb, z1),
        p(x1, yb, z1),
        p(x1, yr, zc),
        p(x0, yr, zc),
    );
    buffer.quad(
        Surface::RoofTiles,
        p(x1, yb, z0),
        p(x0, yb, z0),
        p(x0, yr, zc),
        p(x1, yr, zc),
    );
    buffer.polygon(wall, &[p(x0, yb, z0), p(x0, yb, z1), p(x0, yr, zc)]);
    buffer.polygon(wall, &[p(x1, yb, z1), p(x1, yb, z0), p(x1, yr, zc)]);
    buffer.quad(
        Surface::Concrete,
        p(x0, yb, z0),
        p(x1, yb, z0),
        p(x1, yb, z1),
        p(x0, yb, z1),
    );
    // Two chimneys through the south slope.
    for k in [0.25, 0.75] {
        let x = length * k;
        let min = DVec3::new(x - 0.4, top_m, span * 0.62);
        buffer.cuboid(
            Surface::Brick,
            min,
            min + DVec3::new(0.8, 0.3 * span + 0.6, 0.8),
        );
    }
}

/// A circular segment swept along x: a smooth metal skin over the span, flat end walls.
fn vault(
    buffer: &mut MeshBuffer,
    wall: Surface,
    length: f64,
    span: f64,
    top_m: f64,
    segments: usize,
) {
    let overhang = 0.3;
    let (x0, x1) = (-overhang, length + overhang);
    let (z0, z1) = (-overhang, span + overhang);
    let chord = z1 - z0;
    let rise = 0.15 * span;
    let yb = top_m - SINK_M;
    let radius = (chord * chord / 4.0 + rise * rise) / (2.0 * rise);
    let (zc, yc) = ((z0 + z1) / 2.0, yb + rise - radius);
    let half_angle = (chord / 2.0 / radius).asin();
    // Arc from the z0 eave over the top to the z1 eave; the ends are set exactly.
    let arc: Vec<(f64, f64, DVec3)> = (0..=segments)
        .map(|k| {
            let a = -half_angle + 2.0 * half_angle * k as f64 / segments as f64;
            let (z, y) = match k {
                0 => (z0, yb),
                k if k == segments => (z1, yb),
                _ => (zc + radius * a.sin(), yc + radius * a.cos()),
            };
            (z, y, DVec3::new(0.0, a.cos(), a.sin()))
        })
        .collect();
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for &(z, y, n) in &arc {
        positions.extend([DVec3::new(x0, y, z), DVec3::new(x1, y, z)]);
        normals.extend([n, n]);
    }
    let triangles: Vec<[u32; 3]> = (0..segments as u32)
        .flat_map(|k| {
            let (a0, a1, b0, b1) = (2 * k, 2 * k + 1, 2 * k + 2, 2 * k + 3);
            [[a0, b0, b1], [a0, b1, a1]]
        })
        .collect();
    buffer.smooth(Surface::RoofMetal, &positions, &normals, &triangles);
    let end = |x: f64| -> Vec<DVec3> {
        let mut points = vec![DVec3::new(x, yb, z0), DVec3::new(x, yb, z1)];
        points.extend(
            arc[1..segments]
                .iter()
                .rev()
                .map(|&(z, y, _)| DVec3::new(x, y, z)),
        );
        points
    };
    buffer.polygon(wall, &end(x0));
    let mut far = end(x1);
    far.reverse();
    buffer.polygon(wall, &far);
    let p = |x: f64, z: f64| DVec3::new(x, yb, z);
    buffer.quad(
        Surface::Concrete,
        p(x0, z0),
        p(x1, z0),
        p(x1, z1),
        p(x0, z1),
    );
}
