//! The conditions a test take is rendered under, and the rendering: a
//! held-out take played through `primtrack synth`'s pipeline (every n-th
//! frame, a preset camera placed by its first frame, optional silhouette
//! noise, a renderer body whose radii differ from the tracker's).

use crate::body::{BodyConfig, BodyModel};
use crate::bvh::Bvh;
use crate::camera::{Camera, Framing, Preset, Subject, View};
use crate::error::{Error, Result};
use crate::imgproc::Mask;
use crate::kinematics::{Pose, forward_kinematics_into};
use crate::synth::{FrameRenderer, Noise, NoiseConfig, build_sequence};
use glam::DVec3;
use serde::Serialize;
use std::path::PathBuf;

/// How a test take is rendered.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Condition {
    /// Its name in reports and on the command line.
    pub name: String,
    /// Every how many frames of the take are kept (fast movement).
    pub every: usize,
    /// The camera preset, placed by the take's first frame.
    pub camera: &'static str,
    /// Corrupt the silhouettes with [`NoiseConfig::default`].
    pub noise: bool,
    /// Factor on every radius of the renderer's body (the tracker keeps 1).
    pub body_scale: f64,
    /// Degrees the rendering camera is raised above the preset (looking at
    /// the figure); the tracker is given the level preset, not told.
    pub raised_deg: f64,
    /// The tracker estimates the preset's elevation from the first frames
    /// ([`crate::tracker::estimate_camera`]) instead of taking the level one.
    pub estimate_camera: bool,
    /// What the camera is placed by.
    pub framing: Framing,
    /// The camera's direction fixed in the world ([`View::azimuth_deg`]);
    /// `None`: in front of the first frame's figure.
    pub azimuth_deg: Option<f64>,
}

impl Condition {
    /// Every condition name [`Condition::parse`] knows, in report order.
    pub const NAMES: [&'static str; 11] = [
        "baseline",
        "every-3",
        "every-10",
        "top",
        "side",
        "diag",
        "noise",
        "body+20",
        "body-20",
        "raised-25",
        "raised-25-auto",
    ];

    /// The condition of a name, with `camera` as the baseline's preset.
    pub fn parse(name: &str, camera: Preset) -> Result<Condition> {
        let base = Condition {
            name: name.to_string(),
            every: 1,
            camera: preset_name(camera),
            noise: false,
            body_scale: 1.0,
            raised_deg: 0.0,
            estimate_camera: false,
            framing: Framing::FirstFrame,
            azimuth_deg: None,
        };
        Ok(match name {
            "baseline" => base,
            "every-3" => Condition { every: 3, ..base },
            "every-10" => Condition { every: 10, ..base },
            "top" | "side" | "diag" | "front" => Condition {
                camera: preset_name(Preset::from_name(name)?),
                ..base
            },
            "noise" => Condition {
                noise: true,
                ..base
            },
            "body+20" => Condition {
                body_scale: 1.2,
                ..base
            },
            "body-20" => Condition {
                body_scale: 0.8,
                ..base
            },
            "raised-25" => Condition {
                raised_deg: 25.0,
                ..base
            },
            "raised-25-auto" => Condition {
                raised_deg: 25.0,
                estimate_camera: true,
                ..base
            },
            _ => {
                return Err(Error::invalid(format!(
                    "unknown condition {name:?} (expected one of {})",
                    Condition::NAMES.join(", ")
                )));
            }
        })
    }

    /// What the condition changes, for reports.
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        if self.every > 1 {
            parts.push(format!("1 frame in {}", self.every));
        }
        parts.push(format!("camera {}", self.camera));
        if self.framing == Framing::WholeTake {
            parts.push("framing the whole take".to_string());
        }
        if let Some(a) = self.azimuth_deg {
            parts.push(format!("from azimuth {a} degrees"));
        }
        if self.raised_deg != 0.0 {
            let tracker = if self.estimate_camera {
                "the tracker estimating the camera"
            } else {
                "the tracker not told"
            };
            parts.push(format!("raised {:.0} degrees, {tracker}", self.raised_deg));
        }
        if self.noise {
            parts.push("noisy silhouettes".to_string());
        }
        if self.body_scale != 1.0 {
            parts.push(format!(
                "renderer radii {:+.0}%",
                100.0 * (self.body_scale - 1.0)
            ));
        }
        parts.join(", ")
    }
}

fn preset_name(p: Preset) -> &'static str {
    match p {
        Preset::Front => "front",
        Preset::Side => "side",
        Preset::Top => "top",
        Preset::Diag => "diag",
    }
}

/// A take rendered under a condition, with its ground truth.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// Silhouettes, one per kept frame.
    pub masks: Vec<Mask>,
    /// The kept frames' channels (the take's skeleton).
    pub frames: Vec<Vec<f64>>,
    /// Their world joint positions.
    pub joints: Vec<Vec<DVec3>>,
    /// Their activity (from the file name).
    pub activities: Vec<String>,
    /// The camera rendered with (and the oracle's).
    pub camera: Camera,
    /// The camera given to the tracker: the same, unless the condition
    /// hides it.
    pub tracker_camera: Camera,
    /// With the condition's `estimate_camera`: the preset and the figure it
    /// is placed by, for the tracker's candidate elevations.
    pub estimate_from: Option<(Preset, Subject)>,
    /// Kept frames per second of the take.
    pub fps: f64,
}

