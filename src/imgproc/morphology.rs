//! Mask clean-up beyond the median: opening, closing, hole filling and
//! keeping the largest connected component.

use super::Mask;
use super::median::BoxCounter;
use crate::error::Result;

/// Scratch for the clean-up operations, reused between frames.
#[derive(Debug, Clone)]
pub struct Morphology {
    counter: BoxCounter,
    tmp: Mask,
    stack: Vec<usize>,
    /// Foreground runs of the last labelling, in raster order: (row, first
    /// column, one past the last).
    runs: Vec<(u32, u32, u32)>,
    /// Union-find parent of each run; a root is its component's first run.
    parent: Vec<u32>,
    /// Pixels of the component each root run leads.
    sizes: Vec<usize>,
}

impl Default for Morphology {
    fn default() -> Self {
        Morphology {
            counter: BoxCounter::new(),
            tmp: Mask::new(0, 0),
            stack: Vec::new(),
            runs: Vec::new(),
            parent: Vec::new(),
            sizes: Vec::new(),
        }
    }
}

impl Morphology {
    /// Empty scratch.
    pub fn new() -> Self {
        Self::default()
    }

    fn tmp_for(&mut self, m: &Mask) {
        self.tmp.width = m.width;
        self.tmp.height = m.height;
        self.tmp.data.resize(m.data.len(), 0);
    }

    /// Opening (erosion then dilation) with a k x k square, in place: removes
    /// specks smaller than the square.
    pub fn open(&mut self, mask: &mut Mask, k: usize) -> Result<()> {
        self.tmp_for(mask);
        self.counter.erode(mask, k, &mut self.tmp)?;
        self.counter.dilate(&self.tmp, k, mask)
    }

    /// Closing (dilation then erosion) with a k x k square, in place: bridges
    /// gaps narrower than the square.
    pub fn close(&mut self, mask: &mut Mask, k: usize) -> Result<()> {
        self.tmp_for(mask);
        self.counter.dilate(mask, k, &mut self.tmp)?;
        // Outside the image counts as background, so the erosion alone would
        // shave foreground at the border; closing never removes pixels, so the
        // original ones are kept.
        let full = (k * k) as u16;
        let counts = self.counter.count(&self.tmp, k)?;
        for (m, &c) in mask.data.iter_mut().zip(counts) {
            *m = u8::from(c == full || *m != 0);
        }
        Ok(())
    }

    /// Sets every background region not 4-connected to the image border to
    /// foreground (fills the holes in the silhouette).
    pub fn fill_holes(&mut self, mask: &mut Mask) -> Result<()> {
        let (w, h) = (mask.width, mask.height);
        // Everything outside the foreground's bounding box reaches the border
        // along its row or column, so the flood runs only inside the box grown
        // by one pixel (clipped to the image), seeded from that box's edge.
        let Some((x0, x1, y0, y1)) = bounding_box(mask) else {
            return Ok(());
        };
        let (x0, y0) = (x0.saturating_sub(1), y0.saturating_sub(1));
        let (x1, y1) = ((x1 + 1).min(w - 1), (y1 + 1).min(h - 1));
        // 0 = background not yet reached, 1 = foreground, 2 = outside reached.
        self.tmp_for(mask);
        for y in y0..=y1 {
            for x in x0..=x1 {
                self.tmp.data[y * w + x] = u8::from(mask.data[y * w + x] != 0);
            }
        }
        self.stack.clear();
        for x in x0..=x1 {
            self.stack.push(y0 * w + x);
            self.stack.push(y1 * w + x);
        }
        for y in y0..=y1 {
            self.stack.push(y * w + x0);
            self.stack.push(y * w + x1);
        }
        while let Some(i) = self.stack.pop() {
            if self.tmp.data[i] != 0 {
                continue;
            }
            self.tmp.data[i] = 2;
            let (x, y) = (i % w, i / w);
            if x > x0 {
                self.stack.push(i - 1);
            }
            if x < x1 {
                self.stack.push(i + 1);
            }
            if y > y0 {
                self.stack.push(i - w);
            }
            if y < y1 {
                self.stack.push(i + w);
            }
        }
        for y in y0..=y1 {
            for x in x0..=x1 {
                let i = y * w + x;
                mask.data[i] = u8::from(self.tmp.data[i] != 2);
            }
        }
        Ok(())
    }

