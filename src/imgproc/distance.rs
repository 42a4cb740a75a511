//! Distance transforms of binary masks: for every pixel, the distance (in
//! pixels) to the nearest foreground pixel of a [`Mask`].
//!
//! Two metrics:
//! - [`Metric::CityBlock`]: |dx| + |dy|, the transform of the original design;
//!   integer-valued.
//! - [`Metric::Euclidean`]: the exact sqrt(dx² + dy²), computed as the squared
//!   transform of Felzenszwalb and Huttenlocher ("Distance Transforms of Sampled
//!   Functions", 2012) and then its square root.
//!
//! Both are separable. City-block: a forward and a backward scan per row in
//! u16, then downward and upward sweeps over whole rows (which the compiler
//! vectorises). Euclidean: the vertical sweeps give each pixel's distance to
//! the nearest foreground pixel in its column, then the lower envelope of
//! parabolas per row combines the columns.
//!
//! A mask with no foreground pixel at all has no finite distance. Every pixel
//! then gets [`empty_distance`] = `width + height`, more than any distance
//! inside the image, so sums of distances (the likelihood) stay finite and
//! still grow with the size of the image.

use super::Mask;
use crate::error::{Error, Result};

/// Which distance the transform measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Metric {
    /// |dx| + |dy| (Manhattan), as in the original design.
    #[default]
    CityBlock,
    /// Exact Euclidean distance sqrt(dx² + dy²).
    Euclidean,
}

impl std::str::FromStr for Metric {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "cityblock" | "city-block" | "l1" | "manhattan" => Ok(Metric::CityBlock),
            "euclidean" | "l2" => Ok(Metric::Euclidean),
            _ => Err(Error::invalid(format!(
                "unknown distance metric {s:?} (expected cityblock or euclidean)"
            ))),
        }
    }
}

/// The value every pixel gets when the mask has no foreground: `width + height`
/// pixels, larger than any distance between two pixels of the image.
pub fn empty_distance(width: usize, height: usize) -> f32 {
    (width + height) as f32
}

/// Computes distance transforms, keeping its scratch buffers between calls so
/// that transforming many masks of one size allocates only once.
#[derive(Debug, Clone, Default)]
pub struct DistanceTransformer {
    metric: Metric,
    /// Columns holding foreground: the parabolas that can be nearest.
    columns: Vec<usize>,
    /// Per-row values f(q) at those columns (squared column distances).
    f: Vec<f64>,
    /// The lower envelope's parabolas, as indices into `columns`.
    v: Vec<usize>,
    /// Boundaries between the envelope's parabolas.
    z: Vec<f64>,
    /// City-block distances before conversion to f32.
    ints: Vec<u16>,
}

impl DistanceTransformer {
    /// A transformer for `metric`.
    pub fn new(metric: Metric) -> Self {
        DistanceTransformer {
            metric,
            ..Default::default()
        }
    }

    /// The metric this transformer computes.
    pub fn metric(&self) -> Metric {
        self.metric
    }

    /// Writes the distance transform of `mask` into `dst` (row-major,
    /// `width * height` values, pixels). Errors if `dst` has the wrong length.
    pub fn transform(&mut self, mask: &Mask, dst: &mut [f32]) -> Result<()> {
        check_len(mask, dst)?;
        if mask.data.is_empty() {
            return Ok(());
        }
        match self.metric {
            Metric::CityBlock => {
                // In u16 (w + h <= 2 * MAX_SIDE fits): rows first (short
                // integer dependency chains), then the vertical sweeps over
                // whole rows, which vectorise, then one conversion to f32.
                let inf = u16::try_from(mask.width + mask.height)
                    .ok()
                    .filter(|&v| v < u16::MAX)
                    .ok_or_else(|| {
                        Error::invalid(format!(
                            "mask {}x{} too large for the distance transform (sides up to {})",
                            mask.width,
                            mask.height,
                            super::MAX_SIDE
                        ))
                    })?;
                self.ints.resize(dst.len(), 0);
                for (row, m) in self
                    .ints
                    .chunks_exact_mut(mask.width)
                    .zip(mask.data.chunks_exact(mask.width))
                {
                    city_block_row(m, row, inf);
                }
                vertical_sweeps(&mut self.ints, mask.width);
                for (d, &v) in dst.iter_mut().zip(&self.ints) {
                    *d = f32::from(v);
                }
            }
            Metric::Euclidean => {
                column_distances(mask, dst);
                let w = mask.width;
                // Only the columns holding foreground enter the rows'
                // envelopes: one of them is at most (w - 1)² + (h - 1)²
                // squared pixels away, less than the empty value squared that
                // a column without foreground holds on every row.
                let inf = empty_distance(w, mask.height);
                self.columns.clear();
                self.columns.extend((0..w).filter(|&x| dst[x] < inf));
                if self.columns.is_empty() {
                    // No foreground: every pixel already holds the empty value.
                    return Ok(());
                }
                let n = self.columns.len();
                self.f.resize(n, 0.0);
                self.v.resize(n, 0);
                self.z.resize(n + 1, 0.0);
                for row in dst.chunks_exact_mut(w) {
                    for (f, &x) in self.f.iter_mut().zip(&self.columns) {
                        let g = f64::from(row[x]);
                        *f = g * g;
                    }
                    lower_envelope(&self.columns, &self.f, &mut self.v, &mut self.z, row);
                }
            }
        }
        Ok(())
    }
}

