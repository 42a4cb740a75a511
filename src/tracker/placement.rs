//! Where the body is: the root joint's world position and the heading (turn
//! about the vertical), applied to a primitive's root-free, heading-normalized
//! pose; and the search that finds them in a silhouette.
//!
//! The placement is written into the root joint's own channels (its position
//! channels, and its rotation turned by the heading), so a placed frame is an
//! ordinary BVH frame: FK of it gives the world joints, and written as BVH it
//! reads back to the same pose.
//!
//! A [`Hypothesis`] is one pose placed so and scored against a silhouette:
//! the particle filters, the placement search, the oracle's exhaustive
//! search and the overlays all place poses through it, so a latent point
//! means the same pose in each of them.

use crate::body::BodyModel;
use crate::bvh::Skeleton;
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::imgproc::Mask;
use crate::kinematics::{Pose, forward_kinematics_into};
use crate::likelihood::fast::{FastObservation, FastScorer};
use crate::math::{Axis, EulerOrder, euler_to_matrix, matrix_to_euler_near};
use crate::primitives::Primitive;
use glam::{DVec2, DVec3};

/// Root position (world units) and heading (radians about the up axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// World position of the root joint.
    pub position: DVec3,
    /// Turn about the up axis applied to the whole body (radians).
    pub heading: f64,
}

/// How placements are written into a skeleton's root channels.
#[derive(Debug, Clone)]
pub struct RootChannels {
    position: [usize; 3],
    rotation: [usize; 3],
    order: EulerOrder,
    up: Axis,
}

impl RootChannels {
    /// The vertical axis the root turns about.
    pub fn up(&self) -> Axis {
        self.up
    }

    /// The root joint of `skeleton` must have three position and three
    /// rotation channels.
    pub fn new(skeleton: &Skeleton, up: Axis) -> Result<Self> {
        let root = skeleton
            .joints
            .first()
            .ok_or_else(|| Error::invalid("skeleton has no joints"))?;
        let order = EulerOrder::from_channels(&root.channels).ok_or_else(|| {
            Error::invalid(format!(
                "root joint {} needs three rotation channels to carry the heading",
                root.name
            ))
        })?;
        let mut position = [usize::MAX; 3];
        let mut rotation = Vec::new();
        for (k, c) in root.channels.iter().enumerate() {
            if c.is_rotation() {
                rotation.push(root.first_channel + k);
            } else {
                position[c.axis()] = root.first_channel + k;
            }
        }
        if position.contains(&usize::MAX) {
            return Err(Error::invalid(format!(
                "root joint {} needs Xposition, Yposition and Zposition channels to carry the placement",
                root.name
            )));
        }
        Ok(RootChannels {
            position,
            rotation: [rotation[0], rotation[1], rotation[2]],
            order,
            up,
        })
    }

    /// The root position the frame holds.
    pub fn position(&self, frame: &[f64]) -> DVec3 {
        DVec3::new(
            frame[self.position[0]],
            frame[self.position[1]],
            frame[self.position[2]],
        )
    }

    /// Moves the root of `frame` by `by` (world units).
    pub fn translate(&self, frame: &mut [f64], by: DVec3) {
        for (c, v) in self.position.iter().zip(by.to_array()) {
            frame[*c] += v;
        }
    }

    /// Writes `placement` into `frame`: the root moves to its position and
    /// its rotation is turned by its heading about the up axis.
    pub fn apply(&self, placement: &Placement, frame: &mut [f64]) {
        let angles = self.rotation.map(|c| frame[c]);
        let m = self.up.rotation(placement.heading) * euler_to_matrix(self.order, angles);
        let e = matrix_to_euler_near(self.order, m, angles);
        for (c, v) in self.rotation.iter().zip(e) {
            frame[*c] = v;
        }
        for (c, v) in self.position.iter().zip(placement.position.to_array()) {
            frame[*c] = v;
        }
    }
}

/// Settings of the translation/scale search.
#[derive(Debug, Clone, PartialEq)]
pub struct PositioningConfig {
    /// First step of the image-plane search (pixels). Default 4.
    pub step_px: f64,
    /// First relative step of the scale (depth) search. Default 0.04.
    pub step_scale: f64,
    /// Halvings of the steps (coarse to fine). Default 3.
    pub rounds: usize,
    /// Heading search on (re)acquisition: +- this many degrees around facing
    /// the camera. Default 45.
    pub heading_range_deg: f64,
    /// Heading search step (degrees). Default 15.
    pub heading_step_deg: f64,
    /// First step of the heading refinement every frame (degrees, halved
    /// each round like the others; 0 keeps the heading found on
    /// acquisition). Default 8, about half the acquisition's step, so the
    /// first round spans its quantization.
    pub refine_heading_deg: f64,
    /// The moves tried around the best placement at each step. Default
    /// [`Neighbourhood::Cube`].
    pub neighbourhood: Neighbourhood,
    /// Log-prior lost per (log of the depth's ratio to where the figure
    /// has stood)^2, for a set none of whose primitives travel. 0 leaves
    /// the depth free.
    pub depth_prior: f64,
    /// When the last frame's pose is placed on the new frame before the
    /// particles are weighed. Default [`PrePlace::Always`].
    pub pre_place: PrePlace,
    /// Fastest turn of the heading between one frame and the next while
    /// the person stays in view (degrees per second; 0: no limit).
    /// Default [`DEFAULT_MAX_TURN_DEG_PER_S`].
    pub max_turn_deg_per_s: f64,
}

