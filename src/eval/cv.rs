//! Leave-one-style-out evaluation (`primtrack eval --cv styles`): for each
//! style, primitives learned from every other style are tested on that
//! style; the takes named held out are never learned from. A last split
//! learns from every style (held-out takes still left out) and tests on the
//! held-out takes, with the `--also` takes and the Weizmann clips.
//!
//! The style is the file name's second `_` field (`normal` in
//! `wave-left-hand_normal_008.bvh`). A style's split is tested on its
//! held-out takes when it has any, else on all its takes.

use super::report::{EvalReport, Summary, pct, pretty_json};
use super::{EvalConfig, evaluate};
use crate::datasets::{activity_of, style_of};
use crate::error::{Error, Result};
use crate::primitives::{LearnConfig, Take, learn_set};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Marker in a cross-validation `report.json`.
pub const CV_REPORT_KIND: &str = "primtrack-eval-cv";

/// What to cross-validate.
#[derive(Debug, Clone)]
pub struct CvConfig {
    /// Every take of the vocabulary, in every style.
    pub takes: Vec<PathBuf>,
    /// Takes never learned from (also listed in `takes` or not).
    pub held_out: Vec<PathBuf>,
    /// How primitives are learned in every split.
    pub learn: LearnConfig,
}

/// One split: what it learned from, what it tested, and its report.
#[derive(Debug, Clone, Serialize)]
pub struct CvSplit {
    /// The held-out style, or `held-out` for the split of held-out takes.
    pub name: String,
    /// The takes learned from.
    pub learned_from: Vec<String>,
    /// The takes tested.
    pub tested: Vec<String>,
    /// The evaluation of that split.
    pub report: EvalReport,
}

/// Every split's figures.
#[derive(Debug, Clone, Serialize)]
pub struct CvReport {
    /// Always [`CV_REPORT_KIND`].
    pub kind: &'static str,
    /// The style splits, then the held-out split.
    pub splits: Vec<CvSplit>,
    /// Mean over the style splits of their online accuracy.
    pub mean_style_accuracy: f64,
    /// Mean over the style splits of their offline accuracy.
    pub mean_style_accuracy_offline: f64,
}

fn same_file(a: &Path, b: &Path) -> bool {
    a == b
        || a.canonicalize()
            .ok()
            .zip(b.canonicalize().ok())
            .is_some_and(|(x, y)| x == y)
}

