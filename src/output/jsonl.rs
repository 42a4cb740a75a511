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

/// The activity of each line of a joints JSON-lines file (`truth.jsonl`) as
/// an index into `names`; `None` where a line has none or one not in
/// `names`.
pub fn read_activities(path: &Path, names: &[String]) -> Result<Vec<Option<usize>>> {
    Ok(read_joints(path)?
        .iter()
        .map(|r| {
            r.activity
                .as_ref()
                .and_then(|a| names.iter().position(|n| n == a))
        })
        .collect())
}

/// Version of the layout of `frames.jsonl`, recorded in `run.json`: 1 was
/// pose, method (a) and method (b); 2 added `unknown`, the motion model's
/// answer as `activity`, `likelihood_activity`, `fit`, `outline_distance`
/// and the offline fields; 3 added `rhythm`; 4 added `laterality`; 5 added
/// `unexplained`; 6 added `bounce`. Fields are only ever added; a new
/// version means one was added.
pub const FRAMES_SCHEMA_VERSION: u32 = 6;

/// What one line of the tracker's `frames.jsonl` holds; see [`track_line`].
#[derive(Debug, Clone, Copy)]
pub struct TrackLine<'a> {
    /// Frame index.
    pub frame: usize,
    /// The answer (the motion model's, online), `None` for unknown or
    /// nobody.
    pub activity: Option<&'a str>,
    /// Primitive names, the keys of every per-primitive map.
    pub names: &'a [String],
    /// The answer's probabilities per primitive.
    pub probabilities: &'a [f64],
    /// The probability that no primitive explains the motion.
    pub unknown: f64,
    /// Method (a)'s answer and probabilities.
    pub likelihood_activity: Option<&'a str>,
    /// Method (a)'s probabilities per primitive.
    pub likelihood_probabilities: &'a [f64],
    /// Each primitive's best particle's progress.
    pub progress: &'a [f64],
    /// Method (b)'s answer.
    pub progress_activity: Option<&'a str>,
    /// Joint names and positions; `None` on a frame with no person.
    pub joints: Option<(&'a [String], &'a [DVec3])>,
    /// Likelihood of the best particle; `None` with no person.
    pub likelihood: Option<f64>,
    /// The best pose's silhouette fit, whatever the image size
    /// ([`crate::tracker::Estimate::fit`]); `None` with no person.
    pub fit: Option<f64>,
    /// The outlines' mean distance over the figure's height
    /// ([`crate::tracker::Estimate::outline_distance`]); `None` with no
    /// person.
    pub outline_distance: Option<f64>,
    /// The silhouette's rhythm score ([`crate::tracker::Estimate::rhythm`]);
    /// `None` with no person and in the first second after one appeared.
    pub rhythm: Option<f64>,
    /// The side the silhouette changed on
    /// ([`crate::tracker::Estimate::laterality`]); `None` with no person,
    /// with laterality off, and while the change is too small.
    pub laterality: Option<f64>,
    /// The silhouette's change outside every primitive's reach
    /// ([`crate::tracker::Estimate::unexplained`]); `None` with no person,
    /// with reach off, and before a change was measured.
    pub unexplained: Option<f64>,
    /// The spread of the figure's height over the last second
    /// ([`crate::tracker::Estimate::bounce`]); `None` with no person and in
    /// the first half second after one appeared.
    pub bounce: Option<f64>,
}

/// A number as JSON: the shortest round-trip text, `null` when not finite.
fn json_num(v: f64) -> String {
    if v.is_finite() {
        format!("{:?}", v + 0.0)
    } else {
        "null".to_string()
    }
}

fn json_opt_str(s: Option<&str>) -> String {
    match s {
        Some(s) => serde_json::Value::from(s).to_string(),
        None => "null".to_string(),
    }
}

/// `{"name": value, ...}` over `names` and `values`.
fn json_map(names: &[String], values: &[f64]) -> String {
    let mut m = String::from("{");
    for (i, (n, v)) in names.iter().zip(values).enumerate() {
        if i > 0 {
            m.push_str(", ");
        }
        push_json_string(&mut m, n);
        m.push_str(": ");
        m.push_str(&json_num(*v));
    }
    m.push('}');
    m
}

