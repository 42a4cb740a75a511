//! Rhythm: whether the silhouette has been moving back and forth.
//!
//! A wave and a raise of the same arm pass through the same poses, and how
//! far the hand swings depends on the performer: a young performer's wave
//! crosses half a metre, an older one's a few centimetres. What every wave
//! has, and no raise, is repetition. This module measures it from the
//! silhouette alone, so that it holds when the tracked pose is poor (a
//! performer in a style no primitive was learned from), and in a way that
//! does not depend on the swing's size.
//!
//! Each frame the silhouette is binned into a [`GRID_ROWS`] x [`GRID_COLS`]
//! occupancy grid anchored at its lowest row and its centre of mass, scaled
//! by the figure's height when it was first seen, so that the grid moves
//! with the person and not with the image. Over the last
//! [`WINDOW_SECONDS`], the grid's sequence is band-passed (a short moving
//! average less a long one: jitter and slow drift out) and its
//! autocorrelation `r(L)` is taken over the whole grid. A motion that repeats
//! with period `L` has `r(L)` near 1 and `r(L/2)` near -1; a single rise or
//! a drift has both positive or both small. Each `r` is taken twice: over
//! the whole window, and over its last period and a half (at least
//! [`RECENT_COMPARED_SECONDS`] compared a period later), and the larger
//! difference counts. The score is `max_L (r(L) - r(L/2)) / 2` over periods
//! from [`PERIOD_SECONDS`]`.0` to `.1`, clamped at 0: 1 for a pure
//! oscillation, near 0 without one.
//!
//! The recent part is for a wave's start. The arm goes up before it
//! swings, and that raise stays in the window for its whole length: an
//! older performer raises the hand half a metre and then swings it ten
//! centimetres, slowly, and over the whole window the raise drowns the
//! swing for two seconds. The recent part leaves the raise out once the
//! swing has repeated. The whole window is kept for the swing that has just
//! stopped, as at the end of a wave, when the recent part no longer shows it.
//!
//! The long average spans at least the period looked for: an average over
//! `L` frames removes a motion of period `L` whole, so what it leaves holds
//! that motion untouched. A fixed, shorter average takes out much of a slow
//! swing along with the drift, and slow performers wave slowly: an older
//! performer's swing lasts 1.2-1.3 s, against 0.5-0.8 s for younger ones.

use crate::imgproc::Mask;

/// Rows of the occupancy grid, over 1.2 heights from the lowest row up.
pub const GRID_ROWS: usize = 10;
/// Columns, over +-0.6 heights about the centre of mass.
pub const GRID_COLS: usize = 12;
/// Span of the grid, in figure heights (vertical and horizontal): raised
/// hands reach above the head, spread arms beyond the shoulders.
const GRID_SPAN: f64 = 1.2;
/// Seconds of motion the score looks back over: at least two swings of a
/// slow wave.
pub const WINDOW_SECONDS: f64 = 2.5;
/// Shortest and longest period looked for (seconds).
pub const PERIOD_SECONDS: (f64, f64) = (0.27, 1.33);
/// The band: moving averages over these many seconds (short, and the
/// shortest long one; for a longer period the long one spans the period).
const BAND_SECONDS: (f64, f64) = (1.0 / 6.0, 5.0 / 6.0);
/// Seconds of motion the recent part of the window compares at least, a
/// period later: fewer frames than this let a single quick lowering of the
/// arm pass for half a swing.
pub const RECENT_COMPARED_SECONDS: f64 = 0.5;
/// Seconds of motion before the score is given at all: less cannot tell a
/// swing from a single movement.
pub const MIN_SECONDS: f64 = 1.0;

/// Writes the occupancy grid of `mask` into `out` (`GRID_ROWS * GRID_COLS`
/// values, row-major from the lowest band up): the share of each cell that
/// is foreground, for a figure `height` pixels tall, centred on the
/// silhouette's centre of mass. An empty mask gives zeros.
pub fn grid(mask: &Mask, height: f64, out: &mut Vec<f64>) {
    let (mut n, mut sx) = (0usize, 0.0);
    for (i, _) in mask.data.iter().enumerate().filter(|(_, v)| **v != 0) {
        n += 1;
        sx += (i % mask.width) as f64;
    }
    let cx = if n > 0 { sx / n as f64 } else { 0.0 };
    let shape = GridShape {
        rows: GRID_ROWS,
        cols: GRID_COLS,
        span: GRID_SPAN,
    };
    occupancy(mask, cx, height, shape, out);
}

