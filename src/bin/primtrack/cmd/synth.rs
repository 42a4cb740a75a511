//! `primtrack synth FILE.bvh... --camera PRESET|camera.json --size WxH --out DIR`.

use super::parse_size;
use crate::args::SynthArgs;
use anyhow::{Context, bail};
use primtrack::body::{BodyConfig, BodyModel};
use primtrack::camera::Camera;
use primtrack::kinematics::{Pose, forward_kinematics_into};
use primtrack::output::jsonl;
use primtrack::{bvh, camera::subject_of, fsio::AtomicFile, synth};
use std::io::Write as _;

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
    let mut pose = Pose::default();
    let camera = match super::camera_arg(&a.camera)? {
        super::CameraArg::Preset(preset) => {
            let (w, h) = parse_size(a.size.as_deref().unwrap_or("320x240"))?;
            forward_kinematics_into(sk, &seq.frames[0], &mut pose);
            let subject = subject_of(sk, &body, &pose)
                .with_context(|| format!("{}: frame 0", a.files[0].display()))?;
            Camera::preset(preset, &subject, w, h)?
        }
        super::CameraArg::File(path) => {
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
    let dir = out.path();
    let sil_dir = dir.join("silhouettes");
    std::fs::create_dir_all(&sil_dir).with_context(|| sil_dir.display().to_string())?;
    let ov_dir = dir.join("overlays");
    if a.overlay {
        std::fs::create_dir_all(&ov_dir).with_context(|| ov_dir.display().to_string())?;
    }
    camera.write(&dir.join("camera.json"))?;
    let truth_path = dir.join("truth.jsonl");
    let mut truth = AtomicFile::create(&truth_path)?;
    let names: Vec<String> = sk.joints.iter().map(|j| j.name.clone()).collect();
    let noise = if a.noise {
        synth::Noise::PerFrame {
            config: synth::NoiseConfig::default(),
            seed: a.seed,
        }
    } else {
        synth::Noise::Off
    };
    let mut renderer = synth::FrameRenderer::new(sk, &body, &camera, noise);
    for (i, (frame, activity)) in seq.frames.iter().zip(&seq.activities).enumerate() {
        renderer
            .render(i, frame)
            .with_context(|| format!("sequence frame {i} ({activity})"))?;
        let (mask, pose) = (renderer.mask(), renderer.pose());
        let name = format!("{i:06}.png");
        mask.write_png(&sil_dir.join(&name))?;
        if a.overlay {
            synth::overlay(mask, sk, pose, &camera).write_png(&ov_dir.join(&name))?;
        }
        let line = jsonl::truth_line(i, activity, &names, &pose.positions);
        writeln!(truth, "{line}").map_err(|e| primtrack::Error::io(&truth_path, e))?;
    }
    truth.commit()?;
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
