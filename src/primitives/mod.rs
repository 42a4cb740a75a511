//! Motion primitives: what the tracker knows about one activity.
//!
//! A [`Primitive`] is a set of joint-angle trajectories of one activity
//! (performances, each resampled to the same number of points) reduced by an
//! economy SVD to a small latent space. Decoding a latent point to joint
//! angles is `angles = mean + V z` and encoding is `z = V^T (angles - mean)`,
//! where `V` (`D x k`) holds the first `k` right singular vectors: both are
//! one small matrix-vector product.
//!
//! The split:
//! - `trajectory.rs`: from BVH frames to continuous, heading-normalized
//!   joint-angle vectors; cutting takes into trajectories; resampling.
//! - `learn.rs`: stacking trajectories, the SVD and the choice of dimension.
//! - `index.rs`: the k-d tree behind [`Primitive::nearest`].
//! - `format.rs`: saving and loading a [`PrimitiveSet`] (JSON + `.npy`).
//! - `project.rs`: projecting held-out motion onto primitives, and the
//!   reconstruction statistics of a primitive on its own data.
//! - `plot.rs` (feature `plot`): the latent-space picture.

mod format;
mod index;
pub mod joint_frames;
mod learn;
#[cfg(feature = "plot")]
mod plot;
mod project;
mod takes;
mod trajectory;

pub use format::{FORMAT_NAME, FORMAT_VERSION, SET_FILE};
pub use index::{MAX_TREE_DIMS, nearest_brute_force};
pub use learn::{
    Augment, DEFAULT_MIN_DIMS, DEFAULT_VARIANCE, LearnConfig, MAX_DIMS, MAX_POINTS_PER_TRAJECTORY,
    Take, learn_primitive, learn_set, learn_set_on, set_skeleton,
};
#[cfg(feature = "plot")]
pub use plot::plot_latent;
pub use project::{FrameProjection, Projection, ProjectionSummary, own_reconstruction, project};
pub use takes::{activity_and_file, describe, onto_rig, read_takes};
pub use trajectory::{
    AUTO_MIN_CORRELATION, AUTO_MIN_PERIOD_S, AngleExtractor, Segmentation, cut, period, resample,
};

use crate::angles::AngleLayout;
use crate::bvh::Skeleton;
use crate::error::{Error, Result};
use crate::math::Axis;
use index::LatentIndex;

/// How a primitive was made.
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    /// The BVH files it was learned from, as given.
    pub files: Vec<String>,
    /// How takes were cut into trajectories.
    pub segmentation: Segmentation,
    /// The variants of every take learned beside it; empty for none. The
    /// takes' trajectories come first, then every take's again for each
    /// variant in this order, `files` repeating the takes once per variant.
    pub augment: Vec<Augment>,
    /// Share of variance the dimension was chosen to keep (when not fixed).
    pub variance_target: f64,
    /// Dimension requested explicitly, if any (overrides the variance target).
    pub dims_requested: Option<usize>,
    /// Fewest dimensions the variance rule could choose.
    pub min_dims: usize,
    /// Points per trajectory after resampling.
    pub points_per_trajectory: usize,
    /// Vertical world axis used for heading normalization.
    pub up: Axis,
    /// Name of the heading joint (see the `trajectory` docs).
    pub heading_joint: String,
    /// Heading (radians, about `up`) at which every trajectory starts.
    pub start_heading: f64,
    /// How long each trajectory took in its take, in seconds (first to last
    /// frame), in trajectory order: how fast the motion goes along it. Empty
    /// for sets written before it was recorded.
    pub trajectory_seconds: Vec<f64>,
    /// The take (index into `files`) each trajectory was cut from, in
    /// trajectory order; a take's trajectories are consecutive and in time
    /// order (lead-in, cycles, lead-out). Empty for sets written before it
    /// was recorded.
    pub trajectory_takes: Vec<u32>,
    /// How far the figure turned about `up` over each trajectory in its
    /// take (radians, counter-clockwise seen from above positive; the
    /// heading joint's heading, unwrapped from frame to frame), in
    /// trajectory order: a walk that turns left against one straight on.
    /// Empty for sets written before it was recorded.
    pub trajectory_turns: Vec<f64>,
    /// How far the figure travelled over each trajectory in its own frame
    /// (file units; [`crate::math::in_heading_frame`] of each frame's step
    /// of the heading joint, summed), in trajectory order: a walk forward,
    /// backward or sideways, a run and a standing motion each have their
    /// own. Empty for sets written before it was recorded.
    pub trajectory_travel: Vec<[f64; 2]>,
    /// Which way the figure faced over each trajectory: the heading
    /// joint's heading about `up` in the take's own axes (radians, the
    /// circular mean over its frames), in trajectory order. A walk to the
    /// performer's left and one towards the front pass through the same
    /// poses; where the performers faced tells them apart, against where
    /// the standing ones faced. Empty for sets written before it was
    /// recorded.
    pub trajectory_headings: Vec<f64>,
}

