//! The evaluation suite (`primtrack eval`): held-out takes rendered under
//! several conditions and tracked, scored against their ground truth; the
//! oracle (exhaustive search at the true placement); tracking accuracy
//! against the number of particles; real Weizmann silhouettes; and given
//! silhouettes with a `truth.jsonl`.
//!
//! Why the split: [`condition`] renders a take the way a condition says,
//! [`metrics`] holds the error measures and tallies, [`oracle`] the
//! oracle, [`exhaustive`] the search over stored points it runs, [`run`]
//! tracks and scores one sequence, [`report`] gathers and formats the
//! figures, [`plots`] draws them and [`weizmann`] reads the real clips.

pub mod condition;
pub mod cv;
pub mod exhaustive;
pub mod metrics;
pub mod oracle;
#[cfg(feature = "plot")]
pub mod plots;
pub mod report;
pub mod run;
pub mod switch;
pub mod unknown;
pub mod weizmann;

use crate::body::BodyModel;
use crate::bvh::Bvh;
use crate::camera::{Camera, Framing, Preset};
use crate::error::{Error, Result};
use crate::likelihood::fast::FastObservation;
use crate::primitives::PrimitiveSet;
use crate::tracker::TrackerConfig;
use crate::tracker::placement::Placement;
use condition::Condition;
use metrics::{JointSet, PlacementSet};
use oracle::OracleTest;
use report::{EvalReport, OracleReport, SweepRow, Timing};
use run::{Sequence, TestResult};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Marker in `report.json`.
pub const REPORT_KIND: &str = "primtrack-eval";

/// Silhouettes and their truth given on the command line.
#[derive(Debug, Clone)]
pub struct Given {
    /// The silhouette images in frame order.
    pub masks: Vec<PathBuf>,
    /// `truth.jsonl` (activity and joints per frame, as `synth` writes).
    pub truth: PathBuf,
    /// The camera the silhouettes were seen through.
    pub camera: Camera,
    /// Frames per second (for the first second left out of the accuracy).
    pub fps: f64,
}

/// Everything `primtrack eval` runs.
#[derive(Debug, Clone)]
pub struct EvalConfig {
    /// Takes tracked under every condition.
    pub tests: Vec<PathBuf>,
    /// Takes tracked under the baseline only (other styles, other movements).
    pub also: Vec<PathBuf>,
    /// Conditions (the baseline always runs, first).
    pub conditions: Vec<Condition>,
    /// The baseline's camera preset. Default front.
    pub camera: Preset,
    /// What every condition's camera is placed by. Default the first frame.
    pub framing: Framing,
    /// Every condition's camera direction fixed in the world
    /// ([`crate::camera::View::azimuth_deg`]). Default none: in front of
    /// each take's first frame.
    pub azimuth_deg: Option<f64>,
    /// Rendered image size. Default 320 x 240.
    pub size: (usize, usize),
    /// Most frames used of each take. Default unlimited.
    pub max_frames: usize,
    /// The tracker's settings (particles, seed, ...).
    pub tracker: TrackerConfig,
    /// Particle counts of the particles-vs-accuracy table. Default 4, 10, 32, 128, 1000.
    pub sweep: Vec<usize>,
    /// Most frames per take in that table. Default 120.
    pub sweep_frames: usize,
    /// Run the oracle (and the sweep, which is measured against it). Default true.
    pub oracle: bool,
    /// Frames timed for the exhaustive search over all primitives. Default 12.
    pub timing_frames: usize,
    /// The Weizmann folder (`frames/`, `masks/`, `index.json`), if any.
    pub weizmann: Option<PathBuf>,
    /// Given silhouettes, if any.
    pub given: Option<Given>,
    /// Most changes of activity tracked for the switch delay
    /// ([`switch::pairs`]; 0: none). Default 6.
    pub switches: usize,
}

impl Default for EvalConfig {
    fn default() -> Self {
        EvalConfig {
            tests: Vec::new(),
            also: Vec::new(),
            conditions: Condition::NAMES
                .iter()
                .map(|n| Condition::parse(n, Preset::Front))
                .collect::<Result<_>>()
                .unwrap_or_default(),
            camera: Preset::Front,
            framing: Framing::FirstFrame,
            azimuth_deg: None,
            size: (320, 240),
            max_frames: usize::MAX,
            tracker: TrackerConfig::default(),
            sweep: vec![4, 10, 32, 128, 1000],
            sweep_frames: 120,
            oracle: true,
            timing_frames: 12,
            weizmann: None,
            given: None,
            switches: 6,
        }
    }
}

