//! One evaluated sequence: its silhouettes and truth, the tracker run over
//! it, and the figures scored from the run.

use super::Given;
use super::condition::{Condition, Rendered, render};
use super::metrics::{Calibration, Confusion, JointSet, PlacementSet, majority};
use super::oracle::{OracleFrame, OracleTest};
use crate::body::BodyModel;
use crate::bvh::{Bvh, Skeleton};
use crate::camera::{Camera, View};
use crate::error::{Error, Result};
use crate::imgproc::Mask;
use crate::primitives::PrimitiveSet;
use crate::smoothing::smooth_joints;
use crate::tracker::{CameraSearch, Tracker, TrackerConfig, estimate_camera};
use glam::DVec3;
use serde::Serialize;
use std::path::Path;

/// A sequence to track, with its ground truth.
#[derive(Debug, Clone)]
pub struct Sequence {
    /// The file it came from.
    pub file: String,
    /// Its activity (the most frequent true label).
    pub activity: String,
    /// Its style (the file name's second `_` field, `normal` in Bandai's
    /// `wave-left-hand_normal_008.bvh`), empty when the name has none.
    pub style: String,
    /// Silhouettes, camera and truth. `frames` is empty for given
    /// silhouettes, and `joints[i]` is empty where the truth has none.
    pub rendered: Rendered,
    /// Frames of the first second, left out of the figures.
    pub warmup: usize,
    /// Whether it comes from `--also` (not from the condition tests).
    pub also: bool,
}

impl Sequence {
    /// `bvh` (read from `path`) rendered under `condition`.
    pub fn render(
        path: &Path,
        bvh: &Bvh,
        condition: &Condition,
        size: (usize, usize),
        max_frames: usize,
        seed: u64,
        stream: u64,
    ) -> Result<Sequence> {
        let takes = [(path.to_path_buf(), bvh.clone())];
        let rendered = render(&takes, 0, condition, size, max_frames, seed, stream)?;
        Ok(Sequence {
            file: path.display().to_string(),
            activity: crate::datasets::activity_of(path),
            style: crate::datasets::style_of(path),
            warmup: first_second(rendered.fps),
            rendered,
            also: false,
        })
    }

    /// Given silhouettes and their truth, on `skeleton` (joints matched by
    /// name).
    pub fn given(g: &Given, skeleton: &Skeleton) -> Result<Sequence> {
        let records = crate::output::jsonl::read_joints(&g.truth)?;
        if records.len() != g.masks.len() {
            return Err(Error::format(
                &g.truth,
                format!(
                    "{} lines of truth for {} silhouettes",
                    records.len(),
                    g.masks.len()
                ),
            ));
        }
        let (w, h) = (g.camera.width(), g.camera.height());
        let mut masks = Vec::with_capacity(g.masks.len());
        let mut joints = Vec::with_capacity(g.masks.len());
        let mut activities = Vec::with_capacity(g.masks.len());
        for (i, (p, r)) in g.masks.iter().zip(&records).enumerate() {
            let m = Mask::read(p)?;
            if (m.width, m.height) != (w, h) {
                return Err(Error::format(
                    p,
                    format!(
                        "silhouette is {}x{} but the camera's image is {w}x{h}",
                        m.width, m.height
                    ),
                ));
            }
            masks.push(m);
            activities.push(r.activity.clone().unwrap_or_default());
            if r.joints.is_empty() {
                joints.push(Vec::new());
                continue;
            }
            let mut js = vec![DVec3::ZERO; skeleton.joints.len()];
            for (k, j) in skeleton.joints.iter().enumerate() {
                js[k] = r
                    .joints
                    .iter()
                    .find(|(n, _)| *n == j.name)
                    .map(|(_, v)| *v)
                    .ok_or_else(|| {
                        Error::format(
                            &g.truth,
                            format!(
                                "line {}: no joint {} of the primitives' skeleton",
                                i + 1,
                                j.name
                            ),
                        )
                    })?;
            }
            joints.push(js);
        }
        let labels: Vec<String> = {
            let mut l = activities.clone();
            l.sort();
            l.dedup();
            l
        };
        let activity = majority(
            activities
                .iter()
                .map(|a| labels.iter().position(|l| l == a)),
        )
        .map(|k| labels[k].clone())
        .unwrap_or_default();
        Ok(Sequence {
            file: g.truth.display().to_string(),
            activity,
            style: String::new(),
            warmup: first_second(g.fps),
            rendered: Rendered {
                masks,
                frames: Vec::new(),
                joints,
                activities,
                camera: g.camera,
                tracker_camera: g.camera,
                estimate_from: None,
                fps: g.fps,
            },
            also: false,
        })
    }

