//! Turning: how fast the tracked figure turns about the vertical.
//!
//! The primitives leave the root's heading out (a walk that turns left and
//! one straight on pass through the same limb poses), so the pose cannot
//! tell a turn from a walk. Each trajectory keeps how far its take turned
//! over it ([`crate::primitives::Provenance::trajectory_turns`]); the
//! tracker measures the same of the tracked pose over the last
//! [`TURN_WINDOW_S`] and the motion model compares the two rates
//! ([`super::phase`]).

use std::collections::VecDeque;

/// Seconds the turn rate is measured over: about one gait cycle, so that
/// the hips' swing from step to step cancels, and short enough to follow a
/// turn of a second or two.
pub const TURN_WINDOW_S: f64 = 1.0;

/// The tracked heading over the last [`TURN_WINDOW_S`], unwrapped.
#[derive(Debug, Clone)]
pub struct Turning {
    /// Frames the window spans (it holds one more heading).
    frames: usize,
    fps: f64,
    headings: VecDeque<f64>,
}

impl Turning {
    /// A measure for a sequence of `fps` frames a second.
    pub fn new(fps: f64) -> Turning {
        let frames = ((TURN_WINDOW_S * fps).round() as usize).max(2);
        Turning {
            frames,
            fps,
            headings: VecDeque::with_capacity(frames + 2),
        }
    }

    /// Forgets every heading (the person left the image).
    pub fn reset(&mut self) {
        self.headings.clear();
    }

    /// Adds a frame's heading (radians about the vertical) and returns the
    /// rate of turn over the window (radians a second, the heading's own
    /// sense): NaN until half the window has been seen.
    pub fn push(&mut self, heading: f64) -> f64 {
        if !heading.is_finite() {
            self.reset();
            return f64::NAN;
        }
        let unwrapped = match self.headings.back() {
            Some(&last) => last + crate::math::wrap_angle(heading - last),
            None => heading,
        };
        self.headings.push_back(unwrapped);
        if self.headings.len() > self.frames + 1 {
            self.headings.pop_front();
        }
        let n = self.headings.len();
        if 2 * (n - 1) < self.frames {
            return f64::NAN;
        }
        let (first, last) = (self.headings[0], self.headings[n - 1]);
        (last - first) * self.fps / (n - 1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn a_steady_turn_through_the_half_turn_reads_its_rate() {
        let mut t = Turning::new(30.0);
        let rate = 1.2; // radians a second
        let mut last = f64::NAN;
        for i in 0..90 {
            let h = crate::math::wrap_angle(3.0 + rate * i as f64 / 30.0);
            last = t.push(h);
            if i < 15 {
                assert!(last.is_nan(), "frame {i}: {last}");
            } else {
                assert!((last - rate).abs() < 1e-9, "frame {i}: {last}");
            }
        }
        assert!((last - rate).abs() < 1e-9);
        // Turning the other way, seen only over the window.
        for i in 0..30 {
            last = t.push(crate::math::wrap_angle(-PI + 0.5 - 0.6 * i as f64 / 30.0));
        }
        assert!(last.is_finite());
    }

    #[test]
    fn a_sway_that_comes_back_is_no_turn_and_a_gap_starts_afresh() {
        let mut t = Turning::new(30.0);
        let mut last = f64::NAN;
        for i in 0..=60 {
            last = t.push(0.2 * (2.0 * PI * i as f64 / 30.0).sin());
        }
        assert!(last.abs() < 1e-9, "{last}");
        assert!(t.push(f64::NAN).is_nan());
        assert!(t.push(0.0).is_nan());
    }
}
