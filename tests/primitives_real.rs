//! Motion primitives learned from the real Bandai takes.

mod common;

use primtrack::bvh::{self, Bvh, Motion};
use primtrack::datasets::BANDAI_ACTIVITIES as ACTIVITIES;
use primtrack::primitives::{self, PrimitiveSet};
use std::path::PathBuf;
use std::sync::OnceLock;

/// The set learned from takes 001..007 of the ten activities (shared).
fn learned() -> Option<(&'static PrimitiveSet, PathBuf)> {
    static SET: OnceLock<PrimitiveSet> = OnceLock::new();
    let dir = common::data_dir()?;
    let set = SET.get_or_init(|| common::learn_bandai(&dir, &ACTIVITIES, 1..=7));
    Some((set, dir))
}

#[test]
fn default_variance_in_few_dims() {
    let want = primitives::DEFAULT_VARIANCE;
    let Some((set, _)) = learned() else { return };
    assert_eq!(set.primitives.len(), 10);
    for (p, a) in set.primitives.iter().zip(ACTIVITIES) {
        assert_eq!(p.activity(), a);
        assert_eq!(p.provenance().heading_joint, "Hips");
        assert!(p.variance_kept() >= want, "{a}: {}", p.variance_kept());
        assert!((3..=20).contains(&p.dims()), "{a}: {} dims", p.dims());
        // One dimension fewer would not keep that share, unless the floor of
        // `min_dims` (3) chose the count.
        let total: f64 = p.singular_values().iter().map(|s| s * s).sum();
        let fewer: f64 = p.singular_values()[..p.dims() - 1]
            .iter()
            .map(|s| s * s)
            .sum();
        assert!(
            p.dims() == p.provenance().min_dims || fewer < want * total,
            "{a}"
        );
        assert!(p.num_trajectories() >= 7, "{a}");
        assert!(primitives::own_reconstruction(p) < 10.0, "{a}");
    }
    // Walking is periodic: auto segmentation cuts takes into cycles.
    assert!(set.primitives[0].num_trajectories() > 20);
}

#[test]
fn latent_to_bvh_and_back_is_exact() {
    let Some((set, _)) = learned() else { return };
    for p in &set.primitives {
        let nc = p.skeleton().num_channels();
        let picks: Vec<usize> = (0..p.num_points()).step_by(53).collect();
        let mut values = vec![0.0; picks.len() * nc];
        for (row, &i) in values.chunks_exact_mut(nc).zip(&picks) {
            p.frame_from_latent(p.point(i), row);
        }
        let b = Bvh {
            skeleton: p.skeleton().clone(),
            motion: Motion {
                frame_time: 1.0 / 30.0,
                num_channels: nc,
                values,
            },
        };
        let back = bvh::parse(bvh::to_string(&b).as_bytes(), "<round trip>").unwrap();
        assert_eq!(&back.skeleton, p.skeleton());
        let mut angles = vec![0.0; p.angle_dim()];
        let mut z = vec![0.0; p.dims()];
        for (frame, &i) in back.motion.frames().zip(&picks) {
            p.layout().vector_into(frame, &mut angles);
            p.encode_into(&angles, &mut z);
            for (a, b) in z.iter().zip(p.point(i)) {
                assert!(
                    (a - b).abs() < 1e-9,
                    "{}: point {i}: {a} vs {b}",
                    p.activity()
                );
            }
        }
    }
}

#[test]
fn held_out_takes_are_closest_to_their_own_primitive() {
    let Some((set, dir)) = learned() else { return };
    let n = ACTIVITIES.len();
    let mut own_closest = 0;
    let mut own_majority = 0;
    for (ai, a) in ACTIVITIES.iter().enumerate() {
        let mut err = vec![0.0; n];
        let mut wins = vec![0usize; n];
        let mut frames = 0;
        for i in 8..=10 {
            let take = bvh::read(common::bandai_take(&dir, a, i)).unwrap();
            let proj = primitives::project(set, &take.skeleton, &take.motion).unwrap();
            for (e, p) in err.iter_mut().zip(&proj) {
                *e += p.frames.iter().map(|f| f.angle_error_deg).sum::<f64>();
            }
            for f in 0..take.motion.num_frames() {
                let best = (0..n)
                    .min_by(|&x, &y| {
                        let ex = proj[x].frames[f].angle_error_deg;
                        ex.total_cmp(&proj[y].frames[f].angle_error_deg)
                    })
                    .unwrap();
                wins[best] += 1;
            }
            frames += take.motion.num_frames();
        }
        let best_other = (0..n)
            .filter(|&j| j != ai)
            .map(|j| err[j])
            .fold(f64::INFINITY, f64::min);
        own_closest += usize::from(err[ai] < best_other);
        own_majority += usize::from(2 * wins[ai] > frames);
        // The own primitive describes a new performance within a few degrees.
        assert!(err[ai] / (frames as f64) < 10.0, "{a}");
    }
    assert!(
        own_closest >= 8,
        "own primitive closest for {own_closest} of {n}"
    );
    assert!(
        own_majority >= 8,
        "own primitive nearest in most frames for {own_majority} of {n}"
    );
}

