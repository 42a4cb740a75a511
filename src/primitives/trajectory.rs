//! From a BVH take to trajectories: continuous, heading-normalized
//! joint-angle vectors, cut into performances and resampled.
//!
//! **Angles.** Every joint with three rotation channels about distinct axes
//! is re-read as a rotation and converted back to its own Euler order with
//! [`matrix_to_euler_near`], choosing frame by frame the solution nearest the
//! previous frame. The rotations are those of the file; only the Euler
//! representation is made continuous (exporters flip to the other solution
//! when a middle angle passes +-90 degrees, which would tear a trajectory
//! apart in the latent space). Joints with other channel sets are unwrapped
//! per angle as in [`AngleLayout::vectors`].
//!
//! **Heading.** The *heading joint* carries the figure's heading (see
//! [`AngleExtractor::choose_heading_joint`]: `Hips` in Bandai files). Its
//! world rotation `W_t` is turned about the vertical by `Ry(H - h0)`, where
//! `h0` is its heading ([`crate::math::heading`]) at the trajectory's first
//! frame and `H` is the primitive's common start heading, and written back
//! into its own local channels. The global position is dropped (decoded
//! frames use the skeleton's OFFSETs). `H` is the same for every trajectory
//! of a primitive, so all start facing one way; it is chosen (2-degree grid)
//! to keep the heading joint's middle Euler angle farthest from +-90 degrees
//! over all frames, because a pelvis whose local x axis points up, as in
//! Bandai files, is in gimbal lock at some headings.

use crate::angles::{AngleLayout, unwrap_angle};
use crate::bvh::{Motion, Skeleton};
use crate::error::{Error, Result};
use crate::kinematics::local_transform;
use crate::math::{
    Axis, EulerOrder, euler_to_matrix, heading, matrix_to_euler, matrix_to_euler_near,
};
use glam::{DMat3, DVec3};
use std::f64::consts::{PI, TAU};
use std::fmt;
use std::str::FromStr;

/// How a take is cut into trajectories.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Segmentation {
    /// The whole take is one trajectory.
    Whole,
    /// Periodic takes are cut into cycles (autocorrelation period, cuts at
    /// the calmest frames); takes without a clear period stay whole.
    #[default]
    Auto,
    /// Consecutive windows of about this many frames.
    Window(usize),
}

impl FromStr for Segmentation {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "whole" => Ok(Segmentation::Whole),
            "auto" => Ok(Segmentation::Auto),
            _ => {
                let n = s
                    .strip_prefix("window:")
                    .and_then(|n| n.parse::<usize>().ok())
                    .filter(|&n| n >= 2)
                    .ok_or_else(|| {
                        Error::invalid(format!(
                            "segmentation {s:?}: expected whole, auto or window:N with N >= 2"
                        ))
                    })?;
                Ok(Segmentation::Window(n))
            }
        }
    }
}

impl fmt::Display for Segmentation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Segmentation::Whole => f.write_str("whole"),
            Segmentation::Auto => f.write_str("auto"),
            Segmentation::Window(n) => write!(f, "window:{n}"),
        }
    }
}

/// Shortest period `auto` looks for (seconds).
pub const AUTO_MIN_PERIOD_S: f64 = 0.3;
/// Normalized autocorrelation a period must reach for `auto` to cut.
pub const AUTO_MIN_CORRELATION: f64 = 0.5;

/// One joint whose three rotation channels form an Euler order.
#[derive(Debug, Clone)]
struct EulerJoint {
    joint: usize,
    order: EulerOrder,
    /// Positions of its three angles in the joint-angle vector.
    comps: [usize; 3],
}

/// Turns frames of one skeleton into continuous, heading-normalized
/// joint-angle vectors.
#[derive(Debug, Clone)]
pub struct AngleExtractor {
    layout: AngleLayout,
    euler: Vec<EulerJoint>,
    /// Root down to the heading joint, inclusive.
    chain: Vec<usize>,
    /// Index into `euler` of the heading joint.
    head: usize,
    up: Axis,
}

