//! A pinhole camera: intrinsics in pixels, pose as position, look-at point
//! and up vector in world units (those of the BVH).
//!
//! Image coordinates: x to the right, y down, pixel `(i, j)` covering
//! `[i, i+1) x [j, j+1)`. Camera coordinates: x right, y down, z forward
//! (towards `look_at`), so a point is in front of the camera when z > 0.
//!
//! The JSON form is exactly
//! `{"width": 320, "height": 240, "fx": 312.0, "fy": 312.0, "cx": 160.0,
//! "cy": 120.0, "position": [x, y, z], "look_at": [x, y, z], "up": [0, 1, 0]}`.

use crate::body::{BodyModel, bounds, facing};
use crate::bvh::Skeleton;
use crate::error::{Error, Result};
use crate::imgproc::check_size;
use crate::kinematics::Pose;
use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};
use std::path::Path;

mod framing;
pub use framing::{Framing, place};

/// The JSON fields of a camera, as written on disk.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Image width (pixels).
    pub width: usize,
    /// Image height (pixels).
    pub height: usize,
    /// Focal length along x (pixels).
    pub fx: f64,
    /// Focal length along y (pixels).
    pub fy: f64,
    /// Principal point x (pixels).
    pub cx: f64,
    /// Principal point y (pixels).
    pub cy: f64,
    /// Camera centre (world units).
    pub position: [f64; 3],
    /// A point the optical axis passes through (world units).
    pub look_at: [f64; 3],
    /// World direction that appears upwards in the image.
    pub up: [f64; 3],
}

/// A validated pinhole camera with its world-to-camera rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    spec: CameraSpec,
    position: DVec3,
    /// Rows of the world-to-camera rotation: camera x, y, z axes in world.
    right: DVec3,
    down: DVec3,
    forward: DVec3,
}

fn v3(a: [f64; 3]) -> DVec3 {
    DVec3::from_array(a)
}

impl Camera {
    /// A camera from its fields; fails on an out-of-range size, non-positive
    /// or non-finite focal lengths, `look_at == position`, or `up` parallel
    /// to the viewing direction.
    pub fn new(spec: CameraSpec) -> Result<Camera> {
        check_size(spec.width, spec.height)?;
        let finite = [spec.fx, spec.fy, spec.cx, spec.cy]
            .iter()
            .chain(&spec.position)
            .chain(&spec.look_at)
            .chain(&spec.up)
            .all(|v| v.is_finite());
        if !finite {
            return Err(Error::invalid("camera values must be finite numbers"));
        }
        if spec.fx <= 0.0 || spec.fy <= 0.0 {
            return Err(Error::invalid(format!(
                "camera focal lengths must be positive, got fx={} fy={}",
                spec.fx, spec.fy
            )));
        }
        let position = v3(spec.position);
        let view = v3(spec.look_at) - position;
        if view.length() <= 1e-12 {
            return Err(Error::invalid("camera look_at equals its position"));
        }
        let forward = view.normalize();
        let right = forward.cross(v3(spec.up).normalize_or_zero());
        if right.length() <= 1e-9 {
            return Err(Error::invalid(
                "camera up vector is zero or parallel to the viewing direction",
            ));
        }
        let right = right.normalize();
        let down = forward.cross(right);
        Ok(Camera {
            spec,
            position,
            right,
            down,
            forward,
        })
    }

    /// The JSON fields.
    pub fn spec(&self) -> &CameraSpec {
        &self.spec
    }

    /// Image width (pixels).
    pub fn width(&self) -> usize {
        self.spec.width
    }

    /// Image height (pixels).
    pub fn height(&self) -> usize {
        self.spec.height
    }

    /// Focal lengths (pixels).
    pub fn focal(&self) -> DVec2 {
        DVec2::new(self.spec.fx, self.spec.fy)
    }

    /// Principal point (pixels).
    pub fn principal(&self) -> DVec2 {
        DVec2::new(self.spec.cx, self.spec.cy)
    }

    /// Camera centre (world units).
    pub fn position(&self) -> DVec3 {
        self.position
    }

