//! The motion model against a dense-matrix reference, and its decisions on
//! the built-in parametric motions.

use super::*;
use crate::fixtures::parametric::{Activity, take};
use crate::kinematics::forward_kinematics;
use crate::primitives::{LearnConfig, PrimitiveSet, learn_set};
use crate::rng::stream;
use rand::RngExt;

fn set_of(activities: &[Activity]) -> PrimitiveSet {
    let takes = crate::fixtures::parametric::learning_takes(activities, 3, 4.0, 7).unwrap();
    learn_set(&takes, &LearnConfig::default()).unwrap()
}

fn model_of(set: &PrimitiveSet, config: PhaseConfig) -> PhaseModel {
    let prims: Vec<&Primitive> = set.primitives.iter().collect();
    let decode = |k: usize, z: &[f64], frame: &mut [f64]| prims[k].frame_from_latent(z, frame);
    PhaseModel::new(&prims, set.skeleton().unwrap(), &decode, config).unwrap()
}

/// The dense transition matrix, row s = where state s goes.
fn dense(model: &PhaseModel) -> Vec<Vec<f64>> {
    let n = model.len();
    (0..n)
        .map(|s| {
            let mut unit = vec![0.0; n];
            unit[s] = 1.0;
            let mut row = vec![0.0; n];
            model.predict(&unit, &mut row);
            row
        })
        .collect()
}

/// The observation of features `x` with cue `cue` (0 fit, 1 rhythm, 2
/// laterality, 3 turn, 4 and 5 travel, 6 unexplained) set to `value`.
fn observed_with(model: &PhaseModel, x: &[f64], cue: usize, value: f64) -> Vec<f64> {
    let mut y = x.to_vec();
    y[model.dim + cue] = value;
    let mut obs = Vec::new();
    model.observe(&y, &mut obs);
    obs
}

fn small_model() -> PhaseModel {
    let set = set_of(&[Activity::WaveLeftHand, Activity::RaiseArms]);
    model_of(
        &set,
        PhaseConfig {
            fps: 3.0,
            ..Default::default()
        },
    )
}

#[test]
fn transitions_keep_the_mass_and_pull_is_their_transpose() {
    let model = small_model();
    let t = dense(&model);
    let n = model.len();
    assert!(n > 20 && n < 2000, "{n} states");
    for (s, row) in t.iter().enumerate() {
        let sum: f64 = row.iter().sum();
        assert!((sum - 1.0).abs() < 1e-12, "state {s}: row sums to {sum}");
        assert!(row.iter().all(|&v| v >= 0.0));
    }
    let mut rng = stream(3, &[1]);
    let v: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
    let mut pulled = vec![0.0; n];
    model.pull(&v, &mut pulled);
    for (s, row) in t.iter().enumerate() {
        let reference: f64 = row.iter().zip(&v).map(|(a, b)| a * b).sum();
        assert!((pulled[s] - reference).abs() < 1e-12, "state {s}");
    }
}

#[test]
fn a_chain_only_moves_forward_at_the_allowed_speeds() {
    let model = small_model();
    let t = dense(&model);
    let (lo, hi) = model.steps;
    let c = &model.chains[0];
    let (b, e) = (c.bounds[0], c.bounds[1]);
    let s = b;
    let eps = model.config.switch_prob;
    for (to, &p) in t[s].iter().enumerate() {
        if (b..e).contains(&to) && to >= s + lo && to <= s + hi && to < e {
            assert!(p > (1.0 - eps) / (hi - lo + 1) as f64 * 0.999, "{to}: {p}");
        } else {
            // Only the switch reaches anything else from a trajectory's
            // first state (it does not reach the trajectory's end).
            assert!(p < eps, "{to}: {p}");
        }
    }
}

