//! Background models: what the scene looks like without the person.
//!
//! - [`BackgroundBuilder`] learns a still background image from frames, by the
//!   per-pixel mean (the original design, for a background-only clip) or the
//!   per-pixel median (robust to a person passing through). For the median it
//!   keeps at most [`BackgroundBuilder::max_samples`] frames, evenly spread
//!   over however many are added (every other one is dropped and the stride
//!   doubled when full), so memory stays bounded on long clips.
//! - [`from_border_columns`] estimates a background from the left and right
//!   image borders of each row, for clips where the person never leaves the
//!   middle of the picture.
//! - [`RunningBackground`] adapts slowly to lighting change during a clip.

use super::RgbFrame;
use crate::error::{Error, Result};

/// How frames are combined into one background image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BackgroundStat {
    /// Per-pixel mean (as in the original design; needs a background-only clip).
    Mean,
    /// Per-pixel median of a bounded, evenly spread sample of the frames.
    #[default]
    Median,
}

/// Default number of frames the median keeps.
pub const DEFAULT_MEDIAN_SAMPLES: usize = 64;

/// Accumulates frames into a background image.
#[derive(Debug, Clone)]
pub struct BackgroundBuilder {
    stat: BackgroundStat,
    width: usize,
    height: usize,
    frames: usize,
    sum: Vec<u32>,
    samples: Vec<Vec<u8>>,
    stride: usize,
    max_samples: usize,
}

fn check_frame(f: &RgbFrame) -> Result<()> {
    if f.width == 0 || f.height == 0 || f.data.len() != f.width * f.height * 3 {
        return Err(Error::invalid(format!(
            "frame {}x{} holds {} bytes (expected width*height*3)",
            f.width,
            f.height,
            f.data.len()
        )));
    }
    Ok(())
}

impl BackgroundBuilder {
    /// A builder for `stat`, keeping [`DEFAULT_MEDIAN_SAMPLES`] for the median.
    pub fn new(stat: BackgroundStat) -> Self {
        BackgroundBuilder {
            stat,
            width: 0,
            height: 0,
            frames: 0,
            sum: Vec::new(),
            samples: Vec::new(),
            stride: 1,
            max_samples: DEFAULT_MEDIAN_SAMPLES,
        }
    }

    /// Sets how many frames the median keeps (at least 1).
    pub fn max_samples(mut self, n: usize) -> Self {
        self.max_samples = n.max(1);
        self
    }

    /// Frames added so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Adds one frame; all frames must have the size of the first.
    pub fn add(&mut self, frame: &RgbFrame) -> Result<()> {
        check_frame(frame)?;
        if self.frames == 0 {
            self.width = frame.width;
            self.height = frame.height;
        } else if (frame.width, frame.height) != (self.width, self.height) {
            return Err(Error::invalid(format!(
                "background frame {} is {}x{}, the first was {}x{}",
                self.frames, frame.width, frame.height, self.width, self.height
            )));
        }
        match self.stat {
            BackgroundStat::Mean => {
                self.sum.resize(frame.data.len(), 0);
                for (s, &v) in self.sum.iter_mut().zip(&frame.data) {
                    *s += u32::from(v);
                }
            }
            BackgroundStat::Median => {
                if self.frames.is_multiple_of(self.stride) {
                    if self.samples.len() == self.max_samples {
                        // Keep every other sample: still evenly spread.
                        let mut i = 0;
                        self.samples.retain(|_| {
                            i += 1;
                            i % 2 == 1
                        });
                        self.stride *= 2;
                    }
                    if self.frames.is_multiple_of(self.stride) {
                        self.samples.push(frame.data.clone());
                    }
                }
            }
        }
        self.frames += 1;
        if self.frames >= (u32::MAX / 255) as usize {
            return Err(Error::invalid("too many background frames"));
        }
        Ok(())
    }

