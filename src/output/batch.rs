//! Many videos tracked into one folder: `OUT/<video stem>/` per video,
//! holding what `primtrack track` writes, and `OUT/summary.json`.
//!
//! This is what `primtrack batch` and the Python package's Ray runner
//! share: which folder each video gets and which are done ([`plan`]), one
//! video's run ([`track_one`]) and the summary ([`SummaryWriter`]). A
//! video's folder is written whole or not at all, so a video counts as
//! done exactly when its folder is there with every file it lists: a rerun
//! skips those, and a run killed part-way leaves nothing half-written.

use super::run_record;
use super::track_folder::{CameraChoice, Observer, Provenance, TrackInput, TrackJob};
use crate::error::{Error, Result};
use crate::extract::ExtractOptions;
use crate::tracker::TrackerConfig;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

/// The summary's file name in a batch folder.
pub const SUMMARY_FILE: &str = "summary.json";
/// The command a batch folder is recorded as written by.
pub const COMMAND: &str = "batch";

/// One video of a batch, with what it overrides of the batch's settings.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BatchItem {
    /// The video.
    pub video: PathBuf,
    /// Its background (an image, clip or folder), else the batch's.
    pub background: Option<PathBuf>,
    /// Its camera (a preset name or a camera file), else the batch's.
    pub camera: Option<String>,
}

impl BatchItem {
    /// A video with the batch's background and camera.
    pub fn new(video: impl Into<PathBuf>) -> BatchItem {
        BatchItem {
            video: video.into(),
            background: None,
            camera: None,
        }
    }
}

/// Reads a manifest: a CSV file with a header naming the column `video`
/// and, optionally, `background` and `camera`; an empty cell means the
/// batch's setting. Relative paths are taken from the manifest's folder.
pub fn read_manifest(path: &Path) -> Result<Vec<BatchItem>> {
    let base = path.parent().unwrap_or(Path::new(""));
    let resolve = |s: &str| -> PathBuf {
        let p = Path::new(s);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            base.join(p)
        }
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| csv_error(path, e))?;
    let header = reader.headers().map_err(|e| csv_error(path, e))?.clone();
    let mut columns = (None, None, None);
    for (i, name) in header.iter().enumerate() {
        match name {
            "video" => columns.0 = Some(i),
            "background" => columns.1 = Some(i),
            "camera" => columns.2 = Some(i),
            other => {
                return Err(Error::format(
                    path,
                    format!(
                        "line 1: unknown column {other:?} (expected video, background, camera)"
                    ),
                ));
            }
        }
    }
    let Some(video_col) = columns.0 else {
        return Err(Error::format(path, "line 1: no column named \"video\""));
    };
    let mut items = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| csv_error(path, e))?;
        let line = record.position().map_or(0, |p| p.line());
        let cell = |col: Option<usize>| {
            col.and_then(|c| record.get(c))
                .filter(|s| !s.is_empty())
                .map(str::to_string)
        };
        let Some(video) = cell(Some(video_col)) else {
            return Err(Error::format(path, format!("line {line}: no video")));
        };
        let camera = cell(columns.2).map(|c| {
            if crate::camera::Preset::from_name(&c).is_ok() {
                c
            } else {
                resolve(&c).display().to_string()
            }
        });
        items.push(BatchItem {
            video: resolve(&video),
            background: cell(columns.1).map(|b| resolve(&b)),
            camera,
        });
    }
    if items.is_empty() {
        return Err(Error::format(path, "no videos"));
    }
    Ok(items)
}

fn csv_error(path: &Path, e: csv::Error) -> Error {
    let line = e
        .position()
        .map_or(String::new(), |p| format!("line {}: ", p.line()));
    let text = e.to_string();
    match e.into_kind() {
        csv::ErrorKind::Io(io) => Error::io(path, io),
        _ => Error::format(path, format!("{line}{text}")),
    }
}

/// A video's place in a batch folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlanEntry {
    /// The video and its overrides.
    pub item: BatchItem,
    /// Its folder's name in the batch folder (the video's stem).
    pub name: String,
    /// Whether its folder is already complete.
    pub done: bool,
}

/// A batch folder and what goes into it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Plan {
    /// The batch folder.
    pub out: PathBuf,
    /// One entry per video, in the order given.
    pub entries: Vec<PlanEntry>,
}

