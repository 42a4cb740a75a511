//! `primtrack track --primitives DIR (--silhouettes DIR | --video FILE) --camera ... --out OUT`.
//!
//! Frames go through the library's [`TrackWriter`] into a temporary folder
//! beside OUT ([`primtrack::fsio::AtomicDir`]), renamed into place once the
//! last frame is done: a failed or interrupted run leaves no OUT, and an
//! earlier OUT untouched.

use crate::args::TrackArgs;
use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use primtrack::body::{BodyConfig, BodyModel};
use primtrack::camera::Camera;
use primtrack::extract::MaskSource;
use primtrack::imgproc::Mask;
use primtrack::output::{RunRecord, TrackWriter, jsonl};
use primtrack::primitives::PrimitiveSet;
use primtrack::tracker::{TrackFrame, Tracker};
use std::path::Path;
use std::time::Instant;

pub fn run(a: TrackArgs) -> anyhow::Result<()> {
    super::with_threads(a.threads, || track(&a))
}

fn open_input(a: &TrackArgs) -> anyhow::Result<MaskSource> {
    if let Some(dir) = &a.silhouettes {
        if a.extract.background.is_some() {
            bail!("--background goes with --video, not --silhouettes");
        }
        return Ok(MaskSource::files(dir)?);
    }
    let Some(v) = &a.video else {
        bail!("give --silhouettes DIR or --video FILE");
    };
    let opts = super::extract_options(&a.extract)?;
    Ok(MaskSource::extract(v, &opts)?)
}

/// The camera: a file, or a preset placed for the primitives' mean pose
/// standing at the origin, at the size of the first silhouette.
fn camera(
    a: &TrackArgs,
    set: &PrimitiveSet,
    body: &BodyModel,
    size: (usize, usize),
) -> anyhow::Result<Camera> {
    let preset = match super::camera_arg(&a.camera)? {
        super::CameraArg::Preset(p) => p,
        super::CameraArg::File(path) => {
            let c = Camera::read(&path)?;
            if (c.width(), c.height()) != size {
                bail!(
                    "{}: camera image is {}x{} but the silhouettes are {}x{}",
                    a.camera,
                    c.width(),
                    c.height(),
                    size.0,
                    size.1
                );
            }
            return Ok(c);
        }
    };
    Ok(primtrack::tracker::preset_camera(set, body, preset, size)?)
}

