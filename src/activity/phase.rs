//! Method (c), recognition by the motion: a hidden Markov model over
//! (primitive, phase), observed through the tracked 3-D pose.
//!
//! A wave and a raise of the same arm pass through the same poses; what
//! tells them apart is how the pose moves over time. Every trajectory a
//! primitive was learned from is a chain of states, resampled so that at the
//! take's own pace the motion advances [`PhaseConfig::states_per_frame`]
//! states a frame. Each frame a state moves forward by a uniformly drawn
//! number of states, covering speeds from [`PhaseConfig::speed_min`] to
//! [`PhaseConfig::speed_max`] times the learned one, so the model can neither
//! stand still nor run back: a wave explained by a raise's chain has to
//! climb, hold and lower at the raise's pace, and swinging cannot be
//! matched by going back and forth along it. At the end of a trajectory the
//! motion goes on where its take went on: after a lead-in (the arm going up
//! before waving) come cycles; after a cycle, another cycle or the lead-out;
//! after a lead-out or a whole take, a new lead-in or take. With probability
//! [`PhaseConfig::switch_prob`] a frame switches to any other model.
//!
//! The observation is the tracked pose itself, unplaced (root at the rest
//! position, facing as the primitives' decoded poses do): every joint's
//! position relative to the heading joint, compared with each state's by
//! their mean squared joint distance `d2`, with likelihood
//! `exp(-d2 / (2 sd^2))` for `sd` = [`PhaseConfig::pose_sd`] times the
//! figure's height. The joint path does not depend on the camera.
//!
//! A second observation is the silhouette's **rhythm** ([`super::rhythm`]):
//! whether it has been moving back and forth over the last seconds. A
//! primitive whose takes were cut into cycles (a wave) expects it; one
//! learned whole (a raise) does not. A rhythmic frame raises the cyclic
//! primitives (and unknown, so that rhythm alone never leaves the
//! vocabulary) by [`PhaseConfig::rhythm_gain`]; a frame without rhythm
//! lowers the cyclic ones by [`PhaseConfig::rhythm_penalty`]. This is what
//! tells a wave from a raise when the swing is too small for the pose to
//! show, as an older performer's is.
//!
//! A third observation is the silhouette's
//! **laterality** ([`super::laterality`]): on which of the person's sides it changed over
//! the last seconds, as a balance from -1 (all on one side) to 1 (all on the
//! other). Each take a primitive was learned from has a balance of its
//! own: by default that of its joints' motion (how far each side's joints
//! move over its states), and in a tracker the balance its poses'
//! silhouettes show through the tracker's camera
//! ([`PhaseModel::set_balances`]), measured the same way as the frames'.
//! Performers differ (one moves the whole body as they raise an arm,
//! another only the arm), so a frame's balance `b` costs primitive `k`
//! [`PhaseConfig::laterality_weight`] `* (b - s b_t)^2` for `b_t` the
//! nearest of its takes' and `s` the share of it, from
//! [`LATERALITY_SHRINK`] to its inverse, that comes nearest `b` (a
//! performer's balance is weaker or stronger than a clean render's). This
//! is what tells a raise of both hands from one of a single hand when the
//! hands stay in front of the chest, where the silhouette hides them.
//!
//! A fourth observation is the **root's motion** ([`super::root_motion`]):
//! how fast the tracked figure turned about the vertical and travelled in
//! its own frame over the last second, against how fast each trajectory's
//! take did over it (its recorded turn and travel over its duration). The
//! pose leaves the root out, so this is what tells a walk that turns from
//! one straight on, a walk backward or sideways from one forward, and a run
//! from a walk. A turn rate `r` costs each state of trajectory `t`
//! [`PhaseConfig::turn_weight`] `* max(0, |r - r_t| -`
//! [`TURN_TOLERANCE`]`)^2`, a velocity `v` [`PhaseConfig::travel_weight`]
//! `* max(0, (|v - v_t| -` [`TRAVEL_SHARE`] `|v_t|) / h -`
//! [`TRAVEL_TOLERANCE`]`)^2` for the figure's height `h`; trajectories
//! without a record cost nothing.
//!
//! A fifth observation is the silhouette's **reach** ([`super::reach`]):
//! the least share of its area, over the primitives, that changed over the
//! last seconds where none of a primitive's takes change it. Unknown gains
//! [`PhaseConfig::reach_weight`] `* max(0, u -`
//! [`PhaseConfig::reach_free`]`)^2` per frame; the primitives pay nothing,
//! so reach only tells the vocabulary from what is outside it. The tracker
//! measures it only for a set none of whose primitives travel.
//!
//! A sixth is the root's **bounce** ([`super::root_motion::Rates::bounce`]):
//! how far the tracked figure's height spread over the last second. A
//! standing vocabulary fits a jump, a bend to the floor or a squat by
//! raising and sinking its figure. Unknown gains
//! [`PhaseConfig::bounce_weight`] `* max(0, b / h -`
//! [`PhaseConfig::bounce_free`]`)^2` per frame for the spread `b` and the
//! figure's height `h`; as with reach, the primitives pay nothing.
//!
//! A seventh is which way the figure **faces**
//! ([`super::root_motion::Rates::facing`], from facing the camera) against
//! which way each trajectory's take faced from its set's front (where the
//! takes of the primitives that stand faced;
//! [`crate::primitives::Provenance::trajectory_headings`]): a walk to the
//! performer's left and one forward share their poses and their travel in
//! the walker's own frame. An angle `f` costs each state of trajectory `t`
//! [`PhaseConfig::facing_weight`] `* max(0, |f - f_t| -`
//! [`FACING_TOLERANCE`]`)^2`, across the half turn; a set with no
//! standing primitive has no front, and facing is left out.
//!
//! One more state stands for **unknown**: a motion none of the primitives
//! explains. It keeps itself with the same switching probability and sees
//! every pose at the fixed distance [`PhaseConfig::unknown_distance`]: when
//! the primitives' best chains stay farther than that, unknown wins.
//!
//! [`PhaseFilter`] runs the forward recursion frame by frame (online: each
//! answer uses only frames up to now). [`smooth`] runs forward-backward over
//! a whole sequence (offline), with the forward messages kept at
//! checkpoints only, so memory grows with the sequence as its features do.
//! Both work in the linear domain, normalized every frame.

use crate::bvh::Skeleton;
use crate::error::{Error, Result};
use crate::kinematics::{Pose, forward_kinematics_into};
use crate::primitives::Primitive;

/// Writes the unplaced frame of primitive `k`'s latent point `z` into
/// `frame`, as the tracker decodes it.
pub type Decode<'a> = dyn Fn(usize, &[f64], &mut [f64]) + 'a;

/// The least share of a take's laterality balance a performer's frames
/// are expected to show, and the inverse of the largest. A take's balance
/// comes from clean renders of its poses; a performer sways, moves the
/// other arm a little, or swings wider (across the head), which all pull
/// the balance seen towards 0, and one who keeps the other side stiller
/// than the take's performer, or a hand out of the trunk's width, pushes
/// it further from 0. A frame is not charged for a balance from half to
/// twice its take's (when two primitives of the same side differ only in
/// how far from 0 their takes' balances lie, that is not what tells them
/// apart); a balance on the other side, or one that a two-hand motion
/// (balance 0) explains better than half of a one-hand take's, still
/// costs.
pub const LATERALITY_SHRINK: f64 = 0.5;

