//! Decisions of both methods on synthetic likelihood and progress sequences.

use super::*;
use crate::rng::stream;
use rand::RngExt;

fn recognizer(n: usize, config: ActivityConfig) -> ActivityRecognizer {
    ActivityRecognizer::new(n, config).unwrap()
}

fn obs<'a>(l: &'a [f64], p: &'a [f64]) -> Option<Observation<'a>> {
    Some(Observation {
        log_likelihoods: l,
        progress: p,
        pose_features: None,
    })
}

#[test]
fn config_is_validated() {
    let bad = [
        ActivityConfig {
            likelihood: LikelihoodVoteConfig {
                time_constant: -1.0,
                ..Default::default()
            },
            ..Default::default()
        },
        ActivityConfig {
            likelihood: LikelihoodVoteConfig {
                sharpness: 0.0,
                ..Default::default()
            },
            ..Default::default()
        },
        ActivityConfig {
            progress: ProgressVoteConfig {
                max_step: 1.0,
                ..Default::default()
            },
            ..Default::default()
        },
        ActivityConfig {
            progress: ProgressVoteConfig {
                window: 1,
                ..Default::default()
            },
            ..Default::default()
        },
        ActivityConfig {
            progress: ProgressVoteConfig {
                min_coverage: f64::NAN,
                ..Default::default()
            },
            ..Default::default()
        },
        ActivityConfig {
            progress: ProgressVoteConfig {
                min_share: 1.0,
                ..Default::default()
            },
            ..Default::default()
        },
    ];
    for c in bad {
        assert!(ActivityRecognizer::new(2, c).is_err(), "{c:?}");
    }
    assert!(ActivityRecognizer::new(0, ActivityConfig::default()).is_err());
    let mut r = recognizer(2, ActivityConfig::default());
    assert!(r.update(obs(&[0.0], &[0.0, 0.0])).is_err());
}

/// Two primitives whose log-likelihoods swap: the decision follows after
/// exactly ceil(tau ln 2) frames (the averages cross at half-way), well
/// inside a second at 30 fps.
#[test]
fn likelihood_decision_follows_a_swap_after_the_predicted_delay() {
    let delay = |tau: f64| {
        let config = ActivityConfig {
            likelihood: LikelihoodVoteConfig {
                time_constant: tau,
                ..Default::default()
            },
            ..Default::default()
        };
        let mut r = recognizer(2, config);
        let p = [0.5, 0.5];
        for _ in 0..50 {
            assert_eq!(r.update(obs(&[-1.0, -3.0], &p)).unwrap().activity, Some(0));
        }
        let switched = (1..=60)
            .find(|_| r.update(obs(&[-3.0, -1.0], &p)).unwrap().activity == Some(1))
            .unwrap_or_else(|| panic!("tau {tau}: no switch within 60 frames"));
        // And it stays switched.
        for _ in 0..10 {
            assert_eq!(r.update(obs(&[-3.0, -1.0], &p)).unwrap().activity, Some(1));
        }
        switched
    };
    for tau in [0.0, 2.0, 5.0, 12.0] {
        let expect = ((tau * std::f64::consts::LN_2).ceil() as usize).max(1);
        assert_eq!(delay(tau), expect, "tau {tau}");
    }
    let tau = LikelihoodVoteConfig::default().time_constant;
    let d = delay(tau);
    assert!(
        d < 30,
        "default time constant {tau}: switches after {d} frames"
    );
}

