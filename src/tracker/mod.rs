//! The tracker: silhouettes in, 3-D pose and activity out, frame by frame.
//!
//! Per frame:
//! 1. **Positioning.** On the first frame (and when the person reappears) the
//!    silhouette's centre of mass and height place a reference pose facing the
//!    camera, refined by a heading search; on later frames the previous best
//!    pose is shifted, scaled and turned around the previous placement
//!    ([`placement::Positioner::search`]).
//! 2. **Pose.** A bank of particle filters, one per primitive, each in its
//!    primitive's latent space ([`crate::particle`]), weighs every particle by
//!    rendering its pose at the placement and scoring it against the frame
//!    ([`crate::likelihood::fast`]).
//! 3. Optionally the placement is searched again with the new best pose
//!    (alternating positioning and pose estimation within the frame).
//! 4. **Activity.** Both recognition methods of [`crate::activity`].
//!
//! The best particle over all filters gives the pose: its joint angles with
//! the placement written into the root's channels, a plain BVH frame of the
//! primitives' skeleton.
//!
//! Each primitive's trajectories start at its own heading
//! ([`crate::primitives::Provenance::start_heading`], chosen per primitive to
//! avoid gimbal lock), so decoded poses of different primitives face
//! different ways. The tracker turns every primitive's poses by its start
//! heading's difference from the first primitive's ([`Tracker::decode`]), so
//! one placement heading means the same facing for all of them; otherwise a
//! primitive that faces away renders the mirror image of the motion (a
//! right-hand raise seen from behind looks like a left-hand raise).

mod camera_search;
pub mod placement;
pub mod refine;
mod sides;

pub use camera_search::{CameraEstimate, CameraSearch, estimate_camera};
pub use placement::Hypothesis;

use crate::activity::laterality::Laterality;
use crate::activity::phase::Cues;
use crate::activity::phase::{PhaseModel, Posterior};
use crate::activity::reach;
use crate::activity::rhythm::{self, Rhythm};
use crate::activity::root_motion::RootMotion;
use crate::activity::{ActivityConfig, ActivityFrame, ActivityRecognizer, Observation};
use crate::body::BodyModel;
use crate::bvh::Skeleton;
use crate::camera::{Camera, Preset};
use crate::error::{Error, Result};
use crate::imgproc::Mask;
use crate::imgproc::morphology::Morphology;
use crate::kinematics::{Pose, forward_kinematics_into};
use crate::likelihood::fast::{FastConfig, FastObservation};
use crate::particle::motion::Manifold;
use crate::particle::{FilterBank, FilterConfig, Likelihood, ParticleFilter};
use crate::primitives::{Primitive, PrimitiveSet};
use crate::render::Renderer;
use glam::DVec3;
use placement::{Placement, Positioner, PositioningConfig, RootChannels, initial_placement};
use std::sync::Arc;

impl Manifold for Primitive {
    fn dims(&self) -> usize {
        Primitive::dims(self)
    }
    fn num_points(&self) -> usize {
        Primitive::num_points(self)
    }
    fn point(&self, i: usize) -> &[f64] {
        Primitive::point(self, i)
    }
    fn direction(&self, i: usize) -> &[f64] {
        Primitive::direction(self, i)
    }
    fn nearest(&self, z: &[f64]) -> usize {
        Primitive::nearest(self, z).0
    }
    fn step_along(&self, i: usize, steps: i64) -> usize {
        Primitive::step_along(self, i, steps)
    }
    fn progress(&self, i: usize) -> f64 {
        Primitive::progress(self, i)
    }
}

/// Mean outline distance (pixels) that [`Estimate::fit`] forgives: a
/// silhouette drawn in pixels is off by about half a pixel however right
/// the pose, which at 64 pixels tall would otherwise weigh as much as a
/// poor fit at 240.
pub const FIT_ALLOWANCE_PX: f64 = 0.5;

/// Every setting of the tracker.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackerConfig {
    /// Particle filters (particles per primitive, resampling, motion model).
    pub filter: FilterConfig,
    /// The most particles the whole bank holds: when the primitives times
    /// `filter.particles` are more, this many are shared out by the
    /// recognizer's posterior each frame; `None` (or a budget no smaller
    /// than that product) gives every primitive `filter.particles`. Default
    /// [`DEFAULT_BANK_PARTICLES`] with a floor of [`DEFAULT_PARTICLE_FLOOR`],
    /// so that up to 8 primitives keep 100 particles each and a larger
    /// vocabulary costs about as much as 8.
    pub budget: Option<ParticleBudget>,
    /// Activity recognition (both methods).
    pub activity: ActivityConfig,
    /// Translation / scale / heading search.
    pub positioning: PositioningConfig,
    /// Fast likelihood settings.
    pub likelihood: FastConfig,
    /// Search the placement again after the pose estimate of each frame.
    /// Default true.
    pub alternate: bool,
    /// A frame with fewer foreground pixels (of its largest component, with
    /// `largest_component`) counts as "no person". Default 20.
    pub min_person_pixels: usize,
    /// Track the silhouette's largest connected component only, as the
    /// video's extraction keeps by default ([`Tracker::process`]). Default
    /// true; false tracks every foreground pixel.
    pub largest_component: bool,
    /// Seed of every random draw. Default 0.
    pub seed: u64,
    /// The bending cone's spread across the trajectories
    /// ([`crate::particle::motion::BendingConeConfig::cross_scale`]) for the
    /// primitives whose figure travels ([`Primitive::travel_speed`] at
    /// least [`TRAVEL_SPEED`]); the others keep `filter.motion`'s. Default
    /// 0.5, the original's: a walker's placement carries the travel, and a
    /// wide spread over its poses lets the filters turn the walker round.
    pub travelling_cross_scale: f64,
    /// The arms of the reported pose refined off the primitive
    /// ([`refine`]).
    pub refine: refine::RefineConfig,
}

