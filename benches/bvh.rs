//! BVH parsing throughput (MB/s) on the largest CMU take, and forward
//! kinematics per frame.
//!
//! `cargo bench --bench bvh`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use primtrack::{bvh, datasets, kinematics};
use std::hint::black_box;

fn largest_cmu_file() -> Option<std::path::PathBuf> {
    let dir = datasets::find_data_dir()?.join("cmu");
    std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "bvh"))
        .max_by_key(|p| std::fs::metadata(p).map(|m| m.len()).unwrap_or(0))
}

fn bench(c: &mut Criterion) {
    let Some(path) = largest_cmu_file() else {
        eprintln!("skipping: no data folder (set {})", datasets::DATA_ENV);
        return;
    };
    let bytes = std::fs::read(&path).expect("read the file");
    let mut g = c.benchmark_group("bvh");
    g.throughput(Throughput::Bytes(bytes.len() as u64));
    g.sample_size(20);
    g.bench_function("parse_largest_cmu", |b| {
        b.iter(|| bvh::parse(black_box(&bytes), "bench").expect("parses"))
    });
    let parsed = bvh::parse(&bytes, "bench").expect("parses");
    let text = bvh::to_string(&parsed);
    g.throughput(Throughput::Bytes(text.len() as u64));
    g.bench_function("write_largest_cmu", |b| {
        b.iter(|| bvh::to_string(black_box(&parsed)))
    });
    g.finish();

    let mut pose = kinematics::Pose::default();
    let frame = parsed.motion.frame(parsed.motion.num_frames() / 2).to_vec();
    c.bench_function("fk_101_joints", |b| {
        b.iter(|| {
            kinematics::forward_kinematics_into(&parsed.skeleton, black_box(&frame), &mut pose)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
