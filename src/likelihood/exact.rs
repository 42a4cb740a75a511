//! Exact silhouette likelihoods: the chamfer likelihood of the original design
//! and the overlap (xor) count, computed over every pixel.
//!
//! Units: distances are in pixels of the mask grid, so the chamfer cost
//! dot(I, DT(S)) + dot(DT(I), S) is a sum of pixel distances (pixels), and eps
//! is in the same unit. The overlap cost is a pixel count.

use crate::error::{Error, Result};
use crate::imgproc::Mask;
use crate::imgproc::distance::{DistanceTransformer, Metric};

/// Default eps added to the costs (pixels): it keeps L finite (L = 1/eps) when
/// the rendered silhouette equals the observed one.
pub const DEFAULT_EPS: f64 = 1.0;

/// The observed silhouette I of one frame with its distance transform DT(I).
#[derive(Debug, Clone)]
pub struct Observation {
    mask: Mask,
    dt: Vec<f32>,
    metric: Metric,
    eps: f64,
    transformer: DistanceTransformer,
}

/// Per-thread scratch for scoring: the rendered mask's distance transform.
/// Buffers grow on first use and are reused afterwards.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    transformer: DistanceTransformer,
    dt: Vec<f32>,
}

impl Workspace {
    /// An empty workspace.
    pub fn new() -> Self {
        Self::default()
    }
}

impl Observation {
    /// Precomputes DT(`observed`) with `metric`; eps is [`DEFAULT_EPS`].
    pub fn new(observed: &Mask, metric: Metric) -> Result<Self> {
        let mut o = Observation {
            mask: Mask::new(0, 0),
            dt: Vec::new(),
            metric,
            eps: DEFAULT_EPS,
            transformer: DistanceTransformer::new(metric),
        };
        o.update(observed)?;
        Ok(o)
    }

    /// Sets eps (pixels, finite and > 0).
    pub fn with_eps(mut self, eps: f64) -> Result<Self> {
        if !(eps.is_finite() && eps > 0.0) {
            return Err(Error::invalid(format!(
                "likelihood eps must be finite and > 0, got {eps}"
            )));
        }
        self.eps = eps;
        Ok(self)
    }

    /// Replaces the observed silhouette (next frame), reusing the buffers.
    pub fn update(&mut self, observed: &Mask) -> Result<()> {
        if observed.data.len() != observed.width * observed.height {
            return Err(Error::invalid(format!(
                "observed mask {}x{} holds {} values",
                observed.width,
                observed.height,
                observed.data.len()
            )));
        }
        self.mask.width = observed.width;
        self.mask.height = observed.height;
        self.mask.data.clear();
        self.mask.data.extend_from_slice(&observed.data);
        self.dt.resize(observed.data.len(), 0.0);
        self.transformer.transform(&self.mask, &mut self.dt)
    }

    /// The observed silhouette I.
    pub fn mask(&self) -> &Mask {
        &self.mask
    }

    /// DT(I): each pixel's distance (pixels) to the nearest observed foreground
    /// pixel, row-major.
    pub fn distance_map(&self) -> &[f32] {
        &self.dt
    }

    /// The distance metric.
    pub fn metric(&self) -> Metric {
        self.metric
    }

    /// The eps added to costs (pixels).
    pub fn eps(&self) -> f64 {
        self.eps
    }

    fn check(&self, rendered: &Mask) -> Result<()> {
        if rendered.width != self.mask.width
            || rendered.height != self.mask.height
            || rendered.data.len() != self.mask.data.len()
        {
            return Err(Error::invalid(format!(
                "rendered mask is {}x{} but the observation is {}x{}",
                rendered.width, rendered.height, self.mask.width, self.mask.height
            )));
        }
        Ok(())
    }

    /// The chamfer cost dot(I, DT(S)) + dot(DT(I), S) in pixels.
    pub fn chamfer_cost(&self, rendered: &Mask, ws: &mut Workspace) -> Result<f64> {
        self.check(rendered)?;
        if ws.transformer.metric() != self.metric {
            ws.transformer = DistanceTransformer::new(self.metric);
        }
        ws.dt.resize(rendered.data.len(), 0.0);
        ws.transformer.transform(rendered, &mut ws.dt)?;
        Ok(masked_sum(&self.mask.data, &ws.dt, self.mask.width)
            + masked_sum(&rendered.data, &self.dt, self.mask.width))
    }

    /// The chamfer likelihood L = 1 / (cost + eps), in 1/pixels.
    pub fn likelihood(&self, rendered: &Mask, ws: &mut Workspace) -> Result<f64> {
        Ok(1.0 / (self.chamfer_cost(rendered, ws)? + self.eps))
    }

    /// ln L = -ln(cost + eps), the form the particle filters accumulate.
    pub fn log_likelihood(&self, rendered: &Mask, ws: &mut Workspace) -> Result<f64> {
        Ok(-(self.chamfer_cost(rendered, ws)? + self.eps).ln())
    }

    /// sum(I xor S): pixels where exactly one of the two is foreground.
    pub fn xor_count(&self, rendered: &Mask) -> Result<usize> {
        self.check(rendered)?;
        let mut n = 0usize;
        for (a, b) in self.mask.data.chunks(4096).zip(rendered.data.chunks(4096)) {
            // u32 per chunk keeps the inner loop vectorisable without overflow.
            let c: u32 = a
                .iter()
                .zip(b)
                .map(|(&x, &y)| u32::from((x != 0) != (y != 0)))
                .sum();
            n += c as usize;
        }
        Ok(n)
    }

