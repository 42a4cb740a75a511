//! Images the pipeline passes around: RGB video frames and binary masks
//! (silhouettes), with PNG reading and writing.
//!
//! Masks hold one byte per pixel, 0 (background) or 1 (person), row-major;
//! on disk they are 8-bit grey PNGs, white = person.

pub mod background;
pub mod distance;
pub mod foreground;
pub mod median;
pub mod morphology;
pub mod threshold;

use crate::error::{Error, Result, SizeLimit};
use std::path::Path;

/// An 8-bit RGB image, row-major, 3 bytes per pixel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbFrame {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height * 3` bytes.
    pub data: Vec<u8>,
}

/// A binary image: 1 = foreground (person), 0 = background.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mask {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height` values, each 0 or 1.
    pub data: Vec<u8>,
}

/// Largest image side accepted anywhere (pixels): larger is almost surely a mistake.
pub const MAX_SIDE: usize = 16384;

/// Most pixels an image may have: 8K video (7680x4320) fits; the frame,
/// its masks and distance transforms then take a few hundred MB, not the
/// tens of GB that two maximal sides would.
pub const MAX_PIXELS: usize = 7680 * 4320;

/// An image that could not be opened: a file that is missing or unreadable
/// stays an [`Error::Io`] (so that callers can tell a missing file by its
/// kind), anything else is an [`Error::Image`].
fn open_error(path: &Path, e: image::ImageError) -> Error {
    match e {
        image::ImageError::IoError(source) => Error::io(path, source),
        e => Error::Image {
            path: path.to_path_buf(),
            message: e.to_string(),
        },
    }
}

/// Checks an image size given by a user (or read from a file's header).
pub fn check_size(width: usize, height: usize) -> Result<()> {
    let limit = if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        SizeLimit::Side(MAX_SIDE)
    } else if width * height > MAX_PIXELS {
        SizeLimit::Pixels(MAX_PIXELS)
    } else {
        return Ok(());
    };
    Err(Error::ImageSize {
        width,
        height,
        limit,
    })
}

impl Mask {
    /// An all-background mask.
    pub fn new(width: usize, height: usize) -> Self {
        Mask {
            width,
            height,
            data: vec![0; width * height],
        }
    }

    /// The value at (x, y).
    ///
    /// # Panics
    /// If (x, y) is outside the mask.
    pub fn get(&self, x: usize, y: usize) -> u8 {
        self.data[y * self.width + x]
    }

    /// Sets the value at (x, y).
    ///
    /// # Panics
    /// If (x, y) is outside the mask.
    pub fn set(&mut self, x: usize, y: usize, v: u8) {
        self.data[y * self.width + x] = v;
    }

    /// Row `y`'s pixels.
    ///
    /// # Panics
    /// If `y` is outside the mask.
    pub fn row(&self, y: usize) -> &[u8] {
        &self.data[y * self.width..(y + 1) * self.width]
    }

    /// Number of foreground pixels.
    pub fn count(&self) -> usize {
        self.data.iter().filter(|&&v| v != 0).count()
    }

    /// Intersection over union with another mask of the same size
    /// (1 when both are empty).
    pub fn iou(&self, other: &Mask) -> f64 {
        debug_assert_eq!(self.data.len(), other.data.len());
        let (mut inter, mut union) = (0usize, 0usize);
        for (&a, &b) in self.data.iter().zip(&other.data) {
            let (a, b) = (a != 0, b != 0);
            inter += (a && b) as usize;
            union += (a || b) as usize;
        }
        if union == 0 {
            1.0
        } else {
            inter as f64 / union as f64
        }
    }

    /// Reads a mask from an image file: pixels brighter than mid-grey are foreground.
    pub fn read(path: &Path) -> Result<Mask> {
        let img = image::open(path).map_err(|e| open_error(path, e))?;
        let g = img.to_luma8();
        Ok(Mask {
            width: g.width() as usize,
            height: g.height() as usize,
            data: g.as_raw().iter().map(|&v| (v > 127) as u8).collect(),
        })
    }

    /// Writes the mask as an 8-bit grey PNG (white = foreground), atomically.
    pub fn write_png(&self, path: &Path) -> Result<()> {
        let bytes: Vec<u8> = self
            .data
            .iter()
            .map(|&v| if v != 0 { 255 } else { 0 })
            .collect();
        write_png(path, self.width, self.height, image::ColorType::L8, &bytes)
    }
}

