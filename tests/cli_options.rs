//! The tuning options of `track`, `learn` and `silhouette`, run as the real
//! binary on small generated input: each option must change the output the
//! way it says it does (or be refused when out of range), not only be
//! accepted. Every run writes to a fresh folder.

mod common;

use common::{ok, primtrack, stderr};
use primtrack::imgproc::{Mask, RgbFrame};
use primtrack::parametric::{Activity, take};
use serde_json::Value;
use std::path::Path;

// ---------------------------------------------------------------- track

/// Seconds of each test take (30 fps): wave-left-hand, then raise-arms.
const TEST_SECONDS: f64 = 2.0;

/// Learns primitives from three takes of each of two activities and renders
/// a two-activity sequence at 120x90.
fn track_setup(dir: &Path) {
    let mut learn = vec!["learn".to_string(), "--out".into(), "prims".into()];
    for a in [Activity::WaveLeftHand, Activity::RaiseArms] {
        for t in 0..3 {
            let name = format!("{}_{t}.bvh", a.name());
            primtrack::bvh::write(&take(a, t, 4.0, 5).unwrap(), dir.join(&name)).unwrap();
            learn.push(name);
        }
        let test = format!("{}_test.bvh", a.name());
        primtrack::bvh::write(&take(a, 50, TEST_SECONDS, 5).unwrap(), dir.join(test)).unwrap();
    }
    let args: Vec<&str> = learn.iter().map(String::as_str).collect();
    ok(&primtrack(&args, dir));
    ok(&primtrack(
        &[
            "synth",
            "wave-left-hand_test.bvh",
            "raise-arms_test.bvh",
            "--size",
            "120x90",
            "--out",
            "seq",
        ],
        dir,
    ));
}

fn track_command<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "track",
        "--primitives",
        "prims",
        "--silhouettes",
        "seq/silhouettes",
        "--camera",
        "seq/camera.json",
        "--out",
        out,
    ];
    if !extra.contains(&"--particles") {
        args.extend_from_slice(&["--particles", "20"]);
    }
    args.extend_from_slice(extra);
    args
}

