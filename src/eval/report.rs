//! The evaluation's figures gathered into one report, and its
//! `report.json` and `report.md` forms. Every number is computed here from
//! the runs; none is typed in.

use super::condition::Condition;
use super::metrics::{CALIBRATION_BINS, Calibration, Confusion};
use super::oracle::OracleTest;
use super::run::{SweepRun, TestResult};
use super::switch::{SwitchRun, SwitchSummary};
use super::unknown::UnknownRow;
use super::weizmann::WeizmannClip;
use super::{EvalConfig, REPORT_KIND};
use crate::error::{Error, Result};
use crate::primitives::PrimitiveSet;
use serde::Serialize;
use std::fmt::Write as _;

/// The exhaustive search over every primitive, on a sample of frames.
#[derive(Debug, Clone, Serialize)]
pub struct ExhaustiveAll {
    /// Frames searched.
    pub frames: usize,
    /// Points scored per frame (all primitives).
    pub points_per_frame: usize,
    /// Share of them whose best point lies in the true activity's primitive.
    pub activity_accuracy: f64,
    /// Mean root-relative joint error of the best points.
    pub joint_cm: f64,
}

/// The oracle's figures.
#[derive(Debug, Clone, Serialize)]
pub struct OracleReport {
    /// Per take.
    pub tests: Vec<OracleTest>,
    /// Frame-weighted mean joint error over the takes.
    pub joint_cm: f64,
    /// The same after rigid alignment.
    pub procrustes_cm: f64,
    /// Search over all primitives.
    pub all_primitives: ExhaustiveAll,
}

impl OracleReport {
    /// Gathers the per-take results and the all-primitive sample.
    pub fn new(
        tests: Vec<OracleTest>,
        points: usize,
        timed: usize,
        right: usize,
        joint: f64,
    ) -> Self {
        let frames: usize = tests.iter().map(|t| t.frames.len()).sum();
        let w = |f: fn(&OracleTest) -> f64| {
            tests
                .iter()
                .map(|t| f(t) * t.frames.len() as f64)
                .sum::<f64>()
                / frames.max(1) as f64
        };
        OracleReport {
            joint_cm: w(|t| t.joint_cm),
            procrustes_cm: w(|t| t.procrustes_cm),
            all_primitives: ExhaustiveAll {
                frames: timed,
                points_per_frame: points,
                activity_accuracy: right as f64 / timed.max(1) as f64,
                joint_cm: joint,
            },
            tests,
        }
    }
}

/// One row of the particles-vs-accuracy table.
#[derive(Debug, Clone, Serialize)]
pub struct SweepRow {
    /// Particles per primitive.
    pub particles: usize,
    /// Frames scored over all takes.
    pub frames: usize,
    /// Mean root-relative joint error of the tracker's pose.
    pub joint_cm: f64,
    /// Mean latent distance from the true primitive's best particle to the
    /// oracle's point.
    pub latent_distance: f64,
    /// Method (a) per-frame accuracy.
    pub accuracy_a: f64,
}

impl SweepRow {
    /// One row per count of `sweep`, summed over its runs.
    pub fn gather(sweep: &[usize], runs: &[(usize, SweepRun)]) -> Vec<SweepRow> {
        sweep
            .iter()
            .map(|&n| {
                let (mut f, mut j, mut l, mut r) = (0, 0.0, 0.0, 0);
                for (_, s) in runs.iter().filter(|(m, _)| *m == n) {
                    f += s.frames;
                    j += s.joint_sum;
                    l += s.latent_sum;
                    r += s.right_a;
                }
                let d = f.max(1) as f64;
                SweepRow {
                    particles: n,
                    frames: f,
                    joint_cm: j / d,
                    latent_distance: l / d,
                    accuracy_a: r as f64 / d,
                }
            })
            .collect()
    }
}