/// A grid over the figure: `rows` x `cols` cells spanning `span` figure
/// heights up from the lowest foreground row and across, centred on a
/// column.
#[derive(Debug, Clone, Copy)]
pub struct GridShape {
    /// Cells up.
    pub rows: usize,
    /// Cells across.
    pub cols: usize,
    /// Figure heights the grid spans, up and across.
    pub span: f64,
}

/// Writes into `out` (`shape.rows * shape.cols` values, row-major from the
/// lowest band up) the share of each cell of `shape` that is foreground,
/// for a figure `height` pixels tall whose grid is centred on column `cx`.
/// Pixels beyond the grid's sides count in its outer columns. An empty mask
/// or a height that is not positive gives zeros.
pub fn occupancy(mask: &Mask, cx: f64, height: f64, shape: GridShape, out: &mut Vec<f64>) {
    out.clear();
    out.resize(shape.rows * shape.cols, 0.0);
    let Some(bottom) = lowest_row(mask) else {
        return;
    };
    if !(height.is_finite() && height > 0.0) {
        return;
    }
    let cell = shape.span * height;
    let rows = shape.rows as f64;
    let cols = shape.cols as f64;
    // Each column's cell, found once: the tracker measures every frame, and
    // the reach every point of every take, so the float work per pixel was
    // most of the cost.
    let column_cell: Vec<usize> = (0..mask.width)
        .map(|x| {
            let v = (x as f64 - cx) / cell + 0.5;
            ((v * cols).max(0.0) as usize).min(shape.cols - 1)
        })
        .collect();
    for y in 0..=bottom {
        let u = (bottom - y) as f64 / cell;
        let gy = ((u * rows) as usize).min(shape.rows - 1);
        let row = mask.row(y);
        let Some((x0, x1)) = crate::imgproc::row_extent(row) else {
            continue;
        };
        let cells = &mut out[gy * shape.cols..(gy + 1) * shape.cols];
        for (&v, &gx) in row[x0..x1].iter().zip(&column_cell[x0..x1]) {
            if v != 0 {
                cells[gx] += 1.0;
            }
        }
    }
    let per_cell = cell * cell / (rows * cols);
    for v in out.iter_mut() {
        *v /= per_cell;
    }
}

/// The lowest row with foreground, `None` for an empty mask.
pub fn lowest_row(mask: &Mask) -> Option<usize> {
    (0..mask.height)
        .rev()
        .find(|&y| crate::imgproc::row_extent(mask.row(y)).is_some())
}

/// Frames in `seconds` at `fps`, at least 1.
pub(super) fn frames(seconds: f64, fps: f64) -> usize {
    ((seconds * fps).round() as usize).max(1)
}

/// The running rhythm score of a sequence of grids.
#[derive(Debug, Clone)]
pub struct Rhythm {
    fps: f64,
    /// The last grids, oldest first, `GRID_ROWS * GRID_COLS` values each.
    window: std::collections::VecDeque<Vec<f64>>,
    /// The window's grids end to end.
    series: Vec<f64>,
    band: Vec<f64>,
    smooth: Vec<f64>,
}

impl Rhythm {
    /// A score for a sequence at `fps` frames per second (finite, > 0).
    pub fn new(fps: f64) -> Self {
        Rhythm {
            fps,
            window: std::collections::VecDeque::new(),
            series: Vec::new(),
            band: Vec::new(),
            smooth: Vec::new(),
        }
    }

    /// Forgets the motion seen (the person left the image).
    pub fn reset(&mut self) {
        self.window.clear();
    }

    /// Adds one frame's grid and returns the score over the window, or NaN
    /// while less than [`MIN_SECONDS`] have been seen.
    pub fn push(&mut self, grid: &[f64]) -> f64 {
        let cap = frames(WINDOW_SECONDS, self.fps);
        if self.window.len() == cap {
            let mut old = self.window.pop_front().unwrap_or_default();
            old.clear();
            old.extend_from_slice(grid);
            self.window.push_back(old);
        } else {
            self.window.push_back(grid.to_vec());
        }
        if self.window.len() <= frames(MIN_SECONDS, self.fps) {
            return f64::NAN;
        }
        self.score()
    }