/// Tracks the sequence into `out` with `extra` options; the frames written.
fn track(dir: &Path, out: &str, extra: &[&str]) -> Vec<Value> {
    ok(&primtrack(&track_command(out, extra), dir));
    std::fs::read_to_string(dir.join(out).join("frames.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// Runs `track` with `extra` expecting a refusal; its error output.
fn track_refused(dir: &Path, out: &str, extra: &[&str]) -> String {
    let o = primtrack(&track_command(out, extra), dir);
    assert!(!o.status.success(), "track {extra:?} was accepted");
    stderr(&o)
}

fn truth(dir: &Path) -> Vec<primtrack::output::jsonl::JointsRecord> {
    primtrack::output::jsonl::read_joints(&dir.join("seq/truth.jsonl")).unwrap()
}

/// Share of frames after the first second whose `key` names the true activity.
fn accuracy(dir: &Path, frames: &[Value], key: &str) -> f64 {
    let t = truth(dir);
    assert_eq!(t.len(), frames.len());
    let scored: Vec<bool> = frames
        .iter()
        .zip(&t)
        .skip(30)
        .map(|(f, t)| f[key].as_str() == t.activity.as_deref())
        .collect();
    scored.iter().filter(|&&r| r).count() as f64 / scored.len() as f64
}

/// Mean root-relative joint error (cm) over frames with a tracked person.
fn joint_error(dir: &Path, frames: &[Value]) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for (f, t) in frames.iter().zip(truth(dir)) {
        let Some(j) = f["joints"].as_object() else {
            continue;
        };
        let at = |name: &str| {
            let v = &j[name];
            glam::DVec3::new(
                v[0].as_f64().unwrap(),
                v[1].as_f64().unwrap(),
                v[2].as_f64().unwrap(),
            )
        };
        let (root_name, root) = &t.joints[0];
        let tracked_root = at(root_name);
        for (name, p) in &t.joints {
            sum += ((*p - *root) - (at(name) - tracked_root)).length();
            n += 1;
        }
    }
    assert!(n > 0, "no frame with a tracked person");
    sum / n as f64
}

/// How often `key` changes value from one frame to the next.
fn changes(frames: &[Value], key: &str) -> usize {
    frames.windows(2).filter(|w| w[0][key] != w[1][key]).count()
}

/// Mean of the number `key` over the frames.
fn mean(frames: &[Value], key: &str) -> f64 {
    frames.iter().map(|f| f[key].as_f64().unwrap()).sum::<f64>() / frames.len() as f64
}

#[test]
fn track_without_alternation_or_heading_refinement_still_tracks() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    track_setup(d);
    let base = track(d, "base", &[]);
    let base_err = joint_error(d, &base);
    for (out, extra) in [
        ("no-alternate", &["--no-alternate"][..]),
        ("no-refine", &["--refine-heading", "0"][..]),
        ("neither", &["--no-alternate", "--refine-heading", "0"][..]),
    ] {
        let f = track(d, out, extra);
        assert_ne!(f, base, "{extra:?} changed nothing");
        let (acc, err) = (accuracy(d, &f, "activity"), joint_error(d, &f));
        assert!(acc >= 0.8, "{extra:?}: accuracy {acc}");
        assert!(
            err < 4.0 && err < 2.0 * base_err,
            "{extra:?}: joint error {err} cm (default {base_err} cm)"
        );
    }
    assert!(track_refused(d, "bad", &["--refine-heading=-1"]).contains("heading"));
}

#[test]
fn refining_the_arms_moves_the_joints_and_no_answer() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    track_setup(d);
    let base = track(d, "base", &[]);
    let off = track(d, "off", &["--refine-arms", "0"]);
    let mut moved = 0;
    for (a, b) in base.iter().zip(&off) {
        for key in [
            "activity",
            "probabilities",
            "activity_offline",
            "likelihood",
        ] {
            assert_eq!(a[key], b[key], "frame {}: {key}", a["frame"]);
        }
        moved += usize::from(a["joints"] != b["joints"]);
    }
    assert!(moved > base.len() / 2, "joints moved on {moved} frames");
    let (e_on, e_off) = (joint_error(d, &base), joint_error(d, &off));
    // Takes of the primitives' own style: the refinement must not make
    // their joints worse (2.87 against 2.92 cm when written).
    assert!(e_on <= e_off, "refined {e_on} cm, unrefined {e_off} cm");
    assert!(track_refused(d, "bad", &["--refine-arms=101"]).contains("refine-arms"));
    assert!(track_refused(d, "bad", &["--max-turn=-5"]).contains("max-turn"));
}

#[test]
fn track_seed_particles_and_resampling_change_the_draws() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    track_setup(d);
    let a = track(d, "a", &["--seed", "1"]);
    assert_eq!(track(d, "a2", &["--seed", "1"]), a);
    assert_ne!(track(d, "b", &["--seed", "2"]), a);
    let few = track(d, "few", &["--seed", "1", "--particles", "4"]);
    assert_ne!(few, a);
    let sys = track(d, "sys", &["--seed", "1", "--resampling", "systematic"]);
    assert_ne!(sys, a);
    assert!(accuracy(d, &sys, "activity") >= 0.8);
    assert!(joint_error(d, &sys) < 4.0);
    assert!(
        !primtrack(&track_command("bad", &["--resampling", "stratified"]), d)
            .status
            .success()
    );
    track_refused(d, "bad", &["--particles", "0"]);
}

#[test]
fn track_motion_options_steer_the_particles() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    track_setup(d);
    let base = track(d, "base", &[]);
    // Particles that never move along or across their trajectories cannot
    // follow the motion.
    let frozen = track(
        d,
        "frozen",
        &[
            "--step-variance",
            "0",
            "--step-offset",
            "0",
            "--cross-scale",
            "0",
        ],
    );
    // Against the original's narrow spread, which follows the motion the
    // primitives were learned from most closely.
    let narrow = track(d, "narrow", &["--cross-scale", "0.5"]);
    let (e_narrow, e_frozen) = (joint_error(d, &narrow), joint_error(d, &frozen));
    // Measured 3.6 cm against 2.1.
    assert!(
        e_frozen > 1.3 * e_narrow,
        "frozen particles {e_frozen} cm, spread 0.5 {e_narrow} cm"
    );
    assert_ne!(narrow, base, "--cross-scale changed nothing");
    for (out, extra) in [
        ("var", ["--step-variance", "80"]),
        ("off", ["--step-offset", "6"]),
    ] {
        assert_ne!(track(d, out, &extra), base, "{extra:?} changed nothing");
    }
    for extra in [
        &["--step-variance=-1"][..],
        &["--cross-scale=-1"][..],
        &["--travelling-cross-scale=-1"][..],
        &["--step-offset", "NaN"][..],
    ] {
        track_refused(d, "bad", extra);
    }
}

