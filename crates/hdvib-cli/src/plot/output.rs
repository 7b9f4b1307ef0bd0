//! The files: every picture drawn once for a PNG and once for an SVG (1600×900 each), titled on
//! white, each rendered beside its target as `<name>.tmp.<ext>` and renamed into place.

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::style::{drawing_error, ensure_font, font, TITLE_SIZE};
use super::{HEIGHT, WIDTH};

/// The file a picture is drawn for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Format {
    Png,
    /// Every element is text in an SVG, so a picture may draw fewer of them here.
    Svg,
}

/// A picture: a title, and what is drawn below it.
pub(super) trait Picture {
    fn title(&self) -> &str;

    /// Draws onto `area`, the part of the white `root` below the title, for `format`.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        area: &DrawingArea<DB, Shift>,
        format: Format,
    ) -> Result<()>;
}

/// Renders `picture` to `png` and to `svg`.
pub(super) fn write_png_and_svg(picture: &impl Picture, png: &Path, svg: &Path) -> Result<()> {
    ensure_font()?;
    write_via_temp(png, "png", |tmp| {
        let root = BitMapBackend::new(tmp, (WIDTH, HEIGHT)).into_drawing_area();
        render(&root, picture, Format::Png)
    })?;
    write_via_temp(svg, "svg", |tmp| {
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, (WIDTH, HEIGHT)).into_drawing_area();
            render(&root, picture, Format::Svg)?;
        }
        fs::write(tmp, text).with_context(|| format!("writing {}", tmp.display()))
    })
}

fn render<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    picture: &impl Picture,
    format: Format,
) -> Result<()> {
    root.fill(&WHITE).map_err(drawing_error)?;
    let area = root
        .margin(12, 0, 0, 0)
        .titled(picture.title(), font(TITLE_SIZE))
        .map_err(drawing_error)?;
    picture.draw(root, &area, format)?;
    root.present().map_err(drawing_error)
}

/// `<dir>/<file name>.tmp.<ext>`: beside the target, with the extension the encoder needs.
fn temp_path(path: &Path, ext: &str) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "plot".to_string());
    path.with_file_name(format!("{name}.tmp.{ext}"))
}

/// Renders into a temporary file (via `render`) and renames it onto `path`.
fn write_via_temp(path: &Path, ext: &str, render: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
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
    assert_eq!((width, height), (WIDTH, HEIGHT));
}
