//! The bytes of a glTF file's buffers and images, and its accessors read from them.
//! Every offset, stride and count is checked, with overflow-checked arithmetic, against
//! the bytes that are really there: a truncated buffer or an accessor past its view is
//! an error that names it, never an index out of bounds. (The `gltf` crate's own
//! readers index slices on unchecked lengths, so they are not used.)

use std::path::{Path, PathBuf};

use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::{Accessor, Document};
use base64::Engine as _;

use super::{Input, element};
use crate::scene::input::{MAX_IMAGE_FILE_BYTES, MAX_MESH_FILE_BYTES};

/// Every buffer's bytes, in the file's order, each cut to its declared `byteLength`.
pub(super) struct Buffers(Vec<Vec<u8>>);

impl Buffers {
    /// Reads every buffer of `document`: the GLB binary chunk (`blob`), a `data:` URI
    /// or a file next to the glTF file. A buffer shorter than its `byteLength` is an
    /// error (one longer is cut: the GLB chunk may carry up to 3 bytes of padding).
    pub(super) fn load(
        document: &Document,
        blob: Option<&[u8]>,
        input: &Input<'_>,
    ) -> Result<Buffers, String> {
        let mut buffers = Vec::with_capacity(document.buffers().len());
        for buffer in document.buffers() {
            let name = element("buffer", buffer.index(), buffer.name());
            let mut bytes = match buffer.source() {
                ::gltf::buffer::Source::Bin => blob
                    .ok_or_else(|| {
                        format!("{name} is the GLB binary chunk, but the file has none")
                    })?
                    .to_vec(),
                ::gltf::buffer::Source::Uri(uri) => input
                    .read_uri(uri, MAX_MESH_FILE_BYTES)
                    .map_err(|e| format!("{name}: {e}"))?,
            };
            let declared = buffer.length();
            if bytes.len() < declared {
                return Err(format!(
                    "{name} declares {declared} bytes (`byteLength`) but holds {}",
                    bytes.len()
                ));
            }
            bytes.truncate(declared);
            buffers.push(bytes);
        }
        Ok(Buffers(buffers))
    }

    /// The bytes of buffer view `view`, checked to lie within its buffer.
    pub(super) fn view<'a>(&'a self, view: &::gltf::buffer::View<'_>) -> Result<&'a [u8], String> {
        let name = element("buffer view", view.index(), view.name());
        let buffer = self
            .0
            .get(view.buffer().index())
            .ok_or_else(|| format!("{name} names a buffer that was not read"))?;
        let start = view.offset();
        view.offset()
            .checked_add(view.length())
            .and_then(|end| buffer.get(start..end))
            .ok_or_else(|| {
                format!(
                    "{name} (bytes {start} + {}) reaches past the end of its buffer ({} bytes)",
                    view.length(),
                    buffer.len()
                )
            })
    }
}

impl Input<'_> {
    /// The bytes a buffer's or an image's `uri` names: a base64 `data:` URI, or a file
    /// relative to the glTF file (percent-encoded, as URIs are), read as a regular
    /// file of at most `limit` bytes. Other schemes (`http:`, `file:`) are refused.
    pub(super) fn read_uri(&self, uri: &str, limit: u64) -> Result<Vec<u8>, String> {
        if let Some(data) = uri.strip_prefix("data:") {
            let (header, payload) = data
                .split_once(',')
                .ok_or("a `data:` URI without a `,` before its data")?;
            if !header.ends_with(";base64") {
                return Err("a `data:` URI that is not base64; only base64 data is read".into());
            }
            if payload.len() as u64 / 4 * 3 > limit {
                return Err(format!(
                    "a `data:` URI of more than {}",
                    crate::memory::human(limit)
                ));
            }
            let engine = base64::engine::GeneralPurpose::new(
                &base64::alphabet::STANDARD,
                base64::engine::GeneralPurposeConfig::new()
                    .with_decode_padding_mode(base64::engine::DecodePaddingMode::Indifferent),
            );
            return engine
                .decode(payload.trim_end())
                .map_err(|e| format!("a `data:` URI that is not valid base64: {e}"));
        }
        if let Some((scheme, _)) = uri.split_once(':') {
            let is_scheme = scheme.len() > 1
                && scheme
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c));
            if is_scheme {
                return Err(format!(
                    "the URI `{uri}` is not read: shadelab reads files next to the glTF file \
                     and `data:` URIs, not `{scheme}:`"
                ));
            }
        }
        let file = self.dir().join(percent_decoded(uri)?);
        (self.read)(&file, limit).map_err(|e| format!("{}: {e}", file.display()))
    }

    /// The folder relative URIs are resolved against.
    fn dir(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new("."))
    }

    /// Where an image's bytes come from, as a path for messages (and whose extension
    /// tells the decoder the format where the bytes do not).
    pub(super) fn image_path(&self, uri: Option<&str>, name: &str, mime: Option<&str>) -> PathBuf {
        match uri.filter(|u| !u.starts_with("data:")) {
            Some(uri) => self
                .dir()
                .join(percent_decoded(uri).unwrap_or_else(|_| uri.into())),
            None => {
                let extension = match mime {
                    Some("image/jpeg") => ".jpg",
                    Some("image/png") => ".png",
                    _ => "",
                };
                PathBuf::from(format!("{}: {name}{extension}", self.path.display()))
            }
        }
    }

    /// The bytes of an image file a URI names.
    pub(super) fn read_image_uri(&self, uri: &str) -> Result<Vec<u8>, String> {
        self.read_uri(uri, MAX_IMAGE_FILE_BYTES)
    }
}

