//! `run.json`: how a tracker output was made (the command, its options, the
//! input, camera and frame rate) and when each tracked frame was, so that a
//! result can be traced back and its frames put on the source's clock.

use super::jsonl;
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::tracker::CameraEstimate;
use std::path::Path;

/// The record's file name in a tracker output folder.
pub const RUN_FILE: &str = "run.json";

/// What `run.json` records.
#[derive(Debug, Clone, Copy)]
pub struct RunRecord<'a> {
    /// The command line, program first.
    pub command: &'a [String],
    /// The options as given (any JSON value).
    pub options: &'a serde_json::Value,
    /// The primitive set's folder.
    pub primitives: &'a Path,
    /// Its activities, in the tracker's order.
    pub activities: &'a [String],
    /// What the input is: `silhouettes` (mask images) or `video`.
    pub input_kind: &'a str,
    /// The input's path.
    pub input: &'a Path,
    /// The camera used.
    pub camera: &'a Camera,
    /// How the camera was estimated, when it was.
    pub camera_estimate: Option<&'a CameraEstimate>,
    /// Tracked frames per second.
    pub fps: f64,
    /// Where `fps` comes from (`--fps`, `video`, `summary.json`, `default`).
    pub fps_source: &'a str,
    /// Source frames per tracked frame.
    pub step: usize,
    /// Each tracked frame's index in the source.
    pub source_frames: &'a [usize],
    /// Seconds the tracking took, reading included (not known to a
    /// record made before the run).
    pub tracking_s: Option<f64>,
}

impl RunRecord<'_> {
    /// The record as pretty JSON, with a final newline.
    pub fn to_json(&self) -> Result<String> {
        // A tracked frame's time is its index in the source over the
        // source's rate (the tracked rate times the frame step).
        let source_rate = self.fps * self.step as f64;
        let frames: Vec<serde_json::Value> = self
            .source_frames
            .iter()
            .enumerate()
            .map(|(k, &i)| {
                serde_json::json!({
                    "frame": k,
                    "source_frame": i,
                    "time_s": i as f64 / source_rate,
                })
            })
            .collect();
        let bad = |e: serde_json::Error| Error::invalid(format!("{RUN_FILE}: {e}"));
        let camera: serde_json::Value =
            serde_json::from_str(&self.camera.to_json()).map_err(bad)?;
        let v = serde_json::json!({
            "primtrack_version": env!("CARGO_PKG_VERSION"),
            "command": self.command,
            "options": self.options,
            "primitives": {
                "path": self.primitives.display().to_string(),
                "activities": self.activities,
            },
            "input": {"kind": self.input_kind, "path": self.input.display().to_string()},
            "camera": camera,
            "camera_estimate": self.camera_estimate.map(|e| serde_json::json!({
                "elevation_deg": e.elevation_deg,
                "pitch_deg": e.camera.pitch_deg(glam::DVec3::from(e.camera.spec().up)),
                "frames": e.frames,
                "tried": e.tried.iter().map(|&(d, s)| serde_json::json!({
                    "elevation_deg": d,
                    "mean_log_likelihood": s,
                })).collect::<Vec<_>>(),
            })),
            "fps": self.fps,
            "fps_source": self.fps_source,
            "units": {
                "joints": "the primitive set's skeleton units (centimetres for Bandai and CMU takes)",
                "motion.bvh": "BVH: positions in skeleton units, rotations in degrees",
                "time": "seconds",
            },
            "tracking_s": self.tracking_s,
            "frames_schema_version": jsonl::FRAMES_SCHEMA_VERSION,
            "frames": frames,
        });
        Ok(serde_json::to_string_pretty(&v).map_err(bad)? + "\n")
    }

    /// Writes the record into `dir` (atomically).
    pub fn write(&self, dir: &Path) -> Result<()> {
        crate::fsio::write_atomic(&dir.join(RUN_FILE), self.to_json()?.as_bytes())
    }
}
