//! End-to-end: primitives learned from built-in parametric takes, a
//! multi-activity sequence of other takes rendered through a front camera,
//! tracked; checked against the rendering's ground truth.

use super::*;
use crate::fixtures::parametric::{Activity, take};
use crate::primitives::{LearnConfig, learn_set};
use crate::synth::build_sequence;
use std::path::PathBuf;

const ACTS: [Activity; 3] = [
    Activity::WaveLeftHand,
    Activity::RaiseArms,
    Activity::WaveRightHand,
];

fn primitives() -> PrimitiveSet {
    let takes = crate::fixtures::parametric::learning_takes(&ACTS, 4, 5.0, 11).unwrap();
    learn_set(&takes, &LearnConfig::default()).unwrap()
}

struct Scenario {
    masks: Vec<Option<Mask>>,
    truth: Vec<Option<(String, Vec<DVec3>)>>,
    camera: Camera,
    body: BodyModel,
}

fn scenario(gap: bool) -> Scenario {
    let takes: Vec<(PathBuf, crate::bvh::Bvh)> = ACTS
        .iter()
        .enumerate()
        .map(|(i, &a)| {
            (
                PathBuf::from(format!("{}_test.bvh", a.name())),
                take(a, 100 + i as u64, 3.0, 11).unwrap(),
            )
        })
        .collect();
    let seq = build_sequence(&takes, 5, 1).unwrap();
    let body = BodyModel::new(&seq.skeleton);
    let p0 = crate::kinematics::forward_kinematics(&seq.skeleton, &seq.frames[0]);
    let subject = crate::camera::subject_of(&seq.skeleton, &body, &p0).unwrap();
    let camera = Camera::preset(crate::camera::Preset::Front, &subject, 160, 120).unwrap();
    let mut renderer = Renderer::new();
    let mut masks = Vec::new();
    let mut truth = Vec::new();
    for (i, (f, a)) in seq.frames.iter().zip(&seq.activities).enumerate() {
        if gap && (130..140).contains(&i) {
            masks.push(None);
            truth.push(None);
            continue;
        }
        let p = crate::kinematics::forward_kinematics(&seq.skeleton, f);
        masks.push(Some(renderer.render(&body, &p, &camera).unwrap()));
        truth.push(Some((a.clone(), p.positions)));
    }
    Scenario {
        masks,
        truth,
        camera,
        body,
    }
}

impl Scenario {
    /// The first `n` frames only.
    fn first(self, n: usize) -> Scenario {
        Scenario {
            masks: self.masks[..n].to_vec(),
            truth: self.truth[..n].to_vec(),
            ..self
        }
    }
}

fn config() -> TrackerConfig {
    let mut c = TrackerConfig::default();
    c.filter.particles = 40;
    c.seed = 3;
    c
}

fn run(s: &Scenario, cfg: TrackerConfig) -> Vec<TrackFrame> {
    run_with(s, cfg, primitives())
}

fn run_with(s: &Scenario, cfg: TrackerConfig, set: PrimitiveSet) -> Vec<TrackFrame> {
    let mut t = Tracker::new(set, s.body.clone(), s.camera, cfg).unwrap();
    s.masks
        .iter()
        .map(|m| t.process(m.as_ref()).unwrap())
        .collect()
}

/// Mean root-relative joint error (world units) over frames with a person.
fn joint_error(s: &Scenario, out: &[TrackFrame]) -> f64 {
    lagged_error(s, out, 0)
}

/// [`joint_error`] of a "tracker" that answers the first true pose on every
/// frame: what a tracker that does not follow the motion scores.
fn frozen_error(s: &Scenario) -> f64 {
    let first = s.truth.iter().flatten().next().map(|(_, j)| j.clone());
    let Some(first) = first else { return 0.0 };
    let (mut sum, mut n) = (0.0, 0usize);
    for (_, truth) in s.truth.iter().flatten() {
        for (a, b) in truth.iter().zip(&first) {
            sum += ((*a - truth[0]) - (*b - first[0])).length();
            n += 1;
        }
    }
    sum / n as f64
}

