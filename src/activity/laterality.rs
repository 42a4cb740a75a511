//! Laterality: which side of the body the silhouette has changed on.
//!
//! A raise of one hand and a raise of both pass through the same poses of
//! the raised arm, and an older performer's raised hands stay in front of
//! the chest, where the silhouette hides them and the tracked pose is a
//! guess. What the silhouette does show is where it changed: beside one
//! shoulder, or beside both. This module measures that from the silhouette
//! alone.
//!
//! When the person appears, their height fixes the scale of a fine
//! occupancy grid ([`GRID_ROWS`] x [`GRID_COLS`] cells) centred on their
//! legs, which arm movements do not shift as they shift the centre of mass.
//! Over the last frames (a window the caller sets, a few seconds in the
//! tracker), each cell's range (its largest occupancy less its smallest) is
//! the change there: summed on the image's left half and on its right half,
//! as shares of the silhouette's area, a cell within [`MIDLINE_COLS`] of the
//! centre half to each. A window, not the first silhouette, is the
//! reference, so the measure holds wherever the sequence starts (in the
//! middle of a wave) and forgets an activity once the next has gone on for
//! a while. The motion model turns the two halves into the person's
//! sides with the tracked placement, and compares their balance with each
//! primitive's ([`super::phase`]).

use super::rhythm::{GridShape, frames, lowest_row, occupancy};
use crate::imgproc::Mask;

/// Rows of the grid, over 1.2 heights from the lowest row up.
pub const GRID_ROWS: usize = 24;
/// Columns, over +-0.6 heights about the legs' centre.
pub const GRID_COLS: usize = 24;
const SHAPE: GridShape = GridShape {
    rows: GRID_ROWS,
    cols: GRID_COLS,
    span: 1.2,
};
/// Share of the figure's height, from its lowest row up, whose pixels
/// centre the grid: the legs, below where hanging hands reach.
const LEGS: f64 = 0.35;
/// Columns on each side of the legs' centre whose change counts half to
/// each side: 0.1 heights, about half the trunk's width. A change in front
/// of the trunk does not say which hand made it (an older performer raises
/// both hands in front of the face, a little to one side of the centre),
/// and counted to the side it falls on it read as a one-hand raise.
pub const MIDLINE_COLS: usize = 2;
/// Seconds a tracked sequence's change is measured over: most of a slow
/// performer's raise (about 2 s from the hands' start to the top), and
/// short enough to forget the activity before (2.5 s recognized the same
/// takes as well, and the demo's 3-second activities worse).
pub const WINDOW_SECONDS: f64 = 1.5;

/// How much the silhouette changed on each half of the image over the
/// window, as shares of its mean area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SideChange {
    /// On the image's left half.
    pub left: f64,
    /// On the image's right half.
    pub right: f64,
}

/// The column the legs of a figure `height` pixels tall are centred on.
fn legs_centre(mask: &Mask, height: f64) -> Option<f64> {
    let bottom = lowest_row(mask)?;
    let top = bottom.saturating_sub((LEGS * height).round() as usize);
    let (mut n, mut sx) = (0usize, 0.0);
    for y in top..=bottom {
        let row = mask.row(y);
        let Some((x0, x1)) = crate::imgproc::row_extent(row) else {
            continue;
        };
        for (x, _) in row[x0..x1].iter().enumerate().filter(|(_, v)| **v != 0) {
            n += 1;
            sx += (x0 + x) as f64;
        }
    }
    (n > 0).then(|| sx / n as f64)
}

/// The running change of a sequence of silhouettes over its last frames.
#[derive(Debug, Clone)]
pub struct Laterality {
    /// Frames the change is measured over.
    window: usize,
    /// The height the grid was scaled by since the last reset.
    height: Option<f64>,
    /// The window's grids and silhouette areas, oldest first.
    grids: std::collections::VecDeque<(Vec<f64>, f64)>,
    low: Vec<f64>,
    high: Vec<f64>,
}

impl Laterality {
    /// A measure over the last `window` frames (at least 1) that has seen
    /// nothing yet.
    pub fn new(window: usize) -> Self {
        Laterality {
            window: window.max(1),
            height: None,
            grids: std::collections::VecDeque::new(),
            low: Vec::new(),
            high: Vec::new(),
        }
    }

    /// A measure over the last [`WINDOW_SECONDS`] of a sequence at `fps`
    /// frames per second.
    pub fn for_fps(fps: f64) -> Self {
        Self::new(frames(WINDOW_SECONDS, fps))
    }

