//! Laterality: which side of the body the silhouette has changed on.
//!
//! A raise of one hand and a raise of both pass through the same poses of
//! the raised arm, and an older performer's raised hands stay in front of
//! the chest, where the silhouette hides them and the tracked pose is a
//! guess. What the silhouette does show is where it changed: beside one
//! shoulder, or beside both. This module measures that from the silhouette
//! alone.
//!
//! When the person appears, their silhouette is binned into a fine
//! occupancy grid ([`GRID_ROWS`] x [`GRID_COLS`] cells, scaled by their
//! height then) centred on their legs, which arm movements do not shift as
//! they shift the centre of mass. Every later frame's grid, centred the same
//! way, is compared with that first one cell by cell: the change on the
//! image's left half and on its right half, as shares of the first
//! silhouette's area. The motion model turns the two halves into the
//! person's sides with the tracked placement, and compares their balance
//! with each primitive's ([`super::phase`]).

use super::rhythm::{GridShape, lowest_row, occupancy};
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

/// How much the silhouette changed on each half of the image since the
/// person appeared, as shares of their first silhouette's area.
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
        let row = &mask.data[y * mask.width..(y + 1) * mask.width];
        for (x, _) in row.iter().enumerate().filter(|(_, v)| **v != 0) {
            n += 1;
            sx += x as f64;
        }
    }
    (n > 0).then(|| sx / n as f64)
}

/// The running change of a sequence of silhouettes since its first.
#[derive(Debug, Clone, Default)]
pub struct Laterality {
    /// The first silhouette's grid and the height it was measured at.
    reference: Option<(Vec<f64>, f64)>,
    grid: Vec<f64>,
}

impl Laterality {
    /// A measure that has seen nothing yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Forgets the first silhouette (the person left the image).
    pub fn reset(&mut self) {
        self.reference = None;
    }

    /// Adds one silhouette of a figure `height` pixels tall; the first
    /// after a reset becomes the reference and gives no change. `None` for
    /// an empty mask or a height that is not positive.
    pub fn push(&mut self, mask: &Mask, height: f64) -> Option<SideChange> {
        if !(height.is_finite() && height > 0.0) {
            return None;
        }
        let height = self.reference.as_ref().map_or(height, |r| r.1);
        let cx = legs_centre(mask, height)?;
        occupancy(mask, cx, height, SHAPE, &mut self.grid);
        let Some((reference, _)) = &self.reference else {
            self.reference = Some((self.grid.clone(), height));
            return Some(SideChange {
                left: 0.0,
                right: 0.0,
            });
        };
        let area: f64 = reference.iter().sum();
        if area <= 0.0 {
            return None;
        }
        let half = GRID_COLS / 2;
        let (mut left, mut right) = (0.0, 0.0);
        for (i, (a, b)) in self.grid.iter().zip(reference).enumerate() {
            let d = (a - b).abs();
            if i % GRID_COLS < half {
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
