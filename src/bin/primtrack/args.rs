//! Command-line arguments (clap structs only).

use clap::{Args, Parser, Subcommand};
use primtrack::options::{ExtractArgs, LearnSettings, TrackerArgs, ViewArgs};
use std::path::PathBuf;

/// Track a person's 3-D pose from one camera and recognize their activity.
#[derive(Debug, Parser)]
#[command(name = "primtrack", version, about)]
pub struct Cli {
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Describe a BVH file: joints, channels, frames, frame rate, duration, height.
    Info(InfoArgs),
    /// Forward kinematics: write every joint's world position per frame as JSON lines.
    Fk(FkArgs),
    /// Learn motion primitives (one per activity) from BVH takes into a folder.
    Learn(LearnArgs),
    /// Describe a primitive set; optionally plot it or project a take onto it.
    Primitives(PrimitivesArgs),
    /// Render BVH takes to silhouettes with ground truth (camera presets, noise, overlays).
    Synth(SynthArgs),
    /// Measure this machine's throughput (likelihood evaluations per second).
    Bench(BenchArgs),
    /// Track pose and activity in silhouettes or video with a primitive set.
    Track(Box<TrackArgs>),
    /// Track many videos into one folder; a rerun finishes only what is not done.
    Batch(Box<BatchArgs>),
    /// Extract silhouettes (white person on black PNGs) from a video or image sequence.
    Silhouette(Box<SilhouetteArgs>),
    /// Run the whole job on built-in generated motion: learn, render, track, report.
    Demo(DemoArgs),
    /// Evaluate a primitive set: held-out takes under several conditions, the
    /// oracle, particles against accuracy, real silhouettes; writes a report.
    Eval(Box<EvalArgs>),
}

/// `primtrack info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// The BVH file.
    pub file: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Vertical world axis of the take, along which the height is measured: x, y or z.
    #[arg(long, default_value = "y")]
    pub up: String,
}

/// `primtrack fk`.
#[derive(Debug, Args)]
pub struct FkArgs {
    /// The BVH file.
    pub file: PathBuf,
    /// Output file: one `{"frame": i, "joints": {"Name": [x, y, z], ...}}` per line.
    #[arg(long)]
    pub out: PathBuf,
}

/// `primtrack learn`.
#[derive(Debug, Args)]
pub struct LearnArgs {
    /// Output folder for the primitive set (must not exist or be empty; see --force).
    #[arg(long)]
    pub out: PathBuf,
    /// Replace OUT if it holds an earlier output of primtrack (never a
    /// folder holding anything else).
    #[arg(long)]
    pub force: bool,
    /// BVH takes: `FILE.bvh` (activity = file name up to the first `_`) or
    /// `NAME=FILE.bvh`.
    #[arg(required = true)]
    pub files: Vec<String>,
    /// How the primitives are learned.
    #[command(flatten)]
    pub learn: LearnSettings,
}

/// `primtrack primitives`.
#[derive(Debug, Args)]
pub struct PrimitivesArgs {
    /// Folder written by `primtrack learn`.
    pub dir: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Draw the first three latent dimensions of every primitive into this PNG.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Project this BVH take onto every primitive: nearest-point errors per primitive.
    #[arg(long)]
    pub project: Option<PathBuf>,
}

/// `primtrack synth`.
#[derive(Debug, Args)]
pub struct SynthArgs {
    /// BVH files, played one after another as one sequence.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Camera: a preset (front, side, top, diag) or a camera JSON file.
    #[arg(long, default_value = "front")]
    pub camera: String,
    /// How a preset camera is raised and tilted.
    #[command(flatten)]
    pub view: ViewArgs,
    /// Image size WxH for a preset (default 320x240); a camera file has its own.
    #[arg(long)]
    pub size: Option<String>,
    /// What a preset is placed by: `first-frame` (the figure standing
    /// there) or `whole-take` (every frame's figure stays in the image).
    #[arg(long, default_value = "first-frame")]
    pub framing: String,
    /// Output folder (must not exist yet, or be empty; see --force).
    #[arg(long)]
    pub out: PathBuf,
    /// Replace OUT if it holds an earlier output of primtrack (never a
    /// folder holding anything else).
    #[arg(long)]
    pub force: bool,
    /// Keep every Nth frame.
    #[arg(long, value_parser = primtrack::options::values::frames, default_value_t = 1)]
    pub every: usize,
    /// Corrupt the silhouettes: salt-and-pepper, random blobs, erosion/dilation.
    #[arg(long)]
    pub noise: bool,
    /// Seed for --noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Body radii file (JSON, see primtrack::body::BodyConfig).
    #[arg(long)]
    pub body: Option<PathBuf>,
    /// Also write DIR/overlays/NNNNNN.png: the skeleton drawn over the silhouette.
    #[arg(long)]
    pub overlay: bool,
    /// Frames of cross-fade between consecutive files.
    #[arg(long, value_parser = primtrack::options::values::frames_or_none, default_value_t = 10)]
    pub blend: usize,
}

