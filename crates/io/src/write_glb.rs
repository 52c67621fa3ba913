//! Placeholder: the GLB writer is being written.

use meshwalk_mesh::Scene;

use crate::WriteError;

/// Encodes `scene` as one binary glTF 2.0 file.
pub fn to_glb(_scene: &Scene) -> Result<Vec<u8>, WriteError> {
    Err(WriteError::Invalid(
        "GLB writing is not supported yet".into(),
    ))
}
