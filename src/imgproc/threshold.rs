//! Automatic thresholds: Otsu's method on a histogram.

/// Otsu's threshold for a histogram `hist[v]` = number of samples with value
/// v: the t maximising the between-class variance of {v < t} and {v >= t}.
/// Returns `None` when the histogram has fewer than two distinct values.
pub fn otsu(hist: &[u64]) -> Option<usize> {
    otsu_by(hist, |v| v as f64)
}

/// Otsu's threshold with bin `v` standing for the value `value(v)` (increasing
/// in v): for example ln(1 + v), which gives a skewed foreground mode less
/// pull than the plain method.
pub fn otsu_by(hist: &[u64], value: impl Fn(usize) -> f64) -> Option<usize> {
    let total: u64 = hist.iter().sum();
    let sum: f64 = hist
        .iter()
        .enumerate()
        .map(|(v, &n)| value(v) * n as f64)
        .sum();
    let (mut w0, mut sum0) = (0u64, 0.0f64);
    let mut best: Option<(f64, usize)> = None;
    for (t, &n) in hist.iter().enumerate() {
        // Class 0 is [0, t), class 1 is [t, end).
        if w0 > 0 && w0 < total {
            let (a, b) = (w0 as f64, (total - w0) as f64);
            let (m0, m1) = (sum0 / a, (sum - sum0) / b);
            let var = a * b * (m0 - m1) * (m0 - m1);
            if best.is_none_or(|(bv, _)| var > bv) {
                best = Some((var, t));
            }
        }
        w0 += n;
        sum0 += value(t) * n as f64;
    }
    best.map(|(_, t)| t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Between-class variance of a split, computed directly from the samples.
    fn split_variance(hist: &[u64], t: usize) -> f64 {
        let samples: Vec<f64> = hist
            .iter()
            .enumerate()
            .flat_map(|(v, &n)| std::iter::repeat_n(v as f64, n as usize))
            .collect();
        let (lo, hi): (Vec<f64>, Vec<f64>) = samples.iter().partition(|&&v| v < t as f64);
        if lo.is_empty() || hi.is_empty() {
            return -1.0;
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let n = samples.len() as f64;
        let (p0, p1) = (lo.len() as f64 / n, hi.len() as f64 / n);
        p0 * p1 * (mean(&lo) - mean(&hi)).powi(2)
    }

    proptest! {
        #[test]
        fn otsu_maximises_between_class_variance(hist in proptest::collection::vec(0u64..20, 2..40)) {
            match otsu(&hist) {
                None => prop_assert!(hist.iter().filter(|&&n| n > 0).count() < 2),
                Some(t) => {
                    let best = (0..=hist.len()).map(|s| split_variance(&hist, s)).fold(f64::MIN, f64::max);
                    prop_assert!((split_variance(&hist, t) - best).abs() <= 1e-9 * best.max(1.0));
                }
            }
        }
    }

    #[test]
    fn two_modes_split_between_them() {
        let mut h = vec![0u64; 100];
        h[10] = 500;
        h[12] = 300;
        h[80] = 50;
        let t = otsu(&h).unwrap();
        assert!(t > 12 && t <= 80, "{t}");
    }
}
