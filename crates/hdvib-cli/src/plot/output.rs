//! The files: each picture rendered beside its target as `<name>.tmp.<ext>` and renamed into place.

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

/// `<dir>/<file name>.tmp.<ext>`: beside the target, with the extension the encoder needs.
fn temp_path(path: &Path, ext: &str) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "plot".to_string());
    path.with_file_name(format!("{name}.tmp.{ext}"))
}

/// Renders into a temporary file (via `render`) and renames it onto `path`.
pub(super) fn write_via_temp(
    path: &Path,
    ext: &str,
    render: impl FnOnce(&Path) -> Result<()>,
) -> Result<()> {
    let tmp = temp_path(path, ext);
    let result = render(&tmp).and_then(|()| {
        fs::rename(&tmp, path).with_context(|| format!("renaming {} into place", tmp.display()))
    });
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result.with_context(|| format!("writing the plot {}", path.display()))
}

/// Asserts that `path` is a PNG of the plots' size.
#[cfg(test)]
pub(super) fn check_png(path: &Path) {
    const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
    let bytes = fs::read(path).unwrap();
    assert_eq!(bytes[..8], PNG_SIGNATURE, "{}", path.display());
    assert_eq!(&bytes[12..16], b"IHDR");
    let width = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let height = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((width, height), (super::WIDTH, super::HEIGHT));
}
