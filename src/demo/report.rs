//! The demo's figures, computed from the tracker's output and the rendered
//! sequence's ground truth, and their `report.json` / `report.md` forms.

use super::{DemoConfig, REPORT_KIND};
use crate::error::{Error, Result};
use crate::eval::metrics::JointSet;
use crate::fixtures::parametric::FRAME_RATE;
use crate::tracker::TrackFrame;
use glam::DVec3;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// What one tracked frame got right, against the truth.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameOutcome {
    /// True activity (name).
    pub truth: String,
    /// The answer (the motion model, online), if any.
    pub motion: Option<String>,
    /// The motion model's offline answer, if any (filled in after the
    /// sequence).
    pub offline: Option<String>,
    /// Method (a)'s activity (name), if any.
    pub method_a: Option<String>,
    /// Method (b)'s activity (name), if any.
    pub method_b: Option<String>,
    /// Mean joint position error relative to the hips
    /// ([`JointSet::root_relative`], as `eval` measures it; skeleton units:
    /// cm); `None` when the tracker saw nobody.
    pub joint_error: Option<f64>,
}

impl FrameOutcome {
    /// Scores `t` against the true activity and joint positions, the
    /// joints measured as `scored` says.
    pub fn new(
        t: &TrackFrame,
        names: &[String],
        truth: &str,
        joints: &[DVec3],
        scored: &JointSet,
    ) -> Self {
        let name = |k: Option<usize>| k.and_then(|k| names.get(k).cloned());
        FrameOutcome {
            truth: truth.to_string(),
            motion: name(t.activity.activity),
            offline: None,
            method_a: name(t.activity.likelihood_activity),
            method_b: name(t.activity.progress_activity),
            joint_error: t
                .estimate
                .as_ref()
                .map(|e| scored.root_relative(joints, &e.joints)),
        }
    }
}

/// Per-frame accuracy of one recognition method.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Accuracy {
    /// Share of all frames recognized right (0..=1).
    pub overall: f64,
    /// Share of frames right, leaving out the first second of each activity
    /// (the time the filters need to switch).
    pub after_first_second: f64,
}

/// One activity of the test sequence.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentReport {
    /// The activity shown.
    pub activity: String,
    /// First frame.
    pub start: usize,
    /// Number of frames.
    pub frames: usize,
    /// The answer (motion model, online) on this activity's frames.
    pub motion: Accuracy,
    /// The motion model offline on this activity's frames.
    pub motion_offline: Accuracy,
    /// Method (a) on this activity's frames.
    pub method_a: Accuracy,
    /// Method (b) on this activity's frames.
    pub method_b: Accuracy,
    /// Mean root-relative joint error on its frames (cm).
    pub joint_error_cm: f64,
}

/// Every figure of a demo run (`report.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DemoReport {
    /// Always [`REPORT_KIND`].
    pub kind: &'static str,
    /// The seed of the run.
    pub seed: u64,
    /// Primitives learned (one per activity), in the tracker's order.
    pub activities: Vec<String>,
    /// Learning takes per activity.
    pub train_takes: u64,
    /// Particles per primitive.
    pub particles: usize,
    /// Image size (pixels).
    pub width: usize,
    /// Image size (pixels).
    pub height: usize,
    /// Frames tracked.
    pub frames: usize,
    /// The answer (motion model, online) over the whole sequence.
    pub motion: Accuracy,
    /// The motion model offline (whole sequence) over the whole sequence.
    pub motion_offline: Accuracy,
    /// Method (a) (filtered likelihood vote) over the whole sequence.
    pub method_a: Accuracy,
    /// Method (b) (progress vote) over the whole sequence.
    pub method_b: Accuracy,
    /// Mean root-relative joint position error over all frames (cm).
    pub joint_error_cm: f64,
    /// Per activity of the test sequence, in order.
    pub segments: Vec<SegmentReport>,
    /// Seconds spent in the tracker.
    pub track_seconds: f64,
    /// Frames tracked per second.
    pub frames_per_s: f64,
    /// Seconds for the whole demo (generate, learn, render, track, write).
    pub total_seconds: f64,
}

