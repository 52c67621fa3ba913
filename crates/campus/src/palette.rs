//! The campus's materials: one per kind of surface, base colours only (no textures
//! ship with the repository), UVs in metres so a later texture tiles.

use meshwalk_mesh::Material;

/// A kind of surface; its discriminant is its index in [`materials`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Surface {
    Brick,
    BrickLight,
    Plaster,
    Concrete,
    Stone,
    Glass,
    Frame,
    Door,
    RoofTiles,
    RoofMetal,
    RoofMembrane,
    Asphalt,
    Marking,
    Paving,
    PavingDark,
    Grass,
    Soil,
    Water,
    Bark,
    LeavesCamphor,
    LeavesGinkgo,
    LeavesPine,
    LeavesWillow,
    LeavesOsmanthus,
    Metal,
    LampGlass,
    Wood,
}

impl Surface {
    pub(crate) const ALL: [Surface; 27] = [
        Surface::Brick,
        Surface::BrickLight,
        Surface::Plaster,
        Surface::Concrete,
        Surface::Stone,
        Surface::Glass,
        Surface::Frame,
        Surface::Door,
        Surface::RoofTiles,
        Surface::RoofMetal,
        Surface::RoofMembrane,
        Surface::Asphalt,
        Surface::Marking,
        Surface::Paving,
        Surface::PavingDark,
        Surface::Grass,
        Surface::Soil,
        Surface::Water,
        Surface::Bark,
        Surface::LeavesCamphor,
        Surface::LeavesGinkgo,
        Surface::LeavesPine,
        Surface::LeavesWillow,
        Surface::LeavesOsmanthus,
        Surface::Metal,
        Surface::LampGlass,
        Surface::Wood,
    ];

    pub(crate) fn index(self) -> usize {
        self as usize
    }

    /// Name and sRGB colour (as an artist would pick it) and alpha.
    fn look(self) -> (&'static str, [u8; 3], f32) {
        match self {
            Surface::Brick => ("brick", [150, 72, 52], 1.0),
            Surface::BrickLight => ("brick-light", [196, 160, 128], 1.0),
            Surface::Plaster => ("plaster", [226, 218, 200], 1.0),
            Surface::Concrete => ("concrete", [170, 170, 165], 1.0),
            Surface::Stone => ("stone", [190, 186, 176], 1.0),
            Surface::Glass => ("glass", [62, 92, 112], 1.0),
            Surface::Frame => ("window-frame", [58, 60, 64], 1.0),
            Surface::Door => ("door", [110, 70, 40], 1.0),
            Surface::RoofTiles => ("roof-tiles", [72, 76, 82], 1.0),
            Surface::RoofMetal => ("roof-metal", [176, 184, 190], 1.0),
            Surface::RoofMembrane => ("roof-membrane", [120, 128, 120], 1.0),
            Surface::Asphalt => ("asphalt", [58, 58, 60], 1.0),
            Surface::Marking => ("road-marking", [235, 235, 228], 1.0),
            Surface::Paving => ("paving", [200, 192, 178], 1.0),
            Surface::PavingDark => ("paving-dark", [150, 140, 128], 1.0),
            Surface::Grass => ("grass", [92, 140, 60], 1.0),
            Surface::Soil => ("soil", [112, 92, 66], 1.0),
            Surface::Water => ("water", [52, 104, 128], 0.85),
            Surface::Bark => ("bark", [88, 64, 46], 1.0),
            Surface::LeavesCamphor => ("leaves-camphor", [58, 104, 44], 1.0),
            Surface::LeavesGinkgo => ("leaves-ginkgo", [150, 170, 60], 1.0),
            Surface::LeavesPine => ("leaves-pine", [36, 72, 44], 1.0),
            Surface::LeavesWillow => ("leaves-willow", [110, 150, 70], 1.0),
            Surface::LeavesOsmanthus => ("leaves-osmanthus", [70, 110, 56], 1.0),
            Surface::Metal => ("metal", [40, 42, 46], 1.0),
            Surface::LampGlass => ("lamp-glass", [255, 240, 200], 1.0),
            Surface::Wood => ("wood", [150, 104, 62], 1.0),
        }
    }
}

/// The sRGB transfer function's inverse: [`Material::base_color`] is linear.
fn srgb_to_linear(c: u8) -> f32 {
    let c = f32::from(c) / 255.0;
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Every surface's material, in [`Surface::ALL`] order.
pub(crate) fn materials() -> Vec<Material> {
    Surface::ALL
        .iter()
        .map(|s| {
            let (name, [r, g, b], alpha) = s.look();
            Material {
                base_color: [
                    srgb_to_linear(r),
                    srgb_to_linear(g),
                    srgb_to_linear(b),
                    alpha,
                ],
                ..Material::named(name)
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn discriminants_are_indices() {
        for (i, s) in Surface::ALL.iter().enumerate() {
            assert_eq!(s.index(), i);
        }
    }
}