impl RgbFrame {
    /// A black frame.
    pub fn new(width: usize, height: usize) -> Self {
        RgbFrame {
            width,
            height,
            data: vec![0; width * height * 3],
        }
    }

    /// Reads any image file the `image` crate decodes, as RGB.
    pub fn read(path: &Path) -> Result<RgbFrame> {
        let img = image::open(path).map_err(|e| open_error(path, e))?;
        let rgb = img.to_rgb8();
        Ok(RgbFrame {
            width: rgb.width() as usize,
            height: rgb.height() as usize,
            data: rgb.into_raw(),
        })
    }

    /// Writes the frame as an RGB PNG, atomically.
    pub fn write_png(&self, path: &Path) -> Result<()> {
        write_png(
            path,
            self.width,
            self.height,
            image::ColorType::Rgb8,
            &self.data,
        )
    }
}

/// Encodes raw pixels as PNG and writes them atomically.
pub fn write_png(
    path: &Path,
    width: usize,
    height: usize,
    color: image::ColorType,
    bytes: &[u8],
) -> Result<()> {
    let mut buf = Vec::new();
    image::write_buffer_with_format(
        &mut std::io::Cursor::new(&mut buf),
        bytes,
        width as u32,
        height as u32,
        color,
        image::ImageFormat::Png,
    )
    .map_err(|e| Error::Image {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    crate::fsio::write_atomic(path, &buf)
}

/// The first foreground pixel of `row` and one past its last, `None` when
/// it has none. Eight pixels are tested at a time: a figure fills a small
/// part of most rows, and the silhouette cues look for it in every row of
/// every frame.
pub fn row_extent(row: &[u8]) -> Option<(usize, usize)> {
    const LANE: usize = 8;
    let any = |c: &[u8]| c.iter().fold(0u8, |w, &b| w | b) != 0;
    let words = row.len() / LANE;
    let tail = words * LANE;
    let lane = |i: usize| &row[i * LANE..(i + 1) * LANE];
    let from = (0..words)
        .find(|&i| any(lane(i)))
        .map_or(tail, |i| i * LANE);
    let start = from + row[from..].iter().position(|&v| v != 0)?;
    let end = match row[tail..].iter().rposition(|&v| v != 0) {
        Some(i) => tail + i + 1,
        None => {
            // A foreground pixel lies in a lane, so one is found.
            let i = (0..words).rev().find(|&i| any(lane(i))).unwrap_or(0);
            i * LANE + lane(i).iter().rposition(|&v| v != 0).map_or(0, |j| j + 1)
        }
    };
    Some((start, end))
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        #[test]
        fn row_extent_finds_the_first_and_last_foreground(
            row in proptest::collection::vec(proptest::prop_oneof![9 => proptest::strategy::Just(0u8), 1 => 1u8..=255], 0..70),
        ) {
            let first = row.iter().position(|&v| v != 0);
            let last = row.iter().rposition(|&v| v != 0);
            proptest::prop_assert_eq!(row_extent(&row), first.zip(last).map(|(a, b)| (a, b + 1)));
        }
    }

    #[test]
    fn mask_png_round_trip_and_iou() {
        let dir = tempfile::tempdir().unwrap();
        let mut m = Mask::new(7, 5);
        m.set(1, 1, 1);
        m.set(6, 4, 1);
        let p = dir.path().join("m.png");
        m.write_png(&p).unwrap();
        let back = Mask::read(&p).unwrap();
        assert_eq!(back, m);
        let mut other = Mask::new(7, 5);
        other.set(1, 1, 1);
        assert!((m.iou(&other) - 0.5).abs() < 1e-12);
        assert_eq!(Mask::new(3, 3).iou(&Mask::new(3, 3)), 1.0);
    }

    #[test]
    fn sizes_are_checked() {
        assert!(matches!(
            check_size(0, 10),
            Err(Error::ImageSize {
                limit: SizeLimit::Side(MAX_SIDE),
                ..
            })
        ));
        assert!(check_size(10, MAX_SIDE + 1).is_err());
        let e = check_size(MAX_SIDE, MAX_SIDE).unwrap_err();
        assert!(matches!(
            e,
            Error::ImageSize {
                limit: SizeLimit::Pixels(MAX_PIXELS),
                ..
            }
        ));
        assert_eq!(
            e.to_string(),
            format!(
                "image size {MAX_SIDE}x{MAX_SIDE} has more than {MAX_PIXELS} pixels (8K video)"
            )
        );
        assert!(check_size(320, 240).is_ok());
    }
}
