use super::*;

const FPS: f64 = 30.0;

/// A stick figure 100 pixels tall standing at column `x0`, with a block for
/// an arm whose hand is `arm` = (dx, dy) pixels from the shoulder.
fn figure(x0: usize, arm: (f64, f64)) -> Mask {
    let mut m = Mask::new(200, 140);
    let mut set = |x: usize, y: usize| m.data[y * 200 + x] = 1;
    for y in 30..130 {
        for x in x0..x0 + 16 {
            set(x, y);
        }
    }
    // The arm: a thick segment from the shoulder (x0 + 16, 45).
    let (sx, sy) = ((x0 + 16) as f64, 45.0);
    for s in 0..=40 {
        let u = s as f64 / 40.0;
        let (cx, cy) = (sx + u * arm.0, sy + u * arm.1);
        for dy in -2..=2 {
            for dx in -2..=2 {
                set((cx as isize + dx) as usize, (cy as isize + dy) as usize);
            }
        }
    }
    m
}

fn scores(masks: &[Mask]) -> Vec<f64> {
    let height = 100.0;
    let mut r = Rhythm::new(FPS);
    let mut g = Vec::new();
    masks
        .iter()
        .map(|m| {
            grid(m, height, &mut g);
            r.push(&g)
        })
        .collect()
}

/// The arm raised beside the head, swinging `amplitude` pixels sideways
/// with a period of 0.8 s.
fn wave(amplitude: f64, frames: usize) -> Vec<Mask> {
    slow_wave(0.8, amplitude, 0.0, frames)
}

/// The arm swinging `amplitude` pixels sideways with a period of `period`
/// seconds, its hand creeping up `drift` pixels a second.
fn slow_wave(period: f64, amplitude: f64, drift: f64, frames: usize) -> Vec<Mask> {
    (0..frames)
        .map(|t| {
            let phase = std::f64::consts::TAU * t as f64 / (period * FPS);
            let up = drift * t as f64 / FPS;
            figure(60, (10.0 + amplitude * phase.sin(), -25.0 - up))
        })
        .collect()
}

#[test]
fn a_swing_scores_high_whatever_its_size() {
    for amplitude in [4.0, 12.0, 25.0] {
        let s = scores(&wave(amplitude, 120));
        let last = s[s.len() - 1];
        assert!(last > 0.7, "amplitude {amplitude}: {last}");
    }
}

#[test]
fn a_slow_swing_scores_as_high_as_a_quick_one() {
    // An older performer's wave: a swing of 1.25 s while the hand creeps
    // up. Averaging less than the period would take the swing out.
    for (period, drift) in [(0.8, 4.0), (1.25, 0.0), (1.25, 4.0)] {
        let s = scores(&slow_wave(period, 6.0, drift, 100));
        let last = s[s.len() - 1];
        assert!(last > 0.7, "period {period} s, drift {drift}: {last}");
    }
}

#[test]
fn a_small_slow_swing_is_found_while_the_raise_before_it_is_still_in_view() {
    // An older performer's wave: the arm goes up over a second, then swings
    // a few pixels with a period of 1.25 s. The raise stays in the
    // window for 2.5 s and is the larger motion; the swing must be found
    // within a period and a half of its start all the same.
    let (raise, period, amplitude) = (30, 1.25, 4.0);
    let masks: Vec<Mask> = (0..150)
        .map(|t| {
            let (u, swing) = if t < raise {
                (t as f64 / raise as f64, 0.0)
            } else {
                let phase = std::f64::consts::TAU * (t - raise) as f64 / (period * FPS);
                (1.0, amplitude * phase.sin())
            };
            figure(60, (10.0 + 5.0 * u + swing, 40.0 - 65.0 * u))
        })
        .collect();
    let s = scores(&masks);
    let found = raise + (1.5 * period * FPS) as usize;
    assert!(
        s[found] > 0.5,
        "a period and a half into the swing, the raise {} frames back: {}",
        found,
        s[found]
    );
}

#[test]
fn running_averages_match_the_direct_sum() {
    let (t, d) = (23, 3);
    let v: Vec<f64> = (0..t * d).map(|i| ((i * 37) % 11) as f64 - 4.5).collect();
    for w in [1, 2, 5, 8, 23, 40] {
        let mut fast = vec![0.0; t * d];
        moving_average(&v, d, w, &mut fast);
        for i in 0..t {
            for c in 0..d {
                let sum: f64 = (0..w)
                    .map(|k| {
                        let j =
                            (i as isize + k as isize - (w / 2) as isize).clamp(0, t as isize - 1);
                        v[j as usize * d + c]
                    })
                    .sum();
                let direct = sum / w as f64;
                assert!(
                    (fast[i * d + c] - direct).abs() < 1e-12,
                    "w {w}, row {i}: {} against {direct}",
                    fast[i * d + c]
                );
            }
        }
    }
}

