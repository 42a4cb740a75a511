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
use primtrack::extract::{Clip, SilhouetteSource};
use primtrack::imgproc::Mask;
use primtrack::output::{TrackWriter, jsonl};
use primtrack::primitives::PrimitiveSet;
use primtrack::tracker::{TrackFrame, Tracker};
use primtrack::video;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub fn run(a: TrackArgs) -> anyhow::Result<()> {
    super::with_threads(a.threads, || track(&a))
}

/// Where silhouettes come from.
enum Input {
    Files(Vec<PathBuf>),
    Video(Box<SilhouetteSource>),
}

impl Input {
    fn len_hint(&self) -> Option<usize> {
        match self {
            Input::Files(f) => Some(f.len()),
            Input::Video(v) => v.len_hint(),
        }
    }

    /// The next silhouette and its frame's index in the source, `None` at
    /// the end.
    fn next(&mut self, index: usize, mask: &mut Mask) -> anyhow::Result<Option<usize>> {
        match self {
            Input::Files(files) => {
                let Some(p) = files.get(index) else {
                    return Ok(None);
                };
                *mask = Mask::read(p).with_context(|| format!("frame {index}"))?;
                Ok(Some(index))
            }
            Input::Video(v) => {
                let Some(i) = v.next_mask()? else {
                    return Ok(None);
                };
                mask.clone_from(v.mask());
                Ok(Some(i))
            }
        }
    }
}

fn open_input(a: &TrackArgs) -> anyhow::Result<Input> {
    if let Some(dir) = &a.silhouettes {
        if a.extract.background.is_some() {
            bail!("--background goes with --video, not --silhouettes");
        }
        let files = video::list_images(dir)?;
        if files.is_empty() {
            bail!("{}: no silhouette images", dir.display());
        }
        return Ok(Input::Files(files));
    }
    let Some(v) = &a.video else {
        bail!("give --silhouettes DIR or --video FILE");
    };
    let opts = super::extract_options(&a.extract)?;
    let clip = if v.is_dir() {
        Clip::Images(v.clone())
    } else {
        Clip::Video(v.clone())
    };
    Ok(Input::Video(Box::new(SilhouetteSource::open(
        &clip, &opts,
    )?)))
}

/// Frames per second of the input: as given, else the video's own (over
/// the step), else what `silhouette` recorded beside the masks, else 30.
fn input_fps(a: &TrackArgs, input: &Input) -> anyhow::Result<(f64, &'static str)> {
    if let Some(f) = a.fps {
        return Ok((f, "--fps"));
    }
    if let Input::Video(v) = input
        && let Some(f) = v.fps()
    {
        return Ok((f / a.extract.step as f64, "video"));
    }
    if let Some(dir) = &a.silhouettes {
        let summary = dir.join("summary.json");
        if let Ok(text) = std::fs::read_to_string(&summary) {
            let v: serde_json::Value = serde_json::from_str(&text)
                .with_context(|| format!("{}: not valid JSON", summary.display()))?;
            if let Some(f) = v.get("output_fps").and_then(|f| f.as_f64()) {
                if !(f.is_finite() && f > 0.0 && f <= 1000.0) {
                    bail!("{}: output_fps {f} is out of range", summary.display());
                }
                return Ok((f, "summary.json"));
            }
        }
    }
    Ok((DEFAULT_FPS, "default"))
}

/// The frame rate assumed when nothing records one.
const DEFAULT_FPS: f64 = 30.0;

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

/// Ground-truth activity per frame, as indices into `names`.
fn read_truth(path: &Path, names: &[String]) -> anyhow::Result<Vec<Option<usize>>> {
    let recs = jsonl::read_joints(path)?;
    Ok(recs
        .iter()
        .map(|r| {
            r.activity
                .as_ref()
                .and_then(|a| names.iter().position(|n| n == a))
        })
        .collect())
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
    let (fps, fps_source) = input_fps(a, &input)?;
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
        .map(|p| read_truth(p, &names))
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
    let run = RunRecord {
        a,
        camera: tracker.camera(),
        activities: &names,
        fps,
        fps_source,
        input: &input,
        source_frames: &source_frames,
    };
    primtrack::fsio::write_atomic(&dir.join("run.json"), run.to_json()?.as_bytes())?;
    staged.commit()?;
    let secs = start.elapsed().as_secs_f64();
    summary.print(&names, secs, truth.as_deref());
    eprintln!("wrote {}", a.out.display());
    Ok(())
}

/// What `run.json` records: how the output was made, and when each frame
/// was.
struct RunRecord<'a> {
    a: &'a TrackArgs,
    camera: &'a Camera,
    activities: &'a [String],
    fps: f64,
    fps_source: &'static str,
    input: &'a Input,
    source_frames: &'a [usize],
}

impl RunRecord<'_> {
    fn to_json(&self) -> anyhow::Result<String> {
        let a = self.a;
        let (kind, path) = match (&a.silhouettes, &a.video) {
            (Some(p), _) => ("silhouettes", p),
            (None, Some(p)) => ("video", p),
            (None, None) => bail!("no input"),
        };
        // A tracked frame's time is its index in the source over the
        // source's rate (the tracked rate times the frame step).
        let step = match self.input {
            Input::Video(_) => a.extract.step,
            Input::Files(_) => 1,
        };
        let source_rate = self.fps * step as f64;
        let frames: Vec<serde_json::Value> = self
            .source_frames
            .iter()
            .enumerate()
            .map(|(k, &i)| {
                serde_json::json!({
                    "frame": k,
                    "source_frame": i,
                    "time_s": i as f64 / source_rate,
                })
            })
            .collect();
        let camera: serde_json::Value = serde_json::from_str(&self.camera.to_json())?;
        let v = serde_json::json!({
            "primtrack_version": env!("CARGO_PKG_VERSION"),
            "command": std::env::args().collect::<Vec<_>>(),
            "options": a,
            "primitives": {
                "path": a.primitives.display().to_string(),
                "activities": self.activities,
            },
            "input": {"kind": kind, "path": path.display().to_string()},
            "camera": camera,
            "fps": self.fps,
            "fps_source": self.fps_source,
            "units": {
                "joints": "the primitive set's skeleton units (centimetres for Bandai and CMU takes)",
                "motion.bvh": "BVH: positions in skeleton units, rotations in degrees",
                "time": "seconds",
            },
            "frames_schema_version": jsonl::FRAMES_SCHEMA_VERSION,
            "frames": frames,
        });
        Ok(serde_json::to_string_pretty(&v)? + "\n")
    }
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
