//! A fast approximation of the chamfer likelihood for the tracker's inner
//! loop: render and score one hypothesis in a few microseconds.
//!
//! The exact cost ([`super::exact`]) is dot(I, DT(S)) + dot(DT(I), S), which
//! needs a distance transform of every rendered mask S. Here:
//!
//! - **dot(DT(I), S)** is exact up to rasterization: DT(I) is computed once
//!   per frame (Euclidean, [`crate::imgproc::distance`]) and stored as
//!   per-row prefix sums, so the sum over S is one subtraction per span of
//!   the renderer's row spans ([`Renderer::row_spans`]).
//! - A tall figure is scanned every k-th row only, for the largest k that
//!   leaves [`FastConfig::min_rows`] of its rows: the renderer draws only
//!   those rows, each counting for k, and the samples below lie on them.
//!   Rendering costs by the row, and ranking hypotheses of a figure filling
//!   a 240-row image needs only half of its rows (the ranks against the
//!   exact likelihood do not fall, see the tests).
//! - **dot(I, DT(S))** is estimated from a fixed, evenly spread sample of at
//!   most [`FastConfig::max_samples`] observed foreground pixels, each paying
//!   its analytic image-space distance to the nearest projected capsule
//!   ([`Renderer::projected`]) instead of a DT of S, scaled by
//!   `|I| / samples`. Samples inside S (found from the spans) cost nothing.
//!
//! The test module checks that it ranks perturbed poses like the exact
//! likelihood (Spearman correlation over 1000 perturbations).

use super::exact::DEFAULT_EPS;
use crate::body::BodyModel;
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::imgproc::Mask;
use crate::imgproc::distance::{Metric, distance_transform, empty_distance};
use crate::kinematics::Pose;
use crate::render::{Capsule2, Renderer, Span, first_row, is_drawn_row};

/// Settings of the fast likelihood.
#[derive(Debug, Clone, PartialEq)]
pub struct FastConfig {
    /// Most observed foreground pixels sampled for dot(I, DT(S)). Default 64.
    pub max_samples: usize,
    /// Added to the cost (pixels), as in the exact likelihood. Default [`DEFAULT_EPS`].
    pub eps: f64,
    /// Fewest rows of the observed figure that are scanned: every k-th row
    /// for the largest k that leaves at least this many (every row for a
    /// figure under twice as tall). Default 80, so a figure filling a
    /// 240-row image is scanned every other row; `usize::MAX` scans every
    /// row.
    pub min_rows: usize,
}

impl Default for FastConfig {
    fn default() -> Self {
        FastConfig {
            max_samples: 64,
            eps: DEFAULT_EPS,
            min_rows: DEFAULT_MIN_ROWS,
        }
    }
}

/// Default [`FastConfig::min_rows`].
pub const DEFAULT_MIN_ROWS: usize = 80;

/// Pixel centres lie half a pixel inside; the nearest rendered pixel centre of an
/// outside point is on average about this much farther than the outline.
const OUTSIDE_OFFSET: f32 = 0.5;

/// The observed silhouette of one frame, prepared for fast scoring. Build it
/// once per frame and share it (it is `Sync`) between the threads' scorers.
#[derive(Debug, Clone)]
pub struct FastObservation {
    width: usize,
    height: usize,
    /// Per row, `width + 1` running sums of DT(I) (pixels).
    prefix: Vec<f64>,
    /// Sampled observed foreground pixels (column, row).
    samples: Vec<(u32, u32)>,
    /// Foreground pixels represented by each sample.
    weight: f64,
    /// Rows scanned: every `row_step`-th.
    row_step: usize,
    foreground: usize,
    eps: f64,
}

impl FastObservation {
    /// Prepares `observed` with the default [`FastConfig`].
    pub fn new(observed: &Mask) -> Result<Self> {
        Self::with_config(observed, &FastConfig::default())
    }

