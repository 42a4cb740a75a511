//! Parametric motions on a built-in skeleton: motion capture the project makes
//! itself, so the whole pipeline (learn, render, track, recognize) runs on a
//! machine with no data set.
//!
//! The skeleton uses the joint names of the Bandai-Namco rig (`Hips`, `Spine`,
//! `Chest`, `Neck`, `Head`, `Shoulder_L`, `UpperArm_L`, ...), is in cm, y up,
//! facing +z, with the arms hanging in its rest pose. Each [`Activity`] is a
//! periodic joint-angle pattern; each take varies its amplitude, tempo, phase
//! and posture by a seeded random draw, so takes of one activity differ the way
//! two performances by different people do.

use crate::bvh::{Bvh, Channel, Joint, Motion, Skeleton};
use crate::error::{Error, Result};
use crate::rng;
use glam::DVec3;
use rand::RngExt;
use std::f64::consts::{PI, TAU};

/// Frames per second of generated takes.
pub const FRAME_RATE: f64 = 30.0;

/// The built-in activities.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Activity {
    /// Left arm raised to the side, forearm swinging side to side above the head.
    WaveLeftHand,
    /// The same with the right arm.
    WaveRightHand,
    /// Both arms up, waving in mirror image.
    WaveBothHands,
    /// Both arms held out sideways, drawing circles.
    ArmCircles,
    /// Both arms raised sideways from the hips to above the head and lowered again.
    RaiseArms,
}

impl Activity {
    /// Every built-in activity.
    pub const ALL: [Activity; 5] = [
        Activity::WaveLeftHand,
        Activity::WaveRightHand,
        Activity::WaveBothHands,
        Activity::ArmCircles,
        Activity::RaiseArms,
    ];

    /// The activity's name, as used in file names (`{name}_{take}.bvh`).
    pub fn name(self) -> &'static str {
        match self {
            Activity::WaveLeftHand => "wave-left-hand",
            Activity::WaveRightHand => "wave-right-hand",
            Activity::WaveBothHands => "wave-both-hands",
            Activity::ArmCircles => "arm-circles",
            Activity::RaiseArms => "raise-arms",
        }
    }

    /// Parses a name given by [`Activity::name`].
    pub fn from_name(name: &str) -> Result<Activity> {
        Activity::ALL
            .into_iter()
            .find(|a| a.name() == name)
            .ok_or_else(|| {
                let known: Vec<&str> = Activity::ALL.iter().map(|a| a.name()).collect();
                Error::invalid(format!(
                    "unknown activity '{name}' (known: {})",
                    known.join(", ")
                ))
            })
    }

    /// Seconds per cycle at the nominal tempo.
    fn period_s(self) -> f64 {
        match self {
            Activity::WaveLeftHand | Activity::WaveRightHand | Activity::WaveBothHands => 1.0,
            Activity::ArmCircles => 1.6,
            Activity::RaiseArms => 2.4,
        }
    }
}

/// One joint of the built-in skeleton: name, parent name, offset (cm), End Site.
type JointSpec = (
    &'static str,
    Option<&'static str>,
    [f64; 3],
    Option<[f64; 3]>,
);

