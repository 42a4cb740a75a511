//! Activity recognition from a bank of particle filters, by three methods:
//! (a) and (b) below, and (c), the motion model of [`phase`], which gives
//! the answer when the recognizer has one.
//!
//! Every frame, the tracker hands over each primitive's best log-likelihood
//! and its best particle's progress along its trajectory
//! ([`Observation`]), or nothing when no person is in view.
//!
//! - **Likelihood vote** ([`LikelihoodVote`], method (a) of the original):
//!   each primitive's best log-likelihood is low-pass filtered over time by
//!   an exponential moving average, `s <- s + alpha (l - s)` with
//!   `alpha = 1 - exp(-1 / time_constant)`; the filtered values are
//!   normalized across primitives, `p_k = exp(beta s_k - log_sum_exp(beta
//!   s))`, and the most probable primitive wins. Averaging log-likelihoods
//!   means averaging evidence: with `beta = 1` the probabilities are the
//!   primitives' likelihoods (geometric means over the recent frames)
//!   divided by their sum, as in the original.
//! - **Progress vote** ([`ProgressVote`], method (b), unfinished in the
//!   original): an activity is under way when its primitive's best particle
//!   moves steadily forward along its trajectory. Each primitive keeps a
//!   *run* of frames whose progress never drops more than `tolerance` below
//!   the run's maximum and never jumps forward by more than `max_step` (a
//!   jump is the filter relocking, not motion); a drop from near the end back
//!   to near the start that is a small step forward modulo 1 is a cyclic
//!   restart (waving again) and continues the run, with progress unwrapped
//!   (1.02 rather than 0.02). A frame where the primitive's likelihood is a
//!   negligible share of all primitives' (`min_share`) also ends its run:
//!   the motion model pushes every filter's particles forward, so progress
//!   alone would show activities the image does not support. The primitive
//!   is recognized while its run
//!   rose by at least `min_coverage` of the trajectory within the last
//!   `window` frames; among several, the largest rise wins.
//!
//! Ties go to the lowest primitive index in both methods, so decisions are
//! deterministic.

pub mod laterality;
pub mod phase;
pub mod reach;
pub mod rhythm;
pub mod root_motion;

use std::collections::VecDeque;

use crate::math::log_sum_exp;
use crate::{Error, Result};

/// What to do with the recognizers' memory on a frame with no person.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NoPerson {
    /// Forget everything: when the person returns, recognition starts afresh
    /// (they may be doing something else by then). The default.
    #[default]
    Reset,
    /// Keep the state as it was on the last frame with a person, and carry on
    /// from it when they return.
    Hold,
}

/// Parameters of the likelihood vote.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LikelihoodVoteConfig {
    /// Time constant of the moving average, in frames: a step change in the
    /// log-likelihood is 63% through after this many frames, and when two
    /// primitives' steady likelihoods swap, the decision follows after
    /// `ceil(time_constant * ln 2)` frames. 0 disables smoothing. Default 5
    /// (a decision follows a swap within 4 frames, 0.13 s at 30 fps).
    pub time_constant: f64,
    /// Gain `beta` on the smoothed log-likelihoods before normalizing
    /// (dimensionless). 1 normalizes likelihoods as they are; larger values
    /// sharpen the probabilities, without changing which primitive wins.
    /// Default 1.
    pub sharpness: f64,
}

impl Default for LikelihoodVoteConfig {
    fn default() -> Self {
        LikelihoodVoteConfig {
            time_constant: 5.0,
            sharpness: 1.0,
        }
    }
}