/// One activity's motion primitive: its [`PrimitiveParts`], checked, with
/// the search index over its points. Points are stored trajectory by
/// trajectory, each trajectory's points in order.
///
/// Build with [`Primitive::from_parts`], which checks shapes; the fields
/// are private so that the index and the derived lengths always match the
/// points.
pub struct Primitive {
    parts: PrimitiveParts,
    layout: AngleLayout,
    traj_len: Vec<u32>,
    rest: Vec<f64>,
    tree: LatentIndex,
}

impl std::fmt::Debug for Primitive {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Primitive")
            .field("activity", &self.parts.activity)
            .field("dims", &self.parts.dims)
            .field("points", &self.num_points())
            .field("trajectories", &self.num_trajectories())
            .field("index", &self.tree)
            .finish()
    }
}

impl Clone for Primitive {
    fn clone(&self) -> Self {
        Primitive {
            parts: self.parts.clone(),
            layout: self.layout.clone(),
            traj_len: self.traj_len.clone(),
            rest: self.rest.clone(),
            tree: LatentIndex::build(&self.parts.points, self.parts.dims),
        }
    }
}

/// The arrays of a primitive, as learned or loaded.
#[derive(Debug, Clone)]
pub struct PrimitiveParts {
    /// Activity name.
    pub activity: String,
    /// The skeleton the angles refer to.
    pub skeleton: Skeleton,
    /// Mean joint-angle vector (`D`, radians).
    pub mean: Vec<f64>,
    /// `V` restricted to the kept dimensions: `D x k`, row-major.
    pub basis: Vec<f64>,
    /// All singular values of the centred data, descending (`min(n, D)`).
    pub singular_values: Vec<f64>,
    /// Latent dimension `k`.
    pub dims: usize,
    /// Latent coordinates of every point: `n x k`, row-major.
    pub points: Vec<f64>,
    /// Trajectory of each point (`n`), from 0, non-decreasing.
    pub trajectory: Vec<u32>,
    /// Index of each point within its trajectory (`n`), from 0.
    pub index: Vec<u32>,
    /// Unit vector from each point to the next on its trajectory (`n x k`).
    /// A trajectory's last point repeats the direction of the step into it;
    /// where two consecutive points coincide the previous direction is kept
    /// (zero if there is none).
    pub directions: Vec<f64>,
    /// How it was made.
    pub provenance: Provenance,
    /// The joints whose vector angles are measured from their mean
    /// rotation ([`joint_frames`]); empty for sets written before they
    /// were, whose vectors hold the file's angles throughout.
    pub joint_frames: Vec<joint_frames::JointFrame>,
}

