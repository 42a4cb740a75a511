//! Learning a primitive: trajectories from takes, stacked into one matrix,
//! reduced by an economy SVD.
//!
//! Each take is cut into trajectories (see [`super::cut`]) on its continuous
//! joint angles without the root chain (the limbs carry the rhythm; the
//! root's heading does not repeat). Each trajectory is heading-normalized at
//! its first frame (see the `trajectory` docs), its Euler angles start on
//! the solution nearest the first trajectory's start, it is resampled to
//! [`LearnConfig::points_per_trajectory`] points, and all points are stacked
//! into an `n x D` matrix. After removing the mean, `faer`'s thin SVD
//! `X = U S V^T` gives the latent basis: the smallest `k` whose leading
//! singular values keep [`LearnConfig::variance`] of `sum(S^2)`, or
//! [`LearnConfig::dims`] when set. Latent points are `(x - mean) V_k`.

use super::joint_frames;
use super::trajectory::{AngleExtractor, Segmentation, cut, resample};
use super::{Primitive, PrimitiveParts, PrimitiveSet, Provenance, directions_of};
use crate::bvh::{Bvh, Skeleton};
use crate::error::{Error, Result};
use crate::math::Axis;

/// Default of [`LearnConfig::min_dims`].
pub const DEFAULT_MIN_DIMS: usize = 3;

/// Default of [`LearnConfig::variance`], the original design's share.
/// Keeping 95% brings the arm primitives' poses closer on styles they never
/// saw, but fewer frames of activities outside the set are answered
/// unknown, and locomotion and the 20-primitive vocabulary move with the
/// seed more than with the share (measured in the README's Results).
pub const DEFAULT_VARIANCE: f64 = 0.9;

/// Settings for learning primitives. Defaults are what the project's
/// measurements use.
#[derive(Debug, Clone, PartialEq)]
pub struct LearnConfig {
    /// How takes are cut into trajectories. Default: `auto`.
    pub segmentation: Segmentation,
    /// Share of variance to keep, in (0, 1]. Default: [`DEFAULT_VARIANCE`].
    pub variance: f64,
    /// Fixed latent dimension; overrides `variance` when set. Default: none.
    pub dims: Option<usize>,
    /// Fewest dimensions the variance rule may choose. Default: 3: a one- or
    /// two-dimensional space leaves the motion model's noise across the
    /// trajectory no room, and every performance collapses onto one curve.
    pub min_dims: usize,
    /// Points each trajectory is resampled to. Default: 100.
    pub points_per_trajectory: usize,
    /// Vertical world axis. Default: y.
    pub up: Axis,
    /// Variants of every take learned beside it, so that a primitive also
    /// covers smaller and slower performances of its motion than its takes
    /// show. Default: none.
    pub augment: Vec<Augment>,
    /// Measure the angles of the joints that come near gimbal lock from
    /// their mean rotation ([`super::joint_frames`]). Default: off. It
    /// takes the leading latent dimensions back from directions that hardly
    /// move the body (a one-hand wave's shoulder), but the particle filters
    /// follow walks worse in the latent spaces it gives.
    pub joint_frames: bool,
}

/// A variant of a take: each limb angle's excursion from the take's first
/// frame scaled by `amplitude` (the root's chain left as it is), the time
/// it takes by `slowdown`. `0.6:1.6` is a wave low in front of the face,
/// swung slowly, from a take with the hand high above the head.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Augment {
    /// Share of each limb angle's excursion kept, > 0.
    pub amplitude: f64,
    /// Factor on the time each trajectory lasts, > 0.
    pub slowdown: f64,
}

impl Augment {
    /// Parses a comma-separated list of `AMPLITUDE:SLOWDOWN` (empty: none).
    pub fn parse_list(s: &str) -> Result<Vec<Augment>> {
        let bad = |what: &str| {
            Error::invalid(format!(
                "augment {s:?}: {what}; expected AMPLITUDE:SLOWDOWN[,...], e.g. 0.6:1.6"
            ))
        };
        s.split(',')
            .map(str::trim)
            .filter(|v| !v.is_empty())
            .map(|v| {
                let (a, t) = v.split_once(':').ok_or_else(|| bad("no ':'"))?;
                let num = |x: &str| {
                    x.trim()
                        .parse::<f64>()
                        .map_err(|_| bad(&format!("{x:?} is not a number")))
                };
                let augment = Augment {
                    amplitude: num(a)?,
                    slowdown: num(t)?,
                };
                augment.check()?;
                Ok(augment)
            })
            .collect()
    }