    /// Prepares `observed` with `config`.
    pub fn with_config(observed: &Mask, config: &FastConfig) -> Result<Self> {
        if !(config.eps.is_finite() && config.eps > 0.0) {
            return Err(Error::invalid(format!(
                "likelihood eps must be finite and > 0, got {}",
                config.eps
            )));
        }
        if config.max_samples == 0 {
            return Err(Error::invalid("fast likelihood needs max_samples >= 1"));
        }
        if config.min_rows == 0 {
            return Err(Error::invalid("fast likelihood needs min_rows >= 1"));
        }
        let (w, h) = (observed.width, observed.height);
        let dt = distance_transform(observed, Metric::Euclidean)?;
        let mut prefix = vec![0.0; (w + 1) * h];
        for (sums, row) in prefix.chunks_exact_mut(w + 1).zip(dt.chunks(w.max(1))) {
            let mut acc = 0.0f64;
            for (s, &d) in sums[1..].iter_mut().zip(row) {
                acc += f64::from(d);
                *s = acc;
            }
        }
        let foreground = observed.count();
        let rows = figure_rows(observed);
        let row_step = (rows / config.min_rows).max(1);
        // Every k-th foreground pixel of the scanned rows in raster order, k
        // chosen for at most max_samples samples: an even spread over the
        // figure, no randomness.
        let scanned = observed
            .data
            .chunks(w.max(1))
            .step_by(row_step)
            .map(|r| r.iter().filter(|&&v| v != 0).count())
            .sum::<usize>();
        let step = scanned.div_ceil(config.max_samples).max(1);
        let mut samples = Vec::new();
        // Pixels step / 2, step / 2 + step, ... of the scanned foreground.
        let (mut seen, mut next) = (0usize, step / 2);
        for (y, row) in observed.data.chunks(w.max(1)).enumerate().step_by(row_step) {
            for (x, _) in row.iter().enumerate().filter(|&(_, &v)| v != 0) {
                if seen == next {
                    samples.push((x as u32, y as u32));
                    next += step;
                }
                seen += 1;
            }
        }
        let weight = if samples.is_empty() {
            0.0
        } else {
            foreground as f64 / samples.len() as f64
        };
        Ok(FastObservation {
            width: w,
            height: h,
            prefix,
            samples,
            weight,
            row_step,
            foreground,
            eps: config.eps,
        })
    }

    /// Image width (pixels).
    pub fn width(&self) -> usize {
        self.width
    }

    /// Image height (pixels).
    pub fn height(&self) -> usize {
        self.height
    }

    /// Rows scanned: every `row_step()`-th (1: all).
    pub fn row_step(&self) -> usize {
        self.row_step
    }

    /// Number of sampled observed pixels.
    pub fn num_samples(&self) -> usize {
        self.samples.len()
    }

    /// Sum of DT(I) over pixels `[x0, x1)` of row `y`.
    #[inline]
    fn row_sum(&self, y: usize, s: Span) -> f64 {
        let base = y * (self.width + 1);
        self.prefix[base + s.x1 as usize] - self.prefix[base + s.x0 as usize]
    }

    /// The approximate chamfer cost (pixels) of the silhouette last rasterized
    /// by `renderer`, using `scratch` for the capsule table.
    #[inline(always)]
    fn cost<const L: usize>(
        &self,
        renderer: &Renderer,
        step: usize,
        scratch: &mut CapsuleTable<L>,
    ) -> f64 {
        let (lo, hi) = renderer.row_range();
        let mut dt_i_on_s = 0.0;
        let mut area = 0usize;
        for y in (first_row(lo, step)..hi).step_by(step) {
            for &s in renderer.row_spans(y) {
                dt_i_on_s += self.row_sum(y, s);
                area += (s.x1 - s.x0) as usize;
            }
        }
        dt_i_on_s *= step as f64;
        if renderer.is_full() || self.foreground == 0 {
            return dt_i_on_s;
        }
        if area == 0 {
            // The exact transform of an empty mask is this constant everywhere.
            return self.foreground as f64 * f64::from(empty_distance(self.width, self.height));
        }
        scratch.load(renderer.projected());
        let mut sum = 0.0f32;
        for &(col, row) in &self.samples {
            // The pixel's centre.
            let (x, y) = (col as f32 + 0.5, row as f32 + 0.5);
            let row = row as usize;
            if !is_drawn_row(row, step) {
                // A row the renderer skipped has no spans to be inside of:
                // the outline's own distance tells.
                let d = scratch.distance(x, y);
                if d > 0.0 {
                    sum += d + OUTSIDE_OFFSET;
                }
                continue;
            }
            if renderer
                .row_spans(row)
                .iter()
                .any(|s| s.x0 <= col && col < s.x1)
            {
                continue;
            }
            sum += scratch.distance(x, y).max(0.0) + OUTSIDE_OFFSET;
        }
        dt_i_on_s + self.weight * f64::from(sum)
    }
}

