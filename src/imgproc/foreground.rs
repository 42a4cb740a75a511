//! Foreground extraction: frame minus background -> clean binary silhouette.
//!
//! Per pixel, a colour distance to the background (RGB units, 0..=441): the
//! plain Euclidean RGB distance of the original design, or a shadow-tolerant
//! one that ignores a pure brightness change within a range and measures only
//! the change of colour then. Pixels at or above the threshold are foreground.
//! The threshold is chosen per clip by Otsu's method on the histogram of
//! distances ([`Extractor::calibrate`]), or set by hand. Clean-up follows: the
//! median filter, optional opening and closing, hole filling, and keeping the
//! largest connected component (the tracker follows one person).
//!
//! [`Extractor`] keeps every buffer between frames: after the first frame,
//! [`Extractor::process`] allocates nothing.
//!
//! ```
//! use primtrack::imgproc::foreground::{Extractor, ExtractorConfig};
//! use primtrack::fixtures::synthetic;
//! use primtrack::imgproc::Mask;
//!
//! // A background and frames of a drawn person walking over it, with noise.
//! let (background, frames) = synthetic::scene(160, 120, 4, 7)?;
//! let mut ex = Extractor::new(background, ExtractorConfig::default())?;
//! ex.calibrate(frames.iter().map(|(f, _)| f))?;
//! let mut mask = Mask::new(160, 120);
//! for (frame, truth) in &frames {
//!     ex.process(frame, &mut mask)?;
//!     assert!(mask.iou(truth) > 0.95);
//! }
//! # Ok::<(), primtrack::Error>(())
//! ```
//!
//! From a video, [`crate::video::VideoReader`] yields the frames one by one:
//!
//! ```no_run
//! use primtrack::imgproc::foreground::{Extractor, ExtractorConfig};
//! use primtrack::imgproc::{Mask, RgbFrame};
//! use primtrack::video::{FrameRange, FrameSource, VideoReader};
//!
//! let bg = RgbFrame::read("background.png".as_ref())?;
//! let mut ex = Extractor::new(bg, ExtractorConfig::default())?;
//! let mut reader = VideoReader::open("clip.avi".as_ref(), FrameRange::default())?;
//! let (mut frame, mut mask) = (RgbFrame::new(1, 1), Mask::new(1, 1));
//! while let Some(i) = reader.next_frame(&mut frame)? {
//!     ex.process(&frame, &mut mask)?; // the first frame calibrates the threshold
//!     println!("frame {i}: {} foreground pixels", mask.count());
//! }
//! # Ok::<(), primtrack::Error>(())
//! ```

use super::background::RunningBackground;
use super::median::BoxCounter;
use super::morphology::Morphology;
use super::threshold::otsu_by;
use super::{Mask, RgbFrame};
use crate::error::{Error, Result};

/// How a pixel's colour is compared with the background's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ColorDistance {
    /// Euclidean distance in RGB.
    Rgb,
    /// Shadow- and lighting-tolerant: when the pixel is the background colour
    /// scaled by a brightness factor within `[min_brightness, max_brightness]`,
    /// only the colour (chromaticity) difference counts; otherwise the plain
    /// RGB distance.
    ShadowTolerant {
        /// Darkest brightness ratio pixel/background still taken as shadow (e.g. 0.5).
        min_brightness: f32,
        /// Brightest ratio still taken as a lighting change (e.g. 1.25).
        max_brightness: f32,
    },
}

impl ColorDistance {
    /// The shadow-tolerant distance with its default range 0.5..=1.25.
    pub const SHADOW_DEFAULT: ColorDistance = ColorDistance::ShadowTolerant {
        min_brightness: 0.5,
        max_brightness: 1.25,
    };
}

/// How the foreground threshold is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Threshold {
    /// Otsu's method on the log distance histogram of the calibration frames,
    /// never below [`ExtractorConfig::min_auto_threshold`].
    Auto,
    /// A fixed colour distance (RGB units, 0..=441).
    Fixed(f32),
}

