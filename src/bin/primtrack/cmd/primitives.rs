//! `primtrack primitives DIR [--json] [--plot OUT.png] [--project FILE.bvh]`.

use crate::args::PrimitivesArgs;
use primtrack::bvh;
use primtrack::primitives::{self, PrimitiveSet};
use serde_json::json;

pub fn run(a: PrimitivesArgs) -> anyhow::Result<()> {
    let set = PrimitiveSet::load(&a.dir)?;
    if let Some(out) = &a.plot {
        let mut inputs = vec![a.dir.as_path()];
        inputs.extend(a.project.as_deref());
        primtrack::fsio::check_not_input(out, &inputs)?;
        plot(&set, out)?;
    }
    let mut report = serde_json::Map::new();
    let rows = primitives::describe(&set);
    report.insert("primitives".into(), json!(rows));
    if let Some(file) = &a.project {
        let take = bvh::read(file)?;
        let proj = primitives::project(&set, &take.skeleton, &take.motion)?;
        let frames = take.motion.num_frames();
        // Per frame, the primitive whose nearest point is closest in angle.
        let mut wins = vec![0usize; proj.len()];
        for f in 0..frames {
            let best = (0..proj.len()).min_by(|&i, &j| {
                proj[i].frames[f]
                    .angle_error_deg
                    .total_cmp(&proj[j].frames[f].angle_error_deg)
            });
            if let Some(b) = best {
                wins[b] += 1;
            }
        }
        let rows: Vec<_> = proj
            .iter()
            .zip(&wins)
            .map(|(p, w)| {
                let s = p.summary();
                json!({
                    "activity": s.activity,
                    "mean_angle_error_deg": s.mean_angle_error_deg,
                    "mean_position_error": s.mean_position_error,
                    "share_nearest": *w as f64 / frames.max(1) as f64,
                })
            })
            .collect();
        report.insert(
            "projection".into(),
            json!({"file": file.display().to_string(), "frames": frames, "primitives": rows}),
        );
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "{:<22} {:>4} {:>8} {:>6} {:>6} {:>9} {:>8}  joint_frames",
        "activity", "dims", "variance", "trajs", "points", "rms_deg", "travel"
    );
    for p in &set.primitives {
        // Figure heights per second; "-" for sets that did not record it.
        let travel = p
            .travel_speed()
            .map_or_else(|| "-".to_string(), |v| format!("{v:.2}"));
        let frames = p.joint_frame_names();
        println!(
            "{:<22} {:>4} {:>7.1}% {:>6} {:>6} {:>9.2} {:>8}  {}",
            p.activity(),
            p.dims(),
            100.0 * p.variance_kept(),
            p.num_trajectories(),
            p.num_points(),
            primitives::own_reconstruction(p),
            travel,
            if frames.is_empty() {
                "-".to_string()
            } else {
                frames.join(",")
            }
        );
    }
    if let Some(proj) = report.get("projection") {
        println!();
        println!(
            "projection of {} ({} frames)",
            proj["file"].as_str().unwrap_or(""),
            proj["frames"]
        );
        println!(
            "{:<22} {:>13} {:>13} {:>8}",
            "primitive", "angle_deg", "position", "nearest"
        );
        for r in proj["primitives"].as_array().into_iter().flatten() {
            println!(
                "{:<22} {:>13.2} {:>13.2} {:>7.1}%",
                r["activity"].as_str().unwrap_or(""),
                r["mean_angle_error_deg"].as_f64().unwrap_or(f64::NAN),
                r["mean_position_error"].as_f64().unwrap_or(f64::NAN),
                100.0 * r["share_nearest"].as_f64().unwrap_or(f64::NAN)
            );
        }
    }
    Ok(())
}

#[cfg(feature = "plot")]
fn plot(set: &PrimitiveSet, out: &std::path::Path) -> anyhow::Result<()> {
    primitives::plot_latent(set, out)?;
    eprintln!("wrote {}", out.display());
    Ok(())
}

#[cfg(not(feature = "plot"))]
fn plot(_: &PrimitiveSet, _: &std::path::Path) -> anyhow::Result<()> {
    anyhow::bail!("--plot needs primtrack built with the `plot` feature")
}
