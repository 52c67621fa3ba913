//! Materials: name, base colour, and the base-colour texture's image.

use ::gltf::json;
use meshwalk_mesh::{Material, Texture, TextureSource};

use super::buffers::{decode_data_uri, is_data_uri, percent_decoded, Buffers};
use crate::{image_problem, Context, Location};

/// Every material of the document, in order, so glTF material `i` is meshwalk's `i`.
/// A texture that cannot be had is a warning and [`TextureSource::Missing`].
pub(super) fn read(
    root: &json::Root,
    buffers: &mut Buffers,
    context: &mut Context,
) -> Vec<Material> {
    let mut images: Vec<Option<Texture>> = vec![None; root.images.len()];
    root.materials
        .iter()
        .enumerate()
        .map(|(index, material)| {
            let pbr = &material.pbr_metallic_roughness;
            let image = pbr
                .base_color_texture
                .as_ref()
                .and_then(|info| root.textures.get(info.index.value()))
                .map(|texture| texture.source.value());
            let texture = image.and_then(|image| {
                let slot = images.get_mut(image)?;
                Some(
                    slot.get_or_insert_with(|| image_texture(root, buffers, image, context))
                        .clone(),
                )
            });
            Material {
                name: material
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("material {index}")),
                base_color: pbr.base_color_factor.0,
                texture,
            }
        })
        .collect()
}

fn image_texture(
    root: &json::Root,
    buffers: &mut Buffers,
    index: usize,
    context: &mut Context,
) -> Texture {
    let here = || Location::Item(format!("image {index}"));
    let Some(image) = root.images.get(index) else {
        context.warn(here(), "does not exist; the material keeps its base colour");
        return missing(format!("image {index}"));
    };
    let label = image
        .name
        .clone()
        .unwrap_or_else(|| format!("image {index}"));
    let declared_mime = image.mime_type.as_ref().map(|m| m.0.clone());
    let found = match (&image.uri, image.buffer_view) {
        (Some(uri), _) if is_data_uri(uri) => decode_data_uri(uri).map(|(media_type, bytes)| {
            let texture = embedded(declared_mime.or(Some(media_type)), bytes);
            (label.clone(), texture)
        }),
        (Some(uri), _) => percent_decoded(uri).and_then(|reference| {
            let path = context
                .assets
                .locate(&reference)
                .map_err(|refusal| format!("uri {uri:?} {refusal}"))?;
            Ok((uri.clone(), TextureSource::File(path)))
        }),
        (None, Some(view)) => buffers
            .view(view.value(), context)
            .map(|bytes| (label.clone(), embedded(declared_mime, bytes.to_vec())))
            .map_err(|error| match error.location {
                Location::Item(item) => format!("{item}: {}", error.message),
                _ => error.message,
            }),
        (None, None) => Err("has neither a uri nor a bufferView".into()),
    };
    match found {
        Ok((uri, source)) => {
            let texture = Texture { uri, source };
            if let Some(problem) = image_problem(&texture) {
                context.warn(here(), problem);
            }
            texture
        }
        Err(why) => {
            context.warn(here(), format!("{why}; the material keeps its base colour"));
            missing(
                image
                    .uri
                    .clone()
                    .filter(|u| !is_data_uri(u))
                    .unwrap_or(label),
            )
        }
    }
}

fn embedded(declared_mime: Option<String>, bytes: Vec<u8>) -> TextureSource {
    let mime_type = declared_mime
        .filter(|m| !m.is_empty())
        .or_else(|| sniff_mime(&bytes).map(str::to_string))
        .unwrap_or_default();
    TextureSource::Embedded { mime_type, bytes }
}

fn missing(uri: String) -> Texture {
    Texture {
        uri,
        source: TextureSource::Missing,
    }
}

/// The image type magic bytes announce: the two formats glTF core allows.
pub(crate) fn sniff_mime(bytes: &[u8]) -> Option<&'static str> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        Some("image/png")
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        Some("image/jpeg")
    } else {
        None
    }
}