/// One line of the tracker's `frames.jsonl` (without newline):
/// `{"frame": i, "activity": ..., "probabilities": {...}, "progress": {...},
/// "progress_activity": ..., "unknown": p, "likelihood_activity": ...,
/// "likelihood_probabilities": {...}, "joints": {...}, "likelihood": ...}`.
/// `joints` is left out on a frame with no person; non-finite numbers are
/// written as `null`. [`with_offline`] adds the offline answer.
pub fn track_line(l: &TrackLine<'_>) -> String {
    let mut s = String::with_capacity(384 + l.names.len() * 96);
    let _ = write!(
        s,
        "{{\"frame\": {}, \"activity\": {}, \"probabilities\": {}, \"progress\": {}, \"progress_activity\": {}, \"unknown\": {}, \"likelihood_activity\": {}, \"likelihood_probabilities\": {}",
        l.frame,
        json_opt_str(l.activity),
        json_map(l.names, l.probabilities),
        json_map(l.names, l.progress),
        json_opt_str(l.progress_activity),
        json_num(l.unknown),
        json_opt_str(l.likelihood_activity),
        json_map(l.names, l.likelihood_probabilities),
    );
    if let Some((jn, jp)) = l.joints {
        s.push_str(", \"joints\": ");
        push_joints_object(&mut s, jn, jp);
    }
    let null = || "null".to_string();
    let _ = write!(
        s,
        ", \"likelihood\": {}, \"fit\": {}, \"outline_distance\": {}, \"rhythm\": {}, \"laterality\": {}, \"unexplained\": {}, \"bounce\": {}}}",
        l.likelihood.map(json_num).unwrap_or_else(null),
        l.fit.map(json_num).unwrap_or_else(null),
        l.outline_distance.map(json_num).unwrap_or_else(null),
        l.rhythm.map(json_num).unwrap_or_else(null),
        l.laterality.map(json_num).unwrap_or_else(null),
        l.unexplained.map(json_num).unwrap_or_else(null),
        l.bounce.map(json_num).unwrap_or_else(null)
    );
    s
}

/// `line` (a [`track_line`]) with the offline answer added before its
/// closing brace: `"activity_offline": ..., "probabilities_offline": {...},
/// "unknown_offline": p`; `posterior` is empty on a frame with nobody.
pub fn with_offline(
    line: &str,
    names: &[String],
    posterior: &crate::activity::phase::Posterior,
) -> String {
    let body = line.trim_end().strip_suffix('}').unwrap_or(line);
    let name = posterior
        .decision()
        .and_then(|k| names.get(k))
        .map(String::as_str);
    let (probs, unknown) = if posterior.primitives.is_empty() {
        ("null".to_string(), "null".to_string())
    } else {
        (
            json_map(names, &posterior.primitives),
            json_num(posterior.unknown),
        )
    };
    format!(
        "{body}, \"activity_offline\": {}, \"probabilities_offline\": {probs}, \"unknown_offline\": {unknown}}}",
        json_opt_str(name)
    )
}

/// [`track_line`] for a tracked frame: `names` are the primitives' activity
/// names (in the tracker's order), `joint_names` the skeleton's joints.
pub fn track_frame_line(
    t: &crate::tracker::TrackFrame,
    names: &[String],
    joint_names: &[String],
) -> String {
    let name = |k: Option<usize>| k.and_then(|k| names.get(k)).map(String::as_str);
    let a = &t.activity;
    track_line(&TrackLine {
        frame: t.frame,
        activity: name(a.activity),
        names,
        probabilities: &a.probabilities,
        unknown: a.unknown,
        likelihood_activity: name(a.likelihood_activity),
        likelihood_probabilities: &a.likelihood_probabilities,
        progress: &a.progress,
        progress_activity: name(a.progress_activity),
        joints: t
            .estimate
            .as_ref()
            .map(|e| (joint_names, e.joints.as_slice())),
        likelihood: t.estimate.as_ref().map(|e| e.likelihood),
        fit: t.estimate.as_ref().map(|e| e.fit),
        outline_distance: t.estimate.as_ref().map(|e| e.outline_distance),
        rhythm: t.estimate.as_ref().and_then(|e| e.rhythm),
        laterality: t.estimate.as_ref().and_then(|e| e.laterality),
        unexplained: t.estimate.as_ref().and_then(|e| e.unexplained),
        bounce: t.estimate.as_ref().and_then(|e| e.bounce),
    })
}

/// Writes `target` (atomically) from the [`track_line`]s in `online`, each
/// with its frame's offline answer from `offline` ([`with_offline`]; a line
/// beyond `offline` gets an empty one).
pub fn write_with_offline(
    online: &Path,
    target: &Path,
    names: &[String],
    offline: &[crate::activity::phase::Posterior],
) -> Result<()> {
    use std::io::Write as _;
    let f = std::fs::File::open(online).map_err(|e| Error::io(online, e))?;
    let mut out = crate::fsio::AtomicFile::create(target)?;
    let none = crate::activity::phase::Posterior::default();
    for (i, line) in std::io::BufReader::new(f).lines().enumerate() {
        let line = line.map_err(|e| Error::io(online, e))?;
        let p = offline.get(i).unwrap_or(&none);
        writeln!(out, "{}", with_offline(&line, names, p)).map_err(|e| Error::io(target, e))?;
    }
    out.commit()
}
