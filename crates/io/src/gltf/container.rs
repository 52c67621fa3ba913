//! The GLB container: a 12-byte header, a JSON chunk, then an optional BIN chunk.
//!
//! Split here rather than by the gltf crate, whose GLB reader subtracts the header size
//! from the declared length without checking it, and reports no byte offsets.

use crate::{Context, Diagnostic, Location};

const MAGIC: &[u8; 4] = b"glTF";
const HEADER_BYTES: usize = 12;
const CHUNK_HEADER_BYTES: usize = 8;
const JSON_CHUNK: u32 = 0x4E4F_534A;
const BIN_CHUNK: u32 = 0x004E_4942;

/// The chunks of a GLB file, borrowed from it.
pub(super) struct Glb<'a> {
    pub json: &'a [u8],
    pub bin: Option<&'a [u8]>,
}

/// Whether `bytes` is a GLB container rather than glTF JSON.
pub(super) fn is_glb(bytes: &[u8]) -> bool {
    bytes.starts_with(MAGIC)
}

/// Splits a GLB file into its JSON and BIN chunks, checking every declared length.
pub(super) fn split<'a>(bytes: &'a [u8], context: &mut Context) -> Result<Glb<'a>, Diagnostic> {
    if bytes.len() < HEADER_BYTES {
        return Err(context.error(
            Location::Byte(0),
            format!(
                "truncated GLB: the header needs {HEADER_BYTES} bytes, the file has {}",
                bytes.len()
            ),
        ));
    }
    let version = u32_at(bytes, 4).unwrap_or_default();
    if version != 2 {
        return Err(context.error(
            Location::Byte(4),
            format!("GLB version {version} is not supported (expected 2)"),
        ));
    }
    let declared = u32_at(bytes, 8).unwrap_or_default() as usize;
    if declared > bytes.len() {
        return Err(context.error(
            Location::Byte(8),
            format!(
                "truncated GLB: the header declares {declared} bytes, the file has {}",
                bytes.len()
            ),
        ));
    }
    if declared < bytes.len() {
        context.warn(
            Location::Byte(declared as u64),
            format!(
                "{} bytes after the GLB's declared end are ignored",
                bytes.len() - declared
            ),
        );
    }
    let bytes = bytes.get(..declared).unwrap_or(bytes);
    let (kind, json, mut next) = chunk_at(bytes, HEADER_BYTES, context)?;
    if kind != JSON_CHUNK {
        return Err(context.error(
            Location::Byte(HEADER_BYTES as u64 + 4),
            "the first GLB chunk is not JSON",
        ));
    }
    let mut bin = None;
    while next < bytes.len() {
        let (kind, data, after) = chunk_at(bytes, next, context)?;
        // Only the first BIN chunk is buffer 0; other chunk types are extensions'.
        if kind == BIN_CHUNK && bin.is_none() {
            bin = Some(data);
        }
        next = after;
    }
    Ok(Glb { json, bin })
}

/// The chunk whose header starts at `offset`: its type, its data, and where the next
/// chunk starts.
fn chunk_at<'a>(
    bytes: &'a [u8],
    offset: usize,
    context: &Context,
) -> Result<(u32, &'a [u8], usize), Diagnostic> {
    let (Some(length), Some(kind)) = (u32_at(bytes, offset), u32_at(bytes, offset + 4)) else {
        return Err(context.error(
            Location::Byte(offset as u64),
            format!(
                "truncated GLB: a chunk header needs {CHUNK_HEADER_BYTES} bytes, {} remain",
                bytes.len().saturating_sub(offset)
            ),
        ));
    };
    let start = offset + CHUNK_HEADER_BYTES;
    let end = start.checked_add(length as usize);
    match end.and_then(|end| bytes.get(start..end)) {
        Some(data) => Ok((kind, data, start + data.len())),
        None => Err(context.error(
            Location::Byte(offset as u64),
            format!(
                "GLB chunk of {length} bytes runs past the end of the file ({} bytes remain)",
                bytes.len().saturating_sub(start)
            ),
        )),
    }
}

fn u32_at(bytes: &[u8], offset: usize) -> Option<u32> {
    let word = bytes.get(offset..offset.checked_add(4)?)?;
    Some(u32::from_le_bytes(word.try_into().ok()?))
}
