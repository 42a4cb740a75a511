//! The tracker on the real Bandai takes: primitives learned from
//! `normal_001..007` of the six arm activities, held-out takes `normal_008..010`
//! rendered as 320x240 silhouettes through the `front` camera (as
//! `primtrack synth` renders them) and tracked with the default settings.
//!
//! `cargo test --release --test track_real -- --nocapture` prints the tables;
//! `-- --ignored --nocapture` adds the comparison without `alternate`.

mod common;

use glam::DVec3;
use primtrack::body::BodyModel;
use primtrack::bvh::{self, Bvh};
use primtrack::camera::{Camera, Preset, View};
use primtrack::eval::metrics::JointSet;
use primtrack::imgproc::Mask;
use primtrack::kinematics::forward_kinematics;
use primtrack::primitives::PrimitiveSet;
use primtrack::render::Renderer;
use primtrack::tracker::{TrackFrame, Tracker, TrackerConfig};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The six arm activities, as the tracking benchmark learns them.
const ACTIVITIES: [&str; 6] = primtrack::fixtures::scene::track::TRACK_ACTIVITIES;
const HELD_OUT: [usize; 3] = [8, 9, 10];
/// One second at the takes' 30 fps.
const SECOND: usize = 30;
/// Cross-fade between files, as `primtrack synth`'s default.
const BLEND: usize = 10;

/// Primitives of the six activities from takes 001..007 (shared by the tests).
fn learned() -> Option<(&'static PrimitiveSet, PathBuf)> {
    static SET: OnceLock<PrimitiveSet> = OnceLock::new();
    let dir = common::data_dir()?;
    let set = SET.get_or_init(|| common::learn_bandai(&dir, &ACTIVITIES, 1..=7));
    Some((set, dir))
}

/// Rendered silhouettes with their ground truth.
struct Rendered {
    masks: Vec<Option<Mask>>,
    activities: Vec<String>,
    joints: Vec<Vec<DVec3>>,
    camera: Camera,
    body: BodyModel,
    /// Joints the errors are measured on.
    scored: JointSet,
}

/// The files played one after another (with `synth`'s cross-fade), rendered
/// at 320x240 through the `front` preset placed by the first frame.
fn render(files: &[PathBuf]) -> Rendered {
    render_from(files, 0.0)
}

/// [`render`] through the preset raised `elevation` degrees (looking at the
/// figure).
fn render_from(files: &[PathBuf], elevation: f64) -> Rendered {
    let takes: Vec<(PathBuf, Bvh)> = files
        .iter()
        .map(|f| (f.clone(), bvh::read(f).unwrap()))
        .collect();
    let seq = primtrack::synth::build_sequence(&takes, BLEND, 1).unwrap();
    let sk = &seq.skeleton;
    let body = BodyModel::new(sk);
    let p0 = forward_kinematics(sk, &seq.frames[0]);
    let subject = primtrack::camera::subject_of(sk, &body, &p0).unwrap();
    let camera =
        Camera::preset_view(Preset::Front, View::raised(elevation), &subject, 320, 240).unwrap();
    let mut renderer = Renderer::new();
    let (mut masks, mut joints) = (Vec::new(), Vec::new());
    for f in &seq.frames {
        let p = forward_kinematics(sk, f);
        masks.push(Some(renderer.render(&body, &p, &camera).unwrap()));
        joints.push(p.positions);
    }
    Rendered {
        masks,
        activities: seq.activities,
        joints,
        camera,
        body,
        scored: JointSet::of(sk).unwrap(),
    }
}

fn track(set: &PrimitiveSet, r: &Rendered, cfg: &TrackerConfig) -> Vec<TrackFrame> {
    let mut t = Tracker::new(set.clone(), r.body.clone(), r.camera, cfg.clone()).unwrap();
    r.masks
        .iter()
        .map(|m| t.process(m.as_ref()).unwrap())
        .collect()
}

