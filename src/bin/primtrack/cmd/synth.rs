//! `primtrack synth FILE.bvh... --camera PRESET|camera.json --size WxH --out DIR`.

use crate::args::SynthArgs;
use anyhow::{Context, bail};
use primtrack::body::{BodyConfig, BodyModel};
use primtrack::camera::{self, Camera, Framing};
use primtrack::options::parse_size;
use primtrack::output::synth_folder;
use primtrack::output::track_folder::CameraChoice;
use primtrack::{bvh, synth};

pub fn run(a: SynthArgs) -> anyhow::Result<()> {
    let mut inputs: Vec<&std::path::Path> = a.files.iter().map(|f| f.as_path()).collect();
    inputs.extend(a.body.as_deref());
    primtrack::fsio::check_not_input(&a.out, &inputs)?;
    primtrack::fsio::check_replaceable(&a.out, a.force)?;
    let mut takes = Vec::new();
    for f in &a.files {
        takes.push((f.clone(), bvh::read(f)?));
    }
    let seq = synth::build_sequence(&takes, a.blend, a.every)?;
    let sk = &seq.skeleton;
    let cfg = match &a.body {
        Some(p) => BodyConfig::read(p)?,
        None => BodyConfig::default(),
    };
    let body = BodyModel::with_config(sk, &cfg).with_context(|| {
        a.body
            .as_ref()
            .map_or("the default body".to_string(), |p| p.display().to_string())
    })?;
    let choice = CameraChoice::parse(&a.camera)
        .and_then(|c| c.with_view(a.view.view()))
        .map_err(|e| anyhow::anyhow!("--{e}"))?;
    let camera = match choice {
        CameraChoice::Preset(preset, view) => {
            let (w, h) = parse_size(a.size.as_deref().unwrap_or("320x240"))?;
            let framing = Framing::from_name(&a.framing)?;
            camera::place(preset, view, framing, sk, &body, &seq.frames, (w, h))
                .with_context(|| format!("{}", a.files[0].display()))?
        }
        CameraChoice::Camera(c) => c,
        CameraChoice::File(path) => {
            let c = Camera::read(&path)?;
            if let Some(s) = &a.size {
                let (w, h) = parse_size(s)?;
                if (w, h) != (c.width(), c.height()) {
                    bail!(
                        "--size {s} conflicts with {} ({}x{})",
                        a.camera,
                        c.width(),
                        c.height()
                    );
                }
            }
            c
        }
    };
    let out = primtrack::fsio::AtomicDir::create(&a.out, "synth", a.force)?;
    let noise = if a.noise {
        synth::Noise::PerFrame {
            config: synth::NoiseConfig::default(),
            seed: a.seed,
        }
    } else {
        synth::Noise::Off
    };
    synth_folder::write(out.path(), &seq, &body, &camera, noise, a.overlay)?;
    out.commit()?;
    eprintln!(
        "wrote {} frames of {}x{} silhouettes to {}",
        seq.frames.len(),
        camera.width(),
        camera.height(),
        a.out.display()
    );
    Ok(())
}