/// Prepares batch folder `out` for `items`: made if absent; an existing
/// one must be empty or an earlier batch's (which is then resumed). Two
/// videos with the same stem, which would share a folder, are refused.
pub fn plan(out: &Path, items: Vec<BatchItem>) -> Result<Plan> {
    let mut seen: HashMap<String, &Path> = HashMap::new();
    let mut names = Vec::with_capacity(items.len());
    for item in &items {
        let name = item
            .video
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .filter(|s| !s.is_empty() && !s.starts_with('.') && s != "summary")
            .ok_or_else(|| {
                Error::invalid(format!(
                    "{}: cannot name an output folder after this video",
                    item.video.display()
                ))
            })?;
        if let Some(other) = seen.insert(name.clone(), &item.video) {
            return Err(Error::invalid(format!(
                "{} and {}: both would be written to {}/{name}; give videos distinct names",
                other.display(),
                item.video.display(),
                out.display()
            )));
        }
        names.push(name);
    }
    prepare(out)?;
    let entries = items
        .into_iter()
        .zip(names)
        .map(|(item, name)| {
            let done = is_done(&out.join(&name));
            PlanEntry { item, name, done }
        })
        .collect();
    Ok(Plan {
        out: out.to_path_buf(),
        entries,
    })
}

/// Makes `out`, or checks that it is empty or an earlier batch's.
fn prepare(out: &Path) -> Result<()> {
    match std::fs::symlink_metadata(out) {
        Err(_) => {
            std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
        }
        Ok(meta) if meta.is_dir() => {
            let empty = std::fs::read_dir(out)
                .map_err(|e| Error::io(out, e))?
                .next()
                .is_none();
            let ours = std::fs::read_to_string(out.join(crate::fsio::MARKER))
                .ok()
                .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
                .is_some_and(|v| v["command"] == COMMAND);
            if !empty && !ours {
                return Err(Error::invalid(format!(
                    "{}: exists and is not an earlier batch's output; choose another folder",
                    out.display()
                )));
            }
        }
        Ok(_) => {
            return Err(Error::invalid(format!(
                "{}: exists and is not a folder",
                out.display()
            )));
        }
    }
    crate::fsio::mark_output(out, COMMAND)
}

/// Whether `dir` is a complete tracker output.
pub fn is_done(dir: &Path) -> bool {
    crate::fsio::complete_output(dir).as_deref() == Some("track")
        && [
            super::track_writer::FRAMES_FILE,
            super::track_writer::MOTION_FILE,
            run_record::RUN_FILE,
        ]
        .iter()
        .all(|f| dir.join(f).is_file())
}

/// What every video of a batch shares.
#[derive(Debug, Clone)]
pub struct BatchSettings {
    /// The primitive set's folder.
    pub primitives: PathBuf,
    /// The camera when a video gives none: a preset name or a camera file.
    pub camera: String,
    /// How every preset camera is raised and tilted (camera files are
    /// already placed).
    pub view: crate::camera::View,
    /// Estimate each preset camera's elevation from its video.
    pub estimate: Option<crate::tracker::CameraSearch>,
    /// The tracker's settings.
    pub config: TrackerConfig,
    /// How silhouettes are extracted (its background is the default one).
    pub extract: ExtractOptions,
    /// A body radii file.
    pub body: Option<PathBuf>,
    /// The videos' frame rate, else each video's own.
    pub fps: Option<f64>,
}

/// Tracks one video of the plan into its folder (replacing only an
/// incomplete earlier output of primtrack).
pub fn track_one(
    plan: &Plan,
    entry: &PlanEntry,
    settings: &BatchSettings,
    provenance: Provenance<'_>,
    observer: &mut dyn Observer,
) -> Result<super::track_folder::TrackSummary> {
    let mut extract = settings.extract.clone();
    if let Some(b) = &entry.item.background {
        extract.background = Some(b.clone());
    }
    let camera = entry.item.camera.as_deref().unwrap_or(&settings.camera);
    let job = TrackJob {
        primitives: settings.primitives.clone(),
        set: None,
        input: TrackInput::Video {
            path: entry.item.video.clone(),
            extract,
        },
        camera: match CameraChoice::parse(camera)? {
            CameraChoice::Preset(p, _) => CameraChoice::Preset(p, settings.view),
            other => other,
        },
        estimate: settings.estimate.clone(),
        config: settings.config.clone(),
        body: settings.body.clone(),
        fps: settings.fps,
        truth: None,
        overlay: false,
    };
    job.run(
        Some((&plan.out.join(&entry.name), true)),
        provenance,
        observer,
    )
}

/// One video's line of the summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VideoRecord {
    /// The video, as given.
    pub video: String,
    /// Its folder in the batch folder.
    pub out: String,
    /// `done`, `failed`, or `pending` (not tracked yet).
    pub status: String,
    /// Frames tracked.
    pub frames: Option<usize>,
    /// Frames with a person.
    pub person_frames: Option<usize>,
    /// Frames tracked per second (reading included).
    pub fps: Option<f64>,
    /// Frames on which each activity was the (online) answer.
    pub activity_counts: BTreeMap<String, usize>,
    /// Frames on which each activity was the offline answer.
    pub activity_offline_counts: BTreeMap<String, usize>,
    /// Why the video failed.
    pub error: Option<String>,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BatchSummary {
    /// Videos done, failed and pending.
    pub done: usize,
    /// See `done`.
    pub failed: usize,
    /// See `done`.
    pub pending: usize,
    /// One record per video, in the order given.
    pub videos: Vec<VideoRecord>,
}