/// Parameters of the progress vote. Progress is in units of a whole
/// trajectory (0 at its start, 1 at its end).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProgressVoteConfig {
    /// Largest drop below the run's maximum that does not end the run.
    /// Default 0.1.
    pub tolerance: f64,
    /// Largest forward step between consecutive frames that continues the
    /// run. Default 0.2 (at 30 fps, a trajectory covered in under a
    /// quarter-second would look like a jump).
    pub max_step: f64,
    /// Rise within the window needed to recognize the activity. Default 0.6.
    pub min_coverage: f64,
    /// Frames over which the rise is measured; should exceed the time the
    /// activity takes to cover `min_coverage`. A stalled run stops being
    /// recognized after this many frames. Default 150 (5 s at 30 fps).
    pub window: usize,
    /// Smallest share of the frame's likelihood (the primitive's best
    /// likelihood over the sum of all primitives' best, dimensionless) that
    /// keeps a run going; below it the run ends. The motion model moves
    /// particles forward whether or not the image supports them, so without
    /// this a primitive that explains nothing still shows steady progress.
    /// 0 disables it. Default 0.05.
    pub min_share: f64,
}

impl Default for ProgressVoteConfig {
    fn default() -> Self {
        ProgressVoteConfig {
            tolerance: 0.1,
            max_step: 0.2,
            min_coverage: 0.6,
            window: 150,
            min_share: 0.05,
        }
    }
}

/// Parameters of the recognizers.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActivityConfig {
    /// Method (a).
    pub likelihood: LikelihoodVoteConfig,
    /// Method (b).
    pub progress: ProgressVoteConfig,
    /// Method (c), the motion model ([`phase`]).
    pub motion: phase::PhaseConfig,
    /// Frames with no person.
    pub no_person: NoPerson,
}

impl ActivityConfig {
    /// Checks every parameter.
    pub fn validate(&self) -> Result<()> {
        let l = &self.likelihood;
        let p = &self.progress;
        let checks = [
            (
                l.time_constant >= 0.0 && l.time_constant.is_finite(),
                "time_constant must be finite and >= 0",
            ),
            (
                l.sharpness > 0.0 && l.sharpness.is_finite(),
                "sharpness must be finite and > 0",
            ),
            (
                p.tolerance >= 0.0 && p.tolerance.is_finite(),
                "tolerance must be finite and >= 0",
            ),
            (
                p.max_step > 0.0 && p.max_step < 1.0,
                "max_step must be in (0, 1)",
            ),
            (
                p.min_coverage > 0.0 && p.min_coverage.is_finite(),
                "min_coverage must be finite and > 0",
            ),
            (p.window >= 2, "window must be at least 2 frames"),
            (
                (0.0..1.0).contains(&p.min_share),
                "min_share must be in [0, 1)",
            ),
        ];
        match checks.iter().find(|(ok, _)| !ok) {
            Some((_, what)) => Err(Error::invalid(format!("activity recognition: {what}"))),
            None => self.motion.validate(),
        }
    }
}

/// Method (a): low-pass filtered likelihoods, normalized into probabilities.
#[derive(Debug, Clone)]
pub struct LikelihoodVote {
    alpha: f64,
    sharpness: f64,
    smoothed: Vec<f64>,
    scaled: Vec<f64>,
    probabilities: Vec<f64>,
}

impl LikelihoodVote {
    /// A vote over `n` primitives.
    pub fn new(n: usize, config: LikelihoodVoteConfig) -> Self {
        let alpha = if config.time_constant > 0.0 {
            1.0 - (-1.0 / config.time_constant).exp()
        } else {
            1.0
        };
        LikelihoodVote {
            alpha,
            sharpness: config.sharpness,
            smoothed: vec![f64::NEG_INFINITY; n],
            scaled: vec![0.0; n],
            probabilities: vec![0.0; n],
        }
    }

    /// Feeds one frame's best log-likelihoods (one per primitive) and returns
    /// the winner, `None` when no primitive has a finite value yet. A
    /// non-finite value (a filter that found nothing) leaves that primitive's
    /// average as it was; a primitive's first finite value starts its average.
    pub fn update(&mut self, log_likelihoods: &[f64]) -> Option<usize> {
        debug_assert_eq!(log_likelihoods.len(), self.smoothed.len());
        for (s, &l) in self.smoothed.iter_mut().zip(log_likelihoods) {
            if !l.is_finite() {
                continue;
            }
            *s = if s.is_finite() {
                *s + self.alpha * (l - *s)
            } else {
                l
            };
        }
        self.normalize()
    }

