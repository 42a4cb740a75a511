//! One sequence tracked from its input to its output folder: what
//! `primtrack track`, `primtrack batch` and the Python package all run, so
//! that the three give the same files for the same input and seed.
//!
//! The folder is written under a temporary name and renamed into place
//! once the last frame is done ([`crate::fsio::AtomicDir`]): a failed or
//! interrupted run leaves no folder, and an earlier one untouched.

use super::{RunRecord, TrackWriter, jsonl};
use crate::activity::phase::Posterior;
use crate::body::{BodyConfig, BodyModel};
use crate::camera::{Camera, Preset, View};
use crate::error::{Error, Result};
use crate::extract::{ExtractOptions, MaskSource};
use crate::imgproc::Mask;
use crate::primitives::PrimitiveSet;
use crate::tracker::{CameraSearch, TrackFrame, Tracker, TrackerConfig};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The camera a run used, in the schema `synth` writes, in its folder.
pub const CAMERA_FILE: &str = "camera.json";

/// Where a sequence's silhouettes come from.
#[derive(Debug, Clone)]
pub enum TrackInput {
    /// A folder of mask images (white person on black), in name order.
    Silhouettes(PathBuf),
    /// A video (or a folder of frames), silhouettes extracted on the fly.
    Video {
        /// The clip.
        path: PathBuf,
        /// How its silhouettes are extracted (background included).
        extract: ExtractOptions,
    },
}

impl TrackInput {
    /// The input's path.
    pub fn path(&self) -> &Path {
        match self {
            TrackInput::Silhouettes(p) | TrackInput::Video { path: p, .. } => p,
        }
    }

    /// `silhouettes` or `video`, as `run.json` records it.
    pub fn kind(&self) -> &'static str {
        match self {
            TrackInput::Silhouettes(_) => "silhouettes",
            TrackInput::Video { .. } => "video",
        }
    }

    /// Every file the input reads (the clip, and its background if given).
    pub fn files(&self) -> Vec<&Path> {
        let mut out = vec![self.path()];
        if let TrackInput::Video { extract, .. } = self {
            out.extend(extract.background.as_deref());
        }
        out
    }

    fn open(&self) -> Result<MaskSource> {
        match self {
            TrackInput::Silhouettes(dir) => MaskSource::files(dir),
            TrackInput::Video { path, extract } => MaskSource::extract(path, extract),
        }
    }
}

/// The camera of a run: a preset placed for the figure, a camera file, or
/// a camera in hand.
#[derive(Debug, Clone)]
pub enum CameraChoice {
    /// A preset, placed for the primitives' mean pose standing at the
    /// origin, raised and tilted by the view, at the size of the first
    /// silhouette.
    Preset(Preset, View),
    /// A camera JSON file (as `synth` writes it).
    File(PathBuf),
    /// A camera already made.
    Camera(Camera),
}

impl CameraChoice {
    /// A preset name, or the path of an existing camera file.
    pub fn parse(s: &str) -> Result<CameraChoice> {
        if let Ok(p) = Preset::from_name(s) {
            return Ok(CameraChoice::Preset(p, View::default()));
        }
        let path = Path::new(s);
        if path.is_file() {
            return Ok(CameraChoice::File(path.to_path_buf()));
        }
        Err(Error::invalid(format!(
            "camera {s:?}: not a preset ({}) nor a camera JSON file",
            Preset::NAMES.join(", ")
        )))
    }

    /// The same choice with a preset raised and tilted to `view`; a view
    /// for a camera file is refused (that camera is already placed).
    pub fn with_view(self, view: View) -> Result<CameraChoice> {
        view.validate()?;
        match self {
            CameraChoice::Preset(p, _) => Ok(CameraChoice::Preset(p, view)),
            other if view == View::default() => Ok(other),
            _ => Err(Error::invalid(
                "elevation and pitch go with a camera preset, not a camera file",
            )),
        }
    }

    /// The camera for a tracker of `set` and `body` over images of `size`;
    /// a camera whose image is another size is refused.
    pub fn resolve(
        &self,
        set: &PrimitiveSet,
        body: &BodyModel,
        size: (usize, usize),
    ) -> Result<Camera> {
        let (camera, name) = match self {
            CameraChoice::Preset(p, view) => {
                return crate::tracker::preset_camera(set, body, *p, *view, size);
            }
            CameraChoice::File(path) => (Camera::read(path)?, path.display().to_string()),
            CameraChoice::Camera(c) => (*c, "the camera".to_string()),
        };
        if (camera.width(), camera.height()) != size {
            return Err(Error::invalid(format!(
                "{name}: camera image is {}x{} but the silhouettes are {}x{}",
                camera.width(),
                camera.height(),
                size.0,
                size.1
            )));
        }
        Ok(camera)
    }
}

