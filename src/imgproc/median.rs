//! Box counts over binary masks and the filters built on them: median
//! (majority), dilation and erosion with a square window.
//!
//! On a binary mask the median of a k x k window is 1 exactly when more than
//! half of its k² pixels are 1, so all three filters reduce to counting the
//! foreground pixels in every window. The count uses running column sums
//! (one add and one subtract per pixel per direction), independent of k.
//! Pixels outside the image count as background.

use super::Mask;
use crate::error::{Error, Result};

/// Counts foreground pixels in square windows, keeping its scratch buffers.
#[derive(Debug, Clone, Default)]
pub struct BoxCounter {
    col: Vec<u16>,
    counts: Vec<u16>,
}

/// Largest window side accepted (pixels): counts stay within u16.
pub const MAX_WINDOW: usize = 255;

fn check_window(k: usize) -> Result<()> {
    if k == 0 || k.is_multiple_of(2) || k > MAX_WINDOW {
        return Err(Error::invalid(format!(
            "window size must be odd and in 1..={MAX_WINDOW}, got {k}"
        )));
    }
    Ok(())
}

impl BoxCounter {
    /// A counter with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of foreground pixels in the k x k window centred on each pixel.
    pub fn count(&mut self, mask: &Mask, k: usize) -> Result<&[u16]> {
        check_window(k)?;
        let (w, h) = (mask.width, mask.height);
        let r = k / 2;
        self.col.clear();
        self.col.resize(w, 0);
        self.counts.resize(w * h, 0);
        // Column sums for rows [0, r) prime the window of row 0.
        for y in 0..r.min(h) {
            for (c, &m) in self.col.iter_mut().zip(&mask.data[y * w..(y + 1) * w]) {
                *c += u16::from(m != 0);
            }
        }
        for y in 0..h {
            if y + r < h {
                let row = &mask.data[(y + r) * w..(y + r + 1) * w];
                for (c, &m) in self.col.iter_mut().zip(row) {
                    *c += u16::from(m != 0);
                }
            }
            if y > r {
                let row = &mask.data[(y - r - 1) * w..(y - r) * w];
                for (c, &m) in self.col.iter_mut().zip(row) {
                    *c -= u16::from(m != 0);
                }
            }
            let out = &mut self.counts[y * w..(y + 1) * w];
            let mut s: u16 = self.col[..r.min(w)].iter().sum();
            for (x, o) in out.iter_mut().enumerate() {
                if x + r < w {
                    s += self.col[x + r];
                }
                if x > r {
                    s -= self.col[x - r - 1];
                }
                *o = s;
            }
        }
        Ok(&self.counts[..w * h])
    }

    /// Writes 1 where the window count satisfies `keep`, else 0.
    fn apply(
        &mut self,
        src: &Mask,
        k: usize,
        dst: &mut Mask,
        keep: impl Fn(u16) -> bool,
    ) -> Result<()> {
        same_size(src, dst)?;
        let counts = self.count(src, k)?;
        for (d, &c) in dst.data.iter_mut().zip(counts) {
            *d = u8::from(keep(c));
        }
        Ok(())
    }

    /// Median (majority) filter with a k x k window (k odd).
    pub fn median(&mut self, src: &Mask, k: usize, dst: &mut Mask) -> Result<()> {
        let half = (k * k / 2) as u16;
        self.apply(src, k, dst, |c| c > half)
    }

    /// Dilation with a k x k square.
    pub fn dilate(&mut self, src: &Mask, k: usize, dst: &mut Mask) -> Result<()> {
        self.apply(src, k, dst, |c| c > 0)
    }

    /// Erosion with a k x k square (outside the image counts as background,
    /// so foreground touching the border erodes from there too).
    pub fn erode(&mut self, src: &Mask, k: usize, dst: &mut Mask) -> Result<()> {
        let full = (k * k) as u16;
        self.apply(src, k, dst, |c| c == full)
    }
}