/// `primtrack bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// A reduced workload for smoke tests (a few seconds): shorter timing
    /// windows, fewer tracked frames and learning on 2 activities x 2 takes.
    /// The figures are real but noisier; `learn_takes` says what was learned.
    #[arg(long)]
    pub quick: bool,
    /// A peer program to measure in the same run, such as
    /// `../shared/peers/cv2_likelihood.py` (the likelihood written with
    /// OpenCV-Python): run as `PYTHON PEER 320 240 N` right after the
    /// likelihood is timed; it prints `<rate> likelihood evals/s`. Adds
    /// `peer_likelihood_evals_per_s_1thread` and the ratio
    /// `likelihood_1thread_over_peer`.
    #[arg(long)]
    pub peer: Option<PathBuf>,
    /// The interpreter `--peer` runs under.
    #[arg(long, default_value = "python3")]
    pub python: PathBuf,
}

/// `primtrack silhouette`.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["video", "frames"])))]
pub struct SilhouetteArgs {
    /// Input video (AVI, MP4, MOV, ... anything ffmpeg decodes).
    #[arg(long)]
    pub video: Option<PathBuf>,
    /// Input image sequence: a folder, or a glob such as 'frames/*.png' (PNG, JPEG, BMP, PPM).
    #[arg(long)]
    pub frames: Option<PathBuf>,
    /// Output folder: 000000.png, ... and summary.json.
    #[arg(long)]
    pub out: PathBuf,
    /// How the silhouettes are extracted.
    #[command(flatten)]
    pub extract: ExtractArgs,
    /// Also write overlays/000000.png, ...: the mask outline over the input frame.
    #[arg(long)]
    pub overlay: bool,
    /// Replace OUT if it holds an earlier output of primtrack (never a
    /// folder holding anything else).
    #[arg(long)]
    pub force: bool,
}

/// `primtrack track`.
#[derive(Debug, Args, serde::Serialize)]
pub struct TrackArgs {
    /// Primitive set written by `primtrack learn`.
    #[arg(long)]
    pub primitives: PathBuf,
    /// Folder of silhouette PNGs (white person on black), tracked in name order.
    #[arg(long, conflicts_with = "video")]
    pub silhouettes: Option<PathBuf>,
    /// A video (anything ffmpeg decodes): silhouettes are extracted on the fly.
    #[arg(long)]
    pub video: Option<PathBuf>,
    /// Camera: a preset (front, side, top, diag; placed for the primitives'
    /// figure standing at the origin) or a camera JSON file (as `synth` writes).
    #[arg(long, default_value = "front")]
    pub camera: String,
    /// How a preset camera is raised and tilted.
    #[command(flatten)]
    pub view: ViewArgs,
    /// Whether the camera's elevation is estimated.
    #[command(flatten)]
    pub camera_search: primtrack::options::CameraSearchArgs,
    /// Output folder: frames.jsonl, motion.bvh, activity.png, run.json (and
    /// overlays/); must not exist or be empty (see --force).
    #[arg(long)]
    pub out: PathBuf,
    /// Replace OUT if it holds an earlier output of primtrack (never a
    /// folder holding anything else).
    #[arg(long)]
    pub force: bool,
    /// Worker threads (default: all cores). The output does not depend on it.
    #[arg(long, value_parser = primtrack::options::values::threads)]
    pub threads: Option<usize>,
    /// The tracker's settings.
    #[command(flatten)]
    pub tracker: TrackerArgs,
    /// How --video is turned into silhouettes (as for `primtrack silhouette`).
    #[command(flatten)]
    pub extract: ExtractArgs,
    /// Ground truth (`truth.jsonl` from `synth`): drawn in activity.png.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Also write overlays/000000.png...: observed silhouette, best pose and
    /// skeleton, and each primitive's best pose in a panel below.
    #[arg(long)]
    pub overlay: bool,
    /// Body radii file (JSON, as for `synth --body`).
    #[arg(long)]
    pub body: Option<PathBuf>,
    /// Frames per second of the input (for motion.bvh, run.json, the plot
    /// and the motion model). Default: the video's own rate (divided by
    /// --step), else the rate `silhouette` recorded in the folder's
    /// summary.json, else 30.
    #[arg(long, value_parser = primtrack::options::values::fps)]
    pub fps: Option<f64>,
}

