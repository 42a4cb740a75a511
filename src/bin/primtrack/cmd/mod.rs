//! One module per subcommand.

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
        Command::Silhouette(a) => silhouette::run(*a),
        Command::Demo(a) => demo::run(a),
        Command::Eval(a) => eval::run(*a),
    }
}

/// Parses `--size WIDTHxHEIGHT`.
pub(crate) fn parse_size(s: &str) -> anyhow::Result<(usize, usize)> {
    use anyhow::Context;
    let (w, h) = s
        .split_once(['x', 'X'])
        .with_context(|| format!("--size {s:?}: expected WIDTHxHEIGHT, e.g. 320x240"))?;
    let w: usize = w
        .trim()
        .parse()
        .with_context(|| format!("--size {s:?}: bad width"))?;
    let h: usize = h
        .trim()
        .parse()
        .with_context(|| format!("--size {s:?}: bad height"))?;
    primtrack::imgproc::check_size(w, h).with_context(|| format!("--size {s:?}"))?;
    Ok((w, h))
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

/// The tracker's configuration from its command-line settings.
pub(crate) fn tracker_config(
    a: &crate::args::TrackerArgs,
) -> anyhow::Result<primtrack::tracker::TrackerConfig> {
    use primtrack::particle::resample::Resampling;
    let mut c = primtrack::tracker::TrackerConfig::default();
    if a.particles == 0 {
        anyhow::bail!("--particles must be at least 1");
    }
    c.filter.particles = a.particles;
    c.filter.resampling = match a.resampling.as_str() {
        "systematic" => Resampling::Systematic,
        _ => Resampling::Multinomial,
    };
    c.filter.motion.step_variance = a.step_variance;
    c.filter.motion.offset = a.step_offset;
    c.filter.motion.cross_scale = a.cross_scale;
    c.activity.likelihood.time_constant = a.time_constant;
    c.alternate = !a.no_alternate;
    c.min_person_pixels = a.min_pixels;
    c.seed = a.seed;
    if !(a.refine_heading >= 0.0 && a.refine_heading.is_finite()) {
        anyhow::bail!("--refine-heading must be a number of degrees, 0 or more");
    }
    c.positioning.refine_heading_deg = a.refine_heading;
    let m = &mut c.activity.motion;
    m.pose_sd = a.pose_sd;
    m.unknown_distance = (a.unknown_distance != 0.0).then_some(a.unknown_distance);
    m.unknown_fit = (a.unknown_fit != 0.0).then_some(a.unknown_fit);
    m.fit_sd = a.fit_sd;
    m.speed_min = a.speed_min;
    m.speed_max = a.speed_max;
    m.switch_prob = a.switch_prob;
    m.rhythm_gain = a.rhythm_gain;
    m.rhythm_penalty = a.rhythm_penalty;
    m.rhythm_threshold = a.rhythm_threshold;
    c.activity.validate()?;
    Ok(c)
}

/// What `--camera` names: a preset, or a camera JSON file.
pub(crate) enum CameraArg {
    /// A preset, placed for the figure.
    Preset(primtrack::camera::Preset),
    /// A camera file (as `synth` writes it).
    File(std::path::PathBuf),
}

/// Parses `--camera`: a preset name, or the path of an existing file.
pub(crate) fn camera_arg(s: &str) -> anyhow::Result<CameraArg> {
    use primtrack::camera::Preset;
    if let Ok(p) = Preset::from_name(s) {
        return Ok(CameraArg::Preset(p));
    }
    let path = std::path::Path::new(s);
    if path.is_file() {
        return Ok(CameraArg::File(path.to_path_buf()));
    }
    anyhow::bail!(
        "--camera {s:?}: not a preset ({}) nor a camera JSON file",
        Preset::NAMES.join(", ")
    )
}

/// The extraction options from their command-line settings.
pub(crate) fn extract_options(
    a: &crate::args::ExtractArgs,
) -> anyhow::Result<primtrack::extract::ExtractOptions> {
    use primtrack::extract::{Estimate, ExtractOptions};
    use primtrack::imgproc::background::BackgroundStat;
    use primtrack::imgproc::foreground::{ColorDistance, ExtractorConfig, Threshold};
    Ok(ExtractOptions {
        background: a.background.clone(),
        background_stat: match a.background_stat.as_deref() {
            Some("mean") => Some(BackgroundStat::Mean),
            Some("median") => Some(BackgroundStat::Median),
            _ => None,
        },
        estimate: if a.estimate == "border" {
            Estimate::Border(a.border_cols)
        } else {
            Estimate::Clip
        },
        config: ExtractorConfig {
            distance: if a.shadows {
                ColorDistance::SHADOW_DEFAULT
            } else {
                ColorDistance::Rgb
            },
            threshold: a.threshold.map_or(Threshold::Auto, Threshold::Fixed),
            min_auto_threshold: a.min_threshold,
            noise_factor: a.noise_factor,
            median: a.median,
            open: a.open,
            close: a.close,
            fill_holes: !a.no_fill_holes,
            largest_component: !a.all_components,
            adapt_rate: a.adapt,
        },
        calibration_frames: a.calibration_frames,
        range: primtrack::video::FrameRange {
            start: a.start,
            end: a.end,
            step: a.step,
        },
        size: a.size.as_deref().map(parse_size).transpose()?,
    })
}
