//! `cargo run --release --example primitives_heldout`
//!
//! Learns the ten Bandai dataset-2 activities from takes `normal_001..007`,
//! projects the held-out takes `normal_008..010` onto every primitive and
//! prints, per activity, the mean nearest-point error against its own
//! primitive and against the best other one, and the confusion table (share
//! of frames whose nearest point, by joint-angle error, lies in each
//! primitive). Exits non-zero when the data folder is missing.

use primtrack::datasets::BANDAI_ACTIVITIES as ACTIVITIES;
use primtrack::primitives::{self, LearnConfig, Take};
use primtrack::{bvh, datasets};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = datasets::find_data_dir()
        .ok_or("data folder not found (set PRIMTRACK_DATA)")?
        .join("bandai/bvh");
    let mut takes = Vec::new();
    for a in ACTIVITIES {
        for i in 1..=7 {
            let path = dir.join(format!("{a}_normal_{i:03}.bvh"));
            takes.push(Take {
                activity: a.to_string(),
                source: path.display().to_string(),
                bvh: bvh::read(&path)?,
            });
        }
    }
    let set = primitives::learn_set(&takes, &LearnConfig::default())?;
    println!("{:<22} {:>4} {:>8}", "primitive", "dims", "variance");
    for p in &set.primitives {
        println!(
            "{:<22} {:>4} {:>7.1}%",
            p.activity(),
            p.dims(),
            100.0 * p.variance_kept()
        );
    }
    println!();
    let n = ACTIVITIES.len();
    let mut confusion = vec![vec![0usize; n]; n];
    let mut own_best = 0;
    println!(
        "{:<22} {:>9} {:>9} {:>9} {:>9}  {:<22}",
        "held-out activity", "own_deg", "own_cm", "other_deg", "other_cm", "best other"
    );
    for (ai, a) in ACTIVITIES.iter().enumerate() {
        let mut err = vec![(0.0, 0.0); n];
        let mut frames = 0usize;
        for i in 8..=10 {
            let take = bvh::read(dir.join(format!("{a}_normal_{i:03}.bvh")))?;
            let proj = primitives::project(&set, &take.skeleton, &take.motion)?;
            let nf = take.motion.num_frames();
            for (p, e) in proj.iter().zip(err.iter_mut()) {
                for f in &p.frames {
                    e.0 += f.angle_error_deg;
                    e.1 += f.position_error;
                }
            }
            for f in 0..nf {
                let best = (0..n)
                    .min_by(|&x, &y| {
                        proj[x].frames[f]
                            .angle_error_deg
                            .total_cmp(&proj[y].frames[f].angle_error_deg)
                    })
                    .unwrap_or(0);
                confusion[ai][best] += 1;
            }
            frames += nf;
        }
        let mean: Vec<(f64, f64)> = err
            .iter()
            .map(|(d, c)| (d / frames as f64, c / frames as f64))
            .collect();
        let other = (0..n)
            .filter(|&j| j != ai)
            .min_by(|&x, &y| mean[x].0.total_cmp(&mean[y].0))
            .unwrap_or(0);
        if mean[ai].0 < mean[other].0 {
            own_best += 1;
        }
        println!(
            "{:<22} {:>9.2} {:>9.2} {:>9.2} {:>9.2}  {:<22}",
            a, mean[ai].0, mean[ai].1, mean[other].0, mean[other].1, ACTIVITIES[other]
        );
    }
    println!("\nown primitive closest on average for {own_best} of {n} activities");
    println!(
        "\nconfusion (rows: held-out activity; columns: primitive of the nearest point; % of frames)"
    );
    print!("{:<22}", "");
    for j in 0..n {
        print!(" {:>5}", format!("p{j}"));
    }
    println!();
    for (ai, row) in confusion.iter().enumerate() {
        let total: usize = row.iter().sum();
        print!("{:<22}", format!("{ai:>2} {}", ACTIVITIES[ai]));
        for c in row {
            print!(" {:>5.1}", 100.0 * *c as f64 / total.max(1) as f64);
        }
        println!();
    }
    Ok(())
}