/// Figure heights per second from which a primitive travels
/// ([`TrackerConfig::travelling_cross_scale`]). Over the Bandai takes a
/// walk (forward, back, sideways, turning) covers 0.56-0.78, a run 1.8, a
/// dash 2.4 and the one kick, which steps, 0.45; the activities done
/// standing (waves, raises, bows, punches) stay under 0.06.
pub const TRAVEL_SPEED: f64 = 0.25;

/// Whether `p`'s figure travels: its takes move it [`TRAVEL_SPEED`] or
/// more (a set written before travel was recorded has none that does).
pub fn travels(p: &Primitive) -> bool {
    p.travel_speed().is_some_and(|v| v >= TRAVEL_SPEED)
}

/// Spread of the tracked root's height over the last second, as a share of
/// the figure's height, beyond which a standing set's figure counts as
/// moving ([`placement::PrePlace::Moving`]). Weighed where it stood, a
/// standing figure's root spreads by 0.6-1.0% (median over the synthetic
/// Bandai arm takes) and a Weizmann wave's by about 2%; a jumping jack's
/// by 5%, and it jumps out of the placement that it stood at.
pub const PRE_PLACE_BOUNCE: f64 = 0.035;

/// Seconds over which the depth a figure has stood at is averaged
/// ([`crate::tracker::placement::PositioningConfig::depth_prior`]).
pub const STOOD_DEPTH_S: f64 = 2.0;

/// Seconds after the figure appears that its depth stays free: the first
/// placement is a guess from the silhouette's size, and the search is
/// still converging.
pub const STOOD_DEPTH_FREE_S: f64 = 1.0;

/// Default [`ParticleBudget::total`].
pub const DEFAULT_BANK_PARTICLES: usize = 800;

/// Default [`ParticleBudget::floor`].
pub const DEFAULT_PARTICLE_FLOOR: usize = 20;

/// A particle budget for the whole bank ([`crate::particle::bank::shares`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ParticleBudget {
    /// Particles of all primitives together.
    pub total: usize,
    /// The fewest a primitive gets, so that a change of activity is still
    /// followed.
    pub floor: usize,
}

impl TrackerConfig {
    /// The moments of `mask` when it shows a person: at least
    /// `min_person_pixels` of foreground.
    pub fn person(&self, mask: &Mask) -> Option<placement::Moments> {
        placement::moments(mask).filter(|mo| mo.area >= self.min_person_pixels)
    }
}

impl ParticleBudget {
    /// Refuses a total outside 1..=[`crate::particle::MAX_PARTICLES`] (the
    /// floor is cut to a fair share of the total when the bank is split).
    pub fn validate(&self) -> Result<()> {
        if !(1..=crate::particle::MAX_PARTICLES).contains(&self.total) {
            return Err(Error::invalid(format!(
                "the bank's particle budget must be in 1..={}, got {}",
                crate::particle::MAX_PARTICLES,
                self.total
            )));
        }
        Ok(())
    }
}

impl Default for TrackerConfig {
    fn default() -> Self {
        TrackerConfig {
            filter: FilterConfig::default(),
            budget: Some(ParticleBudget {
                total: DEFAULT_BANK_PARTICLES,
                floor: DEFAULT_PARTICLE_FLOOR,
            }),
            activity: ActivityConfig::default(),
            positioning: PositioningConfig::default(),
            likelihood: FastConfig::default(),
            alternate: true,
            min_person_pixels: 20,
            largest_component: true,
            seed: 0,
            travelling_cross_scale: 0.5,
            refine: refine::RefineConfig::default(),
        }
    }
}

/// What the tracker made of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackFrame {
    /// Frame index (from 0).
    pub frame: usize,
    /// Both recognition methods' output (indices into the primitives).
    pub activity: ActivityFrame,
    /// The pose found; `None` on a frame with nobody in view.
    pub estimate: Option<Estimate>,
    /// Best log-likelihood per primitive (all minus infinity with nobody).
    pub log_likelihoods: Vec<f64>,
}