/// Forward-backward with every message kept, on the dense matrix.
fn reference_smooth(model: &PhaseModel, frames: &[&[f64]]) -> Vec<Posterior> {
    let t = dense(model);
    let n = model.len();
    let mut obs = Vec::new();
    let mut alphas = Vec::new();
    for (i, x) in frames.iter().enumerate() {
        let mut a = if i == 0 {
            model.uniform()
        } else {
            let prev: &Vec<f64> = &alphas[i - 1];
            (0..n)
                .map(|to| (0..n).map(|s| prev[s] * t[s][to]).sum())
                .collect()
        };
        model.observe(x, &mut obs);
        for (v, o) in a.iter_mut().zip(&obs) {
            *v *= o;
        }
        normalize(&mut a);
        alphas.push(a);
    }
    let mut beta = vec![1.0; n];
    let mut out = vec![Posterior::default(); frames.len()];
    for i in (0..frames.len()).rev() {
        let mut g: Vec<f64> = alphas[i].iter().zip(&beta).map(|(a, b)| a * b).collect();
        normalize(&mut g);
        out[i] = model.posterior(&g);
        model.observe(frames[i], &mut obs);
        let mut next: Vec<f64> = (0..n)
            .map(|s| (0..n).map(|to| t[s][to] * obs[to] * beta[to]).sum())
            .collect();
        normalize(&mut next);
        beta = next;
    }
    out
}

/// Features of every `every`-th frame of `bvh`, with the root chain put at
/// the set skeleton's rest position.
fn features_of(
    model: &PhaseModel,
    set: &PrimitiveSet,
    bvh: &crate::bvh::Bvh,
    every: usize,
) -> Vec<Vec<f64>> {
    let sk = set.skeleton().unwrap();
    bvh.motion
        .frames()
        .step_by(every)
        .map(|f| {
            let mut frame = f.to_vec();
            for j in &sk.joints {
                for (k, c) in j.channels.iter().enumerate() {
                    if !c.is_rotation() {
                        frame[j.first_channel + k] = j.offset.to_array()[c.axis()];
                    }
                }
            }
            let pose = forward_kinematics(sk, &frame);
            let mut x = Vec::new();
            model.features(&pose, Cues::NONE, &mut x);
            x
        })
        .collect()
}

/// A model of two activities at 3 frames/s and the features of a wave long
/// enough to span several of the smoother's checkpoints.
fn long_wave() -> (PhaseModel, Vec<Vec<f64>>) {
    let set = set_of(&[Activity::WaveLeftHand, Activity::RaiseArms]);
    let model = model_of(
        &set,
        PhaseConfig {
            fps: 3.0,
            ..Default::default()
        },
    );
    let wave = take(Activity::WaveLeftHand, 9, 30.0, 7).unwrap();
    let xs = features_of(&model, &set, &wave, 10);
    (model, xs)
}

#[test]
fn smoothing_with_checkpoints_equals_the_dense_reference() {
    let (model, xs) = long_wave();
    assert!(xs.len() > 2 * CHECKPOINT + 5, "{} frames", xs.len());
    let frames: Vec<&[f64]> = xs.iter().map(|x| x.as_slice()).collect();
    let reference = reference_smooth(&model, &frames);
    let with_gap: Vec<Option<&[f64]>> = frames.iter().map(|&x| Some(x)).collect();
    let fast = smooth(&model, &with_gap);
    for (i, (a, b)) in fast.iter().zip(&reference).enumerate() {
        for (x, y) in a.primitives.iter().zip(&b.primitives) {
            assert!((x - y).abs() < 1e-9, "frame {i}: {x} vs {y}");
        }
        assert!((a.unknown - b.unknown).abs() < 1e-9);
    }
    // Online: the forward filter's last answer is the smoother's last.
    let mut f = PhaseFilter::new();
    let last = frames.iter().map(|x| f.update(&model, x)).last().unwrap();
    for (x, y) in last.primitives.iter().zip(&fast[fast.len() - 1].primitives) {
        assert!((x - y).abs() < 1e-9);
    }
}

#[test]
fn a_gap_starts_the_smoother_afresh() {
    let set = set_of(&[Activity::WaveLeftHand, Activity::RaiseArms]);
    let model = model_of(&set, PhaseConfig::default());
    let wave = take(Activity::WaveLeftHand, 9, 2.0, 7).unwrap();
    let xs = features_of(&model, &set, &wave, 1);
    let (a, b) = xs.split_at(xs.len() / 2);
    let mut frames: Vec<Option<&[f64]>> = a.iter().map(|x| Some(x.as_slice())).collect();
    frames.push(None);
    frames.extend(b.iter().map(|x| Some(x.as_slice())));
    let out = smooth(&model, &frames);
    assert_eq!(out.len(), xs.len() + 1);
    assert!(out[a.len()].primitives.is_empty());
    let alone = smooth(
        &model,
        &b.iter().map(|x| Some(x.as_slice())).collect::<Vec<_>>(),
    );
    assert_eq!(&out[a.len() + 1..], &alone[..]);
}

