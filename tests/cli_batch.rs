//! `primtrack batch` end to end: 8 short videos made with `synth` and
//! ffmpeg, tracked into one folder; a killed batch resumed; a bad video
//! recorded while the rest go on.

use primtrack::parametric::Activity;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
mod common;

use common::{ffmpeg_available, ok, primtrack, stderr};

const VIDEOS: usize = 8;

/// The primitives `prims/`, the videos `v0.mkv`..`v7.mkv` (lossless, 160x120,
/// 2 s each, alternating two activities) and a black background `black.png`,
/// made once for every test of this file.
fn fixture() -> Option<&'static Path> {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    if !ffmpeg_available() {
        return None;
    }
    Some(
        DIR.get_or_init(|| {
            let dir = tempfile::tempdir().unwrap();
            let d = dir.path();
            let acts = [Activity::WaveLeftHand, Activity::RaiseArms];
            common::learn_parametric(d, &acts, 3, 4.0, 5, "prims");
            for i in 0..VIDEOS {
                let name = format!("test_{i}.bvh");
                let take = primtrack::parametric::take(acts[i % 2], 40 + i as u64, 2.0, 5).unwrap();
                primtrack::bvh::write(&take, d.join(&name)).unwrap();
                let seq = format!("seq{i}");
                ok(&primtrack(
                    &[
                        "synth", &name, "--camera", "front", "--size", "160x120", "--out", &seq,
                    ],
                    d,
                ));
                let status = std::process::Command::new("ffmpeg")
                    .args(["-loglevel", "error", "-framerate", "30", "-i"])
                    .arg(format!("{seq}/silhouettes/%06d.png"))
                    .args(["-c:v", "ffv1"])
                    .arg(format!("v{i}.mkv"))
                    .current_dir(d)
                    .status()
                    .unwrap();
                assert!(status.success(), "ffmpeg could not encode {seq}");
            }
            primtrack::imgproc::Mask::new(160, 120)
                .write_png(&d.join("black.png"))
                .unwrap();
            dir
        })
        .path(),
    )
}

fn videos() -> Vec<String> {
    (0..VIDEOS).map(|i| format!("v{i}.mkv")).collect()
}

