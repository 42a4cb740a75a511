//! Tracker frames/s against particles per primitive (10, 30, 100, 300):
//! six primitives (Bandai `normal_001..007` with the data folder, else the
//! built-in parametric motions), one held-out take rendered at 320x240
//! through a front camera, one `Tracker::process` per iteration (the frames
//! cycle; the first, acquiring frame is run before timing).
//!
//! `cargo bench --bench tracker`

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use primtrack::scene::track::{Source, TrackScene};
use primtrack::tracker::{Tracker, TrackerConfig};

fn tracker(c: &mut Criterion) {
    let source = Source::detect();
    let ts = TrackScene::build(source, 320, 240, 400).expect("tracking scene");
    let mut g = c.benchmark_group(format!("tracker_6_primitives_320x240_{}", source.name()));
    g.throughput(Throughput::Elements(1));
    g.sample_size(10);
    for n in [10usize, 30, 100, 300] {
        let mut cfg = TrackerConfig::default();
        cfg.filter.particles = n;
        let mut t =
            Tracker::new(ts.primitives.clone(), ts.body.clone(), ts.camera, cfg).expect("tracker");
        t.process(Some(&ts.masks[0])).expect("first frame");
        let mut i = 1;
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                let f = t.process(Some(&ts.masks[i])).expect("frame");
                i = if i + 1 == ts.masks.len() { 1 } else { i + 1 };
                black_box(f)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, tracker);
criterion_main!(benches);
