//! Particle motion in a primitive's latent space.
//!
//! A motion primitive is a set of example trajectories in a low-dimensional
//! latent space; the [`Manifold`] trait is the view the particle filter needs
//! of it. [`BendingCone`] is the motion model of González (2006): a particle
//! snaps to its nearest manifold point, moves a random number of points along
//! that point's trajectory, and spreads around the segment it lands on, more
//! widely the further it moved.

use rand::{Rng, RngExt};
use rand_distr::{Distribution, StandardNormal};

use crate::{Error, Result};

/// A set of trajectories of points in a latent space, as the particle filter
/// sees a motion primitive.
///
/// Points are numbered `0..num_points()`; each belongs to one trajectory,
/// whose points are ordered in time.
pub trait Manifold {
    /// Dimension of the latent space.
    fn dims(&self) -> usize;
    /// Number of points over all trajectories.
    fn num_points(&self) -> usize;
    /// Coordinates of point `i` (`dims()` values).
    fn point(&self, i: usize) -> &[f64];
    /// Unit vector from point `i` to the next point on its trajectory. For the
    /// last point of a trajectory, or a repeated point, any unit vector or the
    /// zero vector (the motion model then spreads in every direction).
    fn direction(&self, i: usize) -> &[f64];
    /// The point nearest to `z` (Euclidean), `z` having `dims()` values.
    fn nearest(&self, z: &[f64]) -> usize;
    /// The point `steps` points after `i` on its trajectory (before it when
    /// negative), clamped to the trajectory's first and last points.
    fn step_along(&self, i: usize, steps: i64) -> usize;
    /// Relative position of point `i` along its trajectory: 0 at its first
    /// point, 1 at its last.
    fn progress(&self, i: usize) -> f64;
}

/// Forwards every [`Manifold`] method through a pointer type.
macro_rules! forward_manifold {
    ($($ptr:ty),*) => {$(
        impl<T: Manifold + ?Sized> Manifold for $ptr {
            fn dims(&self) -> usize {
                (**self).dims()
            }
            fn num_points(&self) -> usize {
                (**self).num_points()
            }
            fn point(&self, i: usize) -> &[f64] {
                (**self).point(i)
            }
            fn direction(&self, i: usize) -> &[f64] {
                (**self).direction(i)
            }
            fn nearest(&self, z: &[f64]) -> usize {
                (**self).nearest(z)
            }
            fn step_along(&self, i: usize, steps: i64) -> usize {
                (**self).step_along(i, steps)
            }
            fn progress(&self, i: usize) -> f64 {
                (**self).progress(i)
            }
        }
    )*};
}

forward_manifold!(&T, std::sync::Arc<T>, Box<T>);

/// Moves one particle from one frame to the next.
pub trait MotionModel<M: Manifold + ?Sized> {
    /// Length of the `f64` scratch buffer [`MotionModel::propagate`] needs for
    /// a `dims`-dimensional manifold.
    fn scratch_len(&self, dims: usize) -> usize;
    /// Moves the particle `z` (`manifold.dims()` values) in place, drawing from
    /// `rng`; `scratch` has at least `scratch_len(dims)` values.
    fn propagate<R: Rng + ?Sized>(
        &self,
        manifold: &M,
        z: &mut [f64],
        rng: &mut R,
        scratch: &mut [f64],
    );
}

/// Parameters of the [`BendingCone`] motion model. Defaults follow the
/// original (González 2006).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BendingConeConfig {
    /// Variance of the Gaussian whose rounded draw gives the step, in points
    /// squared. Default 20 (standard deviation about 4.5 points).
    pub step_variance: f64,
    /// Mean forward step, in points along the trajectory. Default 3.
    ///
    /// The step taken is `s = offset - round(N(0, step_variance))` points
    /// forward, which is `-r` for the original's
    /// `r = round(N(0, sigma)) - offset`: a positive offset moves particles
    /// forward in time on average, as people move forward through an
    /// activity. A negative offset would drift particles backwards.
    pub offset: f64,
    /// Across-trajectory spread, as a standard deviation for a one-point step
    /// in units of the manifold's mean segment length (dimensionless).
    /// The variance across the segment is
    /// `(cross_scale * mean_segment)^2 * |s|`, proportional to the step as in
    /// the original. Default 2.0, four times the original's 0.5: a wider
    /// spread reaches the poses of performers the primitive never saw (a
    /// lower, smaller wave), which lifts recognition and pose on every
    /// style left out of the learning; see the README's Results.
    pub cross_scale: f64,
}