/// Figures of a group of tracked sequences.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Group name (condition, style or activity).
    pub name: String,
    /// What the group is.
    pub description: String,
    /// Sequences in it.
    pub sequences: usize,
    /// Frames scored.
    pub frames: usize,
    /// The answer's (motion model, online) per-frame accuracy; unknown is
    /// the right answer for an activity without a primitive.
    pub accuracy: f64,
    /// The offline answer's per-frame accuracy.
    pub accuracy_offline: f64,
    /// Share of frames answered unknown, online.
    pub unknown_share: f64,
    /// Share of frames answered unknown, offline.
    pub unknown_share_offline: f64,
    /// Share of sequences whose most frequent online answer is right.
    pub sequence_accuracy: f64,
    /// Method (a) per-frame accuracy.
    pub accuracy_a: f64,
    /// Method (b) per-frame accuracy.
    pub accuracy_b: f64,
    /// Share of sequences whose most frequent method (a) answer is right.
    pub sequence_accuracy_a: f64,
    /// The same for method (b).
    pub sequence_accuracy_b: f64,
    /// Mean root-relative joint error (frame-weighted).
    pub joint_cm: f64,
    /// Mean joint error after rigid alignment.
    pub procrustes_cm: f64,
    /// The same for the offline joints.
    pub procrustes_cm_offline: f64,
    /// Mean image distance of the tracked hips from the true ones, over the
    /// figure's height in the image (frame-weighted).
    pub hips_image_offset: f64,
    /// Share of frames with the tracked hips within 5% of the figure's
    /// height of the true ones in the image.
    pub hips_within_5: f64,
    /// Mean error of the tracked facing about the vertical (degrees).
    pub heading_error_deg: f64,
    /// Frames on which the tracker saw nobody.
    pub lost_frames: usize,
    /// Mean and largest error of the estimated camera's pitch (degrees),
    /// over the sequences whose camera was estimated; `None` without any.
    pub pitch_error_deg: Option<(f64, f64)>,
    /// Method (a)'s confusion matrix (frames).
    pub confusion_a: Confusion,
    /// Method (b)'s confusion matrix (frames).
    pub confusion_b: Confusion,
    /// The online answer's confusion matrix (frames).
    pub confusion: Confusion,
    /// The offline answer's confusion matrix (frames).
    pub confusion_offline: Confusion,
    /// Calibration of the online probabilities.
    pub calibration: Calibration,
    /// Calibration of the offline probabilities.
    pub calibration_offline: Calibration,
    /// Mean Brier score of the online probabilities.
    pub brier: f64,
    /// Mean Brier score of the offline probabilities.
    pub brier_offline: f64,
}