    fn score(&mut self) -> f64 {
        let t = self.window.len();
        let d = self.window[0].len();
        // Band-pass every cell's series: short average less long average
        // of the short one (over the period tried, or longer), both
        // centred, ends repeated.
        let (short, long) = (
            frames(BAND_SECONDS.0, self.fps),
            frames(BAND_SECONDS.1, self.fps),
        );
        self.smooth.clear();
        self.smooth.resize(t * d, 0.0);
        self.band.clear();
        self.band.resize(t * d, 0.0);
        self.series.clear();
        for g in &self.window {
            self.series.extend_from_slice(g);
        }
        moving_average(&self.series, d, short, &mut self.smooth);
        let (lo, hi) = (
            frames(PERIOD_SECONDS.0, self.fps),
            frames(PERIOD_SECONDS.1, self.fps),
        );
        let hi = hi.min(t.saturating_sub(lo));
        let compared = frames(RECENT_COMPARED_SECONDS, self.fps);
        let mut best = 0.0f64;
        let mut lag = lo;
        let mut band_of = 0;
        while lag <= hi {
            let w = lag.max(long);
            if w != band_of {
                moving_average(&self.smooth, d, w, &mut self.band);
                for (b, s) in self.band.iter_mut().zip(&self.smooth) {
                    *b = s - *b;
                }
                band_of = w;
            }
            // The whole window, and the last period and a half: a raise
            // before the swing stays in the window for its whole length
            // and, the larger motion, drowns a small swing, which the
            // recent part alone shows once it has repeated.
            let recent = (lag + (lag.div_ceil(2)).max(compared)).min(t);
            let mut r = repetition(&self.band, d, lag);
            if recent < t {
                r = r.max(repetition(&self.band[(t - recent) * d..], d, lag));
            }
            best = best.max(r / 2.0);
            lag += 2;
        }
        best
    }
}

/// Centred moving average over `w` rows of `v` (`d` values each), the
/// first and last rows repeated beyond the ends, into `out` (`v.len()`),
/// from running sums: time does not grow with `w`.
fn moving_average(v: &[f64], d: usize, w: usize, out: &mut [f64]) {
    let t = v.len() / d.max(1);
    if t == 0 || w == 0 {
        return;
    }
    let before = w / 2;
    let (first, last) = (&v[..d], &v[(t - 1) * d..]);
    for c in 0..d {
        // The window of row i covers rows i - before ..= i - before + w - 1;
        // rows beyond the ends count as the end rows.
        let mut sum = 0.0;
        for k in 0..w {
            let j = (k as isize - before as isize).clamp(0, t as isize - 1) as usize;
            sum += v[j * d + c];
        }
        out[c] = sum / w as f64;
        for i in 1..t {
            let gone = i as isize - 1 - before as isize;
            let come = i as isize - before as isize + w as isize - 1;
            let gone = if gone < 0 {
                first[c]
            } else {
                v[gone as usize * d + c]
            };
            let come = if come >= t as isize {
                last[c]
            } else {
                v[come as usize * d + c]
            };
            sum += come - gone;
            out[i * d + c] = sum / w as f64;
        }
    }
}

/// How much `v` (rows of `d` values) repeats with period `lag`: its
/// correlation at `lag` less that at half of it.
fn repetition(v: &[f64], d: usize, lag: usize) -> f64 {
    correlation(v, d, lag) - correlation(v, d, lag / 2)
}

/// Normalized correlation of the series `v` (rows of `d` values) with
/// itself `lag` rows later, over all values together; 0 when either part
/// is flat or `lag` is 0.
fn correlation(v: &[f64], d: usize, lag: usize) -> f64 {
    let n = v.len() / d.max(1);
    if lag == 0 || lag >= n {
        return 0.0;
    }
    let a = &v[..(n - lag) * d];
    let b = &v[lag * d..];
    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        ab += x * y;
        aa += x * x;
        bb += y * y;
    }
    let den = (aa * bb).sqrt();
    if den > 0.0 { ab / den } else { 0.0 }
}

#[cfg(test)]
mod tests;
