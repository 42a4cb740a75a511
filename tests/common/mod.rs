//! Shared test helpers: locating the real data folder.
#![allow(dead_code)]

use std::path::PathBuf;

/// The real data folder, or `None` (with a message) when it is absent.
/// Under CI (`CI=true`) a missing folder is a test failure.
pub fn data_dir() -> Option<PathBuf> {
    match primtrack::datasets::find_data_dir() {
        Some(d) => Some(d),
        None => {
            let d = primtrack::datasets::data_dir();
            if std::env::var("CI").is_ok_and(|v| v == "true") {
                panic!(
                    "data folder {} is missing (set {} to it)",
                    d.display(),
                    primtrack::datasets::DATA_ENV
                );
            }
            eprintln!(
                "skipping: data folder {} not found (set {})",
                d.display(),
                primtrack::datasets::DATA_ENV
            );
            None
        }
    }
}

/// Every file with extension `ext` in `dir`, sorted.
pub fn files_with_ext(dir: &std::path::Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    v.sort();
    v
}
