//! Particle filters in motion-primitive latent spaces.
//!
//! Each filter tracks one primitive: its particles are latent points, moved
//! from frame to frame by a [`MotionModel`] (by default the [`BendingCone`]),
//! weighted by a [`Likelihood`] (in the tracker, the silhouette likelihood of
//! the pose a latent point decodes to), and resampled by weight. A
//! [`FilterBank`] runs one filter per primitive; its per-filter best
//! likelihoods and progress feed [`crate::activity`].
//!
//! The split: [`resample`] holds pure functions from weights to indices,
//! [`motion`] the manifold seam and the motion model, this module the filter
//! loop, and [`bank`] the battery of filters.
//!
//! ## Reproducibility
//!
//! Every draw comes from [`crate::rng::stream`] with the user's seed and a
//! path naming it: `[filter, frame, particle]` for a particle's motion,
//! `[filter, frame]` for the frame's resampling and
//! `[filter, INIT_FRAME, particle]` for initialization (frame number
//! [`INIT_FRAME`] is reserved). No draw depends on which thread runs it, so
//! the parallel paths (feature `rayon`, taken when the current rayon pool has
//! more than one thread) give bit-identical results to the serial ones.

pub mod bank;
pub mod motion;
pub mod resample;

pub use bank::FilterBank;
pub use motion::{BendingCone, BendingConeConfig, Manifold, MotionModel};
pub use resample::Resampling;

use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};

use crate::rng::stream;
use crate::{Error, Result};

/// Frame number reserved for the random streams of initialization.
pub const INIT_FRAME: u64 = u64::MAX;

/// Scores a latent point against the current observation.
///
/// Implemented for closures `FnMut(&[f64]) -> f64`. `&mut self` lets an
/// implementation keep scratch buffers (a rendered silhouette, say).
pub trait Likelihood {
    /// Natural log of the likelihood of latent point `z`. `-inf` means
    /// impossible; NaN counts as `-inf`.
    fn log_likelihood(&mut self, z: &[f64]) -> f64;
}

impl<F: FnMut(&[f64]) -> f64> Likelihood for F {
    fn log_likelihood(&mut self, z: &[f64]) -> f64 {
        self(z)
    }
}

/// Parameters of one particle filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterConfig {
    /// Particles per filter. Default 100.
    pub particles: usize,
    /// Resampling method. Default [`Resampling::Multinomial`], as the
    /// original.
    pub resampling: Resampling,
    /// Resample when the effective sample size falls below this fraction of
    /// the particle count (dimensionless, 0..=1). Default 1.0: resample every
    /// frame, as the original.
    pub resample_below: f64,
    /// Parameters of the bending-cone motion model.
    pub motion: BendingConeConfig,
}

impl Default for FilterConfig {
    fn default() -> Self {
        FilterConfig {
            particles: 100,
            resampling: Resampling::Multinomial,
            resample_below: 1.0,
            motion: BendingConeConfig::default(),
        }
    }
}

/// Most particles per filter: a thousand times the default, and far past
/// where more particles stop helping.
pub const MAX_PARTICLES: usize = 100_000;

impl FilterConfig {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_PARTICLES).contains(&self.particles) {
            return Err(Error::invalid(format!(
                "particle filter: particles must be in 1..={MAX_PARTICLES}, got {}",
                self.particles
            )));
        }
        if !(0.0..=1.0).contains(&self.resample_below) {
            return Err(Error::invalid(format!(
                "particle filter: resample_below must be in 0..=1, got {}",
                self.resample_below
            )));
        }
        self.motion.validate()
    }
}

/// The best particle (highest log-likelihood) of a filter's last weighing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Best {
    /// Index of the particle (before resampling).
    pub particle: usize,
    /// Its log-likelihood.
    pub log_likelihood: f64,
    /// The manifold point nearest to it.
    pub nearest: usize,
    /// That point's progress along its trajectory (0 start .. 1 end).
    pub progress: f64,
}