/// Settings of the silhouette extractor. Defaults suit a static camera.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtractorConfig {
    /// Colour distance. Default: [`ColorDistance::Rgb`].
    pub distance: ColorDistance,
    /// Threshold. Default: [`Threshold::Auto`].
    pub threshold: Threshold,
    /// Lower bound for the automatic threshold (RGB units), so that a clip
    /// with little or no foreground is not split inside its camera noise.
    /// Default 25.
    pub min_auto_threshold: f32,
    /// The automatic threshold is at least this many times the median
    /// distance (most pixels are background, so the median measures the
    /// camera noise and background-model error). Default 4.
    pub noise_factor: f32,
    /// Median filter window side (odd pixels; 1 = off). Default 5.
    pub median: usize,
    /// Opening square side (odd pixels; 0 or 1 = off). Default 0.
    pub open: usize,
    /// Closing square side (odd pixels; 0 or 1 = off). Default 0.
    pub close: usize,
    /// Fill holes in the silhouette. Default true.
    pub fill_holes: bool,
    /// Keep only the largest connected component. Default true.
    pub largest_component: bool,
    /// When set, the background adapts towards each frame where no
    /// foreground was found, at this rate per frame (0..=1). Default None.
    pub adapt_rate: Option<f32>,
}

/// Default [`ExtractorConfig::noise_factor`].
pub const NOISE_FACTOR: f32 = 4.0;

impl Default for ExtractorConfig {
    fn default() -> Self {
        ExtractorConfig {
            distance: ColorDistance::Rgb,
            threshold: Threshold::Auto,
            min_auto_threshold: 25.0,
            noise_factor: NOISE_FACTOR,
            median: 5,
            open: 0,
            close: 0,
            fill_holes: true,
            largest_component: true,
            adapt_rate: None,
        }
    }
}

/// The bin holding the median sample (0 for an empty histogram).
fn median_bin(hist: &[u64]) -> usize {
    let total: u64 = hist.iter().sum();
    let mut acc = 0;
    for (v, &n) in hist.iter().enumerate() {
        acc += n;
        if 2 * acc >= total && total > 0 {
            return v;
        }
    }
    0
}

/// Number of histogram bins: one per unit of RGB distance (max sqrt(3)*255).
pub const HIST_BINS: usize = 442;

/// Turns frames into silhouettes against a background.
#[derive(Debug, Clone)]
pub struct Extractor {
    config: ExtractorConfig,
    background: RgbFrame,
    running: Option<RunningBackground>,
    threshold: Option<f32>,
    dist: Vec<f32>,
    raw: Mask,
    counter: BoxCounter,
    morph: Morphology,
}

fn odd_or_off(name: &str, k: usize) -> Result<()> {
    if k > 1 && (k.is_multiple_of(2) || k > super::median::MAX_WINDOW) {
        return Err(Error::invalid(format!(
            "{name} size must be odd and at most {}, got {k}",
            super::median::MAX_WINDOW
        )));
    }
    Ok(())
}