#[test]
fn probabilities_are_normalized_likelihoods() {
    let config = ActivityConfig {
        likelihood: LikelihoodVoteConfig {
            time_constant: 0.0,
            sharpness: 1.0,
        },
        ..Default::default()
    };
    let mut r = recognizer(3, config);
    let l = [-1000.0, -1001.0, -1003.0];
    let f = r.update(obs(&l, &[0.0; 3])).unwrap();
    // Reference: likelihoods divided by their sum, shifted to avoid underflow.
    let lin: Vec<f64> = l.iter().map(|x| (x + 1000.0f64).exp()).collect();
    let sum: f64 = lin.iter().sum();
    for (p, e) in f.probabilities.iter().zip(&lin) {
        assert!((p - e / sum).abs() < 1e-12);
    }
    assert_eq!(f.activity, Some(0));
    // Sharpening keeps the winner and raises its probability.
    let config = ActivityConfig {
        likelihood: LikelihoodVoteConfig {
            time_constant: 0.0,
            sharpness: 4.0,
        },
        ..Default::default()
    };
    let mut s = recognizer(3, config);
    let g = s.update(obs(&l, &[0.0; 3])).unwrap();
    assert_eq!(g.activity, Some(0));
    assert!(g.probabilities[0] > lin[0] / sum);
    assert!((g.probabilities.iter().sum::<f64>() - 1.0).abs() < 1e-12);
}

#[test]
fn ties_go_to_the_lowest_index() {
    let mut r = recognizer(3, ActivityConfig::default());
    let f = r.update(obs(&[-2.0, -1.0, -1.0], &[0.0; 3])).unwrap();
    assert_eq!(f.activity, Some(1));
    assert!((f.probabilities[1] - f.probabilities[2]).abs() < 1e-15);
    let mut v = ProgressVote::new(2, ProgressVoteConfig::default());
    let mut last = None;
    for i in 0..=10 {
        let p = i as f64 * 0.08;
        last = v.update(&[p, p], &[0.0, 0.0]);
    }
    assert_eq!(last, Some(0));
}

#[test]
fn non_finite_likelihoods_hold_that_primitive() {
    let mut r = recognizer(2, ActivityConfig::default());
    let f = r
        .update(obs(&[f64::NEG_INFINITY, f64::NAN], &[0.0; 2]))
        .unwrap();
    assert_eq!(f.activity, None);
    assert_eq!(f.probabilities, vec![0.0, 0.0]);
    let f = r
        .update(obs(&[f64::NEG_INFINITY, -5.0], &[0.0; 2]))
        .unwrap();
    assert_eq!(f.activity, Some(1));
    assert_eq!(f.probabilities, vec![0.0, 1.0]);
    r.update(obs(&[-1.0, -5.0], &[0.0; 2])).unwrap();
    // Primitive 1 keeps its average through a frame where its filter failed.
    let before = r.likelihood_vote().smoothed()[1];
    r.update(obs(&[-1.0, f64::NEG_INFINITY], &[0.0; 2]))
        .unwrap();
    assert_eq!(r.likelihood_vote().smoothed()[1], before);
}

#[test]
fn no_person_frames_reset_or_hold() {
    let long_history = |r: &mut ActivityRecognizer| {
        for i in 0..40 {
            let p = (i % 20) as f64 / 20.0;
            r.update(obs(&[-1.0, -4.0], &[p, 0.3])).unwrap();
        }
    };
    // Reset: the first frame back decides alone.
    let mut r = recognizer(2, ActivityConfig::default());
    long_history(&mut r);
    for _ in 0..10 {
        let f = r.update(None).unwrap();
        assert_eq!((f.activity, f.progress_activity), (None, None));
        assert_eq!(f.probabilities, vec![0.0, 0.0]);
        assert!(f.progress.iter().all(|p| p.is_nan()));
    }
    let f = r.update(obs(&[-4.0, -3.0], &[0.0, 0.0])).unwrap();
    assert_eq!(f.activity, Some(1));
    assert_eq!(f.progress_activity, None);
    // Hold: the history carries the decision through the gap and beyond.
    let hold = ActivityConfig {
        no_person: NoPerson::Hold,
        ..Default::default()
    };
    let mut r = recognizer(2, hold);
    long_history(&mut r);
    let held = r.update(None).unwrap().probabilities.clone();
    assert!(held[0] > 0.9);
    let f = r.update(obs(&[-4.0, -3.0], &[0.0, 0.0])).unwrap();
    assert_eq!(f.activity, Some(0));
}

