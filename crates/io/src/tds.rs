//! Autodesk 3D Studio (.3ds), read by meshwalk's own chunk parser.
//!
//! What becomes what:
//! - Each named object (0x4000) with a triangle mesh (0x4100) becomes one object whose
//!   name is kept byte for byte (it is what a long-press shows). Lights (0x4600) and
//!   cameras (0x4700) have no mesh and are skipped.
//! - Face material groups (0x4130) give per-face materials, several per mesh; faces are
//!   reordered so that each material is one range. Faces no group lists use a white
//!   material named `default`; a group naming an undefined material gets a white one of
//!   that name, with a warning.
//! - Smoothing groups (0x4150) give vertex normals, splitting vertices where hard edges
//!   meet (see `smoothing`). A mesh without them has no normals.
//! - Materials (0xAFFF) give a diffuse colour, transparency as alpha, and a texture map
//!   located through the asset source; a texture that cannot be found is a warning.
//! - Texture coordinates (0x4140) whose count differs from the vertex count are dropped
//!   with a warning: the geometry is sound, and an untextured wall beats a missing one.
//!
//! **Vertices are used raw.** 3DS stores mesh vertices in the scene frame already, and
//! most tools draw them as they are. The local matrix (0x4160) is read and checked but
//! not applied, and the keyframer (0xB000) is skipped. assimp instead rebuilds the
//! keyframer's node hierarchy, which moves objects wherever its pivots and tracks
//! disagree with the mesh data (koupelna4's objects land elsewhere in assimp).
//!
//! Damaged files fail with one line naming the chunk and its byte offset. Every length
//! and count is checked against the bytes its parent holds before it is used, so no
//! input reads out of bounds or reserves more memory than it occupies. The parser
//! descends only into the chunks it knows, each at its one place (at most six deep:
//! main › editor › object › mesh › faces › material group), and skips every other
//! chunk by its length without looking inside, so no nesting can make it recurse.

mod chunk;
mod material;
mod mesh;
mod smoothing;

use meshwalk_mesh::SceneBuilder;

use self::chunk::{Fault, Read};
use self::material::Palette;
use crate::{Built, Context, Location};

const MAIN: u16 = 0x4D4D;
const EDITOR: u16 = 0x3D3D;
const MATERIAL: u16 = 0xAFFF;
const OBJECT: u16 = 0x4000;

pub(crate) fn parse(bytes: &[u8], context: &mut Context) -> Built {
    read_file(bytes, context).map_err(|fault| context.fail(fault))
}

fn read_file(bytes: &[u8], context: &mut Context) -> Read<SceneBuilder> {
    // Checked before the length, so that another format gets a plain answer rather
    // than a complaint about a chunk length.
    if !bytes.starts_with(&MAIN.to_le_bytes()) {
        return Err(Fault {
            location: Location::Byte(0),
            message: format!("not a 3DS file: it does not start with the main chunk 0x{MAIN:04X}"),
        });
    }
    let mut top_level = chunk::top_level(bytes);
    let main = top_level.next().transpose()?.ok_or_else(|| Fault {
        location: Location::File,
        message: "file is empty".into(),
    })?;
    let trailing = bytes.len() - chunk::HEADER_BYTES - main.body.len();
    if trailing > 0 {
        let end = bytes.len() - trailing;
        let message = format!("{trailing} bytes after the main chunk are ignored");
        context.warn(Location::Byte(end as u64), message);
    }

    let mut builder = SceneBuilder::default();
    let mut palette = Palette::default();
    // Objects are read after every material, so that a group naming a material defined
    // later in the file still finds it.
    let mut objects = Vec::new();
    for section in main.children() {
        let section = section?;
        if section.id != EDITOR {
            continue;
        }
        for item in section.children() {
            let item = item?;
            match item.id {
                MATERIAL => {
                    let material = material::parse(item, context)?;
                    palette.define(material, item.location(), &mut builder, context);
                }
                OBJECT => objects.push(item),
                _ => {}
            }
        }
    }
    for object in objects {
        mesh::parse_object(object, &mut palette, &mut builder, context)?;
    }
    Ok(builder)
}