/// Rows from the observed figure's top to its bottom (0 when empty).
fn figure_rows(mask: &Mask) -> usize {
    let filled = |r: &[u8]| r.iter().any(|&v| v != 0);
    let rows = || mask.data.chunks(mask.width.max(1));
    match (rows().position(filled), rows().rposition(filled)) {
        (Some(top), Some(bottom)) => bottom - top + 1,
        _ => 0,
    }
}

/// Position of the padding capsules (pixels): farther than any real distance.
const FAR: f32 = 1e9;

/// Projected capsules as groups of `L` in f32, each field of a group one
/// vector, so that [`CapsuleTable::distance`] loads whole vectors: 4 lanes
/// fill the baseline's 128-bit registers, 8 lanes AVX2's 256-bit ones
/// (with 8 on the baseline, the seven fields need more registers than it
/// has).
#[derive(Debug, Clone, Default)]
struct CapsuleTable<const L: usize> {
    groups: Vec<CapsuleLanes<L>>,
}

/// `L` projected capsules, field by field.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(32))]
struct CapsuleLanes<const L: usize> {
    x0: [f32; L],
    y0: [f32; L],
    dx: [f32; L],
    dy: [f32; L],
    inv_len2: [f32; L],
    r0: [f32; L],
    dr: [f32; L],
}

impl<const L: usize> CapsuleLanes<L> {
    /// Lanes of capsules farther than any real distance, for padding.
    const FAR: CapsuleLanes<L> = CapsuleLanes {
        x0: [FAR; L],
        y0: [FAR; L],
        dx: [0.0; L],
        dy: [0.0; L],
        inv_len2: [0.0; L],
        r0: [0.0; L],
        dr: [0.0; L],
    };
}

impl<const L: usize> CapsuleTable<L> {
    #[inline(always)]
    fn load(&mut self, capsules: &[Capsule2]) {
        self.groups.clear();
        for chunk in capsules.chunks(L) {
            let mut g = CapsuleLanes::FAR;
            for (l, c) in chunk.iter().enumerate() {
                let d = c.c1 - c.c0;
                let l2 = d.length_squared();
                g.x0[l] = c.c0.x as f32;
                g.y0[l] = c.c0.y as f32;
                g.dx[l] = d.x as f32;
                g.dy[l] = d.y as f32;
                g.inv_len2[l] = if l2 > 1e-12 { (1.0 / l2) as f32 } else { 0.0 };
                g.r0[l] = c.r0 as f32;
                g.dr[l] = (c.r1 - c.r0) as f32;
            }
            self.groups.push(g);
        }
    }

    /// Approximate signed distance from (x, y) to the union of the capsules:
    /// distance to the axis minus the radius interpolated at the nearest
    /// axis point (exact for equal end radii; the perspective taper is small).
    #[inline(always)]
    fn distance(&self, x: f32, y: f32) -> f32 {
        // L minima in one vector register; the last group is padded
        // with far-away capsules.
        let mut best = [f32::INFINITY; L];
        for g in &self.groups {
            for (l, b) in best.iter_mut().enumerate() {
                let qx = x - g.x0[l];
                let qy = y - g.y0[l];
                let t = ((qx * g.dx[l] + qy * g.dy[l]) * g.inv_len2[l]).clamp(0.0, 1.0);
                let ex = qx - t * g.dx[l];
                let ey = qy - t * g.dy[l];
                let d = (ex * ex + ey * ey).sqrt() - (g.r0[l] + t * g.dr[l]);
                *b = if d < *b { d } else { *b };
            }
        }
        best.iter().fold(f32::INFINITY, |a, &b| a.min(b))
    }
}

