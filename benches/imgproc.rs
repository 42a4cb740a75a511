//! Hot image paths: distance transforms and the exact likelihood.
//!
//! `cargo bench --bench imgproc`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use primtrack::imgproc::Mask;
use primtrack::imgproc::distance::{DistanceTransformer, Metric};
use primtrack::likelihood::{Observation, Workspace};
use std::hint::black_box;

/// A person-like silhouette: head disc, torso and two legs, scaled to the image.
fn person(w: usize, h: usize, shift: f64) -> Mask {
    let mut m = Mask::new(w, h);
    let (wf, hf) = (w as f64, h as f64);
    let cx = wf * (0.5 + shift);
    for y in 0..h {
        for x in 0..w {
            let (xf, yf) = (x as f64, y as f64);
            let head =
                ((xf - cx) / (0.05 * wf)).powi(2) + ((yf - 0.2 * hf) / (0.06 * hf)).powi(2) <= 1.0;
            let torso = (xf - cx).abs() < 0.07 * wf && yf > 0.26 * hf && yf < 0.55 * hf;
            let legs = yf >= 0.55 * hf
                && yf < 0.9 * hf
                && ((xf - cx + 0.04 * wf).abs() < 0.025 * wf
                    || (xf - cx - 0.04 * wf).abs() < 0.025 * wf);
            m.set(x, y, (head || torso || legs) as u8);
        }
    }
    m
}

const SIZES: [(usize, usize); 3] = [(160, 120), (320, 240), (640, 480)];

fn distance_transforms(c: &mut Criterion) {
    let mut g = c.benchmark_group("distance_transform");
    for (w, h) in SIZES {
        let m = person(w, h, 0.0);
        g.throughput(Throughput::Elements((w * h) as u64));
        for (name, metric) in [
            ("cityblock", Metric::CityBlock),
            ("euclidean", Metric::Euclidean),
        ] {
            let mut t = DistanceTransformer::new(metric);
            let mut dst = vec![0.0f32; w * h];
            g.bench_with_input(BenchmarkId::new(name, format!("{w}x{h}")), &m, |b, m| {
                b.iter(|| t.transform(black_box(m), &mut dst).unwrap())
            });
        }
    }
    g.finish();
}

fn likelihood(c: &mut Criterion) {
    let mut g = c.benchmark_group("likelihood_exact");
    for (w, h) in SIZES {
        let observed = person(w, h, 0.0);
        let rendered = person(w, h, 0.03);
        for (name, metric) in [
            ("cityblock", Metric::CityBlock),
            ("euclidean", Metric::Euclidean),
        ] {
            let obs = Observation::new(&observed, metric).unwrap();
            let mut ws = Workspace::new();
            g.bench_function(BenchmarkId::new(name, format!("{w}x{h}")), |b| {
                b.iter(|| obs.likelihood(black_box(&rendered), &mut ws).unwrap())
            });
        }
        let obs = Observation::new(&observed, Metric::CityBlock).unwrap();
        g.bench_function(BenchmarkId::new("xor", format!("{w}x{h}")), |b| {
            b.iter(|| obs.xor_count(black_box(&rendered)).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, distance_transforms, likelihood);
criterion_main!(benches);
