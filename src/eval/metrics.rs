//! Figures of merit: joint position error (relative to a reference joint,
//! and after the best rigid alignment) and recognition tallies (confusion
//! matrix, majority vote).

use crate::body::{JointRole, Part, Side, joint_role};
use crate::bvh::Skeleton;
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::math::Axis;
use glam::{DMat3, DVec3};
use serde::Serialize;

/// Which joints an error is measured on, and relative to which.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JointSet {
    /// The reference joint (`Hips` where the skeleton has one, else the root).
    pub reference: usize,
    /// Joints scored: all but the reference and its ancestors (a rig root
    /// above the hips carries the placement, not the pose).
    pub scored: Vec<usize>,
}

impl JointSet {
    /// The joint set of `skeleton`.
    pub fn of(skeleton: &Skeleton) -> Result<JointSet> {
        if skeleton.joints.len() < 2 {
            return Err(Error::invalid(
                "a skeleton needs two joints or more to measure a pose error",
            ));
        }
        let reference = skeleton.joint_index("Hips").unwrap_or(0);
        let mut skip = vec![false; skeleton.joints.len()];
        let mut j = Some(reference);
        while let Some(i) = j {
            skip[i] = true;
            j = skeleton.joints[i].parent;
        }
        let scored = (0..skeleton.joints.len()).filter(|&i| !skip[i]).collect();
        Ok(JointSet { reference, scored })
    }

    /// Mean over the scored joints of the distance between their positions
    /// relative to the reference joint (world units: cm for Bandai).
    pub fn root_relative(&self, truth: &[DVec3], got: &[DVec3]) -> f64 {
        let (rt, rg) = (truth[self.reference], got[self.reference]);
        let sum: f64 = self
            .scored
            .iter()
            .map(|&j| ((truth[j] - rt) - (got[j] - rg)).length())
            .sum();
        sum / self.scored.len() as f64
    }

    /// Mean distance over the scored joints after the rotation and
    /// translation that best map `got` onto `truth` in the least-squares
    /// sense (Kabsch: SVD of the 3x3 cross-covariance).
    pub fn procrustes(&self, truth: &[DVec3], got: &[DVec3]) -> f64 {
        let (rot, cg, ct) = kabsch(&self.scored, truth, got);
        let sum: f64 = self
            .scored
            .iter()
            .map(|&j| (rot * (got[j] - cg) + ct - truth[j]).length())
            .sum();
        sum / self.scored.len() as f64
    }
}

/// Where the figure is in the image and which way it faces, compared
/// between the truth and the tracked pose: what whole-body tracking must
/// follow as the person travels and turns.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacementSet {
    /// The joint whose image position is compared (as [`JointSet`]'s).
    pub reference: usize,
    /// The person's left and right hip joints (the first thigh joint of
    /// each side by name), whose line tells the facing; `None` when the
    /// names do not tell.
    pub hips: Option<(usize, usize)>,
    /// The world's vertical.
    pub up: DVec3,
}

impl PlacementSet {
    /// The placement measures of `skeleton`, `up` its vertical axis.
    pub fn of(skeleton: &Skeleton, up: Axis) -> PlacementSet {
        let thigh = |side: Side| {
            skeleton
                .joints
                .iter()
                .position(|j| joint_role(&j.name) == JointRole::Part(Part::Thigh, side))
        };
        PlacementSet {
            reference: skeleton.joint_index("Hips").unwrap_or(0),
            hips: thigh(Side::Left).zip(thigh(Side::Right)),
            up: up.unit(),
        }
    }

    /// Image distance between the truth's and the tracked reference joint,
    /// over the height of the truth's joints in the image; `None` when a
    /// point does not project or the figure has no height there.
    pub fn image_offset(&self, camera: &Camera, truth: &[DVec3], got: &[DVec3]) -> Option<f64> {
        let at = |p: &[DVec3]| p.get(self.reference).and_then(|&x| camera.project(x));
        let (t, g) = (at(truth)?, at(got)?);
        let ys: Vec<f64> = truth
            .iter()
            .filter_map(|&p| camera.project(p))
            .map(|q| q.y)
            .collect();
        let top = ys.iter().copied().fold(f64::INFINITY, f64::min);
        let bottom = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let height = bottom - top;
        (height > 0.0).then(|| (t - g).length() / height)
    }

