//! A ready-made tracking workload for benchmarks: six primitives and a
//! held-out take rendered to silhouettes through a front camera, with the
//! true placements that [`crate::eval::oracle::exhaustive`] searches at.
//!
//! With the data folder ([`crate::datasets::find_data_dir`]) the primitives
//! are learned from Bandai `normal_001..007` takes and the held-out take is
//! `normal_008`; without it both come from the built-in parametric motions
//! ([`crate::parametric`]), and [`TrackScene::source`] says so.

use crate::body::BodyModel;
use crate::bvh::{Bvh, Skeleton};
use crate::camera::{Camera, Preset};
use crate::error::{Error, Result};
use crate::imgproc::Mask;
use crate::kinematics::{Pose, forward_kinematics, forward_kinematics_into};
use crate::parametric::{self, Activity};
use crate::primitives::{LearnConfig, PrimitiveSet, Take, learn_set};
use crate::render::Renderer;
use crate::tracker::placement::Placement;

/// The six Bandai activities the tracking workload learns primitives of.
pub const TRACK_ACTIVITIES: [&str; 6] = [
    "wave-left-hand",
    "wave-right-hand",
    "wave-both-hands",
    "raise-up-left-hand",
    "raise-up-right-hand",
    "raise-up-both-hands",
];

/// Bandai take the tracking workload renders (held out from learning).
pub const HELD_OUT_TAKE: &str = "bandai/bvh/wave-left-hand_normal_008.bvh";

/// Takes per activity learned from (`normal_001..007`).
pub const TAKES_PER_ACTIVITY: usize = 7;

/// Seconds of each parametric take.
const PARAMETRIC_SECONDS: f64 = 5.0;
/// Seed of the parametric takes.
const PARAMETRIC_SEED: u64 = 11;
/// Take number of the held-out parametric take (beyond the learned ones).
const PARAMETRIC_HELD_OUT: u64 = 100;

/// Where the takes of a workload come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Bandai BVH files in the data folder.
    Bandai,
    /// The built-in parametric motions (no data folder).
    Parametric,
}

impl Source {
    /// Bandai when the data folder holds the held-out take, else parametric.
    pub fn detect() -> Source {
        match crate::datasets::find_data_dir() {
            Some(d) if d.join(HELD_OUT_TAKE).is_file() => Source::Bandai,
            _ => Source::Parametric,
        }
    }

    /// `"bandai"` or `"parametric"`.
    pub fn name(self) -> &'static str {
        match self {
            Source::Bandai => "bandai",
            Source::Parametric => "parametric",
        }
    }
}

/// Reads (Bandai) or generates (parametric) `takes_per` takes of each of
/// `activities`. Parametric takes cycle through [`Activity::ALL`]: the
/// activity at position `i` is `ALL[i % 5]`, renamed `{name}-{i / 5 + 1}`
/// from the sixth on and made of other takes, so any number of distinct
/// primitives can be learned.
pub fn read_takes(source: Source, activities: &[&str], takes_per: usize) -> Result<Vec<Take>> {
    let mut takes = Vec::with_capacity(activities.len() * takes_per);
    match source {
        Source::Bandai => {
            let dir = crate::datasets::find_data_dir()
                .ok_or_else(|| Error::invalid("no data folder for Bandai takes"))?;
            for a in activities {
                for t in 1..=takes_per {
                    let path = dir.join(format!("bandai/bvh/{a}_normal_{t:03}.bvh"));
                    takes.push(Take {
                        activity: (*a).to_string(),
                        source: path.display().to_string(),
                        bvh: crate::bvh::read(&path)?,
                    });
                }
            }
        }
        Source::Parametric => {
            let n = Activity::ALL.len();
            for i in 0..activities.len() {
                let act = Activity::ALL[i % n];
                let round = i / n;
                let name = if round == 0 {
                    act.name().to_string()
                } else {
                    format!("{}-{}", act.name(), round + 1)
                };
                for t in 0..takes_per {
                    let number = (round * takes_per + t) as u64;
                    takes.push(Take {
                        activity: name.clone(),
                        source: format!("<parametric {} take {number}>", act.name()),
                        bvh: parametric::take(act, number, PARAMETRIC_SECONDS, PARAMETRIC_SEED)?,
                    });
                }
            }
        }
    }
    Ok(takes)
}

/// Primitives, body, camera and the silhouettes of a held-out take.
#[derive(Debug, Clone)]
pub struct TrackScene {
    /// Where the takes came from.
    pub source: Source,
    /// The six primitives.
    pub primitives: PrimitiveSet,
    /// Body of the primitives' skeleton (also renders the silhouettes).
    pub body: BodyModel,
    /// Front camera framing the held-out take's first frame.
    pub camera: Camera,
    /// The held-out take (its path, or a description).
    pub held_out: String,
    /// Its frames (BVH channels of the primitives' skeleton).
    pub frames: Vec<Vec<f64>>,
    /// Their silhouettes.
    pub masks: Vec<Mask>,
}

