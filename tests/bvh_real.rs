//! Every real BVH file in the data folder parses, round-trips through the
//! writer, and keeps its bone lengths under forward kinematics.

mod common;

use primtrack::{angles::AngleLayout, bvh, kinematics};

fn real_files() -> Option<Vec<std::path::PathBuf>> {
    let d = common::data_dir()?;
    let mut files = common::files_with_ext(&d.join("bandai/bvh"), "bvh");
    let bandai = files.len();
    files.extend(common::files_with_ext(&d.join("cmu"), "bvh"));
    assert!(bandai >= 100, "expected the Bandai takes, found {bandai}");
    assert!(files.len() > bandai + 10, "expected the CMU takes");
    Some(files)
}

/// Values differ by no more than the printed precision allows (the writer
/// prints shortest round-trip text of degrees, so only the degree/radian
/// conversion can differ, by an ulp or so).
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(1.0)
}

#[test]
fn all_real_files_round_trip() {
    let Some(files) = real_files() else { return };
    for path in &files {
        let b = bvh::read(path).unwrap_or_else(|e| panic!("{e}"));
        assert!(b.motion.num_frames() > 0, "{}", path.display());
        let text = bvh::to_string(&b);
        let back = bvh::parse(text.as_bytes(), "written").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back.skeleton, b.skeleton, "{}", path.display());
        assert_eq!(back.motion.num_frames(), b.motion.num_frames());
        assert_eq!(back.motion.frame_time, b.motion.frame_time);
        for (i, (x, y)) in b.motion.values.iter().zip(&back.motion.values).enumerate() {
            assert!(close(*x, *y), "{} value {i}: {x} vs {y}", path.display());
        }
    }
}

#[test]
fn real_skeletons_have_expected_shapes() {
    let Some(d) = common::data_dir() else { return };
    let b = bvh::read(d.join("bandai/bvh/wave-left-hand_normal_001.bvh")).unwrap();
    assert_eq!(b.skeleton.joints.len(), 22);
    assert!(b.skeleton.joints.iter().all(|j| j.channels.len() == 6));
    assert!((b.motion.frame_rate() - 30.0).abs() < 0.01);
    let mut sizes = std::collections::BTreeSet::new();
    for p in common::files_with_ext(&d.join("cmu"), "bvh") {
        let b = bvh::read(&p).unwrap();
        sizes.insert(b.skeleton.joints.len());
        let root = &b.skeleton.joints[0];
        let order: Vec<_> = root.channels.iter().filter(|c| c.is_rotation()).collect();
        assert_eq!(
            order,
            [
                &bvh::Channel::Zrotation,
                &bvh::Channel::Yrotation,
                &bvh::Channel::Xrotation
            ]
        );
    }
    assert_eq!(sizes.into_iter().collect::<Vec<_>>(), vec![100, 101]);
}

#[test]
fn fk_preserves_bone_lengths_on_real_files() {
    let Some(files) = real_files() else { return };
    let mut checked = 0usize;
    for path in &files {
        let b = bvh::read(path).unwrap();
        let sk = &b.skeleton;
        let m = &b.motion;
        // A joint whose position channels change over time (the root, Bandai's
        // Hips) has no fixed bone length; every other joint's distance to its
        // parent is its OFFSET length. (Exported files jitter in the 13th digit:
        // "constant" means within 1e-6.)
        let moving: Vec<bool> = sk
            .joints
            .iter()
            .map(|j| {
                j.channels.iter().enumerate().any(|(k, c)| {
                    !c.is_rotation()
                        && m.frames().any(|f| {
                            (f[j.first_channel + k] - m.frame(0)[j.first_channel + k]).abs() > 1e-6
                        })
                })
            })
            .collect();
        let mut pose = kinematics::Pose::default();
        for frame in m.frames() {
            kinematics::forward_kinematics_into(sk, frame, &mut pose);
            for (i, j) in sk.joints.iter().enumerate() {
                let Some(p) = j.parent else { continue };
                if moving[i] {
                    continue;
                }
                let len = (pose.positions[i] - pose.positions[p]).length();
                let want = j.offset.length();
                assert!(
                    (len - want).abs() <= 1e-6 * want.max(1e-3),
                    "{} joint {}: {len} vs {want}",
                    path.display(),
                    j.name
                );
                checked += 1;
            }
        }
        let names: Vec<_> = sk
            .joints
            .iter()
            .zip(&moving)
            .filter(|(_, m)| **m)
            .map(|(j, _)| j.name.clone())
            .collect();
        assert!(names.len() <= 2, "{} {names:?}", path.display());
    }
    assert!(checked > 1_000_000, "checked only {checked} bones");
}

#[test]
fn angle_vectors_unwrap_and_invert_on_real_files() {
    let Some(files) = real_files() else { return };
    for path in files.iter().step_by(7) {
        let b = bvh::read(path).unwrap();
        let layout = AngleLayout::new(&b.skeleton);
        let d = layout.dim();
        let v = layout.vectors(&b.motion);
        // No jump of 2*pi (or anything near it) between consecutive frames.
        for f in 1..b.motion.num_frames() {
            for k in 0..d {
                let jump = (v[f * d + k] - v[(f - 1) * d + k]).abs();
                assert!(jump <= std::f64::consts::PI, "{} frame {f}", path.display());
            }
        }
        // Written back into channels, every frame gives the same pose.
        for (f, frame) in b.motion.frames().enumerate().step_by(5) {
            let mut back = frame.to_vec();
            layout.write_channels(&v[f * d..(f + 1) * d], &mut back);
            let p0 = kinematics::forward_kinematics(&b.skeleton, frame);
            let p1 = kinematics::forward_kinematics(&b.skeleton, &back);
            for (a, c) in p0.positions.iter().zip(&p1.positions) {
                assert!((*a - *c).length() < 1e-9, "{} frame {f}", path.display());
            }
        }
    }
}