impl Summary {
    fn of(name: &str, description: &str, results: &[&TestResult], names: &[String]) -> Summary {
        let mut ca = Confusion::new(names);
        let mut cb = Confusion::new(names);
        let mut cm = Confusion::new(names);
        let mut co = Confusion::new(names);
        let mut cal = Calibration::default();
        let mut cal_off = Calibration::default();
        let (mut jn, mut js, mut ps, mut ps_off, mut lost) = (0usize, 0.0, 0.0, 0.0, 0);
        // Placement figures: (weighted sum, weight) each.
        let mut placed = [(0.0, 0.0); 3];
        let (mut sa, mut sb, mut sm) = (0usize, 0usize, 0usize);
        let (mut unk, mut unk_off) = (0.0, 0.0);
        for r in results {
            ca.merge(&r.confusion_a);
            cb.merge(&r.confusion_b);
            cm.merge(&r.confusion);
            co.merge(&r.confusion_offline);
            cal.merge(&r.calibration);
            cal_off.merge(&r.calibration_offline);
            unk += r.unknown_share * r.frames as f64;
            unk_off += r.unknown_share_offline * r.frames as f64;
            sm += (r.majority.as_deref() == Some(r.activity.as_str())) as usize;
            if r.joint_frames > 0 {
                jn += r.joint_frames;
                js += r.joint_cm * r.joint_frames as f64;
                ps += r.procrustes_cm * r.joint_frames as f64;
                ps_off += r.procrustes_cm_offline * r.joint_frames as f64;
                let w = r.joint_frames as f64;
                for (acc, v) in placed.iter_mut().zip([
                    r.hips_image_offset,
                    r.hips_within_5,
                    r.heading_error_deg,
                ]) {
                    if v.is_finite() {
                        *acc = (acc.0 + v * w, acc.1 + w);
                    }
                }
            }
            lost += r.lost_frames;
            sa += (r.majority_a.as_deref() == Some(r.activity.as_str())) as usize;
            sb += (r.majority_b.as_deref() == Some(r.activity.as_str())) as usize;
        }
        let pitch: Vec<f64> = results.iter().filter_map(|r| r.pitch_error_deg).collect();
        let pitch_error_deg = (!pitch.is_empty()).then(|| {
            let mean = pitch.iter().sum::<f64>() / pitch.len() as f64;
            (mean, pitch.iter().copied().fold(0.0, f64::max))
        });
        let frames = ca.total();
        let ratio = |a: usize, b: usize| if b > 0 { a as f64 / b as f64 } else { f64::NAN };
        Summary {
            name: name.to_string(),
            description: description.to_string(),
            sequences: results.len(),
            frames,
            accuracy: ratio(cm.correct(), frames),
            accuracy_offline: ratio(co.correct(), frames),
            unknown_share: if frames > 0 {
                unk / frames as f64
            } else {
                f64::NAN
            },
            unknown_share_offline: if frames > 0 {
                unk_off / frames as f64
            } else {
                f64::NAN
            },
            sequence_accuracy: ratio(sm, results.len()),
            accuracy_a: ratio(ca.correct(), frames),
            accuracy_b: ratio(cb.correct(), frames),
            sequence_accuracy_a: ratio(sa, results.len()),
            sequence_accuracy_b: ratio(sb, results.len()),
            joint_cm: if jn > 0 { js / jn as f64 } else { f64::NAN },
            procrustes_cm: if jn > 0 { ps / jn as f64 } else { f64::NAN },
            procrustes_cm_offline: if jn > 0 { ps_off / jn as f64 } else { f64::NAN },
            hips_image_offset: weighted(placed[0]),
            hips_within_5: weighted(placed[1]),
            heading_error_deg: weighted(placed[2]),
            lost_frames: lost,
            pitch_error_deg,
            confusion_a: ca,
            confusion_b: cb,
            confusion: cm,
            confusion_offline: co,
            brier: cal.brier(),
            brier_offline: cal_off.brier(),
            calibration: cal,
            calibration_offline: cal_off,
        }
    }
}

/// Time spent (seconds; machine-dependent, unlike everything else).
#[derive(Debug, Clone, Serialize)]
pub struct Timing {
    /// The whole evaluation.
    pub total_s: f64,
    /// Tracking every condition's sequences (in parallel).
    pub tracking_s: f64,
    /// Frames tracked in that time.
    pub tracked_frames: usize,
    /// Oracle (true activity's primitive) per frame.
    pub oracle_s_per_frame: Option<f64>,
    /// Exhaustive search over every point of every primitive, per frame.
    pub exhaustive_all_s_per_frame: Option<f64>,
}

/// A primitive's line in the report.
#[derive(Debug, Clone, Serialize)]
pub struct PrimitiveLine {
    /// Activity.
    pub activity: String,
    /// Latent dimensions.
    pub dims: usize,
    /// Stored points.
    pub points: usize,
}

/// The settings a report was made with.
#[derive(Debug, Clone, Serialize)]
pub struct Settings {
    /// Image size.
    pub size: [usize; 2],
    /// Particles per primitive.
    pub particles: usize,
    /// The bank's particle budget, all primitives together (null: none).
    pub bank_particles: Option<usize>,
    /// The fewest particles a primitive gets under that budget.
    pub particle_floor: Option<usize>,
    /// Seed.
    pub seed: u64,
    /// Most frames per take (null: all).
    pub max_frames: Option<usize>,
    /// Most frames per take in the particle sweep.
    pub sweep_frames: usize,
    /// Test takes (every condition).
    pub tests: Vec<String>,
    /// Takes under the baseline only.
    pub also: Vec<String>,
}