    /// The facing of `joints`: the angle about the vertical of the line
    /// from the right hip to the left, turned a quarter (radians); `None`
    /// without hips or when that line is vertical.
    fn heading(&self, joints: &[DVec3]) -> Option<f64> {
        let (l, r) = self.hips?;
        let across = *joints.get(l)? - *joints.get(r)?;
        let flat = across - self.up * across.dot(self.up);
        if flat.length_squared() < 1e-12 {
            return None;
        }
        // Any two fixed axes of the ground plane do.
        let x = if self.up.x.abs() < 0.9 {
            DVec3::X
        } else {
            DVec3::Y
        };
        let e1 = (x - self.up * x.dot(self.up)).normalize();
        let e2 = self.up.cross(e1);
        Some(flat.dot(e2).atan2(flat.dot(e1)))
    }

    /// How far the tracked facing is from the truth's, about the vertical
    /// (degrees, 0 to 180).
    pub fn heading_error_deg(&self, truth: &[DVec3], got: &[DVec3]) -> Option<f64> {
        let d = self.heading(truth)? - self.heading(got)?;
        Some(crate::math::wrap_angle(d).abs().to_degrees())
    }
}

/// The rotation `r` and centroids (`cg` of `got`, `ct` of `truth`) of the
/// rigid motion `x -> r (x - cg) + ct` closest to mapping `got` onto `truth`
/// over `joints`.
fn kabsch(joints: &[usize], truth: &[DVec3], got: &[DVec3]) -> (DMat3, DVec3, DVec3) {
    let n = joints.len() as f64;
    let ct = joints.iter().map(|&j| truth[j]).sum::<DVec3>() / n;
    let cg = joints.iter().map(|&j| got[j]).sum::<DVec3>() / n;
    let from: Vec<DVec3> = joints.iter().map(|&j| got[j] - cg).collect();
    let to: Vec<DVec3> = joints.iter().map(|&j| truth[j] - ct).collect();
    let rot = crate::math::best_rotation(&from, &to);
    (rot, cg, ct)
}

/// Frames tallied by true label (rows) and recognized label (columns; the
/// last column is "nothing recognized").
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Confusion {
    /// Row labels: true activities.
    pub truth: Vec<String>,
    /// Column labels: the primitives, then `"none"`.
    pub recognized: Vec<String>,
    /// `counts[t][r]`.
    pub counts: Vec<Vec<usize>>,
}

impl Confusion {
    /// An empty matrix over `primitives` (columns); rows are added as true
    /// labels appear.
    pub fn new(primitives: &[String]) -> Confusion {
        let mut recognized = primitives.to_vec();
        recognized.push("none".to_string());
        Confusion {
            truth: Vec::new(),
            recognized,
            counts: Vec::new(),
        }
    }

    /// Counts one frame whose true label is `truth` and recognized primitive
    /// `got` (an index into the primitives, or none).
    pub fn add(&mut self, truth: &str, got: Option<usize>) {
        let none = self.recognized.len() - 1;
        let col = got.filter(|&g| g < none).unwrap_or(none);
        self.add_cell(truth, col, 1);
    }

    /// Adds `n` frames to row `truth` (created if new), column `col`.
    fn add_cell(&mut self, truth: &str, col: usize, n: usize) {
        let row = match self.truth.iter().position(|t| t == truth) {
            Some(r) => r,
            None => {
                self.truth.push(truth.to_string());
                self.counts.push(vec![0; self.recognized.len()]);
                self.truth.len() - 1
            }
        };
        self.counts[row][col] += n;
    }

    /// Adds every count of `other` (same columns).
    pub fn merge(&mut self, other: &Confusion) {
        for (t, row) in other.truth.iter().zip(&other.counts) {
            for (c, &n) in row.iter().enumerate() {
                self.add_cell(t, c, n);
            }
        }
    }

    /// Frames counted.
    pub fn total(&self) -> usize {
        self.counts.iter().flatten().sum()
    }