/// Everything one tracking run needs.
#[derive(Debug, Clone)]
pub struct TrackJob {
    /// The primitive set's folder (recorded in `run.json`; read unless
    /// `set` is given).
    pub primitives: PathBuf,
    /// The primitive set, when it is already in hand.
    pub set: Option<PrimitiveSet>,
    /// The silhouettes.
    pub input: TrackInput,
    /// The camera.
    pub camera: CameraChoice,
    /// Estimate the preset camera's elevation from the first frames
    /// ([`crate::tracker::estimate_camera`]) instead of taking the view's;
    /// `camera` must then be a preset.
    pub estimate: Option<CameraSearch>,
    /// The tracker's settings (the motion model's frame rate is set from
    /// the input's).
    pub config: TrackerConfig,
    /// A body radii file; the default body without.
    pub body: Option<PathBuf>,
    /// The input's frame rate; without, the source's own (see
    /// [`MaskSource::fps`]).
    pub fps: Option<f64>,
    /// Ground truth (`truth.jsonl`), drawn in the activity plot.
    pub truth: Option<PathBuf>,
    /// Also write one overlay image per frame.
    pub overlay: bool,
}

/// How a run was asked for, recorded in its `run.json`.
#[derive(Debug, Clone, Copy)]
pub struct Provenance<'a> {
    /// The command line (or the call), program first.
    pub command: &'a [String],
    /// The options as given.
    pub options: &'a serde_json::Value,
}

/// Told about each frame as it is tracked.
pub trait Observer {
    /// The run has started; the input holds about `frames` frames.
    fn start(&mut self, frames: Option<usize>) {
        let _ = frames;
    }
    /// A frame has been tracked.
    fn frame(&mut self, tracker: &Tracker, t: &TrackFrame) -> Result<()> {
        let _ = (tracker, t);
        Ok(())
    }
}

impl Observer for () {}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackSummary {
    /// The primitives' activities, in the tracker's order.
    pub activities: Vec<String>,
    /// The skeleton's joints, in the order poses list them.
    pub joint_names: Vec<String>,
    /// Frames tracked.
    pub frames: usize,
    /// Frames with a person.
    pub person_frames: usize,
    /// Frames on which each activity was the answer.
    pub answers: Vec<usize>,
    /// Frames on which each activity was method (b)'s answer.
    pub progress_answers: Vec<usize>,
    /// The answer on each frame.
    pub answer: Vec<Option<usize>>,
    /// The offline answer on each frame, once the sequence has ended.
    pub offline: Vec<Posterior>,
    /// The truth's activity on each frame, when given.
    pub truth: Option<Vec<Option<usize>>>,
    /// Seconds the tracking took, reading included.
    pub seconds: f64,
    /// The input's frame rate, and where it came from.
    pub fps: (f64, &'static str),
}

impl TrackSummary {
    /// Frames where the answer agrees with the truth, and frames with a
    /// true activity; none without truth.
    pub fn agreement(&self) -> Option<(usize, usize)> {
        let truth = self.truth.as_ref()?;
        let (mut right, mut total) = (0, 0);
        for (a, t) in self.answer.iter().zip(truth) {
            if let Some(t) = t {
                total += 1;
                right += (*a == Some(*t)) as usize;
            }
        }
        Some((right, total))
    }
}

impl TrackJob {
    /// Reads frames after the first into `ahead` until `search.frames` of
    /// them show a person, or three times as many are read (the memory
    /// it takes stays bounded), or the input ends.
    fn read_ahead(
        &self,
        input: &mut MaskSource,
        search: &CameraSearch,
        ahead: &mut std::collections::VecDeque<Mask>,
        source_frames: &mut Vec<usize>,
    ) -> Result<()> {
        let person = |m: &Mask| self.config.person(m).is_some();
        let mut seen = ahead.iter().filter(|m| person(m)).count();
        let mut mask = Mask::new(1, 1);
        while seen < search.frames && ahead.len() < 3 * search.frames {
            match input.next(ahead.len(), &mut mask)? {
                Some(i) => source_frames.push(i),
                None => break,
            }
            seen += person(&mask) as usize;
            ahead.push_back(mask.clone());
        }
        Ok(())
    }

    /// Refuses `out` when it is one of the inputs, or (without `replace`)
    /// not new: checked before any work.
    pub fn check_output(&self, out: &Path, replace: bool) -> Result<()> {
        let mut inputs: Vec<&Path> = vec![&self.primitives];
        inputs.extend(self.input.files());
        inputs.extend(self.truth.as_deref());
        inputs.extend(self.body.as_deref());
        if let CameraChoice::File(p) = &self.camera {
            inputs.push(p);
        }
        crate::fsio::check_not_input(out, &inputs)?;
        crate::fsio::check_replaceable(out, replace)
    }

