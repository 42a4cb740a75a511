//! BVH motion capture: the data model, a parser and a writer.
//!
//! A [`Bvh`] is a [`Skeleton`] (the joint tree with offsets and channel lists)
//! plus a [`Motion`] (one row of channel values per frame). Rotation values are
//! held in radians; the parser converts from the file's degrees and the writer
//! converts back, so nothing else in the crate deals with degrees.
//!
//! The split: `parse.rs` turns text into a [`Bvh`] with errors that name the
//! line and column, `write.rs` turns a [`Bvh`] back into text that parses to
//! the same values.

mod parse;
mod write;

pub use parse::{MAX_ABS_VALUE, MAX_FRAME_TIME_S, MAX_JOINT_DEPTH, MIN_FRAME_TIME_S, parse, read};
pub use write::{BvhStreamWriter, to_string, write};

use glam::DVec3;
use serde::Serialize;

/// One degree of freedom of a joint, as named in a BVH `CHANNELS` line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum Channel {
    /// Translation along x.
    Xposition,
    /// Translation along y.
    Yposition,
    /// Translation along z.
    Zposition,
    /// Rotation about x.
    Xrotation,
    /// Rotation about y.
    Yrotation,
    /// Rotation about z.
    Zrotation,
}

impl Channel {
    /// The channel's name as written in a BVH file.
    pub fn name(self) -> &'static str {
        match self {
            Channel::Xposition => "Xposition",
            Channel::Yposition => "Yposition",
            Channel::Zposition => "Zposition",
            Channel::Xrotation => "Xrotation",
            Channel::Yrotation => "Yrotation",
            Channel::Zrotation => "Zrotation",
        }
    }

    /// Parses a channel name; BVH files in the wild use any letter case.
    pub fn from_name(name: &str) -> Option<Channel> {
        Some(match name.to_ascii_lowercase().as_str() {
            "xposition" => Channel::Xposition,
            "yposition" => Channel::Yposition,
            "zposition" => Channel::Zposition,
            "xrotation" => Channel::Xrotation,
            "yrotation" => Channel::Yrotation,
            "zrotation" => Channel::Zrotation,
            _ => return None,
        })
    }

    /// True for the three rotation channels.
    pub fn is_rotation(self) -> bool {
        matches!(
            self,
            Channel::Xrotation | Channel::Yrotation | Channel::Zrotation
        )
    }

    /// The axis index (0 = x, 1 = y, 2 = z).
    pub fn axis(self) -> usize {
        match self {
            Channel::Xposition | Channel::Xrotation => 0,
            Channel::Yposition | Channel::Yrotation => 1,
            Channel::Zposition | Channel::Zrotation => 2,
        }
    }
}

/// Why `name` cannot be a joint name, if it cannot: the writer puts a name
/// on its own line after `JOINT`, and the parser must read back the same
/// name (it takes the rest of the line, trimmed, less a trailing `{`).
pub(crate) fn joint_name_fault(name: &[u8]) -> Option<&'static str> {
    if name.is_empty() {
        Some("empty")
    } else if name.iter().any(|&b| b == b'\n' || b == b'\r') {
        Some("holds a line break")
    } else if name.first().is_some_and(|&b| b == b' ' || b == b'\t')
        || name.last().is_some_and(u8::is_ascii_whitespace)
    {
        Some("starts or ends with a space")
    } else if name.ends_with(b"{") {
        Some("ends with '{', which would read back as the joint's opening brace")
    } else {
        None
    }
}

/// One joint of the skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The joint's name as written after `ROOT` or `JOINT`.
    pub name: String,
    /// Index of the parent joint in [`Skeleton::joints`]; `None` for the root.
    pub parent: Option<usize>,
    /// Offset from the parent joint in the parent's frame (file units).
    pub offset: DVec3,
    /// The joint's channels in file order.
    pub channels: Vec<Channel>,
    /// Index of this joint's first channel in a frame's values.
    pub first_channel: usize,
    /// Offset of the `End Site` below this joint, if it has one.
    pub end_site: Option<DVec3>,
}

/// The joint tree. Joints are stored in file order, so a parent always comes
/// before its children.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    /// The joints, root first, parents before children.
    pub joints: Vec<Joint>,
}

impl Skeleton {
    /// Total number of channels in one frame.
    pub fn num_channels(&self) -> usize {
        self.joints.iter().map(|j| j.channels.len()).sum()
    }

    /// Index of the joint with this name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Indices of the children of joint `index`.
    pub fn children(&self, index: usize) -> impl Iterator<Item = usize> + '_ {
        self.joints
            .iter()
            .enumerate()
            .filter(move |(_, j)| j.parent == Some(index))
            .map(|(i, _)| i)
    }

    /// True when both skeletons have the same joints, hierarchy and channels
    /// (offsets may differ: the same rig on people of other sizes).
    pub fn same_topology(&self, other: &Skeleton) -> bool {
        self.joints.len() == other.joints.len()
            && self.joints.iter().zip(&other.joints).all(|(a, b)| {
                a.name == b.name
                    && a.parent == b.parent
                    && a.channels == b.channels
                    && a.end_site.is_some() == b.end_site.is_some()
            })
    }
}

/// The MOTION block: frame rate and one row of channel values per frame.
///
/// Positions are in file units, rotations in radians.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// Seconds between frames.
    pub frame_time: f64,
    /// Channels per frame.
    pub num_channels: usize,
    /// Frame-major values: frame `f` is `values[f * num_channels..][..num_channels]`.
    pub values: Vec<f64>,
}

impl Motion {
    /// Number of frames.
    pub fn num_frames(&self) -> usize {
        self.values
            .len()
            .checked_div(self.num_channels)
            .unwrap_or(0)
    }

    /// The channel values of frame `index`.
    ///
    /// # Panics
    /// If `index >= self.num_frames()`.
    pub fn frame(&self, index: usize) -> &[f64] {
        &self.values[index * self.num_channels..(index + 1) * self.num_channels]
    }

    /// Iterator over the frames' channel values.
    pub fn frames(&self) -> impl Iterator<Item = &[f64]> {
        self.values.chunks_exact(self.num_channels.max(1))
    }

    /// Frames per second.
    pub fn frame_rate(&self) -> f64 {
        if self.frame_time > 0.0 {
            1.0 / self.frame_time
        } else {
            0.0
        }
    }
}

/// A parsed BVH file.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    /// The joint tree.
    pub skeleton: Skeleton,
    /// The frames.
    pub motion: Motion,
}
