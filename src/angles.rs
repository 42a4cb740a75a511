//! Joint-angle vectors: the fixed-length representation of one frame's pose
//! that motion primitives are learned from.
//!
//! The vector holds every rotation channel of every joint, in file order, in
//! radians: the Euler angles exactly as the BVH defines them. Euler angles wrap
//! at 2*pi, so [`AngleLayout::vectors`] *unwraps* them over time: each angle is
//! moved by a multiple of 2*pi to lie within pi of the previous frame's. The
//! inverse, [`AngleLayout::write_channels`], puts the values back into the
//! rotation channels unchanged, which describes the same rotations, so a vector
//! written as BVH and read again gives the same pose. Position channels are not
//! part of the vector.

use crate::bvh::{Motion, Skeleton};
use std::f64::consts::{PI, TAU};

/// Which frame channels make up the joint-angle vector.
#[derive(Debug, Clone, PartialEq)]
pub struct AngleLayout {
    /// For each vector component, the index of its channel in a frame.
    pub channel_of: Vec<usize>,
    /// For each vector component, the joint it belongs to.
    pub joint_of: Vec<usize>,
    /// Channels per frame of the skeleton the layout was made for.
    pub num_channels: usize,
}

/// Moves `angle` by a multiple of 2*pi so it lies within pi of `previous`.
pub fn unwrap_angle(previous: f64, angle: f64) -> f64 {
    let d = angle - previous;
    if d.abs() <= PI {
        angle
    } else {
        angle - TAU * (d / TAU).round()
    }
}

impl AngleLayout {
    /// The layout of `skeleton`: all its rotation channels in file order.
    pub fn new(skeleton: &Skeleton) -> Self {
        let mut channel_of = Vec::new();
        let mut joint_of = Vec::new();
        for (ji, j) in skeleton.joints.iter().enumerate() {
            for (k, c) in j.channels.iter().enumerate() {
                if c.is_rotation() {
                    channel_of.push(j.first_channel + k);
                    joint_of.push(ji);
                }
            }
        }
        AngleLayout {
            channel_of,
            joint_of,
            num_channels: skeleton.num_channels(),
        }
    }

    /// Length of the vector.
    pub fn dim(&self) -> usize {
        self.channel_of.len()
    }

    /// The vector of one frame, without unwrapping.
    pub fn vector_into(&self, frame: &[f64], out: &mut [f64]) {
        for (o, &c) in out.iter_mut().zip(&self.channel_of) {
            *o = frame[c];
        }
    }

    /// The unwrapped vectors of every frame, frame-major (`frames x dim`).
    pub fn vectors(&self, motion: &Motion) -> Vec<f64> {
        let d = self.dim();
        let mut out = vec![0.0; motion.num_frames() * d];
        for (f, frame) in motion.frames().enumerate() {
            let (done, rest) = out.split_at_mut(f * d);
            let row = &mut rest[..d];
            self.vector_into(frame, row);
            if f > 0 {
                let prev = &done[(f - 1) * d..];
                for (v, &p) in row.iter_mut().zip(prev) {
                    *v = unwrap_angle(p, *v);
                }
            }
        }
        out
    }

    /// Puts `vector` into the rotation channels of `frame`; other channels
    /// are left as they are.
    pub fn write_channels(&self, vector: &[f64], frame: &mut [f64]) {
        for (&v, &c) in vector.iter().zip(&self.channel_of) {
            frame[c] = v;
        }
    }

    /// A frame whose position channels hold each joint's OFFSET and whose
    /// rotations are zero: the base into which vectors are written.
    pub fn rest_frame(skeleton: &Skeleton) -> Vec<f64> {
        let mut frame = vec![0.0; skeleton.num_channels()];
        for j in &skeleton.joints {
            for (k, c) in j.channels.iter().enumerate() {
                if !c.is_rotation() {
                    frame[j.first_channel + k] = j.offset[c.axis()];
                }
            }
        }
        frame
    }
}
