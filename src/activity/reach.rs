//! Reach: where a primitive's motion changes the silhouette, and how much of
//! a frame's change falls outside it.
//!
//! The tracked pose always comes from some primitive, so a motion outside
//! the vocabulary shows itself in the silhouette, not the pose. The outline
//! fit catches a pose the silhouette does not support, but a real
//! silhouette at 64x64 is coarse enough that jumping jacks and bends fit
//! the arm primitives' poses to within a pixel. What does not fit is where
//! the silhouette changes: spread legs, a head and torso that leave their
//! place, change where no arm motion reaches. Every take a primitive was
//! learned from is rendered through the tracker's camera at [`VIEWS`]
//! headings; the cells of a coarse grid over the laterality's
//! ([`super::laterality`], [`POOL`] x [`POOL`] of its cells each) that its
//! silhouettes change from any of them, spread by [`SPREAD_CELLS`], are the
//! primitive's reach. Every heading counts, not only the tracked one: at
//! 64x64 a waving figure's heading is a guess within tens of degrees, and
//! what the arm primitives never move, from any side, is the body's middle
//! and its legs. A frame's change outside the reach, beyond [`JITTER`] per
//! cell, as a share of the silhouette's area, is what the primitive leaves
//! unexplained.

use super::laterality::{GRID_COLS, GRID_ROWS};

/// Headings the takes are seen from, evenly spaced from facing the camera.
pub const VIEWS: usize = 8;

/// Cells of the laterality grid each way in one cell of the reach's grid:
/// at 64x64 a laterality cell is two pixels, which the outline's own
/// wavering fills and empties.
pub const POOL: usize = 2;

/// Rows of the reach's grid.
pub const ROWS: usize = GRID_ROWS / POOL;

/// Columns of the reach's grid.
pub const COLS: usize = GRID_COLS / POOL;

/// Cells a take's change is spread by, each way: a performer swings wider
/// or sways more than the clean renders, and the body differs.
pub const SPREAD_CELLS: usize = 1;

/// Change of a cell that a frame has beyond any reach without cost: a real
/// silhouette's outline wavers by a pixel or so, and at 64x64 a cell is
/// four or five pixels wide.
pub const JITTER: f64 = 0.25;

/// Change of a take's cell that counts as reached.
pub const REACHED: f64 = 0.3;

/// The heading (radians from facing the camera) of view `v`.
pub fn view_angle(v: usize) -> f64 {
    v as f64 * std::f64::consts::TAU / VIEWS as f64
}

/// The cells a change map ([`ROWS`] x [`COLS`]) reaches: those it changes
/// by at least [`REACHED`], spread by [`SPREAD_CELLS`] each way (a square).
pub fn reach(map: &[f64]) -> Vec<bool> {
    let hit: Vec<bool> = map.iter().map(|&v| v >= REACHED).collect();
    let r = SPREAD_CELLS;
    let mut out = vec![false; ROWS * COLS];
    if hit.len() != out.len() {
        return out;
    }
    for y in 0..ROWS {
        for x in 0..COLS {
            let (y0, y1) = (y.saturating_sub(r), (y + r).min(ROWS - 1));
            let (x0, x1) = (x.saturating_sub(r), (x + r).min(COLS - 1));
            out[y * COLS + x] = (y0..=y1).any(|yy| (x0..=x1).any(|xx| hit[yy * COLS + xx]));
        }
    }
    out
}

/// The share of a silhouette's area (`area` cells of the laterality grid)
/// that changed outside `reach`: each cell's change `change` (of the
/// reach's grid) beyond [`JITTER`], summed over the cells not reached.
pub fn unexplained(change: &[f64], area: f64, reach: &[bool]) -> f64 {
    if !(area.is_finite() && area > 0.0) {
        return f64::NAN;
    }
    let area = area / (POOL * POOL) as f64;
    let outside: f64 = change
        .iter()
        .zip(reach)
        .filter(|(_, r)| !**r)
        .map(|(c, _)| (c - JITTER).max(0.0))
        .sum();
    outside / area
}

/// A frame's change beyond [`JITTER`], kept per cell where there is any,
/// so that its share outside each of many reaches ([`unexplained`]) costs
/// only as many steps as cells changed.
#[derive(Debug, Clone, Default)]
pub struct Excess {
    cells: Vec<(usize, f64)>,
    area: f64,
}

impl Excess {
    /// The excess of `change` (of the reach's grid) for a silhouette of
    /// `area` cells of the laterality grid.
    pub fn new(change: &[f64], area: f64) -> Self {
        let cells = change
            .iter()
            .enumerate()
            .filter(|(_, c)| **c > JITTER)
            .map(|(i, c)| (i, c - JITTER))
            .collect();
        Excess {
            cells,
            area: area / (POOL * POOL) as f64,
        }
    }

    /// [`unexplained`] of this frame's change for `reach`.
    pub fn outside(&self, reach: &[bool]) -> f64 {
        if !(self.area.is_finite() && self.area > 0.0) {
            return f64::NAN;
        }
        let sum: f64 = self
            .cells
            .iter()
            .filter(|(i, _)| !reach.get(*i).copied().unwrap_or(false))
            .map(|(_, e)| e)
            .sum();
        sum / self.area
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reach_spreads_by_the_set_cells() {
        let mut m = vec![0.0; ROWS * COLS];
        m[5 * COLS + 5] = 0.5;
        m[0] = REACHED / 2.0;
        let r = reach(&m);
        let n = r.iter().filter(|&&x| x).count();
        assert_eq!(n, (2 * SPREAD_CELLS + 1).pow(2));
        assert!(r[(5 + SPREAD_CELLS) * COLS + 5 - SPREAD_CELLS]);
        assert!(!r[(6 + SPREAD_CELLS) * COLS + 5]);
        assert!(!r[0]);
    }

    #[test]
    fn change_outside_the_reach_is_unexplained() {
        let cells = ROWS * COLS;
        let mut change = vec![0.0; cells];
        let mut reach = vec![false; cells];
        change[3] = 1.0;
        change[4] = JITTER / 2.0;
        change[5] = 0.75;
        reach[5] = true;
        let fine = (POOL * POOL) as f64;
        let u = unexplained(&change, 10.0 * fine, &reach);
        assert!((u - (1.0 - JITTER) / 10.0).abs() < 1e-12);
        assert_eq!(Excess::new(&change, 10.0 * fine).outside(&reach), u);
        assert!(unexplained(&change, 0.0, &reach).is_nan());
    }
}

#[cfg(test)]
mod excess_tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn the_excess_gives_the_plain_sum(
            change in proptest::collection::vec(0.0f64..1.0, ROWS * COLS),
            reach in proptest::collection::vec(any::<bool>(), ROWS * COLS),
            area in 1.0f64..500.0,
        ) {
            let plain = unexplained(&change, area, &reach);
            let fast = Excess::new(&change, area).outside(&reach);
            prop_assert!((plain - fast).abs() <= 1e-12 * plain.abs().max(1.0));
        }
    }
}
