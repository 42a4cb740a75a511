//! Tests of the primitive machinery on small synthetic takes (the real-data
//! tests live in `tests/primitives_real.rs`).

use super::*;
use crate::bvh::{self, Bvh, Motion};
use crate::math::{EulerOrder, euler_to_matrix, matrix_to_euler};
use proptest::prelude::*;

const WAVE: &str = include_str!("../../tests/data/wave.bvh");

/// A take on the wave.bvh skeleton: a periodic arm movement (`kind` 0 or 1
/// moves it differently), the whole figure turned by `turn` about y.
fn synth(kind: usize, frames: usize, phase: f64, turn: f64) -> Bvh {
    let mut b = bvh::parse(WAVE.as_bytes(), "<wave>").unwrap();
    let nc = b.skeleton.num_channels();
    let zxy = EulerOrder::from_channels(&b.skeleton.joints[0].channels).unwrap();
    let mut values = Vec::with_capacity(frames * nc);
    for f in 0..frames {
        let t = f as f64 / 30.0 * std::f64::consts::TAU + phase;
        let mut row = vec![0.0; nc];
        row[1] = 95.0;
        let root = [0.1 * t.sin(), 0.05 * t.cos(), 0.2 + 0.1 * (0.5 * t).sin()];
        let r = crate::math::Axis::Y.rotation(turn) * euler_to_matrix(zxy, root);
        row[3..6].copy_from_slice(&matrix_to_euler(zxy, r));
        row[6] = 0.2 * t.sin();
        row[7] = 0.1 * t.cos();
        row[9] = 0.1 * (2.0 * t).sin();
        if kind == 0 {
            row[12] = 1.0 + 0.5 * t.sin();
            row[15] = 0.5 + 0.6 * (t + 0.3).sin();
        } else {
            row[13] = 0.8 * t.sin();
            row[14] = 0.6 * (t + 1.0).cos();
            row[16] = 0.4 * (2.0 * t).sin();
        }
        values.extend(row);
    }
    b.motion = Motion {
        frame_time: 1.0 / 30.0,
        num_channels: nc,
        values,
    };
    b
}

fn takes() -> Vec<Take> {
    let mut v = Vec::new();
    for (i, turn) in [0.0, 1.0, -2.5].iter().enumerate() {
        for kind in 0..2 {
            v.push(Take {
                activity: ["a", "b"][kind].to_string(),
                source: format!("{}_{i}", ["a", "b"][kind]),
                bvh: synth(kind, 95, i as f64 * 0.7, *turn),
            });
        }
    }
    v
}

fn learned() -> PrimitiveSet {
    let config = LearnConfig {
        segmentation: Segmentation::Window(30),
        ..Default::default()
    };
    learn_set(&takes(), &config).unwrap()
}

#[test]
fn learns_one_primitive_per_activity() {
    let set = learned();
    assert_eq!(set.primitives.len(), 2);
    for p in &set.primitives {
        assert_eq!(p.num_trajectories(), 9);
        assert_eq!(p.num_points(), 900);
        assert!(p.variance_kept() >= 0.9);
        assert!(p.dims() >= 1 && p.dims() <= p.angle_dim());
        // Basis columns are orthonormal.
        let k = p.dims();
        for a in 0..k {
            for b in 0..k {
                let dot: f64 = (0..p.angle_dim())
                    .map(|d| p.basis()[d * k + a] * p.basis()[d * k + b])
                    .sum();
                assert!((dot - if a == b { 1.0 } else { 0.0 }).abs() < 1e-10);
            }
        }
    }
}

#[test]
fn fixed_dims_and_full_variance() {
    let t = takes();
    let by = |c: LearnConfig| learn_set(&t, &c).unwrap().primitives[0].dims();
    let dims = by(LearnConfig {
        dims: Some(2),
        ..Default::default()
    });
    assert_eq!(dims, 2);
    let full = &learn_set(
        &t,
        &LearnConfig {
            variance: 1.0,
            ..Default::default()
        },
    )
    .unwrap()
    .primitives[0];
    let p = &learn_set(&t, &LearnConfig::default()).unwrap().primitives[0];
    assert!(full.dims() >= p.dims());
    // Keeping all the variance leaves (next to) nothing unexplained; the
    // default share leaves a residual, and more of one.
    let (rest_full, rest) = (own_reconstruction(full), own_reconstruction(p));
    assert!(
        rest_full < 1e-3,
        "{rest_full} degrees with all the variance"
    );
    assert!(
        rest > 10.0 * rest_full.max(1e-6),
        "{rest} against {rest_full}"
    );
}

