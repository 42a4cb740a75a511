//! The tracker's overlay picture of one frame, as `track --overlay` writes it
//! and the demo animates.

use crate::error::Result;
use crate::imgproc::{Mask, RgbFrame};
use crate::kinematics::forward_kinematics;
use crate::render::Renderer;
use crate::tracker::{Hypothesis, TrackFrame, Tracker, placement::RootChannels};

/// Red added to pixels inside the best pose's silhouette.
const BEST_TINT: u8 = 90;
/// Grey of the observed silhouette on a frame with no person.
const EMPTY_GREY: u8 = 110;

/// Observed silhouette (grey), the best pose's silhouette (red tint) and
/// skeleton, and below, a panel per primitive with its filter's best pose
/// (bright green: the recognized activity's). The picture is the observed
/// size plus a panel row of height `height * panel_width / width`.
pub fn track_overlay(tracker: &Tracker, t: &TrackFrame, observed: &Mask) -> Result<RgbFrame> {
    let cam = tracker.camera();
    let sk = tracker.skeleton();
    let (w, h) = (observed.width, observed.height);
    let n = tracker.primitives().len().max(1);
    let panel_w = (w / n).max(1);
    let panel_h = (h * panel_w / w.max(1)).max(1);
    let mut img = RgbFrame::new(w, h + panel_h);
    let mut renderer = Renderer::new();
    if let Some(e) = &t.estimate {
        let pose = forward_kinematics(sk, &e.channels);
        let best = renderer.render(tracker.body(), &pose, cam)?;
        let top = crate::synth::overlay(observed, sk, &pose, cam);
        img.data[..w * h * 3].copy_from_slice(&top.data);
        for (i, &b) in best.data.iter().enumerate() {
            if b != 0 {
                let px = &mut img.data[i * 3..i * 3 + 3];
                px[0] = px[0].saturating_add(BEST_TINT);
            }
        }
        let root = RootChannels::new(sk, tracker.primitives()[0].provenance().up)?;
        let mut frame = vec![0.0; sk.num_channels()];
        let mut hypothesis = Hypothesis::new();
        for (k, f) in tracker.bank().filters().iter().enumerate() {
            let Some(z) = f.best_point() else { continue };
            tracker.decode(k, z, &mut frame);
            let pose = hypothesis.place_frame(sk, &root, &frame, &e.placement);
            let m = renderer.render(tracker.body(), pose, cam)?;
            let bright = if Some(k) == t.activity.activity {
                255
            } else {
                150
            };
            for y in 0..panel_h {
                for x in 0..panel_w {
                    let sx = x * w / panel_w;
                    let sy = y * h / panel_h;
                    if m.get(sx, sy) != 0 {
                        let i = ((h + y) * w + k * panel_w + x) * 3;
                        img.data[i..i + 3].copy_from_slice(&[bright / 2, bright, bright / 2]);
                    }
                }
            }
        }
    } else {
        for (i, &m) in observed.data.iter().enumerate() {
            let g = if m != 0 { EMPTY_GREY } else { 0 };
            img.data[i * 3..i * 3 + 3].copy_from_slice(&[g, g, g]);
        }
    }
    Ok(img)
}
