//! The real `primtrack` binary, run in a temporary folder: exit codes, error
//! messages on bad input, and the files written.

use std::path::Path;
mod common;

use common::primtrack;

fn fixture() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/wave.bvh")
        .display()
        .to_string()
}

#[test]
fn info_prints_text_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let out = primtrack(&["info", &fixture()], dir.path());
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("joints:     5 (+ 2 end sites)"), "{text}");
    assert!(text.contains("frames:     12"), "{text}");

    let out = primtrack(&["info", "--json", &fixture()], dir.path());
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["joints"], 5);
    assert_eq!(v["channels"], 18);
    assert_eq!(v["frames"], 12);
    assert!((v["frame_rate"].as_f64().unwrap() - 30.0).abs() < 1e-3);
    assert!((v["duration_s"].as_f64().unwrap() - 0.4).abs() < 1e-3);
    // Frame 0: the upper arm (shoulder at y = 140) is raised 60 degrees and
    // the forearm 20 more, so the hand's End Site is the highest point at
    // 140 + 28 sin 60 + 25 sin 80; the hips (y = 95) are the lowest.
    let top = 140.0 + 28.0 * 60f64.to_radians().sin() + 25.0 * 80f64.to_radians().sin();
    assert!(
        (v["height"].as_f64().unwrap() - (top - 95.0)).abs() < 1e-9,
        "{v}"
    );
}

#[test]
fn fk_writes_one_line_per_frame_in_joint_order() {
    let dir = tempfile::tempdir().unwrap();
    let out = primtrack(&["fk", &fixture(), "--out", "j.jsonl"], dir.path());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.path().join("j.jsonl")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 12);
    let v: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
    assert_eq!(v["frame"], 0);
    let joints = v["joints"].as_object().unwrap();
    let names: Vec<&String> = joints.keys().collect();
    assert_eq!(names, ["Hips", "Chest", "Head", "UpperArm_L", "LowerArm_L"]);
    // Frame 0: hips at (0, 95, 0), chest 20 above, head 30 above the chest.
    assert_eq!(joints["Hips"], serde_json::json!([0.0, 95.0, 0.0]));
    assert_eq!(joints["Head"], serde_json::json!([0.0, 145.0, 0.0]));
    // The reader used by later commands reads it back.
    let recs = primtrack::output::jsonl::read_joints(&dir.path().join("j.jsonl")).unwrap();
    assert_eq!(recs.len(), 12);
    assert_eq!(recs[11].frame, 11);
    assert_eq!(recs[0].joints[2].0, "Head");
}

#[test]
fn bad_input_fails_with_location_and_leaves_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(fixture()).unwrap();
    let bad = good.replacen("Frames: 12", "Frames: 13", 1);
    std::fs::write(dir.path().join("bad.bvh"), bad).unwrap();
    let out = primtrack(&["fk", "bad.bvh", "--out", "j.jsonl"], dir.path());
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.starts_with("error: bad.bvh:"), "{err}");
    assert!(err.contains("needs 234 values"), "{err}");
    assert!(!dir.path().join("j.jsonl").exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "stray files"
    );

    let out = primtrack(&["info", "missing.bvh"], dir.path());
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("missing.bvh"), "{err}");

    std::fs::write(dir.path().join("bin.bvh"), [0u8, 159, 146, 150, 0, 1]).unwrap();
    let out = primtrack(&["info", "bin.bvh"], dir.path());
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("binary"));
}

#[test]
fn an_existing_output_survives_a_failed_run() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("j.jsonl"), "keep\n").unwrap();
    std::fs::write(dir.path().join("bad.bvh"), "HIERARCHY\nROOT A\n{").unwrap();
    let out = primtrack(&["fk", "bad.bvh", "--out", "j.jsonl"], dir.path());
    assert!(!out.status.success());
    assert_eq!(
        std::fs::read_to_string(dir.path().join("j.jsonl")).unwrap(),
        "keep\n"
    );
}

#[test]
fn every_subcommand_has_help() {
    let dir = tempfile::tempdir().unwrap();
    let out = primtrack(&["--help"], dir.path());
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let subcommands: Vec<String> = text
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|s| s != "help")
        .collect();
    assert!(subcommands.len() >= 2, "{text}");
    for s in subcommands {
        let out = primtrack(&[&s, "--help"], dir.path());
        assert!(out.status.success(), "{s} --help");
        assert!(String::from_utf8(out.stdout).unwrap().contains("Usage:"));
    }
}

#[test]
fn a_closed_stdout_ends_quietly() {
    // The reader goes away before the output is written (`info ... | head`).
    let dir = tempfile::tempdir().unwrap();
    for _ in 0..5 {
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_primtrack"))
            .args(["info", &fixture()])
            .current_dir(dir.path())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{err}");
        assert!(out.status.success(), "{err}");
    }
}