/// One hypothesis' score.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    /// The approximate chamfer cost dot(I, DT(S)) + dot(DT(I), S) (pixels).
    pub cost: f64,
    /// L = 1 / (cost + eps).
    pub likelihood: f64,
    /// ln L = -ln(cost + eps).
    pub log_likelihood: f64,
}

impl Score {
    /// The score of `cost` with `eps` added.
    fn of(cost: f64, eps: f64) -> Score {
        let total = cost + eps;
        Score {
            cost,
            likelihood: 1.0 / total,
            log_likelihood: -total.ln(),
        }
    }
}

/// Per-thread worker that renders and scores hypotheses against a
/// [`FastObservation`]; it keeps its scratch, so scoring allocates nothing
/// after the first call.
///
/// ```
/// use primtrack::{body, camera, kinematics, render::Renderer};
/// use primtrack::likelihood::fast::{FastObservation, FastScorer};
/// let fig = body::standard_figure()?;
/// let model = body::BodyModel::new(&fig.skeleton);
/// let pose = kinematics::forward_kinematics(&fig.skeleton, fig.motion.frame(0));
/// let subject = camera::Subject {
///     centre: glam::DVec3::new(0.0, 88.0, 0.0),
///     height: 175.0,
///     forward: glam::DVec3::Z,
///     up: glam::DVec3::Y,
/// };
/// let cam = camera::Camera::preset(camera::Preset::Front, &subject, 160, 120)?;
/// let observed = Renderer::new().render(&model, &pose, &cam)?;
/// let obs = FastObservation::new(&observed)?;
/// let mut scorer = FastScorer::new();
/// let s = scorer.score(&obs, &model, &pose, &cam)?;
/// assert!(s.cost < 1.0 && s.log_likelihood == s.likelihood.ln());
/// # Ok::<(), primtrack::Error>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct FastScorer {
    renderer: Renderer,
    /// The capsule table of the baseline copy and of the AVX2 copy.
    narrow: CapsuleTable<4>,
    wide: CapsuleTable<8>,
}

impl FastScorer {
    /// A scorer with empty scratch.
    pub fn new() -> FastScorer {
        FastScorer::default()
    }

    /// Renders `pose` of `body` through `camera` and scores it against `obs`.
    ///
    /// Fails when the camera's image size differs from the observation's or
    /// the pose has non-finite positions.
    pub fn score(
        &mut self,
        obs: &FastObservation,
        body: &BodyModel,
        pose: &Pose,
        camera: &Camera,
    ) -> Result<Score> {
        self.score_rows(obs, body, pose, camera, obs.row_step)
    }

    /// [`FastScorer::score`] scanning every `step`-th row instead of the
    /// observation's own step (1: every row, for comparing hypotheses
    /// that differ by a pixel or less).
    pub fn score_rows(
        &mut self,
        obs: &FastObservation,
        body: &BodyModel,
        pose: &Pose,
        camera: &Camera,
        step: usize,
    ) -> Result<Score> {
        if camera.width() != obs.width || camera.height() != obs.height {
            return Err(Error::invalid(format!(
                "camera image is {}x{} but the observation is {}x{}",
                camera.width(),
                camera.height(),
                obs.width,
                obs.height
            )));
        }
        #[cfg(target_arch = "x86_64")]
        if crate::isa::avx2() {
            // SAFETY: this CPU runs AVX2, as just checked.
            return unsafe { self.score_avx2(obs, body, pose, camera, step) };
        }
        self.score_baseline(obs, body, pose, camera, step)
    }

