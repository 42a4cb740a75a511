use super::*;

/// A figure 100 pixels tall standing at column `x0`: a 24-pixel trunk and
/// legs (a person's shoulders are about a quarter of their height apart),
/// and an arm on each side whose hand is at (dx, dy) pixels from its
/// shoulder (`left` on the image's left, its dx pointing outwards).
fn figure(x0: usize, left: (f64, f64), right: (f64, f64)) -> Mask {
    let (w, h) = (240, 140);
    let mut m = Mask::new(w, h);
    let mut set = |x: isize, y: isize| {
        if (0..w as isize).contains(&x) && (0..h as isize).contains(&y) {
            m.data[y as usize * w + x as usize] = 1;
        }
    };
    for y in 30..130 {
        for x in x0..x0 + 24 {
            set(x as isize, y);
        }
    }
    let x0 = x0 as f64;
    for (sx, (dx, dy)) in [(x0 - 1.0, (-left.0, left.1)), (x0 + 24.0, right)] {
        for s in 0..=40 {
            let u = s as f64 / 40.0;
            let (cx, cy) = (sx + u * dx, 45.0 + u * dy);
            for oy in -2..=2 {
                for ox in -2..=2 {
                    set(cx as isize + ox, cy as isize + oy);
                }
            }
        }
    }
    m
}

const DOWN: (f64, f64) = (4.0, 40.0);
const UP: (f64, f64) = (8.0, -38.0);

fn change_of(masks: &[Mask]) -> SideChange {
    let mut l = Laterality::new(masks.len());
    let mut last = None;
    for m in masks {
        last = l.push(m, 100.0);
    }
    last.unwrap()
}

#[test]
fn one_raised_arm_changes_its_side_only() {
    let c = change_of(&[figure(100, DOWN, DOWN), figure(100, DOWN, UP)]);
    assert!(c.right > 0.1, "{c:?}");
    assert!(c.left < 0.1 * c.right, "{c:?}");
    assert!(balance(c.right, c.left, 0.05) > 0.8);
    let c = change_of(&[figure(100, DOWN, DOWN), figure(100, UP, DOWN)]);
    assert!(balance(c.right, c.left, 0.05) < -0.8, "{c:?}");
}

#[test]
fn both_raised_arms_balance() {
    let c = change_of(&[figure(100, DOWN, DOWN), figure(100, UP, UP)]);
    assert!(c.left > 0.1 && c.right > 0.1, "{c:?}");
    assert!(balance(c.right, c.left, 0.05).abs() < 0.1, "{c:?}");
}

/// `m` with the pixels of columns `xs` and rows `ys` set.
fn with_block(mut m: Mask, xs: std::ops::Range<usize>, ys: std::ops::Range<usize>) -> Mask {
    for y in ys {
        for x in xs.clone() {
            m.data[y * m.width + x] = 1;
        }
    }
    m
}

#[test]
fn a_change_near_the_centre_counts_half_to_each_side() {
    // The legs centre the grid at x = 111.5 and a cell is 5 pixels wide,
    // so MIDLINE_COLS = 2 spans x 101.5 to 121.5. A block appearing above the
    // trunk inside that span, right of the centre, is split evenly; one
    // just outside it counts to its side alone.
    let still = figure(100, DOWN, DOWN);
    let c = change_of(&[still.clone(), with_block(still.clone(), 113..120, 20..28)]);
    assert!(c.right > 0.005 && (c.left - c.right).abs() < 1e-12, "{c:?}");
    let c = change_of(&[still.clone(), with_block(still, 123..130, 20..28)]);
    assert!(c.right > 0.005 && c.left < 1e-12, "{c:?}");
}

#[test]
fn the_grid_follows_the_legs() {
    // Walking across the image with the arms still changes nothing, and an
    // arm raised after the walk still shows on its side alone, although it
    // moves the centre of mass.
    let c = change_of(&[figure(40, DOWN, DOWN), figure(150, DOWN, DOWN)]);
    assert!(c.left + c.right < 1e-9, "{c:?}");
    let c = change_of(&[figure(40, DOWN, DOWN), figure(150, DOWN, (30.0, -20.0))]);
    assert!(balance(c.right, c.left, 0.05) > 0.8, "{c:?}");
}