#[test]
fn recognizes_activities_and_follows_the_pose() {
    let s = scenario(false);
    let out = run(&s, config());
    let names: Vec<String> = ACTS.iter().map(|a| a.name().to_string()).collect();
    // The answer (motion model) and method (a), after the first second (30
    // frames) of each activity.
    let (mut right, mut right_a, mut total) = (0, 0, 0);
    for (i, (o, t)) in out.iter().zip(&s.truth).enumerate() {
        let Some((act, _)) = t else { continue };
        if i % 90 < 30 {
            continue;
        }
        total += 1;
        right += (o.activity.activity.map(|k| &names[k]) == Some(act)) as usize;
        right_a += (o.activity.likelihood_activity.map(|k| &names[k]) == Some(act)) as usize;
    }
    let acc = right as f64 / total as f64;
    let acc_a = right_a as f64 / total as f64;
    let err = joint_error(&s, &out);
    assert!(
        acc >= 0.9,
        "motion model accuracy {acc} (method (a) {acc_a})"
    );
    assert!(acc_a >= 0.9, "method (a) accuracy {acc_a}");
    // Measured 2.7 cm; answering the first pose throughout scores 7.7 cm.
    let frozen = frozen_error(&s);
    assert!(
        err < 3.5 && err < 0.5 * frozen,
        "mean root-relative joint error {err} cm (first pose throughout: {frozen} cm)"
    );
}

#[test]
fn same_seed_same_output_whatever_the_threads() {
    let s = scenario(false).first(40);
    // Primitives are learned once: tracking is what must not depend on the
    // thread count.
    let set = primitives();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| run_with(&s, config(), set.clone()));
    let four = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .unwrap()
        .install(|| run_with(&s, config(), set.clone()));
    assert_eq!(one, four);
    let mut other = config();
    other.seed = 4;
    assert_ne!(run(&s, other), one);
}

#[test]
fn survives_frames_with_nobody() {
    let s = scenario(true);
    let out = run(&s, config());
    for o in &out[130..140] {
        assert!(o.estimate.is_none());
        assert_eq!(o.activity.activity, None);
    }
    // Frames 140.. are raise-arms (until 180): recognized again within a second.
    let names: Vec<String> = ACTS.iter().map(|a| a.name().to_string()).collect();
    let back = out[150..180]
        .iter()
        .filter(|o| o.activity.activity.map(|k| names[k].as_str()) == Some("raise-arms"))
        .count();
    assert!(
        back >= 25,
        "raise-arms recognized on {back} of 30 frames after the gap"
    );
}

#[test]
fn learning_does_not_depend_on_the_thread_count() {
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let a = pool(1).install(primitives);
    let b = pool(3).install(primitives);
    for (p, q) in a.primitives.iter().zip(&b.primitives) {
        assert_eq!(p.points(), q.points());
        assert_eq!(p.basis(), q.basis());
    }
}

#[test]
fn each_primitive_shows_its_side_through_the_camera() {
    // Rendered through a front camera, the two one-hand waves change the
    // silhouette on opposite sides of the person, the raise of both arms on
    // both.
    let s = scenario(false);
    let mut cfg = TrackerConfig::default();
    cfg.activity.motion.laterality_weight = 3.0;
    let t = Tracker::new(primitives(), s.body.clone(), s.camera, cfg).unwrap();
    let b = t.balances();
    let takes: Vec<usize> = t.primitives().iter().map(|p| p.takes().len()).collect();
    assert_eq!(b.iter().map(Vec::len).collect::<Vec<_>>(), takes);
    let (left, raise, right) = (&b[0], &b[1], &b[2]);
    for (l, r) in left.iter().zip(right) {
        assert!(l.abs() > 0.3 && r.abs() > 0.3, "{b:?}");
        assert!(l * r < 0.0 && l * left[0] > 0.0, "{b:?}");
    }
    assert!(raise.iter().all(|x| x.abs() < 0.15), "{b:?}");
    // Without laterality the model keeps its joints' own balances, of the
    // same signs.
    let mut off = TrackerConfig::default();
    off.activity.motion.laterality_weight = 0.0;
    let own = Tracker::new(primitives(), s.body, s.camera, off)
        .unwrap()
        .balances();
    assert_ne!(own, b);
    for (x, y) in own.iter().flatten().zip(b.iter().flatten()) {
        assert!(x * y >= 0.0 || x.abs() < 0.15, "{own:?} against {b:?}");
    }
}

