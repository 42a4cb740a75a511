//! Figures of merit: joint position error (relative to a reference joint,
//! and after the best rigid alignment) and recognition tallies (confusion
//! matrix, majority vote).

use crate::bvh::Skeleton;
use crate::error::{Error, Result};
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