    /// Frames in the sequence.
    pub fn len(&self) -> usize {
        self.rendered.masks.len()
    }

    /// Whether it has no frames.
    pub fn is_empty(&self) -> bool {
        self.rendered.masks.is_empty()
    }

    /// The first `n` frames.
    pub fn truncated(&self, n: usize) -> Sequence {
        let r = &self.rendered;
        let n = n.min(r.masks.len());
        Sequence {
            rendered: Rendered {
                masks: r.masks[..n].to_vec(),
                frames: r.frames[..n.min(r.frames.len())].to_vec(),
                joints: r.joints[..n].to_vec(),
                activities: r.activities[..n].to_vec(),
                camera: r.camera,
                tracker_camera: r.tracker_camera,
                estimate_from: r.estimate_from,
                fps: r.fps,
            },
            ..self.clone()
        }
    }
}

/// What the evaluation keeps of a tracked frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracked {
    /// Method (a)'s primitive.
    pub activity: Option<usize>,
    /// The tracker's answer (the motion model online); `None`: unknown or
    /// nobody.
    pub motion: Option<usize>,
    /// Its probabilities per primitive, then unknown's (empty with nobody).
    pub motion_probabilities: Vec<f64>,
    /// The motion model's offline answer.
    pub offline: Option<usize>,
    /// Its probabilities per primitive, then unknown's (empty with nobody).
    pub offline_probabilities: Vec<f64>,
    /// The motion model's features of the frame's pose (`None`: nobody).
    pub features: Option<Vec<f64>>,
    /// Method (b)'s primitive.
    pub progress_activity: Option<usize>,
    /// Whether a person was seen.
    pub person: bool,
    /// World joint positions (empty without a person).
    pub joints: Vec<DVec3>,
    /// The offline joints ([`crate::smoothing`]), once the sequence has
    /// ended (empty without a person).
    pub joints_offline: Vec<DVec3>,
    /// Best point of the filter of the watched primitive, if one is watched.
    pub watched_latent: Option<Vec<f64>>,
}

/// A tracker run over a sequence.
#[derive(Debug, Clone)]
pub struct TrackOutput {
    /// One per frame.
    pub frames: Vec<Tracked>,
    /// The motion model's laterality balance of each primitive, as the
    /// tracker's camera shows them ([`Tracker::balances`]).
    pub balances: Vec<Vec<f64>>,
    /// The estimated camera's pitch (degrees below the horizontal), when
    /// the condition has the tracker estimate it.
    pub camera_pitch_deg: Option<f64>,
}

