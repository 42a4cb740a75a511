//! `primtrack silhouette (--video FILE | --frames DIR|GLOB) [--background ...] --out DIR`.
//!
//! Pass 1 (only when needed) reads the clip to estimate the background and to
//! sample frames for the automatic threshold; pass 2 extracts every kept
//! frame. Output goes to a hidden folder beside DIR, renamed into place at the
//! end, so a failed run leaves no half-written DIR.

use super::parse_size;
use crate::args::SilhouetteArgs;
use anyhow::{Context, bail};
use primtrack::imgproc::background::{self, BackgroundBuilder, BackgroundStat};
use primtrack::imgproc::foreground::{ColorDistance, Extractor, ExtractorConfig, Threshold};
use primtrack::imgproc::morphology::{draw_outline, resize_nearest};
use primtrack::imgproc::{Mask, RgbFrame};
use primtrack::video::{self, EvenSampler, FrameRange, FrameSource};

fn stat(name: Option<&str>, default: BackgroundStat) -> BackgroundStat {
    match name {
        Some("mean") => BackgroundStat::Mean,
        Some("median") => BackgroundStat::Median,
        _ => default,
    }
}

fn is_black(f: &RgbFrame) -> bool {
    f.data.iter().all(|&v| v == 0)
}

pub fn run(a: SilhouetteArgs) -> anyhow::Result<()> {
    let input = a
        .video
        .clone()
        .or_else(|| a.frames.clone())
        .context("give --video or --frames")?;
    let range = FrameRange {
        start: a.start,
        end: a.end,
        step: a.step,
    };
    range.validate()?;
    let out_size = a.size.as_deref().map(parse_size).transpose()?;
    let open = || -> anyhow::Result<Box<dyn FrameSource>> {
        Ok(match (&a.video, &a.frames) {
            (Some(v), _) => Box::new(video::VideoReader::open(v, range)?),
            (None, Some(f)) => Box::new(video::ImageSequence::open(f, range)?),
            (None, None) => bail!("give --video or --frames"),
        })
    };
    let mut inputs = vec![input.as_path()];
    inputs.extend(a.background.as_deref());
    primtrack::fsio::check_not_input(&a.out, &inputs)?;
    let staging = primtrack::fsio::AtomicDir::create(&a.out, "silhouette", a.force)?;
    let mut src = open()?;
    let (w, h) = src.size();

    let config = ExtractorConfig {
        distance: if a.shadows {
            ColorDistance::SHADOW_DEFAULT
        } else {
            ColorDistance::Rgb
        },
        threshold: a.threshold.map_or(Threshold::Auto, Threshold::Fixed),
        min_auto_threshold: a.min_threshold,
        noise_factor: a.noise_factor,
        median: a.median,
        open: a.open,
        close: a.close,
        fill_holes: !a.no_fill_holes,
        largest_component: !a.all_components,
        adapt_rate: a.adapt,
    };

    let given_bg = match &a.background {
        Some(p) => {
            let bg = video::load_background(
                p,
                stat(a.background_stat.as_deref(), BackgroundStat::Mean),
            )?;
            if (bg.width, bg.height) != (w, h) {
                bail!(
                    "{}: background is {}x{} but the frames of {} are {w}x{h}",
                    p.display(),
                    bg.width,
                    bg.height,
                    input.display()
                );
            }
            Some(bg)
        }
        None => None,
    };

    // Pass 1: estimate the background and/or sample calibration frames.
    let mut all_black = None;
    let mut calib: EvenSampler<RgbFrame> = EvenSampler::new(a.calibration_frames.max(1));
    let bg_frame = if given_bg.is_none() || a.threshold.is_none() {
        let mut builder =
            BackgroundBuilder::new(stat(a.background_stat.as_deref(), BackgroundStat::Median));
        let mut border: EvenSampler<RgbFrame> = EvenSampler::new(64);
        let mut f = RgbFrame::new(1, 1);
        let mut black = true;
        while src.next_frame(&mut f)?.is_some() {
            black &= is_black(&f);
            if given_bg.is_none() {
                if a.estimate == "border" {
                    border.push_with(|| f.clone());
                } else {
                    builder.add(&f)?;
                }
            }
            calib.push_with(|| f.clone());
        }
        if calib.seen() == 0 {
            bail!("{}: no frames in the selected range", input.display());
        }
        all_black = Some(black);
        src = open()?;
        match given_bg {
            Some(bg) => bg,
            None if a.estimate == "border" => {
                let frames: Vec<RgbFrame> = border.items().iter().map(|(_, f)| f.clone()).collect();
                background::from_border_columns(&frames, a.border_cols)?
            }
            None => builder.finish()?,
        }
    } else {
        given_bg.context("background")?
    };
    if all_black == Some(true) {
        eprintln!(
            "warning: {}: every frame is black; the masks will be empty",
            input.display()
        );
    }

    let mut ex = Extractor::new(bg_frame, config)?;
    let threshold = ex.calibrate(calib.items().iter().map(|(_, f)| f))?;

    if a.overlay {
        std::fs::create_dir_all(staging.path().join("overlays"))?;
    }
    let bar = match src.len_hint() {
        Some(n) => indicatif::ProgressBar::new(n as u64),
        None => indicatif::ProgressBar::new_spinner(),
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} frames {per_sec} eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let (mut frame, mut mask, mut resized) =
        (RgbFrame::new(1, 1), Mask::new(w, h), Mask::new(1, 1));
    let mut shares = Vec::new();
    let mut source_frames = Vec::new();
    let mut black_frames = 0usize;
    while let Some(i) = src.next_frame(&mut frame)? {
        black_frames += usize::from(is_black(&frame));
        ex.process(&frame, &mut mask)
            .with_context(|| format!("{}: frame {i}", input.display()))?;
        let k = shares.len();
        shares.push(mask.count() as f64 / (w * h) as f64);
        source_frames.push(i);
        let name = format!("{k:06}.png");
        match out_size {
            Some((ow, oh)) => {
                resize_nearest(&mask, ow, oh, &mut resized)?;
                resized.write_png(&staging.path().join(&name))?;
            }
            None => mask.write_png(&staging.path().join(&name))?,
        }
        if a.overlay {
            draw_outline(&frame, &mask, [255, 0, 0])?
                .write_png(&staging.path().join("overlays").join(&name))?;
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    if shares.is_empty() {
        bail!("{}: no frames in the selected range", input.display());
    }
    if all_black.is_none() && black_frames == shares.len() {
        eprintln!(
            "warning: {}: every frame is black; the masks are empty",
            input.display()
        );
    }
    let (ow, oh) = out_size.unwrap_or((w, h));
    let mean = shares.iter().sum::<f64>() / shares.len() as f64;
    let summary = serde_json::json!({
        "input": input.display().to_string(),
        "frames": shares.len(),
        "input_size": [w, h],
        "size": [ow, oh],
        "threshold": threshold,
        "threshold_auto": a.threshold.is_none(),
        "background": match &a.background {
            Some(p) => p.display().to_string(),
            None => format!("estimated ({})", a.estimate),
        },
        "foreground_share_mean": mean,
        "source_frames": source_frames,
        "foreground_share": shares,
    });
    primtrack::fsio::write_atomic(
        &staging.path().join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    let (min, max) = shares
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), &s| (lo.min(s), hi.max(s)));
    staging.commit()?;
    println!(
        "{} frames {w}x{h} -> {} ({ow}x{oh}); threshold {threshold:.1} ({}); foreground share mean {:.2}%, min {:.2}%, max {:.2}%",
        shares.len(),
        a.out.display(),
        if a.threshold.is_none() {
            "automatic"
        } else {
            "fixed"
        },
        100.0 * mean,
        100.0 * min,
        100.0 * max
    );
    Ok(())
}
