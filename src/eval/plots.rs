//! The evaluation's pictures: the oracle's path in its primitive's first
//! two latent dimensions and its progress over time, and tracking error
//! against the number of particles.

use super::report::EvalReport;
use crate::error::Result;
use crate::plot::{FONT_FAMILY, plot_error, setup_fonts, write_rgb_png};
use crate::primitives::PrimitiveSet;
use plotters::prelude::*;
use std::path::Path;

/// Pixel size of one panel.
const PANEL: (u32, u32) = (420, 360);
/// Most takes drawn in the oracle path figure.
const MAX_PANELS: usize = 12;

/// Draws every plot the report has data for into `dir`; returns their file
/// names.
pub fn draw(report: &EvalReport, set: &PrimitiveSet, dir: &Path) -> Result<Vec<String>> {
    setup_fonts()?;
    let mut out = Vec::new();
    if let Some(o) = &report.oracle
        && !o.tests.is_empty()
    {
        oracle_paths(report, set, &dir.join("oracle_path.png"))?;
        out.push("oracle_path.png".to_string());
        oracle_progress(report, &dir.join("oracle_progress.png"))?;
        out.push("oracle_progress.png".to_string());
    }
    if report.particles.len() > 1 {
        particles(report, &dir.join("particles.png"))?;
        out.push("particles.png".to_string());
    }
    Ok(out)
}

fn oracle_paths(report: &EvalReport, set: &PrimitiveSet, path: &Path) -> Result<()> {
    let Some(o) = &report.oracle else {
        return Ok(());
    };
    let tests: Vec<_> = o.tests.iter().take(MAX_PANELS).collect();
    let cols = tests.len().min(3);
    let rows = tests.len().div_ceil(cols);
    let size = (PANEL.0 * cols as u32, PANEL.1 * rows as u32);
    let mut buf = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(path, e))?;
        for (t, area) in tests.iter().zip(root.split_evenly((rows, cols)).iter()) {
            let p = &set.primitives[t.primitive];
            let k = p.dims();
            let c = |i: usize, j: usize| if j < k { p.points()[i * k + j] } else { 0.0 };
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for i in 0..p.num_points() {
                for j in 0..2 {
                    lo[j] = lo[j].min(c(i, j));
                    hi[j] = hi[j].max(c(i, j));
                }
            }
            for j in 0..2 {
                let pad = 0.05 * (hi[j] - lo[j]).max(1e-6);
                lo[j] -= pad;
                hi[j] += pad;
            }
            let name = Path::new(&t.file)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let mut chart = ChartBuilder::on(area)
                .caption(name, (FONT_FAMILY, 14))
                .margin(6)
                .x_label_area_size(24)
                .y_label_area_size(36)
                .build_cartesian_2d(lo[0]..hi[0], lo[1]..hi[1])
                .map_err(|e| plot_error(path, e))?;
            chart
                .configure_mesh()
                .x_desc("latent 1")
                .y_desc("latent 2")
                .label_style((FONT_FAMILY, 10))
                .max_light_lines(1)
                .draw()
                .map_err(|e| plot_error(path, e))?;
            let mut start = 0;
            while start < p.num_points() {
                let len = p.trajectory_len(p.trajectory()[start] as usize);
                chart
                    .draw_series(LineSeries::new(
                        (start..start + len).map(|i| (c(i, 0), c(i, 1))),
                        RGBColor(180, 180, 180).stroke_width(1),
                    ))
                    .map_err(|e| plot_error(path, e))?;
                start += len;
            }
            // One series per segment: plotters joins the segments of a thick
            // line with miters, which a path that doubles back (as the
            // oracle's does) sends across the picture.
            let pts: Vec<(f64, f64)> = t.points.iter().map(|&i| (c(i, 0), c(i, 1))).collect();
            for w in pts.windows(2).filter(|w| w[0] != w[1]) {
                chart
                    .draw_series(LineSeries::new([w[0], w[1]], RED.stroke_width(2)))
                    .map_err(|e| plot_error(path, e))?;
            }
            if let Some(&first) = pts.first() {
                chart
                    .draw_series(std::iter::once(Circle::new(first, 4, BLUE.filled())))
                    .map_err(|e| plot_error(path, e))?;
            }
        }
        root.present().map_err(|e| plot_error(path, e))?;
    }
    write_rgb_png(path, size, buf)
}

