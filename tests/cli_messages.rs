//! Error messages as a user meets them: each names the file or option at
//! fault and says what is allowed, without internal spellings.

use primtrack::parametric::Activity;
use std::path::Path;
mod common;

use common::{ok, primtrack, stderr};

fn learned(dir: &Path) {
    common::learn_parametric(dir, &[Activity::RaiseArms], 2, 2.0, 1, "prims");
    ok(&primtrack(
        &[
            "synth",
            "raise-arms_0.bvh",
            "--size",
            "80x60",
            "--out",
            "seq",
        ],
        dir,
    ));
}

fn fails_with(out: &std::process::Output, words: &[&str]) {
    assert!(!out.status.success());
    let err = stderr(out);
    for w in words {
        assert!(err.contains(w), "{w:?} missing from: {err}");
    }
    assert!(!err.contains("Some("), "debug text in: {err}");
}

#[test]
fn a_bad_camera_preset_lists_the_presets() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    learned(d);
    for cmd in ["track", "synth"] {
        let args: Vec<&str> = if cmd == "track" {
            vec![
                "track",
                "--primitives",
                "prims",
                "--silhouettes",
                "seq/silhouettes",
                "--camera",
                "frnt",
                "--out",
                "o",
            ]
        } else {
            vec![
                "synth",
                "raise-arms_0.bvh",
                "--camera",
                "frnt",
                "--out",
                "o",
            ]
        };
        fails_with(&primtrack(&args, d), &["frnt", "front, side, top, diag"]);
    }
}

#[test]
fn a_bad_framing_lists_the_framings_and_a_pitch_is_refused_with_whole_take() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    learned(d);
    let synth = |extra: &[&str]| {
        let mut args = vec!["synth", "raise-arms_0.bvh", "--out", "o"];
        args.extend_from_slice(extra);
        primtrack(&args, d)
    };
    fails_with(
        &synth(&["--framing", "whole"]),
        &["whole", "first-frame, whole-take"],
    );
    fails_with(
        &synth(&["--framing", "whole-take", "--pitch", "10"]),
        &["raise-arms_0.bvh", "pitch"],
    );
    assert!(!d.join("o").exists());
    let eval = primtrack(
        &[
            "eval",
            "--primitives",
            "prims",
            "--test",
            "raise-arms_0.bvh",
            "--framing",
            "all",
            "--out",
            "e",
        ],
        d,
    );
    fails_with(&eval, &["--framing", "first-frame, whole-take"]);
    ok(&synth(&["--framing", "whole-take", "--size", "80x60"]));
}

#[test]
fn a_bad_body_file_is_named_with_what_is_wrong() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    learned(d);
    std::fs::write(d.join("huge.json"), r#"{"radii": {"torso": 1e308}}"#).unwrap();
    std::fs::write(d.join("typo.json"), r#"{"joints": {"Chets": 14.0}}"#).unwrap();
    for (file, words) in [
        ("huge.json", vec!["huge.json", "torso", "1e6"]),
        (
            "typo.json",
            vec!["typo.json", "Chets", "not in the skeleton"],
        ),
    ] {
        fails_with(
            &primtrack(
                &["synth", "raise-arms_0.bvh", "--body", file, "--out", "o"],
                d,
            ),
            &words,
        );
        fails_with(
            &primtrack(
                &[
                    "track",
                    "--primitives",
                    "prims",
                    "--silhouettes",
                    "seq/silhouettes",
                    "--camera",
                    "seq/camera.json",
                    "--body",
                    file,
                    "--out",
                    "o",
                ],
                d,
            ),
            &words,
        );
    }
}

#[test]
fn a_set_of_another_format_version_says_which() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    learned(d);
    let meta = d.join("prims/primitives.json");
    let text = std::fs::read_to_string(&meta).unwrap();
    std::fs::write(&meta, text.replace("\"version\": 1", "\"version\": \"2\"")).unwrap();
    fails_with(
        &primtrack(&["primitives", "prims"], d),
        &["primitives.json", "format version \"2\""],
    );
}

#[test]
fn info_measures_the_figure_not_its_distance_from_an_origin_marker() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // A root at the origin holding a figure 4 m away, as Bandai's joint_Root.
    let bvh = "HIERARCHY\nROOT joint_Root\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\nJOINT Hips\n{\nOFFSET 0 90 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\nJOINT Head\n{\nOFFSET 0 60 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 0 10 0\n}\n}\nJOINT Foot\n{\nOFFSET 0 -85 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 0 -5 0\n}\n}\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n0 0 0 0 0 0 0 90 400 0 0 0 0 0 0 0 0 0\n";
    std::fs::write(d.join("far.bvh"), bvh).unwrap();
    let out = primtrack(&["info", "far.bvh", "--json"], d);
    ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Foot end site at 0, head end site at 160.
    let h = v["height"].as_f64().unwrap();
    assert!((h - 160.0).abs() < 1e-9, "height {h}");
}