/// A particle filter over one manifold.
///
/// A frame is [`predict`](Self::predict), [`weigh`](Self::weigh) (or
/// [`weigh_parallel`](Self::weigh_parallel)), then
/// [`resample`](Self::resample); [`step`](Self::step) does all three. The
/// filter keeps every buffer it needs, so a frame allocates nothing (the
/// parallel paths allocate one scratch buffer per rayon task, not per
/// particle).
#[derive(Debug, Clone)]
pub struct ParticleFilter<M, Mm = BendingCone> {
    manifold: M,
    motion: Mm,
    config: FilterConfig,
    seed: u64,
    id: u64,
    dims: usize,
    particles: Vec<f64>,
    spare: Vec<f64>,
    log_weights: Vec<f64>,
    log_likelihoods: Vec<f64>,
    weights: Vec<f64>,
    cdf: Vec<f64>,
    indices: Vec<usize>,
    scratch: Vec<f64>,
    best: Option<Best>,
    best_point: Vec<f64>,
}

impl<M: Manifold + Sync> ParticleFilter<M, BendingCone> {
    /// A filter with the bending-cone motion model, its particles spread
    /// uniformly over the manifold's points. `id` names the filter in the
    /// random streams (use the primitive's index).
    pub fn new(manifold: M, config: FilterConfig, seed: u64, id: u64) -> Result<Self> {
        let motion = BendingCone::new(config.motion, &manifold)?;
        Self::with_motion(manifold, motion, config, seed, id)
    }
}

