//! Accessors read with their bounds checked first: every byte an accessor names must lie
//! inside its buffer view and the view inside its buffer, so no malformed file reaches a
//! slice out of bounds. Integer components are read as glTF 2.0 (§3.6.2.3) and
//! `KHR_mesh_quantization` define them: as their value, or normalised to [0, 1]
//! (unsigned) or [-1, 1] (signed) where the accessor says so.

use gltf::accessor::{DataType, Dimensions};

/// Checks that `accessor` is of one of the expected shapes and that every byte it reads
/// lies inside its buffer view and the view inside its buffer.
pub(crate) fn check(
    accessor: &gltf::Accessor,
    dimensions: &[Dimensions],
    types: &[DataType],
    buffers: &[&[u8]],
) -> Result<(), String> {
    if !dimensions.contains(&accessor.dimensions()) || !types.contains(&accessor.data_type()) {
        return Err(format!(
            "is {:?} of {:?}, expected one of {dimensions:?} of {types:?}",
            accessor.dimensions(),
            accessor.data_type()
        ));
    }
    if accessor.sparse().is_some() {
        return Err("is a sparse accessor, which this reader does not support".into());
    }
    let view = accessor.view().ok_or("has no buffer view")?;
    let buffer = buffers.get(view.buffer().index()).ok_or("names a buffer that does not exist")?;
    let view_end = view.offset().checked_add(view.length()).ok_or("has a buffer view past any size")?;
    if view_end > buffer.len() {
        return Err(format!("reads bytes {}..{view_end} of a buffer of {} bytes", view.offset(), buffer.len()));
    }
    let size = accessor.size();
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(format!("has a byte stride of {stride}, less than its element's {size} bytes"));
    }
    // glTF requires at least one element (and the gltf crate's readers assume it).
    if accessor.count() == 0 {
        return Err("has a count of 0; glTF requires at least one element".into());
    }
    let end = (accessor.count() - 1)
        .checked_mul(stride)
        .and_then(|b| b.checked_add(accessor.offset()))
        .and_then(|b| b.checked_add(size))
        .ok_or("reads past any size")?;
    if end > view.length() {
        return Err(format!("reads {end} bytes of a buffer view of {}", view.length()));
    }
    Ok(())
}

/// How integer components become floats.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Integers {
    /// As the accessor's `normalized` flag says (positions, texture coordinates).
    AsDeclared,
    /// Always normalised (colours, which glTF allows only normalised).
    Normalized,
}

/// Every element of an accessor [`check`] has passed, as `N` floats (`N` being its
/// dimension's component count; fewer components leave the rest 1, so a `VEC3` colour
/// reads as opaque RGBA).
pub(crate) fn read_floats<const N: usize>(
    accessor: &gltf::Accessor,
    buffers: &[&[u8]],
    integers: Integers,
) -> Vec<[f32; N]> {
    let view = accessor.view().expect("checked: has a view");
    let buffer = buffers[view.buffer().index()];
    let data_type = accessor.data_type();
    let component = data_type.size();
    let stride = view.stride().unwrap_or(accessor.size());
    let start = view.offset() + accessor.offset();
    let components = accessor.dimensions().multiplicity().min(N);
    let normalized = match integers {
        Integers::AsDeclared => accessor.normalized(),
        Integers::Normalized => true,
    };
    (0..accessor.count())
        .map(|i| {
            let mut out = [1.0; N];
            for (c, value) in out.iter_mut().enumerate().take(components) {
                let at = start + i * stride + c * component;
                *value = component_value(data_type, &buffer[at..at + component], normalized);
            }
            out
        })
        .collect()
}

/// One little-endian component as a float.
fn component_value(data_type: DataType, bytes: &[u8], normalized: bool) -> f32 {
    let (value, max) = match data_type {
        DataType::I8 => (i8::from_le_bytes([bytes[0]]) as f32, i8::MAX as f32),
        DataType::U8 => (bytes[0] as f32, u8::MAX as f32),
        DataType::I16 => (i16::from_le_bytes([bytes[0], bytes[1]]) as f32, i16::MAX as f32),
        DataType::U16 => (u16::from_le_bytes([bytes[0], bytes[1]]) as f32, u16::MAX as f32),
        DataType::U32 => (u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f32, u32::MAX as f32),
        DataType::F32 => return f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
    };
    if normalized {
        // Signed values map -max..=max to -1..=1, the most negative clamped (§3.11).
        (value / max).max(-1.0)
    } else {
        value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_components_read_as_values_or_normalised() {
        assert_eq!(component_value(DataType::U8, &[255], true), 1.0);
        assert_eq!(component_value(DataType::U8, &[51], false), 51.0);
        assert_eq!(component_value(DataType::I8, &[0x80], true), -1.0);
        assert_eq!(component_value(DataType::I8, &[0x81], true), -1.0);
        assert_eq!(component_value(DataType::I16, &(-300i16).to_le_bytes(), false), -300.0);
        assert_eq!(component_value(DataType::U16, &u16::MAX.to_le_bytes(), true), 1.0);
        assert_eq!(component_value(DataType::F32, &1.5f32.to_le_bytes(), true), 1.5);
    }
}