fn oracle_progress(report: &EvalReport, path: &Path) -> Result<()> {
    let Some(o) = &report.oracle else {
        return Ok(());
    };
    let tests: Vec<_> = o.tests.iter().take(MAX_PANELS).collect();
    let cols = tests.len().min(3);
    let rows = tests.len().div_ceil(cols);
    let panel = (PANEL.0, PANEL.1 * 2 / 3);
    let size = (panel.0 * cols as u32, panel.1 * rows as u32);
    let mut buf = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(path, e))?;
        for (t, area) in tests.iter().zip(root.split_evenly((rows, cols)).iter()) {
            let name = Path::new(&t.file)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let n = t.progress.len().max(2);
            let mut chart = ChartBuilder::on(area)
                .caption(format!("{name}: oracle progress"), (FONT_FAMILY, 13))
                .margin(6)
                .x_label_area_size(24)
                .y_label_area_size(32)
                .build_cartesian_2d(0..n, 0.0..1.0)
                .map_err(|e| plot_error(path, e))?;
            chart
                .configure_mesh()
                .x_desc("frame")
                .label_style((FONT_FAMILY, 10))
                .max_light_lines(1)
                .draw()
                .map_err(|e| plot_error(path, e))?;
            chart
                .draw_series(LineSeries::new(
                    t.progress.iter().copied().enumerate(),
                    BLUE.stroke_width(1),
                ))
                .map_err(|e| plot_error(path, e))?;
        }
        root.present().map_err(|e| plot_error(path, e))?;
    }
    write_rgb_png(path, size, buf)
}

fn particles(report: &EvalReport, path: &Path) -> Result<()> {
    let rows = &report.particles;
    let size = (900u32, 380u32);
    let xs: Vec<f64> = rows
        .iter()
        .map(|r| (r.particles.max(1) as f64).log10())
        .collect();
    let (x0, x1) = (
        xs.iter().copied().fold(f64::INFINITY, f64::min) - 0.1,
        xs.iter().copied().fold(f64::NEG_INFINITY, f64::max) + 0.1,
    );
    let oracle = report.oracle.as_ref().map(|o| o.joint_cm);
    let mut buf = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(path, e))?;
        let panels = root.split_evenly((1, 2));
        let series: [(&str, Vec<f64>, Option<f64>); 2] = [
            (
                "joint error (cm)",
                rows.iter().map(|r| r.joint_cm).collect(),
                oracle,
            ),
            (
                "latent distance to the oracle",
                rows.iter().map(|r| r.latent_distance).collect(),
                None,
            ),
        ];
        for (area, (title, ys, line)) in panels.iter().zip(series) {
            let finite = ys.iter().copied().chain(line).filter(|y| y.is_finite());
            let top = finite.fold(0.0f64, f64::max) * 1.1 + 1e-9;
            let mut chart = ChartBuilder::on(area)
                .caption(title, (FONT_FAMILY, 15))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(44)
                .build_cartesian_2d(x0..x1, 0.0..top)
                .map_err(|e| plot_error(path, e))?;
            chart
                .configure_mesh()
                .x_desc("particles per primitive")
                .x_label_formatter(&|x| format!("{:.0}", 10f64.powf(*x)))
                .label_style((FONT_FAMILY, 11))
                .draw()
                .map_err(|e| plot_error(path, e))?;
            let pts: Vec<(f64, f64)> = xs.iter().copied().zip(ys).collect();
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), BLUE.stroke_width(2)))
                .map_err(|e| plot_error(path, e))?;
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 4, BLUE.filled())))
                .map_err(|e| plot_error(path, e))?;
            if let Some(y) = line {
                chart
                    .draw_series(LineSeries::new([(x0, y), (x1, y)], RED.stroke_width(1)))
                    .map_err(|e| plot_error(path, e))?
                    .label("oracle")
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], RED));
                chart
                    .configure_series_labels()
                    .label_font((FONT_FAMILY, 10))
                    .border_style(BLACK)
                    .draw()
                    .map_err(|e| plot_error(path, e))?;
            }
        }
        root.present().map_err(|e| plot_error(path, e))?;
    }
    write_rgb_png(path, size, buf)
}
