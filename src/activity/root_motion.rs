//! Root motion: how fast the tracked figure turns about the vertical and
//! travels in its own frame, and how much it rises and sinks.
//!
//! The primitives leave the root out (a walk that turns left and one
//! straight on, or a walk forward and one backward, pass through much the
//! same limb poses), so the pose cannot tell them apart. Each trajectory
//! keeps how far its take turned and travelled over it
//! ([`crate::primitives::Provenance::trajectory_turns`],
//! [`crate::primitives::Provenance::trajectory_travel`]); the tracker
//! measures the same of the tracked pose over the last [`WINDOW_S`] and the
//! motion model compares the rates ([`super::phase`]).
//!
//! A person waving or raising an arm stands: over a second their hips keep
//! their height to a centimetre or two. One who jumps, bends to the floor
//! or squats does not, and a standing vocabulary fits them by raising and
//! sinking its figure, so the spread of the tracked height ([`Rates::bounce`])
//! tells such a motion from the vocabulary where the fitted pose cannot.

use crate::math::{Axis, in_heading_frame, wrap_angle};
use glam::DVec3;
use std::collections::VecDeque;

/// Seconds the rates are measured over: about one gait cycle, so that the
/// hips' swing from step to step cancels, and short enough to follow a
/// turn of a second or two.
pub const WINDOW_S: f64 = 1.0;

/// The rates over the window; NaN until half of it has been seen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates {
    /// Radians a second about the vertical, the heading's own sense.
    pub turn: f64,
    /// File units a second, in the figure's own frame
    /// ([`in_heading_frame`] of each frame's step).
    pub travel: [f64; 2],
    /// Standard deviation of the heading joint's height over the window
    /// (file units).
    pub bounce: f64,
    /// Which way the figure faced over the window (radians, the circular
    /// mean of the frames' facings; NaN when none was given).
    pub facing: f64,
}

impl Rates {
    /// Nothing measured.
    pub const NONE: Rates = Rates {
        turn: f64::NAN,
        travel: [f64::NAN; 2],
        bounce: f64::NAN,
        facing: f64::NAN,
    };
}

/// The tracked heading (unwrapped) and position over the last
/// [`WINDOW_S`].
#[derive(Debug, Clone)]
pub struct RootMotion {
    /// Frames the window spans (it holds one more).
    frames: usize,
    fps: f64,
    up: Axis,
    places: VecDeque<(f64, DVec3, f64)>,
}

impl RootMotion {
    /// A measure for a sequence of `fps` frames a second, `up` the
    /// vertical.
    pub fn new(fps: f64, up: Axis) -> RootMotion {
        let frames = ((WINDOW_S * fps).round() as usize).max(2);
        RootMotion {
            frames,
            fps,
            up,
            places: VecDeque::with_capacity(frames + 2),
        }
    }

    /// Forgets every frame (the person left the image).
    pub fn reset(&mut self) {
        self.places.clear();
    }

