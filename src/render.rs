//! Silhouette rendering: body + pose + camera -> binary mask.
//!
//! Each capsule's two axis end points are projected; around each projected
//! point goes a disc of radius `r * f / z`, and the convex hull of the two
//! discs (the discs joined by their outer tangents) is the capsule's 2-D
//! outline, a tapered capsule. That hull is convex, so it meets every image
//! row in one interval: the renderer computes, per row, one span per capsule
//! and fills them. The test module keeps the exact reference, a per-pixel
//! ray-capsule intersection at 4x4 samples per pixel, and checks the two
//! agree on all but a small fraction of the silhouette's pixels.
//!
//! Defined behaviour at the edges: capsule parts behind the camera's near
//! plane are cut away; a camera inside a capsule sees a full mask; a pose
//! with a non-finite position is an error.

use crate::body::{BodyModel, Capsule};
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::imgproc::Mask;
use crate::kinematics::Pose;
use glam::{DVec2, DVec3};

/// Nearest camera-space depth that is drawn (world units).
pub const NEAR: f64 = 1e-3;

/// A capsule in the image: the convex hull of two discs (pixel units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule2 {
    /// Centre of the first disc.
    pub c0: DVec2,
    /// Radius of the first disc.
    pub r0: f64,
    /// Centre of the second disc.
    pub c1: DVec2,
    /// Radius of the second disc.
    pub r1: f64,
}

impl Capsule2 {
    /// Signed distance from `p` to the outline: negative inside, the
    /// Euclidean distance to the shape outside.
    pub fn signed_distance(&self, p: DVec2) -> f64 {
        // Exact distance to a 2-D uneven capsule (Quilez, "sdUnevenCapsule").
        let ba = self.c1 - self.c0;
        let l = ba.length();
        if l <= (self.r0 - self.r1).abs() {
            // One disc contains the other.
            return if self.r0 >= self.r1 {
                (p - self.c0).length() - self.r0
            } else {
                (p - self.c1).length() - self.r1
            };
        }
        let u = ba / l;
        let q = p - self.c0;
        let y = q.dot(u);
        let x = (q.x * u.y - q.y * u.x).abs();
        let a = (self.r0 - self.r1) / l;
        let b = (1.0 - a * a).max(0.0).sqrt();
        let k = DVec2::new(-a, b).dot(DVec2::new(x, y));
        if k < 0.0 {
            return (x * x + y * y).sqrt() - self.r0;
        }
        if k > b * l {
            return (x * x + (y - l) * (y - l)).sqrt() - self.r1;
        }
        x * b + y * a - self.r0
    }
}

/// One horizontal run of pixels `[x0, x1)` in a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Span {
    /// First pixel.
    pub x0: u32,
    /// One past the last pixel.
    pub x1: u32,
}

/// A capsule outline prepared for row queries.
#[derive(Debug, Clone, Copy, Default)]
struct RowShape {
    c0: DVec2,
    r0: f64,
    c1: DVec2,
    r1: f64,
    /// The two outer tangents as `x = a + b * y` for y in [y0, y1]. (The
    /// quadrilateral's other two edges are chords of the discs, so they never
    /// widen a row's interval.)
    edges: [(f64, f64, f64, f64); 2],
    has_quad: bool,
    ymin: f64,
    ymax: f64,
    /// Leftmost x of the shape.
    xmin: f64,
    /// Rightmost x of the shape.
    xmax: f64,
}

impl RowShape {
    #[inline(always)]
    fn new(c: &Capsule2) -> RowShape {
        let mut s = RowShape {
            c0: c.c0,
            r0: c.r0,
            c1: c.c1,
            r1: c.r1,
            ymin: (c.c0.y - c.r0).min(c.c1.y - c.r1),
            ymax: (c.c0.y + c.r0).max(c.c1.y + c.r1),
            xmin: (c.c0.x - c.r0).min(c.c1.x - c.r1),
            xmax: (c.c0.x + c.r0).max(c.c1.x + c.r1),
            ..Default::default()
        };
        let d = c.c1 - c.c0;
        let l = d.length();
        if l > (c.r0 - c.r1).abs() && l > 0.0 {
            let u = d / l;
            let n = DVec2::new(-u.y, u.x);
            let sa = (c.r0 - c.r1) / l;
            let ca = (1.0 - sa * sa).max(0.0).sqrt();
            let t_plus = n * ca + u * sa;
            let t_minus = -n * ca + u * sa;
            let q = [
                c.c0 + t_plus * c.r0,
                c.c1 + t_plus * c.r1,
                c.c1 + t_minus * c.r1,
                c.c0 + t_minus * c.r0,
            ];
            for (i, k) in [0, 2].into_iter().enumerate() {
                let (p, r) = (q[k], q[k + 1]);
                let dy = r.y - p.y;
                let b = if dy.abs() > 1e-12 {
                    (r.x - p.x) / dy
                } else {
                    0.0
                };
                s.edges[i] = (p.x - b * p.y, b, p.y.min(r.y), p.y.max(r.y));
            }
            s.has_quad = true;
        }
        s
    }

