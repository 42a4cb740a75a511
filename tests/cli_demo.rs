//! `primtrack demo` as the real binary in a temporary folder: every file is
//! written, the report's figures are finite and good enough, the run is
//! reproducible, and a folder that is not an earlier demo's is left alone.

mod common;

use common::{ok, primtrack};

fn number(v: &serde_json::Value, path: &[&str]) -> f64 {
    let mut x = v;
    for p in path {
        x = &x[*p];
    }
    let n = x
        .as_f64()
        .unwrap_or_else(|| panic!("{path:?} is not a number: {x}"));
    assert!(n.is_finite(), "{path:?} = {n}");
    n
}

#[test]
fn quick_demo_writes_everything_with_measured_accuracy() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let out = primtrack(&["demo", "--quick", "--out", "run"], dir);
    ok(&out);
    let run = dir.join("run");
    for f in [
        "primitives/primitives.json",
        "sequence/camera.json",
        "sequence/truth.jsonl",
        "sequence/silhouettes/000000.png",
        "frames.jsonl",
        "motion.bvh",
        "activity.png",
        "overlays.gif",
        "report.md",
        "report.json",
    ] {
        let p = run.join(f);
        assert!(
            p.is_file() && p.metadata().unwrap().len() > 0,
            "{f} missing"
        );
    }
    // Nothing staged is left beside the folder.
    let names: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["run"]);

    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("report.json")).unwrap()).unwrap();
    let frames = number(&report, &["frames"]) as usize;
    // Three activities of 2 s at 30 frames/s.
    assert_eq!(frames, 180);
    let lines = std::fs::read_to_string(run.join("frames.jsonl")).unwrap();
    assert_eq!(lines.lines().count(), frames);
    let truth = std::fs::read_to_string(run.join("sequence/truth.jsonl")).unwrap();
    assert_eq!(truth.lines().count(), frames);
    assert_eq!(
        std::fs::read_dir(run.join("sequence/silhouettes"))
            .unwrap()
            .count(),
        frames
    );
    let bvh = primtrack::bvh::read(run.join("motion.bvh")).unwrap();
    assert_eq!(bvh.motion.num_frames(), frames);
    primtrack::primitives::PrimitiveSet::load(&run.join("primitives")).unwrap();

    for m in ["method_a", "method_b"] {
        for k in ["overall", "after_first_second"] {
            let v = number(&report, &[m, k]);
            assert!((0.0..=1.0).contains(&v), "{m}.{k} = {v}");
        }
    }
    // Measured on seeds 1..3 and the default: 93% overall, 100% after the
    // first second of each activity; errors 1.3 to 4 cm.
    assert!(number(&report, &["method_a", "overall"]) >= 0.8);
    assert!(number(&report, &["method_a", "after_first_second"]) >= 0.9);
    let err = number(&report, &["joint_error_cm"]);
    assert!(err > 0.0 && err < 6.0, "joint error {err} cm");
    assert!(number(&report, &["frames_per_s"]) > 0.0);
    let segs = report["segments"].as_array().unwrap();
    assert_eq!(segs.len(), 3);
    for s in segs {
        number(s, &["method_a", "overall"]);
        number(s, &["joint_error_cm"]);
    }

    // The markdown quotes the same figures as the JSON.
    let md = std::fs::read_to_string(run.join("report.md")).unwrap();
    let a = format!("{:.1}%", 100.0 * number(&report, &["method_a", "overall"]));
    assert!(md.contains(&a), "report.md lacks {a}");
    assert!(md.contains(&format!("{err:.2} cm")));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(&a), "summary lacks {a}: {stderr}");

    // The GIF holds every second frame.
    use image::AnimationDecoder;
    let gif = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(run.join("overlays.gif")).unwrap(),
    ))
    .unwrap();
    assert_eq!(gif.into_frames().count(), frames.div_ceil(2));

    // A rerun refuses the earlier output, and with --force replaces it
    // with the same tracking.
    let again = primtrack(&["demo", "--quick", "--out", "run"], dir);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    ok(&primtrack(
        &["demo", "--quick", "--out", "run", "--force"],
        dir,
    ));
    assert_eq!(
        std::fs::read_to_string(run.join("frames.jsonl")).unwrap(),
        lines
    );
    // Another seed tracks differently.
    ok(&primtrack(
        &["demo", "--quick", "--seed", "5", "--out", "other"],
        dir,
    ));
    assert_ne!(
        std::fs::read_to_string(dir.join("other/frames.jsonl")).unwrap(),
        lines
    );
}

#[test]
fn refuses_a_folder_that_is_not_a_demo_output() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::create_dir(dir.join("mine")).unwrap();
    std::fs::write(dir.join("mine/notes.txt"), "keep").unwrap();
    let out = primtrack(&["demo", "--quick", "--out", "mine", "--force"], dir);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("mine") && err.contains("refusing"), "{err}");
    let names: Vec<_> = std::fs::read_dir(dir.join("mine"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["notes.txt"]);
    assert_eq!(std::fs::read_dir(dir).unwrap().count(), 1);
    let out = primtrack(&["demo", "--quick", "--particles", "0", "--out", "x"], dir);
    assert!(!out.status.success());
    assert!(!dir.join("x").exists());
}