    /// Errors unless both factors are finite and > 0.
    fn check(&self) -> Result<()> {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        if ok(self.amplitude) && ok(self.slowdown) {
            return Ok(());
        }
        Err(Error::invalid(format!(
            "augment {}:{}: amplitude and slowdown must be finite and > 0",
            self.amplitude, self.slowdown
        )))
    }

    /// The list's text, as [`Augment::parse_list`] reads it.
    pub fn list_to_string(list: &[Augment]) -> String {
        list.iter()
            .map(|a| format!("{}:{}", a.amplitude, a.slowdown))
            .collect::<Vec<_>>()
            .join(",")
    }
}

impl Default for LearnConfig {
    fn default() -> Self {
        LearnConfig {
            segmentation: Segmentation::Auto,
            variance: DEFAULT_VARIANCE,
            dims: None,
            min_dims: DEFAULT_MIN_DIMS,
            points_per_trajectory: 100,
            up: Axis::Y,
            augment: Vec::new(),
            joint_frames: false,
        }
    }
}

/// Most points a trajectory may be resampled to: far more than a motion
/// needs (a few hundred at most), and small enough that a set cannot
/// outgrow memory through this setting alone.
pub const MAX_POINTS_PER_TRAJECTORY: usize = 10_000;

/// Most latent dimensions: above any rig's channel count.
pub const MAX_DIMS: usize = 1_000;

impl LearnConfig {
    fn check(&self) -> Result<()> {
        for a in &self.augment {
            a.check()?;
        }
        if !(self.variance > 0.0 && self.variance <= 1.0) {
            return Err(Error::invalid(format!(
                "variance {} must be in (0, 1]",
                self.variance
            )));
        }
        if self.dims == Some(0) {
            return Err(Error::invalid("dims must be at least 1"));
        }
        if !(2..=MAX_POINTS_PER_TRAJECTORY).contains(&self.points_per_trajectory) {
            return Err(Error::invalid(format!(
                "points per trajectory must be in 2..={MAX_POINTS_PER_TRAJECTORY}, got {}",
                self.points_per_trajectory
            )));
        }
        if let Some(d) = self.dims.filter(|&d| d > MAX_DIMS) {
            return Err(Error::invalid(format!(
                "dims must be at most {MAX_DIMS}, got {d}"
            )));
        }
        if self.min_dims > MAX_DIMS {
            return Err(Error::invalid(format!(
                "min dims must be at most {MAX_DIMS}, got {}",
                self.min_dims
            )));
        }
        Ok(())
    }
}

/// One BVH take and the activity it shows.
#[derive(Debug, Clone)]
pub struct Take {
    /// Activity name.
    pub activity: String,
    /// Where it came from (a path, shown in errors and provenance).
    pub source: String,
    /// The motion capture.
    pub bvh: Bvh,
}

/// Learns one primitive per activity in `takes`, in order of first
/// appearance. The set's skeleton is the first take's; every other take must
/// have the same joints, parents and channel layout, whatever its OFFSETs
/// (another actor or capture session of the same rig): joint angles carry
/// over from one to the other.
pub fn learn_set(takes: &[Take], config: &LearnConfig) -> Result<PrimitiveSet> {
    let first = takes
        .first()
        .ok_or_else(|| Error::invalid("no takes to learn from"))?;
    learn_set_on(&first.bvh, &first.source, takes, config)
}

/// [`learn_set`] on the skeleton of `reference` (named `name` in errors):
/// every take must have its joints, parents and channel layout.
pub fn learn_set_on(
    reference: &Bvh,
    name: &str,
    takes: &[Take],
    config: &LearnConfig,
) -> Result<PrimitiveSet> {
    if takes.is_empty() {
        return Err(Error::invalid("no takes to learn from"));
    }
    let skeleton = set_skeleton(reference, config.up);
    for t in takes {
        check_same_skeleton(&skeleton, name, &t.bvh.skeleton, &t.source)?;
    }
    let mut activities: Vec<&str> = Vec::new();
    for t in takes {
        if !activities.contains(&t.activity.as_str()) {
            activities.push(&t.activity);
        }
    }
    let groups: Vec<Vec<&Take>> = activities
        .iter()
        .map(|a| takes.iter().filter(|t| t.activity == *a).collect())
        .collect();
    PrimitiveSet::new(crate::parallel::par_map(&groups, |g| {
        learn_on(&skeleton, g, config)
    })?)
}