/// The tracker's pose on a frame where it saw someone.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Primitive whose filter holds the best particle.
    pub primitive: usize,
    /// Best particle's latent point.
    pub latent: Vec<f64>,
    /// The pose as a BVH frame of the primitives' skeleton (placed).
    pub channels: Vec<f64>,
    /// World joint positions (FK of `channels`).
    pub joints: Vec<DVec3>,
    /// Likelihood L = 1 / (cost + eps) of the best particle.
    pub likelihood: f64,
    /// How well the best pose fits the silhouette, whatever the image size:
    /// the chamfer cost over twice the silhouette's area (about the mean
    /// distance, in pixels, between the two outlines' pixels), less
    /// [`FIT_ALLOWANCE_PX`], divided by the silhouette's height in pixels.
    /// 0 is a fit as good as pixels allow.
    pub fit: f64,
    /// The chamfer cost over twice the silhouette's area, over the
    /// silhouette's height in pixels: the mean distance between the two
    /// outlines as a share of the figure's height, with no allowance, so
    /// that it compares across image sizes (where `likelihood` does not).
    pub outline_distance: f64,
    /// The silhouette's rhythm score ([`crate::activity::rhythm`]): near 1
    /// when its motion over the last seconds repeats, near 0 when it does
    /// not; `None` in the first second after the person appeared.
    pub rhythm: Option<f64>,
    /// The side the silhouette changed on over the laterality window
    /// ([`crate::activity::laterality`]), as the motion model sees it: -1
    /// all on the person's left, 1 all on their right, 0 even; `None` when
    /// laterality is off or the change is too small to tell a side.
    pub laterality: Option<f64>,
    /// The least share of the silhouette's area that changed, over the
    /// laterality window, outside a primitive's reach
    /// ([`crate::activity::reach`]): near 0 when some primitive's motion
    /// reaches everywhere the silhouette changed; `None` when reach is off
    /// or not yet measured.
    pub unexplained: Option<f64>,
    /// How far the figure's height spread over the last second
    /// ([`crate::activity::root_motion::Rates::bounce`]), as a share of the
    /// primitives' figure height; `None` until half a second was seen.
    pub bounce: Option<f64>,
    /// The placement used.
    pub placement: Placement,
}

/// Scores particles of one primitive at a fixed placement.
struct ParticleScorer<'a> {
    primitive: &'a Primitive,
    root: &'a RootChannels,
    /// The placement with the primitive's heading offset added.
    placement: Placement,
    body: &'a BodyModel,
    camera: &'a Camera,
    observation: &'a FastObservation,
    work: &'a mut Hypothesis,
}

impl Likelihood for ParticleScorer<'_> {
    fn log_likelihood(&mut self, z: &[f64]) -> f64 {
        self.work
            .place_latent(self.primitive, self.root, z, &self.placement);
        self.work.score(self.observation, self.body, self.camera)
    }
}

/// The tracker's state between frames.
pub struct Tracker {
    primitives: Vec<Arc<Primitive>>,
    /// Turn (radians about the up axis) that makes each primitive's decoded
    /// poses face as the first primitive's do.
    heading_offsets: Vec<f64>,
    names: Vec<String>,
    skeleton: Skeleton,
    root: RootChannels,
    body: BodyModel,
    camera: Camera,
    config: TrackerConfig,
    /// The budget shared out, when the bank would otherwise hold more.
    budget: Option<ParticleBudget>,
    bank: FilterBank<Arc<Primitive>>,
    recognizer: ActivityRecognizer,
    /// The motion model's features of every frame's pose (`None`: nobody),
    /// for the offline pass.
    history: Vec<Option<Vec<f64>>>,
    /// Per-filter scratch kept between frames.
    work: Vec<Hypothesis>,
    placement: Option<Placement>,
    /// The previous best pose, unplaced (root channels as decoded).
    previous: Option<Vec<f64>>,
    renderer: Renderer,
    scratch_mask: Mask,
    /// Labels the silhouette's components ([`TrackerConfig::largest_component`]).
    morphology: Morphology,
    frames_seen: usize,
    /// The silhouette's rhythm since the person appeared, measured at
    /// their height then (pixels).
    rhythm: Rhythm,
    rhythm_height: f64,
    grid: Vec<f64>,
    /// The silhouette's change per side over the last seconds.
    laterality: Laterality,
    /// The tracked root's turn and travel since the person appeared.
    root_motion: RootMotion,
    /// Turns the motion model's balance into one with the person's right
    /// positive ([`sides::right_sign`]).
    right_sign: f64,
    /// The way the figure faces less its heading joint's heading (radians):
    /// the rig's own turn between the two, from the first primitive's mean
    /// pose.
    facing_offset: f64,
    /// Per primitive, the cells each take reaches from each view; empty
    /// when reach is off.
    reaches: Vec<Vec<Vec<bool>>>,
    cells: Vec<f64>,
    /// Whether the depth prior applies: on, and no primitive travels.
    depth_prior_on: bool,
    /// Whether the last pose is placed before the weighing
    /// ([`placement::PrePlace`]).
    pre_place: bool,
    /// Whether the tracked root bounced or travelled over the last second
    /// ([`PRE_PLACE_BOUNCE`], [`TRAVEL_SPEED`]), so that the figure has
    /// moved since the last frame's placement; with
    /// [`placement::PrePlace::Moving`] the last pose is then placed first.
    moved: bool,
    /// The log of the root's depth where the figure has stood (an
    /// exponential average since it appeared).
    stood_depth: Option<f64>,
    /// Frames the depth has been averaged over since the figure appeared.
    stood_frames: usize,
    /// The joints [`refine::refine_arms`] turns.
    arm_joints: Vec<refine::ArmJoint>,
}

