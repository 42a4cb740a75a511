//! `primtrack bench [--json]`: this machine's throughput figures in one run.

use crate::args::BenchArgs;
use primtrack::likelihood::fast::{FastObservation, FastScorer};
use primtrack::scene::Scene;
use serde_json::json;
use std::time::{Duration, Instant};

/// How long each figure is measured.
const MEASURE: Duration = Duration::from_millis(1200);
/// Hypotheses cycled through while measuring.
const HYPOTHESES: usize = 1000;

/// Evaluations per second of `batch` run repeatedly for about [`MEASURE`].
fn rate(mut batch: impl FnMut() -> anyhow::Result<usize>) -> anyhow::Result<f64> {
    batch()?; // warm-up: buffers grow, caches fill
    let start = Instant::now();
    let mut n = 0usize;
    while start.elapsed() < MEASURE {
        n += batch()?;
    }
    Ok(n as f64 / start.elapsed().as_secs_f64())
}

/// Nanoseconds this thread has run on a CPU (Linux `schedstat`), so a rate
/// can be given per CPU second when other programs share the machine.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

pub fn run(a: BenchArgs) -> anyhow::Result<()> {
    let scene = Scene::bandai(320, 240, HYPOTHESES, 1)?;
    let obs = FastObservation::new(&scene.observed)?;
    let score_all = |scorer: &mut FastScorer, poses: &[primtrack::kinematics::Pose]| {
        let mut sum = 0.0;
        for p in poses {
            sum += scorer
                .score(&obs, &scene.body, p, &scene.camera)?
                .likelihood;
        }
        anyhow::Ok(sum)
    };
    let mut scorer = FastScorer::new();
    let mut cpu = (0u64, 0usize);
    let one = rate(|| {
        let t0 = thread_cpu_ns();
        std::hint::black_box(score_all(&mut scorer, &scene.hypotheses)?);
        if let (Some(t0), Some(t1)) = (t0, thread_cpu_ns()) {
            cpu = (cpu.0 + (t1 - t0), cpu.1 + scene.hypotheses.len());
        }
        Ok(scene.hypotheses.len())
    })?;
    let per_cpu_s = (cpu.0 > 0).then(|| cpu.1 as f64 / (cpu.0 as f64 * 1e-9));
    #[cfg(feature = "rayon")]
    let (all, threads) = {
        use rayon::prelude::*;
        let r = rate(|| {
            let sums: anyhow::Result<Vec<f64>> = scene
                .hypotheses
                .par_chunks(125)
                .map_init(FastScorer::new, |s, chunk| score_all(s, chunk))
                .collect();
            std::hint::black_box(sums?);
            Ok(scene.hypotheses.len())
        })?;
        (r, rayon::current_num_threads())
    };
    #[cfg(not(feature = "rayon"))]
    let (all, threads) = (one, 1);
    // Growth with image size (one thread).
    let mut by_size = Vec::new();
    for (w, h) in [(160, 120), (640, 480)] {
        let scene = Scene::bandai(w, h, HYPOTHESES, 1)?;
        let obs = FastObservation::new(&scene.observed)?;
        let mut scorer = FastScorer::new();
        let r = rate(|| {
            for p in &scene.hypotheses {
                std::hint::black_box(scorer.score(&obs, &scene.body, p, &scene.camera)?);
            }
            Ok(scene.hypotheses.len())
        })?;
        by_size.push((format!("likelihood_evals_per_s_1thread_{w}x{h}"), r));
    }
    if a.json {
        let mut v = json!({
            "likelihood_evals_per_s": all.round(),
            "likelihood_evals_per_s_1thread": one.round(),
            "likelihood_evals_per_cpu_s_1thread": per_cpu_s.map(f64::round),
            "threads": threads,
            "image": "320x240",
            "body_capsules": scene.body.len(),
            "pose_source": scene.source,
        });
        for (k, r) in &by_size {
            v[k] = json!(r.round());
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "pose: {} ({} capsules), 320x240",
            scene.source,
            scene.body.len()
        );
        println!("likelihood evaluations/s, {threads} threads: {all:.0}");
        println!("likelihood evaluations/s, 1 thread: {one:.0}");
        if let Some(r) = per_cpu_s {
            println!("likelihood evaluations per CPU second, 1 thread: {r:.0}");
        }
        for (k, r) in &by_size {
            println!("{k}: {r:.0}");
        }
    }
    Ok(())
}
