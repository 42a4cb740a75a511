//! Silhouettes from a video or image sequence, frame by frame: the one
//! home of the background and threshold set-up that `primtrack silhouette`
//! and `primtrack track --video` share.
//!
//! Opening reads the clip once (only when needed) to estimate the
//! background and to sample frames for the automatic threshold; then each
//! [`SilhouetteSource::next_mask`] decodes one frame and extracts its mask.
//! [`MaskSource`] is what the tracker reads: such a clip, or mask images
//! made earlier.

use crate::error::{Error, Result};
use crate::imgproc::background::{self, BackgroundBuilder, BackgroundStat};
use crate::imgproc::foreground::{Extractor, ExtractorConfig, Threshold};
use crate::imgproc::morphology::resize_nearest;
use crate::imgproc::{Mask, RgbFrame};
use crate::video::{self, EvenSampler, FrameRange, FrameSource};
use std::path::{Path, PathBuf};

/// How the background is found when none is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Estimate {
    /// The per-pixel statistic of the clip's frames.
    Clip,
    /// Each row's left and right border columns, this many wide.
    Border(usize),
}

/// Everything that decides the silhouettes.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtractOptions {
    /// A background image, background-only clip or folder of images.
    pub background: Option<PathBuf>,
    /// How background frames are combined. Default: mean for a given
    /// background, median when estimating from the clip.
    pub background_stat: Option<BackgroundStat>,
    /// Without a background: how to estimate one.
    pub estimate: Estimate,
    /// The extractor's settings (threshold, filters, ...).
    pub config: ExtractorConfig,
    /// Frames sampled evenly from the clip to choose the automatic threshold.
    pub calibration_frames: usize,
    /// Which frames to read.
    pub range: FrameRange,
    /// Output size (masks resized, nearest neighbour); default the input's.
    pub size: Option<(usize, usize)>,
}

impl Default for ExtractOptions {
    fn default() -> Self {
        ExtractOptions {
            background: None,
            background_stat: None,
            estimate: Estimate::Clip,
            config: ExtractorConfig::default(),
            calibration_frames: 30,
            range: FrameRange::default(),
            size: None,
        }
    }
}

/// Where frames come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Clip {
    /// A video file, decoded by `ffmpeg`.
    Video(PathBuf),
    /// A folder or glob of images, in name order.
    Images(PathBuf),
}

impl Clip {
    /// The path given.
    pub fn path(&self) -> &Path {
        match self {
            Clip::Video(p) | Clip::Images(p) => p,
        }
    }

    fn open(&self, range: FrameRange) -> Result<Box<dyn FrameSource>> {
        Ok(match self {
            Clip::Video(p) => Box::new(video::VideoReader::open(p, range)?),
            Clip::Images(p) => Box::new(video::ImageSequence::open(p, range)?),
        })
    }
}

/// Masks extracted from a clip, one per kept frame.
pub struct SilhouetteSource {
    input: PathBuf,
    source: Box<dyn FrameSource>,
    extractor: Extractor,
    threshold: f32,
    all_black: Option<bool>,
    frame: RgbFrame,
    mask: Mask,
    resized: Option<Mask>,
}

