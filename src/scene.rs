//! A ready-made scoring scene for benchmarks: a Bandai figure in a real
//! pose, its body, a front camera framing it, the silhouette it casts (the
//! "observed" frame) and perturbed hypothesis poses to score against it;
//! [`track`] holds the tracking workload (primitives and a held-out take).

pub mod track;

use crate::body::{BodyModel, standard_figure};
use crate::bvh::Bvh;
use crate::camera::{Camera, Preset, subject_of};
use crate::error::{Error, Result};
use crate::imgproc::Mask;
use crate::kinematics::{Pose, forward_kinematics};
use crate::render::Renderer;
use rand::RngExt;

/// The take the benchmark scene uses when the data folder is present.
pub const BANDAI_TAKE: &str = "bandai/bvh/walk_normal_001.bvh";
/// Frame of [`BANDAI_TAKE`] used as the true pose.
pub const BANDAI_FRAME: usize = 30;

/// Everything needed to time rendering and scoring.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The motion the true pose comes from.
    pub bvh: Bvh,
    /// Where it came from (`<standard figure>` for the built-in one).
    pub source: String,
    /// The body.
    pub body: BodyModel,
    /// The true pose.
    pub truth: Pose,
    /// The front camera.
    pub camera: Camera,
    /// The silhouette of the true pose.
    pub observed: Mask,
    /// Hypotheses near the truth.
    pub hypotheses: Vec<Pose>,
}

impl Scene {
    /// The Bandai scene at `width x height` with `n` hypotheses: frame
    /// [`BANDAI_FRAME`] of [`BANDAI_TAKE`] from the data folder
    /// ([`crate::datasets::find_data_dir`]), or the built-in
    /// [`standard_figure`] when the folder is absent.
    pub fn bandai(width: usize, height: usize, n: usize, seed: u64) -> Result<Scene> {
        let (bvh, source, frame) = match crate::datasets::find_data_dir() {
            Some(d) if d.join(BANDAI_TAKE).is_file() => {
                let path = d.join(BANDAI_TAKE);
                let b = crate::bvh::read(&path)?;
                let f = BANDAI_FRAME.min(b.motion.num_frames().saturating_sub(1));
                (b, path.display().to_string(), f)
            }
            _ => (standard_figure()?, "<standard figure>".to_string(), 0),
        };
        if bvh.motion.num_frames() == 0 {
            return Err(Error::invalid(format!("{source}: no frames")));
        }
        let body = BodyModel::new(&bvh.skeleton);
        let values = bvh.motion.frame(frame).to_vec();
        let truth = forward_kinematics(&bvh.skeleton, &values);
        let subject = subject_of(&bvh.skeleton, &body, &truth)?;
        let camera = Camera::preset(Preset::Front, &subject, width, height)?;
        let observed = Renderer::new().render(&body, &truth, &camera)?;
        let mut rng = crate::rng::stream(seed, &[0x5CE0E]);
        let hypotheses = (0..n)
            .map(|_| {
                let mut v = values.clone();
                for j in &bvh.skeleton.joints {
                    for (k, c) in j.channels.iter().enumerate() {
                        if c.is_rotation() {
                            v[j.first_channel + k] += rng.random_range(-0.15..0.15);
                        }
                    }
                }
                forward_kinematics(&bvh.skeleton, &v)
            })
            .collect();
        Ok(Scene {
            bvh,
            source,
            body,
            truth,
            camera,
            observed,
            hypotheses,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_frames_the_figure() {
        let s = Scene::bandai(160, 120, 3, 1).unwrap();
        assert_eq!(s.hypotheses.len(), 3);
        let area = s.observed.count() as f64 / (160.0 * 120.0);
        assert!((0.03..0.3).contains(&area), "{area}");
        // The silhouette spans about 70% of the image height.
        let rows: Vec<usize> = (0..120)
            .filter(|&y| (0..160).any(|x| s.observed.get(x, y) != 0))
            .collect();
        let span = (rows[rows.len() - 1] - rows[0] + 1) as f64 / 120.0;
        assert!((0.6..0.8).contains(&span), "{span}");
    }
}
