//! Accessors, read with every length checked against the bytes actually present
//! before a single element is decoded (the gltf crate's reader slices unchecked).

use ::gltf::json;
use json::accessor::ComponentType;
use json::validation::Checked;

use super::buffers::Buffers;
use crate::{Context, Diagnostic, Location};

/// Reads accessor `index`, which must be of `N`-component vectors, as floats
/// (integer components scaled to [0, 1] or [−1, 1] when `normalized`).
pub(super) fn read_vectors<const N: usize>(
    buffers: &mut Buffers,
    index: usize,
    context: &Context,
) -> Result<Vec<[f32; N]>, Diagnostic> {
    let layout = layout(buffers.root(), index, N, context)?;
    let components = read(buffers, index, layout, context, |bytes| {
        component_f32(layout, bytes)
    })?;
    Ok(components
        .chunks_exact(N)
        .map(|c| std::array::from_fn(|i| c.get(i).copied().unwrap_or_default()))
        .collect())
}

/// Reads accessor `index`, which must be of unsigned integer scalars, as indices.
pub(super) fn read_indices(
    buffers: &mut Buffers,
    index: usize,
    context: &Context,
) -> Result<Vec<u32>, Diagnostic> {
    let layout = layout(buffers.root(), index, 1, context)?;
    if !matches!(
        layout.component,
        ComponentType::U8 | ComponentType::U16 | ComponentType::U32
    ) {
        return Err(context.error(
            accessor_location(index),
            format!(
                "indices must be unsigned bytes, shorts or ints, not {:?}",
                layout.component
            ),
        ));
    }
    read(buffers, index, layout, context, |bytes| {
        component_u32(layout.component, bytes)
    })
}

/// What one element of an accessor is made of.
#[derive(Clone, Copy)]
struct Layout {
    component: ComponentType,
    components: usize,
    normalized: bool,
}

impl Layout {
    fn element_bytes(self) -> usize {
        self.component.size() * self.components
    }
}

fn accessor_location(index: usize) -> Location {
    Location::Item(format!("accessor {index}"))
}

fn layout(
    root: &json::Root,
    index: usize,
    components: usize,
    context: &Context,
) -> Result<Layout, Diagnostic> {
    let here = || accessor_location(index);
    let accessor = root
        .accessors
        .get(index)
        .ok_or_else(|| context.error(here(), "does not exist"))?;
    let Checked::Valid(kind) = accessor.type_ else {
        return Err(context.error(here(), "has an unknown type"));
    };
    if kind.multiplicity() != components {
        return Err(context.error(
            here(),
            format!("is {kind:?}, but {components} components per element are needed"),
        ));
    }
    let Checked::Valid(json::accessor::GenericComponentType(component)) = accessor.component_type
    else {
        return Err(context.error(here(), "has an unknown componentType"));
    };
    Ok(Layout {
        component,
        components,
        normalized: accessor.normalized,
    })
}

/// Every component of every element, dense data first, sparse substitutions applied.
fn read<T: Copy + Default>(
    buffers: &mut Buffers,
    index: usize,
    layout: Layout,
    context: &Context,
    decode: impl Fn(&[u8]) -> T,
) -> Result<Vec<T>, Diagnostic> {
    let here = || accessor_location(index);
    let root = buffers.root();
    let accessor = root
        .accessors
        .get(index)
        .ok_or_else(|| context.error(here(), "does not exist"))?;
    let count = usize::try_from(accessor.count.0)
        .map_err(|_| context.error(here(), "count does not fit in memory"))?;
    let mut values = match accessor.buffer_view {
        Some(view) => read_dense(
            buffers,
            index,
            layout,
            count,
            view.value(),
            context,
            &decode,
        )?,
        None => zero_filled(buffers, index, layout, count, context)?,
    };
    if let Some(sparse) = &accessor.sparse {
        apply_sparse(
            buffers,
            index,
            layout,
            sparse,
            context,
            &decode,
            &mut values,
        )?;
    }
    Ok(values)
}

