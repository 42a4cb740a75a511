//! The body model: a BVH skeleton covered with capsules (a cylinder with a
//! half-sphere at each end), one per bone, each with a radius chosen by body
//! part.
//!
//! Parts come from joint names. Two rigs are known: the Bandai one (`Hips`,
//! `Spine`, `Chest`, `Neck`, `Head`, `Shoulder_L`, `UpperArm_L`, `LowerArm_L`,
//! `Hand_L`, `UpperLeg_L`, `LowerLeg_L`, `Foot_L`, `Toes_L`, ...) and the CMU
//! iClone one (`CC_Base_*`). Finger, toe-digit, face, twist and helper bones
//! of the iClone rig are skipped: they add cost and nothing a silhouette can
//! show. Joints of unknown rigs get [`Part::Other`].
//!
//! A bone runs from a joint to each child joint the body keeps, or to its End
//! Site when that has a non-zero offset. Head, hands and toes often end in a
//! zero End Site (Bandai) or in skipped bones (iClone), so a joint of those
//! parts with nothing below it gets an *extension*: a capsule continuing the
//! incoming bone's direction, e.g. the skull above the neck.
//!
//! Radii are adult sizes in centimetres ([`PartRadii::default`]); an overall
//! [`BodyConfig::scale`] adapts them to other units or people, and a JSON file
//! ([`BodyConfig::read`]) overrides any of them.

use crate::bvh::Skeleton;
use crate::error::{Error, Result};
use crate::kinematics::Pose;
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// A body part; it decides a bone's radius.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Part {
    /// Pelvis, spine and chest.
    Torso,
    /// Neck.
    Neck,
    /// Skull (an extension above the neck).
    Head,
    /// Collar bone to the shoulder joint.
    Shoulder,
    /// Shoulder to elbow.
    UpperArm,
    /// Elbow to wrist.
    LowerArm,
    /// The hand (an extension beyond the wrist).
    Hand,
    /// Hip to knee.
    Thigh,
    /// Knee to ankle.
    Shin,
    /// Ankle to the ball of the foot.
    Foot,
    /// The toes (an extension beyond the ball of the foot).
    Toes,
    /// A joint of an unknown rig.
    Other,
}

impl Part {
    /// Every part, in declaration order.
    pub const ALL: [Part; 12] = [
        Part::Torso,
        Part::Neck,
        Part::Head,
        Part::Shoulder,
        Part::UpperArm,
        Part::LowerArm,
        Part::Hand,
        Part::Thigh,
        Part::Shin,
        Part::Foot,
        Part::Toes,
        Part::Other,
    ];
}

/// Which side of the body a joint is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The person's left.
    Left,
    /// The person's right.
    Right,
    /// On the midline.
    Centre,
}

/// How the body treats one joint, from its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointRole {
    /// No capsule starts or ends here (rig roots, fingers, face, twist bones).
    Skip,
    /// Bones starting at this joint belong to this part.
    Part(Part, Side),
}

fn side_of(name: &str) -> Side {
    let n = name;
    if n.ends_with("_L") || n.contains("_L_") || n.starts_with("L_") || n.starts_with("Left") {
        Side::Left
    } else if n.ends_with("_R")
        || n.contains("_R_")
        || n.starts_with("R_")
        || n.starts_with("Right")
    {
        Side::Right
    } else {
        Side::Centre
    }
}

