//! The tracker's output folder, written frame by frame: the one sink that
//! `primtrack track`, the demo and batch runs write through.
//!
//! Each frame's line is spooled once its offline joints are known (a few
//! frames later, [`super::offline_joints`]) and its pose goes to
//! `motion.bvh`'s spool as soon as it is tracked, so memory does not grow
//! with the sequence (but for one row of probabilities per frame, for the
//! plot). [`TrackWriter::finish`] then writes `frames.jsonl` with the
//! offline answer added, `motion.bvh` and (feature `plot`) `activity.png`.
//! Write into an [`crate::fsio::AtomicDir`] to have the folder whole or
//! absent.

use super::jsonl;
use super::offline_joints::OfflineJointLines;
use crate::activity::phase::Posterior;
use crate::bvh::BvhStreamWriter;
use crate::error::{Error, Result};
use crate::fsio::TempFile;
use crate::imgproc::Mask;
use crate::tracker::{TrackFrame, Tracker};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Files written into the folder.
pub const FRAMES_FILE: &str = "frames.jsonl";
/// The tracked motion.
pub const MOTION_FILE: &str = "motion.bvh";
/// The activity plot.
pub const ACTIVITY_PLOT: &str = "activity.png";
/// The overlays' folder.
pub const OVERLAYS_DIR: &str = "overlays";

/// Writes one tracked sequence into a folder.
pub struct TrackWriter {
    frames_path: PathBuf,
    spool: TempFile,
    offline_joints: OfflineJointLines,
    motion: BvhStreamWriter,
    overlays: Option<PathBuf>,
    names: Vec<String>,
    joint_names: Vec<String>,
    last_pose: Vec<f64>,
    probabilities: Vec<Vec<f64>>,
    fps: f64,
    dir: PathBuf,
}

impl TrackWriter {
    /// Starts writing into the existing folder `dir` what `tracker` tracks
    /// at `fps` frames per second; with `overlays`, one overlay PNG per
    /// frame goes into `dir/overlays/`.
    pub fn create(dir: &Path, tracker: &Tracker, fps: f64, overlays: bool) -> Result<TrackWriter> {
        let frames_path = dir.join(FRAMES_FILE);
        let overlays = if overlays {
            let d = dir.join(OVERLAYS_DIR);
            std::fs::create_dir_all(&d).map_err(|e| Error::io(&d, e))?;
            Some(d)
        } else {
            None
        };
        let skeleton = tracker.skeleton();
        let joint_names: Vec<String> = skeleton.joints.iter().map(|j| j.name.clone()).collect();
        Ok(TrackWriter {
            offline_joints: OfflineJointLines::new(fps, &joint_names)?,
            spool: TempFile::create(&frames_path, "online")?,
            motion: BvhStreamWriter::create(&dir.join(MOTION_FILE), skeleton, 1.0 / fps)?,
            frames_path,
            overlays,
            names: tracker.activities().to_vec(),
            joint_names,
            last_pose: Vec::new(),
            probabilities: Vec::new(),
            fps,
            dir: dir.to_path_buf(),
        })
    }

    /// Writes one frame: its line, its pose (a frame with nobody repeats
    /// the last pose, the rest pose before the first, since `motion.bvh`
    /// needs one every frame) and, if asked for, its overlay over
    /// `observed`.
    pub fn write(&mut self, tracker: &Tracker, t: &TrackFrame, observed: &Mask) -> Result<()> {
        let line = jsonl::track_frame_line(t, &self.names, &self.joint_names);
        let joints = t.estimate.as_ref().map(|e| e.joints.as_slice());
        if let Some(done) = self.offline_joints.push(line, joints) {
            writeln!(self.spool, "{done}").map_err(|e| Error::io(&self.frames_path, e))?;
        }
        if let Some(e) = &t.estimate {
            self.last_pose.clone_from(&e.channels);
        } else if self.last_pose.is_empty() {
            self.last_pose = crate::angles::AngleLayout::rest_frame(tracker.skeleton());
        }
        self.motion.push(&self.last_pose)?;
        if let Some(dir) = &self.overlays {
            let img = super::overlay::track_overlay(tracker, t, observed)?;
            img.write_png(&dir.join(format!("{:06}.png", t.frame)))?;
        }
        self.probabilities.push(if t.estimate.is_some() {
            t.activity.probabilities.clone()
        } else {
            Vec::new()
        });
        Ok(())
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.probabilities.len()
    }

    /// Completes the folder: `frames.jsonl` with the offline answer
    /// (`Tracker::offline` once the sequence has ended), `motion.bvh` and
    /// the plot, with `truth` (activity index per frame) drawn as a band.
    pub fn finish(mut self, offline: &[Posterior], truth: Option<&[Option<usize>]>) -> Result<()> {
        for done in self.offline_joints.finish() {
            writeln!(self.spool, "{done}").map_err(|e| Error::io(&self.frames_path, e))?;
        }
        self.spool
            .finish_writing()
            .map_err(|e| Error::io(&self.frames_path, e))?;
        jsonl::write_with_offline(self.spool.path(), &self.frames_path, &self.names, offline)?;
        self.motion.finish()?;
        #[cfg(feature = "plot")]
        super::activity_plot::plot_activity(
            &self.dir.join(ACTIVITY_PLOT),
            &self.names,
            &self.probabilities,
            truth,
            self.fps,
        )?;
        #[cfg(not(feature = "plot"))]
        let _ = (truth, &self.dir, self.fps);
        Ok(())
    }
}