/// Tracks `seq` with a tracker over `set`; with `watch`, records the best
/// point of that primitive's filter on every frame.
pub fn track(
    set: &PrimitiveSet,
    body: &BodyModel,
    seq: &Sequence,
    cfg: &TrackerConfig,
    watch: Option<usize>,
) -> Result<TrackOutput> {
    let mut cfg = cfg.clone();
    cfg.activity.motion.fps = seq.rendered.fps;
    let r = &seq.rendered;
    let (camera, camera_pitch_deg) = match r.estimate_from {
        None => (r.tracker_camera, None),
        Some((preset, subject)) => {
            let (w, h) = (r.tracker_camera.width(), r.tracker_camera.height());
            let camera_at = |e: f64| Camera::preset_view(preset, View::raised(e), &subject, w, h);
            let est = estimate_camera(
                set,
                body,
                &cfg,
                &camera_at,
                &r.masks,
                &CameraSearch::default(),
            )
            .map_err(|e| Error::invalid(format!("{}: {e}", seq.file)))?;
            let up = DVec3::from(est.camera.spec().up);
            (est.camera, Some(est.camera.pitch_deg(up)))
        }
    };
    let mut t = Tracker::new(set.clone(), body.clone(), camera, cfg)?;
    let mut frames = Vec::with_capacity(seq.len());
    for (i, m) in seq.rendered.masks.iter().enumerate() {
        let f = t
            .process(Some(m))
            .map_err(|e| Error::invalid(format!("{}: frame {i}: {e}", seq.file)))?;
        let watched_latent = watch.and_then(|k| {
            t.bank()
                .filters()
                .get(k)
                .and_then(|f| f.best_point())
                .map(|p| p.to_vec())
        });
        let mut motion_probabilities = Vec::new();
        if f.estimate.is_some() {
            motion_probabilities.extend_from_slice(&f.activity.probabilities);
            motion_probabilities.push(f.activity.unknown);
        }
        frames.push(Tracked {
            activity: f.activity.likelihood_activity,
            motion: f.activity.activity,
            motion_probabilities,
            offline: None,
            offline_probabilities: Vec::new(),
            features: t.last_features().map(|x| x.to_vec()),
            progress_activity: f.activity.progress_activity,
            person: f.estimate.is_some(),
            joints: f.estimate.map(|e| e.joints).unwrap_or_default(),
            joints_offline: Vec::new(),
            watched_latent,
        });
    }
    let joints: Vec<Vec<DVec3>> = frames.iter().map(|f| f.joints.clone()).collect();
    for (o, j) in frames
        .iter_mut()
        .zip(smooth_joints(&joints, seq.rendered.fps)?)
    {
        o.joints_offline = j;
    }
    for (o, p) in frames.iter_mut().zip(t.offline()) {
        o.offline = p.decision();
        if !p.primitives.is_empty() {
            o.offline_probabilities = p.primitives.clone();
            o.offline_probabilities.push(p.unknown);
        }
    }
    Ok(TrackOutput {
        frames,
        balances: t.balances(),
        camera_pitch_deg,
    })
}

impl TrackOutput {
    /// How far the estimated camera's pitch is from the one `seq` was
    /// rendered with (degrees), when the camera was estimated.
    pub fn pitch_error_deg(&self, seq: &Sequence) -> Option<f64> {
        let c = &seq.rendered.camera;
        let truth = c.pitch_deg(DVec3::from(c.spec().up));
        self.camera_pitch_deg.map(|p| (p - truth).abs())
    }
}

