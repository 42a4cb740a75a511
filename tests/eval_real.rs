//! The evaluation suite on the real data, kept small: primitives of three
//! Bandai arm activities, two held-out takes under two conditions, a
//! whole-body take without a primitive, a short particle sweep and the
//! Weizmann clips. `primtrack eval` on the full set is in the README.

mod common;

use primtrack::camera::Preset;
use primtrack::eval::condition::Condition;
use primtrack::eval::{EvalConfig, evaluate};

#[test]
fn small_evaluation_on_bandai_and_weizmann() {
    let Some(dir) = common::data_dir() else {
        return;
    };
    let activities = ["wave-left-hand", "wave-both-hands", "raise-up-right-hand"];
    let set = common::learn_bandai(&dir, &activities, 1..=7);
    let cfg = EvalConfig {
        tests: vec![
            common::bandai_take(&dir, "wave-left-hand", 8),
            common::bandai_take(&dir, "raise-up-right-hand", 9),
        ],
        also: vec![dir.join("bandai/bvh/punch_normal_002.bvh")],
        conditions: ["baseline", "every-3"]
            .iter()
            .map(|n| Condition::parse(n, Preset::Front).unwrap())
            .collect(),
        max_frames: 90,
        sweep: vec![4, 32],
        sweep_frames: 60,
        timing_frames: 4,
        weizmann: Some(dir.join("weizmann")),
        ..EvalConfig::default()
    };
    let r = evaluate(&set, &cfg, &|_| {}).unwrap();
    println!("{}", r.summary());

    let base = &r.conditions[0];
    assert_eq!(base.name, "baseline");
    assert_eq!(base.sequences, 2);
    let oracle = r.oracle.as_ref().unwrap();
    assert_eq!(oracle.tests.len(), 2);
    // The oracle knows the placement and searches every point: it bounds
    // the tracker, and is within a few cm of the truth.
    assert!(oracle.joint_cm < 2.0, "oracle {} cm", oracle.joint_cm);
    assert!(oracle.joint_cm < base.joint_cm);
    let points: usize = set.primitives.iter().map(|p| p.num_points()).sum();
    assert_eq!(oracle.all_primitives.points_per_frame, points);
    assert_eq!(oracle.all_primitives.frames, 4);
    // The tracker on held-out takes (thresholds it reaches, see the summary).
    assert!(base.accuracy_a > 0.8, "{}", base.accuracy_a);
    assert!(base.joint_cm < 4.0, "{}", base.joint_cm);

    // The two tests' activities switched both ways, each switch followed;
    // the second activity starts right after the first take's kept frames
    // (the cross-fade is labelled with the second).
    assert_eq!(r.switches.len(), 2);
    for w in &r.switches {
        assert!(w.delay.is_some(), "{w:?}");
        let first = primtrack::bvh::read(std::path::Path::new(&w.from_file)).unwrap();
        assert_eq!(w.switch_frame, first.motion.num_frames().min(90), "{w:?}");
    }
    assert_eq!(r.switch.as_ref().unwrap().followed, 2);

    // The punch has no primitive: never recognized, reported as such.
    let punch = r.activities.iter().find(|s| s.name == "punch").unwrap();
    assert_eq!(punch.description, "activity without a primitive");
    assert_eq!(punch.accuracy_a, 0.0);

    // Particles against accuracy: 32 particles a primitive come closer to
    // the oracle's point than 4 and track better (measured with the
    // original's spread across the trajectories: latent distance 0.24
    // against 0.39, 1.32 cm against 1.51, method (a) 100% and 98%; with the
    // default's wider spread, 1.38 cm against 2.58: four particles spread
    // wide find the pose less often).
    assert_eq!(r.particles.len(), 2);
    let (few, many) = (&r.particles[0], &r.particles[1]);
    assert_eq!((few.particles, many.particles), (4, 32));
    assert!(few.frames > 0 && many.frames == few.frames);
    assert!(
        many.latent_distance < 0.8 * few.latent_distance,
        "latent distance {} with 32 particles, {} with 4",
        many.latent_distance,
        few.latent_distance
    );
    assert!(
        many.joint_cm < few.joint_cm && few.joint_cm < 3.0,
        "{} cm with 32 particles, {} with 4",
        many.joint_cm,
        few.joint_cm
    );
    assert!(many.accuracy_a >= 0.9, "{}", many.accuracy_a);

    // One entry per Weizmann clip, waves judged on one hand against two.
    let index: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("weizmann/index.json")).unwrap())
            .unwrap();
    let clips = index.as_array().unwrap();
    assert_eq!(r.weizmann.len(), clips.len());
    for (w, c) in r.weizmann.iter().zip(clips) {
        assert_eq!(w.frames as u64, c["frames"].as_u64().unwrap());
        assert_eq!(
            w.correct.is_some(),
            w.action.starts_with("wave"),
            "{}",
            w.file
        );
        let shares: f64 = w.answers.iter().map(|a| a.1).sum();
        assert!(shares <= 1.0 + 1e-9, "{}: {shares}", w.file);
    }
}

/// The README's Weizmann figure: with the held-out split's primitives (the
/// six Bandai arm activities learned from every style, `normal_008..010`
/// left out) and the default tracker, one-hand against two-hand waving is
/// right on 9 of the 12 wave clips, online and offline (10 without
/// laterality, which turns one clip of 52% against 48% the other way). A
/// recognizer that answers one hand count throughout gets 6; one that
/// tracks nothing, none.
#[test]
fn weizmann_waves_one_hand_against_two_as_the_readme_says() {
    let Some(dir) = common::data_dir() else {
        return;
    };
    let activities = primtrack::fixtures::scene::track::TRACK_ACTIVITIES;
    let mut takes = Vec::new();
    for a in activities {
        for path in common::files_with_ext(&dir.join("bandai/bvh"), "bvh") {
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            let held_out = ["008", "009", "010"]
                .iter()
                .any(|n| name.ends_with(&format!("_normal_{n}.bvh")));
            if name.starts_with(&format!("{a}_")) && !held_out {
                takes.push(primtrack::primitives::Take {
                    activity: a.to_string(),
                    source: path.display().to_string(),
                    bvh: primtrack::bvh::read(&path).unwrap(),
                });
            }
        }
    }
    assert_eq!(takes.len(), 96);
    let set = primtrack::primitives::learn_set(&takes, &Default::default()).unwrap();
    let body = primtrack::body::BodyModel::new(set.skeleton().unwrap());
    let mut without = primtrack::tracker::TrackerConfig::default();
    without.activity.motion.laterality_weight = 0.0;
    for (config, least) in [(Default::default(), 9), (without, 10)] {
        let clips =
            primtrack::eval::weizmann::evaluate(&set, &body, &dir.join("weizmann"), &config)
                .unwrap();
        let waves: Vec<_> = clips.iter().filter(|c| c.correct.is_some()).collect();
        assert_eq!(waves.len(), 12);
        let right = waves.iter().filter(|c| c.correct == Some(true)).count();
        let right_offline = waves
            .iter()
            .filter(|c| c.correct_offline == Some(true))
            .count();
        let answers: Vec<_> = waves
            .iter()
            .map(|c| (&c.file, &c.recognized, &c.recognized_offline))
            .collect();
        let weight = config.activity.motion.laterality_weight;
        assert!(
            right >= least,
            "laterality {weight}: online right on {right} of 12: {answers:?}"
        );
        assert!(
            right_offline >= least,
            "laterality {weight}: offline right on {right_offline} of 12: {answers:?}"
        );
    }
}
