//! A battery of particle filters, one per motion primitive.
//!
//! Each filter keeps its own random streams (its index is its id), so the
//! filters may run on any threads in any order and give the same result.

use super::{BendingCone, Best, FilterConfig, Likelihood, Manifold, MotionModel, ParticleFilter};
use crate::{Error, Result};

/// One [`ParticleFilter`] per primitive, stepped together frame by frame.
#[derive(Debug, Clone)]
pub struct FilterBank<M, Mm = BendingCone> {
    filters: Vec<ParticleFilter<M, Mm>>,
}

impl<M: Manifold + Sync + Send> FilterBank<M, BendingCone> {
    /// One bending-cone filter per manifold, all with `config`; filter `k`
    /// has id `k`.
    pub fn new(manifolds: Vec<M>, config: FilterConfig, seed: u64) -> Result<Self> {
        if manifolds.is_empty() {
            return Err(Error::invalid("filter bank: no primitives"));
        }
        let filters = manifolds
            .into_iter()
            .enumerate()
            .map(|(k, m)| ParticleFilter::new(m, config, seed, k as u64))
            .collect::<Result<Vec<_>>>()?;
        Ok(FilterBank { filters })
    }
}

impl<M, Mm> FilterBank<M, Mm>
where
    M: Manifold + Sync + Send,
    Mm: MotionModel<M> + Sync + Send,
{
    /// A bank of filters built by the caller (any motion model); their ids
    /// should differ so that their random streams do.
    pub fn from_filters(filters: Vec<ParticleFilter<M, Mm>>) -> Result<Self> {
        if filters.is_empty() {
            return Err(Error::invalid("filter bank: no primitives"));
        }
        Ok(FilterBank { filters })
    }

    /// Predicts, weighs and resamples every filter for `frame`, filter `k`
    /// weighed by `likelihoods[k]`. With feature `rayon` in a pool of several
    /// threads the filters run in parallel (each serially inside); the result
    /// is the same.
    pub fn step<L: Likelihood + Send>(&mut self, frame: u64, likelihoods: &mut [L]) -> Result<()> {
        if likelihoods.len() != self.filters.len() {
            return Err(Error::invalid(format!(
                "filter bank: {} likelihoods for {} filters",
                likelihoods.len(),
                self.filters.len()
            )));
        }
        #[cfg(feature = "rayon")]
        if super::parallel() {
            use rayon::prelude::*;
            self.filters
                .par_iter_mut()
                .zip(likelihoods.par_iter_mut())
                .for_each(|(f, l)| {
                    f.step(frame, l);
                });
            return Ok(());
        }
        for (f, l) in self.filters.iter_mut().zip(likelihoods.iter_mut()) {
            f.step(frame, l);
        }
        Ok(())
    }

    /// Gives filter `k` `counts[k]` particles ([`ParticleFilter::set_len`]).
    pub fn set_lens(&mut self, counts: &[usize]) -> Result<()> {
        if counts.len() != self.filters.len() {
            return Err(Error::invalid(format!(
                "filter bank: {} particle counts for {} filters",
                counts.len(),
                self.filters.len()
            )));
        }
        for (f, &n) in self.filters.iter_mut().zip(counts) {
            f.set_len(n);
        }
        Ok(())
    }

    /// Particles in all filters together.
    pub fn total_len(&self) -> usize {
        self.filters.iter().map(|f| f.len()).sum()
    }

    /// Re-initializes every filter uniformly over its manifold (after the
    /// person was lost, say).
    pub fn init_uniform(&mut self) {
        for f in &mut self.filters {
            f.init_uniform();
        }
    }

    /// Each filter's best log-likelihood of the last frame (`-inf` for a
    /// filter not yet weighed), in filter order.
    pub fn best_log_likelihoods(&self) -> impl ExactSizeIterator<Item = f64> + '_ {
        self.filters
            .iter()
            .map(|f| f.best().map_or(f64::NEG_INFINITY, |b| b.log_likelihood))
    }

    /// Each filter's best-particle progress of the last frame (`NaN` for a
    /// filter not yet weighed), in filter order.
    pub fn best_progress(&self) -> impl ExactSizeIterator<Item = f64> + '_ {
        self.filters
            .iter()
            .map(|f| f.best().map_or(f64::NAN, |b| b.progress))
    }

    /// The filter whose best particle has the highest likelihood, with that
    /// particle (ties: lowest filter index); `None` before the first frame.
    pub fn best(&self) -> Option<(usize, &Best)> {
        let mut out: Option<(usize, &Best)> = None;
        for (k, f) in self.filters.iter().enumerate() {
            if let Some(b) = f.best()
                && out.is_none_or(|(_, o)| b.log_likelihood > o.log_likelihood)
            {
                out = Some((k, b));
            }
        }
        out
    }

    /// The filters, in primitive order.
    pub fn filters(&self) -> &[ParticleFilter<M, Mm>] {
        &self.filters
    }

    /// The filters, mutably (to step them one by one).
    pub fn filters_mut(&mut self) -> &mut [ParticleFilter<M, Mm>] {
        &mut self.filters
    }

    /// Number of filters.
    pub fn len(&self) -> usize {
        self.filters.len()
    }

    /// Always false: a bank has at least one filter.
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// A bank's particles shared out: `total` particles over filters whose
/// posterior probabilities are `probabilities`, each getting at least
/// `floor` (less when `total` cannot give every filter that much, but
/// never fewer than one) and the rest in proportion to its probability,
/// rounded by largest remainder (ties to the lower index) so that the
/// counts add up to `total` (or to one per filter, if that is more).
/// Probabilities that are not finite and positive count as zero; when none
/// is, the rest is shared evenly.
pub fn shares(total: usize, floor: usize, probabilities: &[f64]) -> Vec<usize> {
    let k = probabilities.len();
    if k == 0 {
        return Vec::new();
    }
    let floor = floor.min(total / k).max(1);
    let rest = total.saturating_sub(floor * k);
    let clean = |p: f64| if p.is_finite() && p > 0.0 { p } else { 0.0 };
    let sum: f64 = probabilities.iter().map(|&p| clean(p)).sum();
    let exact: Vec<f64> = probabilities
        .iter()
        .map(|&p| {
            if sum > 0.0 {
                rest as f64 * clean(p) / sum
            } else {
                rest as f64 / k as f64
            }
        })
        .collect();
    let mut counts: Vec<usize> = exact.iter().map(|&e| e.floor() as usize).collect();
    let given: usize = counts.iter().sum();
    let mut order: Vec<usize> = (0..k).collect();
    // Largest fractional part first; the sort is stable, so ties keep
    // the lower index first.
    order.sort_by(|&a, &b| {
        let fa = exact[a] - exact[a].floor();
        let fb = exact[b] - exact[b].floor();
        fb.total_cmp(&fa)
    });
    for &i in order.iter().take(rest.saturating_sub(given)) {
        counts[i] += 1;
    }
    counts.iter().map(|c| c + floor).collect()
}

