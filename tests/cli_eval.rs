//! `primtrack eval` as the real binary on takes the project generates
//! itself (no data folder needed): the report's figures add up, the oracle
//! finds the frames of a learned take, the output does not depend on the
//! thread count, and bad input fails cleanly without leaving output.

mod common;

use common::{ok, primtrack};
use primtrack::parametric::{Activity, take};
use serde_json::Value;
use std::path::Path;

/// Writes learning takes 0..3 and test takes 50 (held out) of two
/// activities into `dir`, and learns primitives from 0..3 into `dir/prims`.
fn setup(dir: &Path) {
    let mut files = Vec::new();
    for a in [Activity::WaveLeftHand, Activity::RaiseArms] {
        for t in [0u64, 1, 2, 50] {
            let name = format!("{}_normal_{t:03}.bvh", a.name());
            primtrack::bvh::write(&take(a, t, 2.0, 9).unwrap(), dir.join(&name)).unwrap();
            if t < 50 {
                files.push(name);
            }
        }
    }
    let mut args = vec!["learn", "--out", "prims"];
    args.extend(files.iter().map(String::as_str));
    ok(&primtrack(&args, dir));
}

fn eval(dir: &Path, out: &str, threads: &str) -> std::process::Output {
    primtrack(
        &[
            "eval",
            "--primitives",
            "prims",
            "--test",
            "wave-left-hand_normal_050.bvh",
            "raise-arms_normal_050.bvh",
            "wave-left-hand_normal_000.bvh",
            "--also",
            "raise-arms_normal_001.bvh",
            "--conditions",
            "baseline,every-3,noise",
            "--size",
            "120x90",
            "--particles",
            "20",
            "--sweep",
            "4,16",
            "--sweep-frames",
            "40",
            "--timing-frames",
            "3",
            "--threads",
            threads,
            "--out",
            out,
        ],
        dir,
    )
}

