//! Writing and reading joint-position JSON lines.

use crate::error::{Error, Result};
use glam::DVec3;
use std::fmt::Write as _;
use std::io::BufRead;
use std::path::Path;

/// Appends `{"Name": [x, y, z], ...}` for the given joints to `out`.
pub fn push_joints_object(out: &mut String, names: &[String], positions: &[DVec3]) {
    out.push('{');
    for (i, (name, p)) in names.iter().zip(positions).enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        push_json_string(out, name);
        // `{:?}` is the shortest round-trip text and keeps a ".0" on whole numbers.
        let _ = write!(out, ": [{:?}, {:?}, {:?}]", p.x + 0.0, p.y + 0.0, p.z + 0.0);
    }
    out.push('}');
}

/// Appends `s` as a JSON string literal.
pub fn push_json_string(out: &mut String, s: &str) {
    // serde_json's escaping is the reference; strings are short.
    out.push_str(&serde_json::Value::from(s).to_string());
}

/// The `{"frame": i, "joints": {...}}` line of `primtrack fk`, without newline.
pub fn fk_line(frame: usize, names: &[String], positions: &[DVec3]) -> String {
    let mut s = String::with_capacity(64 + names.len() * 48);
    let _ = write!(s, "{{\"frame\": {frame}, \"joints\": ");
    push_joints_object(&mut s, names, positions);
    s.push('}');
    s
}

/// The `{"frame": i, "activity": "...", "joints": {...}}` line of a
/// synthetic sequence's `truth.jsonl`, without newline.
pub fn truth_line(frame: usize, activity: &str, names: &[String], positions: &[DVec3]) -> String {
    let mut s = String::with_capacity(96 + names.len() * 48);
    let _ = write!(s, "{{\"frame\": {frame}, \"activity\": ");
    push_json_string(&mut s, activity);
    s.push_str(", \"joints\": ");
    push_joints_object(&mut s, names, positions);
    s.push('}');
    s
}

/// One line of a joints file, as read back.
#[derive(Debug, Clone, PartialEq)]
pub struct JointsRecord {
    /// The `frame` field.
    pub frame: usize,
    /// The `activity` field, where present and not null.
    pub activity: Option<String>,
    /// Joint names and positions in file order (empty where the line has none).
    pub joints: Vec<(String, DVec3)>,
}

/// Reads a joints JSON-lines file (`fk` output, `truth.jsonl`, `frames.jsonl`).
pub fn read_joints(path: &Path) -> Result<Vec<JointsRecord>> {
    let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut out = Vec::new();
    for (i, line) in std::io::BufReader::new(f).lines().enumerate() {
        let line = line.map_err(|e| Error::io(path, e))?;
        if line.trim().is_empty() {
            continue;
        }
        let bad = |m: String| Error::format(path, format!("line {}: {m}", i + 1));
        let v: serde_json::Value =
            serde_json::from_str(&line).map_err(|e| bad(format!("not JSON: {e}")))?;
        let frame = v
            .get("frame")
            .and_then(|f| f.as_u64())
            .ok_or_else(|| bad("missing \"frame\" number".into()))? as usize;
        let activity = v
            .get("activity")
            .and_then(|a| a.as_str())
            .map(str::to_string);
        let mut joints = Vec::new();
        if let Some(obj) = v.get("joints").and_then(|j| j.as_object()) {
            for (name, p) in obj {
                let xyz: Option<Vec<f64>> = p
                    .as_array()
                    .map(|a| a.iter().filter_map(|x| x.as_f64()).collect());
                match xyz {
                    Some(xyz) if xyz.len() == 3 => {
                        joints.push((name.clone(), DVec3::new(xyz[0], xyz[1], xyz[2])))
                    }
                    _ => return Err(bad(format!("joint \"{name}\" is not [x, y, z]"))),
                }
            }
        }
        out.push(JointsRecord {
            frame,
            activity,
            joints,
        });
    }
    Ok(out)
}

/// One line of the tracker's `frames.jsonl` (without newline):
/// `{"frame": i, "activity": ..., "probabilities": {...}, "progress": {...},
/// "progress_activity": ..., "joints": {...}, "likelihood": ...}`.
/// `joints` is `None` on a frame with no person (the key is left out);
/// non-finite numbers are written as `null`.
#[allow(clippy::too_many_arguments)]
pub fn track_line(
    frame: usize,
    activity: Option<&str>,
    names: &[String],
    probabilities: &[f64],
    progress: &[f64],
    progress_activity: Option<&str>,
    joints: Option<(&[String], &[DVec3])>,
    likelihood: Option<f64>,
) -> String {
    let num = |v: f64| {
        if v.is_finite() {
            format!("{:?}", v + 0.0)
        } else {
            "null".to_string()
        }
    };
    let opt_str = |s: Option<&str>| match s {
        Some(s) => serde_json::Value::from(s).to_string(),
        None => "null".to_string(),
    };
    let map = |values: &[f64]| {
        let mut m = String::from("{");
        for (i, (n, v)) in names.iter().zip(values).enumerate() {
            if i > 0 {
                m.push_str(", ");
            }
            push_json_string(&mut m, n);
            m.push_str(": ");
            m.push_str(&num(*v));
        }
        m.push('}');
        m
    };
    let mut s = String::with_capacity(256 + names.len() * 64);
    let _ = write!(
        s,
        "{{\"frame\": {frame}, \"activity\": {}, \"probabilities\": {}, \"progress\": {}, \"progress_activity\": {}",
        opt_str(activity),
        map(probabilities),
        map(progress),
        opt_str(progress_activity)
    );
    if let Some((jn, jp)) = joints {
        s.push_str(", \"joints\": ");
        push_joints_object(&mut s, jn, jp);
    }
    let _ = write!(
        s,
        ", \"likelihood\": {}}}",
        likelihood.map(num).unwrap_or_else(|| "null".to_string())
    );
    s
}

/// [`track_line`] for a tracked frame: `names` are the primitives' activity
/// names (in the tracker's order), `joint_names` the skeleton's joints.
pub fn track_frame_line(
    t: &crate::tracker::TrackFrame,
    names: &[String],
    joint_names: &[String],
) -> String {
    let name = |k: Option<usize>| k.and_then(|k| names.get(k)).map(String::as_str);
    track_line(
        t.frame,
        name(t.activity.activity),
        names,
        &t.activity.probabilities,
        &t.activity.progress,
        name(t.activity.progress_activity),
        t.person.then_some((joint_names, t.joints.as_slice())),
        t.person.then_some(t.likelihood),
    )
}
