//! `frames.jsonl` lines held back until their frame's offline joints are
//! known ([`crate::smoothing`]): a few frames later, not at the end, so
//! memory stays flat in the sequence's length.

use super::jsonl::push_joints_object;
use crate::error::Result;
use crate::smoothing::JointSmoother;
use glam::DVec3;
use std::collections::VecDeque;

/// Adds `"joints_offline": {...}` to each frame's line.
#[derive(Debug, Clone)]
pub struct OfflineJointLines {
    smoother: JointSmoother,
    pending: VecDeque<String>,
    joint_names: Vec<String>,
}

impl OfflineJointLines {
    /// Lines of a sequence of `fps` frames a second whose joints are
    /// `joint_names`.
    pub fn new(fps: f64, joint_names: &[String]) -> Result<OfflineJointLines> {
        let smoother = JointSmoother::new(fps)?;
        Ok(OfflineJointLines {
            pending: VecDeque::with_capacity(smoother.radius() + 1),
            smoother,
            joint_names: joint_names.to_vec(),
        })
    }

    /// Takes the next frame's line and joints (`None`: nobody) and gives
    /// back an earlier frame's line, completed, once there is one.
    pub fn push(&mut self, line: String, joints: Option<&[DVec3]>) -> Option<String> {
        self.pending.push_back(line);
        let smoothed = self.smoother.push(joints)?;
        let line = self.pending.pop_front()?;
        Some(self.complete(line, smoothed))
    }

    /// The lines still held, completed, in order.
    pub fn finish(&mut self) -> Vec<String> {
        let smoothed = self.smoother.finish();
        let lines: Vec<String> = self.pending.drain(..).collect();
        lines
            .into_iter()
            .zip(smoothed)
            .map(|(l, s)| self.complete(l, s))
            .collect()
    }

    fn complete(&self, line: String, smoothed: Option<Vec<DVec3>>) -> String {
        match smoothed {
            Some(j) => with_joints_offline(&line, &self.joint_names, &j),
            None => line,
        }
    }
}

/// `line` (a [`super::jsonl::track_line`]) with `"joints_offline": {...}`
/// before its closing brace. A frame with nobody has none, as it has no
/// `joints`: leave its line as it is.
fn with_joints_offline(line: &str, joint_names: &[String], joints: &[DVec3]) -> String {
    let body = line.trim_end();
    let body = body.strip_suffix('}').unwrap_or(body);
    let mut s = String::with_capacity(line.len() + 24 + joint_names.len() * 64);
    s.push_str(body);
    s.push_str(", \"joints_offline\": ");
    push_joints_object(&mut s, joint_names, joints);
    s.push('}');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_line_gets_its_own_frames_average_and_nobody_none() {
        let names = vec!["a".to_string()];
        let mut lines = OfflineJointLines::new(30.0, &names).unwrap();
        let frames: Vec<Option<Vec<DVec3>>> = (0..12)
            .map(|i| (i != 5).then(|| vec![DVec3::new(i as f64, 0.0, 0.0)]))
            .collect();
        let mut out = Vec::new();
        for (i, f) in frames.iter().enumerate() {
            out.extend(lines.push(format!("{{\"frame\": {i}}}"), f.as_deref()));
        }
        out.extend(lines.finish());
        let want = crate::smoothing::smooth_joints(
            &frames
                .iter()
                .map(|f| f.clone().unwrap_or_default())
                .collect::<Vec<_>>(),
            30.0,
        )
        .unwrap();
        assert_eq!(out.len(), frames.len());
        for (i, l) in out.iter().enumerate() {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            assert_eq!(v["frame"], i, "{l}");
            if i == 5 {
                assert!(v.get("joints_offline").is_none(), "{l}");
            } else {
                let x = v["joints_offline"]["a"][0].as_f64().unwrap();
                assert_eq!(x, want[i][0].x, "{l}");
            }
        }
    }
}
