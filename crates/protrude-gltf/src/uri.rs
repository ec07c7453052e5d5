//! The files a glTF document names beside it (buffers, images), checked before anything
//! reads them: a URI is a `data:` URI, or a relative path or `file:` URI that must
//! percent-decode to a path (the gltf crate panics on one that does not) and name a file
//! no larger than a model file may be.

use crate::MAX_FILE_BYTES;
use std::path::{Path, PathBuf};

/// Where a URI's bytes are.
#[derive(Debug)]
pub(crate) enum Location {
    /// Inside the URI itself (`data:...;base64,...`).
    Data,
    /// A file.
    File(PathBuf),
}

/// Where `uri` points, relative to the folder `base` of the document; an error for a
/// scheme that is not `data:` or `file:`, or a path that does not decode.
pub(crate) fn locate(uri: &str, base: &Path) -> Result<Location, String> {
    if uri.starts_with("data:") {
        return Ok(Location::Data);
    }
    let (path, relative) = if let Some(rest) = uri.strip_prefix("file://").or_else(|| uri.strip_prefix("file:")) {
        (rest, false)
    } else if uri.contains(':') {
        return Err(format!("names {uri:?}, a URI this reader does not follow (only relative paths, file: and data:)"));
    } else {
        (uri, true)
    };
    let decoded =
        urlencoding::decode(path).map_err(|_| format!("names {uri:?}, which does not percent-decode to UTF-8"))?;
    let path = PathBuf::from(decoded.as_ref());
    Ok(Location::File(if relative { base.join(path) } else { path }))
}

/// Checks that the file `uri` names (if it names one) exists and is not too large.
pub(crate) fn check(uri: &str, base: &Path) -> Result<(), String> {
    if let Location::File(path) = locate(uri, base)? {
        let len =
            std::fs::metadata(&path).map_err(|e| format!("names {}, which cannot be read: {e}", path.display()))?.len();
        if len > MAX_FILE_BYTES {
            return Err(format!(
                "names {}, of {len} bytes, more than the {MAX_FILE_BYTES} a model's file may have",
                path.display()
            ));
        }
    }
    Ok(())
}

/// The bytes `uri` holds or names.
pub(crate) fn read(uri: &str, base: &Path) -> Result<Vec<u8>, String> {
    check(uri, base)?;
    match locate(uri, base)? {
        Location::File(path) => {
            std::fs::read(&path).map_err(|e| format!("names {}, which cannot be read: {e}", path.display()))
        }
        Location::Data => gltf::buffer::Data::from_source(gltf::buffer::Source::Uri(uri), Some(base))
            .map(|data| data.0)
            .map_err(|e| format!("holds a data URI that cannot be decoded: {e}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_are_located_or_refused() {
        let base = Path::new("/models");
        assert!(matches!(locate("data:application/octet-stream;base64,AAAA", base), Ok(Location::Data)));
        match locate("tex%20ture.png", base) {
            Ok(Location::File(p)) => assert_eq!(p, Path::new("/models/tex ture.png")),
            _ => panic!("a relative path"),
        }
        match locate("file:///abs/a.bin", base) {
            Ok(Location::File(p)) => assert_eq!(p, Path::new("/abs/a.bin")),
            _ => panic!("a file URI"),
        }
        assert!(locate("https://example.com/a.bin", base).unwrap_err().contains("does not follow"));
        assert!(locate("%FF.bin", base).unwrap_err().contains("percent-decode"));
    }
}