    /// Frames recognized right: as their true label, or, where the true
    /// label has no primitive, as nothing (unknown).
    pub fn correct(&self) -> usize {
        let none = self.recognized.len() - 1;
        self.truth
            .iter()
            .zip(&self.counts)
            .map(|(t, row)| {
                let col = self.recognized[..none]
                    .iter()
                    .position(|r| r == t)
                    .unwrap_or(none);
                row[col]
            })
            .sum()
    }
}

/// Bins of the reliability table, by the answer's probability.
pub const CALIBRATION_BINS: usize = 10;

/// How well per-frame probabilities are calibrated: the Brier score (mean
/// over frames of the summed squared difference between the probabilities,
/// unknown's last, and the one-hot truth) and a reliability table (frames
/// binned by the largest probability: how often that answer was right).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Calibration {
    /// Frames counted (frames with probabilities).
    pub frames: usize,
    /// Summed squared error.
    pub brier_sum: f64,
    /// Per bin `[i/10, (i+1)/10)`: frames.
    pub bin_frames: [usize; CALIBRATION_BINS],
    /// Per bin: frames whose most probable answer was right.
    pub bin_right: [usize; CALIBRATION_BINS],
    /// Per bin: summed largest probability.
    pub bin_confidence: [f64; CALIBRATION_BINS],
}

impl Calibration {
    /// Counts one frame: `probabilities` per primitive then unknown's (empty:
    /// nothing to count), `truth` the true primitive (`None`: an activity
    /// without one, whose right answer is unknown).
    pub fn add(&mut self, probabilities: &[f64], truth: Option<usize>) {
        let Some(n) = probabilities.len().checked_sub(1) else {
            return;
        };
        let truth = truth.filter(|&k| k < n).unwrap_or(n);
        let mut best = 0;
        for (i, &p) in probabilities.iter().enumerate() {
            if p > probabilities[best] {
                best = i;
            }
        }
        let err: f64 = probabilities
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                let y = if i == truth { 1.0 } else { 0.0 };
                (p - y) * (p - y)
            })
            .sum();
        let conf = probabilities[best];
        let bin = ((conf * CALIBRATION_BINS as f64) as usize).min(CALIBRATION_BINS - 1);
        self.frames += 1;
        self.brier_sum += err;
        self.bin_frames[bin] += 1;
        self.bin_right[bin] += (best == truth) as usize;
        self.bin_confidence[bin] += conf;
    }

    /// Adds every count of `other`.
    pub fn merge(&mut self, other: &Calibration) {
        self.frames += other.frames;
        self.brier_sum += other.brier_sum;
        for i in 0..CALIBRATION_BINS {
            self.bin_frames[i] += other.bin_frames[i];
            self.bin_right[i] += other.bin_right[i];
            self.bin_confidence[i] += other.bin_confidence[i];
        }
    }

    /// Mean Brier score (NaN with no frames).
    pub fn brier(&self) -> f64 {
        if self.frames == 0 {
            f64::NAN
        } else {
            self.brier_sum / self.frames as f64
        }
    }

    /// Expected calibration error: the frame-weighted mean over bins of
    /// |accuracy - mean confidence|.
    pub fn expected_error(&self) -> f64 {
        if self.frames == 0 {
            return f64::NAN;
        }
        (0..CALIBRATION_BINS)
            .filter(|&i| self.bin_frames[i] > 0)
            .map(|i| {
                let n = self.bin_frames[i] as f64;
                (self.bin_right[i] as f64 / n - self.bin_confidence[i] / n).abs() * n
            })
            .sum::<f64>()
            / self.frames as f64
    }
}

/// The most frequent of `labels` (ties to the lowest index), ignoring
/// `None`; `None` when every label is `None`.
pub fn majority(labels: impl IntoIterator<Item = Option<usize>>) -> Option<usize> {
    let mut counts: Vec<usize> = Vec::new();
    for l in labels.into_iter().flatten() {
        if counts.len() <= l {
            counts.resize(l + 1, 0);
        }
        counts[l] += 1;
    }
    most_frequent(&counts)
}

