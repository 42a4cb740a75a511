//! `primtrack._native`: the Python package's bindings, thin wrappers over
//! the library API that the command line uses (options parsed by the same
//! parser, runs made by the same [`TrackJob`] and batch plan), so that a
//! call gives what the matching command gives.
//!
//! Values cross as plain types: masks as bytes, frames as the JSON lines
//! `frames.jsonl` holds (the Python side makes them `Frame`s), so that a
//! frame from Python equals the command line's to the last bit.

use primtrack::body::BodyModel;
use primtrack::camera::{Camera, Preset};
use primtrack::extract::MaskSource;
use primtrack::imgproc::Mask;
use primtrack::options::{self, LearnSettings, OptionValue, TrackSettings, TrackerArgs};
use primtrack::output::batch::{self, BatchItem, BatchSettings, Plan, PlanEntry};
use primtrack::output::jsonl;
use primtrack::output::offline_joints::OfflineJointLines;
use primtrack::output::track_folder::{CameraChoice, Observer, Provenance, TrackInput, TrackJob};
use primtrack::primitives::{self, PrimitiveSet};
use primtrack::tracker::{TrackFrame, Tracker};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};
use std::collections::HashMap;
use std::path::PathBuf;

/// A library error as the Python exception that fits it, its message
/// naming the file, line or frame as the command line's does.
fn py_err(e: primtrack::Error) -> PyErr {
    let message = primtrack::fsio::user_message(&e.to_string());
    match &e {
        primtrack::Error::Io { .. } if e.is_not_found() => PyFileNotFoundError::new_err(message),
        primtrack::Error::Io { .. } => PyOSError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

/// Keyword arguments as option pairs: `True`/`False` for switches,
/// numbers, strings and paths as the command line would spell them;
/// `None` leaves the option at its default.
fn option_pairs(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, OptionValue)>> {
    let mut out = Vec::new();
    let Some(kwargs) = kwargs else {
        return Ok(out);
    };
    let os = kwargs.py().import("os")?;
    for (k, v) in kwargs.iter() {
        let name: String = k.extract()?;
        if v.is_none() {
            continue;
        }
        let value = if v.is_instance_of::<PyBool>() {
            OptionValue::Flag(v.extract()?)
        } else if v.is_instance_of::<PyInt>() || v.is_instance_of::<PyFloat>() {
            OptionValue::Text(v.str()?.to_string())
        } else if v.is_instance_of::<PyString>() {
            OptionValue::Text(v.extract()?)
        } else if v.hasattr("__fspath__")? {
            OptionValue::Text(os.call_method1("fspath", (&v,))?.extract()?)
        } else {
            return Err(PyTypeError::new_err(format!(
                "option {name:?}: expected a bool, number, string or path, got {}",
                v.get_type().name()?
            )));
        };
        out.push((name, value));
    }
    Ok(out)
}

/// The options as JSON, for `run.json`.
fn options_json(pairs: &[(String, OptionValue)]) -> serde_json::Value {
    let map = pairs
        .iter()
        .map(|(k, v)| {
            let v = match v {
                OptionValue::Flag(b) => serde_json::Value::Bool(*b),
                OptionValue::Text(t) => serde_json::Value::String(t.clone()),
            };
            (k.clone(), v)
        })
        .collect();
    serde_json::Value::Object(map)
}

/// Parses JSON text into Python values.
fn from_json(py: Python<'_>, text: &str) -> PyResult<Py<PyAny>> {
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// Runs `f` on a pool of `threads` workers (default: all cores).
fn pool(threads: Option<usize>) -> PyResult<rayon::ThreadPool> {
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads must be at least 1"));
    }
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        b = b.num_threads(t);
    }
    b.build()
        .map_err(|e| PyOSError::new_err(format!("thread pool: {e}")))
}

/// A set of motion primitives, one per activity.
#[pyclass(name = "PrimitiveSet", module = "primtrack._native", frozen)]
struct PyPrimitiveSet {
    set: PrimitiveSet,
    path: std::sync::Mutex<Option<PathBuf>>,
}

impl PyPrimitiveSet {
    fn path(&self) -> Option<PathBuf> {
        self.path.lock().map(|p| p.clone()).unwrap_or(None)
    }
}

#[pymethods]
impl PyPrimitiveSet {
    /// Loads a set that `primtrack learn` (or `save`) wrote.
    #[staticmethod]
    fn load(py: Python<'_>, dir: PathBuf) -> PyResult<Self> {
        let set = py.detach(|| PrimitiveSet::load(&dir)).map_err(py_err)?;
        Ok(PyPrimitiveSet {
            set,
            path: std::sync::Mutex::new(Some(dir)),
        })
    }

    /// Writes the set to folder `dir` (new or empty; with `force`, an
    /// earlier output of primtrack is replaced).
    #[pyo3(signature = (dir, force = false))]
    fn save(&self, py: Python<'_>, dir: PathBuf, force: bool) -> PyResult<()> {
        py.detach(|| {
            if force {
                self.set.save_replacing(&dir)
            } else {
                self.set.save(&dir)
            }
        })
        .map_err(py_err)?;
        if let Ok(mut p) = self.path.lock() {
            *p = Some(dir);
        }
        Ok(())
    }

    /// The activities, one per primitive, in the set's order.
    #[getter]
    fn activities(&self) -> Vec<String> {
        self.set
            .primitives
            .iter()
            .map(|p| p.activity().to_string())
            .collect()
    }

    /// The folder the set was loaded from or saved to, if any.
    #[getter]
    fn folder(&self) -> Option<PathBuf> {
        self.path()
    }

    /// One dict per primitive, as `primtrack primitives --json` lists
    /// them: activity, dims, variance kept, trajectories, points,
    /// reconstruction RMS (degrees), segmentation, files.
    fn info(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let rows = primitives::describe(&self.set);
        from_json(py, &serde_json::Value::Array(rows).to_string())
    }

    fn __len__(&self) -> usize {
        self.set.primitives.len()
    }

    fn __repr__(&self) -> String {
        format!("PrimitiveSet({:?})", self.activities())
    }
}

/// Learns one primitive per activity from BVH takes (`FILE.bvh`, activity
/// the name up to the first `_`, or `NAME=FILE.bvh`), as `primtrack learn`.
#[pyfunction]
#[pyo3(signature = (files, out = None, force = false, **options))]
fn learn(
    py: Python<'_>,
    files: Vec<PathBuf>,
    out: Option<PathBuf>,
    force: bool,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyPrimitiveSet> {
    let settings: LearnSettings = options::parse(&option_pairs(options)?).map_err(py_err)?;
    settings.config().map_err(py_err)?;
    let args: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    let set = py
        .detach(|| -> primtrack::Result<PrimitiveSet> {
            let inputs = args
                .iter()
                .map(|a| primitives::activity_and_file(a))
                .collect::<primtrack::Result<Vec<_>>>()?;
            if let Some(out) = &out {
                let mut paths: Vec<&std::path::Path> =
                    inputs.iter().map(|(_, f)| f.as_path()).collect();
                paths.extend(settings.files());
                primtrack::fsio::check_not_input(out, &paths)?;
                primtrack::fsio::check_replaceable(out, force)?;
            }
            let set = settings.learn(&inputs, || {})?;
            if let Some(out) = &out {
                if force {
                    set.save_replacing(out)?;
                } else {
                    set.save(out)?;
                }
            }
            Ok(set)
        })
        .map_err(py_err)?;
    Ok(PyPrimitiveSet {
        set,
        path: std::sync::Mutex::new(out),
    })
}

/// A pinhole camera: a preset placed for the figure once the primitives
/// are known, or a camera file as `primtrack synth` writes it.
#[pyclass(name = "Camera", module = "primtrack._native", frozen)]
#[derive(Clone)]
struct PyCamera {
    choice: CameraChoice,
    size: (usize, usize),
}

#[pymethods]
impl PyCamera {
    /// A preset (`front`, `side`, `top`, `diag`) with an image of
    /// `width` x `height`, placed for the primitives' figure standing at
    /// the origin.
    /// `elevation` raises the camera that far above the person's centre
    /// and `pitch` tilts its axis that far below the horizontal (degrees);
    /// `azimuth` places it from that direction fixed in the world (degrees
    /// about the vertical from +z, counter-clockwise seen from above)
    /// instead of in front of the figure.
    #[staticmethod]
    #[pyo3(signature = (name, width, height, elevation = None, pitch = None, azimuth = None))]
    fn preset(
        name: &str,
        width: usize,
        height: usize,
        elevation: Option<f64>,
        pitch: Option<f64>,
        azimuth: Option<f64>,
    ) -> PyResult<Self> {
        let preset = Preset::from_name(name).map_err(py_err)?;
        primtrack::imgproc::check_size(width, height).map_err(py_err)?;
        let view = primtrack::camera::View {
            elevation_deg: elevation,
            pitch_deg: pitch,
            azimuth_deg: azimuth,
        };
        view.validate().map_err(py_err)?;
        Ok(PyCamera {
            choice: CameraChoice::Preset(preset, view),
            size: (width, height),
        })
    }

    /// A camera JSON file (as `primtrack synth` and `track` write).
    #[staticmethod]
    fn from_json(path: PathBuf) -> PyResult<Self> {
        let c = Camera::read(&path).map_err(py_err)?;
        Ok(PyCamera {
            size: (c.width(), c.height()),
            choice: CameraChoice::Camera(c),
        })
    }

    /// Image width in pixels.
    #[getter]
    fn width(&self) -> usize {
        self.size.0
    }

    /// Image height in pixels.
    #[getter]
    fn height(&self) -> usize {
        self.size.1
    }

    fn __repr__(&self) -> String {
        match &self.choice {
            CameraChoice::Preset(p, _) => {
                format!(
                    "Camera.preset({:?}, {}, {})",
                    format!("{p:?}").to_lowercase(),
                    self.size.0,
                    self.size.1
                )
            }
            _ => format!("Camera({}x{})", self.size.0, self.size.1),
        }
    }
}

/// The battery of particle filters, fed one silhouette at a time.
#[pyclass(name = "Tracker", module = "primtrack._native")]
struct PyTracker {
    tracker: Tracker,
    pool: rayon::ThreadPool,
    names: Vec<String>,
    joint_names: Vec<String>,
    /// Each frame's joints so far (empty with nobody), for the offline
    /// joints.
    joints: Vec<Vec<glam::DVec3>>,
}

#[pymethods]
impl PyTracker {
    #[new]
    #[pyo3(signature = (primitives, camera, particles = 100, seed = 0, threads = None, fps = None, **options))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        primitives: &PyPrimitiveSet,
        camera: &PyCamera,
        particles: usize,
        seed: u64,
        threads: Option<usize>,
        fps: Option<f64>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut pairs = option_pairs(options)?;
        pairs.push(("particles".into(), OptionValue::Text(particles.to_string())));
        pairs.push(("seed".into(), OptionValue::Text(seed.to_string())));
        let args: TrackerArgs = options::parse(&pairs).map_err(py_err)?;
        let mut config = args.config().map_err(py_err)?;
        if let Some(f) = fps {
            if !(f.is_finite() && f > 0.0) {
                return Err(PyValueError::new_err(format!(
                    "fps must be above 0, got {f}"
                )));
            }
            config.activity.motion.fps = f;
        } else {
            config.activity.motion.fps = primtrack::extract::DEFAULT_FPS;
        }
        config.activity.validate().map_err(py_err)?;
        let set = primitives.set.clone();
        let skeleton = set
            .skeleton()
            .ok_or_else(|| PyValueError::new_err("the primitive set is empty"))?
            .clone();
        let body = BodyModel::new(&skeleton);
        let cam = camera
            .choice
            .resolve(&set, &body, camera.size)
            .map_err(py_err)?;
        let tracker = Tracker::new(set, body, cam, config).map_err(py_err)?;
        Ok(PyTracker {
            joints: Vec::new(),
            names: tracker.activities().to_vec(),
            joint_names: skeleton.joints.iter().map(|j| j.name.clone()).collect(),
            tracker,
            pool: pool(threads)?,
        })
    }

    /// Tracks one frame: `mask` holds `height` rows of `width` bytes, any
    /// non-zero byte the person. Returns the frame's `frames.jsonl` line.
    fn process(
        &mut self,
        py: Python<'_>,
        mask: &[u8],
        width: usize,
        height: usize,
    ) -> PyResult<String> {
        let c = self.tracker.camera();
        if (width, height) != (c.width(), c.height()) {
            return Err(PyValueError::new_err(format!(
                "mask is {width}x{height} but the camera's image is {}x{}",
                c.width(),
                c.height()
            )));
        }
        if mask.len() != width * height {
            return Err(PyValueError::new_err(format!(
                "mask has {} bytes, not {width}x{height}",
                mask.len()
            )));
        }
        let mask = Mask {
            width,
            height,
            data: mask.iter().map(|&b| (b != 0) as u8).collect(),
        };
        let (tracker, pool) = (&mut self.tracker, &self.pool);
        let t = py
            .detach(|| pool.install(|| tracker.process(Some(&mask))))
            .map_err(py_err)?;
        self.joints.push(
            t.estimate
                .as_ref()
                .map(|e| e.joints.clone())
                .unwrap_or_default(),
        );
        Ok(jsonl::track_frame_line(&t, &self.names, &self.joint_names))
    }

    /// The offline joints of every frame so far (each averaged with its
    /// neighbours, as `track` gives them):
    /// per frame, `[x, y, z]` per joint, or None with nobody.
    fn offline_joints(&self) -> PyResult<Vec<Option<Vec<[f64; 3]>>>> {
        let smoothed = primtrack::smoothing::smooth_joints(&self.joints, self.tracker.fps())
            .map_err(py_err)?;
        Ok(smoothed
            .iter()
            .map(|f| (!f.is_empty()).then(|| f.iter().map(|p| p.to_array()).collect()))
            .collect())
    }

    /// The offline answer (forward-backward over every frame so far) per
    /// frame: an activity, or None.
    fn offline(&self, py: Python<'_>) -> Vec<Option<String>> {
        let (tracker, pool) = (&self.tracker, &self.pool);
        let posts = py.detach(|| pool.install(|| tracker.offline()));
        posts
            .iter()
            .map(|p| p.decision().and_then(|k| self.names.get(k).cloned()))
            .collect()
    }

    /// The activities, in the order probabilities list them.
    #[getter]
    fn activities(&self) -> Vec<String> {
        self.names.clone()
    }

    /// The skeleton's joints, in the order of a frame's joints.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.joint_names.clone()
    }

    /// The camera used, as JSON (the schema `synth` writes).
    fn camera_json(&self) -> String {
        self.tracker.camera().to_json()
    }
}

