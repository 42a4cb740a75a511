//! The option groups that the command line, the Python package and batch
//! runs share: each option's name, default, range check and help live here
//! once, and each group turns into the library's configuration.
//!
//! Outside the command line, [`parse`] takes `(name, value)` pairs (a
//! Python call's keyword arguments) through the same parser, so an option
//! means the same, and is checked the same, wherever it is given.

pub mod values;

use crate::error::{Error, Result};
use crate::extract::ExtractOptions;
use crate::primitives::LearnConfig;
use crate::tracker::TrackerConfig;
use clap::{Args, FromArgMatches};
use std::path::PathBuf;

/// The tracker's settings, shared by `primtrack track` and `primtrack eval`.
#[derive(Debug, Clone, Args, serde::Serialize)]
pub struct TrackerArgs {
    /// Particles per primitive.
    #[arg(long, value_parser = values::particles, default_value_t = 100)]
    pub particles: usize,
    /// The most particles all primitives hold together: when the
    /// primitives times --particles are more, this many are shared out
    /// each frame by the recognizer's posterior (0: every primitive gets
    /// --particles whatever their number).
    #[arg(long, value_parser = values::particles_or_none, default_value_t = crate::tracker::DEFAULT_BANK_PARTICLES)]
    pub bank_particles: usize,
    /// With --bank-particles: the fewest particles a primitive gets.
    #[arg(long, value_parser = values::particles, default_value_t = crate::tracker::DEFAULT_PARTICLE_FLOOR)]
    pub particle_floor: usize,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Resampling: multinomial (the original's) or systematic.
    #[arg(long, default_value = "multinomial", value_parser = ["multinomial", "systematic"])]
    pub resampling: String,
    /// Variance of the bending cone's step along the trajectory (points^2).
    #[arg(long, value_parser = values::non_negative, default_value_t = 20.0)]
    pub step_variance: f64,
    /// Mean forward step of the bending cone (points per frame).
    #[arg(long, value_parser = values::finite, default_value_t = 3.0)]
    pub step_offset: f64,
    /// Spread across the trajectory, in mean segment lengths per point of step.
    #[arg(long, value_parser = values::non_negative, default_value_t = 2.0)]
    pub cross_scale: f64,
    /// The same for primitives whose figure travels (a walk, a run).
    #[arg(long, value_parser = values::non_negative, default_value_t = 0.5)]
    pub travelling_cross_scale: f64,
    /// Time constant of the low-pass filter of method (a), in frames (0: none).
    #[arg(long, value_parser = values::non_negative, default_value_t = 5.0)]
    pub time_constant: f64,
    /// Do not search the placement again after each frame's pose estimate.
    #[arg(long)]
    pub no_alternate: bool,
    /// Likelihood: fewest rows of the observed figure scanned, every k-th
    /// row for the largest k that leaves this many (0: every row).
    #[arg(long, value_parser = values::rows_or_every, default_value_t = crate::likelihood::fast::DEFAULT_MIN_ROWS)]
    pub likelihood_rows: usize,
    /// Frames whose silhouette's largest component (with
    /// --whole-silhouette: whose silhouette) has fewer pixels count as empty.
    #[arg(long, value_parser = values::frames_or_none, default_value_t = 20)]
    pub min_pixels: usize,
    /// Track every foreground pixel, not only the silhouette's largest
    /// connected component.
    #[arg(long)]
    pub whole_silhouette: bool,
    /// First step of the per-frame heading refinement (degrees; 0: keep the
    /// heading found when the person appears).
    #[arg(long, value_parser = values::degrees, default_value_t = 8.0)]
    pub refine_heading: f64,
    /// Steps of the search that turns the reported pose's arms off the
    /// primitive to fit the silhouette (0: report the best particle's pose).
    #[arg(long, value_parser = values::passes, default_value_t = crate::tracker::refine::RefineConfig::default().passes)]
    pub refine_arms: usize,
    /// Placement search: fastest turn of the heading from one frame to the
    /// next (degrees per second; 0: no limit).
    #[arg(long, value_parser = values::non_negative, default_value_t = crate::tracker::placement::DEFAULT_MAX_TURN_DEG_PER_S)]
    pub max_turn: f64,
    /// Placement search: log-prior lost per (log of the depth's ratio to
    /// where the figure has stood over the last seconds)^2, for a set none
    /// of whose primitives travel. 0 leaves the depth free.
    #[arg(long, value_parser = values::non_negative, default_value_t = 0.0)]
    pub depth_prior: f64,
    /// Placement search with the last frame's pose before the particles
    /// are weighed: on every frame (always), never, or when the figure
    /// moves (moving: every frame for a set with a primitive whose figure
    /// travels, else after the tracked root bounced or travelled over the
    /// last second). Weighed where it stood, a standing figure's tracked
    /// pose does not lag a frame; with --no-alternate the search is always
    /// made.
    #[arg(long, default_value = "always", value_parser = ["always", "moving", "never"])]
    pub pre_place: String,
    /// Placement search: the moves tried around the best placement, every
    /// combination of a step on the three axes (cube, 26) or one axis at
    /// a time (axes, 6).
    #[arg(long, default_value = "cube", value_parser = ["cube", "axes"])]
    pub placement_moves: String,
    /// Motion model: spread of the pose observation, as a share of the
    /// figure's height.
    #[arg(long, value_parser = values::positive, default_value_t = 0.05)]
    pub pose_sd: f64,
    /// Motion model: RMS joint distance (share of the figure's height) at
    /// which "unknown" explains a pose as well as a primitive does; 0 turns
    /// "unknown" off.
    #[arg(long, value_parser = values::non_negative, default_value_t = 0.06)]
    pub unknown_distance: f64,
    /// Motion model: slowest and fastest speed along a trajectory, relative
    /// to the learned one.
    #[arg(long, value_parser = values::positive, default_value_t = 0.5)]
    pub speed_min: f64,
    /// See --speed-min.
    #[arg(long, value_parser = values::positive, default_value_t = 2.0)]
    pub speed_max: f64,
    /// Motion model: silhouette fit (mean outline distance over the
    /// silhouette's height) above which "unknown" gains on the primitives;
    /// 0 leaves the fit out.
    #[arg(long, value_parser = values::non_negative, default_value_t = 0.005)]
    pub unknown_fit: f64,
    /// Motion model: spread of the fit in that comparison.
    #[arg(long, value_parser = values::positive, default_value_t = 0.002)]
    pub fit_sd: f64,
    /// Motion model: probability per frame of switching activity.
    #[arg(long, value_parser = values::probability, default_value_t = 0.001)]
    pub switch_prob: f64,
    /// Motion model: log-likelihood a frame of rhythmic silhouette motion
    /// gives the primitives whose takes repeat (waves); 0 with
    /// --rhythm-penalty 0 leaves rhythm out.
    #[arg(long, value_parser = values::non_negative, default_value_t = 2.0)]
    pub rhythm_gain: f64,
    /// Motion model: log-likelihood those primitives lose per frame without
    /// rhythm.
    #[arg(long, value_parser = values::non_negative, default_value_t = 0.6)]
    pub rhythm_penalty: f64,
    /// Motion model: rhythm score (0 to 1) above which a frame is rhythmic.
    #[arg(long, value_parser = values::share, default_value_t = 0.5)]
    pub rhythm_threshold: f64,
    /// Motion model: log-likelihood a primitive loses per frame per unit of
    /// squared difference between the side of the body the silhouette
    /// changed on and the side its motion is on (balances from -1 to 1);
    /// 0 leaves laterality out. The change is measured over the last 1.5
    /// seconds.
    #[arg(long, value_parser = values::non_negative, default_value_t = 6.0)]
    pub laterality_weight: f64,
    /// Motion model: change of the silhouette over the laterality's window,
    /// as a share of its area, below which its side is not used.
    #[arg(long, value_parser = values::share, default_value_t = 0.05)]
    pub laterality_min_change: f64,
    /// Motion model: log-likelihood a frame loses per (radian a second)^2
    /// between how fast the figure turned over the last second and how fast
    /// a trajectory's take did, beyond 0.3 rad/s. 0 leaves turning out.
    #[arg(long, value_parser = values::non_negative, default_value_t = 2.0)]
    pub turn_weight: f64,
    /// Motion model: log-likelihood a frame loses per (figure height a
    /// second)^2 between how fast the figure travelled in its own frame over
    /// the last second and how fast a trajectory's take did, beyond 0.2
    /// heights a second. 0 leaves travel out.
    #[arg(long, value_parser = values::non_negative, default_value_t = 2.0)]
    pub travel_weight: f64,
    /// Motion model: log-likelihood a frame loses per radian^2 between the
    /// way the figure faced the camera over the last second and the way a
    /// trajectory's take faced its set's front (where the takes done
    /// standing faced), beyond 0.5 radians. 0 leaves facing out.
    #[arg(long, value_parser = values::non_negative, default_value_t = crate::activity::phase::DEFAULT_FACING_WEIGHT)]
    pub facing_weight: f64,
    /// Motion model: log-likelihood unknown gains per frame per (share of
    /// the silhouette's area)^2 that changed over the last 1.5 seconds where
    /// no primitive's takes change the silhouette, beyond --reach-free. 0
    /// leaves reach out; a set with a primitive whose figure travels has
    /// none.
    #[arg(long, value_parser = values::non_negative, default_value_t = 400.0)]
    pub reach_weight: f64,
    /// Motion model: share of the silhouette's area that may change outside
    /// every primitive's reach without giving unknown anything.
    #[arg(long, value_parser = values::share, default_value_t = 0.06)]
    pub reach_free: f64,
    /// Motion model: log-likelihood unknown gains per frame per (share of
    /// the figure's height)^2 that its tracked height spread over the last
    /// second, beyond --bounce-free: a standing vocabulary fits a jump or a
    /// bend by raising and sinking its figure. 0 leaves bounce out.
    #[arg(long, value_parser = values::non_negative, default_value_t = crate::activity::phase::DEFAULT_BOUNCE_WEIGHT)]
    pub bounce_weight: f64,
    /// Motion model: spread of the figure's tracked height over a second, as
    /// a share of its height, that gives unknown nothing.
    #[arg(long, value_parser = values::share, default_value_t = crate::activity::phase::DEFAULT_BOUNCE_FREE)]
    pub bounce_free: f64,
}

/// How silhouettes are extracted from frames, shared by `primtrack
/// silhouette` and `primtrack track --video`.
#[derive(Debug, Clone, Args, serde::Serialize)]
pub struct ExtractArgs {
    /// Background: an image, a background-only video, or a folder/glob of images.
    /// Without it the background is estimated from the clip itself (see --estimate).
    #[arg(long)]
    pub background: Option<PathBuf>,
    /// How background frames are combined: mean (as in the original) or median.
    /// Default: mean for --background, median when estimating from the clip.
    #[arg(long, value_parser = ["mean", "median"])]
    pub background_stat: Option<String>,
    /// Without --background: estimate from the clip's frames ("clip", per-pixel
    /// median) or from each row's left and right border columns ("border").
    #[arg(long, default_value = "clip", value_parser = ["clip", "border"])]
    pub estimate: String,
    /// Border width in pixels for --estimate border.
    #[arg(long, value_parser = values::pixels, default_value_t = 4)]
    pub border_cols: usize,
    /// Let the background adapt to lighting change at this rate per frame (0..1).
    #[arg(long, value_parser = values::rate)]
    pub adapt: Option<f32>,
    /// Output size WxH (masks resized for the tracker); default the input size.
    #[arg(long)]
    pub size: Option<String>,
    /// First frame (0-based).
    #[arg(long, value_parser = values::frames_or_none, default_value_t = 0)]
    pub start: usize,
    /// One past the last frame.
    #[arg(long, value_parser = values::frames_or_none)]
    pub end: Option<usize>,
    /// Keep every Nth frame.
    #[arg(long, value_parser = values::frames, default_value_t = 1)]
    pub step: usize,
    /// Colour-distance threshold (RGB units, 0..441); default chosen per clip (Otsu).
    #[arg(long, value_parser = values::colour_distance)]
    pub threshold: Option<f32>,
    /// Lower bound of the automatic threshold (RGB units).
    #[arg(long, value_parser = values::colour_distance, default_value_t = 25.0)]
    pub min_threshold: f32,
    /// The automatic threshold is at least this many times the median colour distance.
    #[arg(long, value_parser = values::factor, default_value_t = 4.0)]
    pub noise_factor: f32,
    /// Frames sampled evenly from the clip to choose the automatic threshold.
    #[arg(long, value_parser = values::frames, default_value_t = 30)]
    pub calibration_frames: usize,
    /// Tolerate shadows and lighting change (compare colour and brightness separately).
    #[arg(long)]
    pub shadows: bool,
    /// Median filter size (odd; 1 = off).
    #[arg(long, value_parser = values::pixels, default_value_t = 5)]
    pub median: usize,
    /// Morphological opening size (odd; 0 = off).
    #[arg(long, value_parser = values::pixels, default_value_t = 0)]
    pub open: usize,
    /// Morphological closing size (odd; 0 = off).
    #[arg(long, value_parser = values::pixels, default_value_t = 0)]
    pub close: usize,
    /// Do not fill holes in the silhouette.
    #[arg(long)]
    pub no_fill_holes: bool,
    /// Keep every connected component, not only the largest.
    #[arg(long)]
    pub all_components: bool,
}

/// How primitives are learned, shared by `primtrack learn` and the Python
/// package's `learn`.
#[derive(Debug, Clone, Args, serde::Serialize)]
pub struct LearnSettings {
    /// How takes are cut into trajectories: `whole`, `auto` (cycles of
    /// periodic takes) or `window:N` (about N frames each).
    #[arg(long, default_value = "auto")]
    pub segment: String,
    /// Share of variance the latent dimension must keep, in (0, 1].
    #[arg(long, value_parser = values::share, default_value_t = crate::primitives::DEFAULT_VARIANCE)]
    pub variance: f64,
    /// Fixed latent dimension (overrides --variance).
    #[arg(long, value_parser = values::dims)]
    pub dims: Option<usize>,
    /// Fewest dimensions --variance may choose (room for the motion model's
    /// noise across trajectories).
    #[arg(long, value_parser = values::dims, default_value_t = crate::primitives::DEFAULT_MIN_DIMS)]
    pub min_dims: usize,
    /// Points each trajectory is resampled to.
    #[arg(long, value_parser = values::points, default_value_t = 100)]
    pub points: usize,
    /// Vertical world axis of the takes: x, y or z.
    #[arg(long, default_value = "y")]
    pub up: String,
    /// Variants of every take learned beside it, `AMPLITUDE:SLOWDOWN[,...]`:
    /// each limb angle's excursion from the take's first frame scaled by
    /// AMPLITUDE, its time by SLOWDOWN (e.g. `0.6:1.6`: smaller, slower
    /// performances); empty for none.
    #[arg(long, default_value = "")]
    pub augment: String,
    /// Measure the angles of each joint that comes within 30 degrees of
    /// gimbal lock (middle Euler angle +-90) from its mean rotation, so
    /// that the latent space does not spend dimensions on Euler angles
    /// trading against each other (recorded in primitives.json as
    /// `joint_frames`).
    #[arg(long)]
    pub joint_frames: bool,
    /// The set's skeleton, from this BVH file; default the first take's.
    #[arg(long)]
    pub skeleton: Option<PathBuf>,
    /// A joint map (JSON: set joint -> take joint) for takes on another
    /// rig; default the built-in map of the rig (CMU iClone onto Bandai).
    #[arg(long)]
    pub joint_map: Option<PathBuf>,
}

/// The tracker's and the extraction's settings together, as `track` and
/// `batch` take them.
#[derive(Debug, Clone, Args, serde::Serialize)]
pub struct TrackSettings {
    /// The tracker's settings.
    #[command(flatten)]
    pub tracker: TrackerArgs,
    /// How a video is turned into silhouettes.
    #[command(flatten)]
    pub extract: ExtractArgs,
    /// Whether the camera is estimated.
    #[command(flatten)]
    pub camera_search: CameraSearchArgs,
}

/// Whether the preset camera's elevation is estimated from the video
/// (`--estimate-camera`, `--estimate-frames`).
#[derive(Debug, Clone, Copy, Default, Args, serde::Serialize)]
pub struct CameraSearchArgs {
    /// Estimate how far above the person the preset camera is (its
    /// elevation, looking at the person) by tracking the first frames
    /// through candidate elevations; the camera used goes to
    /// OUT/camera.json and the candidates to run.json.
    #[arg(long)]
    pub estimate_camera: bool,
    /// Frames with a person tracked per candidate of --estimate-camera.
    #[arg(long, value_parser = values::frames, default_value_t = 60, requires = "estimate_camera")]
    pub estimate_frames: usize,
}

impl CameraSearchArgs {
    /// The search asked for, if any.
    pub fn search(&self) -> Option<crate::tracker::CameraSearch> {
        self.estimate_camera.then(|| crate::tracker::CameraSearch {
            frames: self.estimate_frames,
            ..Default::default()
        })
    }
}

/// How a preset camera is raised and tilted (`--elevation`, `--pitch`).
#[derive(Debug, Clone, Copy, Default, Args, serde::Serialize)]
pub struct ViewArgs {
    /// Raise a preset camera this far above the person's centre, seen from
    /// the centre (degrees; default the preset's own: 0, `top` 60).
    #[arg(long, value_parser = values::tilt, allow_negative_numbers = true)]
    pub elevation: Option<f64>,
    /// Tilt a preset camera's optical axis this far below the horizontal
    /// (degrees; default: looking at the person's centre).
    #[arg(long, value_parser = values::tilt, allow_negative_numbers = true)]
    pub pitch: Option<f64>,
    /// Place a preset camera from this direction fixed in the world
    /// instead of in front of the person: degrees about the vertical from
    /// the world's forward axis (+z when y is up, +y when z is up),
    /// counter-clockwise seen from above (default: the way the person
    /// faces on the first frame).
    #[arg(long, value_parser = values::finite, allow_negative_numbers = true)]
    pub azimuth: Option<f64>,
}

impl ViewArgs {
    /// The view.
    pub fn view(&self) -> crate::camera::View {
        crate::camera::View {
            elevation_deg: self.elevation,
            pitch_deg: self.pitch,
            azimuth_deg: self.azimuth,
        }
    }
}

impl TrackerArgs {
    /// The tracker's configuration.
    pub fn config(&self) -> Result<TrackerConfig> {
        use crate::particle::resample::Resampling;
        let mut c = TrackerConfig::default();
        if self.particles == 0 {
            return Err(Error::invalid("--particles must be at least 1"));
        }
        c.filter.particles = self.particles;
        c.budget = (self.bank_particles > 0).then_some(crate::tracker::ParticleBudget {
            total: self.bank_particles,
            floor: self.particle_floor,
        });
        c.filter.resampling = match self.resampling.as_str() {
            "systematic" => Resampling::Systematic,
            _ => Resampling::Multinomial,
        };
        c.filter.motion.step_variance = self.step_variance;
        c.filter.motion.offset = self.step_offset;
        c.filter.motion.cross_scale = self.cross_scale;
        c.travelling_cross_scale = self.travelling_cross_scale;
        c.activity.likelihood.time_constant = self.time_constant;
        c.alternate = !self.no_alternate;
        c.min_person_pixels = self.min_pixels;
        c.largest_component = !self.whole_silhouette;
        c.likelihood.min_rows = match self.likelihood_rows {
            0 => usize::MAX,
            n => n,
        };
        c.seed = self.seed;
        if !(self.refine_heading >= 0.0 && self.refine_heading.is_finite()) {
            return Err(Error::invalid(
                "--refine-heading must be a number of degrees, 0 or more",
            ));
        }
        c.positioning.refine_heading_deg = self.refine_heading;
        c.refine.passes = self.refine_arms;
        c.positioning.depth_prior = self.depth_prior;
        c.positioning.max_turn_deg_per_s = self.max_turn;
        c.positioning.pre_place = match self.pre_place.as_str() {
            "always" => crate::tracker::placement::PrePlace::Always,
            "never" => crate::tracker::placement::PrePlace::Never,
            _ => crate::tracker::placement::PrePlace::Moving,
        };
        c.positioning.neighbourhood = match self.placement_moves.as_str() {
            "axes" => crate::tracker::placement::Neighbourhood::Axes,
            _ => crate::tracker::placement::Neighbourhood::Cube,
        };
        let m = &mut c.activity.motion;
        m.pose_sd = self.pose_sd;
        m.unknown_distance = (self.unknown_distance != 0.0).then_some(self.unknown_distance);
        m.unknown_fit = (self.unknown_fit != 0.0).then_some(self.unknown_fit);
        m.fit_sd = self.fit_sd;
        m.speed_min = self.speed_min;
        m.speed_max = self.speed_max;
        m.switch_prob = self.switch_prob;
        m.rhythm_gain = self.rhythm_gain;
        m.rhythm_penalty = self.rhythm_penalty;
        m.rhythm_threshold = self.rhythm_threshold;
        m.laterality_weight = self.laterality_weight;
        m.laterality_min_change = self.laterality_min_change;
        m.turn_weight = self.turn_weight;
        m.travel_weight = self.travel_weight;
        m.facing_weight = self.facing_weight;
        m.reach_weight = self.reach_weight;
        m.reach_free = self.reach_free;
        m.bounce_weight = self.bounce_weight;
        m.bounce_free = self.bounce_free;
        c.activity.validate()?;
        Ok(c)
    }
}

impl ExtractArgs {
    /// The extraction options.
    pub fn options(&self) -> Result<ExtractOptions> {
        use crate::extract::Estimate;
        use crate::imgproc::background::BackgroundStat;
        use crate::imgproc::foreground::{ColorDistance, ExtractorConfig, Threshold};
        Ok(ExtractOptions {
            background: self.background.clone(),
            background_stat: match self.background_stat.as_deref() {
                Some("mean") => Some(BackgroundStat::Mean),
                Some("median") => Some(BackgroundStat::Median),
                _ => None,
            },
            estimate: if self.estimate == "border" {
                Estimate::Border(self.border_cols)
            } else {
                Estimate::Clip
            },
            config: ExtractorConfig {
                distance: if self.shadows {
                    ColorDistance::SHADOW_DEFAULT
                } else {
                    ColorDistance::Rgb
                },
                threshold: self.threshold.map_or(Threshold::Auto, Threshold::Fixed),
                min_auto_threshold: self.min_threshold,
                noise_factor: self.noise_factor,
                median: self.median,
                open: self.open,
                close: self.close,
                fill_holes: !self.no_fill_holes,
                largest_component: !self.all_components,
                adapt_rate: self.adapt,
            },
            calibration_frames: self.calibration_frames,
            range: crate::video::FrameRange {
                start: self.start,
                end: self.end,
                step: self.step,
            },
            size: self.size.as_deref().map(parse_size).transpose()?,
        })
    }
}

impl LearnSettings {
    /// Learns the set from `takes` (activity, file) as `learn` does: read,
    /// put on the set's skeleton (`--skeleton`, else the first take's),
    /// retargeted where a take's rig differs, then learned; `seen` is told
    /// after each take is read.
    pub fn learn(
        &self,
        takes: &[(String, PathBuf)],
        seen: impl FnMut(),
    ) -> Result<crate::primitives::PrimitiveSet> {
        use crate::primitives;
        let config = self.config()?;
        let map = self
            .joint_map
            .as_deref()
            .map(crate::retarget::JointMap::read)
            .transpose()?;
        let read = primitives::read_takes(takes, seen)?;
        let reference = match &self.skeleton {
            Some(p) => crate::bvh::read(p)?,
            None => read
                .first()
                .ok_or_else(|| Error::invalid("no takes to learn from"))?
                .bvh
                .clone(),
        };
        let name = self.skeleton.as_ref().map_or_else(
            || read.first().map_or(String::new(), |t| t.source.clone()),
            |p| p.display().to_string(),
        );
        let on_rig = primitives::onto_rig(&reference, read, map.as_ref())?;
        primitives::learn_set_on(&reference, &name, &on_rig, &config)
    }

