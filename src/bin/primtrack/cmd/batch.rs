//! `primtrack batch --primitives DIR --out DIR (VIDEO... | --manifest FILE)`:
//! the library's batch plan, one video after another, each with every
//! thread; a video that fails is recorded and the rest go on.

use crate::args::BatchArgs;
use indicatif::{ProgressBar, ProgressStyle};
use primtrack::output::batch::{self, BatchItem, BatchSettings};
use primtrack::output::track_folder::{Observer, Provenance};
use primtrack::tracker::{TrackFrame, Tracker};
use std::collections::HashMap;

pub fn run(a: BatchArgs) -> anyhow::Result<()> {
    super::with_threads(a.threads, || run_batch(&a))
}

/// Counts the frames of the video under way in the batch's bar.
struct Frames<'a>(&'a ProgressBar, &'a str, usize);

impl Observer for Frames<'_> {
    fn frame(&mut self, _: &Tracker, _: &TrackFrame) -> primtrack::Result<()> {
        self.2 += 1;
        self.0.set_message(format!("{}: frame {}", self.1, self.2));
        Ok(())
    }
}

fn run_batch(a: &BatchArgs) -> anyhow::Result<()> {
    let items = match &a.manifest {
        Some(m) => batch::read_manifest(m)?,
        None => a.videos.iter().map(BatchItem::new).collect(),
    };
    let settings = BatchSettings {
        primitives: a.primitives.clone(),
        camera: a.camera.clone(),
        view: a.view.view(),
        estimate: a.camera_search.search(),
        config: a.tracker.config()?,
        extract: a.extract.options()?,
        body: a.body.clone(),
        fps: a.fps,
    };
    // A bad default camera fails every video: said once, before any work.
    a.view.view().validate()?;
    if settings.estimate.is_some() && a.view.view() != Default::default() {
        anyhow::bail!(
            "--estimate-camera estimates the elevation: give no --elevation or --pitch with it"
        );
    }
    primtrack::output::track_folder::CameraChoice::parse(&a.camera)
        .map_err(|e| anyhow::anyhow!("--{e}"))?;
    primtrack::PrimitiveSet::load(&a.primitives)?;
    let plan = batch::plan(&a.out, items)?;
    let todo = plan.entries.iter().filter(|e| !e.done).count();
    if todo < plan.entries.len() {
        eprintln!(
            "{} of {} videos already done in {}: skipped",
            plan.entries.len() - todo,
            plan.entries.len(),
            a.out.display()
        );
    }
    let bar = ProgressBar::new(plan.entries.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} videos, eta {eta} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.inc((plan.entries.len() - todo) as u64);
    let command: Vec<String> = std::env::args().collect();
    let options = serde_json::to_value(a)?;
    let mut failures = HashMap::new();
    let mut summary = batch::SummaryWriter::new(&plan, &failures)?;
    summary.write()?;
    for (index, entry) in plan.entries.iter().enumerate().filter(|(_, e)| !e.done) {
        let provenance = Provenance {
            command: &command,
            options: &options,
        };
        let mut frames = Frames(&bar, &entry.name, 0);
        if let Err(e) = batch::track_one(&plan, entry, &settings, provenance, &mut frames) {
            let message = primtrack::fsio::user_message(&e.to_string());
            bar.suspend(|| eprintln!("{}: {message}", entry.item.video.display()));
            failures.insert(entry.name.clone(), message);
        }
        summary.update(index, &failures)?;
        summary.write()?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    let summary = summary.write()?;
    eprintln!(
        "{} videos: {} done, {} failed; wrote {}",
        summary.videos.len(),
        summary.done,
        summary.failed,
        a.out.join(batch::SUMMARY_FILE).display()
    );
    if summary.failed > 0 {
        anyhow::bail!(
            "{} of {} videos failed (their errors are in {})",
            summary.failed,
            summary.videos.len(),
            a.out.join(batch::SUMMARY_FILE).display()
        );
    }
    Ok(())
}