#[test]
fn a_pose_the_silhouette_does_not_support_turns_to_unknown() {
    let set = set_of(&[Activity::WaveLeftHand, Activity::RaiseArms]);
    let model = model_of(&set, PhaseConfig::default());
    // The wave primitive's own poses, its trajectories one after another
    // at the learned pace (2 states a frame).
    let c = &model.chains[0];
    let poses: Vec<Vec<f64>> = c
        .bounds
        .windows(2)
        .flat_map(|w| (w[0]..w[1]).step_by(2))
        .map(|s| {
            model.features[s * model.dim..(s + 1) * model.dim]
                .iter()
                .map(|&v| f64::from(v))
                .collect()
        })
        .collect();
    assert!(poses.len() > 60);
    let run = |fit: f64| {
        let mut f = PhaseFilter::new();
        let mut last = Posterior::default();
        for p in &poses {
            let mut x = p.clone();
            x.push(fit);
            last = f.update(&model, &x);
        }
        last
    };
    let (good, bad, none) = (run(0.0), run(0.05), run(f64::NAN));
    // A wave that fits: the wave, sure of it; the same poses that do not fit
    // the image: unknown; no fit at all: the poses alone decide.
    assert_eq!(good.decision(), Some(0), "{good:?}");
    assert!(good.unknown < 0.01, "{good:?}");
    assert_eq!(bad.decision(), None, "{bad:?}");
    assert!(bad.unknown > 0.99, "{bad:?}");
    assert_eq!(none.decision(), Some(0), "{none:?}");
}

#[test]
fn rhythm_moves_the_cyclic_primitives_and_unknown_by_its_gain() {
    let model = small_model();
    // The wave's takes are cut into cycles, the raise's are not.
    assert!(model.is_cyclic(0) && !model.is_cyclic(1));
    let set = set_of(&[Activity::WaveLeftHand, Activity::RaiseArms]);
    let bvh = take(Activity::RaiseArms, 4, 2.0, 5).unwrap();
    let x = features_of(&model, &set, &bvh, 1)[20].clone();
    let with = |r: f64| observed_with(&model, &x, 1, r);
    let (none, rhythmic, still) = (with(f64::NAN), with(0.9), with(0.1));
    let c = &model.config;
    let wave = model.chains[0].bounds[0]..*model.chains[0].bounds.last().unwrap();
    let raise = model.chains[1].bounds[0]..*model.chains[1].bounds.last().unwrap();
    let u = model.states;
    // Observations are scaled to a largest of 1, so compare ratios to a
    // raise state, which no rhythm term touches.
    let r0 = raise.start;
    let log_ratio = |o: &[f64], s: usize| (o[s] / o[r0]).ln();
    for s in wave.clone().chain([u]) {
        let gain = log_ratio(&rhythmic, s) - log_ratio(&none, s);
        assert!((gain - c.rhythm_gain).abs() < 1e-9, "state {s}: {gain}");
    }
    for s in wave {
        let loss = log_ratio(&still, s) - log_ratio(&none, s);
        assert!((loss + c.rhythm_penalty).abs() < 1e-9, "state {s}: {loss}");
    }
    assert!((log_ratio(&still, u) - log_ratio(&none, u)).abs() < 1e-9);
    for s in raise {
        assert!((log_ratio(&rhythmic, s) - log_ratio(&none, s)).abs() < 1e-9);
    }
}

#[test]
fn each_primitive_expects_the_side_its_joints_move_on() {
    let set = set_of(&[
        Activity::WaveLeftHand,
        Activity::WaveRightHand,
        Activity::WaveBothHands,
    ]);
    let model = model_of(&set, PhaseConfig::default());
    let sides = model.sides();
    let name = |j: usize| set.skeleton().unwrap().joints[j].name.to_lowercase();
    // The sides split the arms and legs by their names' side (`_L`, `_R`),
    // whichever side is called a.
    let (left_a, right_a) = (
        sides.a.iter().filter(|&&j| name(j).ends_with("_l")).count(),
        sides.a.iter().filter(|&&j| name(j).ends_with("_r")).count(),
    );
    assert!(left_a == 0 || right_a == 0, "{sides:?}");
    assert!(left_a + right_a >= 4, "{sides:?}");
    assert_eq!(sides.a.len(), sides.b.len(), "{sides:?}");
    let left = if left_a > 0 { 1.0 } else { -1.0 };
    // One balance per take, every take of a primitive on its side.
    let set_takes = |k: usize| set.primitives[k].takes().len();
    for k in 0..3 {
        assert_eq!(model.balances(k).len(), set_takes(k));
        assert!(model.balances(k).len() >= 2);
    }
    for &b in model.balances(0) {
        assert!(left * b > 0.5, "{b}");
    }
    for &b in model.balances(1) {
        assert!(left * b < -0.5, "{b}");
    }
    for &b in model.balances(2) {
        assert!(b.abs() < 0.1, "{b}");
    }
}

