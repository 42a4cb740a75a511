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

    // The punch has no primitive: never recognized, reported as such.
    let punch = r.activities.iter().find(|s| s.name == "punch").unwrap();
    assert_eq!(punch.description, "activity without a primitive");
    assert_eq!(punch.accuracy_a, 0.0);

    assert_eq!(r.particles.len(), 2);
    assert!(
        r.particles
            .iter()
            .all(|p| p.frames > 0 && p.joint_cm.is_finite())
    );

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
