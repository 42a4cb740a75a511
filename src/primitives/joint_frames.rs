//! Joint frames: a joint's Euler angles measured from its mean rotation,
//! where the file's own angles sit near gimbal lock.
//!
//! Euler angles are ill-conditioned where the middle angle nears +-90
//! degrees: the first and third angles then trade against each other with
//! hardly any change of the rotation, and a small change of the rotation
//! swings them by tens of degrees. Bandai's `Spine` sits at 85-100 degrees
//! in every take, and an arm waved overhead reaches it at the shoulder. In
//! the file's angles such a joint's first and third angles carry most of a
//! primitive's variance (58-72% of a walk's, 91% of a one-hand wave's) along
//! a direction that does not move the body, and the latent space spends its
//! leading dimensions on it. So for a joint whose middle angle comes within
//! [`GIMBAL_MARGIN_DEG`] of +-90 degrees anywhere in a primitive's data, the
//! joint-angle vector holds the Euler angles (the file's order) of its
//! rotation relative to the joint's mean rotation `Q` over that data:
//! `R = Q E(a)`. Decoding turns them back into the file's angles.

use crate::bvh::Skeleton;
use crate::math::{EulerOrder, euler_to_matrix, matrix_to_euler, matrix_to_euler_near};
use glam::{DMat3, DQuat};

/// Degrees from +-90 of the middle Euler angle within which a joint's data
/// is re-expressed about its mean rotation.
pub const GIMBAL_MARGIN_DEG: f64 = 30.0;

/// One joint whose vector angles are measured from `rotation`.
#[derive(Debug, Clone, PartialEq)]
pub struct JointFrame {
    /// The joint (index into the skeleton).
    pub joint: usize,
    /// Its Euler order (the file's).
    pub order: EulerOrder,
    /// Positions of its three angles in the joint-angle vector.
    pub comps: [usize; 3],
    /// The mean rotation the angles are measured from.
    pub rotation: DMat3,
}

/// Every joint of `skeleton` with three rotation channels: (joint, order,
/// positions of its angles in the joint-angle vector).
pub fn euler_joints(skeleton: &Skeleton) -> Vec<(usize, EulerOrder, [usize; 3])> {
    let mut out = Vec::new();
    let mut comp = 0;
    for (ji, j) in skeleton.joints.iter().enumerate() {
        let n = j.channels.iter().filter(|c| c.is_rotation()).count();
        if let Some(order) = EulerOrder::from_channels(&j.channels) {
            out.push((ji, order, [comp, comp + 1, comp + 2]));
        }
        comp += n;
    }
    out
}

/// The frame of `joint` of `skeleton` measured from `rotation`; `None` when
/// the joint has no three rotation channels.
pub fn frame_of(skeleton: &Skeleton, joint: usize, rotation: DMat3) -> Option<JointFrame> {
    euler_joints(skeleton)
        .into_iter()
        .find(|(j, _, _)| *j == joint)
        .map(|(joint, order, comps)| JointFrame {
            joint,
            order,
            comps,
            rotation,
        })
}

/// The joints of `skeleton` whose middle angle comes within
/// [`GIMBAL_MARGIN_DEG`] of +-90 degrees in any of `rows` (joint-angle
/// vectors of `d` values, the file's angles), each with its mean rotation
/// over the rows; the joints of `keep` keep the file's angles (the heading
/// chain, whose angles the learner turns to a common heading and whose
/// heading the tracker reads).
pub fn choose(skeleton: &Skeleton, rows: &[f64], d: usize, keep: &[usize]) -> Vec<JointFrame> {
    let margin = GIMBAL_MARGIN_DEG.to_radians();
    let mut out = Vec::new();
    if d == 0 {
        return out;
    }
    for (joint, order, comps) in euler_joints(skeleton) {
        if keep.contains(&joint) {
            continue;
        }
        let near = |r: &[f64]| {
            let m = crate::math::wrap_angle(r[comps[1]]);
            // The middle angle's distance from +-90 degrees, whichever
            // branch it was written in.
            (std::f64::consts::FRAC_PI_2 - m.abs()).abs() < margin
        };
        if !rows.chunks_exact(d).any(near) {
            continue;
        }
        // The mean of the rows' rotations: their quaternions on one
        // hemisphere, summed and normalized (close to the chordal mean for
        // rotations that spread less than a right angle).
        let mut sum = DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0);
        let mut first: Option<DQuat> = None;
        for r in rows.chunks_exact(d) {
            let q = DQuat::from_mat3(&euler_to_matrix(order, comps.map(|c| r[c])));
            let f = *first.get_or_insert(q);
            sum += if q.dot(f) < 0.0 { -q } else { q };
        }
        if sum.length() > 0.0 {
            out.push(JointFrame {
                joint,
                order,
                comps,
                rotation: DMat3::from_quat(sum.normalize()),
            });
        }
    }
    out
}