/// `primtrack batch`.
#[derive(Debug, Args, serde::Serialize)]
pub struct BatchArgs {
    /// Primitive set written by `primtrack learn`.
    #[arg(long)]
    pub primitives: PathBuf,
    /// Batch folder: OUT/<video stem>/ per video (what `track` writes) and
    /// OUT/summary.json. An earlier batch's folder is resumed.
    #[arg(long)]
    pub out: PathBuf,
    /// Camera for every video the manifest gives none: a preset (front,
    /// side, top, diag) or a camera JSON file.
    #[arg(long, default_value = "front")]
    pub camera: String,
    /// How a preset camera is raised and tilted.
    #[command(flatten)]
    pub view: ViewArgs,
    /// Whether each video's camera elevation is estimated.
    #[command(flatten)]
    pub camera_search: primtrack::options::CameraSearchArgs,
    /// A CSV file with columns `video` and optional `background` and
    /// `camera` (relative paths from the manifest's folder).
    #[arg(long, conflicts_with = "videos")]
    pub manifest: Option<PathBuf>,
    /// The videos (anything ffmpeg decodes).
    #[arg(required_unless_present = "manifest")]
    pub videos: Vec<PathBuf>,
    /// Worker threads (default: all cores). The output does not depend on it.
    #[arg(long, value_parser = primtrack::options::values::threads)]
    pub threads: Option<usize>,
    /// The tracker's settings.
    #[command(flatten)]
    pub tracker: TrackerArgs,
    /// How the videos are turned into silhouettes (--background is the
    /// background of every video the manifest gives none).
    #[command(flatten)]
    pub extract: ExtractArgs,
    /// Body radii file (JSON, as for `synth --body`).
    #[arg(long)]
    pub body: Option<PathBuf>,
    /// Frames per second of every video; default each video's own rate.
    #[arg(long, value_parser = primtrack::options::values::fps)]
    pub fps: Option<f64>,
}

/// `primtrack demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output folder (must not exist or be empty; see --force).
    #[arg(long, default_value = "demo-out")]
    pub out: PathBuf,
    /// Replace OUT if it holds an earlier output of primtrack (never a
    /// folder holding anything else).
    #[arg(long)]
    pub force: bool,
    /// Seed of every random draw (take styles and tracking).
    #[arg(long, default_value_t = primtrack::demo::DEFAULT_SEED)]
    pub seed: u64,
    /// A shorter run: three activities of 2 s each.
    #[arg(long)]
    pub quick: bool,
    /// Particles per primitive (default 100).
    #[arg(long, value_parser = primtrack::options::values::particles)]
    pub particles: Option<usize>,
}

