//! The activity plot of a tracked sequence: each primitive's probability
//! (recognition method (a)) over time, one line per primitive, with the
//! ground truth, when known, as a coloured band along the top.

use crate::error::Result;
use crate::plot::{FONT_FAMILY, plot_error, setup_fonts, write_rgb_png};
use plotters::prelude::*;
use std::path::Path;

/// Picture size (pixels).
const SIZE: (u32, u32) = (960, 420);

/// Draws the plot into a PNG at `path` (atomically). `probabilities[f]` holds
/// one value per name (empty for a frame with no person); `truth[f]`, where
/// given, the index of the true activity in `names` (`None`: unknown or
/// no person); `frame_rate` in frames per second.
pub fn plot_activity(
    path: &Path,
    names: &[String],
    probabilities: &[Vec<f64>],
    truth: Option<&[Option<usize>]>,
    frame_rate: f64,
) -> Result<()> {
    setup_fonts()?;
    let frames = probabilities.len().max(1);
    let t_end = frames as f64 / frame_rate.max(1e-9);
    let mut buf = vec![0u8; SIZE.0 as usize * SIZE.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(path, e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "activity probabilities (band: ground truth)",
                (FONT_FAMILY, 18),
            )
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(48)
            .right_y_label_area_size(0)
            .build_cartesian_2d(0.0..t_end, 0.0..1.12)
            .map_err(|e| plot_error(path, e))?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("probability")
            .label_style((FONT_FAMILY, 12))
            .draw()
            .map_err(|e| plot_error(path, e))?;
        let t = |f: usize| f as f64 / frame_rate.max(1e-9);
        if let Some(truth) = truth {
            for (f, k) in truth.iter().enumerate() {
                if let Some(k) = k {
                    let c = Palette99::pick(*k).filled();
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(t(f), 1.04), (t(f + 1), 1.1)],
                            c,
                        )))
                        .map_err(|e| plot_error(path, e))?;
                }
            }
        }
        for (k, name) in names.iter().enumerate() {
            let color = Palette99::pick(k).to_rgba();
            // Frames with no person break the line.
            let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for (f, p) in probabilities.iter().enumerate() {
                match p.get(k) {
                    Some(&v) if v.is_finite() => {
                        if let Some(r) = runs.last_mut() {
                            r.push((t(f), v));
                        }
                    }
                    _ => runs.push(Vec::new()),
                }
            }
            let mut first = true;
            for r in runs.into_iter().filter(|r| !r.is_empty()) {
                let s = chart
                    .draw_series(LineSeries::new(r, color.stroke_width(2)))
                    .map_err(|e| plot_error(path, e))?;
                if first {
                    s.label(name.as_str()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
                    });
                    first = false;
                }
            }
        }
        chart
            .configure_series_labels()
            .label_font((FONT_FAMILY, 12))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| plot_error(path, e))?;
        root.present().map_err(|e| plot_error(path, e))?;
    }
    write_rgb_png(path, SIZE, buf)
}