const JOINTS: &[JointSpec] = &[
    ("Hips", None, [0.0, 95.0, 0.0], None),
    ("Spine", Some("Hips"), [0.0, 10.0, 0.0], None),
    ("Chest", Some("Spine"), [0.0, 16.0, 0.0], None),
    ("Neck", Some("Chest"), [0.0, 22.0, 0.0], None),
    (
        "Head",
        Some("Neck"),
        [0.0, 8.0, 0.0],
        Some([0.0, 18.0, 0.0]),
    ),
    ("Shoulder_L", Some("Chest"), [4.0, 18.0, 0.0], None),
    ("UpperArm_L", Some("Shoulder_L"), [14.0, 0.0, 0.0], None),
    ("LowerArm_L", Some("UpperArm_L"), [0.0, -28.0, 0.0], None),
    (
        "Hand_L",
        Some("LowerArm_L"),
        [0.0, -25.0, 0.0],
        Some([0.0, -8.0, 0.0]),
    ),
    ("Shoulder_R", Some("Chest"), [-4.0, 18.0, 0.0], None),
    ("UpperArm_R", Some("Shoulder_R"), [-14.0, 0.0, 0.0], None),
    ("LowerArm_R", Some("UpperArm_R"), [0.0, -28.0, 0.0], None),
    (
        "Hand_R",
        Some("LowerArm_R"),
        [0.0, -25.0, 0.0],
        Some([0.0, -8.0, 0.0]),
    ),
    ("UpperLeg_L", Some("Hips"), [9.0, -4.0, 0.0], None),
    ("LowerLeg_L", Some("UpperLeg_L"), [0.0, -43.0, 0.0], None),
    ("Foot_L", Some("LowerLeg_L"), [0.0, -42.0, 0.0], None),
    (
        "Toes_L",
        Some("Foot_L"),
        [0.0, -5.0, 13.0],
        Some([0.0, 0.0, 5.0]),
    ),
    ("UpperLeg_R", Some("Hips"), [-9.0, -4.0, 0.0], None),
    ("LowerLeg_R", Some("UpperLeg_R"), [0.0, -43.0, 0.0], None),
    ("Foot_R", Some("LowerLeg_R"), [0.0, -42.0, 0.0], None),
    (
        "Toes_R",
        Some("Foot_R"),
        [0.0, -5.0, 13.0],
        Some([0.0, 0.0, 5.0]),
    ),
];

const ROTATION: [Channel; 3] = [Channel::Zrotation, Channel::Xrotation, Channel::Yrotation];

/// The built-in skeleton: 21 joints, the root (`Hips`) with 6 channels, every
/// other joint with `Zrotation Xrotation Yrotation`.
pub fn skeleton() -> Skeleton {
    let mut joints: Vec<Joint> = Vec::with_capacity(JOINTS.len());
    let mut first = 0;
    for &(name, parent, offset, end) in JOINTS {
        let channels = if parent.is_none() {
            let mut c = vec![Channel::Xposition, Channel::Yposition, Channel::Zposition];
            c.extend(ROTATION);
            c
        } else {
            ROTATION.to_vec()
        };
        let n = channels.len();
        joints.push(Joint {
            name: name.to_string(),
            parent: parent.and_then(|p| joints.iter().position(|j| j.name == p)),
            offset: DVec3::from(offset),
            channels,
            first_channel: first,
            end_site: end.map(DVec3::from),
        });
        first += n;
    }
    Skeleton { joints }
}

/// How one take differs from the nominal activity.
#[derive(Debug, Clone, Copy)]
struct Style {
    amplitude: f64,
    tempo: f64,
    phase: f64,
    lean: f64,
    arm_spread: f64,
    elbow: f64,
    jitter_deg: f64,
}

impl Style {
    fn draw(r: &mut rng::Rng) -> Style {
        Style {
            amplitude: r.random_range(0.8..1.2),
            tempo: r.random_range(0.85..1.15),
            phase: r.random_range(0.0..TAU),
            lean: r.random_range(-4.0..4.0),
            arm_spread: r.random_range(-8.0..8.0),
            elbow: r.random_range(-10.0..10.0),
            jitter_deg: 0.4,
        }
    }
}

/// Angles (degrees, Z X Y order) of the joints a pattern drives at phase `t`
/// (radians of the cycle). The rest are zero.
struct Angles {
    chest: [f64; 3],
    upper_l: [f64; 3],
    lower_l: [f64; 3],
    upper_r: [f64; 3],
    lower_r: [f64; 3],
}

fn wave_arm(t: f64, s: &Style) -> ([f64; 3], [f64; 3]) {
    // Upper arm raised to the side (about z), forearm swinging about z.
    let upper = [140.0 + s.arm_spread, 0.0, 0.0];
    let lower = [15.0 + s.elbow + 30.0 * s.amplitude * t.sin(), 0.0, 0.0];
    (upper, lower)
}