/// Elements laid out `stride` bytes apart in a buffer view.
fn read_dense<T: Copy + Default>(
    buffers: &mut Buffers,
    index: usize,
    layout: Layout,
    count: usize,
    view_index: usize,
    context: &Context,
    decode: &impl Fn(&[u8]) -> T,
) -> Result<Vec<T>, Diagnostic> {
    let here = || accessor_location(index);
    let root = buffers.root();
    let offset = root
        .accessors
        .get(index)
        .and_then(|a| a.byte_offset)
        .map_or(0, |o| o.0);
    let element = layout.element_bytes();
    let stride = root
        .buffer_views
        .get(view_index)
        .and_then(|v| v.byte_stride)
        .map_or(element, |s| s.0);
    if stride < element {
        return Err(context.error(
            here(),
            format!("bufferView {view_index} has byteStride {stride}, less than the {element}-byte elements"),
        ));
    }
    let bytes = buffers.view(view_index, context)?;
    let needed = bytes_needed(offset, stride, element, count);
    if needed.is_none_or(|needed| needed > bytes.len() as u64) {
        let at = if offset == 0 {
            String::new()
        } else {
            format!(" from byte {offset}")
        };
        let spacing = if stride == element {
            String::new()
        } else {
            format!(" {stride} bytes apart")
        };
        let needed = needed.map_or("more than 2^64".into(), |n| n.to_string());
        return Err(context.error(
            here(),
            format!(
                "{count} elements of {element} bytes{spacing}{at} need {needed} bytes but bufferView {view_index} has {}",
                bytes.len()
            ),
        ));
    }
    let size = layout.component.size();
    let mut values = Vec::with_capacity(count * layout.components);
    for i in 0..count {
        let start = offset as usize + i * stride;
        let element_bytes = bytes.get(start..start + element).unwrap_or_default();
        values.extend(element_bytes.chunks_exact(size).map(decode));
    }
    Ok(values)
}

/// `offset + stride × (count − 1) + element`, or `None` on overflow.
fn bytes_needed(offset: u64, stride: usize, element: usize, count: usize) -> Option<u64> {
    if count == 0 {
        return Some(offset);
    }
    let last = (stride as u64).checked_mul(count as u64 - 1)?;
    offset.checked_add(last)?.checked_add(element as u64)
}

/// An accessor without a buffer view is all zeros (sparse data may follow). Its count
/// costs nothing in the file, so it is bounded by the file's size: a few bytes must not
/// make meshwalk allocate gigabytes.
fn zero_filled<T: Copy + Default>(
    buffers: &Buffers,
    index: usize,
    layout: Layout,
    count: usize,
    context: &Context,
) -> Result<Vec<T>, Diagnostic> {
    if count > buffers.file_bytes() {
        return Err(context.error(
            accessor_location(index),
            format!(
                "{count} elements without a bufferView are more than a {}-byte file justifies",
                buffers.file_bytes()
            ),
        ));
    }
    Ok(vec![T::default(); count * layout.components])
}