    fn normalize(&mut self) -> Option<usize> {
        for (x, &s) in self.scaled.iter_mut().zip(&self.smoothed) {
            *x = self.sharpness * s;
        }
        let z = log_sum_exp(&self.scaled);
        if !z.is_finite() {
            self.probabilities.fill(0.0);
            return None;
        }
        for (p, &x) in self.probabilities.iter_mut().zip(&self.scaled) {
            *p = (x - z).exp();
        }
        argmax(&self.smoothed)
    }

    /// The current winner without feeding a frame.
    pub fn winner(&self) -> Option<usize> {
        if self.smoothed.iter().any(|s| s.is_finite()) {
            argmax(&self.smoothed)
        } else {
            None
        }
    }

    /// Probabilities of the last update (sum 1), all zero before any finite
    /// value or after [`clear`](Self::clear).
    pub fn probabilities(&self) -> &[f64] {
        &self.probabilities
    }

    /// The smoothed log-likelihoods (`-inf` for a primitive with none yet).
    pub fn smoothed(&self) -> &[f64] {
        &self.smoothed
    }

    /// Forgets all history.
    pub fn clear(&mut self) {
        self.smoothed.fill(f64::NEG_INFINITY);
        self.probabilities.fill(0.0);
    }
}

/// `log_sum_exp` over the finite values only (`-inf` if none).
fn log_sum_exp_finite(xs: &[f64]) -> f64 {
    let m = xs
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    if m == f64::NEG_INFINITY {
        return m;
    }
    m + xs
        .iter()
        .filter(|x| x.is_finite())
        .map(|&x| (x - m).exp())
        .sum::<f64>()
        .ln()
}

/// The first index of the largest finite value.
fn argmax(xs: &[f64]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, &x) in xs.iter().enumerate() {
        if x.is_finite() && best.is_none_or(|b| x > xs[b]) {
            best = Some(i);
        }
    }
    best
}

/// One primitive's current run of forward progress.
#[derive(Debug, Clone)]
struct Run {
    /// Unwrapped progress of the run's last `window` frames.
    recent: VecDeque<f64>,
    /// Largest unwrapped progress since the run began.
    max: f64,
    /// Whole cycles added by unwrapping.
    cycles: f64,
}

impl Run {
    fn restart(&mut self, p: f64) {
        self.recent.clear();
        self.cycles = 0.0;
        if p.is_finite() {
            self.recent.push_back(p);
            self.max = p;
        } else {
            self.max = f64::NEG_INFINITY;
        }
    }

    fn push(&mut self, p: f64, c: &ProgressVoteConfig) {
        let Some(&last) = self.recent.back() else {
            return self.restart(p);
        };
        if !p.is_finite() {
            return self.restart(p);
        }
        let plain = p + self.cycles;
        // A restart of a cycle: from near the end to near the start.
        let wrapped = plain + 1.0;
        let (u, cycles) = if plain < self.max - c.tolerance && wrapped - last <= c.max_step {
            (wrapped, self.cycles + 1.0)
        } else {
            (plain, self.cycles)
        };
        if u - last > c.max_step || u < self.max - c.tolerance {
            return self.restart(p);
        }
        self.cycles = cycles;
        if self.recent.len() == c.window {
            self.recent.pop_front();
        }
        self.recent.push_back(u);
        self.max = self.max.max(u);
    }

    /// Rise of the last value over the lowest in the window.
    fn rise(&self) -> f64 {
        match self.recent.back() {
            Some(&last) => last - self.recent.iter().copied().fold(f64::INFINITY, f64::min),
            None => 0.0,
        }
    }
}

/// Method (b): recognition by steady progress along a trajectory.
#[derive(Debug, Clone)]
pub struct ProgressVote {
    config: ProgressVoteConfig,
    runs: Vec<Run>,
}