/// Renders `takes` (each read from its path) played one after another
/// with a `blend`-frame cross-fade ([`build_sequence`]) under `condition`
/// at `size`, keeping at most `max_frames` frames; noise is drawn from
/// `seed` and `stream`. The camera is placed by the first take's first
/// frame, errors name the first take's file, and each frame's activity is
/// its take's.
pub fn render(
    takes: &[(PathBuf, Bvh)],
    blend: usize,
    condition: &Condition,
    size: (usize, usize),
    max_frames: usize,
    seed: u64,
    stream: u64,
) -> Result<Rendered> {
    let (path, bvh) = takes
        .first()
        .map(|(p, b)| (p.as_path(), b))
        .ok_or_else(|| Error::invalid("no takes to render"))?;
    let seq = build_sequence(takes, blend, condition.every)?;
    let sk = &seq.skeleton;
    let config = BodyConfig {
        scale: condition.body_scale,
        ..BodyConfig::default()
    };
    let body = BodyModel::with_config(sk, &config)?;
    let preset = Preset::from_name(condition.camera)?;
    if condition.estimate_camera && condition.framing != Framing::FirstFrame {
        return Err(Error::invalid(format!(
            "condition {}: the tracker's camera estimate places the camera by the first frame",
            condition.name
        )));
    }
    let place = |view: View| {
        crate::camera::place(
            preset,
            view,
            condition.framing,
            sk,
            &body,
            &seq.frames,
            size,
        )
        .map_err(|e| Error::format(path, e.to_string()))
    };
    let level = View {
        azimuth_deg: condition.azimuth_deg,
        ..View::default()
    };
    let tracker_camera = place(level)?;
    let camera = if condition.raised_deg != 0.0 {
        place(level.raised_by(condition.raised_deg))?
    } else {
        tracker_camera
    };
    // Only the tracker's camera estimate needs the first frame's figure.
    let estimate_from = if condition.estimate_camera {
        let mut pose = Pose::default();
        forward_kinematics_into(sk, &seq.frames[0], &mut pose);
        let subject = crate::camera::subject_of(sk, &body, &pose)
            .map_err(|e| Error::format(path, e.to_string()))?;
        Some((preset, subject))
    } else {
        None
    };
    let n = seq.frames.len().min(max_frames);
    let noise = if condition.noise {
        Noise::Shared {
            config: NoiseConfig::default(),
            rng: crate::rng::stream(seed, &[0xE7A1, stream]),
        }
    } else {
        Noise::Off
    };
    let mut out = Rendered {
        masks: Vec::with_capacity(n),
        frames: seq.frames[..n].to_vec(),
        joints: Vec::with_capacity(n),
        activities: seq.activities[..n].to_vec(),
        camera,
        tracker_camera,
        estimate_from,
        fps: 1.0 / (bvh.motion.frame_time * condition.every as f64),
    };
    let mut frames = FrameRenderer::new(sk, &body, &out.camera, noise);
    for (i, f) in out.frames.iter().enumerate() {
        frames
            .render(i, f)
            .map_err(|e| Error::format(path, format!("frame {i}: {e}")))?;
        out.masks.push(frames.mask().clone());
        out.joints.push(frames.pose().positions.clone());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::parametric::{Activity, take};

    #[test]
    fn every_name_parses_and_unknown_ones_fail() {
        for n in Condition::NAMES {
            let c = Condition::parse(n, Preset::Front).unwrap();
            assert_eq!(c.name, n);
        }
        assert_eq!(
            Condition::parse("every-10", Preset::Front).unwrap().every,
            10
        );
        assert_eq!(
            Condition::parse("baseline", Preset::Side).unwrap().camera,
            "side"
        );
        let e = Condition::parse("sideways", Preset::Front).unwrap_err();
        assert!(e.to_string().contains("sideways"), "{e}");
    }

    #[test]
    fn conditions_change_what_they_say() {
        let bvh = take(Activity::WaveLeftHand, 0, 2.0, 1).unwrap();
        let path = std::path::Path::new("wave-left-hand_0.bvh");
        let r = |name: &str| {
            let c = Condition::parse(name, Preset::Front).unwrap();
            render(
                &[(path.to_path_buf(), bvh.clone())],
                0,
                &c,
                (96, 72),
                1000,
                3,
                0,
            )
            .unwrap()
        };
        let base = r("baseline");
        assert_eq!(base.masks.len(), bvh.motion.num_frames());
        assert!(base.activities.iter().all(|a| a == "wave-left-hand"));
        let fast = r("every-3");
        assert_eq!(fast.masks.len(), bvh.motion.num_frames().div_ceil(3));
        assert_eq!(fast.masks[1], base.masks[3]);
        assert!((fast.fps * 3.0 - base.fps).abs() < 1e-9);
        let area = |r: &Rendered| r.masks.iter().map(|m| m.count()).sum::<usize>();
        assert!(area(&r("body+20")) > area(&base));
        assert!(area(&r("body-20")) < area(&base));
        let noisy = r("noise");
        assert_ne!(noisy.masks, base.masks);
        assert_eq!(noisy.joints, base.joints);
        let top = r("top");
        assert_ne!(top.camera, base.camera);
        assert_eq!(base.tracker_camera, base.camera);
        // Rendered from 25 degrees above; the tracker keeps the level camera.
        let raised = r("raised-25");
        let up = DVec3::from_array(raised.camera.spec().up);
        assert!((raised.camera.pitch_deg(up) - 25.0).abs() < 1e-9);
        assert_eq!(raised.tracker_camera, base.camera);
        assert_ne!(raised.masks, base.masks);
        assert_eq!(raised.joints, base.joints);
        assert!(raised.estimate_from.is_none() && base.estimate_from.is_none());
        // The same rendering; the tracker gets the preset and the figure to
        // place its candidate cameras by.
        let auto = r("raised-25-auto");
        assert_eq!(auto.masks, raised.masks);
        let (preset, subject) = auto.estimate_from.unwrap();
        let level = Camera::preset(preset, &subject, 96, 72).unwrap();
        assert_eq!(level, base.camera);
    }
}