#[test]
fn a_budget_shares_out_only_a_bank_larger_than_it() {
    let s = scenario(false).first(20);
    let set = primitives();
    let with = |budget| TrackerConfig { budget, ..config() };
    // Three primitives of 40 particles: a budget of 120 or more is never
    // reached, so the output is that of no budget at all.
    let unbudgeted = run_with(&s, with(None), set.clone());
    for total in [120, 800] {
        let b = Some(ParticleBudget { total, floor: 20 });
        assert_eq!(
            run_with(&s, with(b), set.clone()),
            unbudgeted,
            "budget {total}"
        );
    }
    // A smaller budget holds the bank to it, every filter keeping its floor.
    let b = ParticleBudget {
        total: 90,
        floor: 20,
    };
    let mut t = Tracker::new(set, s.body.clone(), s.camera, with(Some(b))).unwrap();
    for m in &s.masks {
        t.process(m.as_ref()).unwrap();
        assert_eq!(t.bank().total_len(), 90);
        assert!(t.bank().filters().iter().all(|f| f.len() >= 20));
    }
    let lens: Vec<usize> = t.bank().filters().iter().map(|f| f.len()).collect();
    assert!(
        lens.iter().any(|&n| n != 30),
        "shared by the posterior: {lens:?}"
    );
}

#[test]
fn specks_apart_from_the_person_change_nothing() {
    let s = scenario(false).first(90);
    // Isolated foreground pixels on a grid, each at least three pixels from
    // the figure: what a poor background model leaves behind.
    let speckle = |m: &Mask| {
        let mut out = m.clone();
        let (w, h) = (m.width as i64, m.height as i64);
        for y in (1..h - 1).step_by(6) {
            for x in (1..w - 1).step_by(6) {
                let near = (-3..=3).any(|dy: i64| {
                    (-3..=3).any(|dx: i64| {
                        let (xx, yy) = (x + dx, y + dy);
                        xx >= 0
                            && yy >= 0
                            && xx < w
                            && yy < h
                            && m.get(xx as usize, yy as usize) != 0
                    })
                });
                if !near {
                    out.data[(y * w + x) as usize] = 1;
                }
            }
        }
        out
    };
    let clean = run(&s, config());
    let noisy = Scenario {
        masks: s.masks.iter().map(|m| m.as_ref().map(speckle)).collect(),
        ..s
    };
    // The person is exactly the clean figure, so nothing changes.
    let out = run(&noisy, config());
    for (a, b) in out.iter().zip(&clean) {
        let (ea, eb) = (a.estimate.as_ref().unwrap(), b.estimate.as_ref().unwrap());
        assert_eq!(ea.joints, eb.joints, "frame {}", a.frame);
        assert_eq!(ea.fit, eb.fit, "frame {}", a.frame);
        assert_eq!(
            a.activity.probabilities, b.activity.probabilities,
            "frame {}",
            a.frame
        );
    }
    // Tracking every pixel, the specks cost the fit and the answer.
    let whole = run(
        &noisy,
        TrackerConfig {
            largest_component: false,
            ..config()
        },
    );
    let default_fit = crate::activity::phase::PhaseConfig::default()
        .unknown_fit
        .unwrap();
    let poor = whole
        .iter()
        .filter(|o| o.estimate.as_ref().unwrap().fit > default_fit)
        .count();
    let unknown: f64 = whole.iter().map(|o| o.activity.unknown).sum::<f64>() / whole.len() as f64;
    assert!(
        poor > whole.len() / 2,
        "the fit is poor on {poor} of {} frames",
        whole.len()
    );
    assert!(unknown > 0.5, "mean unknown {unknown}");
}

