//! The on-disk format of a [`PrimitiveSet`]: a folder holding one JSON file
//! of metadata and plain `.npy` arrays (readable with `numpy.load`).
//!
//! ```text
//! DIR/primitives.json             format name, version, skeleton, per-primitive metadata
//! DIR/{activity}.mean.npy         float64 (D)
//! DIR/{activity}.basis.npy        float64 (D, k)   V restricted to the kept dims
//! DIR/{activity}.singular_values.npy  float64 (r)  all singular values, descending
//! DIR/{activity}.points.npy       float64 (n, k)   latent coordinates
//! DIR/{activity}.trajectory.npy   uint32 (n)
//! DIR/{activity}.index.npy        uint32 (n)
//! DIR/{activity}.directions.npy   float64 (n, k)
//! ```
//!
//! Saving writes a complete folder under a temporary name beside `DIR` and
//! renames it into place, so `DIR` is always either the old set or the new
//! one. Loading checks the format name and version, every array's type and
//! shape, finite values and the trajectory layout, naming the file at fault.

use super::trajectory::Segmentation;
use super::{Primitive, PrimitiveParts, PrimitiveSet, Provenance, check_activity_name};
use crate::bvh::{Channel, Joint, MAX_ABS_VALUE, MAX_JOINT_DEPTH, Skeleton};
use crate::error::{Error, Result};
use crate::math::Axis;
use glam::DVec3;
use ndarray::{Array1, Array2};
use ndarray_npy::{ReadNpyExt, WriteNpyExt};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Name of the metadata file inside a primitive-set folder.
pub const SET_FILE: &str = "primitives.json";
/// Value of the metadata's `format` field.
pub const FORMAT_NAME: &str = "primtrack-primitives";
/// Version written; loading accepts only this version.
pub const FORMAT_VERSION: u32 = 1;

const ARRAYS: [&str; 7] = [
    "mean",
    "basis",
    "singular_values",
    "points",
    "trajectory",
    "index",
    "directions",
];

#[derive(Serialize, Deserialize)]
struct SetMeta {
    format: String,
    version: u32,
    skeleton: Vec<JointMeta>,
    primitives: Vec<PrimMeta>,
}

#[derive(Serialize, Deserialize)]
struct JointMeta {
    name: String,
    parent: Option<usize>,
    offset: [f64; 3],
    channels: Vec<String>,
    end_site: Option<[f64; 3]>,
}

#[derive(Serialize, Deserialize)]
struct PrimMeta {
    activity: String,
    angle_dim: usize,
    dims: usize,
    points: usize,
    trajectories: usize,
    variance_kept: f64,
    provenance: ProvMeta,
    arrays: std::collections::BTreeMap<String, String>,
    /// Joints whose vector angles are measured from a mean rotation.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    joint_frames: Vec<JointFrameMeta>,
}

/// A joint frame: the joint's name and its mean rotation, row by row.
#[derive(Serialize, Deserialize)]
struct JointFrameMeta {
    joint: String,
    rotation: [[f64; 3]; 3],
}

#[derive(Serialize, Deserialize)]
struct ProvMeta {
    files: Vec<String>,
    segmentation: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    augment: String,
    variance_target: f64,
    dims_requested: Option<usize>,
    #[serde(default = "default_min_dims")]
    min_dims: usize,
    points_per_trajectory: usize,
    up: String,
    heading_joint: String,
    start_heading: f64,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    trajectory_seconds: Vec<f64>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    trajectory_takes: Vec<u32>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    trajectory_turns: Vec<f64>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    trajectory_travel: Vec<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    trajectory_headings: Vec<f64>,
}

/// Sets written before `min_dims` was recorded used the plain variance rule.
fn default_min_dims() -> usize {
    1
}

fn skeleton_meta(s: &Skeleton) -> Vec<JointMeta> {
    s.joints
        .iter()
        .map(|j| JointMeta {
            name: j.name.clone(),
            parent: j.parent,
            offset: j.offset.to_array(),
            channels: j.channels.iter().map(|c| c.name().to_string()).collect(),
            end_site: j.end_site.map(|e| e.to_array()),
        })
        .collect()
}

