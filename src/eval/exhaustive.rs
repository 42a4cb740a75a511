//! Exhaustive search over stored points: each point of each primitive,
//! placed, rendered and scored against one frame. [`exhaustive`] scores
//! every point and is the reference; [`CoarseToFine`] scores a cover of
//! the points first and only the neighbourhoods of its best, and is tested
//! against the reference.

use crate::body::BodyModel;
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::likelihood::fast::FastObservation;
use crate::primitives::{Primitive, PrimitiveSet};
use crate::tracker::Hypothesis;
use crate::tracker::placement::{Placement, RootChannels};

/// Best stored point of an exhaustive search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExhaustiveBest {
    /// Primitive index.
    pub primitive: usize,
    /// Stored point index within it.
    pub point: usize,
    /// Its log-likelihood.
    pub log_likelihood: f64,
    /// Points scored in all.
    pub scored: usize,
}

/// Scores every stored point of every primitive of `set` against
/// `observation`: each point's decoded pose, placed by `placements[k]`
/// (one per primitive), rendered and scored. Points spread over the rayon
/// pool (feature `rayon`); ties go to the lowest (primitive, point), so the
/// result does not depend on the thread count.
pub fn exhaustive(
    set: &PrimitiveSet,
    body: &BodyModel,
    camera: &Camera,
    observation: &FastObservation,
    placements: &[Placement],
) -> Result<ExhaustiveBest> {
    let search = Search::new(set, body, camera, observation, placements)?;
    let jobs: Vec<(usize, usize)> = set
        .primitives
        .iter()
        .enumerate()
        .flat_map(|(k, p)| (0..p.num_points()).map(move |i| (k, i)))
        .collect();
    best(&search.score(&jobs))
}

/// Settings of [`CoarseToFine`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoarseToFineConfig {
    /// Radius of a group of the cover, in steps along the trajectories: a
    /// primitive's median latent distance between consecutive points.
    /// Default 2.
    pub radius_steps: f64,
    /// Groups whose every point is scored: those whose leader scored best.
    /// Default 48.
    pub keep: usize,
    /// Leaders are scored on every `leader_rows`-th of the rows the
    /// likelihood scans (a ranking only; the points of the groups kept,
    /// leaders among them, are scored on every row it scans). Default 2.
    pub leader_rows: usize,
}

impl Default for CoarseToFineConfig {
    fn default() -> Self {
        CoarseToFineConfig {
            radius_steps: 2.0,
            keep: 48,
            leader_rows: 2,
        }
    }
}

/// One group of the cover: a leading point and the points within the
/// radius of it that no earlier leader took.
#[derive(Debug, Clone)]
struct Group {
    primitive: usize,
    /// Leader first.
    members: Vec<u32>,
}

/// [`exhaustive`] in two passes over a cover of the stored points, built
/// once per set and searched on every frame. The cover groups each
/// primitive's points around leaders in its latent space: nearby latent
/// points are nearby joint angles, so a group's poses score alike. The
/// first pass ranks the leaders on fewer rows; the second scores every
/// point of the [`CoarseToFineConfig::keep`] best groups. The six arm
/// primitives, learned from seven takes of many cycles through the same
/// poses, have one leader for about seven points.
///
/// The points of the groups kept are scored as [`exhaustive`] scores them,
/// so the answer is exhaustive's whenever its best point lies in a group
/// kept; the tests and `bench` compare the two. As deterministic as
/// [`exhaustive`].
#[derive(Debug, Clone)]
pub struct CoarseToFine {
    groups: Vec<Group>,
    /// Points per primitive of the set the cover was built for.
    points: Vec<usize>,
    keep: usize,
    leader_rows: usize,
}

impl CoarseToFine {
    /// The cover of `set`'s points. Leaders are taken in point order: a
    /// point joins the first leader of its primitive within the radius, or
    /// leads a new group.
    pub fn new(set: &PrimitiveSet, config: &CoarseToFineConfig) -> Result<Self> {
        if !(config.radius_steps.is_finite() && config.radius_steps >= 0.0)
            || config.keep == 0
            || config.leader_rows == 0
        {
            return Err(Error::invalid(format!(
                "coarse-to-fine search needs a finite radius >= 0, keep >= 1 and leader rows >= 1, got {}, {} and {}",
                config.radius_steps, config.keep, config.leader_rows
            )));
        }
        let mut groups = Vec::new();
        for (k, p) in set.primitives.iter().enumerate() {
            let r = config.radius_steps * median_step(p);
            let r2 = r * r;
            let first = groups.len();
            for i in 0..p.num_points() {
                let z = p.point(i);
                let near = groups[first..]
                    .iter_mut()
                    .find(|g: &&mut Group| distance2(p.point(g.members[0] as usize), z) <= r2);
                match near {
                    Some(g) => g.members.push(i as u32),
                    None => groups.push(Group {
                        primitive: k,
                        members: vec![i as u32],
                    }),
                }
            }
        }
        Ok(CoarseToFine {
            groups,
            points: set.primitives.iter().map(Primitive::num_points).collect(),
            keep: config.keep,
            leader_rows: config.leader_rows,
        })
    }

