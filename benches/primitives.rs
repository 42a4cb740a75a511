//! Criterion benches of the primitives: learning the ten Bandai activities
//! from 70 takes, loading the saved set, and nearest-point lookups on a
//! 20000-point primitive (the tracker's per-particle query).
//!
//! `cargo bench --bench primitives` (needs the data folder, see the README).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use primtrack::datasets::BANDAI_ACTIVITIES as ACTIVITIES;
use primtrack::primitives::{self, LearnConfig, PrimitiveSet, Take, nearest_brute_force};
use primtrack::{bvh, datasets};
use std::hint::black_box;
use std::path::{Path, PathBuf};

fn paths(dir: &Path) -> Vec<(String, PathBuf)> {
    ACTIVITIES
        .iter()
        .flat_map(|a| {
            (1..=7).map(move |i| {
                (
                    a.to_string(),
                    dir.join(format!("bandai/bvh/{a}_normal_{i:03}.bvh")),
                )
            })
        })
        .collect()
}

fn read(paths: &[(String, PathBuf)]) -> Vec<Take> {
    paths
        .iter()
        .map(|(a, p)| Take {
            activity: a.clone(),
            source: p.display().to_string(),
            bvh: bvh::read(p).expect("read take"),
        })
        .collect()
}

fn benches(c: &mut Criterion) {
    let Some(dir) = datasets::find_data_dir() else {
        eprintln!(
            "skipping: data folder not found (set {})",
            datasets::DATA_ENV
        );
        return;
    };
    let files = paths(&dir);
    let takes = read(&files);
    let config = LearnConfig::default();

    let mut g = c.benchmark_group("learn");
    g.sample_size(10);
    g.bench_function("10 activities x 7 takes (parsed)", |b| {
        b.iter(|| primitives::learn_set(black_box(&takes), &config).expect("learn"))
    });
    g.bench_function("10 activities x 7 takes (read + parse + learn)", |b| {
        b.iter(|| primitives::learn_set(&read(black_box(&files)), &config).expect("learn"))
    });
    g.finish();

    let set = primitives::learn_set(&takes, &config).expect("learn");
    let tmp = tempfile::tempdir().expect("temp dir");
    let saved = tmp.path().join("set");
    set.save(&saved).expect("save");
    c.bench_function("load set of 10", |b| {
        b.iter(|| PrimitiveSet::load(black_box(&saved)).expect("load"))
    });

    // A 20000-point walking primitive: its trajectories resampled densely,
    // with the dimension the 90% rule gives and with a fixed 7.
    let walk: Vec<Take> = takes
        .iter()
        .filter(|t| t.activity == "walk")
        .cloned()
        .collect();
    let refs: Vec<&Take> = walk.iter().collect();
    let trajs = primitives::learn_primitive(&refs, &config)
        .expect("learn walk")
        .num_trajectories();
    let held = bvh::read(dir.join("bandai/bvh/walk_normal_008.bvh")).expect("read");
    for dims in [None, Some(7)] {
        let dense = LearnConfig {
            points_per_trajectory: 20000usize.div_ceil(trajs),
            dims,
            ..config.clone()
        };
        let p = primitives::learn_primitive(&refs, &dense).expect("learn walk");
        // Queries: held-out walking frames in the latent space, moved off the
        // stored points as a particle would be.
        let proj = primitives::project(
            &PrimitiveSet::new(vec![p.clone()]).expect("set"),
            &held.skeleton,
            &held.motion,
        )
        .expect("project");
        let queries: Vec<Vec<f64>> = proj[0]
            .frames
            .iter()
            .enumerate()
            .map(|(i, f)| {
                p.point(f.point)
                    .iter()
                    .map(|x| x + 0.05 * ((i * 7 + 3) as f64).sin())
                    .collect()
            })
            .collect();
        let name = format!("nearest: {} points, {} dims", p.num_points(), p.dims());
        let mut g = c.benchmark_group(name);
        g.throughput(Throughput::Elements(queries.len() as u64));
        g.bench_function("k-d tree", |b| {
            b.iter(|| {
                for q in &queries {
                    black_box(p.nearest(black_box(q)));
                }
            })
        });
        g.bench_function("brute force", |b| {
            b.iter(|| {
                for q in &queries {
                    black_box(nearest_brute_force(p.points(), p.dims(), black_box(q)));
                }
            })
        });
        g.finish();
    }
}

criterion_group!(primitive_benches, benches);
criterion_main!(primitive_benches);