/// Figures of one tracked take, over its frames after the first second.
#[derive(Debug, Clone, Copy, Default)]
struct Score {
    frames: usize,
    /// Frames the answer (the motion model, online) got right.
    right: usize,
    right_a: usize,
    right_b: usize,
    joint_cm: f64,
    procrustes_cm: f64,
    /// Frames on which the answer chose each primitive.
    chosen: [usize; ACTIVITIES.len()],
}

impl Score {
    fn add(&mut self, o: &Score) {
        self.frames += o.frames;
        self.right += o.right;
        self.right_a += o.right_a;
        self.right_b += o.right_b;
        self.joint_cm += o.joint_cm;
        self.procrustes_cm += o.procrustes_cm;
        for (a, b) in self.chosen.iter_mut().zip(o.chosen) {
            *a += b;
        }
    }
    fn acc(&self) -> f64 {
        self.right as f64 / self.frames as f64
    }
    fn acc_a(&self) -> f64 {
        self.right_a as f64 / self.frames as f64
    }
    fn acc_b(&self) -> f64 {
        self.right_b as f64 / self.frames as f64
    }
    fn joint(&self) -> f64 {
        self.joint_cm / self.frames as f64
    }
    fn procrustes(&self) -> f64 {
        self.procrustes_cm / self.frames as f64
    }
}

fn score(r: &Rendered, out: &[TrackFrame], activities: &[String]) -> Score {
    let js = &r.scored;
    let mut s = Score::default();
    for (i, o) in out.iter().enumerate().skip(SECOND) {
        s.frames += 1;
        let truth = &r.activities[i];
        let is = |k: Option<usize>| k.is_some_and(|k| &activities[k] == truth);
        s.right += is(o.activity.activity) as usize;
        s.right_a += is(o.activity.likelihood_activity) as usize;
        s.right_b += is(o.activity.progress_activity) as usize;
        if let Some(k) = o.activity.activity {
            s.chosen[k] += 1;
        }
        let e = o
            .estimate
            .as_ref()
            .unwrap_or_else(|| panic!("frame {i}: person lost"));
        s.joint_cm += js.root_relative(&r.joints[i], &e.joints);
        s.procrustes_cm += js.procrustes(&r.joints[i], &e.joints);
    }
    s
}

/// Scores per activity (summed over its held-out takes), one run per take.
fn held_out(set: &PrimitiveSet, dir: &Path, cfg: &TrackerConfig) -> Vec<Score> {
    let runs: Vec<(usize, usize)> = (0..ACTIVITIES.len())
        .flat_map(|a| HELD_OUT.map(|t| (a, t)))
        .collect();
    let names: Vec<String> = set
        .primitives
        .iter()
        .map(|p| p.activity().to_string())
        .collect();
    let scores: Vec<(usize, Score)> = runs
        .par_iter()
        .map(|&(a, t)| {
            let r = render(&[common::bandai_take(dir, ACTIVITIES[a], t)]);
            (a, score(&r, &track(set, &r, cfg), &names))
        })
        .collect();
    let mut per = vec![Score::default(); ACTIVITIES.len()];
    for (a, s) in &scores {
        per[*a].add(s);
    }
    per
}

fn print_table(title: &str, per: &[Score]) -> Score {
    println!("\n{title}");
    println!(
        "{:<22} {:>6} {:>8} {:>8} {:>8} {:>10} {:>14}   the answer chose (frames, in the order of the rows)",
        "activity", "frames", "answer", "acc (a)", "acc (b)", "joint cm", "procrustes cm"
    );
    let mut all = Score::default();
    for (a, s) in ACTIVITIES.iter().zip(per) {
        all.add(s);
        println!(
            "{a:<22} {:>6} {:>7.1}% {:>7.1}% {:>7.1}% {:>10.2} {:>14.2}   {:?}",
            s.frames,
            100.0 * s.acc(),
            100.0 * s.acc_a(),
            100.0 * s.acc_b(),
            s.joint(),
            s.procrustes(),
            s.chosen
        );
    }
    println!(
        "{:<22} {:>6} {:>7.1}% {:>7.1}% {:>7.1}% {:>10.2} {:>14.2}",
        "all",
        all.frames,
        100.0 * all.acc(),
        100.0 * all.acc_a(),
        100.0 * all.acc_b(),
        all.joint(),
        all.procrustes()
    );
    all
}

