//! One module per subcommand.

mod batch;
mod bench;
mod demo;
mod eval;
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
        Command::Batch(a) => batch::run(*a),
        Command::Silhouette(a) => silhouette::run(*a),
        Command::Demo(a) => demo::run(a),
        Command::Eval(a) => eval::run(*a),
    }
}

/// Runs `f` on a pool of `threads` workers (default: all cores).
pub(crate) fn with_threads<R: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> anyhow::Result<R> + Send,
) -> anyhow::Result<R> {
    use anyhow::Context;
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        if t == 0 {
            anyhow::bail!("--threads must be at least 1");
        }
        b = b.num_threads(t);
    }
    b.build().context("thread pool")?.install(f)
}