/// Radians a second of turn rate that cost nothing: a trajectory's rate is
/// its take's mean over one cycle or so (a cycle's steps swing the hips
/// either way, and its cut is not exact: straight walks' cycles read
/// -0.4 to 0.5 rad/s), and the tracked heading wavers by a few degrees.
pub const TURN_TOLERANCE: f64 = 0.3;

/// Figure heights a second of velocity that cost nothing: the tracked
/// depth wavers with the figure's scale in the image, by tens of
/// centimetres at several metres.
pub const TRAVEL_TOLERANCE: f64 = 0.2;

/// Share of a trajectory's own speed that also costs nothing: performers
/// walk and run at their own pace (an older one at half another's), so
/// what must match is the kind of travel (standing, forward, backward, a
/// run), not its speed.
pub const TRAVEL_SHARE: f64 = 0.5;

/// Parameters of the motion model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseConfig {
    /// Frames per second of the tracked sequence (the pace is learned in
    /// seconds). Default 30.
    pub fps: f64,
    /// Spread of the pose observation, as a share of the figure's height
    /// (RMS joint distance). Default 0.05 (8 cm on a 165 cm figure).
    pub pose_sd: f64,
    /// Slowest speed along a trajectory, relative to the learned one.
    /// Default 0.5.
    pub speed_min: f64,
    /// Fastest speed, relative to the learned one. Default 2.
    pub speed_max: f64,
    /// States a frame at the learned speed. Default 2, so the slowest speed
    /// still moves one state a frame.
    pub states_per_frame: usize,
    /// Probability per frame of switching to another model. Default 0.001.
    pub switch_prob: f64,
    /// RMS joint distance, as a share of the figure's height, at which the
    /// unknown state explains a pose as well as a primitive's state does;
    /// `None` leaves the unknown state out. Default 0.06.
    pub unknown_distance: Option<f64>,
    /// Silhouette fit ([`crate::tracker::Estimate::fit`]) above which the
    /// unknown state gains on the primitives: its log-likelihood rises by
    /// `(fit^2 - unknown_fit^2) / (2 fit_sd^2)`. `None`: the fit is not
    /// used. Default 0.005 (under a pixel of mean outline distance at 170
    /// pixels tall, beyond the pixels' own error).
    pub unknown_fit: Option<f64>,
    /// Spread of the fit in that term. Default 0.002.
    pub fit_sd: f64,
    /// Rhythm score ([`super::rhythm::Rhythm`]) above which a frame counts
    /// as rhythmic. Default 0.5 (half the motion repeats).
    pub rhythm_threshold: f64,
    /// Log-likelihood gained per rhythmic frame by the cyclic primitives
    /// and unknown. 0 (with a penalty of 0) leaves rhythm out. Default 2.
    pub rhythm_gain: f64,
    /// Log-likelihood lost by the cyclic primitives per frame without
    /// rhythm (once a second of motion has been seen). Default 0.6: a wave's
    /// lead-in, before the swinging starts, costs less than its swings gain.
    pub rhythm_penalty: f64,
    /// Log-likelihood lost per frame per unit of squared difference between
    /// the laterality balance seen and a primitive's (shrunk or grown as
    /// [`LATERALITY_SHRINK`] allows). 0 leaves laterality out. Default 6.
    pub laterality_weight: f64,
    /// Change of the silhouette, as a share of its area, below which its
    /// laterality is not used (too little moved to tell a side). Default
    /// 0.05.
    pub laterality_min_change: f64,
    /// Log-likelihood lost per frame per (radian a second)^2 of turn rate
    /// between the figure's and a trajectory's, beyond [`TURN_TOLERANCE`].
    /// 0 leaves turning out. Default 2.
    pub turn_weight: f64,
    /// Log-likelihood lost per frame per (figure height a second)^2 of
    /// velocity between the figure's and a trajectory's, beyond
    /// [`TRAVEL_TOLERANCE`]. 0 leaves travel out. Default 2.
    pub travel_weight: f64,
    /// Log-likelihood lost per frame per radian^2 between the way the
    /// figure faces the camera and the way a trajectory's take faced its
    /// set's front, beyond [`FACING_TOLERANCE`]. 0 leaves facing out.
    /// Default [`DEFAULT_FACING_WEIGHT`].
    pub facing_weight: f64,
    /// Log-likelihood the unknown state gains per frame per (share of the
    /// silhouette's area)^2 of change outside every primitive's reach
    /// ([`super::reach`]), beyond [`PhaseConfig::reach_free`]. 0 leaves
    /// reach out. Default 400: a tenth of the area beyond the free share
    /// gains 4 a frame.
    pub reach_weight: f64,
    /// Share of the silhouette's area a frame may change outside every
    /// primitive's reach without giving unknown anything. Default 0.06: a
    /// real silhouette's waves at 64x64 leave up to 0.09 unexplained.
    pub reach_free: f64,
    /// Log-likelihood the unknown state gains per frame per (share of the
    /// figure's height)^2 that its height spread over the last second,
    /// beyond [`PhaseConfig::bounce_free`]. 0 leaves bounce out.
    pub bounce_weight: f64,
    /// Spread of the figure's height over a second, as a share of the
    /// height, that gives unknown nothing: what the tracked placement
    /// wavers by on a figure that stands.
    pub bounce_free: f64,
}

/// Default [`PhaseConfig::facing_weight`].
pub const DEFAULT_FACING_WEIGHT: f64 = 2.0;

/// Radians between the way the figure faces and the way a trajectory's take
/// faced that cost nothing: performers stand a little turned (over the
/// Bandai takes, each trajectory of the waves and raises faces within 15
/// degrees of the set's front, of dataset 1's gestures within 20, of a bow
/// and the punches up to 41), a walker's
/// hips swing either way from step to step, and the tracked heading of a
/// small figure wavers by tens of degrees; a walk across the image faces 60
/// to 90 degrees off the front.
pub const FACING_TOLERANCE: f64 = 0.5;

/// Default [`PhaseConfig::bounce_weight`].
pub const DEFAULT_BOUNCE_WEIGHT: f64 = 4000.0;
/// Default [`PhaseConfig::bounce_free`].
pub const DEFAULT_BOUNCE_FREE: f64 = 0.05;

impl Default for PhaseConfig {
    fn default() -> Self {
        PhaseConfig {
            fps: 30.0,
            pose_sd: 0.05,
            speed_min: 0.5,
            speed_max: 2.0,
            states_per_frame: 2,
            switch_prob: 1e-3,
            unknown_distance: Some(0.06),
            unknown_fit: Some(0.005),
            fit_sd: 0.002,
            rhythm_threshold: 0.5,
            rhythm_gain: 2.0,
            rhythm_penalty: 0.6,
            laterality_weight: 6.0,
            laterality_min_change: 0.05,
            turn_weight: 2.0,
            travel_weight: 2.0,
            facing_weight: DEFAULT_FACING_WEIGHT,
            reach_weight: 400.0,
            reach_free: 0.06,
            bounce_weight: DEFAULT_BOUNCE_WEIGHT,
            bounce_free: DEFAULT_BOUNCE_FREE,
        }
    }
}

