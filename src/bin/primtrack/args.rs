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