    /// [`FastScorer::score_rows`] after its checks, compiled for AVX2
    /// ([`crate::isa`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn score_avx2(
        &mut self,
        obs: &FastObservation,
        body: &BodyModel,
        pose: &Pose,
        camera: &Camera,
        step: usize,
    ) -> Result<Score> {
        let r = &mut self.renderer;
        r.rasterize_rows_portable(body, pose, camera, step)?;
        Ok(Score::of(obs.cost(r, step, &mut self.wide), obs.eps))
    }

    /// [`FastScorer::score_rows`] after its checks, for the baseline and
    /// for other targets.
    fn score_baseline(
        &mut self,
        obs: &FastObservation,
        body: &BodyModel,
        pose: &Pose,
        camera: &Camera,
        step: usize,
    ) -> Result<Score> {
        let r = &mut self.renderer;
        r.rasterize_rows_portable(body, pose, camera, step)?;
        Ok(Score::of(obs.cost(r, step, &mut self.narrow), obs.eps))
    }

    /// The renderer, holding the last hypothesis' projected capsules and spans.
    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::standard_figure;
    use crate::likelihood::exact::{Observation, Workspace};
    use crate::render::tests::{random_camera, random_pose};

    /// Ranks with ties averaged (1-based).
    fn ranks(v: &[f64]) -> Vec<f64> {
        let mut idx: Vec<usize> = (0..v.len()).collect();
        idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
        let mut r = vec![0.0; v.len()];
        let mut i = 0;
        while i < idx.len() {
            let mut j = i;
            while j + 1 < idx.len() && v[idx[j + 1]] == v[idx[i]] {
                j += 1;
            }
            let avg = (i + j) as f64 / 2.0 + 1.0;
            for &k in &idx[i..=j] {
                r[k] = avg;
            }
            i = j + 1;
        }
        r
    }

    pub(crate) fn spearman(a: &[f64], b: &[f64]) -> f64 {
        let (ra, rb) = (ranks(a), ranks(b));
        let n = a.len() as f64;
        let (ma, mb) = (ra.iter().sum::<f64>() / n, rb.iter().sum::<f64>() / n);
        let cov: f64 = ra.iter().zip(&rb).map(|(x, y)| (x - ma) * (y - mb)).sum();
        let va: f64 = ra.iter().map(|x| (x - ma).powi(2)).sum();
        let vb: f64 = rb.iter().map(|y| (y - mb).powi(2)).sum();
        cov / (va * vb).sqrt()
    }

    #[test]
    fn spearman_of_known_orders() {
        assert!((spearman(&[1.0, 2.0, 3.0], &[10.0, 20.0, 30.0]) - 1.0).abs() < 1e-12);
        assert!((spearman(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]) + 1.0).abs() < 1e-12);
    }

    /// Scores `n` perturbations of a true pose with both likelihoods, the
    /// fast one at the default settings.
    pub(crate) fn fast_and_exact(
        n: usize,
        seed: u64,
        w: usize,
        h: usize,
        max_angle: f64,
    ) -> (Vec<f64>, Vec<f64>) {
        let (fast, exact, _) =
            fast_and_exact_with(n, seed, w, h, max_angle, &FastConfig::default());
        (fast, exact)
    }

    /// [`fast_and_exact`] with the fast likelihood's `config`; also
    /// returns the row step it scanned at.
    fn fast_and_exact_with(
        n: usize,
        seed: u64,
        w: usize,
        h: usize,
        max_angle: f64,
        config: &FastConfig,
    ) -> (Vec<f64>, Vec<f64>, usize) {
        let fig = standard_figure().unwrap();
        let body = BodyModel::new(&fig.skeleton);
        let truth = random_pose(&fig, seed, 0.6);
        let cam = random_camera(seed, w, h);
        let mut renderer = Renderer::new();
        let observed = renderer.render(&body, &truth, &cam).unwrap();
        let fast_obs = FastObservation::with_config(&observed, config).unwrap();
        let exact_obs = Observation::new(&observed, Metric::Euclidean).unwrap();
        let mut ws = Workspace::new();
        let mut scorer = FastScorer::new();
        let (mut fast, mut exact) = (Vec::new(), Vec::new());
        for k in 0..n {
            let hyp = perturb(&fig, &truth, seed.wrapping_mul(7919) + k as u64, max_angle);
            let s = scorer.score(&fast_obs, &body, &hyp, &cam).unwrap();
            let m = renderer.render(&body, &hyp, &cam).unwrap();
            fast.push(s.likelihood);
            exact.push(exact_obs.likelihood(&m, &mut ws).unwrap());
        }
        (fast, exact, fast_obs.row_step())
    }

    /// A hypothesis near `truth`: each joint's world position moved with its
    /// subtree by a rotation about its parent, of random size.
    fn perturb(fig: &crate::bvh::Bvh, truth: &Pose, seed: u64, max_angle: f64) -> Pose {
        use rand::{RngExt, SeedableRng};
        let mut rng = crate::rng::Rng::seed_from_u64(seed);
        let scale = rng.random_range(0.0..max_angle);
        let mut pose = truth.clone();
        // FK again from perturbed local rotations recovered from the world ones.
        let sk = &fig.skeleton;
        let mut local: Vec<glam::DMat3> = (0..sk.joints.len())
            .map(|i| match sk.joints[i].parent {
                Some(p) => truth.rotations[p].transpose() * truth.rotations[i],
                None => truth.rotations[i],
            })
            .collect();
        for l in local.iter_mut().skip(1) {
            let axis = glam::DVec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
            .normalize_or(glam::DVec3::X);
            let angle = rng.random_range(-1.0..1.0) * scale;
            *l *= glam::DMat3::from_axis_angle(axis, angle);
        }
        let shift = glam::DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ) * (scale * 30.0);
        for (i, j) in sk.joints.iter().enumerate() {
            let (pr, pp) = match j.parent {
                Some(p) => (pose.rotations[p], pose.positions[p]),
                None => (glam::DMat3::IDENTITY, shift),
            };
            let t = match j.parent {
                Some(p) => {
                    truth.rotations[p].transpose() * (truth.positions[i] - truth.positions[p])
                }
                None => truth.positions[i],
            };
            pose.rotations[i] = pr * local[i];
            pose.positions[i] = pp + pr * t;
            pose.end_sites[i] = j
                .end_site
                .map(|e| pose.positions[i] + pose.rotations[i] * e);
        }
        pose
    }

    #[test]
    fn fast_likelihood_ranks_perturbed_poses_like_the_exact_one() {
        // The README's figure, rho >= 0.98 (measured 0.998 here; 0.995 to
        // 0.999 over the truths of `print_spearman`).
        let (fast, exact) = fast_and_exact(1000, 11, 320, 240, 0.5);
        let rho = spearman(&fast, &exact);
        assert!(rho >= 0.98, "Spearman rho {rho}");
        // Near the truth, where the tracker's particles spend their time,
        // ranks are closer calls: measured 0.980 here (0.977 to 0.993).
        let (fast, exact) = fast_and_exact(1000, 12, 320, 240, 0.1);
        let rho = spearman(&fast, &exact);
        assert!(rho >= 0.97, "Spearman rho {rho} for small perturbations");
    }

    /// Signed distance from `p` to the union of `capsules`, capsule by
    /// capsule in f64: the axis distance less the radius at the nearest
    /// axis point, as [`CapsuleTable::distance`] defines it.
    fn capsule_distance_reference(capsules: &[Capsule2], p: glam::DVec2) -> f64 {
        capsules
            .iter()
            .map(|c| {
                let d = c.c1 - c.c0;
                let l2 = d.length_squared();
                let t = if l2 > 1e-12 {
                    ((p - c.c0).dot(d) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (p - (c.c0 + d * t)).length() - (c.r0 + t * (c.r1 - c.r0))
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn capsule_table_distance_is_the_nearest_capsule_in_every_group() {
        capsule_table_distance_is_the_nearest::<4>();
        capsule_table_distance_is_the_nearest::<8>();
    }

    fn capsule_table_distance_is_the_nearest<const L: usize>() {
        let fig = standard_figure().unwrap();
        let body = BodyModel::new(&fig.skeleton);
        let mut renderer = Renderer::new();
        let mut table = CapsuleTable::<L>::default();
        for seed in 0..6 {
            let camera = random_camera(seed, 160, 120);
            renderer
                .rasterize(&body, &random_pose(&fig, seed, 0.6), &camera)
                .unwrap();
            // Keep 1 to all capsules so that the last group is padded in
            // every way.
            let all = renderer.projected().to_vec();
            assert!(all.len() > L, "{} capsules", all.len());
            for n in [1, 2, 3, L - 1, L + 1, all.len() - 1, all.len()] {
                let some = &all[..n];
                table.load(some);
                assert_eq!(table.groups.len(), n.div_ceil(L));
                for y in (0..120).step_by(7) {
                    for x in (0..160).step_by(9) {
                        let p = glam::DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                        let want = capsule_distance_reference(some, p);
                        let got = f64::from(table.distance(p.x as f32, p.y as f32));
                        assert!(
                            (got - want).abs() <= 1e-3 * want.abs().max(1.0),
                            "{L} lanes, seed {seed}, {n} capsules, ({x}, {y}): {got} against {want}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn a_figure_spans_its_top_row_to_its_bottom_row() {
        let mut m = Mask::new(5, 9);
        assert_eq!(figure_rows(&m), 0);
        m.set(2, 4, 1);
        assert_eq!(figure_rows(&m), 1);
        m.set(0, 1, 255);
        m.set(4, 7, 1);
        assert_eq!(figure_rows(&m), 7);
    }

    #[test]
    fn a_tall_figure_scanned_every_few_rows_ranks_and_costs_as_every_row() {
        let every_row = FastConfig {
            min_rows: usize::MAX,
            ..FastConfig::default()
        };
        let default = FastConfig::default();
        // Measured: rho 0.999 and 0.982 (every row: 0.998 and 0.984); costs
        // 2.1% and 1.4% high on average, half of them within 6.5% and 18%.
        for (seed, max_angle, bound, spread) in [(11, 0.5, 0.98, 0.1), (12, 0.1, 0.97, 0.25)] {
            let (fast, exact, step) =
                fast_and_exact_with(1000, seed, 640, 480, max_angle, &default);
            assert!(step >= 2, "truth {seed}: scanned every {step} rows");
            let rho = spearman(&fast, &exact);
            assert!(
                rho >= bound,
                "truth {seed}: Spearman rho {rho} every {step} rows"
            );
            let (all, _, one) = fast_and_exact_with(1000, seed, 640, 480, max_angle, &every_row);
            assert_eq!(one, 1);
            // The cost of one row in k, each counted k times, against every
            // row's: an estimate, unbiased within a few percent, farther off
            // near the truth, where the cost is a few pixels' worth.
            let eps = default.eps;
            let mut off: Vec<f64> = fast
                .iter()
                .zip(&all)
                .map(|(a, b)| {
                    let (ca, cb) = (1.0 / a - eps, 1.0 / b - eps);
                    (ca - cb) / cb.max(1.0)
                })
                .collect();
            let bias = off.iter().sum::<f64>() / off.len() as f64;
            off.iter_mut().for_each(|x| *x = x.abs());
            off.sort_by(f64::total_cmp);
            let median = off[off.len() / 2];
            assert!(
                bias.abs() < 0.05,
                "truth {seed}: costs {bias:.4} off on average"
            );
            assert!(
                median < spread,
                "truth {seed}: costs {median:.4} apart (median)"
            );
        }
        let bad = FastConfig {
            min_rows: 0,
            ..FastConfig::default()
        };
        assert!(FastObservation::with_config(&Mask::new(4, 4), &bad).is_err());
    }

    /// Prints rho per truth pose and image size:
    /// `cargo test --release --lib print_spearman -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn print_spearman() {
        let every_row = FastConfig {
            min_rows: usize::MAX,
            ..FastConfig::default()
        };
        for max_angle in [0.5, 0.1] {
            for (w, h) in [(160, 120), (320, 240), (640, 480)] {
                for seed in 11..16 {
                    let (fast, exact, step) =
                        fast_and_exact_with(1000, seed, w, h, max_angle, &FastConfig::default());
                    let (all, _, _) = fast_and_exact_with(1000, seed, w, h, max_angle, &every_row);
                    eprintln!(
                        "{w}x{h} truth {seed}, joint rotations up to {max_angle} rad: rho = {:.4} every {step} rows, {:.4} every row, {:.4} between them",
                        spearman(&fast, &exact),
                        spearman(&all, &exact),
                        spearman(&fast, &all),
                    );
                }
            }
        }
    }

    /// A random pose of the standard figure at 160x120, its silhouette
    /// observed.
    fn observed_truth() -> (crate::bvh::Bvh, BodyModel, Pose, Camera, FastObservation) {
        let fig = standard_figure().unwrap();
        let body = BodyModel::new(&fig.skeleton);
        let pose = random_pose(&fig, 5, 0.5);
        let cam = random_camera(5, 160, 120);
        let observed = Renderer::new().render(&body, &pose, &cam).unwrap();
        let obs = FastObservation::new(&observed).unwrap();
        (fig, body, pose, cam, obs)
    }

    #[test]
    fn samples_on_rows_left_out_are_inside_by_the_outline() {
        // The true pose scanned every other row of a figure the observation
        // scans in full: the samples on the rows left out lie inside the
        // outline and cost nothing, as the others do.
        let (fig, body, pose, cam, obs) = observed_truth();
        assert_eq!(obs.row_step(), 1);
        let mut sc = FastScorer::new();
        let half = sc.score_rows(&obs, &body, &pose, &cam, 2).unwrap();
        // Half the samples at OUTSIDE_OFFSET each would cost this much.
        let skipped = obs.weight * obs.num_samples() as f64 / 2.0 * f64::from(OUTSIDE_OFFSET);
        assert!(
            half.cost < 0.05 * skipped,
            "{} against {skipped}",
            half.cost
        );
        let other = random_pose(&fig, 6, 0.5);
        let off = sc.score_rows(&obs, &body, &other, &cam, 2).unwrap();
        assert!(off.cost > 10.0 * skipped.max(half.cost), "{}", off.cost);
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx2_copy_scores_as_the_baseline_copy_bit_for_bit() {
        if !crate::isa::avx2() {
            eprintln!("skipped: this CPU runs the baseline copy only");
            return;
        }
        let fig = standard_figure().unwrap();
        let body = BodyModel::new(&fig.skeleton);
        let mut sc = FastScorer::new();
        // 640x480 scans a tall figure every few rows.
        for (truth, (w, h)) in (0..8).zip([(160, 120), (320, 240), (640, 480)].into_iter().cycle())
        {
            let cam = random_camera(truth, w, h);
            let observed = Renderer::new()
                .render(&body, &random_pose(&fig, truth, 0.5), &cam)
                .unwrap();
            let obs = FastObservation::new(&observed).unwrap();
            for k in 0..40 {
                let pose = random_pose(&fig, 1000 * truth + k, 0.5);
                let step = obs.row_step();
                let a = sc.score_baseline(&obs, &body, &pose, &cam, step).unwrap();
                // SAFETY: this CPU runs AVX2, as checked above.
                let b = unsafe { sc.score_avx2(&obs, &body, &pose, &cam, step) }.unwrap();
                assert_eq!(a, b, "truth {truth}, {w}x{h}, hypothesis {k}");
            }
        }
    }

    #[test]
    fn exact_match_scores_best_and_sizes_are_checked() {
        let (fig, body, pose, cam, obs) = observed_truth();
        let mut sc = FastScorer::new();
        let s = sc.score(&obs, &body, &pose, &cam).unwrap();
        assert_eq!(s.cost, 0.0);
        let other = random_pose(&fig, 6, 0.5);
        assert!(sc.score(&obs, &body, &other, &cam).unwrap().cost > 10.0);
        let small = random_camera(5, 80, 60);
        assert!(sc.score(&obs, &body, &pose, &small).is_err());
        // Empty observation: every rendered pixel pays DT of an empty mask.
        let empty = FastObservation::new(&Mask::new(160, 120)).unwrap();
        let s = sc.score(&empty, &body, &pose, &cam).unwrap();
        assert!(s.cost.is_finite() && s.cost > 0.0);
    }
}