/// The role of a joint, from its name (Bandai and CMU iClone rigs).
pub fn joint_role(name: &str) -> JointRole {
    let side = side_of(name);
    if let Some(rest) = name.strip_prefix("CC_Base_") {
        let rest = rest
            .strip_prefix("L_")
            .or_else(|| rest.strip_prefix("R_"))
            .unwrap_or(rest);
        let part = match rest {
            "Hip" | "Pelvis" | "Waist" | "Spine01" | "Spine02" => Part::Torso,
            "NeckTwist01" | "NeckTwist02" => Part::Neck,
            "Head" => Part::Head,
            "Clavicle" => Part::Shoulder,
            "Upperarm" => Part::UpperArm,
            "Forearm" => Part::LowerArm,
            "Hand" => Part::Hand,
            "Thigh" => Part::Thigh,
            "Calf" => Part::Shin,
            "Foot" => Part::Foot,
            "ToeBase" => Part::Toes,
            // Fingers, toe digits, face, twist and share bones, breasts.
            _ => return JointRole::Skip,
        };
        return JointRole::Part(part, side);
    }
    let base = name
        .strip_suffix("_L")
        .or_else(|| name.strip_suffix("_R"))
        .unwrap_or(name);
    let part = match base {
        "joint_Root" | "RL_BoneRoot" => return JointRole::Skip,
        "Hips" | "Spine" | "Spine1" | "Spine2" | "Chest" | "Pelvis" => Part::Torso,
        "Neck" => Part::Neck,
        "Head" => Part::Head,
        "Shoulder" | "Collar" | "Clavicle" => Part::Shoulder,
        "UpperArm" | "Arm" => Part::UpperArm,
        "LowerArm" | "ForeArm" | "Forearm" => Part::LowerArm,
        "Hand" => Part::Hand,
        "UpperLeg" | "UpLeg" | "Thigh" => Part::Thigh,
        "LowerLeg" | "Leg" | "Shin" => Part::Shin,
        "Foot" => Part::Foot,
        "Toes" | "ToeBase" | "Toe" => Part::Toes,
        _ => Part::Other,
    };
    JointRole::Part(part, side)
}

/// Radius per part (file units before [`BodyConfig::scale`]; defaults in cm).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PartRadii {
    /// Pelvis, spine, chest. Default 12.
    pub torso: f64,
    /// Default 5.5.
    pub neck: f64,
    /// Default 9.
    pub head: f64,
    /// Collar bones. Default 6.
    pub shoulder: f64,
    /// Default 5.
    pub upper_arm: f64,
    /// Default 4.
    pub lower_arm: f64,
    /// Default 4.
    pub hand: f64,
    /// Default 7.5.
    pub thigh: f64,
    /// Default 5.5.
    pub shin: f64,
    /// Default 4.5.
    pub foot: f64,
    /// Default 3.5.
    pub toes: f64,
    /// Bones of unknown rigs. Default 4.
    pub other: f64,
}

impl Default for PartRadii {
    fn default() -> Self {
        PartRadii {
            torso: 12.0,
            neck: 5.5,
            head: 9.0,
            shoulder: 6.0,
            upper_arm: 5.0,
            lower_arm: 4.0,
            hand: 4.0,
            thigh: 7.5,
            shin: 5.5,
            foot: 4.5,
            toes: 3.5,
            other: 4.0,
        }
    }
}

impl PartRadii {
    /// The radius of `part`.
    pub fn get(&self, part: Part) -> f64 {
        match part {
            Part::Torso => self.torso,
            Part::Neck => self.neck,
            Part::Head => self.head,
            Part::Shoulder => self.shoulder,
            Part::UpperArm => self.upper_arm,
            Part::LowerArm => self.lower_arm,
            Part::Hand => self.hand,
            Part::Thigh => self.thigh,
            Part::Shin => self.shin,
            Part::Foot => self.foot,
            Part::Toes => self.toes,
            Part::Other => self.other,
        }
    }
}

/// Where an extension capsule lies along the incoming bone's direction,
/// measured from the joint (file units before scale; defaults in cm).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Extension {
    /// Distance from the joint to the capsule's first centre point.
    pub start: f64,
    /// Distance from the joint to the capsule's last centre point.
    pub end: f64,
}

/// Extensions for the parts that end the body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Extensions {
    /// The skull above the head joint. Default 7..13 (with radius 9: a head
    /// 24 cm tall starting 2 cm below the joint).
    pub head: Extension,
    /// The hand beyond the wrist. Default 0..12.
    pub hand: Extension,
    /// The toes beyond the ball of the foot. Default 0..4.
    pub toes: Extension,
}

impl Default for Extensions {
    fn default() -> Self {
        Extensions {
            head: Extension {
                start: 7.0,
                end: 13.0,
            },
            hand: Extension {
                start: 0.0,
                end: 12.0,
            },
            toes: Extension {
                start: 0.0,
                end: 4.0,
            },
        }
    }
}

/// Largest radius, scale or extension a body file may give (file units):
/// far beyond any figure, small enough that sums of them stay finite.
pub const MAX_LENGTH: f64 = 1e6;