/// Progress with jitter rising over 50 frames: recognized from the first
/// frame whose rise over the lowest value so far reaches 0.6, and on every
/// frame after.
#[test]
fn steady_progress_is_recognized_once_it_covers_enough() {
    let mut rng = stream(7, &[]);
    let seq: Vec<f64> = (0..50)
        .map(|i| (i as f64 / 49.0 + rng.random_range(-0.03..0.03)).clamp(0.0, 1.0))
        .collect();
    let expect = (0..seq.len())
        .find(|&t| seq[t] - seq[..=t].iter().copied().fold(f64::INFINITY, f64::min) >= 0.6)
        .unwrap();
    let mut v = ProgressVote::new(1, ProgressVoteConfig::default());
    for (t, &p) in seq.iter().enumerate() {
        let got = v.update(&[p], &[0.0]);
        assert_eq!(got.is_some(), t >= expect, "frame {t}: rise {}", v.rise(0));
    }
}

#[test]
fn backward_random_or_jumping_progress_is_not_recognized() {
    let mut v = ProgressVote::new(3, ProgressVoteConfig::default());
    let mut rng = stream(8, &[]);
    for i in 0..200 {
        let back = 1.0 - (i % 100) as f64 / 100.0;
        let random: f64 = rng.random();
        // Alternating between two places, each visit a forward jump.
        let jumping = if i % 2 == 0 { 0.1 } else { 0.8 };
        assert_eq!(
            v.update(&[back, random, jumping], &[0.0; 3]),
            None,
            "frame {i}"
        );
    }
}

/// A cyclic activity (progress 0 -> 1, again and again) stays recognized
/// through every restart once it first covered enough.
#[test]
fn cyclic_restarts_continue_the_run() {
    let mut v = ProgressVote::new(1, ProgressVoteConfig::default());
    let period = 40;
    let mut first = None;
    for t in 0..5 * period {
        let p = (t % period) as f64 / (period - 1) as f64;
        if v.update(&[p], &[0.0]).is_some() && first.is_none() {
            first = Some(t);
        }
        if let Some(f) = first {
            assert!(t < f || v.winner() == Some(0), "lost at frame {t}");
        }
    }
    // 0.6 of the trajectory is 23.4 of its 39 steps.
    assert_eq!(first, Some(24));
    assert!(v.rise(0) > 3.0);
}

/// A run that stops moving is dropped once its rise leaves the window.
#[test]
fn stalled_progress_stops_being_recognized() {
    let config = ProgressVoteConfig {
        window: 40,
        ..Default::default()
    };
    let mut v = ProgressVote::new(1, config);
    for t in 0..30 {
        v.update(&[t as f64 / 29.0], &[0.0]);
    }
    assert_eq!(v.winner(), Some(0));
    let lost = (1..100)
        .find(|_| v.update(&[1.0], &[0.0]).is_none())
        .unwrap();
    // The rise stays 0.6 while the window of 40 frames still holds a ramp
    // value at least 0.6 below the final 1.0: 10 plateau frames fill the
    // window, then each pushes one ramp value out.
    let remaining_ramp = (0..30)
        .filter(|&t| 1.0 - t as f64 / 29.0 >= 0.6 - 1e-12)
        .count();
    assert_eq!(lost, 40 - 30 + remaining_ramp);
}

/// With two primitives, the one whose progress moves forward wins even when
/// the other's filter jitters; when both run, the larger rise wins.
#[test]
fn the_steady_primitive_wins() {
    let mut r = recognizer(2, ActivityConfig::default());
    let mut rng = stream(9, &[]);
    let mut got = None;
    for t in 0..60 {
        let p = [rng.random::<f64>(), (t % 60) as f64 / 59.0];
        got = r.update(obs(&[0.0, 0.0], &p)).unwrap().progress_activity;
    }
    assert_eq!(got, Some(1));
    let mut v = ProgressVote::new(2, ProgressVoteConfig::default());
    for t in 0..40 {
        let p = t as f64 / 39.0;
        got = v.update(&[0.7 * p, p], &[0.0, 0.0]);
    }
    assert_eq!(got, Some(1));
    assert!(v.rise(0) >= 0.6 && v.rise(1) > v.rise(0));
}

