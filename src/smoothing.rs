//! Offline joint tracks: each frame's tracked joints averaged with its
//! neighbours', once the sequence is there in full.
//!
//! The tracker's pose is the best particle of each frame on its own, so it
//! jitters from frame to frame by more than a person moves in a
//! thirtieth of a second. A video file is there in full (as for
//! `activity_offline`), so each frame can also see the frames after it: a
//! Gaussian of [`SMOOTHING_S`] removes most of the jitter and keeps a
//! wave's swing: a 1 Hz swing keeps 95% of its amplitude, a 2 Hz one (the
//! quickest wave in the Bandai takes) 82%.
//!
//! The average never reaches across a frame with nobody: the person may
//! come back elsewhere. Near such a frame, and at the ends, the weights of
//! the frames that are there are scaled to sum to one.
//!
//! [`JointSmoother`] takes the frames one at a time and gives each back
//! once the frames it needs have arrived, so memory stays flat in the
//! sequence's length.

use crate::error::{Error, Result};
use glam::DVec3;
use std::collections::VecDeque;

/// Standard deviation of the Gaussian over time (seconds): a frame and a
/// half at 30 frames a second.
pub const SMOOTHING_S: f64 = 0.05;

/// Kernel half-widths: frames beyond three standard deviations weigh under
/// 1.2% of the centre and are left out.
const RADIUS_SDS: f64 = 3.0;

/// Streams a sequence's joints through a centred Gaussian over time.
///
/// ```
/// use glam::DVec3;
/// use primtrack::smoothing::JointSmoother;
///
/// let mut s = JointSmoother::new(30.0)?;
/// let mut out = Vec::new();
/// for i in 0..40 {
///     let x = i as f64 + if i % 2 == 0 { 0.5 } else { -0.5 }; // a line, jittered
///     out.extend(s.push(Some(&[DVec3::new(x, 0.0, 0.0)])));
/// }
/// out.extend(s.finish());
/// assert_eq!(out.len(), 40);
/// let middle = out[20].as_ref().unwrap()[0].x;
/// assert!((middle - 20.0).abs() < 0.01, "{middle}");
/// # Ok::<(), primtrack::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct JointSmoother {
    /// Kernel weights for offsets 0..=radius.
    weights: Vec<f64>,
    /// The frames from `first` on, `None` where nobody was seen.
    window: VecDeque<Option<Vec<DVec3>>>,
    /// Index of `window[0]`.
    first: usize,
    /// Next frame to give back.
    next: usize,
    /// Frames pushed.
    pushed: usize,
}

impl JointSmoother {
    /// A smoother for `fps` frames a second, [`SMOOTHING_S`] wide.
    pub fn new(fps: f64) -> Result<JointSmoother> {
        JointSmoother::with_sd_frames(SMOOTHING_S * fps)
    }

    /// A smoother whose Gaussian has standard deviation `sd` frames; 0
    /// gives every frame back as it came.
    pub fn with_sd_frames(sd: f64) -> Result<JointSmoother> {
        if !(sd.is_finite() && sd >= 0.0) {
            return Err(Error::invalid(format!(
                "smoothing needs a finite standard deviation >= 0 frames, got {sd}"
            )));
        }
        let radius = (RADIUS_SDS * sd).floor() as usize;
        // Offset 0 weighs 1 whatever the width (0 / 0 at a width of 0).
        let weights = (0..=radius)
            .map(|d| {
                if d == 0 {
                    1.0
                } else {
                    (-0.5 * (d as f64 / sd).powi(2)).exp()
                }
            })
            .collect();
        Ok(JointSmoother {
            weights,
            window: VecDeque::with_capacity(2 * radius + 2),
            first: 0,
            next: 0,
            pushed: 0,
        })
    }

    /// Frames on either side that a frame's average reads.
    pub fn radius(&self) -> usize {
        self.weights.len() - 1
    }

    /// Adds the next frame's joints (`None`: nobody) and gives back the
    /// frame `radius` frames earlier, once there is one.
    pub fn push(&mut self, joints: Option<&[DVec3]>) -> Option<Option<Vec<DVec3>>> {
        self.window.push_back(joints.map(<[DVec3]>::to_vec));
        self.pushed += 1;
        (self.pushed > self.next + self.radius()).then(|| self.emit())
    }