/// Default [`PositioningConfig::max_turn_deg_per_s`]: a person turns
/// about as fast as a half turn in half a second. Seen from the front, a
/// figure facing the camera fits as well facing away, its left arm then
/// the right: without a limit, on one `active` right-hand wave the search
/// turned the heading by up to 40 degrees a frame, 186 degrees in ten
/// frames, and the rest of the take was a left-hand wave.
pub const DEFAULT_MAX_TURN_DEG_PER_S: f64 = 360.0;

impl PositioningConfig {
    /// Checks the settings that have no range of their own elsewhere.
    pub fn validate(&self) -> Result<()> {
        if !(self.max_turn_deg_per_s >= 0.0 && self.max_turn_deg_per_s.is_finite()) {
            return Err(Error::invalid(format!(
                "positioning: max_turn_deg_per_s must be a finite number, 0 or more (0: no limit), got {}",
                self.max_turn_deg_per_s
            )));
        }
        Ok(())
    }
}

/// The headings a search may reach: within `max` radians of `centre`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnLimit {
    /// Heading the turn is measured from (radians).
    pub centre: f64,
    /// Largest turn either way (radians).
    pub max: f64,
}

impl TurnLimit {
    fn clamp(&self, heading: f64) -> f64 {
        heading.clamp(self.centre - self.max, self.centre + self.max)
    }
}

/// When the tracker searches the placement with the last frame's pose
/// before it weighs the particles (the search after the weighing, with the
/// new best pose, is [`crate::tracker::TrackerConfig::alternate`]).
///
/// That search fits the old pose to the new silhouette: to cover an arm
/// that rose since, it lifts and scales the whole figure, and the particles
/// weighed there are then favoured the nearer they are to the old pose.
/// The tracked arm lagged a frame behind the truth. A figure that stands
/// has not moved since the last frame's placement, so weighing there
/// removes the lag; a figure that travels or jumps has, and needs the
/// search.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PrePlace {
    /// On every frame.
    Always,
    /// On every frame for a set with a primitive whose figure travels
    /// ([`crate::tracker::TRAVEL_SPEED`]); for another set, on the frames
    /// after the tracked root bounced or travelled over the last second
    /// ([`crate::tracker::PRE_PLACE_BOUNCE`]).
    Moving,
    /// Never (with `alternate` off the search is made all the same, or the
    /// placement would never move).
    Never,
}

/// The moves the placement search tries around its best placement, in
/// steps of image translation (x, y) and scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Neighbourhood {
    /// Every combination of -1, 0 and 1 step on the three axes: 26 moves.
    Cube,
    /// One step along one axis: 6 moves. A diagonal move takes two steps.
    Axes,
}

impl Neighbourhood {
    /// The moves, as steps (x, y, scale).
    pub fn moves(self) -> &'static [(i32, i32, i32)] {
        match self {
            Neighbourhood::Cube => &CUBE,
            Neighbourhood::Axes => &AXES,
        }
    }
}

impl Default for PositioningConfig {
    fn default() -> Self {
        PositioningConfig {
            step_px: 4.0,
            step_scale: 0.04,
            rounds: 3,
            heading_range_deg: 45.0,
            heading_step_deg: 15.0,
            refine_heading_deg: 8.0,
            neighbourhood: Neighbourhood::Cube,
            depth_prior: 0.0,
            pre_place: PrePlace::Always,
            max_turn_deg_per_s: DEFAULT_MAX_TURN_DEG_PER_S,
        }
    }
}

/// Renders and scores placements of one fixed (unplaced) pose.
pub struct Positioner<'a> {
    /// The skeleton of the pose.
    pub skeleton: &'a Skeleton,
    /// The root channels.
    pub root: &'a RootChannels,
    /// The body.
    pub body: &'a BodyModel,
    /// The camera.
    pub camera: &'a Camera,
    /// The observed frame.
    pub observation: &'a FastObservation,
    /// Scratch, one per thread that scores candidates (at least one).
    pub hypotheses: &'a mut [Hypothesis],
}