/// Everything that shapes a [`BodyModel`]; the JSON file of `--body`.
///
/// Every field may be left out:
/// `{"scale": 1.0, "radii": {"torso": 13.0}, "joints": {"Chest": 14.0}}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BodyConfig {
    /// Multiplies every radius and extension (1 for a BVH in cm, 0.01 in metres). Default 1.
    pub scale: f64,
    /// Radius per part.
    pub radii: PartRadii,
    /// Extension capsules for head, hands and toes.
    pub extensions: Extensions,
    /// Radius of the bones starting at a named joint, overriding its part's.
    pub joints: BTreeMap<String, f64>,
}

impl Default for BodyConfig {
    fn default() -> Self {
        BodyConfig {
            scale: 1.0,
            radii: PartRadii::default(),
            extensions: Extensions::default(),
            joints: BTreeMap::new(),
        }
    }
}

impl BodyConfig {
    /// Reads a body file (JSON, see the type's docs).
    pub fn read(path: &Path) -> Result<BodyConfig> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let cfg: BodyConfig =
            serde_json::from_str(&text).map_err(|e| Error::format(path, e.to_string()))?;
        cfg.validate()
            .map_err(|e| Error::format(path, e.to_string()))?;
        Ok(cfg)
    }

    /// Writes the configuration as pretty JSON, atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        let text =
            serde_json::to_string_pretty(self).map_err(|e| Error::format(path, e.to_string()))?;
        crate::fsio::write_atomic(path, text.as_bytes())
    }

    /// Checks that the scale and all radii are finite, non-negative and
    /// at most [`MAX_LENGTH`] (extensions within ±[`MAX_LENGTH`]).
    pub fn validate(&self) -> Result<()> {
        let ok = |v: f64| v.is_finite() && (0.0..=MAX_LENGTH).contains(&v);
        if !(self.scale.is_finite() && self.scale > 0.0 && self.scale <= MAX_LENGTH) {
            return Err(Error::invalid(format!(
                "scale must be in (0, 1e6], got {:e}",
                self.scale
            )));
        }
        for p in Part::ALL {
            let r = self.radii.get(p);
            if !ok(r) {
                let name = serde_json::to_value(p)
                    .ok()
                    .and_then(|v| v.as_str().map(String::from))
                    .unwrap_or_default();
                return Err(Error::invalid(format!(
                    "radii.{name} must be in 0..=1e6, got {r:e}"
                )));
            }
        }
        for (name, &r) in &self.joints {
            if !ok(r) {
                return Err(Error::invalid(format!(
                    "joints.{name} must be in 0..=1e6, got {r:e}"
                )));
            }
        }
        let e = &self.extensions;
        for (n, x) in [("head", e.head), ("hand", e.hand), ("toes", e.toes)] {
            if !(x.start.abs() <= MAX_LENGTH && x.end.abs() <= MAX_LENGTH) {
                return Err(Error::invalid(format!(
                    "extensions.{n} must be within ±1e6, got {:e}..{:e}",
                    x.start, x.end
                )));
            }
        }
        Ok(())
    }
}

/// Where one capsule's end points come from in a [`Pose`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BoneKind {
    /// From joint `from` to joint `to`.
    Joints {
        /// Parent joint index.
        from: usize,
        /// Child joint index.
        to: usize,
    },
    /// From a joint to its End Site.
    EndSite {
        /// Joint index.
        joint: usize,
    },
    /// Along the direction `parent -> joint`, between `start` and `end`
    /// (scaled file units) beyond `joint`.
    Extension {
        /// The joint before `joint` (direction).
        parent: usize,
        /// The joint the extension grows from.
        joint: usize,
        /// Distance of the first centre point from `joint`.
        start: f64,
        /// Distance of the last centre point from `joint`.
        end: f64,
    },
}

/// One capsule of the body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bone {
    /// Where its end points come from.
    pub kind: BoneKind,
    /// Radius (scaled file units).
    pub radius: f64,
    /// The body part.
    pub part: Part,
    /// The side of the body.
    pub side: Side,
}

/// A capsule in world space: the points within `radius` of segment `a`-`b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    /// One end of the axis.
    pub a: DVec3,
    /// The other end of the axis.
    pub b: DVec3,
    /// Radius.
    pub radius: f64,
}