#[test]
fn decode_then_encode_is_identity_on_points() {
    let set = learned();
    let p = &set.primitives[0];
    let mut a = vec![0.0; p.angle_dim()];
    let mut z = vec![0.0; p.dims()];
    for i in (0..p.num_points()).step_by(37) {
        p.decode_into(p.point(i), &mut a);
        p.encode_into(&a, &mut z);
        for (x, y) in z.iter().zip(p.point(i)) {
            assert!((x - y).abs() < 1e-12);
        }
    }
}

#[test]
fn frame_from_latent_is_rest_plus_decoded_angles() {
    let set = learned();
    let p = &set.primitives[1];
    let mut frame = vec![7.0; p.skeleton().num_channels()];
    p.frame_from_latent(p.point(5), &mut frame);
    let mut a = vec![0.0; p.angle_dim()];
    p.decode_into(p.point(5), &mut a);
    let mut want = crate::angles::AngleLayout::rest_frame(p.skeleton());
    p.layout.write_channels(&a, &mut want);
    assert_eq!(frame, want);
}

#[test]
fn heading_normalization_removes_a_turn() {
    let b0 = synth(0, 60, 0.3, 0.0);
    let b1 = synth(0, 60, 0.3, 2.0);
    let hj = AngleExtractor::choose_heading_joint(&b0.skeleton, &[&b0.motion]).unwrap();
    assert_eq!(b0.skeleton.joints[hj].name, "Hips");
    let ex = AngleExtractor::new(&b0.skeleton, crate::math::Axis::Y, hj).unwrap();
    let v0 = ex.vectors(&b0.skeleton, &b0.motion, 0, 59, 0.4, None);
    let v1 = ex.vectors(&b1.skeleton, &b1.motion, 0, 59, 0.4, None);
    let worst = v0
        .iter()
        .zip(&v1)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(worst < 1e-9, "{worst}");
}

#[test]
fn each_trajectory_keeps_which_way_its_take_faced() {
    // The takes are turned by 0, 1 and -2.5 radians about the vertical
    // (see `takes`); their trajectories' headings are turned by as much,
    // up to the sway that their different phases give.
    let set = learned();
    for p in &set.primitives {
        let pv = p.provenance();
        assert_eq!(pv.trajectory_headings.len(), p.num_trajectories());
        let of_take = |i: u32| {
            let (s, c) = pv
                .trajectory_takes
                .iter()
                .zip(&pv.trajectory_headings)
                .filter(|(t, _)| **t == i)
                .fold((0.0, 0.0), |(s, c), (_, h)| (s + h.sin(), c + h.cos()));
            s.atan2(c)
        };
        for (i, turn) in [(1, 1.0), (2, -2.5)] {
            let moved = crate::math::wrap_angle(of_take(i) - of_take(0));
            assert!(
                (moved - turn).abs() < 0.05,
                "{}: take {i} {moved}",
                p.activity()
            );
        }
    }
}

#[test]
fn trajectories_are_contiguous_and_progress_runs_0_to_1() {
    let set = learned();
    let p = &set.primitives[0];
    for i in 0..p.num_points() {
        let t = p.trajectory()[i] as usize;
        let len = p.trajectory_len(t);
        let first = i - p.index()[i] as usize;
        assert!((0..len).all(|j| p.trajectory()[first + j] as usize == t));
        assert_eq!(p.progress(first), 0.0);
        assert_eq!(p.progress(first + len - 1), 1.0);
        for steps in [-1000i64, -3, -1, 0, 1, 5, 1000] {
            let want = (p.index()[i] as i64 + steps).clamp(0, len as i64 - 1) as usize + first;
            assert_eq!(p.step_along(i, steps), want);
        }
    }
}