/// End to end on a synthetic world: three primitives, each one trajectory in
/// a shared 5-D space (the latent point is the pose), a closed circle, and a
/// target that performs
/// primitive 1 (twice round, cyclically) and then primitive 2, and a
/// Gaussian likelihood of the distance to the target. Method (a) must follow
/// the truth within one second (30 frames); method (b) must never name a
/// wrong primitive once a second has passed since a change, and must name
/// the right one by the end of each part.
#[test]
fn bank_and_recognizer_follow_a_change_of_activity() {
    use crate::particle::motion::testing::Curves;
    use crate::particle::{FilterBank, FilterConfig, Manifold, motion::mean_segment_length};

    // Closed circles, so that a cyclic activity's end leads into its start,
    // as a wave's last pose leads into its first.
    let prims: Vec<Curves> = (0..3)
        .map(|t| {
            let pts: Vec<Vec<f64>> = (0..100)
                .map(|i| {
                    let a = i as f64 / 100.0 * std::f64::consts::TAU;
                    let mut p = vec![0.0; 5];
                    p[t] += 3.0 * a.cos();
                    p[t + 1] += 3.0 * a.sin();
                    p[(t + 3) % 5] += 4.0;
                    p
                })
                .collect();
            Curves::new(5, &[pts])
        })
        .collect();
    let sd = mean_segment_length(&prims[0]);
    let mut bank = FilterBank::new(prims.iter().collect(), FilterConfig::default(), 42).unwrap();
    let mut rec = recognizer(3, ActivityConfig::default());
    let part = 100;
    let (mut lls, mut prog) = (vec![0.0; 3], vec![0.0; 3]);
    let mut decided = vec![];
    for frame in 0..2 * part {
        let truth = 1 + frame / part;
        // Two points per frame, round and round the trajectory.
        let target = prims[truth].point((2 * (frame % part)) % 100).to_vec();
        let lik = |z: &[f64]| -> f64 {
            -z.iter()
                .zip(&target)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                / (2.0 * sd * sd)
        };
        let mut liks = vec![lik; 3];
        bank.step(frame as u64, &mut liks).unwrap();
        for (dst, src) in lls.iter_mut().zip(bank.best_log_likelihoods()) {
            *dst = src;
        }
        for (dst, src) in prog.iter_mut().zip(bank.best_progress()) {
            *dst = src;
        }
        let f = rec.update(obs(&lls, &prog)).unwrap();
        decided.push((truth, f.activity, f.progress_activity));
    }
    for (frame, &(truth, a, b)) in decided.iter().enumerate() {
        let settled = frame % part >= 30;
        if settled {
            assert_eq!(a, Some(truth), "method (a) at frame {frame}");
            assert!(
                b.is_none() || b == Some(truth),
                "method (b) at frame {frame}: {b:?}"
            );
        }
        if frame % part == part - 1 {
            assert_eq!(
                b,
                Some(truth),
                "method (b) at the end of part {}",
                frame / part
            );
        }
    }
}

/// Steady progress does not count for a primitive whose likelihood is a
/// negligible share of the frame's: its run ends on every such frame.
#[test]
fn progress_needs_a_share_of_the_likelihood() {
    let mut v = ProgressVote::new(2, ProgressVoteConfig::default());
    let mut lenient = ProgressVote::new(
        2,
        ProgressVoteConfig {
            min_share: 0.0,
            ..Default::default()
        },
    );
    // Primitive 1's share: 1 / (1 + e^5) = 0.0067 < 0.05.
    let l = [0.0, -5.0];
    let (mut got, mut got_lenient) = (None, None);
    for t in 0..40 {
        let p = t as f64 / 39.0;
        got = v.update(&[0.5, p], &l);
        got_lenient = lenient.update(&[0.5, p], &l);
    }
    assert_eq!(got, None);
    assert_eq!(v.rise(1), 0.0);
    assert_eq!(got_lenient, Some(1));
}
