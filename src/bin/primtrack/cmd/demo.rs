//! `primtrack demo [--out DIR] [--seed N] [--quick] [--particles N]`.

use crate::args::DemoArgs;
use anyhow::bail;
use primtrack::demo::{self, DemoConfig};

pub fn run(a: DemoArgs) -> anyhow::Result<()> {
    let mut cfg = if a.quick {
        DemoConfig::quick()
    } else {
        DemoConfig::default()
    };
    cfg.seed = a.seed;
    if let Some(p) = a.particles {
        if p == 0 {
            bail!("--particles must be at least 1");
        }
        cfg.particles = p;
    }
    eprintln!(
        "demo: learning {} activities, tracking a sequence of {} (seed {})...",
        cfg.activities.len(),
        cfg.sequence.len(),
        cfg.seed
    );
    let report = demo::run(&cfg, &a.out, a.force)?;
    eprint!("{}", report.summary());
    eprintln!(
        "wrote {} (report.md, report.json, activity.png, overlays.gif, frames.jsonl, motion.bvh, primitives/, sequence/)",
        a.out.display()
    );
    Ok(())
}
