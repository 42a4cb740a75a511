//! Filter and bank tests on synthetic manifolds.

use super::motion::testing::Curves;
use super::*;

fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// A Gaussian likelihood around a target point, with a deliberately costly
/// but pure evaluation (so parallel and serial runs must agree bit for bit).
fn gaussian(target: Vec<f64>, sd: f64) -> impl FnMut(&[f64]) -> f64 + Clone + Send {
    move |z: &[f64]| -sq_dist(z, &target) / (2.0 * sd * sd)
}

#[test]
fn config_is_validated() {
    let m = Curves::helices(3, 2, 50, 0.3);
    for c in [
        FilterConfig {
            particles: 0,
            ..Default::default()
        },
        FilterConfig {
            resample_below: 1.5,
            ..Default::default()
        },
    ] {
        assert!(ParticleFilter::new(&m, c, 0, 0).is_err(), "{c:?}");
    }
    let mut f = ParticleFilter::new(&m, FilterConfig::default(), 0, 0).unwrap();
    assert!(f.init_around(&[1.0, 2.0], 0.1).is_err());
    assert!(f.init_around(&[1.0, 2.0, 3.0], -1.0).is_err());
    assert!(f.init_around(&[1.0, f64::NAN, 3.0], 0.1).is_err());
}

#[test]
fn uniform_init_puts_particles_on_manifold_points() {
    let m = Curves::helices(4, 3, 100, 0.3);
    let f = ParticleFilter::new(&m, FilterConfig::default(), 9, 2).unwrap();
    assert!(f.best().is_none());
    let mut hit = [0; 3];
    for i in 0..f.len() {
        let z = f.particle(i);
        let k = m.nearest(z);
        assert_eq!(m.point(k), z);
        hit[m.traj_of[k]] += 1;
    }
    // 100 uniform draws over 3 equal trajectories: each gets some.
    assert!(hit.iter().all(|&h| h > 15), "{hit:?}");
}

#[test]
fn init_around_cycles_through_points() {
    let m = Curves::helices(3, 1, 50, 0.3);
    let mut f = ParticleFilter::new(&m, FilterConfig::default(), 1, 0).unwrap();
    let pts = [0.0, 0.0, 0.0, 10.0, 10.0, 10.0];
    f.init_around(&pts, 0.0).unwrap();
    assert_eq!(f.particle(0), &pts[..3]);
    assert_eq!(f.particle(1), &pts[3..]);
    assert_eq!(f.particle(2), &pts[..3]);
}

#[test]
fn weigh_records_best_and_resample_equalizes() {
    let m = Curves::helices(3, 2, 60, 0.3);
    let mut f = ParticleFilter::new(&m, FilterConfig::default(), 5, 0).unwrap();
    let target = m.point(70).to_vec();
    let mut lik = gaussian(target.clone(), 0.5);
    f.predict(0);
    f.weigh(&mut lik);
    // Brute force: the best is the particle closest to the target.
    let brute = (0..f.len())
        .min_by(|&a, &b| {
            sq_dist(f.particle(a), &target).total_cmp(&sq_dist(f.particle(b), &target))
        })
        .unwrap();
    let best = *f.best().unwrap();
    assert_eq!(best.particle, brute);
    assert_eq!(best.log_likelihood, lik(f.particle(brute)));
    assert_eq!(best.nearest, m.nearest(f.particle(brute)));
    assert_eq!(best.progress, m.progress(best.nearest));
    assert_eq!(f.best_point().unwrap(), f.particle(brute));
    assert_eq!(f.log_weights(), f.log_likelihoods());
    let weighed: Vec<Vec<f64>> = (0..f.len()).map(|i| f.particle(i).to_vec()).collect();
    assert!(f.resample(0));
    assert!(f.log_weights().iter().all(|&w| w == 0.0));
    // Every survivor is one of the weighed particles.
    for i in 0..f.len() {
        assert!(
            weighed.iter().any(|w| w.as_slice() == f.particle(i)),
            "particle {i} after resampling is none of the weighed ones"
        );
    }
}