    /// The background image. Errors if no frame was added.
    pub fn finish(&self) -> Result<RgbFrame> {
        if self.frames == 0 {
            return Err(Error::invalid("background: no frames were given"));
        }
        let mut out = RgbFrame::new(self.width, self.height);
        match self.stat {
            BackgroundStat::Mean => {
                let n = self.frames as u32;
                for (o, &s) in out.data.iter_mut().zip(&self.sum) {
                    *o = ((s + n / 2) / n) as u8;
                }
            }
            BackgroundStat::Median => {
                let k = self.samples.len();
                let mut buf = vec![0u8; k];
                for (i, o) in out.data.iter_mut().enumerate() {
                    for (b, s) in buf.iter_mut().zip(&self.samples) {
                        *b = s[i];
                    }
                    *o = median_u8(&mut buf);
                }
            }
        }
        Ok(out)
    }
}

/// Median of bytes (the lower middle value for an even count).
fn median_u8(v: &mut [u8]) -> u8 {
    let mid = (v.len() - 1) / 2;
    *v.select_nth_unstable(mid).1
}

/// A background estimated from the first and last `cols` columns of every
/// row: per row, the per-channel median over `frames` of the left border and
/// of the right border, interpolated linearly across the row. Suits clips of
/// a person in the middle of a plain wall.
pub fn from_border_columns(frames: &[RgbFrame], cols: usize) -> Result<RgbFrame> {
    let first = frames
        .first()
        .ok_or_else(|| Error::invalid("background: no frames were given"))?;
    let (w, h) = (first.width, first.height);
    for (i, f) in frames.iter().enumerate() {
        check_frame(f)?;
        if (f.width, f.height) != (w, h) {
            return Err(Error::invalid(format!(
                "frame {i} is {}x{}, the first was {w}x{h}",
                f.width, f.height
            )));
        }
    }
    if cols == 0 || 2 * cols > w {
        return Err(Error::invalid(format!(
            "border columns {cols} do not fit an image {w} wide"
        )));
    }
    let mut out = RgbFrame::new(w, h);
    let mut buf = Vec::with_capacity(frames.len() * cols);
    for y in 0..h {
        let mut side = [[0u8; 3]; 2];
        for (s, x0) in [(0usize, 0usize), (1, w - cols)] {
            for (c, side_c) in side[s].iter_mut().enumerate() {
                buf.clear();
                for f in frames {
                    for x in x0..x0 + cols {
                        buf.push(f.data[(y * w + x) * 3 + c]);
                    }
                }
                *side_c = median_u8(&mut buf);
            }
        }
        // Interpolate between the centres of the two borders.
        let (xl, xr) = (
            (cols as f32 - 1.0) / 2.0,
            w as f32 - (cols as f32 + 1.0) / 2.0,
        );
        for x in 0..w {
            let t = if xr > xl {
                ((x as f32 - xl) / (xr - xl)).clamp(0.0, 1.0)
            } else {
                0.5
            };
            let px = &mut out.data[(y * w + x) * 3..(y * w + x) * 3 + 3];
            for ((o, &l), &r) in px.iter_mut().zip(&side[0]).zip(&side[1]) {
                *o = (f32::from(l) * (1.0 - t) + f32::from(r) * t).round() as u8;
            }
        }
    }
    Ok(out)
}

/// A background that follows slow lighting change: after each frame, every
/// background pixel moves a fraction `rate` of the way towards the frame
/// (foreground pixels are left alone, so a person standing still is not
/// absorbed).
#[derive(Debug, Clone)]
pub struct RunningBackground {
    model: Vec<f32>,
    image: RgbFrame,
    rate: f32,
}

impl RunningBackground {
    /// Starts from `initial`, adapting at `rate` per frame (in [0, 1]).
    pub fn new(initial: &RgbFrame, rate: f32) -> Result<Self> {
        check_frame(initial)?;
        if !(0.0..=1.0).contains(&rate) {
            return Err(Error::invalid(format!(
                "background adaptation rate must be in [0, 1], got {rate}"
            )));
        }
        Ok(RunningBackground {
            model: initial.data.iter().map(|&v| f32::from(v)).collect(),
            image: initial.clone(),
            rate,
        })
    }

    /// The current background image.
    pub fn image(&self) -> &RgbFrame {
        &self.image
    }

