//! `primtrack silhouette (--video FILE | --frames DIR|GLOB) [--background ...] --out DIR`.
//!
//! Pass 1 (only when needed) reads the clip to estimate the background and to
//! sample frames for the automatic threshold; pass 2 extracts every kept
//! frame. Output goes to a hidden folder beside DIR, renamed into place at the
//! end, so a failed run leaves no half-written DIR.

use crate::args::SilhouetteArgs;
use anyhow::bail;
use primtrack::extract::{Clip, SilhouetteSource};
use primtrack::output::silhouette_folder;

pub fn run(a: SilhouetteArgs) -> anyhow::Result<()> {
    let clip = match (&a.video, &a.frames) {
        (Some(v), _) => Clip::Video(v.clone()),
        (None, Some(f)) => Clip::Images(f.clone()),
        (None, None) => bail!("give --video or --frames"),
    };
    let input = clip.path().to_path_buf();
    let opts = a.extract.options()?;
    let mut inputs = vec![input.as_path()];
    inputs.extend(a.extract.background.as_deref());
    primtrack::fsio::check_not_input(&a.out, &inputs)?;
    let staging = primtrack::fsio::AtomicDir::create(&a.out, "silhouette", a.force)?;
    let mut src = SilhouetteSource::open(&clip, &opts)?;
    let (w, h) = src.input_size();
    let threshold = src.threshold();
    let all_black = src.all_black();
    if all_black == Some(true) {
        eprintln!(
            "warning: {}: every frame is black; the masks will be empty",
            input.display()
        );
    }

    let bar = match src.len_hint() {
        Some(n) => indicatif::ProgressBar::new(n as u64),
        None => indicatif::ProgressBar::new_spinner(),
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} frames {per_sec} eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let info = silhouette_folder::SummaryInfo {
        input: &input,
        threshold_auto: a.extract.threshold.is_none(),
        background: match &a.extract.background {
            Some(p) => p.display().to_string(),
            None => format!("estimated ({})", a.extract.estimate),
        },
        step: a.extract.step,
    };
    let written =
        silhouette_folder::write(staging.path(), &mut src, a.overlay, &info, || bar.inc(1));
    bar.finish_and_clear();
    let written = written?;
    let shares = &written.foreground_share;
    if all_black.is_none() && written.black_frames == shares.len() {
        eprintln!(
            "warning: {}: every frame is black; the masks are empty",
            input.display()
        );
    }
    let (ow, oh) = src.size();
    let mean = shares.iter().sum::<f64>() / shares.len() as f64;
    let (min, max) = shares
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), &s| (lo.min(s), hi.max(s)));
    staging.commit()?;
    println!(
        "{} frames {w}x{h} -> {} ({ow}x{oh}); threshold {threshold:.1} ({}); foreground share mean {:.2}%, min {:.2}%, max {:.2}%",
        shares.len(),
        a.out.display(),
        if a.extract.threshold.is_none() {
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