/// Everything `primtrack eval` measured.
#[derive(Debug, Clone, Serialize)]
pub struct EvalReport {
    /// Always [`REPORT_KIND`].
    pub kind: &'static str,
    /// The primitives evaluated.
    pub primitives: Vec<PrimitiveLine>,
    /// Settings.
    pub settings: Settings,
    /// Per condition, over the test takes.
    pub conditions: Vec<Summary>,
    /// Baseline, per activity: the test takes, then `--also` takes of
    /// activities no test take has.
    pub activities: Vec<Summary>,
    /// Baseline, per style (test and `--also` takes).
    pub styles: Vec<Summary>,
    /// Given silhouettes, if any.
    pub given: Option<Summary>,
    /// Every tracked sequence.
    pub runs: Vec<TestResult>,
    /// The oracle, if run.
    pub oracle: Option<OracleReport>,
    /// Particles against accuracy.
    pub particles: Vec<SweepRow>,
    /// Weizmann clips.
    pub weizmann: Vec<WeizmannClip>,
    /// The unknown threshold swept over the baseline runs (when some take
    /// has no primitive).
    pub unknown_sweep: Vec<UnknownRow>,
    /// Changes of activity (baseline) and how fast they were followed.
    pub switches: Vec<SwitchRun>,
    /// Their delays in short (null without switches).
    pub switch: Option<SwitchSummary>,
    /// Times (the only machine-dependent part).
    pub timing: Timing,
}

fn distinct<'a>(items: impl Iterator<Item = &'a str>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for i in items {
        if !out.iter().any(|o| o == i) {
            out.push(i.to_string());
        }
    }
    out
}

