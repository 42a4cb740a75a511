use super::*;
use crate::kinematics::forward_kinematics;

fn identity_map(s: &Skeleton) -> JointMap {
    JointMap {
        joints: s
            .joints
            .iter()
            .map(|j| (j.name.clone(), j.name.clone()))
            .collect(),
    }
}

#[test]
fn a_take_retargeted_onto_its_own_skeleton_keeps_every_joint() {
    let take = crate::parametric::take(crate::parametric::Activity::ArmCircles, 3, 1.0, 2).unwrap();
    let map = identity_map(&take.skeleton);
    let out = retarget(&take, &take.skeleton, &map).unwrap();
    assert_eq!(out.motion.num_frames(), take.motion.num_frames());
    for f in 0..take.motion.num_frames() {
        let a = forward_kinematics(&take.skeleton, take.motion.frame(f)).positions;
        let b = forward_kinematics(&out.skeleton, out.motion.frame(f)).positions;
        for (x, y) in a.iter().zip(&b) {
            assert!((*x - *y).length() < 1e-6, "frame {f}: {x} against {y}");
        }
    }
}

#[test]
fn a_map_must_cover_the_target_and_name_real_joints() {
    let take = crate::parametric::take(crate::parametric::Activity::RaiseArms, 0, 0.5, 1).unwrap();
    let s = &take.skeleton;
    let mut map = identity_map(s);
    let dropped = s.joints[3].name.clone();
    map.joints.remove(&dropped);
    let e = retarget(&take, s, &map).unwrap_err().to_string();
    assert!(e.contains(&dropped), "{e}");
    let mut map = identity_map(s);
    map.joints.insert(s.joints[2].name.clone(), "Tail".into());
    let e = retarget(&take, s, &map).unwrap_err().to_string();
    assert!(e.contains("Tail"), "{e}");
    let mut map = identity_map(s);
    map.joints.insert("Wing".into(), s.joints[2].name.clone());
    let e = retarget(&take, s, &map).unwrap_err().to_string();
    assert!(e.contains("Wing"), "{e}");
}

#[test]
fn a_map_file_reads_and_a_bad_one_names_its_line() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("map.json");
    std::fs::write(&p, r#"{"Hips": "pelvis", "Spine": "spine_01"}"#).unwrap();
    let m = JointMap::read(&p).unwrap();
    assert_eq!(m.joints["Spine"], "spine_01");
    std::fs::write(&p, "{\"Hips\": \"pelvis\",\n \"Spine\": 3}").unwrap();
    let e = JointMap::read(&p).unwrap_err().to_string();
    assert!(e.contains("map.json") && e.contains("line 2"), "{e}");
}
