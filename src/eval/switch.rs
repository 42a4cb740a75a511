//! Switch delay: how many frames the tracker's online answer takes to
//! follow a change of activity.
//!
//! Two test takes of different activities are played one after the other,
//! the second cross-faded in over [`BLEND_FRAMES`] frames (as `primtrack
//! synth` joins takes) and moved along the ground so that it starts where
//! the first ends, as one performer would go on. The delay counts frames
//! from the first frame labelled with the second activity until the answer
//! is that activity and holds for [`HOLD_FRAMES`] frames.
//!
//! That frame starts the cross-fade, and a take may start standing: until
//! it moves nothing tells the new activity from the old, or from any
//! other. So the delay is also counted from the frame the second take's
//! motion begins ([`onset`]), which is what a person watching would count
//! from.

use super::condition::{Condition, render};
use super::run::{Sequence, track};
use crate::body::BodyModel;
use crate::bvh::Bvh;
use crate::error::{Error, Result};
use crate::kinematics::{Pose, figure_height, figure_root, forward_kinematics_into};
use crate::math::Axis;
use crate::primitives::PrimitiveSet;
use crate::tracker::TrackerConfig;
use crate::tracker::placement::RootChannels;
use glam::DVec3;
use serde::Serialize;
use std::path::PathBuf;

/// Cross-fade between the two takes (frames), `primtrack synth`'s default.
pub const BLEND_FRAMES: usize = 10;
/// Seconds kept of each take: long enough for the first answer to settle
/// and for the second to be followed.
pub const PART_SECONDS: f64 = 4.0;
/// Frames the new answer must hold to count as followed: a flicker is not.
pub const HOLD_FRAMES: usize = 5;
/// The delay the tracker should keep within (frames).
pub const WITHIN_FRAMES: usize = 10;
/// Share of the figure's height a joint must move, relative to the root,
/// from where a take starts for its motion to have begun: a hand lifted
/// by about a forearm's width, more than a standing performer sways.
pub const ONSET_SHARE: f64 = 0.05;

/// One switch sequence and how it was followed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwitchRun {
    /// The first take's activity.
    pub from: String,
    /// The second's.
    pub to: String,
    /// The first take's file.
    pub from_file: String,
    /// The second take's file.
    pub to_file: String,
    /// Index of the first frame labelled `to`.
    pub switch_frame: usize,
    /// Frames in the sequence.
    pub frames: usize,
    /// Frames from the switch until the online answer is `to` and holds;
    /// `None` when it never is.
    pub delay: Option<usize>,
    /// Index of the frame the second take's motion begins ([`onset`]);
    /// `None` when it never moves that far.
    pub onset_frame: Option<usize>,
    /// Frames from then until the online answer is `to` and holds.
    pub delay_from_onset: Option<usize>,
}

/// The delays of several switches.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwitchSummary {
    /// Switch sequences tracked.
    pub pairs: usize,
    /// Those whose new activity was followed at all.
    pub followed: usize,
    /// Those followed within [`WITHIN_FRAMES`] frames.
    pub within: usize,
    /// The frame budget `within` counts against.
    pub within_frames: usize,
    /// Median delay of the followed ones (frames).
    pub median: Option<f64>,
    /// Longest delay of the followed ones (frames).
    pub max: Option<usize>,
    /// Those followed within [`WITHIN_FRAMES`] frames of the second take's
    /// motion beginning.
    pub within_from_onset: usize,
    /// Median delay from the motion's beginning (frames).
    pub median_from_onset: Option<f64>,
}

impl SwitchSummary {
    /// One line: how many were followed, within the budget, median and
    /// longest delay.
    pub fn describe(&self) -> String {
        let show = |m: Option<f64>| m.map_or("-".to_string(), |m| format!("{m}"));
        format!(
            "{} of {} followed, {} within {} frames; delay median {}, longest {} frames; from the motion's start {} within {} frames, median {}",
            self.followed,
            self.pairs,
            self.within,
            self.within_frames,
            show(self.median),
            self.max.map_or("-".to_string(), |m| m.to_string()),
            self.within_from_onset,
            self.within_frames,
            show(self.median_from_onset)
        )
    }