/// Accuracy of `pick` over `frames`, each with its offset into its activity.
fn accuracy<'a>(
    frames: impl Iterator<Item = (usize, &'a FrameOutcome)> + Clone,
    pick: impl Fn(&FrameOutcome) -> Option<&str>,
) -> Accuracy {
    let share = |skip: usize| {
        let (mut right, mut total) = (0usize, 0usize);
        for (offset, o) in frames.clone() {
            if offset < skip {
                continue;
            }
            total += 1;
            right += (pick(o) == Some(o.truth.as_str())) as usize;
        }
        if total == 0 {
            f64::NAN
        } else {
            right as f64 / total as f64
        }
    };
    Accuracy {
        overall: share(0),
        after_first_second: share(FRAME_RATE.round() as usize),
    }
}

fn mean_error<'a>(frames: impl Iterator<Item = &'a FrameOutcome>) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for e in frames.filter_map(|o| o.joint_error) {
        sum += e;
        n += 1;
    }
    if n == 0 { f64::NAN } else { sum / n as f64 }
}

impl DemoReport {
    /// The figures of a run: `segments` are the test takes (activity, frame
    /// count) in order, `outcomes` one per tracked frame.
    pub fn compute(
        cfg: &DemoConfig,
        names: &[String],
        segments: &[(String, usize)],
        outcomes: &[FrameOutcome],
        track_seconds: f64,
    ) -> DemoReport {
        // Offset of every frame into its activity.
        let mut offsets = Vec::with_capacity(outcomes.len());
        let mut seg_reports = Vec::new();
        let mut start = 0;
        for (activity, n) in segments {
            let end = (start + n).min(outcomes.len());
            offsets.extend(0..end - start);
            let part = &outcomes[start..end];
            let it = part.iter().enumerate();
            seg_reports.push(SegmentReport {
                activity: activity.clone(),
                start,
                frames: end - start,
                motion: accuracy(it.clone(), |o| o.motion.as_deref()),
                motion_offline: accuracy(it.clone(), |o| o.offline.as_deref()),
                method_a: accuracy(it.clone(), |o| o.method_a.as_deref()),
                method_b: accuracy(it, |o| o.method_b.as_deref()),
                joint_error_cm: mean_error(part.iter()),
            });
            start = end;
        }
        let all = offsets.iter().copied().zip(outcomes);
        DemoReport {
            kind: REPORT_KIND,
            seed: cfg.seed,
            activities: names.to_vec(),
            train_takes: cfg.train_takes,
            particles: cfg.particles,
            width: cfg.size.0,
            height: cfg.size.1,
            frames: outcomes.len(),
            motion: accuracy(all.clone(), |o| o.motion.as_deref()),
            motion_offline: accuracy(all.clone(), |o| o.offline.as_deref()),
            method_a: accuracy(all.clone(), |o| o.method_a.as_deref()),
            method_b: accuracy(all, |o| o.method_b.as_deref()),
            joint_error_cm: mean_error(outcomes.iter()),
            segments: seg_reports,
            track_seconds,
            frames_per_s: outcomes.len() as f64 / track_seconds.max(1e-9),
            total_seconds: f64::NAN,
        }
    }