impl PhaseConfig {
    /// Checks every parameter.
    pub fn validate(&self) -> Result<()> {
        let finite_pos = |x: f64| x.is_finite() && x > 0.0;
        let checks = [
            (finite_pos(self.fps), "fps must be finite and > 0"),
            (finite_pos(self.pose_sd), "pose_sd must be finite and > 0"),
            (
                finite_pos(self.speed_min),
                "speed_min must be finite and > 0",
            ),
            (
                self.speed_max.is_finite() && self.speed_max >= self.speed_min,
                "speed_max must be finite and >= speed_min",
            ),
            (
                (1..=64).contains(&self.states_per_frame),
                "states_per_frame must be in 1..=64",
            ),
            (
                (0.0..1.0).contains(&self.switch_prob),
                "switch_prob must be in [0, 1)",
            ),
            (
                self.unknown_distance.is_none_or(finite_pos),
                "unknown_distance must be finite and > 0",
            ),
            (
                self.unknown_fit.is_none_or(finite_pos),
                "unknown_fit must be finite and > 0",
            ),
            (finite_pos(self.fit_sd), "fit_sd must be finite and > 0"),
            (
                (0.0..=1.0).contains(&self.rhythm_threshold),
                "rhythm_threshold must be in [0, 1]",
            ),
            (
                self.rhythm_gain.is_finite() && self.rhythm_gain >= 0.0,
                "rhythm_gain must be finite and >= 0",
            ),
            (
                self.rhythm_penalty.is_finite() && self.rhythm_penalty >= 0.0,
                "rhythm_penalty must be finite and >= 0",
            ),
            (
                self.laterality_weight.is_finite() && self.laterality_weight >= 0.0,
                "laterality_weight must be finite and >= 0",
            ),
            (
                (0.0..=1.0).contains(&self.laterality_min_change),
                "laterality_min_change must be in [0, 1]",
            ),
            (
                self.turn_weight.is_finite() && self.turn_weight >= 0.0,
                "turn_weight must be finite and >= 0",
            ),
            (
                self.travel_weight.is_finite() && self.travel_weight >= 0.0,
                "travel_weight must be finite and >= 0",
            ),
            (
                self.facing_weight.is_finite() && self.facing_weight >= 0.0,
                "facing_weight must be finite and >= 0",
            ),
            (
                self.reach_weight.is_finite() && self.reach_weight >= 0.0,
                "reach_weight must be finite and >= 0",
            ),
            (
                (0.0..=1.0).contains(&self.reach_free),
                "reach_free must be in [0, 1]",
            ),
            (
                self.bounce_weight.is_finite() && self.bounce_weight >= 0.0,
                "bounce_weight must be finite and >= 0",
            ),
            (
                (0.0..=1.0).contains(&self.bounce_free),
                "bounce_free must be in [0, 1]",
            ),
        ];
        match checks.iter().find(|(ok, _)| !ok) {
            Some((_, what)) => Err(Error::invalid(format!("motion model: {what}"))),
            None => Ok(()),
        }
    }
}

/// Where a trajectory sat in its take, which decides what may follow it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    /// The take's only trajectory.
    Whole,
    /// The first of several (a lead-in).
    First,
    /// Neither first nor last (a cycle).
    Middle,
    /// The last of several (a lead-out).
    Last,
}

impl Role {
    const ALL: [Role; 4] = [Role::Whole, Role::First, Role::Middle, Role::Last];

    fn index(self) -> usize {
        self as usize
    }

    /// The roles that may follow this one, given which roles exist.
    fn successors(self, has_middle: bool) -> &'static [Role] {
        match self {
            Role::First if has_middle => &[Role::Middle],
            Role::First => &[Role::Last],
            Role::Middle => &[Role::Middle, Role::Last],
            Role::Last | Role::Whole => &[Role::First, Role::Whole],
        }
    }
}

/// One primitive's chains of states.
#[derive(Debug, Clone)]
struct Chains {
    /// First state (global index) of each trajectory, and one past the last.
    bounds: Vec<usize>,
    /// Role of each trajectory.
    roles: Vec<Role>,
    /// Per role, the first states of the trajectories that may follow it.
    entries: [Vec<usize>; 4],
    /// Whether a take was cut into cycles: the motion repeats.
    cyclic: bool,
    /// The states of each take it was learned from.
    takes: Vec<std::ops::Range<usize>>,
    /// Balance of each take's motion between the two sides, as
    /// [`super::laterality::balance`] of [`Sides`].
    balances: Vec<f64>,
    /// Rate of turn of each trajectory's take over it (radians a second;
    /// NaN where the set has no record).
    turn_rates: Vec<f64>,
    /// Velocity of each trajectory's take over it in its own frame (file
    /// units a second; NaN where the set has no record).
    travel_rates: Vec<[f64; 2]>,
    /// Which way each trajectory's take faced, from its set's front
    /// (radians; NaN where the set has no record or no front).
    facings: Vec<f64>,
}

/// The skeleton's joints on either side of the body: those at least
/// 4% of the figure's height off its centre along the
/// horizontal axis of the joints' widest spread in the mean pose (across
/// the shoulders and hips). Which side is `a` has no meaning of its own;
/// the tracker finds where each side is in the image.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Sides {
    /// Joint indices on one side.
    pub a: Vec<usize>,
    /// On the other.
    pub b: Vec<usize>,
}

/// Share of the figure's height off the centre a joint must be to count on
/// a side.
const SIDE_MARGIN: f64 = 0.04;

/// The sides of the joints whose heading-relative positions are `states`
/// (`dim` values each, `3 x joints`), with `up` the up axis.
fn sides_of(states: &[f64], dim: usize, up: usize, height: f64) -> Sides {
    let joints = dim / 3;
    let n = (states.len() / dim.max(1)).max(1) as f64;
    let mut mean = vec![0.0; dim];
    for s in states.chunks_exact(dim) {
        for (m, v) in mean.iter_mut().zip(s) {
            *m += v / n;
        }
    }
    let (h0, h1) = match up {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    };
    // The principal axis of the joints' horizontal spread.
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    let c0 = (0..joints).map(|j| mean[3 * j + h0]).sum::<f64>() / joints.max(1) as f64;
    let c1 = (0..joints).map(|j| mean[3 * j + h1]).sum::<f64>() / joints.max(1) as f64;
    for j in 0..joints {
        let (x, y) = (mean[3 * j + h0] - c0, mean[3 * j + h1] - c1);
        sxx += x * x;
        sxy += x * y;
        syy += y * y;
    }
    let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let (ax, ay) = (angle.cos(), angle.sin());
    let mut sides = Sides::default();
    for j in 0..joints {
        let lateral = (mean[3 * j + h0] - c0) * ax + (mean[3 * j + h1] - c1) * ay;
        if lateral > SIDE_MARGIN * height {
            sides.a.push(j);
        } else if lateral < -SIDE_MARGIN * height {
            sides.b.push(j);
        }
    }
    sides
}

