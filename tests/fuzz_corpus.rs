//! The fuzz corpora (`fuzz/corpus/<target>/`, minimized) and the crashes the
//! fuzzers found (`fuzz/regressions/<target>/`) replayed through the same
//! entry points as `fuzz/fuzz_targets/`, so they stay regression tests
//! without a nightly toolchain: every input gives a value or an error that
//! names where the fault is, never a panic.

use primtrack::Error;
use primtrack::primitives::PrimitiveSet;
use std::path::{Path, PathBuf};

/// The files of `fuzz/{corpus,regressions}/<target>/`, sorted.
fn inputs(target: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for kind in ["corpus", "regressions"] {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("fuzz")
            .join(kind)
            .join(target);
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        out.extend(entries.map(|e| e.unwrap().path()));
    }
    out.sort();
    out
}

#[test]
fn bvh_parse_corpus() {
    let files = inputs("bvh_parse");
    assert!(files.len() >= 5, "corpus missing: {files:?}");
    let mut parsed = 0;
    for path in &files {
        let bytes = std::fs::read(path).unwrap();
        match primtrack::bvh::parse(&bytes, "input.bvh") {
            Ok(b) => {
                // What parses is written back and reads back the same.
                let text = primtrack::bvh::to_string(&b);
                let back = primtrack::bvh::parse(text.as_bytes(), "written.bvh")
                    .unwrap_or_else(|e| panic!("{}: written back: {e}", path.display()));
                assert_eq!(back.skeleton, b.skeleton, "{}", path.display());
                assert_eq!(back.motion.num_frames(), b.motion.num_frames());
                parsed += 1;
            }
            Err(Error::BvhParse {
                source_name,
                line,
                column,
                message,
            }) => {
                assert_eq!(source_name, "input.bvh");
                assert!(
                    line >= 1 && column >= 1,
                    "{}: {line}:{column}",
                    path.display()
                );
                assert!(!message.is_empty());
            }
            Err(e) => panic!("{}: not a parse error: {e}", path.display()),
        }
    }
    // The seeds are valid files.
    assert!(parsed >= 5, "only {parsed} of {} inputs parse", files.len());
    let crash = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/regressions/bvh_parse/joint_name_ending_in_brace.bvh");
    let e = primtrack::bvh::parse(&std::fs::read(crash).unwrap(), "c.bvh").unwrap_err();
    assert!(e.to_string().contains("ends with '{'"), "{e}");
}

/// The base set's files as the fuzz target orders them: `primitives.json`,
/// then the arrays by name.
fn base_files(base: &Path) -> Vec<PathBuf> {
    let mut arrays: Vec<PathBuf> = std::fs::read_dir(base)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "npy"))
        .collect();
    arrays.sort();
    std::iter::once(base.join("primitives.json"))
        .chain(arrays)
        .collect()
}

#[test]
fn primitive_set_load_corpus() {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/base_set");
    let originals = base_files(&base);
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("set");
    std::fs::create_dir(&dir).unwrap();
    for f in &originals {
        std::fs::copy(f, dir.join(f.file_name().unwrap())).unwrap();
    }
    let base_set = PrimitiveSet::load(&dir).unwrap();
    assert_eq!(base_set.primitives.len(), 2);
    let files = inputs("primitive_set_load");
    assert!(files.len() >= originals.len(), "corpus missing: {files:?}");
    let mut loaded = 0;
    for path in &files {
        let input = std::fs::read(path).unwrap();
        let Some((&pick, content)) = input.split_first() else {
            continue;
        };
        let original = &originals[pick as usize % originals.len()];
        let target = dir.join(original.file_name().unwrap());
        std::fs::write(&target, content).unwrap();
        let result = PrimitiveSet::load(&dir);
        std::fs::copy(original, &target).unwrap();
        match result {
            Ok(_) => loaded += 1,
            Err(e) => {
                let m = e.to_string();
                assert!(
                    m.contains(&*dir.to_string_lossy()),
                    "{}: the error names no file of the set: {m}",
                    path.display()
                );
            }
        }
    }
    // The seeds are the base set's own files.
    assert!(loaded >= originals.len(), "only {loaded} inputs load");
}
