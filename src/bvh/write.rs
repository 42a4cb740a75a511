//! [`Bvh`] to text. Values are printed in the shortest form that parses back
//! to the same `f64`, so a written file reads back to the same values.

use super::{Bvh, MAX_ABS_VALUE, Skeleton};
use crate::error::{Error, Result};
use crate::fsio::{AtomicFile, TempFile};
use std::fmt::Write as _;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

/// Writes `bvh` to `path` (atomically: a temporary file renamed into place).
pub fn write(bvh: &Bvh, path: impl AsRef<Path>) -> Result<()> {
    crate::fsio::write_atomic(path.as_ref(), to_string(bvh).as_bytes())
}

/// Formats `bvh` as BVH text with tab indentation and LF line ends.
pub fn to_string(bvh: &Bvh) -> String {
    let sk = &bvh.skeleton;
    let m = &bvh.motion;
    let mut out = String::with_capacity(4096 + m.values.len() * 12);
    push_hierarchy(sk, &mut out);
    push_motion_header(m.num_frames(), m.frame_time, &mut out);
    let rotation = rotation_flags(sk);
    for frame in m.frames() {
        push_frame(frame, &rotation, &mut out);
    }
    out
}

/// For each channel of a frame, whether it is a rotation (printed in degrees).
pub fn rotation_flags(sk: &Skeleton) -> Vec<bool> {
    sk.joints
        .iter()
        .flat_map(|j| j.channels.iter().map(|c| c.is_rotation()))
        .collect()
}

/// Appends the `HIERARCHY` block.
pub fn push_hierarchy(sk: &Skeleton, out: &mut String) {
    out.push_str("HIERARCHY\n");
    if !sk.joints.is_empty() {
        push_joint(sk, 0, 0, out);
    }
}

/// Appends `MOTION`, `Frames:` and `Frame Time:` lines.
pub fn push_motion_header(frames: usize, frame_time: f64, out: &mut String) {
    out.push_str("MOTION\n");
    let _ = writeln!(out, "Frames: {frames}");
    let _ = writeln!(out, "Frame Time: {frame_time}");
}

/// Appends one frame's values as a line; `rotation` from [`rotation_flags`].
///
/// Values are kept within +-[`MAX_ABS_VALUE`], the parser's bound: a
/// rotation read at the bound can come back from degrees to radians and
/// back one rounding past it, and the file would not read back.
pub fn push_frame(frame: &[f64], rotation: &[bool], out: &mut String) {
    for (i, (&v, &rot)) in frame.iter().zip(rotation).enumerate() {
        if i > 0 {
            out.push(' ');
        }
        let v = if rot { v.to_degrees() } else { v }.clamp(-MAX_ABS_VALUE, MAX_ABS_VALUE);
        // `{}` on f64 prints the shortest text that round-trips.
        let _ = write!(out, "{}", v + 0.0);
    }
    out.push('\n');
}

fn push_joint(sk: &Skeleton, index: usize, depth: usize, out: &mut String) {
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
        push_joint(sk, child, depth + 1, out);
    }
    if let Some(e) = j.end_site {
        let _ = writeln!(out, "{indent}\tEnd Site");
        let _ = writeln!(out, "{indent}\t{{");
        let _ = writeln!(out, "{indent}\t\tOFFSET {} {} {}", e.x, e.y, e.z);
        let _ = writeln!(out, "{indent}\t}}");
    }
    let _ = writeln!(out, "{indent}}}");
}

/// Writes a BVH file frame by frame in constant memory. The frame count goes
/// in the header, so frames are spooled to a temporary file and the BVH is
/// assembled (atomically) by [`BvhStreamWriter::finish`]; dropped unfinished,
/// it leaves nothing behind.
pub struct BvhStreamWriter {
    target: PathBuf,
    spool: TempFile,
    header: String,
    frame_time: f64,
    rotation: Vec<bool>,
    num_channels: usize,
    frames: usize,
    line: String,
}

impl BvhStreamWriter {
    /// Starts a BVH file at `path` for `skeleton` at `frame_time` seconds per frame.
    pub fn create(path: &Path, skeleton: &Skeleton, frame_time: f64) -> Result<Self> {
        if !(frame_time.is_finite() && frame_time > 0.0) {
            return Err(Error::invalid(format!(
                "{}: frame time must be a positive number of seconds, got {frame_time}",
                path.display()
            )));
        }
        let spool = TempFile::create(path, "frames")?;
        let mut header = String::new();
        push_hierarchy(skeleton, &mut header);
        Ok(BvhStreamWriter {
            target: path.to_path_buf(),
            spool,
            header,
            frame_time,
            rotation: rotation_flags(skeleton),
            num_channels: skeleton.num_channels(),
            frames: 0,
            line: String::new(),
        })
    }

    /// Appends one frame of channel values (rotations in radians).
    pub fn push(&mut self, frame: &[f64]) -> Result<()> {
        if frame.len() != self.num_channels {
            return Err(Error::invalid(format!(
                "{}: frame {} has {} values, the skeleton {} channels",
                self.target.display(),
                self.frames,
                frame.len(),
                self.num_channels
            )));
        }
        self.line.clear();
        push_frame(frame, &self.rotation, &mut self.line);
        self.spool
            .write_all(self.line.as_bytes())
            .map_err(|e| Error::io(&self.target, e))?;
        self.frames += 1;
        Ok(())
    }

    /// Frames pushed so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Writes the complete file and removes the spool.
    pub fn finish(mut self) -> Result<()> {
        self.spool
            .finish_writing()
            .map_err(|e| Error::io(&self.target, e))?;
        let mut out = AtomicFile::create(&self.target)?;
        let mut head = std::mem::take(&mut self.header);
        push_motion_header(self.frames, self.frame_time, &mut head);
        out.write_all(head.as_bytes())
            .map_err(|e| Error::io(&self.target, e))?;
        let spool =
            std::fs::File::open(self.spool.path()).map_err(|e| Error::io(&self.target, e))?;
        let mut reader = BufReader::new(spool);
        loop {
            let buf = reader.fill_buf().map_err(|e| Error::io(&self.target, e))?;
            if buf.is_empty() {
                break;
            }
            out.write_all(buf).map_err(|e| Error::io(&self.target, e))?;
            let n = buf.len();
            reader.consume(n);
        }
        out.commit()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streamed_file_equals_whole_file() {
        let b = crate::fixtures::parametric::take(
            crate::fixtures::parametric::Activity::WaveBothHands,
            0,
            1.0,
            5,
        )
        .unwrap();
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.bvh");
        let mut w = BvhStreamWriter::create(&p, &b.skeleton, b.motion.frame_time).unwrap();
        for f in b.motion.frames() {
            w.push(f).unwrap();
        }
        assert!(w.push(&[0.0]).is_err());
        w.finish().unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), to_string(&b));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);

        let q = dir.path().join("dropped.bvh");
        let w = BvhStreamWriter::create(&q, &b.skeleton, 0.1).unwrap();
        drop(w);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