    /// Unit viewing direction (world).
    pub fn forward(&self) -> DVec3 {
        self.forward
    }

    /// A world point in camera coordinates (x right, y down, z forward).
    pub fn to_camera(&self, p: DVec3) -> DVec3 {
        let d = p - self.position;
        DVec3::new(d.dot(self.right), d.dot(self.down), d.dot(self.forward))
    }

    /// A camera-coordinates point back in world coordinates.
    pub fn to_world(&self, c: DVec3) -> DVec3 {
        self.position + self.right * c.x + self.down * c.y + self.forward * c.z
    }

    /// Pixel coordinates of a camera-coordinates point; `None` unless it is in
    /// front of the camera (z > 0) and finite.
    pub fn project_camera(&self, c: DVec3) -> Option<DVec2> {
        if c.z.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || !c.is_finite() {
            return None;
        }
        Some(DVec2::new(
            self.spec.fx * c.x / c.z + self.spec.cx,
            self.spec.fy * c.y / c.z + self.spec.cy,
        ))
    }

    /// Pixel coordinates of a world point; `None` when it is behind the camera
    /// (or on its plane), whether or not it falls inside the image.
    pub fn project(&self, p: DVec3) -> Option<DVec2> {
        self.project_camera(self.to_camera(p))
    }

    /// The world-space unit direction of the ray through pixel position `px`.
    pub fn ray(&self, px: DVec2) -> DVec3 {
        let c = DVec3::new(
            (px.x - self.spec.cx) / self.spec.fx,
            (px.y - self.spec.cy) / self.spec.fy,
            1.0,
        );
        (self.right * c.x + self.down * c.y + self.forward * c.z).normalize()
    }

    /// Parses the JSON form; `name` labels errors.
    pub fn from_json(text: &str, name: &str) -> Result<Camera> {
        let spec: CameraSpec = serde_json::from_str(text)
            .map_err(|e| Error::format(name, format!("camera JSON: {e}")))?;
        Camera::new(spec).map_err(|e| Error::format(name, e.to_string()))
    }

    /// Reads a camera JSON file.
    pub fn read(path: &Path) -> Result<Camera> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Camera::from_json(&text, &path.display().to_string())
    }

    /// The JSON form (one object, fields in schema order).
    pub fn to_json(&self) -> String {
        // The spec is plain numbers: serialising cannot fail.
        serde_json::to_string_pretty(&self.spec).unwrap_or_default()
    }

    /// Writes the JSON form atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        let mut s = self.to_json();
        s.push('\n');
        crate::fsio::write_atomic(path, s.as_bytes())
    }

    /// A camera placed relative to a subject by a preset.
    pub fn preset(
        preset: Preset,
        subject: &Subject,
        width: usize,
        height: usize,
    ) -> Result<Camera> {
        Camera::preset_view(preset, View::default(), subject, width, height)
    }

    /// [`Camera::preset`] raised to `view`'s elevation and tilted to its
    /// pitch: a camera on a tripod above the person, say.
    pub fn preset_view(
        preset: Preset,
        view: View,
        subject: &Subject,
        width: usize,
        height: usize,
    ) -> Result<Camera> {
        check_size(width, height)?;
        view.validate()?;
        let up = subject.up.normalize_or_zero();
        let forward = match view.azimuth_deg {
            Some(a) => world_forward(up, a),
            None => subject.forward,
        };
        let fwd = (forward - up * forward.dot(up)).normalize_or_zero();
        if up == DVec3::ZERO || fwd == DVec3::ZERO || !subject.centre.is_finite() {
            return Err(Error::invalid(
                "subject for a camera preset needs a finite centre and non-parallel up and forward",
            ));
        }
        if !(subject.height.is_finite() && subject.height > 0.0) {
            return Err(Error::invalid(format!(
                "subject height must be positive, got {}",
                subject.height
            )));
        }
        let f = PRESET_FOCAL * height as f64;
        // Distance at which the figure spans PRESET_FILL of the image height.
        let dist = subject.height * f / (PRESET_FILL * height as f64);
        let left = up.cross(fwd);
        let level = match preset {
            Preset::Front | Preset::Top => fwd,
            Preset::Side => left,
            Preset::Diag => (fwd + left).normalize(),
        };
        let default_elevation = match preset {
            Preset::Top => TOP_ELEVATION_DEG,
            _ => 0.0,
        };
        let e = view.elevation_deg.unwrap_or(default_elevation).to_radians();
        let dir = level * e.cos() + up * e.sin();
        let position = subject.centre + dir * dist;
        // Looking at the centre unless a pitch is given: then the optical
        // axis points that far below the horizontal, towards the person.
        let look_at = match view.pitch_deg {
            None => subject.centre,
            Some(p) => {
                let p = p.to_radians();
                position + (-level * p.cos() - up * p.sin()) * dist
            }
        };
        Camera::new(CameraSpec {
            width,
            height,
            fx: f,
            fy: f,
            cx: width as f64 / 2.0,
            cy: height as f64 / 2.0,
            position: position.to_array(),
            look_at: look_at.to_array(),
            up: up.to_array(),
        })
    }

    /// How far the optical axis points below the horizontal plane of world
    /// direction `up` (degrees; negative above).
    pub fn pitch_deg(&self, up: DVec3) -> f64 {
        (-self.forward.dot(up.normalize_or_zero()))
            .clamp(-1.0, 1.0)
            .asin()
            .to_degrees()
    }
}

