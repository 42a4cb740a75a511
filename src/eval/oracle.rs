//! The oracle: with the true placement (hips position and heading), every
//! stored point of a primitive is rendered and scored, and the best is the
//! pose the likelihood prefers when nothing has to be tracked. It bounds
//! what the particle filters can reach with that primitive; the search is
//! [`super::exhaustive`]. [`OracleTest`] gathers the oracle's frames of one
//! take.

use super::exhaustive::exhaustive;
use super::metrics::JointSet;
use crate::body::{BodyModel, facing};
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::kinematics::{Pose, forward_kinematics};
use crate::likelihood::fast::FastObservation;
use crate::primitives::{Primitive, PrimitiveSet};
use crate::tracker::Hypothesis;
use crate::tracker::placement::{Placement, RootChannels, signed_angle};
use glam::DVec3;
use serde::Serialize;

/// The placement that puts primitive `p`'s poses where the true `frame`
/// (a BVH frame of the same skeleton) is: the frame's root position, and the
/// heading turning the primitive's mean pose to face as the frame's pose
/// does.
pub fn true_placement(p: &Primitive, frame: &[f64]) -> Result<Placement> {
    let sk = p.skeleton();
    if frame.len() != sk.num_channels() {
        return Err(Error::invalid(format!(
            "a frame of {} channels for a skeleton of {}",
            frame.len(),
            sk.num_channels()
        )));
    }
    let up = p.provenance().up.unit();
    let root = RootChannels::new(sk, p.provenance().up)?;
    let f_mean = facing(sk, &forward_kinematics(sk, &p.mean_frame()), up);
    let f_truth = facing(sk, &forward_kinematics(sk, frame), up);
    let heading = match (f_mean, f_truth) {
        (Some(a), Some(b)) => signed_angle(a, b, up),
        _ => 0.0,
    };
    Ok(Placement {
        position: root.position(frame),
        heading,
    })
}

/// The world pose of stored point `point` of `p` at `placement`.
pub fn placed_pose(p: &Primitive, point: usize, placement: &Placement) -> Result<Pose> {
    let root = RootChannels::new(p.skeleton(), p.provenance().up)?;
    let mut h = Hypothesis::new();
    h.place_latent(p, &root, p.point(point), placement);
    Ok(h.into_pose())
}

/// The oracle's answer on one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct OracleFrame {
    /// Best stored point.
    pub point: usize,
    /// Its latent coordinates.
    pub latent: Vec<f64>,
    /// Its relative position along its trajectory (0..=1).
    pub progress: f64,
    /// Its log-likelihood.
    pub log_likelihood: f64,
    /// Mean root-relative joint error against the truth (world units).
    pub joint_error: f64,
    /// The same after rigid alignment.
    pub procrustes_error: f64,
}

/// Searches every stored point of `single` (a set of one primitive) at the
/// true placement of `frame` and scores the best against `truth` joints.
pub fn oracle_frame(
    single: &PrimitiveSet,
    body: &BodyModel,
    camera: &Camera,
    observation: &FastObservation,
    frame: &[f64],
    truth: &[DVec3],
    joints: &JointSet,
) -> Result<OracleFrame> {
    let p = single
        .primitives
        .first()
        .ok_or_else(|| Error::invalid("the oracle needs a primitive"))?;
    let placement = true_placement(p, frame)?;
    let best = exhaustive(single, body, camera, observation, &[placement])?;
    let pose = placed_pose(p, best.point, &placement)?;
    Ok(OracleFrame {
        point: best.point,
        latent: p.point(best.point).to_vec(),
        progress: p.progress(best.point),
        log_likelihood: best.log_likelihood,
        joint_error: joints.root_relative(truth, &pose.positions),
        procrustes_error: joints.procrustes(truth, &pose.positions),
    })
}

/// The oracle on one take.
#[derive(Debug, Clone, Serialize)]
pub struct OracleTest {
    /// The take.
    pub file: String,
    /// Index of its activity's primitive.
    pub primitive: usize,
    /// Its activity.
    pub activity: String,
    /// Mean root-relative joint error of the oracle's poses.
    pub joint_cm: f64,
    /// The same after rigid alignment.
    pub procrustes_cm: f64,
    /// The oracle's relative progress along its trajectory, per frame.
    pub progress: Vec<f64>,
    /// Its best point per frame.
    pub points: Vec<usize>,
    /// Per-frame details (latent points for the sweep and the plot).
    #[serde(skip)]
    pub frames: Vec<OracleFrame>,
}

