//! Output safety, end to end with the real binary: one policy for existing
//! output folders, outputs that are inputs refused, nothing partial left by
//! a failed, interrupted or killed run, and every number checked.

use primtrack::parametric::{Activity, take};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
mod common;

use common::{names, ok, primtrack, stderr};

/// Writes two takes of two activities and learns `prims` from them.
fn learned(dir: &Path) {
    common::learn_parametric(
        dir,
        &[Activity::WaveLeftHand, Activity::RaiseArms],
        2,
        3.0,
        1,
        "prims",
    );
}

/// No temporaries of ours anywhere in `dir`.
fn no_temporaries(dir: &Path) {
    let left: Vec<String> = names(dir)
        .into_iter()
        .filter(|n| n.contains(".primtrack-"))
        .collect();
    assert!(left.is_empty(), "temporaries left: {left:?}");
}

#[test]
fn an_existing_output_is_replaced_only_with_force_and_never_a_users_file() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    learned(d);
    let relearn = |extra: &[&str]| {
        let mut args = vec!["learn", "--out", "prims", "raise-arms_0.bvh"];
        args.extend_from_slice(extra);
        primtrack(&args, d)
    };
    let o = relearn(&[]);
    common::fails(&o, "--force");
    ok(&relearn(&["--force"]));
    let set = primtrack::primitives::PrimitiveSet::load(&d.join("prims")).unwrap();
    assert_eq!(set.primitives.len(), 1);

    std::fs::write(d.join("prims/notes.txt"), "mine").unwrap();
    let o = relearn(&["--force"]);
    common::fails(&o, "notes.txt");
    assert_eq!(
        std::fs::read_to_string(d.join("prims/notes.txt")).unwrap(),
        "mine"
    );

    // --force replaces folders primtrack wrote, never a file.
    std::fs::write(d.join("file"), "mine").unwrap();
    ok(&primtrack(
        &[
            "synth",
            "raise-arms_0.bvh",
            "--size",
            "80x60",
            "--out",
            "seq",
        ],
        d,
    ));
    for cmd in [
        vec!["learn", "--out", "file", "--force", "raise-arms_0.bvh"],
        vec!["synth", "raise-arms_0.bvh", "--out", "file", "--force"],
        vec![
            "silhouette",
            "--frames",
            "seq/silhouettes",
            "--out",
            "file",
            "--force",
        ],
        vec!["demo", "--quick", "--out", "file", "--force"],
    ] {
        let o = primtrack(&cmd, d);
        assert!(!o.status.success(), "{cmd:?}");
        assert!(stderr(&o).contains("not a folder"), "{}", stderr(&o));
        assert_eq!(std::fs::read_to_string(d.join("file")).unwrap(), "mine");
    }
    no_temporaries(d);
}

#[test]
fn an_output_that_is_an_input_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    learned(d);
    let before = std::fs::read(d.join("raise-arms_0.bvh")).unwrap();
    let set_file = std::fs::read(d.join("prims/primitives.json")).unwrap();
    for cmd in [
        vec!["fk", "raise-arms_0.bvh", "--out", "raise-arms_0.bvh"],
        vec!["fk", "raise-arms_0.bvh", "--out", "./raise-arms_0.bvh"],
        vec!["primitives", "prims", "--plot", "prims/primitives.json"],
        vec!["learn", "--out", ".", "--force", "raise-arms_0.bvh"],
    ] {
        let o = primtrack(&cmd, d);
        assert!(!o.status.success(), "{cmd:?}");
        assert!(stderr(&o).contains("also an input"), "{}", stderr(&o));
    }
    assert_eq!(std::fs::read(d.join("raise-arms_0.bvh")).unwrap(), before);
    assert_eq!(
        std::fs::read(d.join("prims/primitives.json")).unwrap(),
        set_file
    );
}

