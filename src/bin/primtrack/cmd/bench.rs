//! `primtrack bench [--json]`: this machine's throughput figures in one run.

use crate::args::BenchArgs;
use anyhow::Context;
use primtrack::datasets::BANDAI_ACTIVITIES;
use primtrack::eval::exhaustive::{CoarseToFine, CoarseToFineConfig, exhaustive};
use primtrack::fixtures::scene::Scene;
use primtrack::fixtures::scene::track::{
    Source, TAKES_PER_ACTIVITY, TRACK_ACTIVITIES, TrackScene, VOCABULARY_ACTIVITIES, read_takes,
};
use primtrack::fixtures::synthetic::benchmark_fps;
use primtrack::likelihood::fast::{FastObservation, FastScorer};
use primtrack::primitives::{LearnConfig, learn_set};
use primtrack::tracker::{Tracker, TrackerConfig};
use serde_json::json;
use std::path::Path;
use std::time::{Duration, Instant};

/// How long each likelihood figure is measured.
const MEASURE: Duration = Duration::from_millis(1200);
/// The same with `--quick`.
const QUICK_MEASURE: Duration = Duration::from_millis(150);
/// Tracker timing window per particle count (10, 30, 100).
const TRACK_MEASURE: Duration = Duration::from_secs(3);
/// Tracker timing window at 300 particles per primitive.
const TRACK_MEASURE_300: Duration = Duration::from_secs(5);
/// Fewest frames timed per particle count.
const TRACK_MIN_FRAMES: usize = 3;
/// Frames of the held-out take rendered for tracking.
const TRACK_MAX_FRAMES: usize = 400;
/// Particles per primitive the tracker is timed at.
const PARTICLES: [usize; 4] = [10, 30, 100, 300];
/// Frames timed for silhouette extraction.
const SILHOUETTE_FRAMES: usize = 300;
/// The same with `--quick`.
const QUICK_SILHOUETTE_FRAMES: usize = 20;
/// Frames of the held-out take the exhaustive searches are timed on.
const EXHAUSTIVE_FRAMES: usize = 6;
/// Hypotheses cycled through while measuring.
const HYPOTHESES: usize = 1000;

/// The exhaustive searches' figures, summed over the frames timed.
#[derive(Default)]
struct Exhaustive {
    /// Coarse to fine.
    s: f64,
    /// Every point.
    exact_s: f64,
    /// Frames where both found the same point.
    same: usize,
    /// Stored points.
    points: usize,
    /// Points the coarse-to-fine search scored.
    scored: usize,
    /// The coarse-to-fine answer's activity on the middle frame.
    activity: String,
}