/// The figures of one tracked sequence, over its frames after the first
/// second.
#[derive(Debug, Clone, Serialize)]
pub struct TestResult {
    /// Condition name.
    pub condition: String,
    /// The take (or truth file).
    pub file: String,
    /// True activity.
    pub activity: String,
    /// Style from the file name.
    pub style: String,
    /// Whether it came from `--also`.
    pub also: bool,
    /// Frames scored (after the first second).
    pub frames: usize,
    /// Frames left out at the start.
    pub warmup: usize,
    /// Method (a) per-frame accuracy.
    pub accuracy_a: f64,
    /// Method (b) per-frame accuracy.
    pub accuracy_b: f64,
    /// The answer's (motion model, online) per-frame accuracy; on a take of
    /// an activity without a primitive, its share of frames answered
    /// unknown.
    pub accuracy: f64,
    /// The same for the offline answer.
    pub accuracy_offline: f64,
    /// Share of frames the online answer calls unknown.
    pub unknown_share: f64,
    /// Share of frames the offline answer calls unknown.
    pub unknown_share_offline: f64,
    /// The online answer's most frequent value.
    pub majority: Option<String>,
    /// The offline answer's most frequent value.
    pub majority_offline: Option<String>,
    /// Method (a)'s most frequent answer.
    pub majority_a: Option<String>,
    /// Method (b)'s most frequent answer (frames with none left out).
    pub majority_b: Option<String>,
    /// Frames with joint truth and a tracked person.
    pub joint_frames: usize,
    /// Mean root-relative joint error (world units, cm for Bandai).
    pub joint_cm: f64,
    /// Mean joint error after rigid alignment.
    pub procrustes_cm: f64,
    /// The same for the offline joints.
    pub procrustes_cm_offline: f64,
    /// Mean image distance between the true and the tracked hips, over the
    /// true figure's height in the image.
    pub hips_image_offset: f64,
    /// Share of the frames with joint truth whose hips are tracked within
    /// 5% of the figure's height of the truth in the image.
    pub hips_within_5: f64,
    /// Mean difference between the true and the tracked facing about the
    /// vertical (degrees), from the line across the hips.
    pub heading_error_deg: f64,
    /// Frames on which the tracker saw nobody.
    pub lost_frames: usize,
    /// How far the estimated camera's pitch is from the rendering camera's
    /// (degrees), when the condition has the tracker estimate it.
    pub pitch_error_deg: Option<f64>,
    /// Per-frame tallies of method (a).
    #[serde(skip)]
    pub confusion_a: Confusion,
    /// Per-frame tallies of method (b).
    #[serde(skip)]
    pub confusion_b: Confusion,
    /// Per-frame tallies of the online answer.
    #[serde(skip)]
    pub confusion: Confusion,
    /// Per-frame tallies of the offline answer.
    #[serde(skip)]
    pub confusion_offline: Confusion,
    /// How well the online probabilities are calibrated.
    #[serde(skip)]
    pub calibration: Calibration,
    /// The same for the offline probabilities.
    #[serde(skip)]
    pub calibration_offline: Calibration,
}

