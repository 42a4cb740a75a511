//! Synthetic frames with a known silhouette: a drawn person pasted over a
//! background with camera noise. Used to check the extractor against a known
//! answer and to time it.

use super::{Mask, RgbFrame};
use crate::error::{Error, Result};
use rand_distr::{Distribution, Normal};

/// A person-like silhouette (head, torso, arms, legs) about 80% of the image
/// tall, centred at `cx` (fraction of the width), limbs swung by `phase`
/// (radians).
pub fn person_mask(width: usize, height: usize, cx: f64, phase: f64) -> Mask {
    let mut m = Mask::new(width, height);
    let (wf, hf) = (width as f64, height as f64);
    let s = hf; // body scale follows the image height
    let cx = cx * wf;
    let top = 0.1 * hf;
    let swing = 0.25 * phase.sin();
    // Segments as (x0, y0, x1, y1, half-width), in pixels.
    let hip = (cx, top + 0.5 * s);
    let shoulder = (cx, top + 0.18 * s);
    let limb = |from: (f64, f64), angle: f64, len: f64| {
        (
            from.0 + angle.sin() * len * s,
            from.1 + angle.cos() * len * s,
        )
    };
    let segs = [
        (shoulder, hip, 0.07),
        (hip, limb(hip, swing + 0.1, 0.38), 0.035),
        (hip, limb(hip, -swing - 0.1, 0.38), 0.035),
        (shoulder, limb(shoulder, -swing + 0.35, 0.3), 0.025),
        (shoulder, limb(shoulder, swing - 0.35, 0.3), 0.025),
    ];
    let head = ((cx, top + 0.08 * s), 0.065 * s);
    for y in 0..height {
        for x in 0..width {
            let p = (x as f64 + 0.5, y as f64 + 0.5);
            let mut inside = (p.0 - head.0.0).powi(2) + (p.1 - head.0.1).powi(2) <= head.1 * head.1;
            for &(a, b, r) in &segs {
                inside |= segment_distance(p, a, b) <= r * s;
            }
            m.set(x, y, u8::from(inside));
        }
    }
    m
}

fn segment_distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p.0 - a.0 - t * dx).powi(2) + (p.1 - a.1 - t * dy).powi(2)).sqrt()
}

/// A textured background (smooth gradients with a brick-like pattern).
pub fn textured_background(width: usize, height: usize) -> RgbFrame {
    let mut f = RgbFrame::new(width, height);
    for y in 0..height {
        for x in 0..width {
            let brick = u8::from((x / 16 + y / 8) % 2 == 0) * 12;
            let i = (y * width + x) * 3;
            f.data[i] = (120 + (x * 60 / width.max(1)) as u8).saturating_add(brick);
            f.data[i + 1] = (110 + (y * 50 / height.max(1)) as u8).saturating_add(brick);
            f.data[i + 2] = 100u8.saturating_add(brick);
        }
    }
    f
}

/// `bg` with the person of `mask` painted in (dark trousers, a coloured shirt,
/// skin-toned head, by height), plus Gaussian noise of `noise_sigma` grey
/// levels on every channel from the stream (`seed`, `frame`).
pub fn composite(
    bg: &RgbFrame,
    mask: &Mask,
    noise_sigma: f32,
    seed: u64,
    frame: u64,
) -> Result<RgbFrame> {
    if (bg.width, bg.height) != (mask.width, mask.height) {
        return Err(Error::invalid(format!(
            "mask {}x{} does not match the background {}x{}",
            mask.width, mask.height, bg.width, bg.height
        )));
    }
    let noise = Normal::new(0.0f32, noise_sigma.max(0.0))
        .map_err(|e| Error::invalid(format!("noise sigma {noise_sigma}: {e}")))?;
    let mut rng = crate::rng::stream(seed, &[frame]);
    let mut out = bg.clone();
    let (mut top, mut bottom) = (mask.height, 0);
    for y in 0..mask.height {
        if mask.data[y * mask.width..(y + 1) * mask.width]
            .iter()
            .any(|&v| v != 0)
        {
            top = top.min(y);
            bottom = y;
        }
    }
    let span = (bottom.saturating_sub(top)).max(1) as f64;
    for y in 0..mask.height {
        let t = (y.saturating_sub(top)) as f64 / span;
        let colour: [u8; 3] = if t < 0.15 {
            [205, 160, 130]
        } else if t < 0.5 {
            [40, 70, 170]
        } else {
            [45, 45, 55]
        };
        for x in 0..mask.width {
            if mask.data[y * mask.width + x] != 0 {
                let i = (y * mask.width + x) * 3;
                out.data[i..i + 3].copy_from_slice(&colour);
            }
        }
    }
    for v in out.data.iter_mut() {
        *v = (f32::from(*v) + noise.sample(&mut rng))
            .round()
            .clamp(0.0, 255.0) as u8;
    }
    Ok(out)
}

/// A background and `n` noisy frames (sigma 3) of a person walking across it,
/// with their true masks.
pub fn scene(
    width: usize,
    height: usize,
    n: usize,
    seed: u64,
) -> Result<(RgbFrame, Vec<(RgbFrame, Mask)>)> {
    let bg = textured_background(width, height);
    let mut frames = Vec::with_capacity(n);
    for i in 0..n {
        let t = i as f64 / n.max(1) as f64;
        let m = person_mask(width, height, 0.3 + 0.4 * t, 6.0 * t);
        let f = composite(&bg, &m, 3.0, seed, i as u64)?;
        frames.push((f, m));
    }
    Ok((bg, frames))
}