#[cfg(test)]
mod tests {
    use super::shares;

    #[test]
    fn shares_add_up_keep_the_floor_and_follow_the_probabilities() {
        let c = shares(300, 20, &[0.7, 0.1, 0.1, 0.05, 0.05, 0.0]);
        assert_eq!(c.iter().sum::<usize>(), 300);
        assert!(c.iter().all(|&n| n >= 20), "{c:?}");
        // 180 beyond the floors: 126, 18, 18, 9, 9, 0.
        assert_eq!(c, vec![146, 38, 38, 29, 29, 20]);
        // Rounding by largest remainder: 10 over three equal shares.
        assert_eq!(shares(13, 1, &[1.0, 1.0, 1.0]), vec![5, 4, 4]);
        // No usable probability: even shares.
        assert_eq!(shares(12, 0, &[f64::NAN, -1.0, 0.0]), vec![4, 4, 4]);
        // A total too small for the floors lowers them, never below one.
        assert_eq!(shares(10, 20, &[0.5, 0.5]), vec![5, 5]);
        assert_eq!(shares(2, 20, &[0.5, 0.2, 0.3]), vec![1, 1, 1]);
        assert!(shares(10, 1, &[]).is_empty());
    }

    #[test]
    fn shares_match_a_brute_force_rounding() {
        // Every way of giving the rest out: the chosen one is the nearest
        // to the exact proportions in the largest error.
        let p = [0.33, 0.41, 0.26];
        for total in 3..40 {
            let c = shares(total, 1, &p);
            assert_eq!(c.iter().sum::<usize>(), total);
            let rest = (total - 3) as f64;
            let err = |c: &[usize]| {
                c.iter()
                    .zip(p)
                    .map(|(&n, q)| ((n - 1) as f64 - rest * q).abs())
                    .fold(0.0, f64::max)
            };
            let mut best = f64::INFINITY;
            for a in 1..total {
                for b in 1..total - a {
                    let d = total - a - b;
                    if d >= 1 {
                        best = best.min(err(&[a, b, d]));
                    }
                }
            }
            assert!(err(&c) <= best + 1e-12, "{total}: {c:?}");
        }
    }
}
