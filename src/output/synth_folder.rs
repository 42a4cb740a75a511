//! The folder `primtrack synth` writes: `silhouettes/000000.png`, ...,
//! optionally `overlays/` (the skeleton drawn over each silhouette),
//! `camera.json` and `truth.jsonl` (each frame's activity and joints).

use crate::body::BodyModel;
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::fsio::AtomicFile;
use crate::output::jsonl;
use crate::synth::{self, FrameRenderer, Noise, Sequence};
use std::io::Write as _;
use std::path::Path;

/// Renders every frame of `seq` through `camera` with `noise` and writes
/// the folder's files into `dir` (an existing, empty folder: the staging
/// folder of an [`crate::fsio::AtomicDir`]), the overlays if `overlays`.
/// A frame that fails to render is an error naming it.
pub fn write(
    dir: &Path,
    seq: &Sequence,
    body: &BodyModel,
    camera: &Camera,
    noise: Noise,
    overlays: bool,
) -> Result<()> {
    let sk = &seq.skeleton;
    let sil_dir = dir.join("silhouettes");
    std::fs::create_dir_all(&sil_dir).map_err(|e| Error::io(&sil_dir, e))?;
    let ov_dir = dir.join("overlays");
    if overlays {
        std::fs::create_dir_all(&ov_dir).map_err(|e| Error::io(&ov_dir, e))?;
    }
    camera.write(&dir.join("camera.json"))?;
    let truth_path = dir.join("truth.jsonl");
    let mut truth = AtomicFile::create(&truth_path)?;
    let names: Vec<String> = sk.joints.iter().map(|j| j.name.clone()).collect();
    let mut renderer = FrameRenderer::new(sk, body, camera, noise);
    for (i, (frame, activity)) in seq.frames.iter().zip(&seq.activities).enumerate() {
        renderer.render(i, frame).map_err(|e| Error::Frame {
            index: i,
            source: Box::new(e),
        })?;
        let (mask, pose) = (renderer.mask(), renderer.pose());
        let name = format!("{i:06}.png");
        mask.write_png(&sil_dir.join(&name))?;
        if overlays {
            synth::overlay(mask, sk, pose, camera).write_png(&ov_dir.join(&name))?;
        }
        let line = jsonl::truth_line(i, activity, &names, &pose.positions);
        writeln!(truth, "{line}").map_err(|e| Error::io(&truth_path, e))?;
    }
    truth.commit()
}