    /// Adds a frame's heading (radians about the vertical) and position of
    /// the heading joint, and which way the figure faces (radians, any
    /// reference; NaN when not known), and returns the rates over the
    /// window.
    pub fn push(&mut self, heading: f64, position: DVec3, facing: f64) -> Rates {
        if !(heading.is_finite() && position.is_finite()) {
            self.reset();
            return Rates::NONE;
        }
        let unwrapped = match self.places.back() {
            Some(&(last, _, _)) => last + wrap_angle(heading - last),
            None => heading,
        };
        self.places.push_back((unwrapped, position, facing));
        if self.places.len() > self.frames + 1 {
            self.places.pop_front();
        }
        let n = self.places.len();
        if 2 * (n - 1) < self.frames {
            return Rates::NONE;
        }
        let per_s = self.fps / (n - 1) as f64;
        let mut travel = [0.0; 2];
        for (a, b) in self.places.iter().zip(self.places.iter().skip(1)) {
            let step = in_heading_frame(b.1 - a.1, a.0, self.up);
            travel[0] += step[0] * per_s;
            travel[1] += step[1] * per_s;
        }
        let up = self.up.index();
        let mean = self.places.iter().map(|p| p.1[up]).sum::<f64>() / n as f64;
        let var = self
            .places
            .iter()
            .map(|p| (p.1[up] - mean).powi(2))
            .sum::<f64>()
            / n as f64;
        Rates {
            turn: (self.places[n - 1].0 - self.places[0].0) * per_s,
            travel,
            bounce: var.sqrt(),
            facing: crate::math::circular_mean(self.places.iter().map(|p| p.2)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn a_steady_turn_through_the_half_turn_reads_its_rate() {
        let mut t = RootMotion::new(30.0, Axis::Y);
        let rate = 1.2; // radians a second
        let mut last = Rates::NONE;
        for i in 0..90 {
            let h = wrap_angle(3.0 + rate * i as f64 / 30.0);
            last = t.push(h, DVec3::ZERO, f64::NAN);
            if i < 15 {
                assert!(last.turn.is_nan(), "frame {i}: {last:?}");
            } else {
                assert!((last.turn - rate).abs() < 1e-9, "frame {i}: {last:?}");
                assert_eq!(last.travel, [0.0, 0.0]);
                assert_eq!(last.bounce, 0.0);
            }
        }
        // Turning the other way, seen only over the window.
        for i in 0..30 {
            last = t.push(
                wrap_angle(-PI + 0.5 - 0.6 * i as f64 / 30.0),
                DVec3::ZERO,
                f64::NAN,
            );
        }
        assert!(last.turn.is_finite());
    }

    #[test]
    fn walking_forward_backward_and_sideways_read_in_the_figures_frame() {
        // A figure facing +x (heading pi/2 about y turns +z onto +x) walks
        // along +x at 120 units a second, then sideways along +z.
        for (heading, velocity, want) in [
            (PI / 2.0, DVec3::new(120.0, 0.0, 0.0), [120.0, 0.0]),
            (PI / 2.0, DVec3::new(-60.0, 0.0, 0.0), [-60.0, 0.0]),
            (PI / 2.0, DVec3::new(0.0, 5.0, 80.0), [0.0, -80.0]),
            (0.0, DVec3::new(0.0, 0.0, 120.0), [120.0, 0.0]),
        ] {
            let mut t = RootMotion::new(30.0, Axis::Y);
            let mut last = Rates::NONE;
            for i in 0..40 {
                last = t.push(heading, velocity * (i as f64 / 30.0), f64::NAN);
            }
            for (got, want) in last.travel.iter().zip(want) {
                assert!((got - want).abs() < 1e-9, "{heading} {velocity}: {last:?}");
            }
            assert_eq!(last.turn, 0.0);
        }
    }

    #[test]
    fn a_sway_that_comes_back_is_no_turn_and_a_gap_starts_afresh() {
        let mut t = RootMotion::new(30.0, Axis::Y);
        let mut last = Rates::NONE;
        for i in 0..=60 {
            let s = (2.0 * PI * i as f64 / 30.0).sin();
            last = t.push(0.2 * s, DVec3::ZERO, f64::NAN);
        }
        assert!(last.turn.abs() < 1e-9, "{last:?}");
        assert!(t.push(f64::NAN, DVec3::ZERO, f64::NAN).turn.is_nan());
        assert!(t.push(0.0, DVec3::ZERO, f64::NAN).turn.is_nan());
    }

    #[test]
    fn facing_is_the_circular_mean_over_the_window() {
        // Facings either side of the half turn average to about the half
        // turn (the window holds one more of one than of the other), not to
        // 0; frames without one are left out, and none gives NaN.
        let mut t = RootMotion::new(30.0, Axis::Y);
        let mut last = Rates::NONE;
        for i in 0..40 {
            let f = match i % 3 {
                0 => PI - 0.2,
                1 => -PI + 0.2,
                _ => f64::NAN,
            };
            last = t.push(0.0, DVec3::ZERO, f);
        }
        assert!(wrap_angle(last.facing - PI).abs() < 0.02, "{last:?}");
        let mut t = RootMotion::new(30.0, Axis::Y);
        for _ in 0..40 {
            last = t.push(0.0, DVec3::ZERO, f64::NAN);
        }
        assert!(last.facing.is_nan() && last.turn == 0.0, "{last:?}");
    }

    #[test]
    fn bounce_is_the_spread_of_the_height_over_the_window_whatever_the_travel() {
        // A jump of amplitude a at 2 Hz reads a / sqrt(2) over whole
        // periods; a walk along z at constant height reads 0; the up axis
        // is the one given.
        let a = 12.0;
        for up in [Axis::Y, Axis::Z] {
            let mut t = RootMotion::new(30.0, up);
            let mut last = Rates::NONE;
            for i in 0..=90 {
                let s = a * (2.0 * PI * 2.0 * i as f64 / 30.0).sin();
                let mut p = DVec3::new(3.0 * i as f64, 0.0, 0.0);
                p[up.index()] = 100.0 + s;
                last = t.push(0.0, p, f64::NAN);
            }
            // 31 samples span two periods and one more point, at a zero crossing.
            assert!(
                (last.bounce - a / 2f64.sqrt()).abs() < 0.02 * a,
                "{up:?}: {last:?}"
            );
        }
        let mut t = RootMotion::new(30.0, Axis::Y);
        let mut last = Rates::NONE;
        for i in 0..40 {
            last = t.push(0.4, DVec3::new(0.0, 95.0, 4.0 * i as f64), f64::NAN);
        }
        assert!(last.bounce.abs() < 1e-9, "{last:?}");
    }
}
