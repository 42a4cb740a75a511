//! Silhouette extraction throughput (frames/s = criterion's elements/s).
//!
//! `cargo bench --bench silhouette`
//!
//! - `extract/*`: subtraction and clean-up only, frames already in memory
//!   (synthetic scenes, and real vtest frames when the data folder is there).
//! - `decode_extract/*`: ffmpeg decoding of vtest.avi (at 768x576, and
//!   re-encoded at 320x240 into a temporary file) plus extraction, whole clip.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use primtrack::fixtures::synthetic;
use primtrack::imgproc::foreground::{Extractor, ExtractorConfig};
use primtrack::imgproc::{Mask, RgbFrame};
use primtrack::video::{FrameRange, FrameSource, VideoReader};
use std::hint::black_box;
use std::path::{Path, PathBuf};

fn configs() -> [(&'static str, ExtractorConfig); 2] {
    [
        (
            "subtract_only",
            ExtractorConfig {
                median: 1,
                fill_holes: false,
                largest_component: false,
                ..Default::default()
            },
        ),
        ("full", ExtractorConfig::default()),
    ]
}

fn bench_frames(c: &mut Criterion, group: &str, size: &str, bg: &RgbFrame, frames: &[RgbFrame]) {
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(1));
    for (name, cfg) in configs() {
        let mut ex = Extractor::new(bg.clone(), cfg).unwrap();
        ex.calibrate(frames).unwrap();
        let mut out = Mask::new(1, 1);
        let mut i = 0;
        g.bench_function(BenchmarkId::new(name, size), |b| {
            b.iter(|| {
                i = (i + 1) % frames.len();
                ex.process(black_box(&frames[i]), &mut out).unwrap();
            })
        });
    }
    g.finish();
}

fn vtest() -> Option<PathBuf> {
    let p = primtrack::datasets::data_dir().join("vtest");
    p.join("vtest.avi").is_file().then_some(p)
}

fn read_frames(path: &Path, n: usize) -> Vec<RgbFrame> {
    let mut r = VideoReader::open(path, FrameRange::default()).unwrap();
    let mut out = Vec::new();
    let mut f = RgbFrame::new(1, 1);
    while out.len() < n && r.next_frame(&mut f).unwrap().is_some() {
        out.push(f.clone());
    }
    out
}

/// vtest.avi and its background scaled to 320x240 with ffmpeg, in a temp dir.
fn scaled_vtest(dir: &Path, tmp: &Path) -> Option<(PathBuf, PathBuf)> {
    let (v, b) = (tmp.join("vtest320.avi"), tmp.join("bg320.png"));
    for (src, dst, extra) in [
        (
            dir.join("vtest.avi"),
            &v,
            vec!["-c:v", "mpeg4", "-q:v", "3"],
        ),
        (dir.join("background_median.png"), &b, vec![]),
    ] {
        let ok = std::process::Command::new("ffmpeg")
            .args(["-v", "error", "-y", "-i"])
            .arg(&src)
            .args(["-vf", "scale=320:240"])
            .args(&extra)
            .arg(dst)
            .status()
            .is_ok_and(|s| s.success());
        if !ok {
            return None;
        }
    }
    Some((v, b))
}

fn extract(c: &mut Criterion) {
    for (w, h) in [(320, 240), (768, 576)] {
        let (bg, seq) = synthetic::scene(w, h, 16, 1).unwrap();
        let frames: Vec<RgbFrame> = seq.into_iter().map(|(f, _)| f).collect();
        bench_frames(c, "extract_synthetic", &format!("{w}x{h}"), &bg, &frames);
    }
    let Some(dir) = vtest() else {
        eprintln!("vtest data not found: real-frame benches skipped");
        return;
    };
    let bg = RgbFrame::read(&dir.join("background_median.png")).unwrap();
    let frames = read_frames(&dir.join("vtest.avi"), 64);
    bench_frames(c, "extract_vtest", "768x576", &bg, &frames);
    let tmp = tempfile::tempdir().unwrap();
    if let Some((v320, b320)) = scaled_vtest(&dir, tmp.path()) {
        let bg = RgbFrame::read(&b320).unwrap();
        let frames = read_frames(&v320, 64);
        bench_frames(c, "extract_vtest", "320x240", &bg, &frames);
        decode_extract(c, "320x240", &v320, &bg);
    }
    decode_extract(c, "768x576", &dir.join("vtest.avi"), &bg);
}

/// Whole clip per iteration (ffmpeg start included, amortised over the
/// clip): decoding alone, and decoding plus the full extraction.
fn decode_extract(c: &mut Criterion, size: &str, video: &Path, bg: &RgbFrame) {
    let frames = VideoReader::open(video, FrameRange::default())
        .unwrap()
        .info()
        .frames
        .unwrap_or(0);
    let mut g = c.benchmark_group("decode_extract_vtest");
    g.throughput(Throughput::Elements(frames as u64));
    g.sample_size(10);
    for (name, decode_only) in [("decode_only", true), ("decode_and_full", false)] {
        let mut ex = Extractor::new(bg.clone(), ExtractorConfig::default()).unwrap();
        let mut out = Mask::new(1, 1);
        let mut f = RgbFrame::new(1, 1);
        g.bench_function(BenchmarkId::new(name, size), |b| {
            b.iter(|| {
                let mut r = VideoReader::open(video, FrameRange::default()).unwrap();
                let mut n = 0;
                while r.next_frame(&mut f).unwrap().is_some() {
                    if !decode_only {
                        ex.process(&f, &mut out).unwrap();
                    }
                    n += 1;
                }
                assert_eq!(n, frames);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, extract);
criterion_main!(benches);