impl AngleExtractor {
    /// Prepares extraction for `skeleton` with vertical axis `up`, turning
    /// joint `heading_joint` (see [`AngleExtractor::choose_heading_joint`]).
    pub fn new(skeleton: &Skeleton, up: Axis, heading_joint: usize) -> Result<Self> {
        let layout = AngleLayout::new(skeleton);
        let euler: Vec<EulerJoint> = super::joint_frames::euler_joints(skeleton)
            .into_iter()
            .map(|(joint, order, comps)| EulerJoint {
                joint,
                order,
                comps,
            })
            .collect();
        let joint = skeleton.joints.get(heading_joint).ok_or_else(|| {
            Error::invalid(format!("heading joint {heading_joint}: no such joint"))
        })?;
        let mut chain: Vec<usize> =
            std::iter::successors(Some(heading_joint), |&j| skeleton.joints[j].parent).collect();
        chain.reverse();
        let head = euler
            .iter()
            .position(|e| e.joint == heading_joint)
            .ok_or_else(|| {
                Error::invalid(format!(
                    "heading joint {}: needs three rotation channels about distinct axes",
                    joint.name
                ))
            })?;
        Ok(AngleExtractor {
            layout,
            euler,
            chain,
            head,
            up,
        })
    }

    /// The joint whose rotation carries the figure's heading: going down
    /// from the root to the first joint with other than one child, the first
    /// with three rotation channels that are not all zero in `motions`
    /// (Bandai's `joint_Root` never rotates; `Hips` does), else that
    /// branching joint.
    pub fn choose_heading_joint(skeleton: &Skeleton, motions: &[&Motion]) -> Result<usize> {
        if skeleton.joints.is_empty() {
            return Err(Error::invalid("skeleton has no joints"));
        }
        let mut chain = vec![0];
        loop {
            let last = chain[chain.len() - 1];
            let kids: Vec<usize> = skeleton.children(last).collect();
            if kids.len() != 1 {
                break;
            }
            chain.push(kids[0]);
        }
        for &ji in &chain {
            let j = &skeleton.joints[ji];
            if EulerOrder::from_channels(&j.channels).is_none() {
                continue;
            }
            let moves = j.channels.iter().enumerate().any(|(k, c)| {
                c.is_rotation()
                    && motions.iter().any(|m| {
                        m.frames()
                            .any(|f| f.get(j.first_channel + k).is_some_and(|v| *v != 0.0))
                    })
            });
            if moves {
                return Ok(ji);
            }
        }
        Ok(chain[chain.len() - 1])
    }

    /// Index of the heading joint in the skeleton.
    pub fn heading_joint(&self) -> usize {
        self.chain[self.chain.len() - 1]
    }

    /// The joints from the root down to the heading joint, inclusive: their
    /// rotations are turned to the common start heading.
    pub fn heading_chain(&self) -> &[usize] {
        &self.chain
    }

    /// The layout of the vectors.
    pub fn layout(&self) -> &AngleLayout {
        &self.layout
    }

    /// Indices of the vector components that belong to the root chain
    /// (root down to the heading joint).
    pub fn chain_components(&self) -> Vec<usize> {
        (0..self.layout.dim())
            .filter(|&c| self.chain.contains(&self.layout.joint_of[c]))
            .collect()
    }

    /// World rotation of the heading joint and of its parent in `frame`.
    fn chain_rotations(&self, skeleton: &Skeleton, frame: &[f64]) -> (DMat3, DMat3) {
        let mut parent = DMat3::IDENTITY;
        let mut world = DMat3::IDENTITY;
        for (n, &ji) in self.chain.iter().enumerate() {
            let j = &skeleton.joints[ji];
            let vals = &frame[j.first_channel..j.first_channel + j.channels.len()];
            let (r, _) = local_transform(&j.channels, vals, DVec3::ZERO);
            if n + 1 == self.chain.len() {
                parent = world;
            }
            world *= r;
        }
        (parent, world)
    }

    /// The common start heading for trajectories `ranges` (inclusive frame
    /// ranges of `motions`): the grid value that keeps the heading joint's
    /// middle Euler angle farthest from +-90 degrees.
    pub fn choose_start_heading(
        &self,
        skeleton: &Skeleton,
        parts: &[(&Motion, (usize, usize))],
    ) -> f64 {
        const STEPS: usize = 180;
        let ej = &self.euler[self.head];
        let [i, _, k] = ej.order.0.map(Axis::index);
        let mut frames = Vec::new();
        for (m, (s, e)) in parts {
            let (_, w0) = self.chain_rotations(skeleton, m.frame(*s));
            let h0 = heading(w0, self.up);
            for f in *s..=*e {
                let (p, w) = self.chain_rotations(skeleton, m.frame(f));
                frames.push((p.transpose(), self.up.rotation(-h0) * w));
            }
        }
        let mut best = (0.0, f64::NEG_INFINITY);
        for step in 0..STEPS {
            let h = -PI + TAU * step as f64 / STEPS as f64;
            let turn = self.up.rotation(h);
            let mut worst = f64::INFINITY;
            for (pt, w) in &frames {
                let l = *pt * turn * *w;
                let sb = l.col(k)[i];
                worst = worst.min(1.0 - sb * sb);
            }
            if worst > best.1 {
                best = (h, worst);
            }
        }
        best.0
    }

