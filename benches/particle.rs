//! One predict + weigh + resample step of a bank of 6 filters x 100 particles
//! on a synthetic 10-dimensional, 2000-point manifold with a trivial
//! likelihood: the filter's own cost, to compare with rendering.
//!
//! `cargo bench --bench particle`

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use primtrack::particle::{FilterBank, FilterConfig, Manifold, Resampling};

const DIMS: usize = 10;
const TRAJECTORIES: usize = 20;
const POINTS: usize = 100;

/// Helix-like trajectories in 10 dimensions, nearest point by k-d tree (as a
/// primitive does).
struct Synthetic {
    points: Vec<[f64; DIMS]>,
    dirs: Vec<[f64; DIMS]>,
    tree: ImmutableKdTree<f64, DIMS>,
}

impl Synthetic {
    fn new(seed: usize) -> Self {
        let mut points = Vec::with_capacity(TRAJECTORIES * POINTS);
        for t in 0..TRAJECTORIES {
            for i in 0..POINTS {
                let a = i as f64 / POINTS as f64 * std::f64::consts::TAU;
                let mut p = [0.0; DIMS];
                for (k, x) in p.iter_mut().enumerate() {
                    let phase = ((seed * 31 + t * 7 + k) as f64).sin() * 3.0;
                    *x = (a * (1 + k % 3) as f64 + phase).sin() * (1.0 + 0.1 * t as f64);
                }
                points.push(p);
            }
        }
        let dirs = (0..points.len())
            .map(|i| {
                let j = if (i + 1) % POINTS == 0 { i - 1 } else { i + 1 };
                let (a, b) = if j > i { (i, j) } else { (j, i) };
                let mut d = [0.0; DIMS];
                for k in 0..DIMS {
                    d[k] = points[b][k] - points[a][k];
                }
                let n = d.iter().map(|x| x * x).sum::<f64>().sqrt();
                d.map(|x| x / n)
            })
            .collect();
        let tree = ImmutableKdTree::new_from_slice(&points).expect("k-d tree");
        Synthetic { points, dirs, tree }
    }
}

impl Manifold for Synthetic {
    fn dims(&self) -> usize {
        DIMS
    }
    fn num_points(&self) -> usize {
        self.points.len()
    }
    fn point(&self, i: usize) -> &[f64] {
        &self.points[i]
    }
    fn direction(&self, i: usize) -> &[f64] {
        &self.dirs[i]
    }
    fn nearest(&self, z: &[f64]) -> usize {
        let mut q = [0.0; DIMS];
        q.copy_from_slice(z);
        self.tree
            .query(&q)
            .nearest_one::<SquaredEuclidean<f64>>()
            .execute()
            .item as usize
    }
    fn step_along(&self, i: usize, steps: i64) -> usize {
        let first = i - i % POINTS;
        let k = (i % POINTS) as i64 + steps;
        first + k.clamp(0, POINTS as i64 - 1) as usize
    }
    fn progress(&self, i: usize) -> f64 {
        (i % POINTS) as f64 / (POINTS - 1) as f64
    }
}

fn bench(c: &mut Criterion) {
    let manifolds: Vec<Synthetic> = (0..6).map(Synthetic::new).collect();
    // A trivial likelihood: a Gaussian around a fixed point.
    let target: Vec<f64> = manifolds[0].point(50).to_vec();
    let trivial = |z: &[f64]| -> f64 {
        -z.iter()
            .zip(&target)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
    };
    let mut group = c.benchmark_group("bank_step_6x100_10d_2000pts");
    for (name, resampling) in [
        ("multinomial", Resampling::Multinomial),
        ("systematic", Resampling::Systematic),
    ] {
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("thread pool");
            let config = FilterConfig {
                particles: 100,
                resampling,
                ..Default::default()
            };
            let mut bank =
                FilterBank::new(manifolds.iter().collect(), config, 1).expect("filter bank");
            let mut liks = vec![trivial; 6];
            let mut frame = 0u64;
            group.bench_function(BenchmarkId::new(format!("{name}/threads"), threads), |b| {
                b.iter(|| {
                    pool.install(|| bank.step(frame, &mut liks)).expect("step");
                    frame += 1;
                    black_box(bank.best_log_likelihoods().sum::<f64>())
                })
            });
        }
    }
    group.finish();

    // The nearest-point lookups alone, for the 600 particles of a bank after
    // a few frames (off the manifold by the motion noise, as in a step): the
    // share of a step spent in the manifold's k-d tree.
    let mut bank = FilterBank::new(manifolds.iter().collect(), FilterConfig::default(), 1)
        .expect("filter bank");
    let mut liks = vec![trivial; 6];
    for frame in 0..5 {
        bank.step(frame, &mut liks).expect("step");
    }
    for f in bank.filters_mut() {
        f.predict(5);
    }
    let queries: Vec<(usize, Vec<f64>)> = bank
        .filters()
        .iter()
        .enumerate()
        .flat_map(|(k, f)| {
            f.particles()
                .chunks_exact(DIMS)
                .map(move |z| (k, z.to_vec()))
        })
        .collect();
    c.bench_function("nearest_600_particles_10d_2000pts", |b| {
        b.iter(|| {
            queries
                .iter()
                .map(|(k, z)| manifolds[*k].nearest(z))
                .sum::<usize>()
        })
    });
    // The same queries answered approximately by the k-d tree: what a
    // primitive could gain by accepting a near-nearest point.
    c.bench_function("nearest_approx_600_particles_10d_2000pts", |b| {
        b.iter(|| {
            queries
                .iter()
                .map(|(k, z)| {
                    let mut q = [0.0; DIMS];
                    q.copy_from_slice(z);
                    manifolds[*k]
                        .tree
                        .query(&q)
                        .nearest_one::<SquaredEuclidean<f64>>()
                        .approx()
                        .execute()
                        .item as usize
                })
                .sum::<usize>()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