impl SilhouetteSource {
    /// Opens the clip and sets up background and threshold.
    pub fn open(clip: &Clip, opts: &ExtractOptions) -> Result<SilhouetteSource> {
        let input = clip.path();
        opts.range.validate()?;
        if opts.calibration_frames == 0 {
            return Err(Error::invalid("calibration frames must be at least 1"));
        }
        if let Some((w, h)) = opts.size {
            crate::imgproc::check_size(w, h)?;
        }
        let mut src = clip.open(opts.range)?;
        let (w, h) = src.size();
        let given = match &opts.background {
            Some(p) => {
                let bg = video::load_background(
                    p,
                    opts.background_stat.unwrap_or(BackgroundStat::Mean),
                )?;
                if (bg.width, bg.height) != (w, h) {
                    return Err(Error::invalid(format!(
                        "{}: background is {}x{} but the frames of {} are {w}x{h}",
                        p.display(),
                        bg.width,
                        bg.height,
                        input.display()
                    )));
                }
                Some(bg)
            }
            None => None,
        };
        let auto = matches!(opts.config.threshold, Threshold::Auto);
        let mut calib: EvenSampler<RgbFrame> = EvenSampler::new(opts.calibration_frames);
        let mut all_black = None;
        let bg = match given {
            Some(bg) if !auto => bg,
            given => {
                // Pass 1: the background and/or the calibration frames.
                let mut builder =
                    BackgroundBuilder::new(opts.background_stat.unwrap_or(BackgroundStat::Median));
                let mut border: EvenSampler<RgbFrame> = EvenSampler::new(64);
                let mut f = RgbFrame::new(1, 1);
                let mut black = true;
                while src.next_frame(&mut f)?.is_some() {
                    black &= f.data.iter().all(|&v| v == 0);
                    if given.is_none() {
                        match opts.estimate {
                            Estimate::Border(_) => border.push_with(|| f.clone()),
                            Estimate::Clip => builder.add(&f)?,
                        }
                    }
                    calib.push_with(|| f.clone());
                }
                if calib.seen() == 0 {
                    return Err(Error::invalid(format!(
                        "{}: no frames in the selected range",
                        input.display()
                    )));
                }
                all_black = Some(black);
                src = clip.open(opts.range)?;
                match (given, opts.estimate) {
                    (Some(bg), _) => bg,
                    (None, Estimate::Border(cols)) => {
                        let frames: Vec<RgbFrame> =
                            border.items().iter().map(|(_, f)| f.clone()).collect();
                        background::from_border_columns(&frames, cols)?
                    }
                    (None, Estimate::Clip) => builder.finish()?,
                }
            }
        };
        let mut extractor = Extractor::new(bg, opts.config.clone())?;
        let threshold = extractor.calibrate(calib.items().iter().map(|(_, f)| f))?;
        Ok(SilhouetteSource {
            input: input.to_path_buf(),
            source: src,
            extractor,
            threshold,
            all_black,
            frame: RgbFrame::new(1, 1),
            mask: Mask::new(w, h),
            resized: opts.size.map(|(w, h)| Mask::new(w, h)),
        })
    }

    /// Decodes the next kept frame and extracts its mask; returns the
    /// frame's index in the clip, or None at the end.
    pub fn next_mask(&mut self) -> Result<Option<usize>> {
        let Some(i) = self.source.next_frame(&mut self.frame)? else {
            return Ok(None);
        };
        if (self.mask.width, self.mask.height) != (self.frame.width, self.frame.height) {
            self.mask = Mask::new(self.frame.width, self.frame.height);
        }
        self.extractor
            .process(&self.frame, &mut self.mask)
            .map_err(|e| Error::invalid(format!("{}: frame {i}: {e}", self.input.display())))?;
        if let Some(r) = &mut self.resized {
            let (w, h) = (r.width, r.height);
            resize_nearest(&self.mask, w, h, r)?;
        }
        Ok(Some(i))
    }

    /// The last frame's mask, at the output size.
    pub fn mask(&self) -> &Mask {
        self.resized.as_ref().unwrap_or(&self.mask)
    }

    /// The last frame's mask at the input size.
    pub fn input_mask(&self) -> &Mask {
        &self.mask
    }

    /// The last decoded frame.
    pub fn frame(&self) -> &RgbFrame {
        &self.frame
    }

    /// Size of the input frames.
    pub fn input_size(&self) -> (usize, usize) {
        self.source.size()
    }

    /// Size of the masks [`SilhouetteSource::mask`] gives.
    pub fn size(&self) -> (usize, usize) {
        match &self.resized {
            Some(r) => (r.width, r.height),
            None => self.source.size(),
        }
    }

    /// The colour-distance threshold in use (chosen, or as given).
    pub fn threshold(&self) -> f32 {
        self.threshold
    }

    /// Whether every frame of the first pass was black (None: no first pass).
    pub fn all_black(&self) -> Option<bool> {
        self.all_black
    }

    /// Frames the source will yield, when known.
    pub fn len_hint(&self) -> Option<usize> {
        self.source.len_hint()
    }

    /// The source's frames per second (before the range's step), when it
    /// records one.
    pub fn fps(&self) -> Option<f64> {
        self.source.fps()
    }
}

/// Frames per second assumed when nothing records one.
pub const DEFAULT_FPS: f64 = 30.0;

