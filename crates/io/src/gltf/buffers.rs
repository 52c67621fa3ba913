//! Buffer bytes, resolved without the gltf crate so that nothing outside the asset root
//! is opened, and every byte range checked against the real lengths before use.

use std::borrow::Cow;

use ::gltf::json;
use base64::engine::{DecodePaddingMode, GeneralPurpose, GeneralPurposeConfig};
use base64::Engine;

use crate::{Context, Diagnostic, Location};

/// Exporters disagree about base64 padding; both forms decode.
const BASE64: GeneralPurpose = GeneralPurpose::new(
    &base64::alphabet::STANDARD,
    GeneralPurposeConfig::new().with_decode_padding_mode(DecodePaddingMode::Indifferent),
);

/// The document's buffers, each resolved when first needed: a buffer that only
/// animations use is never read, and a refused one fails only what needs it.
pub(super) struct Buffers<'a> {
    root: &'a json::Root,
    bin: Option<&'a [u8]>,
    file_bytes: usize,
    resolved: Vec<Option<Result<Cow<'a, [u8]>, Diagnostic>>>,
}

impl<'a> Buffers<'a> {
    /// `bin` is the GLB BIN chunk, which a buffer without a `uri` refers to;
    /// `file_bytes` the size of the model file, which bounds what may be allocated
    /// for data the file does not carry.
    pub fn new(root: &'a json::Root, bin: Option<&'a [u8]>, file_bytes: usize) -> Self {
        Buffers {
            root,
            bin,
            file_bytes,
            resolved: vec![None; root.buffers.len()],
        }
    }

    /// The document the buffers belong to.
    pub fn root(&self) -> &'a json::Root {
        self.root
    }

    /// The size of the model file.
    pub fn file_bytes(&self) -> usize {
        self.file_bytes
    }

    /// The bytes of buffer view `index`, checked against its buffer.
    pub fn view(&mut self, index: usize, context: &Context) -> Result<&[u8], Diagnostic> {
        let here = Location::Item(format!("bufferView {index}"));
        let view = self
            .root
            .buffer_views
            .get(index)
            .ok_or_else(|| context.error(here.clone(), "does not exist"))?;
        let buffer_index = view.buffer.value();
        let start = view.byte_offset.map_or(0, |o| o.0);
        let length = view.byte_length.0;
        let buffer = self.buffer(buffer_index, context)?;
        let end = start.saturating_add(length);
        usize::try_from(start)
            .ok()
            .zip(usize::try_from(end).ok())
            .and_then(|(start, end)| buffer.get(start..end))
            .ok_or_else(|| {
                context.error(
                    here,
                    format!(
                        "bytes {start}..{end} run past buffer {buffer_index}, which has {} bytes",
                        buffer.len()
                    ),
                )
            })
    }

    /// The bytes of buffer `index`, exactly its `byteLength` long.
    fn buffer(&mut self, index: usize, context: &Context) -> Result<&[u8], Diagnostic> {
        let here = Location::Item(format!("buffer {index}"));
        let slot = self
            .resolved
            .get_mut(index)
            .ok_or_else(|| context.error(here.clone(), "does not exist"))?;
        let resolved = slot.get_or_insert_with(|| match self.root.buffers.get(index) {
            Some(buffer) => resolve(buffer, index, self.bin, context),
            None => Err(context.error(here, "does not exist")),
        });
        match resolved {
            Ok(bytes) => Ok(bytes),
            Err(error) => Err(error.clone()),
        }
    }
}

fn resolve<'a>(
    buffer: &json::Buffer,
    index: usize,
    bin: Option<&'a [u8]>,
    context: &Context,
) -> Result<Cow<'a, [u8]>, Diagnostic> {
    let here = || Location::Item(format!("buffer {index}"));
    let (bytes, origin): (Cow<[u8]>, &str) = match buffer.uri.as_deref() {
        None => {
            let bin = bin.filter(|_| index == 0).ok_or_else(|| {
                context.error(here(), "has no uri and there is no GLB BIN chunk for it")
            })?;
            (Cow::Borrowed(bin), "the BIN chunk")
        }
        Some(uri) if is_data_uri(uri) => {
            let bytes = decode_data_uri(uri).map_err(|why| context.error(here(), why))?;
            (Cow::Owned(bytes.1), "its data: URI")
        }
        Some(uri) => {
            let bytes = read_relative(uri, context).map_err(|why| context.error(here(), why))?;
            (Cow::Owned(bytes), "its file")
        }
    };
    let declared = buffer.byte_length.0;
    if (bytes.len() as u64) < declared {
        return Err(context.error(
            here(),
            format!(
                "byteLength is {declared} but {origin} holds only {} bytes",
                bytes.len()
            ),
        ));
    }
    // Views are checked against byteLength, not against the (padded) data.
    Ok(match bytes {
        Cow::Borrowed(b) => Cow::Borrowed(b.get(..declared as usize).unwrap_or(b)),
        Cow::Owned(mut b) => {
            b.truncate(declared as usize);
            Cow::Owned(b)
        }
    })
}

/// Whether `uri` carries its data inline.
pub(super) fn is_data_uri(uri: &str) -> bool {
    uri.get(..5)
        .is_some_and(|s| s.eq_ignore_ascii_case("data:"))
}

/// The media type and bytes of a `data:` URI, base64 or percent-encoded.
pub(super) fn decode_data_uri(uri: &str) -> Result<(String, Vec<u8>), String> {
    let rest = uri.get(5..).unwrap_or_default();
    let (header, payload) = rest
        .split_once(',')
        .ok_or("has a data: URI without a ',' before its data")?;
    match header.strip_suffix(";base64") {
        Some(media_type) => BASE64
            .decode(payload.trim())
            .map(|bytes| (media_type.to_string(), bytes))
            .map_err(|e| format!("has a data: URI whose base64 does not decode: {e}")),
        None => Ok((
            header.to_string(),
            percent_encoding::percent_decode_str(payload).collect(),
        )),
    }
}

/// The bytes of a file a relative, percent-encoded URI names, through the asset source.
fn read_relative(uri: &str, context: &Context) -> Result<Vec<u8>, String> {
    let reference = percent_decoded(uri)?;
    context
        .assets
        .read(&reference)
        .map(|(_, bytes)| bytes)
        .map_err(|refusal| format!("uri {uri:?} {refusal}"))
}

/// URIs escape spaces and non-ASCII names (`my%20wall.png`); files do not.
pub(super) fn percent_decoded(uri: &str) -> Result<String, String> {
    percent_encoding::percent_decode_str(uri)
        .decode_utf8()
        .map(Cow::into_owned)
        .map_err(|_| format!("uri {uri:?} is not UTF-8 once percent-decoded"))
}