    /// The y range `[y0, y1]` where both tangents are present (empty when
    /// `y0 > y1`).
    fn band(&self) -> (f64, f64) {
        if self.has_quad {
            (
                self.edges[0].2.max(self.edges[1].2),
                self.edges[0].3.min(self.edges[1].3),
            )
        } else {
            (1.0, 0.0)
        }
    }

    /// The x interval of the shape on the line `y`, if it meets it.
    #[inline(always)]
    fn interval(&self, y: f64) -> Option<(f64, f64)> {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let mut active = 0;
        if self.has_quad {
            for &(a, b, y0, y1) in &self.edges {
                if y >= y0 && y <= y1 {
                    let x = a + b * y;
                    lo = lower(lo, x);
                    hi = higher(hi, x);
                    active += 1;
                }
            }
        }
        // A line meets the convex outline twice: when both tangents meet
        // it, those are the two points and the discs cannot widen the span.
        if active == 2 {
            return Some((lo, hi));
        }
        self.with_discs(y, lo, hi)
    }

    /// [`RowShape::interval`] on a line `above` the band or below it, for
    /// a shape with a non-empty band: there a tangent meets the line when
    /// the line is below its top (above its bottom), as the band lies
    /// within every tangent's range.
    #[inline(always)]
    fn interval_beside(&self, y: f64, above: bool) -> Option<(f64, f64)> {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for &(a, b, y0, y1) in &self.edges {
            if (above && y >= y0) || (!above && y <= y1) {
                let x = a + b * y;
                lo = lower(lo, x);
                hi = higher(hi, x);
            }
        }
        self.with_discs(y, lo, hi)
    }

    /// `[lo, hi]` widened by the discs' chords on the line `y`, if not empty.
    #[inline(always)]
    fn with_discs(&self, y: f64, mut lo: f64, mut hi: f64) -> Option<(f64, f64)> {
        for (c, r) in [(self.c0, self.r0), (self.c1, self.r1)] {
            let dy = y - c.y;
            let h2 = r * r - dy * dy;
            if h2 >= 0.0 {
                let h = h2.sqrt();
                lo = lower(lo, c.x - h);
                hi = higher(hi, c.x + h);
            }
        }
        (lo <= hi).then_some((lo, hi))
    }
}

/// Renders silhouettes, keeping its scratch buffers between calls.
///
/// After [`Renderer::rasterize`], the projected capsules
/// ([`Renderer::projected`]) and the per-row spans of the silhouette
/// ([`Renderer::row_spans`], sorted and disjoint) stay available until the
/// next call, so a likelihood can score them without a mask.
#[derive(Debug, Clone, Default)]
pub struct Renderer {
    width: usize,
    height: usize,
    capsules: Vec<Capsule>,
    projected: Vec<Capsule2>,
    shapes: Vec<RowShape>,
    /// Indices into `shapes` (the low 32 bits) under their left edges'
    /// pixel (the high 32 bits, ordered), sorted.
    order: Vec<u64>,
    /// `height * stride` spans, row-major; `counts[y]` of row y in use.
    spans: Vec<Span>,
    counts: Vec<u32>,
    stride: usize,
    /// Rows that may hold spans: `[row_lo, row_hi)`.
    row_lo: usize,
    row_hi: usize,
    full: bool,
}

impl Renderer {
    /// A renderer with empty buffers (they grow on first use).
    pub fn new() -> Renderer {
        Renderer::default()
    }