    /// World rotation and position of the heading joint in `frame`.
    fn chain_place(&self, skeleton: &Skeleton, frame: &[f64]) -> (DMat3, DVec3) {
        let mut world = DMat3::IDENTITY;
        let mut at = DVec3::ZERO;
        for &ji in &self.chain {
            let j = &skeleton.joints[ji];
            let vals = &frame[j.first_channel..j.first_channel + j.channels.len()];
            let (r, t) = local_transform(&j.channels, vals, j.offset);
            at += world * t;
            world *= r;
        }
        (world, at)
    }

    /// How the heading joint moves from frame `start` to `end` of
    /// `motion`: how far it turns about `up` (radians, the frame-to-frame
    /// changes of its heading summed, so that a turn past a half turn still
    /// counts), and how far it travels in its own frame
    /// ([`crate::math::in_heading_frame`] of each frame's step, summed),
    /// so that a walk forward, backward or sideways each have their own
    /// direction whichever way the take faces; and which way it faced
    /// (the circular mean of its heading, radians in (-pi, pi]).
    pub fn root_motion(
        &self,
        skeleton: &Skeleton,
        motion: &Motion,
        start: usize,
        end: usize,
    ) -> (f64, [f64; 2], f64) {
        let place = |f: usize| {
            let (r, p) = self.chain_place(skeleton, motion.frame(f));
            (heading(r, self.up), p)
        };
        let (mut last_h, mut last_p) = place(start);
        let mut turn = 0.0;
        let mut travel = [0.0; 2];
        let mut headings = Vec::with_capacity(end + 1 - start);
        headings.push(last_h);
        for f in start + 1..=end {
            let (h, p) = place(f);
            let step = crate::math::in_heading_frame(p - last_p, last_h, self.up);
            travel[0] += step[0];
            travel[1] += step[1];
            turn += crate::math::wrap_angle(h - last_h);
            headings.push(h);
            (last_h, last_p) = (h, p);
        }
        (turn, travel, crate::math::circular_mean(headings))
    }

    /// Continuous joint-angle vectors (`frames x dim`) of frames
    /// `start..=end` of `motion`, heading-normalized so the heading joint
    /// starts at heading `start_heading` (radians).
    ///
    /// The first frame's Euler angles are the solution nearest `reference`
    /// (each angle within pi of it), so that trajectories of one primitive
    /// share one representation; without a reference each angle of the first
    /// frame lies in (-pi, pi] (middle Euler angles in [-pi/2, pi/2]).
    pub fn vectors(
        &self,
        skeleton: &Skeleton,
        motion: &Motion,
        start: usize,
        end: usize,
        start_heading: f64,
        reference: Option<&[f64]>,
    ) -> Vec<f64> {
        let d = self.layout.dim();
        let n = end + 1 - start;
        let mut out = vec![0.0; n * d];
        let (_, w0) = self.chain_rotations(skeleton, motion.frame(start));
        let turn = self.up.rotation(start_heading - heading(w0, self.up));
        let hj = self.heading_joint();
        for t in 0..n {
            let frame = motion.frame(start + t);
            let (done, rest) = out.split_at_mut(t * d);
            let row = &mut rest[..d];
            self.layout.vector_into(frame, row);
            let prev = if t > 0 {
                Some(&done[(t - 1) * d..])
            } else {
                reference
            };
            for ej in &self.euler {
                let m = if ej.joint == hj {
                    let (p, w) = self.chain_rotations(skeleton, frame);
                    p.transpose() * turn * w
                } else {
                    euler_to_matrix(ej.order, ej.comps.map(|c| row[c]))
                };
                let e = match prev {
                    Some(p) => matrix_to_euler_near(ej.order, m, ej.comps.map(|c| p[c])),
                    None => matrix_to_euler(ej.order, m),
                };
                for (c, v) in ej.comps.iter().zip(e) {
                    row[*c] = v;
                }
            }
            let is_euler = |c: usize| self.euler.iter().any(|e| e.comps.contains(&c));
            for c in 0..d {
                if is_euler(c) {
                    continue;
                }
                row[c] = match prev {
                    Some(p) => unwrap_angle(p[c], row[c]),
                    None => crate::math::wrap_angle(row[c]),
                };
            }
        }
        out
    }
}