impl Default for BendingConeConfig {
    fn default() -> Self {
        BendingConeConfig {
            step_variance: 20.0,
            offset: 3.0,
            cross_scale: 2.0,
        }
    }
}

impl BendingConeConfig {
    /// Checks that every parameter is finite and non-negative where it must be.
    pub fn validate(&self) -> Result<()> {
        if !(self.step_variance >= 0.0 && self.step_variance.is_finite()) {
            return Err(Error::invalid(format!(
                "bending cone: step variance must be finite and >= 0, got {}",
                self.step_variance
            )));
        }
        if !self.offset.is_finite() {
            return Err(Error::invalid(format!(
                "bending cone: offset must be finite, got {}",
                self.offset
            )));
        }
        if !(self.cross_scale >= 0.0 && self.cross_scale.is_finite()) {
            return Err(Error::invalid(format!(
                "bending cone: cross scale must be finite and >= 0, got {}",
                self.cross_scale
            )));
        }
        Ok(())
    }
}

/// What one [`BendingCone`] move did, for tests and diagnostics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Move {
    /// The manifold point nearest to the particle before the move.
    pub from: usize,
    /// Forward step `s` drawn, in points (negative: backwards).
    pub steps: i64,
    /// The point the particle landed near (`from` moved by `steps`, clamped).
    pub to: usize,
}

/// The bending-cone motion model: nearest point, step along its trajectory,
/// uniform spread along the next segment, Gaussian spread across it.
///
/// At a trajectory's last point, which has no next segment, the uniform
/// spread covers the last segment continued past the end, so that particles
/// can leave the end (to the start of a cyclic activity, or to another
/// trajectory) instead of piling up there.
///
/// The spread across the segment is isotropic in the `D - 1` directions of
/// the orthonormal basis that Gram-Schmidt builds from the segment direction
/// ([`orthonormal_basis`]); it is drawn by projecting a `D`-dimensional
/// Gaussian onto those directions, which gives the same distribution at
/// `O(D)` cost instead of `O(D^3)` per particle.
#[derive(Debug, Clone, PartialEq)]
pub struct BendingCone {
    config: BendingConeConfig,
    step_sd: f64,
    cross_sd_per_step: f64,
}

impl BendingCone {
    /// The model for `manifold`; measures its mean segment length to scale
    /// the across-trajectory noise.
    pub fn new<M: Manifold + ?Sized>(config: BendingConeConfig, manifold: &M) -> Result<Self> {
        config.validate()?;
        if manifold.num_points() == 0 || manifold.dims() == 0 {
            return Err(Error::invalid(
                "bending cone: the manifold has no points or no dimensions",
            ));
        }
        let seg = mean_segment_length(manifold);
        Ok(BendingCone {
            config,
            step_sd: config.step_variance.sqrt(),
            cross_sd_per_step: config.cross_scale * seg,
        })
    }

    /// The parameters this model was built with.
    pub fn config(&self) -> &BendingConeConfig {
        &self.config
    }

