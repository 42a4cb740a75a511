//! Criterion benches of the hot path at three image sizes: rendering a
//! hypothesis into a mask, its row spans alone (what the fast likelihood
//! uses), and render + score with the fast and the exact likelihood.
//!
//! `cargo bench --bench render`

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use primtrack::imgproc::Mask;
use primtrack::imgproc::distance::Metric;
use primtrack::likelihood::exact::{Observation, Workspace};
use primtrack::likelihood::fast::{FastObservation, FastScorer};
use primtrack::render::Renderer;
use primtrack::scene::Scene;
use std::hint::black_box;

const SIZES: [(usize, usize); 3] = [(160, 120), (320, 240), (640, 480)];
const HYPOTHESES: usize = 64;

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("render");
    for (w, h) in SIZES {
        let scene = Scene::bandai(w, h, HYPOTHESES, 1).expect("scene");
        let id = BenchmarkId::from_parameter(format!("{w}x{h}"));
        let mut renderer = Renderer::new();
        let mut mask = Mask::new(w, h);
        let mut k = 0;
        g.bench_function(id, |b| {
            b.iter(|| {
                k = (k + 1) % HYPOTHESES;
                renderer
                    .render_into(&scene.body, &scene.hypotheses[k], &scene.camera, &mut mask)
                    .expect("render");
                black_box(mask.data[0])
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("rasterize");
    for (w, h) in SIZES {
        let scene = Scene::bandai(w, h, HYPOTHESES, 1).expect("scene");
        let mut renderer = Renderer::new();
        let mut k = 0;
        g.bench_function(BenchmarkId::from_parameter(format!("{w}x{h}")), |b| {
            b.iter(|| {
                k = (k + 1) % HYPOTHESES;
                renderer
                    .rasterize(&scene.body, &scene.hypotheses[k], &scene.camera)
                    .expect("rasterize");
                black_box(renderer.row_range())
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("fast_likelihood");
    for (w, h) in SIZES {
        let scene = Scene::bandai(w, h, HYPOTHESES, 1).expect("scene");
        let obs = FastObservation::new(&scene.observed).expect("observation");
        let mut scorer = FastScorer::new();
        let mut k = 0;
        g.bench_function(BenchmarkId::from_parameter(format!("{w}x{h}")), |b| {
            b.iter(|| {
                k = (k + 1) % HYPOTHESES;
                let s = scorer
                    .score(&obs, &scene.body, &scene.hypotheses[k], &scene.camera)
                    .expect("score");
                black_box(s.likelihood)
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("exact_likelihood");
    for (w, h) in SIZES {
        let scene = Scene::bandai(w, h, HYPOTHESES, 1).expect("scene");
        let obs = Observation::new(&scene.observed, Metric::Euclidean).expect("observation");
        let mut ws = Workspace::new();
        let mut renderer = Renderer::new();
        let mut mask = Mask::new(w, h);
        let mut k = 0;
        g.bench_function(BenchmarkId::from_parameter(format!("{w}x{h}")), |b| {
            b.iter(|| {
                k = (k + 1) % HYPOTHESES;
                renderer
                    .render_into(&scene.body, &scene.hypotheses[k], &scene.camera, &mut mask)
                    .expect("render");
                black_box(obs.likelihood(&mask, &mut ws).expect("likelihood"))
            })
        });
    }
    g.finish();
}

criterion_group!(render, benches);
criterion_main!(render);
