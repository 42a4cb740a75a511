//! `primtrack track` end to end on motion the project generates itself:
//! learn -> synth -> track, run as the real binary in a temporary folder.

use primtrack::parametric::{Activity, take};
use std::path::Path;
mod common;

use common::{ok, primtrack};

/// Writes takes, learns primitives and renders a two-activity test sequence.
fn setup(dir: &Path) {
    let mut learn = vec!["learn".to_string(), "--out".into(), "prims".into()];
    for a in [Activity::WaveLeftHand, Activity::RaiseArms] {
        for t in 0..3 {
            let name = format!("{}_{t}.bvh", a.name());
            primtrack::bvh::write(&take(a, t, 4.0, 5).unwrap(), dir.join(&name)).unwrap();
            learn.push(name);
        }
        let test = format!("{}_test.bvh", a.name());
        primtrack::bvh::write(&take(a, 50, 2.0, 5).unwrap(), dir.join(test)).unwrap();
    }
    let args: Vec<&str> = learn.iter().map(String::as_str).collect();
    ok(&primtrack(&args, dir));
    ok(&primtrack(
        &[
            "synth",
            "wave-left-hand_test.bvh",
            "raise-arms_test.bvh",
            "--camera",
            "front",
            "--size",
            "160x120",
            "--out",
            "seq",
        ],
        dir,
    ));
}

#[test]
fn track_writes_frames_motion_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    setup(d);
    let out = primtrack(
        &[
            "track",
            "--primitives",
            "prims",
            "--silhouettes",
            "seq/silhouettes",
            "--camera",
            "seq/camera.json",
            "--truth",
            "seq/truth.jsonl",
            "--particles",
            "30",
            "--overlay",
            "--out",
            "out",
        ],
        d,
    );
    ok(&out);
    let frames: Vec<serde_json::Value> = std::fs::read_to_string(d.join("out/frames.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let truth = primtrack::output::jsonl::read_joints(&d.join("seq/truth.jsonl")).unwrap();
    assert_eq!(frames.len(), truth.len());
    let f = &frames[40];
    for key in [
        "frame",
        "activity",
        "probabilities",
        "progress",
        "progress_activity",
        "joints",
        "joints_offline",
        "likelihood",
        "unknown",
        "likelihood_activity",
        "likelihood_probabilities",
        "fit",
        "outline_distance",
        "rhythm",
        "laterality",
        "activity_offline",
        "probabilities_offline",
        "unknown_offline",
    ] {
        assert!(f.get(key).is_some(), "missing {key} in {f}");
    }
    // The side of the change is a balance, where it is told at all.
    let sides: Vec<f64> = frames
        .iter()
        .filter_map(|f| f["laterality"].as_f64())
        .collect();
    assert!(!sides.is_empty());
    assert!(sides.iter().all(|b| (-1.0..=1.0).contains(b)));
    let sum = |k: &str| -> f64 {
        f[k].as_object()
            .unwrap()
            .values()
            .map(|v| v.as_f64().unwrap())
            .sum()
    };
    // The answer's probabilities and unknown's make 1, online and offline;
    // method (a)'s make 1 on their own.
    let u = f["unknown"].as_f64().unwrap();
    assert!((sum("probabilities") + u - 1.0).abs() < 1e-9);
    let u_off = f["unknown_offline"].as_f64().unwrap();
    assert!((sum("probabilities_offline") + u_off - 1.0).abs() < 1e-9);
    assert!((sum("likelihood_probabilities") - 1.0).abs() < 1e-9);
    // The answer follows the truth on most frames after the first second.
    let right = frames
        .iter()
        .zip(&truth)
        .skip(30)
        .filter(|(f, t)| f["activity"].as_str() == t.activity.as_deref())
        .count();
    assert!(
        right * 10 >= (frames.len() - 30) * 8,
        "{right} of {}",
        frames.len() - 30
    );
    // motion.bvh reads back (fk) to the joints of frames.jsonl.
    ok(&primtrack(
        &["fk", "out/motion.bvh", "--out", "fk.jsonl"],
        d,
    ));
    let fk = primtrack::output::jsonl::read_joints(&d.join("fk.jsonl")).unwrap();
    assert_eq!(fk.len(), frames.len());
    for (a, b) in fk.iter().zip(&frames) {
        for (name, p) in &a.joints {
            let q = &b["joints"][name];
            for k in 0..3 {
                assert!((p[k] - q[k].as_f64().unwrap()).abs() < 1e-6);
            }
        }
    }
    // The offline joints are the written joints through the smoother, and
    // nearer the truth than each frame's own.
    let point = |v: &serde_json::Value| {
        let c: Vec<f64> = (0..3).map(|k| v[k].as_f64().unwrap()).collect();
        glam::DVec3::new(c[0], c[1], c[2])
    };
    let joints = |f: &serde_json::Value, key: &str| -> Vec<glam::DVec3> {
        f.get(key)
            .and_then(|j| j.as_object())
            .map_or(Vec::new(), |j| j.values().map(point).collect())
    };
    let tracked: Vec<Vec<glam::DVec3>> = frames.iter().map(|f| joints(f, "joints")).collect();
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/run.json")).unwrap()).unwrap();
    let fps = run["fps"].as_f64().unwrap();
    let want = primtrack::smoothing::smooth_joints(&tracked, fps).unwrap();
    let (mut online, mut offline) = (0.0, 0.0);
    for ((f, w), t) in frames.iter().zip(&want).zip(&truth) {
        let got = joints(f, "joints_offline");
        assert_eq!(got.len(), w.len(), "{f}");
        for (a, b) in got.iter().zip(w) {
            assert!((*a - *b).length() < 1e-9, "{a} against {b}");
        }
        if got.is_empty() || f["frame"].as_u64().unwrap() < 30 {
            continue;
        }
        // Hips-relative, by name, as the eval measures.
        let error = |key: &str| {
            let at = |name: &str| point(&f[key][name]);
            let root = at(&t.joints[0].0);
            t.joints
                .iter()
                .map(|(name, p)| ((*p - t.joints[0].1) - (at(name) - root)).length())
                .sum::<f64>()
        };
        online += error("joints");
        offline += error("joints_offline");
    }
    assert!(offline < online, "offline {offline}, online {online}");
    assert!(d.join("out/activity.png").is_file());
    assert!(d.join("out/overlays/000000.png").is_file());
}

#[test]
fn same_seed_same_frames_whatever_the_threads() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    setup(d);
    let run = |threads: &str, out: &str| {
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
                "--seed",
                "9",
                "--threads",
                threads,
                "--out",
                out,
            ],
            d,
        ));
        std::fs::read_to_string(d.join(out).join("frames.jsonl")).unwrap()
    };
    assert_eq!(run("1", "a"), run("2", "b"));
}