#[test]
fn held_out_takes_one_per_run() {
    let Some((set, dir)) = learned() else { return };
    let per = held_out(set, &dir, &TrackerConfig::default());
    let all = print_table(
        "held-out takes normal_008..010, 320x240 front, default TrackerConfig, after the first second",
        &per,
    );
    // Thresholds the tracker reaches (see the printed table): the answer at
    // 90% or more for every activity, as the tracker's issue asks.
    for (a, s) in ACTIVITIES.iter().zip(&per) {
        assert!(s.frames >= 60, "{a}: {} frames", s.frames);
        assert!(s.acc() >= 0.9, "{a}: the answer {}", s.acc());
        assert!(s.joint() < 3.0, "{a}: joint error {} cm", s.joint());
        // wave-both-hands measures 2.53 cm since waves are learned as
        // cycles (1.87 before): its filter follows a cycle's fast pace less
        // closely.
        assert!(s.procrustes() < 2.7, "{a}: {} cm", s.procrustes());
    }
    assert!(all.acc() >= 0.93, "the answer {}", all.acc());
    assert!(all.joint() < 2.5, "mean joint error {} cm", all.joint());
}

/// Regression: each primitive's trajectories start at its own heading, so
/// without the tracker's per-primitive turn the raise-up-right-hand
/// primitive faced away from the camera and rendered the mirror image of
/// its motion (a left-hand raise).
#[test]
fn every_primitive_decodes_facing_the_same_way() {
    let Some((set, dir)) = learned() else { return };
    let r = render(&[common::bandai_take(&dir, ACTIVITIES[0], 8)]);
    let t = Tracker::new(
        set.clone(),
        r.body.clone(),
        r.camera,
        TrackerConfig::default(),
    )
    .unwrap();
    let sk = t.skeleton();
    let facing = |k: usize| {
        let p = &set.primitives[k];
        let mut f = vec![0.0; sk.num_channels()];
        t.decode(k, &vec![0.0; p.dims()], &mut f);
        primtrack::body::facing(sk, &forward_kinematics(sk, &f), DVec3::Y).unwrap()
    };
    let f0 = facing(0);
    for (k, name) in ACTIVITIES.iter().enumerate() {
        let a = primtrack::tracker::placement::signed_angle(f0, facing(k), DVec3::Y);
        assert!(
            a.abs() < 30f64.to_radians(),
            "{name}: faces {} degrees off",
            a.to_degrees()
        );
    }
    // The primitives do start at different headings (else this test could
    // not fail).
    let h: Vec<f64> = set
        .primitives
        .iter()
        .map(|p| p.provenance().start_heading)
        .collect();
    assert!(h.iter().any(|x| (x - h[0]).abs() > 1.0), "{h:?}");
}

#[test]
#[ignore = "report only: runs the held-out takes again without `alternate`"]
fn held_out_takes_without_alternate() {
    let Some((set, dir)) = learned() else { return };
    let cfg = TrackerConfig {
        alternate: false,
        ..TrackerConfig::default()
    };
    let per = held_out(set, &dir, &cfg);
    print_table("the same without `alternate`", &per);
}

