//! The Weizmann action clips (real people, real silhouettes) against
//! primitives learned from motion capture: which primitive each clip is
//! taken for, and whether one-hand and two-hand waving are told apart.

use super::metrics::most_frequent;
use crate::body::BodyModel;
use crate::camera::Preset;
use crate::error::{Error, Result};
use crate::imgproc::Mask;
use crate::primitives::PrimitiveSet;
use crate::tracker::{Tracker, TrackerConfig, preset_camera};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The clips' frame rate.
pub const FPS: f64 = 25.0;

/// One clip of `index.json`.
#[derive(Debug, Clone, Deserialize)]
struct Clip {
    file: String,
    action: String,
    person: u32,
    frames: usize,
    frame_size: [usize; 2],
}

/// What the tracker made of one clip.
#[derive(Debug, Clone, Serialize)]
pub struct WeizmannClip {
    /// The clip's file.
    pub file: String,
    /// Its action (`wave1` one-hand wave, `wave2` two-hand wave, `jack`, `bend`).
    pub action: String,
    /// The person (0-5).
    pub person: u32,
    /// Frames in the clip.
    pub frames: usize,
    /// The answer's (motion model, online) most frequent primitive after
    /// the first second (frames answered unknown left out).
    pub recognized: Option<String>,
    /// Its share of those frames.
    pub share: f64,
    /// The online answers after the first second: primitive and share of
    /// frames.
    pub answers: Vec<(String, f64)>,
    /// Share of frames after the first second answered unknown, online.
    pub unknown_share: f64,
    /// The offline answer's most frequent primitive.
    pub recognized_offline: Option<String>,
    /// Share of frames answered unknown offline.
    pub unknown_share_offline: f64,
    /// Method (a)'s most frequent answer.
    pub recognized_a: Option<String>,
    /// Method (b)'s most frequent answer (frames with none left out).
    pub progress_recognized: Option<String>,
    /// `"one"` or `"two"` hands, as the recognized primitive's name says
    /// (`both` for two, `left` or `right` for one).
    pub hands: Option<&'static str>,
    /// Whether that matches the action (waves only).
    pub correct: Option<bool>,
    /// The same for the offline answer.
    pub correct_offline: Option<bool>,
}

fn hands_of(name: &str) -> Option<&'static str> {
    if name.contains("both") {
        Some("two")
    } else if name.contains("left") || name.contains("right") {
        Some("one")
    } else {
        None
    }
}

fn expected_hands(action: &str) -> Option<&'static str> {
    match action {
        "wave1" => Some("one"),
        "wave2" => Some("two"),
        _ => None,
    }
}

/// Frame `k` of a horizontal strip of `w x h` masks.
fn crop(strip: &Mask, k: usize, w: usize, h: usize) -> Mask {
    let mut m = Mask::new(w, h);
    for y in 0..h {
        for x in 0..w {
            m.set(x, y, strip.get(k * w + x, y));
        }
    }
    m
}

/// Tracks every clip of `dir` (`index.json`, `masks/`) with `set`.
pub fn evaluate(
    set: &PrimitiveSet,
    body: &BodyModel,
    dir: &Path,
    cfg: &TrackerConfig,
) -> Result<Vec<WeizmannClip>> {
    let index = dir.join("index.json");
    let text = std::fs::read_to_string(&index).map_err(|e| Error::io(&index, e))?;
    let clips: Vec<Clip> =
        serde_json::from_str(&text).map_err(|e| Error::format(&index, e.to_string()))?;
    let names: Vec<String> = set
        .primitives
        .iter()
        .map(|p| p.activity().to_string())
        .collect();
    crate::parallel::par_map(&clips, |c| {
        let path = dir.join("masks").join(&c.file);
        let strip = Mask::read(&path)?;
        let [w, h] = c.frame_size;
        if w == 0 || h == 0 || strip.height != h || strip.width < w * c.frames {
            return Err(Error::format(
                &path,
                format!(
                    "{}x{} strip does not hold {} frames of {w}x{h}",
                    strip.width, strip.height, c.frames
                ),
            ));
        }
        let camera = preset_camera(set, body, Preset::Front, Default::default(), (w, h))?;
        let mut cfg = cfg.clone();
        cfg.activity.motion.fps = FPS;
        let mut t = Tracker::new(set.clone(), body.clone(), camera, cfg)?;
        let warmup = FPS as usize;
        let mut counts = vec![0usize; names.len()];
        let mut counts_a = vec![0usize; names.len()];
        let mut counts_b = vec![0usize; names.len()];
        let mut unknown = 0usize;
        let mut scored = 0usize;
        for k in 0..c.frames {
            let f = t
                .process(Some(&crop(&strip, k, w, h)))
                .map_err(|e| Error::format(&path, format!("frame {k}: {e}")))?;
            if k < warmup {
                continue;
            }
            scored += 1;
            match f.activity.activity {
                Some(a) => counts[a] += 1,
                None => unknown += f.estimate.is_some() as usize,
            }
            if let Some(a) = f.activity.likelihood_activity {
                counts_a[a] += 1;
            }
            if let Some(b) = f.activity.progress_activity {
                counts_b[b] += 1;
            }
        }
        let mut counts_off = vec![0usize; names.len()];
        let mut unknown_off = 0usize;
        for p in t.offline().iter().skip(warmup) {
            match p.decision() {
                Some(a) => counts_off[a] += 1,
                None => unknown_off += !p.primitives.is_empty() as usize,
            }
        }
        let offline = most_frequent(&counts_off).map(|k| names[k].clone());
        let hands_off = offline.as_deref().and_then(hands_of);
        let best = most_frequent(&counts);
        let recognized = best.map(|k| names[k].clone());
        let hands = recognized.as_deref().and_then(hands_of);
        let expected = expected_hands(&c.action);
        let mut answers: Vec<(String, f64)> = names
            .iter()
            .zip(&counts)
            .filter(|(_, n)| **n > 0)
            .map(|(a, &n)| (a.clone(), n as f64 / scored.max(1) as f64))
            .collect();
        answers.sort_by(|a, b| b.1.total_cmp(&a.1));
        Ok(WeizmannClip {
            file: c.file.clone(),
            action: c.action.clone(),
            person: c.person,
            frames: c.frames,
            share: best.map_or(0.0, |k| counts[k] as f64 / scored.max(1) as f64),
            recognized,
            answers,
            unknown_share: unknown as f64 / scored.max(1) as f64,
            recognized_offline: offline,
            unknown_share_offline: unknown_off as f64 / scored.max(1) as f64,
            recognized_a: most_frequent(&counts_a).map(|k| names[k].clone()),
            progress_recognized: most_frequent(&counts_b).map(|k| names[k].clone()),
            hands,
            correct: expected.map(|e| hands == Some(e)),
            correct_offline: expected.map(|e| hands_off == Some(e)),
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hands_follow_the_names() {
        assert_eq!(hands_of("wave-both-hands"), Some("two"));
        assert_eq!(hands_of("raise-up-left-hand"), Some("one"));
        assert_eq!(hands_of("wave-right-hand"), Some("one"));
        assert_eq!(hands_of("punch"), None);
        assert_eq!(expected_hands("wave2"), Some("two"));
        assert_eq!(expected_hands("jack"), None);
    }

    #[test]
    fn crop_takes_the_kth_frame_of_a_strip() {
        let mut strip = Mask::new(6, 2);
        strip.set(4, 1, 1);
        let m = crop(&strip, 2, 2, 2);
        assert_eq!((m.width, m.height), (2, 2));
        assert_eq!(m.get(0, 1), 1);
        assert_eq!(m.count(), 1);
    }
}