#[test]
fn primitives_whose_figure_travels_get_the_travelling_spread() {
    // The parametric takes stand in place; the raises are moved along x at
    // 80 units a second, as a walker carries a pose across the floor.
    const SPEED: f64 = 80.0;
    let mut takes = crate::fixtures::parametric::learning_takes(&ACTS, 4, 5.0, 11).unwrap();
    let hips = crate::fixtures::parametric::skeleton()
        .joint_index("Hips")
        .unwrap();
    for t in takes.iter_mut().filter(|t| t.activity == "raise-arms") {
        let x = t.bvh.skeleton.joints[hips].first_channel;
        let (n, dt) = (t.bvh.motion.num_channels, t.bvh.motion.frame_time);
        for (f, frame) in t.bvh.motion.values.chunks_exact_mut(n).enumerate() {
            frame[x] += SPEED * dt * f as f64;
        }
    }
    let set = learn_set(&takes, &LearnConfig::default()).unwrap();
    let sk = set.skeleton().unwrap().clone();
    for p in &set.primitives {
        let up = p.provenance().up;
        let height = crate::kinematics::figure_height(&sk, &p.mean_frame(), up);
        let speed = p.travel_speed().unwrap();
        if p.activity() == "raise-arms" {
            let want = SPEED / height;
            assert!(
                (speed - want).abs() < 0.05 * want,
                "{speed} heights/s against {want}"
            );
        } else {
            assert!(speed < 0.1 * TRAVEL_SPEED, "{}: {speed}", p.activity());
        }
    }
    let s = scenario(false);
    let mut cfg = config();
    cfg.filter.motion.cross_scale = 2.0;
    cfg.travelling_cross_scale = 0.7;
    cfg.positioning.depth_prior = 5.0;
    cfg.positioning.pre_place = placement::PrePlace::Moving;
    let names: Vec<String> = set
        .primitives
        .iter()
        .map(|p| p.activity().to_string())
        .collect();
    let t = Tracker::new(set, s.body.clone(), s.camera, cfg).unwrap();
    for (f, name) in t.bank.filters().iter().zip(&names) {
        let want = if name == "raise-arms" { 0.7 } else { 2.0 };
        assert_eq!(f.config().motion.cross_scale, want, "{name}");
    }
    // Rendered in place, the takes would not show the travel: no reach.
    assert!(t.config.activity.motion.reach_weight > 0.0);
    assert!(t.reaches.is_empty());
    // A walker's depth changes: no depth prior either, where a standing
    // set has one.
    assert!(!t.depth_prior_on);
    // A walker has moved since the last frame: its last pose is placed
    // before the weighing, where a standing figure's is not (until it
    // moves).
    assert!(t.pre_place);
    let standing = Tracker::new(primitives(), s.body.clone(), s.camera, t.config.clone()).unwrap();
    assert!(standing.depth_prior_on);
    assert!(!standing.pre_place);
    let mut fixed = t.config.clone();
    fixed.alternate = false;
    let fixed = Tracker::new(primitives(), s.body.clone(), s.camera, fixed).unwrap();
    assert!(fixed.pre_place, "the placement must move once a frame");
}

/// Mean over frames of the root-relative joint error between the tracked
/// pose of frame `i + lag` and the true pose of frame `i`.
fn lagged_error(s: &Scenario, out: &[TrackFrame], lag: usize) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for (t, o) in s.truth.iter().zip(&out[lag..]) {
        let (Some((_, truth)), Some(e)) = (t, &o.estimate) else {
            continue;
        };
        let (r0, r1) = (truth[0], e.joints[0]);
        for (a, b) in truth.iter().zip(&e.joints) {
            sum += ((*a - r0) - (*b - r1)).length();
            n += 1;
        }
    }
    sum / n as f64
}

#[test]
fn a_standing_figure_is_weighed_where_it_stood_and_its_pose_does_not_lag() {
    let s = scenario(false);
    let mut cfg = config();
    cfg.positioning.pre_place = placement::PrePlace::Always;
    let searched = run(&s, cfg.clone());
    cfg.positioning.pre_place = placement::PrePlace::Moving;
    let held = run(&s, cfg);
    let (s0, s1) = (
        lagged_error(&s, &searched, 0),
        lagged_error(&s, &searched, 1),
    );
    let (h0, h1) = (lagged_error(&s, &held, 0), lagged_error(&s, &held, 1));
    // Placing the last pose first, the tracked pose is nearer the truth a
    // frame before than the truth of its own frame.
    assert!(s1 < s0, "placed first: {s0} on time, {s1} a frame late");
    assert!(h0 < h1, "weighed in place: {h0} on time, {h1} a frame late");
    assert!(h0 < s0, "weighed in place {h0}, placed first {s0}");
}