#[test]
fn laterality_costs_each_primitive_its_squared_difference() {
    let set = set_of(&[Activity::WaveLeftHand, Activity::WaveBothHands]);
    let model = model_of(
        &set,
        PhaseConfig {
            laterality_weight: 3.0,
            ..Default::default()
        },
    );
    let bvh = take(Activity::WaveBothHands, 4, 2.0, 5).unwrap();
    let x = features_of(&model, &set, &bvh, 1)[20].clone();
    let with = |b: f64| observed_with(&model, &x, 2, b);
    let w = model.config.laterality_weight;
    let first = |k: usize| model.chains[k].bounds[0];
    let last = |k: usize| *model.chains[k].bounds.last().unwrap() - 1;
    let u = model.states;
    let none = with(f64::NAN);
    for b in [-1.0, -0.3, 0.0, 0.4, 1.0] {
        let seen = with(b);
        // Brute force over the shares of each take's balance a frame may
        // show, from LATERALITY_SHRINK to its inverse.
        let (lo, hi) = (LATERALITY_SHRINK, 1.0 / LATERALITY_SHRINK);
        let cost = |k: usize| {
            let steps = 100_000;
            let nearest = model
                .balances(k)
                .iter()
                .flat_map(|x| {
                    (0..=steps).map(move |i| {
                        let keep = lo + (hi - lo) * i as f64 / steps as f64;
                        (b - keep * x).powi(2)
                    })
                })
                .reduce(f64::min);
            w * nearest.unwrap()
        };
        // Ratios against the same state without laterality: every state of
        // primitive k moves by -cost(k), the squared distance to the nearest
        // of its takes' balances, shrunk (up to the shared scale), unknown by
        // the smaller of the two costs.
        let moved = |s: usize| (seen[s] / none[s]).ln();
        let scale = moved(first(0)) + cost(0);
        for k in 0..2 {
            for s in [first(k), last(k)] {
                assert!(
                    (moved(s) - scale + cost(k)).abs() < 1e-8,
                    "b {b}, state {s}"
                );
            }
        }
        let best = cost(0).min(cost(1));
        assert!((moved(u) - scale + best).abs() < 1e-8, "b {b}");
    }
}

#[test]
fn the_smoothers_forward_pass_is_the_online_filter() {
    let (model, xs) = long_wave();
    // Nobody for a while after the first checkpoint's segment.
    let frames: Vec<Option<&[f64]>> = xs
        .iter()
        .enumerate()
        .map(|(i, x)| (!(40..45).contains(&i)).then_some(x.as_slice()))
        .collect();
    let (online, offline) = smooth_with_online(&model, &frames);
    assert_eq!(offline, smooth(&model, &frames));
    let mut f = PhaseFilter::new();
    for (i, x) in frames.iter().enumerate() {
        match x {
            Some(x) => assert_eq!(online[i], f.update(&model, x), "frame {i}"),
            None => {
                f.clear();
                assert_eq!(online[i], Posterior::default(), "frame {i}");
            }
        }
    }
}

#[test]
fn lane_sums_equal_the_plain_squared_distance() {
    let mut rng = stream(11, &[0]);
    for n in [0, 1, 3, 4, 5, 8, 78, 81] {
        let a: Vec<f32> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let b: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let plain: f64 = a
            .iter()
            .zip(&b)
            .map(|(&x, y)| (f64::from(x) - y) * (f64::from(x) - y))
            .sum();
        let lanes = squared_distance(&a, &b);
        assert!(
            (lanes - plain).abs() <= 1e-12 * plain.max(1.0),
            "{n}: {lanes} vs {plain}"
        );
    }
}

