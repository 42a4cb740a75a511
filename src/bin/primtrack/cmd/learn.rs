//! `primtrack learn --out DIR FILE.bvh...`.

use crate::args::LearnArgs;
use indicatif::{ProgressBar, ProgressStyle};
use primtrack::primitives;
use std::path::PathBuf;

pub fn run(a: LearnArgs) -> anyhow::Result<()> {
    let config = a.learn.config()?;
    let inputs: Vec<(String, PathBuf)> = a
        .files
        .iter()
        .map(|f| primitives::activity_and_file(f))
        .collect::<primtrack::Result<_>>()?;
    let mut files: Vec<&std::path::Path> = inputs.iter().map(|(_, f)| f.as_path()).collect();
    files.extend(a.learn.files());
    primtrack::fsio::check_not_input(&a.out, &files)?;
    // Refused before the work, not after it.
    primtrack::fsio::check_replaceable(&a.out, a.force)?;
    let spinner = ProgressBar::new_spinner().with_message("learning primitives");
    let bar = ProgressBar::new(inputs.len() as u64).with_style(ProgressStyle::with_template(
        "reading {pos}/{len} takes {wide_bar} {elapsed}",
    )?);
    let set = a.learn.learn(&inputs, || {
        bar.inc(1);
        if bar.position() == bar.length().unwrap_or(0) {
            bar.finish_and_clear();
            spinner.enable_steady_tick(std::time::Duration::from_millis(100));
        }
    });
    bar.finish_and_clear();
    spinner.finish_and_clear();
    let set = set?;
    if a.force {
        set.save_replacing(&a.out)?;
    } else {
        set.save(&a.out)?;
    }
    println!(
        "{:<22} {:>5} {:>6} {:>6} {:>4} {:>8} {:>9}",
        "activity", "takes", "trajs", "points", "dims", "variance", "rms_deg"
    );
    for p in &set.primitives {
        println!(
            "{:<22} {:>5} {:>6} {:>6} {:>4} {:>7.1}% {:>9.2}",
            p.activity(),
            p.provenance().files.len(),
            p.num_trajectories(),
            p.num_points(),
            p.dims(),
            100.0 * p.variance_kept(),
            primitives::own_reconstruction(p)
        );
    }
    let variants = if config.augment.is_empty() {
        String::new()
    } else {
        format!(
            ", each take also at {}",
            primtrack::primitives::Augment::list_to_string(&config.augment)
        )
    };
    eprintln!(
        "wrote {} primitives ({} segmentation{variants}) to {}",
        set.primitives.len(),
        config.segmentation,
        a.out.display()
    );
    Ok(())
}