/// How far each side's joints move over `states`: the balance of the sums
/// of their positions' spreads (RMS distance from their mean).
fn motion_balance(states: &[f64], dim: usize, sides: &Sides) -> f64 {
    let n = (states.len() / dim.max(1)).max(1) as f64;
    let spread = |j: usize| {
        let mean: Vec<f64> = (0..3)
            .map(|c| states.chunks_exact(dim).map(|s| s[3 * j + c]).sum::<f64>() / n)
            .collect();
        let ss: f64 = states
            .chunks_exact(dim)
            .map(|s| {
                (0..3)
                    .map(|c| (s[3 * j + c] - mean[c]).powi(2))
                    .sum::<f64>()
            })
            .sum();
        (ss / n).sqrt()
    };
    let a: f64 = sides.a.iter().map(|&j| spread(j)).sum();
    let b: f64 = sides.b.iter().map(|&j| spread(j)).sum();
    super::laterality::balance(a, b, 0.0)
}

/// What a frame shows besides the pose, each NaN when not measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cues {
    /// How well the pose fits the silhouette
    /// ([`crate::tracker::Estimate::fit`]).
    pub fit: f64,
    /// The silhouette's rhythm score ([`super::rhythm::Rhythm::push`]).
    pub rhythm: f64,
    /// The balance of the silhouette's change between the person's sides,
    /// side `a` of [`PhaseModel::sides`] positive.
    pub laterality: f64,
    /// How fast the figure turned about the vertical over the last second
    /// ([`super::root_motion::RootMotion::push`] of [`PhaseModel::root`]).
    pub turn: f64,
    /// How fast it travelled in its own frame over the last second (file
    /// units a second), likewise.
    pub travel: [f64; 2],
    /// The least share of the silhouette's area, over the primitives, that
    /// changed outside a primitive's reach ([`super::reach::unexplained`]).
    pub unexplained: f64,
    /// How far the figure's height spread over the last second (file
    /// units), likewise.
    pub bounce: f64,
    /// Which way the figure faced over the last second, from facing the
    /// camera (radians, counter-clockwise seen from above; the circular
    /// mean of [`super::root_motion::Rates::facing`]).
    pub facing: f64,
}

impl Cues {
    /// Nothing measured but the pose.
    pub const NONE: Cues = Cues {
        fit: f64::NAN,
        rhythm: f64::NAN,
        laterality: f64::NAN,
        turn: f64::NAN,
        travel: [f64::NAN; 2],
        unexplained: f64::NAN,
        bounce: f64::NAN,
        facing: f64::NAN,
    };
}

/// The states and transitions built from a primitive set.
#[derive(Debug, Clone)]
pub struct PhaseModel {
    config: PhaseConfig,
    /// Features per state (`F` values each), state-major, in f32: the
    /// observation reads all of them every frame, and a large set's do not
    /// fit the caches, so reading them is most of a step's time.
    features: Vec<f32>,
    dim: usize,
    chains: Vec<Chains>,
    states: usize,
    /// Smallest and largest step, in states per frame.
    steps: (usize, usize),
    /// Figure height the distances are measured against (file units).
    height: f64,
    heading_joint: usize,
    up: crate::math::Axis,
    sides: Sides,
}

/// Joint positions relative to the heading joint, `3 x joints` values.
fn features_into(pose: &Pose, heading_joint: usize, out: &mut Vec<f64>) {
    out.clear();
    let o = pose.positions[heading_joint];
    for p in &pose.positions {
        out.extend_from_slice(&(*p - o).to_array());
    }
}

/// `weight * max(0, x - free)^2`, 0 when `x` is not measured (absent or
/// not finite) or the weight is 0: what unknown gains from a cue that no
/// primitive's takes show.
fn beyond_free(x: Option<f64>, weight: f64, free: f64) -> f64 {
    match x {
        Some(x) if x.is_finite() && weight > 0.0 => {
            let beyond = (x - free).max(0.0);
            weight * beyond * beyond
        }
        _ => 0.0,
    }
}

/// Squared Euclidean distance of `a` and `b` (equal lengths), summed in
/// four lanes so that the loop vectorizes: the motion model's observation
/// is this over every state's features, most of a step's cost.
#[inline]
fn squared_distance(a: &[f32], b: &[f64]) -> f64 {
    let mut lanes = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(&x, y)| (f64::from(x) - y) * (f64::from(x) - y))
        .sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            let d = f64::from(x[k]) - y[k];
            lanes[k] += d * d;
        }
    }
    (lanes[0] + lanes[2]) + (lanes[1] + lanes[3]) + tail
}