#[test]
fn real_set_saves_and_loads() {
    let Some((set, _)) = learned() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("bandai");
    set.save(&dir).unwrap();
    let back = PrimitiveSet::load(&dir).unwrap();
    for (a, b) in set.primitives.iter().zip(&back.primitives) {
        assert_eq!(a.points(), b.points());
        assert_eq!(a.basis(), b.basis());
        let z = a.point(a.num_points() / 2);
        assert_eq!(a.nearest(z), b.nearest(z));
        assert_eq!(b.nearest(z).1, 0.0);
    }
}

#[test]
fn the_twenty_activity_vocabulary_reads_both_datasets() {
    use primtrack::fixtures::scene::track::{Source, VOCABULARY_ACTIVITIES, read_takes};
    use primtrack::primitives::{LearnConfig, learn_set};
    if common::data_dir().is_none() {
        return;
    }
    let takes = read_takes(Source::Bandai, &VOCABULARY_ACTIVITIES, 7).unwrap();
    let set = learn_set(&takes, &LearnConfig::default()).unwrap();
    let names: Vec<&str> = set.primitives.iter().map(|p| p.activity()).collect();
    assert_eq!(names, VOCABULARY_ACTIVITIES);
    for a in VOCABULARY_ACTIVITIES {
        let of: Vec<&str> = takes
            .iter()
            .filter(|t| t.activity == a)
            .map(|t| t.source.as_str())
            .collect();
        if ACTIVITIES.contains(&a) {
            assert_eq!(of.len(), 7, "{a}");
            assert!(
                of.iter()
                    .all(|s| s.contains("bandai/bvh/") && s.contains("_normal_"))
            );
        } else {
            // Dataset 1: as many takes as it has, up to seven; those in
            // eight styles give seven styles.
            let two = ["punch", "slash"].contains(&a);
            assert_eq!(of.len(), if two { 2 } else { 7 }, "{a}: {of:?}");
            assert!(of.iter().all(|s| s.contains("bandai/dataset-1/")), "{a}");
            let styles: std::collections::BTreeSet<String> = of
                .iter()
                .map(|s| primtrack::datasets::style_of(std::path::Path::new(s)))
                .collect();
            assert_eq!(styles.len(), if two { 1 } else { 7 }, "{a}: {of:?}");
        }
    }
}

/// A set learned with the default settings from `(activity, file)` pairs.
fn learn_paths(paths: &[(&str, PathBuf)]) -> PrimitiveSet {
    let takes: Vec<primitives::Take> = paths
        .iter()
        .map(|(activity, path)| primitives::Take {
            activity: activity.to_string(),
            source: path.display().to_string(),
            bvh: bvh::read(path).unwrap(),
        })
        .collect();
    primitives::learn_set(&takes, &Default::default()).unwrap()
}

#[test]
fn each_trajectory_keeps_how_far_its_take_turned() {
    let Some(d) = common::data_dir() else { return };
    let mut paths = Vec::new();
    for activity in ["walk", "walk-turn-left", "walk-turn-right"] {
        for i in 1..=3 {
            paths.push((activity, common::bandai_take(&d, activity, i)));
        }
    }
    let set = learn_paths(&paths);
    for p in &set.primitives {
        let pv = p.provenance();
        assert_eq!(pv.trajectory_turns.len(), p.num_trajectories());
        // Each take's trajectories follow on from one another, so their
        // turns add up to about the take's (a cut leaves a frame or two out).
        let mut per_take = vec![0.0f64; pv.files.len()];
        for (t, turn) in pv.trajectory_takes.iter().zip(&pv.trajectory_turns) {
            per_take[*t as usize] += turn.to_degrees();
        }
        for (f, deg) in pv.files.iter().zip(&per_take) {
            match p.activity() {
                // Counter-clockwise seen from above (Y up) is positive.
                "walk-turn-left" => assert!(*deg > 60.0, "{f}: {deg}"),
                "walk-turn-right" => assert!(*deg < -60.0, "{f}: {deg}"),
                _ => assert!(deg.abs() < 30.0, "{f}: {deg}"),
            }
        }
    }
}

