//! Synthetic sequences: BVH takes played one after another (with a short
//! cross-fade), silhouette noise, and overlays of the skeleton for people to
//! look at. `primtrack synth` is these plus file writing.

use crate::body::BodyModel;
use crate::bvh::{Bvh, Skeleton};
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::imgproc::{Mask, RgbFrame};
use crate::kinematics::{Pose, forward_kinematics_into};
use crate::render::Renderer;
use rand::RngExt;
use std::path::PathBuf;

/// Frames of several takes as one sequence.
#[derive(Debug, Clone)]
pub struct Sequence {
    /// The common skeleton (the first take's).
    pub skeleton: Skeleton,
    /// Channel values per kept frame (radians).
    pub frames: Vec<Vec<f64>>,
    /// Activity of each kept frame (from its take's file name).
    pub activities: Vec<String>,
}

/// Plays `takes` one after another. The first `blend` frames of every take
/// after the first fade in from the previous take's last frame (linear in
/// channel values, angles unwrapped to the nearest turn), then every
/// `every`-th frame of the whole sequence is kept.
///
/// Fails when a take has no frames or a skeleton different from the first's.
pub fn build_sequence(takes: &[(PathBuf, Bvh)], blend: usize, every: usize) -> Result<Sequence> {
    let Some((_, first)) = takes.first() else {
        return Err(Error::invalid("no BVH files given"));
    };
    if every == 0 {
        return Err(Error::invalid("--every must be at least 1"));
    }
    let skeleton = first.skeleton.clone();
    let rot: Vec<bool> = skeleton
        .joints
        .iter()
        .flat_map(|j| j.channels.iter().map(|c| c.is_rotation()))
        .collect();
    let mut all: Vec<(Vec<f64>, String)> = Vec::new();
    for (path, b) in takes {
        if !b.skeleton.same_topology(&skeleton) {
            return Err(Error::format(
                path,
                "skeleton differs from the first file's; takes of one sequence need the same rig",
            ));
        }
        if b.motion.num_frames() == 0 {
            return Err(Error::format(path, "no frames"));
        }
        let activity = crate::datasets::activity_of(path);
        let prev = all.last().map(|(f, _)| f.clone());
        for (i, f) in b.motion.frames().enumerate() {
            let mut v = f.to_vec();
            if let Some(p) = &prev
                && i < blend
            {
                let a = (i + 1) as f64 / (blend + 1) as f64;
                for (k, x) in v.iter_mut().enumerate() {
                    let target = if rot[k] {
                        crate::angles::unwrap_angle(p[k], *x)
                    } else {
                        *x
                    };
                    *x = p[k] + (target - p[k]) * a;
                }
            }
            all.push((v, activity.clone()));
        }
    }
    let (frames, activities) = all.into_iter().step_by(every).unzip();
    Ok(Sequence {
        skeleton,
        frames,
        activities,
    })
}

/// Silhouette corruption, as from a poor background subtraction.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseConfig {
    /// Fraction of pixels flipped at random. Default 0.005.
    pub salt_pepper: f64,
    /// Most random discs added or cut out per frame. Default 3.
    pub max_blobs: usize,
    /// Largest blob radius, as a fraction of the image height. Default 0.04.
    pub max_blob_radius: f64,
    /// Randomly erode or dilate the mask by one pixel (or leave it). Default true.
    pub morphology: bool,
}

impl Default for NoiseConfig {
    fn default() -> Self {
        NoiseConfig {
            salt_pepper: 0.005,
            max_blobs: 3,
            max_blob_radius: 0.04,
            morphology: true,
        }
    }
}

/// How silhouette noise is drawn over a sequence's frames.
#[derive(Debug, Clone)]
pub enum Noise {
    /// Clean silhouettes.
    Off,
    /// Frame `i` from its own stream, `rng::stream(seed, &[i])`: a frame's
    /// noise does not depend on the frames before it (`primtrack synth`).
    PerFrame {
        /// What to draw.
        config: NoiseConfig,
        /// The user's seed.
        seed: u64,
    },
    /// Every frame from one stream, in frame order (the evaluation's
    /// conditions, whose figures are recorded with it).
    Shared {
        /// What to draw.
        config: NoiseConfig,
        /// The stream.
        rng: crate::rng::Rng,
    },
}

/// Renders the frames of a sequence one at a time: forward kinematics, the
/// silhouette through the camera, then the noise. The one way every command
/// that plays motion as silhouettes (`synth`, the demo, eval's conditions,
/// the benchmark scenes) renders a frame; it keeps its buffers between
/// frames.
pub struct FrameRenderer<'a> {
    skeleton: &'a Skeleton,
    body: &'a BodyModel,
    camera: &'a Camera,
    noise: Noise,
    renderer: Renderer,
    pose: Pose,
    mask: Mask,
}