impl Positioner<'_> {
    /// Log-likelihood of `unplaced` at `placement` (-inf if it cannot be
    /// scored), on every row of the image: placements are compared by
    /// shifts of a pixel or less, which rows skipped would blur.
    pub fn score(&mut self, unplaced: &[f64], placement: &Placement) -> f64 {
        self.score_rows(unplaced, placement, 1)
    }

    /// [`Positioner::score`] on every `step`-th row.
    pub(crate) fn score_rows(
        &mut self,
        unplaced: &[f64],
        placement: &Placement,
        step: usize,
    ) -> f64 {
        let h = &mut self.hypotheses[0];
        h.place_frame(self.skeleton, self.root, unplaced, placement);
        h.score_rows(self.observation, self.body, self.camera, step)
    }

    /// The log-likelihoods of `unplaced` at each of `placements`, in their
    /// order, scanning every `step`-th row: the candidates are split between
    /// the scratch hypotheses, which score their shares in parallel (feature
    /// `rayon`). Each score depends on its candidate alone, so the result is
    /// the same for any split.
    pub fn score_all(
        &mut self,
        unplaced: &[f64],
        placements: &[Placement],
        out: &mut Vec<f64>,
        step: usize,
    ) {
        self.score_each(unplaced, None, placements, out, step);
    }

    /// [`Positioner::score_all`] for placements with `centre`'s heading:
    /// the pose at `centre` is computed once and moved to each of them.
    pub fn score_moves(
        &mut self,
        unplaced: &[f64],
        centre: &Placement,
        placements: &[Placement],
        out: &mut Vec<f64>,
        step: usize,
    ) {
        let h = &mut self.hypotheses[0];
        h.place_frame(self.skeleton, self.root, unplaced, centre);
        let base = h.pose().clone();
        self.score_each(unplaced, Some((centre, &base)), placements, out, step);
    }

    fn score_each(
        &mut self,
        unplaced: &[f64],
        base: Option<(&Placement, &Pose)>,
        placements: &[Placement],
        out: &mut Vec<f64>,
        step: usize,
    ) {
        let (skeleton, root) = (self.skeleton, self.root);
        self.score_candidates(placements, out, step, |h, c| match base {
            Some((centre, pose)) if centre.heading == c.heading => {
                h.place_moved(pose, c.position - centre.position);
            }
            _ => {
                h.place_frame(skeleton, root, unplaced, c);
            }
        });
    }

    /// The log-likelihoods of `frames` (unplaced frames of the skeleton),
    /// each at `placement`, in their order, split between the scratch
    /// hypotheses as [`Positioner::score_all`] splits its placements.
    pub fn score_frames(
        &mut self,
        frames: &[Vec<f64>],
        placement: &Placement,
        out: &mut Vec<f64>,
        step: usize,
    ) {
        let (skeleton, root) = (self.skeleton, self.root);
        self.score_candidates(frames, out, step, |h, f| {
            h.place_frame(skeleton, root, f, placement);
        });
    }

    /// Scores each of `candidates`, placed on a scratch hypothesis by
    /// `place`, into `out` in their order: the candidates are split between
    /// the hypotheses, which score their shares in parallel (feature
    /// `rayon`). Each score depends on its candidate alone, so the result is
    /// the same for any split.
    fn score_candidates<C: Sync>(
        &mut self,
        candidates: &[C],
        out: &mut Vec<f64>,
        step: usize,
        place: impl Fn(&mut Hypothesis, &C) + Sync,
    ) {
        out.clear();
        out.resize(candidates.len(), f64::NEG_INFINITY);
        let share = candidates
            .len()
            .div_ceil(self.hypotheses.len().max(1))
            .max(1);
        let (body, camera, observation) = (self.body, self.camera, self.observation);
        let run = |(h, (cands, scores)): (&mut Hypothesis, (&[C], &mut [f64]))| {
            for (c, s) in cands.iter().zip(scores.iter_mut()) {
                place(h, c);
                *s = h.score_rows(observation, body, camera, step);
            }
        };
        #[cfg(feature = "rayon")]
        let several = self.hypotheses.len() > 1;
        let jobs = self
            .hypotheses
            .iter_mut()
            .zip(candidates.chunks(share).zip(out.chunks_mut(share)));
        #[cfg(feature = "rayon")]
        if several {
            use rayon::prelude::*;
            jobs.collect::<Vec<_>>().into_par_iter().for_each(run);
            return;
        }
        jobs.for_each(run);
    }

    /// Coarse-to-fine search over image translation and scale around
    /// `start`: translation moves the root parallel to the image plane,
    /// scale moves it along the viewing ray (nearer = larger). A round whose
    /// shifts are at least the observation's row step long scans at that
    /// step; the finer rounds, and so the score returned, scan every row.
    pub fn search(
        &mut self,
        unplaced: &[f64],
        start: Placement,
        cfg: &PositioningConfig,
    ) -> (Placement, f64) {
        self.search_near(unplaced, start, cfg, None, None)
    }

    /// [`Positioner::search`], choosing among placements by their
    /// log-likelihood plus `prior`'s log-prior of their depth; the score
    /// returned is the log-likelihood alone.
    pub fn search_near(
        &mut self,
        unplaced: &[f64],
        start: Placement,
        cfg: &PositioningConfig,
        prior: Option<DepthPrior>,
        turn: Option<TurnLimit>,
    ) -> (Placement, f64) {
        let camera = self.camera;
        let turned = |h: f64| turn.map_or(h, |t| t.clamp(h));
        let log_prior = |p: &Placement| match prior {
            Some(d) => d.log_prior(camera.to_camera(p.position).z),
            None => 0.0,
        };
        let coarse = self.observation.row_step();
        let rows_for = |step_px: f64| if step_px >= coarse as f64 { coarse } else { 1 };
        let mut rows = rows_for(cfg.step_px);
        let mut best = start;
        let mut best_score = self.score_rows(unplaced, &best, rows) + log_prior(&best);
        let moves = cfg.neighbourhood.moves();
        let mut cands = Vec::with_capacity(moves.len());
        let mut scores = Vec::with_capacity(moves.len());
        let right = self.camera.to_world(DVec3::X) - self.camera.to_world(DVec3::ZERO);
        let down = self.camera.to_world(DVec3::Y) - self.camera.to_world(DVec3::ZERO);
        let eye = self.camera.position();
        let f = self.camera.focal().y;
        let (mut step_px, mut step_s) = (cfg.step_px, cfg.step_scale);
        let mut step_h = cfg.refine_heading_deg.max(0.0).to_radians();
        for _ in 0..cfg.rounds {
            if rows_for(step_px) != rows {
                // Scores at two row steps do not compare.
                rows = rows_for(step_px);
                best_score = self.score_rows(unplaced, &best, rows) + log_prior(&best);
            }
            let mut improved = true;
            let mut guard = 0;
            while improved && guard < 8 {
                improved = false;
                guard += 1;
                let depth = self.camera.to_camera(best.position).z.max(1e-6);
                let world_step = step_px * depth / f;
                let centre = best;
                cands.clear();
                for &(dx, dy, ds) in moves {
                    let mut p = centre.position
                        + right * (dx as f64 * world_step)
                        + down * (dy as f64 * world_step);
                    if ds != 0 {
                        let s = 1.0 + ds as f64 * step_s;
                        p = eye + (p - eye) / s;
                    }
                    cands.push(Placement {
                        position: p,
                        heading: centre.heading,
                    });
                }
                self.score_moves(unplaced, &centre, &cands, &mut scores, rows);
                for (cand, &sc) in cands.iter().zip(&scores) {
                    let sc = sc + log_prior(cand);
                    if sc > best_score {
                        best_score = sc;
                        best = *cand;
                        improved = true;
                    }
                }
            }
            let mut turns = 0;
            while step_h > 0.0 && turns < 4 {
                turns += 1;
                let centre = best;
                cands.clear();
                cands.extend([-1.0, 1.0].map(|sign| Placement {
                    heading: turned(centre.heading + sign * step_h),
                    ..centre
                }));
                self.score_all(unplaced, &cands, &mut scores, rows);
                for (cand, &sc) in cands.iter().zip(&scores) {
                    if sc > best_score {
                        best_score = sc;
                        best = *cand;
                    }
                }
                if best == centre {
                    break;
                }
            }
            step_px /= 2.0;
            step_s /= 2.0;
            step_h /= 2.0;
        }
        if rows != 1 || prior.is_some() {
            best_score = self.score(unplaced, &best);
        }
        (best, best_score)
    }
}