fn apply_sparse<T: Copy + Default>(
    buffers: &mut Buffers,
    index: usize,
    layout: Layout,
    sparse: &json::accessor::sparse::Sparse,
    context: &Context,
    decode: &impl Fn(&[u8]) -> T,
    values: &mut [T],
) -> Result<(), Diagnostic> {
    let here = || accessor_location(index);
    let count = values.len() / layout.components;
    let sparse_count = usize::try_from(sparse.count.0)
        .map_err(|_| context.error(here(), "sparse count does not fit in memory"))?;
    let Checked::Valid(json::accessor::IndexComponentType(index_component)) =
        sparse.indices.component_type
    else {
        return Err(context.error(here(), "has an unknown sparse index componentType"));
    };
    let index_size = index_component.size();
    let indices = Span {
        part: "indices",
        view: sparse.indices.buffer_view.value(),
        offset: sparse.indices.byte_offset.0,
        count: sparse_count,
        size: index_size,
    };
    let targets = sparse_slice(buffers, index, &indices, context)?
        .chunks_exact(index_size)
        .map(|bytes| component_u32(index_component, bytes) as usize)
        .collect::<Vec<_>>();
    let element = layout.element_bytes();
    let replacements = Span {
        part: "values",
        view: sparse.values.buffer_view.value(),
        offset: sparse.values.byte_offset.0,
        count: sparse_count,
        size: element,
    };
    let replacements = sparse_slice(buffers, index, &replacements, context)?;
    for (target, element_bytes) in targets.into_iter().zip(replacements.chunks_exact(element)) {
        if target >= count {
            return Err(context.error(
                here(),
                format!("sparse index {target} is not below the count {count}"),
            ));
        }
        let components = element_bytes.chunks_exact(layout.component.size());
        let start = target * layout.components;
        for (slot, bytes) in values.iter_mut().skip(start).zip(components) {
            *slot = decode(bytes);
        }
    }
    Ok(())
}

/// `count` tightly packed items of `size` bytes at `offset` in buffer view `view`:
/// the indices or the values of a sparse accessor.
struct Span {
    part: &'static str,
    view: usize,
    offset: u64,
    count: usize,
    size: usize,
}

/// The bytes of `span`, checked against its view.
fn sparse_slice<'b>(
    buffers: &'b mut Buffers,
    index: usize,
    span: &Span,
    context: &Context,
) -> Result<&'b [u8], Diagnostic> {
    let Span {
        part,
        view,
        offset,
        count,
        size,
    } = *span;
    let bytes = buffers.view(view, context)?;
    let available = bytes.len();
    let needed = (count as u64)
        .checked_mul(size as u64)
        .and_then(|n| n.checked_add(offset));
    needed
        .and_then(|end| bytes.get(usize::try_from(offset).ok()?..usize::try_from(end).ok()?))
        .ok_or_else(|| {
            context.error(
                accessor_location(index),
                format!(
                    "{count} sparse {part} of {size} bytes from byte {offset} run past bufferView {view}, which has {available} bytes"
                ),
            )
        })
}

fn component_f32(layout: Layout, bytes: &[u8]) -> f32 {
    let normalized = layout.normalized;
    match layout.component {
        ComponentType::F32 => bytes.first_chunk().map_or(0.0, |b| f32::from_le_bytes(*b)),
        ComponentType::U8 if normalized => f32::from(bytes.first().copied().unwrap_or(0)) / 255.0,
        ComponentType::I8 if normalized => (f32::from(i8_at(bytes)) / 127.0).max(-1.0),
        ComponentType::U16 if normalized => f32::from(u16_at(bytes)) / 65535.0,
        ComponentType::I16 if normalized => (f32::from(i16_at(bytes)) / 32767.0).max(-1.0),
        ComponentType::I8 => f32::from(i8_at(bytes)),
        ComponentType::I16 => f32::from(i16_at(bytes)),
        ComponentType::U8 | ComponentType::U16 | ComponentType::U32 => {
            component_u32(layout.component, bytes) as f32
        }
    }
}

fn component_u32(component: ComponentType, bytes: &[u8]) -> u32 {
    match component {
        ComponentType::U8 => u32::from(bytes.first().copied().unwrap_or(0)),
        ComponentType::U16 => u32::from(u16_at(bytes)),
        _ => bytes.first_chunk().map_or(0, |b| u32::from_le_bytes(*b)),
    }
}

fn i8_at(bytes: &[u8]) -> i8 {
    bytes.first().map_or(0, |&b| b as i8)
}

fn u16_at(bytes: &[u8]) -> u16 {
    bytes.first_chunk().map_or(0, |b| u16::from_le_bytes(*b))
}

fn i16_at(bytes: &[u8]) -> i16 {
    bytes.first_chunk().map_or(0, |b| i16::from_le_bytes(*b))
}