    /// Projects the body in `pose` through `camera` and computes the
    /// silhouette's row spans. Allocates only when the image size or the
    /// number of capsules grows.
    pub fn rasterize(&mut self, body: &BodyModel, pose: &Pose, camera: &Camera) -> Result<()> {
        self.rasterize_rows(body, pose, camera, 1)
    }

    /// [`Renderer::rasterize`] on every `step`-th row only (rows 0, `step`,
    /// `2 step`, ...); the other rows are left without spans. A likelihood
    /// that scans a tall figure every few rows renders only those.
    pub fn rasterize_rows(
        &mut self,
        body: &BodyModel,
        pose: &Pose,
        camera: &Camera,
        step: usize,
    ) -> Result<()> {
        #[cfg(target_arch = "x86_64")]
        if crate::isa::avx2() {
            // SAFETY: this CPU runs AVX2, as just checked.
            return unsafe { self.rasterize_rows_avx2(body, pose, camera, step) };
        }
        self.rasterize_rows_portable(body, pose, camera, step)
    }

    /// [`Renderer::rasterize_rows`] compiled for AVX2 ([`crate::isa`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub(crate) fn rasterize_rows_avx2(
        &mut self,
        body: &BodyModel,
        pose: &Pose,
        camera: &Camera,
        step: usize,
    ) -> Result<()> {
        self.rasterize_rows_portable(body, pose, camera, step)
    }

    /// The body of [`Renderer::rasterize_rows`], inlined into each
    /// compiled copy.
    #[inline(always)]
    pub(crate) fn rasterize_rows_portable(
        &mut self,
        body: &BodyModel,
        pose: &Pose,
        camera: &Camera,
        step: usize,
    ) -> Result<()> {
        if step == 0 {
            return Err(Error::invalid("the renderer's row step must be at least 1"));
        }
        body.capsules_into(pose, &mut self.capsules)?;
        // Any infinite or NaN value makes the probe NaN (so may a finite
        // sum that overflows, which the exact test then clears).
        let probe: f64 = self
            .capsules
            .iter()
            .map(|c| (c.a.x + c.a.y + c.a.z + c.b.x + c.b.y + c.b.z + c.radius) * 0.0)
            .sum();
        if probe.is_nan()
            && let Some(i) = self
                .capsules
                .iter()
                .position(|c| !(c.a.is_finite() && c.b.is_finite() && c.radius.is_finite()))
        {
            return Err(Error::invalid(format!(
                "pose gives capsule {i} a non-finite position"
            )));
        }
        let (w, h) = (camera.width(), camera.height());
        let n = self.capsules.len();
        if self.width != w || self.height != h || self.stride < n {
            self.width = w;
            self.height = h;
            self.stride = self.stride.max(n);
            self.spans.clear();
            self.spans.resize(h * self.stride, Span::default());
            self.counts.clear();
            self.counts.resize(h, 0);
            self.row_lo = 0;
            self.row_hi = h;
        }
        for c in &mut self.counts[self.row_lo..self.row_hi.max(self.row_lo)] {
            *c = 0;
        }
        self.row_lo = h;
        self.row_hi = 0;
        self.full = false;
        self.projected.clear();
        self.shapes.clear();
        let f = (camera.focal().x * camera.focal().y).sqrt();
        for cap in &self.capsules {
            let a = camera.to_camera(cap.a);
            let b = camera.to_camera(cap.b);
            // Every point of the axis lies at least its nearer end's depth
            // from the camera, so a capsule deeper than its radius cannot
            // hold the camera.
            let inside = a.z.min(b.z) <= cap.radius
                && Capsule {
                    a,
                    b,
                    radius: cap.radius,
                }
                .contains(DVec3::ZERO);
            if inside {
                self.full = true;
                break;
            }
            let Some((a, b)) = clip_near(a, b) else {
                continue;
            };
            let project = |p: DVec3| {
                let px = camera.project_camera(p).unwrap_or_default();
                (px, cap.radius * f / p.z)
            };
            let (c0, r0) = project(a);
            let (c1, r1) = project(b);
            let c2 = Capsule2 { c0, r0, c1, r1 };
            self.projected.push(c2);
            self.shapes.push(RowShape::new(&c2));
        }
        if self.full {
            self.projected.clear();
            self.shapes.clear();
            let full = Span {
                x0: 0,
                x1: w as u32,
            };
            for y in (0..h).step_by(step) {
                self.spans[y * self.stride] = full;
                self.counts[y] = 1;
            }
            self.row_lo = 0;
            self.row_hi = h;
            return Ok(());
        }
        // Spans enter each row in the order of their shapes' left edges,
        // so the row's sort in `merge_rows` finds them nearly in order.
        // The order only saves work, so the left edges' pixels do, and
        // integers sort without a branch.
        self.order.clear();
        self.order
            .extend(self.shapes.iter().enumerate().map(|(i, s)| {
                // An `as` cast saturates (and takes NaN to 0); flipping the
                // sign bit orders i32 as u32.
                let x = (s.xmin as i32 as u32) ^ 0x8000_0000;
                (u64::from(x) << 32) | i as u64
            }));
        self.order.sort_unstable();
        let wf = w as f64;
        for &k in &self.order {
            let shape = &self.shapes[k as u32 as usize];
            // Rows whose centre line y + 0.5 meets the shape, [j0, end).
            if shape.ymin.is_nan() || shape.ymax.is_nan() {
                continue;
            }
            let j0 = rows_before(shape.ymin, h);
            let end = rows_through(shape.ymax, h);
            if j0 >= end {
                continue;
            }
            // Rows met by both tangents, [b0, b1): the span comes from them
            // alone. The rows above and below them ask the discs as well.
            let (band0, band1) = shape.band();
            let b0 = rows_before(band0, h).clamp(j0, end);
            let b1 = if band0 <= band1 {
                rows_through(band1, h).clamp(b0, end)
            } else {
                b0
            };
            let rows = Rows {
                first: first_row(j0, step),
                band: (b0, b1),
                end,
                step,
            };
            // A shape a pixel or more inside the image's sides has its span
            // ends inside them (rounding moves a tangent's x by far less
            // than the pixel of margin), so they need no clamping.
            let spans = (&mut self.spans[..], &mut self.counts[..], self.stride);
            if shape.xmin >= 1.0 && shape.xmax <= wf - 1.0 {
                draw_rows::<false>(shape, rows, spans, wf);
            } else {
                draw_rows::<true>(shape, rows, spans, wf);
            }
            self.row_lo = self.row_lo.min(j0);
            self.row_hi = self.row_hi.max(end);
        }
        self.merge_rows();
        Ok(())
    }

    /// Sorts each row's spans and merges overlapping or touching ones.
    #[inline(always)]
    fn merge_rows(&mut self) {
        for j in self.row_lo..self.row_hi {
            let n = self.counts[j] as usize;
            if n < 2 {
                continue;
            }
            let row = &mut self.spans[j * self.stride..j * self.stride + n];
            // Rows hold a handful of spans: insertion sort beats the general sorts.
            for i in 1..n {
                let mut k = i;
                while k > 0 && row[k - 1].x0 > row[k].x0 {
                    row.swap(k - 1, k);
                    k -= 1;
                }
            }
            // Without branches (whether spans touch is data): a span that
            // touches the last merged one widens it, any other starts the
            // next, written at m + 1 <= i, where nothing is left to read.
            let mut m = 0;
            for i in 1..n {
                let s = row[i];
                let last = row[m];
                let joins = s.x0 <= last.x1;
                let next = m + usize::from(!joins);
                let joined = Span {
                    x0: last.x0,
                    x1: last.x1.max(s.x1),
                };
                row[next] = std::hint::select_unpredictable(joins, joined, s);
                m = next;
            }
            self.counts[j] = (m + 1) as u32;
        }
    }

    /// Renders the silhouette into `mask`, which must have the camera's size.
    pub fn render_into(
        &mut self,
        body: &BodyModel,
        pose: &Pose,
        camera: &Camera,
        mask: &mut Mask,
    ) -> Result<()> {
        if mask.width != camera.width()
            || mask.height != camera.height()
            || mask.data.len() != mask.width * mask.height
        {
            return Err(Error::invalid(format!(
                "mask is {}x{}, the camera's image is {}x{}",
                mask.width,
                mask.height,
                camera.width(),
                camera.height()
            )));
        }
        self.rasterize(body, pose, camera)?;
        mask.data.fill(0);
        let w = self.width;
        for j in self.row_lo..self.row_hi {
            for s in self.row_spans(j) {
                mask.data[j * w + s.x0 as usize..j * w + s.x1 as usize].fill(1);
            }
        }
        Ok(())
    }

    /// Allocating form of [`Renderer::render_into`].
    pub fn render(&mut self, body: &BodyModel, pose: &Pose, camera: &Camera) -> Result<Mask> {
        let mut m = Mask::new(camera.width(), camera.height());
        self.render_into(body, pose, camera, &mut m)?;
        Ok(m)
    }

    /// The projected capsules of the last rasterization (empty when the
    /// camera was inside the body).
    pub fn projected(&self) -> &[Capsule2] {
        &self.projected
    }

    /// The world capsules of the last rasterization.
    pub fn capsules(&self) -> &[Capsule] {
        &self.capsules
    }

    /// True when the last rasterization had the camera inside the body (full mask).
    pub fn is_full(&self) -> bool {
        self.full
    }

    /// Rows `[lo, hi)` outside which the last silhouette has no pixel.
    pub fn row_range(&self) -> (usize, usize) {
        (self.row_lo, self.row_hi.max(self.row_lo))
    }

    /// The sorted, disjoint spans of row `y` of the last silhouette.
    pub fn row_spans(&self, y: usize) -> &[Span] {
        if y >= self.height {
            return &[];
        }
        let n = self.counts[y] as usize;
        &self.spans[y * self.stride..y * self.stride + n]
    }

    /// Number of silhouette pixels of the last rasterization (on the rows
    /// it rasterized).
    pub fn area(&self) -> usize {
        (self.row_lo..self.row_hi)
            .flat_map(|j| self.row_spans(j))
            .map(|s| (s.x1 - s.x0) as usize)
            .sum()
    }
}