    /// Keeps only the largest 8-connected foreground component (ties: the
    /// first in row-major order). Returns its size in pixels.
    pub fn keep_largest_component(&mut self, mask: &mut Mask) -> Result<usize> {
        let Some((root, size)) = self.largest(mask) else {
            return Ok(0);
        };
        mask.data.fill(0);
        self.paint(root, mask);
        Ok(size)
    }

    /// The largest 8-connected foreground component (ties: the first in
    /// row-major order) as a mask of its own, when some foreground lies
    /// apart from it; `None` when `mask` is one component or empty.
    pub fn largest_apart(&mut self, mask: &Mask) -> Option<Mask> {
        let (root, size) = self.largest(mask)?;
        let all: usize = self
            .runs
            .iter()
            .map(|&(_, x0, x1)| (x1 - x0) as usize)
            .sum();
        (size < all).then(|| {
            let mut out = Mask::new(mask.width, mask.height);
            self.paint(root, &mut out);
            out
        })
    }

    /// Sets the pixels of the last labelling's component `root` in `out`.
    fn paint(&mut self, root: u32, out: &mut Mask) {
        let w = out.width;
        for i in 0..self.runs.len() {
            if self.find(i as u32) == root {
                let (y, x0, x1) = self.runs[i];
                let row = y as usize * w;
                out.data[row + x0 as usize..row + x1 as usize].fill(1);
            }
        }
    }

    /// Labels the components by their runs: each row's runs join the
    /// previous row's that they touch, diagonals included. Returns the
    /// largest component's root run and size.
    fn largest(&mut self, mask: &Mask) -> Option<(u32, usize)> {
        let w = mask.width;
        self.runs.clear();
        self.parent.clear();
        let mut prev = 0..0;
        for (y, row) in mask.data.chunks_exact(w.max(1)).enumerate() {
            let start = self.runs.len();
            let mut x = 0;
            while let Some(a) = row[x..].iter().position(|&v| v != 0) {
                let x0 = x + a;
                let x1 = row[x0..].iter().position(|&v| v == 0).map_or(w, |b| x0 + b);
                let r = self.runs.len() as u32;
                self.runs.push((y as u32, x0 as u32, x1 as u32));
                self.parent.push(r);
                // Runs of the row above that overlap [x0 - 1, x1 + 1).
                for p in prev.clone() {
                    let (_, a0, a1) = self.runs[p];
                    if (a0 as usize) <= x1 && (a1 as usize) >= x0 {
                        self.union(p as u32, r);
                    }
                }
                x = x1;
                if x >= w {
                    break;
                }
            }
            prev = start..self.runs.len();
        }
        self.sizes.clear();
        self.sizes.resize(self.runs.len(), 0);
        for i in 0..self.runs.len() {
            let (_, x0, x1) = self.runs[i];
            let root = self.find(i as u32);
            self.sizes[root as usize] += (x1 - x0) as usize;
        }
        // Roots are their components' first runs, so the first largest in
        // index order is the first in row-major order.
        self.sizes
            .iter()
            .enumerate()
            .fold(None, |best: Option<(u32, usize)>, (i, &s)| {
                (s > best.map_or(0, |b| b.1))
                    .then_some((i as u32, s))
                    .or(best)
            })
    }

    fn find(&mut self, mut i: u32) -> u32 {
        while self.parent[i as usize] != i {
            let up = self.parent[self.parent[i as usize] as usize];
            self.parent[i as usize] = up;
            i = up;
        }
        i
    }

    /// Joins two runs' components under the earlier root.
    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        self.parent[hi as usize] = lo;
    }
}

