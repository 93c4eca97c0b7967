//! JSON encoding of serialisable values.

use super::ExportError;

/// Pretty JSON bytes of any `Serialize` value, with a trailing newline (floats round-trip;
/// NaN and infinities become `null`).
pub fn json_bytes<T: serde::Serialize + ?Sized>(value: &T) -> Result<Vec<u8>, ExportError> {
    let mut bytes = serde_json::to_vec_pretty(value)?;
    bytes.push(b'\n');
    Ok(bytes)
}