impl Tracker {
    /// A tracker for `set` seen through `camera`, with `body` covering the
    /// primitives' skeleton.
    pub fn new(
        set: PrimitiveSet,
        body: BodyModel,
        camera: Camera,
        config: TrackerConfig,
    ) -> Result<Tracker> {
        let skeleton = set
            .skeleton()
            .ok_or_else(|| Error::invalid("the primitive set is empty"))?
            .clone();
        let up = set.primitives[0].provenance().up;
        let root = RootChannels::new(&skeleton, up)?;
        let names: Vec<String> = set
            .primitives
            .iter()
            .map(|p| p.activity().to_string())
            .collect();
        let primitives: Vec<Arc<Primitive>> = set.primitives.into_iter().map(Arc::new).collect();
        let refs: Vec<&Primitive> = primitives.iter().map(|p| p.as_ref()).collect();
        let heading_offsets = heading_offsets(&refs);
        let mut motion = build_motion_model(
            &refs,
            &heading_offsets,
            &skeleton,
            &root,
            &config.activity.motion,
        )?;
        // The takes are rendered in place, so a set whose figure travels (a
        // walk, a run) would have its travel, turns and changing scale in the
        // image taken for change outside its reach: reach tells a standing
        // vocabulary from what is outside it.
        let with_reach =
            config.activity.motion.reach_weight > 0.0 && !refs.iter().any(|p| travels(p));
        let mut reaches = Vec::new();
        if config.activity.motion.laterality_weight > 0.0 || with_reach {
            let seen = sides::SeenBy {
                skeleton: &skeleton,
                root: &root,
                body: &body,
                camera: &camera,
            }
            .takes(&refs, &heading_offsets, motion.sides(), with_reach)?;
            if config.activity.motion.laterality_weight > 0.0 {
                motion.set_balances(seen.balances)?;
            }
            reaches = seen.reaches;
        }
        let right_sign = sides::right_sign(&skeleton, motion.sides());
        if let Some(b) = config.budget {
            b.validate()?;
        }
        config.refine.validate()?;
        config.positioning.validate()?;
        let budget = config
            .budget
            .filter(|b| b.total < primitives.len().saturating_mul(config.filter.particles));
        let mut travelling = config.filter;
        travelling.motion.cross_scale = config.travelling_cross_scale;
        let filters = primitives
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let filter = if travels(p) {
                    travelling
                } else {
                    config.filter
                };
                ParticleFilter::new(p.clone(), filter, config.seed, k as u64)
            })
            .collect::<Result<Vec<_>>>()?;
        let mut bank = FilterBank::from_filters(filters)?;
        share_particles(&mut bank, budget, None)?;
        bank.init_uniform();
        let recognizer = ActivityRecognizer::new(primitives.len(), config.activity)?
            .with_motion_model(Arc::new(motion))?;
        let work = vec![Hypothesis::new(); primitives.len()];
        let scratch_mask = Mask::new(camera.width(), camera.height());
        let rhythm = Rhythm::new(config.activity.motion.fps);
        let laterality = Laterality::for_fps(config.activity.motion.fps);
        let root_motion = RootMotion::new(config.activity.motion.fps, up);
        let any_travels = refs.iter().any(|p| travels(p));
        let depth_prior_on = config.positioning.depth_prior > 0.0 && !any_travels;
        let pre_place = !config.alternate
            || match config.positioning.pre_place {
                placement::PrePlace::Always => true,
                placement::PrePlace::Moving => any_travels,
                placement::PrePlace::Never => false,
            };
        let arm_joints = refine::arm_joints(&skeleton);
        let mut tracker = Tracker {
            primitives,
            heading_offsets,
            names,
            skeleton,
            root,
            body,
            camera,
            config,
            budget,
            bank,
            recognizer,
            history: Vec::new(),
            work,
            placement: None,
            previous: None,
            renderer: Renderer::new(),
            scratch_mask,
            morphology: Morphology::new(),
            frames_seen: 0,
            rhythm,
            rhythm_height: 0.0,
            grid: Vec::new(),
            laterality,
            root_motion,
            right_sign,
            facing_offset: 0.0,
            reaches,
            cells: Vec::new(),
            depth_prior_on,
            pre_place,
            moved: false,
            stood_depth: None,
            stood_frames: 0,
            arm_joints,
        };
        tracker.facing_offset = tracker.facing_offset();
        Ok(tracker)
    }

    /// The way the first primitive's mean pose faces (from its sided
    /// joints, [`crate::body::facing`]) less its heading joint's heading.
    fn facing_offset(&self) -> f64 {
        let Some(m) = self.recognizer.motion_model() else {
            return f64::NAN;
        };
        let mut frame = vec![0.0; self.skeleton.num_channels()];
        self.decode(0, &vec![0.0; self.primitives[0].dims()], &mut frame);
        let mut pose = Pose::default();
        forward_kinematics_into(&self.skeleton, &frame, &mut pose);
        let up = self.primitives[0].provenance().up.unit();
        let (heading, _) = m.root(&pose);
        crate::body::facing(&self.skeleton, &pose, up).map_or(f64::NAN, |f| {
            crate::math::wrap_angle(crate::camera::azimuth_of(f, up) - heading)
        })
    }

    /// Which way the figure placed at `at` with heading `heading` faces,
    /// from facing the camera (radians, counter-clockwise seen from above).
    fn facing_from_camera(&self, heading: f64, at: glam::DVec3) -> f64 {
        let up = self.primitives[0].provenance().up.unit();
        let toward = crate::camera::azimuth_of(self.camera.position() - at, up);
        crate::math::wrap_angle(heading + self.facing_offset - toward)
    }

    /// Activity names, in primitive order.
    pub fn activities(&self) -> &[String] {
        &self.names
    }

    /// The skeleton poses are given on.
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// Frames a second of the input, as the motion model reads it.
    pub fn fps(&self) -> f64 {
        self.config.activity.motion.fps
    }

    /// The camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The body model.
    pub fn body(&self) -> &BodyModel {
        &self.body
    }

    /// The primitives.
    pub fn primitives(&self) -> &[Arc<Primitive>] {
        &self.primitives
    }

    /// Decodes latent point `z` of primitive `k` into an unplaced frame
    /// (root at the skeleton's offset), turned to face as the first
    /// primitive's poses do; [`placement::RootChannels::apply`] then places
    /// it. `frame` must hold the skeleton's channel count.
    pub fn decode(&self, k: usize, z: &[f64], frame: &mut [f64]) {
        decode_turned(
            &self.primitives[k],
            &self.root,
            self.heading_offsets[k],
            z,
            frame,
        );
    }

    /// The motion model's laterality balances, per primitive one per take
    /// it was learned from (empty without a motion model).
    pub fn balances(&self) -> Vec<Vec<f64>> {
        self.recognizer
            .motion_model()
            .map_or_else(Vec::new, |m| m.all_balances())
    }

    /// The motion model's features of the last frame's pose (`None` when
    /// it showed nobody, or before the first frame).
    pub fn last_features(&self) -> Option<&[f64]> {
        self.history.last().and_then(|h| h.as_deref())
    }

    /// The motion model's offline answer for every frame so far
    /// (forward-backward over the whole sequence,
    /// [`crate::activity::phase::smooth`]); empty posteriors on frames with
    /// nobody.
    pub fn offline(&self) -> Vec<Posterior> {
        let Some(model) = self.recognizer.motion_model() else {
            return vec![Posterior::default(); self.history.len()];
        };
        let frames: Vec<Option<&[f64]>> = self.history.iter().map(|h| h.as_deref()).collect();
        crate::activity::phase::smooth(model, &frames)
    }

    /// The filter bank (for inspecting particles).
    pub fn bank(&self) -> &FilterBank<Arc<Primitive>> {
        &self.bank
    }

    /// Tracks one silhouette (`None` or an almost empty mask: no person):
    /// its largest connected component, unless
    /// [`TrackerConfig::largest_component`] is off.
    pub fn process(&mut self, mask: Option<&Mask>) -> Result<TrackFrame> {
        let index = self.frames_seen;
        self.frames_seen += 1;
        if let Some(m) = mask
            && (m.width != self.camera.width() || m.height != self.camera.height())
        {
            return Err(Error::invalid(format!(
                "frame {index}: silhouette is {}x{} but the camera's image is {}x{}",
                m.width,
                m.height,
                self.camera.width(),
                self.camera.height()
            )));
        }
        // The tracker follows one person. Pixels apart from the largest
        // component (clutter, the specks and blobs of a poor background
        // model) are not that person: no pose explains them, and a few
        // hundred of them far from the figure would drag the placement and
        // make every pose look unsupported, every motion unknown.
        let isolated = mask
            .filter(|_| self.config.largest_component)
            .and_then(|m| self.morphology.largest_apart(m));
        let mask = isolated.as_ref().or(mask);
        let observed = mask.and_then(|m| self.config.person(m));
        let (Some(mask), Some(moments)) = (mask, observed) else {
            // No person: forget the placement, so tracking starts afresh
            // when they return.
            self.placement = None;
            self.rhythm.reset();
            self.laterality.reset();
            self.root_motion.reset();
            self.history.push(None);
            let activity = self.recognizer.update(None)?.clone();
            return Ok(TrackFrame {
                frame: index,
                activity,
                estimate: None,
                log_likelihoods: vec![f64::NEG_INFINITY; self.primitives.len()],
            });
        };
        let reacquire = self.placement.is_none();
        if reacquire {
            self.rhythm.reset();
            self.laterality.reset();
            self.root_motion.reset();
            self.moved = false;
            self.stood_depth = None;
            self.stood_frames = 0;
            self.rhythm_height = (moments.rows.1 - moments.rows.0) as f64;
        }
        // The likelihood's distance transform and the silhouette's own
        // motion read the mask alone: one thread each.
        let (obs, (rhythm, change)) = crate::parallel::join(
            || FastObservation::with_config(mask, &self.config.likelihood),
            || {
                rhythm::grid(mask, self.rhythm_height, &mut self.grid);
                let rhythm = self.rhythm.push(&self.grid);
                let lateral = self.config.activity.motion.laterality_weight > 0.0;
                let change = if lateral || !self.reaches.is_empty() {
                    self.laterality.push(mask, self.rhythm_height)
                } else {
                    None
                };
                (rhythm, change)
            },
        );
        let obs = obs?;

        // 1. Positioning: from scratch with a reference pose when the
        // person appears, else the last frame's, searched again with the
        // last pose when the figure may have moved (placement::PrePlace).
        let placement = match (self.placement, &self.previous) {
            (Some(last), Some(previous)) => {
                if self.pre_place || self.moved {
                    let previous = previous.clone();
                    self.position(&obs, &previous, last).0
                } else {
                    last
                }
            }
            _ => {
                share_particles(&mut self.bank, self.budget, None)?;
                self.bank.init_uniform();
                let references = self.reference_poses();
                self.acquire(&obs, &moments, &references)?
            }
        };

        // 2. Particle filters at that placement.
        self.step_bank(index as u64, &obs, placement)?;
        let (best_k, best) = self
            .bank
            .best()
            .map(|(k, b)| (k, *b))
            .ok_or_else(|| Error::invalid("filter bank has no particles"))?;
        let latent = self.bank.filters()[best_k]
            .best_point()
            .ok_or_else(|| Error::invalid("filter bank has no best particle"))?
            .to_vec();
        let mut unplaced = vec![0.0; self.skeleton.num_channels()];
        self.decode(best_k, &latent, &mut unplaced);

        // 3. Alternate: place the new best pose.
        let (placement, log_l) = if self.config.alternate {
            let (p, s) = self.position(&obs, &unplaced, placement);
            if s > best.log_likelihood {
                (p, s)
            } else {
                (placement, best.log_likelihood)
            }
        } else {
            (placement, best.log_likelihood)
        };
        self.placement = Some(placement);
        self.previous = Some(unplaced.clone());
        if self.depth_prior_on {
            let d = self.camera.to_camera(placement.position).z.max(1e-9).ln();
            let a = 1.0 / (STOOD_DEPTH_S * self.config.activity.motion.fps).max(1.0);
            self.stood_frames += 1;
            self.stood_depth = Some(match self.stood_depth {
                Some(s) => s + a * (d - s),
                None => d,
            });
        }

        let cost = ((-log_l).exp() - self.config.likelihood.eps).max(0.0);
        let height = (moments.rows.1 - moments.rows.0).max(1) as f64;
        let mean_distance = cost / (2.0 * moments.area.max(1) as f64);
        let fit = (mean_distance - FIT_ALLOWANCE_PX).max(0.0) / height;
        let outline_distance = mean_distance / height;

        // 4. The reported pose: the arms refined off the primitive.
        let mut refined = unplaced.clone();
        if self.config.refine.passes > 0 && !self.arm_joints.is_empty() {
            let (mut work, threads) = self.take_work();
            refine::refine_arms(
                &self.config.refine,
                &self.arm_joints,
                &mut self.positioner(&obs, &mut work[..threads]),
                &mut refined,
                &placement,
            );
            self.work = work;
        }
        let mut channels = refined;
        self.root.apply(&placement, &mut channels);
        let mut reported = Pose::default();
        forward_kinematics_into(&self.skeleton, &channels, &mut reported);

        // 5. Activity, the motion model seeing the particle's pose: its
        // states hold the primitives' poses, not refined ones.
        let mut pose = Pose::default();
        let mut placed = unplaced.clone();
        self.root.apply(&placement, &mut placed);
        forward_kinematics_into(&self.skeleton, &placed, &mut pose);
        let mut features = Vec::new();
        let mut balance = None;
        let mut bounce = None;
        let unexplained = self.unexplained();
        if let Some(m) = self.recognizer.motion_model() {
            let laterality = match change {
                Some(c) => sides::person_balance(
                    &self.camera,
                    &pose,
                    m.sides(),
                    c,
                    m.config().laterality_min_change,
                ),
                None => f64::NAN,
            };
            let mut unplaced_pose = Pose::default();
            forward_kinematics_into(&self.skeleton, &unplaced, &mut unplaced_pose);
            balance = Some(laterality * self.right_sign).filter(|b| b.is_finite());
            let (heading, at) = m.root(&pose);
            let facing = self.facing_from_camera(heading, at);
            let root = self.root_motion.push(heading, at, facing);
            let cues = Cues {
                fit,
                rhythm,
                laterality,
                turn: root.turn,
                travel: root.travel,
                unexplained: unexplained.unwrap_or(f64::NAN),
                bounce: root.bounce,
                facing: root.facing,
            };
            let h = m.height();
            bounce = Some(root.bounce / h).filter(|b| b.is_finite());
            let speed = root.travel[0].hypot(root.travel[1]) / h;
            self.moved = self.config.positioning.pre_place == placement::PrePlace::Moving
                && (bounce.is_some_and(|b| b > PRE_PLACE_BOUNCE) || speed >= TRAVEL_SPEED);
            m.features(&unplaced_pose, cues, &mut features);
        }
        let log_likelihoods: Vec<f64> = self.bank.best_log_likelihoods().collect();
        let progress: Vec<f64> = self.bank.best_progress().collect();
        let activity = self
            .recognizer
            .update(Some(Observation {
                log_likelihoods: &log_likelihoods,
                progress: &progress,
                pose_features: (!features.is_empty()).then_some(features.as_slice()),
            }))?
            .clone();
        share_particles(&mut self.bank, self.budget, Some(&activity.probabilities))?;
        self.history
            .push((!features.is_empty()).then_some(features));
        Ok(TrackFrame {
            frame: index,
            activity,
            estimate: Some(Estimate {
                primitive: best_k,
                latent,
                channels,
                joints: reported.positions,
                likelihood: log_l.exp(),
                fit,
                outline_distance,
                rhythm: rhythm.is_finite().then_some(rhythm),
                laterality: balance,
                unexplained,
                bounce,
                placement,
            }),
            log_likelihoods,
        })
    }

    /// The least share of the silhouette's area, over the primitives, that
    /// changed over the laterality window outside a primitive's reach; `None`
    /// when reach is off or nothing changed yet.
    fn unexplained(&mut self) -> Option<f64> {
        if self.reaches.is_empty() {
            return None;
        }
        let area = self
            .laterality
            .pooled_change(reach::POOL, &mut self.cells)?;
        let excess = reach::Excess::new(&self.cells, area);
        self.reaches
            .iter()
            .flatten()
            .map(|m| excess.outside(m))
            .reduce(f64::min)
            .filter(|u| u.is_finite())
    }

    /// Each primitive's mean pose, turned as its particles are: the poses
    /// that place the body when tracking (re)starts.
    fn reference_poses(&self) -> Vec<Vec<f64>> {
        (0..self.primitives.len())
            .map(|k| {
                let mut frame = vec![0.0; self.skeleton.num_channels()];
                self.decode(k, &vec![0.0; self.primitives[k].dims()], &mut frame);
                frame
            })
            .collect()
    }

    /// The per-filter scratch taken out to score placements or poses with,
    /// at least one per thread, and the thread count; it goes back into
    /// `self.work` after.
    fn take_work(&mut self) -> (Vec<Hypothesis>, usize) {
        let mut work = std::mem::take(&mut self.work);
        let threads = crate::parallel::threads();
        if work.len() < threads {
            work.resize_with(threads, Hypothesis::new);
        }
        (work, threads)
    }

    fn positioner<'a>(
        &'a self,
        obs: &'a FastObservation,
        work: &'a mut [Hypothesis],
    ) -> Positioner<'a> {
        Positioner {
            skeleton: &self.skeleton,
            root: &self.root,
            body: &self.body,
            camera: &self.camera,
            observation: obs,
            hypotheses: work,
        }
    }

    fn position(
        &mut self,
        obs: &FastObservation,
        unplaced: &[f64],
        start: Placement,
    ) -> (Placement, f64) {
        let (mut work, threads) = self.take_work();
        let settled =
            self.stood_frames as f64 >= STOOD_DEPTH_FREE_S * self.config.activity.motion.fps;
        let prior = self
            .stood_depth
            .filter(|_| settled)
            .map(|d| placement::DepthPrior {
                depth: d.exp(),
                weight: self.config.positioning.depth_prior,
            });
        // Until this frame's searches are done, `self.placement` is the
        // last frame's, and `None` while the person is acquired.
        let max = self.config.positioning.max_turn_deg_per_s.to_radians()
            / self.config.activity.motion.fps;
        let turn = self
            .placement
            .filter(|_| max > 0.0)
            .map(|last| placement::TurnLimit {
                centre: last.heading,
                max,
            });
        let r = self.positioner(obs, &mut work[..threads]).search_near(
            unplaced,
            start,
            &self.config.positioning,
            prior,
            turn,
        );
        self.work = work;
        r
    }

    /// Placement from scratch: centre of mass and height for each of the
    /// primitives' mean poses and each heading around facing the camera,
    /// each refined; the best is kept. One reference pose was not enough:
    /// the first primitive's mean pose with a hand raised, matched to the
    /// height of a figure whose hands hang, is placed too low and small,
    /// and the tracker took 90 frames to recover from it.
    fn acquire(
        &mut self,
        obs: &FastObservation,
        moments: &placement::Moments,
        references: &[Vec<f64>],
    ) -> Result<Placement> {
        let cfg = self.config.positioning.clone();
        let steps = if cfg.heading_step_deg > 0.0 {
            (cfg.heading_range_deg / cfg.heading_step_deg).floor() as i64
        } else {
            0
        };
        let mut best: Option<(Placement, f64)> = None;
        for unplaced in references {
            for s in -steps..=steps {
                let h = (s as f64 * cfg.heading_step_deg).to_radians();
                let start = initial_placement(
                    &self.skeleton,
                    &self.root,
                    &self.body,
                    &self.camera,
                    unplaced,
                    moments,
                    h,
                    &mut self.renderer,
                    &mut self.scratch_mask,
                )?;
                let (p, score) = self.position(obs, unplaced, start);
                if best.is_none_or(|(_, b)| score > b) {
                    best = Some((p, score));
                }
            }
        }
        best.map(|(p, _)| p)
            .ok_or_else(|| Error::invalid("no placement found"))
    }

    fn step_bank(&mut self, frame: u64, obs: &FastObservation, placement: Placement) -> Result<()> {
        let mut likelihoods: Vec<ParticleScorer<'_>> = self
            .primitives
            .iter()
            .zip(self.work.iter_mut())
            .zip(&self.heading_offsets)
            .map(|((p, work), &turn)| ParticleScorer {
                primitive: p,
                root: &self.root,
                // Turning by the offset, then by the heading, is one turn.
                placement: Placement {
                    heading: placement.heading + turn,
                    ..placement
                },
                body: &self.body,
                camera: &self.camera,
                observation: obs,
                work,
            })
            .collect();
        self.bank.step(frame, &mut likelihoods)
    }
}