#[test]
fn the_change_is_measured_over_the_window_since_a_reset() {
    let mut l = Laterality::new(3);
    let still = SideChange {
        left: 0.0,
        right: 0.0,
    };
    assert_eq!(l.push(&figure(100, DOWN, DOWN), 100.0), Some(still));
    let raised = l.push(&figure(100, DOWN, UP), 100.0).unwrap();
    assert!(raised.right > 0.1, "{raised:?}");
    // The raise is seen while its start is in the window, then forgotten:
    // holding the arm up is no change.
    let held = l.push(&figure(100, DOWN, UP), 100.0).unwrap();
    assert!(held.right > 0.1 && held.left < 0.1 * held.right, "{held:?}");
    assert_eq!(l.push(&figure(100, DOWN, UP), 100.0), Some(still));
    // A sequence that starts with the arm up sees its lowering as the same
    // change, on the same side.
    l.reset();
    assert_eq!(l.push(&figure(100, DOWN, UP), 100.0), Some(still));
    let lowered = l.push(&figure(100, DOWN, DOWN), 100.0).unwrap();
    assert!(
        (lowered.right - raised.right).abs() < 1e-9 && lowered.left < 1e-9,
        "{lowered:?}"
    );
    assert_eq!(l.push(&Mask::new(240, 140), 100.0), None);
    assert_eq!(l.push(&figure(100, DOWN, UP), f64::NAN), None);
}

#[test]
fn balance_needs_enough_change() {
    assert!((balance(0.3, 0.1, 0.05) - 0.5).abs() < 1e-12);
    assert!((balance(0.1, 0.3, 0.05) + 0.5).abs() < 1e-12);
    assert!(balance(0.02, 0.02, 0.05).is_nan());
    assert!(balance(0.0, 0.0, 0.0).is_nan());
    assert!(balance(f64::NAN, 0.2, 0.05).is_nan());
}

#[test]
fn pooled_change_is_the_range_of_the_coarse_grid() {
    // The coarse cells' occupancy measured directly, over the same span
    // and anchored the same way, gives the same range per cell.
    let masks = [
        figure(100, DOWN, DOWN),
        figure(100, DOWN, UP),
        figure(100, UP, (20.0, 0.0)),
    ];
    let mut l = Laterality::new(masks.len());
    let mut out = Vec::new();
    assert!(l.pooled_change(2, &mut out).is_none());
    for m in &masks {
        l.push(m, 100.0);
    }
    let area = l.pooled_change(2, &mut out).unwrap();
    let coarse = GridShape {
        rows: GRID_ROWS / 2,
        cols: GRID_COLS / 2,
        span: SHAPE.span,
    };
    let grids: Vec<Vec<f64>> = masks
        .iter()
        .map(|m| {
            let mut g = Vec::new();
            occupancy(m, legs_centre(m, 100.0).unwrap(), 100.0, coarse, &mut g);
            g
        })
        .collect();
    assert_eq!(out.len(), coarse.rows * coarse.cols);
    for (i, v) in out.iter().enumerate() {
        let lo = grids.iter().map(|g| g[i]).fold(f64::INFINITY, f64::min);
        let hi = grids.iter().map(|g| g[i]).fold(f64::NEG_INFINITY, f64::max);
        assert!(
            (v - (hi - lo)).abs() < 1e-9,
            "cell {i}: {v} against {}",
            hi - lo
        );
    }
    assert!(out.iter().any(|&v| v > 0.5));
    // The area is the fine grid's, in its cells.
    let fine: f64 = masks
        .iter()
        .map(|m| {
            let mut g = Vec::new();
            occupancy(m, legs_centre(m, 100.0).unwrap(), 100.0, SHAPE, &mut g);
            g.iter().sum::<f64>()
        })
        .sum::<f64>()
        / masks.len() as f64;
    assert!((area - fine).abs() < 1e-9);
    // A pool that does not divide the grid gives nothing.
    assert!(l.pooled_change(5, &mut out).is_none());
    l.reset();
    assert!(l.pooled_change(2, &mut out).is_none());
}
