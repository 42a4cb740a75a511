//! `primtrack learn --out DIR FILE.bvh...`.

use crate::args::LearnArgs;
use anyhow::Context;
use indicatif::{ProgressBar, ProgressIterator, ProgressStyle};
use primtrack::math::Axis;
use primtrack::primitives::{self, LearnConfig, Take};
use primtrack::{bvh, datasets};
use std::path::PathBuf;

/// Splits `NAME=FILE` (when the whole argument is not itself a file).
fn activity_and_file(arg: &str) -> (String, PathBuf) {
    let whole = PathBuf::from(arg);
    if !whole.exists()
        && let Some((name, file)) = arg.split_once('=')
    {
        return (name.to_string(), PathBuf::from(file));
    }
    (datasets::activity_of(&whole), whole)
}

pub fn run(a: LearnArgs) -> anyhow::Result<()> {
    let config = LearnConfig {
        segmentation: a.segment.parse()?,
        variance: a.variance,
        dims: a.dims,
        min_dims: a.min_dims,
        points_per_trajectory: a.points,
        up: Axis::from_name(&a.up)
            .with_context(|| format!("--up {:?}: expected x, y or z", a.up))?,
    };
    let inputs: Vec<(String, PathBuf)> = a.files.iter().map(|f| activity_and_file(f)).collect();
    for (name, file) in &inputs {
        primitives::check_activity_name(name)
            .with_context(|| format!("activity of {}", file.display()))?;
    }
    let files: Vec<&std::path::Path> = inputs.iter().map(|(_, f)| f.as_path()).collect();
    primtrack::fsio::check_not_input(&a.out, &files)?;
    // Refused before the work, not after it.
    primtrack::fsio::check_replaceable(&a.out, a.force)?;
    let bar = ProgressBar::new(inputs.len() as u64).with_style(ProgressStyle::with_template(
        "reading {pos}/{len} takes {wide_bar} {elapsed}",
    )?);
    let takes: Vec<Take> = inputs
        .iter()
        .progress_with(bar.clone())
        .map(|(activity, file)| {
            Ok(Take {
                activity: activity.clone(),
                source: file.display().to_string(),
                bvh: bvh::read(file)?,
            })
        })
        .collect::<primtrack::Result<_>>()?;
    bar.finish_and_clear();
    let spinner = ProgressBar::new_spinner().with_message("learning primitives");
    spinner.enable_steady_tick(std::time::Duration::from_millis(100));
    let set = primitives::learn_set(&takes, &config);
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
    eprintln!(
        "wrote {} primitives ({} segmentation) to {}",
        set.primitives.len(),
        config.segmentation,
        a.out.display()
    );
    Ok(())
}