impl<M, Mm> ParticleFilter<M, Mm>
where
    M: Manifold + Sync,
    Mm: MotionModel<M> + Sync,
{
    /// A filter with any motion model (`config.motion` is then unused),
    /// initialized as [`init_uniform`](Self::init_uniform).
    pub fn with_motion(
        manifold: M,
        motion: Mm,
        config: FilterConfig,
        seed: u64,
        id: u64,
    ) -> Result<Self> {
        config.validate()?;
        let dims = manifold.dims();
        if dims == 0 || manifold.num_points() == 0 {
            return Err(Error::invalid(
                "particle filter: the manifold has no points or no dimensions",
            ));
        }
        let n = config.particles;
        let scratch = vec![0.0; motion.scratch_len(dims)];
        let mut f = ParticleFilter {
            manifold,
            motion,
            config,
            seed,
            id,
            dims,
            particles: vec![0.0; n * dims],
            spare: vec![0.0; n * dims],
            log_weights: vec![0.0; n],
            log_likelihoods: vec![f64::NEG_INFINITY; n],
            weights: Vec::with_capacity(n),
            cdf: Vec::with_capacity(n),
            indices: vec![0; n],
            scratch,
            best: None,
            best_point: vec![0.0; dims],
        };
        f.init_uniform();
        Ok(f)
    }

    /// Places each particle on a manifold point drawn uniformly, with equal
    /// weights, and forgets the best particle.
    pub fn init_uniform(&mut self) {
        let np = self.manifold.num_points();
        let d = self.dims;
        for (i, z) in self.particles.chunks_exact_mut(d).enumerate() {
            let mut rng = stream(self.seed, &[self.id, INIT_FRAME, i as u64]);
            let k = rng.random_range(0..np);
            z.copy_from_slice(self.manifold.point(k));
        }
        self.reset_weights();
    }

    /// Places particle `i` at `points[i % k]` (`k` points of `dims()` values,
    /// concatenated) plus isotropic Gaussian noise of standard deviation `sd`
    /// (latent units), with equal weights.
    pub fn init_around(&mut self, points: &[f64], sd: f64) -> Result<()> {
        let d = self.dims;
        if points.is_empty() || !points.len().is_multiple_of(d) {
            return Err(Error::invalid(format!(
                "particle filter: {} values are not a whole number of {d}-dimensional points",
                points.len()
            )));
        }
        if !(sd >= 0.0 && sd.is_finite()) || points.iter().any(|x| !x.is_finite()) {
            return Err(Error::invalid(
                "particle filter: initial points and spread must be finite (spread >= 0)",
            ));
        }
        let k = points.len() / d;
        for (i, z) in self.particles.chunks_exact_mut(d).enumerate() {
            let mut rng = stream(self.seed, &[self.id, INIT_FRAME, i as u64]);
            let p = &points[(i % k) * d..(i % k + 1) * d];
            for (x, c) in z.iter_mut().zip(p) {
                let g: f64 = StandardNormal.sample(&mut rng);
                *x = c + sd * g;
            }
        }
        self.reset_weights();
        Ok(())
    }

    fn reset_weights(&mut self) {
        self.log_weights.fill(0.0);
        self.log_likelihoods.fill(f64::NEG_INFINITY);
        self.best = None;
    }

    /// Moves every particle with the motion model, particle `i` drawing from
    /// stream `[id, frame, i]`.
    pub fn predict(&mut self, frame: u64) {
        debug_assert_ne!(
            frame, INIT_FRAME,
            "frame number reserved for initialization"
        );
        let d = self.dims;
        let (seed, id) = (self.seed, self.id);
        let (manifold, motion) = (&self.manifold, &self.motion);
        #[cfg(feature = "rayon")]
        if parallel() {
            use rayon::prelude::*;
            let len = self.scratch.len();
            self.particles
                .par_chunks_exact_mut(d)
                .enumerate()
                .for_each_init(
                    || vec![0.0; len],
                    |scratch, (i, z)| {
                        let mut rng = stream(seed, &[id, frame, i as u64]);
                        motion.propagate(manifold, z, &mut rng, scratch);
                    },
                );
            return;
        }
        for (i, z) in self.particles.chunks_exact_mut(d).enumerate() {
            let mut rng = stream(seed, &[id, frame, i as u64]);
            motion.propagate(manifold, z, &mut rng, &mut self.scratch);
        }
    }

    /// Weighs every particle by `likelihood` (serially) and records the best.
    pub fn weigh<L: Likelihood + ?Sized>(&mut self, likelihood: &mut L) {
        let d = self.dims;
        for (z, l) in self
            .particles
            .chunks_exact(d)
            .zip(self.log_likelihoods.iter_mut())
        {
            *l = clean(likelihood.log_likelihood(z));
        }
        self.finish_weighing();
    }

    /// As [`weigh`](Self::weigh), spreading particles over the current rayon
    /// pool; `make` builds one likelihood per rayon task. Serial (one
    /// likelihood) without feature `rayon` or with a one-thread pool. The
    /// result equals [`weigh`](Self::weigh)'s whenever the likelihood is a
    /// pure function of `z`.
    pub fn weigh_parallel<L, F>(&mut self, make: F)
    where
        L: Likelihood,
        F: Fn() -> L + Sync + Send,
    {
        #[cfg(feature = "rayon")]
        if parallel() {
            use rayon::prelude::*;
            let d = self.dims;
            self.particles
                .par_chunks_exact(d)
                .zip(self.log_likelihoods.par_iter_mut())
                .for_each_init(&make, |lik, (z, l)| *l = clean(lik.log_likelihood(z)));
            self.finish_weighing();
            return;
        }
        self.weigh(&mut make());
    }

    fn finish_weighing(&mut self) {
        let mut best = 0;
        for (i, (w, &l)) in self
            .log_weights
            .iter_mut()
            .zip(&self.log_likelihoods)
            .enumerate()
        {
            *w += l;
            // Strictly greater: ties go to the lowest index.
            if l > self.log_likelihoods[best] {
                best = i;
            }
        }
        let d = self.dims;
        self.best_point
            .copy_from_slice(&self.particles[best * d..(best + 1) * d]);
        let nearest = self.manifold.nearest(&self.best_point);
        self.best = Some(Best {
            particle: best,
            log_likelihood: self.log_likelihoods[best],
            nearest,
            progress: self.manifold.progress(nearest),
        });
    }

    /// Resamples by weight (stream `[id, frame]`) when the effective sample
    /// size is below `resample_below` times the particle count (always, with
    /// the default 1.0); returns whether it did. Afterwards weights are equal.
    pub fn resample(&mut self, frame: u64) -> bool {
        resample::normalize_into(&self.log_weights, &mut self.weights);
        let n = self.len() as f64;
        let ess = resample::effective_sample_size(&self.weights);
        if self.config.resample_below < 1.0 && ess >= self.config.resample_below * n {
            return false;
        }
        let mut rng = stream(self.seed, &[self.id, frame]);
        resample::resample(
            self.config.resampling,
            &self.weights,
            &mut rng,
            &mut self.cdf,
            &mut self.indices,
        );
        let d = self.dims;
        for (dst, &src) in self.spare.chunks_exact_mut(d).zip(&self.indices) {
            dst.copy_from_slice(&self.particles[src * d..(src + 1) * d]);
        }
        std::mem::swap(&mut self.particles, &mut self.spare);
        self.log_weights.fill(0.0);
        true
    }

    /// One frame, serially: predict, weigh, resample. Returns the best
    /// particle of this frame.
    pub fn step<L: Likelihood + ?Sized>(&mut self, frame: u64, likelihood: &mut L) -> Best {
        self.predict(frame);
        self.weigh(likelihood);
        let best = self.best_or_first();
        self.resample(frame);
        best
    }

    fn best_or_first(&self) -> Best {
        // finish_weighing always sets it; the fallback only keeps this total.
        self.best.unwrap_or(Best {
            particle: 0,
            log_likelihood: f64::NEG_INFINITY,
            nearest: 0,
            progress: 0.0,
        })
    }

    /// The best particle of the last weighing, `None` before the first (or
    /// after an initialization).
    pub fn best(&self) -> Option<&Best> {
        self.best.as_ref()
    }

    /// The latent point of the best particle of the last weighing.
    pub fn best_point(&self) -> Option<&[f64]> {
        self.best.map(|_| self.best_point.as_slice())
    }

    /// Particle `i`'s latent point.
    ///
    /// # Panics
    /// If `i >= len()`.
    pub fn particle(&self, i: usize) -> &[f64] {
        &self.particles[i * self.dims..(i + 1) * self.dims]
    }

    /// All particles, `len() * dims()` values, particle after particle.
    pub fn particles(&self) -> &[f64] {
        &self.particles
    }

    /// Log-weights, up to a constant (0 after resampling).
    pub fn log_weights(&self) -> &[f64] {
        &self.log_weights
    }

    /// Log-likelihoods of the last weighing, before resampling reordered the
    /// particles (`-inf` before any).
    pub fn log_likelihoods(&self) -> &[f64] {
        &self.log_likelihoods
    }

    /// Number of particles: `config().particles` unless
    /// [`set_len`](Self::set_len) changed it.
    pub fn len(&self) -> usize {
        self.log_weights.len()
    }

    /// Changes the number of particles to `n` (clamped to
    /// `1..=`[`MAX_PARTICLES`]) without a random draw: particle `j` of the
    /// new set is particle `floor(j * len / n)` of the old one, with its
    /// weight and likelihood, so fewer particles are an even thinning of
    /// the set and more repeat each particle, which the next prediction
    /// spreads. Right after a resampling (equal weights) the new set
    /// represents the same distribution. The best particle of the last
    /// weighing ([`best`](Self::best), [`best_point`](Self::best_point)) is
    /// kept.
    pub fn set_len(&mut self, n: usize) {
        let n = n.clamp(1, MAX_PARTICLES);
        let old = self.len();
        if n == old {
            return;
        }
        let d = self.dims;
        let pick = |j: usize| j * old / n;
        self.spare.resize(n * d, 0.0);
        for (j, dst) in self.spare.chunks_exact_mut(d).enumerate() {
            let i = pick(j);
            dst.copy_from_slice(&self.particles[i * d..(i + 1) * d]);
        }
        std::mem::swap(&mut self.particles, &mut self.spare);
        self.spare.resize(n * d, 0.0);
        let remap = |v: &mut Vec<f64>, scratch: &mut Vec<f64>| {
            scratch.clear();
            scratch.extend((0..n).map(|j| v[pick(j)]));
            std::mem::swap(v, scratch);
        };
        let mut scratch = std::mem::take(&mut self.weights);
        remap(&mut self.log_weights, &mut scratch);
        remap(&mut self.log_likelihoods, &mut scratch);
        self.weights = scratch;
        self.indices.resize(n, 0);
    }

    /// Always false: a filter has at least one particle.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Dimension of the latent space.
    pub fn dims(&self) -> usize {
        self.dims
    }

    /// The manifold tracked.
    pub fn manifold(&self) -> &M {
        &self.manifold
    }

    /// The configuration.
    pub fn config(&self) -> &FilterConfig {
        &self.config
    }

    /// The filter's id in the random streams.
    pub fn id(&self) -> u64 {
        self.id
    }
}

/// NaN becomes `-inf`, so comparisons and sums stay meaningful.
fn clean(l: f64) -> f64 {
    if l.is_nan() { f64::NEG_INFINITY } else { l }
}

/// Whether to take the parallel path: only in a pool of several threads.
#[cfg(feature = "rayon")]
fn parallel() -> bool {
    crate::parallel::threads() > 1
}

#[cfg(test)]
mod tests;