fn batch_args<'a>(out: &'a str, videos: &'a [String]) -> Vec<&'a str> {
    let mut args = vec![
        "batch",
        "--primitives",
        "prims",
        "--out",
        out,
        "--background",
        "black.png",
        "--particles",
        "20",
    ];
    args.extend(videos.iter().map(String::as_str));
    args
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

fn read(p: PathBuf) -> Vec<u8> {
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn batch_tracks_every_video_as_track_does() {
    let Some(d) = fixture() else { return };
    let vs = videos();
    ok(&primtrack(&batch_args("all", &vs), d));
    let s = summary(&d.join("all"));
    assert_eq!(s["done"], VIDEOS);
    assert_eq!(s["failed"], 0);
    for (i, v) in s["videos"].as_array().unwrap().iter().enumerate() {
        assert_eq!(v["status"], "done", "{v}");
        assert_eq!(v["out"], format!("v{i}"));
        let frames = common::names(&d.join(format!("seq{i}/silhouettes"))).len();
        assert_eq!(v["frames"], frames, "{v}");
        let counted: u64 = v["activity_counts"]
            .as_object()
            .unwrap()
            .values()
            .map(|n| n.as_u64().unwrap())
            .sum();
        assert!(counted as usize <= frames);
        assert!(v["fps"].as_f64().unwrap() > 0.0);
    }
    // The same files as `track` writes for the video alone.
    ok(&primtrack(
        &[
            "track",
            "--primitives",
            "prims",
            "--video",
            "v3.mkv",
            "--background",
            "black.png",
            "--particles",
            "20",
            "--out",
            "one",
        ],
        d,
    ));
    for f in ["frames.jsonl", "motion.bvh", "activity.png"] {
        assert!(
            read(d.join("one").join(f)) == read(d.join("all/v3").join(f)),
            "{f} differs between batch and track"
        );
    }
}

#[test]
fn batch_estimates_each_videos_camera_as_track_does() {
    let Some(d) = fixture() else { return };
    let vs = videos();
    let estimate = ["--estimate-camera", "--estimate-frames", "5"];
    let mut args = batch_args("estimated", &vs[..2]);
    args.extend(estimate);
    ok(&primtrack(&args, d));
    let mut args = vec![
        "track",
        "--primitives",
        "prims",
        "--video",
        "v1.mkv",
        "--background",
        "black.png",
        "--particles",
        "20",
        "--out",
        "one-estimated",
    ];
    args.extend(estimate);
    ok(&primtrack(&args, d));
    for f in ["frames.jsonl", "camera.json"] {
        assert!(
            read(d.join("one-estimated").join(f)) == read(d.join("estimated/v1").join(f)),
            "{f} differs between batch and track"
        );
    }
    let run: serde_json::Value =
        serde_json::from_slice(&read(d.join("estimated/v0/run.json"))).unwrap();
    assert_eq!(run["camera_estimate"]["frames"], 5);
    let mut args = batch_args("never", &vs[..1]);
    args.extend(["--estimate-camera", "--pitch", "5"]);
    common::fails(&primtrack(&args, d), "--pitch");
    assert!(!d.join("never").exists());
}

#[test]
fn a_killed_batch_resumes_with_only_the_rest() {
    let Some(d) = fixture() else { return };
    let vs = videos();
    let out = d.join("killed");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_primtrack"))
        .args(batch_args("killed", &vs))
        .current_dir(d)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let done_now = || {
        (0..VIDEOS)
            .filter(|i| out.join(format!("v{i}/.primtrack.json")).is_file())
            .count()
    };
    while done_now() == 0 {
        assert!(child.try_wait().unwrap().is_none(), "batch ended early");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done_before = done_now();
    assert!(
        done_before < VIDEOS,
        "the batch finished before it was killed"
    );
    // Nothing half-written under a video's name.
    for i in 0..VIDEOS {
        let dir = out.join(format!("v{i}"));
        if dir.exists() {
            assert!(
                primtrack::output::batch::is_done(&dir),
                "{} is incomplete",
                dir.display()
            );
        }
    }
    let marker = |i: usize| {
        std::fs::metadata(out.join(format!("v{i}/.primtrack.json")))
            .and_then(|m| m.modified())
            .ok()
    };
    let before: Vec<_> = (0..VIDEOS).map(marker).collect();
    let rerun = primtrack(&batch_args("killed", &vs), d);
    ok(&rerun);
    assert!(
        stderr(&rerun).contains(&format!("{done_before} of {VIDEOS} videos already done")),
        "{}",
        stderr(&rerun)
    );
    for (i, b) in before.iter().enumerate() {
        if b.is_some() {
            assert_eq!(*b, marker(i), "v{i} was tracked again");
        }
    }
    let s = summary(&out);
    assert_eq!(s["done"], VIDEOS, "{s}");
    // The resumed folders hold what an uninterrupted batch writes.
    ok(&primtrack(&batch_args("whole", &vs), d));
    for i in 0..VIDEOS {
        let f = format!("v{i}/frames.jsonl");
        assert!(read(out.join(&f)) == read(d.join("whole").join(&f)), "{f}");
    }
    // No temporaries left behind by the killed run.
    let leftovers: Vec<String> = common::names(&out)
        .into_iter()
        .filter(|n| n.contains("primtrack-tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn a_bad_video_is_recorded_and_the_rest_go_on() {
    let Some(d) = fixture() else { return };
    std::fs::write(d.join("broken.mkv"), b"not a video").unwrap();
    std::fs::write(
        d.join("list.csv"),
        "video,background,camera\nv0.mkv,black.png,front\nbroken.mkv,,\nv1.mkv,black.png,\n",
    )
    .unwrap();
    let run = primtrack(
        &[
            "batch",
            "--primitives",
            "prims",
            "--out",
            "mixed",
            "--manifest",
            "list.csv",
            "--particles",
            "10",
        ],
        d,
    );
    common::fails(&run, "1 of 3 videos failed");
    let s = summary(&d.join("mixed"));
    let v = s["videos"].as_array().unwrap();
    assert_eq!(
        v.iter()
            .map(|v| v["status"].as_str().unwrap())
            .collect::<Vec<_>>(),
        ["done", "failed", "done"]
    );
    assert!(
        v[1]["error"].as_str().unwrap().contains("broken.mkv"),
        "{}",
        v[1]
    );
    assert!(!d.join("mixed/broken").exists());
}

#[test]
fn a_folder_that_is_not_a_batch_is_refused() {
    let Some(d) = fixture() else { return };
    std::fs::create_dir_all(d.join("mine")).unwrap();
    std::fs::write(d.join("mine/notes.txt"), "keep").unwrap();
    let vs = videos();
    let run = primtrack(&batch_args("mine", &vs[..1]), d);
    common::fails(&run, "not an earlier batch");
    assert_eq!(common::names(&d.join("mine")), ["notes.txt"]);
}