/// Collects each frame's line, its offline joints added.
struct Lines {
    names: Vec<String>,
    joint_names: Vec<String>,
    lines: Vec<String>,
    /// Holds back the last few lines until their offline joints are known.
    offline: Option<OfflineJointLines>,
}

impl Observer for Lines {
    fn frame(&mut self, tracker: &Tracker, t: &TrackFrame) -> primtrack::Result<()> {
        if self.names.is_empty() {
            self.names = tracker.activities().to_vec();
            self.joint_names = tracker
                .skeleton()
                .joints
                .iter()
                .map(|j| j.name.clone())
                .collect();
        }
        let offline = match &mut self.offline {
            Some(o) => o,
            None => self
                .offline
                .insert(OfflineJointLines::new(tracker.fps(), &self.joint_names)?),
        };
        let line = jsonl::track_frame_line(t, &self.names, &self.joint_names);
        let joints = t.estimate.as_ref().map(|e| e.joints.as_slice());
        self.lines.extend(offline.push(line, joints));
        Ok(())
    }
}

/// The primitive set's folder and, if it is in hand, the set.
fn primitives_arg(p: &Bound<'_, PyAny>) -> PyResult<(PathBuf, Option<PrimitiveSet>)> {
    if let Ok(set) = p.cast::<PyPrimitiveSet>() {
        let s = set.get();
        let path = s.path().unwrap_or_else(|| PathBuf::from("<in memory>"));
        return Ok((path, Some(s.set.clone())));
    }
    let path: PathBuf = p.extract().map_err(|_| {
        PyTypeError::new_err("primitives: expected a PrimitiveSet or a folder path")
    })?;
    Ok((path, None))
}