/// `masks` with a leg that kicks out sideways every other `period` frames:
/// a block beside the feet, 0.35 of the figure's height tall and 0.3 wide,
/// joined to the lowest row's foreground.
fn stepping(masks: &[Option<Mask>], period: usize) -> Vec<Option<Mask>> {
    masks
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let mut m = m.clone()?;
            if (i / period) % 2 == 1 {
                let (top, end) = placement::moments(&m).unwrap().rows;
                let bottom = end - 1;
                let h = (bottom - top) as f64;
                let row = &m.data[bottom * m.width..(bottom + 1) * m.width];
                let right = row.iter().rposition(|&v| v != 0).unwrap();
                let (w, d) = ((0.3 * h) as usize, (0.35 * h) as usize);
                for y in bottom - d..=bottom {
                    for x in right..(right + w).min(m.width) {
                        m.data[y * m.width + x] = 1;
                    }
                }
            }
            Some(m)
        })
        .collect()
}

/// Share of the frames after the first 40 (once the cues' windows are
/// full) for which `f` holds.
fn share(out: &[TrackFrame], f: &dyn Fn(&TrackFrame) -> bool) -> f64 {
    let late = &out[40..];
    late.iter().filter(|o| f(o)).count() as f64 / late.len() as f64
}

#[test]
fn change_where_no_primitive_moves_is_unexplained_and_unknown() {
    let s = scenario(false).first(90);
    let cfg = config();
    let t = Tracker::new(primitives(), s.body.clone(), s.camera, cfg.clone()).unwrap();
    // Every primitive reaches its arms' cells, none the legs'.
    assert_eq!(t.reaches.len(), ACTS.len());
    for maps in &t.reaches {
        assert!(maps.iter().any(|m| m.iter().any(|&r| r)));
        for m in maps {
            assert!(m[..reach::COLS].iter().all(|&r| !r), "{m:?}");
        }
    }
    let unexplained = |o: &TrackFrame| o.estimate.as_ref().and_then(|e| e.unexplained);
    let plain = run(&s, cfg.clone());
    assert!(share(&plain, &|o| unexplained(o).is_some_and(|u| u < 0.02)) > 0.9);
    assert!(share(&plain, &|o| o.activity.activity.is_none()) < 0.1);
    let steps = Scenario {
        masks: stepping(&s.masks, 6),
        ..s
    };
    let out = run(&steps, cfg);
    let us: Vec<f64> = out[40..].iter().filter_map(unexplained).collect();
    assert!(
        share(&out, &|o| unexplained(o).is_some_and(|u| u > 0.15)) > 0.9,
        "{us:?}"
    );
    let unknown = share(&out, &|o| o.activity.activity.is_none());
    assert!(unknown > 0.8, "{unknown}");
}

/// `masks` moved up by a jump of `0.25` of the figure's height every
/// `period` frames (the height of each jump a half sine), the image's
/// bottom rows left empty.
fn jumping(masks: &[Option<Mask>], period: usize) -> Vec<Option<Mask>> {
    masks
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let m = m.as_ref()?;
            let (top, end) = placement::moments(m).unwrap().rows;
            let h = (end - 1 - top) as f64;
            let phase = std::f64::consts::PI * (i % period) as f64 / period as f64;
            let up = (0.25 * h * phase.sin()).round() as usize;
            let mut out = Mask::new(m.width, m.height);
            for y in up..m.height {
                for x in 0..m.width {
                    out.set(x, y - up, m.get(x, y));
                }
            }
            Some(out)
        })
        .collect()
}