/// How a preset camera is raised and tilted.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct View {
    /// The camera's angle above the person's centre, seen from the centre
    /// (degrees, under 90 either way); default the preset's own (0, and
    /// [`TOP_ELEVATION_DEG`] for `top`). The distance stays the preset's.
    pub elevation_deg: Option<f64>,
    /// The optical axis' angle below the horizontal (degrees, under 90
    /// either way); default looking at the person's centre.
    pub pitch_deg: Option<f64>,
    /// Where the preset's front is, fixed in the world instead of the
    /// way the person faces: degrees about the vertical from the world's
    /// forward axis (+z when y is up, +y when z is up), counter-clockwise
    /// seen from above. A camera set up in a room stays put while a person
    /// walks across it, and one who walks to their left is seen side on.
    pub azimuth_deg: Option<f64>,
}

impl View {
    /// Raised `elevation_deg` above the person's centre, looking at it.
    pub fn raised(elevation_deg: f64) -> View {
        View {
            elevation_deg: Some(elevation_deg),
            ..View::default()
        }
    }

    /// This view raised `elevation_deg` instead, its azimuth kept.
    pub fn raised_by(self, elevation_deg: f64) -> View {
        View {
            azimuth_deg: self.azimuth_deg,
            ..View::raised(elevation_deg)
        }
    }

    /// Refuses angles that are not finite or reach 90 degrees, and an
    /// azimuth that is not finite.
    pub fn validate(&self) -> Result<()> {
        if let Some(a) = self.azimuth_deg
            && !a.is_finite()
        {
            return Err(Error::invalid(format!(
                "camera azimuth must be finite, got {a}"
            )));
        }
        for (name, v) in [("elevation", self.elevation_deg), ("pitch", self.pitch_deg)] {
            if let Some(v) = v
                && !(v.is_finite() && v.abs() < 90.0)
            {
                return Err(Error::invalid(format!(
                    "camera {name} must be under 90 degrees either way, got {v}"
                )));
            }
        }
        Ok(())
    }
}

/// The horizontal direction `azimuth_deg` degrees about `up` from the
/// world's forward axis (+z, or +y when `up` is nearer z than y).
pub fn world_forward(up: DVec3, azimuth_deg: f64) -> DVec3 {
    let up = up.normalize_or_zero();
    let axis = if up.z.abs() > up.y.abs() {
        DVec3::Y
    } else {
        DVec3::Z
    };
    let level = (axis - up * axis.dot(up)).normalize_or_zero();
    glam::DQuat::from_axis_angle(up, azimuth_deg.to_radians()) * level
}