#[test]
fn ess_threshold_skips_resampling_for_flat_weights() {
    let m = Curves::helices(3, 1, 60, 0.3);
    let config = FilterConfig {
        resample_below: 0.5,
        ..Default::default()
    };
    let mut f = ParticleFilter::new(&m, config, 5, 0).unwrap();
    f.predict(0);
    f.weigh(&mut |_: &[f64]| -3.0);
    let before = f.particles().to_vec();
    assert!(!f.resample(0));
    assert_eq!(f.particles(), &before[..]);
    // Weights accumulate until the next resampling.
    assert!(f.log_weights().iter().all(|&w| w == -3.0));
    f.weigh(&mut |z: &[f64]| {
        if z == &before[..3] {
            0.0
        } else {
            f64::NEG_INFINITY
        }
    });
    assert!(f.resample(0));
    for i in 0..f.len() {
        assert_eq!(f.particle(i), &before[..3]);
    }
}

#[test]
fn impossible_frames_keep_the_filter_alive() {
    let m = Curves::helices(3, 2, 60, 0.3);
    let mut f = ParticleFilter::new(&m, FilterConfig::default(), 5, 0).unwrap();
    for frame in 0..5 {
        let b = f.step(frame, &mut |_: &[f64]| f64::NAN);
        assert_eq!(b.log_likelihood, f64::NEG_INFINITY);
        assert!(f.particles().iter().all(|x| x.is_finite()));
    }
}

/// The filter locks onto a target that moves along one trajectory at the
/// primitive's pace; its best particle ends near the target, on the right
/// trajectory, with the target's progress.
#[test]
fn tracks_a_target_moving_along_a_trajectory() {
    for resampling in [Resampling::Multinomial, Resampling::Systematic] {
        let m = Curves::helices(6, 4, 100, 0.4);
        let config = FilterConfig {
            resampling,
            ..Default::default()
        };
        let mut f = ParticleFilter::new(&m, config, 21, 0).unwrap();
        let (first, _) = m.trajs[2];
        let seg = motion::mean_segment_length(&m);
        let mut last = None;
        for frame in 0..25u64 {
            let t = first + 5 + 3 * frame as usize;
            let mut lik = gaussian(m.point(t).to_vec(), seg);
            last = Some((t, f.step(frame, &mut lik)));
        }
        let (t, best) = last.unwrap();
        assert_eq!(m.traj_of[best.nearest], 2, "{resampling:?}");
        assert!(
            (best.nearest as i64 - t as i64).abs() <= 4,
            "{resampling:?}: best near point {}, target {t}",
            best.nearest
        );
        assert!((best.progress - m.progress(t)).abs() < 0.05);
    }
}

#[test]
fn same_seed_same_run_other_seed_other_run() {
    let m = Curves::helices(5, 3, 100, 0.4);
    let run = |seed| {
        let mut f = ParticleFilter::new(&m, FilterConfig::default(), seed, 3).unwrap();
        let mut lik = gaussian(m.point(120).to_vec(), 0.3);
        for frame in 0..5 {
            f.step(frame, &mut lik);
        }
        f.particles().to_vec()
    };
    assert_eq!(run(1), run(1));
    assert_ne!(run(1), run(2));
}