/// The centre line of row `j` (rows are fewer than 2^32, and a u32
/// converts in one instruction where a usize takes several).
#[inline]
fn row_centre(j: usize) -> f64 {
    f64::from(j as u32) + 0.5
}

/// How many of the rows `0..h` have their centre line above `v`
/// (`j + 0.5 < v`): ceil(v - 0.5) clamped to `0..=h`, by truncation, as
/// baseline x86-64 has no rounding instruction and calls libm for `ceil`.
#[inline]
fn rows_before(v: f64, h: usize) -> usize {
    let x = (v - 0.5).clamp(-1.0, h as f64);
    let t = x as i64;
    (t + i64::from((t as f64) < x)).clamp(0, h as i64) as usize
}

/// How many of the rows `0..h` have their centre line at or above `v`
/// (`j + 0.5 <= v`): floor(v - 0.5) + 1 clamped to `0..=h`.
#[inline]
fn rows_through(v: f64, h: usize) -> usize {
    let x = (v - 0.5).clamp(-1.0, h as f64);
    let t = x as i64;
    (t - i64::from((t as f64) > x) + 1).clamp(0, h as i64) as usize
}

/// The first row at or after `j` that [`Renderer::rasterize_rows`] draws
/// at `step`: the next multiple of `step` (a mask for the usual
/// power-of-two steps rather than a division).
#[inline]
pub(crate) fn first_row(j: usize, step: usize) -> usize {
    if step.is_power_of_two() {
        (j + step - 1) & !(step - 1)
    } else {
        j.next_multiple_of(step)
    }
}