#[test]
fn a_figure_that_jumps_bounces_and_is_unknown() {
    let s = scenario(false).first(90);
    let mut cfg = config();
    // Reach would see the jump too; this is the bounce alone.
    cfg.activity.motion.reach_weight = 0.0;
    let bounce = |o: &TrackFrame| o.estimate.as_ref().and_then(|e| e.bounce);
    let plain = run(&s, cfg.clone());
    assert!(plain[..10].iter().all(|o| bounce(o).is_none()));
    let bs: Vec<f64> = plain[40..].iter().filter_map(bounce).collect();
    assert!(
        share(&plain, &|o| bounce(o).is_some_and(|b| b < 0.03)) > 0.9,
        "{bs:?}"
    );
    assert!(share(&plain, &|o| o.activity.activity.is_none()) < 0.1);
    let jumps = Scenario {
        masks: jumping(&s.masks, 15),
        ..s
    };
    let out = run(&jumps, cfg.clone());
    let bs: Vec<f64> = out[40..].iter().filter_map(bounce).collect();
    assert!(
        share(&out, &|o| bounce(o).is_some_and(|b| b > 0.06)) > 0.9,
        "{bs:?}"
    );
    let unknown = share(&out, &|o| o.activity.activity.is_none());
    assert!(unknown > 0.8, "{unknown}");
    cfg.activity.motion.bounce_weight = 0.0;
    let out = run(&jumps, cfg);
    let unknown = share(&out, &|o| o.activity.activity.is_none());
    assert!(unknown < 0.5, "{unknown}");
}

#[test]
fn a_standing_set_places_a_jumping_figure_first_and_a_standing_one_not() {
    let s = scenario(false).first(90);
    let mut cfg = config();
    cfg.positioning.pre_place = placement::PrePlace::Moving;
    let moved = |masks: &[Option<Mask>]| {
        let mut t = Tracker::new(primitives(), s.body.clone(), s.camera, cfg.clone()).unwrap();
        assert!(!t.pre_place);
        let flags: Vec<bool> = masks
            .iter()
            .map(|m| {
                t.process(m.as_ref()).unwrap();
                t.moved
            })
            .collect();
        flags[40..].iter().filter(|&&m| m).count() as f64 / (flags.len() - 40) as f64
    };
    let standing = moved(&s.masks);
    let jumping = moved(&jumping(&s.masks, 15));
    assert!(
        standing < 0.05,
        "standing figure placed first on {standing}"
    );
    assert!(jumping > 0.9, "jumping figure placed first on {jumping}");
}

#[test]
fn the_stood_depth_follows_the_figure_and_starts_afresh_when_it_returns() {
    let s = scenario(false).first(60);
    let mut cfg = config();
    cfg.positioning.depth_prior = 20.0;
    let fps = cfg.activity.motion.fps;
    let mut t = Tracker::new(primitives(), s.body.clone(), s.camera, cfg).unwrap();
    let mut depths = Vec::new();
    for (i, m) in s.masks.iter().enumerate() {
        let o = t.process(m.as_ref()).unwrap();
        assert_eq!(t.stood_frames, i + 1);
        let e = o.estimate.unwrap();
        depths.push(t.camera.to_camera(e.placement.position).z);
    }
    assert!((t.stood_frames as f64) > STOOD_DEPTH_FREE_S * fps);
    // The average of the log depths, against the truth's root.
    let truth = s.truth[59].as_ref().unwrap().1[0];
    let want = t.camera.to_camera(truth).z;
    let stood = t.stood_depth.unwrap().exp();
    assert!((stood / want - 1.0).abs() < 0.05, "{stood} against {want}");
    let last = depths[depths.len() - 1];
    assert!((last / want - 1.0).abs() < 0.05, "{last} against {want}");
    // The person leaves: the average starts afresh.
    t.process(None).unwrap();
    t.process(s.masks[0].as_ref()).unwrap();
    assert_eq!(t.stood_frames, 1);
}

#[test]
fn the_heading_turns_no_faster_than_the_limit() {
    let s = scenario(false).first(50);
    let turns = |max_turn: f64| -> Vec<f64> {
        let mut cfg = config();
        cfg.positioning.max_turn_deg_per_s = max_turn;
        let headings: Vec<f64> = run(&s, cfg)
            .iter()
            .map(|o| o.estimate.as_ref().unwrap().placement.heading)
            .collect();
        headings.windows(2).map(|w| (w[1] - w[0]).abs()).collect()
    };
    let per_frame = (30.0 / config().activity.motion.fps).to_radians();
    let held = turns(30.0);
    let fastest = held.iter().copied().fold(0.0, f64::max);
    assert!(fastest <= per_frame + 1e-12, "{fastest} > {per_frame}");
    let unheld = turns(0.0);
    let fastest = unheld.iter().copied().fold(0.0, f64::max);
    assert!(
        fastest > per_frame,
        "no turn above the limit to hold: {fastest}"
    );
}

