use std::path::PathBuf;

/// A surface's look, as much of it as a phone viewer draws: a base colour and an
/// optional colour texture.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// The name the source file gave it (`newmtl`, 3DS material name, glTF material name).
    pub name: String,
    /// Linear RGBA; alpha below 1 is transparency (`d` / `Tr` in MTL).
    pub base_color: [f32; 4],
    /// The diffuse / base-colour map, if the source names one.
    pub texture: Option<Texture>,
}

impl Material {
    /// A white, untextured material with the given name.
    #[must_use]
    pub fn named(name: impl Into<String>) -> Self {
        Material {
            name: name.into(),
            base_color: [1.0; 4],
            texture: None,
        }
    }
}

/// A texture as the source referenced it, and where its bytes are.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// The reference exactly as written in the source (file name, URI, or image name).
    pub uri: String,
    /// Where the image data is, or that it could not be found.
    pub source: TextureSource,
}

/// Where a texture's bytes come from.
#[derive(Clone, Debug, PartialEq)]
pub enum TextureSource {
    /// A file inside the asset root that exists.
    File(PathBuf),
    /// Bytes carried by the model itself (a GLB buffer view or a `data:` URI).
    Embedded {
        /// `image/png` or `image/jpeg`.
        mime_type: String,
        /// The encoded image.
        bytes: Vec<u8>,
    },
    /// Named by the source but absent, outside the asset root, or a URL; the loader
    /// warned about it and the material keeps its base colour.
    Missing,
}
