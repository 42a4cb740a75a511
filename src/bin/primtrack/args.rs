//! Command-line arguments (clap structs only).

use clap::{Args, Parser, Subcommand};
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
}

    /// Render BVH takes to silhouettes with ground truth (camera presets, noise, overlays).
    Synth(SynthArgs),
    /// Measure this machine's throughput (likelihood evaluations per second).
    Bench(BenchArgs),
}

/// `primtrack info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// The BVH file.
    pub file: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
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
    /// Output folder for the primitive set (replaced as a whole if it holds one).
    #[arg(long)]
    pub out: PathBuf,
    /// BVH takes: `FILE.bvh` (activity = file name up to the first `_`) or
    /// `NAME=FILE.bvh`.
    #[arg(required = true)]
    pub files: Vec<String>,
    /// How takes are cut into trajectories: `whole`, `auto` (cycles of
    /// periodic takes) or `window:N` (about N frames each).
    #[arg(long, default_value = "auto")]
    pub segment: String,
    /// Share of variance the latent dimension must keep, in (0, 1].
    #[arg(long, default_value_t = 0.9)]
    pub variance: f64,
    /// Fixed latent dimension (overrides --variance).
    #[arg(long)]
    pub dims: Option<usize>,
    /// Points each trajectory is resampled to.
    #[arg(long, default_value_t = 100)]
    pub points: usize,
    /// Vertical world axis of the takes: x, y or z.
    #[arg(long, default_value = "y")]
    pub up: String,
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
    /// Image size WxH for a preset (default 320x240); a camera file has its own.
    #[arg(long)]
    pub size: Option<String>,
    /// Output folder (must not exist yet, or be empty).
    #[arg(long)]
    pub out: PathBuf,
    /// Keep every Nth frame.
    #[arg(long, default_value_t = 1)]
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
    #[arg(long, default_value_t = 10)]
    pub blend: usize,
}

/// `primtrack bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}