    /// The summary of `runs`; `None` when there are none.
    pub fn of(runs: &[SwitchRun]) -> Option<SwitchSummary> {
        if runs.is_empty() {
            return None;
        }
        let sorted = |f: fn(&SwitchRun) -> Option<usize>| {
            let mut d: Vec<usize> = runs.iter().filter_map(f).collect();
            d.sort_unstable();
            d
        };
        let median = |d: &[usize]| {
            let n = d.len();
            (n > 0).then(|| {
                if n % 2 == 1 {
                    d[n / 2] as f64
                } else {
                    (d[n / 2 - 1] + d[n / 2]) as f64 / 2.0
                }
            })
        };
        let within = |d: &[usize]| d.iter().filter(|&&x| x <= WITHIN_FRAMES).count();
        let d = sorted(|r| r.delay);
        let o = sorted(|r| r.delay_from_onset);
        Some(SwitchSummary {
            pairs: runs.len(),
            followed: d.len(),
            within: within(&d),
            within_frames: WITHIN_FRAMES,
            median: median(&d),
            max: d.last().copied(),
            within_from_onset: within(&o),
            median_from_onset: median(&o),
        })
    }
}

/// Up to `n` pairs (first, second) of indices into `activities`, the test
/// takes' activities: the first take of each activity that has a primitive
/// (`known`), in order of appearance, followed by the first take of the
/// next such activity (the last by the first's), so that each activity is
/// left once and entered once.
pub fn pairs(activities: &[String], known: &[String], n: usize) -> Vec<(usize, usize)> {
    let mut firsts: Vec<usize> = Vec::new();
    for (i, a) in activities.iter().enumerate() {
        if known.contains(a) && !firsts.iter().any(|&j| activities[j] == *a) {
            firsts.push(i);
        }
    }
    if firsts.len() < 2 {
        return Vec::new();
    }
    (0..firsts.len())
        .map(|k| (firsts[k], firsts[(k + 1) % firsts.len()]))
        .take(n)
        .collect()
}

/// Frames from `switch_at` until `answers` is `Some(target)` on
/// [`HOLD_FRAMES`] frames in a row (or on every frame left, when fewer
/// remain); `None` when that never happens.
pub fn delay(answers: &[Option<usize>], switch_at: usize, target: usize) -> Option<usize> {
    let n = answers.len();
    (switch_at..n)
        .find(|&f| {
            answers[f..(f + HOLD_FRAMES).min(n)]
                .iter()
                .all(|a| *a == Some(target))
        })
        .map(|f| f - switch_at)
}

/// Frames from the start of `bvh` until its motion has begun: until some
/// joint or End Site, relative to the figure's root ([`figure_root`]), is
/// [`ONSET_SHARE`] of the figure's height from where it starts. `None`
/// when none ever moves that far.
pub fn onset(bvh: &Bvh, up: Axis) -> Option<usize> {
    let sk = &bvh.skeleton;
    let first = bvh.motion.frames().next()?;
    let root = figure_root(sk);
    let reach = ONSET_SHARE * figure_height(sk, first, up);
    let mut pose = Pose::default();
    let mut relative = |frame: &[f64], out: &mut Vec<DVec3>| {
        forward_kinematics_into(sk, frame, &mut pose);
        out.clear();
        let at = pose.positions.get(root).copied().unwrap_or_default();
        // An origin marker (joint 0, above the root) stays behind as the
        // figure moves.
        let joints = pose.positions.iter().skip(usize::from(root != 0));
        out.extend(
            joints
                .chain(pose.end_sites.iter().flatten())
                .map(|p| *p - at),
        );
    };
    let (mut start, mut now) = (Vec::new(), Vec::new());
    relative(first, &mut start);
    bvh.motion.frames().position(|f| {
        relative(f, &mut now);
        now.iter().zip(&start).any(|(a, b)| a.distance(*b) > reach)
    })
}