#[test]
fn follows_changes_and_survives_a_gap() {
    let Some((set, dir)) = learned() else { return };
    let files = [
        common::bandai_take(&dir, "wave-left-hand", 8),
        common::bandai_take(&dir, "raise-up-right-hand", 8),
        common::bandai_take(&dir, "wave-both-hands", 8),
    ];
    let mut r = render(&files);
    let names: Vec<String> = set
        .primitives
        .iter()
        .map(|p| p.activity().to_string())
        .collect();
    let changes: Vec<usize> = (1..r.activities.len())
        .filter(|&i| r.activities[i] != r.activities[i - 1])
        .collect();
    assert_eq!(changes.len(), 2);
    // The person leaves for 10 frames in the middle of the last activity.
    let gap_start = (changes[1] + r.activities.len()) / 2;
    let gap = gap_start..gap_start + 10;
    for m in &mut r.masks[gap.clone()] {
        *m = None;
    }
    let out = track(set, &r, &TrackerConfig::default());
    let recognized = |i: usize, k: Option<usize>| k.is_some_and(|k| names[k] == r.activities[i]);
    println!("\nthree activities in a row ({} frames)", out.len());
    println!(
        "{:<44} {:>6} {:>14} {:>14}",
        "change", "frame", "delay", "delay (b)"
    );
    let delay = |from: usize, b: bool| {
        (from..out.len()).find(|&i| {
            let a = &out[i].activity;
            recognized(i, if b { a.progress_activity } else { a.activity })
        })
    };
    let show = |d: Option<usize>, from: usize| match d {
        Some(i) => format!("{} frames", i - from),
        None => "never".to_string(),
    };
    let mut delays_a = Vec::new();
    for &c in &changes {
        let (da, db) = (delay(c, false), delay(c, true));
        println!(
            "{:<44} {c:>6} {:>14} {:>14}",
            format!("{} -> {}", r.activities[c - 1], r.activities[c]),
            show(da, c),
            show(db, c)
        );
        delays_a.push(da.map(|i| i - c));
    }
    for o in &out[gap.clone()] {
        assert!(o.estimate.is_none());
        assert_eq!(o.activity.activity, None);
    }
    let back = delay(gap.end, false);
    let after: Vec<usize> = (gap.end..out.len()).collect();
    let right_after = after
        .iter()
        .filter(|&&i| recognized(i, out[i].activity.activity))
        .count();
    println!(
        "{:<44} {:>6} {:>14} {:>14}",
        format!("10 empty frames, back to {}", r.activities[gap.end]),
        gap.end,
        show(back, gap.end),
        show(delay(gap.end, true), gap.end)
    );
    println!(
        "after the gap: the answer right on {right_after} of {} frames",
        after.len()
    );
    // Thresholds reached (see the printed table): every change within two
    // and a half seconds, and the activity back at once after the gap. A
    // wave starts by raising the arms, which is a raise until the swinging
    // shows, and the rhythm that gives the swinging away needs a second or
    // two of it: measured 17 frames from a wave to a raise, 60 from a raise
    // to a two-handed wave (38 before the motion model heard rhythm).
    for (c, d) in changes.iter().zip(&delays_a) {
        assert!(
            d.is_some_and(|d| d <= SECOND * 5 / 2),
            "change at {c}: {d:?}"
        );
    }
    assert!(back.is_some_and(|d| d - gap.end <= SECOND), "{back:?}");
    assert!(
        right_after * 100 >= after.len() * 85,
        "{right_after} of {}",
        after.len()
    );
}

#[test]
fn the_camera_is_estimated_within_5_degrees_on_held_out_takes() {
    let Some((set, dir)) = learned() else {
        return;
    };
    let cfg = TrackerConfig::default();
    for (activity, take, truth) in [
        ("wave-left-hand", 8, 25.0),
        ("raise-up-right-hand", 9, 25.0),
        ("wave-both-hands", 10, 0.0),
    ] {
        let file = common::bandai_take(&dir, activity, take);
        let r = render_from(std::slice::from_ref(&file), truth);
        let masks: Vec<Mask> = r.masks.iter().flatten().cloned().collect();
        // The tracker's candidates are placed by the same first frame as the
        // rendering camera, as `eval` places them.
        let first = bvh::read(&file).unwrap();
        let pose = forward_kinematics(&first.skeleton, first.motion.frame(0));
        let subject = primtrack::camera::subject_of(&first.skeleton, &r.body, &pose).unwrap();
        let camera_at =
            |e: f64| Camera::preset_view(Preset::Front, View::raised(e), &subject, 320, 240);
        let est = primtrack::tracker::estimate_camera(
            set,
            &r.body,
            &cfg,
            &camera_at,
            &masks,
            &primtrack::tracker::CameraSearch::default(),
        )
        .unwrap();
        let up = DVec3::Y;
        let error = est.camera.pitch_deg(up) - r.camera.pitch_deg(up);
        eprintln!(
            "{}: rendered from {truth} degrees, estimated {} (pitch off by {error:.1})",
            file.display(),
            est.elevation_deg
        );
        assert!(error.abs() <= 5.0, "{:?}", est.tried);
    }
}