#[cfg(feature = "rayon")]
mod parallel {
    use super::*;

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
    }

    fn filter_run(m: &Curves, threads: usize) -> (Vec<f64>, Vec<Best>) {
        pool(threads).install(|| {
            let mut f = ParticleFilter::new(
                m,
                FilterConfig {
                    particles: 300,
                    ..Default::default()
                },
                77,
                1,
            )
            .unwrap();
            let target = m.point(150).to_vec();
            let mut bests = vec![];
            for frame in 0..6 {
                f.predict(frame);
                f.weigh_parallel(|| gaussian(target.clone(), 0.4));
                bests.push(*f.best().unwrap());
                f.resample(frame);
            }
            (f.particles().to_vec(), bests)
        })
    }

    /// Bit-identical particles and best particles with 1, 2 and 4 threads.
    #[test]
    fn filter_threads_do_not_change_results() {
        let m = Curves::helices(8, 3, 100, 0.4);
        let one = filter_run(&m, 1);
        for threads in [2, 4] {
            let many = filter_run(&m, threads);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&one.0), bits(&many.0), "{threads} threads");
            assert_eq!(one.1, many.1, "{threads} threads");
        }
        // The one-thread pool takes the serial path; so does plain `weigh`.
        let serial = pool(1).install(|| {
            let mut f = ParticleFilter::new(
                &m,
                FilterConfig {
                    particles: 300,
                    ..Default::default()
                },
                77,
                1,
            )
            .unwrap();
            let mut lik = gaussian(m.point(150).to_vec(), 0.4);
            for frame in 0..6 {
                f.step(frame, &mut lik);
            }
            f.particles().to_vec()
        });
        assert_eq!(serial, one.0);
    }

    fn bank_run(ms: &[Curves], threads: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        pool(threads).install(|| {
            let mut bank =
                FilterBank::new(ms.iter().collect(), FilterConfig::default(), 5).unwrap();
            let mut liks: Vec<_> = ms
                .iter()
                .map(|m| gaussian(m.point(30).to_vec(), 0.5))
                .collect();
            let mut lls = vec![];
            for frame in 0..5 {
                bank.step(frame, &mut liks).unwrap();
                lls.extend(bank.best_log_likelihoods());
            }
            let parts = bank
                .filters()
                .iter()
                .flat_map(|f| f.particles().to_vec())
                .collect();
            (parts, lls, bank.best_progress().collect())
        })
    }

    #[test]
    fn bank_threads_do_not_change_results() {
        let ms: Vec<Curves> = (0..6)
            .map(|k| Curves::helices(4 + k % 3, 2, 80, 0.1 * k as f64))
            .collect();
        let one = bank_run(&ms, 1);
        let many = bank_run(&ms, 3);
        assert_eq!(one, many);
    }
}

#[test]
fn bank_reports_per_filter_best_and_overall_best() {
    let ms: Vec<Curves> = (0..3)
        .map(|k| Curves::helices(4, 2, 80, 0.2 * k as f64))
        .collect();
    let mut bank = FilterBank::new(ms.iter().collect(), FilterConfig::default(), 3).unwrap();
    assert!(bank.best().is_none());
    assert!(bank.best_log_likelihoods().all(|l| l == f64::NEG_INFINITY));
    // Filter k scores everything -k: filter 0 wins.
    let mut liks: Vec<_> = (0..3).map(|k| move |_: &[f64]| -(k as f64)).collect();
    bank.step(0, &mut liks).unwrap();
    assert_eq!(
        bank.best_log_likelihoods().collect::<Vec<_>>(),
        vec![0.0, -1.0, -2.0]
    );
    assert_eq!(bank.best().unwrap().0, 0);
    assert!(bank.best_progress().all(|p| (0.0..=1.0).contains(&p)));
    assert!(bank.step(1, &mut liks[..2]).is_err());
    assert!(FilterBank::new(Vec::<Curves>::new(), FilterConfig::default(), 0).is_err());
    bank.init_uniform();
    assert!(bank.best().is_none());
}

#[test]
fn set_len_thins_and_repeats_without_a_draw() {
    let m = Curves::helices(3, 2, 50, 0.3);
    let mut f = ParticleFilter::new(&m, FilterConfig::default(), 4, 1).unwrap();
    let mut lik = gaussian(m.point(30).to_vec(), 0.5);
    f.step(1, &mut lik);
    let before: Vec<Vec<f64>> = (0..f.len()).map(|i| f.particle(i).to_vec()).collect();
    let best = f.best_point().unwrap().to_vec();
    f.set_len(30);
    assert_eq!(f.len(), 30);
    assert_eq!(f.log_weights().len(), 30);
    assert_eq!(f.particles().len(), 30 * f.dims());
    for j in 0..30 {
        assert_eq!(f.particle(j), before[j * 100 / 30].as_slice(), "{j}");
    }
    assert_eq!(f.best_point().unwrap(), best.as_slice());
    f.set_len(90);
    assert_eq!(f.len(), 90);
    // Each of the 30 repeated three times, in order.
    for j in 0..90 {
        assert_eq!(f.particle(j), before[(j / 3) * 100 / 30].as_slice(), "{j}");
    }
    // A step at the new size weighs and resamples all of them.
    f.step(2, &mut lik);
    assert_eq!(f.len(), 90);
    assert!(f.log_likelihoods().iter().all(|l| l.is_finite()));
    f.set_len(0);
    assert_eq!(f.len(), 1);
}
