//! Silhouette extraction on real video: vtest (people walking past a static
//! camera), the Weizmann action clips (against their reference masks), and
//! drawn silhouettes pasted onto a real background (known answer).

mod common;

use primtrack::fixtures::synthetic;
use primtrack::imgproc::foreground::{Extractor, ExtractorConfig};
use primtrack::imgproc::{Mask, RgbFrame};
use primtrack::video::{FrameRange, FrameSource, VideoReader};
use std::path::Path;

fn crop(strip: &RgbFrame, k: usize, size: usize) -> RgbFrame {
    let mut f = RgbFrame::new(size, size);
    for y in 0..size {
        let src = (y * strip.width + k * size) * 3;
        f.data[y * size * 3..(y + 1) * size * 3].copy_from_slice(&strip.data[src..src + size * 3]);
    }
    f
}

fn crop_mask(strip: &Mask, k: usize, size: usize) -> Mask {
    let mut m = Mask::new(size, size);
    for y in 0..size {
        for x in 0..size {
            m.set(x, y, strip.get(k * size + x, y));
        }
    }
    m
}

/// Share of foreground pixels inside a rectangle [x0, x1) x [y0, y1).
fn share(m: &Mask, x0: usize, x1: usize, y0: usize, y1: usize) -> f64 {
    let mut n = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            n += usize::from(m.get(x, y) != 0);
        }
    }
    n as f64 / ((x1 - x0) * (y1 - y0)) as f64
}

#[test]
fn vtest_walkers_are_found_and_the_lawn_stays_empty() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let dir = data.join("vtest");
    let bg = RgbFrame::read(&dir.join("background_median.png")).unwrap();
    let config = ExtractorConfig {
        largest_component: false,
        ..Default::default()
    };
    let mut ex = Extractor::new(bg, config).unwrap();
    let range = FrameRange {
        step: 25,
        ..Default::default()
    };
    let mut reader = VideoReader::open(&dir.join("vtest.avi"), range).unwrap();
    let (mut f, mut m) = (RgbFrame::new(1, 1), Mask::new(1, 1));
    // The lawn in the lower left: by eye on the overlays, nobody is on it
    // until frame 525; from 550 to 700 people cross it.
    let (mut empty, mut crossed) = (Vec::new(), Vec::new());
    let mut golden = Vec::new();
    let mut n = 0;
    while let Some(i) = reader.next_frame(&mut f).unwrap() {
        ex.process(&f, &mut m).unwrap();
        let lawn = share(&m, 0, 380, 300, 576);
        if (25..=525).contains(&i) {
            empty.push(lawn);
        } else if (550..=700).contains(&i) {
            crossed.push(lawn);
        }
        n += 1;
        if [100, 400, 700].contains(&i) {
            golden.push((i, m.clone()));
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (empty, crossed) = (mean(&empty), mean(&crossed));
    eprintln!(
        "vtest, {n} frames, threshold {:?}: flagged share of the lawn {:.4}% with nobody on it, {:.2}% with people on it",
        ex.threshold(),
        100.0 * empty,
        100.0 * crossed
    );
    assert_eq!(n, 32);
    assert!(empty < 0.0005, "empty lawn {empty}");
    assert!(crossed > 0.02, "lawn with people {crossed}");
    for (i, m) in golden {
        common::compare_mask_with_golden(&m, &format!("vtest_{i:06}.png"), 0.97);
    }
}

#[test]
fn synthetic_people_on_a_real_background() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let bg = RgbFrame::read(&data.join("vtest/background_median.png")).unwrap();
    let mut ex = Extractor::new(bg.clone(), ExtractorConfig::default()).unwrap();
    let mut out = Mask::new(1, 1);
    let mut ious = Vec::new();
    for (k, cx) in [0.15, 0.4, 0.6, 0.85].iter().enumerate() {
        let truth = synthetic::person_mask(bg.width, bg.height, *cx, k as f64);
        let frame = synthetic::composite(&bg, &truth, 3.0, 11, k as u64).unwrap();
        ex.process(&frame, &mut out).unwrap();
        ious.push(out.iou(&truth));
    }
    let mean = ious.iter().sum::<f64>() / ious.len() as f64;
    eprintln!("synthetic people on the vtest background: IoU {ious:.4?}, mean {mean:.4}");
    // At 0.6 of the width the skin-coloured head lies over the brick building,
    // a near match in colour, and is partly lost: the one position below 0.95.
    assert!(mean > 0.95, "{ious:?}");
    assert!(ious.iter().all(|&v| v > 0.9), "{ious:?}");
}

#[derive(serde::Deserialize)]
struct Clip {
    file: String,
    action: String,
    frames: usize,
}

/// Mean IoU per action against the reference masks, for one background estimate.
fn weizmann_iou(data: &Path, border: bool, config: &ExtractorConfig) -> Vec<(String, f64)> {
    let dir = data.join("weizmann");
    let index: Vec<Clip> =
        serde_json::from_str(&std::fs::read_to_string(dir.join("index.json")).unwrap()).unwrap();
    let mut per_action: Vec<(String, f64, usize)> = Vec::new();
    for clip in &index {
        let strip = RgbFrame::read(&dir.join("frames").join(&clip.file)).unwrap();
        let masks = Mask::read(&dir.join("masks").join(&clip.file)).unwrap();
        let frames: Vec<RgbFrame> = (0..clip.frames).map(|k| crop(&strip, k, 64)).collect();
        let bg = if border {
            primtrack::imgproc::background::from_border_columns(&frames, 6).unwrap()
        } else {
            let mut b = primtrack::imgproc::background::BackgroundBuilder::new(
                primtrack::imgproc::background::BackgroundStat::Median,
            );
            for f in &frames {
                b.add(f).unwrap();
            }
            b.finish().unwrap()
        };
        let mut ex = Extractor::new(bg, config.clone()).unwrap();
        ex.calibrate(&frames).unwrap();
        let mut out = Mask::new(1, 1);
        let mut sum = 0.0;
        for (k, f) in frames.iter().enumerate() {
            ex.process(f, &mut out).unwrap();
            sum += out.iou(&crop_mask(&masks, k, 64));
        }
        let iou = sum / clip.frames as f64;
        match per_action.iter_mut().find(|(a, _, _)| *a == clip.action) {
            Some(e) => {
                e.1 += iou;
                e.2 += 1;
            }
            None => per_action.push((clip.action.clone(), iou, 1)),
        }
    }
    per_action
        .into_iter()
        .map(|(a, s, n)| (a, s / n as f64))
        .collect()
}

#[test]
fn weizmann_masks_match_the_reference() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let config = ExtractorConfig {
        median: 3,
        ..Default::default()
    };
    let border = weizmann_iou(&data, true, &config);
    let clip = weizmann_iou(&data, false, &config);
    eprintln!("weizmann mean IoU per action, border-column background: {border:.3?}");
    eprintln!("weizmann mean IoU per action, clip-median background: {clip:.3?}");
    for ((action, b), (_, c)) in border.iter().zip(&clip) {
        assert!(*b > 0.6, "{action}: {b}");
        // The subjects stay in place, so the clip's own median keeps them in
        // the background: the border estimate must do better.
        assert!(b > c, "{action}: border {b} vs clip {c}");
    }
}
