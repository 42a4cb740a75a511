//! What every plot shares (the activity, latent-space and evaluation
//! plots alike), kept apart from their modules so that none of them imports
//! another for it. Plotters draws text with the font the repository
//! ships (DejaVu Sans, `assets/DejaVuSans.ttf`, licence beside it), so plots
//! need no system font libraries. Call [`setup_fonts`] before drawing text.

use crate::error::{Error, Result};
use std::sync::OnceLock;

/// The family name plots use for text.
pub const FONT_FAMILY: &str = "sans-serif";

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTERED: OnceLock<bool> = OnceLock::new();

/// Registers the shipped font under [`FONT_FAMILY`] (normal style) once per
/// process; later calls return at once.
pub fn setup_fonts() -> Result<()> {
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, plotters::style::FontStyle::Normal, FONT)
            .is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(Error::invalid("the shipped plot font could not be loaded"))
    }
}

/// A plotters error as a crate error naming the output file.
pub fn plot_error(path: &std::path::Path, e: impl std::fmt::Display) -> Error {
    Error::Image {
        path: path.to_path_buf(),
        message: format!("plot: {e}"),
    }
}

/// Encodes an RGB plot buffer of `size` as PNG and writes it atomically.
pub fn write_rgb_png(path: &std::path::Path, size: (u32, u32), buf: Vec<u8>) -> Result<()> {
    let img = image::RgbImage::from_raw(size.0, size.1, buf)
        .ok_or_else(|| plot_error(path, "buffer size"))?;
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| plot_error(path, e))?;
    crate::fsio::write_atomic(path, &bytes)
}