impl PhaseModel {
    /// The model of `primitives` (all on `skeleton`), whose decoded poses
    /// `decode(k, z, frame)` writes as the tracker places them.
    pub fn new(
        primitives: &[&Primitive],
        skeleton: &Skeleton,
        decode: &Decode<'_>,
        config: PhaseConfig,
    ) -> Result<PhaseModel> {
        config.validate()?;
        let first = primitives
            .first()
            .ok_or_else(|| Error::invalid("motion model: no primitives"))?;
        let heading_joint = skeleton
            .joints
            .iter()
            .position(|j| j.name == first.provenance().heading_joint)
            .unwrap_or(0);
        let up_axis = first.provenance().up;
        let up = up_axis.index();
        let mut frame = vec![0.0; skeleton.num_channels()];
        let mut pose = Pose::default();
        let mut point_features = Vec::new();
        let mut f = Vec::new();
        let mut features = Vec::new();
        let mut chains = Vec::with_capacity(primitives.len());
        let mut height: f64 = 0.0;
        let spf = config.states_per_frame as f64;
        for (k, p) in primitives.iter().enumerate() {
            let mut bounds = vec![features.len() / (3 * skeleton.joints.len()).max(1)];
            let mut roles = Vec::new();
            let mut turn_rates = Vec::new();
            let mut travel_rates = Vec::new();
            let mut facings = Vec::new();
            let takes = &p.provenance().trajectory_takes;
            let mut start = 0usize;
            for t in 0..p.num_trajectories() {
                let len = p.trajectory_len(t);
                // Decode every stored point of the trajectory once.
                point_features.clear();
                for i in start..start + len {
                    decode(k, p.point(i), &mut frame);
                    forward_kinematics_into(skeleton, &frame, &mut pose);
                    if k == 0 && i == 0 {
                        let ys = pose.positions.iter().map(|v| v.to_array()[up]);
                        let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
                            (a.min(y), b.max(y))
                        });
                        height = hi - lo;
                    }
                    features_into(&pose, heading_joint, &mut f);
                    point_features.extend_from_slice(&f);
                }
                let dim = f.len();
                // Seconds the trajectory lasted; sets without the record
                // are taken to hold 30 points a second.
                let secs = p
                    .provenance()
                    .trajectory_seconds
                    .get(t)
                    .copied()
                    .unwrap_or((len.max(2) - 1) as f64 / 30.0);
                turn_rates.push(
                    p.provenance()
                        .trajectory_turns
                        .get(t)
                        .map_or(f64::NAN, |turn| turn / secs),
                );
                travel_rates.push(
                    p.provenance()
                        .trajectory_travel
                        .get(t)
                        .map_or([f64::NAN; 2], |d| [d[0] / secs, d[1] / secs]),
                );
                facings.push(
                    p.provenance()
                        .trajectory_headings
                        .get(t)
                        .copied()
                        .unwrap_or(f64::NAN),
                );
                let n = ((secs * config.fps * spf).round() as usize + 1).clamp(3, 100_000);
                for s in 0..n {
                    let u = s as f64 * (len - 1) as f64 / (n - 1) as f64;
                    let i0 = (u.floor() as usize).min(len - 1);
                    let i1 = (i0 + 1).min(len - 1);
                    let w = u - i0 as f64;
                    let a = &point_features[i0 * dim..(i0 + 1) * dim];
                    let b = &point_features[i1 * dim..(i1 + 1) * dim];
                    features.extend(a.iter().zip(b).map(|(x, y)| x + w * (y - x)));
                }
                bounds.push(bounds[bounds.len() - 1] + n);
                let take = |t: usize| takes.get(t).copied();
                let first_of_take = t == 0 || take(t - 1) != take(t) || takes.is_empty();
                let last_of_take =
                    t + 1 == p.num_trajectories() || take(t + 1) != take(t) || takes.is_empty();
                roles.push(match (first_of_take, last_of_take) {
                    (true, true) => Role::Whole,
                    (true, false) => Role::First,
                    (false, true) => Role::Last,
                    (false, false) => Role::Middle,
                });
                start += len;
            }
            let has_middle = roles.contains(&Role::Middle);
            let entries = Role::ALL.map(|r| {
                let next = r.successors(has_middle);
                roles
                    .iter()
                    .enumerate()
                    .filter(|(_, q)| next.contains(q))
                    .map(|(t, _)| bounds[t])
                    .collect::<Vec<usize>>()
            });
            let takes = p
                .takes()
                .into_iter()
                .map(|r| bounds[r.start]..bounds[r.end])
                .collect();
            chains.push(Chains {
                bounds,
                roles,
                entries,
                cyclic: has_middle,
                takes,
                balances: Vec::new(),
                turn_rates,
                travel_rates,
                facings,
            });
        }
        // The front is where the performers who stand faced; a set none of
        // whose primitives stands has none, and facing is left out.
        let front = crate::math::circular_mean(
            primitives
                .iter()
                .zip(&chains)
                .filter(|(p, _)| !crate::tracker::travels(p))
                .flat_map(|(_, c)| c.facings.iter().copied()),
        );
        for c in &mut chains {
            for h in &mut c.facings {
                *h = crate::math::wrap_angle(*h - front);
            }
        }
        let dim = 3 * skeleton.joints.len();
        if !(height.is_finite() && height > 0.0) {
            return Err(Error::invalid(
                "motion model: the first primitive's pose has no height",
            ));
        }
        let sides = sides_of(&features, dim, up, height);
        for c in &mut chains {
            c.balances = c
                .takes
                .iter()
                .map(|r| motion_balance(&features[r.start * dim..r.end * dim], dim, &sides))
                .collect();
        }
        let lo = ((config.speed_min * spf).floor() as usize).max(1);
        let hi = ((config.speed_max * spf).ceil() as usize).max(lo);
        Ok(PhaseModel {
            config,
            states: features.len() / dim.max(1),
            features: features.iter().map(|&v| v as f32).collect(),
            dim,
            chains,
            steps: (lo, hi),
            height,
            heading_joint,
            up: up_axis,
            sides,
        })
    }

    /// The settings.
    pub fn config(&self) -> &PhaseConfig {
        &self.config
    }

    /// Changes how the unknown state scores
    /// ([`PhaseConfig::unknown_distance`], [`PhaseConfig::unknown_fit`]):
    /// the same model as one built with them, without decoding the states
    /// again.
    pub fn set_unknown(&mut self, distance: Option<f64>, fit: Option<f64>) -> Result<()> {
        let config = PhaseConfig {
            unknown_distance: distance,
            unknown_fit: fit,
            ..self.config
        };
        config.validate()?;
        self.config = config;
        Ok(())
    }

    /// The figure's height the distances are measured against (file units).
    pub fn height(&self) -> f64 {
        self.height
    }

    /// Number of primitives.
    pub fn primitives(&self) -> usize {
        self.chains.len()
    }

    /// Number of primitive states (the unknown state not counted).
    pub fn states(&self) -> usize {
        self.states
    }

    /// Values in a frame's features: the pose's, then the [`Cues`].
    pub fn feature_dim(&self) -> usize {
        self.dim + 9
    }

    /// The joints on either side of the body.
    pub fn sides(&self) -> &Sides {
        &self.sides
    }

    /// Replaces the primitives' laterality balances (per primitive, one
    /// per take it was learned from, each in [-1, 1] or NaN for none), as a
    /// camera shows them rather than as the joints move.
    pub fn set_balances(&mut self, balances: Vec<Vec<f64>>) -> Result<()> {
        let fits = balances.len() == self.chains.len()
            && balances.iter().zip(&self.chains).all(|(b, c)| {
                b.len() == c.takes.len() && b.iter().all(|x| x.is_nan() || (-1.0..=1.0).contains(x))
            });
        if !fits {
            return Err(Error::invalid(format!(
                "motion model: laterality balances must be one per take of each of the {} primitives, each in [-1, 1] or NaN",
                self.chains.len()
            )));
        }
        for (c, b) in self.chains.iter_mut().zip(balances) {
            c.balances = b;
        }
        Ok(())
    }

    /// The primitives' laterality balances, one per take of each.
    pub fn all_balances(&self) -> Vec<Vec<f64>> {
        self.chains.iter().map(|c| c.balances.clone()).collect()
    }

    /// The laterality balance of each take primitive `k` was learned from
    /// (side `a` positive; NaN when neither side moves).
    pub fn balances(&self, k: usize) -> &[f64] {
        self.chains.get(k).map_or(&[], |c| &c.balances)
    }

    /// The laterality cost of balance `b` to primitive `k`, before the
    /// weight: the squared difference to the nearest of its takes', each
    /// shrunk towards 0 or grown by as much as [`LATERALITY_SHRINK`] allows
    /// if that brings it nearer; 0 when none has one.
    fn laterality_cost(&self, k: usize, b: f64) -> f64 {
        self.chains[k]
            .balances
            .iter()
            .filter(|x| x.is_finite())
            .map(|&x| {
                let keep = if x != 0.0 {
                    (b / x).clamp(LATERALITY_SHRINK, 1.0 / LATERALITY_SHRINK)
                } else {
                    1.0
                };
                (b - keep * x).powi(2)
            })
            .reduce(f64::min)
            .unwrap_or(0.0)
    }

    /// The figure's heading in `pose` (placed, radians about the
    /// primitives' up axis) and where it is: its heading joint's, as the
    /// trajectories' turns and travel were measured.
    pub fn root(&self, pose: &Pose) -> (f64, glam::DVec3) {
        match (
            pose.rotations.get(self.heading_joint),
            pose.positions.get(self.heading_joint),
        ) {
            (Some(r), Some(p)) => (crate::math::heading(*r, self.up), *p),
            _ => (f64::NAN, glam::DVec3::NAN),
        }
    }

    /// Whether primitive `k` is cyclic (its takes were cut into cycles).
    pub fn is_cyclic(&self, k: usize) -> bool {
        self.chains.get(k).is_some_and(|c| c.cyclic)
    }

    /// The features of a frame: `pose` (a pose of the primitives' skeleton,
    /// unplaced) and what else was measured.
    pub fn features(&self, pose: &Pose, cues: Cues, out: &mut Vec<f64>) {
        features_into(pose, self.heading_joint, out);
        out.push(cues.fit);
        out.push(cues.rhythm);
        out.push(cues.laterality);
        out.push(cues.turn);
        out.extend_from_slice(&cues.travel);
        out.push(cues.unexplained);
        out.push(cues.bounce);
        out.push(cues.facing);
    }

    /// Log-likelihood the unknown state gains from the change outside
    /// every primitive's reach; 0 when not measured or left out.
    fn reach_term(&self, unexplained: Option<f64>) -> f64 {
        beyond_free(
            unexplained,
            self.config.reach_weight,
            self.config.reach_free,
        )
    }

    /// Log-likelihood the unknown state gains from the figure's height
    /// spreading over the last second; 0 when not measured or left out.
    fn bounce_term(&self, bounce: Option<f64>) -> f64 {
        let share = bounce.map(|b| b / self.height);
        beyond_free(share, self.config.bounce_weight, self.config.bounce_free)
    }

    /// Log-likelihood terms of a laterality balance, per primitive, into
    /// `out`; empty when there is none or it is left out.
    fn laterality_terms(&self, balance: Option<f64>, out: &mut Vec<f64>) {
        out.clear();
        let w = self.config.laterality_weight;
        if let Some(b) = balance.filter(|b| b.is_finite() && w > 0.0) {
            out.extend((0..self.chains.len()).map(|k| -w * self.laterality_cost(k, b)));
        }
    }

    /// Log-likelihood terms of a rhythm score: (cyclic primitives,
    /// unknown); the others get 0.
    fn rhythm_terms(&self, rhythm: Option<f64>) -> (f64, f64) {
        let c = &self.config;
        match rhythm {
            Some(r) if r.is_finite() && r > c.rhythm_threshold => (c.rhythm_gain, c.rhythm_gain),
            Some(r) if r.is_finite() => (-c.rhythm_penalty, 0.0),
            _ => (0.0, 0.0),
        }
    }

    fn has_unknown(&self) -> bool {
        self.config.unknown_distance.is_some()
    }

    /// Entries of a message: the states, then the unknown state if any.
    fn len(&self) -> usize {
        self.states + self.has_unknown() as usize
    }

    /// Models a switch may go to (primitives and unknown).
    fn models(&self) -> usize {
        self.chains.len() + self.has_unknown() as usize
    }

    fn uniform(&self) -> Vec<f64> {
        let mut m = vec![0.0; self.len()];
        let per_model = 1.0 / self.models() as f64;
        for c in &self.chains {
            let (b, e) = (c.bounds[0], c.bounds[c.bounds.len() - 1]);
            m[b..e].fill(per_model / (e - b) as f64);
        }
        if self.has_unknown() {
            m[self.states] = per_model;
        }
        m
    }

    /// Observation likelihoods of `x`, scaled so the largest is 1.
    fn observe(&self, x: &[f64], out: &mut Vec<f64>) {
        out.clear();
        let (pose, rest) = x.split_at(self.dim.min(x.len()));
        let fit = &rest[..rest.len().min(1)];
        let (cyclic, mut unknown) = self.rhythm_terms(rest.get(1).copied());
        let mut sides = Vec::new();
        self.laterality_terms(rest.get(2).copied(), &mut sides);
        let turn = rest
            .get(3)
            .copied()
            .filter(|r| r.is_finite() && self.config.turn_weight > 0.0);
        let travel = match (rest.get(4), rest.get(5)) {
            (Some(&a), Some(&b))
                if a.is_finite() && b.is_finite() && self.config.travel_weight > 0.0 =>
            {
                Some([a, b])
            }
            _ => None,
        };
        let facing = rest
            .get(8)
            .copied()
            .filter(|f| f.is_finite() && self.config.facing_weight > 0.0);
        let sd = self.config.pose_sd * self.height;
        let joints = (self.dim / 3).max(1) as f64;
        let scale = 1.0 / (2.0 * sd * sd * joints);
        let dim = self.dim;
        let states = self.features.len() / dim.max(1);
        out.resize(states, 0.0);
        let distances = |(o, f): (&mut [f64], &[f32])| {
            for (v, g) in o.iter_mut().zip(f.chunks_exact(dim)) {
                *v = -squared_distance(g, pose) * scale;
            }
        };
        par_chunks(out, &self.features, dim, distances);
        if cyclic != 0.0 {
            for c in self.chains.iter().filter(|c| c.cyclic) {
                let (b, e) = (c.bounds[0], c.bounds[c.bounds.len() - 1]);
                for v in &mut out[b..e] {
                    *v += cyclic;
                }
            }
        }
        for (c, t) in self.chains.iter().zip(&sides) {
            let (b, e) = (c.bounds[0], c.bounds[c.bounds.len() - 1]);
            for v in &mut out[b..e] {
                *v += t;
            }
        }
        // Change that no primitive's takes make is what unknown explains and
        // they do not. Only unknown gains: were each primitive charged its
        // own, the change an activity leaves in the window after the next
        // has begun would hold the answer on the primitive whose takes reach
        // widest.
        unknown += self.reach_term(rest.get(6).copied());
        // Likewise a figure that rises and sinks beyond the placement's own
        // wavering.
        unknown += self.bounce_term(rest.get(7).copied());
        // Unknown explains any side as well as the primitive that explains
        // it best: laterality alone never leaves the vocabulary.
        if let Some(best) = sides.iter().copied().reduce(f64::max) {
            unknown += best;
        }
        if turn.is_some() || travel.is_some() || facing.is_some() {
            let (wt, wv) = (self.config.turn_weight, self.config.travel_weight);
            let wf = self.config.facing_weight;
            let mut best = f64::NEG_INFINITY;
            for c in &self.chains {
                let rates = c.bounds.windows(2).zip(&c.turn_rates).zip(&c.travel_rates);
                for (((win, rate), velocity), faced) in rates.zip(&c.facings) {
                    let mut term = 0.0;
                    if let Some(f) = facing.filter(|_| faced.is_finite()) {
                        let off = crate::math::wrap_angle(f - faced).abs();
                        let miss = (off - FACING_TOLERANCE).max(0.0);
                        term -= wf * miss * miss;
                    }
                    if let Some(r) = turn.filter(|_| rate.is_finite()) {
                        let miss = ((r - rate).abs() - TURN_TOLERANCE).max(0.0);
                        term -= wt * miss * miss;
                    }
                    if let Some(v) = travel.filter(|_| velocity.iter().all(|x| x.is_finite())) {
                        let off = (v[0] - velocity[0]).hypot(v[1] - velocity[1]) / self.height;
                        let own = velocity[0].hypot(velocity[1]) / self.height;
                        let miss = (off - TRAVEL_TOLERANCE - TRAVEL_SHARE * own).max(0.0);
                        term -= wv * miss * miss;
                    }
                    best = best.max(term);
                    for v in &mut out[win[0]..win[1]] {
                        *v += term;
                    }
                }
            }
            // Likewise the root's motion.
            if best.is_finite() {
                unknown += best;
            }
        }
        if let Some(u) = self.config.unknown_distance {
            let mut o = unknown - (u * u) / (2.0 * self.config.pose_sd * self.config.pose_sd);
            // A pose the silhouette does not support is evidence for unknown:
            // the tracked pose always comes from some primitive, so it alone
            // cannot leave the vocabulary.
            if let (Some(&f), Some(f0)) = (fit.first(), self.config.unknown_fit)
                && f.is_finite()
            {
                let s = self.config.fit_sd;
                o += (f * f - f0 * f0) / (2.0 * s * s);
            }
            out.push(o);
        }
        let m = out.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        par_chunks::<f64, _>(out, &[], 0, |(o, _)| {
            for v in o {
                *v = (*v - m).exp();
            }
        });
    }

    /// One step of the chain, forward: `out = T^T a`.
    fn predict(&self, a: &[f64], out: &mut [f64]) {
        let (lo, hi) = self.steps;
        let w = 1.0 / (hi - lo + 1) as f64;
        let eps = self.config.switch_prob;
        let total: f64 = a.iter().sum();
        let per_model = eps * total / self.models() as f64;
        out.fill(0.0);
        for c in &self.chains {
            let mut leaving = [0.0f64; 4];
            for (t, win) in c.bounds.windows(2).enumerate() {
                let (b, e) = (win[0], win[1]);
                // out[s] gets w * a[s - d] for d in lo..=hi, s - d >= b: a
                // sliding sum over a window of the source.
                let mut acc = 0.0;
                for s in b..e {
                    if s >= b + lo {
                        acc += a[s - lo];
                    }
                    if s > b + hi {
                        acc -= a[s - hi - 1];
                    }
                    out[s] = (1.0 - eps) * w * acc;
                }
                // What steps past the end: from s, the steps d with s + d >= e.
                let mut gone = 0.0;
                for (s, &v) in a.iter().enumerate().take(e).skip(b) {
                    let past = (hi + 1).saturating_sub((e - s).max(lo));
                    gone += v * past as f64;
                }
                leaving[c.roles[t].index()] += (1.0 - eps) * w * gone;
            }
            for r in Role::ALL {
                let to = &c.entries[r.index()];
                if leaving[r.index()] > 0.0 && !to.is_empty() {
                    let share = leaving[r.index()] / to.len() as f64;
                    for &s in to {
                        out[s] += share;
                    }
                }
            }
            let (b, e) = (c.bounds[0], c.bounds[c.bounds.len() - 1]);
            let each = per_model / (e - b) as f64;
            for v in &mut out[b..e] {
                *v += each;
            }
        }
        if self.has_unknown() {
            let u = self.states;
            out[u] = (1.0 - eps) * a[u] + per_model;
        }
    }

    /// One step of the chain, backward: `out = T v`.
    fn pull(&self, v: &[f64], out: &mut [f64]) {
        let (lo, hi) = self.steps;
        let w = 1.0 / (hi - lo + 1) as f64;
        let eps = self.config.switch_prob;
        // The switch lands on each model's states evenly.
        let mut switched = 0.0;
        for c in &self.chains {
            let (b, e) = (c.bounds[0], c.bounds[c.bounds.len() - 1]);
            switched += v[b..e].iter().sum::<f64>() / (e - b) as f64;
        }
        if self.has_unknown() {
            switched += v[self.states];
        }
        let switched = eps * switched / self.models() as f64;
        for c in &self.chains {
            let entry: [f64; 4] = Role::ALL.map(|r| {
                let to = &c.entries[r.index()];
                if to.is_empty() {
                    0.0
                } else {
                    to.iter().map(|&s| v[s]).sum::<f64>() / to.len() as f64
                }
            });
            for (t, win) in c.bounds.windows(2).enumerate() {
                let (b, e) = (win[0], win[1]);
                let past_value = entry[c.roles[t].index()];
                // out[s] = w * sum_{d=lo..=hi} (v[s + d] inside, else entry).
                for s in b..e {
                    let mut acc = 0.0;
                    for d in lo..=hi {
                        acc += if s + d < e { v[s + d] } else { past_value };
                    }
                    out[s] = (1.0 - eps) * w * acc + switched;
                }
            }
        }
        if self.has_unknown() {
            let u = self.states;
            out[u] = (1.0 - eps) * v[u] + switched;
        }
    }

    /// Sums a message per primitive (and unknown), normalized to 1.
    fn posterior(&self, m: &[f64]) -> Posterior {
        let mut primitives: Vec<f64> = self
            .chains
            .iter()
            .map(|c| m[c.bounds[0]..c.bounds[c.bounds.len() - 1]].iter().sum())
            .collect();
        let mut unknown = if self.has_unknown() {
            m[self.states]
        } else {
            0.0
        };
        let total: f64 = primitives.iter().sum::<f64>() + unknown;
        if total > 0.0 && total.is_finite() {
            for p in &mut primitives {
                *p /= total;
            }
            unknown /= total;
        }
        Posterior {
            primitives,
            unknown,
        }
    }
}

