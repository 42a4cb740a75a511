//! [`Bvh`] to text. Values are printed in the shortest form that parses back
//! to the same `f64`, so a written file reads back to the same values.

use super::{Bvh, Skeleton};
use crate::error::Result;
use std::fmt::Write as _;
use std::path::Path;

/// Writes `bvh` to `path` (atomically: a temporary file renamed into place).
pub fn write(bvh: &Bvh, path: impl AsRef<Path>) -> Result<()> {
    crate::fsio::write_atomic(path.as_ref(), to_string(bvh).as_bytes())
}

/// Formats `bvh` as BVH text with tab indentation and LF line ends.
pub fn to_string(bvh: &Bvh) -> String {
    let sk = &bvh.skeleton;
    let m = &bvh.motion;
    let mut out = String::with_capacity(4096 + m.values.len() * 12);
    out.push_str("HIERARCHY\n");
    if !sk.joints.is_empty() {
        write_joint(sk, 0, 0, &mut out);
    }
    out.push_str("MOTION\n");
    let _ = writeln!(out, "Frames: {}", m.num_frames());
    let _ = writeln!(out, "Frame Time: {}", m.frame_time);
    let rotation: Vec<bool> = sk
        .joints
        .iter()
        .flat_map(|j| j.channels.iter().map(|c| c.is_rotation()))
        .collect();
    for frame in m.frames() {
        for (i, (&v, &rot)) in frame.iter().zip(&rotation).enumerate() {
            if i > 0 {
                out.push(' ');
            }
            let v = if rot { v.to_degrees() } else { v };
            // `{}` on f64 prints the shortest text that round-trips.
            let _ = write!(out, "{}", v + 0.0);
        }
        out.push('\n');
    }
    out
}

fn write_joint(sk: &Skeleton, index: usize, depth: usize, out: &mut String) {
    let j = &sk.joints[index];
    let indent = "\t".repeat(depth);
    let kind = if j.parent.is_none() { "ROOT" } else { "JOINT" };
    let _ = writeln!(out, "{indent}{kind} {}", j.name);
    let _ = writeln!(out, "{indent}{{");
    let _ = writeln!(
        out,
        "{indent}\tOFFSET {} {} {}",
        j.offset.x, j.offset.y, j.offset.z
    );
    if !j.channels.is_empty() {
        let names: Vec<&str> = j.channels.iter().map(|c| c.name()).collect();
        let _ = writeln!(
            out,
            "{indent}\tCHANNELS {} {}",
            j.channels.len(),
            names.join(" ")
        );
    }
    for child in sk.children(index) {
        write_joint(sk, child, depth + 1, out);
    }
    if let Some(e) = j.end_site {
        let _ = writeln!(out, "{indent}\tEnd Site");
        let _ = writeln!(out, "{indent}\t{{");
        let _ = writeln!(out, "{indent}\t\tOFFSET {} {} {}", e.x, e.y, e.z);
        let _ = writeln!(out, "{indent}\t}}");
    }
    let _ = writeln!(out, "{indent}}}");
}