/// Checks a cue that costs each trajectory `cost(observed, its own value)`:
/// the wave's trajectories hold `own` (by trajectory), the raise's 0. For
/// every value in `seen`, each state's log-likelihood moves by minus its
/// trajectory's cost (up to the shared scale), and unknown by minus the
/// smallest, explaining the cue as well as the best trajectory does.
fn assert_each_trajectory_pays_its_own_cost(
    model: &PhaseModel,
    x: &[f64],
    cue: usize,
    own: &[f64],
    seen: &[f64],
    cost: impl Fn(f64, f64) -> f64,
) {
    let none = observed_with(model, x, cue, f64::NAN);
    for &v in seen {
        let got = observed_with(model, x, cue, v);
        let moved = |s: usize| (got[s] / none[s]).ln();
        // The raise's first state pays cost(v, 0): the shared scale.
        let scale = moved(model.chains[1].bounds[0]) + cost(v, 0.0);
        for (k, c) in model.chains.iter().enumerate() {
            for (t, win) in c.bounds.windows(2).enumerate() {
                let o = if k == 0 { own[t] } else { 0.0 };
                for s in [win[0], win[1] - 1] {
                    let m = moved(s) - scale;
                    assert!((m + cost(v, o)).abs() < 1e-8, "{v}, state {s}: {m}");
                }
            }
        }
        let best = own
            .iter()
            .chain(&[0.0])
            .map(|&o| cost(v, o))
            .reduce(f64::min)
            .unwrap();
        assert!((moved(model.states) - scale + best).abs() < 1e-8, "{v}");
    }
}

#[test]
fn turning_costs_each_trajectory_its_rate_miss_beyond_the_tolerance() {
    let set = set_of(&[Activity::WaveLeftHand, Activity::RaiseArms]);
    let mut model = model_of(&set, PhaseConfig::default());
    // The parametric takes stand still: every trajectory's rate is 0.
    for c in &model.chains {
        assert_eq!(c.turn_rates.len(), c.bounds.len() - 1);
        assert!(
            c.turn_rates.iter().all(|r| r.abs() < 1e-9),
            "{:?}",
            c.turn_rates
        );
    }
    // Give the wave's trajectories turns of their own: 1.5, -0.5, 1.5, ...
    let rates: Vec<f64> = (0..model.chains[0].turn_rates.len())
        .map(|t| if t % 2 == 0 { 1.5 } else { -0.5 })
        .collect();
    model.chains[0].turn_rates = rates.clone();
    let bvh = take(Activity::RaiseArms, 4, 2.0, 5).unwrap();
    let x = features_of(&model, &set, &bvh, 1)[20].clone();
    let w = model.config.turn_weight;
    let cost = |r: f64, rate: f64| {
        let miss = ((r - rate).abs() - TURN_TOLERANCE).max(0.0);
        w * miss * miss
    };
    let seen = [-1.0, 0.0, 0.2, 1.0, 2.0];
    assert_each_trajectory_pays_its_own_cost(&model, &x, 3, &rates, &seen, cost);
}

#[test]
fn facing_costs_each_trajectory_its_angle_miss_beyond_the_tolerance() {
    let set = set_of(&[Activity::WaveLeftHand, Activity::RaiseArms]);
    let mut model = model_of(&set, PhaseConfig::default());
    // Both parametric takes stand, so they are the front: every trajectory
    // faced it.
    for c in &model.chains {
        assert_eq!(c.facings.len(), c.bounds.len() - 1);
        assert!(c.facings.iter().all(|f| f.abs() < 1e-6), "{:?}", c.facings);
    }
    // The wave's trajectories faced 1.4 radians to the left, then 3.0 (a
    // walk turning away): 3.0 and -3.0 lie 0.28 apart across the half turn.
    let facings: Vec<f64> = (0..model.chains[0].facings.len())
        .map(|t| if t % 2 == 0 { 1.4 } else { 3.0 })
        .collect();
    model.chains[0].facings = facings.clone();
    let bvh = take(Activity::RaiseArms, 4, 2.0, 5).unwrap();
    let x = features_of(&model, &set, &bvh, 1)[20].clone();
    let w = model.config.facing_weight;
    let cost = |f: f64, faced: f64| {
        let off = crate::math::wrap_angle(f - faced).abs();
        let miss = (off - FACING_TOLERANCE).max(0.0);
        w * miss * miss
    };
    let seen = [-3.0, -1.0, 0.0, 0.4, 1.4, 2.0];
    assert_each_trajectory_pays_its_own_cost(&model, &x, 8, &facings, &seen, cost);
    // Left out, it moves nothing.
    let mut off = model.clone();
    off.config.facing_weight = 0.0;
    let x1 = {
        let mut y = x.clone();
        y[off.dim + 8] = 2.0;
        y
    };
    let (mut a, mut b) = (Vec::new(), Vec::new());
    off.observe(&x1, &mut a);
    off.observe(&x, &mut b);
    assert_eq!(a, b);
}