    /// Moves background pixels (`mask` 0) towards `frame`.
    pub fn update(&mut self, frame: &RgbFrame, mask: &super::Mask) -> Result<()> {
        if frame.data.len() != self.model.len() || mask.data.len() * 3 != self.model.len() {
            return Err(Error::invalid(format!(
                "frame {}x{} does not match the background {}x{}",
                frame.width, frame.height, self.image.width, self.image.height
            )));
        }
        let r = self.rate;
        for (((m, o), v), &fg) in self
            .model
            .chunks_exact_mut(3)
            .zip(self.image.data.chunks_exact_mut(3))
            .zip(frame.data.chunks_exact(3))
            .zip(&mask.data)
        {
            if fg == 0 {
                for c in 0..3 {
                    m[c] += r * (f32::from(v[c]) - m[c]);
                    o[c] = m[c].round() as u8;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::imgproc::Mask;

    fn frame(w: usize, h: usize, f: impl Fn(usize) -> u8) -> RgbFrame {
        RgbFrame {
            width: w,
            height: h,
            data: (0..w * h * 3).map(f).collect(),
        }
    }

    #[test]
    fn mean_and_median_match_direct_computation() {
        let frames: Vec<RgbFrame> = (0..7)
            .map(|k| frame(5, 4, |i| ((i * 37 + k * k * 11) % 256) as u8))
            .collect();
        let mut mean = BackgroundBuilder::new(BackgroundStat::Mean);
        let mut med = BackgroundBuilder::new(BackgroundStat::Median);
        for f in &frames {
            mean.add(f).unwrap();
            med.add(f).unwrap();
        }
        let (mean, med) = (mean.finish().unwrap(), med.finish().unwrap());
        for i in 0..frames[0].data.len() {
            let mut v: Vec<u32> = frames.iter().map(|f| u32::from(f.data[i])).collect();
            let s: u32 = v.iter().sum();
            assert!((f64::from(mean.data[i]) - f64::from(s) / 7.0).abs() <= 0.5);
            v.sort_unstable();
            assert_eq!(u32::from(med.data[i]), v[3]);
        }
    }

    #[test]
    fn median_ignores_a_passing_object_with_bounded_samples() {
        let mut b = BackgroundBuilder::new(BackgroundStat::Median).max_samples(8);
        for k in 0..100 {
            // Pixel 0 is covered for 20 of 100 frames.
            let f = frame(2, 1, |i| {
                if i < 3 && (40..60).contains(&k) {
                    250
                } else {
                    10
                }
            });
            b.add(&f).unwrap();
        }
        assert!(b.samples.len() <= 8);
        assert_eq!(b.finish().unwrap().data, vec![10; 6]);
    }

    #[test]
    fn sizes_are_checked() {
        let mut b = BackgroundBuilder::new(BackgroundStat::Mean);
        assert!(b.finish().is_err());
        b.add(&RgbFrame::new(4, 4)).unwrap();
        assert!(b.add(&RgbFrame::new(4, 5)).is_err());
        assert!(from_border_columns(&[RgbFrame::new(4, 4)], 3).is_err());
    }

    #[test]
    fn border_columns_interpolate_a_gradient_wall() {
        // Wall brightness rises linearly left to right; a block in the middle.
        let (w, h) = (20, 6);
        let mut f = frame(w, h, |i| (((i / 3) % w) * 10) as u8);
        for y in 2..5 {
            for x in 8..12 {
                f.data[(y * w + x) * 3..(y * w + x) * 3 + 3].fill(255);
            }
        }
        let bg = from_border_columns(&[f], 3).unwrap();
        for y in 0..h {
            for x in 0..w {
                let (got, want) = (f32::from(bg.data[(y * w + x) * 3]), (x * 10) as f32);
                // Exact between the border centres (x = 1 and 18), clamped outside.
                let tol = if (1..=18).contains(&x) { 0.5 } else { 10.5 };
                assert!((got - want).abs() <= tol, "x {x}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn running_model_adapts_only_under_background() {
        let init = frame(2, 1, |_| 100);
        let mut r = RunningBackground::new(&init, 0.5).unwrap();
        let bright = frame(2, 1, |_| 200);
        let mut m = Mask::new(2, 1);
        m.set(1, 0, 1);
        r.update(&bright, &m).unwrap();
        assert_eq!(r.image().data, vec![150, 150, 150, 100, 100, 100]);
        assert!(RunningBackground::new(&init, 1.5).is_err());
    }
}