impl Extractor {
    /// An extractor against `background` (the size every frame must have).
    pub fn new(background: RgbFrame, config: ExtractorConfig) -> Result<Self> {
        if background.width == 0
            || background.height == 0
            || background.data.len() != background.width * background.height * 3
        {
            return Err(Error::invalid(format!(
                "background {}x{} holds {} bytes",
                background.width,
                background.height,
                background.data.len()
            )));
        }
        odd_or_off("median", config.median)?;
        odd_or_off("opening", config.open)?;
        odd_or_off("closing", config.close)?;
        if config.median == 0 {
            return Err(Error::invalid("median size must be at least 1 (1 = off)"));
        }
        if let ColorDistance::ShadowTolerant {
            min_brightness,
            max_brightness,
        } = config.distance
            && !(min_brightness > 0.0 && min_brightness <= max_brightness)
        {
            return Err(Error::invalid(format!(
                "shadow brightness range {min_brightness}..{max_brightness} is empty"
            )));
        }
        let threshold = match config.threshold {
            Threshold::Fixed(t) if !(t.is_finite() && t >= 0.0) => {
                return Err(Error::invalid(format!("threshold must be >= 0, got {t}")));
            }
            Threshold::Fixed(t) => Some(t),
            Threshold::Auto => None,
        };
        let running = match config.adapt_rate {
            Some(r) => Some(RunningBackground::new(&background, r)?),
            None => None,
        };
        let (w, h) = (background.width, background.height);
        Ok(Extractor {
            config,
            background,
            running,
            threshold,
            dist: vec![0.0; w * h],
            raw: Mask::new(w, h),
            counter: BoxCounter::new(),
            morph: Morphology::new(),
        })
    }

    /// The settings.
    pub fn config(&self) -> &ExtractorConfig {
        &self.config
    }

    /// The background currently compared against.
    pub fn background(&self) -> &RgbFrame {
        current(&self.running, &self.background)
    }

    /// The threshold in use (RGB units), once fixed or calibrated.
    pub fn threshold(&self) -> Option<f32> {
        self.threshold
    }

    fn check_frame(&self, frame: &RgbFrame) -> Result<()> {
        let bg = &self.background;
        if frame.width != bg.width || frame.height != bg.height || frame.data.len() != bg.data.len()
        {
            return Err(Error::invalid(format!(
                "frame is {}x{} but the background is {}x{}",
                frame.width, frame.height, bg.width, bg.height
            )));
        }
        Ok(())
    }

    /// Writes each pixel's colour distance to the background (RGB units).
    pub fn distance_into(&self, frame: &RgbFrame, dst: &mut [f32]) -> Result<()> {
        self.check_frame(frame)?;
        if dst.len() * 3 != frame.data.len() {
            return Err(Error::invalid("distance buffer has the wrong length"));
        }
        color_distance(self.config.distance, frame, self.background(), dst);
        for d in dst.iter_mut() {
            *d = d.sqrt();
        }
        Ok(())
    }

    /// Adds the distances of `frame` to a histogram of [`HIST_BINS`] bins.
    pub fn accumulate_histogram(&mut self, frame: &RgbFrame, hist: &mut [u64]) -> Result<()> {
        if hist.len() != HIST_BINS {
            return Err(Error::invalid("histogram must have HIST_BINS bins"));
        }
        self.check_frame(frame)?;
        color_distance(
            self.config.distance,
            frame,
            current(&self.running, &self.background),
            &mut self.dist,
        );
        for &d2 in &self.dist {
            hist[(d2.sqrt() as usize).min(HIST_BINS - 1)] += 1;
        }
        Ok(())
    }

    /// The automatic threshold for a histogram of distances: Otsu's on
    /// ln(1 + distance), not below the configured minimum. The log keeps the
    /// wide spread of foreground distances (many colours against the wall)
    /// from pulling the split into the foreground mode: camera noise sits in
    /// a narrow mode of small distances, the person in a broad one.
    pub fn threshold_from_histogram(&self, hist: &[u64]) -> f32 {
        let t = otsu_by(hist, |v| (v as f64).ln_1p()).map_or(0.0, |t| t as f32);
        let noise = self.config.noise_factor * median_bin(hist) as f32;
        t.max(noise).max(self.config.min_auto_threshold)
    }