impl<'a> FrameRenderer<'a> {
    /// A renderer of frames of `skeleton`, covered by `body`, seen through
    /// `camera`.
    pub fn new(
        skeleton: &'a Skeleton,
        body: &'a BodyModel,
        camera: &'a Camera,
        noise: Noise,
    ) -> Self {
        FrameRenderer {
            skeleton,
            body,
            camera,
            noise,
            renderer: Renderer::new(),
            pose: Pose::default(),
            mask: Mask::new(camera.width(), camera.height()),
        }
    }

    /// Renders frame `index` of the sequence, whose channel values are
    /// `frame`, into [`FrameRenderer::mask`] and [`FrameRenderer::pose`].
    pub fn render(&mut self, index: usize, frame: &[f64]) -> Result<()> {
        forward_kinematics_into(self.skeleton, frame, &mut self.pose);
        self.renderer
            .render_into(self.body, &self.pose, self.camera, &mut self.mask)?;
        match &mut self.noise {
            Noise::Off => {}
            Noise::PerFrame { config, seed } => add_noise(
                &mut self.mask,
                config,
                &mut crate::rng::stream(*seed, &[index as u64]),
            ),
            Noise::Shared { config, rng } => add_noise(&mut self.mask, config, rng),
        }
        Ok(())
    }

    /// The silhouette of the frame last rendered.
    pub fn mask(&self) -> &Mask {
        &self.mask
    }

    /// The pose of the frame last rendered.
    pub fn pose(&self) -> &Pose {
        &self.pose
    }
}

/// Corrupts `mask` in place: erosion or dilation, then blobs, then
/// salt-and-pepper, all drawn from `rng`.
pub fn add_noise(mask: &mut Mask, cfg: &NoiseConfig, rng: &mut crate::rng::Rng) {
    let (w, h) = (mask.width, mask.height);
    if w == 0 || h == 0 {
        return;
    }
    if cfg.morphology {
        match rng.random_range(0..3) {
            0 => morph(mask, false),
            1 => morph(mask, true),
            _ => {}
        }
    }
    let blobs = if cfg.max_blobs > 0 {
        rng.random_range(0..=cfg.max_blobs)
    } else {
        0
    };
    for _ in 0..blobs {
        let r = rng.random_range(1.0..(cfg.max_blob_radius * h as f64).max(1.5));
        let cx = rng.random_range(0.0..w as f64);
        let cy = rng.random_range(0.0..h as f64);
        let v = rng.random_range(0..2u8);
        let (y0, y1) = ((cy - r).max(0.0) as usize, ((cy + r) as usize).min(h - 1));
        let (x0, x1) = ((cx - r).max(0.0) as usize, ((cx + r) as usize).min(w - 1));
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
                if dx * dx + dy * dy <= r * r {
                    mask.data[y * w + x] = v;
                }
            }
        }
    }
    if cfg.salt_pepper > 0.0 {
        for v in &mut mask.data {
            if rng.random_bool(cfg.salt_pepper.min(1.0)) {
                *v ^= 1;
            }
        }
    }
}

/// Dilation (`grow`) or erosion by the 3x3 cross; outside the image counts
/// as background.
pub fn morph(mask: &mut Mask, grow: bool) {
    let (w, h) = (mask.width, mask.height);
    let src = mask.data.clone();
    let at = |x: isize, y: isize| -> u8 {
        if x < 0 || y < 0 || x >= w as isize || y >= h as isize {
            0
        } else {
            src[y as usize * w + x as usize]
        }
    };
    for y in 0..h as isize {
        for x in 0..w as isize {
            let n = [
                at(x, y),
                at(x - 1, y),
                at(x + 1, y),
                at(x, y - 1),
                at(x, y + 1),
            ];
            mask.data[y as usize * w + x as usize] = if grow {
                n.iter().any(|&v| v != 0) as u8
            } else {
                n.iter().all(|&v| v != 0) as u8
            };
        }
    }
}

/// The silhouette in grey with the skeleton's bones (red) and joints (yellow)
/// drawn over it, for people to check a sequence by eye.
pub fn overlay(mask: &Mask, skeleton: &Skeleton, pose: &Pose, camera: &Camera) -> RgbFrame {
    let mut img = RgbFrame::new(mask.width, mask.height);
    for (px, &m) in img.data.chunks_exact_mut(3).zip(&mask.data) {
        let g = if m != 0 { 110 } else { 0 };
        px.copy_from_slice(&[g, g, g]);
    }
    let keep = |i: usize| {
        !matches!(
            crate::body::joint_role(&skeleton.joints[i].name),
            crate::body::JointRole::Skip
        )
    };
    for (i, j) in skeleton.joints.iter().enumerate() {
        if let Some(p) = j.parent
            && keep(i)
            && keep(p)
            && let (Some(a), Some(b)) = (
                camera.project(pose.positions[p]),
                camera.project(pose.positions[i]),
            )
        {
            draw_line(&mut img, a, b, [230, 40, 40]);
        }
    }
    for (i, p) in pose.positions.iter().enumerate() {
        if keep(i)
            && let Some(q) = camera.project(*p)
        {
            for (dx, dy) in [(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)] {
                put(&mut img, q.x as i64 + dx, q.y as i64 + dy, [250, 220, 0]);
            }
        }
    }
    img
}

