//! The camera from the video, when none is given: how far above the person
//! a preset camera looks down from (its elevation, with the pitch that
//! keeps the person's centre in view).
//!
//! Each candidate elevation tracks the first frames with a person, and the
//! one whose tracked poses explain the silhouettes best (highest mean
//! log-likelihood) is kept. A raised camera changes a figure's image only
//! a little (it is foreshortened, its head nearer than its feet) and the
//! pose is unknown at first, so one frame's best fit cannot tell a raised
//! camera from a different pose; the filters' poses over two seconds or
//! so can, as long as the primitives hold poses like the person's. A posture
//! they do not hold (a stoop) is explained by a steeper camera instead.

use super::{Tracker, TrackerConfig};
use crate::body::BodyModel;
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::imgproc::Mask;
use crate::primitives::PrimitiveSet;

/// Settings of the camera search.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraSearch {
    /// Frames with a person tracked through each candidate. Default 60
    /// (two seconds at 30 frames/s: with one, a held-out take's estimate
    /// was off by 10 degrees where two brought it within 2.5).
    pub frames: usize,
    /// Highest elevation tried (degrees, from 0 up). Default 60.
    pub max_elevation_deg: f64,
    /// Step of the first, coarse grid (degrees); it is halved twice around
    /// the best candidate. Default 10.
    pub step_deg: f64,
    /// The candidates' trackers spread particles across the trajectories
    /// by this much ([`crate::particle::motion::BendingConeConfig::cross_scale`])
    /// instead of the tracker's own. Default 0.5, the original's narrow
    /// spread: a camera is judged by how well the learned poses explain
    /// the silhouettes, and poses farther from them make up for a wrong
    /// camera (with the tracker's default 2.0, a held-out take rendered
    /// from 25 degrees above was estimated at 17.5).
    pub cross_scale: f64,
}

impl Default for CameraSearch {
    fn default() -> Self {
        CameraSearch {
            frames: 60,
            max_elevation_deg: 60.0,
            step_deg: 10.0,
            cross_scale: 0.5,
        }
    }
}

impl CameraSearch {
    /// Refuses settings the search cannot run with.
    pub fn validate(&self) -> Result<()> {
        if self.frames == 0 {
            return Err(Error::invalid("the camera search needs at least 1 frame"));
        }
        if !(self.max_elevation_deg.is_finite() && (0.0..90.0).contains(&self.max_elevation_deg)) {
            return Err(Error::invalid(format!(
                "the camera search's highest elevation must be in [0, 90) degrees, got {}",
                self.max_elevation_deg
            )));
        }
        if !(self.step_deg.is_finite() && self.step_deg > 0.0) {
            return Err(Error::invalid(format!(
                "the camera search's step must be positive degrees, got {}",
                self.step_deg
            )));
        }
        crate::particle::motion::BendingConeConfig {
            cross_scale: self.cross_scale,
            ..Default::default()
        }
        .validate()
    }
}

/// The camera the search chose, and what it tried.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraEstimate {
    /// The chosen camera.
    pub camera: Camera,
    /// Its elevation (degrees).
    pub elevation_deg: f64,
    /// Every candidate in the order tried: elevation (degrees) and the mean
    /// log-likelihood of its tracked frames.
    pub tried: Vec<(f64, f64)>,
    /// Frames with a person each candidate tracked.
    pub frames: usize,
}

/// Chooses the elevation of `camera_at(elevation_deg)` for tracking `set`
/// with `body` and `config` on `masks` (the video's first frames). Every
/// candidate's tracker starts from the same seed, so the choice does not
/// depend on the thread count.
pub fn estimate_camera(
    set: &PrimitiveSet,
    body: &BodyModel,
    config: &TrackerConfig,
    camera_at: &dyn Fn(f64) -> Result<Camera>,
    masks: &[Mask],
    search: &CameraSearch,
) -> Result<CameraEstimate> {
    search.validate()?;
    let mut narrow = config.clone();
    narrow.filter.motion.cross_scale = search.cross_scale;
    narrow.travelling_cross_scale = search.cross_scale;
    let config = &narrow;
    let frames = masks
        .iter()
        .filter(|m| config.person(m).is_some())
        .take(search.frames)
        .count();
    if frames == 0 {
        return Err(Error::invalid(format!(
            "no person in the first {} frames to estimate the camera by (give a camera)",
            masks.len()
        )));
    }
    let mut tried: Vec<(f64, f64)> = Vec::new();
    let score = |e: f64, tried: &mut Vec<(f64, f64)>| -> Result<f64> {
        if let Some(&(_, s)) = tried.iter().find(|(x, _)| (x - e).abs() < 1e-9) {
            return Ok(s);
        }
        let s = mean_log_likelihood(set, body, config, camera_at(e)?, masks, search.frames)?;
        tried.push((e, s));
        Ok(s)
    };
    let top = search.max_elevation_deg;
    let coarse = (top / search.step_deg).floor() as usize;
    let mut best = (0.0, f64::NEG_INFINITY);
    for i in 0..=coarse {
        let e = i as f64 * search.step_deg;
        let s = score(e, &mut tried)?;
        if s > best.1 {
            best = (e, s);
        }
    }
    let mut step = search.step_deg;
    for _ in 0..2 {
        step /= 2.0;
        let centre = best.0;
        for e in [centre - step, centre + step] {
            if !(0.0..=top).contains(&e) {
                continue;
            }
            let s = score(e, &mut tried)?;
            if s > best.1 {
                best = (e, s);
            }
        }
    }
    Ok(CameraEstimate {
        camera: camera_at(best.0)?,
        elevation_deg: best.0,
        tried,
        frames,
    })
}