#[test]
fn track_time_constant_smooths_method_a() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    track_setup(d);
    let raw = track(d, "raw", &["--time-constant", "0"]);
    let smooth = track(d, "smooth", &["--time-constant", "30"]);
    // Method (a)'s answer changes at least as often unsmoothed, and the
    // smoothed one follows the change of activity later.
    let key = "likelihood_activity";
    assert!(changes(&raw, key) >= changes(&smooth, key));
    let change = (TEST_SECONDS * 30.0) as usize;
    let follows = |f: &[Value]| {
        (change..f.len())
            .find(|&i| f[i][key] == "raise-arms")
            .unwrap_or(f.len())
    };
    assert!(
        follows(&smooth) > follows(&raw),
        "smoothed {} against {}",
        follows(&smooth),
        follows(&raw)
    );
    track_refused(d, "bad", &["--time-constant=-1"]);
}

#[test]
fn track_min_pixels_decides_who_is_there_and_fps_sets_the_frame_time() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    track_setup(d);
    let seen = track(d, "seen", &["--fps", "10"]);
    assert!(seen.iter().all(|f| f["joints"].is_object()));
    let b = primtrack::bvh::read(d.join("seen/motion.bvh")).unwrap();
    assert!((b.motion.frame_time - 0.1).abs() < 1e-12);
    // More pixels than a 120x90 image holds: nobody on any frame.
    let none = track(d, "none", &["--min-pixels", "20000"]);
    assert_eq!(none.len(), seen.len());
    assert!(
        none.iter()
            .all(|f| f["activity"].is_null() && f.get("joints").is_none_or(Value::is_null))
    );
}

#[test]
fn track_follows_the_largest_component_unless_told_otherwise() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    track_setup(d);
    let clean = track(d, "clean", &[]);
    // A speck in every frame's corner, far from the figure.
    for e in std::fs::read_dir(d.join("seq/silhouettes")).unwrap() {
        let path = e.unwrap().path();
        let mut m = Mask::read(&path).unwrap();
        assert_eq!(m.get(1, 1), 0);
        m.data[m.width + 1] = 1;
        m.write_png(&path).unwrap();
    }
    assert_eq!(track(d, "specks", &[]), clean);
    let whole = track(d, "whole", &["--whole-silhouette"]);
    let differ = whole
        .iter()
        .zip(&clean)
        .filter(|(a, b)| a["outline_distance"] != b["outline_distance"])
        .count();
    assert!(
        differ > clean.len() / 2,
        "{differ} of {} frames changed",
        clean.len()
    );
}

/// Mean over the frames after the first second of the answer's largest
/// primitive probability: how certain the motion model is.
fn certainty(frames: &[Value]) -> f64 {
    let tops: Vec<f64> = frames
        .iter()
        .skip(30)
        .map(|f| {
            f["probabilities"]
                .as_object()
                .unwrap()
                .values()
                .map(|p| p.as_f64().unwrap())
                .fold(0.0, f64::max)
        })
        .collect();
    tops.iter().sum::<f64>() / tops.len() as f64
}