    /// Number of groups (the first pass's points).
    pub fn num_groups(&self) -> usize {
        self.groups.len()
    }

    /// The best stored point of `set` (the set the cover was built for)
    /// against `observation`, as [`exhaustive`] takes its arguments.
    pub fn search(
        &self,
        set: &PrimitiveSet,
        body: &BodyModel,
        camera: &Camera,
        observation: &FastObservation,
        placements: &[Placement],
    ) -> Result<ExhaustiveBest> {
        let points: Vec<usize> = set.primitives.iter().map(Primitive::num_points).collect();
        if points != self.points {
            return Err(Error::invalid(format!(
                "the coarse-to-fine cover was built for primitives of {:?} points, not {:?}",
                self.points, points
            )));
        }
        let search = Search::new(set, body, camera, observation, placements)?;
        let leaders: Vec<(usize, usize)> = self
            .groups
            .iter()
            .map(|g| (g.primitive, g.members[0] as usize))
            .collect();
        let coarse = search.score_rows(&leaders, observation.row_step() * self.leader_rows);
        let mut order: Vec<usize> = (0..coarse.len()).collect();
        order.sort_by(|&a, &b| ranked(coarse[b], coarse[a]));
        let rest: Vec<(usize, usize)> = order
            .iter()
            .take(self.keep)
            .flat_map(|&g| {
                let g = &self.groups[g];
                g.members.iter().map(move |&i| (g.primitive, i as usize))
            })
            .collect();
        let mut got = best(&search.score(&rest))?;
        got.scored += coarse.len();
        Ok(got)
    }
}

/// Median latent distance between consecutive points of `p`'s
/// trajectories (0 without any).
fn median_step(p: &Primitive) -> f64 {
    let mut steps: Vec<f64> = (0..p.num_points())
        .filter_map(|i| {
            let j = p.step_along(i, 1);
            (j != i).then(|| distance2(p.point(i), p.point(j)).sqrt())
        })
        .collect();
    if steps.is_empty() {
        return 0.0;
    }
    let mid = steps.len() / 2;
    *steps.select_nth_unstable_by(mid, f64::total_cmp).1
}

fn distance2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Orders scored points, the better one greater: higher log-likelihood
/// (a NaN as -inf), then the lower (primitive, point).
fn ranked(a: (usize, usize, f64), b: (usize, usize, f64)) -> std::cmp::Ordering {
    let key = |x: f64| if x.is_nan() { f64::NEG_INFINITY } else { x };
    key(a.2)
        .total_cmp(&key(b.2))
        .then_with(|| (b.0, b.1).cmp(&(a.0, a.1)))
}

/// The best of `scored`, ties to the lowest (primitive, point); a point
/// that could not be scored (-inf) never wins.
fn best(scored: &[(usize, usize, f64)]) -> Result<ExhaustiveBest> {
    let best = scored
        .iter()
        .copied()
        .filter(|s| s.2 > f64::NEG_INFINITY)
        .max_by(|&a, &b| ranked(a, b))
        .ok_or_else(|| Error::invalid("no points to search"))?;
    Ok(ExhaustiveBest {
        primitive: best.0,
        point: best.1,
        log_likelihood: best.2,
        scored: scored.len(),
    })
}

/// What both searches share: stored points placed, rendered and scored.
struct Search<'a> {
    set: &'a PrimitiveSet,
    body: &'a BodyModel,
    camera: &'a Camera,
    observation: &'a FastObservation,
    placements: &'a [Placement],
    roots: Vec<RootChannels>,
}

impl<'a> Search<'a> {
    fn new(
        set: &'a PrimitiveSet,
        body: &'a BodyModel,
        camera: &'a Camera,
        observation: &'a FastObservation,
        placements: &'a [Placement],
    ) -> Result<Self> {
        if placements.len() != set.primitives.len() {
            return Err(Error::invalid(format!(
                "{} placements for {} primitives",
                placements.len(),
                set.primitives.len()
            )));
        }
        let roots = set
            .primitives
            .iter()
            .map(|p| RootChannels::new(p.skeleton(), p.provenance().up))
            .collect::<Result<Vec<_>>>()?;
        Ok(Search {
            set,
            body,
            camera,
            observation,
            placements,
            roots,
        })
    }

    /// The log-likelihood of each (primitive, point) of `jobs`, in order,
    /// spread over the rayon pool (feature `rayon`).
    fn score(&self, jobs: &[(usize, usize)]) -> Vec<(usize, usize, f64)> {
        self.score_rows(jobs, self.observation.row_step())
    }

