//! The arms refined off the primitives: each frame's best pose, with its
//! upper and lower arms' angles moved to fit the silhouette better.
//!
//! A primitive's poses are its training takes'. Someone who moves in
//! another style holds their arms where no take did: over the Bandai
//! `elderly` arm takes, the nearest pose of any other style's take of the
//! same activity is 3.5 cm away (mean joint distance after a rigid
//! alignment), the nearest stored point of the primitive 3.8 cm. The
//! particles stay on the primitives, and the recognizer reads their pose;
//! the pose the tracker reports is refined further, by a search over turns
//! of the upper and lower arms, each weighed against a prior on its size.
//!
//! Only the arms: the same search over the legs and the torso made the
//! joints worse on the synthetic Bandai takes (a front view does not see a
//! knee bend or a stoop), where over the arms it made them better (see the
//! README's Results). Even an arm's silhouette leaves some of its pose
//! open: with the elbow bent, a twist of the upper arm that turns the
//! forearm towards the camera can look like a straighter elbow, and the
//! prior, not the silhouette, then keeps the primitive's.

use super::placement::{Placement, Positioner};
use crate::body::{JointRole, Part, joint_role};
use crate::bvh::Skeleton;
use crate::error::{Error, Result};
use crate::math::{EulerOrder, euler_to_matrix, matrix_to_euler_near};
use glam::{DMat3, DQuat, DVec3};

/// How the arms are refined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefineConfig {
    /// Steps of the search ([`refine_arms`]); 0 turns the refinement off.
    /// Default 3: 72 scores of the pose per frame with two arms, against
    /// the particles' 600 with 6 primitives.
    pub passes: usize,
    /// The first step (degrees), halved after a step that found no gain.
    /// Default 4: three steps reach 12 degrees.
    pub step_deg: f64,
    /// Log-likelihood lost by turning a joint [`RefineConfig::prior_deg`]
    /// about one of its axes from the primitive's pose (by the square of
    /// the turn's ratio to it for any other turn). Default 0.1: a turn of
    /// 20 degrees must cut the silhouette's cost by a tenth.
    pub prior_weight: f64,
    /// See [`RefineConfig::prior_weight`]. Default 20.
    pub prior_deg: f64,
}

impl Default for RefineConfig {
    fn default() -> Self {
        RefineConfig {
            passes: 3,
            step_deg: 4.0,
            prior_weight: 0.1,
            prior_deg: 20.0,
        }
    }
}

impl RefineConfig {
    /// Checks the settings.
    pub fn validate(&self) -> Result<()> {
        let positive = |x: f64| x > 0.0 && x.is_finite();
        if self.passes > 0
            && !(positive(self.step_deg)
                && positive(self.prior_deg)
                && self.prior_weight >= 0.0
                && self.prior_weight.is_finite())
        {
            return Err(Error::invalid(format!(
                "arm refinement needs a positive step and prior spread and a prior weight of 0 or more, got {:?}",
                self
            )));
        }
        Ok(())
    }
}

/// An arm joint the refinement turns: its three rotation channels (frame
/// indices, in the file's order) and their Euler order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmJoint {
    /// Frame indices of the rotation channels.
    pub channels: [usize; 3],
    /// Their order.
    pub order: EulerOrder,
}

/// Every upper and lower arm of `skeleton` with three rotation channels,
/// in file order.
pub fn arm_joints(skeleton: &Skeleton) -> Vec<ArmJoint> {
    skeleton
        .joints
        .iter()
        .filter(|j| {
            matches!(
                joint_role(&j.name),
                JointRole::Part(Part::UpperArm | Part::LowerArm, _)
            )
        })
        .filter_map(|j| {
            let order = EulerOrder::from_channels(&j.channels)?;
            let mut rotations = j
                .channels
                .iter()
                .enumerate()
                .filter(|(_, c)| c.is_rotation())
                .map(|(k, _)| j.first_channel + k);
            let channels = [rotations.next()?, rotations.next()?, rotations.next()?];
            Some(ArmJoint { channels, order })
        })
        .collect()
}

