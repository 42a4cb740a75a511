//! Result files shared by the commands: joint positions as JSON lines.
//!
//! One format serves `fk`, `synth`'s ground truth and the tracker's frames:
//! one JSON object per line, `{"frame": i, ..., "joints": {"Hips": [x, y, z], ...}}`,
//! joints in skeleton order, world coordinates in the BVH's units.
//! `overlay` draws the tracker's estimate over the observed silhouette;
//! `offline_joints` adds each frame's smoothed joints to its line;
//! `track_writer` writes a tracked sequence's folder, and `run_record` its
//! `run.json`; `silhouette_folder` and `synth_folder` write what
//! `primtrack silhouette` and `primtrack synth` make.

#[cfg(feature = "plot")]
pub mod activity_plot;
pub mod batch;
pub mod jsonl;
pub mod offline_joints;
pub mod overlay;
pub mod run_record;
pub mod silhouette_folder;
pub mod synth_folder;
pub mod track_folder;
pub mod track_writer;

pub use run_record::RunRecord;
pub use track_writer::TrackWriter;
