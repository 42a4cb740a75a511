//! Naming and reading the takes a set is learned from, and describing the
//! learned set: what `primtrack learn`, `primtrack primitives` and the
//! Python package share.

use super::{PrimitiveSet, Take, check_activity_name, own_reconstruction};
use crate::error::{Error, Result};
use std::path::PathBuf;

/// A take argument's activity and file: `NAME=FILE.bvh`, or a file whose
/// activity is its name up to the first `_` (a whole argument that is a
/// file is always a file, `=` or not).
pub fn activity_and_file(arg: &str) -> Result<(String, PathBuf)> {
    let whole = PathBuf::from(arg);
    let (name, file) = match arg.split_once('=') {
        Some((name, file)) if !whole.exists() => (name.to_string(), PathBuf::from(file)),
        _ => (crate::datasets::activity_of(&whole), whole),
    };
    check_activity_name(&name)
        .map_err(|e| Error::invalid(format!("activity of {}: {e}", file.display())))?;
    Ok((name, file))
}

/// Reads the takes `inputs` names (activity, file), `seen` told after each.
pub fn read_takes(inputs: &[(String, PathBuf)], mut seen: impl FnMut()) -> Result<Vec<Take>> {
    inputs
        .iter()
        .map(|(activity, file)| {
            let take = Take {
                activity: activity.clone(),
                source: file.display().to_string(),
                bvh: crate::bvh::read(file)?,
            };
            seen();
            Ok(take)
        })
        .collect()
}

/// One row per primitive: its activity, latent dimensions, variance kept,
/// trajectories, points, reconstruction RMS (degrees), segmentation and
/// number of files.
pub fn describe(set: &PrimitiveSet) -> Vec<serde_json::Value> {
    set.primitives
        .iter()
        .map(|p| {
            serde_json::json!({
                "activity": p.activity(),
                "dims": p.dims(),
                "variance_kept": p.variance_kept(),
                "trajectories": p.num_trajectories(),
                "points": p.num_points(),
                "reconstruction_rms_deg": own_reconstruction(p),
                "segmentation": p.provenance().segmentation.to_string(),
                "files": p.provenance().files.len(),
            })
        })
        .collect()
}