    /// The overlap likelihood 1 / (sum(I xor S) + eps).
    pub fn overlap_likelihood(&self, rendered: &Mask) -> Result<f64> {
        Ok(1.0 / (self.xor_count(rendered)? as f64 + self.eps))
    }
}

/// sum over pixels with mask != 0 of dist, rows summed in f32 (exact for
/// integer city-block distances of any allowed image) and added in f64.
fn masked_sum(mask: &[u8], dist: &[f32], width: usize) -> f64 {
    let width = width.max(1);
    mask.chunks(width)
        .zip(dist.chunks(width))
        .map(|(m, d)| {
            let row: f32 = m
                .iter()
                .zip(d)
                .map(|(&m, &d)| if m != 0 { d } else { 0.0 })
                .sum();
            f64::from(row)
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::imgproc::distance::tests::{arbitrary_mask, reference};
    use proptest::prelude::*;

    fn pair(max_w: usize, max_h: usize) -> impl Strategy<Value = (Mask, Mask)> {
        (1..=max_w, 1..=max_h, 0u32..=100, 0u32..=100).prop_flat_map(|(w, h, da, db)| {
            let mk = move |d: u32| {
                proptest::collection::vec(0u32..100, w * h).prop_map(move |r| Mask {
                    width: w,
                    height: h,
                    data: r.iter().map(|&v| (v < d) as u8).collect(),
                })
            };
            (mk(da), mk(db))
        })
    }

    /// Direct evaluation with the brute-force transform, in f64.
    fn brute_cost(i: &Mask, s: &Mask, metric: Metric) -> f64 {
        let (dti, dts) = (reference(i, metric), reference(s, metric));
        let mut c = 0.0;
        for p in 0..i.data.len() {
            if i.data[p] != 0 {
                c += f64::from(dts[p]);
            }
            if s.data[p] != 0 {
                c += f64::from(dti[p]);
            }
        }
        c
    }

    proptest! {
        #[test]
        fn chamfer_matches_brute_force((i, s) in pair(20, 15)) {
            let mut ws = Workspace::new();
            for metric in [Metric::CityBlock, Metric::Euclidean] {
                let obs = Observation::new(&i, metric).unwrap();
                let got = obs.chamfer_cost(&s, &mut ws).unwrap();
                let want = brute_cost(&i, &s, metric);
                prop_assert!((got - want).abs() <= 1e-4 * want.max(1.0), "{got} vs {want}");
                let l = obs.likelihood(&s, &mut ws).unwrap();
                prop_assert!((l - 1.0 / (want + DEFAULT_EPS)).abs() <= 1e-6 * l);
                // Symmetric in I and S.
                let back = Observation::new(&s, metric).unwrap().chamfer_cost(&i, &mut ws).unwrap();
                prop_assert!((back - got).abs() <= 1e-4 * got.max(1.0));
            }
        }

        #[test]
        fn xor_matches_brute_force((i, s) in pair(20, 15)) {
            let obs = Observation::new(&i, Metric::CityBlock).unwrap();
            let want = i.data.iter().zip(&s.data).filter(|(a, b)| a != b).count();
            prop_assert_eq!(obs.xor_count(&s).unwrap(), want);
        }

        #[test]
        fn identical_masks_score_best(m in arbitrary_mask(16, 12)) {
            let obs = Observation::new(&m, Metric::CityBlock).unwrap();
            let mut ws = Workspace::new();
            prop_assert_eq!(obs.chamfer_cost(&m, &mut ws).unwrap(), 0.0);
            prop_assert_eq!(obs.likelihood(&m, &mut ws).unwrap(), 1.0 / DEFAULT_EPS);
        }
    }

    #[test]
    fn cost_grows_with_displacement() {
        let square = |x0: usize| {
            let mut m = Mask::new(40, 20);
            for y in 5..15 {
                for x in x0..x0 + 10 {
                    m.set(x, y, 1);
                }
            }
            m
        };
        let obs = Observation::new(&square(10), Metric::Euclidean).unwrap();
        let mut ws = Workspace::new();
        let costs: Vec<f64> = (10..20)
            .map(|x| obs.chamfer_cost(&square(x), &mut ws).unwrap())
            .collect();
        assert!(costs.windows(2).all(|w| w[0] < w[1]), "{costs:?}");
    }

    #[test]
    fn empty_observation_stays_finite() {
        let obs = Observation::new(&Mask::new(10, 10), Metric::CityBlock).unwrap();
        let mut s = Mask::new(10, 10);
        s.set(3, 3, 1);
        let mut ws = Workspace::new();
        assert_eq!(obs.chamfer_cost(&s, &mut ws).unwrap(), 20.0);
        assert!(
            obs.likelihood(&Mask::new(10, 10), &mut ws)
                .unwrap()
                .is_finite()
        );
    }

    #[test]
    fn bad_sizes_and_eps_are_errors() {
        let obs = Observation::new(&Mask::new(10, 10), Metric::CityBlock).unwrap();
        let mut ws = Workspace::new();
        assert!(obs.chamfer_cost(&Mask::new(10, 9), &mut ws).is_err());
        assert!(obs.xor_count(&Mask::new(9, 10)).is_err());
        assert!(obs.clone().with_eps(0.0).is_err());
        assert!(obs.with_eps(f64::NAN).is_err());
    }
}