    /// Tracks the input. With `out`, writes the folder `track` writes
    /// there (replacing an earlier output if the flag says so); `observer`
    /// sees every frame.
    pub fn run(
        &self,
        out: Option<(&Path, bool)>,
        provenance: Provenance<'_>,
        observer: &mut dyn Observer,
    ) -> Result<TrackSummary> {
        if let Some((dir, replace)) = out {
            self.check_output(dir, replace)?;
        }
        let set = match &self.set {
            Some(s) => s.clone(),
            None => PrimitiveSet::load(&self.primitives)?,
        };
        let skeleton = set
            .skeleton()
            .ok_or_else(|| Error::invalid("the primitive set is empty"))?
            .clone();
        let body_cfg = match &self.body {
            Some(p) => BodyConfig::read(p)?,
            None => BodyConfig::default(),
        };
        let body = BodyModel::with_config(&skeleton, &body_cfg).map_err(|e| {
            let name = self
                .body
                .as_ref()
                .map_or("the default body".to_string(), |p| p.display().to_string());
            Error::invalid(format!("{name}: {e}"))
        })?;
        let start = Instant::now();
        let mut input = self.input.open()?;
        let fps = match self.fps {
            Some(f) => (f, "--fps"),
            None => input.fps()?,
        };
        let mut mask = Mask::new(1, 1);
        let Some(first) = input.next(0, &mut mask)? else {
            return Err(Error::invalid(format!(
                "{}: no frames to track",
                self.input.path().display()
            )));
        };
        let mut source_frames = vec![first];
        let size = (mask.width, mask.height);
        let mut cfg = self.config.clone();
        cfg.activity.motion.fps = fps.0;
        cfg.activity.validate()?;
        // Frames read ahead for the camera search, tracked before the rest.
        let mut ahead: std::collections::VecDeque<Mask> = Default::default();
        let (camera, estimate) = match &self.estimate {
            None => (self.camera.resolve(&set, &body, size)?, None),
            Some(search) => {
                let CameraChoice::Preset(preset, view) = self.camera else {
                    return Err(Error::invalid(
                        "the camera is estimated for a preset, not a camera file",
                    ));
                };
                if view != View::default() {
                    return Err(Error::invalid(
                        "the camera's elevation is estimated: give no elevation, pitch or azimuth with it",
                    ));
                }
                ahead.push_back(mask.clone());
                self.read_ahead(&mut input, search, &mut ahead, &mut source_frames)?;
                let masks: &[Mask] = ahead.make_contiguous();
                let camera_at = |e: f64| {
                    crate::tracker::preset_camera(&set, &body, preset, View::raised(e), size)
                };
                let est = crate::tracker::estimate_camera(
                    &set, &body, &cfg, &camera_at, masks, search,
                )
                .map_err(|e| Error::invalid(format!("{}: {e}", self.input.path().display())))?;
                (est.camera, Some(est))
            }
        };
        let mut tracker = Tracker::new(set, body, camera, cfg)?;
        let activities = tracker.activities().to_vec();
        let truth = self
            .truth
            .as_ref()
            .map(|p| jsonl::read_activities(p, &activities))
            .transpose()?;
        let staged = out
            .map(|(dir, replace)| crate::fsio::AtomicDir::create(dir, "track", replace))
            .transpose()?;
        let mut writer = staged
            .as_ref()
            .map(|s| TrackWriter::create(s.path(), &tracker, fps.0, self.overlay))
            .transpose()?;
        let n = activities.len();
        let mut summary = TrackSummary {
            joint_names: tracker
                .skeleton()
                .joints
                .iter()
                .map(|j| j.name.clone())
                .collect(),
            activities,
            frames: 0,
            person_frames: 0,
            answers: vec![0; n],
            progress_answers: vec![0; n],
            answer: Vec::new(),
            offline: Vec::new(),
            truth: None,
            seconds: 0.0,
            fps,
        };
        observer.start(input.len_hint());
        let mut index = 0;
        loop {
            if let Some(m) = ahead.pop_front() {
                mask = m;
            } else if index > 0 {
                match input.next(index, &mut mask)? {
                    Some(i) => source_frames.push(i),
                    None => break,
                }
            }
            let t = tracker.process(Some(&mask)).map_err(|e| Error::Frame {
                index,
                source: Box::new(e),
            })?;
            if let Some(w) = writer.as_mut() {
                w.write(&tracker, &t, &mask)?;
            }
            summary.frames += 1;
            summary.person_frames += t.estimate.is_some() as usize;
            if let Some(k) = t.activity.activity {
                summary.answers[k] += 1;
            }
            if let Some(k) = t.activity.progress_activity {
                summary.progress_answers[k] += 1;
            }
            summary.answer.push(t.activity.activity);
            observer.frame(&tracker, &t)?;
            index += 1;
        }
        summary.offline = tracker.offline();
        summary.seconds = start.elapsed().as_secs_f64();
        if let (Some(w), Some(staged)) = (writer, staged) {
            w.finish(&summary.offline, truth.as_deref())?;
            RunRecord {
                command: provenance.command,
                options: provenance.options,
                primitives: &self.primitives,
                activities: &summary.activities,
                input_kind: self.input.kind(),
                input: self.input.path(),
                camera: tracker.camera(),
                camera_estimate: estimate.as_ref(),
                fps: fps.0,
                fps_source: fps.1,
                step: input.step(),
                source_frames: &source_frames,
                tracking_s: Some(summary.seconds),
            }
            .write(staged.path())?;
            tracker.camera().write(&staged.path().join(CAMERA_FILE))?;
            staged.commit()?;
        }
        summary.truth = truth;
        Ok(summary)
    }
}
