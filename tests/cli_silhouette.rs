//! `primtrack silhouette` run as a program on small clips made with ffmpeg.

mod common;

use primtrack::imgproc::{Mask, RgbFrame};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `primtrack ARGS` run in the current folder.
fn primtrack(args: &[&str]) -> Output {
    common::primtrack(args, Path::new("."))
}

/// 20 frames at 10 fps, 64x48: a 12x20 red box sliding right over grey
/// (or all black).
fn make_clip(dir: &Path, name: &str, black: bool) -> PathBuf {
    let path = dir.join(name);
    let graph = if black {
        "color=c=black:s=64x48:r=10:d=2".to_string()
    } else {
        "color=c=gray:s=64x48:r=10:d=2[bg];color=c=red:s=12x20:r=10:d=2[fg];\
         [bg][fg]overlay=x='4+t*20':y=14"
            .to_string()
    };
    let st = Command::new("ffmpeg")
        .args(["-v", "error", "-y", "-f", "lavfi", "-i", &graph])
        .args(["-frames:v", "20", "-c:v", "mpeg4", "-q:v", "2"])
        .arg(&path)
        .status()
        .unwrap();
    assert!(st.success());
    path
}

/// A temporary folder, when ffmpeg is there to make clips in it.
fn ffmpeg_tempdir() -> Option<tempfile::TempDir> {
    common::ffmpeg_available().then(|| tempfile::tempdir().unwrap())
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn no_leftovers(dir: &Path) {
    let names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".out"))
        .collect();
    assert!(names.is_empty(), "staging folders left behind: {names:?}");
}