#[test]
fn track_motion_model_options_move_its_answer() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    track_setup(d);
    let base = track(d, "base", &[]);
    let unknown = |f: &[Value]| mean(f, "unknown");
    // "unknown" turned off: never any probability for it.
    let off = track(d, "off", &["--unknown-distance", "0", "--unknown-fit", "0"]);
    assert!(off.iter().all(|f| f["unknown"].as_f64() == Some(0.0)));
    assert!(unknown(&base) > 0.0);
    // The smaller the distance at which unknown explains a pose, the more
    // it gains: the default (0.06) more than 0.12, and 0.005 far more.
    let loose = track(d, "loose", &["--unknown-distance", "0.12"]);
    let tight = track(d, "tight", &["--unknown-distance", "0.005"]);
    assert!(
        unknown(&base) > unknown(&loose),
        "{} against {}",
        unknown(&base),
        unknown(&loose)
    );
    assert!(
        unknown(&tight) > 5.0 * unknown(&loose),
        "{} against {}",
        unknown(&tight),
        unknown(&loose)
    );
    // A tiny fit threshold: the fit no longer counts against unknown,
    // which gains (at distance 0.12). A narrower spread of the fit makes
    // the fit decide: unknown gains where most frames fit worse than the
    // threshold and loses where most fit within it.
    let fit = track(
        d,
        "fit",
        &["--unknown-fit", "0.00001", "--unknown-distance", "0.12"],
    );
    assert!(unknown(&fit) > 5.0 * unknown(&loose));
    let sharp = track(
        d,
        "fit-sharp",
        &[
            "--unknown-fit",
            "0.00001",
            "--fit-sd",
            "0.000001",
            "--unknown-distance",
            "0.12",
        ],
    );
    let poor = sharp
        .iter()
        .filter(|f| f["fit"].as_f64().is_some_and(|v| v > 0.00001))
        .count();
    let (a, b) = if 2 * poor > sharp.len() {
        (unknown(&sharp), unknown(&fit))
    } else {
        (unknown(&fit), unknown(&sharp))
    };
    assert!(
        a > 5.0 * b,
        "{poor} of {} frames fit worse than the threshold: {} with the narrow spread against {}",
        sharp.len(),
        unknown(&sharp),
        unknown(&fit)
    );
    // Frequent switching, or a wide pose spread, makes the answer less
    // certain (measured 0.97 and 0.58 against 0.99).
    let c = certainty(&base);
    let jumpy = certainty(&track(d, "jumpy", &["--switch-prob", "0.5"]));
    assert!(jumpy < c - 0.01, "{jumpy} against {c}");
    // (Rhythm and laterality left out: either alone would make the answer
    // certain.)
    let vague = certainty(&track(
        d,
        "vague",
        &[
            "--pose-sd",
            "1",
            "--rhythm-gain",
            "0",
            "--rhythm-penalty",
            "0",
            "--laterality-weight",
            "0",
        ],
    ));
    assert!(vague < c - 0.2, "{vague} against {c}");
    assert_ne!(
        track(d, "speed", &["--speed-min", "0.9", "--speed-max", "1.1"]),
        base
    );
    for extra in [
        &["--speed-min", "2", "--speed-max", "1"][..],
        &["--switch-prob", "1"][..],
        &["--pose-sd", "0"][..],
        &["--fit-sd=-1"][..],
        &["--rhythm-gain=-1"][..],
        &["--rhythm-penalty", "nan"][..],
        &["--rhythm-threshold", "1.5"][..],
    ] {
        track_refused(d, "bad", extra);
    }
}

/// Share of frames `from..to` answered `activity`.
fn share_answered(frames: &[Value], activity: &str, from: usize, to: usize) -> f64 {
    let n = frames[from..to]
        .iter()
        .filter(|f| f["activity"].as_str() == Some(activity))
        .count();
    n as f64 / (to - from) as f64
}

#[test]
fn track_rhythm_options_move_the_cyclic_primitives() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    track_setup(d);
    let frames = (2.0 * TEST_SECONDS * 30.0) as usize;
    let base = track(d, "base", &[]);
    assert_eq!(base.len(), frames);
    let off = track(d, "off", &["--rhythm-gain", "0", "--rhythm-penalty", "0"]);
    assert_ne!(base, off);
    // Every frame rhythmic, and a large gain: after the first second the
    // wave (the cyclic primitive) is the answer, through the raise too.
    // (Laterality left out: the raise of both arms changes both sides,
    // the wave one, so unknown, which gains with the wave, would take the
    // raise's frames.)
    let always = track(
        d,
        "always",
        &[
            "--rhythm-gain",
            "50",
            "--rhythm-threshold",
            "0.000001",
            "--laterality-weight",
            "0",
        ],
    );
    let wave = "wave-left-hand";
    let later = share_answered(&always, wave, 40, frames);
    assert!(later > 0.9, "{later}");
    // No frame rhythmic, and a large penalty: after the first second the
    // wave is never the answer.
    let never = track(
        d,
        "never",
        &["--rhythm-penalty", "50", "--rhythm-threshold", "1"],
    );
    let later = share_answered(&never, wave, 40, frames);
    assert!(later < 0.1, "{later}");
}

