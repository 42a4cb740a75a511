//! Forward kinematics: a skeleton and one frame of channel values to each
//! joint's world position and rotation.
//!
//! Convention (the BVH one): a joint's local rotation is the product of its
//! rotation channels in the order listed, `R = R1 * R2 * R3`, and its world
//! transform is `parent_world * T(translation) * R`. The local translation is
//! the OFFSET, with any position channels replacing the matching components.

use crate::bvh::{Channel, Skeleton};
use glam::{DMat3, DVec3};

/// World-space pose of every joint of a skeleton.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Pose {
    /// World position of each joint (file units), indexed like [`Skeleton::joints`].
    pub positions: Vec<DVec3>,
    /// World rotation of each joint (local axes to world).
    pub rotations: Vec<DMat3>,
    /// World position of each joint's End Site, where it has one.
    pub end_sites: Vec<Option<DVec3>>,
}

/// The rotation for one channel and angle (radians).
pub fn channel_rotation(channel: Channel, angle: f64) -> DMat3 {
    match channel {
        Channel::Xrotation => DMat3::from_rotation_x(angle),
        Channel::Yrotation => DMat3::from_rotation_y(angle),
        Channel::Zrotation => DMat3::from_rotation_z(angle),
        _ => DMat3::IDENTITY,
    }
}

/// `r * channel_rotation(channel, angle)`, leaving out the products with
/// the rotation's zeros and ones: the same numbers (up to the sign of a
/// zero), in a third of the arithmetic of forward kinematics' hottest step.
#[inline]
fn turned(r: DMat3, channel: Channel, angle: f64) -> DMat3 {
    let (s, c) = angle.sin_cos();
    let (x, y, z) = (r.x_axis, r.y_axis, r.z_axis);
    match channel {
        Channel::Xrotation => DMat3::from_cols(x, y * c + z * s, y * -s + z * c),
        Channel::Yrotation => DMat3::from_cols(x * c + z * -s, y, x * s + z * c),
        Channel::Zrotation => DMat3::from_cols(x * c + y * s, x * -s + y * c, z),
        _ => r,
    }
}

/// A joint's local rotation and translation from its channel values.
pub fn local_transform(channels: &[Channel], values: &[f64], offset: DVec3) -> (DMat3, DVec3) {
    let mut r = DMat3::IDENTITY;
    let mut t = offset;
    for (&c, &v) in channels.iter().zip(values) {
        if c.is_rotation() {
            r = turned(r, c, v);
        } else {
            t[c.axis()] = v;
        }
    }
    (r, t)
}

/// Computes the pose of `skeleton` for one `frame` of channel values into `pose`,
/// reusing its buffers.
///
/// `frame` must hold [`Skeleton::num_channels`] values (rotations in radians);
/// missing values count as zero.
pub fn forward_kinematics_into(skeleton: &Skeleton, frame: &[f64], pose: &mut Pose) {
    let n = skeleton.joints.len();
    pose.positions.resize(n, DVec3::ZERO);
    pose.rotations.resize(n, DMat3::IDENTITY);
    pose.end_sites.resize(n, None);
    for (i, j) in skeleton.joints.iter().enumerate() {
        let start = j.first_channel.min(frame.len());
        let end = (j.first_channel + j.channels.len()).min(frame.len());
        let (r, t) = local_transform(&j.channels, &frame[start..end], j.offset);
        let (pr, pp) = match j.parent {
            Some(p) => (pose.rotations[p], pose.positions[p]),
            None => (DMat3::IDENTITY, DVec3::ZERO),
        };
        let rot = pr * r;
        let pos = pp + pr * t;
        pose.rotations[i] = rot;
        pose.positions[i] = pos;
        pose.end_sites[i] = j.end_site.map(|e| pos + rot * e);
    }
}

/// Allocating form of [`forward_kinematics_into`].
pub fn forward_kinematics(skeleton: &Skeleton, frame: &[f64]) -> Pose {
    let mut pose = Pose::default();
    forward_kinematics_into(skeleton, frame, &mut pose);
    pose
}

/// Height of the figure in `frame`: the extent along `up` of its joints
/// and End Sites. A root that is only an origin marker (its one child has
/// position channels of its own, so the figure goes wherever that child is,
/// as with Bandai's `joint_Root`) is left out: it may lie metres away.
pub fn figure_height(skeleton: &Skeleton, frame: &[f64], up: crate::math::Axis) -> f64 {
    let pose = forward_kinematics(skeleton, frame);
    let k = up.index();
    let heights: Vec<f64> = pose
        .positions
        .iter()
        .enumerate()
        .filter(|&(i, _)| !origin_marker(skeleton, i))
        .map(|(_, p)| p[k])
        .chain(pose.end_sites.iter().flatten().map(|p| p[k]))
        .collect();
    if heights.is_empty() {
        return 0.0;
    }
    let lo = heights.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    hi - lo
}

/// Whether joint `i` is a root that is only an origin marker: no End
/// Site, and one child with position channels of its own.
fn origin_marker(skeleton: &Skeleton, i: usize) -> bool {
    let j = &skeleton.joints[i];
    let mut children = skeleton.children(i);
    let only = match (children.next(), children.next()) {
        (Some(c), None) => Some(c),
        _ => None,
    };
    j.parent.is_none()
        && j.end_site.is_none()
        && only.is_some_and(|c| skeleton.joints[c].channels.iter().any(|c| !c.is_rotation()))
}

/// The joint the figure hangs from: the root, or its one child where the
/// root is only an origin marker (see [`figure_height`]), as Bandai's
/// `Hips` under `joint_Root`.
pub fn figure_root(skeleton: &Skeleton) -> usize {
    match skeleton.children(0).next() {
        Some(c) if origin_marker(skeleton, 0) => c,
        _ => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turned_is_the_plain_product() {
        let mut rng = crate::rng::stream(5, &[1]);
        use rand::RngExt;
        let axes = [Channel::Xrotation, Channel::Yrotation, Channel::Zrotation];
        for _ in 0..500 {
            let mut r = DMat3::IDENTITY;
            for _ in 0..3 {
                let c = axes[rng.random_range(0..3)];
                let a = rng.random_range(-7.0..7.0);
                let plain = r * channel_rotation(c, a);
                r = turned(r, c, a);
                // Equal numbers: the skipped terms are exact zeros.
                assert_eq!(r, plain);
            }
        }
        assert_eq!(
            turned(DMat3::IDENTITY, Channel::Xposition, 1.0),
            DMat3::IDENTITY
        );
    }
}
