//! The picture of a primitive set: for each primitive, its first three latent
//! dimensions in 3-D with every trajectory drawn as a line (start marked
//! with a dot), one panel per primitive.

use super::PrimitiveSet;
use crate::error::Result;
use crate::plot::{FONT_FAMILY, plot_error, setup_fonts, write_rgb_png};
use plotters::prelude::*;
use std::path::Path;

/// Pixel size of one panel.
const PANEL: (u32, u32) = (480, 400);

/// Draws `set` into a PNG at `path` (written to a temporary name, then
/// renamed).
pub fn plot_latent(set: &PrimitiveSet, path: &Path) -> Result<()> {
    setup_fonts()?;
    let n = set.primitives.len().max(1);
    let cols = n.min(4);
    let rows = n.div_ceil(cols);
    let size = (PANEL.0 * cols as u32, PANEL.1 * rows as u32);
    let mut buf = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(path, e))?;
        let panels = root.split_evenly((rows, cols));
        for (p, area) in set.primitives.iter().zip(panels.iter()) {
            let k = p.dims();
            let coord = |i: usize, j: usize| if j < k { p.points()[i * k + j] } else { 0.0 };
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            for i in 0..p.num_points() {
                for j in 0..3 {
                    lo[j] = lo[j].min(coord(i, j));
                    hi[j] = hi[j].max(coord(i, j));
                }
            }
            for j in 0..3 {
                if hi[j] - lo[j] < 1e-9 {
                    lo[j] -= 1.0;
                    hi[j] += 1.0;
                }
            }
            let caption = format!(
                "{} ({} dims, {} trajectories)",
                p.activity(),
                p.dims(),
                p.num_trajectories()
            );
            let mut chart = ChartBuilder::on(area)
                .caption(caption, (FONT_FAMILY, 16))
                .margin(8)
                .build_cartesian_3d(lo[0]..hi[0], lo[1]..hi[1], lo[2]..hi[2])
                .map_err(|e| plot_error(path, e))?;
            chart.with_projection(|mut pb| {
                pb.yaw = 0.6;
                pb.pitch = 0.4;
                pb.scale = 0.85;
                pb.into_matrix()
            });
            chart
                .configure_axes()
                .label_style((FONT_FAMILY, 10))
                .max_light_lines(2)
                .draw()
                .map_err(|e| plot_error(path, e))?;
            let mut start = 0;
            while start < p.num_points() {
                let t = p.trajectory()[start] as usize;
                let len = p.trajectory_len(t);
                let color = Palette99::pick(t).mix(0.8);
                let pts = (start..start + len).map(|i| (coord(i, 0), coord(i, 1), coord(i, 2)));
                chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(1)))
                    .map_err(|e| plot_error(path, e))?;
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (coord(start, 0), coord(start, 1), coord(start, 2)),
                        3,
                        color.filled(),
                    )))
                    .map_err(|e| plot_error(path, e))?;
                start += len;
            }
        }
        root.present().map_err(|e| plot_error(path, e))?;
    }
    write_rgb_png(path, size, buf)
}