/// Runs `primtrack eval --primitives prims ARGS... --out OUT`, which must
/// fail; returns its error output.
fn eval_fails(dir: &Path, args: &[&str], out: &str) -> String {
    let mut all = vec!["eval", "--primitives", "prims"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", out]);
    let o = primtrack(&all, dir);
    assert!(!o.status.success(), "eval {args:?} succeeded");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn read(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn report_adds_up_and_does_not_depend_on_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    setup(dir);
    ok(&eval(dir, "one", "1"));
    ok(&eval(dir, "two", "2"));
    for name in [
        "report.json",
        "report.md",
        "oracle_path.png",
        "particles.png",
    ] {
        assert!(dir.join("one").join(name).is_file(), "{name}");
    }
    let mut a = read(&dir.join("one/report.json"));
    let mut b = read(&dir.join("two/report.json"));
    assert_eq!(a["kind"], "primtrack-eval");
    a.as_object_mut().unwrap().remove("timing");
    b.as_object_mut().unwrap().remove("timing");
    assert_eq!(a, b, "the figures depend on the thread count");

    let conditions: Vec<&str> = a["conditions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(conditions, ["baseline", "every-3", "noise"]);
    let runs = a["runs"].as_array().unwrap();
    // Three tests under three conditions, and the extra take once.
    assert_eq!(runs.len(), 10);
    for c in a["conditions"].as_array().unwrap() {
        let name = c["name"].as_str().unwrap();
        let mine: Vec<&Value> = runs
            .iter()
            .filter(|r| r["condition"] == name && r["also"] == false)
            .collect();
        assert_eq!(c["sequences"].as_u64().unwrap() as usize, mine.len());
        let frames: u64 = mine.iter().map(|r| r["frames"].as_u64().unwrap()).sum();
        assert_eq!(c["frames"].as_u64().unwrap(), frames, "{name}");
        let confusion = &c["confusion_a"]["counts"];
        let total: u64 = confusion
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|r| r.as_array().unwrap())
            .map(|n| n.as_u64().unwrap())
            .sum();
        assert_eq!(total, frames, "{name}");
        let right: f64 = mine
            .iter()
            .map(|r| f(&r["accuracy_a"]) * r["frames"].as_f64().unwrap())
            .sum();
        assert!((f(&c["accuracy_a"]) - right / frames as f64).abs() < 1e-9);
    }
    // Every third frame leaves a third of the frames.
    let frames_of = |c: &str, file: &str| {
        runs.iter()
            .find(|r| r["condition"] == c && r["file"].as_str().unwrap().ends_with(file))
            .map(|r| r["frames"].as_u64().unwrap() + r["warmup"].as_u64().unwrap())
            .unwrap()
    };
    let full = frames_of("baseline", "wave-left-hand_normal_050.bvh");
    assert_eq!(
        frames_of("every-3", "wave-left-hand_normal_050.bvh"),
        full.div_ceil(3)
    );

    // The oracle finds a learned take's frames almost exactly, and a held-out
    // take's less exactly; the tracker does no better than the oracle.
    let oracle = &a["oracle"];
    let tests = oracle["tests"].as_array().unwrap();
    assert_eq!(tests.len(), 3);
    let err = |file: &str| {
        f(&tests
            .iter()
            .find(|t| t["file"].as_str().unwrap().ends_with(file))
            .unwrap()["joint_cm"])
    };
    let learned = err("wave-left-hand_normal_000.bvh");
    let held_out = err("wave-left-hand_normal_050.bvh");
    assert!(learned < held_out, "{learned} vs {held_out}");
    assert!(learned < 1.0, "oracle on a learned take: {learned} cm");
    let baseline = &a["conditions"][0];
    assert!(f(&oracle["joint_cm"]) < f(&baseline["joint_cm"]));
    let progress = tests[0]["progress"].as_array().unwrap();
    assert!(progress.iter().all(|p| (0.0..=1.0).contains(&f(p))));

    let sweep: Vec<u64> = a["particles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["particles"].as_u64().unwrap())
        .collect();
    assert_eq!(sweep, [4, 16]);
    // Two activities among the tests: each is left once and entered once.
    let switches = a["switches"].as_array().unwrap();
    let pairs: Vec<(&str, &str)> = switches
        .iter()
        .map(|w| (w["from"].as_str().unwrap(), w["to"].as_str().unwrap()))
        .collect();
    assert_eq!(
        pairs,
        [
            ("wave-left-hand", "raise-arms"),
            ("raise-arms", "wave-left-hand")
        ]
    );
    for w in switches {
        let (at, n) = (
            w["switch_frame"].as_u64().unwrap(),
            w["frames"].as_u64().unwrap(),
        );
        assert!(0 < at && at < n, "{w}");
        if let Some(d) = w["delay"].as_u64() {
            assert!(at + d < n, "{w}");
        }
    }
    assert_eq!(a["switch"]["pairs"], 2);
    let md = std::fs::read_to_string(dir.join("one/report.md")).unwrap();
    assert!(md.contains("## Switches"), "{md}");
    assert!(md.contains("| every-3 |"), "{md}");
    assert!(md.contains("![particles.png](particles.png)"));
}

#[test]
fn bad_input_fails_cleanly() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    setup(dir);
    // A take of another rig.
    let other = primtrack::body::standard_figure().unwrap();
    let mut sk = other.clone();
    sk.skeleton.joints[1].name.push_str("_renamed");
    primtrack::bvh::write(&sk, dir.join("wave-left-hand_odd_001.bvh")).unwrap();
    let err = eval_fails(dir, &["--test", "wave-left-hand_odd_001.bvh"], "bad");
    assert!(err.contains("wave-left-hand_odd_001.bvh"), "{err}");
    assert!(err.contains("skeleton"), "{err}");
    assert!(!dir.join("bad").exists());

    let err = eval_fails(
        dir,
        &[
            "--test",
            "raise-arms_normal_050.bvh",
            "--conditions",
            "baseline,upside-down",
        ],
        "bad",
    );
    assert!(err.contains("upside-down"), "{err}");
    assert!(!dir.join("bad").exists());

    // An output folder with something in it is left alone.
    std::fs::create_dir(dir.join("full")).unwrap();
    std::fs::write(dir.join("full/keep.txt"), "mine").unwrap();
    let err = eval_fails(
        dir,
        &[
            "--test",
            "raise-arms_normal_050.bvh",
            "--conditions",
            "baseline",
            "--no-oracle",
            "--max-frames",
            "5",
        ],
        "full",
    );
    assert!(err.contains("not empty"), "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.join("full/keep.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn given_silhouettes_are_scored_against_their_truth() {
    // Silhouettes from `synth` (two activities in a row) with the camera and
    // truth it writes: the figures come out per activity, and every frame of
    // the truth is counted once.
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    setup(dir);
    ok(&primtrack(
        &[
            "synth",
            "wave-left-hand_normal_050.bvh",
            "raise-arms_normal_050.bvh",
            "--size",
            "120x90",
            "--out",
            "seq",
        ],
        dir,
    ));
    let out = primtrack(
        &[
            "eval",
            "--primitives",
            "prims",
            "--silhouettes",
            "seq/silhouettes",
            "--truth",
            "seq/truth.jsonl",
            "--camera",
            "seq/camera.json",
            "--particles",
            "20",
            "--out",
            "given",
        ],
        dir,
    );
    ok(&out);
    let r = read(&dir.join("given/report.json"));
    let g = &r["given"];
    let lines = std::fs::read_to_string(dir.join("seq/truth.jsonl"))
        .unwrap()
        .lines()
        .count() as u64;
    let warmup = 30;
    assert_eq!(g["frames"].as_u64().unwrap(), lines - warmup);
    let truth: Vec<&str> = g["confusion_a"]["truth"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_str().unwrap())
        .collect();
    assert_eq!(truth, ["wave-left-hand", "raise-arms"]);
    assert!(f(&g["joint_cm"]).is_finite());
    // Each activity recognized on most of its own frames (measured: all 30
    // waving frames, 48 of 60 raising, the rest the lag after the change);
    // a constant answer (raise-arms throughout scores 67% overall) gets
    // none of the other activity's.
    let c = &g["confusion_a"];
    for (t, name) in truth.iter().enumerate() {
        let col = c["recognized"]
            .as_array()
            .unwrap()
            .iter()
            .position(|r| r == name)
            .unwrap();
        let row: Vec<u64> = c["counts"][t]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_u64().unwrap())
            .collect();
        let recall = row[col] as f64 / row.iter().sum::<u64>() as f64;
        assert!(
            recall >= 0.7,
            "{name}: right on {recall} of its frames ({c})"
        );
    }
    assert!(f(&g["accuracy_a"]) > 0.8, "{}", g["accuracy_a"]);
    // A truth file that does not match the silhouettes is refused.
    let short: String = std::fs::read_to_string(dir.join("seq/truth.jsonl"))
        .unwrap()
        .lines()
        .take(5)
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(dir.join("short.jsonl"), short).unwrap();
    let err = eval_fails(
        dir,
        &[
            "--silhouettes",
            "seq/silhouettes",
            "--truth",
            "short.jsonl",
            "--camera",
            "seq/camera.json",
        ],
        "bad",
    );
    assert!(
        err.contains("short.jsonl") && err.contains("5 lines"),
        "{err}"
    );
    assert!(!dir.join("bad").exists());
}

#[test]
fn an_estimated_camera_reports_its_pitch_error() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    setup(dir);
    ok(&primtrack(
        &[
            "eval",
            "--primitives",
            "prims",
            "--test",
            "raise-arms_normal_050.bvh",
            "--conditions",
            "baseline,raised-25-auto",
            "--size",
            "120x90",
            "--particles",
            "10",
            "--no-oracle",
            "--sweep",
            "none",
            "--switches",
            "0",
            "--out",
            "out",
        ],
        dir,
    ));
    let r: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/report.json")).unwrap())
            .unwrap();
    let c = r["conditions"].as_array().unwrap();
    assert!(c[0]["pitch_error_deg"].is_null());
    let auto = &c[1];
    assert_eq!(auto["name"], "raised-25-auto");
    let e = auto["pitch_error_deg"].as_array().unwrap();
    let (mean, max) = (e[0].as_f64().unwrap(), e[1].as_f64().unwrap());
    // One sequence: its error is both the mean and the largest, and the
    // candidates lie 0..60 degrees, 25 from the truth at most 35 away.
    assert_eq!(mean, max);
    assert!((0.0..=35.0).contains(&mean), "{e:?}");
    let per: Vec<&Value> = r["runs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| t["condition"] == "raised-25-auto")
        .collect();
    assert_eq!(per.len(), 1);
    assert_eq!(per[0]["pitch_error_deg"].as_f64().unwrap(), mean);
    let md = std::fs::read_to_string(dir.join("out/report.md")).unwrap();
    assert!(
        md.contains("Camera estimated under `raised-25-auto`"),
        "{md}"
    );
}