/// A test take read from disk.
struct TestTake {
    path: PathBuf,
    bvh: Bvh,
}

fn read_takes(paths: &[PathBuf], set: &PrimitiveSet) -> Result<Vec<TestTake>> {
    let sk = set
        .skeleton()
        .ok_or_else(|| Error::invalid("the primitive set is empty"))?;
    paths
        .iter()
        .map(|p| {
            let bvh = crate::bvh::read(p)?;
            if !bvh.skeleton.same_topology(sk) {
                return Err(Error::format(
                    p,
                    "skeleton differs from the primitives' (learn primitives from takes of this rig)",
                ));
            }
            if bvh.motion.num_frames() == 0 {
                return Err(Error::format(p, "no frames"));
            }
            Ok(TestTake {
                path: p.clone(),
                bvh,
            })
        })
        .collect()
}

/// Runs the evaluation of `set` and returns its report; `log` hears what
/// stage it is at.
pub fn evaluate(
    set: &PrimitiveSet,
    cfg: &EvalConfig,
    log: &(dyn Fn(&str) + Sync),
) -> Result<EvalReport> {
    let start = Instant::now();
    if cfg.tests.is_empty() && cfg.also.is_empty() && cfg.given.is_none() && cfg.weizmann.is_none()
    {
        return Err(Error::invalid(
            "nothing to evaluate: give test takes, silhouettes with their truth, or the Weizmann folder",
        ));
    }
    let names: Vec<String> = set
        .primitives
        .iter()
        .map(|p| p.activity().to_string())
        .collect();
    let sk = set
        .skeleton()
        .ok_or_else(|| Error::invalid("the primitive set is empty"))?
        .clone();
    let joints = JointSet::of(&sk)?;
    let placement = PlacementSet::of(&sk, set.primitives[0].provenance().up);
    let body = BodyModel::new(&sk);
    let tests = read_takes(&cfg.tests, set)?;
    let also = read_takes(&cfg.also, set)?;

    let mut conditions = vec![Condition::parse("baseline", cfg.camera)?];
    conditions.extend(
        cfg.conditions
            .iter()
            .filter(|c| c.name != "baseline")
            .cloned(),
    );
    for c in &mut conditions {
        c.framing = cfg.framing;
        c.azimuth_deg = cfg.azimuth_deg;
    }
    // (condition, take index into tests ++ also)
    let mut jobs: Vec<(usize, usize)> = Vec::new();
    for c in 0..conditions.len() {
        jobs.extend((0..tests.len()).map(|t| (c, t)));
        if c == 0 {
            jobs.extend((0..also.len()).map(|t| (0, tests.len() + t)));
        }
    }
    let take = |t: usize| {
        if t < tests.len() {
            &tests[t]
        } else {
            &also[t - tests.len()]
        }
    };
    log(&format!(
        "tracking {} sequences ({} conditions)",
        jobs.len(),
        conditions.len()
    ));
    let tracking_start = Instant::now();
    // Only the baseline's test sequences are needed again (oracle, sweep):
    // the others are dropped once scored, so memory does not grow with the
    // number of conditions.
    type Run = (Option<Sequence>, TestResult, Option<unknown::Recorded>);
    let runs: Vec<Run> = crate::parallel::par_map(&jobs, |&(c, t)| {
        let tk = take(t);
        let seq = Sequence::render(
            &tk.path,
            &tk.bvh,
            &conditions[c],
            cfg.size,
            cfg.max_frames,
            cfg.tracker.seed,
            t as u64,
        )?;
        let seq = Sequence {
            also: t >= tests.len(),
            ..seq
        };
        let out = run::track(set, &body, &seq, &cfg.tracker, None)?;
        let result = TestResult {
            pitch_error_deg: out.pitch_error_deg(&seq),
            ..TestResult::score(
                &conditions[c],
                &seq,
                &out.frames,
                &names,
                &joints,
                &placement,
            )
        };
        let recorded = (c == 0).then(|| unknown::Recorded {
            truth: seq.rendered.activities.clone(),
            features: out.frames.iter().map(|f| f.features.clone()).collect(),
            warmup: seq.warmup,
            fps: seq.rendered.fps,
            balances: out.balances.clone(),
        });
        let keep = c == 0 && t < tests.len();
        Ok((keep.then_some(seq), result, recorded))
    })?;
    let tracking_s = tracking_start.elapsed().as_secs_f64();
    let tracked_frames: usize = runs.iter().map(|r| r.1.frames + r.1.warmup).sum();
    let mut kept = Vec::with_capacity(runs.len());
    let mut results = Vec::with_capacity(runs.len());
    let mut recorded = Vec::new();
    for (k, r, rec) in runs {
        kept.push(k);
        results.push(r);
        recorded.extend(rec);
    }
    // Changes of activity, at the baseline.
    let test_activities: Vec<String> = tests
        .iter()
        .map(|t| crate::datasets::activity_of(&t.path))
        .collect();
    let switch_pairs = switch::pairs(&test_activities, &names, cfg.switches);
    if !switch_pairs.is_empty() {
        log(&format!("tracking {} switches", switch_pairs.len()));
    }
    let switches = crate::parallel::par_map(&switch_pairs, |&(a, b)| {
        let takes = switch::SwitchTakes {
            from: (tests[a].path.as_path(), &tests[a].bvh),
            to: (tests[b].path.as_path(), &tests[b].bvh),
        };
        switch::run(
            set,
            &body,
            &takes,
            &conditions[0],
            (cfg.size, cfg.max_frames),
            &cfg.tracker,
            &names,
            (tests.len() + also.len() + a) as u64,
        )
    })?;

    // The unknown threshold, where some take has no primitive to find.
    let unknown_sweep = if recorded
        .iter()
        .any(|r| r.truth.iter().any(|a| !names.contains(a)))
    {
        log("unknown threshold sweep");
        unknown::sweep(set, &cfg.tracker.activity.motion, &recorded)?
    } else {
        Vec::new()
    };
    drop(recorded);

    // The oracle on the baseline takes whose activity has a primitive.
    let baseline: Vec<Sequence> = kept.into_iter().flatten().collect();
    let mut oracle_report = None;
    let mut sweep = Vec::new();
    let mut timing = Timing {
        total_s: 0.0,
        tracking_s,
        tracked_frames,
        oracle_s_per_frame: None,
        exhaustive_all_s_per_frame: None,
    };
    if cfg.oracle {
        log("oracle: exhaustive search at the true placement");
        let singles: Vec<PrimitiveSet> = set
            .primitives
            .iter()
            .map(|p| PrimitiveSet::new(vec![p.clone()]))
            .collect::<Result<_>>()?;
        let mut per_test = Vec::new();
        let mut oracle_frames = 0usize;
        let t0 = Instant::now();
        for seq in &baseline {
            let Some(k) = names.iter().position(|n| *n == seq.activity) else {
                continue;
            };
            let frames = seq
                .rendered
                .masks
                .iter()
                .enumerate()
                .map(|(i, m)| {
                    let obs = FastObservation::with_config(m, &cfg.tracker.likelihood)?;
                    oracle::oracle_frame(
                        &singles[k],
                        &body,
                        &seq.rendered.camera,
                        &obs,
                        &seq.rendered.frames[i],
                        &seq.rendered.joints[i],
                        &joints,
                    )
                })
                .collect::<Result<Vec<_>>>()?;
            oracle_frames += frames.len();
            per_test.push(OracleTest::new(&seq.file, k, &seq.activity, frames));
        }
        let oracle_s = t0.elapsed().as_secs_f64();
        timing.oracle_s_per_frame = (oracle_frames > 0).then(|| oracle_s / oracle_frames as f64);

        // Time the search over every point of every primitive.
        let mut timed = 0usize;
        let mut all_right = 0usize;
        let mut all_joint = 0.0;
        let t1 = Instant::now();
        let picks = spread(
            &baseline.iter().map(Sequence::len).collect::<Vec<usize>>(),
            cfg.timing_frames,
        );
        for (b, i) in picks {
            let seq = &baseline[b];
            let obs =
                FastObservation::with_config(&seq.rendered.masks[i], &cfg.tracker.likelihood)?;
            let placements: Vec<Placement> = set
                .primitives
                .iter()
                .map(|p| oracle::true_placement(p, &seq.rendered.frames[i]))
                .collect::<Result<_>>()?;
            let best = exhaustive::exhaustive(set, &body, &seq.rendered.camera, &obs, &placements)?;
            timed += 1;
            all_right += (names[best.primitive] == seq.activity) as usize;
            let pose = oracle::placed_pose(
                &set.primitives[best.primitive],
                best.point,
                &placements[best.primitive],
            )?;
            all_joint += joints.root_relative(&seq.rendered.joints[i], &pose.positions);
        }
        let all_s = t1.elapsed().as_secs_f64();
        timing.exhaustive_all_s_per_frame = (timed > 0).then(|| all_s / timed as f64);
        let points: usize = set.primitives.iter().map(|p| p.num_points()).sum();
        oracle_report = Some(OracleReport::new(
            per_test,
            points,
            timed,
            all_right,
            if timed > 0 {
                all_joint / timed as f64
            } else {
                f64::NAN
            },
        ));

        // Particles against accuracy, measured against the oracle.
        if let Some(o) = &oracle_report
            && !cfg.sweep.is_empty()
            && !o.tests.is_empty()
        {
            log("particles against accuracy");
            let sjobs: Vec<(usize, usize)> = cfg
                .sweep
                .iter()
                .flat_map(|&n| (0..o.tests.len()).map(move |t| (n, t)))
                .collect();
            let rows: Vec<(usize, run::SweepRun)> = crate::parallel::par_map(&sjobs, |&(n, t)| {
                let ot = &o.tests[t];
                let seq = baseline
                    .iter()
                    .find(|s| s.file == ot.file)
                    .map(|s| s.truncated(cfg.sweep_frames))
                    .ok_or_else(|| Error::invalid("oracle take not tracked"))?;
                let mut tc = cfg.tracker.clone();
                tc.filter.particles = n;
                let out = run::track(set, &body, &seq, &tc, Some(ot.primitive))?;
                Ok((n, run::SweepRun::score(&seq, &out, ot, &names, &joints)))
            })?;
            sweep = SweepRow::gather(&cfg.sweep, &rows);
        }
    }

    if let Some(g) = &cfg.given {
        log("given silhouettes");
        let seq = Sequence::given(g, &sk)?;
        let out = run::track(set, &body, &seq, &cfg.tracker, None)?;
        let c = Condition {
            name: "given".to_string(),
            every: 1,
            camera: "file",
            noise: false,
            body_scale: 1.0,
            raised_deg: 0.0,
            estimate_camera: false,
            framing: Framing::FirstFrame,
            azimuth_deg: None,
        };
        results.push(TestResult::score(
            &c,
            &seq,
            &out.frames,
            &names,
            &joints,
            &placement,
        ));
    }

    let weizmann = match &cfg.weizmann {
        Some(dir) => {
            log("Weizmann clips");
            weizmann::evaluate(set, &body, dir, &cfg.tracker)?
        }
        None => Vec::new(),
    };

    timing.total_s = start.elapsed().as_secs_f64();
    Ok(EvalReport::new(
        set,
        cfg,
        &conditions,
        results,
        oracle_report,
        sweep,
        weizmann,
        unknown_sweep,
        switches,
        timing,
    ))
}