/// Errors unless the two masks have the same size.
pub fn same_size(a: &Mask, b: &Mask) -> Result<()> {
    if a.width != b.width || a.height != b.height || a.data.len() != b.data.len() {
        return Err(Error::invalid(format!(
            "mask sizes differ: {}x{} and {}x{}",
            a.width, a.height, b.width, b.height
        )));
    }
    Ok(())
}

/// Allocating convenience: the median-filtered mask.
pub fn median_filter(mask: &Mask, k: usize) -> Result<Mask> {
    let mut out = Mask::new(mask.width, mask.height);
    BoxCounter::new().median(mask, k, &mut out)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::imgproc::distance::tests::arbitrary_mask;
    use proptest::prelude::*;

    fn brute_count(m: &Mask, k: usize) -> Vec<u16> {
        let r = (k / 2) as i64;
        let mut out = Vec::new();
        for y in 0..m.height as i64 {
            for x in 0..m.width as i64 {
                let mut c = 0;
                for yy in y - r..=y + r {
                    for xx in x - r..=x + r {
                        if xx >= 0 && yy >= 0 && (xx as usize) < m.width && (yy as usize) < m.height
                        {
                            c += u16::from(m.get(xx as usize, yy as usize) != 0);
                        }
                    }
                }
                out.push(c);
            }
        }
        out
    }

    /// Median by sorting every window (outside = 0).
    fn brute_median(m: &Mask, k: usize) -> Mask {
        let r = (k / 2) as i64;
        let mut out = Mask::new(m.width, m.height);
        for y in 0..m.height as i64 {
            for x in 0..m.width as i64 {
                let mut v = Vec::new();
                for yy in y - r..=y + r {
                    for xx in x - r..=x + r {
                        let inside = xx >= 0
                            && yy >= 0
                            && (xx as usize) < m.width
                            && (yy as usize) < m.height;
                        v.push(if inside {
                            m.get(xx as usize, yy as usize)
                        } else {
                            0
                        });
                    }
                }
                v.sort_unstable();
                out.set(x as usize, y as usize, v[v.len() / 2]);
            }
        }
        out
    }

    proptest! {
        #[test]
        fn counts_match_brute_force(m in arbitrary_mask(25, 19), r in 0usize..6) {
            let k = 2 * r + 1;
            prop_assert_eq!(BoxCounter::new().count(&m, k).unwrap().to_vec(), brute_count(&m, k));
        }

        #[test]
        fn median_matches_sorting(m in arbitrary_mask(25, 19), r in 0usize..4) {
            let k = 2 * r + 1;
            prop_assert_eq!(median_filter(&m, k).unwrap(), brute_median(&m, k));
        }

        #[test]
        fn erosion_is_inside_dilation(m in arbitrary_mask(20, 20), r in 0usize..3) {
            let k = 2 * r + 1;
            let mut bc = BoxCounter::new();
            let (mut e, mut d) = (Mask::new(m.width, m.height), Mask::new(m.width, m.height));
            bc.erode(&m, k, &mut e).unwrap();
            bc.dilate(&m, k, &mut d).unwrap();
            for i in 0..m.data.len() {
                prop_assert!(e.data[i] <= m.data[i] && m.data[i] <= d.data[i]);
            }
        }
    }

    #[test]
    fn median_removes_salt_and_pepper() {
        let mut m = Mask::new(30, 30);
        for y in 5..25 {
            for x in 5..25 {
                m.set(x, y, 1);
            }
        }
        let clean = m.clone();
        m.set(1, 1, 1);
        m.set(15, 15, 0);
        let f = median_filter(&m, 3).unwrap();
        assert_eq!((f.get(1, 1), f.get(15, 15)), (0, 1));
        // Only the square's four corners (4 of 9 neighbours set) differ.
        assert_eq!(clean.count() - f.count(), 4);
    }

    #[test]
    fn bad_windows_are_errors() {
        let m = Mask::new(4, 4);
        assert!(median_filter(&m, 0).is_err());
        assert!(median_filter(&m, 4).is_err());
        assert!(median_filter(&m, 257).is_err());
        let mut other = Mask::new(3, 4);
        assert!(BoxCounter::new().median(&m, 3, &mut other).is_err());
    }
}
