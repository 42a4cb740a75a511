//! `primtrack synth` and `primtrack bench` run as the real binary in a
//! temporary folder: files written, exit codes, and errors on bad input.

mod common;

use primtrack::camera::Camera;
use primtrack::imgproc::Mask;
use std::path::Path;
use std::process::Output;

/// `primtrack ARGS` run in `dir`.
fn primtrack(dir: &Path, args: &[&str]) -> Output {
    common::primtrack(args, dir)
}

use common::stderr;

/// A fixture take named like a Bandai file so the activity comes from its name.
fn fixture(dir: &Path, name: &str) -> String {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/wave.bvh"))
            .unwrap();
    std::fs::write(dir.join(name), text).unwrap();
    name.to_string()
}

#[test]
fn synth_writes_silhouettes_camera_and_truth() {
    let d = tempfile::tempdir().unwrap();
    let a = fixture(d.path(), "wave-left-hand_normal_001.bvh");
    let b = fixture(d.path(), "walk_normal_001.bvh");
    let o = primtrack(
        d.path(),
        &[
            "synth",
            &a,
            &b,
            "--camera",
            "side",
            "--size",
            "96x72",
            "--out",
            "seq",
            "--overlay",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let seq = d.path().join("seq");
    let bvh = primtrack::bvh::read(d.path().join(&a)).unwrap();
    let n = 2 * bvh.motion.num_frames();
    let truth = primtrack::output::jsonl::read_joints(&seq.join("truth.jsonl")).unwrap();
    assert_eq!(truth.len(), n);
    for (i, t) in truth.iter().enumerate() {
        assert_eq!(t.frame, i);
        let want = if i < n / 2 { "wave-left-hand" } else { "walk" };
        assert_eq!(t.activity.as_deref(), Some(want));
        let names: Vec<&str> = t.joints.iter().map(|(n, _)| n.as_str()).collect();
        let sk: Vec<&str> = bvh
            .skeleton
            .joints
            .iter()
            .map(|j| j.name.as_str())
            .collect();
        assert_eq!(names, sk);
    }
    // The truth matches `primtrack fk` on the first take.
    let o = primtrack(d.path(), &["fk", &a, "--out", "fk.jsonl"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let fk = primtrack::output::jsonl::read_joints(&d.path().join("fk.jsonl")).unwrap();
    assert_eq!(fk[0].joints, truth[0].joints);
    let cam = Camera::read(&seq.join("camera.json")).unwrap();
    assert_eq!((cam.width(), cam.height()), (96, 72));
    for i in [0, n - 1] {
        let m = Mask::read(&seq.join(format!("silhouettes/{i:06}.png"))).unwrap();
        assert_eq!((m.width, m.height), (96, 72));
        assert!(m.count() > 50, "frame {i}: {} pixels", m.count());
        assert!(seq.join(format!("overlays/{i:06}.png")).is_file());
    }
    assert!(!seq.join(format!("silhouettes/{n:06}.png")).exists());

    // The written camera file drives a second run; --every keeps every 3rd frame.
    let o = primtrack(
        d.path(),
        &[
            "synth",
            &a,
            "--camera",
            "seq/camera.json",
            "--out",
            "seq2",
            "--every",
            "3",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let t2 = primtrack::output::jsonl::read_joints(&d.path().join("seq2/truth.jsonl")).unwrap();
    assert_eq!(t2.len(), (n / 2).div_ceil(3));
    assert_eq!(t2[1].joints, truth[3].joints);
}

#[test]
fn noise_is_reproducible_by_seed() {
    let d = tempfile::tempdir().unwrap();
    let a = fixture(d.path(), "wave_normal_001.bvh");
    let run = |out: &str, seed: &str| {
        let o = primtrack(
            d.path(),
            &[
                "synth", &a, "--size", "64x48", "--out", out, "--noise", "--seed", seed,
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        Mask::read(&d.path().join(out).join("silhouettes/000002.png")).unwrap()
    };
    let (x, y, z) = (run("a", "5"), run("b", "5"), run("c", "6"));
    assert_eq!(x, y);
    assert_ne!(x, z);
}

#[test]
fn an_azimuth_places_the_camera_from_the_world_whichever_way_the_take_faces() {
    let d = tempfile::tempdir().unwrap();
    let a = fixture(d.path(), "wave-left-hand_normal_001.bvh");
    let mut dirs = Vec::new();
    for az in ["0", "90", "-90"] {
        let out = format!("az{az}");
        let o = primtrack(
            d.path(),
            &[
                "synth",
                &a,
                "--azimuth",
                az,
                "--size",
                "96x72",
                "--out",
                &out,
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let cam = Camera::read(&d.path().join(out).join("camera.json")).unwrap();
        dirs.push(-cam.forward());
    }
    // Counter-clockwise about +y from +z: +z, +x, -x.
    for (dir, want) in dirs
        .iter()
        .zip([glam::DVec3::Z, glam::DVec3::X, glam::DVec3::NEG_X])
    {
        assert!((*dir - want).length() < 1e-9, "{dir} against {want}");
    }
}

#[test]
fn bad_input_fails_cleanly_and_leaves_no_folder() {
    let d = tempfile::tempdir().unwrap();
    let a = fixture(d.path(), "wave_normal_001.bvh");
    std::fs::write(d.path().join("bad.json"), "{\"width\": 320,").unwrap();
    std::fs::write(d.path().join("nan.bvh"), "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\nEnd Site\n{\nOFFSET 0 10 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\nnan\n").unwrap();
    std::fs::write(d.path().join("body.json"), "{\"radii\": {\"torso\": -1}}").unwrap();
    let cases: [(&[&str], &str); 8] = [
        (&["--camera", "back"], "not a preset"),
        (&["--azimuth", "inf"], "--azimuth"),
        (&["--camera", "bad.json"], "bad.json"),
        (&["--size", "0x240"], "out of range"),
        (&["--size", "100000x240"], "out of range"),
        (&["--size", "320"], "WIDTHxHEIGHT"),
        (&["--body", "body.json"], "body.json"),
        (&["--every", "0"], "--every"),
    ];
    for (extra, want) in cases {
        let mut args = vec!["synth", a.as_str(), "--out", "out"];
        args.extend_from_slice(extra);
        let o = primtrack(d.path(), &args);
        assert!(!o.status.success(), "{extra:?} should fail");
        assert!(stderr(&o).contains(want), "{extra:?}: {}", stderr(&o));
        assert!(!d.path().join("out").exists(), "{extra:?} left a folder");
    }
    let o = primtrack(d.path(), &["synth", "nan.bvh", "--out", "out"]);
    assert!(!o.status.success());
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    assert!(!d.path().join("out").exists());
    let names: Vec<_> = std::fs::read_dir(d.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(
        names.iter().all(|n| !n.to_string_lossy().contains("tmp")),
        "{names:?}"
    );
    // An existing, non-empty folder is never overwritten.
    std::fs::create_dir(d.path().join("full")).unwrap();
    std::fs::write(d.path().join("full/keep"), b"x").unwrap();
    let o = primtrack(d.path(), &["synth", &a, "--out", "full"]);
    assert!(!o.status.success());
    assert!(d.path().join("full/keep").is_file());
}

#[test]
fn bench_measures_a_peer_in_the_same_run() {
    let d = tempfile::tempdir().unwrap();
    // A stand-in for `../shared/peers/cv2_likelihood.py`: its output line,
    // with the arguments it was given.
    std::fs::write(
        d.path().join("peer.py"),
        "import sys\nprint(f\"peer {sys.argv[1]}x{sys.argv[2]} n={sys.argv[3]}: 1250 likelihood evals/s (1 thread)\")\n",
    )
    .unwrap();
    let o = primtrack(
        d.path(),
        &["bench", "--json", "--quick", "--peer", "peer.py"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        v["peer_likelihood_evals_per_s_1thread"].as_f64(),
        Some(1250.0)
    );
    let one = v["likelihood_evals_per_s_1thread"].as_f64().unwrap();
    let ratio = v["likelihood_1thread_over_peer"].as_f64().unwrap();
    // The rate in the JSON is rounded to a whole evaluation.
    assert!(
        (ratio - one / 1250.0).abs() <= 0.5 / 1250.0 + 1e-9,
        "{ratio} against {one} / 1250"
    );

    // A peer that cannot run (OpenCV missing) is an error naming it and
    // carrying its message.
    std::fs::write(
        d.path().join("broken.py"),
        "import sys\nsys.stderr.write(\"No module named cv2\\n\")\nsys.exit(1)\n",
    )
    .unwrap();
    let o = primtrack(d.path(), &["bench", "--quick", "--peer", "broken.py"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("broken.py") && e.contains("No module named cv2"),
        "{e}"
    );
}

#[test]
fn bench_prints_its_keys_as_json() {
    let d = tempfile::tempdir().unwrap();
    let o = primtrack(d.path(), &["bench", "--json", "--quick"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in [
        "likelihood_evals_per_s",
        "likelihood_evals_per_s_1thread",
        "track_fps_6x10_320x240",
        "track_fps_6x30_320x240",
        "track_fps_6x100_320x240",
        "track_fps_6x300_320x240",
        "track_fps_default_6_320x240",
        "track_fps_default_20_320x240",
        "track_cpu_ms_per_frame_default_6",
        "track_cpu_ms_per_frame_default_20",
        "exhaustive_s_per_frame",
        "exhaustive_exact_s_per_frame",
        "exhaustive_scored_per_frame",
        "silhouette_fps_320x240",
        "learn_s",
        "threads",
        "rhythm_cpu_ms_per_frame",
        "laterality_cpu_ms_per_frame",
    ] {
        let x = v[k].as_f64().unwrap_or_else(|| panic!("{k} missing: {v}"));
        assert!(x.is_finite() && x > 0.0, "{k} = {x}");
    }
    // Speeds are not asserted here (a loaded machine would fail them): the
    // criterion benches measure them: `benches/render.rs` the likelihood,
    // `benches/tracker.rs` frames/s against particles.

    // Every stored point of all six primitives is scored.
    let points: u64 = v["track_points_per_primitive"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_u64().unwrap())
        .sum();
    assert_eq!(v["track_primitives"], 6, "{v}");
    assert_eq!(v["track_primitives_20"], 20, "{v}");
    assert_eq!(v["exhaustive_points"].as_u64(), Some(points), "{v}");
    // The coarse-to-fine search scores fewer of them and finds the same best.
    assert!(v["exhaustive_scored_per_frame"].as_f64().unwrap() < points as f64);
    assert_eq!(v["exhaustive_same_best"], v["exhaustive_frames"], "{v}");
    let src = v["data_source"].as_str().unwrap();
    assert!(src == "bandai" || src == "parametric", "{src}");
    assert_eq!(v["isa"], primtrack::isa::name(), "{v}");
    assert_eq!(v["quick"], true);
}