#[test]
fn videos_of_each_container_give_the_moving_box() {
    let Some(dir) = ffmpeg_tempdir() else { return };
    for ext in ["avi", "mp4", "mov"] {
        let clip = make_clip(dir.path(), &format!("box.{ext}"), false);
        let out = dir.path().join(format!("out_{ext}"));
        let o = primtrack(&[
            "silhouette",
            "--video",
            s(&clip),
            "--out",
            s(&out),
            "--overlay",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["frames"], 20, "{ext}");
        for k in [0usize, 10, 19] {
            let m = Mask::read(&out.join(format!("{k:06}.png"))).unwrap();
            assert_eq!((m.width, m.height), (64, 48));
            // The box is 240 pixels; codec blur moves its edge by a pixel or so.
            let mut truth = Mask::new(64, 48);
            let x0 = 4 + 2 * k;
            for y in 14..34 {
                for x in x0..(x0 + 12).min(64) {
                    truth.set(x, y, 1);
                }
            }
            assert!(
                m.iou(&truth) > 0.8,
                "{ext} frame {k}: IoU {}",
                m.iou(&truth)
            );
            assert!(out.join("overlays").join(format!("{k:06}.png")).is_file());
        }
    }
    no_leftovers(dir.path());
}

#[test]
fn size_step_and_background_options() {
    let Some(dir) = ffmpeg_tempdir() else { return };
    let clip = make_clip(dir.path(), "box.avi", false);
    let bg = dir.path().join("bg.png");
    let mut grey = RgbFrame::new(64, 48);
    grey.data.fill(128);
    grey.write_png(&bg).unwrap();
    let out = dir.path().join("out");
    let o = primtrack(&[
        "silhouette",
        "--video",
        s(&clip),
        "--background",
        s(&bg),
        "--out",
        s(&out),
        "--size",
        "32x24",
        "--start",
        "2",
        "--end",
        "12",
        "--step",
        "3",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let masks = common::files_with_ext(&out, "png");
    assert_eq!(masks.len(), 4); // frames 2, 5, 8, 11
    let m = Mask::read(&masks[0]).unwrap();
    assert_eq!((m.width, m.height), (32, 24));
    assert!(m.count() > 30 && m.count() < 90, "{}", m.count());

    // A background of another size.
    RgbFrame::new(40, 30).write_png(&bg).unwrap();
    let out2 = dir.path().join("out2");
    let o = primtrack(&[
        "silhouette",
        "--video",
        s(&clip),
        "--background",
        s(&bg),
        "--out",
        s(&out2),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("40x30") && err.contains("64x48"), "{err}");
    assert!(!out2.exists());

    // An existing, non-empty output folder is kept unless --force.
    let o = primtrack(&["silhouette", "--video", s(&clip), "--out", s(&out)]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    let o = primtrack(&[
        "silhouette",
        "--video",
        s(&clip),
        "--out",
        s(&out),
        "--force",
    ]);
    assert!(o.status.success());
    assert_eq!(common::files_with_ext(&out, "png").len(), 20);
    no_leftovers(dir.path());
}

#[test]
fn bad_inputs_fail_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // Missing video.
    let missing = dir.path().join("missing.avi");
    let o = primtrack(&["silhouette", "--video", s(&missing), "--out", s(&out)]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.avi"));
    // Frames of changing size in an image sequence.
    let frames = dir.path().join("frames");
    std::fs::create_dir(&frames).unwrap();
    for i in 0..4 {
        let side = if i == 2 { 20 } else { 16 };
        RgbFrame::new(side, 12)
            .write_png(&frames.join(format!("{i:03}.png")))
            .unwrap();
    }
    let o = primtrack(&[
        "silhouette",
        "--frames",
        s(&frames),
        "--out",
        s(&out),
        "--threshold",
        "30",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("002.png") && err.contains("20x12"), "{err}");
    // Neither input: a usage error from the argument parser.
    assert!(
        !primtrack(&["silhouette", "--out", s(&out)])
            .status
            .success()
    );
    assert!(!out.exists());
    no_leftovers(dir.path());
    if !common::ffmpeg_available() {
        return;
    }
    // A file that is not a video.
    let junk = dir.path().join("junk.mov");
    std::fs::write(&junk, b"definitely not a video").unwrap();
    let o = primtrack(&["silhouette", "--video", s(&junk), "--out", s(&out)]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("junk.mov"));
    // Audio only: no video stream.
    let audio = dir.path().join("tone.wav");
    let st = Command::new("ffmpeg")
        .args(["-v", "error", "-y", "-f", "lavfi", "-i", "sine=d=0.2"])
        .arg(&audio)
        .status()
        .unwrap();
    assert!(st.success());
    let o = primtrack(&["silhouette", "--video", s(&audio), "--out", s(&out)]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no video stream"));
    assert!(!out.exists());
    no_leftovers(dir.path());
}

#[test]
fn an_all_black_clip_warns_and_gives_empty_masks() {
    let Some(dir) = ffmpeg_tempdir() else { return };
    let clip = make_clip(dir.path(), "black.mp4", true);
    let out = dir.path().join("out");
    let o = primtrack(&["silhouette", "--video", s(&clip), "--out", s(&out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("black"));
    let masks = common::files_with_ext(&out, "png");
    assert_eq!(masks.len(), 20);
    assert!(masks.iter().all(|p| Mask::read(p).unwrap().count() == 0));
}

#[test]
fn the_frame_rate_comes_from_the_video_and_track_takes_the_same_options() {
    let Some(dir) = ffmpeg_tempdir() else { return };
    let d = dir.path();
    let clip = make_clip(d, "box.avi", false);
    let out = d.join("sil");
    let o = primtrack(&[
        "silhouette",
        "--video",
        s(&clip),
        "--step",
        "2",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["fps"].as_f64(), Some(10.0));
    assert_eq!(summary["output_fps"].as_f64(), Some(5.0));
    assert_eq!(summary["frames"], 10);

    // A primitive set to track with.
    let mut learn = vec![
        "learn".to_string(),
        "--out".into(),
        s(&d.join("prims")).into(),
    ];
    for t in 0..2 {
        let p = d.join(format!("raise-arms_{t}.bvh"));
        let take =
            primtrack::parametric::take(primtrack::parametric::Activity::RaiseArms, t, 2.0, 1);
        primtrack::bvh::write(&take.unwrap(), &p).unwrap();
        learn.push(s(&p).into());
    }
    let learn: Vec<&str> = learn.iter().map(String::as_str).collect();
    let o = primtrack(&learn);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run = |extra: &[&str], name: &str| -> serde_json::Value {
        let tracked = d.join(name);
        let prims = d.join("prims");
        let mut args = vec![
            "track",
            "--primitives",
            s(&prims),
            "--particles",
            "5",
            "--out",
            s(&tracked),
        ];
        args.extend_from_slice(extra);
        let o = primtrack(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let bvh = primtrack::bvh::read(tracked.join("motion.bvh")).unwrap();
        let run: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(tracked.join("run.json")).unwrap())
                .unwrap();
        let fps = run["fps"].as_f64().unwrap();
        assert!((bvh.motion.frame_time - 1.0 / fps).abs() < 1e-9);
        assert_eq!(
            run["frames"].as_array().unwrap().len(),
            bvh.motion.num_frames()
        );
        run
    };
    // The video's rate over the step, and the options of silhouette.
    let r = run(
        &[
            "--video",
            s(&clip),
            "--start",
            "4",
            "--end",
            "14",
            "--step",
            "2",
            "--size",
            "32x24",
        ],
        "t1",
    );
    assert_eq!(r["fps"].as_f64(), Some(5.0));
    assert_eq!(r["fps_source"], "video");
    let frames = r["frames"].as_array().unwrap();
    let source: Vec<u64> = frames
        .iter()
        .map(|f| f["source_frame"].as_u64().unwrap())
        .collect();
    assert_eq!(source, [4, 6, 8, 10, 12]);
    assert!((frames[1]["time_s"].as_f64().unwrap() - 0.6).abs() < 1e-9);
    assert_eq!(r["camera"]["width"], 32);
    // The silhouette folder's recorded rate; --fps overrides both.
    let r = run(&["--silhouettes", s(&out)], "t2");
    assert_eq!(
        (r["fps"].as_f64(), &r["fps_source"]),
        (Some(5.0), &"summary.json".into())
    );
    let r = run(&["--silhouettes", s(&out), "--fps", "12.5"], "t3");
    assert_eq!(r["fps"].as_f64(), Some(12.5));
}
