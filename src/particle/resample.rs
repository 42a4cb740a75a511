//! Resampling as pure functions from weights to particle indices.
//!
//! Weights live in log space (`f64`) while a filter runs, because likelihoods
//! of rendered silhouettes span many orders of magnitude. [`normalize_into`]
//! turns log-weights into linear weights that sum to 1 (via
//! [`crate::math::log_sum_exp`]); the resamplers then draw indices from linear weights.
//! Every function writes into caller buffers, so a filter that keeps its
//! buffers resamples without allocating.

use rand::{Rng, RngExt};

/// How a filter picks the particles that survive a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Resampling {
    /// Independent draws from the weights (the original method): each index is
    /// chosen with probability `w_i`; counts are multinomial.
    #[default]
    Multinomial,
    /// One uniform offset and `N` evenly spaced pointers: index `i` is chosen
    /// `floor(N w_i)` or `ceil(N w_i)` times, which lowers resampling noise.
    Systematic,
}

/// Linear weights summing to 1 from log-weights, written into `weights`.
///
/// NaN log-weights count as `-inf` (a likelihood that could not be
/// evaluated gets no weight). When no entry is finite or `+inf` (all `-inf`
/// or NaN), the weights are uniform: with no evidence, every particle is as
/// good as any other. When some entries are `+inf`, they share the weight
/// equally. `weights` is resized to `log_weights.len()`; an empty input gives
/// an empty output.
pub fn normalize_into(log_weights: &[f64], weights: &mut Vec<f64>) {
    let n = log_weights.len();
    weights.clear();
    if n == 0 {
        return;
    }
    let clean = |x: f64| if x.is_nan() { f64::NEG_INFINITY } else { x };
    let m = log_weights
        .iter()
        .map(|&x| clean(x))
        .fold(f64::NEG_INFINITY, f64::max);
    if m == f64::NEG_INFINITY {
        weights.resize(n, 1.0 / n as f64);
        return;
    }
    if m == f64::INFINITY {
        let k = log_weights.iter().filter(|&&x| x == f64::INFINITY).count();
        weights.extend(log_weights.iter().map(|&x| {
            if x == f64::INFINITY {
                1.0 / k as f64
            } else {
                0.0
            }
        }));
        return;
    }
    weights.extend(log_weights.iter().map(|&x| (clean(x) - m).exp()));
    // The maximum contributes exp(0) = 1, so the sum is at least 1.
    let total: f64 = weights.iter().sum();
    for w in weights.iter_mut() {
        *w /= total;
    }
}

/// Allocating form of [`normalize_into`].
pub fn normalize(log_weights: &[f64]) -> Vec<f64> {
    let mut w = Vec::with_capacity(log_weights.len());
    normalize_into(log_weights, &mut w);
    w
}

/// Effective sample size `(sum w)^2 / sum w^2` of non-negative linear
/// weights: `N` for uniform weights, 1 when one particle holds all the
/// weight, 0 for an empty or all-zero set.
pub fn effective_sample_size(weights: &[f64]) -> f64 {
    let s: f64 = weights.iter().sum();
    let s2: f64 = weights.iter().map(|w| w * w).sum();
    if s2 > 0.0 { s * s / s2 } else { 0.0 }
}

/// Cumulative sums of `weights` into `cdf`; returns the total. A total that is
/// not positive and finite (all weights zero, or bad values) makes `cdf` the
/// cumulative sum of uniform weights and returns `len` instead, so the
/// resamplers below fall back to uniform choice rather than failing.
fn cumulate(weights: &[f64], cdf: &mut Vec<f64>) -> f64 {
    debug_assert!(
        weights.iter().all(|w| *w >= 0.0 || w.is_nan()),
        "negative weight"
    );
    cdf.clear();
    let mut acc = 0.0;
    for &w in weights {
        // Negative or NaN weights count as zero.
        acc += if w > 0.0 { w } else { 0.0 };
        cdf.push(acc);
    }
    if acc > 0.0 && acc.is_finite() {
        acc
    } else {
        cdf.clear();
        cdf.extend((1..=weights.len()).map(|i| i as f64));
        weights.len() as f64
    }
}

/// The first index whose cumulative weight exceeds `u` (`0 <= u < total`).
/// Zero-weight entries repeat the previous cumulative value, so they are
/// never returned.
fn search(cdf: &[f64], u: f64) -> usize {
    cdf.partition_point(|&c| c <= u).min(cdf.len() - 1)
}

