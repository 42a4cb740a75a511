//! The built-in demo: the whole job on motion the project makes itself, for
//! a machine with nothing else. Takes of the [`parametric`](crate::fixtures::parametric)
//! activities are generated, primitives learned from some takes, a
//! continuous multi-activity sequence rendered from other takes, tracked,
//! and scored against its ground truth.
//!
//! Why the split: this file runs the pipeline and writes the files;
//! [`report`] computes the figures from the tracker's output and the truth
//! and formats them; [`gif`] encodes the overlay animation.

pub mod gif;
pub mod report;

use crate::body::BodyModel;
use crate::bvh::Bvh;
use crate::camera::{Camera, Preset};
use crate::error::{Error, Result};
use crate::fixtures::parametric::{Activity, FRAME_RATE, take};
use crate::fsio::AtomicFile;
use crate::imgproc::RgbFrame;
use crate::kinematics::{Pose, forward_kinematics_into};
use crate::output::jsonl;
use crate::primitives::{LearnConfig, Take, learn_set};
use crate::synth::{FrameRenderer, Noise};
use crate::tracker::{Tracker, TrackerConfig};
use report::{DemoReport, FrameOutcome};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The demo's default seed (`primtrack demo --seed`).
pub const DEFAULT_SEED: u64 = 2007;
/// Take numbers of the test sequence start here, well clear of the
/// learning takes `0..train_takes`.
const TEST_TAKE_BASE: u64 = 100;
/// Marker in `report.json` by which a rerun knows it may replace a folder.
pub const REPORT_KIND: &str = "primtrack-demo";

/// What the demo generates, learns, renders and tracks.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoConfig {
    /// Activities primitives are learned for. Default: all five built-in ones.
    pub activities: Vec<Activity>,
    /// The test sequence, one take per entry, played in this order (blended).
    /// Default: wave-left-hand, raise-arms, wave-both-hands, arm-circles,
    /// wave-right-hand.
    pub sequence: Vec<Activity>,
    /// Learning takes per activity (take numbers `0..n`). Default 4.
    pub train_takes: u64,
    /// Length of each learning take (seconds). Default 5.
    pub train_seconds: f64,
    /// Length of each test take (seconds). Default 3.
    pub test_seconds: f64,
    /// Frames of cross-fade between test takes. Default 5.
    pub blend: usize,
    /// Image width and height (pixels). Default 160 x 120.
    pub size: (usize, usize),
    /// Particles per primitive. Default 100 (as `track`).
    pub particles: usize,
    /// Seed of every random draw (take styles and tracking). Default [`DEFAULT_SEED`].
    pub seed: u64,
    /// Every how many tracked frames the GIF takes one. Default 2.
    pub gif_every: usize,
}

impl Default for DemoConfig {
    fn default() -> Self {
        DemoConfig {
            activities: Activity::ALL.to_vec(),
            sequence: vec![
                Activity::WaveLeftHand,
                Activity::RaiseArms,
                Activity::WaveBothHands,
                Activity::ArmCircles,
                Activity::WaveRightHand,
            ],
            train_takes: 4,
            train_seconds: 5.0,
            test_seconds: 3.0,
            blend: 5,
            size: (160, 120),
            particles: 100,
            seed: DEFAULT_SEED,
            gif_every: 2,
        }
    }
}

impl DemoConfig {
    /// A shorter run (three activities, 2 s each) for tests and a first look.
    pub fn quick() -> Self {
        DemoConfig {
            activities: vec![
                Activity::WaveLeftHand,
                Activity::WaveRightHand,
                Activity::RaiseArms,
            ],
            sequence: vec![
                Activity::WaveLeftHand,
                Activity::RaiseArms,
                Activity::WaveRightHand,
            ],
            train_takes: 3,
            train_seconds: 4.0,
            test_seconds: 2.0,
            ..DemoConfig::default()
        }
    }

    fn check(&self) -> Result<()> {
        if self.activities.is_empty() || self.sequence.is_empty() {
            return Err(Error::invalid(
                "the demo needs at least one activity to learn and one to test",
            ));
        }
        if let Some(a) = self.sequence.iter().find(|a| !self.activities.contains(a)) {
            return Err(Error::invalid(format!(
                "test activity {} has no primitive to learn",
                a.name()
            )));
        }
        if self.train_takes == 0 || self.train_takes > TEST_TAKE_BASE {
            return Err(Error::invalid(format!(
                "learning takes must be 1..={TEST_TAKE_BASE}"
            )));
        }
        if self.particles == 0 || self.gif_every == 0 {
            return Err(Error::invalid(
                "particles and the GIF's frame step must be at least 1",
            ));
        }
        crate::imgproc::check_size(self.size.0, self.size.1)
    }
}