fn check_len(mask: &Mask, dst: &[f32]) -> Result<()> {
    if mask.data.len() != mask.width * mask.height || dst.len() != mask.data.len() {
        return Err(Error::invalid(format!(
            "distance transform: mask is {}x{} ({} values) but the output buffer holds {}",
            mask.width,
            mask.height,
            mask.data.len(),
            dst.len()
        )));
    }
    Ok(())
}

/// Distance to the nearest foreground pixel in the same column (or the empty
/// value), by a downward and an upward sweep over whole rows.
fn column_distances(mask: &Mask, dst: &mut [f32]) {
    let (w, h) = (mask.width, mask.height);
    let inf = empty_distance(w, h);
    for (d, &m) in dst[..w].iter_mut().zip(&mask.data[..w]) {
        *d = if m != 0 { 0.0 } else { inf };
    }
    for y in 1..h {
        let (above, rest) = dst.split_at_mut(y * w);
        let prev = &above[(y - 1) * w..];
        let m = &mask.data[y * w..(y + 1) * w];
        for ((c, &p), &v) in rest[..w].iter_mut().zip(prev).zip(m) {
            *c = if v != 0 { 0.0 } else { (p + 1.0).min(inf) };
        }
    }
    for y in (0..h.saturating_sub(1)).rev() {
        let (head, below) = dst.split_at_mut((y + 1) * w);
        for (c, &n) in head[y * w..].iter_mut().zip(&below[..w]) {
            *c = c.min(n + 1.0);
        }
    }
}

/// Distance along the row to the nearest foreground pixel of `m` (at most
/// `inf`), written into `row`.
fn city_block_row(m: &[u8], row: &mut [u16], inf: u16) {
    let mut d = inf;
    for (o, &v) in row.iter_mut().zip(m) {
        d = if v != 0 { 0 } else { (d + 1).min(inf) };
        *o = d;
    }
    let mut d = inf;
    for o in row.iter_mut().rev() {
        d = (d + 1).min(*o);
        *o = d;
    }
}

/// Combines per-row distances g into min over y' of g(y') + |y - y'|, with a
/// downward and an upward sweep over whole rows.
fn vertical_sweeps(dst: &mut [u16], w: usize) {
    let h = dst.len() / w;
    for y in 1..h {
        let (above, rest) = dst.split_at_mut(y * w);
        let prev = &above[(y - 1) * w..];
        for (c, &p) in rest[..w].iter_mut().zip(prev) {
            *c = (*c).min(p + 1);
        }
    }
    for y in (0..h.saturating_sub(1)).rev() {
        let (head, below) = dst.split_at_mut((y + 1) * w);
        for (c, &n) in head[y * w..].iter_mut().zip(&below[..w]) {
            *c = (*c).min(n + 1);
        }
    }
}