    /// The files the settings read, besides the takes.
    pub fn files(&self) -> Vec<&std::path::Path> {
        self.skeleton
            .iter()
            .chain(&self.joint_map)
            .map(PathBuf::as_path)
            .collect()
    }

    /// The learning configuration.
    pub fn config(&self) -> Result<LearnConfig> {
        Ok(LearnConfig {
            segmentation: self.segment.parse()?,
            variance: self.variance,
            dims: self.dims,
            min_dims: self.min_dims,
            points_per_trajectory: self.points,
            up: crate::math::Axis::from_name(&self.up)
                .ok_or_else(|| Error::invalid(format!("--up {:?}: expected x, y or z", self.up)))?,
            augment: crate::primitives::Augment::parse_list(&self.augment)
                .map_err(|e| Error::invalid(format!("--{e}")))?,
            joint_frames: self.joint_frames,
        })
    }
}

/// Parses `--size WIDTHxHEIGHT`.
pub fn parse_size(s: &str) -> Result<(usize, usize)> {
    let bad = |what: &str| Error::invalid(format!("--size {s:?}: {what}"));
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| bad("expected WIDTHxHEIGHT, e.g. 320x240"))?;
    let w: usize = w.trim().parse().map_err(|_| bad("bad width"))?;
    let h: usize = h.trim().parse().map_err(|_| bad("bad height"))?;
    crate::imgproc::check_size(w, h).map_err(|e| bad(&e.to_string()))?;
    Ok((w, h))
}