/// The skeleton of a set's metadata, held to what the BVH parser accepts
/// (names that read back, unique, at most 6 distinct channels a joint, nesting at most
/// [`MAX_JOINT_DEPTH`], offsets within [`MAX_ABS_VALUE`]): a set's skeleton
/// is written out as BVH by `track`, and read back by the parser.
fn skeleton_from_meta(joints: &[JointMeta], path: &Path) -> Result<Skeleton> {
    let mut out = Vec::with_capacity(joints.len());
    let mut first_channel = 0;
    let mut depth: Vec<usize> = Vec::with_capacity(joints.len());
    let mut names = std::collections::HashSet::new();
    for (i, j) in joints.iter().enumerate() {
        if let Some(fault) = crate::bvh::joint_name_fault(j.name.as_bytes()) {
            return Err(Error::format(
                path,
                format!("skeleton joint {i}: name {:?} {fault}", j.name),
            ));
        }
        if !names.insert(j.name.as_str()) {
            return Err(Error::format(
                path,
                format!("skeleton joint {i}: duplicate name {:?}", j.name),
            ));
        }
        let values = j.offset.iter().chain(j.end_site.iter().flatten());
        // `all(<=)` rather than `any(>)`: a NaN fails too.
        if !values.into_iter().all(|v| v.abs() <= MAX_ABS_VALUE) {
            return Err(Error::format(
                path,
                format!(
                    "skeleton joint {}: an offset beyond +-{MAX_ABS_VALUE:e}",
                    j.name
                ),
            ));
        }
        if let Some(p) = j.parent
            && p >= i
        {
            return Err(Error::format(
                path,
                format!(
                    "skeleton joint {} ({i}): parent {p} must come before it",
                    j.name
                ),
            ));
        }
        if (i == 0) != j.parent.is_none() {
            return Err(Error::format(
                path,
                "skeleton: exactly the first joint is the root",
            ));
        }
        let d = j.parent.map_or(1, |p| depth[p] + 1);
        if d > MAX_JOINT_DEPTH {
            return Err(Error::format(
                path,
                format!(
                    "skeleton joint {}: nested deeper than {MAX_JOINT_DEPTH}",
                    j.name
                ),
            ));
        }
        depth.push(d);
        let channels = j
            .channels
            .iter()
            .map(|c| {
                Channel::from_name(c).ok_or_else(|| {
                    Error::format(
                        path,
                        format!("skeleton joint {}: unknown channel {c:?}", j.name),
                    )
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let n = channels.len();
        if n > 6
            || channels
                .iter()
                .enumerate()
                .any(|(k, c)| channels[..k].contains(c))
        {
            return Err(Error::format(
                path,
                format!(
                    "skeleton joint {}: channels must be distinct, at most 6",
                    j.name
                ),
            ));
        }
        out.push(Joint {
            name: j.name.clone(),
            parent: j.parent,
            offset: DVec3::from_array(j.offset),
            channels,
            first_channel,
            end_site: j.end_site.map(DVec3::from_array),
        });
        first_channel += n;
    }
    if out.is_empty() {
        return Err(Error::format(path, "skeleton has no joints"));
    }
    Ok(Skeleton { joints: out })
}

fn npy_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::format(path, format!("npy: {e}"))
}

fn write_1<T: ndarray_npy::WritableElement + Clone>(dir: &Path, name: &str, v: &[T]) -> Result<()> {
    let path = dir.join(name);
    let f = std::fs::File::create(&path).map_err(|e| Error::io(&path, e))?;
    Array1::from(v.to_vec())
        .write_npy(std::io::BufWriter::new(f))
        .map_err(|e| npy_err(&path, e))
}

fn write_f64_2(dir: &Path, name: &str, v: &[f64], cols: usize) -> Result<()> {
    let path = dir.join(name);
    let a = Array2::from_shape_vec((v.len() / cols.max(1), cols), v.to_vec())
        .map_err(|e| npy_err(&path, e))?;
    let f = std::fs::File::create(&path).map_err(|e| Error::io(&path, e))?;
    a.write_npy(std::io::BufWriter::new(f))
        .map_err(|e| npy_err(&path, e))
}

/// Deepest bracket nesting accepted in an `.npy` header: a plain array's
/// header (`{'descr': '<f8', 'fortran_order': False, 'shape': (3, 4), }`)
/// nests 2 deep, and the header's parser recurses once per level.
const MAX_NPY_HEADER_NESTING: usize = 4;

/// Reads an `.npy` file, checking its header against the file's size before
/// anything is allocated: ndarray-npy allocates what the header claims (a
/// header length of up to 4 GB, then the array's shape) before it reads, so a
/// few crafted bytes could ask for terabytes.
fn read_npy_bounded<A: ReadNpyExt>(path: &Path, element_size: usize) -> Result<A> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    // Magic, version (major, minor), header length: u16 in version 1, u32 in 2 and 3.
    const MAGIC: &[u8] = b"\x93NUMPY";
    let bad = |m: String| Error::format(path, format!("npy: {m}"));
    if !bytes.starts_with(MAGIC) || bytes.len() < MAGIC.len() + 4 {
        return Err(bad("not an .npy file (no \\x93NUMPY header)".into()));
    }
    let (header_len, start): (usize, usize) = match bytes[MAGIC.len()] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        v => return Err(bad(format!("format version {v} (1, 2 or 3 expected)"))),
    };
    let data_start = start
        .checked_add(header_len)
        .filter(|&e| e <= bytes.len())
        .ok_or_else(|| {
            bad(format!(
                "header of {header_len} bytes, the file holds {}",
                bytes.len()
            ))
        })?;
    let mut depth = 0usize;
    for &b in &bytes[start..data_start] {
        match b {
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        if depth > MAX_NPY_HEADER_NESTING {
            return Err(bad(format!(
                "header nests brackets deeper than {MAX_NPY_HEADER_NESTING}"
            )));
        }
    }
    let header = ndarray_npy::npy::header::Header::from_reader(&mut &bytes[..])
        .map_err(|e| npy_err(path, e))?;
    let data = bytes.len() - data_start;
    let needed = header
        .shape
        .iter()
        .try_fold(element_size, |n, &d| n.checked_mul(d));
    if needed.is_none_or(|n| n > data) {
        return Err(bad(format!(
            "shape {:?} needs more than the {data} bytes of data the file holds",
            header.shape
        )));
    }
    A::read_npy(&bytes[..]).map_err(|e| npy_err(path, e))
}

fn read_1<T: ndarray_npy::ReadableElement + Clone>(path: &Path, len: usize) -> Result<Vec<T>> {
    let a: Array1<T> = read_npy_bounded(path, std::mem::size_of::<T>())?;
    if a.len() != len {
        return Err(Error::format(
            path,
            format!("shape ({},), expected ({len},)", a.len()),
        ));
    }
    Ok(a.to_vec())
}

fn read_f64_2(path: &Path, rows: usize, cols: usize) -> Result<Vec<f64>> {
    let a: Array2<f64> = read_npy_bounded(path, std::mem::size_of::<f64>())?;
    if a.dim() != (rows, cols) {
        return Err(Error::format(
            path,
            format!("shape {:?}, expected ({rows}, {cols})", a.dim()),
        ));
    }
    Ok(a.iter().copied().collect())
}

impl PrimitiveSet {
    /// Writes the set to folder `dir`, atomically (the folder appears
    /// whole or not at all). An existing `dir` must be empty.
    pub fn save(&self, dir: &Path) -> Result<()> {
        self.save_as(dir, false)
    }

    /// As [`PrimitiveSet::save`], but an earlier output of primtrack in
    /// `dir` is replaced (the policy of [`crate::fsio::AtomicDir`]: never a
    /// folder holding anything primtrack did not write).
    pub fn save_replacing(&self, dir: &Path) -> Result<()> {
        self.save_as(dir, true)
    }

    fn save_as(&self, dir: &Path, replace: bool) -> Result<()> {
        let skeleton = self
            .skeleton()
            .ok_or_else(|| Error::invalid("cannot save an empty primitive set"))?;
        let out = crate::fsio::AtomicDir::create(dir, "learn", replace)?;
        self.write_into(out.path(), skeleton)?;
        out.commit()
    }

    fn write_into(&self, dir: &Path, skeleton: &Skeleton) -> Result<()> {
        let mut prims = Vec::new();
        for p in &self.primitives {
            let a = p.activity();
            let file = |arr: &str| format!("{a}.{arr}.npy");
            write_1(dir, &file("mean"), p.mean())?;
            write_f64_2(dir, &file("basis"), p.basis(), p.dims())?;
            write_1(dir, &file("singular_values"), p.singular_values())?;
            write_f64_2(dir, &file("points"), p.points(), p.dims())?;
            write_1(dir, &file("trajectory"), p.trajectory())?;
            write_1(dir, &file("index"), p.index())?;
            write_f64_2(dir, &file("directions"), p.directions(), p.dims())?;
            let pr = p.provenance();
            prims.push(PrimMeta {
                activity: a.to_string(),
                angle_dim: p.angle_dim(),
                dims: p.dims(),
                points: p.num_points(),
                trajectories: p.num_trajectories(),
                variance_kept: p.variance_kept(),
                provenance: ProvMeta {
                    files: pr.files.clone(),
                    segmentation: pr.segmentation.to_string(),
                    augment: super::Augment::list_to_string(&pr.augment),
                    variance_target: pr.variance_target,
                    dims_requested: pr.dims_requested,
                    min_dims: pr.min_dims,
                    points_per_trajectory: pr.points_per_trajectory,
                    up: pr.up.name().to_string(),
                    heading_joint: pr.heading_joint.clone(),
                    start_heading: pr.start_heading,
                    trajectory_seconds: pr.trajectory_seconds.clone(),
                    trajectory_takes: pr.trajectory_takes.clone(),
                    trajectory_turns: pr.trajectory_turns.clone(),
                    trajectory_travel: pr.trajectory_travel.clone(),
                    trajectory_headings: pr.trajectory_headings.clone(),
                },
                arrays: ARRAYS.iter().map(|s| (s.to_string(), file(s))).collect(),
                joint_frames: p
                    .parts()
                    .joint_frames
                    .iter()
                    .map(|f| JointFrameMeta {
                        joint: skeleton.joints[f.joint].name.clone(),
                        rotation: [0, 1, 2].map(|r| f.rotation.row(r).to_array()),
                    })
                    .collect(),
            });
        }
        let meta = SetMeta {
            format: FORMAT_NAME.to_string(),
            version: FORMAT_VERSION,
            skeleton: skeleton_meta(skeleton),
            primitives: prims,
        };
        let json = serde_json::to_string_pretty(&meta)
            .map_err(|e| Error::invalid(format!("metadata: {e}")))?;
        let path = dir.join(SET_FILE);
        std::fs::write(&path, json + "\n").map_err(|e| Error::io(&path, e))
    }

    /// Reads a set written by [`PrimitiveSet::save`], checking everything.
    pub fn load(dir: &Path) -> Result<PrimitiveSet> {
        let path = dir.join(SET_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        let head: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| Error::format(&path, format!("not valid JSON: {e}")))?;
        if head.get("format").and_then(|v| v.as_str()) != Some(FORMAT_NAME) {
            return Err(Error::format(&path, format!("not a {FORMAT_NAME} file")));
        }
        match head.get("version").and_then(|v| v.as_u64()) {
            Some(v) if v == FORMAT_VERSION as u64 => {}
            v => {
                let found = match (v, head.get("version")) {
                    (Some(v), _) => v.to_string(),
                    (None, Some(raw)) => raw.to_string(),
                    (None, None) => "missing".to_string(),
                };
                return Err(Error::format(
                    &path,
                    format!("format version {found}, this build reads version {FORMAT_VERSION}"),
                ));
            }
        }
        let meta: SetMeta = serde_json::from_value(head)
            .map_err(|e| Error::format(&path, format!("metadata: {e}")))?;
        let skeleton = skeleton_from_meta(&meta.skeleton, &path)?;
        let mut prims = Vec::with_capacity(meta.primitives.len());
        for m in meta.primitives {
            check_activity_name(&m.activity).map_err(|e| Error::format(&path, e.to_string()))?;
            let arr = |name: &str| -> Result<PathBuf> {
                let f = m.arrays.get(name).ok_or_else(|| {
                    Error::format(&path, format!("primitive {}: no array {name}", m.activity))
                })?;
                if f.contains('/') || f.contains('\\') || f.starts_with('.') {
                    return Err(Error::format(&path, format!("array file name {f:?}")));
                }
                Ok(dir.join(f))
            };
            let (d, k, n) = (m.angle_dim, m.dims, m.points);
            let r = d.min(n);
            let pv = &m.provenance;
            let provenance = Provenance {
                files: pv.files.clone(),
                segmentation: pv
                    .segmentation
                    .parse::<Segmentation>()
                    .map_err(|e| Error::format(&path, e.to_string()))?,
                augment: super::Augment::parse_list(&pv.augment)
                    .map_err(|e| Error::format(&path, e.to_string()))?,
                variance_target: pv.variance_target,
                dims_requested: pv.dims_requested,
                min_dims: pv.min_dims,
                points_per_trajectory: pv.points_per_trajectory,
                up: Axis::from_name(&pv.up)
                    .ok_or_else(|| Error::format(&path, format!("up axis {:?}", pv.up)))?,
                heading_joint: pv.heading_joint.clone(),
                start_heading: pv.start_heading,
                trajectory_seconds: pv.trajectory_seconds.clone(),
                trajectory_takes: pv.trajectory_takes.clone(),
                trajectory_turns: pv.trajectory_turns.clone(),
                trajectory_travel: pv.trajectory_travel.clone(),
                trajectory_headings: pv.trajectory_headings.clone(),
            };
            let joint_frames = m
                .joint_frames
                .iter()
                .map(|f| {
                    let joint = skeleton.joint_index(&f.joint);
                    let rotation = glam::DMat3::from_cols_array_2d(&f.rotation).transpose();
                    joint
                        .and_then(|j| super::joint_frames::frame_of(&skeleton, j, rotation))
                        .ok_or_else(|| {
                            Error::format(
                                &path,
                                format!(
                                    "primitive {}: joint frame of {:?}, not a joint with three rotation channels",
                                    m.activity, f.joint
                                ),
                            )
                        })
                })
                .collect::<Result<Vec<_>>>()?;
            let parts = PrimitiveParts {
                activity: m.activity.clone(),
                skeleton: skeleton.clone(),
                mean: read_1(&arr("mean")?, d)?,
                basis: read_f64_2(&arr("basis")?, d, k)?,
                singular_values: read_1(&arr("singular_values")?, r)?,
                dims: k,
                points: read_f64_2(&arr("points")?, n, k)?,
                trajectory: read_1(&arr("trajectory")?, n)?,
                index: read_1(&arr("index")?, n)?,
                directions: read_f64_2(&arr("directions")?, n, k)?,
                provenance,
                joint_frames,
            };
            let p =
                Primitive::from_parts(parts).map_err(|e| Error::format(&path, e.to_string()))?;
            let prov = p.provenance();
            let per_trajectory = |name: &str, what: &str, len: usize, valid: bool| {
                if len != 0 && (len != m.trajectories || !valid) {
                    return Err(Error::format(
                        &path,
                        format!(
                            "primitive {}: {name} must hold one {what} per trajectory ({})",
                            m.activity, m.trajectories
                        ),
                    ));
                }
                Ok(())
            };
            per_trajectory(
                "trajectory_seconds",
                "positive duration",
                prov.trajectory_seconds.len(),
                prov.trajectory_seconds
                    .iter()
                    .all(|s| s.is_finite() && *s > 0.0),
            )?;
            per_trajectory(
                "trajectory_turns",
                "finite angle",
                prov.trajectory_turns.len(),
                prov.trajectory_turns.iter().all(|t| t.is_finite()),
            )?;
            per_trajectory(
                "trajectory_travel",
                "finite pair",
                prov.trajectory_travel.len(),
                prov.trajectory_travel
                    .iter()
                    .flatten()
                    .all(|t| t.is_finite()),
            )?;
            per_trajectory(
                "trajectory_headings",
                "finite angle",
                prov.trajectory_headings.len(),
                prov.trajectory_headings.iter().all(|t| t.is_finite()),
            )?;
            let takes = &p.provenance().trajectory_takes;
            if !takes.is_empty()
                && (takes.len() != m.trajectories
                    || takes.windows(2).any(|w| w[1] < w[0])
                    || takes
                        .iter()
                        .any(|&t| t as usize >= p.provenance().files.len()))
            {
                return Err(Error::format(
                    &path,
                    format!(
                        "primitive {}: trajectory_takes must name one of its {} files for each of its {} trajectories, in order",
                        m.activity,
                        p.provenance().files.len(),
                        m.trajectories
                    ),
                ));
            }
            if p.num_trajectories() != m.trajectories {
                return Err(Error::format(
                    &path,
                    format!(
                        "primitive {}: {} trajectories in the arrays, {} in the metadata",
                        m.activity,
                        p.num_trajectories(),
                        m.trajectories
                    ),
                ));
            }
            prims.push(p);
        }
        PrimitiveSet::new(prims).map_err(|e| Error::format(&path, e.to_string()))
    }
}