/// The angle of `direction`'s horizontal part about `up` from the world's
/// forward axis (radians in (-pi, pi], counter-clockwise seen from above):
/// the inverse of [`world_forward`]. NaN for a vertical or zero direction.
pub fn azimuth_of(direction: DVec3, up: DVec3) -> f64 {
    let up = up.normalize_or_zero();
    let level = direction - up * direction.dot(up);
    // NaN components fail this too.
    if level.length_squared().partial_cmp(&1e-18) != Some(std::cmp::Ordering::Greater) {
        return f64::NAN;
    }
    let zero = world_forward(up, 0.0);
    zero.cross(level).dot(up).atan2(zero.dot(level))
}

/// Focal length of preset cameras, in image heights (a 23 degree vertical field of view).
pub const PRESET_FOCAL: f64 = 2.5;
/// Fraction of the image height the subject fills in the `front` and `side` presets.
pub const PRESET_FILL: f64 = 0.7;
/// Elevation of the `top` preset above the horizontal (degrees).
pub const TOP_ELEVATION_DEG: f64 = 60.0;

/// Where a person stands, for placing preset cameras.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Subject {
    /// Centre of the figure (world units).
    pub centre: DVec3,
    /// Height of the figure (world units).
    pub height: f64,
    /// Direction the person faces (need not be unit or horizontal).
    pub forward: DVec3,
    /// World up direction.
    pub up: DVec3,
}

/// Where a figure stands in `pose`: centre and height of its capsules' bounds
/// along the up axis (y, or z when the figure is taller along z), and the
/// direction it faces (+z when that cannot be told).
pub fn subject_of(skeleton: &Skeleton, body: &BodyModel, pose: &Pose) -> Result<Subject> {
    let caps = body.capsules(pose)?;
    let (lo, hi) = bounds(&caps)
        .ok_or_else(|| Error::invalid("figure has no finite capsules to place a camera by"))?;
    let ext = hi - lo;
    let up = if ext.z > ext.y { DVec3::Z } else { DVec3::Y };
    let default_forward = if up == DVec3::Y { DVec3::Z } else { DVec3::Y };
    Ok(Subject {
        centre: (lo + hi) / 2.0,
        height: ext.dot(up),
        forward: facing(skeleton, pose, up).unwrap_or(default_forward),
        up,
    })
}

/// Camera placements relative to the subject.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// In front, at mid-body height, looking at the person.
    Front,
    /// On the person's left, looking at them.
    Side,
    /// Above and in front, looking down 60 degrees, like a ceiling camera.
    Top,
    /// Halfway between front and side (45 degrees).
    Diag,
}