/// A Gaussian prior on the log of the root's depth from the camera, around
/// where the figure has stood: a standing person's size in the image
/// does not change, though a pose that misses their arms' reach can fit
/// better nearer or farther.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthPrior {
    /// The depth the prior centres on (world units along the camera's axis).
    pub depth: f64,
    /// Log-prior lost per (log of the depth ratio)^2.
    pub weight: f64,
}

impl DepthPrior {
    /// Log-prior of a root at `depth`.
    pub fn log_prior(&self, depth: f64) -> f64 {
        let r = (depth.max(1e-9) / self.depth.max(1e-9)).ln();
        -self.weight * r * r
    }
}

/// The 3x3x3 neighbourhood's moves (x, y, scale), the centre left out.
const CUBE: [(i32, i32, i32); 26] = {
    let mut n = [(0, 0, 0); 26];
    let (mut i, mut k) = (0i32, 0usize);
    while i < 27 {
        if i != 13 {
            n[k] = (i % 3 - 1, (i / 3) % 3 - 1, i / 9 - 1);
            k += 1;
        }
        i += 1;
    }
    n
};

/// The moves along one axis.
const AXES: [(i32, i32, i32); 6] = [
    (-1, 0, 0),
    (1, 0, 0),
    (0, -1, 0),
    (0, 1, 0),
    (0, 0, -1),
    (0, 0, 1),
];