/// Shares `budget` out over the bank by `probabilities` (one per filter),
/// evenly without them; nothing without a budget.
fn share_particles(
    bank: &mut FilterBank<Arc<Primitive>>,
    budget: Option<ParticleBudget>,
    probabilities: Option<&[f64]>,
) -> Result<()> {
    let Some(b) = budget else { return Ok(()) };
    let shares = match probabilities {
        Some(p) => crate::particle::bank::shares(b.total, b.floor, p),
        // Only when tracking (re)starts: an even split.
        None => crate::particle::bank::shares(b.total, b.floor, &vec![1.0; bank.len()]),
    };
    bank.set_lens(&shares)
}

/// The turn (radians about the up axis) that makes each primitive's decoded
/// poses face as the first primitive's do.
fn heading_offsets(primitives: &[&Primitive]) -> Vec<f64> {
    let h0 = primitives
        .first()
        .map_or(0.0, |p| p.provenance().start_heading);
    primitives
        .iter()
        .map(|p| h0 - p.provenance().start_heading)
        .collect()
}

fn build_motion_model(
    primitives: &[&Primitive],
    offsets: &[f64],
    skeleton: &Skeleton,
    root: &RootChannels,
    config: &crate::activity::phase::PhaseConfig,
) -> Result<PhaseModel> {
    let decode = |k: usize, z: &[f64], frame: &mut [f64]| {
        decode_turned(primitives[k], root, offsets[k], z, frame)
    };
    PhaseModel::new(primitives, skeleton, &decode, *config)
}