/// The record of a video: read from its folder when done, else its
/// failure (from `failures`, by folder name), else pending.
pub fn record_of(
    plan: &Plan,
    entry: &PlanEntry,
    failures: &HashMap<String, String>,
) -> Result<VideoRecord> {
    let dir = plan.out.join(&entry.name);
    let mut r = VideoRecord {
        video: entry.item.video.display().to_string(),
        out: entry.name.clone(),
        status: "pending".to_string(),
        frames: None,
        person_frames: None,
        fps: None,
        activity_counts: BTreeMap::new(),
        activity_offline_counts: BTreeMap::new(),
        error: None,
    };
    if is_done(&dir) {
        let frames_path = dir.join(super::track_writer::FRAMES_FILE);
        let text = std::fs::read_to_string(&frames_path).map_err(|e| Error::io(&frames_path, e))?;
        let (mut frames, mut person) = (0, 0);
        for (i, line) in text.lines().enumerate() {
            let v: serde_json::Value = serde_json::from_str(line)
                .map_err(|e| Error::format(&frames_path, format!("line {}: {e}", i + 1)))?;
            frames += 1;
            person += v.get("joints").is_some() as usize;
            for (key, counts) in [
                ("activity", &mut r.activity_counts),
                ("activity_offline", &mut r.activity_offline_counts),
            ] {
                if let Some(a) = v.get(key).and_then(|a| a.as_str()) {
                    *counts.entry(a.to_string()).or_default() += 1;
                }
            }
        }
        let run_path = dir.join(run_record::RUN_FILE);
        let run: serde_json::Value = std::fs::read_to_string(&run_path)
            .map_err(|e| Error::io(&run_path, e))
            .and_then(|t| {
                serde_json::from_str(&t).map_err(|e| Error::format(&run_path, e.to_string()))
            })?;
        r.status = "done".to_string();
        r.frames = Some(frames);
        r.person_frames = Some(person);
        r.fps = run["tracking_s"]
            .as_f64()
            .filter(|s| *s > 0.0)
            .map(|s| frames as f64 / s);
    } else if let Some(e) = failures.get(&entry.name) {
        r.status = "failed".to_string();
        r.error = Some(e.clone());
    }
    Ok(r)
}

/// Writes `OUT/summary.json` (atomically) from the folders as they are
/// and this run's `failures`, and returns it.
pub fn write_summary(plan: &Plan, failures: &HashMap<String, String>) -> Result<BatchSummary> {
    SummaryWriter::new(plan, failures)?.write()
}

/// `summary.json` kept up to date through a run: every folder is read once,
/// then only the video just tracked, so that writing the summary after each
/// of N videos costs N records rather than every frame of every finished
/// video again.
#[derive(Debug)]
pub struct SummaryWriter<'a> {
    plan: &'a Plan,
    records: Vec<VideoRecord>,
}

impl<'a> SummaryWriter<'a> {
    /// The records of every video of `plan`, from its folders and `failures`.
    pub fn new(plan: &'a Plan, failures: &HashMap<String, String>) -> Result<Self> {
        let records = plan
            .entries
            .iter()
            .map(|e| record_of(plan, e, failures))
            .collect::<Result<Vec<_>>>()?;
        Ok(SummaryWriter { plan, records })
    }

    /// Reads again the record of entry `index` (the video just tracked).
    pub fn update(&mut self, index: usize, failures: &HashMap<String, String>) -> Result<()> {
        let entry = self.plan.entries.get(index).ok_or_else(|| {
            Error::invalid(format!(
                "batch entry {index} of {}",
                self.plan.entries.len()
            ))
        })?;
        self.records[index] = record_of(self.plan, entry, failures)?;
        Ok(())
    }

    /// Writes `OUT/summary.json` (atomically) and returns it.
    pub fn write(&self) -> Result<BatchSummary> {
        let count = |s: &str| self.records.iter().filter(|v| v.status == s).count();
        let summary = BatchSummary {
            done: count("done"),
            failed: count("failed"),
            pending: count("pending"),
            videos: self.records.clone(),
        };
        let path = self.plan.out.join(SUMMARY_FILE);
        let text = serde_json::to_string_pretty(&summary)
            .map_err(|e| Error::invalid(format!("{}: {e}", path.display())))?;
        crate::fsio::write_atomic(&path, format!("{text}\n").as_bytes())?;
        crate::fsio::mark_output(&self.plan.out, COMMAND)?;
        Ok(summary)
    }
}

#[cfg(test)]
mod tests;
