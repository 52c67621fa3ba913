//! Material chunks (0xAFFF) and the name lookup that face material groups go through.

use std::collections::HashMap;

use meshwalk_mesh::{Material, SceneBuilder, Texture, TextureSource};

use super::chunk::{Chunk, Read};
use crate::{image_problem, Context, Location};

const NAME: u16 = 0xA000;
const DIFFUSE: u16 = 0xA020;
const TRANSPARENCY: u16 = 0xA050;
const TEXTURE_MAP: u16 = 0xA200;
const MAP_FILENAME: u16 = 0xA300;

const COLOR_F32: u16 = 0x0010;
const COLOR_U8: u16 = 0x0011;
const GAMMA_COLOR_U8: u16 = 0x0012;
const GAMMA_COLOR_F32: u16 = 0x0013;
const PERCENT_U16: u16 = 0x0030;
const PERCENT_F32: u16 = 0x0031;

/// The name faces use for triangles that no material group lists.
pub(super) const DEFAULT_MATERIAL: &str = "default";

/// Parses a material chunk (0xAFFF) and resolves its texture through the asset source.
pub(super) fn parse(chunk: Chunk, context: &mut Context) -> Read<Material> {
    let mut material = Material::named("");
    let mut texture = None;
    for child in chunk.children() {
        let child = child?;
        match child.id {
            NAME => material.name = child.fields().name("material name")?,
            DIFFUSE => {
                if let Some([r, g, b]) = colour(child)? {
                    material.base_color = [r, g, b, material.base_color[3]];
                }
            }
            TRANSPARENCY => {
                if let Some(transparency) = percentage(child)? {
                    material.base_color[3] = 1.0 - transparency;
                }
            }
            TEXTURE_MAP => texture = map_filename(child)?.or(texture),
            _ => {}
        }
    }
    if let Some((uri, location)) = texture {
        material.texture = Some(locate_texture(uri, location, &material.name, context));
    }
    Ok(material)
}

/// A colour chunk's value in [0, 1]. 3ds Max writes a colour twice, plain and gamma
/// corrected; the plain one is the linear value meshwalk stores, so it wins.
fn colour(chunk: Chunk) -> Read<Option<[f32; 3]>> {
    let mut linear = None;
    let mut gamma = None;
    for child in chunk.children() {
        let child = child?;
        let mut fields = child.fields();
        let rgb = match child.id {
            COLOR_F32 | GAMMA_COLOR_F32 => [
                fields.finite_f32("red")?,
                fields.finite_f32("green")?,
                fields.finite_f32("blue")?,
            ],
            COLOR_U8 | GAMMA_COLOR_U8 => [
                f32::from(fields.u8("red")?) / 255.0,
                f32::from(fields.u8("green")?) / 255.0,
                f32::from(fields.u8("blue")?) / 255.0,
            ],
            _ => continue,
        };
        let rgb = rgb.map(|c| c.clamp(0.0, 1.0));
        match child.id {
            COLOR_F32 | COLOR_U8 => linear = Some(rgb),
            _ => gamma = Some(rgb),
        }
    }
    Ok(linear.or(gamma))
}

/// A percentage chunk's value as a fraction in [0, 1]: the u16 form counts 0–100, the
/// f32 form is already a fraction (as lib3ds reads them).
fn percentage(chunk: Chunk) -> Read<Option<f32>> {
    let mut value = None;
    for child in chunk.children() {
        let child = child?;
        let mut fields = child.fields();
        value = match child.id {
            PERCENT_U16 => Some(f32::from(fields.u16("percentage")?) / 100.0),
            PERCENT_F32 => Some(fields.finite_f32("percentage")?),
            _ => value,
        };
    }
    Ok(value.map(|v| v.clamp(0.0, 1.0)))
}

/// The file name a texture map chunk (0xA200) names, with where it is named.
fn map_filename(chunk: Chunk) -> Read<Option<(String, Location)>> {
    let mut filename = None;
    for child in chunk.children() {
        let child = child?;
        if child.id == MAP_FILENAME {
            let name = child.fields().name("texture file name")?;
            filename = (!name.is_empty()).then(|| (name, child.location()));
        }
    }
    Ok(filename)
}

fn locate_texture(
    uri: String,
    location: Location,
    material: &str,
    context: &mut Context,
) -> Texture {
    let source = match context.assets.locate(&uri) {
        Ok(path) => TextureSource::File(path),
        Err(refusal) => {
            let message =
                format!("texture {uri} of material '{material}' {refusal}; using its colour");
            context.warn(location.clone(), message);
            TextureSource::Missing
        }
    };
    let texture = Texture { uri, source };
    if let Some(problem) = image_problem(&texture) {
        context.warn(location, format!("{problem} (material '{material}')"));
    }
    texture
}

/// Materials by name, so face groups find theirs and a name is added once.
#[derive(Default)]
pub(super) struct Palette {
    by_name: HashMap<String, u32>,
}

impl Palette {
    /// Adds a parsed material; a second material of the same name is kept in the scene
    /// but faces keep using the first, with a warning, since the file cannot tell them
    /// apart either.
    pub fn define(
        &mut self,
        material: Material,
        location: Location,
        builder: &mut SceneBuilder,
        context: &mut Context,
    ) {
        if self.by_name.contains_key(&material.name) {
            let message = format!(
                "material '{}' is defined twice; faces use the first",
                material.name
            );
            context.warn(location, message);
            builder.add_material(material);
            return;
        }
        let name = material.name.clone();
        let index = builder.add_material(material);
        self.by_name.insert(name, index);
    }

    /// The index of the material `name`. A name that no material chunk defines gets a
    /// white material, with a warning, so the faces keep their grouping.
    pub fn resolve(
        &mut self,
        name: &str,
        location: Location,
        builder: &mut SceneBuilder,
        context: &mut Context,
    ) -> u32 {
        if let Some(&index) = self.by_name.get(name) {
            return index;
        }
        let message = format!("material '{name}' is not defined; using white");
        context.warn(location, message);
        self.insert_white(name, builder)
    }

    /// The material for faces that no material group lists, created on first use.
    pub fn default_material(&mut self, builder: &mut SceneBuilder) -> u32 {
        match self.by_name.get(DEFAULT_MATERIAL) {
            Some(&index) => index,
            None => self.insert_white(DEFAULT_MATERIAL, builder),
        }
    }

    fn insert_white(&mut self, name: &str, builder: &mut SceneBuilder) -> u32 {
        let index = builder.add_material(Material::named(name));
        self.by_name.insert(name.to_owned(), index);
        index
    }
}