/// Centre of mass (pixels) and vertical extent of a mask's foreground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moments {
    /// Foreground pixels.
    pub area: usize,
    /// Centre of mass (pixel centres at +0.5).
    pub centre: DVec2,
    /// Rows spanned (top, bottom + 1).
    pub rows: (usize, usize),
}

/// The moments of `mask`, or `None` when it is empty.
pub fn moments(mask: &Mask) -> Option<Moments> {
    let (mut n, mut sx, mut sy) = (0usize, 0.0, 0.0);
    let (mut top, mut bottom) = (usize::MAX, 0);
    for y in 0..mask.height {
        let row = &mask.data[y * mask.width..(y + 1) * mask.width];
        let mut rn = 0usize;
        for (x, &v) in row.iter().enumerate() {
            if v != 0 {
                rn += 1;
                sx += x as f64 + 0.5;
            }
        }
        if rn > 0 {
            n += rn;
            sy += rn as f64 * (y as f64 + 0.5);
            top = top.min(y);
            bottom = y + 1;
        }
    }
    (n > 0).then(|| Moments {
        area: n,
        centre: DVec2::new(sx / n as f64, sy / n as f64),
        rows: (top, bottom),
    })
}

/// A first placement of `unplaced` for an observed silhouette with
/// `observed` moments: facing the camera (plus `heading_offset`), scaled so
/// its rendered height matches, with its centre of mass on the observed one.
/// `renderer_mask` is scratch of the camera's size.
#[allow(clippy::too_many_arguments)]
pub fn initial_placement(
    skeleton: &Skeleton,
    root: &RootChannels,
    body: &BodyModel,
    camera: &Camera,
    unplaced: &[f64],
    observed: &Moments,
    heading_offset: f64,
    renderer: &mut crate::render::Renderer,
    scratch: &mut Mask,
) -> Result<Placement> {
    let up = root.up.unit();
    let mut pose = Pose::default();
    forward_kinematics_into(skeleton, unplaced, &mut pose);
    // Face the camera: turn the model's facing direction onto the
    // horizontal direction from the subject to the camera.
    let look = camera.spec().look_at;
    let target = DVec3::from(look);
    let to_cam = camera.position() - target;
    let to_cam = to_cam - up * to_cam.dot(up);
    let facing = crate::body::facing(skeleton, &pose, up).unwrap_or(DVec3::Z);
    let heading = signed_angle(facing, to_cam, up) + heading_offset;
    // Put the model's centre at the camera's look-at point, then move it so
    // the rendered silhouette matches the observed one in height and centre.
    let mut placement = Placement {
        position: root.position(unplaced),
        heading,
    };
    for _ in 0..3 {
        let mut frame = unplaced.to_vec();
        root.apply(&placement, &mut frame);
        forward_kinematics_into(skeleton, &frame, &mut pose);
        let caps = body.capsules(&pose)?;
        let (lo, hi) = crate::body::bounds(&caps)
            .ok_or_else(|| Error::invalid("pose has no finite capsules"))?;
        let centre = (lo + hi) / 2.0;
        let rendered = match camera.project(centre) {
            Some(_) => {
                renderer.render_into(body, &pose, camera, scratch)?;
                moments(scratch)
            }
            None => None,
        };
        let Some(m) = rendered else {
            // Not in view: start over at the look-at point.
            placement.position += target - centre;
            continue;
        };
        let depth = camera.to_camera(centre).z;
        let h_m = (m.rows.1 - m.rows.0) as f64;
        let h_o = (observed.rows.1 - observed.rows.0) as f64;
        let scale = if h_o > 0.0 { h_m / h_o } else { 1.0 };
        let new_depth = depth * scale.clamp(0.2, 5.0);
        // Pixel offset of the rendered centre of mass from the projected
        // centre, scaled with the new size.
        let pc = camera.project(centre).unwrap_or(m.centre);
        let offset = (m.centre - pc) / scale.clamp(0.2, 5.0);
        let aim = observed.centre - offset;
        let ray = camera.ray(aim);
        let dir_z = camera.to_camera(camera.position() + ray).z;
        if dir_z <= 0.0 {
            break;
        }
        let new_centre = camera.position() + ray * (new_depth / dir_z);
        placement.position += new_centre - centre;
    }
    Ok(placement)
}

/// Angle (radians) turning `from` onto `to` about `up`, both projected onto
/// the plane perpendicular to `up`.
pub fn signed_angle(from: DVec3, to: DVec3, up: DVec3) -> f64 {
    let a = from - up * from.dot(up);
    let b = to - up * to.dot(up);
    if a.length() < 1e-12 || b.length() < 1e-12 {
        return 0.0;
    }
    let (a, b) = (a.normalize(), b.normalize());
    a.cross(b).dot(up).atan2(a.dot(b))
}