/// Mean log-likelihood of the best particle over the first `frames`
/// frames with a person, tracked through `camera`.
fn mean_log_likelihood(
    set: &PrimitiveSet,
    body: &BodyModel,
    config: &TrackerConfig,
    camera: Camera,
    masks: &[Mask],
    frames: usize,
) -> Result<f64> {
    let mut tracker = Tracker::new(set.clone(), body.clone(), camera, config.clone())?;
    let (mut sum, mut n) = (0.0, 0usize);
    for (i, m) in masks.iter().enumerate() {
        if n == frames {
            break;
        }
        let t = tracker
            .process(Some(m))
            .map_err(|e| Error::invalid(format!("frame {i}: {e}")))?;
        if let Some(est) = t.estimate {
            sum += est.likelihood.max(f64::MIN_POSITIVE).ln();
            n += 1;
        }
    }
    Ok(if n == 0 {
        f64::NEG_INFINITY
    } else {
        sum / n as f64
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{Preset, View};
    use crate::fixtures::parametric::{Activity, learning_takes, take};
    use crate::primitives::{LearnConfig, learn_set};
    use crate::render::Renderer;

    const ACTS: [Activity; 2] = [Activity::WaveLeftHand, Activity::RaiseArms];

    /// A take of each activity the set holds (not one it learned from)
    /// rendered from `elevation` degrees above, and the tracker's camera
    /// for any candidate elevation (placed by the same first frame).
    fn scene(elevation: f64) -> (Vec<Mask>, impl Fn(f64) -> Result<Camera>, BodyModel) {
        let bvh = take(Activity::RaiseArms, 100, 2.0, 11).unwrap();
        let sk = bvh.skeleton.clone();
        let body = BodyModel::new(&sk);
        let p0 = crate::kinematics::forward_kinematics(&sk, bvh.motion.frame(0));
        let subject = crate::camera::subject_of(&sk, &body, &p0).unwrap();
        let camera_at =
            move |e: f64| Camera::preset_view(Preset::Front, View::raised(e), &subject, 160, 120);
        let camera = camera_at(elevation).unwrap();
        let mut renderer = Renderer::new();
        let masks = (0..bvh.motion.num_frames())
            .map(|i| {
                let p = crate::kinematics::forward_kinematics(&sk, bvh.motion.frame(i));
                renderer.render(&body, &p, &camera).unwrap()
            })
            .collect();
        (masks, camera_at, body)
    }

    fn config() -> TrackerConfig {
        let mut c = TrackerConfig::default();
        c.filter.particles = 20;
        c.seed = 5;
        c
    }

    #[test]
    fn the_best_candidate_of_a_coarse_grid_and_two_halvings_is_kept() {
        let set = learn_set(
            &learning_takes(&ACTS, 4, 5.0, 11).unwrap(),
            &LearnConfig::default(),
        )
        .unwrap();
        let (masks, camera_at, body) = scene(30.0);
        let search = CameraSearch {
            frames: 12,
            ..CameraSearch::default()
        };
        let est = estimate_camera(&set, &body, &config(), &camera_at, &masks, &search).unwrap();
        assert_eq!(est.frames, 12);
        assert_eq!(est.camera, camera_at(est.elevation_deg).unwrap());
        let coarse: Vec<f64> = est.tried.iter().take(7).map(|t| t.0).collect();
        assert_eq!(coarse, [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0]);
        // Each halving adds the best so far's two neighbours (inside the range).
        assert!((8..=11).contains(&est.tried.len()), "{:?}", est.tried);
        let best = est
            .tried
            .iter()
            .map(|t| t.1)
            .fold(f64::NEG_INFINITY, f64::max);
        let chosen = est.tried.iter().find(|t| t.0 == est.elevation_deg).unwrap();
        assert_eq!(chosen.1, best);
        let coarse_best = est.tried[..7]
            .iter()
            .copied()
            .fold(
                (0.0, f64::NEG_INFINITY),
                |b, t| if t.1 > b.1 { t } else { b },
            );
        assert!((est.elevation_deg - coarse_best.0).abs() <= 7.5);
        // The same candidates score the same: each tracker starts from the seed.
        let again = estimate_camera(&set, &body, &config(), &camera_at, &masks, &search).unwrap();
        assert_eq!(again, est);
    }

    #[test]
    fn nobody_in_view_and_bad_settings_are_refused() {
        let set = learn_set(
            &learning_takes(&ACTS[..1], 2, 3.0, 11).unwrap(),
            &LearnConfig::default(),
        )
        .unwrap();
        let (_, camera_at, body) = scene(0.0);
        let empty = vec![Mask::new(160, 120); 5];
        let e = estimate_camera(
            &set,
            &body,
            &config(),
            &camera_at,
            &empty,
            &CameraSearch::default(),
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("no person in the first 5 frames"),
            "{e}"
        );
        for bad in [
            CameraSearch {
                frames: 0,
                ..CameraSearch::default()
            },
            CameraSearch {
                max_elevation_deg: 90.0,
                ..CameraSearch::default()
            },
            CameraSearch {
                step_deg: 0.0,
                ..CameraSearch::default()
            },
            CameraSearch {
                cross_scale: f64::NAN,
                ..CameraSearch::default()
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }
}