impl EvalReport {
    /// Gathers the figures.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        set: &PrimitiveSet,
        cfg: &EvalConfig,
        conditions: &[Condition],
        runs: Vec<TestResult>,
        oracle: Option<OracleReport>,
        particles: Vec<SweepRow>,
        weizmann: Vec<WeizmannClip>,
        unknown_sweep: Vec<UnknownRow>,
        switches: Vec<SwitchRun>,
        timing: Timing,
    ) -> EvalReport {
        let names: Vec<String> = set
            .primitives
            .iter()
            .map(|p| p.activity().to_string())
            .collect();
        let summaries = conditions
            .iter()
            .map(|c| {
                let rs: Vec<&TestResult> = runs
                    .iter()
                    .filter(|r| r.condition == c.name && !r.also)
                    .collect();
                Summary::of(&c.name, &c.describe(), &rs, &names)
            })
            .filter(|s| s.sequences > 0)
            .collect();
        let base: Vec<&TestResult> = runs.iter().filter(|r| r.condition == "baseline").collect();
        let group =
            |rs: &[&TestResult], key: fn(&TestResult) -> &str, what: &str| -> Vec<Summary> {
                distinct(rs.iter().map(|r| key(r)))
                    .iter()
                    .map(|k| {
                        let mine: Vec<&TestResult> =
                            rs.iter().copied().filter(|r| key(r) == k).collect();
                        let d = if what == "activity" && !names.contains(k) {
                            "activity without a primitive".to_string()
                        } else {
                            format!("baseline, {what} {k}")
                        };
                        Summary::of(k, &d, &mine, &names)
                    })
                    .collect()
            };
        // Per activity: the condition tests, then the extra takes' activities
        // that have none there (whole-body movements, say).
        let tested: Vec<&TestResult> = base.iter().copied().filter(|r| !r.also).collect();
        let others: Vec<&TestResult> = base
            .iter()
            .copied()
            .filter(|r| r.also && !tested.iter().any(|t| t.activity == r.activity))
            .collect();
        let mut activities = group(&tested, |r| r.activity.as_str(), "activity");
        activities.extend(group(&others, |r| r.activity.as_str(), "activity"));
        let styles = group(&base, |r| r.style.as_str(), "style");
        let given = {
            let rs: Vec<&TestResult> = runs.iter().filter(|r| r.condition == "given").collect();
            (!rs.is_empty()).then(|| Summary::of("given", "given silhouettes", &rs, &names))
        };
        EvalReport {
            kind: REPORT_KIND,
            primitives: set
                .primitives
                .iter()
                .map(|p| PrimitiveLine {
                    activity: p.activity().to_string(),
                    dims: p.dims(),
                    points: p.num_points(),
                })
                .collect(),
            settings: Settings {
                size: [cfg.size.0, cfg.size.1],
                particles: cfg.tracker.filter.particles,
                bank_particles: cfg.tracker.budget.map(|b| b.total),
                particle_floor: cfg.tracker.budget.map(|b| b.floor),
                seed: cfg.tracker.seed,
                max_frames: (cfg.max_frames != usize::MAX).then_some(cfg.max_frames),
                sweep_frames: cfg.sweep_frames,
                tests: cfg.tests.iter().map(|p| p.display().to_string()).collect(),
                also: cfg.also.iter().map(|p| p.display().to_string()).collect(),
            },
            conditions: summaries,
            activities,
            styles,
            given,
            runs,
            oracle,
            particles,
            weizmann,
            unknown_sweep,
            switch: SwitchSummary::of(&switches),
            switches,
            timing,
        }
    }

    /// `report.json`'s text.
    pub fn to_json(&self) -> Result<String> {
        pretty_json(self)
    }

    /// The few figures worth a line on the terminal.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        if let Some(b) = self.conditions.first() {
            let _ = writeln!(
                s,
                "baseline: online {:.1}%, offline {:.1}%, method (a) {:.1}%, method (b) {:.1}%, joint error {:.2} cm ({:.2} after Procrustes, {:.2} offline), {} frames",
                100.0 * b.accuracy,
                100.0 * b.accuracy_offline,
                100.0 * b.accuracy_a,
                100.0 * b.accuracy_b,
                b.joint_cm,
                b.procrustes_cm,
                b.procrustes_cm_offline,
                b.frames
            );
        }
        if let Some(o) = &self.oracle {
            let _ = writeln!(
                s,
                "oracle: joint error {:.2} cm; exhaustive search over all primitives {}",
                o.joint_cm,
                opt_s(self.timing.exhaustive_all_s_per_frame)
            );
        }
        for c in self.conditions.iter().skip(1) {
            let _ = write!(
                s,
                "{}: method (a) {:.1}%, joint error {:.2} cm",
                c.name,
                100.0 * c.accuracy_a,
                c.joint_cm
            );
            if let Some((mean, max)) = c.pitch_error_deg {
                let _ = write!(
                    s,
                    ", online {:.1}%, offline {:.1}%, estimated pitch off by {mean:.1} degrees on average, {max:.1} at most",
                    100.0 * c.accuracy,
                    100.0 * c.accuracy_offline
                );
            }
            let _ = writeln!(s);
        }
        if let Some(w) = &self.switch {
            let _ = writeln!(s, "switches: {}", w.describe());
        }
        let _ = write!(s, "{:.1} s in all", self.timing.total_s);
        s
    }

    /// `report.md`'s text; `plots` are the PNG file names written beside it.
    pub fn markdown(&self, plots: &[String]) -> String {
        let mut m = String::new();
        let _ = writeln!(m, "# primtrack evaluation\n");
        let _ = writeln!(
            m,
            "Primitives: {}. Images {}x{}, {} particles per primitive, seed {}. Figures leave out each sequence's first second. Joint errors are mean per-joint distances in the skeleton's units (cm for Bandai), relative to the hips, or after the best rigid alignment (Procrustes).\n",
            self.primitives
                .iter()
                .map(|p| format!("{} ({} dims)", p.activity, p.dims))
                .collect::<Vec<_>>()
                .join(", "),
            self.settings.size[0],
            self.settings.size[1],
            self.settings.particles,
            self.settings.seed
        );
        if !self.conditions.is_empty() {
            let _ = writeln!(m, "## Conditions\n");
            summary_table(&mut m, "condition", &self.conditions);
            for c in &self.conditions {
                if let Some((mean, max)) = c.pitch_error_deg {
                    let _ = writeln!(
                        m,
                        "Camera estimated under `{}`: its pitch is {mean:.1} degrees off the rendering camera's on average, {max:.1} at most, over {} sequences.\n",
                        c.name, c.sequences
                    );
                }
            }
        }
        if !self.activities.is_empty() {
            let _ = writeln!(m, "## Baseline per activity\n");
            summary_table(&mut m, "activity", &self.activities);
        }
        if self.styles.len() > 1 {
            let _ = writeln!(m, "## Baseline per style\n");
            summary_table(&mut m, "style", &self.styles);
        }
        if let Some(o) = &self.oracle {
            let _ = writeln!(m, "## Oracle: exhaustive search at the true placement\n");
            let _ = writeln!(
                m,
                "Every stored point of the true activity's primitive, rendered at the true hips position and heading; the best-scoring one per frame. Mean joint error {:.2} cm ({:.2} after Procrustes), {} per frame.\n",
                o.joint_cm,
                o.procrustes_cm,
                opt_s(self.timing.oracle_s_per_frame)
            );
            let _ = writeln!(
                m,
                "Over every primitive ({} points per frame, {} frames sampled): {} per frame, best point in the true primitive on {:.1}% of frames, joint error {:.2} cm.\n",
                o.all_primitives.points_per_frame,
                o.all_primitives.frames,
                opt_s(self.timing.exhaustive_all_s_per_frame),
                100.0 * o.all_primitives.activity_accuracy,
                o.all_primitives.joint_cm
            );
            let _ = writeln!(
                m,
                "| take | primitive | frames | joint cm | Procrustes cm |"
            );
            let _ = writeln!(m, "|---|---|---:|---:|---:|");
            for t in &o.tests {
                let _ = writeln!(
                    m,
                    "| {} | {} | {} | {:.2} | {:.2} |",
                    file_name(&t.file),
                    t.activity,
                    t.frames.len(),
                    t.joint_cm,
                    t.procrustes_cm
                );
            }
            let _ = writeln!(m);
        }
        if !self.particles.is_empty() {
            let _ = writeln!(m, "## Particles against accuracy\n");
            let _ = writeln!(
                m,
                "Baseline takes (first {} frames each). Latent distance: from the best particle of the true activity's filter to the oracle's point.\n",
                self.settings.sweep_frames
            );
            let _ = writeln!(
                m,
                "| particles per primitive | frames | joint cm | latent distance | accuracy (a) |"
            );
            let _ = writeln!(m, "|---:|---:|---:|---:|---:|");
            for r in &self.particles {
                let _ = writeln!(
                    m,
                    "| {} | {} | {:.2} | {:.3} | {:.1}% |",
                    r.particles,
                    r.frames,
                    r.joint_cm,
                    r.latent_distance,
                    100.0 * r.accuracy_a
                );
            }
            let _ = writeln!(m);
        }
        if let Some(b) = self.conditions.first() {
            let _ = writeln!(m, "## Calibration (baseline)\n");
            calibration_table(&mut m, b);
            let _ = writeln!(m, "## Baseline confusion (frames)\n");
            confusion_table(&mut m, "The answer (motion model, online)", &b.confusion);
            confusion_table(
                &mut m,
                "Offline (motion model, whole sequence)",
                &b.confusion_offline,
            );
            confusion_table(&mut m, "Method (a), likelihood vote", &b.confusion_a);
            confusion_table(&mut m, "Method (b), progress vote", &b.confusion_b);
        }
        if let Some(g) = &self.given {
            let _ = writeln!(m, "## Given silhouettes\n");
            summary_table(&mut m, "input", std::slice::from_ref(g));
            confusion_table(&mut m, "Method (a)", &g.confusion_a);
        }
        if !self.weizmann.is_empty() {
            let _ = writeln!(m, "## Weizmann clips (real silhouettes)\n");
            let right = self
                .weizmann
                .iter()
                .filter(|c| c.correct == Some(true))
                .count();
            let judged = self.weizmann.iter().filter(|c| c.correct.is_some()).count();
            let right_off = self
                .weizmann
                .iter()
                .filter(|c| c.correct_offline == Some(true))
                .count();
            let _ = writeln!(
                m,
                "One-hand against two-hand waving: {right} of {judged} wave clips right online, {right_off} offline (most frequent answer after the first second, unknown left out).\n"
            );
            let _ = writeln!(
                m,
                "| clip | action | frames | most frequent online | its share | unknown online | offline | unknown offline | method (a) | hands | right |"
            );
            let _ = writeln!(m, "|---|---|---:|---|---:|---:|---|---:|---|---|---|");
            let yes = |c: Option<bool>| match c {
                Some(true) => "yes",
                Some(false) => "no",
                None => "-",
            };
            for c in &self.weizmann {
                let _ = writeln!(
                    m,
                    "| {} | {} | {} | {} | {:.0}% | {:.0}% | {} | {:.0}% | {} | {} | {} |",
                    c.file,
                    c.action,
                    c.frames,
                    c.recognized.as_deref().unwrap_or("none"),
                    100.0 * c.share,
                    100.0 * c.unknown_share,
                    c.recognized_offline.as_deref().unwrap_or("none"),
                    100.0 * c.unknown_share_offline,
                    c.recognized_a.as_deref().unwrap_or("none"),
                    c.hands.unwrap_or("-"),
                    yes(c.correct)
                );
            }
            let _ = writeln!(m);
        }
        if !self.unknown_sweep.is_empty() {
            let _ = writeln!(m, "## Unknown: the threshold swept\n");
            let _ = writeln!(
                m,
                "The motion model run again over the baseline runs' poses and fits. Distance: the RMS joint distance (share of the figure's height) at which \"unknown\" explains a pose as well as a primitive does; fit: the silhouette fit above which unknown gains. Accuracy on takes of the vocabulary; rejection: share of frames of takes without a primitive answered unknown.\n"
            );
            let _ = writeln!(
                m,
                "| distance | fit | frames | accuracy online | accuracy offline | frames without a primitive | rejection online | rejection offline |"
            );
            let _ = writeln!(m, "|---:|---:|---:|---:|---:|---:|---:|---:|");
            for r in &self.unknown_sweep {
                let _ = writeln!(
                    m,
                    "| {} | {} | {} | {} | {} | {} | {} | {} |",
                    r.distance.map_or("none".to_string(), |d| format!("{d}")),
                    r.fit.map_or("none".to_string(), |d| format!("{d}")),
                    r.in_vocabulary_frames,
                    pct(r.accuracy),
                    pct(r.accuracy_offline),
                    r.out_of_vocabulary_frames,
                    pct(r.rejection),
                    pct(r.rejection_offline)
                );
            }
            let _ = writeln!(m);
        }
        if let Some(w) = &self.switch {
            let _ = writeln!(m, "## Switches: a change of activity followed\n");
            let _ = writeln!(
                m,
                "Two baseline test takes of different activities played one after the other ({} s of each at most, the second cross-faded in over {} frames and moved to go on where the first ends). Delay: frames from the first frame of the second activity until the online answer is it and holds for {} frames; also from the frame the second take's motion begins (a joint or End Site {}% of the figure's height from where it started, relative to the figure's root). {}.\n",
                super::switch::PART_SECONDS,
                super::switch::BLEND_FRAMES,
                super::switch::HOLD_FRAMES,
                100.0 * super::switch::ONSET_SHARE,
                w.describe()
            );
            let _ = writeln!(
                m,
                "| from | to | switch frame | frames | delay | motion begins | delay from then |"
            );
            let _ = writeln!(m, "|---|---|---:|---:|---:|---:|---:|");
            let frames = |d: Option<usize>| d.map_or("never".to_string(), |d| d.to_string());
            for r in &self.switches {
                let _ = writeln!(
                    m,
                    "| {} | {} | {} | {} | {} | {} | {} |",
                    r.from,
                    r.to,
                    r.switch_frame,
                    r.frames,
                    frames(r.delay),
                    r.onset_frame.map_or("-".to_string(), |f| f.to_string()),
                    frames(r.delay_from_onset)
                );
            }
            let _ = writeln!(m);
        }
        for p in plots {
            let _ = writeln!(m, "![{p}]({p})\n");
        }
        let _ = writeln!(
            m,
            "Time: {:.1} s in all; {} frames tracked in {:.1} s (sequences in parallel).",
            self.timing.total_s, self.timing.tracked_frames, self.timing.tracking_s
        );
        m
    }
}

