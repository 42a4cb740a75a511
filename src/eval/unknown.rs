//! The unknown threshold swept: the motion model run again, at each
//! [`DISTANCES`] value of [`PhaseConfig::unknown_distance`] and without an
//! unknown state, over the pose features the baseline runs recorded; how
//! often takes of the vocabulary are still recognized, and how often takes
//! of activities without a primitive are answered unknown.

use crate::activity::phase::{PhaseConfig, PhaseModel, Posterior, smooth_with_online};
use crate::error::Result;
use crate::primitives::PrimitiveSet;
use serde::Serialize;

/// The unknown distances swept (shares of the figure's height), at the
/// configured fit threshold.
pub const DISTANCES: [f64; 4] = [0.06, 0.08, 0.12, 0.2];

/// The fit thresholds swept ([`PhaseConfig::unknown_fit`]), at the
/// configured distance.
pub const FITS: [f64; 8] = [0.001, 0.002, 0.003, 0.004, 0.005, 0.006, 0.008, 0.012];

/// What a baseline run recorded for the sweep.
#[derive(Debug, Clone)]
pub struct Recorded {
    /// True activity per frame.
    pub truth: Vec<String>,
    /// The motion model's features per frame (`None`: nobody).
    pub features: Vec<Option<Vec<f64>>>,
    /// Frames left out at the start.
    pub warmup: usize,
    /// Frames per second.
    pub fps: f64,
    /// The primitives' laterality balances the tracker's motion model had
    /// ([`crate::tracker::Tracker::balances`]); empty: the model's own.
    pub balances: Vec<Vec<f64>>,
}

/// One setting of the thresholds.
#[derive(Debug, Clone, Serialize)]
pub struct UnknownRow {
    /// The unknown distance; `None`: no unknown state.
    pub distance: Option<f64>,
    /// The fit threshold; `None`: the fit is not used.
    pub fit: Option<f64>,
    /// Scored frames of activities with a primitive.
    pub in_vocabulary_frames: usize,
    /// Their accuracy, online.
    pub accuracy: f64,
    /// Their accuracy, offline.
    pub accuracy_offline: f64,
    /// Scored frames of activities without a primitive.
    pub out_of_vocabulary_frames: usize,
    /// Their share answered unknown, online.
    pub rejection: f64,
    /// Their share answered unknown, offline.
    pub rejection_offline: f64,
}

/// Right answers per sequence: (in-vocabulary frames, right online, right
/// offline, out-of-vocabulary frames, unknown online, unknown offline).
type Tally = [usize; 6];

fn tally(model: &PhaseModel, names: &[String], r: &Recorded) -> Tally {
    let frames: Vec<Option<&[f64]>> = r.features.iter().map(|x| x.as_deref()).collect();
    let (online, offline) = smooth_with_online(model, &frames);
    let decide = |p: Vec<Posterior>| -> Vec<Option<usize>> {
        p.iter()
            .zip(&frames)
            .map(|(p, x)| x.and(p.decision()))
            .collect()
    };
    let (online, offline) = (decide(online), decide(offline));
    let mut t = [0usize; 6];
    for i in r.warmup..r.truth.len() {
        match names.iter().position(|n| *n == r.truth[i]) {
            Some(k) => {
                t[0] += 1;
                t[1] += (online[i] == Some(k)) as usize;
                t[2] += (offline[i] == Some(k)) as usize;
            }
            None => {
                t[3] += 1;
                t[4] += online[i].is_none() as usize;
                t[5] += offline[i].is_none() as usize;
            }
        }
    }
    t
}