/// Renders `seconds` of raise-arms to `seq/`.
fn sequence(d: &Path, seconds: f64) {
    primtrack::bvh::write(
        &take(Activity::RaiseArms, 9, seconds, 1).unwrap(),
        d.join("test.bvh"),
    )
    .unwrap();
    ok(&primtrack(
        &["synth", "test.bvh", "--size", "80x60", "--out", "seq"],
        d,
    ));
}

fn track(d: &Path, silhouettes: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "track",
        "--primitives",
        "prims",
        "--silhouettes",
        silhouettes,
        "--camera",
        "seq/camera.json",
        "--particles",
        "10",
        "--out",
        "out",
    ];
    args.extend_from_slice(extra);
    primtrack(&args, d)
}

#[test]
fn a_bad_frame_part_way_leaves_no_output() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    learned(d);
    sequence(d, 1.0);
    let n = names(&d.join("seq/silhouettes")).len();
    // A corrupt PNG, then a frame of another size, half-way through.
    for (case, bad) in [("corrupt", b"not a png".to_vec()), ("size", Vec::new())] {
        let sil = d.join(format!("sil-{case}"));
        std::fs::create_dir(&sil).unwrap();
        for name in names(&d.join("seq/silhouettes")) {
            std::fs::copy(d.join("seq/silhouettes").join(&name), sil.join(&name)).unwrap();
        }
        let victim = sil.join(format!("{:06}.png", n / 2));
        if bad.is_empty() {
            primtrack::imgproc::Mask::new(40, 30)
                .write_png(&victim)
                .unwrap();
        } else {
            std::fs::write(&victim, bad).unwrap();
        }
        let o = track(d, &format!("sil-{case}"), &["--overlay"]);
        assert!(!o.status.success(), "{case}");
        let err = stderr(&o);
        assert!(err.contains(&format!("frame {}", n / 2)), "{case}: {err}");
        assert!(!err.contains("wrote"), "{case}: {err}");
        assert!(
            !err.contains(".primtrack-"),
            "{case}: names a temporary: {err}"
        );
        assert!(!d.join("out").exists(), "{case}: partial output");
        no_temporaries(d);
    }

    // A failed rerun leaves the earlier output as it was.
    ok(&track(d, "seq/silhouettes", &[]));
    let frames = std::fs::read(d.join("out/frames.jsonl")).unwrap();
    let o = track(d, "sil-corrupt", &["--force"]);
    assert!(!o.status.success());
    assert_eq!(std::fs::read(d.join("out/frames.jsonl")).unwrap(), frames);
    no_temporaries(d);
}

#[test]
fn a_rerun_leaves_nothing_of_the_earlier_run() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    learned(d);
    sequence(d, 1.0);
    ok(&track(d, "seq/silhouettes", &["--overlay"]));
    let first = names(&d.join("out/overlays")).len();
    let sil = d.join("fewer");
    std::fs::create_dir(&sil).unwrap();
    for name in names(&d.join("seq/silhouettes")).iter().take(5) {
        std::fs::copy(d.join("seq/silhouettes").join(name), sil.join(name)).unwrap();
    }
    ok(&track(d, "fewer", &["--overlay", "--force"]));
    assert!(first > 5);
    assert_eq!(names(&d.join("out/overlays")).len(), 5);
    let lines = std::fs::read_to_string(d.join("out/frames.jsonl")).unwrap();
    assert_eq!(lines.lines().count(), 5);
    // Without --overlay, no overlays at all.
    ok(&track(d, "fewer", &["--force"]));
    assert!(!d.join("out/overlays").exists());
}