    /// Chooses the threshold from sample frames of the clip (Otsu on their
    /// pooled distance histogram) unless it is fixed; returns it.
    pub fn calibrate<'a>(&mut self, frames: impl IntoIterator<Item = &'a RgbFrame>) -> Result<f32> {
        if let Threshold::Fixed(t) = self.config.threshold {
            return Ok(t);
        }
        let mut hist = vec![0u64; HIST_BINS];
        for f in frames {
            self.accumulate_histogram(f, &mut hist)?;
        }
        let t = self.threshold_from_histogram(&hist);
        self.threshold = Some(t);
        Ok(t)
    }

    /// Extracts the silhouette of `frame` into `out` (resized to the frame if
    /// needed). With an automatic threshold not yet calibrated, the first
    /// frame calibrates it.
    pub fn process(&mut self, frame: &RgbFrame, out: &mut Mask) -> Result<()> {
        self.check_frame(frame)?;
        let t = match self.threshold {
            Some(t) => t,
            None => self.calibrate(std::iter::once(frame))?,
        };
        let (w, h) = (frame.width, frame.height);
        out.width = w;
        out.height = h;
        out.data.resize(w * h, 0);
        let c = &self.config;
        let bg = current(&self.running, &self.background);
        let target = if c.median > 1 {
            &mut self.raw
        } else {
            &mut *out
        };
        let t2 = t * t;
        match c.distance {
            // Fused integer path: squared distance against the squared
            // threshold, straight into the mask.
            ColorDistance::Rgb => threshold_rgb(frame, bg, t2, &mut target.data),
            kind => {
                color_distance(kind, frame, bg, &mut self.dist);
                for (m, &d2) in target.data.iter_mut().zip(&self.dist) {
                    *m = u8::from(d2 >= t2);
                }
            }
        }
        if c.median > 1 {
            self.counter.median(&self.raw, c.median, out)?;
        }
        if c.open > 1 {
            self.morph.open(out, c.open)?;
        }
        if c.close > 1 {
            self.morph.close(out, c.close)?;
        }
        if c.largest_component {
            self.morph.keep_largest_component(out)?;
        }
        if c.fill_holes {
            self.morph.fill_holes(out)?;
        }
        if let Some(r) = &mut self.running {
            r.update(frame, out)?;
        }
        Ok(())
    }
}

fn current<'a>(running: &'a Option<RunningBackground>, still: &'a RgbFrame) -> &'a RgbFrame {
    match running {
        Some(r) => r.image(),
        None => still,
    }
}

/// 1 where the squared RGB distance of `frame` to `bg` is at least `t2`.
/// Agrees with [`color_distance`] followed by the comparison (squared
/// distances are integers below 2^18, exact in f32).
fn threshold_rgb(frame: &RgbFrame, bg: &RgbFrame, t2: f32, out: &mut [u8]) {
    // The smallest integer squared distance that passes.
    let t2 = t2.ceil().min(i32::MAX as f32) as i32;
    for ((m, p), b) in out
        .iter_mut()
        .zip(frame.data.chunks_exact(3))
        .zip(bg.data.chunks_exact(3))
    {
        let dr = i32::from(p[0]) - i32::from(b[0]);
        let dg = i32::from(p[1]) - i32::from(b[1]);
        let db = i32::from(p[2]) - i32::from(b[2]);
        *m = u8::from(dr * dr + dg * dg + db * db >= t2);
    }
}