/// `%XX` escapes decoded, as a URI's path is written.
fn percent_decoded(uri: &str) -> Result<String, String> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| {
                    format!("the URI `{uri}` has a `%` not followed by two hex digits")
                })?;
            out.push(hex);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("the URI `{uri}` does not decode to UTF-8"))
}

/// The bytes of one component of `data_type`.
fn component_size(data_type: DataType) -> usize {
    match data_type {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

/// The components of one element of `dimensions`.
fn component_count(dimensions: Dimensions) -> usize {
    match dimensions {
        Dimensions::Scalar => 1,
        Dimensions::Vec2 => 2,
        Dimensions::Vec3 => 3,
        Dimensions::Vec4 | Dimensions::Mat2 => 4,
        Dimensions::Mat3 => 9,
        Dimensions::Mat4 => 16,
    }
}

/// The bytes of an accessor's elements: `count` elements of `element_size` bytes,
/// `stride` apart, starting at `bytes[0]`.
struct Elements<'a> {
    bytes: &'a [u8],
    count: usize,
    stride: usize,
    element_size: usize,
}

impl<'a> Elements<'a> {
    /// The bytes of element `i` (`i < count`).
    fn get(&self, i: usize) -> &'a [u8] {
        // `Elements::of` checked that the last element ends within `bytes`.
        &self.bytes[i * self.stride..i * self.stride + self.element_size]
    }

    /// The elements of `accessor`, checked to lie within its buffer view.
    fn of(accessor: &Accessor<'_>, buffers: &'a Buffers, name: &str) -> Result<Self, String> {
        if accessor.sparse().is_some() {
            return Err(format!("{name} is sparse; sparse accessors are not read"));
        }
        let view = accessor
            .view()
            .ok_or_else(|| format!("{name} has no buffer view"))?;
        let data = buffers.view(&view)?;
        let element_size =
            component_size(accessor.data_type()) * component_count(accessor.dimensions());
        let stride = view.stride().unwrap_or(element_size);
        if stride < element_size {
            return Err(format!(
                "{name}: its buffer view's stride ({stride} bytes) is less than an element \
                 ({element_size} bytes)"
            ));
        }
        let count = accessor.count();
        let offset = accessor.offset();
        let end = match count {
            0 => Some(offset),
            _ => (count - 1)
                .checked_mul(stride)
                .and_then(|last| last.checked_add(offset))
                .and_then(|last| last.checked_add(element_size)),
        };
        let bytes = end.and_then(|end| data.get(offset..end)).ok_or_else(|| {
            format!(
                "{name} ({count} elements of {element_size} bytes, {stride} apart, from \
                     byte {offset}) reaches past the end of its buffer view ({} bytes)",
                data.len()
            )
        })?;
        Ok(Elements {
            bytes,
            count,
            stride,
            element_size,
        })
    }
}