/// The skeleton a set is learned on: `bvh`'s, except that each joint of the
/// root chain (from the root down while a joint has one child) that has
/// position channels stands where the take's first frame puts it along the
/// vertical `up`, and at 0 across the ground. Position channels override the
/// OFFSET, so exporters leave stale values there (some Bandai takes hold a
/// capture origin 4 m away), and decoded poses, which put every joint at its
/// OFFSET, would stand wherever that is.
pub fn set_skeleton(bvh: &Bvh, up: Axis) -> Skeleton {
    let mut sk = bvh.skeleton.clone();
    let first = bvh.motion.frames().next();
    let mut j = 0;
    while j < sk.joints.len() {
        let joint = &mut sk.joints[j];
        let mut o = joint.offset.to_array();
        let mut moves = false;
        for (k, c) in joint.channels.iter().enumerate() {
            if c.is_rotation() {
                continue;
            }
            moves = true;
            if let Some(v) = first.and_then(|f| f.get(joint.first_channel + k)) {
                o[c.axis()] = *v;
            }
        }
        if moves {
            for (a, x) in o.iter_mut().enumerate() {
                if a != up.index() {
                    *x = 0.0;
                }
            }
            joint.offset = glam::DVec3::from_array(o);
        }
        let mut kids = sk.children(j);
        match (kids.next(), kids.next()) {
            (Some(k), None) => j = k,
            _ => break,
        }
    }
    sk
}

/// Errors unless `b` has the joints, parents and channels of `a` (offsets
/// may differ).
pub(crate) fn check_same_skeleton(
    a: &Skeleton,
    a_name: &str,
    b: &Skeleton,
    b_name: &str,
) -> Result<()> {
    if a.same_topology(b) {
        return Ok(());
    }
    Err(Error::invalid(format!(
        "{b_name}: skeleton differs from {a_name} (joints, parents or channels differ); \
         a primitive set needs one rig"
    )))
}

/// Learns the primitive of one activity from its takes (same activity and
/// rig), on the first take's [`set_skeleton`].
pub fn learn_primitive(takes: &[&Take], config: &LearnConfig) -> Result<Primitive> {
    let first = takes
        .first()
        .ok_or_else(|| Error::invalid("no takes to learn from"))?;
    learn_on(&set_skeleton(&first.bvh, config.up), takes, config)
}

