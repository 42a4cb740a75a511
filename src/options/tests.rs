use super::*;

fn pairs(items: &[(&str, OptionValue)]) -> Vec<(String, OptionValue)> {
    items
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect()
}

fn text(s: &str) -> OptionValue {
    OptionValue::Text(s.to_string())
}

#[test]
fn no_pairs_give_the_library_defaults() {
    let t: TrackerArgs = parse(&[]).unwrap();
    let c = t.config().unwrap();
    let d = TrackerConfig::default();
    assert_eq!(c.filter.particles, d.filter.particles);
    assert_eq!(c.budget, d.budget);
    assert_eq!(c.seed, d.seed);
    assert_eq!(c.activity.motion.rhythm_gain, d.activity.motion.rhythm_gain);
    assert_eq!(c.activity.motion.unknown_fit, d.activity.motion.unknown_fit);
    assert_eq!(c.activity.motion, d.activity.motion);
    assert_eq!(c.alternate, d.alternate);
    assert_eq!(c.likelihood, d.likelihood);
    assert_eq!(c.positioning, d.positioning);
    let axes: TrackerArgs = parse(&pairs(&[("placement_moves", text("axes"))])).unwrap();
    assert_eq!(
        axes.config().unwrap().positioning.neighbourhood,
        crate::tracker::placement::Neighbourhood::Axes
    );
    for (name, want) in [
        ("always", crate::tracker::placement::PrePlace::Always),
        ("never", crate::tracker::placement::PrePlace::Never),
        ("moving", crate::tracker::placement::PrePlace::Moving),
    ] {
        let t: TrackerArgs = parse(&pairs(&[("pre-place", text(name))])).unwrap();
        assert_eq!(t.config().unwrap().positioning.pre_place, want);
    }
    let e: ExtractArgs = parse(&[]).unwrap();
    assert_eq!(e.options().unwrap(), ExtractOptions::default());
    let l: LearnSettings = parse(&[]).unwrap();
    let (lc, ld) = (l.config().unwrap(), LearnConfig::default());
    assert_eq!(lc.points_per_trajectory, ld.points_per_trajectory);
    assert_eq!(lc.min_dims, ld.min_dims);
    assert_eq!(lc.variance, ld.variance);
}

#[test]
fn names_take_underscores_or_dashes_and_switches_take_booleans() {
    let t: TrackerArgs = parse(&pairs(&[
        ("rhythm_gain", text("3.5")),
        ("laterality-weight", text("2.5")),
        ("laterality_min_change", text("0.1")),
        ("turn_weight", text("4")),
        ("travel-weight", text("3")),
        ("facing_weight", text("1.5")),
        ("reach_weight", text("50")),
        ("reach-free", text("0.1")),
        ("step-offset", text("2")),
        ("no_alternate", OptionValue::Flag(true)),
        ("particles", text("7")),
        ("bank_particles", text("300")),
        ("particle-floor", text("15")),
    ]))
    .unwrap();
    assert_eq!(t.rhythm_gain, 3.5);
    let m = t.config().unwrap().activity.motion;
    assert_eq!((m.laterality_weight, m.laterality_min_change), (2.5, 0.1));
    assert_eq!((m.turn_weight, m.travel_weight), (4.0, 3.0));
    assert_eq!(m.facing_weight, 1.5);
    assert_eq!((m.reach_weight, m.reach_free), (50.0, 0.1));
    assert_eq!(t.step_offset, 2.0);
    assert!(t.no_alternate);
    assert_eq!(t.particles, 7);
    assert_eq!(
        t.config().unwrap().budget,
        Some(crate::tracker::ParticleBudget {
            total: 300,
            floor: 15
        })
    );
    let off: TrackerArgs = parse(&pairs(&[("no_alternate", OptionValue::Flag(false))])).unwrap();
    assert!(!off.no_alternate);
}

#[test]
fn bad_names_and_values_are_errors_that_name_the_option() {
    let unknown = parse::<TrackerArgs>(&pairs(&[("particels", text("7"))])).unwrap_err();
    assert!(unknown.to_string().contains("particels"), "{unknown}");
    assert!(unknown.to_string().contains("particles"), "{unknown}");
    let range = parse::<TrackerArgs>(&pairs(&[("switch_prob", text("2"))])).unwrap_err();
    assert!(range.to_string().contains("switch-prob"), "{range}");
    let not_number = parse::<TrackerArgs>(&pairs(&[("seed", text("x"))])).unwrap_err();
    assert!(not_number.to_string().contains("seed"), "{not_number}");
    let flag_value =
        parse::<TrackerArgs>(&pairs(&[("seed", OptionValue::Flag(true))])).unwrap_err();
    assert!(flag_value.to_string().contains("seed"), "{flag_value}");
    let switch_text = parse::<ExtractArgs>(&pairs(&[("shadows", text("1"))])).unwrap_err();
    assert!(switch_text.to_string().contains("shadows"), "{switch_text}");
    let choice = parse::<TrackerArgs>(&pairs(&[("resampling", text("stratified"))])).unwrap_err();
    assert!(choice.to_string().contains("stratified"), "{choice}");
}

#[test]
fn sizes_parse_and_bad_ones_are_refused() {
    assert_eq!(parse_size("320x240").unwrap(), (320, 240));
    assert_eq!(parse_size(" 16 X 8").unwrap(), (16, 8));
    for bad in ["320", "ax240", "320xb", "0x10"] {
        assert!(parse_size(bad).is_err(), "{bad}");
    }
}

#[test]
fn likelihood_rows_zero_scans_every_row() {
    let every: TrackerArgs = parse(&pairs(&[("likelihood_rows", text("0"))])).unwrap();
    assert_eq!(every.config().unwrap().likelihood.min_rows, usize::MAX);
    let some: TrackerArgs = parse(&pairs(&[("likelihood-rows", text("120"))])).unwrap();
    assert_eq!(some.config().unwrap().likelihood.min_rows, 120);
    assert!(parse::<TrackerArgs>(&pairs(&[("likelihood_rows", text("-1"))])).is_err());
}
