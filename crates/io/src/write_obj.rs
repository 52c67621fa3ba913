//! Placeholder: the OBJ writer is being written.

use meshwalk_mesh::Scene;

/// The text of an OBJ file and of the MTL library it names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ObjFiles {
    /// The `.obj` text.
    pub obj: String,
    /// The `.mtl` text.
    pub mtl: String,
}

/// Encodes `scene` as OBJ text naming `mtl_name`; `texture_references[i]` is what the
/// MTL's `map_Kd` says for material `i`.
pub fn to_obj(_scene: &Scene, _mtl_name: &str, _texture_references: &[Option<String>]) -> ObjFiles {
    ObjFiles {
        obj: String::new(),
        mtl: String::new(),
    }
}