#[test]
fn bad_input_is_reported_and_leaves_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    setup(d);
    // A camera whose size differs from the silhouettes'.
    let cam = std::fs::read_to_string(d.join("seq/camera.json")).unwrap();
    std::fs::write(
        d.join("big.json"),
        cam.replace("\"width\": 160", "\"width\": 200"),
    )
    .unwrap();
    let out = primtrack(
        &[
            "track",
            "--primitives",
            "prims",
            "--silhouettes",
            "seq/silhouettes",
            "--camera",
            "big.json",
            "--out",
            "o1",
        ],
        d,
    );
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("160x120"));
    // An unreadable frame in the middle: an error naming it, and no output
    // (a run is whole or absent).
    std::fs::write(d.join("seq/silhouettes/000020.png"), b"not a png").unwrap();
    let out = primtrack(
        &[
            "track",
            "--primitives",
            "prims",
            "--silhouettes",
            "seq/silhouettes",
            "--camera",
            "seq/camera.json",
            "--particles",
            "10",
            "--out",
            "o2",
        ],
        d,
    );
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("000020.png") || err.contains("frame 20"),
        "{err}"
    );
    assert!(!d.join("o2").exists());
    // Primitives that are not a primitive set.
    let out = primtrack(
        &[
            "track",
            "--primitives",
            "seq",
            "--silhouettes",
            "seq/silhouettes",
            "--out",
            "o3",
        ],
        d,
    );
    assert!(!out.status.success());
}