#[test]
fn directions_point_to_the_next_point() {
    let set = learned();
    let p = &set.primitives[0];
    let k = p.dims();
    for i in 0..p.num_points() - 1 {
        let d = p.direction(i);
        let norm: f64 = d.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-9 || norm == 0.0);
        if p.trajectory()[i + 1] == p.trajectory()[i] {
            let step: Vec<f64> = (0..k).map(|j| p.point(i + 1)[j] - p.point(i)[j]).collect();
            let dot: f64 = step.iter().zip(d).map(|(a, b)| a * b).sum();
            let sn: f64 = step.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!(sn < 1e-12 || (dot / sn - 1.0).abs() < 1e-9);
        } else {
            // The last point repeats the step into it.
            assert_eq!(p.direction(i), p.direction(i - 1));
        }
    }
}

#[test]
fn save_load_round_trip_and_replace() {
    let set = learned();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("set");
    set.save(&dir).unwrap();
    let again = set.save(&dir).unwrap_err().to_string();
    assert!(again.contains("--force"), "{again}");
    set.save_replacing(&dir).unwrap();
    let back = PrimitiveSet::load(&dir).unwrap();
    for (a, b) in set.primitives.iter().zip(&back.primitives) {
        assert_eq!(a.activity(), b.activity());
        assert_eq!(a.skeleton(), b.skeleton());
        assert_eq!(a.mean(), b.mean());
        assert_eq!(a.basis(), b.basis());
        assert_eq!(a.points(), b.points());
        assert_eq!(a.directions(), b.directions());
        assert_eq!(a.trajectory(), b.trajectory());
        assert_eq!(a.index(), b.index());
        assert_eq!(a.singular_values(), b.singular_values());
        assert_eq!(a.provenance(), b.provenance());
    }
    let leftovers: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
    assert_eq!(leftovers.len(), 1, "temporary folders left behind");
}

#[test]
fn save_refuses_a_folder_that_is_not_a_set() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("notes.txt"), "mine").unwrap();
    let err = learned()
        .save_replacing(tmp.path())
        .unwrap_err()
        .to_string();
    assert!(err.contains("not an output of primtrack"), "{err}");
    assert!(tmp.path().join("notes.txt").exists());

    // A user's file put into an earlier set is never replaced with it.
    let dir = tmp.path().join("set");
    learned().save(&dir).unwrap();
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let err = learned().save_replacing(&dir).unwrap_err().to_string();
    assert!(err.contains("notes.txt"), "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(PrimitiveSet::load(&dir).is_ok());
}

#[test]
fn load_names_what_is_wrong() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("set");
    learned().save(&dir).unwrap();
    let meta = dir.join(SET_FILE);
    let text = std::fs::read_to_string(&meta).unwrap();

    std::fs::write(&meta, text.replace("\"version\": 1", "\"version\": 99")).unwrap();
    let e = PrimitiveSet::load(&dir).unwrap_err().to_string();
    assert!(e.contains("version") && e.contains(SET_FILE), "{e}");

    std::fs::write(&meta, "{ not json").unwrap();
    let e = PrimitiveSet::load(&dir).unwrap_err().to_string();
    assert!(e.contains("not valid JSON"), "{e}");

    std::fs::write(&meta, &text).unwrap();
    let points = dir.join("a.points.npy");
    let bytes = std::fs::read(&points).unwrap();
    std::fs::write(&points, &bytes[..bytes.len() / 2]).unwrap();
    let e = PrimitiveSet::load(&dir).unwrap_err().to_string();
    assert!(e.contains("a.points.npy"), "{e}");

    // Right file, wrong shape: the mean where the points belong.
    std::fs::copy(dir.join("a.mean.npy"), &points).unwrap();
    let e = PrimitiveSet::load(&dir).unwrap_err().to_string();
    assert!(
        e.contains("a.points.npy") && (e.contains("shape") || e.contains("ndim")),
        "{e}"
    );

    // A non-finite value.
    std::fs::write(&points, &bytes).unwrap();
    let mean_path = dir.join("b.mean.npy");
    let mut mean: Vec<f64> = {
        use ndarray_npy::ReadNpyExt;
        ndarray::Array1::<f64>::read_npy(std::fs::File::open(&mean_path).unwrap())
            .unwrap()
            .to_vec()
    };
    mean[3] = f64::NAN;
    ndarray_npy::write_npy(&mean_path, &ndarray::Array1::from(mean)).unwrap();
    let e = PrimitiveSet::load(&dir).unwrap_err().to_string();
    assert!(e.contains("mean[3] is not finite"), "{e}");
}