impl Capsule {
    /// Distance from `p` to the axis segment.
    pub fn axis_distance(&self, p: DVec3) -> f64 {
        let ab = self.b - self.a;
        let len2 = ab.length_squared();
        let t = if len2 > 0.0 {
            ((p - self.a).dot(ab) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (self.a + ab * t - p).length()
    }

    /// True when `p` is inside (or on) the capsule.
    pub fn contains(&self, p: DVec3) -> bool {
        self.axis_distance(p) <= self.radius
    }
}

/// A skeleton covered with capsules.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyModel {
    /// The capsules, in skeleton order.
    pub bones: Vec<Bone>,
    /// Number of joints of the skeleton it was built for.
    pub num_joints: usize,
}

/// End Sites shorter than this (file units) count as absent.
const MIN_END_SITE: f64 = 1e-6;

impl BodyModel {
    /// The body for `skeleton` with default sizes (cm).
    pub fn new(skeleton: &Skeleton) -> BodyModel {
        // Defaults always validate.
        Self::build(skeleton, &BodyConfig::default())
    }

    /// The body for `skeleton` shaped by `config`.
    pub fn with_config(skeleton: &Skeleton, config: &BodyConfig) -> Result<BodyModel> {
        config.validate()?;
        // A misspelt joint would silently leave its bones at the default.
        for name in config.joints.keys() {
            if !skeleton.joints.iter().any(|j| &j.name == name) {
                let known: Vec<&str> = skeleton.joints.iter().map(|j| j.name.as_str()).collect();
                return Err(Error::invalid(format!(
                    "body: joint {name:?} is not in the skeleton (its joints: {})",
                    known.join(", ")
                )));
            }
        }
        Ok(Self::build(skeleton, config))
    }

    fn build(skeleton: &Skeleton, config: &BodyConfig) -> BodyModel {
        let roles: Vec<JointRole> = skeleton
            .joints
            .iter()
            .map(|j| joint_role(&j.name))
            .collect();
        let s = config.scale;
        let radius_of = |i: usize, part: Part| {
            let name = &skeleton.joints[i].name;
            config
                .joints
                .get(name)
                .copied()
                .unwrap_or(config.radii.get(part))
                * s
        };
        let mut bones = Vec::new();
        for (i, joint) in skeleton.joints.iter().enumerate() {
            let JointRole::Part(part, side) = roles[i] else {
                continue;
            };
            let radius = radius_of(i, part);
            let mut has_child = false;
            for c in skeleton.children(i) {
                if matches!(roles[c], JointRole::Part(..)) {
                    has_child = true;
                    bones.push(Bone {
                        kind: BoneKind::Joints { from: i, to: c },
                        radius,
                        part,
                        side,
                    });
                }
            }
            if let Some(e) = joint.end_site
                && e.length() > MIN_END_SITE
            {
                has_child = true;
                bones.push(Bone {
                    kind: BoneKind::EndSite { joint: i },
                    radius,
                    part,
                    side,
                });
            }
            let ext = match part {
                Part::Head => Some(config.extensions.head),
                Part::Hand => Some(config.extensions.hand),
                Part::Toes => Some(config.extensions.toes),
                _ => None,
            };
            if let (false, Some(ext), Some(parent)) = (has_child, ext, joint.parent) {
                bones.push(Bone {
                    kind: BoneKind::Extension {
                        parent,
                        joint: i,
                        start: ext.start * s,
                        end: ext.end * s,
                    },
                    radius,
                    part,
                    side,
                });
            }
        }
        BodyModel {
            bones,
            num_joints: skeleton.joints.len(),
        }
    }

    /// Number of capsules.
    pub fn len(&self) -> usize {
        self.bones.len()
    }

    /// True when the body has no capsule.
    pub fn is_empty(&self) -> bool {
        self.bones.is_empty()
    }

    /// The world-space capsules for `pose`, written into `out` (cleared first).
    ///
    /// Fails when the pose has fewer joints than the skeleton the body was built for.
    #[inline]
    pub fn capsules_into(&self, pose: &Pose, out: &mut Vec<Capsule>) -> Result<()> {
        if pose.positions.len() < self.num_joints || pose.end_sites.len() < self.num_joints {
            return Err(Error::invalid(format!(
                "pose has {} joints, the body needs {}",
                pose.positions.len(),
                self.num_joints
            )));
        }
        out.clear();
        let p = &pose.positions;
        for bone in &self.bones {
            let (a, b) = match bone.kind {
                BoneKind::Joints { from, to } => (p[from], p[to]),
                BoneKind::EndSite { joint } => {
                    (p[joint], pose.end_sites[joint].unwrap_or(p[joint]))
                }
                BoneKind::Extension {
                    parent,
                    joint,
                    start,
                    end,
                } => {
                    let d = (p[joint] - p[parent]).normalize_or_zero();
                    (p[joint] + d * start, p[joint] + d * end)
                }
            };
            out.push(Capsule {
                a,
                b,
                radius: bone.radius,
            });
        }
        Ok(())
    }