fn opt_s(s: Option<f64>) -> String {
    match s {
        Some(s) if s < 1.0 => format!("{:.1} ms", 1000.0 * s),
        Some(s) => format!("{s:.2} s"),
        None => "not measured".to_string(),
    }
}

fn file_name(path: &str) -> &str {
    std::path::Path::new(path)
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or(path)
}

/// `value` as indented JSON with a closing newline (a report's text).
pub(crate) fn pretty_json<T: Serialize>(value: &T) -> Result<String> {
    serde_json::to_string_pretty(value)
        .map_err(|e| Error::invalid(format!("report: {e}")))
        .map(|mut s| {
            s.push('\n');
            s
        })
}

/// A share as a percentage with one decimal, `-` for NaN.
pub(crate) fn pct(x: f64) -> String {
    if x.is_nan() {
        "-".to_string()
    } else {
        format!("{:.1}%", 100.0 * x)
    }
}

/// A weighted mean from its (sum, weight); NaN without weight.
fn weighted((sum, weight): (f64, f64)) -> f64 {
    if weight > 0.0 { sum / weight } else { f64::NAN }
}

fn summary_table(m: &mut String, what: &str, rows: &[Summary]) {
    let _ = writeln!(
        m,
        "| {what} | what | sequences | frames | online | offline | unknown (online) | accuracy (a) | accuracy (b) | sequences right (a) | sequences right (b) | joint cm | Procrustes cm | Procrustes cm, offline joints | hips off in image (of height) | hips within 5% | heading error deg |"
    );
    let _ = writeln!(
        m,
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for s in rows {
        let _ = writeln!(
            m,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.2} | {} | {} | {:.1} |",
            s.name,
            s.description,
            s.sequences,
            s.frames,
            pct(s.accuracy),
            pct(s.accuracy_offline),
            pct(s.unknown_share),
            pct(s.accuracy_a),
            pct(s.accuracy_b),
            pct(s.sequence_accuracy_a),
            pct(s.sequence_accuracy_b),
            s.joint_cm,
            s.procrustes_cm,
            s.procrustes_cm_offline,
            pct(s.hips_image_offset),
            pct(s.hips_within_5),
            s.heading_error_deg
        );
    }
    let _ = writeln!(m);
}