/// The camera: a `Camera`, a preset name or a camera file's path.
fn camera_arg(c: &Bound<'_, PyAny>) -> PyResult<CameraChoice> {
    if let Ok(cam) = c.cast::<PyCamera>() {
        return Ok(cam.get().choice.clone());
    }
    let s: PathBuf = c.extract().map_err(|_| {
        PyTypeError::new_err("camera: expected a Camera, a preset name or a camera file")
    })?;
    CameraChoice::parse(&s.display().to_string()).map_err(py_err)
}

/// Tracks a silhouette folder or a video as `primtrack track` does; with
/// `out`, writes the same files. Returns every frame's `frames.jsonl`
/// line, the offline answer included.
#[pyfunction]
#[pyo3(signature = (primitives, silhouettes = None, video = None, camera = None, out = None, force = false, threads = None, fps = None, body = None, truth = None, overlay = false, **options))]
#[allow(clippy::too_many_arguments)]
fn track(
    py: Python<'_>,
    primitives: &Bound<'_, PyAny>,
    silhouettes: Option<PathBuf>,
    video: Option<PathBuf>,
    camera: Option<&Bound<'_, PyAny>>,
    out: Option<PathBuf>,
    force: bool,
    threads: Option<usize>,
    fps: Option<f64>,
    body: Option<PathBuf>,
    truth: Option<PathBuf>,
    overlay: bool,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<String>> {
    let pairs = option_pairs(options)?;
    let settings: TrackSettings = options::parse(&pairs).map_err(py_err)?;
    let (primitives, set) = primitives_arg(primitives)?;
    let input = match (silhouettes, video) {
        (Some(dir), None) => {
            if settings.extract.background.is_some() {
                return Err(PyValueError::new_err(
                    "background goes with video, not silhouettes",
                ));
            }
            TrackInput::Silhouettes(dir)
        }
        (None, Some(path)) => TrackInput::Video {
            path,
            extract: settings.extract.options().map_err(py_err)?,
        },
        _ => {
            return Err(PyValueError::new_err(
                "give silhouettes=DIR or video=PATH (one of them)",
            ));
        }
    };
    if let Some(f) = fps
        && !(f.is_finite() && f > 0.0 && f <= 1000.0)
    {
        return Err(PyValueError::new_err(format!(
            "fps must be in (0, 1000], got {f}"
        )));
    }
    let job = TrackJob {
        primitives,
        set,
        input,
        camera: match camera {
            Some(c) => camera_arg(c)?,
            None => CameraChoice::Preset(Preset::Front, Default::default()),
        },
        estimate: settings.camera_search.search(),
        config: settings.tracker.config().map_err(py_err)?,
        body,
        fps,
        truth,
        overlay,
    };
    let pool = pool(threads)?;
    let command = vec!["python".to_string(), "primtrack.track".to_string()];
    let opts = options_json(&pairs);
    let (summary, lines) = py
        .detach(|| {
            pool.install(|| {
                let mut lines = Lines {
                    names: Vec::new(),
                    joint_names: Vec::new(),
                    lines: Vec::new(),
                    offline: None,
                };
                let provenance = Provenance {
                    command: &command,
                    options: &opts,
                };
                let s = job.run(out.as_deref().map(|o| (o, force)), provenance, &mut lines)?;
                if let Some(o) = lines.offline.as_mut() {
                    lines.lines.extend(o.finish());
                }
                Ok::<_, primtrack::Error>((s, lines.lines))
            })
        })
        .map_err(py_err)?;
    let none = primtrack::activity::phase::Posterior::default();
    Ok(lines
        .iter()
        .enumerate()
        .map(|(i, l)| {
            jsonl::with_offline(
                l,
                &summary.activities,
                summary.offline.get(i).unwrap_or(&none),
            )
        })
        .collect())
}

/// Silhouettes extracted from a video, frame by frame.
#[pyclass(name = "Silhouettes", module = "primtrack._native", unsendable)]
struct PySilhouettes {
    source: MaskSource,
    index: usize,
    mask: Mask,
}

#[pymethods]
impl PySilhouettes {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    /// The next mask as (bytes, width, height), one byte per pixel, 1 the
    /// person.
    fn __next__(&mut self) -> PyResult<Option<(Vec<u8>, usize, usize)>> {
        match self
            .source
            .next(self.index, &mut self.mask)
            .map_err(py_err)?
        {
            None => Ok(None),
            Some(_) => {
                self.index += 1;
                Ok(Some((
                    self.mask.data.clone(),
                    self.mask.width,
                    self.mask.height,
                )))
            }
        }
    }
}

/// Extracts silhouettes from a video as `primtrack silhouette` does.
#[pyfunction]
#[pyo3(signature = (video, background = None, **options))]
fn silhouettes(
    video: PathBuf,
    background: Option<PathBuf>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PySilhouettes> {
    let args: primtrack::options::ExtractArgs =
        options::parse(&option_pairs(options)?).map_err(py_err)?;
    let mut opts = args.options().map_err(py_err)?;
    if background.is_some() {
        opts.background = background;
    }
    Ok(PySilhouettes {
        source: MaskSource::extract(&video, &opts).map_err(py_err)?,
        index: 0,
        mask: Mask::new(1, 1),
    })
}

/// Reads a mask image (white person on black) as (bytes, width, height).
#[pyfunction]
fn read_mask(path: PathBuf) -> PyResult<(Vec<u8>, usize, usize)> {
    let m = Mask::read(&path).map_err(py_err)?;
    Ok((m.data, m.width, m.height))
}

type ItemTuple = (PathBuf, Option<PathBuf>, Option<String>);

fn items(list: Vec<ItemTuple>) -> Vec<BatchItem> {
    list.into_iter()
        .map(|(video, background, camera)| BatchItem {
            video,
            background,
            camera,
        })
        .collect()
}

/// Prepares a batch folder as `primtrack batch` does; returns each
/// video's folder name and whether it is done.
#[pyfunction]
fn batch_plan(out: PathBuf, videos: Vec<ItemTuple>) -> PyResult<Vec<(String, bool)>> {
    let plan = batch::plan(&out, items(videos)).map_err(py_err)?;
    Ok(plan
        .entries
        .iter()
        .map(|e| (e.name.clone(), e.done))
        .collect())
}

/// Tracks one video of a batch into `out/name`, as `primtrack batch`
/// does; returns the error message of a video that failed.
#[pyfunction]
#[pyo3(signature = (out, video, name, primitives, camera, threads = None, fps = None, body = None, **options))]
#[allow(clippy::too_many_arguments)]
fn batch_track_one(
    py: Python<'_>,
    out: PathBuf,
    video: ItemTuple,
    name: String,
    primitives: PathBuf,
    camera: String,
    threads: Option<usize>,
    fps: Option<f64>,
    body: Option<PathBuf>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<Option<String>> {
    let pairs = option_pairs(options)?;
    let s: TrackSettings = options::parse(&pairs).map_err(py_err)?;
    let settings = BatchSettings {
        primitives,
        camera,
        view: Default::default(),
        estimate: s.camera_search.search(),
        config: s.tracker.config().map_err(py_err)?,
        extract: s.extract.options().map_err(py_err)?,
        body,
        fps,
    };
    let entry = PlanEntry {
        item: items(vec![video]).remove(0),
        name,
        done: false,
    };
    let plan = Plan {
        out,
        entries: vec![entry.clone()],
    };
    let pool = pool(threads)?;
    let command = vec![
        "python".to_string(),
        "primtrack.ray.track_videos".to_string(),
    ];
    let opts = options_json(&pairs);
    let result = py.detach(|| {
        pool.install(|| {
            let provenance = Provenance {
                command: &command,
                options: &opts,
            };
            batch::track_one(&plan, &entry, &settings, provenance, &mut ())
        })
    });
    Ok(result
        .err()
        .map(|e| primtrack::fsio::user_message(&e.to_string())))
}

/// Writes the batch folder's `summary.json` from its folders and this
/// run's failures (folder name to message); returns it.
#[pyfunction]
fn batch_write_summary(
    py: Python<'_>,
    out: PathBuf,
    videos: Vec<ItemTuple>,
    failures: HashMap<String, String>,
) -> PyResult<Py<PyAny>> {
    let plan = batch::plan(&out, items(videos)).map_err(py_err)?;
    let summary = batch::write_summary(&plan, &failures).map_err(py_err)?;
    let text = serde_json::to_string(&summary)
        .map_err(|e| PyValueError::new_err(format!("summary: {e}")))?;
    from_json(py, &text)
}

/// The module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPrimitiveSet>()?;
    m.add_class::<PyCamera>()?;
    m.add_class::<PyTracker>()?;
    m.add_class::<PySilhouettes>()?;
    m.add_function(wrap_pyfunction!(learn, m)?)?;
    m.add_function(wrap_pyfunction!(track, m)?)?;
    m.add_function(wrap_pyfunction!(silhouettes, m)?)?;
    m.add_function(wrap_pyfunction!(read_mask, m)?)?;
    m.add_function(wrap_pyfunction!(batch_plan, m)?)?;
    m.add_function(wrap_pyfunction!(batch_track_one, m)?)?;
    m.add_function(wrap_pyfunction!(batch_write_summary, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("CAMERA_PRESETS", Preset::NAMES.to_vec())?;
    Ok(())
}