/// `.npy` bytes with `header` as the header dictionary (version 1), padded
/// as numpy pads it, then `data`.
fn npy_bytes(header: &str, data: &[u8]) -> Vec<u8> {
    let mut h = header.to_string();
    while !(10 + h.len() + 1).is_multiple_of(64) {
        h.push(' ');
    }
    h.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(h.len() as u16).to_le_bytes());
    out.extend_from_slice(h.as_bytes());
    out.extend_from_slice(data);
    out
}

/// Issue 16: sizes in a set's files are checked against the data present
/// before anything is allocated, and nothing in them can panic the loader.
#[test]
fn crafted_set_files_are_refused_without_allocating_issue_16() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("set");
    learned().save(&dir).unwrap();
    let points = dir.join("a.points.npy");
    let good = std::fs::read(&points).unwrap();
    let load_err = |bytes: &[u8]| {
        std::fs::write(&points, bytes).unwrap();
        let e = PrimitiveSet::load(&dir).unwrap_err().to_string();
        std::fs::write(&points, &good).unwrap();
        assert!(e.contains("a.points.npy"), "{e}");
        e
    };
    // A shape of 2^40 x 3 doubles (24 TiB) over 8 bytes of data.
    let huge = "{'descr': '<f8', 'fortran_order': False, 'shape': (1099511627776, 3), }";
    let e = load_err(&npy_bytes(huge, &[0; 8]));
    assert!(e.contains("needs more than the 8 bytes"), "{e}");
    // A shape whose byte count overflows.
    let e = load_err(&npy_bytes(
        "{'descr': '<f8', 'fortran_order': False, 'shape': (18446744073709551615, 2), }",
        &[],
    ));
    assert!(e.contains("needs more than"), "{e}");
    // A version-2 header that claims 4 GB.
    let mut v2 = b"\x93NUMPY\x02\x00".to_vec();
    v2.extend_from_slice(&u32::MAX.to_le_bytes());
    v2.extend_from_slice(b"{'descr'");
    assert!(load_err(&v2).contains("header of 4294967295 bytes"));
    // Brackets nested deep enough to exhaust the header parser's stack.
    let nested = format!("{}{}", "(".repeat(5000), ")".repeat(5000));
    assert!(load_err(&npy_bytes(&nested, &[])).contains("nests brackets"));
    assert!(load_err(b"\x93NUM").contains("not an .npy file"));
    assert!(load_err(&good[..good.len() - 1]).contains("a.points.npy"));

    // Skeletons the BVH writer could not write back, or that nest deeper
    // than the parser reads.
    let meta_path = dir.join(SET_FILE);
    let text = std::fs::read_to_string(&meta_path).unwrap();
    let meta: serde_json::Value = serde_json::from_str(&text).unwrap();
    let with_skeleton = |edit: &dyn Fn(&mut Vec<serde_json::Value>)| {
        let mut m = meta.clone();
        edit(m["skeleton"].as_array_mut().unwrap());
        std::fs::write(&meta_path, m.to_string()).unwrap();
        let e = PrimitiveSet::load(&dir).unwrap_err().to_string();
        std::fs::write(&meta_path, &text).unwrap();
        assert!(e.contains(SET_FILE), "{e}");
        e
    };
    let e = with_skeleton(&|sk| {
        let first = sk[0].clone();
        for i in 0..crate::bvh::MAX_JOINT_DEPTH + 5 {
            let mut j = first.clone();
            j["name"] = format!("extra{i}").into();
            j["parent"] = (sk.len() - 1).into();
            j["channels"] = serde_json::json!([]);
            sk.push(j);
        }
    });
    assert!(e.contains("nested deeper than 256"), "{e}");
    let e = with_skeleton(&|sk| sk[1]["name"] = sk[0]["name"].clone());
    assert!(e.contains("duplicate name"), "{e}");
    let e = with_skeleton(&|sk| sk[1]["name"] = "Chest {".into());
    assert!(e.contains("ends with '{'"), "{e}");
    let e = with_skeleton(&|sk| sk[0]["offset"] = serde_json::json!([1e300, 0.0, 0.0]));
    assert!(e.contains("offset beyond"), "{e}");
    let e = with_skeleton(&|sk| sk[1]["channels"] = serde_json::json!(["Xrotation", "Xrotation"]));
    assert!(e.contains("distinct"), "{e}");
    assert!(PrimitiveSet::load(&dir).is_ok());
}

