//! `primtrack learn` and `primtrack primitives`, run as the real binary in a
//! temporary folder.

mod common;

use std::path::Path;
use std::process::Output;

const WAVE: &str = include_str!("data/wave.bvh");

/// `primtrack ARGS` run in `dir`.
fn primtrack(dir: &Path, args: &[&str]) -> Output {
    common::primtrack(args, dir)
}

use common::stderr;

fn setup() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("wave-left-hand_normal_001.bvh"), WAVE).unwrap();
    std::fs::write(tmp.path().join("other.bvh"), WAVE).unwrap();
    tmp
}

#[test]
fn learn_augment_adds_variants_and_primitives_shows_them() {
    let tmp = setup();
    let d = tmp.path();
    let o = primtrack(
        d,
        &[
            "learn",
            "--out",
            "set",
            "--segment",
            "window:6",
            "--augment",
            "0.6:1.6",
            "lift=other.bvh",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("each take also at 0.6:1.6"),
        "{}",
        stderr(&o)
    );
    let o = primtrack(d, &["primitives", "set", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // Two windows of the take, and the same two as a variant.
    assert_eq!(v["primitives"][0]["trajectories"], 4, "{v}");
    assert_eq!(v["primitives"][0]["augment"], "0.6:1.6", "{v}");
    let o = primtrack(
        d,
        &[
            "learn",
            "--out",
            "bad",
            "--augment",
            "0.6",
            "lift=other.bvh",
        ],
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--augment \"0.6\""), "{}", stderr(&o));
    assert!(!d.join("bad").exists());
}

#[test]
fn learn_then_describe_plot_and_project() {
    let tmp = setup();
    let d = tmp.path();
    let o = primtrack(
        d,
        &[
            "learn",
            "--out",
            "set",
            "--segment",
            "window:6",
            "wave-left-hand_normal_001.bvh",
            "lift=other.bvh",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("wave-left-hand") && table.contains("lift"),
        "{table}"
    );
    assert!(d.join("set/primitives.json").is_file());
    assert!(d.join("set/lift.points.npy").is_file());

    let o = primtrack(
        d,
        &[
            "primitives",
            "set",
            "--json",
            "--plot",
            "latent.png",
            "--project",
            "other.bvh",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let prims = v["primitives"].as_array().unwrap();
    assert_eq!(prims.len(), 2);
    assert_eq!(prims[0]["activity"], "wave-left-hand");
    assert_eq!(prims[1]["trajectories"], 2);
    assert_eq!(prims[1]["segmentation"], "window:6");
    assert!(prims[0]["variance_kept"].as_f64().unwrap() >= primtrack::primitives::DEFAULT_VARIANCE);
    assert_eq!(v["projection"]["frames"], 12);
    let shares: f64 = v["projection"]["primitives"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["share_nearest"].as_f64().unwrap())
        .sum();
    assert!((shares - 1.0).abs() < 1e-12);
    let img = image::open(d.join("latent.png")).unwrap();
    assert!(img.width() > 400 && img.height() > 300);

    // Text output names every primitive.
    let o = primtrack(d, &["primitives", "set"]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("lift"));
}

#[test]
fn fixed_dims_option() {
    let tmp = setup();
    let o = primtrack(
        tmp.path(),
        &[
            "learn",
            "--out",
            "s",
            "--dims",
            "2",
            "--segment",
            "whole",
            "other.bvh",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = primtrack(tmp.path(), &["primitives", "s", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["primitives"][0]["dims"], 2);
    assert_eq!(v["primitives"][0]["activity"], "other");
}

#[test]
fn takes_whose_offsets_differ_join_one_set() {
    let tmp = setup();
    let d = tmp.path();
    std::fs::write(
        d.join("walk_x.bvh"),
        WAVE.replacen("OFFSET 0 20 0", "OFFSET 0 21 0", 1),
    )
    .unwrap();
    let o = primtrack(d, &["learn", "--out", "set", "other.bvh", "walk_x.bvh"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = primtrack(d, &["primitives", "set", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["primitives"].as_array().unwrap().len(), 2);
}

#[test]
fn mismatched_skeletons_fail_and_write_nothing() {
    let tmp = setup();
    let d = tmp.path();
    std::fs::write(
        d.join("walk_x.bvh"),
        WAVE.replacen("JOINT Head", "JOINT Skull", 1),
    )
    .unwrap();
    let o = primtrack(d, &["learn", "--out", "set", "other.bvh", "walk_x.bvh"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("walk_x.bvh") && e.contains("skeleton"), "{e}");
    assert!(!d.join("set").exists());
}

#[test]
fn bad_arguments_are_named() {
    let tmp = setup();
    let d = tmp.path();
    let o = primtrack(
        d,
        &["learn", "--out", "s", "--segment", "thirds", "other.bvh"],
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("thirds"));
    let o = primtrack(
        d,
        &["learn", "--out", "s", "--variance", "1.5", "other.bvh"],
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("variance"));
    let o = primtrack(d, &["learn", "--out", "s", "missing.bvh"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("missing.bvh"));
    let o = primtrack(d, &["learn", "--out", "s", "bad/name=other.bvh"]);
    common::fails(&o, "activity name");
}

#[test]
fn corrupt_set_is_reported() {
    let tmp = setup();
    let d = tmp.path();
    assert!(
        primtrack(d, &["learn", "--out", "set", "other.bvh"])
            .status
            .success()
    );
    std::fs::write(d.join("set/other.basis.npy"), b"garbage").unwrap();
    let o = primtrack(d, &["primitives", "set"]);
    common::fails(&o, "other.basis.npy");
    let o = primtrack(d, &["primitives", "nowhere"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("primitives.json"));
}