impl Primitive {
    /// Checks the parts (shapes, finite values, trajectory layout) and builds
    /// the primitive with its search index.
    pub fn from_parts(p: PrimitiveParts) -> Result<Primitive> {
        let bad = |m: String| Error::invalid(format!("primitive {}: {m}", p.activity));
        let layout = AngleLayout::new(&p.skeleton);
        let d = layout.dim();
        let k = p.dims;
        let n = p.trajectory.len();
        if d == 0 {
            return Err(bad("skeleton has no rotation channels".into()));
        }
        if k == 0 || k > d {
            return Err(bad(format!("latent dimension {k} not in 1..={d}")));
        }
        let check = |name: &str, got: usize, want: usize| {
            if got == want {
                Ok(())
            } else {
                Err(bad(format!("{name} has {got} values, expected {want}")))
            }
        };
        check("mean", p.mean.len(), d)?;
        check("basis", p.basis.len(), d * k)?;
        check("points", p.points.len(), n * k)?;
        check("index", p.index.len(), n)?;
        check("directions", p.directions.len(), n * k)?;
        if p.singular_values.len() < k || p.singular_values.len() > d {
            return Err(bad(format!(
                "{} singular values for {k} dims of {d}",
                p.singular_values.len()
            )));
        }
        if n == 0 {
            return Err(bad("no points".into()));
        }
        for (name, v) in [
            ("mean", &p.mean),
            ("basis", &p.basis),
            ("singular_values", &p.singular_values),
            ("points", &p.points),
            ("directions", &p.directions),
        ] {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(bad(format!("{name}[{i}] is not finite")));
            }
        }
        let mut traj_len: Vec<u32> = Vec::new();
        for i in 0..n {
            let (t, ix) = (p.trajectory[i], p.index[i]);
            let fresh = i == 0 || t != p.trajectory[i - 1];
            let ok = if fresh {
                t as usize == traj_len.len() && ix == 0
            } else {
                ix == p.index[i - 1] + 1
            };
            if !ok {
                return Err(bad(format!(
                    "point {i}: trajectory {t} index {ix} breaks the order (trajectories from 0, indices from 0, consecutive)"
                )));
            }
            if fresh {
                traj_len.push(0);
            }
            if let Some(l) = traj_len.last_mut() {
                *l += 1;
            }
        }
        for f in &p.joint_frames {
            let want = joint_frames::frame_of(&p.skeleton, f.joint, f.rotation);
            let orthonormal = (f.rotation.transpose() * f.rotation - glam::DMat3::IDENTITY)
                .to_cols_array()
                .iter()
                .all(|e| e.abs() < 1e-6);
            if want.as_ref() != Some(f) || !orthonormal {
                return Err(bad(format!(
                    "joint frame of joint {}: not a rotation of a joint with three rotation channels",
                    f.joint
                )));
            }
        }
        Ok(Primitive {
            rest: AngleLayout::rest_frame(&p.skeleton),
            tree: LatentIndex::build(&p.points, k),
            parts: p,
            layout,
            traj_len,
        })
    }

    /// The checked parts.
    pub fn parts(&self) -> &PrimitiveParts {
        &self.parts
    }

    /// The parts back, to change and check again with
    /// [`Primitive::from_parts`].
    pub fn into_parts(self) -> PrimitiveParts {
        self.parts
    }

    /// See [`PrimitiveParts::activity`].
    pub fn activity(&self) -> &str {
        &self.parts.activity
    }

    /// See [`PrimitiveParts::skeleton`].
    pub fn skeleton(&self) -> &Skeleton {
        &self.parts.skeleton
    }

    /// Which frame channels of [`Primitive::skeleton`] the `D` joint angles
    /// are.
    pub fn layout(&self) -> &AngleLayout {
        &self.layout
    }

    /// See [`PrimitiveParts::mean`].
    pub fn mean(&self) -> &[f64] {
        &self.parts.mean
    }

    /// See [`PrimitiveParts::basis`].
    pub fn basis(&self) -> &[f64] {
        &self.parts.basis
    }

    /// See [`PrimitiveParts::singular_values`].
    pub fn singular_values(&self) -> &[f64] {
        &self.parts.singular_values
    }

    /// See [`PrimitiveParts::dims`].
    pub fn dims(&self) -> usize {
        self.parts.dims
    }

    /// See [`PrimitiveParts::points`].
    pub fn points(&self) -> &[f64] {
        &self.parts.points
    }

    /// See [`PrimitiveParts::trajectory`].
    pub fn trajectory(&self) -> &[u32] {
        &self.parts.trajectory
    }

    /// See [`PrimitiveParts::index`].
    pub fn index(&self) -> &[u32] {
        &self.parts.index
    }

    /// See [`PrimitiveParts::directions`].
    pub fn directions(&self) -> &[f64] {
        &self.parts.directions
    }

    /// See [`PrimitiveParts::provenance`].
    pub fn provenance(&self) -> &Provenance {
        &self.parts.provenance
    }

    /// Length `D` of the joint-angle vector.
    pub fn angle_dim(&self) -> usize {
        self.parts.mean.len()
    }

    /// Number of stored points `n`.
    pub fn num_points(&self) -> usize {
        self.parts.trajectory.len()
    }

    /// Number of trajectories.
    pub fn num_trajectories(&self) -> usize {
        self.traj_len.len()
    }

    /// Number of points of trajectory `t`.
    pub fn trajectory_len(&self, t: usize) -> usize {
        self.traj_len[t] as usize
    }

    /// The trajectories of each take the primitive was learned from, in
    /// order (from [`Provenance::trajectory_takes`]; all trajectories as
    /// one take for sets without that record).
    pub fn takes(&self) -> Vec<std::ops::Range<usize>> {
        let takes = &self.parts.provenance.trajectory_takes;
        let n = self.num_trajectories();
        if takes.len() != n {
            return std::iter::once(0..n).collect();
        }
        let mut out: Vec<std::ops::Range<usize>> = Vec::new();
        for t in 0..n {
            match out.last_mut() {
                Some(r) if takes[r.start] == takes[t] => r.end = t + 1,
                _ => out.push(t..t + 1),
            }
        }
        out
    }

    /// Latent coordinates of point `i` (`k` values).
    pub fn point(&self, i: usize) -> &[f64] {
        &self.parts.points[i * self.parts.dims..(i + 1) * self.parts.dims]
    }

    /// Unit direction of motion at point `i` (`k` values).
    pub fn direction(&self, i: usize) -> &[f64] {
        &self.parts.directions[i * self.parts.dims..(i + 1) * self.parts.dims]
    }

    /// Share of the data's variance the kept dimensions explain.
    pub fn variance_kept(&self) -> f64 {
        let total: f64 = self.parts.singular_values.iter().map(|s| s * s).sum();
        let kept: f64 = self.parts.singular_values[..self.parts.dims]
            .iter()
            .map(|s| s * s)
            .sum();
        if total > 0.0 { kept / total } else { 1.0 }
    }

    /// Latent point `z` (`k`) to the file's joint angles (`D`, radians):
    /// the vector `mean + V z`, its joint frames' angles turned back into
    /// the file's ([`joint_frames::to_file`]).
    pub fn decode_into(&self, z: &[f64], angles: &mut [f64]) {
        self.decode_vector_into(z, angles);
        joint_frames::to_file(&self.parts.joint_frames, angles, |c| c);
    }

    /// Latent point `z` (`k`) to the joint-angle vector as learned (`D`):
    /// `mean + V z`, joint frames' angles measured from their mean
    /// rotations.
    pub fn decode_vector_into(&self, z: &[f64], vector: &mut [f64]) {
        let k = self.parts.dims;
        for ((a, m), row) in vector
            .iter_mut()
            .zip(&self.parts.mean)
            .zip(self.parts.basis.chunks_exact(k))
        {
            *a = m + row.iter().zip(z).map(|(v, x)| v * x).sum::<f64>();
        }
    }

    /// The file's joint angles (`D`) as the primitive's vector: its joint
    /// frames' angles re-expressed about their mean rotations, each the
    /// solution nearest the mean vector's.
    pub fn to_vector(&self, angles: &[f64]) -> Vec<f64> {
        let mut v = angles.to_vec();
        joint_frames::to_frames(&self.parts.joint_frames, &mut v, Some(&self.parts.mean));
        v
    }

    /// The file's joint angles (`D`) to their latent point (`k`):
    /// `V^T (vector - mean)` of [`Primitive::to_vector`], the orthogonal
    /// projection onto the primitive's subspace.
    pub fn encode_into(&self, angles: &[f64], z: &mut [f64]) {
        let k = self.parts.dims;
        z[..k].fill(0.0);
        let v = self.to_vector(angles);
        for ((a, m), row) in v
            .iter()
            .zip(&self.parts.mean)
            .zip(self.parts.basis.chunks_exact(k))
        {
            let c = a - m;
            for (zj, v) in z.iter_mut().zip(row) {
                *zj += v * c;
            }
        }
    }

    /// A full BVH frame (every channel of [`Primitive::skeleton`]) for latent
    /// point `z`: the rest frame (positions = OFFSETs, rotations 0) with the
    /// decoded angles in the rotation channels. Does not allocate.
    pub fn frame_from_latent(&self, z: &[f64], frame: &mut [f64]) {
        frame.copy_from_slice(&self.rest);
        let k = self.parts.dims;
        for ((&c, m), row) in self
            .layout
            .channel_of
            .iter()
            .zip(&self.parts.mean)
            .zip(self.parts.basis.chunks_exact(k))
        {
            frame[c] = m + row.iter().zip(z).map(|(v, x)| v * x).sum::<f64>();
        }
        let channel_of = &self.layout.channel_of;
        joint_frames::to_file(&self.parts.joint_frames, frame, |c| channel_of[c]);
    }

    /// How fast the figure travels over the primitive's trajectories, in
    /// its own figure heights per second (the mean pose's height, along
    /// `up`): about 0.6 for a walk, 1.5 or more for a run, under 0.1 for
    /// an activity done standing. `None` for sets written before travel
    /// and durations were recorded.
    pub fn travel_speed(&self) -> Option<f64> {
        let pv = &self.parts.provenance;
        let n = pv.trajectory_travel.len();
        if n == 0 || pv.trajectory_seconds.len() != n {
            return None;
        }
        let distance: f64 = pv.trajectory_travel.iter().map(|t| t[0].hypot(t[1])).sum();
        let seconds: f64 = pv.trajectory_seconds.iter().sum();
        let height =
            crate::kinematics::figure_height(&self.parts.skeleton, &self.mean_frame(), pv.up);
        (seconds > 0.0 && height > 0.0).then(|| distance / seconds / height)
    }

    /// Names of the joints whose vector angles are measured from their mean
    /// rotation ([`joint_frames`]), in skeleton order.
    pub fn joint_frame_names(&self) -> Vec<&str> {
        self.parts
            .joint_frames
            .iter()
            .map(|f| self.parts.skeleton.joints[f.joint].name.as_str())
            .collect()
    }

    /// The file's joint angles of the primitive's mean pose (latent
    /// origin).
    pub fn mean_angles(&self) -> Vec<f64> {
        let mut a = vec![0.0; self.parts.mean.len()];
        self.decode_into(&vec![0.0; self.parts.dims], &mut a);
        a
    }

    /// The frame of the primitive's mean pose (latent origin), as
    /// [`Primitive::frame_from_latent`] gives it.
    pub fn mean_frame(&self) -> Vec<f64> {
        let mut f = vec![0.0; self.rest.len()];
        self.frame_from_latent(&vec![0.0; self.parts.dims], &mut f);
        f
    }

    /// The stored point nearest `z` (`k` values) and its squared distance.
    /// A k-d tree query (no allocation) for `k <= MAX_TREE_DIMS`, else an
    /// exact scan.
    #[inline]
    pub fn nearest(&self, z: &[f64]) -> (usize, f64) {
        match self.tree.nearest(z) {
            Some(r) => r,
            None => nearest_brute_force(&self.parts.points, self.parts.dims, z),
        }
    }

    /// The point `steps` points further along point `point`'s own trajectory
    /// (backwards when negative), clamped to the trajectory's ends.
    pub fn step_along(&self, point: usize, steps: i64) -> usize {
        let ix = self.parts.index[point] as i64;
        let len = self.traj_len[self.parts.trajectory[point] as usize] as i64;
        let target = (ix + steps).clamp(0, len - 1);
        (point as i64 - ix + target) as usize
    }

    /// Relative position of `point` along its trajectory: index / (len - 1),
    /// 0 at the start, 1 at the end (0 for a one-point trajectory).
    pub fn progress(&self, point: usize) -> f64 {
        let len = self.traj_len[self.parts.trajectory[point] as usize];
        if len <= 1 {
            0.0
        } else {
            self.parts.index[point] as f64 / (len - 1) as f64
        }
    }
}

