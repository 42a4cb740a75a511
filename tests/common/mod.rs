//! Shared test helpers: locating the real data folder.
#![allow(dead_code)]

use std::path::PathBuf;

/// The real data folder, or `None` (with a message) when it is absent.
/// Under CI (`CI=true`) a missing folder is a test failure.
pub fn data_dir() -> Option<PathBuf> {
    match primtrack::datasets::find_data_dir() {
        Some(d) => Some(d),
        None => {
            let d = primtrack::datasets::data_dir();
            if std::env::var("CI").is_ok_and(|v| v == "true") {
                panic!(
                    "data folder {} is missing (set {} to it)",
                    d.display(),
                    primtrack::datasets::DATA_ENV
                );
            }
            eprintln!(
                "skipping: data folder {} not found (set {})",
                d.display(),
                primtrack::datasets::DATA_ENV
            );
            None
        }
    }
}

/// Every file with extension `ext` in `dir`, sorted.
pub fn files_with_ext(dir: &std::path::Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    v.sort();
    v
}

/// Compares a mask with the golden file `tests/data/truth/NAME`: passes when
/// their IoU is at least `min_iou` (so a few changed pixels are not a
/// failure). With `REGENERATE=1` it rewrites the golden file instead.
pub fn compare_mask_with_golden(mask: &primtrack::imgproc::Mask, name: &str, min_iou: f64) {
    let path = PathBuf::from("tests/data/truth").join(name);
    if std::env::var("REGENERATE").is_ok_and(|v| v == "1") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        mask.write_png(&path).unwrap();
        eprintln!("regenerated {}", path.display());
        return;
    }
    let want = primtrack::imgproc::Mask::read(&path)
        .unwrap_or_else(|e| panic!("{e} (run with REGENERATE=1 to create it)"));
    assert_eq!(
        (mask.width, mask.height),
        (want.width, want.height),
        "{name}: size"
    );
    let iou = mask.iou(&want);
    assert!(
        iou >= min_iou,
        "{name}: IoU {iou} with the golden mask, want >= {min_iou}"
    );
}

/// Whether the `ffmpeg` and `ffprobe` programs run. Absent, tests that need
/// them skip with a message, except under CI (`CI=true`), where they fail.
pub fn ffmpeg_available() -> bool {
    let ok = ["ffmpeg", "ffprobe"].iter().all(|p| {
        std::process::Command::new(p)
            .arg("-version")
            .output()
            .is_ok_and(|o| o.status.success())
    });
    if !ok {
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!("ffmpeg/ffprobe not found (apt-get install ffmpeg)");
        }
        eprintln!("skipping: ffmpeg/ffprobe not found");
    }
    ok
}

/// Runs the real `primtrack` binary with `args` in folder `dir`.
pub fn primtrack(args: &[&str], dir: &std::path::Path) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_primtrack"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run primtrack")
}

/// A run's error output as text.
pub fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Asserts that a run succeeded, showing its stderr otherwise.
pub fn ok(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Asserts that a run failed and that its error output says `says`.
pub fn fails(out: &std::process::Output, says: &str) {
    let err = stderr(out);
    assert!(!out.status.success(), "succeeded; stderr: {err}");
    assert!(err.contains(says), "stderr does not say {says:?}: {err}");
}

/// Path of Bandai take `i` (1-based) of `activity`, style `normal`.
pub fn bandai_take(dir: &std::path::Path, activity: &str, i: usize) -> PathBuf {
    dir.join(format!("bandai/bvh/{activity}_normal_{i:03}.bvh"))
}

/// Primitives learned with the default settings from `normal` takes
/// `takes` of each of `activities`.
pub fn learn_bandai(
    dir: &std::path::Path,
    activities: &[&str],
    takes: std::ops::RangeInclusive<usize>,
) -> primtrack::primitives::PrimitiveSet {
    let mut all = Vec::new();
    for a in activities {
        for i in takes.clone() {
            let path = bandai_take(dir, a, i);
            all.push(primtrack::primitives::Take {
                activity: a.to_string(),
                source: path.display().to_string(),
                bvh: primtrack::bvh::read(&path).unwrap(),
            });
        }
    }
    primtrack::primitives::learn_set(&all, &primtrack::primitives::LearnConfig::default()).unwrap()
}

/// Writes `takes` takes of each activity (`{activity}_{t}.bvh`, `seconds`
/// long, style seed `seed`) into `dir` and learns the set `dir/out` from
/// them with the real binary.
pub fn learn_parametric(
    dir: &std::path::Path,
    activities: &[primtrack::parametric::Activity],
    takes: u64,
    seconds: f64,
    seed: u64,
    out: &str,
) {
    let mut args = vec!["learn".to_string(), "--out".into(), out.into()];
    for &a in activities {
        for t in 0..takes {
            let name = format!("{}_{t}.bvh", a.name());
            let take = primtrack::parametric::take(a, t, seconds, seed).unwrap();
            primtrack::bvh::write(&take, dir.join(&name)).unwrap();
            args.push(name);
        }
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    ok(&primtrack(&args, dir));
}

/// Names of the entries of `dir`, sorted.
pub fn names(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}
