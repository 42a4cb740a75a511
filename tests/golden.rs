//! Golden files for a small fixed run: `frames.jsonl` and `motion.bvh` of
//! `track`, and `report.json` of `eval`, compared with the files in
//! `tests/data/golden/`. A change of behaviour fails here; a change made on
//! purpose is recorded by running with `REGENERATE=1`.
//!
//! Numbers are compared to a relative 1e-6 (another CPU's vector units may
//! round the last bits differently); names, labels and counts exactly;
//! timings not at all.

use primtrack::parametric::{Activity, take};
use serde_json::Value;
use std::path::{Path, PathBuf};
mod common;

use common::{ok, primtrack};

fn golden(name: &str) -> PathBuf {
    PathBuf::from("tests/data/golden").join(name)
}

/// Whether a key holds a timing (which varies from run to run).
fn is_timing(key: &str) -> bool {
    key == "timing"
        || key.ends_with("_s")
        || key.ends_with("per_s")
        || key.contains("seconds")
        || key.contains("fps")
}

/// `a` and `b` equal up to timings and the last bits of numbers; `at`
/// names the place for the message.
fn same(a: &Value, b: &Value, at: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-6 * x.abs().max(y.abs()).max(1e-9),
                "{at}: {x} against golden {y}"
            );
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}: length");
            for (i, (x, y)) in x.iter().zip(y).enumerate() {
                same(x, y, &format!("{at}[{i}]"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            let keys = |o: &serde_json::Map<String, Value>| -> Vec<String> {
                o.keys().filter(|k| !is_timing(k)).cloned().collect()
            };
            assert_eq!(keys(x), keys(y), "{at}: fields");
            for k in keys(x) {
                same(&x[&k], &y[&k], &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

/// Compares `text` (JSON lines when `lines`) with golden file `name`, or
/// rewrites it under `REGENERATE=1`.
fn check(text: &str, name: &str, parse: fn(&str) -> Value) {
    let path = golden(name);
    if std::env::var("REGENERATE").is_ok_and(|v| v == "1") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, text).unwrap();
        eprintln!("regenerated {}", path.display());
        return;
    }
    let want = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (run with REGENERATE=1 to create it)",
            path.display()
        )
    });
    same(&parse(text), &parse(&want), name);
}

fn json_lines(text: &str) -> Value {
    Value::Array(
        text.lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect(),
    )
}

fn json(text: &str) -> Value {
    serde_json::from_str(text).unwrap()
}

/// A BVH as JSON: its header lines as text, its frames as numbers.
fn bvh(text: &str) -> Value {
    let (head, motion) = text.split_once("Frame Time:").unwrap();
    let mut lines = motion.lines();
    let frame_time: f64 = lines.next().unwrap().trim().parse().unwrap();
    let frames: Vec<Value> = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split_whitespace()
                .map(|v| Value::from(v.parse::<f64>().unwrap()))
                .collect()
        })
        .collect();
    serde_json::json!({"header": head, "frame_time": frame_time, "frames": frames})
}

fn setup(d: &Path) {
    common::learn_parametric(
        d,
        &[Activity::WaveLeftHand, Activity::RaiseArms],
        2,
        3.0,
        11,
        "prims",
    );
    primtrack::bvh::write(
        &take(Activity::RaiseArms, 30, 2.0, 11).unwrap(),
        d.join("raise-arms_test.bvh"),
    )
    .unwrap();
}

#[test]
fn a_small_run_gives_the_golden_frames_motion_and_report() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    setup(d);
    ok(&primtrack(
        &[
            "synth",
            "raise-arms_test.bvh",
            "--size",
            "80x60",
            "--out",
            "seq",
        ],
        d,
    ));
    ok(&primtrack(
        &[
            "track",
            "--primitives",
            "prims",
            "--silhouettes",
            "seq/silhouettes",
            "--camera",
            "seq/camera.json",
            "--particles",
            "20",
            "--out",
            "out",
        ],
        d,
    ));
    let read = |p: &str| std::fs::read_to_string(d.join(p)).unwrap();
    check(&read("out/frames.jsonl"), "frames.jsonl", json_lines);
    check(&read("out/motion.bvh"), "motion.bvh", bvh);

    ok(&primtrack(
        &[
            "eval",
            "--primitives",
            "prims",
            "--test",
            "raise-arms_test.bvh",
            "--conditions",
            "baseline",
            "--size",
            "80x60",
            "--particles",
            "20",
            "--sweep",
            "none",
            "--timing-frames",
            "0",
            "--out",
            "eval",
        ],
        d,
    ));
    check(&read("eval/report.json"), "report.json", json);
}