/// Primitives of several activities, all on one skeleton.
#[derive(Debug, Clone)]
pub struct PrimitiveSet {
    /// The primitives, one per activity, in a fixed order.
    pub primitives: Vec<Primitive>,
}

impl PrimitiveSet {
    /// Checks that the primitives share one skeleton and have distinct,
    /// file-safe activity names.
    pub fn new(primitives: Vec<Primitive>) -> Result<PrimitiveSet> {
        if let Some(first) = primitives.first() {
            for p in &primitives[1..] {
                if p.skeleton() != first.skeleton() {
                    return Err(Error::invalid(format!(
                        "primitive {} is on another skeleton than {}",
                        p.activity(),
                        first.activity()
                    )));
                }
            }
        }
        for (i, p) in primitives.iter().enumerate() {
            check_activity_name(p.activity())?;
            if primitives[..i].iter().any(|q| q.activity() == p.activity()) {
                return Err(Error::invalid(format!(
                    "activity {} appears twice",
                    p.activity()
                )));
            }
        }
        Ok(PrimitiveSet { primitives })
    }

    /// The shared skeleton, if the set is not empty.
    pub fn skeleton(&self) -> Option<&Skeleton> {
        self.primitives.first().map(|p| p.skeleton())
    }

    /// The primitive of `activity`.
    pub fn get(&self, activity: &str) -> Option<&Primitive> {
        self.primitives.iter().find(|p| p.activity() == activity)
    }
}

