//! How well primitives describe motion: held-out takes projected onto
//! them, and each primitive's reconstruction error on its own data.

use super::trajectory::AngleExtractor;
use super::{Primitive, PrimitiveSet};
use crate::angles::AngleLayout;
use crate::bvh::{Motion, Skeleton};
use crate::error::{Error, Result};
use crate::kinematics::{Pose, forward_kinematics_into};
use crate::math::wrap_angle;

/// The nearest point of one primitive to one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameProjection {
    /// Index of the nearest stored point.
    pub point: usize,
    /// Its progress along its trajectory (0..1).
    pub progress: f64,
    /// RMS over the joint angles of the difference between the frame and the
    /// decoded nearest point, in degrees (differences wrapped to +-180).
    pub angle_error_deg: f64,
    /// Mean over joints of the distance between their positions in the frame
    /// and in the decoded nearest point, both heading-normalized with the
    /// root at its OFFSET (file units: cm for Bandai).
    pub position_error: f64,
}

/// One take projected onto one primitive.
#[derive(Debug, Clone, PartialEq)]
pub struct Projection {
    /// The primitive's activity.
    pub activity: String,
    /// One entry per frame of the take.
    pub frames: Vec<FrameProjection>,
}

/// Means over the frames of a [`Projection`].
#[derive(Debug, Clone, PartialEq)]
pub struct ProjectionSummary {
    /// The primitive's activity.
    pub activity: String,
    /// Mean of [`FrameProjection::angle_error_deg`].
    pub mean_angle_error_deg: f64,
    /// Mean of [`FrameProjection::position_error`].
    pub mean_position_error: f64,
}

impl Projection {
    /// Means over the frames.
    pub fn summary(&self) -> ProjectionSummary {
        let n = self.frames.len().max(1) as f64;
        ProjectionSummary {
            activity: self.activity.clone(),
            mean_angle_error_deg: self.frames.iter().map(|f| f.angle_error_deg).sum::<f64>() / n,
            mean_position_error: self.frames.iter().map(|f| f.position_error).sum::<f64>() / n,
        }
    }
}

/// For every frame of a take, the nearest point of every primitive of `set`
/// and how far it is from the frame (see [`FrameProjection`]).
///
/// The take is treated as one trajectory: heading-normalized at its first
/// frame to each primitive's start heading, with continuous angles starting
/// on the Euler solution nearest the primitive's mean, as trajectories are
/// prepared for learning. Its skeleton must have the
/// set's joints and channels.
pub fn project(
    set: &PrimitiveSet,
    skeleton: &Skeleton,
    motion: &Motion,
) -> Result<Vec<Projection>> {
    let Some(set_skeleton) = set.skeleton() else {
        return Ok(Vec::new());
    };
    if !skeleton.same_topology(set_skeleton) {
        return Err(Error::invalid(
            "the take's skeleton has other joints or channels than the primitive set's",
        ));
    }
    let frames = motion.num_frames();
    if frames == 0 {
        return Err(Error::invalid("the take has no frames"));
    }
    set.primitives
        .iter()
        .map(|p| project_one(p, skeleton, motion))
        .collect()
}

fn project_one(p: &Primitive, skeleton: &Skeleton, motion: &Motion) -> Result<Projection> {
    let hj = skeleton
        .joint_index(&p.provenance().heading_joint)
        .ok_or_else(|| {
            Error::invalid(format!(
                "primitive {}: heading joint {} not in the take's skeleton",
                p.activity(),
                p.provenance().heading_joint
            ))
        })?;
    let ex = AngleExtractor::new(skeleton, p.provenance().up, hj)?;
    let d = p.angle_dim();
    let frames = motion.num_frames();
    let vectors = ex.vectors(
        skeleton,
        motion,
        0,
        frames - 1,
        p.provenance().start_heading,
        Some(&p.mean_angles()),
    );
    let rest = AngleLayout::rest_frame(p.skeleton());
    let mut z = vec![0.0; p.dims()];
    let mut decoded = vec![0.0; d];
    let mut frame_a = rest.clone();
    let mut frame_b = rest.clone();
    let (mut pose_a, mut pose_b) = (Pose::default(), Pose::default());
    let mut out = Vec::with_capacity(frames);
    for a in vectors.chunks_exact(d) {
        p.encode_into(a, &mut z);
        let (point, _) = p.nearest(&z);
        // The angle error in the primitive's own vector, where no joint
        // sits near gimbal lock.
        p.decode_vector_into(p.point(point), &mut decoded);
        let sq: f64 = p
            .to_vector(a)
            .iter()
            .zip(&decoded)
            .map(|(x, y)| wrap_angle(x - y).powi(2))
            .sum();
        super::joint_frames::to_file(&p.parts().joint_frames, &mut decoded, |c| c);
        p.layout.write_channels(a, &mut frame_a);
        p.layout.write_channels(&decoded, &mut frame_b);
        forward_kinematics_into(p.skeleton(), &frame_a, &mut pose_a);
        forward_kinematics_into(p.skeleton(), &frame_b, &mut pose_b);
        let pos: f64 = pose_a
            .positions
            .iter()
            .zip(&pose_b.positions)
            .map(|(x, y)| x.distance(*y))
            .sum::<f64>()
            / pose_a.positions.len().max(1) as f64;
        out.push(FrameProjection {
            point,
            progress: p.progress(point),
            angle_error_deg: (sq / d as f64).sqrt().to_degrees(),
            position_error: pos,
        });
    }
    Ok(Projection {
        activity: p.activity().to_string(),
        frames: out,
    })
}

/// RMS reconstruction error (degrees, over all joint angles of all points)
/// of a primitive on its own training data: with `n x D` centred data and
/// singular values `s`, the residual of keeping `k` dimensions is
/// `sqrt(sum_{i>k} s_i^2 / (n D))` exactly.
pub fn own_reconstruction(p: &Primitive) -> f64 {
    let dropped: f64 = p.singular_values()[p.dims()..].iter().map(|s| s * s).sum();
    let count = (p.num_points() * p.angle_dim()).max(1) as f64;
    (dropped / count).sqrt().to_degrees()
}
