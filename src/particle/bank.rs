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