    /// Moves `z` and reports the move; see [`MotionModel::propagate`].
    pub fn propagate_traced<M: Manifold + ?Sized, R: Rng + ?Sized>(
        &self,
        manifold: &M,
        z: &mut [f64],
        rng: &mut R,
        scratch: &mut [f64],
    ) -> Move {
        let d = manifold.dims();
        debug_assert_eq!(z.len(), d);
        let from = manifold.nearest(z);
        let g: f64 = StandardNormal.sample(rng);
        let steps = (self.config.offset - (g * self.step_sd).round()).round() as i64;
        let to = manifold.step_along(from, steps);
        let next = manifold.step_along(to, 1);
        let u: f64 = rng.random();
        let p = manifold.point(to);
        if next != to {
            let q = manifold.point(next);
            for k in 0..d {
                z[k] = p[k] + u * (q[k] - p[k]);
            }
        } else {
            // The last point has no next segment: spread over the last one
            // continued past the end. Otherwise the spread along the
            // trajectory vanishes there and particles pile up at the end,
            // unable to reach the start of a cyclic activity (whose last
            // point leads into its first) or a neighbouring trajectory.
            let o = manifold.point(manifold.step_along(to, -1));
            for k in 0..d {
                z[k] = p[k] + u * (p[k] - o[k]);
            }
        }
        let sd = self.cross_sd_per_step * (steps.unsigned_abs() as f64).sqrt();
        if sd > 0.0 {
            add_cross_noise(manifold.direction(to), sd, rng, &mut scratch[..d], z);
        }
        Move { from, steps, to }
    }
}

impl<M: Manifold + ?Sized> MotionModel<M> for BendingCone {
    fn scratch_len(&self, dims: usize) -> usize {
        dims
    }
    fn propagate<R: Rng + ?Sized>(
        &self,
        manifold: &M,
        z: &mut [f64],
        rng: &mut R,
        scratch: &mut [f64],
    ) {
        self.propagate_traced(manifold, z, rng, scratch);
    }
}

/// Adds to `z` isotropic Gaussian noise of standard deviation `sd` in the
/// `D - 1` directions orthogonal to `dir` (in all `D` when `dir` is zero).
///
/// This is the distribution of `sum_k sd n_k b_k` over the rows `b_k` after
/// the first of [`orthonormal_basis`]`(dir)`, with `n_k` standard normal,
/// drawn more cheaply: `g - (g . u) u` for `g` standard normal in `R^D` and
/// `u = dir / |dir|` (`O(D)` instead of the basis's `O(D^3)`). The test
/// `cross_noise_matches_gram_schmidt_reference` compares the two.
/// `g` is scratch of `D` values.
fn add_cross_noise<R: Rng + ?Sized>(
    dir: &[f64],
    sd: f64,
    rng: &mut R,
    g: &mut [f64],
    z: &mut [f64],
) {
    for x in g.iter_mut() {
        *x = StandardNormal.sample(rng);
    }
    let norm = dir.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm > 0.0 && norm.is_finite() {
        let dot = g.iter().zip(dir).map(|(a, b)| a * b).sum::<f64>() / (norm * norm);
        for (x, u) in g.iter_mut().zip(dir) {
            *x -= dot * u;
        }
    }
    for (x, n) in z.iter_mut().zip(g.iter()) {
        *x += sd * n;
    }
}

/// Mean distance between consecutive points of the manifold's trajectories
/// (0 when every trajectory has a single point).
pub fn mean_segment_length<M: Manifold + ?Sized>(manifold: &M) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for i in 0..manifold.num_points() {
        let j = manifold.step_along(i, 1);
        if j != i {
            sum += dist(manifold.point(i), manifold.point(j));
            n += 1;
        }
    }
    if n > 0 { sum / n as f64 } else { 0.0 }
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// An orthonormal basis of `R^D` (`D = d.len()`) whose first vector is
/// `d / |d|`, by Gram-Schmidt on `d` followed by the standard basis vectors
/// (all but the one along `d`'s largest component);
/// written row by row into `out[..D*D]`.
///
/// Returns `false`, leaving the identity in `out`, when `d` is zero or not
/// finite. Each candidate is orthogonalized twice (Gram-Schmidt with
/// re-orthogonalization), which keeps the basis orthonormal to rounding.
pub fn orthonormal_basis(d: &[f64], out: &mut [f64]) -> bool {
    let n = d.len();
    let out = &mut out[..n * n];
    let norm = d.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !(norm > 0.0 && norm.is_finite()) {
        out.fill(0.0);
        for i in 0..n {
            out[i * n + i] = 1.0;
        }
        return false;
    }
    for k in 0..n {
        out[k] = d[k] / norm;
    }
    // Skipping the axis where `d` is largest keeps every candidate at least
    // 1/sqrt(2) away from the span already built: after removing `d` and the
    // earlier axes, the residual of axis `e` has squared norm at least
    // d_a^2 / (d_a^2 + d_e^2) >= 1/2.
    let a = (0..n)
        .max_by(|&i, &j| d[i].abs().total_cmp(&d[j].abs()))
        .unwrap_or(0);
    let mut rows = 1;
    for e in (0..n).filter(|&e| e != a) {
        let (done, rest) = out.split_at_mut(rows * n);
        let v = &mut rest[..n];
        v.fill(0.0);
        v[e] = 1.0;
        for _ in 0..2 {
            for b in done.chunks_exact(n) {
                let dot: f64 = b.iter().zip(v.iter()).map(|(x, y)| x * y).sum();
                for k in 0..n {
                    v[k] -= dot * b[k];
                }
            }
        }
        let vn = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        for x in v.iter_mut() {
            *x /= vn;
        }
        rows += 1;
    }
    debug_assert_eq!(rows, n);
    true
}