// ---------------------------------------------------------------- learn

/// Three 4-second takes of each of two activities.
fn learn_setup(dir: &Path) -> Vec<String> {
    let mut files = Vec::new();
    for a in [Activity::WaveLeftHand, Activity::RaiseArms] {
        for t in 0..3 {
            let name = format!("{}_{t}.bvh", a.name());
            primtrack::bvh::write(&take(a, t, 4.0, 5).unwrap(), dir.join(&name)).unwrap();
            files.push(name);
        }
    }
    files
}

/// Runs `learn` with `extra` into a fresh `out`; its primitives' metadata.
fn learn(dir: &Path, files: &[String], out: &str, extra: &[&str]) -> Vec<Value> {
    let mut args = vec!["learn", "--out", out];
    args.extend_from_slice(extra);
    args.extend(files.iter().map(String::as_str));
    ok(&primtrack(&args, dir));
    let meta: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join(out).join("primitives.json")).unwrap(),
    )
    .unwrap();
    meta["primitives"].as_array().unwrap().clone()
}

fn learn_refused(dir: &Path, files: &[String], extra: &[&str]) -> String {
    let mut args = vec!["learn", "--out", "bad"];
    args.extend_from_slice(extra);
    args.extend(files.iter().map(String::as_str));
    let o = primtrack(&args, dir);
    assert!(!o.status.success(), "learn {extra:?} was accepted");
    assert!(!dir.join("bad").exists());
    stderr(&o)
}

fn field(prims: &[Value], key: &str) -> Vec<u64> {
    prims.iter().map(|p| p[key].as_u64().unwrap()).collect()
}

#[test]
fn learn_options_shape_the_primitives() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let files = learn_setup(d);
    // Whole takes: one trajectory per take. Windows of 30 frames: a 4 s take
    // (121 frames at 30 fps) makes 4.
    let whole = learn(d, &files, "whole", &["--segment", "whole"]);
    assert_eq!(field(&whole, "trajectories"), [3, 3]);
    let windows = learn(d, &files, "window", &["--segment", "window:30"]);
    assert_eq!(field(&windows, "trajectories"), [12, 12]);
    // Points per trajectory.
    let pts = learn(
        d,
        &files,
        "points",
        &["--segment", "whole", "--points", "20"],
    );
    assert_eq!(field(&pts, "points"), [60, 60]);
    // A fixed dimension; more variance kept needs at least as many dims.
    assert_eq!(
        field(&learn(d, &files, "dims", &["--dims", "2"]), "dims"),
        [2, 2]
    );
    let low = learn(d, &files, "low", &["--variance", "0.5", "--min-dims", "1"]);
    let high = learn(d, &files, "high", &["--variance", "0.999"]);
    // (Raising both arms is one movement: one dimension keeps 99.9% of it;
    // the wave needs more.)
    let (kl, kh) = (field(&low, "dims"), field(&high, "dims"));
    assert!(kl.iter().zip(&kh).all(|(l, h)| h >= l), "{kl:?} {kh:?}");
    assert!(
        kh.iter().sum::<u64>() > kl.iter().sum::<u64>(),
        "{kl:?} {kh:?}"
    );
    for (p, want) in low
        .iter()
        .map(|p| (p, 0.5))
        .chain(high.iter().map(|p| (p, 0.999)))
    {
        assert!(p["variance_kept"].as_f64().unwrap() >= want, "{p}");
    }
    // --min-dims raises what --variance 0.5 would choose.
    let floor = learn(
        d,
        &files,
        "floor",
        &["--variance", "0.5", "--min-dims", "5"],
    );
    assert!(field(&floor, "dims").iter().all(|&k| k >= 5));
    // The up axis is recorded and changes the heading the angles are taken in.
    let z = learn(d, &files, "z", &["--up", "z"]);
    assert!(z.iter().all(|p| p["provenance"]["up"] == "z"));
    let y = learn(d, &files, "y", &[]);
    let means_differ = z.iter().zip(&y).any(|(a, b)| {
        let f = |p: &Value, out: &str| {
            std::fs::read(d.join(out).join(p["arrays"]["mean"].as_str().unwrap())).unwrap()
        };
        f(a, "z") != f(b, "y")
    });
    assert!(means_differ, "--up z learned the same means as y");
    for extra in [
        &["--variance", "0"][..],
        &["--variance", "1.5"][..],
        &["--points", "1"][..],
        &["--dims", "0"][..],
        &["--segment", "window:x"][..],
        &["--up", "w"][..],
    ] {
        learn_refused(d, &files, extra);
    }
}

