//! One module per subcommand.

mod bench;
mod demo;
mod fk;
mod info;
mod learn;
mod primitives;
mod silhouette;
mod synth;
mod track;

use crate::args::{Cli, Command};

/// Runs the chosen subcommand.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Info(a) => info::run(a),
        Command::Fk(a) => fk::run(a),
        Command::Learn(a) => learn::run(a),
        Command::Primitives(a) => primitives::run(a),
        Command::Synth(a) => synth::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Track(a) => track::run(*a),
        Command::Silhouette(a) => silhouette::run(*a),
        Command::Demo(a) => demo::run(a),
    }
}