/// The motion model a tracker of `set` builds with `config`: the same
/// states and features, for running it again over features a tracker
/// recorded ([`Tracker::last_features`]).
pub fn motion_model(
    set: &PrimitiveSet,
    config: &crate::activity::phase::PhaseConfig,
) -> Result<PhaseModel> {
    let skeleton = set
        .skeleton()
        .ok_or_else(|| Error::invalid("the primitive set is empty"))?;
    let root = RootChannels::new(skeleton, set.primitives[0].provenance().up)?;
    let refs: Vec<&Primitive> = set.primitives.iter().collect();
    build_motion_model(&refs, &heading_offsets(&refs), skeleton, &root, config)
}

/// Decodes latent point `z` of `p` into an unplaced frame turned by `turn`
/// radians about the up axis (see [`Tracker::decode`]).
fn decode_turned(p: &Primitive, root: &RootChannels, turn: f64, z: &[f64], frame: &mut [f64]) {
    p.frame_from_latent(z, frame);
    let turn = Placement {
        position: root.position(frame),
        heading: turn,
    };
    root.apply(&turn, frame);
}

/// A preset camera for a tracker of `set` when nothing tells where the
/// person stands: placed for the first primitive's mean pose standing at
/// its skeleton's origin, raised and tilted by `view`, with an image of
/// `size`.
pub fn preset_camera(
    set: &PrimitiveSet,
    body: &BodyModel,
    preset: Preset,
    view: crate::camera::View,
    size: (usize, usize),
) -> Result<Camera> {
    let p = set
        .primitives
        .first()
        .ok_or_else(|| Error::invalid("the primitive set is empty"))?;
    let pose = crate::kinematics::forward_kinematics(p.skeleton(), &p.mean_frame());
    let subject = crate::camera::subject_of(p.skeleton(), body, &pose)?;
    Camera::preset_view(preset, view, &subject, size.0, size.1)
}

#[cfg(test)]
mod tests;