/// Evaluations per second of `batch` run repeatedly for about `measure`.
fn rate(
    measure: Duration,
    mut batch: impl FnMut() -> anyhow::Result<usize>,
) -> anyhow::Result<f64> {
    batch()?; // warm-up: buffers grow, caches fill
    let start = Instant::now();
    let mut n = 0usize;
    while start.elapsed() < measure {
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

/// Nanoseconds all threads of this process have run on a CPU (sum of the
/// Linux per-thread `schedstat`s; the rayon pool's threads live throughout).
fn process_cpu_ns() -> Option<u64> {
    let mut sum = 0u64;
    for e in std::fs::read_dir("/proc/self/task").ok()? {
        let s = std::fs::read_to_string(e.ok()?.path().join("schedstat")).ok()?;
        sum += s.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(sum)
}

pub fn run(a: BenchArgs) -> anyhow::Result<()> {
    let measure = if a.quick { QUICK_MEASURE } else { MEASURE };
    let started = Instant::now();
    let mut walls: Vec<(&str, f64)> = Vec::new();
    let t_lik = Instant::now();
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
    let one = rate(measure, || {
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
        let r = rate(measure, || {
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
    walls.push(("likelihood", t_lik.elapsed().as_secs_f64()));
    // Growth with image size (one thread).
    let mut by_size = Vec::new();
    for (w, h) in [(160, 120), (640, 480)] {
        let scene = Scene::bandai(w, h, HYPOTHESES, 1)?;
        let obs = FastObservation::new(&scene.observed)?;
        let mut scorer = FastScorer::new();
        let r = rate(measure, || {
            for p in &scene.hypotheses {
                std::hint::black_box(scorer.score(&obs, &scene.body, p, &scene.camera)?);
            }
            Ok(scene.hypotheses.len())
        })?;
        by_size.push((format!("likelihood_evals_per_s_1thread_{w}x{h}"), r));
    }
    let by_size_wall = t_lik.elapsed().as_secs_f64() - walls[0].1;
    walls.push(("likelihood_by_size", by_size_wall));
    let t_peer = Instant::now();
    let peer = match &a.peer {
        Some(p) => Some(peer_rate(&a.python, p, if a.quick { 200 } else { 2000 })?),
        None => None,
    };
    if peer.is_some() {
        walls.push(("peer", t_peer.elapsed().as_secs_f64()));
    }

    // Tracking workload: six primitives, a held-out take's silhouettes.
    let t = Instant::now();
    let source = Source::detect();
    let ts = TrackScene::build(source, 320, 240, TRACK_MAX_FRAMES)?;
    walls.push(("track_setup", t.elapsed().as_secs_f64()));
    let mut track = Vec::new();
    for n in PARTICLES {
        let t = Instant::now();
        let window = if a.quick {
            QUICK_MEASURE
        } else if n >= 300 {
            TRACK_MEASURE_300
        } else {
            TRACK_MEASURE
        };
        let mut cfg = TrackerConfig::default();
        cfg.filter.particles = n;
        let (fps, frames, cpu) = track_fps(&ts, cfg, window)?;
        track.push((n, fps, frames, cpu));
        walls.push((track_key(n), t.elapsed().as_secs_f64()));
    }

    // The default tracker, with the six primitives and with 20.
    let window = if a.quick {
        QUICK_MEASURE
    } else {
        TRACK_MEASURE
    };
    // The 6 x N run with the default N is the default tracker: timed once.
    let particles = TrackerConfig::default().filter.particles;
    let default_6 = match track.iter().find(|r| r.0 == particles) {
        Some(&(_, fps, frames, cpu)) => (fps, frames, cpu),
        None => {
            let t = Instant::now();
            let r = track_fps(&ts, TrackerConfig::default(), window)?;
            walls.push(("track_fps_default_6_320x240", t.elapsed().as_secs_f64()));
            r
        }
    };
    let t = Instant::now();
    let ts20 = TrackScene::build_with(source, &VOCABULARY_ACTIVITIES, 320, 240, TRACK_MAX_FRAMES)?;
    walls.push(("track_setup_20", t.elapsed().as_secs_f64()));
    let t = Instant::now();
    let default_20 = track_fps(&ts20, TrackerConfig::default(), window)?;
    walls.push(("track_fps_default_20_320x240", t.elapsed().as_secs_f64()));
    let defaults = [
        (6, default_6),
        (ts20.primitives.primitives.len(), default_20),
    ];

    // The motion model alone, per frame, on the held-out take's true poses
    // (its cost does not depend on the poses): one thread's CPU time.
    let t = Instant::now();
    // In a pool of one thread: the model spreads large state sets over the
    // pool, and one thread's CPU time would miss the others' share.
    let motion = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()?
        .install(|| motion_model_cost(&ts))?;
    walls.push(("motion_model", t.elapsed().as_secs_f64()));

    // Exhaustive search at the true placements of a few frames: every
    // stored point, and coarse to fine over the cover built once.
    let t = Instant::now();
    let t_cover = Instant::now();
    let cover = CoarseToFine::new(&ts.primitives, &CoarseToFineConfig::default())?;
    let cover_s = t_cover.elapsed().as_secs_f64();
    let mut ex = Exhaustive::default();
    for f in 1..=EXHAUSTIVE_FRAMES {
        let frame = f * ts.frames.len() / (EXHAUSTIVE_FRAMES + 1);
        let obs = FastObservation::new(&ts.masks[frame])?;
        let placements = (0..ts.primitives.primitives.len())
            .map(|k| ts.true_placement(k, frame))
            .collect::<primtrack::Result<Vec<_>>>()?;
        let t_all = Instant::now();
        let all = exhaustive(&ts.primitives, &ts.body, &ts.camera, &obs, &placements)?;
        ex.exact_s += t_all.elapsed().as_secs_f64();
        let t_fine = Instant::now();
        let got = cover.search(&ts.primitives, &ts.body, &ts.camera, &obs, &placements)?;
        ex.s += t_fine.elapsed().as_secs_f64();
        ex.same += usize::from((got.primitive, got.point) == (all.primitive, all.point));
        ex.points = all.scored;
        ex.scored += got.scored;
        if f == EXHAUSTIVE_FRAMES.div_ceil(2) {
            ex.activity = ts.primitives.primitives[got.primitive]
                .activity()
                .to_string();
        }
    }
    let n = EXHAUSTIVE_FRAMES as f64;
    let (exhaustive_s, exhaustive_exact_s) = (ex.s / n, ex.exact_s / n);
    walls.push(("exhaustive", t.elapsed().as_secs_f64()));

    let t = Instant::now();
    let silhouette_fps = benchmark_fps(
        320,
        240,
        if a.quick {
            QUICK_SILHOUETTE_FRAMES
        } else {
            SILHOUETTE_FRAMES
        },
    )?;
    walls.push(("silhouette", t.elapsed().as_secs_f64()));

    // Learning, reading and parsing included.
    let t = Instant::now();
    let (acts, per): (&[&str], usize) = if a.quick {
        (&BANDAI_ACTIVITIES[..2], 2)
    } else {
        (&BANDAI_ACTIVITIES, TAKES_PER_ACTIVITY)
    };
    let takes = read_takes(source, acts, per)?;
    let set = learn_set(&takes, &LearnConfig::default())?;
    let learn_s = t.elapsed().as_secs_f64();
    let learn_takes = takes.len();
    let learn_points: usize = set.primitives.iter().map(|p| p.num_points()).sum();
    walls.push(("learn", learn_s));
    let total_s = started.elapsed().as_secs_f64();

    let data_source = match source {
        Source::Bandai => format!(
            "bandai: primitives from normal_001..007 of {}; the 20-primitive set adds \
             dataset 2's {} (normal_001..007) and dataset 1's {} (their first 7 takes, \
             one per style where there are 8); held-out take {}",
            TRACK_ACTIVITIES.join(", "),
            VOCABULARY_ACTIVITIES[..10]
                .iter()
                .filter(|a| !TRACK_ACTIVITIES.contains(a))
                .copied()
                .collect::<Vec<_>>()
                .join(", "),
            VOCABULARY_ACTIVITIES[10..].join(", "),
            ts.held_out
        ),
        Source::Parametric => format!(
            "parametric (no data folder): built-in activities {}; the 20-primitive set {}; \
             held-out take {}",
            names(&ts),
            names(&ts20),
            ts.held_out
        ),
    };
    let points: Vec<usize> = ts
        .primitives
        .primitives
        .iter()
        .map(|p| p.num_points())
        .collect();

    if a.json {
        let mut v = json!({
            "likelihood_evals_per_s": all.round(),
            "likelihood_evals_per_s_1thread": one.round(),
            "likelihood_evals_per_cpu_s_1thread": per_cpu_s.map(f64::round),
            "threads": threads,
            "isa": primtrack::isa::name(),
            "image": "320x240",
            "body_capsules": scene.body.len(),
            "pose_source": scene.source,
            "data_source": source.name(),
            "data_source_detail": data_source,
            "track_primitives": ts.primitives.primitives.len(),
            "track_points_per_primitive": points,
            "exhaustive_s_per_frame": exhaustive_s,
            "exhaustive_points": ex.points,
            "exhaustive_scored_per_frame": ex.scored as f64 / n,
            "exhaustive_best_activity": ex.activity,
            "exhaustive_exact_s_per_frame": exhaustive_exact_s,
            "exhaustive_frames": EXHAUSTIVE_FRAMES,
            "exhaustive_same_best": ex.same,
            "exhaustive_cover_s": cover_s,
            "exhaustive_cover_groups": cover.num_groups(),
            "silhouette_fps_320x240": silhouette_fps.round(),
            "learn_s": learn_s,
            "learn_takes": learn_takes,
            "learn_primitives": set.primitives.len(),
            "learn_points": learn_points,
            "quick": a.quick,
            "total_s": total_s,
            "motion_model_states": motion.states,
            "motion_model_cpu_ms_per_frame": motion.online.map(|c| c * 1e3),
            "motion_model_offline_cpu_ms_per_frame": motion.offline.map(|c| c * 1e3),
            "rhythm_cpu_ms_per_frame": motion.rhythm.map(|c| c * 1e3),
            "laterality_cpu_ms_per_frame": motion.laterality.map(|c| c * 1e3),
        });
        for (k, r) in &by_size {
            v[k] = json!(r.round());
        }
        v["track_particles_default"] = json!(TrackerConfig::default().filter.particles);
        v["track_primitives_20"] = json!(ts20.primitives.primitives.len());
        for (n, (fps, frames, cpu)) in &defaults {
            v[format!("track_fps_default_{n}_320x240")] = json!(fps);
            v[format!("track_frames_default_{n}")] = json!(frames);
            v[format!("track_cpu_ms_per_frame_default_{n}")] = json!(cpu.map(|c| c * 1e3));
        }
        for (n, fps, frames, cpu) in &track {
            v[track_key(*n)] = json!(fps);
            v[format!("track_frames_6x{n}")] = json!(frames);
            v[format!("track_cpu_ms_per_frame_6x{n}")] = json!(cpu.map(|c| c * 1e3));
        }
        if let Some(r) = peer {
            v["peer_likelihood_evals_per_s_1thread"] = json!(r);
            v["likelihood_1thread_over_peer"] = json!(one / r);
            v["peer"] = json!(a.peer.as_ref().map(|p| p.display().to_string()));
        }
        v["wall_s"] = walls
            .iter()
            .map(|(k, s)| (k.to_string(), json!(s)))
            .collect();
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "pose: {} ({} capsules), 320x240, {threads} threads, {} code{}",
            scene.source,
            scene.body.len(),
            primtrack::isa::name(),
            if a.quick { ", quick" } else { "" }
        );
        println!("data: {data_source}");
        println!();
        println!("{:<52} {:>14}", "figure", "value");
        let row = |k: &str, v: String| println!("{k:<52} {v:>14}");
        row(
            &format!("likelihood evaluations/s, {threads} threads"),
            format!("{all:.0}"),
        );
        row("likelihood evaluations/s, 1 thread", format!("{one:.0}"));
        if let Some(r) = per_cpu_s {
            row(
                "likelihood evaluations per CPU s, 1 thread",
                format!("{r:.0}"),
            );
        }
        for (k, r) in &by_size {
            row(k, format!("{r:.0}"));
        }
        if let Some(r) = peer {
            row("peer likelihood evaluations/s, 1 thread", format!("{r:.0}"));
            row("  1 thread, times the peer", format!("{:.1}", one / r));
        }
        let timed = track
            .iter()
            .map(|(n, fps, frames, cpu)| (format!("6x{n} particles"), *fps, *frames, *cpu))
            .chain(defaults.iter().map(|(n, (fps, frames, cpu))| {
                (format!("default, {n} primitives"), *fps, *frames, *cpu)
            }));
        for (what, fps, frames, cpu) in timed {
            row(
                &format!("tracker frames/s, {what} ({frames} fr)"),
                format!("{fps:.1}"),
            );
            if let Some(c) = cpu {
                row(
                    &format!("  CPU ms per frame (all threads), {what}"),
                    format!("{:.1}", c * 1e3),
                );
            }
        }
        for (k, v) in [
            ("motion model CPU ms per frame, online", motion.online),
            ("motion model CPU ms per frame, offline", motion.offline),
            ("rhythm CPU ms per frame", motion.rhythm),
            ("laterality CPU ms per frame", motion.laterality),
        ] {
            if let Some(c) = v {
                row(k, format!("{:.3}", c * 1e3));
            }
        }
        row(
            &format!(
                "exhaustive search s/frame, coarse to fine ({:.0} of {} points scored)",
                ex.scored as f64 / n,
                ex.points
            ),
            format!("{exhaustive_s:.3}"),
        );
        row(
            "exhaustive search s/frame, every point",
            format!("{exhaustive_exact_s:.3}"),
        );
        row(
            &format!("frames with the same best point (of {EXHAUSTIVE_FRAMES})"),
            ex.same.to_string(),
        );
        row(
            "silhouette extraction frames/s",
            format!("{silhouette_fps:.0}"),
        );
        row(
            &format!("learn s ({learn_takes} takes, read+learn)"),
            format!("{learn_s:.2}"),
        );
        println!();
        let w: Vec<String> = walls.iter().map(|(k, s)| format!("{k} {s:.1}")).collect();
        println!("wall s: {} (total {total_s:.1})", w.join(", "));
    }
    Ok(())
}

/// Likelihood evaluations per second of the peer program `peer` run under
/// `python` at 320x240 over `n` evaluations: the number before
/// `likelihood evals/s` in what it prints.
fn peer_rate(python: &Path, peer: &Path, n: usize) -> anyhow::Result<f64> {
    let out = std::process::Command::new(python)
        .arg(peer)
        .args(["320", "240", &n.to_string()])
        .output()
        .with_context(|| format!("running {} {}", python.display(), peer.display()))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        let stderr = String::from_utf8_lossy(&out.stderr);
        let lines: Vec<&str> = stderr.lines().collect();
        anyhow::bail!(
            "peer {} failed ({}): {}",
            peer.display(),
            out.status,
            lines[lines.len().saturating_sub(3)..].join(" / ")
        );
    }
    parse_peer_rate(&stdout).with_context(|| {
        format!(
            "peer {} printed no `<rate> likelihood evals/s`: {}",
            peer.display(),
            stdout.trim()
        )
    })
}

/// The number just before `likelihood evals/s` in `text`.
fn parse_peer_rate(text: &str) -> Option<f64> {
    let before = &text[..text.find("likelihood evals/s")?];
    let rate: f64 = before.split_whitespace().last()?.parse().ok()?;
    (rate.is_finite() && rate > 0.0).then_some(rate)
}

/// The activities of a workload's primitives, comma-separated.
fn names(ts: &TrackScene) -> String {
    ts.primitives
        .primitives
        .iter()
        .map(|p| p.activity())
        .collect::<Vec<_>>()
        .join(", ")
}

/// What the motion model costs, in CPU seconds per frame on one thread.
struct MotionCost {
    states: usize,
    online: Option<f64>,
    offline: Option<f64>,
    /// The silhouette's rhythm (grid and score), which the tracker adds.
    rhythm: Option<f64>,
    /// The silhouette's change per side since the first frame, which the
    /// tracker adds.
    laterality: Option<f64>,
}

/// The motion model's states, and its CPU seconds per frame online (the
/// forward step), offline (forward-backward), for the rhythm score and for
/// the laterality.
fn motion_model_cost(ts: &TrackScene) -> anyhow::Result<MotionCost> {
    use primtrack::activity::phase::{PhaseConfig, PhaseFilter, smooth};
    let model = primtrack::tracker::motion_model(&ts.primitives, &PhaseConfig::default())?;
    let sk = ts
        .primitives
        .skeleton()
        .context("the primitive set is empty")?;
    let features: Vec<Vec<f64>> = ts
        .frames
        .iter()
        .map(|f| {
            let mut x = Vec::new();
            model.features(
                &primtrack::kinematics::forward_kinematics(sk, f),
                // Every cue present, so that every term is paid for.
                primtrack::activity::phase::Cues {
                    fit: 0.002,
                    rhythm: 0.6,
                    laterality: 0.3,
                    turn: 0.4,
                    travel: [60.0, 10.0],
                    unexplained: 0.1,
                    bounce: 12.0,
                    facing: 0.2,
                },
                &mut x,
            );
            x
        })
        .collect();
    let per = |ns: Option<(u64, u64)>| match ns {
        Some((a, b)) if b > a => Some((b - a) as f64 * 1e-9 / features.len().max(1) as f64),
        _ => None,
    };
    let c0 = thread_cpu_ns();
    let mut f = PhaseFilter::new();
    for x in &features {
        std::hint::black_box(f.update(&model, x));
    }
    let c1 = thread_cpu_ns();
    let frames: Vec<Option<&[f64]>> = features.iter().map(|x| Some(x.as_slice())).collect();
    std::hint::black_box(smooth(&model, &frames));
    let c2 = thread_cpu_ns();
    let height = ts
        .masks
        .first()
        .and_then(primtrack::tracker::placement::moments)
        .map_or(1.0, |m| (m.rows.1 - m.rows.0) as f64);
    let mut rhythm = primtrack::activity::rhythm::Rhythm::new(model.config().fps);
    let mut grid = Vec::new();
    let c3 = thread_cpu_ns();
    for m in &ts.masks {
        primtrack::activity::rhythm::grid(m, height, &mut grid);
        std::hint::black_box(rhythm.push(&grid));
    }
    let c4 = thread_cpu_ns();
    let mut laterality = primtrack::activity::laterality::Laterality::for_fps(model.config().fps);
    for m in &ts.masks {
        std::hint::black_box(laterality.push(m, height));
    }
    let c5 = thread_cpu_ns();
    let per_mask = |ns: Option<(u64, u64)>| match ns {
        Some((a, b)) if b > a => Some((b - a) as f64 * 1e-9 / ts.masks.len().max(1) as f64),
        _ => None,
    };
    Ok(MotionCost {
        states: model.states(),
        online: per(c0.zip(c1)),
        offline: per(c1.zip(c2)),
        rhythm: per_mask(c3.zip(c4)),
        laterality: per_mask(c4.zip(c5)),
    })
}

/// JSON key of the tracker's frames/s at `n` particles per primitive.
fn track_key(n: usize) -> &'static str {
    match n {
        10 => "track_fps_6x10_320x240",
        30 => "track_fps_6x30_320x240",
        100 => "track_fps_6x100_320x240",
        _ => "track_fps_6x300_320x240",
    }
}

/// Tracker frames/s with `cfg` over the scene's frames:
/// the first frame (acquisition: placement from scratch with a heading
/// search) is run untimed, then frames are timed until `window` has passed
/// or the take ends. Returns (frames/s, frames timed, CPU seconds per frame
/// over all threads where Linux tells them).
fn track_fps(
    ts: &TrackScene,
    cfg: TrackerConfig,
    window: Duration,
) -> anyhow::Result<(f64, usize, Option<f64>)> {
    let mut tracker = Tracker::new(ts.primitives.clone(), ts.body.clone(), ts.camera, cfg)?;
    tracker.process(Some(&ts.masks[0]))?;
    let cpu0 = process_cpu_ns();
    let start = Instant::now();
    let mut n = 0;
    for m in &ts.masks[1..] {
        std::hint::black_box(tracker.process(Some(m))?);
        n += 1;
        if n >= TRACK_MIN_FRAMES && start.elapsed() >= window {
            break;
        }
    }
    let wall = start.elapsed().as_secs_f64();
    anyhow::ensure!(n > 0, "{}: too few frames to time", ts.held_out);
    let cpu = match (cpu0, process_cpu_ns()) {
        (Some(a), Some(b)) if b > a => Some((b - a) as f64 * 1e-9 / n as f64),
        _ => None,
    };
    Ok((n as f64 / wall, n, cpu))
}