/// Cuts a take of `frames` frames into trajectories, as inclusive frame
/// ranges. `signal` (`frames x dim`) is what `auto` looks for a period in;
/// `frame_rate` in frames per second.
///
/// - `whole`: one range over the whole take.
/// - `window:N`: `m = max(1, round(frames / N))` equal consecutive parts;
///   neighbours share their boundary frame.
/// - `auto`: the normalized autocorrelation of the signal's mean-removed
///   frame-to-frame change `x_t`,
///   `r(tau) = mean_t(x_t . x_{t+tau}) / mean_t(x_t . x_t)`, is searched for
///   its first local maximum above [`AUTO_MIN_CORRELATION`] with a period
///   `P` between [`AUTO_MIN_PERIOD_S`] and half the take (the change, not the
///   angles themselves: a wave's one-off raise and lower would otherwise
///   outweigh its swings). Without one the take stays whole. With one, the
///   take is cut into full cycles `[o + iP, o + (i+1)P]`, where the offset
///   `o < P` minimizes the summed joint-angle speed at the cut frames (cuts
///   fall where the body is calmest). What comes before the first cycle and
///   after the last (the arm going up before waving, and down after) becomes
///   a trajectory of its own when it lasts at least [`AUTO_MIN_PERIOD_S`].
pub fn cut(
    signal: &[f64],
    dim: usize,
    frames: usize,
    frame_rate: f64,
    segmentation: Segmentation,
) -> Vec<(usize, usize)> {
    if frames < 2 {
        return Vec::new();
    }
    match segmentation {
        Segmentation::Whole => vec![(0, frames - 1)],
        Segmentation::Window(n) => {
            let m = ((frames as f64 / n as f64).round() as usize).clamp(1, frames - 1);
            (0..m)
                .map(|i| (i * (frames - 1) / m, (i + 1) * (frames - 1) / m))
                .collect()
        }
        Segmentation::Auto => match frames
            .checked_mul(dim)
            .filter(|&n| n <= signal.len())
            .and_then(|_| period(signal, dim, frames, frame_rate))
        {
            None => vec![(0, frames - 1)],
            Some(p) => {
                let speed: Vec<f64> = (0..frames - 1)
                    .map(|t| {
                        let a = &signal[t * dim..(t + 1) * dim];
                        let b = &signal[(t + 1) * dim..(t + 2) * dim];
                        a.iter()
                            .zip(b)
                            .map(|(x, y)| (x - y) * (x - y))
                            .sum::<f64>()
                            .sqrt()
                    })
                    .collect();
                let at = |t: usize| speed[t.min(frames - 2)];
                let mut best = (0, f64::INFINITY);
                for o in 0..p {
                    let cuts = (o..frames).step_by(p);
                    let n = cuts.clone().count();
                    if n < 2 {
                        continue;
                    }
                    let cost = cuts.map(at).sum::<f64>() / n as f64;
                    if cost < best.1 {
                        best = (o, cost);
                    }
                }
                let o = best.0;
                let cycles: Vec<(usize, usize)> = (0..)
                    .map(|i| (o + i * p, o + (i + 1) * p))
                    .take_while(|&(_, e)| e < frames)
                    .collect();
                let min_end = ((AUTO_MIN_PERIOD_S * frame_rate).ceil() as usize).max(1);
                let mut out = Vec::with_capacity(cycles.len() + 2);
                if let Some(&(s, _)) = cycles.first()
                    && s >= min_end
                {
                    out.push((0, s));
                }
                out.extend_from_slice(&cycles);
                if let Some(&(_, e)) = cycles.last()
                    && frames - 1 - e >= min_end
                {
                    out.push((e, frames - 1));
                }
                out
            }
        },
    }
}