/// Whether [`Renderer::rasterize_rows`] draws row `j` at `step`.
#[inline]
pub(crate) fn is_drawn_row(j: usize, step: usize) -> bool {
    if step.is_power_of_two() {
        j & (step - 1) == 0
    } else {
        j.is_multiple_of(step)
    }
}

/// The rows of one shape that are drawn: from `first` by `step` to `end`,
/// those in `band` met by both tangents.
#[derive(Debug, Clone, Copy)]
struct Rows {
    first: usize,
    band: (usize, usize),
    end: usize,
    step: usize,
}

/// Pushes `shape`'s span on each of its `rows` into `(spans, counts,
/// stride)`; `CLAMP` clamps the span ends to the image's `[0, wf]`.
#[inline(always)]
fn draw_rows<const CLAMP: bool>(
    shape: &RowShape,
    rows: Rows,
    (spans, counts, stride): (&mut [Span], &mut [u32], usize),
    wf: f64,
) {
    let Rows {
        first,
        band: (b0, b1),
        end,
        step,
    } = rows;
    let (e0, e1) = (shape.edges[0], shape.edges[1]);
    let mut push = |j: usize, span| push_span::<CLAMP>(spans, counts, stride, j, span, wf);
    // Row j's centre line, stepped: integers plus a half add exactly.
    let (mut j, mut y) = (first, row_centre(first));
    let dy = f64::from(step as u32);
    // Beside a band, at most one tangent meets a row, and which one only
    // its range's top (above) or bottom (below) tells.
    let beside = b0 < b1;
    let outside = |y, above| match beside {
        true => shape.interval_beside(y, above),
        false => shape.interval(y),
    };
    while j < b0 {
        if let Some(span) = outside(y, true) {
            push(j, span);
        }
        (j, y) = (j + step, y + dy);
    }
    while j < b1 {
        let (xa, xb) = (e0.0 + e0.1 * y, e1.0 + e1.1 * y);
        push(j, (lower(xa, xb), higher(xa, xb)));
        (j, y) = (j + step, y + dy);
    }
    while j < end {
        if let Some(span) = outside(y, false) {
            push(j, span);
        }
        (j, y) = (j + step, y + dy);
    }
}