impl TrackScene {
    /// The workload at `width x height` with at most `max_frames` frames of
    /// the held-out take.
    pub fn build(source: Source, width: usize, height: usize, max_frames: usize) -> Result<Self> {
        let takes = read_takes(source, &TRACK_ACTIVITIES, TAKES_PER_ACTIVITY)?;
        let primitives = learn_set(&takes, &LearnConfig::default())?;
        let (held_out, bvh): (String, Bvh) = match source {
            Source::Bandai => {
                let dir = crate::datasets::find_data_dir()
                    .ok_or_else(|| Error::invalid("no data folder for Bandai takes"))?;
                let p = dir.join(HELD_OUT_TAKE);
                (p.display().to_string(), crate::bvh::read(&p)?)
            }
            Source::Parametric => (
                format!(
                    "<parametric {} take {PARAMETRIC_HELD_OUT}>",
                    Activity::WaveLeftHand.name()
                ),
                parametric::take(
                    Activity::WaveLeftHand,
                    PARAMETRIC_HELD_OUT,
                    PARAMETRIC_SECONDS,
                    PARAMETRIC_SEED,
                )?,
            ),
        };
        let skeleton = primitives
            .skeleton()
            .ok_or_else(|| Error::invalid("no primitives learned"))?
            .clone();
        if !bvh.skeleton.same_topology(&skeleton) {
            return Err(Error::invalid(format!(
                "{held_out}: skeleton differs from the learned primitives'"
            )));
        }
        let n = bvh.motion.num_frames().min(max_frames);
        if n == 0 {
            return Err(Error::invalid(format!("{held_out}: no frames")));
        }
        let frames: Vec<Vec<f64>> = (0..n).map(|i| bvh.motion.frame(i).to_vec()).collect();
        let body = BodyModel::new(&skeleton);
        let p0 = forward_kinematics(&bvh.skeleton, &frames[0]);
        let subject = crate::camera::subject_of(&bvh.skeleton, &body, &p0)?;
        let camera = Camera::preset(Preset::Front, &subject, width, height)?;
        let mut renderer = Renderer::new();
        let mut pose = Pose::default();
        let mut masks = Vec::with_capacity(n);
        for (i, f) in frames.iter().enumerate() {
            forward_kinematics_into(&bvh.skeleton, f, &mut pose);
            let mut m = Mask::new(width, height);
            renderer
                .render_into(&body, &pose, &camera, &mut m)
                .map_err(|e| Error::invalid(format!("{held_out}: frame {i}: {e}")))?;
            masks.push(m);
        }
        Ok(TrackScene {
            source,
            primitives,
            body,
            camera,
            held_out,
            frames,
            masks,
        })
    }

    /// The skeleton of the primitives and frames.
    pub fn skeleton(&self) -> Result<&Skeleton> {
        self.primitives
            .skeleton()
            .ok_or_else(|| Error::invalid("no primitives learned"))
    }

    /// The true placement of frame `frame` for primitive `k`: the frame's
    /// root position, and the heading that turns the primitive's mean pose
    /// to face where the frame's pose faces.
    pub fn true_placement(&self, k: usize, frame: usize) -> Result<Placement> {
        let p = self
            .primitives
            .primitives
            .get(k)
            .ok_or_else(|| Error::invalid(format!("no primitive {k}")))?;
        let truth = self
            .frames
            .get(frame)
            .ok_or_else(|| Error::invalid(format!("no frame {frame}")))?;
        crate::eval::oracle::true_placement(p, truth)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::oracle::exhaustive;
    use crate::likelihood::fast::{FastObservation, FastScorer};
    use crate::tracker::placement::RootChannels;

    fn scene() -> TrackScene {
        TrackScene::build(Source::Parametric, 160, 120, 40).unwrap()
    }

    #[test]
    fn parametric_scene_has_six_distinct_primitives_and_frames() {
        let s = scene();
        let names: Vec<&str> = s
            .primitives
            .primitives
            .iter()
            .map(|p| p.activity())
            .collect();
        assert_eq!(names.len(), 6);
        assert_eq!(names[5], "wave-left-hand-2");
        assert_eq!(s.masks.len(), 40);
        assert!(s.masks.iter().all(|m| m.count() > 100));
    }

    #[test]
    fn true_placement_renders_onto_the_silhouette() {
        // The held-out take is a wave-left-hand: the wave primitive's
        // nearest point at the true placement overlaps the silhouette far
        // better than the same pose shifted sideways.
        let s = scene();
        let obs = FastObservation::new(&s.masks[10]).unwrap();
        let placements: Vec<Placement> = (0..6).map(|k| s.true_placement(k, 10).unwrap()).collect();
        let best = exhaustive(&s.primitives, &s.body, &s.camera, &obs, &placements).unwrap();
        let total: usize = s.primitives.primitives.iter().map(|p| p.num_points()).sum();
        assert_eq!(best.scored, total);
        let mut shifted = placements.clone();
        for p in &mut shifted {
            p.position.x += 0.2 * (s.camera.position() - p.position).length();
        }
        let off = exhaustive(&s.primitives, &s.body, &s.camera, &obs, &shifted).unwrap();
        assert!(best.log_likelihood > off.log_likelihood, "{best:?} {off:?}");
    }

    #[test]
    fn exhaustive_equals_brute_force_over_a_subset() {
        // A one-primitive set: the parallel search equals a plain loop.
        let s = scene();
        let one = PrimitiveSet::new(vec![s.primitives.primitives[0].clone()]).unwrap();
        let obs = FastObservation::new(&s.masks[5]).unwrap();
        let pl = s.true_placement(0, 5).unwrap();
        let got = exhaustive(&one, &s.body, &s.camera, &obs, &[pl]).unwrap();
        let p = &one.primitives[0];
        let root = RootChannels::new(p.skeleton(), p.provenance().up).unwrap();
        let mut scorer = FastScorer::new();
        let mut best = (0, f64::NEG_INFINITY);
        for i in 0..p.num_points() {
            let mut f = vec![0.0; p.skeleton().num_channels()];
            p.frame_from_latent(p.point(i), &mut f);
            root.apply(&pl, &mut f);
            let pose = forward_kinematics(p.skeleton(), &f);
            let l = scorer
                .score(&obs, &s.body, &pose, &s.camera)
                .unwrap()
                .log_likelihood;
            if l > best.1 {
                best = (i, l);
            }
        }
        assert_eq!((got.point, got.log_likelihood), best);
    }
}