/// Posterior probabilities of one frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Posterior {
    /// Per primitive.
    pub primitives: Vec<f64>,
    /// Of the unknown state (0 without one). With the primitives' it sums
    /// to 1.
    pub unknown: f64,
}

impl Posterior {
    /// The most probable primitive, `None` when unknown is more probable
    /// than every primitive (ties to the lowest index).
    pub fn decision(&self) -> Option<usize> {
        let mut best: Option<usize> = None;
        for (k, &p) in self.primitives.iter().enumerate() {
            if best.is_none_or(|b| p > self.primitives[b]) {
                best = Some(k);
            }
        }
        best.filter(|&k| self.primitives[k] >= self.unknown && self.primitives[k] > 0.0)
    }
}

/// Normalizes `m` to sum 1 (leaves it if its sum is not positive).
fn normalize(m: &mut [f64]) {
    let s: f64 = m.iter().sum();
    if s > 0.0 && s.is_finite() {
        for v in m.iter_mut() {
            *v /= s;
        }
    }
}

/// The forward recursion, one frame at a time.
#[derive(Debug, Clone)]
pub struct PhaseFilter {
    alpha: Option<Vec<f64>>,
    scratch: Vec<f64>,
    obs: Vec<f64>,
}

impl PhaseFilter {
    /// A filter with no frame seen.
    pub fn new() -> Self {
        PhaseFilter {
            alpha: None,
            scratch: Vec::new(),
            obs: Vec::new(),
        }
    }