#[cfg(test)]
pub(crate) mod testing {
    //! A synthetic manifold: circles and helices, each trajectory a list of
    //! points, with a brute-force nearest-point search.

    use super::*;

    /// Trajectories of points with brute-force lookup.
    #[derive(Debug, Clone)]
    pub struct Curves {
        pub dims: usize,
        pub points: Vec<f64>,
        pub dirs: Vec<f64>,
        /// (first point, length) of each trajectory.
        pub trajs: Vec<(usize, usize)>,
        pub traj_of: Vec<usize>,
    }

    impl Curves {
        /// Builds from trajectories given as lists of points.
        pub fn new(dims: usize, trajs: &[Vec<Vec<f64>>]) -> Self {
            let mut c = Curves {
                dims,
                points: vec![],
                dirs: vec![],
                trajs: vec![],
                traj_of: vec![],
            };
            for (t, traj) in trajs.iter().enumerate() {
                let first = c.traj_of.len();
                for (k, p) in traj.iter().enumerate() {
                    assert_eq!(p.len(), dims);
                    c.points.extend(p);
                    let (a, b) = if k + 1 < traj.len() {
                        (p, &traj[k + 1])
                    } else {
                        (&traj[k - 1], p)
                    };
                    let v: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
                    let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                    c.dirs.extend(v.iter().map(|x| x / n));
                    c.traj_of.push(t);
                }
                c.trajs.push((first, traj.len()));
            }
            c
        }

        /// `k` helices (or circles when `pitch` is 0) of `n` points in
        /// `dims >= 3` dimensions, each in its own random-ish orientation.
        pub fn helices(dims: usize, k: usize, n: usize, pitch: f64) -> Self {
            let trajs: Vec<Vec<Vec<f64>>> = (0..k)
                .map(|t| {
                    (0..n)
                        .map(|i| {
                            let a = i as f64 / n as f64 * std::f64::consts::TAU * 0.9;
                            let mut p = vec![0.0; dims];
                            // Spread the trajectories over different axes.
                            p[t % dims] += 3.0 * a.cos();
                            p[(t + 1) % dims] += 3.0 * a.sin();
                            p[(t + 2) % dims] += pitch * a;
                            for (j, x) in p.iter_mut().enumerate() {
                                *x += 0.5 * ((t * 7 + j) as f64).sin();
                            }
                            p
                        })
                        .collect()
                })
                .collect();
            Curves::new(dims, &trajs)
        }
    }