/// Learns the primitive of one activity from its takes on `skeleton`.
fn learn_on(skeleton: &Skeleton, takes: &[&Take], config: &LearnConfig) -> Result<Primitive> {
    config.check()?;
    let first = takes
        .first()
        .ok_or_else(|| Error::invalid("no takes to learn from"))?;
    let activity = first.activity.clone();
    for t in takes {
        check_same_skeleton(skeleton, &first.source, &t.bvh.skeleton, &t.source)?;
        if t.activity != activity {
            return Err(Error::invalid(format!(
                "{}: activity {} among takes of {activity}",
                t.source, t.activity
            )));
        }
    }
    let motions: Vec<&crate::bvh::Motion> = takes.iter().map(|t| &t.bvh.motion).collect();
    let heading_joint = AngleExtractor::choose_heading_joint(skeleton, &motions)?;
    let ex = AngleExtractor::new(skeleton, config.up, heading_joint)?;
    let d = ex.layout().dim();
    let chain = ex.chain_components();
    let limbs: Vec<usize> = (0..d).filter(|c| !chain.contains(c)).collect();

    // Cut every take.
    let mut parts = Vec::new();
    let mut trajectory_takes = Vec::new();
    for (ti, t) in takes.iter().enumerate() {
        let m = &t.bvh.motion;
        let frames = m.num_frames();
        if frames < 2 {
            return Err(Error::invalid(format!(
                "{}: {frames} frame(s); a trajectory needs at least 2",
                t.source
            )));
        }
        let all = ex.vectors(skeleton, m, 0, frames - 1, 0.0, None);
        let signal: Vec<f64> = all
            .chunks_exact(d)
            .flat_map(|row| limbs.iter().map(|&c| row[c]))
            .collect();
        for range in cut(
            &signal,
            limbs.len(),
            frames,
            m.frame_rate(),
            config.segmentation,
        ) {
            parts.push((m, range));
            trajectory_takes.push(ti as u32);
        }
    }
    if parts.is_empty() {
        return Err(Error::invalid(format!("{activity}: no trajectories")));
    }
    let start_heading = ex.choose_start_heading(skeleton, &parts);
    // Every take's trajectories, then every take's again for each variant
    // (amplitude and slowdown; 1 and 1 for the takes themselves), each
    // variant of a take a take of its own: the motion model chains a take's
    // trajectories (lead-in, cycles, lead-out), and a variant is another
    // performance, not a continuation.
    let original = Augment {
        amplitude: 1.0,
        slowdown: 1.0,
    };
    let order: Vec<(usize, Augment, u32)> = std::iter::once(&original)
        .chain(&config.augment)
        .enumerate()
        .flat_map(|(v, a)| {
            let shift = (v * takes.len()) as u32;
            (0..parts.len()).map(move |j| (j, *a, shift))
        })
        .collect();

    // Resample and stack.
    let np = config.points_per_trajectory;
    let n = order.len() * np;
    let mut data = Vec::with_capacity(n * d);
    let mut trajectory = Vec::with_capacity(n);
    let mut index = Vec::with_capacity(n);
    // The first trajectory's start fixes the Euler representation (which of
    // the two solutions, which multiple of 2*pi) for all the others.
    let mut reference: Option<Vec<f64>> = None;
    let trajectory_seconds: Vec<f64> = order
        .iter()
        .map(|&(j, a, _)| {
            let (m, (s, e)) = &parts[j];
            (e - s) as f64 * m.frame_time * a.slowdown
        })
        .collect();
    let mut trajectory_turns = Vec::with_capacity(order.len());
    let mut trajectory_travel = Vec::with_capacity(order.len());
    let mut trajectory_headings = Vec::with_capacity(order.len());
    for &(j, _, _) in &order {
        let (m, (s, e)) = &parts[j];
        let (turn, travel, heading) = ex.root_motion(skeleton, m, *s, *e);
        trajectory_turns.push(turn);
        trajectory_travel.push(travel);
        trajectory_headings.push(heading);
    }
    let trajectory_takes: Vec<u32> = order
        .iter()
        .map(|&(j, _, shift)| trajectory_takes[j] + shift)
        .collect();
    // Each part's vectors, and its take's first frame where a variant
    // scales about it, once: the variants only rescale them.
    let mut base = Vec::with_capacity(parts.len());
    for (m, (s, e)) in &parts {
        let v = ex.vectors(skeleton, m, *s, *e, start_heading, reference.as_deref());
        if reference.is_none() {
            reference = Some(v[..d].to_vec());
        }
        base.push(v);
    }
    let mut firsts: Vec<Vec<f64>> = if config.augment.iter().any(|a| a.amplitude != 1.0) {
        parts
            .iter()
            .map(|(m, _)| ex.vectors(skeleton, m, 0, 0, start_heading, reference.as_deref()))
            .collect()
    } else {
        Vec::new()
    };
    // Joints near gimbal lock are measured from their mean rotation, each
    // part's first frame nearest it and the rest following on.
    let frames = if config.joint_frames {
        joint_frames::choose(skeleton, &base.concat(), d, ex.heading_chain())
    } else {
        Vec::new()
    };
    if !frames.is_empty() {
        for v in base.iter_mut().chain(firsts.iter_mut()) {
            let mut previous: Option<Vec<f64>> = None;
            for row in v.chunks_exact_mut(d) {
                joint_frames::to_frames(&frames, row, previous.as_deref());
                previous = Some(row.to_vec());
            }
        }
    }
    for (ti, &(j, a, _)) in order.iter().enumerate() {
        if a.amplitude != 1.0 {
            // About the take's first frame, in the same Euler branch.
            let first = &firsts[j];
            let mut v = base[j].clone();
            for row in v.chunks_exact_mut(d) {
                for &c in &limbs {
                    row[c] = first[c] + a.amplitude * (row[c] - first[c]);
                }
            }
            data.extend(resample(&v, d, np));
        } else {
            data.extend(resample(&base[j], d, np));
        }
        trajectory.extend(std::iter::repeat_n(ti as u32, np));
        index.extend(0..np as u32);
    }
    let mut mean = vec![0.0; d];
    for row in data.chunks_exact(d) {
        for (m, v) in mean.iter_mut().zip(row) {
            *m += v;
        }
    }
    for m in &mut mean {
        *m /= n as f64;
    }
    let centred = faer::Mat::<f64>::from_fn(n, d, |i, j| data[i * d + j] - mean[j]);
    let (singular_values, v) =
        thin_svd_sequential(&centred).map_err(|_| Error::NoConvergence { rows: n, cols: d })?;
    let r = n.min(d);
    let k = match config.dims {
        Some(k) => k.min(r),
        None => dims_for_variance(&singular_values, config.variance)
            .max(config.min_dims)
            .min(r),
    };
    let basis: Vec<f64> = (0..d)
        .flat_map(|i| (0..k).map(move |j| (i, j)))
        .map(|(i, j)| v[(i, j)])
        .collect();
    let mut points = vec![0.0; n * k];
    for (row, z) in data.chunks_exact(d).zip(points.chunks_exact_mut(k)) {
        for (i, (x, m)) in row.iter().zip(&mean).enumerate() {
            let c = x - m;
            for (j, zj) in z.iter_mut().enumerate() {
                *zj += basis[i * k + j] * c;
            }
        }
    }
    let directions = directions_of(&points, k, &trajectory);
    Primitive::from_parts(PrimitiveParts {
        activity,
        skeleton: skeleton.clone(),
        mean,
        basis,
        singular_values,
        dims: k,
        points,
        trajectory,
        index,
        directions,
        joint_frames: frames,
        provenance: Provenance {
            // A variant's trajectories name its take again.
            files: (0..=config.augment.len())
                .flat_map(|_| takes.iter().map(|t| t.source.clone()))
                .collect(),
            segmentation: config.segmentation,
            augment: config.augment.clone(),
            variance_target: config.variance,
            dims_requested: config.dims,
            min_dims: config.min_dims,
            points_per_trajectory: np,
            up: config.up,
            heading_joint: skeleton.joints[ex.heading_joint()].name.clone(),
            start_heading,
            trajectory_seconds,
            trajectory_takes,
            trajectory_turns,
            trajectory_travel,
            trajectory_headings,
        },
    })
}