    /// Gives back the frames still held, in order; the smoother then
    /// starts a new sequence.
    pub fn finish(&mut self) -> Vec<Option<Vec<DVec3>>> {
        let mut out = Vec::with_capacity(self.pushed - self.next);
        while self.next < self.pushed {
            out.push(self.emit());
        }
        self.window.clear();
        (self.first, self.next, self.pushed) = (0, 0, 0);
        out
    }

    /// Frame `next`'s average; drops the frames no later one reads.
    fn emit(&mut self) -> Option<Vec<DVec3>> {
        let t = self.next;
        let at = |i: usize| self.window[i - self.first].as_deref();
        let out = at(t).map(|centre| {
            let mut sum: Vec<DVec3> = centre.iter().map(|p| *p * self.weights[0]).collect();
            let mut total = self.weights[0];
            let mut add = |frame: Option<&[DVec3]>, w: f64| {
                // A frame with another joint count is another skeleton:
                // it breaks the run as nobody would.
                match frame {
                    Some(f) if f.len() == sum.len() => {
                        for (s, p) in sum.iter_mut().zip(f) {
                            *s += *p * w;
                        }
                        total += w;
                        true
                    }
                    _ => false,
                }
            };
            for (d, &w) in self.weights.iter().enumerate().skip(1) {
                if d > t - self.first || !add(at(t - d), w) {
                    break;
                }
            }
            for (d, &w) in self.weights.iter().enumerate().skip(1) {
                if t + d >= self.pushed || !add(at(t + d), w) {
                    break;
                }
            }
            sum.iter().map(|s| *s / total).collect()
        });
        self.next += 1;
        while self.first + self.radius() < self.next {
            self.window.pop_front();
            self.first += 1;
        }
        out
    }
}