#[test]
fn projection_prefers_the_primitive_of_the_motion() {
    let set = learned();
    let t = synth(1, 90, 2.0, 0.7);
    let proj = project(&set, &t.skeleton, &t.motion).unwrap();
    let (a, b) = (proj[0].summary(), proj[1].summary());
    assert_eq!(b.activity, "b");
    assert!(b.mean_angle_error_deg < a.mean_angle_error_deg);
    assert!(b.mean_angle_error_deg < 5.0, "{}", b.mean_angle_error_deg);
    assert!(
        proj[1]
            .frames
            .iter()
            .all(|f| (0.0..=1.0).contains(&f.progress))
    );
}

#[test]
fn learn_rejects_mixed_rigs() {
    let mut t = takes();
    t[1].bvh.skeleton.joints[2].name.push('x');
    let e = learn_set(&t, &LearnConfig::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("skeleton differs") && e.contains("b_0"), "{e}");
}

#[test]
fn learn_joins_takes_whose_offsets_differ() {
    let t = takes();
    let plain = learn_set(&t, &LearnConfig::default()).unwrap();
    let mut other = t.clone();
    for tk in &mut other[1..] {
        tk.bvh.skeleton.joints[2].offset.y += 1.0;
    }
    let joined = learn_set(&other, &LearnConfig::default()).unwrap();
    // The set's skeleton is the first take's, and the angles carry over.
    assert_eq!(
        joined.skeleton(),
        Some(&set_skeleton(&t[0].bvh, crate::math::Axis::Y))
    );
    for (a, b) in plain.primitives.iter().zip(&joined.primitives) {
        assert_eq!(a.points(), b.points());
    }
}

#[test]
fn activity_names_are_checked() {
    assert!(check_activity_name("wave-left-hand").is_ok());
    assert!(check_activity_name("").is_err());
    assert!(check_activity_name("../x").is_err());
    assert!(check_activity_name(".hidden").is_err());
}