/// The values of a vertex attribute: `components` numbers per element (the
/// accessor's type must have that many), converted to floats — normalized integers as
/// glTF says (`c / 255`, `max(c / 127, −1)`, …), others as they are, so the quantized
/// attributes of `KHR_mesh_quantization` read too.
pub(super) fn read_floats(
    accessor: &Accessor<'_>,
    components: usize,
    buffers: &Buffers,
    name: &str,
) -> Result<Vec<f32>, String> {
    let dimensions = accessor.dimensions();
    if component_count(dimensions) != components || matches!(dimensions, Dimensions::Mat2) {
        return Err(format!(
            "{name} is of type {dimensions:?}; {components} components are expected"
        ));
    }
    let elements = Elements::of(accessor, buffers, name)?;
    let data_type = accessor.data_type();
    let normalized = accessor.normalized();
    let size = component_size(data_type);
    crate::memory::reserve(
        || format!("{name} ({} elements)", elements.count),
        (elements.count as u64).saturating_mul(4 * components as u64),
    )
    .map_err(|e| e.to_string())?;
    let mut values = Vec::with_capacity(elements.count * components);
    for i in 0..elements.count {
        let element = elements.get(i);
        for c in element.chunks_exact(size) {
            values.push(component_value(data_type, normalized, c));
        }
    }
    Ok(values)
}

/// One little-endian component as a float.
fn component_value(data_type: DataType, normalized: bool, bytes: &[u8]) -> f32 {
    let two = || [bytes[0], bytes[1]];
    let four = || [bytes[0], bytes[1], bytes[2], bytes[3]];
    match (data_type, normalized) {
        (DataType::F32, _) => f32::from_le_bytes(four()),
        (DataType::I8, false) => f32::from(bytes[0] as i8),
        (DataType::I8, true) => (f32::from(bytes[0] as i8) / 127.0).max(-1.0),
        (DataType::U8, false) => f32::from(bytes[0]),
        (DataType::U8, true) => f32::from(bytes[0]) / 255.0,
        (DataType::I16, false) => f32::from(i16::from_le_bytes(two())),
        (DataType::I16, true) => (f32::from(i16::from_le_bytes(two())) / 32767.0).max(-1.0),
        (DataType::U16, false) => f32::from(u16::from_le_bytes(two())),
        (DataType::U16, true) => f32::from(u16::from_le_bytes(two())) / 65535.0,
        (DataType::U32, false) => u32::from_le_bytes(four()) as f32,
        (DataType::U32, true) => u32::from_le_bytes(four()) as f32 / u32::MAX as f32,
    }
}

/// The values of an index accessor: scalars of 8, 16 or 32 unsigned bits.
pub(super) fn read_indices(
    accessor: &Accessor<'_>,
    buffers: &Buffers,
    name: &str,
) -> Result<Vec<u32>, String> {
    let data_type = accessor.data_type();
    if accessor.dimensions() != Dimensions::Scalar
        || !matches!(data_type, DataType::U8 | DataType::U16 | DataType::U32)
    {
        return Err(format!(
            "{name}: indices must be unsigned 8-, 16- or 32-bit scalars, not {:?} {data_type:?}",
            accessor.dimensions()
        ));
    }
    let elements = Elements::of(accessor, buffers, name)?;
    crate::memory::reserve(
        || format!("{name} ({} indices)", elements.count),
        (elements.count as u64).saturating_mul(4),
    )
    .map_err(|e| e.to_string())?;
    Ok((0..elements.count)
        .map(|i| {
            let b = elements.get(i);
            match data_type {
                DataType::U8 => u32::from(b[0]),
                DataType::U16 => u32::from(u16::from_le_bytes([b[0], b[1]])),
                _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_are_percent_decoded() {
        assert_eq!(percent_decoded("a%20b.bin").unwrap(), "a b.bin");
        assert_eq!(percent_decoded("plain.bin").unwrap(), "plain.bin");
        assert!(percent_decoded("bad%2").is_err());
        assert!(percent_decoded("bad%zz").is_err());
    }

    #[test]
    fn normalized_components_follow_the_spec() {
        assert_eq!(component_value(DataType::U8, true, &[255]), 1.0);
        assert_eq!(component_value(DataType::I8, true, &[0x80]), -1.0);
        assert_eq!(component_value(DataType::I8, true, &[0x81]), -1.0);
        assert_eq!(component_value(DataType::U16, true, &[0xff, 0xff]), 1.0);
        assert_eq!(component_value(DataType::I16, false, &[0xfe, 0xff]), -2.0);
        assert_eq!(
            component_value(DataType::F32, false, &1.5f32.to_le_bytes()),
            1.5
        );
    }
}
