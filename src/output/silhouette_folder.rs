//! The folder `primtrack silhouette` writes: one mask PNG per kept frame
//! (`000000.png`, ...), optionally `overlays/` (each frame with the mask's
//! outline drawn in red), and `summary.json`.

use crate::error::{Error, Result};
use crate::extract::SilhouetteSource;
use crate::imgproc::morphology::draw_outline;
use std::path::Path;

/// What the caller knows of the run that `summary.json` records.
#[derive(Debug, Clone)]
pub struct SummaryInfo<'a> {
    /// The clip or image folder read.
    pub input: &'a Path,
    /// Whether the threshold was found automatically.
    pub threshold_auto: bool,
    /// The background used: its file, or how it was estimated.
    pub background: String,
    /// Frames stepped over per kept frame.
    pub step: usize,
}

/// What was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Written {
    /// Per kept frame, the share of the input frame that is foreground.
    pub foreground_share: Vec<f64>,
    /// Per kept frame, its index in the clip.
    pub source_frames: Vec<usize>,
    /// Kept frames that were all black.
    pub black_frames: usize,
}

/// Writes every mask `src` gives into `dir` (an existing, empty folder:
/// the staging folder of an [`crate::fsio::AtomicDir`]), the overlays if
/// `overlays`, and `summary.json`; calls `on_frame` after each frame (a
/// progress bar). A clip with no frame in the range is an error.
pub fn write(
    dir: &Path,
    src: &mut SilhouetteSource,
    overlays: bool,
    info: &SummaryInfo<'_>,
    mut on_frame: impl FnMut(),
) -> Result<Written> {
    if overlays {
        let o = dir.join("overlays");
        std::fs::create_dir_all(&o).map_err(|e| Error::io(&o, e))?;
    }
    let (w, h) = src.input_size();
    let threshold = src.threshold();
    let mut out = Written {
        foreground_share: Vec::new(),
        source_frames: Vec::new(),
        black_frames: 0,
    };
    while let Some(i) = src.next_mask()? {
        out.black_frames += usize::from(src.frame().data.iter().all(|&v| v == 0));
        let k = out.foreground_share.len();
        out.foreground_share
            .push(src.input_mask().count() as f64 / (w * h) as f64);
        out.source_frames.push(i);
        let name = format!("{k:06}.png");
        src.mask().write_png(&dir.join(&name))?;
        if overlays {
            draw_outline(src.frame(), src.input_mask(), [255, 0, 0])?
                .write_png(&dir.join("overlays").join(&name))?;
        }
        on_frame();
    }
    if out.foreground_share.is_empty() {
        return Err(Error::invalid(format!(
            "{}: no frames in the selected range",
            info.input.display()
        )));
    }
    let (ow, oh) = src.size();
    let fps = src.fps();
    let shares = &out.foreground_share;
    let mean = shares.iter().sum::<f64>() / shares.len() as f64;
    let summary = serde_json::json!({
        "input": info.input.display().to_string(),
        "frames": shares.len(),
        "input_size": [w, h],
        "size": [ow, oh],
        "threshold": threshold,
        "threshold_auto": info.threshold_auto,
        "background": info.background,
        // The clip's rate (null for images), and that of the masks written.
        "fps": fps,
        "step": info.step,
        "output_fps": fps.map(|f| f / info.step as f64),
        "foreground_share_mean": mean,
        "source_frames": out.source_frames,
        "foreground_share": shares,
    });
    let path = dir.join("summary.json");
    let text = serde_json::to_string_pretty(&summary)
        .map_err(|e| Error::invalid(format!("{}: {e}", path.display())))?;
    crate::fsio::write_atomic(&path, text.as_bytes())?;
    Ok(out)
}