fn points_strategy() -> impl Strategy<Value = (usize, Vec<f64>, Vec<f64>)> {
    (1usize..=24, 1usize..300).prop_flat_map(|(k, n)| {
        (
            Just(k),
            prop::collection::vec(-3.0..3.0f64, n * k),
            prop::collection::vec(-4.0..4.0f64, k),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn tree_matches_brute_force((k, pts, q) in points_strategy()) {
        let tree = index::LatentIndex::build(&pts, k);
        prop_assert_eq!(tree.has_tree(), k <= MAX_TREE_DIMS);
        let want = nearest_brute_force(&pts, k, &q);
        let got = tree.nearest(&q).unwrap_or_else(|| nearest_brute_force(&pts, k, &q));
        prop_assert!((got.1 - want.1).abs() <= 1e-12 * (1.0 + want.1));
        let d: f64 = pts[got.0 * k..(got.0 + 1) * k].iter().zip(&q).map(|(a, b)| (a - b) * (a - b)).sum();
        prop_assert!((d - got.1).abs() <= 1e-12 * (1.0 + d));
    }

    #[test]
    fn tree_copes_with_duplicate_points(k in 1usize..6, n in 1usize..200, q in -1.0..1.0f64) {
        let pts = vec![0.5; n * k];
        let tree = index::LatentIndex::build(&pts, k);
        let query = vec![q; k];
        let got = tree.nearest(&query).unwrap();
        prop_assert!((got.1 - k as f64 * (q - 0.5).powi(2)).abs() < 1e-12);
    }
}

#[test]
fn own_reconstruction_matches_the_residual_of_the_data() {
    // One take, cut whole: the training data is easy to rebuild here.
    let take = Take {
        activity: "a".into(),
        source: "a_0".into(),
        bvh: synth(0, 80, 0.2, 0.5),
    };
    let config = LearnConfig {
        segmentation: Segmentation::Whole,
        dims: Some(1),
        ..Default::default()
    };
    let p = learn_primitive(&[&take], &config).unwrap();
    let (sk, m) = (&take.bvh.skeleton, &take.bvh.motion);
    let hj = sk.joint_index(&p.provenance().heading_joint).unwrap();
    let ex = AngleExtractor::new(sk, p.provenance().up, hj).unwrap();
    let v = ex.vectors(sk, m, 0, 79, p.provenance().start_heading, None);
    let d = p.angle_dim();
    let data = resample(&v, d, 100);
    let mut z = vec![0.0; p.dims()];
    let mut back = vec![0.0; d];
    let mut sq = 0.0;
    for (i, x) in data.chunks_exact(d).enumerate() {
        p.encode_into(x, &mut z);
        for (a, b) in z.iter().zip(p.point(i)) {
            assert!((a - b).abs() < 1e-9);
        }
        p.decode_into(&z, &mut back);
        sq += x
            .iter()
            .zip(&back)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>();
    }
    let brute = (sq / data.len() as f64).sqrt().to_degrees();
    assert!(brute > 0.01);
    assert!(
        (brute - own_reconstruction(&p)).abs() < 1e-9 * (1.0 + brute),
        "{brute}"
    );
}

#[test]
fn per_trajectory_records_of_the_wrong_length_or_value_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("set");
    learned().save(&dir).unwrap();
    let meta_path = dir.join(SET_FILE);
    let text = std::fs::read_to_string(&meta_path).unwrap();
    let meta: serde_json::Value = serde_json::from_str(&text).unwrap();
    let with = |field: &str, value: serde_json::Value| {
        let mut m = meta.clone();
        m["primitives"][0]["provenance"][field] = value;
        std::fs::write(&meta_path, m.to_string()).unwrap();
        let r = PrimitiveSet::load(&dir)
            .map(|_| ())
            .map_err(|e| e.to_string());
        std::fs::write(&meta_path, &text).unwrap();
        r
    };
    let n = meta["primitives"][0]["trajectories"].as_u64().unwrap() as usize;
    for (field, good, bad_value) in [
        (
            "trajectory_seconds",
            serde_json::json!(1.0),
            serde_json::json!(-1.0),
        ),
        (
            "trajectory_turns",
            serde_json::json!(0.5),
            serde_json::json!("nan"),
        ),
        (
            "trajectory_travel",
            serde_json::json!([10.0, 0.0]),
            serde_json::json!([1.0]),
        ),
        (
            "trajectory_headings",
            serde_json::json!(-0.3),
            serde_json::json!(null),
        ),
    ] {
        assert_eq!(
            with(field, serde_json::json!(vec![good.clone(); n])),
            Ok(()),
            "{field}"
        );
        // Absent (an older set) is fine too.
        assert_eq!(with(field, serde_json::json!([])), Ok(()), "{field}");
        let short = with(field, serde_json::json!(vec![good.clone(); n + 1])).unwrap_err();
        assert!(short.contains(SET_FILE) && short.contains(field), "{short}");
        let mut values = vec![good.clone(); n];
        values[0] = bad_value;
        assert!(with(field, serde_json::json!(values)).is_err(), "{field}");
    }
}

#[test]
fn augmented_takes_add_smaller_slower_copies_of_each_take() {
    // Every latent dimension kept, so decoded points are the stored angles.
    let plain = LearnConfig {
        segmentation: Segmentation::Whole,
        variance: 1.0,
        ..Default::default()
    };
    let augmented = LearnConfig {
        augment: Augment::parse_list("0.5:2").unwrap(),
        ..plain.clone()
    };
    let a = &learn_set(&takes(), &plain).unwrap().primitives[0];
    let b = &learn_set(&takes(), &augmented).unwrap().primitives[0];
    assert_eq!(b.num_trajectories(), 2 * a.num_trajectories());
    let pb = b.provenance();
    assert_eq!(pb.augment, augmented.augment);
    // The takes' trajectories, then their variants, each a take of its own
    // naming its file again.
    assert_eq!(pb.trajectory_takes, vec![0, 1, 2, 3, 4, 5]);
    assert_eq!(pb.files[3..], a.provenance().files[..]);
    let d = a.angle_dim();
    let np = a.trajectory_len(0);
    let (mut o, mut v, mut o0) = (vec![0.0; d], vec![0.0; d], vec![0.0; d]);
    let mut scaled = 0;
    for t in 0..a.num_trajectories() {
        assert!(
            (pb.trajectory_seconds[t + 3] - 2.0 * a.provenance().trajectory_seconds[t]).abs()
                < 1e-12
        );
        let (first_a, first_own, first_var) = (t * np, t * np, (t + 3) * np);
        a.decode_into(a.point(first_a), &mut o0);
        for i in 0..np {
            a.decode_into(a.point(first_a + i), &mut o);
            b.decode_into(b.point(first_own + i), &mut v);
            // The take itself is learned as before.
            assert!(o.iter().zip(&v).all(|(x, y)| (x - y).abs() < 1e-6));
            b.decode_into(b.point(first_var + i), &mut v);
            for c in 0..d {
                let half = o0[c] + 0.5 * (o[c] - o0[c]);
                // A limb's angle halves its excursion from the take's first
                // frame; the root's chain moves as in the take.
                assert!(
                    (v[c] - half).abs() < 1e-6 || (v[c] - o[c]).abs() < 1e-6,
                    "trajectory {t}, point {i}, angle {c}: {} against {half} or {}",
                    v[c],
                    o[c]
                );
                if (o[c] - o0[c]).abs() > 0.05 && (v[c] - half).abs() < 1e-6 {
                    scaled += 1;
                }
            }
        }
    }
    assert!(scaled > 100, "{scaled} angles scaled");

    // Written and read back with the variants recorded.
    let dir = tempfile::tempdir().unwrap();
    let set = learn_set(&takes(), &augmented).unwrap();
    set.save(&dir.path().join("set")).unwrap();
    let back = PrimitiveSet::load(&dir.path().join("set")).unwrap();
    assert_eq!(back.primitives[0].provenance().augment, augmented.augment);
}

#[test]
fn augment_lists_parse_and_bad_ones_are_named() {
    assert!(Augment::parse_list("").unwrap().is_empty());
    let two = Augment::parse_list("0.6:1.6, 0.8:1.2").unwrap();
    assert_eq!(
        two,
        vec![
            Augment {
                amplitude: 0.6,
                slowdown: 1.6
            },
            Augment {
                amplitude: 0.8,
                slowdown: 1.2
            }
        ]
    );
    assert_eq!(
        Augment::parse_list(&Augment::list_to_string(&two)).unwrap(),
        two
    );
    for bad in ["0.6", "0:1", "a:1", "1:-2", "1:inf"] {
        let e = Augment::parse_list(bad).unwrap_err().to_string();
        assert!(e.contains(bad), "{bad}: {e}");
    }
    let config = LearnConfig {
        augment: vec![Augment {
            amplitude: f64::NAN,
            slowdown: 1.0,
        }],
        ..Default::default()
    };
    assert!(learn_set(&takes(), &config).is_err());
}

/// A take whose chest sits at gimbal lock (middle angle 90 degrees), its
/// turn written as `split` on the first angle and the rest on the third:
/// the same rotations whatever `split`.
fn locked_chest(split: f64) -> Bvh {
    let mut b = synth(0, 90, 0.0, 0.0);
    let nc = b.skeleton.num_channels();
    for (f, row) in b.motion.values.chunks_exact_mut(nc).enumerate() {
        let t = f as f64 / 30.0 * std::f64::consts::TAU;
        let turn = 0.4 * t.sin();
        row[6] = turn - split;
        row[7] = std::f64::consts::FRAC_PI_2;
        row[8] = split;
    }
    b
}

#[test]
fn a_joint_at_gimbal_lock_is_learned_from_its_rotations_not_its_euler_split() {
    let takes: Vec<Take> = [0.0, 0.6]
        .iter()
        .map(|&s| Take {
            activity: "a".into(),
            source: format!("a_{s}"),
            bvh: locked_chest(s),
        })
        .collect();
    // Every variance kept and a point a frame: decoding gives the frames.
    let config = LearnConfig {
        segmentation: Segmentation::Whole,
        variance: 1.0,
        points_per_trajectory: 90,
        joint_frames: true,
        ..Default::default()
    };
    let set = learn_set(&takes, &config).unwrap();
    let p = &set.primitives[0];
    let chest = p.skeleton().joint_index("Chest").unwrap();
    assert!(
        p.parts().joint_frames.iter().any(|f| f.joint == chest),
        "the chest gets a joint frame"
    );
    // The two takes hold the same rotations, so their trajectories are one.
    assert_eq!(p.num_trajectories(), 2);
    let n = p.trajectory_len(0);
    let d = p.angle_dim();
    let (mut a, mut b) = (vec![0.0; d], vec![0.0; d]);
    for i in 0..n {
        p.decode_vector_into(p.point(i), &mut a);
        p.decode_vector_into(p.point(n + i), &mut b);
        let gap = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(gap < 1e-9, "point {i}: the takes' vectors differ by {gap}");
    }
    // Decoding gives the file's rotations back.
    let zxy = EulerOrder::from_channels(&p.skeleton().joints[chest].channels).unwrap();
    let mut frame = vec![0.0; p.skeleton().num_channels()];
    let take = &takes[1].bvh.motion;
    let mut worst = 0.0f64;
    for i in 0..n {
        p.frame_from_latent(p.point(n + i), &mut frame);
        let f = take.frame(i);
        let want = euler_to_matrix(zxy, [f[6], f[7], f[8]]);
        let got = euler_to_matrix(zxy, [frame[6], frame[7], frame[8]]);
        worst = worst.max(
            (want - got)
                .abs()
                .to_cols_array()
                .into_iter()
                .fold(0.0, f64::max),
        );
    }
    assert!(worst < 1e-6, "decoded chest off by {worst}");
    // The frames survive saving.
    let tmp = tempfile::tempdir().unwrap();
    set.save(&tmp.path().join("s")).unwrap();
    let back = PrimitiveSet::load(&tmp.path().join("s")).unwrap();
    let q = &back.primitives[0];
    assert_eq!(q.parts().joint_frames.len(), p.parts().joint_frames.len());
    for (x, y) in q.parts().joint_frames.iter().zip(&p.parts().joint_frames) {
        assert_eq!((x.joint, x.order, x.comps), (y.joint, y.order, y.comps));
        assert!(
            (x.rotation - y.rotation)
                .abs()
                .to_cols_array()
                .iter()
                .all(|e| *e < 1e-12)
        );
    }
    let (mut fa, mut fb) = (frame.clone(), frame.clone());
    p.frame_from_latent(p.point(3), &mut fa);
    q.frame_from_latent(q.point(3), &mut fb);
    assert!(fa.iter().zip(&fb).all(|(x, y)| (x - y).abs() < 1e-9));
    // A frame naming no joint, or holding no rotation, is refused by name.
    let meta = tmp.path().join("s").join(SET_FILE);
    let text = std::fs::read_to_string(&meta).unwrap();
    let edits: [(&str, serde_json::Value, &str); 2] = [
        ("joint", serde_json::json!("Nope"), "\"Nope\""),
        (
            "rotation",
            serde_json::json!([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]),
            "joint frame",
        ),
    ];
    for (k, (field, value, says)) in edits.into_iter().enumerate() {
        let bad = tmp.path().join(format!("bad{k}"));
        std::fs::create_dir(&bad).unwrap();
        for e in std::fs::read_dir(tmp.path().join("s")).unwrap() {
            let e = e.unwrap();
            std::fs::copy(e.path(), bad.join(e.file_name())).unwrap();
        }
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["primitives"][0]["joint_frames"][0][field] = value;
        std::fs::write(bad.join(SET_FILE), v.to_string()).unwrap();
        let err = PrimitiveSet::load(&bad).unwrap_err().to_string();
        assert!(err.contains(says), "{err}");
        assert!(err.contains(SET_FILE), "the error names the file: {err}");
    }
}