#[test]
fn a_figure_with_its_arms_down_is_acquired_at_its_own_size() {
    // The set's first primitive waves with both hands overhead; the figure
    // stands with its arms at its hips, as a raise begins.
    let acts = [Activity::WaveBothHands, Activity::RaiseArms];
    let takes = crate::fixtures::parametric::learning_takes(&acts, 4, 5.0, 11).unwrap();
    let set = learn_set(&takes, &LearnConfig::default()).unwrap();
    let bvh = take(Activity::RaiseArms, 200, 1.0, 11).unwrap();
    let sk = &bvh.skeleton;
    let body = BodyModel::new(sk);
    let pose = crate::kinematics::forward_kinematics(sk, bvh.motion.frame(0));
    let subject = crate::camera::subject_of(sk, &body, &pose).unwrap();
    let camera = Camera::preset(crate::camera::Preset::Front, &subject, 160, 120).unwrap();
    let mask = Renderer::new().render(&body, &pose, &camera).unwrap();
    let mut t = Tracker::new(set, body, camera, config()).unwrap();
    let e = t.process(Some(&mask)).unwrap().estimate.unwrap();
    // Where the root is in the image, over the figure's height there, and
    // how far along the ray.
    let image = |p: DVec3| camera.project(p).unwrap();
    let truth = pose.positions[0];
    let top = pose
        .positions
        .iter()
        .map(|p| image(*p).y)
        .fold(f64::INFINITY, f64::min);
    let bottom = pose
        .positions
        .iter()
        .map(|p| image(*p).y)
        .fold(0.0, f64::max);
    let off = (image(e.placement.position) - image(truth)).length() / (bottom - top);
    let depth = camera.to_camera(e.placement.position).z / camera.to_camera(truth).z;
    assert!(
        off < 0.03,
        "root {off:.3} of the figure's height from the truth"
    );
    assert!(
        (depth - 1.0).abs() < 0.05,
        "depth {depth:.3} of the truth's"
    );
}

#[test]
fn the_figure_reads_as_facing_the_camera_or_side_on() {
    // A wave seen from the front faces the camera; seen from its left
    // (the side preset) it faces a quarter turn clockwise from the camera,
    // seen from above.
    let bvh = take(Activity::WaveLeftHand, 300, 2.0, 11).unwrap();
    let sk = &bvh.skeleton;
    let body = BodyModel::new(sk);
    let first = crate::kinematics::forward_kinematics(sk, bvh.motion.frame(0));
    let subject = crate::camera::subject_of(sk, &body, &first).unwrap();
    for (preset, want) in [
        (crate::camera::Preset::Front, 0.0),
        (crate::camera::Preset::Side, -std::f64::consts::FRAC_PI_2),
    ] {
        let camera = Camera::preset(preset, &subject, 160, 120).unwrap();
        let mut t = Tracker::new(primitives(), body.clone(), camera, config()).unwrap();
        let mut renderer = Renderer::new();
        let mut read = Vec::new();
        for f in 0..45 {
            let pose = crate::kinematics::forward_kinematics(sk, bvh.motion.frame(f));
            let mask = renderer.render(&body, &pose, &camera).unwrap();
            t.process(Some(&mask)).unwrap();
            let features = t.last_features().unwrap();
            read.push(features[features.len() - 1]);
        }
        // Measured over the last second once half of it is there.
        assert!(
            read[..14].iter().all(|f| f.is_nan()),
            "{preset:?}: {read:?}"
        );
        for f in &read[15..] {
            let off = crate::math::wrap_angle(f - want).abs();
            assert!(off < 0.35, "{preset:?}: facing {f:.2}, want {want:.2}");
        }
    }
}
