//! `primtrack track --primitives DIR (--silhouettes DIR | --video FILE) --camera ... --out OUT`:
//! the library's [`TrackJob`] with a progress bar and a closing summary.

use crate::args::TrackArgs;
use anyhow::bail;
use indicatif::{ProgressBar, ProgressStyle};
use primtrack::output::track_folder::{
    CameraChoice, Observer, Provenance, TrackInput, TrackJob, TrackSummary,
};
use primtrack::tracker::{TrackFrame, Tracker};

pub fn run(a: TrackArgs) -> anyhow::Result<()> {
    super::with_threads(a.threads, || track(&a))
}

/// The job the arguments ask for.
pub(crate) fn job(a: &TrackArgs) -> anyhow::Result<TrackJob> {
    let input = match (&a.silhouettes, &a.video) {
        (Some(dir), _) => {
            if a.extract.background.is_some() {
                bail!("--background goes with --video, not --silhouettes");
            }
            TrackInput::Silhouettes(dir.clone())
        }
        (None, Some(v)) => TrackInput::Video {
            path: v.clone(),
            extract: a.extract.options()?,
        },
        (None, None) => bail!("give --silhouettes DIR or --video FILE"),
    };
    Ok(TrackJob {
        primitives: a.primitives.clone(),
        set: None,
        input,
        camera: CameraChoice::parse(&a.camera)
            .and_then(|c| c.with_view(a.view.view()))
            .map_err(|e| anyhow::anyhow!("--{e}"))?,
        estimate: a.camera_search.search(),
        config: a.tracker.config()?,
        body: a.body.clone(),
        fps: a.fps,
        truth: a.truth.clone(),
        overlay: a.overlay,
    })
}

/// A progress bar over the frames.
pub(crate) struct Bar(pub ProgressBar);

impl Observer for Bar {
    fn start(&mut self, frames: Option<usize>) {
        self.0.set_length(frames.unwrap_or(0) as u64);
    }
    fn frame(&mut self, _: &Tracker, _: &TrackFrame) -> primtrack::Result<()> {
        self.0.inc(1);
        Ok(())
    }
}

fn track(a: &TrackArgs) -> anyhow::Result<()> {
    let job = job(a)?;
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames, {per_sec}, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let command: Vec<String> = std::env::args().collect();
    let options = serde_json::to_value(a)?;
    let provenance = Provenance {
        command: &command,
        options: &options,
    };
    let result = job.run(Some((&a.out, a.force)), provenance, &mut Bar(bar.clone()));
    bar.finish_and_clear();
    print_summary(&result?);
    eprintln!("wrote {}", a.out.display());
    Ok(())
}

fn print_summary(s: &TrackSummary) {
    eprintln!(
        "{} frames ({} with a person) in {:.2} s: {:.1} frames/s",
        s.frames,
        s.person_frames,
        s.seconds,
        s.frames as f64 / s.seconds.max(1e-9)
    );
    eprintln!("{:<24} {:>10} {:>10}", "activity", "answer", "method b");
    for (k, n) in s.activities.iter().enumerate() {
        eprintln!("{n:<24} {:>10} {:>10}", s.answers[k], s.progress_answers[k]);
    }
    if let Some((right, total)) = s.agreement().filter(|&(_, total)| total > 0) {
        eprintln!(
            "the answer (activity) agrees with the truth on {right} of {total} frames ({:.1}%)",
            100.0 * right as f64 / total as f64
        );
    }
}
