//! Motion from one rig played on another skeleton: each mapped bone keeps
//! its world direction, re-expressed in the rest frames of the target
//! skeleton, so that takes from another rig can join a primitive set.
//!
//! A [`JointMap`] names, for each joint of the target skeleton, the source
//! joint it follows. Per frame, the source's joints are placed by forward
//! kinematics; then, parents first, each target joint is turned so that its
//! bones (to its mapped children) point as the source's do: the smallest
//! turn for one child, the best fit over all of them (Kabsch) for several,
//! which also fixes the twist. The mapped joint with position channels
//! (the hips) follows the source's, scaled by the ratio of the two rigs'
//! bone lengths. A joint with no mapped child keeps its parent's
//! orientation.

use crate::bvh::{Bvh, Motion, Skeleton};
use crate::error::{Error, Result};
use crate::kinematics::{Pose, forward_kinematics_into};
use crate::math::{EulerOrder, matrix_to_euler_near};
use glam::{DMat3, DQuat, DVec3};
use std::collections::BTreeMap;
use std::path::Path;

/// For each joint of the target skeleton, the source joint it follows.
#[derive(Debug, Clone, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(transparent)]
pub struct JointMap {
    /// Target joint name to source joint name.
    pub joints: BTreeMap<String, String>,
}

/// The iClone (Character Creator) rig of the CMU takes onto the Bandai
/// skeleton.
const ICLONE_TO_BANDAI: [(&str, &str); 21] = [
    ("Hips", "CC_Base_Hip"),
    ("Spine", "CC_Base_Waist"),
    ("Chest", "CC_Base_Spine02"),
    ("Neck", "CC_Base_NeckTwist01"),
    ("Head", "CC_Base_Head"),
    ("Shoulder_L", "CC_Base_L_Clavicle"),
    ("UpperArm_L", "CC_Base_L_Upperarm"),
    ("LowerArm_L", "CC_Base_L_Forearm"),
    ("Hand_L", "CC_Base_L_Hand"),
    ("Shoulder_R", "CC_Base_R_Clavicle"),
    ("UpperArm_R", "CC_Base_R_Upperarm"),
    ("LowerArm_R", "CC_Base_R_Forearm"),
    ("Hand_R", "CC_Base_R_Hand"),
    ("UpperLeg_L", "CC_Base_L_Thigh"),
    ("LowerLeg_L", "CC_Base_L_Calf"),
    ("Foot_L", "CC_Base_L_Foot"),
    ("Toes_L", "CC_Base_L_ToeBase"),
    ("UpperLeg_R", "CC_Base_R_Thigh"),
    ("LowerLeg_R", "CC_Base_R_Calf"),
    ("Foot_R", "CC_Base_R_Foot"),
    ("Toes_R", "CC_Base_R_ToeBase"),
];

impl JointMap {
    /// Reads a map file: a JSON object from target joint names to source
    /// joint names.
    pub fn read(path: &Path) -> Result<JointMap> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        serde_json::from_str(&text).map_err(|e| {
            Error::format(
                path,
                format!(
                    "line {}: expected a JSON object of target joint -> source joint names: {e}",
                    e.line()
                ),
            )
        })
    }

    /// The built-in map from `source`'s rig to `target`'s, when both are
    /// rigs of the shared data (the CMU takes' iClone rig onto Bandai's).
    pub fn builtin(source: &Skeleton, target: &Skeleton) -> Option<JointMap> {
        let fits = ICLONE_TO_BANDAI
            .iter()
            .all(|(t, s)| target.joint_index(t).is_some() && source.joint_index(s).is_some());
        fits.then(|| JointMap {
            joints: ICLONE_TO_BANDAI
                .iter()
                .map(|(t, s)| (t.to_string(), s.to_string()))
                .collect(),
        })
    }

    /// Each target joint's source joint index (`None` where unmapped),
    /// checked: every target joint but the root must be mapped, to a joint
    /// the source has, and every name must be a joint of its skeleton.
    pub fn resolve(&self, source: &Skeleton, target: &Skeleton) -> Result<Vec<Option<usize>>> {
        for (t, s) in &self.joints {
            if target.joint_index(t).is_none() {
                return Err(Error::invalid(format!(
                    "joint map: {t:?} is not a joint of the target skeleton"
                )));
            }
            if source.joint_index(s).is_none() {
                return Err(Error::invalid(format!(
                    "joint map: {s:?} (for {t:?}) is not a joint of the source skeleton"
                )));
            }
        }
        let missing: Vec<&str> = target
            .joints
            .iter()
            .filter(|j| j.parent.is_some() && !self.joints.contains_key(&j.name))
            .map(|j| j.name.as_str())
            .collect();
        if !missing.is_empty() {
            return Err(Error::invalid(format!(
                "joint map: no source joint for {} (every joint but the root must be mapped)",
                missing.join(", ")
            )));
        }
        Ok(target
            .joints
            .iter()
            .map(|j| self.joints.get(&j.name).and_then(|s| source.joint_index(s)))
            .collect())
    }
}