fn calibration_table(m: &mut String, s: &Summary) {
    let _ = writeln!(
        m,
        "Brier score (mean over frames of the squared distance between the probabilities, unknown included, and the truth; 0 is perfect, 2 the worst): online {:.3}, offline {:.3}. Expected calibration error: online {:.3}, offline {:.3}. Reliability: frames binned by the answer's probability, and how often the answer was right.\n",
        s.brier,
        s.brier_offline,
        s.calibration.expected_error(),
        s.calibration_offline.expected_error()
    );
    let _ = writeln!(
        m,
        "| probability | frames (online) | mean probability | right | frames (offline) | mean probability | right |"
    );
    let _ = writeln!(m, "|---|---:|---:|---:|---:|---:|---:|");
    for i in 0..CALIBRATION_BINS {
        let cell = |c: &Calibration| {
            let n = c.bin_frames[i];
            if n == 0 {
                "0 | - | -".to_string()
            } else {
                format!(
                    "{n} | {:.2} | {}",
                    c.bin_confidence[i] / n as f64,
                    pct(c.bin_right[i] as f64 / n as f64)
                )
            }
        };
        let _ = writeln!(
            m,
            "| {:.1}-{:.1} | {} | {} |",
            i as f64 / CALIBRATION_BINS as f64,
            (i + 1) as f64 / CALIBRATION_BINS as f64,
            cell(&s.calibration),
            cell(&s.calibration_offline)
        );
    }
    let _ = writeln!(m);
}

fn confusion_table(m: &mut String, title: &str, c: &Confusion) {
    let _ = writeln!(
        m,
        "{title}: rows are the truth, columns what was recognized.\n"
    );
    let _ = writeln!(m, "| truth | {} |", c.recognized.join(" | "));
    let _ = writeln!(m, "|---|{}", "---:|".repeat(c.recognized.len()));
    for (t, row) in c.truth.iter().zip(&c.counts) {
        let cells: Vec<String> = row.iter().map(|n| n.to_string()).collect();
        let _ = writeln!(m, "| {t} | {} |", cells.join(" | "));
    }
    let _ = writeln!(m);
}
