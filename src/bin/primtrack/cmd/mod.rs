//! One module per subcommand.

mod fk;
mod info;
mod silhouette;

use crate::args::{Cli, Command};

/// Runs the chosen subcommand.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Info(a) => info::run(a),
        Command::Fk(a) => fk::run(a),
        Command::Silhouette(a) => silhouette::run(*a),
    }
}