#[test]
fn a_walker_who_leaves_the_image_and_comes_back_is_picked_up_again() {
    let Some(dir) = common::data_dir() else {
        return;
    };
    let set = common::learn_bandai(&dir, &["walk"], 1..=7);
    let b = bvh::read(common::bandai_take(&dir, "walk", 8)).unwrap();
    let sk = &b.skeleton;
    let body = BodyModel::new(sk);
    // Across a side camera's view and out of it, back the same way, and
    // standing where the take started for two seconds.
    let mut frames: Vec<Vec<f64>> = b.motion.frames().map(|f| f.to_vec()).collect();
    let back: Vec<Vec<f64>> = frames.iter().rev().cloned().collect();
    frames.extend(back);
    frames.extend(std::iter::repeat_n(frames[0].clone(), 2 * SECOND));
    let p0 = forward_kinematics(sk, &frames[0]);
    let subject = primtrack::camera::subject_of(sk, &body, &p0).unwrap();
    let camera = Camera::preset(Preset::Side, &subject, 320, 240).unwrap();
    let hips = sk.joints.iter().position(|j| j.name == "Hips").unwrap();
    let mut renderer = Renderer::new();
    let mut tracker =
        Tracker::new(set.clone(), body.clone(), camera, TrackerConfig::default()).unwrap();
    let (mut gone, mut seen_again, mut near) = (0, 0, 0);
    let mut was_gone = false;
    let mut back_in_view = 0;
    for (i, f) in frames.iter().enumerate() {
        let truth = forward_kinematics(sk, f);
        let mask = renderer.render(&body, &truth, &camera).unwrap();
        let out = tracker.process(Some(&mask)).unwrap();
        let whole = mask.count() > 500
            && (0..mask.height).all(|y| mask.get(0, y) == 0 && mask.get(mask.width - 1, y) == 0);
        if mask.count() == 0 {
            gone += 1;
            was_gone = true;
            assert!(
                out.estimate.is_none(),
                "frame {i}: a person tracked in an empty image"
            );
            continue;
        }
        back_in_view = if was_gone && whole {
            back_in_view + 1
        } else {
            0
        };
        // Scored once the walker has been wholly back in view for a second.
        if back_in_view > SECOND {
            let e = out.estimate.as_ref().expect("a tracked person");
            let at = |p: DVec3| camera.project(p).unwrap();
            let off = (at(e.joints[hips]) - at(truth.positions[hips])).length();
            let rows: Vec<usize> = (0..mask.height)
                .filter(|&y| (0..mask.width).any(|x| mask.get(x, y) != 0))
                .collect();
            let tall = rows.last().unwrap() - rows[0] + 1;
            seen_again += 1;
            near += (off < 0.1 * tall as f64) as usize;
        }
    }
    println!(
        "walker out of the image for {gone} frames; back: hips within 10% on {near} of {seen_again}"
    );
    assert!(gone >= SECOND, "the walker left for {gone} frames only");
    assert!(
        seen_again >= SECOND,
        "back in view on {seen_again} frames only"
    );
    assert!(
        near * 10 >= seen_again * 9,
        "hips within 10% of the figure's height on {near} of {seen_again} frames"
    );
}