/// The period (frames) that `auto` segmentation cuts at, if any. Looks at
/// no more frames than `signal` holds, whatever `frames` says.
pub fn period(signal: &[f64], dim: usize, frames: usize, frame_rate: f64) -> Option<usize> {
    let frames = frames.min(signal.len().checked_div(dim).unwrap_or(0));
    if dim == 0 || frames < 5 || !(frame_rate.is_finite() && frame_rate > 0.0) {
        return None;
    }
    // Frame-to-frame change, one row fewer than the signal.
    let rows = frames - 1;
    let change: Vec<f64> = (0..rows)
        .flat_map(|t| (0..dim).map(move |c| signal[(t + 1) * dim + c] - signal[t * dim + c]))
        .collect();
    let mut mean = vec![0.0; dim];
    for row in change.chunks_exact(dim) {
        for (m, v) in mean.iter_mut().zip(row) {
            *m += v / rows as f64;
        }
    }
    let x: Vec<f64> = change
        .chunks_exact(dim)
        .flat_map(|row| row.iter().zip(&mean).map(|(v, m)| v - m))
        .collect();
    let frames = rows;
    let r = |tau: usize| -> f64 {
        let n = frames - tau;
        let s: f64 = (0..n)
            .map(|t| {
                let a = &x[t * dim..(t + 1) * dim];
                let b = &x[(t + tau) * dim..(t + tau + 1) * dim];
                a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>()
            })
            .sum();
        s / n as f64
    };
    let r0 = r(0);
    if r0 <= 0.0 {
        return None;
    }
    let lo = (AUTO_MIN_PERIOD_S * frame_rate)
        .ceil()
        .clamp(2.0, frames as f64) as usize;
    let hi = frames / 2;
    if lo + 1 >= hi {
        return None;
    }
    let vals: Vec<f64> = (lo - 1..=hi + 1)
        .map(|t| r(t.min(frames - 1)) / r0)
        .collect();
    (1..vals.len() - 1)
        .find(|&i| {
            vals[i] >= AUTO_MIN_CORRELATION && vals[i] >= vals[i - 1] && vals[i] > vals[i + 1]
        })
        .map(|i| i + lo - 1)
}