/// The smallest rectangle (x0, x1, y0, y1), inclusive, holding every
/// foreground pixel; None for an empty mask.
pub fn bounding_box(mask: &Mask) -> Option<(usize, usize, usize, usize)> {
    let w = mask.width;
    let mut bb: Option<(usize, usize, usize, usize)> = None;
    for (y, row) in mask.data.chunks_exact(w.max(1)).enumerate() {
        let (Some(first), Some(last)) = (
            row.iter().position(|&v| v != 0),
            row.iter().rposition(|&v| v != 0),
        ) else {
            continue;
        };
        bb = Some(match bb {
            None => (first, last, y, y),
            Some((x0, x1, y0, _)) => (x0.min(first), x1.max(last), y0, y),
        });
    }
    bb
}

/// Nearest-neighbour resize of `src` into `dst` (given its new size): each
/// output pixel takes the source pixel under its centre.
pub fn resize_nearest(src: &Mask, width: usize, height: usize, dst: &mut Mask) -> Result<()> {
    super::check_size(width, height)?;
    dst.width = width;
    dst.height = height;
    dst.data.resize(width * height, 0);
    if src.width == 0 || src.height == 0 {
        dst.data.fill(0);
        return Ok(());
    }
    for y in 0..height {
        let sy = ((2 * y + 1) * src.height / (2 * height)).min(src.height - 1);
        let srow = &src.data[sy * src.width..(sy + 1) * src.width];
        for (x, d) in dst.data[y * width..(y + 1) * width].iter_mut().enumerate() {
            let sx = ((2 * x + 1) * src.width / (2 * width)).min(src.width - 1);
            *d = srow[sx];
        }
    }
    Ok(())
}