/// Activity names become file names: letters, digits, `-`, `_` and `.`,
/// not starting with `.`.
pub fn check_activity_name(name: &str) -> Result<()> {
    let ok = !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
    if ok {
        Ok(())
    } else {
        Err(Error::invalid(format!(
            "activity name {name:?}: use letters, digits, '-', '_' or '.', not starting with '.'"
        )))
    }
}

/// Computes the unit directions of motion (see [`Primitive::directions`])
/// for points `n x k` grouped by `trajectory`.
pub fn directions_of(points: &[f64], k: usize, trajectory: &[u32]) -> Vec<f64> {
    let n = trajectory.len();
    let mut out = vec![0.0; n * k];
    for i in 0..n {
        let last = i + 1 == n || trajectory[i + 1] != trajectory[i];
        let first = i == 0 || trajectory[i - 1] != trajectory[i];
        let (a, b) = if last {
            (i.wrapping_sub(1), i)
        } else {
            (i, i + 1)
        };
        let mut norm = 0.0;
        if !(last && first) {
            for j in 0..k {
                let d = points[b * k + j] - points[a * k + j];
                out[i * k + j] = d;
                norm += d * d;
            }
        }
        let norm = norm.sqrt();
        if norm > 1e-12 {
            for v in &mut out[i * k..(i + 1) * k] {
                *v /= norm;
            }
        } else if !first {
            out.copy_within((i - 1) * k..i * k, i * k);
        } else {
            out[i * k..(i + 1) * k].fill(0.0);
        }
    }
    out
}

#[cfg(test)]
mod tests;
