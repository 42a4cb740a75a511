//! Where the real data lives: the folder named by the environment variable
//! `PRIMTRACK_DATA`, by default `../shared/data` (relative to the working
//! directory, which is the repository root for `cargo test`).

use std::path::PathBuf;

/// Name of the environment variable that points at the data folder.
pub const DATA_ENV: &str = "PRIMTRACK_DATA";

/// The data folder setting (which may not exist).
pub fn data_dir() -> PathBuf {
    std::env::var_os(DATA_ENV)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("../shared/data"))
}

/// The data folder if it exists.
pub fn find_data_dir() -> Option<PathBuf> {
    let d = data_dir();
    d.is_dir().then_some(d)
}

/// Activity name of a take: its file name up to the first `_`
/// (`wave-left-hand_normal_001.bvh` gives `wave-left-hand`).
pub fn activity_of(path: &std::path::Path) -> String {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    match stem.split_once('_') {
        Some((a, _)) => a.to_string(),
        None => stem,
    }
}

/// The style field of a take's file name (empty when it has none).
pub fn style_of(path: &std::path::Path) -> String {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    stem.split('_').nth(1).unwrap_or("").to_string()
}

/// The ten activities of Bandai dataset 2 (`bandai/bvh/{activity}_{style}_{take}.bvh`),
/// in the order primitives are learned and reported.
pub const BANDAI_ACTIVITIES: [&str; 10] = [
    "walk",
    "walk-turn-left",
    "walk-turn-right",
    "run",
    "wave-both-hands",
    "wave-left-hand",
    "wave-right-hand",
    "raise-up-both-hands",
    "raise-up-left-hand",
    "raise-up-right-hand",
];