/// Resamples a trajectory (`frames x dim`) to `n` points by linear
/// interpolation at evenly spaced times; the first and last frames are kept
/// exactly.
pub fn resample(vectors: &[f64], dim: usize, n: usize) -> Vec<f64> {
    let frames = vectors.len() / dim.max(1);
    let mut out = vec![0.0; n * dim];
    if frames == 0 || n == 0 {
        return out;
    }
    for (i, row) in out.chunks_exact_mut(dim).enumerate() {
        let t = if n == 1 {
            0.0
        } else {
            i as f64 * (frames - 1) as f64 / (n - 1) as f64
        };
        let f0 = (t.floor() as usize).min(frames - 1);
        let f1 = (f0 + 1).min(frames - 1);
        let w = t - f0 as f64;
        let a = &vectors[f0 * dim..(f0 + 1) * dim];
        let b = &vectors[f1 * dim..(f1 + 1) * dim];
        for ((o, x), y) in row.iter_mut().zip(a).zip(b) {
            *o = if w == 0.0 { *x } else { x + w * (y - x) };
        }
    }
    if n > 1 {
        out[(n - 1) * dim..].copy_from_slice(&vectors[(frames - 1) * dim..]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_segmentation() {
        assert_eq!(
            "whole".parse::<Segmentation>().unwrap(),
            Segmentation::Whole
        );
        assert_eq!(
            "window:30".parse::<Segmentation>().unwrap(),
            Segmentation::Window(30)
        );
        assert!("window:x".parse::<Segmentation>().is_err());
        assert!("window:1".parse::<Segmentation>().is_err());
        assert_eq!(Segmentation::Window(7).to_string(), "window:7");
    }

    #[test]
    fn finds_the_period_of_a_sine() {
        let p = 25;
        let frames = 200;
        let sig: Vec<f64> = (0..frames)
            .flat_map(|t| {
                let ph = TAU * t as f64 / p as f64;
                [ph.sin(), (ph + 1.0).cos()]
            })
            .collect();
        assert_eq!(period(&sig, 2, frames, 30.0), Some(p));
        let cuts = cut(&sig, 2, frames, 30.0, Segmentation::Auto);
        // Consecutive, covering the take from end to end when the partial
        // cycles at the ends last long enough (9 frames at 30 fps).
        assert!(cuts.windows(2).all(|w| w[0].1 == w[1].0));
        let cycles: Vec<_> = cuts.iter().filter(|(s, e)| e - s == p).collect();
        assert_eq!(cycles.len(), (frames - 1 - cycles[0].0) / p);
        let (first, last) = (cuts[0], cuts[cuts.len() - 1]);
        assert!(first.0 == 0 || first.1 - first.0 == p);
        assert!(last.1 == frames - 1 || last.1 - last.0 == p);
        assert!(first.0 == 0 || cycles[0].0 < 9);
    }

    #[test]
    fn a_wave_between_a_raise_and_a_lower_is_cut_into_cycles() {
        // Up over 40 frames, 6 swings of 20 frames, down over 40 frames.
        let (up, p, n) = (40usize, 20usize, 6usize);
        let frames = 2 * up + p * n;
        let sig: Vec<f64> = (0..frames)
            .flat_map(|t| {
                let lift = if t < up {
                    t as f64 / up as f64
                } else if t < up + p * n {
                    1.0
                } else {
                    (frames - 1 - t) as f64 / up as f64
                };
                let swing = if (up..up + p * n).contains(&t) {
                    0.3 * (TAU * (t - up) as f64 / p as f64).sin()
                } else {
                    0.0
                };
                [3.0 * lift, swing]
            })
            .collect();
        assert_eq!(period(&sig, 2, frames, 30.0), Some(p));
        let cuts = cut(&sig, 2, frames, 30.0, Segmentation::Auto);
        // What comes before the first cycle is a trajectory of its own; an
        // end shorter than 0.3 s (9 frames) is left out.
        assert_eq!(cuts[0].0, 0);
        assert!(cuts[cuts.len() - 1].1 + 9 >= frames - 1, "{cuts:?}");
        assert!(cuts.iter().filter(|(s, e)| e - s == p).count() >= n - 1);
    }

    #[test]
    fn a_tiny_frame_time_finds_no_period() {
        let sig: Vec<f64> = (0..100).map(|t| (t as f64 * 0.3).sin()).collect();
        assert_eq!(period(&sig, 1, 100, 1e20), None);
        assert_eq!(cut(&sig, 1, 100, 1e20, Segmentation::Auto), vec![(0, 99)]);
    }

    /// Issue 16: a `Frame Time` of 1e-20 made `learn` index past the end of
    /// the autocorrelation. No length, rate or frame count may panic.
    #[test]
    fn period_and_cut_never_index_out_of_bounds_issue_16() {
        let sig: Vec<f64> = (0..60).map(|t| (t as f64 * 0.9).sin()).collect();
        for frames in [0, 1, 4, 5, 6, 30, 59, 60, 61, 1000, usize::MAX] {
            for dim in [0, 1, 2, 7, usize::MAX] {
                for rate in [1e-20, 0.5, 3.0, 30.0, 1e6, 1e20, f64::MAX, f64::NAN, -1.0] {
                    if let Some(p) = period(&sig, dim, frames, rate) {
                        assert!(p >= 2 && p <= sig.len() / dim, "{frames} {dim} {rate}: {p}");
                    }
                    let cuts = cut(&sig, dim, frames.min(1000), rate, Segmentation::Auto);
                    assert!(cuts.iter().all(|&(s, e)| s < e && e < frames.min(1000)));
                }
            }
        }
        // A `frames` that overstates the signal: the period (2 pi / 0.9, about
        // 7 frames) is found in the rows the signal does hold.
        assert_eq!(period(&sig, 1, 60, 3.0), Some(7));
        assert_eq!(period(&sig, 1, 1000, 3.0), Some(7));
    }

    #[test]
    fn no_period_in_a_ramp() {
        let sig: Vec<f64> = (0..100).map(|t| t as f64).collect();
        assert_eq!(period(&sig, 1, 100, 30.0), None);
        assert_eq!(cut(&sig, 1, 100, 30.0, Segmentation::Auto), vec![(0, 99)]);
    }

    #[test]
    fn windows_cover_the_take() {
        let c = cut(&[], 1, 101, 30.0, Segmentation::Window(25));
        assert_eq!(c, vec![(0, 25), (25, 50), (50, 75), (75, 100)]);
    }

    #[test]
    fn resample_keeps_ends_and_interpolates() {
        let v = [0.0, 10.0, 20.0, 30.0];
        let r = resample(&v, 1, 7);
        assert_eq!(r, vec![0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0]);
    }
}