fn mirror(a: [f64; 3]) -> [f64; 3] {
    // Left/right mirror in x: rotations about z and y change sign.
    [-a[0], a[1], -a[2]]
}

fn pattern(activity: Activity, t: f64, s: &Style) -> Angles {
    let hang = [8.0 + s.arm_spread * 0.5, 0.0, 0.0];
    let elbow_rest = [0.0, -10.0 - s.elbow.abs(), 0.0];
    let mut a = Angles {
        chest: [0.0, s.lean, 0.0],
        upper_l: hang,
        lower_l: elbow_rest,
        upper_r: mirror(hang),
        lower_r: mirror(elbow_rest),
    };
    match activity {
        Activity::WaveLeftHand => {
            (a.upper_l, a.lower_l) = wave_arm(t, s);
            a.chest[0] = -3.0 * s.amplitude;
        }
        Activity::WaveRightHand => {
            let (u, l) = wave_arm(t, s);
            (a.upper_r, a.lower_r) = (mirror(u), mirror(l));
            a.chest[0] = 3.0 * s.amplitude;
        }
        Activity::WaveBothHands => {
            let (u, l) = wave_arm(t, s);
            (a.upper_l, a.lower_l) = (u, l);
            (a.upper_r, a.lower_r) = (mirror(u), mirror(l));
        }
        Activity::ArmCircles => {
            // Arms out sideways; the hand traces a circle (elevation and
            // forward swing in quadrature).
            let r = 25.0 * s.amplitude;
            let up = [90.0 + s.arm_spread + r * t.sin(), r * t.cos(), 0.0];
            a.upper_l = up;
            a.lower_l = [0.0, 0.0, 0.0];
            a.upper_r = mirror(up);
            a.lower_r = [0.0, 0.0, 0.0];
        }
        Activity::RaiseArms => {
            // Smooth 0 -> 1 -> 0 over the cycle, arms from the hips to overhead.
            let lift = 0.5 - 0.5 * t.cos();
            let up = [
                10.0 + (150.0 + s.arm_spread) * lift * s.amplitude.min(1.05),
                0.0,
                0.0,
            ];
            a.upper_l = up;
            a.lower_l = [-10.0 * lift, 0.0, 0.0];
            a.upper_r = mirror(up);
            a.lower_r = mirror(a.lower_l);
        }
    }
    a
}

/// Takes `0..per_activity` of each of `activities` ([`take`]), ready to
/// learn from, named `{activity}_{take}`.
pub fn learning_takes(
    activities: &[Activity],
    per_activity: u64,
    seconds: f64,
    seed: u64,
) -> Result<Vec<crate::primitives::Take>> {
    let mut out = Vec::new();
    for &a in activities {
        for t in 0..per_activity {
            out.push(crate::primitives::Take {
                activity: a.name().to_string(),
                source: format!("{}_{t}", a.name()),
                bvh: take(a, t, seconds, seed)?,
            });
        }
    }
    Ok(out)
}