/// Scratch for placing and scoring hypotheses: the placed frame, its pose
/// and the scorer's buffers, kept between calls so that scoring one does
/// not allocate.
#[derive(Debug, Default, Clone)]
pub struct Hypothesis {
    scorer: FastScorer,
    frame: Vec<f64>,
    pose: Pose,
}

impl Hypothesis {
    /// Empty scratch; buffers grow on first use.
    pub fn new() -> Self {
        Self::default()
    }

    /// Poses latent point `z` of `p` at `placement`: the primitive's frame
    /// for `z` ([`Primitive::frame_from_latent`]) with its root channels set
    /// by `root`.
    pub fn place_latent(
        &mut self,
        p: &Primitive,
        root: &RootChannels,
        z: &[f64],
        placement: &Placement,
    ) -> &Pose {
        self.frame.resize(p.skeleton().num_channels(), 0.0);
        p.frame_from_latent(z, &mut self.frame);
        root.apply(placement, &mut self.frame);
        forward_kinematics_into(p.skeleton(), &self.frame, &mut self.pose);
        &self.pose
    }

    /// Poses `unplaced` (a frame of `skeleton`) at `placement`.
    pub fn place_frame(
        &mut self,
        skeleton: &Skeleton,
        root: &RootChannels,
        unplaced: &[f64],
        placement: &Placement,
    ) -> &Pose {
        self.frame.clear();
        self.frame.extend_from_slice(unplaced);
        root.apply(placement, &mut self.frame);
        forward_kinematics_into(skeleton, &self.frame, &mut self.pose);
        &self.pose
    }

    /// Poses `base` moved by `by` (world units): what
    /// [`Hypothesis::place_frame`] gives for a placement `by` away from
    /// `base`'s with the same heading, without the forward kinematics.
    pub fn place_moved(&mut self, base: &Pose, by: DVec3) -> &Pose {
        let pose = &mut self.pose;
        pose.positions.clear();
        pose.positions
            .extend(base.positions.iter().map(|&p| p + by));
        pose.rotations.clear();
        pose.rotations.extend_from_slice(&base.rotations);
        pose.end_sites.clear();
        pose.end_sites
            .extend(base.end_sites.iter().map(|e| e.map(|p| p + by)));
        &self.pose
    }

    /// The pose last placed.
    pub fn pose(&self) -> &Pose {
        &self.pose
    }

    /// The pose last placed, keeping none of the scratch.
    pub fn into_pose(self) -> Pose {
        self.pose
    }

    /// Log-likelihood of the pose last placed, `body` seen through `camera`
    /// against `observation`; minus infinity when it cannot be scored, so
    /// that a search passes over it.
    pub fn score(
        &mut self,
        observation: &FastObservation,
        body: &BodyModel,
        camera: &Camera,
    ) -> f64 {
        self.score_rows(observation, body, camera, observation.row_step())
    }