/// The dimensions of every split's primitives in `eval --cv` run with
/// `extra`, split by split.
fn cv_dims(dir: &Path, out: &str, extra: &[&str]) -> Vec<Vec<u64>> {
    let mut args = vec!["eval", "--cv", "styles", "--test"];
    let takes = [
        "wave-left-hand_calm_000.bvh",
        "wave-left-hand_brisk_000.bvh",
        "raise-arms_calm_000.bvh",
        "raise-arms_brisk_000.bvh",
    ];
    args.extend(takes);
    args.extend([
        "--conditions",
        "baseline",
        "--no-oracle",
        "--sweep",
        "none",
        "--switches",
        "0",
        "--size",
        "64x48",
        "--particles",
        "4",
        "--out",
        out,
    ]);
    args.extend_from_slice(extra);
    ok(&primtrack(&args, dir));
    let r: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(out).join("report.json")).unwrap())
            .unwrap();
    r["splits"]
        .as_array()
        .unwrap()
        .iter()
        .map(|sp| field(sp["report"]["primitives"].as_array().unwrap(), "dims"))
        .collect()
}

#[test]
fn eval_cv_learns_every_split_with_the_variance_asked() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for (s, style) in ["calm", "brisk"].iter().enumerate() {
        for a in [Activity::WaveLeftHand, Activity::RaiseArms] {
            let name = format!("{}_{style}_000.bvh", a.name());
            primtrack::bvh::write(&take(a, s as u64, 2.0, 7 + s as u64).unwrap(), d.join(name))
                .unwrap();
        }
    }
    let low = cv_dims(d, "low", &["--variance", "0.3"]);
    let high = cv_dims(d, "high", &["--variance", "0.999"]);
    assert_eq!(low.len(), high.len());
    for (l, h) in low.iter().zip(&high) {
        assert!(l.iter().zip(h).all(|(l, h)| l <= h), "{low:?} {high:?}");
    }
    assert!(low.iter().flatten().sum::<u64>() < high.iter().flatten().sum::<u64>());
    // The variance shapes what --cv learns; without --cv there is nothing to learn.
    let o = primtrack(
        &[
            "eval",
            "--primitives",
            "p",
            "--test",
            "x.bvh",
            "--variance",
            "0.5",
            "--out",
            "o",
        ],
        d,
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--cv"), "{}", stderr(&o));
}

// ---------------------------------------------------------------- silhouette

const W: usize = 48;
const H: usize = 36;
const GREY: [u8; 3] = [100, 100, 100];

/// A frame over grey: a red 20x20 square ring (6 px wide, an 8x8 hole) at
/// x = 4 + `shift`, a 6x6 red blob at the far right, and `shadow` a
/// darker-grey band (same hue) along the bottom.
fn frame(shift: usize, shadow: bool) -> RgbFrame {
    let mut f = RgbFrame::new(W, H);
    for y in 0..H {
        for x in 0..W {
            let ring = (4 + shift..24 + shift).contains(&x)
                && (8..28).contains(&y)
                && !((10 + shift..18 + shift).contains(&x) && (14..22).contains(&y));
            let blob = (40..46).contains(&x) && (2..8).contains(&y);
            let c = if ring || blob {
                [220, 30, 30]
            } else if shadow && y >= 30 {
                [60, 60, 60]
            } else {
                GREY
            };
            let i = (y * W + x) * 3;
            f.data[i..i + 3].copy_from_slice(&c);
        }
    }
    f
}

/// Pixels of the ring (with its hole filled: 400), of the hole (64) and of
/// the blob (36).
const RING: usize = 400 - 64;
const HOLE: usize = 64;
const BLOB: usize = 36;