/// The index of the largest of `counts` (ties to the lowest), `None` when
/// all are zero.
pub fn most_frequent(counts: &[usize]) -> Option<usize> {
    let best = counts.iter().copied().max().filter(|&m| m > 0)?;
    counts.iter().position(|&c| c == best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn skeleton() -> Skeleton {
        crate::body::standard_figure().unwrap().skeleton
    }

    fn pose(seed: u64, n: usize) -> Vec<DVec3> {
        use rand::RngExt;
        let mut rng = crate::rng::stream(seed, &[1]);
        (0..n)
            .map(|_| {
                DVec3::new(
                    rng.random_range(-50.0..50.0),
                    rng.random_range(-50.0..50.0),
                    rng.random_range(-50.0..50.0),
                )
            })
            .collect()
    }

    #[test]
    fn placement_measures_a_known_shift_and_turn() {
        let fig = crate::body::standard_figure().unwrap();
        let truth =
            crate::kinematics::forward_kinematics(&fig.skeleton, fig.motion.frame(0)).positions;
        let ps = PlacementSet::of(&fig.skeleton, Axis::Y);
        assert!(ps.hips.is_some());
        let subject = crate::camera::Subject {
            centre: DVec3::new(0.0, 88.0, 0.0),
            height: 175.0,
            forward: DVec3::Z,
            up: DVec3::Y,
        };
        let cam = Camera::preset(crate::camera::Preset::Front, &subject, 320, 240).unwrap();
        assert_eq!(ps.image_offset(&cam, &truth, &truth), Some(0.0));
        assert_eq!(ps.heading_error_deg(&truth, &truth), Some(0.0));
        // Moved sideways by a tenth of the figure's image height, at the
        // hips' depth: an offset of 0.1, and the facing unchanged.
        let hips = truth[ps.reference];
        let px = |p: DVec3| cam.project(p).unwrap();
        let ys: Vec<f64> = truth.iter().map(|&p| px(p).y).collect();
        let height = ys.iter().copied().fold(f64::MIN, f64::max)
            - ys.iter().copied().fold(f64::MAX, f64::min);
        let right = cam.to_world(DVec3::X) - cam.to_world(DVec3::ZERO);
        let depth = cam.to_camera(hips).z;
        let by = right * (0.1 * height * depth / cam.focal().x);
        let moved: Vec<DVec3> = truth.iter().map(|&p| p + by).collect();
        let off = ps.image_offset(&cam, &truth, &moved).unwrap();
        assert!((off - 0.1).abs() < 1e-9, "{off}");
        assert!(ps.heading_error_deg(&truth, &moved).unwrap() < 1e-9);
        // Turned about the vertical through the hips: the turn, whichever way.
        for deg in [-170.0f64, -45.0, 10.0, 90.0, 179.0] {
            let r = DMat3::from_rotation_y(deg.to_radians());
            let turned: Vec<DVec3> = truth.iter().map(|&p| hips + r * (p - hips)).collect();
            let e = ps.heading_error_deg(&truth, &turned).unwrap();
            assert!((e - deg.abs()).abs() < 1e-9, "{deg}: {e}");
            assert!(ps.image_offset(&cam, &turned, &turned) == Some(0.0));
        }
        // A skeleton whose names tell no sides has no facing.
        let mut anonymous = fig.skeleton.clone();
        for (i, j) in anonymous.joints.iter_mut().enumerate() {
            j.name = format!("j{i}");
        }
        let ps = PlacementSet::of(&anonymous, Axis::Y);
        assert_eq!(ps.heading_error_deg(&truth, &truth), None);
    }

    #[test]
    fn joint_set_leaves_out_the_reference_and_its_ancestors() {
        let sk = skeleton();
        let js = JointSet::of(&sk).unwrap();
        assert!(!js.scored.contains(&js.reference));
        let mut a = sk.joints[js.reference].parent;
        while let Some(i) = a {
            assert!(!js.scored.contains(&i));
            a = sk.joints[i].parent;
        }
        assert!(js.scored.len() < sk.joints.len());
        assert!(js.scored.len() >= sk.joints.len() / 2);
    }

    proptest! {
        #[test]
        fn errors_vanish_under_the_motions_they_ignore(
            seed in 0u64..1000, yaw in -3.0f64..3.0, pitch in -1.5f64..1.5,
            tx in -100.0f64..100.0, ty in -100.0f64..100.0,
        ) {
            let sk = skeleton();
            let js = JointSet::of(&sk).unwrap();
            let truth = pose(seed, sk.joints.len());
            let shift = DVec3::new(tx, ty, 3.0);
            let moved: Vec<DVec3> = truth.iter().map(|p| *p + shift).collect();
            prop_assert!(js.root_relative(&truth, &moved) < 1e-9);
            let r = DMat3::from_rotation_y(yaw) * DMat3::from_rotation_x(pitch);
            let turned: Vec<DVec3> = truth.iter().map(|p| r * *p + shift).collect();
            prop_assert!(js.procrustes(&truth, &turned) < 1e-6);
            // Turning is not ignored by the root-relative error.
            if yaw.abs() > 0.3 {
                prop_assert!(js.root_relative(&truth, &turned) > 1.0);
            }
        }

        #[test]
        fn procrustes_matches_a_brute_force_search_over_turns(seed in 0u64..200) {
            // Among rotations about the up axis (plus the best translation),
            // none beats the Kabsch alignment in squared error.
            let sk = skeleton();
            let js = JointSet::of(&sk).unwrap();
            let truth = pose(seed, sk.joints.len());
            let got = pose(seed + 7, sk.joints.len());
            let sq = |rot: DMat3, cg: DVec3, ct: DVec3| -> f64 {
                js.scored.iter().map(|&j| (rot * (got[j] - cg) + ct - truth[j]).length_squared()).sum()
            };
            let (rot, cg, ct) = kabsch(&js.scored, &truth, &got);
            let best = sq(rot, cg, ct);
            for k in 0..360 {
                let r = DMat3::from_rotation_y((k as f64).to_radians());
                prop_assert!(best <= sq(r, cg, ct) + 1e-6);
            }
            prop_assert!((rot.determinant() - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn calibration_of_a_perfect_and_a_hedging_answer() {
        let mut c = Calibration::default();
        c.add(&[1.0, 0.0, 0.0], Some(0));
        c.add(&[0.0, 0.0, 1.0], None);
        assert_eq!(c.brier(), 0.0);
        assert_eq!(c.expected_error(), 0.0);
        assert_eq!(c.bin_right[CALIBRATION_BINS - 1], 2);
        // Half on the truth, half on another: (0.5^2 + 0.5^2) = 0.5.
        let mut h = Calibration::default();
        h.add(&[0.5, 0.5, 0.0], Some(1));
        assert!((h.brier() - 0.5).abs() < 1e-12);
        // Its answer (the first of the tie) is wrong at probability 0.5.
        assert_eq!(h.bin_frames[5], 1);
        assert_eq!(h.bin_right[5], 0);
        assert!((h.expected_error() - 0.5).abs() < 1e-12);
        h.merge(&c);
        assert_eq!(h.frames, 3);
        h.add(&[], Some(0));
        assert_eq!(h.frames, 3);
    }

    #[test]
    fn confusion_counts_and_merges() {
        let names = vec!["a".to_string(), "b".to_string()];
        let mut c = Confusion::new(&names);
        c.add("a", Some(0));
        c.add("a", Some(1));
        c.add("b", Some(1));
        c.add("kick", None);
        c.add("kick", Some(0));
        assert_eq!(c.total(), 5);
        // Right: a as a, b as b, and kick (no primitive) as nothing.
        assert_eq!(c.correct(), 3);
        assert_eq!(c.counts[2], vec![1, 0, 1]);
        let mut d = Confusion::new(&names);
        d.add("b", Some(0));
        d.merge(&c);
        assert_eq!(d.truth, vec!["b", "a", "kick"]);
        assert_eq!(d.total(), 6);
        assert_eq!(d.correct(), 3);
    }

    #[test]
    fn majority_ignores_none_and_breaks_ties_low() {
        assert_eq!(majority([None, Some(2), Some(1), Some(2), None]), Some(2));
        assert_eq!(majority([Some(3), Some(1)]), Some(1));
        assert_eq!(majority([None, None]), None);
        assert_eq!(majority(std::iter::empty()), None);
        assert_eq!(most_frequent(&[0, 2, 2]), Some(1));
        assert_eq!(most_frequent(&[0, 0]), None);
    }
}
