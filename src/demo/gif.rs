//! Animated GIF of RGB frames (the image crate's encoder).

use crate::error::{Error, Result};
use crate::imgproc::RgbFrame;
use image::codecs::gif::{GifEncoder, Repeat};
use image::{Delay, Frame, RgbaImage};
use std::path::Path;

/// Encoder speed (1..=30): frames with at most 256 colours, like the
/// overlays, keep their exact colours at any speed; this only bounds the
/// time spent quantizing the rare frame with more.
const SPEED: i32 = 10;

/// Writes `frames` (all of one size) as a looping GIF at `path`
/// (atomically), each shown for `delay_ms` milliseconds (rounded to the
/// GIF's hundredths of a second, at least one).
pub fn write_gif(path: &Path, frames: &[RgbFrame], delay_ms: f64) -> Result<()> {
    let Some(first) = frames.first() else {
        return Err(Error::invalid(format!("{}: no frames", path.display())));
    };
    let (w, h) = (first.width, first.height);
    if w > u16::MAX as usize || h > u16::MAX as usize {
        return Err(Error::invalid(format!(
            "{}: {w}x{h} is too large for a GIF",
            path.display()
        )));
    }
    let image_err = |e: image::ImageError| Error::Image {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let centis = (delay_ms / 10.0).round().clamp(1.0, u16::MAX as f64) as u32;
    let delay = Delay::from_numer_denom_ms(centis * 10, 1);
    let mut bytes = Vec::new();
    {
        let mut enc = GifEncoder::new_with_speed(&mut bytes, SPEED);
        enc.set_repeat(Repeat::Infinite).map_err(image_err)?;
        for (i, f) in frames.iter().enumerate() {
            if (f.width, f.height) != (w, h) {
                return Err(Error::invalid(format!(
                    "{}: frame {i} is {}x{}, the first {w}x{h}",
                    path.display(),
                    f.width,
                    f.height
                )));
            }
            let rgba: Vec<u8> = f
                .data
                .chunks_exact(3)
                .flat_map(|p| [p[0], p[1], p[2], 255])
                .collect();
            let img = RgbaImage::from_raw(w as u32, h as u32, rgba)
                .ok_or_else(|| Error::invalid(format!("{}: frame {i} size", path.display())))?;
            enc.encode_frame(Frame::from_parts(img, 0, 0, delay))
                .map_err(image_err)?;
        }
    }
    crate::fsio::write_atomic(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::AnimationDecoder;
    use image::codecs::gif::GifDecoder;

    fn frame(seed: u8) -> RgbFrame {
        let mut f = RgbFrame::new(7, 5);
        for (i, px) in f.data.chunks_exact_mut(3).enumerate() {
            let v = (i as u8).wrapping_mul(37).wrapping_add(seed);
            px.copy_from_slice(&[v, v / 2, 255 - v]);
        }
        f
    }

    #[test]
    fn frames_decode_back_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.gif");
        let frames = [frame(0), frame(90), frame(200)];
        write_gif(&path, &frames, 66.7).unwrap();
        let dec =
            GifDecoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap())).unwrap();
        let got = dec.into_frames().collect_frames().unwrap();
        assert_eq!(got.len(), frames.len());
        for (g, f) in got.iter().zip(&frames) {
            assert_eq!(g.delay().numer_denom_ms(), (70, 1));
            let rgb: Vec<u8> = g
                .buffer()
                .pixels()
                .flat_map(|p| [p.0[0], p.0[1], p.0[2]])
                .collect();
            assert_eq!(rgb, f.data);
        }
    }

    #[test]
    fn refuses_mixed_sizes_and_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("b.gif");
        let err = write_gif(&path, &[frame(0), RgbFrame::new(3, 3)], 50.0).unwrap_err();
        assert!(err.to_string().contains("frame 1"), "{err}");
        assert!(!path.exists());
        assert!(write_gif(&path, &[], 50.0).is_err());
    }
}