/// An option's value outside the command line.
#[derive(Debug, Clone, PartialEq)]
pub enum OptionValue {
    /// A switch (`--shadows`): given when true, left out when false.
    Flag(bool),
    /// A value, written as the command line would take it.
    Text(String),
}

/// Parses option group `G` from `(name, value)` pairs, names as on the
/// command line without the dashes and with `_` or `-` between words
/// (`rhythm_gain`), through the command line's own parser: the same
/// defaults and range checks, and an unknown name, a bad value or a value
/// given to a switch is an error that names the option.
pub fn parse<G: Args + FromArgMatches>(pairs: &[(String, OptionValue)]) -> Result<G> {
    let command = G::augment_args(clap::Command::new("options").no_binary_name(true));
    let known: Vec<String> = command
        .get_arguments()
        .filter_map(|a| a.get_long().map(str::to_string))
        .collect();
    let mut argv: Vec<String> = Vec::new();
    for (name, value) in pairs {
        let long = name.replace('_', "-");
        let Some(arg) = command
            .get_arguments()
            .find(|a| a.get_long() == Some(&long))
        else {
            return Err(Error::invalid(format!(
                "unknown option {name:?} (known: {})",
                known
                    .iter()
                    .map(|k| k.replace('-', "_"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        };
        let switch = !arg.get_action().takes_values();
        match (value, switch) {
            (OptionValue::Flag(true), true) => argv.push(format!("--{long}")),
            (OptionValue::Flag(false), true) => {}
            (OptionValue::Text(v), false) => {
                argv.push(format!("--{long}"));
                argv.push(v.clone());
            }
            (OptionValue::Flag(_), false) => {
                return Err(Error::invalid(format!(
                    "option {name:?} takes a value, not true/false"
                )));
            }
            (OptionValue::Text(_), true) => {
                return Err(Error::invalid(format!(
                    "option {name:?} is a switch: give true or false"
                )));
            }
        }
    }
    let matches = command
        .try_get_matches_from(&argv)
        .map_err(|e| Error::invalid(first_line(&e.to_string())))?;
    G::from_arg_matches(&matches).map_err(|e| Error::invalid(first_line(&e.to_string())))
}

/// A clap error's message, without its usage lines.
fn first_line(s: &str) -> String {
    s.lines()
        .next()
        .unwrap_or("")
        .trim_start_matches("error: ")
        .to_string()
}

#[cfg(test)]
mod tests;