/// Refines `unplaced` (a frame of `positioner`'s skeleton) at `placement`
/// in place, turning `joints` by `config`; returns the refined pose's
/// objective (its log-likelihood less the prior), which is never below the
/// pose's own.
///
/// Each joint turns about its own three axes as the pose holds it (a turn
/// `R exp(w)` of its rotation `R`), not by its Euler angles: an arm raised
/// overhead nears the angles' gimbal lock, where two of them trade against
/// each other and a step in one hardly turns the bone. Each step tries a
/// turn of one step size each way about every axis and takes the one that
/// gains most (steepest ascent); taking the first that gains instead let an
/// arm moved 12 degrees in the image plane settle on a twist that fits
/// worse. The search is the same for the same input, whatever the number
/// of threads.
pub fn refine_arms(
    config: &RefineConfig,
    joints: &[ArmJoint],
    positioner: &mut Positioner<'_>,
    unplaced: &mut [f64],
    placement: &Placement,
) -> f64 {
    let base: Vec<([f64; 3], DMat3)> = joints
        .iter()
        .map(|j| {
            let a = j.channels.map(|c| unplaced[c]);
            (a, euler_to_matrix(j.order, a))
        })
        .collect();
    let inv = 1.0 / config.prior_deg.to_radians();
    let set = |moves: &[f64], frame: &mut [f64]| {
        for ((j, (a, r)), w) in joints.iter().zip(&base).zip(moves.chunks_exact(3)) {
            let turn = DMat3::from_quat(DQuat::from_scaled_axis(DVec3::new(w[0], w[1], w[2])));
            let angles = matrix_to_euler_near(j.order, *r * turn, *a);
            for (&c, v) in j.channels.iter().zip(angles) {
                frame[c] = v;
            }
        }
    };
    let prior =
        |moves: &[f64]| config.prior_weight * moves.iter().map(|m| (m * inv).powi(2)).sum::<f64>();
    let rows = positioner.observation.row_step();
    let mut moves = vec![0.0; 3 * joints.len()];
    let mut best = positioner.score_rows(unplaced, placement, rows);
    // One candidate per axis and way: scored together, spread over the
    // threads.
    let mut candidates = vec![unplaced.to_vec(); 2 * moves.len()];
    let mut tried = vec![Vec::new(); candidates.len()];
    let mut scores = Vec::new();
    let mut step = config.step_deg.to_radians();
    for _ in 0..config.passes {
        for (k, (frame, m)) in candidates.iter_mut().zip(&mut tried).enumerate() {
            m.clone_from(&moves);
            m[k / 2] += if k % 2 == 0 { step } else { -step };
            set(m, frame);
        }
        positioner.score_frames(&candidates, placement, &mut scores, rows);
        // The move that gains most (the first of equals).
        let mut pick = None;
        for (k, (&score, m)) in scores.iter().zip(&tried).enumerate() {
            let s = score - prior(m);
            if s > best {
                best = s;
                pick = Some(k);
            }
        }
        match pick {
            Some(k) => moves.clone_from(&tried[k]),
            None => step *= 0.5,
        }
    }
    // Unturned, the frame keeps its own angles (not their round trip
    // through a rotation).
    if moves.iter().any(|&m| m != 0.0) {
        set(&moves, unplaced);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::BodyModel;
    use crate::camera::{Camera, Preset};
    use crate::fixtures::parametric::{Activity, take};
    use crate::kinematics::forward_kinematics;
    use crate::likelihood::fast::{FastConfig, FastObservation};
    use crate::math::Axis;
    use crate::render::Renderer;
    use crate::tracker::Hypothesis;
    use crate::tracker::placement::RootChannels;

    /// A wave's frame, and the same frame with the left arm's channels
    /// moved by `moves` (degrees, in file order).
    fn frames(moves: &[f64]) -> (crate::bvh::Skeleton, Vec<f64>, Vec<f64>) {
        let b = take(Activity::WaveLeftHand, 0, 1.0, 1).unwrap();
        let sk = b.skeleton.clone();
        let base = b.motion.frame(10).to_vec();
        let mut moved = base.clone();
        let left: Vec<usize> = arm_joints(&sk)
            .iter()
            .flat_map(|j| j.channels)
            .filter(|&c| {
                sk.joints.iter().any(|j| {
                    j.name.ends_with("_L")
                        && (j.first_channel..j.first_channel + j.channels.len()).contains(&c)
                })
            })
            .collect();
        for (&c, m) in left.iter().zip(moves) {
            moved[c] += m.to_radians();
        }
        (sk, base, moved)
    }

    /// Refines `start` against the silhouette of `truth`; the refined
    /// frame, its objective and the start's log-likelihood.
    fn refined(
        sk: &crate::bvh::Skeleton,
        start: &[f64],
        truth: &[f64],
        config: &RefineConfig,
    ) -> (Vec<f64>, f64, f64) {
        let body = BodyModel::new(sk);
        let root = RootChannels::new(sk, Axis::Y).unwrap();
        let placed = forward_kinematics(sk, truth);
        let subject = crate::camera::subject_of(sk, &body, &placed).unwrap();
        let camera = Camera::preset(Preset::Front, &subject, 320, 240).unwrap();
        let mask = Renderer::new().render(&body, &placed, &camera).unwrap();
        let obs = FastObservation::with_config(&mask, &FastConfig::default()).unwrap();
        let placement = Placement {
            position: root.position(truth),
            heading: 0.0,
        };
        // The frames share their root channels: placed where they are.
        let mut unplaced = start.to_vec();
        let mut work = vec![Hypothesis::new()];
        let mut p = Positioner {
            skeleton: sk,
            root: &root,
            body: &body,
            camera: &camera,
            observation: &obs,
            hypotheses: &mut work,
        };
        let step = obs.row_step();
        let before = p.score_rows(&unplaced, &placement, step);
        let score = refine_arms(config, &arm_joints(sk), &mut p, &mut unplaced, &placement);
        root.apply(&placement, &mut unplaced);
        (unplaced, score, before)
    }

    fn arm_error(sk: &crate::bvh::Skeleton, a: &[f64], b: &[f64]) -> f64 {
        let (pa, pb) = (forward_kinematics(sk, a), forward_kinematics(sk, b));
        let arms: Vec<usize> = (0..sk.joints.len())
            .filter(|&j| sk.joints[j].name.contains("Arm") || sk.joints[j].name.starts_with("Hand"))
            .collect();
        arms.iter()
            .map(|&j| (pa.positions[j] - pb.positions[j]).length())
            .sum::<f64>()
            / arms.len() as f64
    }

    #[test]
    fn the_arm_channels_are_the_upper_and_lower_arms_rotations() {
        let (sk, _, _) = frames(&[]);
        let mut expected = Vec::new();
        for j in &sk.joints {
            if ["UpperArm_L", "LowerArm_L", "UpperArm_R", "LowerArm_R"].contains(&j.name.as_str()) {
                for (k, c) in j.channels.iter().enumerate() {
                    if c.is_rotation() {
                        expected.push(j.first_channel + k);
                    }
                }
            }
        }
        assert_eq!(expected.len(), 12);
        let got: Vec<usize> = arm_joints(&sk).iter().flat_map(|j| j.channels).collect();
        assert_eq!(got, expected);
    }

    #[test]
    fn a_moved_arm_is_brought_back_towards_its_silhouette() {
        // A turn about the view axis (the rig's Z), which the silhouette
        // shows. (Where the elbow's bend changes too, an upper arm's twist
        // that turns the forearm towards the camera can fit about as well:
        // the silhouette does not tell them apart.)
        let (sk, start, truth) = frames(&[12.0]);
        let (got, score, before) = refined(&sk, &start, &truth, &RefineConfig::default());
        assert!(score > before, "{score} <= {before}");
        let (e0, e1) = (arm_error(&sk, &start, &truth), arm_error(&sk, &got, &truth));
        assert!(e1 < 0.6 * e0, "arm error {e1:.2} from {e0:.2}");
        // Nothing but the arms moves.
        let arms: Vec<usize> = arm_joints(&sk).iter().flat_map(|j| j.channels).collect();
        let root_channels = sk.joints[0].channels.len();
        for (c, (&g, &s)) in got.iter().zip(&start).enumerate() {
            if !arms.contains(&c) && c >= root_channels {
                assert_eq!(g, s, "channel {c}");
            }
        }
    }

    #[test]
    fn the_silhouettes_own_pose_stays_and_no_passes_move_nothing() {
        let (sk, start, _) = frames(&[]);
        let (got, score, before) = refined(&sk, &start, &start, &RefineConfig::default());
        assert!(
            arm_error(&sk, &got, &start) < 0.5,
            "{}",
            arm_error(&sk, &got, &start)
        );
        assert!(score >= before);
        let none = RefineConfig {
            passes: 0,
            ..RefineConfig::default()
        };
        let (got, score, before) = refined(&sk, &start, &start, &none);
        assert_eq!(got, start);
        assert_eq!(score, before);
    }

    #[test]
    fn settings_out_of_range_are_refused() {
        let bad = RefineConfig {
            step_deg: 0.0,
            ..RefineConfig::default()
        };
        assert!(bad.validate().is_err());
        let off = RefineConfig { passes: 0, ..bad };
        assert!(off.validate().is_ok());
        assert!(RefineConfig::default().validate().is_ok());
    }
}