/// Re-expresses the file's angles of `row` in `frames`, each joint's angles
/// the solution nearest `previous`'s (a row in frame angles), or nearest
/// zero (the mean rotation) without one.
pub fn to_frames(frames: &[JointFrame], row: &mut [f64], previous: Option<&[f64]>) {
    for f in frames {
        let r = f.rotation.transpose() * euler_to_matrix(f.order, f.comps.map(|c| row[c]));
        let near = previous.map_or([0.0; 3], |p| f.comps.map(|c| p[c]));
        let a = matrix_to_euler_near(f.order, r, near);
        for (c, v) in f.comps.iter().zip(a) {
            row[*c] = v;
        }
    }
}

/// Turns the frame angles of `row` back into the file's angles (the
/// principal solution: the middle angle in [-90, 90] degrees). The
/// positions are `comps` indices mapped through `at` (the vector itself, or
/// a frame's channels).
pub fn to_file(frames: &[JointFrame], row: &mut [f64], at: impl Fn(usize) -> usize) {
    for f in frames {
        let idx = f.comps.map(&at);
        let r = f.rotation * euler_to_matrix(f.order, idx.map(|c| row[c]));
        let a = matrix_to_euler(f.order, r);
        for (c, v) in idx.iter().zip(a) {
            row[*c] = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bvh::Channel;

    fn skeleton() -> Skeleton {
        let text = "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n JOINT Spine\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 10 0\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.033333\n0 0 0 0 0 0 0 0 0\n";
        crate::bvh::parse(text.as_bytes(), "test").unwrap().skeleton
    }

    #[test]
    fn a_joint_near_gimbal_lock_gets_a_frame_and_its_angles_round_trip() {
        let s = skeleton();
        assert_eq!(
            s.joints[1].channels[0],
            Channel::Zrotation,
            "the test skeleton's spine turns Z first"
        );
        let d = 6;
        // The hips stay level; the spine's middle angle sits near 85
        // degrees, its first and third angles drifting against each other
        // as the file's angles do there.
        let rows: Vec<f64> = (0..50)
            .flat_map(|i| {
                let t = i as f64 * 0.05;
                let spine_x = 85f64.to_radians() + 0.05 * t.sin();
                [
                    0.1 * t.sin(),
                    0.0,
                    0.0,
                    0.8 * t.cos(),
                    spine_x,
                    -0.8 * t.cos() + 0.1 * t,
                ]
            })
            .collect();
        let frames = choose(&s, &rows, d, &[]);
        assert_eq!(frames.len(), 1, "only the spine nears gimbal lock");
        assert_eq!(frames[0].joint, 1);
        let mut spread_file = 0.0;
        let mut spread_frame = 0.0;
        let mut previous: Option<Vec<f64>> = None;
        for r in rows.chunks_exact(d) {
            let mut v = r.to_vec();
            to_frames(&frames, &mut v, previous.as_deref());
            spread_file += r[3].powi(2) + r[5].powi(2);
            spread_frame += v[3].powi(2) + v[5].powi(2);
            // The hips are not touched.
            assert_eq!(&v[..3], &r[..3]);
            let mut back = v.clone();
            to_file(&frames, &mut back, |c| c);
            let want = euler_to_matrix(
                EulerOrder::from_channels(&s.joints[1].channels).unwrap(),
                [r[3], r[4], r[5]],
            );
            let got = euler_to_matrix(frames[0].order, [back[3], back[4], back[5]]);
            assert!(
                (want - got).abs().to_cols_array().iter().all(|e| *e < 1e-9),
                "{r:?} -> {back:?}"
            );
            previous = Some(v);
        }
        // About the mean rotation the same rotations need far smaller
        // first and third angles than the file's.
        assert!(
            spread_frame < 0.05 * spread_file,
            "{spread_frame} against {spread_file}"
        );
    }

    #[test]
    fn joints_far_from_gimbal_lock_keep_the_files_angles() {
        let s = skeleton();
        let rows: Vec<f64> = (0..20)
            .flat_map(|i| [0.0, 0.3 * (i as f64 * 0.1).sin(), 0.0, 0.2, 0.4, -0.1])
            .collect();
        assert!(choose(&s, &rows, 6, &[]).is_empty());
    }
}
