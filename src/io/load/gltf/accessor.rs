//! Accessors (and *Sparse Accessors*): every range is checked against the
//! buffer view and the buffer before anything is decoded, strides are
//! honoured, an accessor without `bufferView` is zeros (bounded by the
//! caller's limit), sparse substitutions are applied with every index
//! checked; POSITION must be `VEC3` `FLOAT` and indices `SCALAR` unsigned
//! byte, short or int.

use ::gltf::json;
use glam::Vec3;
use json::accessor::{ComponentType, Type};
use json::validation::Checked;

use super::buffers::Buffers;
use crate::io::load::LoadError;

/// A decode failure: either data of this primitive (attributed to it by the
/// caller) or a file-level problem passed through.
pub(super) enum Fault {
    Data(String),
    Load(LoadError),
}

impl From<LoadError> for Fault {
    fn from(e: LoadError) -> Self {
        Fault::Load(e)
    }
}

pub(super) fn data<T>(m: impl Into<String>) -> Result<T, Fault> {
    Err(Fault::Data(m.into()))
}

fn to_usize(v: u64, what: &str) -> Result<usize, Fault> {
    usize::try_from(v).or_else(|_| data(format!("{what} {v} is too large")))
}

/// An accessor's elements, tightly packed.
struct Dense {
    bytes: Vec<u8>,
    component: ComponentType,
    ty: Type,
}

/// Reads accessors of one file, loading its buffers as needed.
pub(super) struct AccessorReader<'a> {
    root: &'a json::Root,
    buffers: Buffers<'a>,
    /// A used compression extension: an accessor without data is then
    /// reported as that extension rather than read as zeros.
    compression_used: Option<String>,
    /// [`LoadLimits::max_zero_filled`](crate::io::load::LoadLimits) and
    /// what is left of it.
    zero_limit: usize,
    zero_left: usize,
}

impl<'a> AccessorReader<'a> {
    pub(super) fn new(
        root: &'a json::Root,
        buffers: Buffers<'a>,
        compression_used: Option<String>,
        zero_limit: usize,
    ) -> Self {
        Self {
            root,
            buffers,
            compression_used,
            zero_limit,
            zero_left: zero_limit,
        }
    }
}

