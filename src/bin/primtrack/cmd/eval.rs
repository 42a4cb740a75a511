//! `primtrack eval --primitives DIR --test FILE.bvh... --out OUT`.

use crate::args::EvalArgs;
use anyhow::{Context, bail};
use primtrack::body::BodyModel;
use primtrack::camera::{Camera, Framing, Preset};
use primtrack::eval::condition::Condition;
use primtrack::eval::{EvalConfig, Given};
use primtrack::options::parse_size;
use primtrack::output::track_folder::CameraChoice;
use primtrack::primitives::PrimitiveSet;
use std::path::Path;
use std::time::Instant;

pub fn run(a: EvalArgs) -> anyhow::Result<()> {
    super::with_threads(a.threads, || eval(&a))
}

fn eval(a: &EvalArgs) -> anyhow::Result<()> {
    // The options only --cv reads are refused here: clap's `requires` never
    // held for them.
    if a.cv.is_none() {
        let cv_only = [
            (!a.held_out.is_empty(), "--held-out"),
            (!a.augment.is_empty(), "--augment"),
            (a.joint_frames, "--joint-frames"),
            (a.variance.is_some(), "--variance"),
        ];
        if let Some((_, name)) = cv_only.iter().find(|(given, _)| *given) {
            bail!("{name} shapes what --cv learns: give it with --cv, or learn the set yourself");
        }
    }
    let mut inputs: Vec<&Path> = a
        .test
        .iter()
        .chain(&a.held_out)
        .chain(&a.also)
        .map(|p| p.as_path())
        .collect();
    inputs.extend(a.primitives.as_deref());
    inputs.extend(a.weizmann.as_deref());
    inputs.extend(a.silhouettes.as_deref());
    inputs.extend(a.truth.as_deref());
    primtrack::fsio::check_not_input(&a.out, &inputs)?;
    // Refused before hours of work, not after them.
    primtrack::fsio::check_replaceable(&a.out, a.force)?;
    let start = Instant::now();
    let log = |s: &str| eprintln!("[{:6.1} s] {s}", start.elapsed().as_secs_f64());
    let Some(primitives) = &a.primitives else {
        if a.silhouettes.is_some() {
            bail!("--silhouettes needs --primitives (not --cv)");
        }
        let cv = primtrack::eval::cv::CvConfig {
            takes: a.test.clone(),
            held_out: a.held_out.clone(),
            learn: primtrack::primitives::LearnConfig {
                augment: primtrack::primitives::Augment::parse_list(&a.augment)
                    .map_err(|e| anyhow::anyhow!("--{e}"))?,
                joint_frames: a.joint_frames,
                variance: a
                    .variance
                    .unwrap_or(primtrack::primitives::DEFAULT_VARIANCE),
                ..Default::default()
            },
        };
        let cfg = config(a, None)?;
        let report = primtrack::eval::cv::evaluate_cv(&cv, &cfg, &log)?;
        report.write(&a.out, a.force)?;
        println!("{}", report.summary());
        println!("report: {}", a.out.join("report.md").display());
        return Ok(());
    };
    let set = PrimitiveSet::load(primitives)?;
    let cfg = config(a, Some(&set))?;
    let report = primtrack::eval::evaluate(&set, &cfg, &log)?;
    primtrack::eval::write(&report, &set, &a.out, a.force)?;
    println!("{}", report.summary());
    println!("report: {}", a.out.join("report.md").display());
    Ok(())
}

fn config(a: &EvalArgs, set: Option<&PrimitiveSet>) -> anyhow::Result<EvalConfig> {
    let mut c = EvalConfig {
        tests: a.test.clone(),
        also: a.also.clone(),
        size: parse_size(&a.size)?,
        max_frames: a.max_frames.unwrap_or(usize::MAX),
        sweep_frames: a.sweep_frames,
        oracle: !a.no_oracle,
        timing_frames: a.timing_frames,
        switches: a.switches,
        weizmann: a.weizmann.clone(),
        tracker: a.tracker.config()?,
        ..EvalConfig::default()
    };
    if a.max_frames == Some(0) {
        bail!("--max-frames must be at least 1");
    }
    let preset = match CameraChoice::parse(&a.camera).map_err(|e| anyhow::anyhow!("--{e}"))? {
        CameraChoice::Preset(p, _) => Some(p),
        CameraChoice::File(_) | CameraChoice::Camera(_) => None,
    };
    if a.silhouettes.is_none() && preset.is_none() {
        bail!(
            "--camera {}: expected a preset ({}); a camera file goes with --silhouettes",
            a.camera,
            Preset::NAMES.join(", ")
        );
    }
    c.camera = preset.unwrap_or(Preset::Front);
    c.framing = Framing::from_name(&a.framing).map_err(|e| anyhow::anyhow!("--framing: {e}"))?;
    c.azimuth_deg = a.azimuth;
    c.conditions = if a.conditions.trim() == "all" {
        Condition::NAMES.to_vec()
    } else {
        a.conditions.split(',').map(str::trim).collect()
    }
    .iter()
    .map(|n| Condition::parse(n, c.camera))
    .collect::<Result<_, _>>()?;
    c.sweep = if a.sweep.trim() == "none" {
        Vec::new()
    } else {
        a.sweep
            .split(',')
            .map(|s| {
                s.trim()
                    .parse::<usize>()
                    .ok()
                    .filter(|&n| (1..=primtrack::particle::MAX_PARTICLES).contains(&n))
                    .with_context(|| {
                        format!(
                            "--sweep {:?}: expected counts in 1..={} like 4,10,32",
                            a.sweep,
                            primtrack::particle::MAX_PARTICLES
                        )
                    })
            })
            .collect::<anyhow::Result<_>>()?
    };
    if let (Some(dir), Some(truth)) = (&a.silhouettes, &a.truth) {
        let masks = primtrack::video::list_images(dir)?;
        if masks.is_empty() {
            bail!("{}: no silhouette images", dir.display());
        }
        let first = primtrack::imgproc::Mask::read(&masks[0])?;
        let set = set.context("--silhouettes needs --primitives")?;
        let camera = match preset {
            Some(p) => {
                let body = BodyModel::new(set.skeleton().context("the primitive set is empty")?);
                primtrack::tracker::preset_camera(
                    set,
                    &body,
                    p,
                    Default::default(),
                    (first.width, first.height),
                )?
            }
            None => Camera::read(Path::new(&a.camera))?,
        };
        if !(a.fps > 0.0 && a.fps.is_finite()) {
            bail!("--fps must be a positive number");
        }
        c.given = Some(Given {
            masks,
            truth: truth.clone(),
            camera,
            fps: a.fps,
        });
    }
    Ok(c)
}
