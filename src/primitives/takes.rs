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

/// Puts every take on the rig of `reference` (the set's skeleton): a take
/// with its joints, parents and channel layout stays as it is (its angles
/// carry over whatever its OFFSETs); a take on another rig is retargeted
/// through `map`, or else the built-in map of its rig, and an error names
/// the take when neither covers it.
pub fn onto_rig(
    reference: &crate::bvh::Bvh,
    takes: Vec<Take>,
    map: Option<&crate::retarget::JointMap>,
) -> Result<Vec<Take>> {
    use crate::retarget::{JointMap, retarget};
    takes
        .into_iter()
        .map(|mut t| {
            if t.bvh.skeleton.same_topology(&reference.skeleton) {
                return Ok(t);
            }
            let builtin;
            let map = match map {
                Some(m) => m,
                None => {
                    builtin = JointMap::builtin(&t.bvh.skeleton, &reference.skeleton).ok_or_else(
                        || {
                            Error::invalid(format!(
                                "{}: its rig differs from the set's skeleton and no built-in \
                                 joint map covers it (give --joint-map FILE.json)",
                                t.source
                            ))
                        },
                    )?;
                    &builtin
                }
            };
            t.bvh = retarget(&t.bvh, &reference.skeleton, map)
                .map_err(|e| Error::invalid(format!("{}: {e}", t.source)))?;
            Ok(t)
        })
        .collect()
}

/// One row per primitive: its activity, latent dimensions, variance kept,
/// trajectories, points, reconstruction RMS (degrees), segmentation, the
/// take variants learned beside the takes and number of files.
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
                "travel_heights_per_s": p.travel_speed(),
                "segmentation": p.provenance().segmentation.to_string(),
                "augment": super::Augment::list_to_string(&p.provenance().augment),
                "files": p.provenance().files.len(),
                "joint_frames": p.joint_frame_names(),
            })
        })
        .collect()
}
