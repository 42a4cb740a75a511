//! What a preset camera is placed by: the first frame's figure (a camera
//! set up for a person standing there), or every frame's, so that a person
//! who walks, runs or turns stays in the image for the whole take.

use super::{Camera, PRESET_FILL, Preset, Subject, View, subject_of};
use crate::body::{BodyModel, bounds};
use crate::bvh::Skeleton;
use crate::error::{Error, Result};
use crate::kinematics::{Pose, forward_kinematics_into};
use glam::DVec3;
use serde::Serialize;

/// What a preset camera is placed by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Framing {
    /// The figure of the first frame, as a camera set up for a person
    /// standing there.
    #[default]
    FirstFrame,
    /// Every frame's figure: looking at the middle of the space the take
    /// moves through, from the first frame's facing, far enough back that
    /// each frame's figure fits the preset's share of the image.
    WholeTake,
}

impl Framing {
    /// Every framing's name.
    pub const NAMES: [&'static str; 2] = ["first-frame", "whole-take"];

    /// The framing of a name (`first-frame`, `whole-take`).
    pub fn from_name(name: &str) -> Result<Framing> {
        match name {
            "first-frame" => Ok(Framing::FirstFrame),
            "whole-take" => Ok(Framing::WholeTake),
            _ => Err(Error::invalid(format!(
                "unknown framing {name:?} (expected one of {})",
                Framing::NAMES.join(", ")
            ))),
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Framing::FirstFrame => "first-frame",
            Framing::WholeTake => "whole-take",
        }
    }
}

/// The camera of `preset` and `view` for the take `frames` (channels of
/// `skeleton`, figure of `body`), placed as `framing` says.
pub fn place(
    preset: Preset,
    view: View,
    framing: Framing,
    skeleton: &Skeleton,
    body: &BodyModel,
    frames: &[Vec<f64>],
    size: (usize, usize),
) -> Result<Camera> {
    let first = frames
        .first()
        .ok_or_else(|| Error::invalid("no frames to place a camera by"))?;
    let mut pose = Pose::default();
    forward_kinematics_into(skeleton, first, &mut pose);
    let subject =
        subject_of(skeleton, body, &pose).map_err(|e| Error::invalid(format!("frame 0: {e}")))?;
    match framing {
        Framing::FirstFrame => Camera::preset_view(preset, view, &subject, size.0, size.1),
        Framing::WholeTake => {
            let mut figures = Vec::with_capacity(frames.len());
            for (i, f) in frames.iter().enumerate() {
                forward_kinematics_into(skeleton, f, &mut pose);
                let caps = body
                    .capsules(&pose)
                    .map_err(|e| Error::invalid(format!("frame {i}: {e}")))?;
                figures.push(bounds(&caps).ok_or_else(|| {
                    Error::invalid(format!("frame {i}: figure has no finite capsules"))
                })?);
            }
            Camera::preset_framing(preset, view, &subject, &figures, size.0, size.1)
        }
    }
}

impl Camera {
    /// [`Camera::preset_view`] for a figure that moves: looking at the
    /// centre of every box of `figures` (each frame's figure, lowest and
    /// highest corner), from the direction `subject` (the first frame's)
    /// gives, and as close as it can be with every corner of every box
    /// inside the middle [`PRESET_FILL`] of the image, both ways, and at
    /// least one figure height in front of the camera. A still figure gets
    /// about the preset's own distance. The view's pitch must be left out:
    /// the camera looks at the centre.
    pub fn preset_framing(
        preset: Preset,
        view: View,
        subject: &Subject,
        figures: &[(DVec3, DVec3)],
        width: usize,
        height: usize,
    ) -> Result<Camera> {
        if view.pitch_deg.is_some() {
            return Err(Error::invalid(
                "a camera framing the whole take looks at its centre: give an elevation, not a pitch",
            ));
        }
        let (mut lo, mut hi) = figures
            .first()
            .copied()
            .ok_or_else(|| Error::invalid("no figures to frame"))?;
        for (a, b) in figures {
            lo = lo.min(*a);
            hi = hi.max(*b);
        }
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(Error::invalid("figures to frame must be finite"));
        }
        let centred = Subject {
            centre: (lo + hi) / 2.0,
            ..*subject
        };
        // The axes of a camera looking at the centre from the preset's
        // direction do not depend on its distance; only the depths do.
        let probe = Camera::preset_view(preset, view, &centred, width, height)?;
        let away = -probe.forward;
        let half_w = PRESET_FILL * width as f64 / 2.0 / probe.spec.fx;
        let half_h = PRESET_FILL * height as f64 / 2.0 / probe.spec.fy;
        let mut dist = subject.height;
        for (a, b) in figures {
            for p in corners(*a, *b) {
                let v = p - centred.centre;
                // Depth of the corner at distance d: d - v.away.
                let along = v.dot(away);
                let need = (v.dot(probe.right).abs() / half_w)
                    .max(v.dot(probe.down).abs() / half_h)
                    .max(subject.height);
                dist = dist.max(along + need);
            }
        }
        let position = centred.centre + away * dist;
        Camera::new(super::CameraSpec {
            position: position.to_array(),
            ..probe.spec
        })
    }
}