/// Multinomial resampling: `out.len()` independent draws, index `i` with
/// probability `weights[i] / sum(weights)`, written into `out`.
///
/// Weights need not be normalized; negative and NaN weights count as zero, and
/// an all-zero set is drawn uniformly. `cdf` is scratch. Costs
/// `O(N + M log N)` for `N` weights and `M` draws. An empty `weights` leaves
/// `out` untouched (there is nothing to draw).
pub fn multinomial<R: Rng + ?Sized>(
    weights: &[f64],
    rng: &mut R,
    cdf: &mut Vec<f64>,
    out: &mut [usize],
) {
    if weights.is_empty() {
        return;
    }
    let total = cumulate(weights, cdf);
    for o in out.iter_mut() {
        let u = rng.random::<f64>() * total;
        *o = search(cdf, u);
    }
}

/// Systematic resampling: one uniform offset `u0` in `[0, 1)` and the
/// pointers `(j + u0) / M` for `j = 0..M`, written into `out` in ascending
/// index order.
///
/// Index `i` is drawn `floor(M w_i)` or `ceil(M w_i)` times (`w` normalized),
/// so the counts never stray from their expectation by a whole particle.
/// Weight handling and scratch as for [`multinomial`]. Costs `O(N + M)`.
pub fn systematic<R: Rng + ?Sized>(
    weights: &[f64],
    rng: &mut R,
    cdf: &mut Vec<f64>,
    out: &mut [usize],
) {
    if weights.is_empty() {
        return;
    }
    let total = cumulate(weights, cdf);
    let m = out.len() as f64;
    let u0: f64 = rng.random();
    let mut i = 0;
    let last = cdf.len() - 1;
    for (j, o) in out.iter_mut().enumerate() {
        let u = (j as f64 + u0) / m * total;
        while i < last && cdf[i] <= u {
            i += 1;
        }
        *o = i;
    }
}