fn background(fill: [u8; 3]) -> RgbFrame {
    let mut f = RgbFrame::new(W, H);
    for px in f.data.chunks_exact_mut(3) {
        px.copy_from_slice(&fill);
    }
    f
}

/// Writes 8 frames (the ring moving one pixel a frame) and a background.
fn silhouette_setup(dir: &Path, shadow: bool) {
    std::fs::create_dir_all(dir.join("frames")).unwrap();
    for i in 0..8 {
        frame(i, shadow)
            .write_png(&dir.join(format!("frames/{i:03}.png")))
            .unwrap();
    }
    background(GREY).write_png(&dir.join("bg.png")).unwrap();
}

/// Runs `silhouette` on the frames into a fresh `out`: its summary and the
/// masks' foreground pixel counts.
fn silhouette(dir: &Path, out: &str, extra: &[&str]) -> (Value, Vec<usize>) {
    let mut args = vec!["silhouette", "--frames", "frames", "--out", out];
    args.extend_from_slice(extra);
    ok(&primtrack(&args, dir));
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(out).join("summary.json")).unwrap())
            .unwrap();
    let n = summary["frames"].as_u64().unwrap() as usize;
    let counts = (0..n)
        .map(|i| {
            Mask::read(&dir.join(out).join(format!("{i:06}.png")))
                .unwrap()
                .count()
        })
        .collect();
    (summary, counts)
}

fn silhouette_refused(dir: &Path, extra: &[&str]) {
    let mut args = vec!["silhouette", "--frames", "frames", "--out", "bad"];
    args.extend_from_slice(extra);
    let o = primtrack(&args, dir);
    assert!(!o.status.success(), "silhouette {extra:?} was accepted");
}

#[test]
fn silhouette_clean_up_options_do_what_they_say() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    silhouette_setup(d, false);
    // Median 1 (off) for exact counts: a median rounds the square's corners.
    let bg = ["--background", "bg.png", "--median", "1"];
    let run = |out: &str, extra: &[&str]| {
        let mut a = bg.to_vec();
        a.extend_from_slice(extra);
        let c = silhouette(d, out, &a).1;
        eprintln!("{out}: {c:?}");
        c
    };
    // Default: the largest component (the ring), its hole filled.
    assert!(run("default", &[]).iter().all(|&c| c == RING + HOLE));
    // The median filter (5 by default) takes 3 pixels off each outer corner.
    let (_, rounded) = silhouette(d, "median", &["--background", "bg.png"]);
    assert!(
        rounded.iter().all(|&c| c == RING + HOLE - 12),
        "{rounded:?}"
    );
    assert!(
        run("holes", &["--no-fill-holes"])
            .iter()
            .all(|&c| c == RING)
    );
    assert!(
        run("all", &["--all-components"])
            .iter()
            .all(|&c| c == RING + HOLE + BLOB)
    );
    // Opening wider than the ring's 6 px removes it; closing wider than
    // the hole fills it even without hole filling.
    assert!(run("open", &["--open", "9"]).iter().all(|&c| c < RING));
    let closed = run("close", &["--no-fill-holes", "--close", "11"]);
    assert!(closed.iter().all(|&c| c > RING), "{closed:?}");
    // A fixed threshold above every colour distance: nothing is foreground.
    let (s, counts) = silhouette(d, "high", &["--background", "bg.png", "--threshold", "400"]);
    assert_eq!(s["threshold"].as_f64(), Some(400.0));
    assert_eq!(s["threshold_auto"], false);
    assert!(counts.iter().all(|&c| c == 0));
    for extra in [
        &["--median", "4"][..],
        &["--open", "4"][..],
        &["--threshold=-1"][..],
    ] {
        let mut a = bg.to_vec();
        a.extend_from_slice(extra);
        silhouette_refused(d, &a);
    }
}