    /// Feeds one frame's features and returns the posterior given the
    /// frames so far.
    pub fn update(&mut self, model: &PhaseModel, x: &[f64]) -> Posterior {
        let prev = self.alpha.take();
        forward_step(model, prev.as_deref(), x, &mut self.obs, &mut self.scratch);
        // The new message is in scratch; the old one's buffer becomes scratch.
        let a = std::mem::replace(&mut self.scratch, prev.unwrap_or_default());
        let p = model.posterior(&a);
        self.alpha = Some(a);
        p
    }

    /// Forgets every frame.
    pub fn clear(&mut self) {
        self.alpha = None;
    }
}

impl Default for PhaseFilter {
    fn default() -> Self {
        Self::new()
    }
}

/// Fewest states in a piece of [`par_chunks`]'s work: enough that a piece
/// costs far more than handing it to another thread.
const MIN_STATES_PER_TASK: usize = 1024;

/// Runs `f` over `out` in pieces, two per thread of the rayon pool (at
/// least [`MIN_STATES_PER_TASK`] values each, so that the threads get
/// even shares), each with the `per_state` values of `data` per value of
/// its piece (`per_state` 0: none), in parallel where the pool has several
/// threads. Each value depends on its own state alone, so the result is
/// the same however the pieces are cut and run.
fn par_chunks<T, F>(out: &mut [f64], data: &[T], per_state: usize, f: F)
where
    T: Sync,
    F: Fn((&mut [f64], &[T])) + Sync + Send,
{
    let threads = crate::parallel::threads();
    let piece = out.len().div_ceil(2 * threads).max(MIN_STATES_PER_TASK);
    #[cfg(feature = "rayon")]
    let parallel = out.len() > piece && threads > 1;
    let pieces = out.chunks_mut(piece).enumerate().map(|(i, o)| {
        let start = (i * piece * per_state).min(data.len());
        let end = (start + o.len() * per_state).min(data.len());
        (o, &data[start..end])
    });
    #[cfg(feature = "rayon")]
    if parallel {
        use rayon::prelude::*;
        pieces.collect::<Vec<_>>().into_par_iter().for_each(f);
        return;
    }
    pieces.for_each(f);
}