/// `source`'s motion on `target`, through `map` (see the module).
pub fn retarget(source: &Bvh, target: &Skeleton, map: &JointMap) -> Result<Bvh> {
    let of = map.resolve(&source.skeleton, target)?;
    let n = target.joints.len();
    let children: Vec<Vec<usize>> = (0..n)
        .map(|j| {
            (0..n)
                .filter(|&c| target.joints[c].parent == Some(j) && of[c].is_some())
                .collect()
        })
        .collect();
    let orders: Vec<Option<EulerOrder>> = target
        .joints
        .iter()
        .map(|j| EulerOrder::from_channels(&j.channels))
        .collect();
    for (j, o) in target.joints.iter().zip(&orders) {
        if o.is_none() && j.channels.iter().any(|c| c.is_rotation()) {
            return Err(Error::invalid(format!(
                "target joint {}: its rotation channels are not three about x, y and z",
                j.name
            )));
        }
    }
    // The joint that carries the figure's place: the first mapped one with
    // position channels.
    let placed = (0..n)
        .find(|&j| of[j].is_some() && target.joints[j].channels.iter().any(|c| !c.is_rotation()));
    let frames = source.motion.num_frames();
    if frames == 0 {
        return Err(Error::invalid("the source take has no frames"));
    }
    let mut pose = Pose::default();
    forward_kinematics_into(&source.skeleton, source.motion.frame(0), &mut pose);
    let scale = bone_length_ratio(target, &of, &children, &pose.positions);
    let channels = target.num_channels();
    let mut values = Vec::with_capacity(frames * channels);
    let mut previous = vec![[0.0; 3]; n];
    let mut global = vec![DMat3::IDENTITY; n];
    let mut position = vec![DVec3::ZERO; n];
    for f in 0..frames {
        forward_kinematics_into(&source.skeleton, source.motion.frame(f), &mut pose);
        let src = &pose.positions;
        let mut row = vec![0.0; channels];
        for (j, joint) in target.joints.iter().enumerate() {
            let (gp, pp) = match joint.parent {
                Some(p) => (global[p], position[p]),
                None => (DMat3::IDENTITY, DVec3::ZERO),
            };
            let mut translation = joint.offset;
            if Some(j) == placed
                && let Some(s) = of[j]
            {
                translation = gp.transpose() * (src[s] * scale - pp);
            }
            position[j] = pp + gp * translation;
            let turn = match (of[j], children[j].as_slice()) {
                (Some(s), kids) if !kids.is_empty() => {
                    let from: Vec<DVec3> = kids
                        .iter()
                        .map(|&c| (gp * target.joints[c].offset).normalize_or_zero())
                        .collect();
                    let to: Vec<DVec3> = kids
                        .iter()
                        .map(|&c| (src[of[c].unwrap_or(s)] - src[s]).normalize_or_zero())
                        .collect();
                    best_turn(&from, &to)
                }
                _ => DMat3::IDENTITY,
            };
            global[j] = turn * gp;
            let local = gp.transpose() * global[j];
            let angles = match orders[j] {
                Some(o) => matrix_to_euler_near(o, local, previous[j]),
                None => [0.0; 3],
            };
            previous[j] = angles;
            let mut rot = 0;
            for (k, c) in joint.channels.iter().enumerate() {
                row[joint.first_channel + k] = if c.is_rotation() {
                    rot += 1;
                    angles[rot - 1]
                } else {
                    translation[c.axis()]
                };
            }
        }
        values.extend_from_slice(&row);
    }
    Ok(Bvh {
        skeleton: target.clone(),
        motion: Motion {
            frame_time: source.motion.frame_time,
            num_channels: channels,
            values,
        },
    })
}

/// Target bone length over source bone length, summed over mapped bones.
fn bone_length_ratio(
    target: &Skeleton,
    of: &[Option<usize>],
    children: &[Vec<usize>],
    source_positions: &[DVec3],
) -> f64 {
    let (mut t, mut s) = (0.0, 0.0);
    for (j, kids) in children.iter().enumerate() {
        let Some(sj) = of[j] else { continue };
        for &c in kids {
            if let Some(sc) = of[c] {
                t += target.joints[c].offset.length();
                s += (source_positions[sc] - source_positions[sj]).length();
            }
        }
    }
    if s > 0.0 && t > 0.0 { t / s } else { 1.0 }
}

/// The rotation that best turns unit vectors `from` onto `to`: the
/// smallest turn for one pair, the least-squares rotation for several.
fn best_turn(from: &[DVec3], to: &[DVec3]) -> DMat3 {
    if from.len() == 1 {
        if from[0] == DVec3::ZERO || to[0] == DVec3::ZERO {
            return DMat3::IDENTITY;
        }
        return DMat3::from_quat(DQuat::from_rotation_arc(from[0], to[0]));
    }
    crate::math::best_rotation(from, to)
}

#[cfg(test)]
mod tests;