/// Writes `report` (`report.json`, `report.md`, and the plots with feature
/// `plot`) into the folder `out`, whole or not at all; `replace` as for
/// [`crate::fsio::AtomicDir`].
pub fn write(report: &EvalReport, set: &PrimitiveSet, out: &Path, replace: bool) -> Result<()> {
    let staged = crate::fsio::AtomicDir::create(out, "eval", replace)?;
    let dir = staged.path();
    #[cfg(feature = "plot")]
    let plots = plots::draw(report, set, dir)?;
    #[cfg(not(feature = "plot"))]
    let plots: Vec<String> = {
        let _ = set;
        Vec::new()
    };
    crate::fsio::write_atomic(&dir.join("report.json"), report.to_json()?.as_bytes())?;
    crate::fsio::write_atomic(&dir.join("report.md"), report.markdown(&plots).as_bytes())?;
    staged.commit()
}

/// Up to `n` (sequence, frame) pairs spread evenly over sequences of the
/// given lengths, in order.
fn spread(lengths: &[usize], n: usize) -> Vec<(usize, usize)> {
    let all: Vec<(usize, usize)> = lengths
        .iter()
        .enumerate()
        .flat_map(|(s, &len)| (0..len).map(move |i| (s, i)))
        .collect();
    if all.is_empty() || n == 0 {
        return Vec::new();
    }
    let n = n.min(all.len());
    (0..n).map(|k| all[k * all.len() / n]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_picks_evenly_and_in_order() {
        assert_eq!(spread(&[2, 2], 2), vec![(0, 0), (1, 0)]);
        assert_eq!(spread(&[3], 10).len(), 3);
        assert!(spread(&[], 3).is_empty());
        let s = spread(&[10, 5, 7], 6);
        assert_eq!(s.len(), 6);
        assert!(s.windows(2).all(|w| w[0] < w[1]));
    }
}