impl OracleTest {
    /// Gathers the oracle's frames of one take.
    pub fn new(file: &str, primitive: usize, activity: &str, frames: Vec<OracleFrame>) -> Self {
        let n = frames.len().max(1) as f64;
        OracleTest {
            file: file.to_string(),
            primitive,
            activity: activity.to_string(),
            joint_cm: frames.iter().map(|f| f.joint_error).sum::<f64>() / n,
            procrustes_cm: frames.iter().map(|f| f.procrustes_error).sum::<f64>() / n,
            progress: frames.iter().map(|f| f.progress).collect(),
            points: frames.iter().map(|f| f.point).collect(),
            frames,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Preset;
    use crate::fixtures::parametric::{Activity, take};
    use crate::primitives::{LearnConfig, Take, learn_set};
    use crate::render::Renderer;

    #[test]
    fn oracle_recovers_a_learned_frame() {
        // A frame of a take the primitive was learned from is (up to the
        // SVD's truncation) one of its stored points: the oracle finds a
        // pose close to it, far closer than the primitive's mean pose.
        let takes: Vec<Take> = (0..2)
            .map(|t| Take {
                activity: "wave-left-hand".to_string(),
                source: format!("t{t}"),
                bvh: take(Activity::WaveLeftHand, t, 3.0, 5).unwrap(),
            })
            .collect();
        let set = learn_set(&takes, &LearnConfig::default()).unwrap();
        let p = &set.primitives[0];
        let bvh = &takes[1].bvh;
        let sk = &bvh.skeleton;
        let body = BodyModel::new(sk);
        let i = 40;
        let frame = bvh.motion.frame(i).to_vec();
        let pose = forward_kinematics(sk, &frame);
        let subject = crate::camera::subject_of(sk, &body, &pose).unwrap();
        let camera = Camera::preset(Preset::Front, &subject, 160, 120).unwrap();
        let mask = Renderer::new().render(&body, &pose, &camera).unwrap();
        let obs = FastObservation::new(&mask).unwrap();
        let joints = JointSet::of(sk).unwrap();
        let got =
            oracle_frame(&set, &body, &camera, &obs, &frame, &pose.positions, &joints).unwrap();

        let placement = true_placement(p, &frame).unwrap();
        let mut mean = p.mean_frame();
        RootChannels::new(sk, p.provenance().up)
            .unwrap()
            .apply(&placement, &mut mean);
        let mean_err =
            joints.root_relative(&pose.positions, &forward_kinematics(sk, &mean).positions);
        assert!(
            got.joint_error < 0.5 * mean_err,
            "{} vs mean {mean_err}",
            got.joint_error
        );
        assert!((0.0..=1.0).contains(&got.progress));
        assert_eq!(got.latent.len(), p.dims());
    }

    #[test]
    fn true_placement_of_a_turned_frame_turns_with_it() {
        let bvh = take(Activity::RaiseArms, 0, 2.0, 5).unwrap();
        let takes = vec![Take {
            activity: "raise-arms".to_string(),
            source: "t".to_string(),
            bvh: bvh.clone(),
        }];
        let set = learn_set(&takes, &LearnConfig::default()).unwrap();
        let p = &set.primitives[0];
        let root = RootChannels::new(p.skeleton(), p.provenance().up).unwrap();
        let frame = bvh.motion.frame(10).to_vec();
        let a = true_placement(p, &frame).unwrap();
        let mut turned = frame.clone();
        let pos = root.position(&turned);
        root.apply(
            &Placement {
                position: pos + DVec3::new(5.0, 0.0, 0.0),
                heading: 0.5,
            },
            &mut turned,
        );
        let b = true_placement(p, &turned).unwrap();
        let d = crate::math::wrap_angle(b.heading - a.heading - 0.5);
        assert!(d.abs() < 0.05, "heading {} then {}", a.heading, b.heading);
        assert!((b.position - pos - DVec3::new(5.0, 0.0, 0.0)).length() < 1e-9);
    }
}