/// Felzenszwalb-Huttenlocher lower envelope of the parabolas
/// (x - p[i])² + f[i] over the increasing positions `p`; writes the square
/// root of the envelope at x = 0, 1, ... into `out`. `v` and `z` are scratch
/// of length n and n + 1. f is finite (the empty value squared at most), so
/// no infinities enter the intersection formula.
fn lower_envelope(p: &[usize], f: &[f64], v: &mut [usize], z: &mut [f64], out: &mut [f32]) {
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for (i, (&q, &fi)) in p.iter().zip(f).enumerate().skip(1) {
        let qf = q as f64;
        let fq = fi + qf * qf;
        // z[0] is -inf and s is finite, so the loop stops at k = 0 at the latest.
        let mut s;
        loop {
            let pf = p[v[k]] as f64;
            s = (fq - (f[v[k]] + pf * pf)) / (2.0 * (qf - pf));
            if s > z[k] {
                break;
            }
            k -= 1;
        }
        k += 1;
        v[k] = i;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    // Parabola j is the lowest on the pixels x with z[j] < x <= z[j + 1]:
    // one run of pixels each, filled by a loop that vectorises.
    let w = out.len();
    let mut x0 = 0usize;
    for j in 0..=k {
        // Pixels x <= z[j + 1]; z is increasing, the casts saturate.
        let b = z[j + 1];
        let end = if b < 0.0 {
            0
        } else {
            (b as usize).saturating_add(1).min(w)
        };
        let (pj, fj) = (p[v[j]] as i32, f[v[j]]);
        for (x, o) in (x0 as i32..).zip(&mut out[x0..end.max(x0)]) {
            let d = f64::from(x - pj);
            *o = (d * d + fj).sqrt() as f32;
        }
        x0 = end.max(x0);
    }
}

/// City-block distance transform into `dst`; see the module docs.
pub fn city_block_into(mask: &Mask, dst: &mut [f32]) -> Result<()> {
    DistanceTransformer::new(Metric::CityBlock).transform(mask, dst)
}

/// Exact Euclidean distance transform into `dst`; see the module docs.
pub fn euclidean_into(mask: &Mask, dst: &mut [f32]) -> Result<()> {
    DistanceTransformer::new(Metric::Euclidean).transform(mask, dst)
}

/// Allocating convenience: the distance transform of `mask` as a new buffer.
pub fn distance_transform(mask: &Mask, metric: Metric) -> Result<Vec<f32>> {
    let mut dst = vec![0.0; mask.data.len()];
    DistanceTransformer::new(metric).transform(mask, &mut dst)?;
    Ok(dst)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Brute force: minimum over all foreground pixels.
    pub(crate) fn reference(mask: &Mask, metric: Metric) -> Vec<f32> {
        let (w, h) = (mask.width, mask.height);
        let fg: Vec<(i64, i64)> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| mask.get(x, y) != 0)
            .map(|(x, y)| (x as i64, y as i64))
            .collect();
        let mut out = Vec::with_capacity(w * h);
        for y in 0..h as i64 {
            for x in 0..w as i64 {
                let d = fg
                    .iter()
                    .map(|&(fx, fy)| {
                        let (dx, dy) = ((fx - x) as f64, (fy - y) as f64);
                        match metric {
                            Metric::CityBlock => dx.abs() + dy.abs(),
                            Metric::Euclidean => (dx * dx + dy * dy).sqrt(),
                        }
                    })
                    .fold(f64::INFINITY, f64::min);
                out.push(if d.is_finite() {
                    d as f32
                } else {
                    empty_distance(w, h)
                });
            }
        }
        out
    }

    /// Random masks of random size and density (including all-empty and all-full).
    pub(crate) fn arbitrary_mask(max_w: usize, max_h: usize) -> impl Strategy<Value = Mask> {
        (1..=max_w, 1..=max_h, 0u32..=100).prop_flat_map(|(w, h, density)| {
            proptest::collection::vec(0u32..100, w * h).prop_map(move |r| Mask {
                width: w,
                height: h,
                data: r.iter().map(|&v| (v < density) as u8).collect(),
            })
        })
    }

    fn assert_close(a: &[f32], b: &[f32]) {
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!((x - y).abs() <= 1e-4 * y.max(1.0), "pixel {i}: {x} vs {y}");
        }
    }

    proptest! {
        #[test]
        fn city_block_matches_brute_force(m in arbitrary_mask(23, 17)) {
            let got = distance_transform(&m, Metric::CityBlock).unwrap();
            prop_assert_eq!(got, reference(&m, Metric::CityBlock));
        }

        #[test]
        fn euclidean_matches_brute_force(m in arbitrary_mask(23, 17)) {
            // Exactly: both take the square root of the same integer.
            let got = distance_transform(&m, Metric::Euclidean).unwrap();
            prop_assert_eq!(got, reference(&m, Metric::Euclidean));
        }

        #[test]
        fn euclidean_of_a_figure_in_a_wide_image_matches_brute_force(
            m in arbitrary_mask(9, 13),
            left in 0usize..40,
            right in 0usize..40,
        ) {
            // Most columns hold no foreground, as around a person in a frame.
            let w = left + m.width + right;
            let mut wide = Mask::new(w, m.height);
            for y in 0..m.height {
                for x in 0..m.width {
                    wide.set(left + x, y, m.get(x, y));
                }
            }
            let got = distance_transform(&wide, Metric::Euclidean).unwrap();
            prop_assert_eq!(got, reference(&wide, Metric::Euclidean));
        }

        #[test]
        fn transformer_reuse_matches_fresh(a in arbitrary_mask(12, 9), b in arbitrary_mask(12, 9)) {
            // Scratch left over from a different-size mask must not leak in.
            for metric in [Metric::CityBlock, Metric::Euclidean] {
                let mut t = DistanceTransformer::new(metric);
                let mut da = vec![0.0; a.data.len()];
                let mut db = vec![0.0; b.data.len()];
                t.transform(&a, &mut da).unwrap();
                t.transform(&b, &mut db).unwrap();
                prop_assert_eq!(db, distance_transform(&b, metric).unwrap());
            }
        }
    }

    #[test]
    fn sparse_large_masks_match_brute_force() {
        // Few foreground pixels far apart exercise long envelopes.
        let mut m = Mask::new(97, 61);
        for &(x, y) in &[(0, 0), (96, 60), (40, 3), (3, 59), (70, 30)] {
            m.set(x, y, 1);
        }
        for metric in [Metric::CityBlock, Metric::Euclidean] {
            assert_close(
                &distance_transform(&m, metric).unwrap(),
                &reference(&m, metric),
            );
        }
    }

    #[test]
    fn empty_mask_gives_documented_constant() {
        let m = Mask::new(8, 5);
        for metric in [Metric::CityBlock, Metric::Euclidean] {
            let d = distance_transform(&m, metric).unwrap();
            assert!(d.iter().all(|&v| v == 13.0), "{metric:?}: {d:?}");
        }
    }

    #[test]
    fn full_mask_is_all_zero() {
        let mut m = Mask::new(9, 4);
        m.data.fill(1);
        for metric in [Metric::CityBlock, Metric::Euclidean] {
            assert!(
                distance_transform(&m, metric)
                    .unwrap()
                    .iter()
                    .all(|&v| v == 0.0)
            );
        }
    }

    #[test]
    fn huge_masks_are_an_error_not_an_overflow() {
        let m = Mask::new(70000, 1);
        let mut d = vec![0.0; 70000];
        assert!(city_block_into(&m, &mut d).is_err());
    }

    #[test]
    fn wrong_buffer_length_is_an_error() {
        let m = Mask::new(4, 4);
        let mut d = vec![0.0; 15];
        assert!(city_block_into(&m, &mut d).is_err());
        assert!(euclidean_into(&m, &mut d).is_err());
    }

    #[test]
    fn agrees_with_imageproc() {
        use image::{GrayImage, Luma};
        use imageproc::distance_transform::{Norm, euclidean_squared_distance_transform};
        let mut rng = crate::rng::stream(7, &[0]);
        let (w, h) = (64, 48);
        let mut m = Mask::new(w, h);
        for v in m.data.iter_mut() {
            *v = rand::Rng::next_u32(&mut rng).is_multiple_of(50) as u8;
        }
        let img = GrayImage::from_fn(w as u32, h as u32, |x, y| {
            Luma([m.get(x as usize, y as usize) * 255])
        });
        let l1 = imageproc::distance_transform::distance_transform(&img, Norm::L1);
        let ours = distance_transform(&m, Metric::CityBlock).unwrap();
        for (o, p) in ours.iter().zip(l1.pixels()) {
            assert_eq!(*o, f32::from(p[0]));
        }
        let l2 = euclidean_squared_distance_transform(&img);
        let ours = distance_transform(&m, Metric::Euclidean).unwrap();
        for (o, p) in ours.iter().zip(l2.pixels()) {
            assert!((f64::from(*o) - p[0].sqrt()).abs() < 1e-4);
        }
    }
}
