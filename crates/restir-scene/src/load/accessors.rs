//! Accessor data: components decoded from their bytes, strides, byte ranges and sparse
//! values checked.

use gltf::accessor::{DataType, Dimensions};

use super::Loader;

/// An accessor without a bufferView is all zeros (possibly patched by sparse values); this
/// caps how many components such an accessor may claim, so a tiny file cannot make the loader
/// allocate gigabytes.
const MAX_IMPLICIT_COMPONENTS: usize = 1 << 28;

/// Reads one component of `data_type` from exactly its bytes as f32, applying the glTF
/// normalisation rules for normalized integer accessors.
fn component_f32(b: &[u8], data_type: DataType, normalized: bool) -> f32 {
    match data_type {
        DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        DataType::U8 if normalized => b[0] as f32 / 255.0,
        DataType::U8 => b[0] as f32,
        DataType::I8 if normalized => (b[0] as i8 as f32 / 127.0).max(-1.0),
        DataType::I8 => b[0] as i8 as f32,
        DataType::U16 if normalized => u16::from_le_bytes([b[0], b[1]]) as f32 / 65535.0,
        DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as f32,
        DataType::I16 if normalized => {
            (i16::from_le_bytes([b[0], b[1]]) as f32 / 32767.0).max(-1.0)
        }
        DataType::I16 => i16::from_le_bytes([b[0], b[1]]) as f32,
        DataType::U32 if normalized => {
            u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32 / u32::MAX as f32
        }
        DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
    }
}

fn component_u32(b: &[u8], data_type: DataType) -> u32 {
    match data_type {
        DataType::U8 | DataType::I8 => b[0] as u32,
        DataType::U16 | DataType::I16 => u16::from_le_bytes([b[0], b[1]]) as u32,
        DataType::U32 | DataType::F32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}

fn dimensions_name(d: Dimensions) -> &'static str {
    match d {
        Dimensions::Scalar => "SCALAR",
        Dimensions::Vec2 => "VEC2",
        Dimensions::Vec3 => "VEC3",
        Dimensions::Vec4 => "VEC4",
        Dimensions::Mat2 => "MAT2",
        Dimensions::Mat3 => "MAT3",
        Dimensions::Mat4 => "MAT4",
    }
}

impl Loader<'_> {
    /// Reads every component of `accessor` through `convert` (which gets exactly one
    /// component's bytes), row-major: element i's components at `[i * n .. (i + 1) * n]`.
    /// Strides, byte ranges and sparse indices are checked; the error is the reason only.
    fn read_accessor<T: Copy + Default>(
        &self,
        accessor: &gltf::Accessor,
        convert: impl Fn(&[u8]) -> T,
    ) -> Result<Vec<T>, String> {
        let comps = accessor.dimensions().multiplicity();
        let comp_size = accessor.data_type().size();
        let elem = comps * comp_size;
        let count = accessor.count();
        let total = count
            .checked_mul(comps)
            .ok_or_else(|| format!("accessor {}: count {count} is too large", accessor.index()))?;
        let here = |what: String| format!("accessor {}: {what}", accessor.index());
        let mut out = match accessor.view() {
            Some(view) => {
                let bytes = self.view_bytes(&view).map_err(here)?;
                let stride = view.stride().unwrap_or(elem);
                if stride < elem {
                    return Err(here(format!(
                        "byteStride {stride} is smaller than one element ({elem} bytes)"
                    )));
                }
                let offset = accessor.offset();
                if count > 0 {
                    let need = stride
                        .checked_mul(count - 1)
                        .and_then(|n| n.checked_add(elem))
                        .and_then(|n| n.checked_add(offset));
                    if need.is_none_or(|need| need > bytes.len()) {
                        return Err(here(format!(
                            "{count} elements of {elem} bytes from byte {offset} with stride \
                             {stride} do not fit in buffer view {} ({} bytes)",
                            view.index(),
                            bytes.len()
                        )));
                    }
                }
                let mut out = Vec::with_capacity(total);
                for i in 0..count {
                    let at = offset + i * stride;
                    for c in 0..comps {
                        let start = at + c * comp_size;
                        let b = bytes
                            .get(start..start + comp_size)
                            .ok_or_else(|| here("element outside its buffer view".into()))?;
                        out.push(convert(b));
                    }
                }
                out
            }
            None => {
                if total > MAX_IMPLICIT_COMPONENTS {
                    return Err(here(format!(
                        "claims {count} elements with no bufferView to hold them"
                    )));
                }
                vec![T::default(); total]
            }
        };
        if let Some(sparse) = accessor.sparse() {
            let n = sparse.count();
            let indices = sparse.indices();
            let index_type = match indices.index_type() {
                gltf::accessor::sparse::IndexType::U8 => DataType::U8,
                gltf::accessor::sparse::IndexType::U16 => DataType::U16,
                gltf::accessor::sparse::IndexType::U32 => DataType::U32,
            };
            let index_size = index_type.size();
            let index_bytes = self.view_bytes(&indices.view()).map_err(here)?;
            let values = sparse.values();
            let value_bytes = self.view_bytes(&values.view()).map_err(here)?;
            let fits = |bytes: &[u8], offset: usize, size: usize| {
                n.checked_mul(size)
                    .and_then(|len| len.checked_add(offset))
                    .is_some_and(|end| end <= bytes.len())
            };
            if !fits(index_bytes, indices.offset(), index_size)
                || !fits(value_bytes, values.offset(), elem)
            {
                return Err(here(format!(
                    "its {n} sparse indices or values do not fit in their buffer views"
                )));
            }
            for k in 0..n {
                let at = indices.offset() + k * index_size;
                let target = component_u32(&index_bytes[at..at + index_size], index_type) as usize;
                if target >= count {
                    return Err(here(format!(
                        "sparse index {target} is outside its {count} elements"
                    )));
                }
                for c in 0..comps {
                    let at = values.offset() + k * elem + c * comp_size;
                    out[target * comps + c] = convert(&value_bytes[at..at + comp_size]);
                }
            }
        }
        Ok(out)
    }

    /// Reads a float attribute with `dims` components (integer types are converted, with the
    /// normalized flag honoured, which also covers KHR_mesh_quantization-style data).
    pub(super) fn read_floats(
        &self,
        accessor: &gltf::Accessor,
        dims: Dimensions,
    ) -> Result<Vec<f32>, String> {
        if accessor.dimensions() != dims {
            return Err(format!(
                "accessor {} is {} but {} is required",
                accessor.index(),
                dimensions_name(accessor.dimensions()),
                dimensions_name(dims)
            ));
        }
        let (data_type, normalized) = (accessor.data_type(), accessor.normalized());
        self.read_accessor(accessor, |b| component_f32(b, data_type, normalized))
    }

    pub(super) fn read_indices(&self, accessor: &gltf::Accessor) -> Result<Vec<u32>, String> {
        let data_type = accessor.data_type();
        if accessor.dimensions() != Dimensions::Scalar
            || !matches!(data_type, DataType::U8 | DataType::U16 | DataType::U32)
        {
            return Err(format!(
                "accessor {} is {} {:?}; indices must be SCALAR unsigned bytes, shorts or ints",
                accessor.index(),
                dimensions_name(accessor.dimensions()),
                data_type
            ));
        }
        self.read_accessor(accessor, |b| component_u32(b, data_type))
    }
}