impl Preset {
    /// Every preset name.
    pub const NAMES: [&'static str; 4] = ["front", "side", "top", "diag"];

    /// The preset of a name (`front`, `side`, `top`, `diag`).
    pub fn from_name(name: &str) -> Result<Preset> {
        Ok(match name {
            "front" => Preset::Front,
            "side" => Preset::Side,
            "top" => Preset::Top,
            "diag" => Preset::Diag,
            _ => {
                return Err(Error::invalid(format!(
                    "unknown camera preset {name:?} (expected one of {})",
                    Preset::NAMES.join(", ")
                )));
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    pub(crate) fn example() -> Camera {
        Camera::from_json(
            r#"{"width": 320, "height": 240, "fx": 312.0, "fy": 312.0, "cx": 160.0, "cy": 120.0,
                "position": [0, 100, 400], "look_at": [0, 100, 0], "up": [0, 1, 0]}"#,
            "<test>",
        )
        .unwrap()
    }

    #[test]
    fn axes_follow_the_image_convention() {
        let c = example();
        // Looking along -z with y up: world +x is image right, world +y image up.
        let centre = c.project(DVec3::new(0.0, 100.0, 0.0)).unwrap();
        assert!((centre - DVec2::new(160.0, 120.0)).length() < 1e-9);
        let right = c.project(DVec3::new(10.0, 100.0, 0.0)).unwrap();
        assert!(right.x > 160.0 && (right.y - 120.0).abs() < 1e-9);
        let up = c.project(DVec3::new(0.0, 110.0, 0.0)).unwrap();
        assert!(up.y < 120.0);
        assert!((right.x - 160.0 - 312.0 * 10.0 / 400.0).abs() < 1e-9);
        assert_eq!(c.project(DVec3::new(0.0, 100.0, 500.0)), None);
        assert_eq!(c.project(DVec3::new(0.0, 100.0, 400.0)), None);
        assert_eq!(c.project(DVec3::new(f64::NAN, 0.0, 0.0)), None);
    }

    #[test]
    fn json_round_trips_and_bad_json_is_an_error() {
        let c = example();
        let back = Camera::from_json(&c.to_json(), "<x>").unwrap();
        assert_eq!(back, c);
        for bad in [
            "{",
            r#"{"width": 320}"#,
            r#"{"width": 0, "height": 240, "fx": 1, "fy": 1, "cx": 0, "cy": 0, "position": [0,0,1], "look_at": [0,0,0], "up": [0,1,0]}"#,
            r#"{"width": 32, "height": 24, "fx": -1, "fy": 1, "cx": 0, "cy": 0, "position": [0,0,1], "look_at": [0,0,0], "up": [0,1,0]}"#,
            r#"{"width": 32, "height": 24, "fx": 1, "fy": 1, "cx": 0, "cy": 0, "position": [0,0,0], "look_at": [0,0,0], "up": [0,1,0]}"#,
            r#"{"width": 32, "height": 24, "fx": 1, "fy": 1, "cx": 0, "cy": 0, "position": [0,1,0], "look_at": [0,0,0], "up": [0,1,0]}"#,
            r#"{"width": 32, "height": 24, "fx": 1, "fy": 1, "cx": 0, "cy": 0, "position": [0,0,1], "look_at": [0,0,0], "up": [0,1,0], "zoom": 2}"#,
        ] {
            let e = Camera::from_json(bad, "cam.json").unwrap_err().to_string();
            assert!(e.starts_with("cam.json"), "{e}");
        }
    }

    #[test]
    fn presets_frame_the_subject() {
        let s = Subject {
            centre: DVec3::new(0.0, 90.0, 0.0),
            height: 170.0,
            forward: DVec3::Z,
            up: DVec3::Y,
        };
        for name in Preset::NAMES {
            let c = Camera::preset(Preset::from_name(name).unwrap(), &s, 320, 240).unwrap();
            let top = c.project(s.centre + DVec3::Y * 85.0).unwrap();
            let bottom = c.project(s.centre - DVec3::Y * 85.0).unwrap();
            let centre = c.project(s.centre).unwrap();
            assert!((centre - DVec2::new(160.0, 120.0)).length() < 1e-6);
            let span = (bottom.y - top.y) / 240.0;
            let want = if name == "top" { 0.3..0.7 } else { 0.65..0.75 };
            assert!(want.contains(&span), "{name}: {span}");
        }
        let front = Camera::preset(Preset::Front, &s, 320, 240).unwrap();
        assert!(front.position().z > 500.0);
        let side = Camera::preset(Preset::Side, &s, 320, 240).unwrap();
        assert!(side.position().x > 500.0);
        assert!(Preset::from_name("back").is_err());
        assert!(Camera::preset(Preset::Front, &s, 0, 240).is_err());
    }

    #[test]
    fn an_azimuth_places_the_preset_from_the_world_whichever_way_the_person_faces() {
        for (up, forward) in [(DVec3::Y, DVec3::X), (DVec3::Z, DVec3::new(1.0, -1.0, 0.0))] {
            let s = Subject {
                centre: DVec3::new(10.0, 5.0, -5.0) + up * 90.0,
                height: 170.0,
                forward,
                up,
            };
            let zero = if up == DVec3::Y { DVec3::Z } else { DVec3::Y };
            let level = Camera::preset(Preset::Front, &s, 320, 240).unwrap();
            for a in [0.0, 90.0, -135.0, 400.0] {
                let view = View {
                    azimuth_deg: Some(a),
                    ..View::default()
                };
                let c = Camera::preset_view(Preset::Front, view, &s, 320, 240).unwrap();
                let dir = (c.position() - s.centre).normalize();
                // Turned counter-clockwise about up from the world's forward axis.
                let want = glam::DQuat::from_axis_angle(up, f64::to_radians(a)) * zero;
                assert!((dir - want).length() < 1e-9, "{up} {a}: {dir}");
                assert!(
                    (azimuth_of(dir, up) - crate::math::wrap_angle(a.to_radians())).abs() < 1e-9
                );
                // As far away, and raised as asked.
                let dist = |c: &Camera| (c.position() - s.centre).length();
                assert!((dist(&c) - dist(&level)).abs() < 1e-9);
                let raised =
                    Camera::preset_view(Preset::Front, view.raised_by(20.0), &s, 320, 240).unwrap();
                let rdir = (raised.position() - s.centre).normalize();
                assert!((rdir.dot(up) - 20f64.to_radians().sin()).abs() < 1e-9);
                assert!(
                    crate::math::wrap_angle(azimuth_of(rdir, up) - azimuth_of(dir, up)).abs()
                        < 1e-9
                );
            }
        }
        assert!(azimuth_of(DVec3::Y, DVec3::Y).is_nan());
        let bad = View {
            azimuth_deg: Some(f64::NAN),
            ..View::default()
        };
        assert!(bad.validate().is_err());
    }

    #[test]
    fn a_raised_preset_looks_down_at_its_elevation_or_its_pitch() {
        let s = Subject {
            centre: DVec3::new(10.0, 90.0, -5.0),
            height: 170.0,
            forward: DVec3::Z,
            up: DVec3::Y,
        };
        let level = Camera::preset(Preset::Front, &s, 320, 240).unwrap();
        assert_eq!(
            Camera::preset_view(Preset::Front, View::default(), &s, 320, 240).unwrap(),
            level
        );
        assert!(level.pitch_deg(DVec3::Y).abs() < 1e-9);
        let top = Camera::preset(Preset::Top, &s, 320, 240).unwrap();
        assert!((top.pitch_deg(DVec3::Y) - TOP_ELEVATION_DEG).abs() < 1e-9);
        let dist = (level.position() - s.centre).length();
        for (preset, e) in [
            (Preset::Front, 25.0),
            (Preset::Side, -10.0),
            (Preset::Top, 5.0),
        ] {
            let view = View::raised(e);
            let c = Camera::preset_view(preset, view, &s, 320, 240).unwrap();
            let rel = c.position() - s.centre;
            // Same distance, raised by the elevation, centre still in the middle.
            assert!((rel.length() - dist).abs() < 1e-6);
            assert!((rel.y - dist * e.to_radians().sin()).abs() < 1e-6);
            assert!((c.pitch_deg(DVec3::Y) - e).abs() < 1e-9);
            let centre = c.project(s.centre).unwrap();
            assert!((centre - DVec2::new(160.0, 120.0)).length() < 1e-6);
        }
        let tilted = View {
            elevation_deg: Some(25.0),
            pitch_deg: Some(15.0),
            azimuth_deg: None,
        };
        let c = Camera::preset_view(Preset::Front, tilted, &s, 320, 240).unwrap();
        assert!((c.pitch_deg(DVec3::Y) - 15.0).abs() < 1e-9);
        // Looking less steeply than at the centre: the centre is below the middle.
        assert!(c.project(s.centre).unwrap().y > 120.0);
        for bad in [90.0, -90.0, f64::NAN, 120.0] {
            for view in [
                View::raised(bad),
                View {
                    pitch_deg: Some(bad),
                    ..View::default()
                },
            ] {
                assert!(Camera::preset_view(Preset::Front, view, &s, 320, 240).is_err());
            }
        }
    }

    proptest! {
        #[test]
        fn projection_round_trips(x in -100.0..100.0f64, y in -100.0..100.0f64, z in 1.0..1000.0f64) {
            let c = example();
            let world = c.to_world(DVec3::new(x, y, z));
            let px = c.project(world).unwrap();
            let ray = c.ray(px);
            let back = c.position() + ray * ((world - c.position()).length());
            prop_assert!((back - world).length() < 1e-6 * (1.0 + z));
        }
    }
}