fn track(a: &TrackArgs) -> anyhow::Result<()> {
    let mut inputs: Vec<&Path> = vec![a.primitives.as_path()];
    inputs.extend(a.silhouettes.as_deref());
    inputs.extend(a.video.as_deref());
    inputs.extend(a.extract.background.as_deref());
    inputs.extend(a.truth.as_deref());
    inputs.extend(a.body.as_deref());
    if let super::CameraArg::File(_) = super::camera_arg(&a.camera)? {
        inputs.push(Path::new(&a.camera));
    }
    primtrack::fsio::check_not_input(&a.out, &inputs)?;
    primtrack::fsio::check_replaceable(&a.out, a.force)?;
    let set = PrimitiveSet::load(&a.primitives)?;
    let skeleton = set
        .skeleton()
        .context("the primitive set is empty")?
        .clone();
    let body_cfg = match &a.body {
        Some(p) => BodyConfig::read(p)?,
        None => BodyConfig::default(),
    };
    let body = BodyModel::with_config(&skeleton, &body_cfg).with_context(|| {
        a.body
            .as_ref()
            .map_or("the default body".to_string(), |p| p.display().to_string())
    })?;
    let mut input = open_input(a)?;
    let (fps, fps_source) = match a.fps {
        Some(f) => (f, "--fps"),
        None => input.fps()?,
    };
    let mut mask = Mask::new(1, 1);
    let Some(first) = input.next(0, &mut mask)? else {
        bail!("no frames to track");
    };
    let mut source_frames = vec![first];
    let camera = camera(a, &set, &body, (mask.width, mask.height))?;
    let mut cfg = super::tracker_config(&a.tracker)?;
    cfg.activity.motion.fps = fps;
    cfg.activity.validate()?;
    let mut tracker = Tracker::new(set, body, camera, cfg)?;
    let names = tracker.activities().to_vec();
    let truth = a
        .truth
        .as_ref()
        .map(|p| jsonl::read_activities(p, &names))
        .transpose()?;

    let staged = primtrack::fsio::AtomicDir::create(&a.out, "track", a.force)?;
    let dir = staged.path();
    let mut out = TrackWriter::create(dir, &tracker, fps, a.overlay)?;
    let bar = ProgressBar::new(input.len_hint().unwrap_or(0) as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames, {per_sec}, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let start = Instant::now();
    let mut summary = Summary::new(names.len());
    let result = (|| -> anyhow::Result<()> {
        let mut index = 0;
        loop {
            if index > 0 {
                match input.next(index, &mut mask)? {
                    Some(i) => source_frames.push(i),
                    None => break,
                }
            }
            let t = tracker
                .process(Some(&mask))
                .with_context(|| format!("frame {index}"))?;
            out.write(&tracker, &t, &mask)?;
            summary.add(&t);
            bar.inc(1);
            index += 1;
        }
        Ok(())
    })();
    bar.finish_and_clear();
    result?;
    out.finish(&tracker.offline(), truth.as_deref())?;
    let (input_kind, input_path) = match (&a.silhouettes, &a.video) {
        (Some(p), _) => ("silhouettes", p),
        (None, Some(p)) => ("video", p),
        (None, None) => bail!("no input"),
    };
    RunRecord {
        command: &std::env::args().collect::<Vec<_>>(),
        options: &serde_json::to_value(a)?,
        primitives: &a.primitives,
        activities: &names,
        input_kind,
        input: input_path,
        camera: tracker.camera(),
        fps,
        fps_source,
        step: input.step(),
        source_frames: &source_frames,
    }
    .write(dir)?;
    staged.commit()?;
    let secs = start.elapsed().as_secs_f64();
    summary.print(&names, secs, truth.as_deref());
    eprintln!("wrote {}", a.out.display());
    Ok(())
}

/// Counts for the closing summary.
struct Summary {
    frames: usize,
    person: usize,
    votes: Vec<usize>,
    progress_votes: Vec<usize>,
    activity: Vec<Option<usize>>,
}

impl Summary {
    fn new(n: usize) -> Self {
        Summary {
            frames: 0,
            person: 0,
            votes: vec![0; n],
            progress_votes: vec![0; n],
            activity: Vec::new(),
        }
    }

    fn add(&mut self, t: &TrackFrame) {
        self.frames += 1;
        self.person += t.estimate.is_some() as usize;
        if let Some(k) = t.activity.activity {
            self.votes[k] += 1;
        }
        if let Some(k) = t.activity.progress_activity {
            self.progress_votes[k] += 1;
        }
        self.activity.push(t.activity.activity);
    }

    fn print(&self, names: &[String], secs: f64, truth: Option<&[Option<usize>]>) {
        eprintln!(
            "{} frames ({} with a person) in {secs:.2} s: {:.1} frames/s",
            self.frames,
            self.person,
            self.frames as f64 / secs.max(1e-9)
        );
        eprintln!("{:<24} {:>10} {:>10}", "activity", "answer", "method b");
        for (k, n) in names.iter().enumerate() {
            eprintln!(
                "{n:<24} {:>10} {:>10}",
                self.votes[k], self.progress_votes[k]
            );
        }
        if let Some(truth) = truth {
            let (mut right, mut total) = (0, 0);
            for (a, t) in self.activity.iter().zip(truth) {
                if let Some(t) = t {
                    total += 1;
                    right += (*a == Some(*t)) as usize;
                }
            }
            if total > 0 {
                eprintln!(
                    "the answer (activity) agrees with the truth on {right} of {total} frames ({:.1}%)",
                    100.0 * right as f64 / total as f64
                );
            }
        }
    }
}