/// Per-pixel squared colour distance (RGB units squared) of `frame` to `bg`;
/// squared, so the hot path compares with the squared threshold and takes no
/// square roots.
fn color_distance(kind: ColorDistance, frame: &RgbFrame, bg: &RgbFrame, dst: &mut [f32]) {
    let pixels = frame.data.chunks_exact(3).zip(bg.data.chunks_exact(3));
    match kind {
        ColorDistance::Rgb => {
            for (d, (p, b)) in dst.iter_mut().zip(pixels) {
                let s: i32 = (0..3)
                    .map(|c| {
                        let e = i32::from(p[c]) - i32::from(b[c]);
                        e * e
                    })
                    .sum();
                *d = s as f32;
            }
        }
        ColorDistance::ShadowTolerant {
            min_brightness,
            max_brightness,
        } => {
            for (d, (p, b)) in dst.iter_mut().zip(pixels) {
                let (p, b) = (
                    [f32::from(p[0]), f32::from(p[1]), f32::from(p[2])],
                    [f32::from(b[0]), f32::from(b[1]), f32::from(b[2])],
                );
                let bb = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
                let pb = p[0] * b[0] + p[1] * b[1] + p[2] * b[2];
                // Brightness ratio: the scale of the background colour closest to p.
                let alpha = if bb > 0.0 { pb / bb } else { f32::INFINITY };
                let s = if (min_brightness..=max_brightness).contains(&alpha) {
                    (0..3).map(|c| (p[c] - alpha * b[c]).powi(2)).sum::<f32>()
                } else {
                    (0..3).map(|c| (p[c] - b[c]).powi(2)).sum::<f32>()
                };
                *d = s;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::synthetic;

    #[test]
    fn synthetic_scene_is_recovered() {
        let (bg, seq) = synthetic::scene(160, 120, 6, 3).unwrap();
        let mut ex = Extractor::new(bg, ExtractorConfig::default()).unwrap();
        let t = ex.calibrate(seq.iter().map(|(f, _)| f)).unwrap();
        assert!(t >= 25.0, "{t}");
        let mut out = Mask::new(1, 1);
        for (f, truth) in &seq {
            ex.process(f, &mut out).unwrap();
            assert!(out.iou(truth) > 0.95, "iou {}", out.iou(truth));
        }
    }

    #[test]
    fn shadow_tolerant_ignores_a_darkened_background() {
        let bg = synthetic::textured_background(40, 30);
        let mut shadowed = bg.clone();
        for v in shadowed.data.iter_mut() {
            *v = (f32::from(*v) * 0.7) as u8;
        }
        let cfg = |distance| ExtractorConfig {
            distance,
            threshold: Threshold::Fixed(25.0),
            ..Default::default()
        };
        let mut out = Mask::new(1, 1);
        let mut plain = Extractor::new(bg.clone(), cfg(ColorDistance::Rgb)).unwrap();
        plain.process(&shadowed, &mut out).unwrap();
        assert!(out.count() > 1000);
        let mut tol = Extractor::new(bg, cfg(ColorDistance::SHADOW_DEFAULT)).unwrap();
        tol.process(&shadowed, &mut out).unwrap();
        assert_eq!(out.count(), 0);
    }

    #[test]
    fn mismatched_sizes_and_bad_settings_are_errors() {
        let bg = RgbFrame::new(10, 10);
        let mut ex = Extractor::new(bg.clone(), ExtractorConfig::default()).unwrap();
        let mut out = Mask::new(1, 1);
        assert!(ex.process(&RgbFrame::new(10, 11), &mut out).is_err());
        for cfg in [
            ExtractorConfig {
                median: 4,
                ..Default::default()
            },
            ExtractorConfig {
                median: 0,
                ..Default::default()
            },
            ExtractorConfig {
                threshold: Threshold::Fixed(f32::NAN),
                ..Default::default()
            },
            ExtractorConfig {
                adapt_rate: Some(2.0),
                ..Default::default()
            },
        ] {
            assert!(Extractor::new(bg.clone(), cfg).is_err());
        }
    }

    #[test]
    fn fused_threshold_matches_distance_then_compare() {
        let (bg, seq) = synthetic::scene(40, 30, 2, 5).unwrap();
        for t in [0.0f32, 10.5, 25.0, 100.0, 500.0] {
            let mut fused = vec![0u8; 40 * 30];
            threshold_rgb(&seq[1].0, &bg, t * t, &mut fused);
            let mut d = vec![0.0; 40 * 30];
            color_distance(ColorDistance::Rgb, &seq[1].0, &bg, &mut d);
            let want: Vec<u8> = d.iter().map(|&d2| u8::from(d2 >= t * t)).collect();
            assert_eq!(fused, want, "t {t}");
        }
    }
}