/// Runs the demo and writes everything into `out`: `primitives/`,
/// `sequence/` (`silhouettes/`, `camera.json`, `truth.jsonl`),
/// `frames.jsonl`, `motion.bvh`, `activity.png` (feature `plot`),
/// `overlays.gif`, `report.md` and `report.json`.
///
/// The folder is written under a temporary name and renamed into place at
/// the end, so it is complete or absent. An existing `out` must be empty,
/// or with `replace` an earlier output (see [`crate::fsio::AtomicDir`]).
pub fn run(cfg: &DemoConfig, out: &Path, replace: bool) -> Result<DemoReport> {
    cfg.check()?;
    let start = Instant::now();
    let staged = crate::fsio::AtomicDir::create(out, "demo", replace)?;
    let dir = staged.path().to_path_buf();
    let mut report = run_into(cfg, &dir)?;
    report.total_seconds = start.elapsed().as_secs_f64();
    report.write(&dir)?;
    staged.commit()?;
    Ok(report)
}

/// The learning takes: `train_takes` per activity.
fn learning_takes(cfg: &DemoConfig) -> Result<Vec<Take>> {
    crate::fixtures::parametric::learning_takes(
        &cfg.activities,
        cfg.train_takes,
        cfg.train_seconds,
        cfg.seed,
    )
}