/// Adds to row `j` the pixels whose centres lie in `[lo, hi]` (pixels),
/// clamped to the image's `[0, wf]` under `CLAMP` (without, both must lie
/// inside it).
#[inline]
fn push_span<const CLAMP: bool>(
    spans: &mut [Span],
    counts: &mut [u32],
    stride: usize,
    j: usize,
    (lo, hi): (f64, f64),
    wf: f64,
) {
    // Pixels i with lo <= i + 0.5 <= hi: from round(lo) to round(hi)
    // exclusive (ties, measure zero, may go either way).
    let (x0, x1) = if CLAMP {
        (round_clamped(lo, wf), round_clamped(hi, wf))
    } else {
        (round_inside(lo), round_inside(hi))
    };
    if x0 < x1 {
        let k = counts[j] as usize;
        spans[j * stride + k] = Span { x0, x1 };
        counts[j] += 1;
    }
}

/// The smaller of `a` and `b`, `a` when `b` is NaN: one minsd, where
/// `f64::min`'s handling of a NaN `a` costs a few more instructions in the
/// renderer's row loop.
#[inline]
fn lower(a: f64, b: f64) -> f64 {
    if b < a { b } else { a }
}

/// The larger of `a` and `b`, `a` when `b` is NaN (see [`lower`]).
#[inline]
fn higher(a: f64, b: f64) -> f64 {
    if b > a { b } else { a }
}

/// `v` rounded to the nearest integer and clamped to `0..=w`, branch-free
/// and without a libm call or a float-to-integer conversion (baseline
/// x86-64 has no rounding instruction).
#[inline]
fn round_clamped(v: f64, w: f64) -> u32 {
    // NaN becomes 0 (higher keeps its first operand then).
    round_inside(lower(w, higher(0.0, v)))
}

/// `v`, which lies in `0..=w` for some `w < 2^31`, rounded to the nearest
/// integer: adding 1.5 * 2^52 leaves the rounded integer in the low bits
/// of the sum's mantissa.
#[inline]
fn round_inside(v: f64) -> u32 {
    const MAGIC: f64 = 6_755_399_441_055_744.0;
    (v + MAGIC).to_bits() as u32
}

/// Cuts the part of segment `a`-`b` (camera coordinates) in front of the
/// near plane; `None` when none is.
fn clip_near(a: DVec3, b: DVec3) -> Option<(DVec3, DVec3)> {
    match (a.z >= NEAR, b.z >= NEAR) {
        (true, true) => Some((a, b)),
        (false, false) => None,
        (ain, _) => {
            let t = (NEAR - a.z) / (b.z - a.z);
            let p = a + (b - a) * t;
            let p = DVec3::new(p.x, p.y, NEAR);
            Some(if ain { (a, p) } else { (p, b) })
        }
    }
}

/// The exact reference renderer and the comparison with it.
#[cfg(test)]
#[path = "render_tests.rs"]
pub(crate) mod tests;