impl ProgressVote {
    /// A vote over `n` primitives.
    pub fn new(n: usize, config: ProgressVoteConfig) -> Self {
        let run = Run {
            recent: VecDeque::with_capacity(config.window),
            max: f64::NEG_INFINITY,
            cycles: 0.0,
        };
        ProgressVote {
            config,
            runs: vec![run; n],
        }
    }

    /// Feeds one frame's best-particle progress (one per primitive, 0..1;
    /// NaN ends that primitive's run) with the same frame's best
    /// log-likelihoods (for `min_share`), and returns the recognized
    /// primitive, if any.
    pub fn update(&mut self, progress: &[f64], log_likelihoods: &[f64]) -> Option<usize> {
        debug_assert_eq!(progress.len(), self.runs.len());
        debug_assert_eq!(log_likelihoods.len(), self.runs.len());
        let total = log_sum_exp_finite(log_likelihoods);
        for ((r, &p), &l) in self.runs.iter_mut().zip(progress).zip(log_likelihoods) {
            let share = if l.is_finite() {
                (l - total).exp()
            } else {
                0.0
            };
            if share < self.config.min_share {
                r.restart(f64::NAN);
            } else {
                r.push(p, &self.config);
            }
        }
        self.winner()
    }

    /// The recognized primitive, without feeding a frame: the one whose run
    /// rose most within the window, if that is at least `min_coverage`.
    pub fn winner(&self) -> Option<usize> {
        let mut best: Option<(usize, f64)> = None;
        for (k, r) in self.runs.iter().enumerate() {
            let rise = r.rise();
            // A hair below the threshold still counts: rises are differences
            // of sums and lose the last bits.
            if rise >= self.config.min_coverage - 1e-12 && best.is_none_or(|(_, b)| rise > b) {
                best = Some((k, rise));
            }
        }
        best.map(|(k, _)| k)
    }

    /// Primitive `k`'s rise within the window, in trajectories (above 1 when
    /// a cyclic activity went round more than once).
    ///
    /// # Panics
    /// If `k` is not a primitive index.
    pub fn rise(&self, k: usize) -> f64 {
        self.runs[k].rise()
    }

    /// Ends every run.
    pub fn clear(&mut self) {
        for r in &mut self.runs {
            r.restart(f64::NAN);
        }
    }
}

/// One frame's evidence about each primitive, in primitive order.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// Best log-likelihood of each primitive's filter.
    pub log_likelihoods: &'a [f64],
    /// Progress (0..1) of each filter's best particle.
    pub progress: &'a [f64],
    /// The tracked pose's features for the motion model
    /// ([`phase::PhaseModel::features`]); `None` leaves the model out.
    pub pose_features: Option<&'a [f64]>,
}

/// The methods' decisions for one frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ActivityFrame {
    /// The answer: the motion model's decision (method (c)) where the
    /// recognizer has one, else method (a)'s; `None` on a frame with no
    /// person, and with the motion model when it finds the motion unknown.
    pub activity: Option<usize>,
    /// The answer's probabilities per primitive: the motion model's
    /// posterior (summing to 1 - `unknown`), else method (a)'s. On a frame
    /// with no person: all zero under [`NoPerson::Reset`], the last ones
    /// under [`NoPerson::Hold`].
    pub probabilities: Vec<f64>,
    /// The motion model's probability that no primitive explains the
    /// motion (0 without the model or its unknown state).
    pub unknown: f64,
    /// Method (a)'s winner; `None` with no person.
    pub likelihood_activity: Option<usize>,
    /// Method (a)'s probabilities per primitive (sum 1).
    pub likelihood_probabilities: Vec<f64>,
    /// The progress observed this frame per primitive (NaN with no person).
    pub progress: Vec<f64>,
    /// Method (b)'s recognized primitive, if any; `None` with no person.
    pub progress_activity: Option<usize>,
}

/// Runs the methods frame by frame.
#[derive(Debug, Clone)]
pub struct ActivityRecognizer {
    config: ActivityConfig,
    likelihood: LikelihoodVote,
    progress: ProgressVote,
    motion: Option<(std::sync::Arc<phase::PhaseModel>, phase::PhaseFilter)>,
    frame: ActivityFrame,
}