fn run_into(cfg: &DemoConfig, dir: &Path) -> Result<DemoReport> {
    let set = learn_set(&learning_takes(cfg)?, &LearnConfig::default())?;
    set.save(&dir.join("primitives"))?;

    let tests: Vec<(PathBuf, Bvh)> = cfg
        .sequence
        .iter()
        .enumerate()
        .map(|(i, &a)| {
            let t = TEST_TAKE_BASE + i as u64;
            take(a, t, cfg.test_seconds, cfg.seed)
                .map(|b| (PathBuf::from(format!("{}_{t}.bvh", a.name())), b))
        })
        .collect::<Result<_>>()?;
    let segments: Vec<(String, usize)> = tests
        .iter()
        .map(|(p, b)| (crate::datasets::activity_of(p), b.motion.num_frames()))
        .collect();
    let seq = crate::synth::build_sequence(&tests, cfg.blend, 1)?;
    let sk = &seq.skeleton;
    let body = BodyModel::new(sk);
    let mut pose = Pose::default();
    forward_kinematics_into(sk, &seq.frames[0], &mut pose);
    let subject = crate::camera::subject_of(sk, &body, &pose)?;
    let camera = Camera::preset(Preset::Front, &subject, cfg.size.0, cfg.size.1)?;

    let seq_dir = dir.join("sequence");
    let sil_dir = seq_dir.join("silhouettes");
    std::fs::create_dir_all(&sil_dir).map_err(|e| Error::io(&sil_dir, e))?;
    camera.write(&seq_dir.join("camera.json"))?;
    let joint_names: Vec<String> = sk.joints.iter().map(|j| j.name.clone()).collect();

    let tracker_cfg = TrackerConfig {
        seed: cfg.seed,
        filter: crate::particle::FilterConfig {
            particles: cfg.particles,
            ..Default::default()
        },
        ..Default::default()
    };
    let scored = crate::eval::metrics::JointSet::of(sk)?;
    let mut tracker = Tracker::new(set, body.clone(), camera, tracker_cfg)?;
    let names = tracker.activities().to_vec();

    let truth_path = seq_dir.join("truth.jsonl");
    let mut truth_file = AtomicFile::create(&truth_path)?;
    let mut writer = crate::output::TrackWriter::create(dir, &tracker, FRAME_RATE, false)?;
    let mut renderer = FrameRenderer::new(sk, &body, &camera, Noise::Off);
    let mut gif_frames: Vec<RgbFrame> = Vec::new();
    let mut outcomes = Vec::with_capacity(seq.frames.len());
    let mut track_seconds = 0.0;
    for (i, (frame, activity)) in seq.frames.iter().zip(&seq.activities).enumerate() {
        renderer.render(i, frame)?;
        let (mask, pose) = (renderer.mask(), renderer.pose());
        mask.write_png(&sil_dir.join(format!("{i:06}.png")))?;
        let line = jsonl::truth_line(i, activity, &joint_names, &pose.positions);
        writeln!(truth_file, "{line}").map_err(|e| Error::io(&truth_path, e))?;

        let t0 = Instant::now();
        let t = tracker.process(Some(mask))?;
        track_seconds += t0.elapsed().as_secs_f64();

        writer.write(&tracker, &t, mask)?;
        if i % cfg.gif_every == 0 {
            gif_frames.push(crate::output::overlay::track_overlay(&tracker, &t, mask)?);
        }
        outcomes.push(FrameOutcome::new(
            &t,
            &names,
            activity,
            &pose.positions,
            &scored,
        ));
    }
    truth_file.commit()?;
    let offline = tracker.offline();
    for (o, p) in outcomes.iter_mut().zip(&offline) {
        o.offline = p.decision().and_then(|k| names.get(k).cloned());
    }
    let truth: Vec<Option<usize>> = seq
        .activities
        .iter()
        .map(|a| names.iter().position(|n| n == a))
        .collect();
    writer.finish(&offline, Some(&truth))?;
    gif::write_gif(
        &dir.join("overlays.gif"),
        &gif_frames,
        1000.0 * cfg.gif_every as f64 / FRAME_RATE,
    )?;
    Ok(DemoReport::compute(
        cfg,
        &names,
        &segments,
        &outcomes,
        track_seconds,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny() -> DemoConfig {
        DemoConfig {
            activities: vec![Activity::WaveLeftHand, Activity::RaiseArms],
            sequence: vec![Activity::RaiseArms, Activity::WaveLeftHand],
            train_takes: 2,
            train_seconds: 3.0,
            test_seconds: 1.5,
            particles: 30,
            gif_every: 3,
            ..DemoConfig::default()
        }
    }

    #[test]
    fn per_activity_figures_add_up_to_the_whole() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("d");
        let r = run(&tiny(), &out, false).unwrap();
        assert_eq!(r.frames, 90);
        assert_eq!(r.segments.iter().map(|s| s.frames).sum::<usize>(), r.frames);
        assert_eq!(r.segments[1].start, 45);
        let weighted = |f: fn(&report::SegmentReport) -> f64| -> f64 {
            r.segments
                .iter()
                .map(|s| f(s) * s.frames as f64)
                .sum::<f64>()
                / r.frames as f64
        };
        assert!((weighted(|s| s.method_a.overall) - r.method_a.overall).abs() < 1e-12);
        assert!((weighted(|s| s.method_b.overall) - r.method_b.overall).abs() < 1e-12);
        // Written report equals the returned one.
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap())
                .unwrap();
        close(&json, &serde_json::to_value(&r).unwrap());
        // The truth file labels the frames as the segments say.
        let truth = std::fs::read_to_string(out.join("sequence/truth.jsonl")).unwrap();
        let labels: Vec<String> = truth
            .lines()
            .map(|l| {
                let v: serde_json::Value = serde_json::from_str(l).unwrap();
                v["activity"].as_str().unwrap().to_string()
            })
            .collect();
        assert!(labels[..45].iter().all(|a| a == "raise-arms"));
        assert!(labels[45..].iter().all(|a| a == "wave-left-hand"));
    }

    /// Equal up to the last bits of decimal round trips.
    fn close(a: &serde_json::Value, b: &serde_json::Value) {
        use serde_json::Value::*;
        match (a, b) {
            (Number(x), Number(y)) => {
                let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
                assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0), "{x} vs {y}");
            }
            (Array(x), Array(y)) => {
                assert_eq!(x.len(), y.len());
                x.iter().zip(y).for_each(|(x, y)| close(x, y));
            }
            (Object(x), Object(y)) => {
                assert!(x.keys().eq(y.keys()));
                x.values().zip(y.values()).for_each(|(x, y)| close(x, y));
            }
            _ => assert_eq!(a, b),
        }
    }

    #[test]
    fn refuses_a_test_activity_without_a_primitive_and_writes_nothing() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("d");
        let cfg = DemoConfig {
            sequence: vec![Activity::ArmCircles],
            ..tiny()
        };
        let err = run(&cfg, &out, false).unwrap_err();
        assert!(err.to_string().contains("arm-circles"), "{err}");
        assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
    }
}