/// The first `seconds` of `bvh`, at most `max_frames` frames.
fn head(bvh: &Bvh, seconds: f64, max_frames: usize) -> Bvh {
    let keep = if bvh.motion.frame_time > 0.0 {
        ((seconds / bvh.motion.frame_time).round() as usize).max(1)
    } else {
        bvh.motion.num_frames()
    }
    .min(max_frames.max(1));
    let mut b = bvh.clone();
    let n = keep.min(b.motion.num_frames());
    b.motion.values.truncate(n * b.motion.num_channels);
    b
}

/// Moves `second` along the ground (every axis but `up`) so that its first
/// frame's root is where `first`'s last frame's root is.
fn continue_from(first: &Bvh, second: &mut Bvh, up: Axis) -> Result<()> {
    let root = RootChannels::new(&second.skeleton, up)?;
    let last = first
        .motion
        .num_frames()
        .checked_sub(1)
        .ok_or_else(|| Error::invalid("take has no frames"))?;
    if second.motion.num_frames() == 0 {
        return Err(Error::invalid("take has no frames"));
    }
    let mut shift = root.position(first.motion.frame(last)) - root.position(second.motion.frame(0));
    shift -= up.unit() * shift.dot(up.unit());
    let nc = second.motion.num_channels;
    for f in second.motion.values.chunks_exact_mut(nc) {
        root.translate(f, shift);
    }
    Ok(())
}

/// A switch to track: the two takes' files and motions.
pub struct SwitchTakes<'a> {
    /// The first take.
    pub from: (&'a std::path::Path, &'a Bvh),
    /// The second.
    pub to: (&'a std::path::Path, &'a Bvh),
}