impl TestResult {
    /// Scores `out` (tracked from `seq` under `condition`) against the truth.
    pub fn score(
        condition: &Condition,
        seq: &Sequence,
        out: &[Tracked],
        names: &[String],
        joints: &JointSet,
        placement: &PlacementSet,
    ) -> TestResult {
        let r = &seq.rendered;
        let (mut offsets, mut turns) = (Vec::new(), Vec::new());
        let mut ca = Confusion::new(names);
        let mut cb = Confusion::new(names);
        let mut cm = Confusion::new(names);
        let mut co = Confusion::new(names);
        let mut cal = Calibration::default();
        let mut cal_off = Calibration::default();
        let (mut unknown, mut unknown_off) = (0usize, 0usize);
        let (mut right_a, mut right_b, mut frames, mut lost) = (0, 0, 0, 0);
        let (mut jsum, mut psum, mut psum_off, mut jn) = (0.0, 0.0, 0.0, 0usize);
        let is = |k: Option<usize>, truth: &str| k.is_some_and(|k| names[k] == truth);
        for (i, o) in out.iter().enumerate().skip(seq.warmup) {
            let truth = &r.activities[i];
            frames += 1;
            right_a += is(o.activity, truth) as usize;
            right_b += is(o.progress_activity, truth) as usize;
            ca.add(truth, o.activity);
            cb.add(truth, o.progress_activity);
            cm.add(truth, o.motion);
            co.add(truth, o.offline);
            let truth_k = names.iter().position(|n| n == truth);
            cal.add(&o.motion_probabilities, truth_k);
            cal_off.add(&o.offline_probabilities, truth_k);
            unknown += (o.person && o.motion.is_none()) as usize;
            unknown_off += (o.person && o.offline.is_none()) as usize;
            if !o.person {
                lost += 1;
            } else if !r.joints[i].is_empty() {
                jsum += joints.root_relative(&r.joints[i], &o.joints);
                psum += joints.procrustes(&r.joints[i], &o.joints);
                psum_off += joints.procrustes(&r.joints[i], &o.joints_offline);
                jn += 1;
                offsets.extend(placement.image_offset(&r.camera, &r.joints[i], &o.joints));
                turns.extend(placement.heading_error_deg(&r.joints[i], &o.joints));
            }
        }
        let share = |n: usize| {
            if frames > 0 {
                n as f64 / frames as f64
            } else {
                f64::NAN
            }
        };
        let mean = |s: f64| if jn > 0 { s / jn as f64 } else { f64::NAN };
        let average = |v: &[f64]| {
            if v.is_empty() {
                f64::NAN
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        };
        let within: Vec<f64> = offsets.iter().map(|&d| f64::from(d <= 0.05)).collect();
        let tail = || out.iter().skip(seq.warmup);
        let name = |k: Option<usize>| k.map(|k| names[k].clone());
        TestResult {
            condition: condition.name.clone(),
            file: seq.file.clone(),
            activity: seq.activity.clone(),
            style: seq.style.clone(),
            also: seq.also,
            frames,
            warmup: seq.warmup.min(out.len()),
            accuracy_a: share(right_a),
            accuracy_b: share(right_b),
            accuracy: share(cm.correct()),
            accuracy_offline: share(co.correct()),
            unknown_share: share(unknown),
            unknown_share_offline: share(unknown_off),
            majority: name(majority(tail().map(|o| o.motion))),
            majority_offline: name(majority(tail().map(|o| o.offline))),
            majority_a: name(majority(tail().map(|o| o.activity))),
            majority_b: name(majority(tail().map(|o| o.progress_activity))),
            joint_frames: jn,
            joint_cm: mean(jsum),
            procrustes_cm: mean(psum),
            procrustes_cm_offline: mean(psum_off),
            hips_image_offset: average(&offsets),
            hips_within_5: average(&within),
            heading_error_deg: average(&turns),
            lost_frames: lost,
            pitch_error_deg: None,
            confusion_a: ca,
            confusion_b: cb,
            confusion: cm,
            confusion_offline: co,
            calibration: cal,
            calibration_offline: cal_off,
        }
    }
}

/// One take tracked with some particle count, against the oracle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepRun {
    /// Frames scored.
    pub frames: usize,
    /// Summed root-relative joint error.
    pub joint_sum: f64,
    /// Summed latent distance between the true primitive's best particle
    /// and the oracle's point.
    pub latent_sum: f64,
    /// Frames method (a) got right.
    pub right_a: usize,
}

impl SweepRun {
    /// Scores `out` (tracked from `seq`, watching the oracle's primitive).
    pub fn score(
        seq: &Sequence,
        out: &TrackOutput,
        oracle: &OracleTest,
        names: &[String],
        joints: &JointSet,
    ) -> SweepRun {
        let mut s = SweepRun {
            frames: 0,
            joint_sum: 0.0,
            latent_sum: 0.0,
            right_a: 0,
        };
        let r = &seq.rendered;
        for (i, o) in out.frames.iter().enumerate().skip(seq.warmup) {
            let (Some(z), Some(of)): (Option<&Vec<f64>>, Option<&OracleFrame>) =
                (o.watched_latent.as_ref(), oracle.frames.get(i))
            else {
                continue;
            };
            if !o.person {
                continue;
            }
            s.frames += 1;
            s.joint_sum += joints.root_relative(&r.joints[i], &o.joints);
            s.latent_sum += z
                .iter()
                .zip(&of.latent)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            s.right_a += o.activity.is_some_and(|k| names[k] == r.activities[i]) as usize;
        }
        s
    }
}

/// Frames in the first second at `fps`: 30 at 30 fps even when the frame
/// time is written as 0.0333333 (30.00003 fps).
fn first_second(fps: f64) -> usize {
    (fps - 1e-3).ceil().max(0.0) as usize
}