    /// Forgets the silhouettes seen (the person left the image).
    pub fn reset(&mut self) {
        self.height = None;
        self.grids.clear();
    }

    /// The change over the window of a coarser grid, each of its cells
    /// `pool` x `pool` of this one's (row-major from the lowest row up,
    /// [`GRID_ROWS`]` / pool` x [`GRID_COLS`]` / pool`): its largest mean
    /// occupancy less its smallest, as of the last push; returns the
    /// window's mean silhouette area in fine cells, `None` before two
    /// silhouettes were seen or with `pool` not dividing the grid.
    pub fn pooled_change(&self, pool: usize, out: &mut Vec<f64>) -> Option<f64> {
        out.clear();
        let area = self.grids.iter().map(|g| g.1).sum::<f64>() / self.grids.len().max(1) as f64;
        if self.grids.len() < 2
            || area <= 0.0
            || pool == 0
            || !GRID_ROWS.is_multiple_of(pool)
            || !GRID_COLS.is_multiple_of(pool)
        {
            return None;
        }
        let (rows, cols) = (GRID_ROWS / pool, GRID_COLS / pool);
        let mut low = vec![f64::INFINITY; rows * cols];
        let mut high = vec![f64::NEG_INFINITY; rows * cols];
        let mut cell = vec![0.0; rows * cols];
        let share = 1.0 / (pool * pool) as f64;
        for (g, _) in &self.grids {
            cell.fill(0.0);
            for (i, v) in g.iter().enumerate() {
                let (y, x) = (i / GRID_COLS / pool, i % GRID_COLS / pool);
                cell[y * cols + x] += v * share;
            }
            for ((lo, hi), v) in low.iter_mut().zip(&mut high).zip(&cell) {
                *lo = lo.min(*v);
                *hi = hi.max(*v);
            }
        }
        out.extend(high.iter().zip(&low).map(|(h, l)| h - l));
        Some(area)
    }

    /// Adds one silhouette of a figure `height` pixels tall (the height
    /// the first after a reset gives is kept until the next) and returns
    /// the change over the window, none for a single frame. `None` for an
    /// empty mask or a height that is not positive.
    pub fn push(&mut self, mask: &Mask, height: f64) -> Option<SideChange> {
        if !(height.is_finite() && height > 0.0) {
            return None;
        }
        let height = *self.height.get_or_insert(height);
        let cx = legs_centre(mask, height)?;
        let mut grid = if self.grids.len() == self.window {
            self.grids.pop_front().map(|g| g.0).unwrap_or_default()
        } else {
            Vec::new()
        };
        occupancy(mask, cx, height, SHAPE, &mut grid);
        let area: f64 = grid.iter().sum();
        self.grids.push_back((grid, area));
        self.low.clear();
        self.high.clear();
        let first = &self.grids[0].0;
        self.low.extend_from_slice(first);
        self.high.extend_from_slice(first);
        for (g, _) in self.grids.iter().skip(1) {
            for ((lo, hi), v) in self.low.iter_mut().zip(&mut self.high).zip(g) {
                *lo = lo.min(*v);
                *hi = hi.max(*v);
            }
        }
        let area = self.grids.iter().map(|g| g.1).sum::<f64>() / self.grids.len() as f64;
        if area <= 0.0 {
            return None;
        }
        let half = GRID_COLS / 2;
        let (mut left, mut right) = (0.0, 0.0);
        for (i, (lo, hi)) in self.low.iter().zip(&self.high).enumerate() {
            let d = hi - lo;
            let c = i % GRID_COLS;
            if (half - MIDLINE_COLS..half + MIDLINE_COLS).contains(&c) {
                left += 0.5 * d;
                right += 0.5 * d;
            } else if c < half {
                left += d;
            } else {
                right += d;
            }
        }
        Some(SideChange {
            left: left / area,
            right: right / area,
        })
    }
}

/// The balance of a change between two sides, `(a - b) / (a + b)`: 1 all
/// on `a`, -1 all on `b`, 0 even; NaN when the change is under
/// `min_change` in all (no motion shows which side moved).
pub fn balance(a: f64, b: f64, min_change: f64) -> f64 {
    let total = a + b;
    if total.is_finite() && total >= min_change && total > 0.0 {
        (a - b) / total
    } else {
        f64::NAN
    }
}

#[cfg(test)]
mod tests;