/// Generates one take of `activity`: `seconds` long at [`FRAME_RATE`], its
/// style drawn from `seed` and `take` (different takes differ).
pub fn take(activity: Activity, take: u64, seconds: f64, seed: u64) -> Result<Bvh> {
    if !(seconds.is_finite() && seconds > 0.0 && seconds <= 3600.0) {
        return Err(Error::invalid(format!(
            "take length {seconds} s is out of range (0, 3600]"
        )));
    }
    let sk = skeleton();
    let mut r = rng::stream(seed, &[activity as u64, take]);
    let style = Style::draw(&mut r);
    let frames = (seconds * FRAME_RATE).round().max(1.0) as usize;
    let nc = sk.num_channels();
    let idx = |name: &str| sk.joint_index(name).map(|i| sk.joints[i].first_channel);
    let slot = |name: &str| -> Result<usize> {
        idx(name).ok_or_else(|| Error::invalid(format!("built-in skeleton lacks {name}")))
    };
    let (hips, chest) = (slot("Hips")?, slot("Chest")?);
    let arms = [
        slot("UpperArm_L")?,
        slot("LowerArm_L")?,
        slot("UpperArm_R")?,
        slot("LowerArm_R")?,
    ];
    let omega = TAU / (activity.period_s() / style.tempo);
    let mut values = Vec::with_capacity(frames * nc);
    for f in 0..frames {
        let time = f as f64 / FRAME_RATE;
        let t = omega * time + style.phase;
        let a = pattern(activity, t, &style);
        let mut frame = vec![0.0; nc];
        // Hips: stand in place with a slight sway; heading 0 (facing +z).
        frame[hips] = 1.0 * (0.5 * t).sin();
        frame[hips + 1] = 95.0;
        frame[hips + 2] = 0.0;
        let set = |frame: &mut [f64], at: usize, zxy: [f64; 3], r: &mut rng::Rng| {
            for k in 0..3 {
                let jitter = style.jitter_deg * (r.random::<f64>() - 0.5) * 2.0;
                frame[at + k] = (zxy[k] + jitter) * PI / 180.0;
            }
        };
        set(&mut frame, chest, a.chest, &mut r);
        set(&mut frame, arms[0], a.upper_l, &mut r);
        set(&mut frame, arms[1], a.lower_l, &mut r);
        set(&mut frame, arms[2], a.upper_r, &mut r);
        set(&mut frame, arms[3], a.lower_r, &mut r);
        values.extend_from_slice(&frame);
    }
    Ok(Bvh {
        skeleton: sk,
        motion: Motion {
            frame_time: 1.0 / FRAME_RATE,
            num_channels: nc,
            values,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::forward_kinematics;

    #[test]
    fn takes_are_reproducible_and_differ_between_takes() {
        let a = take(Activity::WaveLeftHand, 0, 2.0, 7).unwrap();
        let b = take(Activity::WaveLeftHand, 0, 2.0, 7).unwrap();
        let c = take(Activity::WaveLeftHand, 1, 2.0, 7).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.motion.values, c.motion.values);
        assert_eq!(a.motion.num_frames(), 60);
    }

    #[test]
    fn waving_raises_the_named_hand_above_the_head() {
        let sk = skeleton();
        let hand_l = sk.joint_index("Hand_L").unwrap();
        let hand_r = sk.joint_index("Hand_R").unwrap();
        let head = sk.joint_index("Head").unwrap();
        for (act, left_up, right_up) in [
            (Activity::WaveLeftHand, true, false),
            (Activity::WaveRightHand, false, true),
            (Activity::WaveBothHands, true, true),
        ] {
            let b = take(act, 3, 1.0, 1).unwrap();
            for frame in b.motion.frames() {
                let p = forward_kinematics(&b.skeleton, frame);
                assert_eq!(
                    p.positions[hand_l].y > p.positions[head].y,
                    left_up,
                    "{act:?}"
                );
                assert_eq!(
                    p.positions[hand_r].y > p.positions[head].y,
                    right_up,
                    "{act:?}"
                );
            }
        }
    }

    #[test]
    fn raise_arms_goes_from_hips_to_overhead() {
        let b = take(Activity::RaiseArms, 0, 3.0, 2).unwrap();
        let hand = b.skeleton.joint_index("Hand_L").unwrap();
        let head = b.skeleton.joint_index("Head").unwrap();
        let heights: Vec<f64> = b
            .motion
            .frames()
            .map(|f| {
                let p = forward_kinematics(&b.skeleton, f);
                p.positions[hand].y - p.positions[head].y
            })
            .collect();
        let lo = heights.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = heights.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        assert!(lo < -60.0 && hi > 0.0, "{lo} {hi}");
    }

    #[test]
    fn written_takes_read_back() {
        let b = take(Activity::ArmCircles, 2, 0.5, 3).unwrap();
        let back = crate::bvh::parse(crate::bvh::to_string(&b).as_bytes(), "t").unwrap();
        assert_eq!(back.skeleton, b.skeleton);
        assert!(Activity::from_name("arm-circles").is_ok());
        assert!(Activity::from_name("juggling").is_err());
        assert!(take(Activity::ArmCircles, 0, f64::NAN, 0).is_err());
    }
}