/// `primtrack eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Primitive set written by `primtrack learn` (not with --cv, which
    /// learns its own).
    #[arg(long, required_unless_present = "cv", conflicts_with = "cv")]
    pub primitives: Option<PathBuf>,
    /// Cross-validation: "styles" learns from every style but one and tests
    /// on that one, for each style; --test then gives every take of the
    /// vocabulary, in every style.
    #[arg(long, value_parser = ["styles"])]
    pub cv: Option<String>,
    /// With --cv: takes never learned from, tested in their style's split
    /// and in a last split learned from every style.
    #[arg(long, num_args = 1..)]
    pub held_out: Vec<PathBuf>,
    /// With --cv: variants of every take learned beside it, as `learn
    /// --augment` takes them (e.g. `0.6:1.6`).
    #[arg(long, default_value = "")]
    pub augment: String,
    /// With --cv: every split's set learned as `learn --joint-frames` does.
    #[arg(long)]
    pub joint_frames: bool,
    /// With --cv: share of variance every split's latent dimensions keep,
    /// as `learn --variance` takes it [default: learn's].
    #[arg(long, value_parser = primtrack::options::values::share)]
    pub variance: Option<f64>,
    /// Held-out BVH takes, rendered and tracked under every condition.
    #[arg(long, num_args = 1..)]
    pub test: Vec<PathBuf>,
    /// More takes tracked under the baseline only (other styles, other movements).
    #[arg(long, num_args = 1..)]
    pub also: Vec<PathBuf>,
    /// Camera preset of the baseline (front, side, top, diag); with
    /// --silhouettes, a camera JSON file or a preset.
    #[arg(long, default_value = "front")]
    pub camera: String,
    /// What each take's camera is placed by: `first-frame` (the figure
    /// standing there) or `whole-take` (every frame's figure stays in the
    /// image: for takes that travel). The tracker is given that camera.
    #[arg(long, default_value = "first-frame")]
    pub framing: String,
    /// Place every take's camera from this direction fixed in the world
    /// instead of in front of the take's first frame: degrees about the
    /// vertical from the world's forward axis (+z when y is up),
    /// counter-clockwise seen from above. A walk to the performer's left
    /// is then seen side on, as a camera set up in a room sees it.
    #[arg(long, value_parser = primtrack::options::values::finite, allow_negative_numbers = true)]
    pub azimuth: Option<f64>,
    /// Output folder: report.json, report.md and the plots (must not exist
    /// or be empty; see --force).
    #[arg(long)]
    pub out: PathBuf,
    /// Replace OUT if it holds an earlier output of primtrack (never a
    /// folder holding anything else).
    #[arg(long)]
    pub force: bool,
    /// Conditions, comma-separated (baseline always runs): baseline, every-3,
    /// every-10, top, side, diag, noise, body+20, body-20; or "all".
    #[arg(long, default_value = "all")]
    pub conditions: String,
    /// Rendered image size WIDTHxHEIGHT.
    #[arg(long, default_value = "320x240")]
    pub size: String,
    /// Most frames used of each take.
    #[arg(long, value_parser = primtrack::options::values::frames)]
    pub max_frames: Option<usize>,
    /// The tracker's settings.
    #[command(flatten)]
    pub tracker: TrackerArgs,
    /// Particle counts of the particles-against-accuracy table, comma-separated ("none" to skip).
    #[arg(long, default_value = "4,10,32,128,1000")]
    pub sweep: String,
    /// Most frames per take in that table.
    #[arg(long, value_parser = primtrack::options::values::frames, default_value_t = 120)]
    pub sweep_frames: usize,
    /// Skip the oracle (and the particle table, measured against it).
    #[arg(long)]
    pub no_oracle: bool,
    /// Frames timed for the exhaustive search over all primitives.
    #[arg(long, value_parser = primtrack::options::values::frames_or_none, default_value_t = 12)]
    pub timing_frames: usize,
    /// Changes of activity tracked for the switch delay: pairs of test
    /// takes of different activities, played one after the other (0: none).
    #[arg(long, value_parser = primtrack::options::values::frames_or_none, default_value_t = 6)]
    pub switches: usize,
    /// The Weizmann folder (index.json, masks/) to track its real silhouettes.
    #[arg(long)]
    pub weizmann: Option<PathBuf>,
    /// Folder of given silhouette PNGs (needs --truth).
    #[arg(long, requires = "truth")]
    pub silhouettes: Option<PathBuf>,
    /// `truth.jsonl` of the given silhouettes (as `synth` writes it).
    #[arg(long, requires = "silhouettes")]
    pub truth: Option<PathBuf>,
    /// Frames per second of the given silhouettes.
    #[arg(long, value_parser = primtrack::options::values::fps, default_value_t = 30.0)]
    pub fps: f64,
    /// Worker threads (default: all cores). The figures do not depend on it.
    #[arg(long, value_parser = primtrack::options::values::threads)]
    pub threads: Option<usize>,
}