    /// A few lines for the terminal.
    pub fn summary(&self) -> String {
        let pct = |v: f64| format!("{:.1}%", 100.0 * v);
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{} frames of {} activities, {} particles per primitive: {:.1} frames/s tracking, {:.1} s in all",
            self.frames,
            self.segments.len(),
            self.particles,
            self.frames_per_s,
            self.total_seconds
        );
        let _ = writeln!(
            s,
            "activity accuracy: motion model {} ({} after the first second of each activity), offline {} ({})",
            pct(self.motion.overall),
            pct(self.motion.after_first_second),
            pct(self.motion_offline.overall),
            pct(self.motion_offline.after_first_second)
        );
        let _ = writeln!(
            s,
            "method (a) {} ({} after the first second of each activity), method (b) {} ({})",
            pct(self.method_a.overall),
            pct(self.method_a.after_first_second),
            pct(self.method_b.overall),
            pct(self.method_b.after_first_second)
        );
        let _ = writeln!(
            s,
            "mean root-relative joint error: {:.2} cm",
            self.joint_error_cm
        );
        s
    }

    /// `report.md`: the summary, a table per activity and the pictures.
    pub fn markdown(&self) -> String {
        let pct = |v: f64| format!("{:.1}", 100.0 * v);
        let mut s = String::from("# primtrack demo\n\n");
        let _ = writeln!(
            s,
            "Primitives learned from {} generated takes of each of {}; a test sequence of \
             other takes ({}), rendered at {}x{} from the front, tracked with {} particles \
             per primitive (seed {}).\n",
            self.train_takes,
            self.activities.join(", "),
            self.segments
                .iter()
                .map(|g| g.activity.as_str())
                .collect::<Vec<_>>()
                .join(", then "),
            self.width,
            self.height,
            self.particles,
            self.seed
        );
        for line in self.summary().lines() {
            let _ = writeln!(s, "- {line}");
        }
        s.push_str(
            "\nPer activity (accuracy in % of its frames; \"later\": after its first second):\n\n\
             | activity | frames | motion | motion later | offline | offline later | method (a) | (a) later | method (b) | (b) later | joint error (cm) |\n\
             |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        );
        for g in &self.segments {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} |",
                g.activity,
                g.frames,
                pct(g.motion.overall),
                pct(g.motion.after_first_second),
                pct(g.motion_offline.overall),
                pct(g.motion_offline.after_first_second),
                pct(g.method_a.overall),
                pct(g.method_a.after_first_second),
                pct(g.method_b.overall),
                pct(g.method_b.after_first_second),
                g.joint_error_cm
            );
        }
        s.push_str(
            "\nMotion: the motion model over (primitive, phase) on the tracked 3-D pose, \
             online (frames up to now); offline: the same over the whole sequence; \
             method (a): the filtered likelihood of each primitive's filter; method (b): \
             the primitive whose progress moves forward steadily. Joint error: mean over \
             joints of the distance between true and estimated positions, both taken \
             relative to the hips.\n\n\
             ![activity probabilities](activity.png)\n\n\
             ![tracked overlays](overlays.gif)\n",
        );
        s
    }

    /// Writes `report.json` and `report.md` into `dir` (each atomically).
    pub fn write(&self, dir: &Path) -> Result<()> {
        let json_path = dir.join("report.json");
        let json = serde_json::to_string_pretty(self)
            .map_err(|e| Error::invalid(format!("{}: {e}", json_path.display())))?;
        crate::fsio::write_atomic(&json_path, json.as_bytes())?;
        crate::fsio::write_atomic(&dir.join("report.md"), self.markdown().as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn o(truth: &str, a: Option<&str>, b: Option<&str>, e: Option<f64>) -> FrameOutcome {
        FrameOutcome {
            truth: truth.into(),
            motion: a.map(Into::into),
            offline: b.map(Into::into),
            method_a: a.map(Into::into),
            method_b: b.map(Into::into),
            joint_error: e,
        }
    }

    #[test]
    fn accuracy_counts_by_segment_and_skips_the_first_second() {
        let skip = FRAME_RATE.round() as usize;
        // Segment "x": wrong for its first second, right after; segment "y":
        // method (a) always right, method (b) never.
        let mut frames = Vec::new();
        for i in 0..2 * skip {
            let a = if i < skip { "y" } else { "x" };
            frames.push(o("x", Some(a), None, Some(1.0)));
        }
        for _ in 0..skip + 10 {
            frames.push(o("y", Some("y"), Some("x"), Some(4.0)));
        }
        let names = vec!["x".to_string(), "y".to_string()];
        let segs = vec![("x".to_string(), 2 * skip), ("y".to_string(), skip + 10)];
        let r = DemoReport::compute(&DemoConfig::quick(), &names, &segs, &frames, 2.0);
        let n = frames.len() as f64;
        assert_eq!(r.segments[0].method_a.overall, 0.5);
        assert_eq!(r.segments[0].method_a.after_first_second, 1.0);
        assert_eq!(r.segments[1].method_a.overall, 1.0);
        assert_eq!(r.segments[1].method_b.overall, 0.0);
        assert_eq!(r.method_a.overall, (n - skip as f64) / n);
        assert_eq!(r.method_a.after_first_second, 1.0);
        assert_eq!(r.segments[1].start, 2 * skip);
        let err = (2.0 * skip as f64 + 4.0 * (skip + 10) as f64) / n;
        assert!((r.joint_error_cm - err).abs() < 1e-12);
        assert_eq!(r.frames_per_s, n / 2.0);
    }
}