/// Every frame of `frames` through a [`JointSmoother`] for `fps` frames a
/// second; an empty frame is one with nobody and stays empty.
pub fn smooth_joints(frames: &[Vec<DVec3>], fps: f64) -> Result<Vec<Vec<DVec3>>> {
    let mut s = JointSmoother::new(fps)?;
    let mut out = Vec::with_capacity(frames.len());
    for f in frames {
        out.extend(s.push((!f.is_empty()).then_some(f.as_slice())));
    }
    out.extend(s.finish());
    Ok(out.into_iter().map(Option::unwrap_or_default).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The same average computed directly over the whole sequence: the
    /// run of frames with people around `t`, cut to the kernel.
    fn reference(frames: &[Option<Vec<DVec3>>], sd: f64, t: usize) -> Option<Vec<DVec3>> {
        let centre = frames[t].as_ref()?;
        let r = (RADIUS_SDS * sd).floor() as usize;
        let same = |i: usize| frames[i].as_ref().is_some_and(|f| f.len() == centre.len());
        let mut lo = t;
        while lo > 0 && t - (lo - 1) <= r && same(lo - 1) {
            lo -= 1;
        }
        let mut hi = t;
        while hi + 1 < frames.len() && hi + 1 - t <= r && same(hi + 1) {
            hi += 1;
        }
        let w = |i: usize| {
            if i == t {
                1.0
            } else {
                (-0.5 * ((i as f64 - t as f64) / sd).powi(2)).exp()
            }
        };
        let total: f64 = (lo..=hi).map(w).sum();
        Some(
            (0..centre.len())
                .map(|j| {
                    (lo..=hi)
                        .map(|i| frames[i].as_ref().unwrap()[j] * w(i))
                        .sum::<DVec3>()
                        / total
                })
                .collect(),
        )
    }

    fn streamed(frames: &[Option<Vec<DVec3>>], sd: f64) -> Vec<Option<Vec<DVec3>>> {
        let mut s = JointSmoother::with_sd_frames(sd).unwrap();
        let mut out = Vec::new();
        for f in frames {
            out.extend(s.push(f.as_deref()));
        }
        out.extend(s.finish());
        out
    }

    fn arb_frames() -> impl Strategy<Value = Vec<Option<Vec<DVec3>>>> {
        let frame = prop_oneof![
            1 => Just(None),
            8 => prop::collection::vec(
                (-100.0..100.0f64, -100.0..100.0f64, -100.0..100.0f64)
                    .prop_map(|(x, y, z)| DVec3::new(x, y, z)),
                3,
            )
            .prop_map(Some),
        ];
        prop::collection::vec(frame, 0..60)
    }

    proptest! {
        #[test]
        fn streaming_matches_the_whole_sequence_average(
            frames in arb_frames(),
            sd in prop_oneof![Just(0.0), 0.2..4.0f64],
        ) {
            let got = streamed(&frames, sd);
            prop_assert_eq!(got.len(), frames.len());
            for (t, g) in got.iter().enumerate() {
                let want = reference(&frames, sd, t);
                prop_assert_eq!(g.is_some(), want.is_some(), "frame {}", t);
                if let (Some(g), Some(w)) = (g, want) {
                    for (a, b) in g.iter().zip(&w) {
                        prop_assert!((*a - *b).length() < 1e-9, "frame {}: {} vs {}", t, a, b);
                    }
                }
            }
        }

        #[test]
        fn a_straight_steady_motion_is_kept_inside_a_run(
            start in -50.0..50.0f64,
            speed in -5.0..5.0f64,
            sd in 0.5..3.0f64,
        ) {
            let frames: Vec<Option<Vec<DVec3>>> = (0..50)
                .map(|i| Some(vec![DVec3::new(start + speed * i as f64, 1.0, -2.0)]))
                .collect();
            let got = streamed(&frames, sd);
            let r = (RADIUS_SDS * sd).floor() as usize;
            // Away from the ends the kernel is whole and symmetric.
            for t in r..50 - r {
                let g = got[t].as_ref().unwrap()[0];
                let want = frames[t].as_ref().unwrap()[0];
                prop_assert!((g - want).length() < 1e-9, "frame {}: {} vs {}", t, g, want);
            }
        }
    }

    #[test]
    fn frames_on_either_side_of_a_gap_do_not_mix() {
        let at = |x: f64| Some(vec![DVec3::splat(x)]);
        let frames = vec![at(0.0), at(0.0), at(0.0), None, at(10.0), at(10.0)];
        let got = streamed(&frames, 2.0);
        assert_eq!(got[3], None);
        for (t, want) in [(0, 0.0), (1, 0.0), (2, 0.0), (4, 10.0), (5, 10.0)] {
            let g = got[t].as_ref().unwrap()[0];
            assert!((g - DVec3::splat(want)).length() < 1e-12, "frame {t}: {g}");
        }
    }

    #[test]
    fn jitter_is_removed_and_a_two_hertz_swing_mostly_kept() {
        let fps = 30.0;
        let swing = |i: usize| (2.0 * std::f64::consts::TAU * i as f64 / fps).sin();
        let frames: Vec<Vec<DVec3>> = (0..120)
            .map(|i| {
                let jitter = if i % 2 == 0 { 0.3 } else { -0.3 };
                vec![DVec3::new(swing(i) + jitter, 0.0, 0.0)]
            })
            .collect();
        let got = smooth_joints(&frames, fps).unwrap();
        let inner = 10..110;
        let err = |f: &dyn Fn(usize) -> f64| {
            inner.clone().map(|i| (f(i) - swing(i)).abs()).sum::<f64>() / inner.len() as f64
        };
        let raw = err(&|i| frames[i][0].x);
        let smoothed = err(&|i| got[i][0].x);
        assert!(smoothed < raw / 2.0, "raw {raw}, smoothed {smoothed}");
        let peak = inner.clone().map(|i| got[i][0].x).fold(0.0, f64::max);
        assert!(peak > 0.75, "peak {peak}");
    }

    #[test]
    fn a_bad_width_is_refused() {
        assert!(JointSmoother::with_sd_frames(f64::NAN).is_err());
        assert!(JointSmoother::with_sd_frames(-1.0).is_err());
        assert!(JointSmoother::new(f64::INFINITY).is_err());
    }
}