/// Highest frame rate a silhouette folder's `summary.json` may record.
const MAX_RECORDED_FPS: f64 = 1000.0;

/// The silhouettes a tracker reads: mask images made earlier (as
/// `primtrack silhouette` writes them), or a clip whose masks are extracted
/// as its frames are read.
pub enum MaskSource {
    /// Mask images, in name order.
    Files {
        /// The folder or glob given.
        dir: PathBuf,
        /// Its images.
        files: Vec<PathBuf>,
    },
    /// A clip through the extractor.
    Extracted {
        /// The extraction.
        source: Box<SilhouetteSource>,
        /// Its frame step (every `step`-th frame of the clip is kept).
        step: usize,
    },
}

impl MaskSource {
    /// The mask images of a folder or glob; an error when it has none.
    pub fn files(dir: &Path) -> Result<MaskSource> {
        let files = video::list_images(dir)?;
        if files.is_empty() {
            return Err(Error::invalid(format!(
                "{}: no silhouette images",
                dir.display()
            )));
        }
        Ok(MaskSource::Files {
            dir: dir.to_path_buf(),
            files,
        })
    }

    /// The masks extracted from a clip: a folder of images, or else a
    /// video file.
    pub fn extract(path: &Path, opts: &ExtractOptions) -> Result<MaskSource> {
        let clip = if path.is_dir() {
            Clip::Images(path.to_path_buf())
        } else {
            Clip::Video(path.to_path_buf())
        };
        Ok(MaskSource::Extracted {
            source: Box::new(SilhouetteSource::open(&clip, opts)?),
            step: opts.range.step,
        })
    }

    /// Frames the source will yield, when known.
    pub fn len_hint(&self) -> Option<usize> {
        match self {
            MaskSource::Files { files, .. } => Some(files.len()),
            MaskSource::Extracted { source, .. } => source.len_hint(),
        }
    }

    /// Source frames per tracked frame: the extraction's step, 1 for mask
    /// images.
    pub fn step(&self) -> usize {
        match self {
            MaskSource::Files { .. } => 1,
            MaskSource::Extracted { step, .. } => *step,
        }
    }

    /// Reads the silhouette of tracked frame `index` (from 0, each in turn)
    /// into `mask`, and returns its frame's index in the source; `None` at
    /// the end.
    pub fn next(&mut self, index: usize, mask: &mut Mask) -> Result<Option<usize>> {
        match self {
            MaskSource::Files { files, .. } => {
                let Some(p) = files.get(index) else {
                    return Ok(None);
                };
                *mask = Mask::read(p).map_err(|e| Error::Frame {
                    index,
                    source: Box::new(e),
                })?;
                Ok(Some(index))
            }
            MaskSource::Extracted { source, .. } => {
                let Some(i) = source.next_mask()? else {
                    return Ok(None);
                };
                mask.clone_from(source.mask());
                Ok(Some(i))
            }
        }
    }

    /// The tracked frames' rate and where it comes from: a clip's own rate
    /// over the step (`"video"`), else the `output_fps` that `primtrack
    /// silhouette` records in the folder's `summary.json`
    /// (`"summary.json"`), else [`DEFAULT_FPS`] (`"default"`).
    pub fn fps(&self) -> Result<(f64, &'static str)> {
        match self {
            MaskSource::Extracted { source, step } => {
                if let Some(f) = source.fps() {
                    return Ok((f / *step as f64, "video"));
                }
            }
            MaskSource::Files { dir, .. } => {
                let summary = dir.join("summary.json");
                if let Ok(text) = std::fs::read_to_string(&summary) {
                    let v: serde_json::Value = serde_json::from_str(&text)
                        .map_err(|e| Error::format(&summary, format!("not valid JSON: {e}")))?;
                    if let Some(f) = v.get("output_fps").and_then(|f| f.as_f64()) {
                        if !(f.is_finite() && f > 0.0 && f <= MAX_RECORDED_FPS) {
                            return Err(Error::format(
                                &summary,
                                format!("output_fps {f} is out of range"),
                            ));
                        }
                        return Ok((f, "summary.json"));
                    }
                }
            }
        }
        Ok((DEFAULT_FPS, "default"))
    }
}
