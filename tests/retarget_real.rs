//! Retargeting on the shared data: a CMU take (iClone rig) onto the Bandai
//! skeleton, checked bone by bone against the original.

use glam::DVec3;
use primtrack::bvh::Bvh;
use primtrack::kinematics::forward_kinematics;
use primtrack::retarget::{JointMap, retarget};
mod common;

/// Angle in degrees between two vectors.
fn angle(a: DVec3, b: DVec3) -> f64 {
    a.normalize()
        .dot(b.normalize())
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

/// Per bone (target joint, target child), the largest angle over the frames
/// between its direction in `out` and the mapped source bone's in `src`.
fn bone_errors(src: &Bvh, out: &Bvh, map: &JointMap) -> Vec<(String, f64)> {
    let of = map.resolve(&src.skeleton, &out.skeleton).unwrap();
    let t = &out.skeleton;
    let mut worst = Vec::new();
    for (c, joint) in t.joints.iter().enumerate() {
        let Some(p) = joint.parent else { continue };
        let (Some(sp), Some(sc)) = (of[p], of[c]) else {
            continue;
        };
        let mut max: f64 = 0.0;
        for f in 0..src.motion.num_frames() {
            let a = forward_kinematics(&src.skeleton, src.motion.frame(f)).positions;
            let b = forward_kinematics(t, out.motion.frame(f)).positions;
            max = max.max(angle(b[c] - b[p], a[sc] - a[sp]));
        }
        worst.push((format!("{}->{}", t.joints[p].name, joint.name), max));
    }
    worst
}

/// A CMU walk (iClone rig) onto the Bandai skeleton through the built-in
/// map: every mapped bone points as the original's.
#[test]
fn a_cmu_walk_onto_the_bandai_skeleton_keeps_its_bone_directions() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let src = primtrack::bvh::read(data.join("cmu/002_01.bvh")).unwrap();
    let bandai = primtrack::bvh::read(data.join("bandai/bvh/walk_normal_001.bvh"))
        .or_else(|_| primtrack::bvh::read(data.join("bandai/bvh/wave-left-hand_normal_001.bvh")))
        .unwrap();
    let map = JointMap::builtin(&src.skeleton, &bandai.skeleton).expect("built-in map");
    assert!(JointMap::builtin(&bandai.skeleton, &bandai.skeleton).is_none());
    let out = retarget(&src, &bandai.skeleton, &map).unwrap();
    let errors = bone_errors(&src, &out, &map);
    assert_eq!(errors.len(), 20);
    for (bone, max) in &errors {
        eprintln!("{bone:<24} {max:6.2} deg");
    }
    // A bone from a joint with one mapped child points exactly as the
    // original's. Where a joint has several (the hips' three, the chest's
    // three), one rotation cannot match the two rigs' different rest angles
    // between those branches: the best fit leaves each within 6 degrees.
    let branching = ["Hips->", "Chest->"];
    for (bone, max) in &errors {
        let bound = if branching.iter().any(|b| bone.starts_with(b)) {
            6.0
        } else {
            0.01
        };
        assert!(*max < bound, "{bone}: {max:.2} degrees off (bound {bound})");
    }
    // The figure stays on its feet: the hips at their height over the ground.
    let first = forward_kinematics(&out.skeleton, out.motion.frame(0)).positions;
    let hips = out.skeleton.joint_index("Hips").unwrap();
    let toes = out.skeleton.joint_index("Toes_L").unwrap();
    let rise = first[hips].y - first[toes].y;
    assert!((70.0..110.0).contains(&rise), "hips {rise} above the toes");
}

/// `learn` takes a CMU take beside Bandai ones, retargeted through the
/// built-in map; a take on a rig no map covers is refused by name, and
/// `--joint-map` covers it.
#[test]
fn learn_puts_takes_from_another_rig_on_the_set_skeleton() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let data = data.canonicalize().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let walk = |i: usize| data.join(format!("bandai/bvh/walk_normal_00{i}.bvh"));
    let cmu = data.join("cmu/002_01.bvh");
    let arg = |p: &std::path::Path| p.display().to_string();
    let with_cmu = format!("walk={}", arg(&cmu));
    let out = common::primtrack(
        &[
            "learn",
            "--out",
            "set",
            &arg(&walk(1)),
            &arg(&walk(2)),
            &with_cmu,
        ],
        d,
    );
    common::ok(&out);
    let set = primtrack::PrimitiveSet::load(&d.join("set")).unwrap();
    let walk_prim = &set.primitives[0];
    assert_eq!(walk_prim.provenance().files.len(), 3);
    assert_eq!(
        set.skeleton().unwrap().joints.len(),
        primtrack::bvh::read(walk(1)).unwrap().skeleton.joints.len()
    );
    // A rig no built-in map covers.
    let other =
        primtrack::parametric::take(primtrack::parametric::Activity::WaveLeftHand, 0, 1.0, 3)
            .unwrap();
    primtrack::bvh::write(&other, d.join("other.bvh")).unwrap();
    let out = common::primtrack(
        &["learn", "--out", "no", &arg(&walk(1)), "walk=other.bvh"],
        d,
    );
    assert!(!out.status.success());
    let e = common::stderr(&out);
    assert!(e.contains("other.bvh") && e.contains("--joint-map"), "{e}");
    assert!(!d.join("no").exists());
    // A map that leaves out a joint is refused by the joint's name.
    std::fs::write(d.join("map.json"), r#"{"Hips": "Hips"}"#).unwrap();
    let out = common::primtrack(
        &[
            "learn",
            "--out",
            "no",
            "--joint-map",
            "map.json",
            &arg(&walk(1)),
            "walk=other.bvh",
        ],
        d,
    );
    common::fails(&out, "Spine");
    // --skeleton: the set stands on the given file's skeleton.
    let out = common::primtrack(
        &[
            "learn",
            "--out",
            "on2",
            "--skeleton",
            &arg(&walk(2)),
            &arg(&walk(1)),
        ],
        d,
    );
    common::ok(&out);
    let on2 = primtrack::PrimitiveSet::load(&d.join("on2")).unwrap();
    let want = primtrack::primitives::set_skeleton(
        &primtrack::bvh::read(walk(2)).unwrap(),
        primtrack::math::Axis::Y,
    );
    assert_eq!(on2.skeleton().unwrap(), &want);
}