#[test]
fn track_writes_the_camera_it_used_and_presets_take_elevation_and_pitch() {
    use primtrack::camera::Camera;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    setup(d);
    let track = |camera: &[&str], silhouettes: &str, out: &str| {
        let mut args = vec![
            "track",
            "--primitives",
            "prims",
            "--silhouettes",
            silhouettes,
            "--particles",
            "5",
            "--out",
            out,
            "--camera",
        ];
        args.extend(camera);
        primtrack(&args, d)
    };
    ok(&track(&["seq/camera.json"], "seq/silhouettes", "given"));
    assert_eq!(
        Camera::read(&d.join("given/camera.json")).unwrap(),
        Camera::read(&d.join("seq/camera.json")).unwrap()
    );
    // A camera 25 degrees above the figure, rendered and then tracked.
    ok(&primtrack(
        &[
            "synth",
            "raise-arms_test.bvh",
            "--camera",
            "front",
            "--elevation",
            "25",
            "--size",
            "160x120",
            "--out",
            "raised",
        ],
        d,
    ));
    let up = glam::DVec3::Y;
    let rendered = Camera::read(&d.join("raised/camera.json")).unwrap();
    assert!((rendered.pitch_deg(up) - 25.0).abs() < 1e-9);
    ok(&track(
        &["front", "--elevation", "25", "--pitch", "20"],
        "raised/silhouettes",
        "raised-out",
    ));
    let used = Camera::read(&d.join("raised-out/camera.json")).unwrap();
    let own_up = glam::DVec3::from_array(used.spec().up);
    assert!(
        (used.pitch_deg(own_up) - 20.0).abs() < 1e-9,
        "{}",
        used.pitch_deg(own_up)
    );
    assert!(used.position().y > rendered.position().y - 100.0);
    let refused = track(
        &["seq/camera.json", "--elevation", "10"],
        "seq/silhouettes",
        "no1",
    );
    common::fails(&refused, "go with a camera preset");
    let refused = track(&["front", "--pitch", "95"], "seq/silhouettes", "no2");
    common::fails(&refused, "--pitch");
    assert!(!d.join("no1").exists() && !d.join("no2").exists());
}

#[test]
fn an_estimated_camera_tracks_as_if_its_elevation_were_given() {
    use primtrack::camera::Camera;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    setup(d);
    let track = |camera: &str, extra: &[&str], out: &str| {
        let mut args = vec![
            "track",
            "--primitives",
            "prims",
            "--silhouettes",
            "seq/silhouettes",
            "--particles",
            "5",
            "--camera",
            camera,
            "--out",
            out,
        ];
        args.extend(extra);
        primtrack(&args, d)
    };
    let json = |path: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join(path)).unwrap()).unwrap()
    };
    ok(&track(
        "front",
        &["--estimate-camera", "--estimate-frames", "8"],
        "auto",
    ));
    let run = json("auto/run.json");
    let est = &run["camera_estimate"];
    assert_eq!(est["frames"], 8);
    let tried = est["tried"].as_array().unwrap();
    assert!(tried.len() >= 7, "{est}");
    let score = |t: &serde_json::Value| t["mean_log_likelihood"].as_f64().unwrap();
    let best = tried.iter().max_by(|a, b| score(a).total_cmp(&score(b)));
    let elevation = est["elevation_deg"].as_f64().unwrap();
    assert_eq!(best.unwrap()["elevation_deg"].as_f64().unwrap(), elevation);
    // Every frame read ahead for the search is tracked, once, in order,
    // as if the elevation found had been given.
    let frames = |out: &str| std::fs::read_to_string(d.join(out).join("frames.jsonl")).unwrap();
    let n = std::fs::read_dir(d.join("seq/silhouettes"))
        .unwrap()
        .count();
    assert_eq!(frames("auto").lines().count(), n);
    ok(&track(
        "front",
        &["--elevation", &elevation.to_string()],
        "given",
    ));
    assert_eq!(frames("auto"), frames("given"));
    let camera = |out: &str| Camera::read(&d.join(out).join("camera.json")).unwrap();
    assert_eq!(camera("auto"), camera("given"));
    assert!(json("given/run.json")["camera_estimate"].is_null());
    // A view given, a camera file, or frames without the search are refused.
    let refused = [
        (
            "front",
            &["--estimate-camera", "--elevation", "10"][..],
            "no elevation, pitch or azimuth",
        ),
        (
            "front",
            &["--estimate-camera", "--azimuth", "10"][..],
            "no elevation, pitch or azimuth",
        ),
        (
            "front",
            &["--estimate-frames", "4"][..],
            "--estimate-camera",
        ),
        ("seq/camera.json", &["--estimate-camera"][..], "preset"),
    ];
    for (cam, extra, says) in refused {
        common::fails(&track(cam, extra, "no"), says);
        assert!(!d.join("no").exists());
    }
}