#[test]
fn a_walk_to_the_performers_left_faces_a_quarter_turn_from_the_standing_takes() {
    let Some(d) = common::data_dir() else { return };
    let mut paths = Vec::new();
    for activity in ["bye", "bow", "walk-left", "walk-right"] {
        for style in ["normal", "tired", "happy"] {
            let path = d.join(format!("bandai/dataset-1/{activity}_{style}_001.bvh"));
            paths.push((activity, path));
        }
    }
    let set = learn_paths(&paths);
    let mean_deg = |activity: &str| {
        let p = set
            .primitives
            .iter()
            .find(|p| p.activity() == activity)
            .unwrap();
        let (s, c) = p
            .provenance()
            .trajectory_headings
            .iter()
            .fold((0.0, 0.0), |(s, c), h| (s + h.sin(), c + h.cos()));
        f64::atan2(s, c).to_degrees()
    };
    let front = mean_deg("bye");
    let from_front =
        |a: &str| primtrack::math::wrap_angle((mean_deg(a) - front).to_radians()).to_degrees();
    // The takes done standing face one way; the walks go off to either side.
    assert!(from_front("bow").abs() < 30.0, "bow {}", from_front("bow"));
    let left = from_front("walk-left");
    let right = from_front("walk-right");
    assert!((45.0..110.0).contains(&left), "walk-left {left}");
    assert!((-110.0..-45.0).contains(&right), "walk-right {right}");
}

#[test]
fn each_trajectory_keeps_how_far_its_take_travelled_in_its_own_frame() {
    let Some(d) = common::data_dir() else { return };
    let mut paths = Vec::new();
    for activity in [
        "walk",
        "walk-back",
        "walk-left",
        "walk-right",
        "dash",
        "bow",
    ] {
        for style in ["normal", "tired", "happy"] {
            let path = d.join(format!("bandai/dataset-1/{activity}_{style}_001.bvh"));
            paths.push((activity, path));
        }
    }
    let set = learn_paths(&paths);
    for p in &set.primitives {
        let pv = p.provenance();
        assert_eq!(pv.trajectory_travel.len(), p.num_trajectories());
        let mut per_take = vec![[0.0f64; 3]; pv.files.len()];
        for ((t, d), s) in pv
            .trajectory_takes
            .iter()
            .zip(&pv.trajectory_travel)
            .zip(&pv.trajectory_seconds)
        {
            let x = &mut per_take[*t as usize];
            x[0] += d[0];
            x[1] += d[1];
            x[2] += s;
        }
        for (f, x) in pv.files.iter().zip(&per_take) {
            // cm a second: forward along the figure's facing, then to its left.
            let (fwd, left) = (x[0] / x[2], x[1] / x[2]);
            let ok = match p.activity() {
                "walk" => fwd > 50.0 && left.abs() < 25.0,
                "walk-back" => fwd < -30.0 && left.abs() < 25.0,
                "walk-left" => left > 10.0,
                "walk-right" => left < -10.0,
                "dash" => fwd > 200.0,
                _ => fwd.hypot(left) < 10.0,
            };
            assert!(ok, "{f}: forward {fwd:.0}, left {left:.0} cm/s");
        }
    }
}

#[test]
fn the_walks_and_the_run_travel_and_the_arm_activities_do_not() {
    let Some((set, _)) = learned() else { return };
    for p in &set.primitives {
        let a = p.activity();
        let speed = p.travel_speed().expect("travel recorded");
        // Figure heights per second: a walk covers more than half its
        // height a second, an activity done in place a few percent.
        let travels = a.starts_with("walk") || a == "run";
        if travels {
            assert!(
                speed >= 2.0 * primtrack::tracker::TRAVEL_SPEED,
                "{a}: {speed}"
            );
        } else {
            assert!(
                speed <= 0.25 * primtrack::tracker::TRAVEL_SPEED,
                "{a}: {speed}"
            );
        }
    }
}
