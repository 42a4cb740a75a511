//! The primitive-set loader on arbitrary file contents: `PrimitiveSet::load`
//! returns a set or an error naming a file, never panics or allocates more
//! than the files hold.
//!
//! A set is a folder of files, so an input replaces one file of the small
//! valid set in `fuzz/base_set` (learned by `primtrack learn --points 8
//! --min-dims 1` from four two-joint takes): its first byte picks the file
//! (0: `primitives.json`, then the `.npy` files in name order), the rest is
//! the file's new content. `tests/fuzz_corpus.rs` replays the corpus the
//! same way.
//!
//! `cargo +nightly fuzz run primitive_set_load fuzz/corpus/primitive_set_load`

#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The base set's files, `primitives.json` first, then the arrays by name.
fn base_files() -> Vec<PathBuf> {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("base_set");
    let mut arrays: Vec<PathBuf> = std::fs::read_dir(&base)
        .expect("fuzz/base_set")
        .map(|e| e.expect("fuzz/base_set entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "npy"))
        .collect();
    arrays.sort();
    std::iter::once(base.join("primitives.json"))
        .chain(arrays)
        .collect()
}

/// A private copy of the base set, with the base files' contents.
fn work_dir() -> &'static (PathBuf, Vec<(PathBuf, Vec<u8>)>) {
    static DIR: OnceLock<(PathBuf, Vec<(PathBuf, Vec<u8>)>)> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("primtrack-fuzz-set-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("work folder");
        let files = base_files()
            .into_iter()
            .map(|src| {
                let bytes = std::fs::read(&src).expect("base file");
                let dst = dir.join(src.file_name().expect("file name"));
                std::fs::write(&dst, &bytes).expect("copy base file");
                (dst, bytes)
            })
            .collect();
        (dir, files)
    })
}

fuzz_target!(|data: &[u8]| {
    let Some((&pick, content)) = data.split_first() else {
        return;
    };
    let (dir, files) = work_dir();
    let (path, original) = &files[pick as usize % files.len()];
    std::fs::write(path, content).expect("write input");
    let loaded = primtrack::primitives::PrimitiveSet::load(dir);
    std::fs::write(path, original).expect("restore base file");
    if let Err(e) = loaded {
        // Every loading error names the file at fault.
        assert!(e.to_string().contains(&*dir.to_string_lossy()), "{e}");
    }
});