fn put(img: &mut RgbFrame, x: i64, y: i64, c: [u8; 3]) {
    if x >= 0 && y >= 0 && (x as usize) < img.width && (y as usize) < img.height {
        let i = (y as usize * img.width + x as usize) * 3;
        img.data[i..i + 3].copy_from_slice(&c);
    }
}

fn draw_line(img: &mut RgbFrame, a: glam::DVec2, b: glam::DVec2, c: [u8; 3]) {
    let d = b - a;
    // Lines far outside the image are cut to a bounded number of steps.
    let steps = d
        .abs()
        .max_element()
        .ceil()
        .min(4.0 * (img.width + img.height) as f64) as usize;
    for k in 0..=steps {
        let p = a + d * (k as f64 / steps.max(1) as f64);
        put(img, p.x.floor() as i64, p.y.floor() as i64, c);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn take(name: &str, values: &[f64]) -> (PathBuf, Bvh) {
        let text = format!(
            "HIERARCHY\nROOT Hips\n{{\nOFFSET 0 0 0\nCHANNELS 2 Xposition Yrotation\nEnd Site\n{{\nOFFSET 0 10 0\n}}\n}}\nMOTION\nFrames: {}\nFrame Time: 0.1\n{}\n",
            values.len() / 2,
            values
                .chunks(2)
                .map(|c| format!("{} {}", c[0], c[1]))
                .collect::<Vec<_>>()
                .join("\n")
        );
        (
            PathBuf::from(name),
            crate::bvh::parse(text.as_bytes(), name).unwrap(),
        )
    }

    #[test]
    fn takes_play_in_order_with_a_blend_and_every() {
        let a = take("walk_normal_001.bvh", &[0.0, 0.0, 1.0, 0.0]);
        let b = take("run_normal_001.bvh", &[10.0, 0.0, 10.0, 0.0, 10.0, 0.0]);
        let s = build_sequence(&[a.clone(), b.clone()], 2, 1).unwrap();
        let x: Vec<f64> = s.frames.iter().map(|f| f[0]).collect();
        // Fade from 1 towards 10 over two frames: 1 + 9/3, 1 + 18/3.
        assert_eq!(x, vec![0.0, 1.0, 4.0, 7.0, 10.0]);
        assert_eq!(s.activities, vec!["walk", "walk", "run", "run", "run"]);
        let s = build_sequence(&[a, b], 0, 2).unwrap();
        assert_eq!(
            s.frames.iter().map(|f| f[0]).collect::<Vec<_>>(),
            vec![0.0, 10.0, 10.0]
        );
    }

    #[test]
    fn blend_takes_the_short_way_round() {
        let d = std::f64::consts::PI / 180.0;
        let a = take("a_1.bvh", &[0.0, 179.0]);
        let b = take("b_1.bvh", &[0.0, -179.0]);
        let s = build_sequence(&[a, b], 1, 1).unwrap();
        assert!(
            (s.frames[1][1] - 180.0 * d).abs() < 1e-9,
            "{}",
            s.frames[1][1] / d
        );
    }

    #[test]
    fn noise_is_seeded_and_changes_the_mask() {
        let mut m = Mask::new(64, 48);
        for y in 10..40 {
            for x in 20..40 {
                m.set(x, y, 1);
            }
        }
        let cfg = NoiseConfig::default();
        let (mut a, mut b, mut c) = (m.clone(), m.clone(), m.clone());
        add_noise(&mut a, &cfg, &mut crate::rng::stream(1, &[0]));
        add_noise(&mut b, &cfg, &mut crate::rng::stream(1, &[0]));
        add_noise(&mut c, &cfg, &mut crate::rng::stream(2, &[0]));
        assert_eq!(a, b);
        assert_ne!(a, m);
        assert_ne!(a, c);
        let mut e = m.clone();
        morph(&mut e, false);
        assert_eq!(e.count(), 28 * 18);
        let mut g = m.clone();
        morph(&mut g, true);
        assert_eq!(g.count(), 30 * 20 + 2 * 30 + 2 * 20);
    }
}