/// Smallest `k >= 1` whose leading singular values keep `share` of
/// `sum(s^2)`.
pub fn dims_for_variance(s: &[f64], share: f64) -> usize {
    let total: f64 = s.iter().map(|x| x * x).sum();
    if total <= 0.0 {
        return 1;
    }
    let mut acc = 0.0;
    for (i, x) in s.iter().enumerate() {
        acc += x * x;
        // A relative tolerance so that share = 1 is reached despite rounding.
        if acc >= share * total * (1.0 - 1e-12) {
            return i + 1;
        }
    }
    s.len().max(1)
}

/// Singular values (descending) and the thin right singular vectors of `a`.
///
/// Sequential on purpose: faer's parallel kernels split their sums by thread
/// count, and a primitive set must not depend on how many cores learned it.
/// The left vectors are not needed and not computed.
fn thin_svd_sequential(
    a: &faer::Mat<f64>,
) -> std::result::Result<(Vec<f64>, faer::Mat<f64>), faer::linalg::svd::SvdError> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::svd::{ComputeSvdVectors, svd, svd_scratch};
    let (m, n) = (a.nrows(), a.ncols());
    let size = m.min(n);
    let mut s = faer::diag::Diag::<f64>::zeros(size);
    let mut v = faer::Mat::<f64>::zeros(n, size);
    let par = faer::Par::Seq;
    let scratch = svd_scratch::<f64>(
        m,
        n,
        ComputeSvdVectors::No,
        ComputeSvdVectors::Thin,
        par,
        Default::default(),
    );
    svd(
        a.as_ref(),
        s.as_mut(),
        None,
        Some(v.as_mut()),
        par,
        MemStack::new(&mut MemBuffer::new(scratch)),
        Default::default(),
    )?;
    let col = s.column_vector();
    Ok(((0..size).map(|i| col[i]).collect(), v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dims_for_variance_picks_the_smallest() {
        let s = [3.0, 2.0, 1.0, 0.5];
        // Squares 9, 4, 1, 0.25 of 14.25.
        assert_eq!(dims_for_variance(&s, 0.5), 1);
        assert_eq!(dims_for_variance(&s, 0.9), 2);
        assert_eq!(dims_for_variance(&s, 0.95), 3);
        assert_eq!(dims_for_variance(&s, 1.0), 4);
    }
}