/// Runs every split; `log` hears what stage it is at.
pub fn evaluate_cv(
    cv: &CvConfig,
    cfg: &EvalConfig,
    log: &(dyn Fn(&str) + Sync),
) -> Result<CvReport> {
    let held = |p: &Path| cv.held_out.iter().any(|h| same_file(h, p));
    let mut all: Vec<PathBuf> = cv.takes.clone();
    for h in &cv.held_out {
        if !all.iter().any(|p| same_file(p, h)) {
            all.push(h.clone());
        }
    }
    let mut styles: Vec<String> = Vec::new();
    for p in &all {
        let s = style_of(p);
        if s.is_empty() {
            return Err(Error::invalid(format!(
                "{}: no style in the file name (expected activity_style_take.bvh)",
                p.display()
            )));
        }
        if !styles.contains(&s) {
            styles.push(s);
        }
    }
    if styles.len() < 2 {
        return Err(Error::invalid(
            "--cv styles needs takes of at least two styles",
        ));
    }
    let read = |p: &PathBuf| -> Result<Take> {
        Ok(Take {
            activity: activity_of(p),
            source: p.display().to_string(),
            bvh: crate::bvh::read(p)?,
        })
    };
    let takes: Vec<Take> = crate::parallel::par_map(&all, read)?;
    let learn = |train: &[&Take]| -> Result<crate::primitives::PrimitiveSet> {
        let owned: Vec<Take> = train.iter().map(|t| (*t).clone()).collect();
        learn_set(&owned, &cv.learn)
    };
    let mut splits = Vec::new();
    let baseline_only = EvalConfig {
        tests: Vec::new(),
        also: Vec::new(),
        conditions: Vec::new(),
        oracle: false,
        sweep: Vec::new(),
        weizmann: None,
        given: None,
        ..cfg.clone()
    };
    for style in &styles {
        let mine = |p: &Path| style_of(p) == *style;
        let has_held = all.iter().any(|p| mine(p) && held(p));
        let train: Vec<&Take> = all
            .iter()
            .zip(&takes)
            .filter(|(p, _)| !mine(p) && !held(p))
            .map(|(_, t)| t)
            .collect();
        let test: Vec<PathBuf> = all
            .iter()
            .filter(|p| mine(p) && (!has_held || held(p)))
            .cloned()
            .collect();
        log(&format!(
            "split {style}: learning from {} takes, testing {}",
            train.len(),
            test.len()
        ));
        let set = learn(&train)?;
        let split_cfg = EvalConfig {
            tests: test.clone(),
            ..baseline_only.clone()
        };
        let report = evaluate(&set, &split_cfg, log)?;
        splits.push(CvSplit {
            name: style.clone(),
            learned_from: train.iter().map(|t| t.source.clone()).collect(),
            tested: test.iter().map(|p| p.display().to_string()).collect(),
            report,
        });
    }
    let style_splits = splits.len();
    if !cv.held_out.is_empty() {
        let train: Vec<&Take> = all
            .iter()
            .zip(&takes)
            .filter(|(p, _)| !held(p))
            .map(|(_, t)| t)
            .collect();
        log(&format!(
            "split held-out: learning from {} takes, testing {}",
            train.len(),
            cv.held_out.len()
        ));
        let set = learn(&train)?;
        let split_cfg = EvalConfig {
            tests: cv.held_out.clone(),
            ..cfg.clone()
        };
        let report = evaluate(&set, &split_cfg, log)?;
        splits.push(CvSplit {
            name: "held-out".to_string(),
            learned_from: train.iter().map(|t| t.source.clone()).collect(),
            tested: cv
                .held_out
                .iter()
                .map(|p| p.display().to_string())
                .collect(),
            report,
        });
    }
    let mean = |f: fn(&Summary) -> f64| {
        let v: Vec<f64> = splits[..style_splits]
            .iter()
            .filter_map(|s| s.report.conditions.first().map(f))
            .collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    Ok(CvReport {
        kind: CV_REPORT_KIND,
        mean_style_accuracy: mean(|s| s.accuracy),
        mean_style_accuracy_offline: mean(|s| s.accuracy_offline),
        splits,
    })
}

impl CvReport {
    /// `report.json`'s text.
    pub fn to_json(&self) -> Result<String> {
        pretty_json(self)
    }

    /// A few lines for the terminal.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        for sp in &self.splits {
            if let Some(b) = sp.report.conditions.first() {
                let _ = writeln!(
                    s,
                    "{}: online {}, offline {}, method (a) {}, Procrustes {:.2} cm ({:.2} offline), {} frames{}",
                    sp.name,
                    pct(b.accuracy),
                    pct(b.accuracy_offline),
                    pct(b.accuracy_a),
                    b.procrustes_cm,
                    b.procrustes_cm_offline,
                    b.frames,
                    sp.report
                        .switch
                        .as_ref()
                        .map_or(String::new(), |w| format!("; switches: {}", w.describe()))
                );
            }
        }
        let _ = write!(
            s,
            "mean over held-out styles: online {}, offline {}",
            pct(self.mean_style_accuracy),
            pct(self.mean_style_accuracy_offline)
        );
        s
    }

    /// `report.md`'s text: the split table, per activity and split, and each
    /// split's own report.
    pub fn markdown(&self) -> String {
        let mut m = String::from("# primtrack leave-one-style-out evaluation\n\n");
        let _ = writeln!(
            m,
            "Each style's split learns from every other style (held-out takes left out) and tests on that style (its held-out takes where it has any). Figures leave out each take's first second. Online: the tracker's `activity` (frames up to now); offline: `activity_offline` (whole sequence). Mean over the style splits: online {}, offline {}.\n",
            pct(self.mean_style_accuracy),
            pct(self.mean_style_accuracy_offline)
        );
        let _ = writeln!(
            m,
            "| split | learned from | sequences | frames | online | offline | method (a) | method (b) | joint cm | Procrustes cm | Procrustes cm, offline joints | switches followed in 10 frames | switch delay, median / longest | from the motion's start: in 10 frames, median |"
        );
        let _ = writeln!(
            m,
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
        );
        for sp in &self.splits {
            if let Some(b) = sp.report.conditions.first() {
                let _ = writeln!(
                    m,
                    "| {} | {} takes | {} | {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.2} | {} | {} | {} |",
                    sp.name,
                    sp.learned_from.len(),
                    b.sequences,
                    b.frames,
                    pct(b.accuracy),
                    pct(b.accuracy_offline),
                    pct(b.accuracy_a),
                    pct(b.accuracy_b),
                    b.joint_cm,
                    b.procrustes_cm,
                    b.procrustes_cm_offline,
                    sp.report
                        .switch
                        .as_ref()
                        .map_or("-".to_string(), |w| format!("{} of {}", w.within, w.pairs)),
                    sp.report
                        .switch
                        .as_ref()
                        .map_or("-".to_string(), |w| format!(
                            "{} / {}",
                            w.median.map_or("-".to_string(), |x| format!("{x}")),
                            w.max.map_or("-".to_string(), |x| x.to_string())
                        )),
                    sp.report
                        .switch
                        .as_ref()
                        .map_or("-".to_string(), |w| format!(
                            "{} of {}, {}",
                            w.within_from_onset,
                            w.pairs,
                            w.median_from_onset
                                .map_or("-".to_string(), |x| format!("{x}"))
                        ))
                );
            }
        }
        let _ = writeln!(m);
        let _ = writeln!(m, "## Per activity (online / offline / method (a))\n");
        let mut acts: Vec<String> = Vec::new();
        for sp in &self.splits {
            for a in &sp.report.activities {
                if !acts.contains(&a.name) {
                    acts.push(a.name.clone());
                }
            }
        }
        let names: Vec<&str> = self.splits.iter().map(|s| s.name.as_str()).collect();
        let _ = writeln!(m, "| activity | {} |", names.join(" | "));
        let _ = writeln!(m, "|---|{}", "---:|".repeat(names.len()));
        for a in &acts {
            let cells: Vec<String> = self
                .splits
                .iter()
                .map(|sp| {
                    sp.report
                        .activities
                        .iter()
                        .find(|s| &s.name == a)
                        .map(|s| {
                            format!(
                                "{} / {} / {}",
                                pct(s.accuracy),
                                pct(s.accuracy_offline),
                                pct(s.accuracy_a)
                            )
                        })
                        .unwrap_or_else(|| "-".to_string())
                })
                .collect();
            let _ = writeln!(m, "| {a} | {} |", cells.join(" | "));
        }
        let _ = writeln!(m);
        for sp in &self.splits {
            let _ = writeln!(m, "## Split {}\n", sp.name);
            let body = sp.report.markdown(&[]);
            // Each split's report, its headings one level down.
            for line in body.lines().skip(1) {
                if line.starts_with('#') {
                    let _ = writeln!(m, "#{line}");
                } else {
                    let _ = writeln!(m, "{line}");
                }
            }
        }
        m
    }

    /// Writes `report.json` and `report.md` into the folder `out`, whole
    /// or not at all; `replace` as for [`crate::fsio::AtomicDir`].
    pub fn write(&self, out: &Path, replace: bool) -> Result<()> {
        let staged = crate::fsio::AtomicDir::create(out, "eval", replace)?;
        let dir = staged.path();
        crate::fsio::write_atomic(&dir.join("report.json"), self.to_json()?.as_bytes())?;
        crate::fsio::write_atomic(&dir.join("report.md"), self.markdown().as_bytes())?;
        staged.commit()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::parametric::{Activity, take};

    /// Two activities in three styles (takes with their own seeds), on disk.
    fn takes(dir: &Path) -> Vec<PathBuf> {
        let mut out = Vec::new();
        for (s, style) in ["calm", "brisk", "slow"].iter().enumerate() {
            for a in [Activity::WaveLeftHand, Activity::RaiseArms] {
                for t in 0..2u64 {
                    let p = dir.join(format!("{}_{style}_{t:03}.bvh", a.name()));
                    crate::bvh::write(&take(a, t, 1.5, 11 + s as u64).unwrap(), &p).unwrap();
                    out.push(p);
                }
            }
        }
        out
    }

    #[test]
    fn every_style_is_tested_by_primitives_that_never_saw_it() {
        let tmp = tempfile::tempdir().unwrap();
        let all = takes(tmp.path());
        let held: Vec<PathBuf> = all
            .iter()
            .filter(|p| p.to_string_lossy().contains("calm_001"))
            .cloned()
            .collect();
        let cv = CvConfig {
            takes: all.clone(),
            held_out: held.clone(),
            learn: LearnConfig::default(),
        };
        let mut cfg = EvalConfig {
            size: (64, 48),
            ..EvalConfig::default()
        };
        cfg.conditions.clear();
        cfg.oracle = false;
        cfg.sweep.clear();
        cfg.tracker.filter.particles = 4;
        let r = evaluate_cv(&cv, &cfg, &|_| {}).unwrap();
        let names: Vec<&str> = r.splits.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["calm", "brisk", "slow", "held-out"]);
        for sp in &r.splits {
            let is_held = |f: &String| held.iter().any(|h| h.display().to_string() == *f);
            assert!(!sp.learned_from.iter().any(is_held), "{}", sp.name);
            if sp.name == "held-out" {
                assert_eq!(sp.tested.len(), held.len());
                assert_eq!(sp.learned_from.len(), all.len() - held.len());
                continue;
            }
            assert!(
                sp.learned_from
                    .iter()
                    .all(|f| style_of(Path::new(f)) != sp.name)
            );
            assert!(sp.tested.iter().all(|f| style_of(Path::new(f)) == sp.name));
            // A style with held-out takes is tested on those only.
            let expected = if sp.name == "calm" { held.len() } else { 4 };
            assert_eq!(sp.tested.len(), expected, "{}", sp.name);
            assert_eq!(
                sp.learned_from.len(),
                8 - (sp.name != "calm") as usize * held.len(),
                "{}",
                sp.name
            );
            let b = &sp.report.conditions[0];
            assert_eq!(b.sequences, sp.tested.len());
            for v in [b.accuracy, b.accuracy_offline, b.accuracy_a] {
                assert!((0.0..=1.0).contains(&v), "{v}");
            }
        }
        let mean: f64 = r.splits[..3]
            .iter()
            .map(|s| s.report.conditions[0].accuracy)
            .sum::<f64>()
            / 3.0;
        assert!((r.mean_style_accuracy - mean).abs() < 1e-12);
        assert!(r.markdown().contains("| brisk |"));
    }

    #[test]
    fn styles_come_from_the_file_name() {
        assert_eq!(
            style_of(Path::new("a/wave-left-hand_elderly_002.bvh")),
            "elderly"
        );
        assert_eq!(style_of(Path::new("walk.bvh")), "");
    }
}