/// Resamples with `method`: see [`multinomial`] and [`systematic`].
pub fn resample<R: Rng + ?Sized>(
    method: Resampling,
    weights: &[f64],
    rng: &mut R,
    cdf: &mut Vec<f64>,
    out: &mut [usize],
) {
    match method {
        Resampling::Multinomial => multinomial(weights, rng, cdf, out),
        Resampling::Systematic => systematic(weights, rng, cdf, out),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::log_sum_exp;
    use crate::rng::stream;
    use proptest::prelude::*;

    /// Brute-force reference: ln of the plain sum, fine for small magnitudes.
    fn lse_reference(xs: &[f64]) -> f64 {
        xs.iter().map(|x| x.exp()).sum::<f64>().ln()
    }

    fn counts(idx: &[usize], n: usize) -> Vec<usize> {
        let mut c = vec![0; n];
        for &i in idx {
            c[i] += 1;
        }
        c
    }

    #[test]
    fn log_sum_exp_edge_cases() {
        assert_eq!(log_sum_exp(&[]), f64::NEG_INFINITY);
        assert_eq!(log_sum_exp(&[f64::NEG_INFINITY; 3]), f64::NEG_INFINITY);
        assert_eq!(log_sum_exp(&[0.0, f64::INFINITY]), f64::INFINITY);
        assert!(log_sum_exp(&[0.0, f64::NAN]).is_nan());
        // Huge magnitudes that overflow exp() directly.
        let v = log_sum_exp(&[1000.0, 1000.0]);
        assert!((v - (1000.0 + 2f64.ln())).abs() < 1e-12);
        let v = log_sum_exp(&[-1000.0, -1000.0]);
        assert!((v - (-1000.0 + 2f64.ln())).abs() < 1e-12);
    }

    #[test]
    fn all_neg_inf_gives_uniform() {
        let w = normalize(&[f64::NEG_INFINITY; 4]);
        assert_eq!(w, vec![0.25; 4]);
        let w = normalize(&[f64::NAN, f64::NEG_INFINITY]);
        assert_eq!(w, vec![0.5; 2]);
        assert!(normalize(&[]).is_empty());
    }

    #[test]
    fn infinite_weights_share() {
        let w = normalize(&[f64::INFINITY, 3.0, f64::INFINITY]);
        assert_eq!(w, vec![0.5, 0.0, 0.5]);
    }

    #[test]
    fn one_nonzero_weight_takes_every_draw() {
        let lw = [
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
            -5.0,
            f64::NEG_INFINITY,
        ];
        let w = normalize(&lw);
        assert_eq!(w, vec![0.0, 0.0, 1.0, 0.0]);
        assert_eq!(effective_sample_size(&w), 1.0);
        let mut cdf = Vec::new();
        for method in [Resampling::Multinomial, Resampling::Systematic] {
            let mut out = vec![usize::MAX; 50];
            resample(method, &w, &mut stream(3, &[1]), &mut cdf, &mut out);
            assert!(out.iter().all(|&i| i == 2), "{method:?}: {out:?}");
        }
    }

    #[test]
    fn zero_weights_fall_back_to_uniform_draws() {
        let mut cdf = Vec::new();
        let mut out = vec![0; 4000];
        multinomial(&[0.0; 4], &mut stream(5, &[]), &mut cdf, &mut out);
        let c = counts(&out, 4);
        assert!(c.iter().all(|&k| (800..1200).contains(&k)), "{c:?}");
        systematic(&[0.0; 4], &mut stream(5, &[]), &mut cdf, &mut out);
        assert_eq!(counts(&out, 4), vec![1000; 4]);
    }

    #[test]
    fn ess_of_uniform_is_n() {
        assert!((effective_sample_size(&[0.1; 10]) - 10.0).abs() < 1e-9);
        assert_eq!(effective_sample_size(&[]), 0.0);
    }

    /// Multinomial counts average to `M w_i` over many draws: with 400 draws
    /// of 200 particles each, the standard error of the mean count is below
    /// 0.04 particles, so a 0.25 tolerance fails only by a real bias.
    #[test]
    fn multinomial_mean_counts_match_expectation() {
        let lw: Vec<f64> = (0..7).map(|i| -(i as f64) * 0.5).collect();
        let w = normalize(&lw);
        let (m, reps) = (200, 400);
        let mut mean = [0.0; 7];
        let mut cdf = Vec::new();
        let mut out = vec![0; m];
        for r in 0..reps {
            multinomial(&w, &mut stream(11, &[r]), &mut cdf, &mut out);
            for (k, c) in counts(&out, 7).into_iter().enumerate() {
                mean[k] += c as f64 / reps as f64;
            }
        }
        for k in 0..7 {
            let expect = m as f64 * w[k];
            assert!(
                (mean[k] - expect).abs() < 0.25,
                "index {k}: mean {} expected {expect}",
                mean[k]
            );
        }
    }

    fn log_weights() -> impl Strategy<Value = Vec<f64>> {
        prop::collection::vec(
            prop_oneof![
                8 => -50.0f64..50.0,
                1 => Just(f64::NEG_INFINITY),
            ],
            1..60,
        )
    }

    proptest! {
        #[test]
        fn log_sum_exp_matches_reference(xs in prop::collection::vec(-30.0f64..30.0, 1..40)) {
            let a = log_sum_exp(&xs);
            let b = lse_reference(&xs);
            prop_assert!((a - b).abs() < 1e-9 * b.abs().max(1.0));
        }

        #[test]
        fn normalized_weights_sum_to_one(lw in log_weights(), shift in -1e6f64..1e6) {
            let shifted: Vec<f64> = lw.iter().map(|x| x + shift).collect();
            let w = normalize(&shifted);
            prop_assert_eq!(w.len(), lw.len());
            prop_assert!(w.iter().all(|&x| (0.0..=1.0).contains(&x)));
            prop_assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            // Shifting every log-weight leaves the weights unchanged.
            let w0 = normalize(&lw);
            for (a, b) in w.iter().zip(&w0) {
                prop_assert!((a - b).abs() < 1e-9);
            }
            // The normalized weights are exp(lw - lse(lw)).
            let l = log_sum_exp(&lw);
            if l.is_finite() {
                for (x, wi) in lw.iter().zip(&w0) {
                    prop_assert!((wi - (x - l).exp()).abs() < 1e-12);
                }
            }
            let ess = effective_sample_size(&w);
            prop_assert!(ess >= 1.0 - 1e-9 && ess <= lw.len() as f64 + 1e-9);
        }

        #[test]
        fn indices_in_range_and_only_positive_weights(
            lw in log_weights(), m in 1usize..200, seed in any::<u64>()
        ) {
            let w = normalize(&lw);
            let mut cdf = Vec::new();
            for method in [Resampling::Multinomial, Resampling::Systematic] {
                let mut out = vec![usize::MAX; m];
                resample(method, &w, &mut stream(seed, &[]), &mut cdf, &mut out);
                for &i in &out {
                    prop_assert!(i < w.len());
                    prop_assert!(w[i] > 0.0, "{:?} chose zero-weight index {}", method, i);
                }
            }
        }

        #[test]
        fn systematic_counts_are_floor_or_ceil(
            lw in log_weights(), m in 1usize..300, seed in any::<u64>()
        ) {
            let w = normalize(&lw);
            let mut cdf = Vec::new();
            let mut out = vec![0; m];
            systematic(&w, &mut stream(seed, &[]), &mut cdf, &mut out);
            prop_assert!(out.windows(2).all(|p| p[0] <= p[1]));
            for (i, c) in counts(&out, w.len()).into_iter().enumerate() {
                let e = m as f64 * w[i];
                // The slack covers rounding when M w_i is an exact integer.
                let lo = (e - 1e-9).floor() as usize;
                let hi = (e + 1e-9).ceil() as usize;
                prop_assert!(lo <= c && c <= hi, "index {}: count {} expected {}", i, c, e);
            }
        }
    }
}