/// Starts `primtrack synth` on a long take and waits until it is writing.
fn start_long_synth(d: &Path) -> std::process::Child {
    primtrack::bvh::write(
        &take(Activity::RaiseArms, 3, 300.0, 1).unwrap(),
        d.join("long.bvh"),
    )
    .unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_primtrack"))
        .args(["synth", "long.bvh", "--size", "320x240", "--out", "seq"])
        .current_dir(d)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let writing = || {
        names(d)
            .iter()
            .filter(|n| n.starts_with(".seq.primtrack-tmp-"))
            .any(|t| std::fs::read_dir(d.join(t).join("silhouettes")).is_ok_and(|r| r.count() > 10))
    };
    while !writing() {
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("synth never started writing");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child
}

fn signal(child: &std::process::Child, name: &str) {
    let status = Command::new("kill")
        .args([format!("-{name}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

#[cfg(unix)]
#[test]
fn an_interrupted_run_leaves_nothing_and_a_killed_one_is_cleaned_up_next_time() {
    use std::os::unix::process::ExitStatusExt;
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for (name, code) in [("INT", 130), ("TERM", 143)] {
        let child = start_long_synth(d);
        signal(&child, name);
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(code), "SIG{name}");
        assert!(!d.join("seq").exists(), "SIG{name}");
        no_temporaries(d);
    }
    // kill -9 gives no chance to clean up: the next run does.
    let mut child = start_long_synth(d);
    signal(&child, "KILL");
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(9));
    assert!(names(d).iter().any(|n| n.contains(".primtrack-tmp-")));
    primtrack::bvh::write(
        &take(Activity::RaiseArms, 3, 0.5, 1).unwrap(),
        d.join("short.bvh"),
    )
    .unwrap();
    ok(&primtrack(
        &["synth", "short.bvh", "--size", "80x60", "--out", "seq"],
        d,
    ));
    no_temporaries(d);
    assert_eq!(names(&d.join("seq/silhouettes")).len(), 15);
}

#[test]
fn numbers_out_of_range_are_refused_before_any_work() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    learned(d);
    sequence(d, 0.5);
    for (option, value) in [
        ("--fps", "0"),
        ("--fps", "nan"),
        ("--fps", "-30"),
        ("--fps", "inf"),
        ("--particles", "0"),
        ("--particles", "1000000000"),
        ("--pose-sd", "0"),
        ("--switch-prob", "1"),
        ("--refine-heading", "-1"),
        ("--time-constant", "nan"),
        ("--time-constant", "-1"),
        ("--threads", "0"),
    ] {
        let o = track(d, "seq/silhouettes", &[&format!("{option}={value}")]);
        assert!(!o.status.success(), "{option} {value}");
        assert!(stderr(&o).contains(option), "{option}: {}", stderr(&o));
        assert!(!d.join("out").exists());
    }
    for (option, value) in [
        ("--points", "100000000"),
        ("--variance", "0"),
        ("--dims", "0"),
    ] {
        let o = primtrack(
            &["learn", "--out", "p2", option, value, "raise-arms_0.bvh"],
            d,
        );
        assert!(!o.status.success(), "{option} {value}");
        assert!(stderr(&o).contains(option), "{option}: {}", stderr(&o));
    }
}

#[test]
fn messages_say_each_thing_once_and_name_what_the_user_gave() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let o = primtrack(&["fk", "missing.bvh", "--out", "j.jsonl"], d);
    let err = stderr(&o);
    assert!(!o.status.success());
    assert!(err.contains("missing.bvh"), "{err}");
    assert_eq!(err.matches("os error 2").count(), 1, "{err}");
    // A folder where a file should go is named as given.
    std::fs::create_dir(d.join("j.jsonl")).unwrap();
    primtrack::bvh::write(
        &take(Activity::RaiseArms, 0, 0.5, 1).unwrap(),
        d.join("t.bvh"),
    )
    .unwrap();
    let o = primtrack(&["fk", "t.bvh", "--out", "j.jsonl"], d);
    let err = stderr(&o);
    assert!(!o.status.success());
    assert!(err.contains("j.jsonl") && err.contains("folder"), "{err}");
    assert!(!err.contains(".primtrack-"), "{err}");
    no_temporaries(d);
}