    impl Manifold for Curves {
        fn dims(&self) -> usize {
            self.dims
        }
        fn num_points(&self) -> usize {
            self.traj_of.len()
        }
        fn point(&self, i: usize) -> &[f64] {
            &self.points[i * self.dims..(i + 1) * self.dims]
        }
        fn direction(&self, i: usize) -> &[f64] {
            &self.dirs[i * self.dims..(i + 1) * self.dims]
        }
        fn nearest(&self, z: &[f64]) -> usize {
            (0..self.num_points())
                .map(|i| (dist(self.point(i), z), i))
                .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a })
                .1
        }
        fn step_along(&self, i: usize, steps: i64) -> usize {
            let (first, len) = self.trajs[self.traj_of[i]];
            let k = (i - first) as i64 + steps;
            first + k.clamp(0, len as i64 - 1) as usize
        }
        fn progress(&self, i: usize) -> f64 {
            let (first, len) = self.trajs[self.traj_of[i]];
            if len < 2 {
                0.0
            } else {
                (i - first) as f64 / (len - 1) as f64
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::testing::Curves;
    use super::*;
    use crate::rng::stream;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn gram_schmidt_basis_is_orthonormal(
            d in prop::collection::vec(-10.0f64..10.0, 1..12),
            axis in 0usize..12,
            tiny in 0.0f64..1e-6,
        ) {
            // Nearly axis-aligned directions are the hard case.
            let mut d = d;
            if axis < d.len() {
                for x in d.iter_mut() { *x *= tiny; }
                d[axis] = 1.0;
            }
            let n = d.len();
            let mut b = vec![f64::NAN; n * n];
            let norm = d.iter().map(|x| x * x).sum::<f64>().sqrt();
            let ok = orthonormal_basis(&d, &mut b);
            prop_assert_eq!(ok, norm > 0.0);
            for i in 0..n {
                for j in 0..n {
                    let dot: f64 = (0..n).map(|k| b[i * n + k] * b[j * n + k]).sum();
                    let expect = if i == j { 1.0 } else { 0.0 };
                    prop_assert!((dot - expect).abs() < 1e-10, "rows {} {}: {}", i, j, dot);
                }
            }
            if ok {
                for k in 0..n {
                    prop_assert!((b[k] - d[k] / norm).abs() < 1e-12);
                }
            }
        }
    }

    /// Second moments of `n` samples of a noise generator, as a D x D matrix.
    fn covariance(d: usize, n: u64, mut draw: impl FnMut(u64, &mut [f64])) -> Vec<f64> {
        let mut c = vec![0.0; d * d];
        let mut z = vec![0.0; d];
        for i in 0..n {
            z.fill(0.0);
            draw(i, &mut z);
            for a in 0..d {
                for b in 0..d {
                    c[a * d + b] += z[a] * z[b] / n as f64;
                }
            }
        }
        c
    }

    /// The fast across-segment noise and the reference (noise drawn along
    /// each Gram-Schmidt basis row but the first) have the same covariance,
    /// `sd^2 (I - u u^T)`, for a zero-mean Gaussian: the same distribution.
    #[test]
    fn cross_noise_matches_gram_schmidt_reference() {
        let (d, n, sd) = (6, 40000, 0.7);
        let dir = [0.3, -0.5, 0.1, 0.7, 0.2, -0.3];
        let norm = dir.iter().map(|x: &f64| x * x).sum::<f64>().sqrt();
        let u: Vec<f64> = dir.iter().map(|x| x / norm).collect();
        let mut g = vec![0.0; d];
        let fast = covariance(d, n, |i, z| {
            add_cross_noise(&dir, sd, &mut stream(6, &[i]), &mut g, z)
        });
        let mut basis = vec![0.0; d * d];
        assert!(orthonormal_basis(&dir, &mut basis));
        let reference = covariance(d, n, |i, z| {
            let mut rng = stream(7, &[i]);
            for row in basis.chunks_exact(d).skip(1) {
                let k: f64 = StandardNormal.sample(&mut rng);
                for (x, b) in z.iter_mut().zip(row) {
                    *x += sd * k * b;
                }
            }
        });
        // Sampling error of a second moment: about sd^2 * sqrt(2 / n) = 0.0035.
        for a in 0..d {
            for b in 0..d {
                let exact = sd * sd * (f64::from(u8::from(a == b)) - u[a] * u[b]);
                let (f, r) = (fast[a * d + b], reference[a * d + b]);
                assert!((f - exact).abs() < 0.02, "fast [{a},{b}] {f} vs {exact}");
                assert!(
                    (r - exact).abs() < 0.02,
                    "reference [{a},{b}] {r} vs {exact}"
                );
            }
        }
        // Without a direction the noise is isotropic in all D dimensions.
        let iso = covariance(d, n, |i, z| {
            add_cross_noise(&[0.0; 6], sd, &mut stream(8, &[i]), &mut g, z)
        });
        for a in 0..d {
            let exact = sd * sd;
            assert!((iso[a * d + a] - exact).abs() < 0.02);
        }
    }

    #[test]
    fn zero_direction_gives_identity() {
        let mut b = vec![9.0; 9];
        assert!(!orthonormal_basis(&[0.0; 3], &mut b));
        assert_eq!(b, vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn config_rejects_bad_values() {
        let m = Curves::helices(3, 1, 10, 0.0);
        for c in [
            BendingConeConfig {
                step_variance: -1.0,
                ..Default::default()
            },
            BendingConeConfig {
                offset: f64::NAN,
                ..Default::default()
            },
            BendingConeConfig {
                cross_scale: f64::INFINITY,
                ..Default::default()
            },
        ] {
            assert!(BendingCone::new(c, &m).is_err(), "{c:?}");
        }
    }

    /// The drawn steps have mean `offset` and variance `step_variance` (plus
    /// 1/12 from rounding), away from trajectory ends.
    #[test]
    fn steps_have_the_configured_distribution() {
        let m = Curves::helices(4, 1, 1000, 0.3);
        let cone = BendingCone::new(BendingConeConfig::default(), &m).unwrap();
        let mut scratch = vec![0.0; 4];
        let n = 20000;
        let (mut s1, mut s2) = (0.0, 0.0);
        for i in 0..n {
            let mut z = m.point(500).to_vec();
            let mv = cone.propagate_traced(&m, &mut z, &mut stream(1, &[i]), &mut scratch);
            assert_eq!(mv.from, 500);
            assert_eq!(mv.to as i64, 500 + mv.steps);
            s1 += mv.steps as f64;
            s2 += (mv.steps * mv.steps) as f64;
        }
        let mean = s1 / n as f64;
        let var = s2 / n as f64 - mean * mean;
        // Standard errors: 0.032 for the mean, about 0.2 for the variance.
        assert!((mean - 3.0).abs() < 0.15, "mean step {mean}");
        assert!((var - 20.083).abs() < 1.0, "step variance {var}");
    }

    /// Across-trajectory noise has variance `(cross_scale*seg)^2 |s|` in each
    /// of the D-1 directions across the segment and none along it, beyond the
    /// uniform spread up to the next point.
    #[test]
    fn noise_is_across_the_segment_with_variance_proportional_to_step() {
        let m = Curves::helices(5, 1, 400, 0.2);
        let seg = mean_segment_length(&m);
        let config = BendingConeConfig {
            step_variance: 0.0,
            offset: 4.0,
            cross_scale: 0.5,
        };
        let cone = BendingCone::new(config, &m).unwrap();
        let mut scratch = vec![0.0; 5];
        let (d, n) = (5, 20000);
        let to = 204;
        let (p, dir) = (m.point(to).to_vec(), m.direction(to).to_vec());
        let seg_len = dist(m.point(to), m.point(to + 1));
        let (mut along, mut across2) = (0.0, 0.0);
        for i in 0..n {
            let mut z = m.point(200).to_vec();
            let mv = cone.propagate_traced(&m, &mut z, &mut stream(2, &[i]), &mut scratch);
            assert_eq!(mv.to, to);
            let v: Vec<f64> = z.iter().zip(&p).map(|(a, b)| a - b).collect();
            let a: f64 = v.iter().zip(&dir).map(|(x, y)| x * y).sum();
            assert!(a >= -1e-12 && a <= seg_len + 1e-12, "along {a}");
            along += a;
            across2 += v.iter().map(|x| x * x).sum::<f64>() - a * a;
        }
        let expect_var = (0.5 * seg).powi(2) * 4.0;
        let var = across2 / n as f64 / (d - 1) as f64;
        assert!(
            (var / expect_var - 1.0).abs() < 0.05,
            "var {var} expect {expect_var}"
        );
        assert!((along / n as f64 / seg_len - 0.5).abs() < 0.02);
    }

    #[test]
    fn particles_stay_near_the_manifold_and_move_forward() {
        for dims in [3, 5, 8] {
            let m = Curves::helices(dims, 4, 100, 0.4);
            let seg = mean_segment_length(&m);
            let config = BendingConeConfig::default();
            let cone = BendingCone::new(config, &m).unwrap();
            let mut scratch = vec![0.0; dims];
            let mut total_progress = 0.0;
            let (reps, frames) = (200u64, 5u64);
            for r in 0..reps {
                // Start in the first quarter of trajectory r % 4.
                let start = (r as usize % 4) * 100 + 10;
                let mut z = m.point(start).to_vec();
                let p0 = m.progress(start);
                for f in 0..frames {
                    cone.propagate(&m, &mut z, &mut stream(r, &[f]), &mut scratch);
                    let near = m.nearest(&z);
                    let off = dist(&z, m.point(near));
                    // About cross_scale seg * sqrt(|s| (D-1)); |s| rarely
                    // exceeds 18.
                    let bound =
                        config.cross_scale * seg * (18.0 * (dims - 1) as f64).sqrt() * 2.0 + seg;
                    assert!(
                        off < bound,
                        "dims {dims}: {off} from the manifold (bound {bound})"
                    );
                }
                total_progress += m.progress(m.nearest(&z)) - p0;
            }
            // Expected: 3 points per frame, 15 points over 99 segments.
            let mean = total_progress / reps as f64;
            let expect = 3.0 * frames as f64 / 99.0;
            assert!(
                mean > 0.5 * expect && mean < 1.5 * expect,
                "dims {dims}: mean progress {mean}, expected about {expect}"
            );
        }
    }

    /// At a trajectory's last point the spread continues past the end by up
    /// to one segment, along the last segment's direction.
    #[test]
    fn spread_continues_past_the_last_point() {
        let m = Curves::helices(3, 1, 50, 0.4);
        let config = BendingConeConfig {
            step_variance: 0.0,
            offset: 0.0,
            ..Default::default()
        };
        let cone = BendingCone::new(config, &m).unwrap();
        let (last, prev) = (m.point(49).to_vec(), m.point(48).to_vec());
        let seg: Vec<f64> = last.iter().zip(&prev).map(|(a, b)| a - b).collect();
        let len2: f64 = seg.iter().map(|x| x * x).sum();
        let mut scratch = vec![0.0; 3];
        let mut max_t: f64 = 0.0;
        for i in 0..500 {
            let mut z = last.clone();
            let mv = cone.propagate_traced(&m, &mut z, &mut stream(9, &[i]), &mut scratch);
            assert_eq!((mv.steps, mv.to), (0, 49));
            let v: Vec<f64> = z.iter().zip(&last).map(|(a, b)| a - b).collect();
            let t = v.iter().zip(&seg).map(|(a, b)| a * b).sum::<f64>() / len2;
            // On the continued segment: v = t * seg with t in [0, 1).
            for (a, b) in v.iter().zip(&seg) {
                assert!((a - t * b).abs() < 1e-12);
            }
            assert!((0.0..1.0).contains(&t));
            max_t = max_t.max(t);
        }
        assert!(max_t > 0.9);
    }

    #[test]
    fn negative_offset_moves_backwards() {
        let m = Curves::helices(3, 1, 100, 0.4);
        let config = BendingConeConfig {
            offset: -3.0,
            ..Default::default()
        };
        let cone = BendingCone::new(config, &m).unwrap();
        let mut scratch = vec![0.0; 3];
        let sum: i64 = (0..2000)
            .map(|i| {
                let mut z = m.point(50).to_vec();
                cone.propagate_traced(&m, &mut z, &mut stream(4, &[i]), &mut scratch)
                    .steps
            })
            .sum();
        let mean = sum as f64 / 2000.0;
        assert!((mean + 3.0).abs() < 0.4, "mean step {mean}");
    }
}