impl AccessorReader<'_> {
    /// The POSITION accessor `position` as points; it must be `VEC3`
    /// `FLOAT`. `max_count` bounds a zero-filled accessor.
    pub(super) fn positions(
        &mut self,
        position: &json::Index<json::Accessor>,
        max_count: usize,
    ) -> Result<Vec<Vec3>, Fault> {
        let positions = self.read(position.value(), max_count, "POSITION")?;
        if (positions.ty, positions.component) != (Type::Vec3, ComponentType::F32) {
            return data(format!(
                "POSITION accessor {position} is {:?} {:?}; it must be VEC3 FLOAT (quantized \
                 positions need KHR_mesh_quantization, which is not supported)",
                positions.ty, positions.component
            ));
        }
        Ok(positions
            .bytes
            .chunks_exact(12)
            .map(|c| {
                let f = |i: usize| f32::from_le_bytes([c[i], c[i + 1], c[i + 2], c[i + 3]]);
                Vec3::new(f(0), f(4), f(8))
            })
            .collect())
    }

    /// The indices accessor `index` as `u32`s; it must be `SCALAR` unsigned
    /// byte, short or int. `max_count` bounds a zero-filled accessor.
    pub(super) fn indices(
        &mut self,
        index: &json::Index<json::Accessor>,
        max_count: usize,
    ) -> Result<Vec<u32>, Fault> {
        let dense = self.read(index.value(), max_count, "indices")?;
        if dense.ty != Type::Scalar {
            return data(format!(
                "indices accessor {index} is {:?}; it must be SCALAR",
                dense.ty
            ));
        }
        let b = &dense.bytes;
        Ok(match dense.component {
            ComponentType::U8 => b.iter().map(|&v| u32::from(v)).collect(),
            ComponentType::U16 => b
                .chunks_exact(2)
                .map(|c| u32::from(u16::from_le_bytes([c[0], c[1]])))
                .collect(),
            ComponentType::U32 => b
                .chunks_exact(4)
                .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect(),
            other => {
                return data(format!(
                    "indices accessor {index} has component type {other:?}; \
                     it must be unsigned byte, short or int"
                ))
            }
        })
    }

    /// Reads accessor `index` into tightly packed bytes after checking every
    /// range. `max_count` bounds zero-filled accessors, which have no bytes
    /// to check against.
    fn read(&mut self, index: usize, max_count: usize, role: &str) -> Result<Dense, Fault> {
        self.read_inner(index, max_count).map_err(|f| match f {
            Fault::Data(m) => Fault::Data(format!("{role} accessor {index}: {m}")),
            other => other,
        })
    }

    fn read_inner(&mut self, index: usize, max_count: usize) -> Result<Dense, Fault> {
        let root = self.root;
        let Some(acc) = root.accessors.get(index) else {
            return data("does not exist");
        };
        let Checked::Valid(json::accessor::GenericComponentType(component)) = acc.component_type
        else {
            return data("unknown componentType");
        };
        let Checked::Valid(ty) = acc.type_ else {
            return data("unknown type");
        };
        let elem = component.size() * ty.multiplicity();
        let count = to_usize(acc.count.0, "count")?;
        let offset = to_usize(acc.byte_offset.map_or(0, |o| o.0), "byteOffset")?;

        let mut bytes = match &acc.buffer_view {
            Some(view) => {
                let (slice, stride) = self.view(view.value())?;
                let stride = stride.unwrap_or(elem);
                if stride < elem {
                    return data(format!(
                        "byteStride {stride} is smaller than the element size {elem}"
                    ));
                }
                let needed = match count.checked_sub(1) {
                    None => Some(0),
                    Some(last) => last
                        .checked_mul(stride)
                        .and_then(|n| n.checked_add(elem))
                        .and_then(|n| n.checked_add(offset)),
                };
                match needed {
                    Some(needed) if needed <= slice.len() => {}
                    _ => {
                        return data(format!(
                            "{count} elements of {elem} bytes (stride {stride}) from byteOffset \
                             {offset} do not fit buffer view {view} of {} bytes",
                            slice.len()
                        ))
                    }
                }
                // count * elem <= needed <= slice.len(): sized by real bytes.
                let mut out = Vec::with_capacity(count * elem);
                for i in 0..count {
                    let at = offset + i * stride;
                    match slice.get(at..at + elem) {
                        Some(element) => out.extend_from_slice(element),
                        None => return data("element out of range"),
                    }
                }
                out
            }
            None => {
                if acc.sparse.is_none() {
                    if let Some(ext) = &self.compression_used {
                        return Err(Fault::Load(LoadError::CompressedAccessor {
                            accessor: index,
                            extension: ext.clone(),
                        }));
                    }
                }
                if count > max_count {
                    return Err(Fault::Load(LoadError::TooLarge {
                        what: "element",
                        limit: max_count,
                    }));
                }
                // Zeros the file does not contain: bounded over the whole
                // file, not per accessor.
                if count > self.zero_left {
                    return Err(Fault::Load(LoadError::TooLarge {
                        what: "zero-filled (no bufferView) element",
                        limit: self.zero_limit,
                    }));
                }
                self.zero_left -= count;
                match count.checked_mul(elem) {
                    Some(size) => vec![0; size],
                    None => return data(format!("count {count} is too large")),
                }
            }
        };

        if let Some(sparse) = &acc.sparse {
            let n = to_usize(sparse.count.0, "sparse.count")?;
            if n > count {
                return data(format!("sparse.count {n} exceeds count {count}"));
            }
            let Checked::Valid(json::accessor::IndexComponentType(index_type)) =
                sparse.indices.component_type
            else {
                return data("unknown sparse.indices componentType");
            };
            let isize_ = match index_type {
                ComponentType::U8 => 1,
                ComponentType::U16 => 2,
                ComponentType::U32 => 4,
                other => return data(format!("sparse index type {other:?} is not unsigned")),
            };
            let idx_off = to_usize(sparse.indices.byte_offset.0, "sparse.indices.byteOffset")?;
            let val_off = to_usize(sparse.values.byte_offset.0, "sparse.values.byteOffset")?;
            let sparse_indices = self
                .view_part(sparse.indices.buffer_view.value(), idx_off, n, isize_)?
                .to_vec();
            let values = self.view_part(sparse.values.buffer_view.value(), val_off, n, elem)?;
            for (k, raw) in sparse_indices.chunks_exact(isize_).enumerate() {
                let target = match *raw {
                    [a] => u32::from(a),
                    [a, b] => u32::from(u16::from_le_bytes([a, b])),
                    [a, b, c, d] => u32::from_le_bytes([a, b, c, d]),
                    _ => 0,
                } as usize;
                if target >= count {
                    return data(format!(
                        "sparse index {target} is out of range for {count} elements"
                    ));
                }
                let src = &values[k * elem..(k + 1) * elem];
                bytes[target * elem..(target + 1) * elem].copy_from_slice(src);
            }
        }
        Ok(Dense {
            bytes,
            component,
            ty,
        })
    }

    /// `n` tightly packed elements of `elem` bytes at `offset` in a view.
    fn view_part(
        &mut self,
        view: usize,
        offset: usize,
        n: usize,
        elem: usize,
    ) -> Result<&[u8], Fault> {
        let (slice, _) = self.view(view)?;
        let len = slice.len();
        match n
            .checked_mul(elem)
            .and_then(|size| Some(offset..offset.checked_add(size)?))
            .and_then(|range| slice.get(range))
        {
            Some(part) => Ok(part),
            None => data(format!(
                "{n} sparse elements of {elem} bytes at byteOffset {offset} do not fit \
                 buffer view {view} of {len} bytes"
            )),
        }
    }

    /// The bytes of buffer view `index` and its stride, range-checked
    /// against the buffer.
    fn view(&mut self, index: usize) -> Result<(&[u8], Option<usize>), Fault> {
        let root = self.root;
        let Some(view) = root.buffer_views.get(index) else {
            return data(format!("buffer view {index} does not exist"));
        };
        let offset = to_usize(view.byte_offset.map_or(0, |o| o.0), "bufferView byteOffset")?;
        let length = to_usize(view.byte_length.0, "bufferView byteLength")?;
        let stride = view.byte_stride.map(|s| s.0);
        let buffer_index = view.buffer.value();
        let buffer = self.buffers.get(buffer_index)?;
        let buffer_len = buffer.len();
        match offset
            .checked_add(length)
            .and_then(|end| buffer.get(offset..end))
        {
            Some(slice) => Ok((slice, stride)),
            None => data(format!(
                "buffer view {index} (bytes {offset}..+{length}) exceeds buffer \
                 {buffer_index} of {buffer_len} bytes"
            )),
        }
    }
}