#[test]
fn set_unknown_gives_the_model_built_with_it() {
    let set = set_of(&[Activity::WaveLeftHand, Activity::RaiseArms]);
    let bvh = take(Activity::RaiseArms, 4, 2.0, 5).unwrap();
    let mut changed = model_of(&set, PhaseConfig::default());
    let frames = features_of(&changed, &set, &bvh, 1);
    let refs: Vec<Option<&[f64]>> = frames.iter().map(|f| Some(f.as_slice())).collect();
    for (distance, fit) in [(Some(0.02), None), (None, None), (Some(0.1), Some(0.01))] {
        let built = model_of(
            &set,
            PhaseConfig {
                unknown_distance: distance,
                unknown_fit: fit,
                ..Default::default()
            },
        );
        changed.set_unknown(distance, fit).unwrap();
        assert_eq!(changed.len(), built.len());
        assert_eq!(smooth(&changed, &refs), smooth(&built, &refs));
    }
    assert!(changed.set_unknown(Some(-1.0), None).is_err());
}

#[test]
fn travel_costs_each_trajectory_its_velocity_miss_beyond_the_tolerance() {
    let set = set_of(&[Activity::WaveLeftHand, Activity::RaiseArms]);
    let mut model = model_of(&set, PhaseConfig::default());
    let h = model.height;
    // The parametric takes stand in place.
    for c in &model.chains {
        assert_eq!(c.travel_rates.len(), c.bounds.len() - 1);
        for v in &c.travel_rates {
            assert!(v[0].hypot(v[1]) < 0.05 * h, "{v:?}");
        }
    }
    // The wave's trajectories walk forward at 0.8 heights a second.
    let n = model.chains[0].travel_rates.len();
    model.chains[0].travel_rates = vec![[0.8 * h, 0.0]; n];
    let still = model.chains[1].travel_rates.clone();
    let bvh = take(Activity::RaiseArms, 4, 2.0, 5).unwrap();
    let x = features_of(&model, &set, &bvh, 1)[20].clone();
    let with = |v: [f64; 2]| {
        let mut y = x.clone();
        y[model.dim + 4] = v[0];
        y[model.dim + 5] = v[1];
        let mut obs = Vec::new();
        model.observe(&y, &mut obs);
        obs
    };
    let none = with([f64::NAN; 2]);
    let w = model.config.travel_weight;
    let cost = |v: [f64; 2], r: [f64; 2]| {
        let off = (v[0] - r[0]).hypot(v[1] - r[1]) - TRAVEL_SHARE * r[0].hypot(r[1]);
        let miss = (off / h - TRAVEL_TOLERANCE).max(0.0);
        w * miss * miss
    };
    for v in [
        [0.0, 0.0],
        [0.8 * h, 0.1 * h],
        [-0.8 * h, 0.0],
        [0.0, 0.5 * h],
    ] {
        let seen = with(v);
        let moved = |s: usize| (seen[s] / none[s]).ln();
        let scale = moved(model.chains[1].bounds[0]) + cost(v, still[0]);
        let mut best = f64::INFINITY;
        for (k, c) in model.chains.iter().enumerate() {
            for (t, win) in c.bounds.windows(2).enumerate() {
                let r = if k == 0 { [0.8 * h, 0.0] } else { still[t] };
                best = best.min(cost(v, r));
                for s in [win[0], win[1] - 1] {
                    let m = moved(s) - scale;
                    assert!((m + cost(v, r)).abs() < 1e-8, "v {v:?}, state {s}: {m}");
                }
            }
        }
        assert!((moved(model.states) - scale + best).abs() < 1e-8, "v {v:?}");
    }
}