    /// [`Search::score`] on every `step`-th row.
    fn score_rows(&self, jobs: &[(usize, usize)], step: usize) -> Vec<(usize, usize, f64)> {
        let score_one = |h: &mut Hypothesis, &(k, i): &(usize, usize)| {
            let p = &self.set.primitives[k];
            h.place_latent(p, &self.roots[k], p.point(i), &self.placements[k]);
            (
                k,
                i,
                h.score_rows(self.observation, self.body, self.camera, step),
            )
        };
        #[cfg(feature = "rayon")]
        {
            use rayon::prelude::*;
            jobs.par_iter()
                .map_init(Hypothesis::new, score_one)
                .collect()
        }
        #[cfg(not(feature = "rayon"))]
        {
            let mut h = Hypothesis::new();
            jobs.iter().map(|j| score_one(&mut h, j)).collect()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::scene::track::{Source, TrackScene};

    #[test]
    fn the_cover_holds_every_point_once_near_its_leader() {
        let s = TrackScene::build(Source::Parametric, 160, 120, 4).unwrap();
        let cfg = CoarseToFineConfig::default();
        let cover = CoarseToFine::new(&s.primitives, &cfg).unwrap();
        let total: usize = s.primitives.primitives.iter().map(|p| p.num_points()).sum();
        assert!(
            cover.num_groups() < total / 2,
            "{} groups",
            cover.num_groups()
        );
        let mut seen: Vec<Vec<bool>> = s
            .primitives
            .primitives
            .iter()
            .map(|p| vec![false; p.num_points()])
            .collect();
        for g in &cover.groups {
            let p = &s.primitives.primitives[g.primitive];
            let r = cfg.radius_steps * median_step(p);
            let lead = p.point(g.members[0] as usize);
            for &i in &g.members {
                assert!(!seen[g.primitive][i as usize], "point {i} twice");
                seen[g.primitive][i as usize] = true;
                assert!(distance2(p.point(i as usize), lead).sqrt() <= r + 1e-12);
            }
        }
        assert!(seen.iter().flatten().all(|&v| v));
        // Leaders of one primitive are farther apart than the radius.
        for (a, ga) in cover.groups.iter().enumerate() {
            for gb in &cover.groups[a + 1..] {
                if ga.primitive == gb.primitive {
                    let p = &s.primitives.primitives[ga.primitive];
                    let d = distance2(
                        p.point(ga.members[0] as usize),
                        p.point(gb.members[0] as usize),
                    );
                    assert!(d.sqrt() > cfg.radius_steps * median_step(p));
                }
            }
        }
    }

    #[test]
    fn coarse_to_fine_finds_the_exhaustive_best() {
        // Every frame of a held-out take: the same best point as scoring
        // every point, from a fraction of the renders.
        let s = TrackScene::build(Source::Parametric, 160, 120, 40).unwrap();
        let cover = CoarseToFine::new(&s.primitives, &CoarseToFineConfig::default()).unwrap();
        for f in (0..s.frames.len()).step_by(3) {
            let obs = FastObservation::new(&s.masks[f]).unwrap();
            let placements: Vec<Placement> = (0..s.primitives.primitives.len())
                .map(|k| s.true_placement(k, f).unwrap())
                .collect();
            let all = exhaustive(&s.primitives, &s.body, &s.camera, &obs, &placements).unwrap();
            let got = cover
                .search(&s.primitives, &s.body, &s.camera, &obs, &placements)
                .unwrap();
            assert_eq!(
                (got.primitive, got.point, got.log_likelihood),
                (all.primitive, all.point, all.log_likelihood),
                "frame {f}"
            );
            assert!(
                got.scored < all.scored / 2,
                "{} of {}",
                got.scored,
                all.scored
            );
        }
    }

    #[test]
    fn a_cover_searches_only_its_own_set() {
        let s = TrackScene::build(Source::Parametric, 160, 120, 2).unwrap();
        let cover = CoarseToFine::new(&s.primitives, &CoarseToFineConfig::default()).unwrap();
        let one = PrimitiveSet::new(vec![s.primitives.primitives[0].clone()]).unwrap();
        let obs = FastObservation::new(&s.masks[0]).unwrap();
        let pl = s.true_placement(0, 0).unwrap();
        let err = cover
            .search(&one, &s.body, &s.camera, &obs, &[pl])
            .unwrap_err();
        assert!(err.to_string().contains("cover was built for"), "{err}");
        for bad in [
            CoarseToFineConfig {
                keep: 0,
                ..CoarseToFineConfig::default()
            },
            CoarseToFineConfig {
                radius_steps: f64::NAN,
                ..CoarseToFineConfig::default()
            },
            CoarseToFineConfig {
                leader_rows: 0,
                ..CoarseToFineConfig::default()
            },
        ] {
            assert!(CoarseToFine::new(&s.primitives, &bad).is_err());
        }
    }
}