/// One step of the forward recursion: `out` = the message after frame
/// features `x`, from the previous message `prev` (`None`: the first frame,
/// from the uniform prior); `obs` is scratch.
fn forward_step(
    model: &PhaseModel,
    prev: Option<&[f64]>,
    x: &[f64],
    obs: &mut Vec<f64>,
    out: &mut Vec<f64>,
) {
    match prev {
        None => *out = model.uniform(),
        Some(prev) => {
            out.resize(model.len(), 0.0);
            model.predict(prev, out);
        }
    }
    model.observe(x, obs);
    for (v, o) in out.iter_mut().zip(obs.iter()) {
        *v *= o;
    }
    normalize(out);
}

/// Frames between the forward messages [`smooth`] keeps.
const CHECKPOINT: usize = 32;

/// Offline posteriors of a sequence of features (`None`: no person, which
/// starts the model afresh, as the online filter does under
/// [`super::NoPerson::Reset`]); one per frame, empty for frames with nobody.
pub fn smooth(model: &PhaseModel, frames: &[Option<&[f64]>]) -> Vec<Posterior> {
    smooth_into(model, frames, None)
}

/// [`smooth`]'s offline posteriors and, first, the online ones: what a
/// [`PhaseFilter`] cleared on every frame with nobody answers. The
/// smoother's forward pass is that filter, so it runs once for both.
pub fn smooth_with_online(
    model: &PhaseModel,
    frames: &[Option<&[f64]>],
) -> (Vec<Posterior>, Vec<Posterior>) {
    let mut online = vec![Posterior::default(); frames.len()];
    let offline = smooth_into(model, frames, Some(&mut online));
    (online, offline)
}

fn smooth_into(
    model: &PhaseModel,
    frames: &[Option<&[f64]>],
    mut online: Option<&mut [Posterior]>,
) -> Vec<Posterior> {
    let mut out = vec![Posterior::default(); frames.len()];
    let mut start = 0;
    while start < frames.len() {
        if frames[start].is_none() {
            start += 1;
            continue;
        }
        let end = (start..frames.len())
            .find(|&t| frames[t].is_none())
            .unwrap_or(frames.len());
        let run: Vec<&[f64]> = frames[start..end].iter().flatten().copied().collect();
        let forward = online.as_deref_mut().map(|o| &mut o[start..end]);
        for (t, p) in smooth_run(model, &run, forward).into_iter().enumerate() {
            out[start + t] = p;
        }
        start = end;
    }
    out
}

/// Forward-backward over frames that all show a person; with `online`, the
/// forward pass's posteriors go there.
fn smooth_run(
    model: &PhaseModel,
    frames: &[&[f64]],
    mut online: Option<&mut [Posterior]>,
) -> Vec<Posterior> {
    let n = model.len();
    let mut obs = Vec::new();
    let mut scratch = vec![0.0; n];
    // Forward, keeping every CHECKPOINT-th message.
    let mut checkpoints: Vec<Vec<f64>> = Vec::new();
    let mut a = Vec::new();
    for (t, x) in frames.iter().enumerate() {
        let prev = (t > 0).then(|| std::mem::take(&mut a));
        forward_step(model, prev.as_deref(), x, &mut obs, &mut a);
        if let Some(o) = online.as_deref_mut() {
            o[t] = model.posterior(&a);
        }
        if t % CHECKPOINT == 0 {
            checkpoints.push(a.clone());
        }
    }
    // Backward, segment by segment from the end, recomputing each segment's
    // forward messages from its checkpoint.
    let mut out = vec![Posterior::default(); frames.len()];
    let mut beta = vec![1.0; n];
    let mut segment: Vec<Vec<f64>> = Vec::with_capacity(CHECKPOINT);
    // The observations of the segment's frames after its checkpoint, kept
    // from the recomputed forward pass for the backward one: the model's
    // observation is most of a step's cost.
    let mut seen: Vec<Vec<f64>> = vec![Vec::new(); CHECKPOINT];
    for (c, cp) in checkpoints.iter().enumerate().rev() {
        let s = c * CHECKPOINT;
        let e = (s + CHECKPOINT).min(frames.len());
        segment.clear();
        segment.push(cp.clone());
        for (k, x) in frames[s + 1..e].iter().enumerate() {
            let mut next = Vec::new();
            forward_step(
                model,
                segment.last().map(|v| v.as_slice()),
                x,
                &mut obs,
                &mut next,
            );
            segment.push(next);
            std::mem::swap(&mut obs, &mut seen[k + 1]);
        }
        for t in (s..e).rev() {
            let alpha = &segment[t - s];
            let mut g: Vec<f64> = alpha.iter().zip(&beta).map(|(x, y)| x * y).collect();
            normalize(&mut g);
            out[t] = model.posterior(&g);
            if t > 0 {
                // beta_{t-1} = T (obs_t * beta_t).
                let obs = if t > s {
                    &seen[t - s]
                } else {
                    model.observe(frames[t], &mut obs);
                    &obs
                };
                for ((sv, o), b) in scratch.iter_mut().zip(obs).zip(&beta) {
                    *sv = o * b;
                }
                model.pull(&scratch, &mut beta);
                normalize(&mut beta);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests;