#[cfg(feature = "rayon")]
#[test]
fn pieces_of_work_give_each_state_its_own_data_whatever_the_threads() {
    // 5000 states of 3 values each: cut into pieces of 1024 or more.
    let n = 5000;
    let data: Vec<f64> = (0..3 * n).map(|i| (i as f64 * 0.37).sin()).collect();
    let want: Vec<f64> = data.chunks(3).map(|d| d[0] - 2.0 * d[1] + d[2]).collect();
    for threads in [1, 2, 3, 8] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut out = vec![f64::NAN; n];
        pool.install(|| {
            par_chunks(&mut out, &data, 3, |(o, d)| {
                for (v, d) in o.iter_mut().zip(d.chunks(3)) {
                    *v = d[0] - 2.0 * d[1] + d[2];
                }
            })
        });
        assert_eq!(out, want, "{threads} threads");
    }
}

/// Checks that the cue at `at` of the features `x` (a frame of `model`'s)
/// moves every primitive state alike and unknown by `gain` more, for each
/// of `values` against the same frame with the cue unmeasured.
fn cue_raises_unknown_alone(
    model: &PhaseModel,
    x: &[f64],
    at: usize,
    values: &[f64],
    gain: impl Fn(f64) -> f64,
) {
    let none = observed_with(model, x, at, f64::NAN);
    let u = model.states;
    for &v in values {
        let seen = observed_with(model, x, at, v);
        // Ratios up to the shared scale.
        let moved = |s: usize| (seen[s] / none[s]).ln();
        let scale = moved(0);
        for c in &model.chains {
            let (b, e) = (c.bounds[0], *c.bounds.last().unwrap());
            for s in [b, e - 1] {
                assert!((moved(s) - scale).abs() < 1e-8, "{v}, state {s}");
            }
        }
        assert!((moved(u) - scale - gain(v)).abs() < 1e-8, "{v}");
    }
}

#[test]
fn change_outside_every_reach_raises_unknown_alone() {
    let set = set_of(&[Activity::WaveLeftHand, Activity::WaveBothHands]);
    let model = model_of(
        &set,
        PhaseConfig {
            reach_weight: 40.0,
            reach_free: 0.05,
            ..Default::default()
        },
    );
    let bvh = take(Activity::WaveBothHands, 4, 2.0, 5).unwrap();
    let x = features_of(&model, &set, &bvh, 1)[20].clone();
    assert_eq!(x.len(), model.feature_dim());
    // Not measured.
    assert!(x[model.dim + 6].is_nan());
    cue_raises_unknown_alone(&model, &x, 6, &[0.0, 0.03, 0.05, 0.1, 0.3, 0.8], |share| {
        40.0 * (share - 0.05f64).max(0.0).powi(2)
    });
    // Left out (weight 0), the share changes nothing.
    let off = model_of(
        &set,
        PhaseConfig {
            reach_weight: 0.0,
            ..Default::default()
        },
    );
    assert_eq!(
        observed_with(&off, &x, 6, 0.5),
        observed_with(&off, &x, 6, f64::NAN)
    );
}

#[test]
fn a_figure_that_rises_and_sinks_raises_unknown_alone() {
    let set = set_of(&[Activity::WaveLeftHand, Activity::RaiseArms]);
    let model = model_of(
        &set,
        PhaseConfig {
            bounce_weight: 900.0,
            bounce_free: 0.04,
            ..Default::default()
        },
    );
    let bvh = take(Activity::RaiseArms, 4, 2.0, 5).unwrap();
    let x = features_of(&model, &set, &bvh, 1)[20].clone();
    assert_eq!(x.len(), model.feature_dim());
    assert!(x[model.dim + 7].is_nan());
    // The spread is in file units, the free share in heights.
    let h = model.height();
    assert!(h > 100.0 && h < 250.0, "{h}");
    let spreads = [0.0, 0.02 * h, 0.04 * h, 0.06 * h, 0.2 * h];
    cue_raises_unknown_alone(&model, &x, 7, &spreads, |b| {
        900.0 * (b / h - 0.04f64).max(0.0).powi(2)
    });
    let off = model_of(
        &set,
        PhaseConfig {
            bounce_weight: 0.0,
            ..Default::default()
        },
    );
    assert_eq!(
        observed_with(&off, &x, 7, 0.3 * h),
        observed_with(&off, &x, 7, f64::NAN)
    );
}