/// A copy of `frame` with the outline of `mask` (foreground pixels with a
/// background 4-neighbour) drawn in `colour`.
pub fn draw_outline(
    frame: &super::RgbFrame,
    mask: &Mask,
    colour: [u8; 3],
) -> Result<super::RgbFrame> {
    if (frame.width, frame.height) != (mask.width, mask.height) {
        return Err(crate::Error::invalid(format!(
            "mask {}x{} does not match the frame {}x{}",
            mask.width, mask.height, frame.width, frame.height
        )));
    }
    let (w, h) = (mask.width, mask.height);
    let mut out = frame.clone();
    for y in 0..h {
        for x in 0..w {
            if mask.get(x, y) == 0 {
                continue;
            }
            let edge = x == 0
                || y == 0
                || x + 1 == w
                || y + 1 == h
                || mask.get(x - 1, y) == 0
                || mask.get(x + 1, y) == 0
                || mask.get(x, y - 1) == 0
                || mask.get(x, y + 1) == 0;
            if edge {
                out.data[(y * w + x) * 3..(y * w + x) * 3 + 3].copy_from_slice(&colour);
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::imgproc::distance::tests::arbitrary_mask;
    use proptest::prelude::*;

    /// Component sizes by repeated flood fill over a label-free copy, brute force.
    fn brute_components(m: &Mask) -> Vec<Vec<usize>> {
        let (w, h) = (m.width as i64, m.height as i64);
        let mut seen = vec![false; m.data.len()];
        let mut comps = Vec::new();
        for s in 0..m.data.len() {
            if m.data[s] == 0 || seen[s] {
                continue;
            }
            let mut comp = vec![s];
            seen[s] = true;
            let mut k = 0;
            while k < comp.len() {
                let i = comp[k] as i64;
                k += 1;
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let (x, y) = (i % w + dx, i / w + dy);
                        if x >= 0 && y >= 0 && x < w && y < h {
                            let j = (y * w + x) as usize;
                            if m.data[j] != 0 && !seen[j] {
                                seen[j] = true;
                                comp.push(j);
                            }
                        }
                    }
                }
            }
            comps.push(comp);
        }
        comps
    }

    /// Hole filling by a flood from every border pixel of the whole image.
    fn fill_holes_reference(mask: &Mask) -> Mask {
        let (w, h) = (mask.width, mask.height);
        let mut reached = vec![false; w * h];
        let mut stack: Vec<usize> = (0..w).flat_map(|x| [x, (h - 1) * w + x]).collect();
        stack.extend((0..h).flat_map(|y| [y * w, y * w + w - 1]));
        while let Some(i) = stack.pop() {
            if mask.data[i] != 0 || reached[i] {
                continue;
            }
            reached[i] = true;
            let (x, y) = (i % w, i / w);
            if x > 0 {
                stack.push(i - 1);
            }
            if x + 1 < w {
                stack.push(i + 1);
            }
            if y > 0 {
                stack.push(i - w);
            }
            if y + 1 < h {
                stack.push(i + w);
            }
        }
        Mask {
            width: w,
            height: h,
            data: reached.iter().map(|&r| u8::from(!r)).collect(),
        }
    }

    proptest! {
        #[test]
        fn largest_component_matches_brute_force(m in arbitrary_mask(20, 16)) {
            let comps = brute_components(&m);
            let mut want = Mask::new(m.width, m.height);
            let mut best: Option<&Vec<usize>> = None;
            for c in &comps {
                if best.is_none_or(|b| c.len() > b.len()) {
                    best = Some(c);
                }
            }
            if let Some(b) = best {
                for &i in b {
                    want.data[i] = 1;
                }
            }
            let mut morph = Morphology::new();
            let apart = morph.largest_apart(&m);
            let mut got = m.clone();
            let n = morph.keep_largest_component(&mut got).unwrap();
            prop_assert_eq!(n, best.map_or(0, |b| b.len()));
            prop_assert_eq!(&got, &want);
            prop_assert_eq!(apart, (comps.len() > 1).then_some(want));
        }

        #[test]
        fn filled_mask_has_no_holes_and_keeps_foreground(m in arbitrary_mask(20, 16)) {
            let mut f = m.clone();
            let mut morph = Morphology::new();
            morph.fill_holes(&mut f).unwrap();
            prop_assert_eq!(&f, &fill_holes_reference(&m));
            for i in 0..m.data.len() {
                prop_assert!(f.data[i] >= m.data[i]);
            }
            // Every remaining background pixel reaches the border: the
            // complement's components (4-connected) all touch it. Filling twice
            // changes nothing.
            let mut g = f.clone();
            morph.fill_holes(&mut g).unwrap();
            prop_assert_eq!(&g, &f);
        }

        #[test]
        fn opening_shrinks_closing_grows(m in arbitrary_mask(20, 16)) {
            let mut morph = Morphology::new();
            let (mut o, mut c) = (m.clone(), m.clone());
            morph.open(&mut o, 3).unwrap();
            morph.close(&mut c, 3).unwrap();
            for i in 0..m.data.len() {
                prop_assert!(o.data[i] <= m.data[i]);
            }
            for i in 0..m.data.len() {
                prop_assert!(c.data[i] >= m.data[i]);
            }
        }
    }

    #[test]
    fn resize_and_outline() {
        let mut m = Mask::new(4, 2);
        m.set(3, 1, 1);
        let mut big = Mask::new(1, 1);
        resize_nearest(&m, 8, 4, &mut big).unwrap();
        assert_eq!(big.count(), 4);
        assert_eq!(big.get(7, 3), 1);
        let mut back = Mask::new(1, 1);
        resize_nearest(&big, 4, 2, &mut back).unwrap();
        assert_eq!(back, m);
        let mut sq = Mask::new(5, 5);
        for y in 1..4 {
            for x in 1..4 {
                sq.set(x, y, 1);
            }
        }
        let o = draw_outline(&super::super::RgbFrame::new(5, 5), &sq, [255, 0, 0]).unwrap();
        let red = o.data.chunks(3).filter(|p| p[0] == 255).count();
        assert_eq!(red, 8);
    }

    #[test]
    fn ring_hole_is_filled() {
        let mut m = Mask::new(9, 9);
        for i in 2..7 {
            m.set(i, 2, 1);
            m.set(i, 6, 1);
            m.set(2, i, 1);
            m.set(6, i, 1);
        }
        Morphology::new().fill_holes(&mut m).unwrap();
        assert_eq!(m.count(), 25);
    }
}