#[test]
fn silhouette_threshold_and_background_options_do_what_they_say() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    silhouette_setup(d, true);
    // The automatic threshold has a floor, and a noise factor: both raise it.
    let (auto, _) = silhouette(d, "auto", &["--background", "bg.png"]);
    let t = |s: &Value| s["threshold"].as_f64().unwrap();
    let (floor, _) = silhouette(
        d,
        "floor",
        &["--background", "bg.png", "--min-threshold", "300"],
    );
    assert!(t(&floor) >= 300.0 && t(&auto) < 300.0, "{auto} {floor}");
    let (cal, _) = silhouette(
        d,
        "cal",
        &["--background", "bg.png", "--calibration-frames", "1"],
    );
    assert!(cal["threshold_auto"] == true && t(&cal) > 0.0);
    // The shadow band (40 grey levels darker) is foreground, unless shadows
    // are tolerated.
    let band = 6 * W;
    let (_, plain) = silhouette(
        d,
        "plain",
        &[
            "--background",
            "bg.png",
            "--threshold",
            "40",
            "--all-components",
        ],
    );
    let (_, shadows) = silhouette(
        d,
        "shadows",
        &[
            "--background",
            "bg.png",
            "--threshold",
            "40",
            "--all-components",
            "--shadows",
        ],
    );
    for (p, s) in plain.iter().zip(&shadows) {
        assert!(*p >= s + band / 2, "shadow band kept: {p} against {s}");
    }
    // A background folder with one white outlier: its mean is off, its
    // median is grey.
    std::fs::create_dir_all(d.join("bgs")).unwrap();
    for (i, c) in [GREY, GREY, [255, 255, 255]].into_iter().enumerate() {
        background(c)
            .write_png(&d.join(format!("bgs/{i}.png")))
            .unwrap();
    }
    let fixed = [
        "--background",
        "bgs",
        "--threshold",
        "60",
        "--all-components",
    ];
    let with = |stat: &str| {
        let mut a = fixed.to_vec();
        a.extend_from_slice(&["--background-stat", stat]);
        silhouette(d, &format!("stat-{stat}"), &a).1
    };
    let (mean, median) = (with("mean"), with("median"));
    assert!(mean.iter().all(|&c| c > W * H * 9 / 10), "{mean:?}");
    let (_, grey) = silhouette(
        d,
        "grey",
        &[
            "--background",
            "bg.png",
            "--threshold",
            "60",
            "--all-components",
        ],
    );
    assert_eq!(median, grey);
    // Estimated per row from the border columns (grey there, and the shadow
    // where the band spans the row): the ring alone, as with the true
    // background and shadows tolerated (corners rounded by the median).
    let (_, border) = silhouette(
        d,
        "border",
        &[
            "--estimate",
            "border",
            "--border-cols",
            "2",
            "--threshold",
            "60",
        ],
    );
    assert!(border.iter().all(|&c| c == RING + HOLE - 12), "{border:?}");
    // A background that adapts takes in what stays still: by the last frame
    // less of the (slow-moving) ring is foreground.
    let (_, still) = silhouette(d, "still", &["--background", "bg.png", "--threshold", "60"]);
    let (_, adapted) = silhouette(
        d,
        "adapted",
        &[
            "--background",
            "bg.png",
            "--threshold",
            "60",
            "--adapt",
            "0.5",
        ],
    );
    assert!(adapted[7] < still[7], "{adapted:?} against {still:?}");
    silhouette_refused(d, &["--background", "bg.png", "--adapt", "2"]);
}

#[test]
fn silhouette_range_and_size_options_pick_and_scale_frames() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    silhouette_setup(d, false);
    let (s, counts) = silhouette(
        d,
        "range",
        &[
            "--background",
            "bg.png",
            "--start",
            "1",
            "--end",
            "7",
            "--step",
            "2",
            "--size",
            "24x18",
            "--overlay",
        ],
    );
    assert_eq!(s["frames"], 3);
    assert_eq!(s["source_frames"], serde_json::json!([1, 3, 5]));
    assert_eq!(s["size"], serde_json::json!([24, 18]));
    let m = Mask::read(&d.join("range/000000.png")).unwrap();
    assert_eq!((m.width, m.height), (24, 18));
    // A quarter of the pixels, give or take the resampled edges.
    for c in counts {
        let want = (RING + HOLE) as f64 / 4.0;
        assert!((c as f64 - want).abs() < 0.25 * want, "{c} against {want}");
    }
    assert!(d.join("range/overlays/000000.png").is_file());
    silhouette_refused(d, &["--background", "bg.png", "--step", "0"]);
    silhouette_refused(d, &["--background", "bg.png", "--start", "9"]);
}