impl ActivityRecognizer {
    /// A recognizer over `n` primitives.
    pub fn new(n: usize, config: ActivityConfig) -> Result<Self> {
        config.validate()?;
        if n == 0 {
            return Err(Error::invalid("activity recognition: no primitives"));
        }
        Ok(ActivityRecognizer {
            config,
            likelihood: LikelihoodVote::new(n, config.likelihood),
            progress: ProgressVote::new(n, config.progress),
            motion: None,
            frame: ActivityFrame {
                activity: None,
                probabilities: vec![0.0; n],
                unknown: 0.0,
                likelihood_activity: None,
                likelihood_probabilities: vec![0.0; n],
                progress: vec![f64::NAN; n],
                progress_activity: None,
            },
        })
    }

    /// Adds the motion model (method (c)), which then gives the answer.
    pub fn with_motion_model(mut self, model: std::sync::Arc<phase::PhaseModel>) -> Result<Self> {
        if model.primitives() != self.frame.progress.len() {
            return Err(Error::invalid(format!(
                "activity recognition: a motion model of {} primitives for {}",
                model.primitives(),
                self.frame.progress.len()
            )));
        }
        self.motion = Some((model, phase::PhaseFilter::new()));
        Ok(self)
    }

    /// The motion model, if any.
    pub fn motion_model(&self) -> Option<&std::sync::Arc<phase::PhaseModel>> {
        self.motion.as_ref().map(|(m, _)| m)
    }

    /// Feeds one frame (`None`: no person) and returns both decisions.
    pub fn update(&mut self, observation: Option<Observation<'_>>) -> Result<&ActivityFrame> {
        let n = self.frame.progress.len();
        let f = &mut self.frame;
        match observation {
            Some(o) => {
                if o.log_likelihoods.len() != n || o.progress.len() != n {
                    return Err(Error::invalid(format!(
                        "activity recognition: {} likelihoods and {} progress values for {n} primitives",
                        o.log_likelihoods.len(),
                        o.progress.len()
                    )));
                }
                f.likelihood_activity = self.likelihood.update(o.log_likelihoods);
                f.progress_activity = self.progress.update(o.progress, o.log_likelihoods);
                f.progress.copy_from_slice(o.progress);
                f.likelihood_probabilities
                    .copy_from_slice(self.likelihood.probabilities());
                match (&mut self.motion, o.pose_features) {
                    (Some((model, filter)), Some(x)) => {
                        if x.len() != model.feature_dim() {
                            return Err(Error::invalid(format!(
                                "activity recognition: {} pose features for a motion model of {}",
                                x.len(),
                                model.feature_dim()
                            )));
                        }
                        let p = filter.update(model, x);
                        f.activity = p.decision();
                        f.probabilities.copy_from_slice(&p.primitives);
                        f.unknown = p.unknown;
                    }
                    _ => {
                        f.activity = f.likelihood_activity;
                        f.probabilities
                            .copy_from_slice(self.likelihood.probabilities());
                        f.unknown = 0.0;
                    }
                }
            }
            None => {
                if self.config.no_person == NoPerson::Reset {
                    self.likelihood.clear();
                    self.progress.clear();
                    if let Some((_, filter)) = &mut self.motion {
                        filter.clear();
                    }
                    f.probabilities.fill(0.0);
                    f.unknown = 0.0;
                }
                f.activity = None;
                f.likelihood_activity = None;
                f.progress_activity = None;
                f.progress.fill(f64::NAN);
                f.likelihood_probabilities
                    .copy_from_slice(self.likelihood.probabilities());
            }
        }
        Ok(&self.frame)
    }

    /// The likelihood vote, for its smoothed values.
    pub fn likelihood_vote(&self) -> &LikelihoodVote {
        &self.likelihood
    }

    /// The progress vote, for its rises.
    pub fn progress_vote(&self) -> &ProgressVote {
        &self.progress
    }
}

#[cfg(test)]
mod tests;