#[test]
fn a_single_raise_and_a_walk_across_score_low() {
    // Up over half a second, held, down, held: no repetition.
    let raise: Vec<Mask> = (0..120)
        .map(|t| {
            let u = match t {
                0..15 => t as f64 / 15.0,
                15..60 => 1.0,
                60..75 => (75 - t) as f64 / 15.0,
                _ => 0.0,
            };
            figure(60, (10.0 + 5.0 * u, 40.0 - 75.0 * u))
        })
        .collect();
    // Below the motion model's threshold (0.5). The lowering, over the last
    // period and a half, reads as some repetition: 0.40 at its end.
    for (t, s) in scores(&raise).iter().enumerate().skip(40) {
        assert!(*s < 0.45, "raise, frame {t}: {s}");
    }
    // Walking across the image with the arm still: the grid moves with
    // the figure, so nothing repeats.
    let across: Vec<Mask> = (0..120).map(|t| figure(10 + t, (5.0, 40.0))).collect();
    for (t, s) in scores(&across).iter().enumerate().skip(40) {
        assert!(*s < 0.3, "walk across, frame {t}: {s}");
    }
}

#[test]
fn no_score_in_the_first_second_and_none_after_a_reset() {
    let masks = wave(12.0, 80);
    let s = scores(&masks);
    assert!(s[..30].iter().all(|v| v.is_nan()));
    assert!(s[30..].iter().all(|v| v.is_finite()));
    let mut r = Rhythm::new(FPS);
    let mut g = Vec::new();
    for m in &masks {
        grid(m, 100.0, &mut g);
        r.push(&g);
    }
    r.reset();
    grid(&masks[0], 100.0, &mut g);
    assert!(r.push(&g).is_nan());
}

#[test]
fn the_grid_follows_the_figure_and_counts_its_pixels() {
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let m = figure(40, (10.0, -30.0));
    grid(&m, 100.0, &mut a);
    grid(&figure(90, (10.0, -30.0)), 100.0, &mut b);
    assert_eq!(a, b);
    let area = m.data.iter().filter(|v| **v != 0).count() as f64;
    let per_cell = (GRID_SPAN * 100.0f64).powi(2) / (GRID_ROWS * GRID_COLS) as f64;
    let total: f64 = a.iter().sum();
    assert!((total * per_cell - area).abs() < 1e-9);
    // Brute force: the feet are in the lowest band, the raised hand in a
    // band above the head's.
    let cell_rows = |y: f64| ((129.0 - y) / (GRID_SPAN * 100.0) * GRID_ROWS as f64) as usize;
    assert!(a[..GRID_COLS].iter().sum::<f64>() > 0.0);
    let hand_band = cell_rows(15.0);
    assert!(
        a[hand_band * GRID_COLS..(hand_band + 1) * GRID_COLS]
            .iter()
            .sum::<f64>()
            > 0.0
    );
    grid(&Mask::new(10, 10), 100.0, &mut a);
    assert!(a.iter().all(|v| *v == 0.0));
}

/// [`occupancy`] pixel by pixel, each pixel's cell computed from its own
/// column.
fn occupancy_per_pixel(mask: &Mask, cx: f64, height: f64, shape: GridShape) -> Vec<f64> {
    let mut out = vec![0.0; shape.rows * shape.cols];
    let Some(bottom) = lowest_row(mask) else {
        return out;
    };
    let cell = shape.span * height;
    for y in 0..=bottom {
        for x in 0..mask.width {
            if mask.data[y * mask.width + x] == 0 {
                continue;
            }
            let gy =
                ((((bottom - y) as f64 / cell) * shape.rows as f64) as usize).min(shape.rows - 1);
            let v = (x as f64 - cx) / cell + 0.5;
            let gx = ((v * shape.cols as f64).max(0.0) as usize).min(shape.cols - 1);
            out[gy * shape.cols + gx] += 1.0;
        }
    }
    let per_cell = cell * cell / (shape.rows * shape.cols) as f64;
    out.iter().map(|v| v / per_cell).collect()
}

proptest::proptest! {
    #[test]
    fn occupancy_equals_the_per_pixel_count(
        x0 in 70usize..120,
        arm in (-50.0f64..50.0, -40.0f64..40.0),
        cx in -20.0f64..220.0,
        height in 20.0f64..200.0,
        rows in 1usize..30,
        cols in 1usize..30,
    ) {
        let m = figure(x0, arm);
        let shape = GridShape { rows, cols, span: 1.2 };
        let mut fast = Vec::new();
        occupancy(&m, cx, height, shape, &mut fast);
        proptest::prop_assert_eq!(fast, occupancy_per_pixel(&m, cx, height, shape));
    }
}