/// Renders the switch `takes` under `condition` (at most `max_frames`
/// frames of each take) and tracks it.
#[allow(clippy::too_many_arguments)]
pub fn run(
    set: &PrimitiveSet,
    body: &BodyModel,
    takes: &SwitchTakes<'_>,
    condition: &Condition,
    (size, max_frames): ((usize, usize), usize),
    tracker: &TrackerConfig,
    names: &[String],
    stream: u64,
) -> Result<SwitchRun> {
    let up = set
        .primitives
        .first()
        .map(|p| p.provenance().up)
        .ok_or_else(|| Error::invalid("the primitive set is empty"))?;
    let first = head(takes.from.1, PART_SECONDS, max_frames);
    let mut second = head(takes.to.1, PART_SECONDS, max_frames);
    continue_from(&first, &mut second, up).map_err(|e| Error::format(takes.to.0, e.to_string()))?;
    let moves_after = onset(&second, up);
    let joined: [(PathBuf, Bvh); 2] = [
        (takes.from.0.to_path_buf(), first),
        (takes.to.0.to_path_buf(), second),
    ];
    let rendered = render(
        &joined,
        BLEND_FRAMES,
        condition,
        size,
        usize::MAX,
        tracker.seed,
        stream,
    )?;
    let to = crate::datasets::activity_of(takes.to.0);
    let from = crate::datasets::activity_of(takes.from.0);
    let switch_frame = rendered
        .activities
        .iter()
        .position(|a| *a == to)
        .ok_or_else(|| Error::format(takes.to.0, "no frame of the second take was kept"))?;
    let target = names
        .iter()
        .position(|n| *n == to)
        .ok_or_else(|| Error::format(takes.to.0, format!("no primitive of {to}")))?;
    let seq = Sequence {
        file: format!("{} -> {}", takes.from.0.display(), takes.to.0.display()),
        activity: to.clone(),
        style: crate::datasets::style_of(takes.to.0),
        warmup: 0,
        rendered,
        also: false,
    };
    let out = track(set, body, &seq, tracker, None)?;
    let answers: Vec<Option<usize>> = out.frames.iter().map(|f| f.motion).collect();
    // The rendered sequence keeps every `every`-th frame.
    let onset_frame = moves_after
        .map(|i| switch_frame + i.div_ceil(condition.every.max(1)))
        .filter(|&f| f < answers.len());
    Ok(SwitchRun {
        from,
        to,
        from_file: takes.from.0.display().to_string(),
        to_file: takes.to.0.display().to_string(),
        switch_frame,
        frames: answers.len(),
        delay: delay(&answers, switch_frame, target),
        onset_frame,
        delay_from_onset: onset_frame.and_then(|f| delay(&answers, f, target)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn pairs_leave_and_enter_each_known_activity_once() {
        let acts = names(&["a", "a", "b", "walk", "c", "b"]);
        let known = names(&["a", "b", "c"]);
        assert_eq!(pairs(&acts, &known, 10), vec![(0, 2), (2, 4), (4, 0)]);
        assert_eq!(pairs(&acts, &known, 2), vec![(0, 2), (2, 4)]);
        assert!(pairs(&acts, &known, 0).is_empty());
        assert!(pairs(&names(&["a", "a"]), &known, 5).is_empty());
    }

    #[test]
    fn delay_waits_for_a_held_answer() {
        let (a, b) = (Some(0), Some(1));
        // Switch at 3; a one-frame flicker at 4 does not count, the run
        // from 6 on does.
        let ans = [a, a, a, a, b, a, b, b, b, b, b, b];
        assert_eq!(delay(&ans, 3, 1), Some(3));
        // Right at the switch.
        assert_eq!(delay(&[a, b, b, b, b, b, b], 1, 1), Some(0));
        // Never, and a short tail that holds to the end.
        assert_eq!(delay(&[a, a, a, None, a], 1, 1), None);
        assert_eq!(delay(&[a, a, a, a, b, b], 1, 1), Some(3));
    }

    #[test]
    fn the_motion_begins_where_a_joint_leaves_its_start() {
        use crate::fixtures::parametric::{Activity, take};
        let b = take(Activity::RaiseArms, 0, 2.0, 1).unwrap();
        let moves = onset(&b, Axis::Y).expect("a raise moves");
        // Standing still for a while first delays it by that many frames.
        let nc = b.motion.num_channels;
        let mut still = b.clone();
        let first = b.motion.frame(0).to_vec();
        for _ in 0..17 {
            still.motion.values.splice(0..0, first.iter().copied());
        }
        assert_eq!(still.motion.num_frames(), b.motion.num_frames() + 17);
        assert_eq!(onset(&still, Axis::Y), Some(moves + 17));
        // Walking off without moving a limb is not a motion of the body.
        let mut carried = still.clone();
        carried.motion.values.truncate(17 * nc);
        for (i, f) in carried.motion.values.chunks_exact_mut(nc).enumerate() {
            f[0] += 10.0 * i as f64;
        }
        assert_eq!(onset(&carried, Axis::Y), None);
        // The frame found is the first beyond the share of the height.
        let h = figure_height(&b.skeleton, &first, Axis::Y);
        let reach = |i: usize| {
            let (p0, p) = (
                crate::kinematics::forward_kinematics(&b.skeleton, &first),
                crate::kinematics::forward_kinematics(&b.skeleton, b.motion.frame(i)),
            );
            let root = figure_root(&b.skeleton);
            let moved =
                |a: DVec3, b: DVec3| ((a - p.positions[root]) - (b - p0.positions[root])).length();
            let joints = (0..p.positions.len()).map(|j| moved(p.positions[j], p0.positions[j]));
            let ends = (0..p.end_sites.len())
                .filter_map(|j| Some(moved(p.end_sites[j]?, p0.end_sites[j]?)));
            joints.chain(ends).fold(0.0, f64::max)
        };
        assert!(reach(moves) > ONSET_SHARE * h);
        assert!((0..moves).all(|i| reach(i) <= ONSET_SHARE * h));
    }

    #[test]
    fn the_motion_is_the_figures_not_its_drift_from_an_origin_marker() {
        // Bandai's rig: joint_Root holds the figure, whose Hips carry the
        // take's travel. The Hips move 20 cm a frame; the head turns
        // 60 degrees from frame 5 on.
        let mut bvh = String::from(
            "HIERARCHY\nROOT joint_Root\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\nJOINT Hips\n{\nOFFSET 0 90 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\nJOINT Head\n{\nOFFSET 0 60 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 0 30 0\n}\n}\nJOINT Foot\n{\nOFFSET 0 -85 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 0 -5 0\n}\n}\n}\n}\nMOTION\nFrames: 9\nFrame Time: 0.0333333\n",
        );
        for f in 0..9 {
            let head = if f >= 5 { 60 } else { 0 };
            bvh.push_str(&format!(
                "0 0 0 0 0 0 {} 90 0 0 0 0 {head} 0 0 0 0 0\n",
                20 * f
            ));
        }
        let b = crate::bvh::parse(bvh.as_bytes(), "marker.bvh").unwrap();
        assert_eq!(figure_root(&b.skeleton), 1);
        assert_eq!(onset(&b, Axis::Y), Some(5));
        let mut still = b.clone();
        let nc = still.motion.num_channels;
        for f in still.motion.values.chunks_exact_mut(nc) {
            f[12] = 0.0;
        }
        assert_eq!(onset(&still, Axis::Y), None);
    }

    fn run_with(delay: Option<usize>, from_onset: Option<usize>) -> SwitchRun {
        SwitchRun {
            from: "a".into(),
            to: "b".into(),
            from_file: "a.bvh".into(),
            to_file: "b.bvh".into(),
            switch_frame: 100,
            frames: 200,
            delay,
            onset_frame: from_onset.map(|_| 120),
            delay_from_onset: from_onset,
        }
    }

    #[test]
    fn the_summary_counts_both_delays() {
        let runs = [
            run_with(Some(30), Some(10)),
            run_with(Some(12), Some(2)),
            run_with(None, None),
            run_with(Some(50), Some(30)),
        ];
        let s = SwitchSummary::of(&runs).unwrap();
        assert_eq!((s.pairs, s.followed, s.within), (4, 3, 0));
        assert_eq!((s.median, s.max), (Some(30.0), Some(50)));
        assert_eq!((s.within_from_onset, s.median_from_onset), (2, Some(10.0)));
        assert!(SwitchSummary::of(&[]).is_none());
    }

    #[test]
    fn the_second_take_goes_on_from_where_the_first_ends() {
        use crate::fixtures::parametric::{Activity, take};
        let a = take(Activity::WaveLeftHand, 0, 2.0, 1).unwrap();
        let mut b = take(Activity::RaiseArms, 1, 2.0, 1).unwrap();
        for f in b.motion.values.chunks_exact_mut(b.motion.num_channels) {
            f[0] += 50.0;
            f[1] += 3.0;
        }
        let a = head(&a, 1.0, usize::MAX);
        assert_eq!(
            a.motion.num_frames(),
            (1.0 / a.motion.frame_time).round() as usize
        );
        assert_eq!(head(&a, 1.0, 7).motion.num_frames(), 7);
        let up_before = b.motion.frame(0)[1];
        continue_from(&a, &mut b, Axis::Y).unwrap();
        let last = a.motion.frame(a.motion.num_frames() - 1);
        assert!((b.motion.frame(0)[0] - last[0]).abs() < 1e-9);
        assert!((b.motion.frame(0)[2] - last[2]).abs() < 1e-9);
        // Height is left alone.
        assert_eq!(b.motion.frame(0)[1], up_before);
    }
}