    /// [`Hypothesis::score`] on every `step`-th row of the image instead of
    /// the observation's own step.
    pub fn score_rows(
        &mut self,
        observation: &FastObservation,
        body: &BodyModel,
        camera: &Camera,
        step: usize,
    ) -> f64 {
        match self
            .scorer
            .score_rows(observation, body, &self.pose, camera, step)
        {
            Ok(s) => s.log_likelihood,
            Err(_) => f64::NEG_INFINITY,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::parametric;

    #[test]
    fn applied_placement_moves_and_turns_the_whole_body() {
        let b = parametric::take(parametric::Activity::WaveLeftHand, 0, 0.2, 1).unwrap();
        let sk = &b.skeleton;
        let root = RootChannels::new(sk, Axis::Y).unwrap();
        let base = b.motion.frame(0).to_vec();
        let p0 = crate::kinematics::forward_kinematics(sk, &base);
        let pl = Placement {
            position: DVec3::new(10.0, 90.0, -30.0),
            heading: 0.7,
        };
        let mut f = base.clone();
        root.apply(&pl, &mut f);
        let p1 = crate::kinematics::forward_kinematics(sk, &f);
        let r = Axis::Y.rotation(0.7);
        let o0 = p0.positions[0];
        for (a, b) in p0.positions.iter().zip(&p1.positions) {
            let want = pl.position + r * (*a - o0);
            assert!((want - *b).length() < 1e-9);
        }
        assert!((root.position(&f) - pl.position).length() < 1e-12);
    }

    #[test]
    fn a_moved_pose_is_the_pose_placed_there() {
        let b = parametric::take(parametric::Activity::WaveLeftHand, 0, 0.2, 1).unwrap();
        let sk = &b.skeleton;
        let root = RootChannels::new(sk, Axis::Y).unwrap();
        let frame = b.motion.frame(3).to_vec();
        let centre = Placement {
            position: DVec3::new(10.0, 90.0, -30.0),
            heading: 0.7,
        };
        let (mut at_centre, mut there, mut moved) =
            (Hypothesis::new(), Hypothesis::new(), Hypothesis::new());
        at_centre.place_frame(sk, &root, &frame, &centre);
        for by in [DVec3::new(4.0, -2.0, 0.5), DVec3::new(-30.0, 0.0, 120.0)] {
            let p = Placement {
                position: centre.position + by,
                ..centre
            };
            let want = there.place_frame(sk, &root, &frame, &p).clone();
            let got = moved.place_moved(at_centre.pose(), by);
            for (a, b) in want.positions.iter().zip(&got.positions) {
                assert!((*a - *b).length() < 1e-9);
            }
            for (a, b) in want.end_sites.iter().zip(&got.end_sites) {
                assert_eq!(a.is_some(), b.is_some());
                if let (Some(a), Some(b)) = (a, b) {
                    assert!((*a - *b).length() < 1e-9);
                }
            }
            assert_eq!(want.rotations, got.rotations);
        }
    }

    /// The standard figure's first frame where it stands, rendered through
    /// a front camera of `width` x `height`.
    struct Standing {
        skeleton: Skeleton,
        body: BodyModel,
        root: RootChannels,
        frame: Vec<f64>,
        camera: Camera,
        truth: Placement,
        observation: FastObservation,
    }

    impl Standing {
        fn positioner<'a>(&'a self, hypotheses: &'a mut [Hypothesis]) -> Positioner<'a> {
            Positioner {
                skeleton: &self.skeleton,
                root: &self.root,
                body: &self.body,
                camera: &self.camera,
                observation: &self.observation,
                hypotheses,
            }
        }
    }

    fn standing(width: usize, height: usize) -> Standing {
        let fig = crate::body::standard_figure().unwrap();
        let sk = &fig.skeleton;
        let body = BodyModel::new(sk);
        let root = RootChannels::new(sk, Axis::Y).unwrap();
        let frame = fig.motion.frame(0).to_vec();
        let subject = crate::camera::Subject {
            centre: DVec3::new(0.0, 88.0, 0.0),
            height: 175.0,
            forward: DVec3::Z,
            up: DVec3::Y,
        };
        let camera = Camera::preset(crate::camera::Preset::Front, &subject, width, height).unwrap();
        let truth = Placement {
            position: root.position(&frame),
            heading: 0.0,
        };
        let mut h = Hypothesis::new();
        h.place_frame(sk, &root, &frame, &truth);
        let observed = crate::render::Renderer::new()
            .render(&body, h.pose(), &camera)
            .unwrap();
        let observation = FastObservation::new(&observed).unwrap();
        Standing {
            skeleton: fig.skeleton.clone(),
            body,
            root,
            frame,
            camera,
            truth,
            observation,
        }
    }

    #[test]
    fn a_search_at_coarse_rows_finds_the_placement_and_scores_it_on_every_row() {
        let st = standing(320, 240);
        let Standing {
            frame,
            camera,
            truth,
            observation,
            ..
        } = &st;
        assert_eq!(observation.row_step(), 2);
        // 6 px right and 5 px down, and 3% farther.
        let depth = camera.to_camera(truth.position).z;
        let px = depth / camera.focal().y;
        let right = camera.to_world(DVec3::X) - camera.to_world(DVec3::ZERO);
        let down = camera.to_world(DVec3::Y) - camera.to_world(DVec3::ZERO);
        let shifted = truth.position + right * (6.0 * px) + down * (5.0 * px);
        let start = Placement {
            position: camera.position() + (shifted - camera.position()) * 1.03,
            heading: 0.0,
        };
        let mut hypotheses = vec![Hypothesis::new(), Hypothesis::new()];
        let mut p = st.positioner(&mut hypotheses);
        let settings = [1, 3]
            .into_iter()
            .flat_map(|rounds| [Neighbourhood::Cube, Neighbourhood::Axes].map(|n| (rounds, n)));
        for (rounds, neighbourhood) in settings {
            let cfg = PositioningConfig {
                rounds,
                neighbourhood,
                ..PositioningConfig::default()
            };
            let (found, score) = p.search(frame, start, &cfg);
            let what = format!("{rounds} rounds, {neighbourhood:?}");
            assert_eq!(score, p.score(frame, &found), "{what}");
            if rounds == 3 {
                let off = (found.position - truth.position).length() / px;
                assert!(off < 1.0, "{what}: found {off:.2} px from the truth");
            }
        }
        // A prior at the truth's depth keeps the search there; a strong one
        // 10% nearer pulls the depth toward it, and the score is still the
        // log-likelihood alone.
        let cfg = PositioningConfig::default();
        let at = |depth: f64, weight: f64| Some(DepthPrior { depth, weight });
        let (found, score) = p.search_near(frame, start, &cfg, at(depth, 20.0), None);
        assert_eq!(score, p.score(frame, &found));
        assert!((found.position - truth.position).length() / px < 1.0);
        let near = 0.9 * depth;
        let (found, score) = p.search_near(frame, start, &cfg, at(near, 1e4), None);
        assert_eq!(score, p.score(frame, &found));
        let got = camera.to_camera(found.position).z;
        assert!(
            (got / near).ln().abs() < 0.5 * (depth / near).ln(),
            "{got} {near} {depth}"
        );
        assert_eq!(at(near, 3.0).unwrap().log_prior(near), 0.0);
        let r = (depth / near).ln();
        assert!((at(near, 3.0).unwrap().log_prior(depth) + 3.0 * r * r).abs() < 1e-12);
    }

    #[test]
    fn a_turn_limit_holds_the_heading_within_it_and_only_there() {
        let st = standing(320, 240);
        let Standing { frame, truth, .. } = &st;
        let start = Placement {
            heading: 0.5,
            ..*truth
        };
        let mut hypotheses = vec![Hypothesis::new(); 2];
        let mut p = st.positioner(&mut hypotheses);
        let cfg = PositioningConfig::default();
        let (free, _) = p.search_near(frame, start, &cfg, None, None);
        assert!(free.heading.abs() < 0.2, "{}", free.heading);
        let limit = TurnLimit {
            centre: 0.5,
            max: 0.1,
        };
        let (held, _) = p.search_near(frame, start, &cfg, None, Some(limit));
        assert!((0.4..=0.6).contains(&held.heading), "{}", held.heading);
        // The limit stops the turn, not the search: it still turns as far
        // toward the truth as it may.
        assert!(held.heading < 0.45, "{}", held.heading);
        let wide = TurnLimit {
            centre: 0.5,
            max: 1.0,
        };
        let (within, _) = p.search_near(frame, start, &cfg, None, Some(wide));
        assert_eq!(within, free);
    }

    #[test]
    fn a_turn_limit_below_0_or_not_a_number_is_refused() {
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            let cfg = PositioningConfig {
                max_turn_deg_per_s: bad,
                ..PositioningConfig::default()
            };
            assert!(cfg.validate().is_err(), "{bad}");
        }
        for good in [0.0, DEFAULT_MAX_TURN_DEG_PER_S] {
            let cfg = PositioningConfig {
                max_turn_deg_per_s: good,
                ..PositioningConfig::default()
            };
            assert!(cfg.validate().is_ok(), "{good}");
        }
    }

    #[test]
    fn frames_scored_together_score_as_each_alone_whatever_the_split() {
        let st = standing(160, 120);
        let Standing {
            frame, truth: at, ..
        } = &st;
        // Each frame a different channel turned by a different amount.
        let frames: Vec<Vec<f64>> = (0..7)
            .map(|i| {
                let mut f = frame.clone();
                let c = (6 + 5 * i) % f.len();
                f[c] += 0.1 * (i + 1) as f64;
                f
            })
            .collect();
        for threads in 1..=3 {
            let mut hypotheses = vec![Hypothesis::new(); threads];
            let mut p = st.positioner(&mut hypotheses);
            let mut together = Vec::new();
            p.score_frames(&frames, at, &mut together, 2);
            let alone: Vec<f64> = frames.iter().map(|f| p.score_rows(f, at, 2)).collect();
            assert_eq!(together, alone, "{threads} hypotheses");
        }
    }

    #[test]
    fn the_cube_holds_every_move_of_a_step_and_the_axes_one_axis_each() {
        let mut all = Vec::new();
        for x in -1..=1 {
            for y in -1..=1 {
                for s in -1..=1 {
                    all.push((x, y, s));
                }
            }
        }
        let mut cube = Neighbourhood::Cube.moves().to_vec();
        cube.sort();
        all.retain(|&m| m != (0, 0, 0));
        assert_eq!(cube, all);
        let mut axes = Neighbourhood::Axes.moves().to_vec();
        axes.sort();
        let one_axis: Vec<_> = all
            .into_iter()
            .filter(|&(x, y, s)| x.abs() + y.abs() + s.abs() == 1)
            .collect();
        assert_eq!(axes, one_axis);
    }

    #[test]
    fn signed_angle_and_moments() {
        let a = signed_angle(DVec3::Z, DVec3::X, DVec3::Y);
        assert!((a - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let mut m = Mask::new(10, 10);
        assert!(moments(&m).is_none());
        m.set(2, 3, 1);
        m.set(4, 5, 1);
        let mo = moments(&m).unwrap();
        assert_eq!(mo.area, 2);
        assert_eq!(mo.rows, (3, 6));
        assert!((mo.centre - DVec2::new(3.5, 4.5)).length() < 1e-12);
    }
}