/// The eight corners of the box from `lo` to `hi`.
fn corners(lo: DVec3, hi: DVec3) -> impl Iterator<Item = DVec3> {
    (0..8).map(move |k| {
        DVec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn standing(at: DVec3) -> (DVec3, DVec3) {
        (
            at - DVec3::new(25.0, 0.0, 15.0),
            at + DVec3::new(25.0, 170.0, 15.0),
        )
    }

    fn subject() -> Subject {
        Subject {
            centre: DVec3::new(0.0, 85.0, 0.0),
            height: 170.0,
            forward: DVec3::Z,
            up: DVec3::Y,
        }
    }

    /// Each corner's image position as a share of the preset's half
    /// extent from the image centre (1 on the frame's edge).
    fn reach(c: &Camera, figures: &[(DVec3, DVec3)]) -> f64 {
        let mut worst: f64 = 0.0;
        for (a, b) in figures {
            for p in corners(*a, *b) {
                let px = c.project(p).expect("every corner in front of the camera");
                let dx = (px.x - c.principal().x).abs() / (PRESET_FILL * c.width() as f64 / 2.0);
                let dy = (px.y - c.principal().y).abs() / (PRESET_FILL * c.height() as f64 / 2.0);
                worst = worst.max(dx).max(dy);
            }
        }
        worst
    }

    #[test]
    fn a_walk_towards_the_camera_stays_in_the_frame_and_touches_its_edge() {
        // Walking 6 m along +z (towards a front camera) and 2 m sideways.
        let figures: Vec<_> = (0..=60)
            .map(|i| standing(DVec3::new(2.0 * i as f64, 0.0, 10.0 * i as f64)))
            .collect();
        for preset in [Preset::Front, Preset::Side, Preset::Diag, Preset::Top] {
            for view in [View::default(), View::raised(25.0)] {
                let c =
                    Camera::preset_framing(preset, view, &subject(), &figures, 320, 240).unwrap();
                let r = reach(&c, &figures);
                assert!(r <= 1.0 + 1e-9, "{preset:?} {view:?}: reach {r}");
                assert!(
                    r > 1.0 - 1e-9,
                    "{preset:?} {view:?}: not as close as it can be ({r})"
                );
                // The first frame's preset loses the walker.
                let first = Camera::preset_view(preset, view, &subject(), 320, 240).unwrap();
                if preset == Preset::Front {
                    assert!(figures.iter().any(|(a, b)| first.project(*a).is_none()
                        || first.project(*b).is_none()
                        || reach(&first, &[(*a, *b)]) > 1.5));
                }
            }
        }
    }

    #[test]
    fn a_still_figure_gets_about_the_presets_distance() {
        let fig = [standing(DVec3::ZERO)];
        let framed =
            Camera::preset_framing(Preset::Front, View::default(), &subject(), &fig, 320, 240)
                .unwrap();
        let preset = Camera::preset(Preset::Front, &subject(), 320, 240).unwrap();
        let d = |c: &Camera| (c.position() - subject().centre).length();
        // The box's front corners are nearer the camera than its centre.
        assert!((d(&framed) / d(&preset) - 1.0).abs() < 0.05);
        assert_eq!(framed.forward(), preset.forward());
    }

    #[test]
    fn a_pitch_and_no_figures_are_refused() {
        let fig = [standing(DVec3::ZERO)];
        let pitched = View {
            pitch_deg: Some(10.0),
            ..View::default()
        };
        assert!(
            Camera::preset_framing(Preset::Front, pitched, &subject(), &fig, 320, 240).is_err()
        );
        assert!(
            Camera::preset_framing(Preset::Front, View::default(), &subject(), &[], 320, 240)
                .is_err()
        );
        assert!(Framing::from_name("whole").is_err());
        for n in Framing::NAMES {
            assert_eq!(Framing::from_name(n).unwrap().name(), n);
        }
    }
}