/// Sweeps the unknown distance over `runs`, with the rest of `config`.
pub fn sweep(
    set: &PrimitiveSet,
    config: &PhaseConfig,
    runs: &[Recorded],
) -> Result<Vec<UnknownRow>> {
    let names: Vec<String> = set
        .primitives
        .iter()
        .map(|p| p.activity().to_string())
        .collect();
    let mut values: Vec<(Option<f64>, Option<f64>)> = DISTANCES
        .iter()
        .map(|&d| (Some(d), config.unknown_fit))
        .collect();
    values.extend(FITS.iter().map(|&f| (config.unknown_distance, Some(f))));
    values.push((config.unknown_distance, None));
    values.push((None, None));
    // One model per frame rate and set of balances the runs had (each
    // camera gives its own balances), built once: the settings swept only
    // change how the unknown state scores.
    let mut keys: Vec<(f64, &[Vec<f64>])> = Vec::new();
    for r in runs {
        if !keys
            .iter()
            .any(|(f, b)| *f == r.fps && *b == r.balances.as_slice())
        {
            keys.push((r.fps, &r.balances));
        }
    }
    let mut models: Vec<(f64, &[Vec<f64>], PhaseModel)> =
        crate::parallel::par_map(&keys, |&(f, b)| {
            let c = PhaseConfig { fps: f, ..*config };
            let mut m = crate::tracker::motion_model(set, &c)?;
            if !b.is_empty() {
                m.set_balances(b.to_vec())?;
            }
            Ok((f, b, m))
        })?;
    let mut rows = Vec::with_capacity(values.len());
    for (distance, fit) in values {
        for (_, _, m) in &mut models {
            m.set_unknown(distance, fit)?;
        }
        let tallies = crate::parallel::par_map(runs, |r| {
            let m = models
                .iter()
                .find(|(f, b, _)| *f == r.fps && *b == r.balances.as_slice())
                .map(|(_, _, m)| m)
                .ok_or_else(|| crate::error::Error::invalid("no model for this run"))?;
            Ok(tally(m, &names, r))
        })?;
        let mut t = [0usize; 6];
        for x in &tallies {
            for (a, b) in t.iter_mut().zip(x) {
                *a += b;
            }
        }
        let ratio = |a: usize, b: usize| if b > 0 { a as f64 / b as f64 } else { f64::NAN };
        rows.push(UnknownRow {
            distance,
            fit,
            in_vocabulary_frames: t[0],
            accuracy: ratio(t[1], t[0]),
            accuracy_offline: ratio(t[2], t[0]),
            out_of_vocabulary_frames: t[3],
            rejection: ratio(t[4], t[3]),
            rejection_offline: ratio(t[5], t[3]),
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::parametric::{Activity, take};
    use crate::kinematics::forward_kinematics;
    use crate::primitives::{LearnConfig, learn_set};

    #[test]
    fn without_an_unknown_state_nothing_is_rejected_and_a_tiny_distance_rejects_all() {
        let acts = [Activity::WaveLeftHand, Activity::RaiseArms];
        let takes = crate::fixtures::parametric::learning_takes(&acts, 2, 3.0, 5).unwrap();
        let set = learn_set(&takes, &LearnConfig::default()).unwrap();
        let model = crate::tracker::motion_model(&set, &PhaseConfig::default()).unwrap();
        let sk = set.skeleton().unwrap();
        // A take of a third activity, and one of the vocabulary.
        let record = |a: Activity, truth: &str| {
            let bvh = take(a, 9, 2.0, 5).unwrap();
            let features: Vec<Option<Vec<f64>>> = bvh
                .motion
                .frames()
                .map(|f| {
                    let mut x = Vec::new();
                    model.features(
                        &forward_kinematics(sk, f),
                        crate::activity::phase::Cues::NONE,
                        &mut x,
                    );
                    Some(x)
                })
                .collect();
            Recorded {
                truth: vec![truth.to_string(); features.len()],
                features,
                warmup: 10,
                fps: 30.0,
                balances: Vec::new(),
            }
        };
        let runs = [
            record(Activity::ArmCircles, "arm-circles"),
            record(Activity::WaveLeftHand, "wave-left-hand"),
        ];
        let rows = sweep(&set, &PhaseConfig::default(), &runs).unwrap();
        assert_eq!(rows.len(), DISTANCES.len() + FITS.len() + 2);
        let none = rows.iter().find(|r| r.distance.is_none()).unwrap();
        assert_eq!(none.rejection, 0.0);
        assert_eq!(none.rejection_offline, 0.0);
        assert_eq!(none.out_of_vocabulary_frames, 50);
        assert_eq!(none.in_vocabulary_frames, 50);
        let tiny = PhaseConfig {
            unknown_distance: Some(1e-4),
            ..Default::default()
        };
        let names: Vec<String> = set
            .primitives
            .iter()
            .map(|p| p.activity().to_string())
            .collect();
        let m = crate::tracker::motion_model(&set, &tiny).unwrap();
        for r in &runs {
            let t = tally(&m, &names, r);
            assert_eq!(t[4], t[3]);
            assert_eq!(t[5], t[3]);
            assert_eq!(t[1] + t[2], 0);
        }
    }
}