    /// The allocating form of [`BodyModel::capsules_into`].
    pub fn capsules(&self, pose: &Pose) -> Result<Vec<Capsule>> {
        let mut v = Vec::with_capacity(self.bones.len());
        self.capsules_into(pose, &mut v)?;
        Ok(v)
    }
}

/// A standing adult on the Bandai rig's 22 joints (joint names and hierarchy
/// of the Bandai takes, round anthropometric offsets in cm, y up, facing +z,
/// arms slightly away from the body): a built-in pose for benchmarks and
/// tests that must run without the data folder.
pub const STANDARD_FIGURE_BVH: &str = include_str!("standard.bvh");

/// [`STANDARD_FIGURE_BVH`], parsed.
pub fn standard_figure() -> Result<crate::bvh::Bvh> {
    crate::bvh::parse(STANDARD_FIGURE_BVH.as_bytes(), "<standard figure>")
}

/// The axis-aligned bounds `(min, max)` of capsules, radii included; `None`
/// for no capsules or non-finite ones.
pub fn bounds(capsules: &[Capsule]) -> Option<(DVec3, DVec3)> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for c in capsules {
        let r = DVec3::splat(c.radius);
        lo = lo.min(c.a - r).min(c.b - r);
        hi = hi.max(c.a + r).max(c.b + r);
    }
    (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
}

/// The direction a person faces in `pose` (unit, perpendicular to `up`):
/// `(left - right) x up`, from the mean positions of the left- and right-side
/// joints. `None` when the skeleton has no sided joints or they coincide.
pub fn facing(skeleton: &Skeleton, pose: &Pose, up: DVec3) -> Option<DVec3> {
    let (mut l, mut r, mut nl, mut nr) = (DVec3::ZERO, DVec3::ZERO, 0.0, 0.0);
    for (j, p) in skeleton.joints.iter().zip(&pose.positions) {
        match joint_role(&j.name) {
            JointRole::Part(_, Side::Left) => {
                l += *p;
                nl += 1.0;
            }
            JointRole::Part(_, Side::Right) => {
                r += *p;
                nr += 1.0;
            }
            _ => {}
        }
    }
    if nl == 0.0 || nr == 0.0 {
        return None;
    }
    let lr = l / nl - r / nr;
    let f = lr.cross(up);
    let f = f - up * f.dot(up);
    (f.length() > 1e-9).then(|| f.normalize())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::forward_kinematics;

    pub(crate) const BANDAI_LIKE: &str = "HIERARCHY
ROOT joint_Root
{
OFFSET 0 0 0
CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
JOINT Hips
{
OFFSET 0 93 0
CHANNELS 3 Zrotation Xrotation Yrotation
JOINT Neck
{
OFFSET 0 50 0
CHANNELS 3 Zrotation Xrotation Yrotation
JOINT Head
{
OFFSET 0 6 0
CHANNELS 3 Zrotation Xrotation Yrotation
End Site
{
OFFSET 0 0 0
}
}
}
JOINT UpperLeg_L
{
OFFSET 8 -5 0
CHANNELS 3 Zrotation Xrotation Yrotation
End Site
{
OFFSET 0 -80 0
}
}
JOINT UpperLeg_R
{
OFFSET -8 -5 0
CHANNELS 3 Zrotation Xrotation Yrotation
End Site
{
OFFSET 0 -80 0
}
}
}
}
MOTION
Frames: 1
Frame Time: 0.0333
0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
";

    #[test]
    fn bones_follow_the_rig_and_skip_the_root() {
        let b = crate::bvh::parse(BANDAI_LIKE.as_bytes(), "<test>").unwrap();
        let body = BodyModel::new(&b.skeleton);
        // Hips->Neck, Hips->UpperLeg_L, Hips->UpperLeg_R, Neck->Head,
        // head extension, two leg end sites; nothing from joint_Root.
        assert_eq!(body.len(), 7);
        let pose = forward_kinematics(&b.skeleton, b.motion.frame(0));
        let caps = body.capsules(&pose).unwrap();
        let head = body
            .bones
            .iter()
            .position(|b| matches!(b.kind, BoneKind::Extension { .. }))
            .unwrap();
        // Neck -> Head points up: the skull lies 7..13 above the head joint.
        let h = pose.positions[3];
        assert!((caps[head].a - (h + DVec3::new(0.0, 7.0, 0.0))).length() < 1e-9);
        assert!((caps[head].b - (h + DVec3::new(0.0, 13.0, 0.0))).length() < 1e-9);
        assert_eq!(body.bones[head].radius, 9.0);
        // Every capsule keeps the FK bone length of its joints.
        for (bone, c) in body.bones.iter().zip(&caps) {
            if let BoneKind::Joints { from, to } = bone.kind {
                let len = (pose.positions[to] - pose.positions[from]).length();
                assert!(((c.b - c.a).length() - len).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn config_overrides_scale_and_joint_radii() {
        let b = crate::bvh::parse(BANDAI_LIKE.as_bytes(), "<test>").unwrap();
        let cfg: BodyConfig = serde_json::from_str(
            r#"{"scale": 0.5, "radii": {"thigh": 10}, "joints": {"UpperLeg_R": 2}}"#,
        )
        .unwrap();
        let body = BodyModel::with_config(&b.skeleton, &cfg).unwrap();
        let radius = |name: &str| {
            let j = b.skeleton.joint_index(name).unwrap();
            body.bones
                .iter()
                .find(|b| matches!(b.kind, BoneKind::EndSite { joint } if joint == j))
                .unwrap()
                .radius
        };
        assert_eq!(radius("UpperLeg_L"), 5.0);
        assert_eq!(radius("UpperLeg_R"), 1.0);
        assert!(serde_json::from_str::<BodyConfig>(r#"{"radius": {}}"#).is_err());
        let bad = BodyConfig {
            scale: f64::NAN,
            ..Default::default()
        };
        assert!(BodyModel::with_config(&b.skeleton, &bad).is_err());
    }

    #[test]
    fn roles_of_known_rigs() {
        assert_eq!(
            joint_role("Hand_L"),
            JointRole::Part(Part::Hand, Side::Left)
        );
        assert_eq!(
            joint_role("LowerLeg_R"),
            JointRole::Part(Part::Shin, Side::Right)
        );
        assert_eq!(
            joint_role("CC_Base_L_Forearm"),
            JointRole::Part(Part::LowerArm, Side::Left)
        );
        assert_eq!(joint_role("CC_Base_L_Index2"), JointRole::Skip);
        assert_eq!(joint_role("CC_Base_R_ThighTwist01"), JointRole::Skip);
        assert_eq!(
            joint_role("CC_Base_NeckTwist01"),
            JointRole::Part(Part::Neck, Side::Centre)
        );
        assert_eq!(
            joint_role("Tail"),
            JointRole::Part(Part::Other, Side::Centre)
        );
    }

    #[test]
    fn standard_figure_is_an_adult_on_the_bandai_rig() {
        let b = standard_figure().unwrap();
        assert_eq!(b.skeleton.joints.len(), 22);
        let body = BodyModel::new(&b.skeleton);
        let pose = forward_kinematics(&b.skeleton, b.motion.frame(0));
        let (lo, hi) = bounds(&body.capsules(&pose).unwrap()).unwrap();
        let height = hi.y - lo.y;
        assert!((165.0..185.0).contains(&height), "{height}");
        assert!(lo.y.abs() < 5.0, "feet near the floor: {}", lo.y);
        let f = facing(&b.skeleton, &pose, DVec3::Y).unwrap();
        assert!((f - DVec3::Z).length() < 1e-9);
    }

    #[test]
    fn facing_of_a_figure_with_left_on_plus_x_is_plus_z() {
        let b = crate::bvh::parse(BANDAI_LIKE.as_bytes(), "<test>").unwrap();
        let pose = forward_kinematics(&b.skeleton, b.motion.frame(0));
        let f = facing(&b.skeleton, &pose, DVec3::Y).unwrap();
        assert!((f - DVec3::Z).length() < 1e-9);
    }
}
